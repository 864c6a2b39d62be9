"""Rig parameters: read from ``data/rig_parameters.csv`` (one row a parameter, with unit and source).

Values are returned in SI units; the only unit converted here is the valve's rated flow, which the
file states in L/min as valve catalogues do.
"""
from __future__ import annotations

import csv
import math
import pathlib

DATA_DIR = pathlib.Path(__file__).resolve().parents[1] / "data"
PARAMETER_FILE = DATA_DIR / "rig_parameters.csv"

_TO_SI = {"L/min": 1e-3 / 60.0}


def load_rig_parameters(path=None, **overrides):
    """Return the rig parameters as a dict ``name -> float`` in SI units.

    ``overrides`` replace values by name (SI units, after conversion), e.g.
    ``load_rig_parameters(moving_mass=40.0)``; an unknown name raises ``ValueError``.
    """
    path = pathlib.Path(path) if path is not None else PARAMETER_FILE
    if not path.is_file():
        raise ValueError(f"path: no parameter file at {path}")
    values = {}
    with path.open(newline="") as handle:
        for row in csv.DictReader(handle):
            value = float(row["value"]) * _TO_SI.get(row["unit"], 1.0)
            values[row["name"]] = value
    for name, value in overrides.items():
        if name not in values:
            raise ValueError(f"{name}: not a rig parameter (known: {', '.join(sorted(values))})")
        value = float(value)
        if not math.isfinite(value):
            raise ValueError(f"{name}: must be finite, got {value}")
        values[name] = value
    return values


def parameter_table(path=None):
    """The parameter file as a list of dicts (name, value, unit, source) for display."""
    path = pathlib.Path(path) if path is not None else PARAMETER_FILE
    with path.open(newline="") as handle:
        return list(csv.DictReader(handle))
