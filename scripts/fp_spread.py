"""Table 1 under six sets of BLAS kernels: how far rounding moves the book's numbers.

OpenBLAS picks its kernels for the CPU it runs on; ``OPENBLAS_CORETYPE`` forces a set, so one
machine can compute what five others would. For each core type (the machine's own choice,
Prescott, Nehalem, SandyBridge, Haswell, SkylakeX) and each of the paper's design, the paper's
method with its structure chosen from data and the headline design, a fresh process with one
BLAS thread runs the baseline and two iterations on seeds 0-4 and records Table 1
(:func:`ehlib.studies.jobs.fp_job`). Writes ``data/fp_spread.csv`` (one row per core type, design,
seed and stage); the reproduction notes show the spread of every number over the core types.

A thin call of ``python -m ehlib study fp-spread`` (:mod:`ehlib.studies.runs`): the jobs run on the
Dask engine, each finished job is kept in ``_build/studies/fp-spread``, and the same command again
resumes. A core type the CPU cannot run (SkylakeX needs AVX-512) fails its jobs with an illegal
instruction, and no file is written: leave it out with ``--core-types``.

Run: ``python scripts/fp_spread.py [--core-types own,Prescott,Nehalem,SandyBridge,Haswell]
[--seeds 0-4]``
"""
import sys

from ehlib.cli.study import regenerate

if __name__ == "__main__":
    sys.exit(regenerate("fp-spread", sys.argv[1:]))
