"""The poles of a linearised rig model, each named by the states it lives in.

For the system description (Section 2): a frozen linearisation of the physics
(:func:`ehlib.rig.inner_loop.linearize`) has eight poles, and which physical mode a pole is (the
pilot stage, the oil column, the position loop, ...) is told by its participation factors
``p_ik = |v_ik w_ki|`` (right eigenvector ``v``, left eigenvector ``w``, each column summing to 1
over the states), not by its frequency: along the cam the oil-column resonance moves, and where
the valve is open against a high load it is overdamped and splits into real poles.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from .. import _libm
from .hydraulics import STATE_NAMES
from .inner_loop import linearize_along, load_pressure_gain

#: The states of each named mode of the rig's linearisation (:data:`ehlib.rig.hydraulics.STATE_NAMES`).
GROUPS = {
    "coil": ("i_n",),
    "pilot stage": ("theta", "dtheta"),
    "spool": ("x_s",),
    "oil column": ("p_A", "p_B", "v"),
    "position loop": ("x",),
}


#: A real pole with at least this share in each chamber pressure is named "common-mode pressure".
COMMON_SHARE = 0.4


def participation(sys, state_names=STATE_NAMES):
    """Poles of a state-space model and their participation factors.

    Returns a DataFrame with one row per real pole and one per complex pair (the member with
    positive imaginary part), sorted by ``|s|``: ``pole`` (complex, rad/s), ``frequency_hz``
    (``|s| / 2 pi``), ``damping`` (``-Re s / |s|``, 1 for a stable real pole, negative for an
    unstable one) and one column per state with its share of the pole (each row sums to 1).
    """
    a = np.asarray(sys.A, dtype=float)
    if a.ndim != 2 or a.shape[0] != a.shape[1] or a.shape[0] != len(state_names):
        raise ValueError(f"sys: expected {len(state_names)} states named by state_names, "
                         f"got A of shape {a.shape}")
    poles, right = np.linalg.eig(a)
    left = np.linalg.inv(right)
    share = _libm.cabs(right * left.T)
    share = share / share.sum(axis=0, keepdims=True)
    rows = []
    for k in np.argsort(_libm.cabs(poles), kind="stable"):
        if poles[k].imag < -1e-9 * max(1.0, _libm.cabs(poles[k])):
            continue                                  # the conjugate of a pair listed once
        s = complex(poles[k])
        size = _libm.cabs(s)
        row = {"pole": s, "frequency_hz": size / (2 * np.pi),
               "damping": -s.real / size if size > 0 else 1.0}
        row.update(dict(zip(state_names, share[:, k])))
        rows.append(row)
    return pd.DataFrame(rows)


def named_poles(sys, groups=None, state_names=STATE_NAMES):
    """:func:`participation` with the name of the group of states each pole lives in most.

    Adds the column ``mode`` (a key of ``groups``, default :data:`GROUPS`, or
    ``"common-mode pressure"`` for a real pole shared about equally by ``p_A`` and ``p_B``,
    :data:`COMMON_SHARE`) and ``oscillatory`` (a complex pair). Example: the oil-column resonance of the rig at rest is the row with
    ``mode == "oil column"`` and ``oscillatory`` true.
    """
    groups = GROUPS if groups is None else groups
    table = participation(sys, state_names)
    weights = pd.DataFrame({name: table[list(states)].sum(axis=1)
                            for name, states in groups.items()})
    table["mode"] = weights.idxmax(axis=1)
    table["oscillatory"] = [abs(s.imag) > 1e-9 * max(1.0, _libm.cabs(s)) for s in table["pole"]]
    if {"p_A", "p_B"} <= set(state_names):
        # a real pole shared equally by the two chamber pressures is their common mode (the
        # sum p_A + p_B), which moves no piston: not the oil column's resonance
        common = (~table["oscillatory"]) & (table["p_A"] >= COMMON_SHARE) & (table["p_B"] >= COMMON_SHARE)
        table.loc[common, "mode"] = "common-mode pressure"
    return table


def mode(sys, name, oscillatory=None, groups=None, state_names=STATE_NAMES):
    """The row of :func:`named_poles` for the slowest pole of mode ``name``, or None.

    ``oscillatory`` True (False) asks for a complex pair (a real pole) only; None takes either.
    """
    table = named_poles(sys, groups, state_names)
    rows = table[table["mode"] == name]
    if oscillatory is not None:
        rows = rows[rows["oscillatory"] == bool(oscillatory)]
    return None if rows.empty else rows.iloc[0]


def pole_table(sys):
    """The named poles of ``sys`` as the system description shows them: one row a mode, the
    pole ``s/2π`` in Hz (a pair as ``re ± im j``), ``|s|/2π`` (Hz) and the damping ratio."""
    rest = named_poles(sys)

    def hz(s):
        re, im = s.real / (2 * np.pi), abs(s.imag) / (2 * np.pi)
        return f"{re:.1f} ± {im:.1f}j" if abs(s.imag) > 0 else f"{re:.1f}"

    return pd.DataFrame({"s/2π (Hz)": [hz(s) for s in rest["pole"]],
                         "|s|/2π (Hz)": rest["frequency_hz"].to_numpy(),
                         "damping ratio": rest["damping"].to_numpy()},
                        index=pd.Index(rest["mode"], name="mode"))


def along_the_cam(record, params, revolution, points, period=200):
    """The rig's small-signal dynamics at ``points`` of revolution ``revolution`` of a run of
    the physics (:func:`ehlib.rig.simulator.simulate`'s ``record``), one row a point ``j``: the piston
    position, the chamber pressures, the load pressure as a share of the supply, the valve's
    flow-gain factor, the position-loop pole, the oil-column mode's frequency and damping (NaN
    where it is overdamped: no oscillatory pair) and the pilot stage's pair."""
    start = revolution * period
    states = record.states[start:start + period]
    p_s = params["supply_pressure"]
    rows = []
    for j, sys in zip(points, linearize_along(record, [start + j for j in points], params)):
        named = named_poles(sys)
        oil = named[(named["mode"] == "oil column") & named["oscillatory"]]
        pilot = named[(named["mode"] == "pilot stage") & named["oscillatory"]].iloc[0]
        loop = named[named["mode"] == "position loop"].iloc[0]
        rows.append({"j": j, "x (mm)": states[j, 7] * 1e3, "p_A (MPa)": states[j, 4] / 1e6,
                     "p_B (MPa)": states[j, 5] / 1e6,
                     "p_L/p_s (%)": 100 * (states[j, 4] - states[j, 5]) / p_s,
                     "flow-gain factor": load_pressure_gain(states[j], params),
                     "position-loop pole (Hz)": loop["pole"].real / (2 * np.pi),
                     "oil-column mode (Hz)": oil["frequency_hz"].iloc[0] if len(oil) else np.nan,
                     "oil-column damping": oil["damping"].iloc[0] if len(oil) else np.nan,
                     "pilot-stage pair (Hz)": pilot["frequency_hz"]})
    return pd.DataFrame(rows).set_index("j")
