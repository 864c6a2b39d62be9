r"""Signals in the angle domain: one sample at each of the encoder's N points a revolution.

A periodic machine whose speed changes repeats its cycle in angle, not in time. ehlib's models
and controllers are written in the angle domain: the sample j of a period is the encoder's point
j (the angle :math:`360\,j/N` degrees), whatever the speed. A log sampled in time with the
encoder angle beside it is brought there by :func:`resample_to_points`: the angle is unwrapped
into revolutions (:func:`turns`), and the input and output are interpolated linearly at the
revolutions :math:`r + j/N` of every whole revolution the log covers.
"""
from __future__ import annotations

import numpy as np

from .checks import integer

#: The largest gap between two samples of a time-sampled log, in encoder points, that
#: :func:`resample_to_points` interpolates across.
LARGEST_GAP = 2.0


def turns(angle):
    """The revolutions turned since the first sample, from an angle in degrees that wraps from
    360 back to 0 once a revolution: ``angle / 360`` plus the wraps counted.

    Parameters
    ----------
    angle : array_like, shape (n,)
        The encoder angle of each sample, degrees in [0, 360).

    Returns
    -------
    numpy.ndarray, shape (n,)
        Increasing revolutions (the first sample's angle / 360 at the start).

    Raises
    ------
    ValueError
        An angle that is not finite or outside [0, 360), or one that goes backwards by less
        than half a revolution (a reversal, not a wrap).

    Examples
    --------
    >>> from ehlib.core.angle_domain import turns
    >>> turns([300.0, 350.0, 40.0, 90.0])
    array([0.83333333, 0.97222222, 1.11111111, 1.25      ])
    """
    a = np.asarray(angle, dtype=float)
    if a.ndim != 1 or a.size < 2 or not np.all(np.isfinite(a)) or np.any(a < 0) \
            or np.any(a >= 360):
        raise ValueError("angle: expected finite angles in degrees in [0, 360), one a sample")
    step = np.diff(a) / 360.0
    back = np.flatnonzero((step < 0) & (step > -0.5))
    if back.size:
        k = int(back[0]) + 1
        raise ValueError(f"angle: goes back from {a[k - 1]:g} to {a[k]:g} degrees at sample {k} "
                         f"(a reversal, not a wrap)")
    wraps = np.concatenate([[0], np.cumsum(step < -0.5)])
    return a / 360.0 + wraps


def resample_to_points(angle, u, y, period):
    """``(u, y)`` at the encoder's ``period`` points of every whole revolution a time-sampled log
    covers: linear interpolation in the unwrapped angle (:func:`turns`), from the first point 0
    on to the last point before the next point 0.

    Parameters
    ----------
    angle : array_like, shape (n,)
        The angle of each sample, degrees in [0, 360).
    u, y : array_like, shape (n,)
        The input and output of each sample.
    period : int
        N, the encoder's points a revolution.

    Returns
    -------
    u, y : numpy.ndarray
        Whole periods of N points, the first at point 0.

    Raises
    ------
    ValueError
        Bad angles (:func:`turns`), signals of other lengths, a log covering no whole
        revolution, or samples farther apart than :data:`LARGEST_GAP` points (too coarse to
        interpolate).

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core.angle_domain import resample_to_points
    >>> angle = (np.arange(50) * 27.0) % 360          # 13.3 samples a revolution
    >>> u, y = resample_to_points(angle, np.sin(np.radians(np.arange(50) * 27.0)),
    ...                           np.arange(50.0), period=4)
    >>> u.size, np.round(u[:4], 3)
    (12, array([ 0.   ,  0.975, -0.001, -1.   ]))
    """
    period = integer("period", period, low=1)
    t = turns(angle)
    u, y = np.asarray(u, dtype=float), np.asarray(y, dtype=float)
    if u.shape != t.shape or y.shape != t.shape:
        raise ValueError(f"u, y: expected {t.size} samples each, like the angle")
    gap = float(np.max(np.diff(t))) * period
    if gap > LARGEST_GAP:
        raise ValueError(f"angle: samples up to {gap:.2g} encoder points apart: too coarse for "
                         f"{period} points a revolution (at most {LARGEST_GAP:g})")
    first, last = int(np.ceil(t[0] - 1e-12)), int(np.floor(t[-1] + 1e-12))
    if last - first < 1:
        raise ValueError("angle: the log covers no whole revolution from a point 0 to the next")
    points = first + np.arange((last - first) * period) / period
    return np.interp(points, t, u), np.interp(points, t, y)
