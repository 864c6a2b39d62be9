r"""Identification that sensor noise does not bias: the periodic ARX model of eq. (13) by
instrumental variables (``python -m ehlib fit --method iv``).

Least squares (eq. 13) is unbiased only for *equation* noise, :math:`A_j y = B_j u + e`. A sensor
adds its noise to the output, :math:`y = x + n`, so the regressors :math:`-y(k-i)` carry noise
that is correlated with the equation error :math:`A_j n`: least squares is biased (towards
faster, smaller poles), and the bias does not fall with more data. Instrumental variables
replace the measured past outputs in the normal equations by a signal made from the input
alone, the model's own free run :math:`\hat x` (no noise in it):

.. math::

    z(k) &= [-\hat x(k-1), \dots, -\hat x(k-n_a),\; u(k-d), \dots, u(k-d-n_b)], \\
    \theta_j &= \Big(\sum_{k \bmod N = j} z(k)\, \varphi^T(k-1)\Big)^{-1}
               \sum_{k \bmod N = j} z(k)\, y(k),

the regressors :math:`\varphi` of eq. (9) unchanged. Since :math:`z` depends on the input only,
:math:`\sum z\, (A_j n)` averages to zero and the estimate is consistent for white (or coloured)
sensor noise uncorrelated with the input. The instruments come from a first model, least
squares of eq. (13), and are made again from each new model (``iterations`` times: the
"bootstrap" IV of Söderström and Stoica, 1989, written point by point for a periodic model).
With a ``window`` the equations of the points j - w .. j + w are pooled, as in
:func:`ehlib.core.ident.fit_periodic_arx`.
"""
from __future__ import annotations

import warnings

import numpy as np

from .checks import integer
from .ident import (PeriodicARXModel, PoorExcitationWarning, _check_orders, _check_pair,
                    fit_periodic_arx, predict_free_run, regressors)

#: Times the instruments are made again from the latest model.
ITERATIONS = 3
#: A first model whose free run grows beyond this many times the output's spread gives no
#: instruments (a model unstable over the period): delayed inputs stand in for them.
RUNAWAY = 1e3


def iv_solve(phi, z, target, use, period, window=0):
    r"""Per point j: :math:`\theta_j` from :math:`\sum z \varphi^T \theta_j = \sum z y` over the
    samples ``use`` of that point (and of its neighbours j - w .. j + w with a ``window``).

    Parameters
    ----------
    phi, z : numpy.ndarray, shape (n, p)
        The regressors of eq. (9) and the instruments, one row a sample.
    target : numpy.ndarray, shape (n,)
        The measured output.
    use : numpy.ndarray of bool, shape (n,)
        The samples whose equations count.
    period : int
        The period N, points a period.
    window : int, optional
        Half-width of the pooled points (0).

    Returns
    -------
    theta : numpy.ndarray, shape (N, p)
        The parameters of each point, ``[A_1 .. A_na, B_0 .. B_nb]``.
    condition : numpy.ndarray, shape (N,)
        The condition number of each point's matrix :math:`\sum z \varphi^T`.

    Raises
    ------
    ValueError
        Shapes that do not agree, or a point with fewer equations than parameters.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core.instrumental import iv_solve
    >>> phi = np.array([[1.0], [2.0], [3.0], [4.0]])
    >>> theta, cond = iv_solve(phi, phi, 2 * phi[:, 0], np.ones(4, bool), period=2)
    >>> theta.ravel(), cond
    (array([2., 2.]), array([1., 1.]))
    """
    period = integer("period", period, low=1)
    n, p = phi.shape
    if z.shape != phi.shape or target.shape != (n,) or use.shape != (n,) or n % period:
        raise ValueError(f"phi, z: expected ({n}, {p}) regressors and instruments, {n} outputs "
                         f"and a mask of {n}, whole periods of {period}")
    cycles = n // period
    mask = use.astype(float)[:, None]
    zphi = np.einsum("kp,kq->kpq", z * mask, phi).reshape(cycles, period, p, p).sum(axis=0)
    zy = (z * mask * target[:, None]).reshape(cycles, period, p).sum(axis=0)
    counts = use.reshape(cycles, period).sum(axis=0)
    if window:
        shifts = range(-window, window + 1)
        zphi = sum(np.roll(zphi, -s, axis=0) for s in shifts)
        zy = sum(np.roll(zy, -s, axis=0) for s in shifts)
        counts = sum(np.roll(counts, -s) for s in shifts)
    if counts.min() < p:
        raise ValueError(f"phi: as few as {counts.min()} equations per point for {p} parameters")
    with np.errstate(divide="ignore", invalid="ignore"):
        condition = np.linalg.cond(zphi)
    try:
        theta = np.linalg.solve(zphi, zy[..., None])[..., 0]
    except np.linalg.LinAlgError:
        theta = np.array([np.linalg.lstsq(m, v, rcond=None)[0] for m, v in zip(zphi, zy)])
    return theta, condition


def _instruments(model, u, y, na, nb, delay, first):
    """The instruments of the module docstring from ``model``'s free run on ``u``; when that run
    runs away (a model unstable over the period), delayed inputs for the first model, None for a
    later one (the iteration stops at the model before)."""
    with np.errstate(all="ignore"):
        x_hat = predict_free_run(model.A, model.B, model.delay, u)
    spread = max(float(np.ptp(y)), 1e-300)
    if np.all(np.isfinite(x_hat)) and np.max(np.abs(x_hat)) <= RUNAWAY * spread:
        z, _ = regressors(u, x_hat, na, nb, delay)
        return z
    if not first:
        return None
    z, _ = regressors(u, y, na, nb, delay)          # u(k - d - nb - i) for -y(k - i)
    for i in range(1, na + 1):
        shift = delay + nb + i
        z[:, i - 1] = 0.0
        z[shift:, i - 1] = u[:u.size - shift]
    return z


def fit_periodic_iv(u, y, period, na, nb, delay, window=0, iterations=ITERATIONS, held=None):
    r"""The periodic ARX model of eq. (13) by instrumental variables (module docstring).

    Parameters
    ----------
    u, y : array_like, shape (n,)
        Input and output deviations, finite, whole periods from the point 0.
    period : int
        The period N, points a period.
    na, nb, delay : int
        The structure (eq. 8).
    window : int, optional
        Half-width of the pooled points (default 0: eq. 13).
    iterations : int, optional
        Times the instruments are made again from the latest model (default
        :data:`ITERATIONS`, >= 1).
    held : numpy.ndarray of bool, shape (n,), optional
        Samples whose equations are left out (cross-validation); the instruments are made over
        the whole input, which is known everywhere.

    Returns
    -------
    ehlib.core.ident.PeriodicARXModel
        With ``condition_numbers`` those of the last IV equations and ``cycles_used``.

    Raises
    ------
    ValueError
        Bad data or structure (:func:`ehlib.core.ident.fit_periodic_arx`), or a point with
        fewer equations than parameters.

    Warns
    -----
    PoorExcitationWarning
        When a point's IV equations are ill-conditioned.

    Examples
    --------
    A plant with white *sensor* noise of a fifth of its output's spread: least squares is
    biased, instrumental variables are not.

    >>> import numpy as np
    >>> from ehlib.core import ident, instrumental
    >>> true = ident.ARXModel(A=np.array([1.0, -1.5, 0.7]), B=np.array([1.0, 0.5]), delay=1)
    >>> plant = ident.PeriodicARXModel.from_lti(true, 5)
    >>> rng = np.random.default_rng(0)
    >>> u = rng.standard_normal(5 * 4000)
    >>> x = plant.simulate(u)
    >>> y = x + 0.2 * np.std(x) * rng.standard_normal(u.size)
    >>> ls = ident.fit_periodic_arx(u, y, 5, 2, 1, 1)
    >>> iv = instrumental.fit_periodic_iv(u, y, 5, 2, 1, 1)
    >>> bool(abs(ls.A[:, 1].mean() + 1.5) > 0.05), bool(abs(iv.A[:, 1].mean() + 1.5) < 0.02)
    (True, True)
    """
    u, y = _check_pair(u, y)
    na, nb, delay = _check_orders(na, nb, delay)
    period = integer("period", period, low=1)
    iterations = integer("iterations", iterations, low=1)
    if y.size % period:
        raise ValueError(f"u, y: length {y.size} is not a whole number of periods of {period}")
    held = np.zeros(y.size, bool) if held is None else np.asarray(held)
    if held.dtype != bool or held.shape != y.shape:
        raise ValueError(f"held: expected a boolean mask of {y.size} samples")
    phi, lag = regressors(u, y, na, nb, delay)
    use = (np.arange(y.size) >= lag) & ~held
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PoorExcitationWarning)
        if held.any():
            from_ls = _least_squares(phi, y, use, period, na, delay, window)
        else:
            from_ls = fit_periodic_arx(u, y, period, na, nb, delay, window=window)
    model, condition = from_ls, None
    for iteration in range(iterations):
        z = _instruments(model, u, y, na, nb, delay, first=iteration == 0)
        if z is None:
            break
        theta, condition = iv_solve(phi, z, y, use, period, window)
        A = np.concatenate([np.ones((period, 1)), theta[:, :na]], axis=1)
        model = PeriodicARXModel(A=A, B=theta[:, na:].copy(), delay=delay, window=window,
                                 condition_numbers=condition,
                                 cycles_used=use.reshape(-1, period).sum(axis=0))
    if not np.all(np.isfinite(condition)) or condition.max() > 1e12:
        warnings.warn(f"fit_periodic_iv: largest per-point condition number "
                      f"{condition.max():.3g}: the data do not excite the model at every point "
                      f"(or its order is higher than the machine's)", PoorExcitationWarning,
                      stacklevel=2)
    return model


def _least_squares(phi, y, use, period, na, delay, window):
    """Eq. (13) on the samples ``use`` (the first model of a fit with samples held out)."""
    theta, _ = iv_solve(phi, phi, y, use, period, window)
    A = np.concatenate([np.ones((period, 1)), theta[:, :na]], axis=1)
    return PeriodicARXModel(A=A, B=theta[:, na:].copy(), delay=delay, window=window)
