"""The mechanism study of chapter 7 ("When the paper's design works"): what eq. (15) and its
fixed point do on the rig's exact linearisation about the baseline's nominal, per rig variant and
seed, for the degrees m of B and the loops compared (scheduled, averaged over the period, without
Q) under both scheduling readings.

Writes ``data/mechanism.csv`` (one row per rig, seed, m, scheduling and loop: the DC learning
gain, the b ratio, the lifted radius and the fixed point's error on the exact model,
:func:`ehlib.studies.jobs.mechanism_job`).

A thin call of ``python -m ehlib study mechanism`` (:mod:`ehlib.studies.runs`): the jobs run on
the Dask engine, each finished job is kept in ``_build/studies/mechanism``, and the same command
again resumes an interrupted run.

Run: ``python scripts/mechanism_study.py [--rigs ...] [--seeds 200-219] [--workers 2]``
"""
import sys

from ehlib.cli.study import regenerate

if __name__ == "__main__":
    sys.exit(regenerate("mechanism", sys.argv[1:]))
