"""Write the API reference (book/api/) from the layers' __init__ files: one page a layer, one
section a module of its ``__all__`` (``tests/test_architecture.py`` checks that they agree).
Run after a module is added, moved or removed: ``.venv/bin/python scripts/api_pages.py``."""
import importlib
import importlib.util
import pathlib

import ehlib

ROOT = pathlib.Path(__file__).resolve().parents[1]
API = ROOT / "book" / "api"
INDEX = """# API reference

The public classes and functions of `ehlib`, from their docstrings (numpydoc: Parameters,
Returns, Raises, Examples), each with the equation of the paper it implements, one page a layer
of the package. A layer imports only the layers below it: the core stands on its own (an
engineer uses it, with the files and the deployment, on logs of their own periodic machine), and
only the rig knows the simulated hardware.

"""


def modules(layer):
    package = importlib.import_module(f"ehlib.{layer}")
    return package, [m for m in package.__all__
                     if importlib.util.find_spec(f"ehlib.{layer}.{m}") is not None]


def page(layer):
    package, names = modules(layer)
    doc = " ".join(line.strip() for line in package.__doc__.strip().splitlines())
    parts = [f"# `ehlib.{layer}`\n\n{doc}\n"]
    for name in names:
        parts.append(f"\n## `ehlib.{layer}.{name}`\n\n```{{eval-rst}}\n.. automodule:: "
                     f"ehlib.{layer}.{name}\n   :members:\n```\n")
    return "".join(parts)


def main():
    for old in API.glob("*.md"):
        old.unlink()
    lines = []
    for layer in ehlib.__all__:
        (API / f"{layer}.md").write_text(page(layer))
        package, names = modules(layer)
        first = " ".join(package.__doc__.strip().splitlines()).split(". ")[0].rstrip(".")
        lines.append(f"* {{doc}}`ehlib.{layer} <{layer}>`: {first}.")
    (API / "index.md").write_text(INDEX + "\n".join(lines) + "\n")
    print(f"wrote {len(ehlib.__all__) + 1} pages into {API.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
