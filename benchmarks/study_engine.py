"""Jobs per second of the study engine on one worker and on the local cluster of this machine's
cores, and its overhead per job against the job's own time (prints figures; not a timed test).

Runs the same study (default: the baseline study on the as-built rig, seeds 0-29, about a second
a job) with ``python -m ehlib study ... --workers 1`` and with the default local cluster (one
worker a core), each into a fresh folder, and checks that both write the same ``study.csv``.
For each it prints the wall time (from the command's start, the cluster's start included, to
``study.csv``), the jobs per second, the jobs' own time (each record's ``seconds``, measured in
the worker around the job; a worker's first job includes compiling the rig) and the overhead per
job, ``(wall x workers - own time) / jobs``, as a share of the mean job time (target: at most
5%), with and without the cluster's start (from the first job's start to the last one's end).

Run: ``python benchmarks/study_engine.py [--kind baseline] [--seeds 0-29] [--rigs as-built]``
"""
import argparse
import json
import pathlib
import tempfile
import time

from ehlib.cli import main as ehlib_main
from ehlib.studies.engine import cores


def run(kind, axes, out, workers):
    """Wall time of one run of the command, and its records."""
    t0 = time.perf_counter()
    extra = [] if workers is None else ["--workers", str(workers)]
    assert ehlib_main(["study", kind, *axes, "--out", str(out), "--quiet", *extra]) == 0
    wall = time.perf_counter() - t0
    records = [json.loads(p.read_text()) for p in sorted((out / "jobs").glob("*.json"))]
    return wall, records


def report(label, wall, records, workers):
    jobs = len(records)
    own = sum(r["seconds"] for r in records)
    span = max(r["started"] + r["seconds"] for r in records) - min(r["started"] for r in records)
    mean = own / jobs
    print(f"{label}: {jobs} jobs in {wall:.1f} s, {jobs / wall:.2f} jobs/s; mean job {mean:.2f} s")
    for what, elapsed in (("while the jobs run", span), ("with the cluster's start", wall)):
        overhead = (elapsed * workers - own) / jobs
        print(f"  overhead per job, {what}: {overhead * 1e3:6.0f} ms = {overhead / mean:6.1%} "
              "of the job's own time")
    print(f"  once a run: {wall - span:.1f} s (starting the cluster and the workers' imports, "
          "writing study.csv)")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--kind", default="baseline")
    parser.add_argument("--seeds", default="0-29")
    parser.add_argument("--rigs", default="as-built")
    args = parser.parse_args()
    axes = ["--seeds", args.seeds] + (["--rigs", args.rigs] if args.rigs else [])
    with tempfile.TemporaryDirectory() as tmp:
        texts = {}
        for label, workers in (("1 worker", 1), (f"local cluster, {cores()} workers", None)):
            out = pathlib.Path(tmp) / label.replace(" ", "-").replace(",", "")
            wall, records = run(args.kind, axes, out, workers)
            report(label, wall, records, workers or cores())
            texts[label] = (out / "study.csv").read_text()
        same = len(set(texts.values())) == 1
        print("the same study.csv on one worker and on the cluster:", "yes" if same else "NO")


if __name__ == "__main__":
    main()
