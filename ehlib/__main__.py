"""Command line: ``python -m ehlib baseline --out DIR [--seed S]``.

``baseline`` runs the Section 3 experiment (LTI identification about zero, repetitive control and
feedforward on the three cam profiles) and writes ``DIR/baseline.csv`` with the columns
``amplitude_mm,max_error_um,rms_error_um``.
"""
from __future__ import annotations

import argparse
import pathlib
import sys
import time


def _baseline(args):
    from .procedure import run_baseline

    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    print(f"baseline: identifying and tracking on the rig (seed {args.seed}) ...", flush=True)
    result = run_baseline(seed=args.seed)
    table = result.table()[["amplitude_mm", "max_error_um", "rms_error_um"]].round(2)
    path = out / "baseline.csv"
    table.to_csv(path, index=False)
    print(table.to_string(index=False))
    print(f"wrote {path} in {time.perf_counter() - t0:.1f} s")
    return 0


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m ehlib", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    base = sub.add_parser("baseline", help="the time-invariant baseline of Section 3")
    base.add_argument("--out", required=True, help="folder for baseline.csv")
    base.add_argument("--seed", type=int, default=0, help="seed of the rig's noise and excitation")
    base.set_defaults(func=_baseline)
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
