"""How well an identified model reproduces a log it was not fitted on: one-step and free-run errors
and the fit %, overall and at each point of the period.

* the one-step prediction of eq. (12) / (14): each output predicted from the measured samples
  before it;
* the free run: the model simulated from the log's input alone, started from the measured
  samples before the first scored sample (its initial conditions), so that no start-up transient
  enters the score;
* the fit %: ``100 (1 - |y - y_hat| / |y - mean y|)`` (2-norms over the scored samples; 100 is a
  perfect reproduction, 0 no better than the mean, negative worse).

Scored are the samples that have a full history, k >= max(na, d + nb).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from .checks import integer
from .ident import ARXModel, PeriodicARXModel, arx_recursion


def fit_percent(y, y_hat):
    """``100 (1 - |y - y_hat| / |y - mean(y)|)``, the fit % of a reproduction ``y_hat`` of ``y``.

    Parameters
    ----------
    y, y_hat : array_like
        The measured and the reproduced signal, one shape, finite (``y`` not constant).

    Returns
    -------
    float
        The fit in %; -inf for a reproduction that is not finite (a diverging free run).

    Raises
    ------
    ValueError
        Shapes that differ, a ``y`` that is not finite or constant.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core.validation import fit_percent
    >>> y = np.array([1.0, -1.0, 1.0, -1.0])
    >>> fit_percent(y, y), fit_percent(y, 0.5 * y), fit_percent(y, np.zeros(4))
    (100.0, 50.0, 0.0)
    """
    y, y_hat = np.asarray(y, dtype=float), np.asarray(y_hat, dtype=float)
    if y.shape != y_hat.shape:
        raise ValueError(f"y, y_hat: shapes differ ({y.shape} and {y_hat.shape})")
    if not np.all(np.isfinite(y)):
        raise ValueError("y: contains NaN or infinite values")
    spread = float(np.linalg.norm(y - y.mean()))
    if spread == 0:
        raise ValueError("y: is constant: a fit % is not defined")
    if not np.all(np.isfinite(y_hat)):
        return -np.inf
    with np.errstate(over="ignore"):                 # a free run that ran away: -inf
        error = float(np.linalg.norm(y - y_hat))
    return float(100.0 * (1.0 - error / spread)) if np.isfinite(error) else -np.inf


def _tables(model):
    if isinstance(model, PeriodicARXModel):
        return model.A, model.B
    if isinstance(model, ARXModel):
        return model.A[None, :], model.B[None, :]
    raise ValueError(f"model: expected an ARXModel or a PeriodicARXModel, got "
                     f"{type(model).__name__}")


def lag(model):
    """Samples of history the model reads: ``max(na, delay + nb)``."""
    _tables(model)
    return max(model.na, model.delay + model.nb)


def free_run(model, u, y, start):
    """The model's free run from ``start`` on: the outputs simulated from the input alone, with
    the measured outputs before ``start`` as the initial conditions (a periodic model's point j
    acting at the samples k with k mod N == j).

    Parameters
    ----------
    model : ARXModel or PeriodicARXModel
        The model.
    u, y : array_like, shape (n,)
        The log (the same signals, deviations or not, the model was fitted on).
    start : int
        The first simulated sample, in 0 .. n.

    Returns
    -------
    numpy.ndarray, shape (n,)
        ``y`` before ``start``, the simulation from ``start`` on.

    Raises
    ------
    ValueError
        ``model`` of another type, ``u`` and ``y`` not of one length, ``start`` out of range.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core import ident
    >>> from ehlib.core.validation import free_run
    >>> m = ident.ARXModel(A=np.array([1.0, -0.5]), B=np.array([1.0]), delay=1)
    >>> u = np.ones(6)
    >>> y = m.simulate(u)
    >>> bool(np.allclose(free_run(m, u, y, start=3), y))    # an exact model: the log itself
    True
    """
    A, B = _tables(model)
    u = np.ascontiguousarray(u, dtype=float)
    y = np.array(y, dtype=float)
    if u.shape != y.shape or u.ndim != 1:
        raise ValueError(f"u, y: expected two 1-D arrays of one length, got {u.shape}, {y.shape}")
    start = integer("start", start, low=0, high=y.size)
    y[start:] = 0.0
    with np.errstate(all="ignore"):
        arx_recursion(np.ascontiguousarray(A), np.ascontiguousarray(B), int(model.delay), u, y,
                      start, y.size)
    return y


@dataclass
class Validation:
    """A model's reproduction of a log (module docstring): the overall figures, in the log's
    output unit and in %, and ``per_point``, a DataFrame indexed by the point with the columns
    ``one_step_rms``, ``free_run_rms``, ``one_step_fit_pct``, ``free_run_fit_pct``."""

    one_step_rms: float
    free_run_rms: float
    one_step_fit_pct: float
    free_run_fit_pct: float
    samples: int
    per_point: pd.DataFrame

    def as_dict(self, per_point=True):
        """The figures as plain data; ``per_point=False`` (the ``--json`` line of ``python -m
        ehlib validate``) gives, instead of every point's figures, the lowest and highest of
        each with its point (``per_point_range``)."""
        def plain(values):
            return [None if not np.isfinite(v) else float(v) for v in values]
        out = {"one_step_rms": self.one_step_rms, "free_run_rms": self.free_run_rms,
               "one_step_fit_pct": self.one_step_fit_pct,
               "free_run_fit_pct": self.free_run_fit_pct, "samples": self.samples}
        if per_point:
            out["per_point"] = {c: plain(self.per_point[c]) for c in self.per_point.columns}
            return out
        ranges = {}
        for c in self.per_point.columns:
            column = self.per_point[c].replace([np.inf, -np.inf], np.nan).dropna()
            ranges[c] = None if column.empty else {
                "lowest": float(column.min()), "at": int(column.idxmin()),
                "highest": float(column.max()), "at_highest": int(column.idxmax())}
        out["per_point_range"] = ranges
        return out


def validate(model, u, y, period=None):
    """One-step and free-run error and fit % of ``model`` on the log ``(u, y)`` (module
    docstring), overall and per point of the period.

    Parameters
    ----------
    model : ARXModel or PeriodicARXModel
        The model.
    u, y : array_like, shape (n,)
        The log, whole periods from point 0, in the signals the model was fitted on
        (deviations about the nominal when it was fitted on deviations).
    period : int, optional
        N for a time-invariant model (a periodic one has its own).

    Returns
    -------
    Validation
        The figures.

    Raises
    ------
    ValueError
        ``model`` of another type, a log that is not whole periods, too short for the model's
        history, or whose output is constant.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core import ident, validation
    >>> true = ident.random_periodic_arx(period=10, na=2, nb=1, delay=1, seed=0)
    >>> u = np.random.default_rng(1).standard_normal(200)
    >>> v = validation.validate(true, u, true.simulate(u))
    >>> round(v.free_run_fit_pct, 6), v.per_point.shape
    (100.0, (10, 4))
    """
    _tables(model)
    N = model.period if isinstance(model, PeriodicARXModel) else integer("period", period,
                                                                          low=1)
    u, y = np.asarray(u, dtype=float), np.asarray(y, dtype=float)
    if u.shape != y.shape or u.ndim != 1 or u.size % N:
        raise ValueError(f"u, y: expected a log of whole periods of {N}, got shapes {u.shape} "
                         f"and {y.shape}")
    start = lag(model)
    if u.size - start < 2 * N:
        raise ValueError(f"u, y: {u.size} samples leave fewer than two periods after the "
                         f"model's {start} samples of history")
    one = model.predict(u, y)
    run = free_run(model, u, y, start)
    k = np.arange(start, u.size)
    rows = []
    for j in range(N):
        at = k[k % N == j]
        rows.append({"one_step_rms": _rms(y[at] - one[at]), "free_run_rms": _rms(y[at] - run[at]),
                     "one_step_fit_pct": _fit_or_nan(y[at], one[at]),
                     "free_run_fit_pct": _fit_or_nan(y[at], run[at])})
    return Validation(one_step_rms=_rms(y[k] - one[k]), free_run_rms=_rms(y[k] - run[k]),
                      one_step_fit_pct=fit_percent(y[k], one[k]),
                      free_run_fit_pct=fit_percent(y[k], run[k]), samples=int(k.size),
                      per_point=pd.DataFrame(rows, index=pd.RangeIndex(N, name="point")))


def _rms(e):
    with np.errstate(all="ignore"):
        value = float(np.sqrt(np.mean(np.square(e))))
    return value if np.isfinite(value) else np.inf


def _fit_or_nan(y, y_hat):
    return fit_percent(y, y_hat) if np.ptp(y) > 0 else np.nan


def sensor_noise_rms(model, u, y, period=None):
    """The RMS of white noise on the measured output that explains ``model``'s one-step
    prediction error on the log ``(u, y)``: with ``y = y_true + v`` and ``A(q) y_true = B(q) u``
    (eq. 9 without an equation error), the one-step error of eq. (12) is ``e = A(q) v``, whose
    variance at point j is ``sigma^2 sum_i a_{j,i}^2`` (``a_{j,0} = 1``), so

        sigma = rms(e) / sqrt(mean_j sum_i a_{j,i}^2).

    The sensor's noise where the model's structure is right; the model's error adds to it.
    ``period``: N for a time-invariant model, as :func:`validate`.

    >>> import numpy as np
    >>> from ehlib.core import ident, validation
    >>> true = ident.random_periodic_arx(period=10, na=2, nb=1, delay=1, seed=0)
    >>> u = np.random.default_rng(1).standard_normal(20000)
    >>> v = 0.1 * np.random.default_rng(2).standard_normal(u.size)
    >>> round(validation.sensor_noise_rms(true, u, true.simulate(u) + v), 2)
    0.1
    """
    A, _ = _tables(model)
    figures = validate(model, u, y, period=period)
    return float(figures.one_step_rms / np.sqrt(np.mean(np.sum(A * A, axis=1))))


#: The share of a log's input variance its output explains beyond the input's own past
#: (:func:`feedback_share`) above which the log is taken as closed loop.
FEEDBACK_SHARE = 0.02


class FeedbackWarning(UserWarning):
    """A log whose input responds to its output: taken in closed loop (:func:`feedback_share`)."""


def feedback_share(u, y, lags=6):
    r"""How much the input ``u`` responds to the output ``y``: the share of the input's variance
    that the outputs ``y(k), .., y(k - lags + 1)`` explain beyond the input's own past
    ``u(k - 1), .., u(k - lags)`` (a test of feedback in the sense of Granger: in an open-loop
    log the input is made without the output, and its past alone predicts it as well as with
    the output; a controller that feeds the measured output back makes it respond to the
    output's noise, which biases least squares).

    Parameters
    ----------
    u, y : array_like, shape (n,)
        Input and output, deviations from their nominal (:mod:`ehlib.core.nominal`).
    lags : int, optional
        The lags of each (6).

    Returns
    -------
    float
        ``1 - RSS(u on its past and y) / RSS(u on its past)``, in [0, 1]; above
        :data:`FEEDBACK_SHARE` the log is closed loop. On the tests' machines open-loop logs
        give at most 0.007 (inputs held over several points included), a log taken with a
        proportional controller running, its whole command as the input, 0.088.

    Raises
    ------
    ValueError
        ``u`` and ``y`` of other lengths or shorter than ``10 lags``, ``lags`` below 1.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core.validation import feedback_share
    >>> rng = np.random.default_rng(0)
    >>> c, v = rng.standard_normal(5000), 0.3 * rng.standard_normal(5000)
    >>> y = np.zeros(5000); u = np.zeros(5000)
    >>> for k in range(1, 5000):
    ...     y[k] = 0.5 * y[k - 1] + u[k - 1] + v[k]
    ...     u[k] = c[k] - 0.8 * y[k]                     # a P controller on the measurement
    >>> feedback_share(u, y) > 0.02, feedback_share(c, y - v + v) > 0.02
    (True, False)
    """
    lags = integer("lags", lags, low=1)
    u, y = np.asarray(u, dtype=float), np.asarray(y, dtype=float)
    if u.ndim != 1 or u.shape != y.shape or u.size < 10 * lags:
        raise ValueError(f"u, y: expected two 1-D arrays of one length, at least {10 * lags}")
    rows = np.arange(lags, u.size)
    target = u[rows]
    own = np.column_stack([np.ones(rows.size)] + [u[rows - i] for i in range(1, lags + 1)])
    both = np.column_stack([own] + [y[rows - i] for i in range(lags)])

    def rss(X):
        beta = np.linalg.lstsq(X, target, rcond=None)[0]
        r = target - X @ beta
        return float(r @ r)

    alone = rss(own)
    if alone == 0.0:
        return 0.0
    return float(max(0.0, 1.0 - rss(both) / alone))
