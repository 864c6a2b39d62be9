"""The house in layers: no import cycle inside ehlib (imports made inside functions included),
imports inside functions only where the allow-list below names them with a reason, the top of
the package as small as its __init__ says, and every list of the architecture (the API pages, the
mutation targets, the doctests) read from or agreeing with the layers' __init__ files.

The layers' direction itself is import-linter's contract in pyproject.toml (``lint-imports``,
run by ``make test``); a test here shows that the contract fails on an upward import.
"""
import ast
import importlib
import importlib.util
import pathlib
import re
import shutil
import subprocess
import sys

import grimp
import pytest

import ehlib

ROOT = pathlib.Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "ehlib"
LAYERS = list(ehlib.__all__)

#: Imports made inside functions, each with its reason: (module, function, what it imports).
#: An optional dependency is imported only where it is used, so that the package runs without
#: it; the command line loads a command's working modules only when that command runs, so that
#: ``--help`` stays fast (benchmarks/start_up.py).
ALLOWED = {
    ("ehlib.core.ident", "to_tf", "control"):
        "optional: python-control only to convert a model to its objects",
    ("ehlib.core.ident", "to_control", "control"):
        "optional: python-control only to convert a model to its objects",
    ("ehlib.core.learning", "update", "scipy.optimize"):
        "scipy.optimize (0.4 s to import) only for a learning law with input bounds",
    ("ehlib.report.tables", "glue_numbers", "myst_nb"):
        "optional: myst-nb's glue exists only in the book's environment",
    ("ehlib.report.plots.appearance", "_show_figures_with_their_smallest_text", "IPython"):
        "optional: IPython only in a notebook's kernel",
    ("ehlib.report.plots.appearance", "_show_figures_with_their_smallest_text",
     "matplotlib_inline.backend_inline"):
        "optional: the inline backend only in a notebook's kernel",
    ("ehlib.rig.simulator", "inner_controller", ".inner_loop"):
        "python-control and slycot only to design an inner loop no stored design matches",
    ("ehlib.studies.engine", "connect", "dask"): "optional: Dask (the studies extra)",
    ("ehlib.studies.engine", "connect", "dask.distributed"): "optional: Dask (the studies extra)",
    ("ehlib.studies.engine", "_require_reachable", "distributed.comm.addressing"):
        "optional: Dask (the studies extra)",
    ("ehlib.studies.engine", "outcomes", "dask.distributed"): "optional: Dask (the studies extra)",
    ("ehlib.studies.runs", "_progress", "tqdm"): "optional: tqdm (the studies extra)",
    ("ehlib.cli.book", "_baseline", "..experiments.baseline"): "the CLI loads the command's module",
    ("ehlib.cli.book", "_reproduce", "matplotlib"): "the CLI loads the command's module",
    ("ehlib.cli.book", "_reproduce", "matplotlib.pyplot"): "the CLI loads the command's module",
    ("ehlib.cli.book", "_reproduce", "pandas"): "the CLI loads the command's module",
    ("ehlib.cli.book", "_reproduce", "..experiments.procedure"):
        "the CLI loads the command's module",
    ("ehlib.cli.book", "_reproduce", "..report"): "the CLI loads the command's module",
    ("ehlib.cli.book", "_linearise", "..experiments.exact"): "the CLI loads the command's module",
    ("ehlib.cli.study", "_study", "..studies.runs"): "the CLI loads the command's module",
    ("ehlib.cli.study", "regenerate", "..studies.runs"): "the CLI loads the command's module",
}


def _module_name(path):
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def function_level_imports():
    """``{(module, function, imported): line}`` of every import statement inside a function."""
    found = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        tree = ast.parse(path.read_text())
        for func in ast.walk(tree):
            if not isinstance(func, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            for node in ast.walk(func):
                if isinstance(node, ast.Import):
                    names = [a.name for a in node.names]
                elif isinstance(node, ast.ImportFrom):
                    names = ["." * node.level + (node.module or "")]
                else:
                    continue
                for name in names:
                    found[(_module_name(path), func.name, name)] = node.lineno
    return found


def test_imports_inside_functions_are_only_those_of_the_allow_list():
    found = function_level_imports()
    unlisted = sorted(set(found) - set(ALLOWED))
    assert not unlisted, ("imports inside functions that the allow-list does not name (move them "
                          "to the top, or name them with their reason): " + repr(unlisted))
    stale = sorted(set(ALLOWED) - set(found))
    assert not stale, f"allow-list entries no function makes: {stale}"
    assert all(reason.strip() for reason in ALLOWED.values())


def test_there_is_no_import_cycle_inside_ehlib_imports_in_functions_included():
    graph = grimp.build_graph("ehlib", cache_dir=None)
    modules = sorted(m for m in graph.modules if m.startswith("ehlib"))
    cycles = []
    for module in modules:
        for imported in graph.find_modules_directly_imported_by(module):
            if imported.startswith("ehlib") and graph.find_shortest_chain(importer=imported,
                                                                         imported=module):
                cycles.append((module, imported))
    assert not cycles, f"import cycles: {cycles}"


def test_grimp_sees_the_imports_made_inside_functions():
    """The cycle test is only as good as its graph: an import inside a function is an arrow."""
    graph = grimp.build_graph("ehlib", cache_dir=None)
    assert "ehlib.studies.runs" in graph.find_modules_directly_imported_by("ehlib.cli.study")


def test_the_top_of_the_package_holds_only_its_subpackages_and_four_files():
    top = sorted(p.name for p in PACKAGE.iterdir() if p.name != "__pycache__")
    files = [n for n in top if n.endswith(".py")]
    folders = [n for n in top if (PACKAGE / n).is_dir()]
    # _jit: numba, optional, for every layer; _libm: the elementary functions every layer
    # computes with, the rig's physics included (public as ehlib.core.elementary)
    assert set(files) <= {"__init__.py", "__main__.py", "_jit.py", "_libm.py"}, files
    assert sorted(folders) == sorted(LAYERS)


def test_each_layer_init_says_what_it_is_for_and_lists_its_modules():
    for layer in LAYERS:
        package = importlib.import_module(f"ehlib.{layer}")
        doc = (package.__doc__ or "").strip()
        assert doc and len(doc.splitlines()) <= 3, f"ehlib.{layer}: a docstring of two lines"
        on_disk = {p.stem for p in (PACKAGE / layer).iterdir()
                   if (p.suffix == ".py" and p.stem != "__init__")
                   or (p.is_dir() and (p / "__init__.py").is_file())}
        listed = {name for name in package.__all__
                  if importlib.util.find_spec(f"ehlib.{layer}.{name}") is not None}
        assert listed == on_disk, f"ehlib.{layer}: __all__ lists {listed}, the folder {on_disk}"


def test_the_api_pages_are_the_layers_of_the_init_files():
    index = (ROOT / "book" / "api" / "index.md").read_text()
    toc = (ROOT / "_toc.yml").read_text()
    for layer in LAYERS:
        package = importlib.import_module(f"ehlib.{layer}")
        page = ROOT / "book" / "api" / f"{layer}.md"
        assert page.is_file(), page
        text = page.read_text()
        documented = re.findall(r"\.\. automodule:: (\S+)", text)
        expected = [f"ehlib.{layer}.{m}" for m in package.__all__
                    if importlib.util.find_spec(f"ehlib.{layer}.{m}") is not None]
        assert documented == expected, (layer, documented, expected)
        assert f"book/api/{layer}" in toc and f"<{layer}>" in index
    pages = {p.stem for p in (ROOT / "book" / "api").glob("*.md")} - {"index"}
    assert pages == set(LAYERS)


def test_the_mutation_targets_are_modules_of_the_core():
    text = (ROOT / "pyproject.toml").read_text()
    block = re.search(r"only_mutate = \[(.*?)\]", text, re.S).group(1)
    targets = re.findall(r'"ehlib/core/(\w+)\.py"', block)
    assert targets and 2 * len(targets) == block.count('"')
    assert set(targets) <= set(importlib.import_module("ehlib.core").__all__)


def _lint_imports(root):
    return subprocess.run([str(pathlib.Path(sys.executable).parent / "lint-imports")], cwd=root,
                          capture_output=True, text=True)


@pytest.mark.skipif(shutil.which("lint-imports", path=str(pathlib.Path(sys.executable).parent))
                    is None, reason="import-linter is not installed")
def test_the_layer_contract_fails_on_an_upward_import(tmp_path):
    """The contract is not one that cannot fail: a copy of the package with one upward import
    (the core importing the rig) breaks it, and the package as it is keeps it."""
    copy = tmp_path / "copy"
    shutil.copytree(PACKAGE, copy / "ehlib", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy(ROOT / "pyproject.toml", copy / "pyproject.toml")
    kept = _lint_imports(copy)
    assert kept.returncode == 0, kept.stdout[-2000:]
    checks = copy / "ehlib" / "core" / "checks.py"
    checks.write_text(checks.read_text() + "\nfrom ..rig import cam  # an upward import\n")
    broken = _lint_imports(copy)
    assert broken.returncode != 0
    assert "BROKEN" in broken.stdout and "ehlib.core.checks -> ehlib.rig.cam" in broken.stdout
