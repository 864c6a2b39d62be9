"""The seed study of chapter 8: the paper's design and the headline design over seeds, and the
headline design's ablations, each a baseline and two iterations on the as-built rig.

``scripts/seed_study.py`` runs it on both cores and writes ``data/seed_study.csv``; the chapter
reads that file, and a test reruns one of its cells against it. One row per (design, seed, stage),
the columns of :meth:`ehlib.procedure.Reproduction.table1` with ``design, seed`` in front.
"""
from __future__ import annotations

from .procedure import reproduce_many

#: The seeds of the comparison of the paper's design with the headline design.
SEEDS = tuple(range(8))
#: The compared designs.
DESIGNS = ("paper", "learning")
#: The seeds of the ablations (a subset of :data:`SEEDS`; the headline design's rows are shared).
ABLATION_SEEDS = tuple(range(4))
#: The ablations of the headline design, with the label the chapter gives them.
ABLATIONS = {"learning": "learning, periodic", "learning-fixed": "learning, periodic, held fixed",
             "learning-lti": "learning, time-invariant", "learning-averaged": "learning, averaged",
             "low-order-rc": "repetitive, periodic", "rc-lti": "repetitive, time-invariant",
             "rc-averaged": "repetitive, averaged"}
ITERATIONS = 2


def jobs():
    """The ``(label, kwargs)`` jobs of :func:`ehlib.procedure.reproduce_many`, in file order."""
    cells = [(d, s) for d in DESIGNS for s in SEEDS]
    cells += [(d, s) for d in ABLATIONS if d not in DESIGNS for s in ABLATION_SEEDS]
    return [({"design": d, "seed": s}, {"seed": s, "iterations": ITERATIONS, "design": d})
            for d, s in cells]


def seed_study(processes=None, cells=None):
    """The study as a DataFrame (all of :func:`jobs`, or those whose ``(design, seed)`` are in
    ``cells``); every job carries its own seed, so it does not depend on ``processes``."""
    selected = [j for j in jobs() if cells is None or (j[0]["design"], j[0]["seed"]) in cells]
    if not selected:
        raise ValueError(f"cells: none of {cells!r} is a cell of the study")
    return reproduce_many(selected, processes=processes)
