"""The open-choices study of chapter 7 ("When the paper's design works"): the paper's design as
written with one choice the paper leaves open changed at a time, on every rig variant under both
readings of its scheduling, baseline + 2 iterations each.

Writes ``data/open_choices.csv`` (one row per cell and stage: ``seeds, choice, scheduling, rig,
seed, settings``, then the columns of :func:`ehlib.studies.jobs.study_rows`): every choice on the
five screening seeds (set ``screen``), the choices the book quotes on the ledger's twenty (set
``judge``); ``settings`` is the ``--set`` list that reproduces a row with ``python -m ehlib
reproduce``. The claims ledger reads the judged rows; a test reruns one cell.

A thin call of ``python -m ehlib study open-choices`` (:mod:`ehlib.studies.runs`): the jobs run on
the Dask engine (this machine's cores, or ``--scheduler tcp://HOST:PORT``), each finished job is
kept in ``_build/studies/open-choices``, and the same command again resumes an interrupted run
(about 2850 jobs: some 95 minutes on two cores).

Run: ``python scripts/open_choices.py [--choices ...] [--rigs ...] [--seeds 0-4] [--workers 2]``
"""
import sys

from ehlib.cli.study import regenerate

if __name__ == "__main__":
    sys.exit(regenerate("open-choices", sys.argv[1:]))
