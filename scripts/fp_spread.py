"""Table 1 under six sets of BLAS kernels: how far rounding moves the book's numbers.

OpenBLAS picks its kernels for the CPU it runs on; ``OPENBLAS_CORETYPE`` forces a set, so one
machine can compute what five others would. For each core type (the machine's own choice,
Prescott, Nehalem, SandyBridge, Haswell, SkylakeX) a fresh process runs the baseline and two
iterations of the paper's design, of the paper's method with its structure chosen from data
(whose choice is recorded too) and of the headline design on seeds 0-4 and records Table 1.
Writes ``data/fp_spread.csv`` (one row per core type, design, seed and stage); the reproduction
notes show the spread of every number over the core types. Two processes at a time, one BLAS
thread each. A core type the CPU cannot run (SkylakeX needs AVX-512) is reported and left out.

Run: ``python scripts/fp_spread.py [--seeds 0 1 2 3 4] [--processes 2]``
"""
import argparse
import concurrent.futures
import io
import os
import subprocess
import sys
import time

import pandas as pd

from ehlib.params import DATA_DIR

CORE_TYPES = ("", "Prescott", "Nehalem", "SandyBridge", "Haswell", "SkylakeX")
DESIGNS = ("paper", "paper-selected", "learning")
COLUMNS = ["stage", "max_error_um", "rms_error_um", "nonrepeatable_rms_um", "candidate_max_um",
           "candidate_rms_um", "accepted", "verdict", "slack_se", "margin_um", "order", "scheduling"]


def worker(seeds):
    """In the child: Table 1 of every (design, seed), as CSV on stdout."""
    from ehlib.procedure import labelled, reproduce

    tables = [labelled(reproduce(seed=s, iterations=2, design=d).table1()[COLUMNS],
                       {"design": d, "seed": s}) for d in DESIGNS for s in seeds]
    pd.concat(tables, ignore_index=True).to_csv(sys.stdout, index=False)


def run(core, seeds):
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
    env.pop("OPENBLAS_CORETYPE", None)
    if core:
        env["OPENBLAS_CORETYPE"] = core
    done = subprocess.run([sys.executable, __file__, "--worker", "--seeds", *map(str, seeds)], env=env,
                          capture_output=True, text=True)
    if done.returncode:
        print(f"core type {core or 'own'}: failed ({done.stderr.strip().splitlines()[-1:]})")
        return None
    table = pd.read_csv(io.StringIO(done.stdout))
    table.insert(0, "core_type", core or "own")
    return table


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    parser.add_argument("--processes", type=int, default=2)
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--out", default=str(DATA_DIR / "fp_spread.csv"))
    args = parser.parse_args()
    if args.worker:
        return worker(args.seeds)
    t0 = time.perf_counter()
    with concurrent.futures.ThreadPoolExecutor(args.processes) as pool:
        tables = list(pool.map(lambda c: run(c, args.seeds), CORE_TYPES))
    table = pd.concat([t for t in tables if t is not None], ignore_index=True)
    table.round(4).to_csv(args.out, index=False)
    print(f"wrote {args.out}: {len(table)} rows, {table.core_type.nunique()} core types, "
          f"in {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
