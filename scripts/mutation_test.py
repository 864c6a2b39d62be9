"""Mutation testing of the library core with mutmut (a developer's tool; not part of `make test`).

Mutates ``ehlib/ident.py``, ``repetitive.py``, ``lifted.py``, ``learning.py`` and
``evaluation.py`` (``[tool.mutmut]`` in ``pyproject.toml``: the modules, the fast test selection,
``_build/mutants`` as the work folder) and runs, for each mutant, the fast tests that reach the
mutated function. Then prints the score: killed over the mutants that are not known to be
equivalent (``tests/equivalent_mutants.csv``: one row a mutant shown to behave as the original,
with the reason), and the survivors to triage: a test added, or the mutant shown equivalent and
listed.

mutmut is installed in its own environment, ``.venv-mutation``, which also sees the packages of
the book's ``.venv`` (a ``.pth`` file), so the environment the book is checked with stays exactly
``requirements.lock``. Why mutmut rather than cosmic-ray: it needs no session database or worker
configuration, runs each mutant only against the tests that cover it (one stats run with
coverage), and is the one the Python community uses most.

Run: ``python scripts/mutation_test.py [--max-children 2] [PATTERN ...]`` (``make env`` first;
patterns as mutmut's, e.g. ``"ehlib.core.lifted*"``). A full run takes tens of minutes on two cores.
"""
import argparse
import csv
import pathlib
import subprocess
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
VENV = ROOT / ".venv-mutation"
PROJECT_VENV = ROOT / ".venv"
MUTMUT = "mutmut==3.10.0"
EQUIVALENT = ROOT / "tests" / "equivalent_mutants.csv"


def ensure_environment():
    """``.venv-mutation`` with mutmut, seeing the project's packages after its own."""
    python = VENV / "bin" / "python"
    if not python.exists():
        subprocess.run([sys.executable, "-m", "venv", str(VENV)], check=True)
    if subprocess.run([str(python), "-c", "import mutmut"], capture_output=True).returncode:
        subprocess.run([str(python), "-m", "pip", "install", "-q", MUTMUT], check=True)
    project_site = subprocess.run(
        [str(PROJECT_VENV / "bin" / "python"), "-c",
         "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
        capture_output=True, text=True, check=True).stdout.strip()
    own_site = subprocess.run([str(python), "-c",
                               "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                              capture_output=True, text=True, check=True).stdout.strip()
    (pathlib.Path(own_site) / "zz_project.pth").write_text(project_site + "\n")
    return VENV / "bin" / "mutmut"


def equivalent():
    """Mutant name -> reason, from ``tests/equivalent_mutants.csv``."""
    if not EQUIVALENT.exists():
        return {}
    with EQUIVALENT.open(newline="") as handle:
        return {row["mutant"]: row["reason"] for row in csv.DictReader(handle)}


def results(mutmut):
    """Mutant name -> status (killed, survived, timeout, ...) from ``mutmut results --all``."""
    out = subprocess.run([str(mutmut), "results", "--all", "true"], cwd=ROOT,
                         capture_output=True, text=True, check=True).stdout
    status = {}
    for line in out.splitlines():
        name, _, state = line.strip().rpartition(": ")
        if name:
            status[name] = state.strip()
    return status


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--max-children", type=int, default=2)
    parser.add_argument("patterns", nargs="*", help="mutant name patterns (default: all)")
    args = parser.parse_args()
    mutmut = ensure_environment()
    t0 = time.perf_counter()
    subprocess.run([str(mutmut), "run", "--max-children", str(args.max_children),
                    *args.patterns], cwd=ROOT, check=False)
    seconds = time.perf_counter() - t0
    status = results(mutmut)
    known = equivalent()
    counted = {n: s for n, s in status.items() if n not in known}
    killed = sum(s in ("killed", "timeout", "segfault") for s in counted.values())
    # a mutant no selected test reaches is not killed: it counts with the survivors
    survived = sorted(n for n, s in counted.items() if s in ("survived", "no tests"))
    other = sorted(n for n, s in counted.items()
                   if s not in ("killed", "timeout", "segfault", "survived", "no tests"))
    total = len(status)
    listed = sum(name in status for name in known)
    print(f"mutants: {total}; equivalent (listed): {listed}; killed: {killed}; "
          f"survived or reached by no test: {len(survived)}; not run or other: {len(other)}")
    scored = killed + len(survived)
    if scored:
        print(f"score: {killed}/{scored} = {100 * killed / scored:.1f}% of the non-equivalent "
              f"mutants, in {seconds / 60:.1f} min")
    for name in survived:
        print(f"  survived: {name}  (mutmut show {name})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
