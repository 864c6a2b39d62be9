"""The inner H-infinity controllers as built: one stored design per rig variant
(``data/inner_controllers.json``), found by the parameters and weights it was designed for.

What is hardware in the story is data: the rig runs the controller once designed and stored, the
same bits on every machine, and needs python-control only to design one afresh for parameters no
stored design matches (:func:`ehlib.rig.inner_loop.synthesize_hinf_controller`).
"""
from __future__ import annotations

import functools
import json
import pathlib

import numpy as np

from ..files.csv_tables import DATA_DIR
from .params import load_rig_parameters

#: Mixed-sensitivity weights (continuous time, on the plant normalised to unit DC gain):
#: W1 = (s/M1 + wb) / (s + wb*A1) on S (near-integral action, S bandwidth wb, peak M1),
#: W2 = k_lo (s/wu + 1) / (s k_lo/(wu k_hi) + 1) on K S (control effort, rising from k_lo to k_hi),
#: W3 = (s + wt/M3) / (eps*s + wt) on T (roll-off above wt for the unmodelled valve dynamics).
#: ``wb`` is replaced by 2 pi times the rig parameter ``inner_loop_bandwidth`` (data file).
HINF_WEIGHTS = {"wb": 2 * np.pi * 20.0, "M1": 1.5, "A1": 1e-4,
                "k_lo": 0.01, "k_hi": 2.0, "wu": 2 * np.pi * 50.0,
                "wt": 2 * np.pi * 120.0, "M3": 1.5, "eps": 0.1}


#: Parameters the design model does not depend on (noise, pump, integration, input check, the
#: valve's overlap, which the design model sets to 0): left out of the design's cache key, so that
#: a quiet or differently integrated rig reuses the design.
NOT_IN_DESIGN = frozenset({"encoder_resolution", "encoder_noise", "pressure_drift_rms",
                           "pressure_drift_time", "pressure_ripple", "pressure_ripple_frequency",
                           "substeps", "input_limit", "valve_overlap"})


#: The as-built inner controllers, one per rig variant (``scripts/store_inner_controllers.py``).
CONTROLLER_FILE = DATA_DIR / "inner_controllers.json"
CONTROLLER_FORMAT = 1


def design_key(params, weights):
    """The parameters and weights an inner-loop design depends on, as two plain dicts."""
    params = load_rig_parameters() if params is None else params
    if weights is None:
        weights = dict(HINF_WEIGHTS, wb=2 * np.pi * params["inner_loop_bandwidth"])
    design_params = {k: float(v) for k, v in params.items() if k not in NOT_IN_DESIGN}
    return design_params, {k: float(v) for k, v in weights.items()}


@functools.lru_cache(maxsize=1)
def stored_entries(path):
    """The entries of the inner-controller file at ``path`` (none when it is missing)."""
    path = pathlib.Path(path)
    if not path.is_file():
        return ()
    data = json.loads(path.read_text())
    if not isinstance(data, dict) or data.get("format") != CONTROLLER_FORMAT:
        raise ValueError(f"path: {path} is not an inner-controller file of format "
                         f"{CONTROLLER_FORMAT}")
    return tuple(data["controllers"])


def stored_controller(params=None, weights=None, path=None):
    """The stored as-built controller designed for exactly these parameters and ``weights``
    (default :data:`HINF_WEIGHTS` with the rig's ``inner_loop_bandwidth``): ``((A, B, C, D), dt,
    gamma)`` as arrays (B and C one-dimensional, D a float), or ``None`` when
    ``data/inner_controllers.json`` holds none for them. The values are stored to the last bit
    (JSON floats round-trip exactly)."""
    design_params, weights = design_key(params, weights)
    for entry in stored_entries(str(path or CONTROLLER_FILE)):
        if entry["design_parameters"] == design_params and entry["weights"] == weights:
            matrices = (np.array(entry["A"], dtype=float), np.array(entry["B"], dtype=float),
                        np.array(entry["C"], dtype=float), float(entry["D"]))
            return matrices, float(entry["dt"]), float(entry["gamma"])
    return None
