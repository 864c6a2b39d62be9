"""The seed study and the baseline study (:mod:`ehlib.studies.jobs`): writes ``data/baseline_study.csv``
and ``data/seed_study.csv``.

Every design and ablation of :data:`ehlib.studies.kinds.STUDY_DESIGNS` on the seeds
:data:`ehlib.studies.kinds.SEEDS`, each a baseline and two iterations; and the baseline of Section 3 on
the three profiles for every rig variant on the same seeds. The chapters and the claims ledger
read the files; tests rerun a cell of each against them.

A thin call of ``python -m ehlib study baseline`` and ``python -m ehlib study seeds``
(:mod:`ehlib.studies.runs`): the jobs run on the Dask engine (this machine's cores, or
``--scheduler tcp://HOST:PORT``), each finished job is kept in ``_build/studies/<kind>``, and the
same command again resumes an interrupted run. The options are passed on to both (those both
have: ``--seeds``, ``--workers``, ``--scheduler``, ``--quiet``).

Run: ``python scripts/seed_study.py [--workers 2] [--scheduler tcp://HOST:PORT]``
"""
import sys

from ehlib.cli.study import regenerate


def main(argv):
    for kind in ("baseline", "seeds"):
        status = regenerate(kind, argv)
        if status:
            return status
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
