"""How fast ehlib starts: the CPU time (user + system, of the child process) of

* ``python -m ehlib --help`` beside ``python -c "import numpy"`` (target: at most 3 times), and
  of each command's ``--help`` (none of which loads python-control, scipy.signal or matplotlib);
* a cold and a warm ``python -m ehlib reproduce --design learning --seed 0 --out DIR``: cold with
  an empty numba cache folder (everything compiles), warm with the cache the cold run filled
  (target: the warm run at most 60% of the cold one's CPU).

CPU time, not wall time, so that another load on the machine moves it less; each short command
is run several times and the median shown. Prints a table and whether each target is met; exit
status 0 either way (a benchmark reports, it does not fail).

    .venv/bin/python benchmarks/start_up.py [--repeat 5] [--no-reproduce]
"""
import argparse
import os
import pathlib
import resource
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
HELP_RATIO = 3.0
WARM_SHARE = 0.60
HEAVY = ("control", "scipy.signal", "matplotlib")


def cpu_seconds(argv, env=None):
    """(CPU seconds of the child, wall seconds, its output) of one run of ``argv``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    done = subprocess.run(argv, cwd=ROOT, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode:
        raise SystemExit(f"{' '.join(argv)} failed:\n{done.stderr[-2000:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return cpu, wall, done.stdout


def median_cpu(argv, repeat, env=None):
    return statistics.median(cpu_seconds(argv, env)[0] for _ in range(repeat))


def loaded_heavy(args):
    """Which of the heavy packages a command's --help loads (run in this interpreter's child)."""
    code = ("import sys, runpy; sys.argv = ['ehlib'] + %r\n"
            "try:\n    runpy.run_module('ehlib', run_name='__main__')\n"
            "except SystemExit:\n    pass\n"
            "print(','.join(m for m in %r if m in sys.modules), file=sys.stderr)") % (args, HEAVY)
    done = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    return done.stderr.strip().splitlines()[-1] if done.stderr.strip() else ""


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5, help="runs of each short command")
    parser.add_argument("--no-reproduce", action="store_true", help="skip the cold/warm runs")
    args = parser.parse_args()
    py = sys.executable
    numpy = median_cpu([py, "-c", "import numpy"], args.repeat)
    top = median_cpu([py, "-m", "ehlib", "--help"], args.repeat)
    print(f"{'command':<44s} {'CPU s':>7s}  note")
    label = 'python -c "import numpy"'
    print(f"{label:<44s} {numpy:7.3f}")
    ok_help = top <= HELP_RATIO * numpy
    print(f"{'python -m ehlib --help':<44s} {top:7.3f}  {top / numpy:.1f}x import numpy "
          f"(target at most {HELP_RATIO:g}x: {'met' if ok_help else 'NOT met'})")
    from ehlib.cli import COMMANDS

    for name in COMMANDS:
        cpu = median_cpu([py, "-m", "ehlib", name, "--help"], max(1, args.repeat // 2))
        heavy = loaded_heavy([name, "--help"])
        print(f"{'python -m ehlib ' + name + ' --help':<44s} {cpu:7.3f}  "
              + (f"loads {heavy}" if heavy else "loads none of " + ", ".join(HEAVY)))
    if args.no_reproduce:
        return 0
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, EHLIB_NUMBA_CACHE=str(pathlib.Path(tmp) / "numba"))
        argv = [py, "-m", "ehlib", "reproduce", "--design", "learning", "--seed", "0", "--out"]
        cold, cold_wall, _ = cpu_seconds(argv + [str(pathlib.Path(tmp) / "cold")], env)
        warm, warm_wall, _ = cpu_seconds(argv + [str(pathlib.Path(tmp) / "warm")], env)
    ok_warm = warm <= WARM_SHARE * cold
    print(f"{'reproduce --design learning, cold cache':<44s} {cold:7.2f}  wall {cold_wall:.1f} s")
    print(f"{'reproduce --design learning, warm cache':<44s} {warm:7.2f}  wall {warm_wall:.1f} s, "
          f"{100 * warm / cold:.0f}% of the cold run's CPU (target at most "
          f"{100 * WARM_SHARE:.0f}%: {'met' if ok_warm else 'NOT met'})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
