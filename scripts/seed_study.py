"""The seed study of chapter 8 (:mod:`ehlib.studies`): writes ``data/seed_study.csv``.

The paper's design and the headline design on seeds 0-7, and the headline design's ablations on
seeds 0-3, each a baseline and two iterations. Runs the cells on both cores (the numbers do not
depend on it). The chapter reads the file; a test reruns one cell against it.

Run: ``python scripts/seed_study.py [--processes 2]``
"""
import argparse
import time

from ehlib import studies
from ehlib.params import DATA_DIR


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--processes", type=int, default=2)
    parser.add_argument("--out", default=str(DATA_DIR / "seed_study.csv"))
    args = parser.parse_args()
    t0 = time.perf_counter()
    table = studies.seed_study(processes=args.processes)
    table.round(4).to_csv(args.out, index=False)
    print(f"wrote {args.out}: {len(table)} rows in {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
