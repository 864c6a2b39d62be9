"""Paper-style figures. Notebooks call these; plotting boilerplate stays out of the chapters.

Conventions: SI inside ehlib, micrometres and millimetres only on the axes drawn here. No titles
are baked into the figures (the book's captions carry them).
"""
from __future__ import annotations

import matplotlib as mpl
import numpy as np

UM = 1e6   # metres -> micrometres, at the plotting edge only
MM = 1e3   # metres -> millimetres


def style():
    """The one-line setup at the top of every chapter: figure style and print options."""
    mpl.rcParams.update({
        "figure.figsize": (7.0, 3.6),
        "figure.dpi": 100,
        "savefig.dpi": 100,
        "axes.grid": True,
        "grid.alpha": 0.3,
        "axes.spines.top": False,
        "axes.spines.right": False,
        "font.size": 10,
        "legend.frameon": False,
        "lines.linewidth": 1.4,
    })
    np.set_printoptions(precision=4, suppress=True, linewidth=100)
