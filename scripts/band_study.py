"""The band study of chapter 8 (:func:`ehlib.studies.jobs.band_job`): writes ``data/band_study.csv``.

The headline design with each learning band of ``studies.BAND_HARMONICS`` on seeds 0-9 (the
seeds the band is chosen on, ``set = "choice"``), and with the band the design holds on fresh
seeds 1000-1009 that no choice used (``set = "fresh"``); each a baseline and two iterations.

A thin call of ``python -m ehlib study band`` (:mod:`ehlib.studies.runs`): the jobs run on the Dask
engine (this machine's cores, or ``--scheduler tcp://HOST:PORT``), each finished job is kept in
``_build/studies/band``, and the same command again resumes an interrupted run.

Run: ``python scripts/band_study.py [--bands 9,12,none] [--seeds 0-9] [--fresh-seeds 1000-1009]``
"""
import sys

from ehlib.cli.study import regenerate

if __name__ == "__main__":
    sys.exit(regenerate("band", sys.argv[1:]))
