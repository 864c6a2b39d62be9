"""The nominal trajectories of a periodic machine (eqs. 6-7), estimated from a raw log.

The models of eqs. (8)-(13) hold for *deviations* about the nominal input and output, the
trajectories the machine repeats every period (``delta_in = in - in_nom``, ``delta_x = x -
x_nom``). A machine with a repeating load repeats an output even with no excitation, so the
nominal must be taken out of a raw log before a model is fitted to it. Estimated here as the
periodic mean: the input and output at each point of the period averaged over the log's periods,
with the standard error of each mean (the spread over the periods over their square root). Its
file (:mod:`ehlib.files.nominal_files`) is a CSV table ``point,input,output,input_se,output_se``,
one row a point (``python -m ehlib nominal`` writes one).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .checks import integer

@dataclass
class Nominal:
    """The nominal input and output at each point of the period, with their standard errors.

    Parameters
    ----------
    input, output : numpy.ndarray, shape (N,)
        The nominal input and output (the log's units).
    input_se, output_se : numpy.ndarray, shape (N,)
        Standard error of each point's mean (zero where the nominal is given, not estimated).
    periods : int
        The periods the mean was taken over (1 for a nominal given, not estimated).

    Attributes
    ----------
    period : int
        N, the points of the period.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core.nominal import Nominal
    >>> n = Nominal.zero(4)
    >>> n.period, n.periods, float(n.output.sum())
    (4, 1, 0.0)
    """

    input: np.ndarray
    output: np.ndarray
    input_se: np.ndarray
    output_se: np.ndarray
    periods: int

    def __post_init__(self):
        self.periods = integer("periods", self.periods, low=1)
        shape = np.shape(self.input)
        if len(shape) != 1 or shape[0] < 1:
            raise ValueError(f"input: expected one value a point, a 1-D array, got shape {shape}")
        for name in ("input", "output", "input_se", "output_se"):
            value = np.asarray(getattr(self, name), dtype=float)
            if value.shape != shape or not np.all(np.isfinite(value)):
                raise ValueError(f"{name}: expected {shape[0]} finite values, got shape "
                                 f"{value.shape}")
            setattr(self, name, value)

    @property
    def period(self):
        return self.input.size

    @classmethod
    def zero(cls, period):
        """No nominal: zero input and output (for logs that are deviations already)."""
        z = np.zeros(integer("period", period, low=1))
        return cls(input=z, output=z.copy(), input_se=z.copy(), output_se=z.copy(), periods=1)

    def deviations(self, u, y):
        """``(u - in_nom, y - x_nom)`` of a log of whole periods that starts at point 0."""
        u, y = np.asarray(u, dtype=float), np.asarray(y, dtype=float)
        if u.shape != y.shape or u.ndim != 1 or u.size % self.period:
            raise ValueError(f"u, y: expected two logs of whole periods of {self.period}, got "
                             f"shapes {u.shape} and {y.shape}")
        reps = u.size // self.period
        return u - np.tile(self.input, reps), y - np.tile(self.output, reps)


def periodic_mean(u, y, period):
    """The nominal of a raw log: its periodic mean and the standard error of each point's mean.

    The log covers whole periods from point 0 (:func:`ehlib.files.logs.read_log`); the mean at the
    point j is over the samples j, j + N, j + 2N, ...; its standard error is the standard
    deviation of those samples (``ddof=1``) over the square root of their number.

    Parameters
    ----------
    u, y : array_like, shape (n,)
        The raw input and output, n a multiple of ``period``.
    period : int
        N, >= 1.

    Returns
    -------
    Nominal
        The nominal input and output, their standard errors and the periods averaged.

    Raises
    ------
    ValueError
        ``period`` not a positive integer, the data not two 1-D finite arrays of equal length
        of at least two whole periods.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core.nominal import periodic_mean
    >>> u = np.array([1.0, 2.0, 3.0, 4.0])            # two periods of two points
    >>> n = periodic_mean(u, 10 * u, period=2)
    >>> n.input, n.output, n.periods
    (array([2., 3.]), array([20., 30.]), 2)
    >>> n.input_se                                    # (std over the periods) / sqrt(2)
    array([1., 1.])
    """
    period = integer("period", period, low=1)
    u, y = np.asarray(u, dtype=float), np.asarray(y, dtype=float)
    if u.ndim != 1 or u.shape != y.shape:
        raise ValueError(f"u, y: expected two 1-D arrays of one length, got {u.shape}, {y.shape}")
    if not (np.all(np.isfinite(u)) and np.all(np.isfinite(y))):
        raise ValueError("u, y: contain NaN or infinite values")
    if u.size % period or u.size < 2 * period:
        raise ValueError(f"u, y: {u.size} samples are not two or more whole periods of {period}")
    periods = u.size // period
    U, Y = u.reshape(periods, period), y.reshape(periods, period)
    root = np.sqrt(periods)
    return Nominal(input=U.mean(axis=0), output=Y.mean(axis=0),
                   input_se=U.std(axis=0, ddof=1) / root, output_se=Y.std(axis=0, ddof=1) / root,
                   periods=periods)


def noise_rms(nominal):
    """The RMS over one period of the output's spread from period to period about a nominal
    estimated from a log: ``sqrt(mean_j sigma_j^2)`` with ``sigma_j = output_se[j] sqrt(P)``
    (:func:`periodic_mean`'s standard error times the square root of its P periods: each
    point's standard deviation over the periods). With the log taken under the nominal input
    alone it is the sensor's noise and the machine's own variation; with an excitation in the
    log, an upper bound on them. None for a nominal given, not estimated (``periods`` 1).

    >>> import numpy as np
    >>> from ehlib.core.nominal import noise_rms, periodic_mean
    >>> y = np.tile([1.0, 2.0], 50) + 0.1 * np.tile([1.0, 1.0, -1.0, -1.0], 25)
    >>> round(noise_rms(periodic_mean(0 * y, y, 2)), 3)      # +-0.1 every other period
    0.101
    """
    if not isinstance(nominal, Nominal):
        raise ValueError(f"nominal: expected a Nominal, got {type(nominal).__name__}")
    if nominal.periods == 1:
        return None
    se = np.asarray(nominal.output_se, dtype=float)
    return float(np.sqrt(np.mean(se * se) * nominal.periods))
