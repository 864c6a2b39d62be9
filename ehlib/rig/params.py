"""Rig parameters: read from ``data/rig_parameters.csv`` (one row a parameter, with unit and source).

Values are returned in SI units; the only unit converted here is the valve's rated flow, which the
file states in L/min as valve catalogues do.

Rig variants (``data/rig_variants.csv``) are named, documented sets of overrides over that file:
the simulated rig is one calibration of hardware we cannot see, and the variants bracket it with
other credible builds (``as-built`` is the file itself). Each override row carries its physical
reason; one row named ``description`` per variant says in a line what the variant is.
"""
from __future__ import annotations

import math
import pathlib

from ..files.csv_tables import DATA_DIR, read_rows

PARAMETER_FILE = DATA_DIR / "rig_parameters.csv"
VARIANT_FILE = DATA_DIR / "rig_variants.csv"
DEFAULT_VARIANT = "as-built"

_TO_SI = {"L/min": 1e-3 / 60.0}


def _set(values, name, value):
    if name not in values:
        raise ValueError(f"{name}: not a rig parameter (known: {', '.join(sorted(values))})")
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{name}: must be finite, got {value}")
    values[name] = value


def load_rig_parameters(path=None, variant=None, **overrides):
    """Return the rig parameters as a dict ``name -> float`` in SI units.

    ``variant`` names a rig variant of ``data/rig_variants.csv`` (see :func:`rig_variants`); its
    overrides are applied first (``None`` or ``"as-built"``: none). ``overrides`` then replace
    values by name (SI units, after conversion), e.g. ``load_rig_parameters(moving_mass=40.0)``;
    an unknown name raises ``ValueError``, as does an unknown variant (the message lists the
    known ones).
    """
    path = pathlib.Path(path) if path is not None else PARAMETER_FILE
    if not path.is_file():
        raise ValueError(f"path: no parameter file at {path}")
    rows = read_rows(path)
    values = {row["name"]: float(row["value"]) * _TO_SI.get(row["unit"], 1.0) for row in rows}
    if variant is not None:
        units = {row["name"]: row["unit"] for row in rows}
        for name, value in variant_overrides(variant, units=units).items():
            _set(values, name, value)
    for name, value in overrides.items():
        _set(values, name, value)
    return values


def parameter_table(path=None):
    """The parameter file as a list of dicts (name, value, unit, source) for display."""
    path = pathlib.Path(path) if path is not None else PARAMETER_FILE
    return read_rows(path)


def variant_table(path=None):
    """The variant file as a list of dicts (variant, name, value, unit, reason) for display."""
    path = pathlib.Path(path) if path is not None else VARIANT_FILE
    if not path.is_file():
        raise ValueError(f"path: no variant file at {path}")
    return read_rows(path)


def rig_variants(path=None):
    """The rig variants, ``name -> one-line description``, in the order of the file."""
    out = {}
    for row in variant_table(path):
        out.setdefault(row["variant"], "")
        if row["name"] == "description":
            out[row["variant"]] = row["reason"]
    return out


def _unknown(variant, known):
    return ValueError(f"variant: unknown rig variant {variant!r} (known: {', '.join(known)})")


def variant_overrides(variant, path=None, units=None):
    """The overrides of a rig variant, ``parameter -> value`` in SI units (``{}`` for as-built).

    ``units`` (``parameter -> unit`` of the parameter file, default read from it) checks that each
    override is stated in the unit of the parameter it replaces, and that every override gives a
    reason: a variant is a documented build, not a tuning.
    """
    rows = variant_table(path)
    known = list(dict.fromkeys(row["variant"] for row in rows))
    if not isinstance(variant, str) or variant not in known:
        raise _unknown(variant, known)
    if units is None:
        units = {row["name"]: row["unit"] for row in parameter_table()}
    out = {}
    for row in rows:
        if row["variant"] != variant or row["name"] == "description":
            continue
        name = row["name"]
        if name not in units:
            raise ValueError(f"variant: {variant} overrides {name}, not a rig parameter")
        if row["unit"] != units[name]:
            raise ValueError(f"variant: {variant} states {name} in {row['unit']!r}, the parameter "
                             f"file in {units[name]!r}")
        if not row["reason"].strip():
            raise ValueError(f"variant: {variant} overrides {name} without a reason")
        out[name] = float(row["value"]) * _TO_SI.get(row["unit"], 1.0)
    return out


def resolve_parameters(params=None, variant=None):
    """One parameter dict from either an explicit ``params`` dict or a ``variant`` name.

    Both ``None``: the as-built parameters. Both given: ``ValueError`` (which one would win is not
    obvious; pass ``load_rig_parameters(variant=..., **overrides)`` as ``params`` instead).
    """
    if params is not None and variant is not None:
        raise ValueError("params, variant: give one of them, not both (for a variant with changes "
                         "pass params=load_rig_parameters(variant=NAME, **overrides))")
    if params is not None:
        return dict(params)
    return load_rig_parameters(variant=variant)
