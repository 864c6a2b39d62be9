r"""Identification: excitation signals, LTI ARX (eqs. 11-12), periodic ARX (eqs. 13-14).

Sign convention, stated once. A model is held as two coefficient arrays in powers of
:math:`q^{-1}`, as ``scipy.signal.lfilter(B, A, u)`` uses them (with the delay applied to the
input), ``A = [1, A_1, ..., A_na]`` and ``B = [B_0, ..., B_nb]``:

.. math::

    A(q^{-1})\, y(k) = B(q^{-1})\, u(k - d), \quad\text{i.e.}\quad
    y(k) + A_1 y(k-1) + \dots + A_{n_a} y(k-n_a) = B_0 u(k-d) + \dots + B_{n_b} u(k-d-n_b).

The paper writes :math:`A_\Delta = 1 - a_1 q^{-1} - \dots - a_n q^{-n}` in eq. (8), so its
:math:`a_i` is our ``-A[i]``, and its :math:`b_i` is our ``B[i]`` (with :math:`n = n_a`,
:math:`m = n_b`). Its parameter vector of eq. (10) lists :math:`-a_i`; read with eq. (8), the
one-step predictor is :math:`y(k) = \sum_i a_i y(k-i) + \sum_i b_i u(k-d-i)`, which is what we
fit. For a periodic model every point :math:`j` has its own :math:`(A_j, B_j)`, the model that
predicts the output at the point :math:`j` of the period from the samples before it.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from .. import _libm
from .._jit import jit

#: Condition number of the regressor above which a fit warns that the data do not excite it.
ILL_CONDITIONED = 1e8


class PoorExcitationWarning(UserWarning):
    """The regressor is ill-conditioned: the data do not excite every parameter of the model."""


def _rng(seed):
    return seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)


def held_uniform(n, amplitude, hold=7, seed=None):
    """Uniform random excitation in [-amplitude, amplitude], each value held ``hold`` samples.

    Section 6 of the paper: maximum amplitude 300 (then 100) microns, held for seven sampling
    intervals. ``seed`` is an int or a ``numpy.random.Generator``. Returns ``n`` samples.

    Parameters
    ----------
    n : int
        Number of samples, >= 1 (the last held value is cut short if ``hold`` does not divide it).
    amplitude : float
        Largest absolute value, finite and >= 0, in the unit of the signal (m for the paper's
        input deviation).
    hold : int, optional
        Samples each random level is held, >= 1 (default 7, the paper's).
    seed : int, numpy.random.Generator or None, optional
        Seed or generator of the random levels (default None: fresh entropy).

    Returns
    -------
    numpy.ndarray
        The excitation, shape (n,).

    Raises
    ------
    ValueError
        ``n`` or ``hold`` not a positive integer, ``amplitude`` negative or not finite.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core import ident
    >>> u = ident.held_uniform(20, 300e-6, hold=7, seed=0)
    >>> u.shape
    (20,)
    >>> bool(np.all(u[:7] == u[0])), bool(u[7] != u[6]), bool(np.max(np.abs(u)) <= 300e-6)
    (True, True, True)
    """
    if int(n) != n or n < 1:
        raise ValueError(f"n: must be a positive integer, got {n}")
    if int(hold) != hold or hold < 1:
        raise ValueError(f"hold: must be a positive integer, got {hold}")
    if not np.isfinite(amplitude) or amplitude < 0:
        raise ValueError(f"amplitude: must be finite and >= 0, got {amplitude}")
    n, hold = int(n), int(hold)
    levels = _rng(seed).uniform(-amplitude, amplitude, size=-(-n // hold))
    return np.repeat(levels, hold)[:n]


def estimate_delay(u, y, max_delay=10, n_taps=60, significance=4.0, floor=1e-6):
    """Delay d of eq. (3) from data: the first lag whose FIR estimate is significant.

    Fits a finite impulse response of ``n_taps`` taps by least squares and returns the first lag
    whose coefficient exceeds ``significance`` standard errors and ``floor`` times the largest
    coefficient's magnitude (at most ``max_delay``). The floor decides on data without noise:
    there the standard errors are of rounding size, and so are the coefficients before the
    delay, so that the test in standard errors alone would be decided by rounding (a BLAS
    kernel set of another CPU gave another delay); a tap below a millionth of the largest is
    rounding on any machine, and a real response's first tap lies far above it.

    Parameters
    ----------
    u, y : array_like, shape (n,)
        Input and output data (deviations), finite, of equal length n >= 4 ``n_taps``.
    max_delay : int, optional
        Largest delay considered (default 10; at most ``n_taps - 1`` is searched).
    n_taps : int, optional
        Length of the FIR estimate (default 60).
    significance : float, optional
        Threshold in standard errors of the FIR coefficient (default 4).
    floor : float, optional
        Threshold relative to the largest coefficient's magnitude, in [0, 1) (default 1e-6).

    Returns
    -------
    int
        The estimated delay d in samples.

    Raises
    ------
    ValueError
        ``u``, ``y`` not 1-D finite arrays of equal length, fewer than 4 ``n_taps`` samples, or
        no significant coefficient up to ``max_delay``.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core import ident
    >>> u = np.random.default_rng(0).standard_normal(400)
    >>> y = ident.ARXModel(A=np.array([1.0, -0.5]), B=np.array([0.5]), delay=3).simulate(u)
    >>> ident.estimate_delay(u, y)
    3
    """
    u, y = _check_pair(u, y)
    if not (isinstance(floor, (int, float, np.floating)) and 0 <= floor < 1):
        raise ValueError(f"floor: must be a number in [0, 1), got {floor!r}")
    if y.size < 4 * n_taps:
        raise ValueError(f"u, y: {y.size} samples are too few for a {n_taps}-tap estimate")
    h, se = _fir_fit(u, y, n_taps)
    smallest = floor * float(np.max(np.abs(h)))
    for lag in range(min(max_delay, n_taps - 1) + 1):
        if abs(h[lag]) > significance * se[lag] and abs(h[lag]) > smallest:
            return lag
    raise ValueError(f"u, y: no significant response within {max_delay} samples")


def delay_runner_up(u, y, delay, n_taps=60):
    """How near a shorter delay came: the largest FIR coefficient before lag ``delay`` in its
    standard errors, ``max |h_k| / se_k`` over k < delay (the same fit as
    :func:`estimate_delay`; 0 for ``delay`` 0). Against the threshold (4 by default) it is the
    margin of the choice: a figure near the threshold is a delay another rounding may move.

    >>> import numpy as np
    >>> from ehlib.core import ident
    >>> u = np.random.default_rng(0).standard_normal(400)
    >>> y = ident.ARXModel(A=np.array([1.0, -0.5]), B=np.array([0.5]), delay=3).simulate(u)
    >>> bool(ident.delay_runner_up(u, y + 0.01 * np.random.default_rng(1).standard_normal(400), 3) < 4)
    True
    """
    u, y = _check_pair(u, y)
    if isinstance(delay, bool) or int(delay) != delay or not 0 <= delay < n_taps:
        raise ValueError(f"delay: expected a lag in 0 .. {n_taps - 1}, got {delay!r}")
    if y.size < 4 * n_taps:
        raise ValueError(f"u, y: {y.size} samples are too few for a {n_taps}-tap estimate")
    if delay == 0:
        return 0.0
    h, se = _fir_fit(u, y, n_taps)
    return float(np.max(np.abs(h[:int(delay)]) / np.where(se[:int(delay)] > 0, se[:int(delay)], np.inf)))


def _fir_fit(u, y, n_taps):
    """The FIR estimate of ``n_taps`` taps by least squares and each tap's standard error."""
    phi = np.column_stack([np.concatenate([np.zeros(i), u[:u.size - i]]) for i in range(n_taps)])
    phi, target = phi[n_taps:], y[n_taps:]
    h, *_ = np.linalg.lstsq(phi, target, rcond=None)
    resid = target - phi @ h
    sigma2 = resid @ resid / (target.size - n_taps)
    se = np.sqrt(sigma2 * np.diag(np.linalg.inv(phi.T @ phi)))
    return h, se


def _check_pair(u, y):
    u = np.asarray(u, dtype=float)
    y = np.asarray(y, dtype=float)
    for name, arr in (("u", u), ("y", y)):
        if arr.ndim != 1:
            raise ValueError(f"{name}: expected a 1-D array, got shape {arr.shape}")
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"{name}: contains NaN or infinite values")
    if u.shape != y.shape:
        raise ValueError(f"u, y: lengths differ ({u.size} and {y.size})")
    return u, y


def _check_orders(na, nb, delay):
    for name, val, low in (("na", na, 0), ("nb", nb, 0), ("delay", delay, 0)):
        if int(val) != val or val < low:
            raise ValueError(f"{name}: must be an integer >= {low}, got {val}")
    return int(na), int(nb), int(delay)


def regressors(u, y, na, nb, delay):
    r"""Regressor matrix :math:`\varphi^T(k-1)` of eq. (9) for every k, and the lag it needs.

    Row k holds ``[-y(k-1) ... -y(k-na), u(k-d) ... u(k-d-nb)]`` so that :math:`y(k) =
    \varphi^T \theta` with :math:`\theta = [A_1 \dots A_{n_a}, B_0 \dots B_{n_b}]` (our sign
    convention; see the module docstring).
    Samples before the start are taken as zero; the first ``lag`` rows use them. ``na``,
    ``nb`` and ``delay`` are integers >= 0 (a ``ValueError`` naming the one that is not).
    """
    na, nb, delay = _check_orders(na, nb, delay)
    n = y.size
    lag = max(na, delay + nb)
    phi = np.zeros((n, na + nb + 1))
    for i in range(1, na + 1):
        phi[i:, i - 1] = -y[:n - i]
    for i in range(nb + 1):
        shift = delay + i
        if shift < n:
            phi[shift:, na + i] = u[:n - shift]
    return phi, lag


@dataclass
class ARXModel:
    r"""A time-invariant ARX model :math:`A(q^{-1})\, y(k) = B(q^{-1})\, u(k - d)` (module
    docstring), d the ``delay``.

    Parameters
    ----------
    A : numpy.ndarray, shape (na + 1,)
        Denominator coefficients in powers of :math:`q^{-1}`, ``A[0] == 1`` (the paper's
        :math:`a_i` is ``-A[i]``).
    B : numpy.ndarray, shape (nb + 1,)
        Numerator coefficients in powers of :math:`q^{-1}`, acting on :math:`u(k - d)`,
        :math:`u(k - d - 1)`, ...
    delay : int
        The delay d of eq. (3), in samples.
    condition_number : float, optional
        Condition number of the regressor the model was fitted with (NaN if not fitted).
    prediction_error : numpy.ndarray, optional
        One-step prediction error of eq. (12) on the fitted samples (empty if not fitted).
    dt : float, optional
        Sample time in s, > 0 (None: not known); :meth:`to_control` uses it.
    units : tuple of str, optional
        ``(input unit, output unit)``, e.g. ``("V", "m")`` (None: not known).

    Attributes
    ----------
    na : int
        The order of A, ``A.size - 1``.
    nb : int
        The order of B, ``B.size - 1``.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core import ident
    >>> m = ident.ARXModel(A=np.array([1.0, -0.5]), B=np.array([0.25, 0.25]), delay=1)
    >>> m.na, m.nb
    (1, 1)
    >>> np.round(m.simulate(np.ones(5)), 4)   # y(k) = 0.5 y(k-1) + 0.25 u(k-1) + 0.25 u(k-2)
    array([0.    , 0.25  , 0.625 , 0.8125, 0.9062])
    """

    A: np.ndarray
    B: np.ndarray
    delay: int
    condition_number: float = float("nan")
    prediction_error: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    dt: float | None = None
    units: tuple | None = None

    def __post_init__(self):
        _check_meta(self)

    @property
    def na(self):
        return self.A.size - 1

    @property
    def nb(self):
        return self.B.size - 1

    def to_tf(self, dt=None):
        r"""The model as a discrete ``control.TransferFunction`` in z with sample time ``dt``.

        The transfer function is :math:`z^{-d} B(z^{-1}) / A(z^{-1})`, written as polynomials in
        z by multiplying through by :math:`z^{\max(n_a,\, d + n_b)}`. Its signals are named (input
        ``'delta_in'``, output ``'delta_x'``, system ``'arx'``: the input and output deviations
        about the nominal trajectories), which python-control supports from 0.9 on (the project
        requires 0.10.1).

        Parameters
        ----------
        dt : float, optional
            Sample time in s, > 0 (0.5e-3 for the paper's rig); default the model's own
            :attr:`dt`.

        Returns
        -------
        control.TransferFunction
            SISO discrete-time transfer function with time base ``dt``.

        Raises
        ------
        ValueError
            ``dt`` not a finite positive number, or not given for a model without a sample
            time.

        Examples
        --------
        >>> import numpy as np
        >>> from ehlib.core import ident
        >>> m = ident.ARXModel(A=np.array([1.0, -0.5]), B=np.array([0.5]), delay=1)
        >>> tf = m.to_tf(0.5e-3)
        >>> tf.dt, tf.input_labels, tf.output_labels, tf.name
        (0.0005, ['delta_in'], ['delta_x'], 'arx')
        >>> import control
        >>> round(float(np.real(control.dcgain(tf))), 6)     # B(1) / A(1)
        1.0
        """
        import control      # optional: python-control only for the conversion to its objects

        dt = _sample_time(self, dt)
        # q^-d B(q^-1) / A(q^-1): multiply through by z^(max order) to get polynomials in z
        order = max(self.na, self.delay + self.nb)
        num = np.zeros(order + 1)
        num[self.delay:self.delay + self.nb + 1] = self.B
        den = np.zeros(order + 1)
        den[:self.na + 1] = self.A
        return control.tf(num, den, dt, inputs="delta_in", outputs="delta_x", name="arx")

    def simulate(self, u):
        """Output of the model for input ``u`` from zero initial conditions."""
        u = np.asarray(u, dtype=float)
        return predict_free_run(self.A[None, :], self.B[None, :], self.delay, u)

    def predict(self, u, y):
        r"""One-step-ahead prediction :math:`\varphi^T(k-1)\, \theta` of eq. (12) on data (u, y)."""
        u, y = _check_pair(u, y)
        phi, _ = regressors(u, y, self.na, self.nb, self.delay)
        return phi @ np.concatenate([self.A[1:], self.B])

    def to_control(self, dt=None):
        """The model as python-control expects it: :meth:`to_tf` (a ``TransferFunction`` with
        ``dt``, default the model's own sample time, and signal names)."""
        return self.to_tf(dt)


def _sample_time(model, dt):
    """``dt`` if given, else the model's own; checked to be a positive sample time."""
    if dt is None:
        if model.dt is None:
            raise ValueError("dt: the model has no sample time: pass dt, or give the model one "
                             "(python -m ehlib fit --dt SECONDS, or model.dt = ...)")
        dt = model.dt
    if isinstance(dt, bool) or not isinstance(dt, (int, float, np.floating, np.integer)) \
            or not (np.isfinite(dt) and dt > 0):
        raise ValueError(f"dt: must be a positive sample time, got {dt}")
    return float(dt)


def _check_meta(model):
    """The delay an integer >= 0, the sample time and units as a model holds them."""
    if isinstance(model.delay, (bool, np.bool_)) or not isinstance(model.delay, (int, np.integer)) \
            or model.delay < 0:
        if not (isinstance(model.delay, float) and model.delay.is_integer() and model.delay >= 0):
            raise ValueError(f"delay: must be an integer >= 0, got {model.delay!r}")
    if model.dt is not None:
        _sample_time(model, model.dt)
    if model.units is not None:
        units = tuple(model.units) if isinstance(model.units, (list, tuple)) else None
        if units is None or len(units) != 2 or not all(isinstance(v, str) and v for v in units):
            raise ValueError(f"units: expected (input unit, output unit), two non-empty strings, "
                             f"got {model.units!r}")
        model.units = units


def fit_arx(u, y, na, nb, delay):
    r"""Direct least squares for a time-invariant ARX model, eqs. (11)-(12).

    Fits :math:`y(k) + A_1 y(k-1) + \dots + A_{n_a} y(k-n_a) = B_0 u(k-d) + \dots + B_{n_b}
    u(k-d-n_b)` (d the ``delay``) on the samples k that have their full history (the first ``max(na,
    delay+nb)`` are skipped). Solved by an orthogonal factorisation of the regressor (the same
    solution as the normal equations of eq. 11, better conditioned). Returns an :class:`ARXModel`
    with the condition number of the regressor and the one-step prediction error of eq. (12) on the
    fitted samples; warns with :class:`PoorExcitationWarning` when the condition number exceeds
    :data:`ILL_CONDITIONED`.

    Parameters
    ----------
    u, y : array_like, shape (n,)
        Input and output data (deviations about the nominal trajectories), finite, equal length.
    na, nb : int
        Orders of A and B, >= 0 (n and m of eq. 8).
    delay : int
        The delay d, >= 0.

    Returns
    -------
    ARXModel
        The fitted model, with ``condition_number`` and ``prediction_error`` set.

    Raises
    ------
    ValueError
        ``u``, ``y`` not 1-D finite arrays of equal length, orders or delay not integers >= 0,
        or fewer equations than the ``na + nb + 1`` parameters.

    Warns
    -----
    PoorExcitationWarning
        When the regressor's condition number exceeds :data:`ILL_CONDITIONED`.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core import ident
    >>> true = ident.ARXModel(A=np.array([1.0, -1.2, 0.5]), B=np.array([0.3, 0.2]), delay=2)
    >>> u = np.random.default_rng(0).standard_normal(300)
    >>> m = ident.fit_arx(u, true.simulate(u), na=2, nb=1, delay=2)
    >>> np.round(m.A, 6), np.round(m.B, 6)
    (array([ 1. , -1.2,  0.5]), array([0.3, 0.2]))
    >>> bool(np.max(np.abs(m.prediction_error)) < 1e-10)
    True
    """
    u, y = _check_pair(u, y)
    na, nb, delay = _check_orders(na, nb, delay)
    phi, lag = regressors(u, y, na, nb, delay)
    n_par = na + nb + 1
    if y.size - lag < n_par:
        raise ValueError(f"u, y: {y.size} samples give {y.size - lag} equations for "
                         f"{n_par} parameters (na={na}, nb={nb}, delay={delay})")
    phi, target = phi[lag:], y[lag:]
    cond = float(np.linalg.cond(phi))
    if not np.isfinite(cond) or cond > ILL_CONDITIONED:
        warnings.warn(f"fit_arx: regressor condition number {cond:.3g}: the data do not excite "
                      f"the model of order na={na}, nb={nb}", PoorExcitationWarning, stacklevel=2)
    theta, *_ = np.linalg.lstsq(phi, target, rcond=None)
    return ARXModel(A=np.concatenate([[1.0], theta[:na]]), B=theta[na:].copy(), delay=delay,
                    condition_number=cond, prediction_error=target - phi @ theta)


@dataclass
class PeriodicARXModel:
    """One ARX model per point of the period: ``A`` (period, na+1), ``B`` (period, nb+1).

    Row j is the model of eq. (8) at the point j: it predicts y at every sample k with
    k mod period == j from the samples before k. Same sign convention as :class:`ARXModel`.

    Parameters
    ----------
    A : numpy.ndarray, shape (period, na + 1)
        Row j: the :math:`A_j` of the point j, ``A[:, 0] == 1``.
    B : numpy.ndarray, shape (period, nb + 1)
        Row j: the :math:`B_j` of the point j.
    delay : int
        The delay d, common to all points.
    cycles_used : numpy.ndarray of int, shape (period,), optional
        Equations (cycles) each point was fitted on (empty if not fitted).
    condition_numbers : numpy.ndarray, shape (period,), optional
        Condition number of each point's regressor (empty if not fitted).
    window : int, optional
        The ``window`` of :func:`fit_periodic_arx` the model was fitted with (0: eq. 13).
    dt : float, optional
        Sample time in s, > 0 (None: not known); :meth:`to_control` uses it.
    units : tuple of str, optional
        ``(input unit, output unit)`` (None: not known).

    Attributes
    ----------
    period : int
        The period N (rows of ``A``).
    na, nb : int
        The orders of every :math:`A_j` and :math:`B_j`.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core import ident
    >>> lti = ident.ARXModel(A=np.array([1.0, -0.5]), B=np.array([0.5]), delay=1)
    >>> m = ident.PeriodicARXModel.from_lti(lti, period=8)
    >>> m.period, m.na, m.nb, m.A.shape
    (8, 1, 0, (8, 2))
    >>> bool(np.allclose(m.simulate(np.ones(16)), lti.simulate(np.ones(16))))
    True
    """

    A: np.ndarray
    B: np.ndarray
    delay: int
    cycles_used: np.ndarray = field(default_factory=lambda: np.zeros(0, int))
    condition_numbers: np.ndarray = field(default_factory=lambda: np.zeros(0))
    window: int = 0
    dt: float | None = None
    units: tuple | None = None

    def __post_init__(self):
        _check_meta(self)

    @property
    def period(self):
        return self.A.shape[0]

    @property
    def na(self):
        return self.A.shape[1] - 1

    @property
    def nb(self):
        return self.B.shape[1] - 1

    @classmethod
    def from_lti(cls, model, period):
        """The periodic model whose every point is the LTI ``model`` (its sample time and units
        kept)."""
        return cls(A=np.tile(model.A, (period, 1)), B=np.tile(model.B, (period, 1)),
                   delay=model.delay, dt=model.dt, units=model.units)

    def point(self, j):
        """The LTI model of point j."""
        return ARXModel(A=self.A[j].copy(), B=self.B[j].copy(), delay=self.delay, dt=self.dt,
                        units=self.units)

    def mean_model(self):
        """The time-invariant model with the coefficients averaged over the period."""
        return ARXModel(A=self.A.mean(axis=0), B=self.B.mean(axis=0), delay=self.delay,
                        dt=self.dt, units=self.units)

    def predict(self, u, y):
        """One-step-ahead prediction of eq. (14) on data (u, y) covering whole periods."""
        u, y = _check_pair(u, y)
        phi, _ = regressors(u, y, self.na, self.nb, self.delay)
        theta = np.concatenate([self.A[:, 1:], self.B], axis=1)      # (period, n_par)
        j = np.arange(y.size) % self.period
        return np.einsum("kp,kp->k", phi, theta[j])

    def simulate(self, u, noise=None):
        r"""Output of the periodic model for input ``u`` from zero initial conditions.

        ``noise`` (same length as ``u``) enters as equation error: :math:`A_j\, y(k) = B_j\,
        u(k-d) + noise(k)`.
        """
        return predict_free_run(self.A, self.B, self.delay, np.asarray(u, dtype=float), noise)

    def to_control(self, dt=None):
        """The lifted system of the periodic model as a python-control ``StateSpace``.

        One step of the lifted system is one period: input the N samples of u over the period
        (``u[0]`` .. ``u[N-1]``), output the N samples of y, state the last na samples of y and
        the last d + nb samples of u before the period; time base ``N * dt``. It is the time-invariant
        system whose transition matrix eq. (16)'s check looks at (for the model alone, without
        a controller); :func:`ehlib.core.lifted.lifted_stability` closes the loop around it. ``dt``
        (s) defaults to the model's own sample time; a model without one needs it.
        """
        import control      # optional: python-control only for the conversion to its objects

        dt = _sample_time(self, dt)
        N, na, nb, d = self.period, self.na, self.nb, self.delay
        ny, nu = na, d + nb           # past outputs and inputs the recursion reads
        n = ny + nu

        def step(x_y, x_u, u_in):
            """Run one period from past samples; return the outputs (linear in all arguments)."""
            ys = list(x_y)            # oldest first: y(-ny) .. y(-1)
            us = list(x_u) + list(u_in)
            out = []
            for j in range(N):
                k_u = nu + j          # index of u(j) in us
                acc = sum(-self.A[j, i] * ys[-i] for i in range(1, na + 1))
                acc += sum(self.B[j, i] * us[k_u - d - i] for i in range(nb + 1))
                ys.append(acc)
                out.append(acc)
            return np.array(out), np.array(ys[len(ys) - ny:] if ny else []), \
                np.array(us[len(us) - nu:] if nu else [])

        def columns(which):
            cols_y, cols_x = [], []
            size = n if which == "x" else N
            for c in range(size):
                x = np.zeros(n)
                u_in = np.zeros(N)
                if which == "x":
                    x[c] = 1.0
                else:
                    u_in[c] = 1.0
                y_out, y_next, u_next = step(x[:ny], x[ny:], u_in)
                cols_y.append(y_out)
                cols_x.append(np.concatenate([y_next, u_next]))
            return np.array(cols_x).T.reshape(n, size), np.array(cols_y).T.reshape(N, size)

        A_l, C_l = columns("x")
        B_l, D_l = columns("u")
        return control.ss(A_l, B_l, C_l, D_l, N * dt,
                          inputs=[f"delta_in[{j}]" for j in range(N)],
                          outputs=[f"delta_x[{j}]" for j in range(N)], name="lifted_arx")


def not_a_model(name, value, hint):
    """Refuse an identified model where an array is meant (``hint``: the call that makes one).

    Parameters
    ----------
    name : str
        The argument's name.
    value : object
        The argument.
    hint : str
        What to pass instead.

    Returns
    -------
    object
        ``value``, when it is not a model.

    Raises
    ------
    ValueError
        ``value`` is an :class:`~ehlib.core.ident.ARXModel` or a
        :class:`~ehlib.core.ident.PeriodicARXModel`.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core import ident
    >>> from ehlib.core.ident import not_a_model
    >>> m = ident.ARXModel(A=np.array([1.0]), B=np.array([1.0]), delay=1)
    >>> not_a_model("G", m, "learning.lifted_operator(model)")
    Traceback (most recent call last):
    ...
    ValueError: G: expected a matrix, got an ARXModel (pass learning.lifted_operator(model))
    """
    if isinstance(value, (ARXModel, PeriodicARXModel)):
        raise ValueError(f"{name}: expected a matrix, got an {type(value).__name__} (pass {hint})")
    return value


def predict_free_run(A, B, delay, u, noise=None):
    """Free-run simulation of a periodic ARX model (rows of A, B by point k mod period).

    ``noise`` is an optional equation error added at each step (default none).
    """
    u = np.ascontiguousarray(u, dtype=float)
    y = np.zeros(u.size) if noise is None else np.array(noise, dtype=float)
    if y.shape != u.shape:
        raise ValueError(f"noise: expected shape {u.shape}, got {y.shape}")
    arx_recursion(np.ascontiguousarray(A, dtype=float), np.ascontiguousarray(B, dtype=float),
                  int(delay), u, y, 0, u.size)
    return y


@jit
def arx_recursion(A, B, delay, u, y, k0, k1):
    """y[k0:k1] += the periodic ARX recursion, in place (y holds any equation error on entry;
    samples before 0 are zero)."""
    period = A.shape[0]
    na = A.shape[1] - 1
    nb = B.shape[1] - 1
    for k in range(k0, k1):
        j = k % period
        acc = y[k]
        for i in range(1, min(na, k) + 1):
            acc -= A[j, i] * y[k - i]
        for i in range(nb + 1):
            s = k - delay - i
            if s >= 0:
                acc += B[j, i] * u[s]
        y[k] = acc


def fit_periodic_arx(u, y, period, na, nb, delay, window=0):
    """Periodic least squares, eq. (13): one ARX model per point j = 0..period-1.

    ``u``, ``y`` are deviation data (input and output about the nominal trajectories) covering a
    whole number of periods, the first sample at the point j = 0. The model of point j is fitted on
    the samples k = j, j + period, j + 2 period, ... (the same point of every cycle); its
    regressor reaches back into the previous cycle, so only samples in the very first cycle
    without a full history are left out. All points are solved in one stacked QR factorisation.

    ``window`` = w > 0 goes beyond the paper: the model of point j is fitted on the samples of the
    points j-w .. j+w of every cycle (equal weights, around the period), trading a bias where the
    dynamics change within the window for 2w+1 times the equations. ``window=0`` is eq. (13).

    Parameters
    ----------
    u, y : array_like, shape (n,)
        Input and output deviations, finite, n a multiple of ``period``, starting at j = 0.
    period : int
        The period N in samples, >= 1.
    na, nb : int
        Orders of every :math:`A_j` and :math:`B_j`, >= 0.
    delay : int
        The delay d, >= 0, common to all points.
    window : int, optional
        Half-width w of the window of neighbouring points, in 0 .. period // 2 - 1 (default 0).

    Returns
    -------
    PeriodicARXModel
        The fitted model, with ``cycles_used``, ``condition_numbers`` and ``window`` set.

    Raises
    ------
    ValueError
        Data not 1-D, finite, of equal length or not a whole number of periods; orders, delay,
        period or window out of range; too few cycles for the ``na + nb + 1`` parameters of a
        point.

    Warns
    -----
    PoorExcitationWarning
        When the largest per-point condition number exceeds :data:`ILL_CONDITIONED`.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core import ident
    >>> true = ident.random_periodic_arx(period=10, na=2, nb=1, delay=1, seed=0)
    >>> u = np.random.default_rng(1).standard_normal(12 * 10)
    >>> m = ident.fit_periodic_arx(u, true.simulate(u), period=10, na=2, nb=1, delay=1)
    >>> m.A.shape, m.B.shape, int(m.cycles_used.min())
    ((10, 3), (10, 2), 11)
    >>> bool(np.allclose(m.A, true.A) and np.allclose(m.B, true.B))
    True
    """
    u, y = _check_pair(u, y)
    na, nb, delay = _check_orders(na, nb, delay)
    if int(period) != period or period < 1:
        raise ValueError(f"period: must be a positive integer, got {period}")
    period = int(period)
    widest = max(period // 2 - 1, 0)          # a window narrower than half the period
    if int(window) != window or not 0 <= window <= widest:
        raise ValueError(f"window: must be an integer in 0..{widest}, got {window}")
    window = int(window)
    if y.size % period:
        raise ValueError(f"u, y: length {y.size} is not a whole number of periods of {period}")
    n_cycles = y.size // period
    n_par = na + nb + 1
    phi, lag = regressors(u, y, na, nb, delay)
    valid = np.arange(y.size) >= lag
    cycles_used = valid.reshape(n_cycles, period).sum(axis=0)
    if cycles_used.min() * (2 * window + 1) < n_par:
        raise ValueError(f"u, y: {n_cycles} cycles give as few as {cycles_used.min()} equations "
                         f"per point for {n_par} parameters; more cycles are needed")
    # zero rows (samples without history) do not change a least-squares solution
    phi = np.where(valid[:, None], phi, 0.0)
    target = np.where(valid, y, 0.0)
    phi_j = phi.reshape(n_cycles, period, n_par).transpose(1, 0, 2)   # (period, cycles, n_par)
    y_j = target.reshape(n_cycles, period).T                           # (period, cycles)
    q, r = np.linalg.qr(phi_j)
    z = np.einsum("jcp,jc->jp", q, y_j)
    if window:
        # the pooled equations of the points j-w .. j+w have the same least-squares solution as
        # their stacked triangular factors (phi = Q R, so ||phi theta - y|| differs from
        # ||R theta - Q^T y|| by a constant): one small QR per point instead of a tall one
        shifts = range(-window, window + 1)
        r_w = np.concatenate([np.roll(r, -s, axis=0) for s in shifts], axis=1)
        z_w = np.concatenate([np.roll(z, -s, axis=0) for s in shifts], axis=1)
        q, r = np.linalg.qr(r_w)
        z = np.einsum("jcp,jc->jp", q, z_w)
    try:
        theta = np.linalg.solve(r, z[..., None])[..., 0]
    except np.linalg.LinAlgError:
        # a point whose regressors are exactly singular (which rounding decides for data that
        # barely excite it): the minimum-norm solution, and the warning below says so
        theta = np.array([np.linalg.lstsq(r_j, z_j, rcond=None)[0] for r_j, z_j in zip(r, z)])
    sv = np.linalg.svd(r, compute_uv=False)           # the singular values of the regressors
    with np.errstate(divide="ignore", invalid="ignore"):      # a singular point: inf, warned
        cond = sv[:, 0] / sv[:, -1]
    if not np.all(np.isfinite(cond)) or cond.max() > ILL_CONDITIONED:
        warnings.warn(f"fit_periodic_arx: largest per-point condition number {cond.max():.3g}: "
                      f"the data do not excite the model at every point", PoorExcitationWarning,
                      stacklevel=2)
    A = np.concatenate([np.ones((period, 1)), theta[:, :na]], axis=1)
    return PeriodicARXModel(A=A, B=theta[:, na:].copy(), delay=delay, cycles_used=cycles_used,
                            condition_numbers=cond, window=window)


def periodic_standard_errors(model, u, y):
    r"""Standard errors of the coefficients of a periodic ARX model fitted without a window,
    point by point from the least squares of eq. (13): :math:`\sigma_j^2 (\Phi_j^T
    \Phi_j)^{-1}` with :math:`\sigma_j^2` the residual variance of the point (its equations
    minus its parameters).

    Parameters
    ----------
    model : PeriodicARXModel
        The model fitted on ``u``, ``y`` by :func:`fit_periodic_arx` with ``window=0``.
    u, y : array_like, shape (n,)
        The data it was fitted on (whole periods, the first sample at j = 0).

    Returns
    -------
    se_A, se_B : numpy.ndarray
        Shapes (period, na) and (period, nb + 1): the standard errors of ``A[:, 1:]`` and ``B``.

    Raises
    ------
    ValueError
        A model fitted with a window, or data that do not match it.
    """
    if model.window:
        raise ValueError("model: standard errors are for a model fitted without a window")
    u, y = _check_pair(u, y)
    period = model.period
    if y.size % period:
        raise ValueError(f"u, y: length {y.size} is not a whole number of periods of {period}")
    phi, lag = regressors(u, y, model.na, model.nb, model.delay)
    n_par = model.na + model.nb + 1
    theta = np.concatenate([model.A[:, 1:], model.B], axis=1)
    j = np.arange(y.size) % period
    valid = np.arange(y.size) >= lag
    se = np.zeros((period, n_par))
    for point in range(period):
        rows = valid & (j == point)
        p, t = phi[rows], y[rows]
        dof = p.shape[0] - n_par
        if dof < 1:
            raise ValueError(f"u, y: point {point} has no residual degrees of freedom")
        sigma2 = float(np.sum(np.square(t - p @ theta[point])) / dof)
        r_inv = np.linalg.inv(np.linalg.qr(p, mode="r"))      # (P^T P)^-1 = R^-1 R^-T
        se[point] = np.sqrt(sigma2 * np.sum(np.square(r_inv), axis=1))
    return se[:, :model.na], se[:, model.na:]


def prediction_error_stats(model, u, y, period, skip=None):
    """Mean and standard deviation of the one-step prediction error at each point, eq. (14).

    ``model`` is an :class:`ARXModel` or a :class:`PeriodicARXModel`; ``u``, ``y`` cover whole
    periods. The first ``skip`` samples (default: the model's lag) are left out. Returns a
    DataFrame indexed by the point j with columns ``mean``, ``std``, ``rms`` (in the data's unit).

    Parameters
    ----------
    model : ARXModel or PeriodicARXModel
        The model whose one-step prediction is evaluated.
    u, y : array_like, shape (n,)
        Input and output deviations, finite, n a multiple of ``period``.
    period : int
        The period N, >= 1.
    skip : int, optional
        Samples left out at the start (default ``max(na, delay + nb)``).

    Returns
    -------
    pandas.DataFrame
        N rows indexed by ``j``; columns ``mean``, ``std``, ``rms`` of the prediction error over
        the cycles.

    Raises
    ------
    ValueError
        ``u``, ``y`` not 1-D finite arrays of equal length, or ``period`` not a positive integer
        dividing their length.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core import ident
    >>> m = ident.ARXModel(A=np.array([1.0, -0.5]), B=np.array([0.5]), delay=1)
    >>> rng = np.random.default_rng(0)
    >>> u = rng.standard_normal(40)
    >>> y = m.simulate(u) + 0.01 * rng.standard_normal(40)
    >>> stats = ident.prediction_error_stats(m, u, y, period=10)
    >>> stats.shape, list(stats.columns), stats.index.name
    ((10, 3), ['mean', 'std', 'rms'], 'j')
    >>> bool(stats["rms"].max() < 0.05)
    True
    """
    u, y = _check_pair(u, y)
    if int(period) != period or period < 1 or y.size % period:
        raise ValueError(f"period: {period} does not divide the data length {y.size}")
    period = int(period)
    lag = max(model.na, model.delay + model.nb)
    skip = lag if skip is None else int(skip)
    err = y - model.predict(u, y)
    err[:skip] = np.nan
    err = err.reshape(-1, period)
    return pd.DataFrame({"mean": np.nanmean(err, axis=0), "std": np.nanstd(err, axis=0),
                         "rms": np.sqrt(np.nanmean(np.square(err), axis=0))},
                        index=pd.RangeIndex(period, name="j"))


def random_periodic_arx(period, na, nb, delay=1, variation=0.5, seed=None):
    r"""A stable random periodic ARX model whose coefficients vary smoothly along the period.

    Each point's :math:`A_j` has its roots inside radius 0.8 (so the frozen models are stable;
    with the smooth variation the periodic system is stable too), and :math:`B_j = B_0\, (1 +
    variation \cos(\dots))`.
    For examples and tests: returns a :class:`PeriodicARXModel`.
    """
    rng = _rng(seed)
    if int(period) != period or period < 1:
        raise ValueError(f"period: must be a positive integer, got {period}")
    na, nb, delay = _check_orders(na, nb, delay)
    j = np.arange(int(period))
    n_pairs, n_real = na // 2, na % 2
    radius0 = rng.uniform(0.2, 0.7, n_pairs + n_real)
    angle = np.concatenate([rng.uniform(0.1, np.pi - 0.1, n_pairs), np.zeros(n_real)])
    A = np.ones((int(period), na + 1))
    for t in j:
        radius = radius0 * (1 + 0.15 * _libm.sin(2 * np.pi * t / period + np.arange(radius0.size)))
        roots = radius * _libm.unit_circle(angle)
        roots = np.concatenate([roots[:n_pairs], np.conj(roots[:n_pairs]), roots[n_pairs:].real])
        A[t] = np.real(np.poly(roots)) if na else 1.0
    b0 = rng.uniform(0.2, 1.0, nb + 1)
    phase = rng.uniform(0, 2 * np.pi, nb + 1)
    B = b0 * (1 + variation * _libm.cos(2 * np.pi * j[:, None] / period + phase))
    return PeriodicARXModel(A=A, B=B, delay=delay)


@jit
def _state_space_run(A, B, C, u, y):
    n = A.shape[1]
    period = A.shape[0]
    z = np.zeros(n)
    z_next = np.zeros(n)
    for k in range(u.shape[0]):
        j = k % period
        acc = 0.0
        for i in range(n):
            acc += C[i] * z[i]
        y[k] = acc
        for i in range(n):
            s = B[j, i] * u[k]
            for m in range(n):
                s += A[j, i, m] * z[m]
            z_next[i] = s
        for i in range(n):
            z[i] = z_next[i]


def simulate_state_space(A, B, C, u):
    r"""The output of the periodic state-space system :math:`z(k+1) = A_j z(k) + B_j u(k)`,
    :math:`y(k) = C z(k)` (j = k mod N) for the input ``u`` from zero initial states.

    Parameters
    ----------
    A : array_like, shape (N, n, n)
        The state matrix of each point of the period.
    B : array_like, shape (N, n)
        The input vector of each point.
    C : array_like, shape (n,)
        The output row, the same at every point.
    u : array_like, shape (samples,)
        The input, finite, from point 0.

    Returns
    -------
    numpy.ndarray, shape (samples,)
        The output.

    Raises
    ------
    ValueError
        Shapes that do not agree, or values that are not finite.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core import ident
    >>> A = np.full((3, 1, 1), 0.5); B = np.ones((3, 1)); C = np.ones(1)
    >>> ident.simulate_state_space(A, B, C, np.ones(4))           # y(k) = 0.5 y(k-1) + u(k-1)
    array([0.  , 1.  , 1.5 , 1.75])
    """
    A = np.ascontiguousarray(A, dtype=float)
    B = np.ascontiguousarray(B, dtype=float)
    C = np.ascontiguousarray(C, dtype=float)
    u = np.ascontiguousarray(u, dtype=float)
    if A.ndim != 3 or A.shape[1] != A.shape[2] or B.shape != A.shape[:2] \
            or C.shape != (A.shape[1],):
        raise ValueError(f"A, B, C: expected (N, n, n), (N, n) and (n,), got {A.shape}, "
                         f"{B.shape}, {C.shape}")
    if u.ndim != 1 or not all(np.all(np.isfinite(x)) for x in (A, B, C, u)):
        raise ValueError("A, B, C, u: expected finite values and a 1-D input")
    y = np.empty(u.size)
    _state_space_run(A, B, C, u, y)
    return y


def identify_state_space(A, B, C, na, nb, delay, cycles=2000, amplitude=300e-6, noise=1e-9,
                         hold=7, seed=0):
    """The periodic ARX model of eq. (13) that a perfect identification finds for a periodic
    state-space system: least squares on its response to ``cycles`` periods of the held
    uniform excitation of ``amplitude`` (:func:`held_uniform`), with white output noise of
    ``noise`` (the same units).

    The noise is there to make the answer unique. A system whose sampled order is below ``na``
    (fast states that the samples cannot see) has many ARX forms that predict it exactly:
    without any noise least squares is singular to rounding and picks one at random, which may
    hold unstable poles that cancel only on the system's own response; any noise at all, here
    three millionths of the excitation (a nanometre against the paper's 300 µm, far below the
    rig's 0.6 µm encoder), picks the form with the smallest prediction error, unique and
    well-conditioned.

    Parameters
    ----------
    A, B, C : array_like
        The system (:func:`simulate_state_space`).
    na, nb, delay : int
        The structure of the ARX model (eq. 8).
    cycles : int, optional
        Periods of excitation (default 2000).
    amplitude, noise : float, optional
        The excitation's amplitude and the output noise's standard deviation (default 300e-6
        and 1e-9, in the units of the system's input and output).
    hold : int, optional
        Samples each excitation level is held (default 7, the paper's).
    seed : int, optional
        Seed of the excitation and the noise.

    Returns
    -------
    PeriodicARXModel
        With its fit's condition numbers.

    Raises
    ------
    ValueError
        From :func:`simulate_state_space` or :func:`fit_periodic_arx`, or an amplitude or noise
        that is not a finite number >= 0.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core import ident
    >>> A = np.full((4, 1, 1), 0.5); B = np.ones((4, 1)); C = np.ones(1)
    >>> m = ident.identify_state_space(A, B, C, na=1, nb=0, delay=1, cycles=20)
    >>> np.round(m.A[0], 4), np.round(m.B[0], 4)
    (array([ 1. , -0.5]), array([1.]))
    """
    for name, value in (("amplitude", amplitude), ("noise", noise)):
        if isinstance(value, bool) or not np.isfinite(value) or value < 0:
            raise ValueError(f"{name}: must be a finite number >= 0, got {value!r}")
    A = np.asarray(A, dtype=float)
    N = A.shape[0] if A.ndim == 3 else 0
    rng = np.random.default_rng(seed)
    u = held_uniform(integer_cycles(cycles) * max(N, 1), amplitude, hold=hold, seed=rng)
    y = simulate_state_space(A, B, C, u) + noise * rng.standard_normal(u.size)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PoorExcitationWarning)
        return fit_periodic_arx(u, y, N, na, nb, delay)


def markov_delay(A, B, C, relative=1e-9):
    """The delay d of a periodic state-space system: the fewest samples from an input to the
    first output it moves, at any point of the period, by more than ``relative`` times the
    largest of the first ``n + 1`` Markov parameters (n the states).

    Parameters
    ----------
    A, B, C : array_like
        The system (:func:`simulate_state_space`).
    relative : float, optional
        The threshold relative to the largest Markov parameter (default 1e-9).

    Returns
    -------
    int
        The delay, >= 1 (the output does not see the input of its own sample).

    Raises
    ------
    ValueError
        Shapes that do not agree, or a system whose input moves no output within n + 1 samples.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core import ident
    >>> A = np.zeros((2, 2, 2)); A[:, 1, 0] = 1.0        # two samples from the input to the output
    >>> B = np.zeros((2, 2)); B[:, 0] = 1.0; C = np.array([0.0, 1.0])
    >>> ident.markov_delay(A, B, C)
    2
    """
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    C = np.asarray(C, dtype=float)
    if A.ndim != 3 or B.shape != A.shape[:2] or C.shape != (A.shape[1],):
        raise ValueError(f"A, B, C: expected (N, n, n), (N, n) and (n,), got {A.shape}, "
                         f"{B.shape}, {C.shape}")
    N, n = A.shape[0], A.shape[1]
    markov = np.zeros((n + 1, N))                    # markov[d - 1, j]: u(j) -> y(j + d)
    for j in range(N):
        z = B[j].copy()
        for d in range(1, n + 2):
            markov[d - 1, j] = C @ z
            z = A[(j + d) % N] @ z
    top = np.max(np.abs(markov))
    moved = np.flatnonzero(np.max(np.abs(markov), axis=1) > relative * top) if top else []
    if not len(moved):
        raise ValueError("A, B, C: the input moves no output within n + 1 samples")
    return int(moved[0]) + 1


def integer_cycles(cycles):
    """``cycles`` as an int, checked to be at least 2 (a ``ValueError`` naming it)."""
    if isinstance(cycles, bool) or int(cycles) != cycles or cycles < 2:
        raise ValueError(f"cycles: must be an integer >= 2, got {cycles!r}")
    return int(cycles)
