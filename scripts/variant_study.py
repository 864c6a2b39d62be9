"""The study of the rig-variants chapter: each variant x design x seed, baseline + 2 iterations.

Writes ``data/variant_study.csv`` (one row per cell and stage: ``variant, design, seed``, then the
columns of :func:`ehlib.studies.jobs.study_rows`, Table 1 and the models' held-out prediction errors).
The chapter reads it; a test reruns one cell and checks it against the file.

A thin call of ``python -m ehlib study variants`` (:mod:`ehlib.studies.runs`): the jobs run on the
Dask engine (this machine's cores, or ``--scheduler tcp://HOST:PORT``), each finished job is kept
in ``_build/studies/variants``, and the same command again resumes an interrupted run.

Run: ``python scripts/variant_study.py [--seeds 0-4] [--rigs ...] [--designs ...] [--workers 2]``
"""
import sys

from ehlib.cli.study import regenerate

if __name__ == "__main__":
    sys.exit(regenerate("variants", sys.argv[1:]))
