"""Time of the baseline plus two iterations for each design, on one core (prints figures).

The target of the iterations issue: the baseline and two iterations of the headline design in at
most 2 s on one core, after the rig's one-off compilation; and the paper's method with its
structure chosen from data within twice the time of the fixed-order paper design. Each design is timed ``--repeat``
times on different seeds and the median is printed, beside the parts of one run.
Run: ``python benchmarks/iteration_speed.py [--designs learning paper] [--repeat 3]``
"""
import argparse
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")           # one core: no threaded BLAS
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from ehlib.experiments import baseline, designs, procedure  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--designs", nargs="+", default=["learning", "paper-output", "modified-structure"],
                        choices=list(designs.DESIGNS))
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    procedure.reproduce(seed=99, iterations=1)                 # compile the rig and the fits
    for name in args.designs:
        times = []
        for seed in range(args.repeat):
            t0 = time.perf_counter()
            procedure.reproduce(seed=seed, iterations=2, design=name)
            times.append(time.perf_counter() - t0)
        print(f"{name:<20s} baseline + 2 iterations: median {np.median(times):5.2f} s "
              f"(min {min(times):.2f}, max {max(times):.2f}; {args.repeat} seeds, one core)",
              flush=True)
    t0 = time.perf_counter()
    baseline.run_baseline(seed=0, amplitudes_mm=(11.4,))
    print(f"{'  of which the baseline':<42s} {time.perf_counter() - t0:5.2f} s")


if __name__ == "__main__":
    main()
