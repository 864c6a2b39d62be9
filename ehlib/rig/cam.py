r"""The reference cam profile (paper Section 3, Figure 2).

The paper does not publish its profile; it gives N = 200 points a revolution at 2 kHz (600 rpm),
peak lifts of 9.6, 10.5 and 11.4 mm, and the nose near j = 80 where acceleration is greatest. Ours
is a base circle (dwell at zero lift) and one lobe shaped by the :math:`\sin^4` law

.. math::

    r(j) = h \sin^4\!\left( \pi\, (j - j_0) / W \right), \quad j_0 \le j < j_0 + W, \qquad
    r(j) = 0 \text{ elsewhere},

a rise and a fall that join at the nose without dwell. The law is smooth to the third derivative
at the base circle (no jerk step), and its acceleration :math:`-4 h\, (\pi/W)^2` at the nose is
the largest in magnitude on the profile, as in the paper. Defaults: W = 120 points (60 ms),
:math:`j_0 = 20`, so the nose is at j = 80. Indices j run 0 .. N-1 here (the paper counts 1 .. N).
"""
from __future__ import annotations

import numpy as np

from .. import _libm
from ..files.csv_tables import DATA_DIR, read_table

N_DEFAULT = 200
AMPLITUDES_MM = (9.6, 10.5, 11.4)   # the paper's three profiles (Section 3)
CAM_FILE = DATA_DIR / "cam_profile.csv"
#: The cam's nose, j (0-based; the paper's j = 80 counts from 1 at the same place): the peak
#: lift and the greatest deceleration.
NOSE = 80
#: The points of the period within this distance of the nose count as "near the nose": 10
#: points either way (5 ms at 2 kHz), where the lift is still within 87% of its peak; the paper
#: says "near the peak amplitude ... (i.e. j = 80)".
NEAR_NOSE = 10


def near_nose(half_width=NEAR_NOSE, N=N_DEFAULT):
    """The points within ``half_width`` of :data:`NOSE`, as a slice of one period."""
    if isinstance(half_width, bool) or int(half_width) != half_width or \
            not 0 <= half_width < min(NOSE, N - NOSE):
        raise ValueError(f"half_width: expected an integer in 0..{min(NOSE, N - NOSE) - 1}, got "
                         f"{half_width!r}")
    return slice(NOSE - int(half_width), NOSE + int(half_width) + 1)


def distance_to_nose(j, N=N_DEFAULT):
    """Points from :data:`NOSE` to the point(s) ``j`` of the period, either way round it.

    >>> from ehlib.rig import cam
    >>> cam.distance_to_nose(92), cam.distance_to_nose(199)
    (12, 81)
    """
    j = np.asarray(j)
    out = np.minimum((j - NOSE) % N, (NOSE - j) % N)
    return int(out) if out.ndim == 0 else out


def reference(peak=11.4e-3, N=N_DEFAULT, width=120, nose=NOSE):
    """Cam lift r(j), j = 0..N-1, in metres, with peak ``peak`` (m) at index ``nose``."""
    if int(N) != N or N < 4:
        raise ValueError(f"N: must be an integer >= 4, got {N}")
    if not (0 < width <= N) or int(width) != width:
        raise ValueError(f"width: must be an integer in 1..N, got {width}")
    if not np.isfinite(peak) or peak < 0:
        raise ValueError(f"peak: must be a finite lift >= 0 in metres, got {peak}")
    if peak > 0.05:
        raise ValueError(f"peak: {peak} m is beyond the rig's stroke; lifts are in metres")
    j = np.arange(int(N))
    phase = (j - (nose - width / 2)) % N          # 0 at the start of the rise, wraps around
    lobe = phase < width
    r = np.zeros(int(N))
    r[lobe] = peak * _libm.ipow(_libm.sin(np.pi * phase[lobe] / width), 4)
    return r


def derivatives(r, sample_time=0.5e-3):
    """Velocity and acceleration of a periodic profile by central differences (m/s, m/s²)."""
    r = np.asarray(r, float)
    v = (np.roll(r, -1) - np.roll(r, 1)) / (2 * sample_time)
    a = (np.roll(r, -1) - 2 * r + np.roll(r, 1)) / (sample_time * sample_time)
    return v, a


def load_profile(path=None):
    """The unit-peak profile saved in ``data/cam_profile.csv`` (column ``lift``, peak 1)."""
    path = CAM_FILE if path is None else path
    return read_table(path, required=("j", "lift"))["lift"]


def save_profile(path=None, N=N_DEFAULT):
    """Write the unit-peak profile (index, lift) to ``data/cam_profile.csv``."""
    path = CAM_FILE if path is None else path
    r = reference(1.0e-3, N) / 1.0e-3
    np.savetxt(path, np.column_stack([np.arange(N), r]), delimiter=",", header="j,lift",
               comments="", fmt=["%d", "%.12f"])
