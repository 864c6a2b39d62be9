"""The map of the paper's fixed-order design (:func:`ehlib.studies.jobs.map_job`): writes
``data/order_map.csv``.

Order (2, 4, 8, 18) x identification revolutions (100, 400) x excitation (100, 300, 600 µm) x
scheduling of eq. (15) (output, input) x the rig's noise (as built, none), three seeds a cell,
a baseline and two iterations each. Chapter 8 reads the file; a test reruns one cell against it.

A thin call of ``python -m ehlib study order-map`` (:mod:`ehlib.studies.runs`): the jobs run on the
Dask engine (this machine's cores, or ``--scheduler tcp://HOST:PORT``), each finished job is kept
in ``_build/studies/order-map``, and the same command again resumes an interrupted run.

Run: ``python scripts/order_map.py [--orders 2,4,8,18] [--seeds 0-2] [--workers 2]``
"""
import sys

from ehlib.cli.study import regenerate

if __name__ == "__main__":
    sys.exit(regenerate("order-map", sys.argv[1:]))
