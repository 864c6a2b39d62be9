r"""Learning control from the measured error, with the periodic model as the learning direction.

Beyond the paper. The paper learns *online* with the repetitive controller of eq. (15) and
computes its feedforward by simulating that controller on the identified model. Here the
identified model is used only to say *in which direction* to change the input; how far the
error has to go is measured on the plant itself. This is norm-optimal iterative learning control
(Amann, Owens and Rogers 1996; Owens 2016; the ``OptimizationILC`` of IterativeLearningControl2.jl)
written for a linear *periodic* model and a plant that runs continuously, cycle after cycle.

The pieces, each one small function or object:

* :func:`lifted_operator` -- the one-period operator G of a periodic (or time-invariant) ARX
  model in periodic steady state, :math:`\Delta x = G\, \Delta in` for N-periodic signals. It is
  the
  lifted system of eq. (16) seen from input to output, with the wrap-around from the end of one
  period to the start of the next included.
* :class:`NormOptimalILC` -- one update rule,

  .. math::

      \Delta in \leftarrow \Delta in + \gamma\, (G^T G + \mu \|G\|^2 I)^{-1} G^T e,

  the minimiser of :math:`\|e - G\, du\|^2 + \mu \|G\|^2 \|du\|^2` (the input change
  :math:`du` penalised by :math:`\mu` relative to the largest gain), taken with the step size
  :math:`\gamma` in (0, 2). With an exact G the error then contracts in every direction, by
  :math:`1 - \gamma s^2 / (s^2 + \mu \|G\|^2)` for a singular value s: it never grows. With
  ``bounds`` the minimisation is solved under :math:`lower \le \Delta in + du \le upper` by
  :func:`scipy.optimize.lsq_linear` (the constrained ILC of the literature).
* :func:`run_learning` -- the cycle-batch loop on any plant ``advance(k0, delta_in)`` (the rig
  about its nominal trajectories through :func:`ehlib.core.repetitive.rig_deviation_plant`, a model
  through :func:`ehlib.core.repetitive.model_plant`, or hardware): hold the input for ``hold``
  periods, average the error of the periods after the first (the transient), update, repeat.
* :func:`harmonic_basis` -- the learning band: with ``basis=`` the law learns only inputs in
  the span of the period's harmonics 0..H (basis-function ILC), the exact form of the
  literature's robustness filter.
* :func:`certificate` -- the convergence check on a model the law was not designed on: the
  spectral radius and norm of the trial map restricted to the band, and the input the trials
  reach there with the measured noise; what it does not cover is said with it.
* :class:`OnlineLearning` -- the same gain applied *while the plant runs*, from one period to
  the next, on top of a fixed input: :math:`v \leftarrow forget\; v + gain\; K e` after every
  period. The rig's
  non-repeatable error is correlated from one revolution to the next (its supply drifts slowly),
  so learning from the last revolution follows part of it, as the paper's repetitive controller
  runs online beside its feedforward.

Signals are deviations about the nominal trajectories (eqs. 6-7): :math:`r_\Delta = r -
x_{nom}`, :math:`e = r_\Delta - \Delta x = r - x_{am}`, so with :math:`r_\Delta` of scaling 1
the error learnt from is
the full-reference error measured on the plant, and the nominal output's own noise cancels.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _libm
from .fixed_point import matvec, quantised
from .ident import ARXModel, PeriodicARXModel, not_a_model


def _periodic(model, period):
    if isinstance(model, ARXModel):
        if period is None:
            raise ValueError("period: needed with a time-invariant model")
        return PeriodicARXModel.from_lti(model, int(period))
    if not isinstance(model, PeriodicARXModel):
        raise ValueError("model: expected an ARXModel or a PeriodicARXModel")
    if period is not None and int(period) != model.period:
        raise ValueError(f"period: {period} differs from the model's period {model.period}")
    return model


def lifted_operator(model, period=None):
    r"""The one-period input-output operator G of an ARX model in periodic steady state.

    For N-periodic input and output deviations the model of each point j (eq. 8, our sign
    convention: :math:`A_j(q^{-1})\, y(k) = B_j(q^{-1})\, u(k-d)` for :math:`k \bmod N = j`)
    gives N linear equations :math:`\mathcal{A} y = \mathcal{B} u` in the N output samples of
    one period, with the samples before the start of the period taken from its end
    (wrap-around). :math:`G = \mathcal{A}^{-1} \mathcal{B}` (N, N): column i is the
    periodic steady-state response to a unit input at the point i, repeated every period.

    Parameters
    ----------
    model : PeriodicARXModel or ARXModel
        The identified model; a time-invariant one needs ``period``.
    period : int, optional
        N, for a time-invariant model (checked against a periodic one).

    Returns
    -------
    numpy.ndarray
        G of shape (N, N), in output units per input unit (m/m).

    Raises
    ------
    ValueError
        For a model of the wrong type or period, coefficients that are not finite, or when the
        model has no unique periodic steady state (``Acal`` singular: a pole of the lifted model
        at 1).

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core import ident, learning
    >>> model = ident.ARXModel(A=np.array([1.0, -0.5]), B=np.array([0.5]), delay=1)
    >>> G = learning.lifted_operator(model, period=8)
    >>> round(float(G.sum(axis=1)[0]), 6)      # the DC gain B(1) / A(1)
    1.0
    """
    model = _periodic(model, period)
    N = model.period
    rows = np.arange(N)
    A_cal = np.zeros((N, N))
    B_cal = np.zeros((N, N))
    for i in range(model.na + 1):
        np.add.at(A_cal, (rows, (rows - i) % N), model.A[:, i])
    for i in range(model.nb + 1):
        np.add.at(B_cal, (rows, (rows - model.delay - i) % N), model.B[:, i])
    if not np.all(np.isfinite(A_cal)) or not np.all(np.isfinite(B_cal)):
        raise ValueError("model: coefficients contain NaN or infinite values")
    cond = np.linalg.cond(A_cal)
    if not np.isfinite(cond) or cond > 1e12:
        raise ValueError(f"model: no unique periodic steady state (condition number {cond:.3g} "
                         f"of the lifted denominator)")
    return np.linalg.solve(A_cal, B_cal)


def _finite_vector(name, value, n):
    arr = np.asarray(value, dtype=float)
    if arr.shape != (n,):
        raise ValueError(f"{name}: expected shape ({n},), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: contains NaN or infinite values")
    return arr


def _check_step(step):
    step = float(step)
    if not (np.isfinite(step) and 0 < step < 2):
        raise ValueError(f"step: must lie in (0, 2), got {step}")
    return step


def harmonic_basis(N, harmonics):
    """The learning band: an orthonormal basis of the N-periodic signals made of the period's
    harmonics 0..``harmonics`` (the mean, then a cosine and a sine for each harmonic).

    With it :class:`NormOptimalILC` learns only inputs within the band: the norm-optimal update
    restricted to the span of the basis (basis-function ILC; van de Wijdeven and Bosgra 2010).
    It is the trial-domain robustness filter of the ILC literature made exact: an input
    component above the band is never learnt, so neither the measured noise nor the model's
    error there can accumulate in it, and the subspace the input lives in is known, which is
    what makes a convergence check on it a certificate (:func:`certificate`).

    Parameters
    ----------
    N : int
        Points of the period, >= 1.
    harmonics : int
        The highest harmonic kept, an integer in 0 .. (N - 1) // 2 (below the Nyquist rate, so
        that every column has its own sine and cosine). For the cam at 10 revolutions a second,
        harmonic h is h x 10 Hz.

    Returns
    -------
    numpy.ndarray, shape (N, 2 harmonics + 1)
        Orthonormal columns: ``F.T @ F`` is the identity.

    Raises
    ------
    ValueError
        ``N`` not a positive integer, ``harmonics`` not an integer in the range above.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core import learning
    >>> F = learning.harmonic_basis(200, 20)
    >>> F.shape, bool(np.allclose(F.T @ F, np.eye(41)))
    ((200, 41), True)
    """
    if isinstance(N, bool) or int(N) != N or N < 1:
        raise ValueError(f"N: must be a positive integer, got {N}")
    N = int(N)
    if isinstance(harmonics, bool) or int(harmonics) != harmonics \
            or not 0 <= harmonics <= (N - 1) // 2:
        raise ValueError(f"harmonics: must be an integer in 0..{(N - 1) // 2}, got {harmonics}")
    k = np.arange(N)
    columns = [np.full(N, 1.0 / np.sqrt(N))]
    for h in range(1, int(harmonics) + 1):
        phase = 2 * np.pi * ((h * k) % N) / N
        columns += [np.sqrt(2.0 / N) * _libm.cos(phase), np.sqrt(2.0 / N) * _libm.sin(phase)]
    return np.column_stack(columns)


def _check_basis(basis, N):
    """``basis`` as an (N, m) array of orthonormal columns, or None."""
    if basis is None:
        return None
    F = np.asarray(basis, dtype=float)
    if F.ndim != 2 or F.shape[0] != N or not 1 <= F.shape[1] <= N or not np.all(np.isfinite(F)):
        raise ValueError(f"basis: expected a finite ({N}, m) matrix with 1 <= m <= {N}, "
                         f"got shape {F.shape}")
    if not np.allclose(F.T @ F, np.eye(F.shape[1]), atol=1e-9):
        raise ValueError("basis: its columns must be orthonormal (harmonic_basis)")
    return F


class NormOptimalILC:
    r"""Norm-optimal learning update with penalties on the input change and the input, and a step.

    .. math::

        du = \gamma\, \arg\min_{du}\; \|e - G\, du\|^2 + \mu \|G\|^2 \|du\|^2
        + \rho \|G\|^2 \|\Delta in + du\|^2,

    i.e. without bounds :math:`du = \gamma\, (G^T G + (\mu + \rho) \|G\|^2 I)^{-1} (G^T e -
    \rho \|G\|^2 \Delta in)`, with :math:`\gamma` the ``step`` (module docstring). Beyond the
    paper.

    Parameters
    ----------
    G : array_like, shape (N, N)
        The lifted one-period operator of the model (:func:`lifted_operator`).
    mu : float, optional
        Penalty on the input change relative to :math:`\|G\|^2` (the squared largest singular
        value); > 0 (default 1e-2). Small values learn fast in the directions the model knows
        little about.
    step : float, optional
        Step size gamma in (0, 2) (default 0.5); with an exact model and ``rho = 0`` the error
        contracts for any such step.
    rho : float, optional
        Penalty on the input deviation itself, relative to :math:`\|G\|^2`; >= 0 (default 0). It
        keeps the input from growing in directions where the plant has (almost) no gain, where
        the learning would otherwise push on without return, at the price of leaving the error
        in those directions; it makes the learning loop strictly contracting on its model.
    bounds : tuple of (array_like or float), optional
        ``(lower, upper)`` limits on the total input deviation after the update; the update is
        then the bounded least-squares solution (:func:`scipy.optimize.lsq_linear`) scaled by
        the step. Scalars apply to every sample. With a ``basis`` the change stays in the band:
        the minimiser over :math:`du = F a` under the bounds (a quadratic programme,
        :func:`scipy.optimize.minimize` with SLSQP), the step moved to the nearest one that
        keeps the input within them.
    basis : array_like, shape (N, m), optional
        Orthonormal columns F spanning the inputs that are learnt (:func:`harmonic_basis`: the
        learning band). The update is then the minimiser over :math:`du = F a`: :math:`K = F
        (F^T G^T G F + (\mu + \rho) \|G\|^2 I)^{-1} F^T G^T` and :math:`L = \rho \|G\|^2 F
        (\dots)^{-1} F^T`; an input that starts in the span stays in it. Default None: every
        input (no band).

    Attributes
    ----------
    G : numpy.ndarray, shape (N, N)
        The model's operator.
    N : int
        The period.
    mu, rho, step : float
        The parameters given.
    norm : float
        :math:`\|G\|`, the largest singular value of G.
    penalty : float
        :math:`\mu \|G\|^2`.
    input_penalty : float
        :math:`\rho \|G\|^2`.
    gain : numpy.ndarray, shape (N, N)
        K of the unbounded update :math:`du = \gamma\, (K e - L\, \Delta in)`.
    leak : numpy.ndarray, shape (N, N)
        L of the unbounded update.
    bounds : tuple of numpy.ndarray or None
        ``(lower, upper)``, each of shape (N,), or None.
    basis : numpy.ndarray, shape (N, m), or None
        The band's basis F, or None.

    Raises
    ------
    ValueError
        G an identified model (pass :func:`lifted_operator` of it) or not a finite square
        matrix or zero, mu <= 0, rho < 0, step outside (0, 2), or bounds
        with lower > upper or NaN.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core import learning
    >>> law = learning.NormOptimalILC(np.eye(3), mu=1e-2, step=1.0)
    >>> np.round(law.update(np.zeros(3), np.array([1.0, 0.0, -1.0])), 3)
    array([ 0.99,  0.  , -0.99])
    """

    def __init__(self, G, mu=1e-2, step=0.5, rho=0.0, bounds=None, basis=None):
        G = np.asarray(not_a_model("G", G, "learning.lifted_operator(model)"), dtype=float)
        if G.ndim != 2 or G.shape[0] != G.shape[1] or G.shape[0] < 1:
            raise ValueError(f"G: expected a square (N, N) matrix, got shape {G.shape}")
        if not np.all(np.isfinite(G)):
            raise ValueError("G: contains NaN or infinite values")
        if not (np.isfinite(mu) and mu > 0):
            raise ValueError(f"mu: must be > 0, got {mu}")
        if not (np.isfinite(rho) and rho >= 0):
            raise ValueError(f"rho: must be >= 0, got {rho}")
        self.G = G
        self.N = G.shape[0]
        self.mu = float(mu)
        self.rho = float(rho)
        self.step = _check_step(step)
        self.norm = float(np.linalg.norm(G, 2))
        if self.norm == 0:
            raise ValueError("G: is zero; the model has no gain to learn with")
        self.penalty = self.mu * self.norm * self.norm          # on the change du
        self.input_penalty = self.rho * self.norm * self.norm   # on delta_in + du
        self.basis = _check_basis(basis, self.N)
        F = np.eye(self.N) if self.basis is None else self.basis
        GF = G @ F
        inverse = np.linalg.inv(GF.T @ GF + (self.penalty + self.input_penalty)
                                * np.eye(F.shape[1]))
        # K from the error and L from the input itself, stored as the rig's real-time target
        # holds them (ehlib.core.fixed_point.quantised): the same gains on every machine
        if self.basis is None:
            self.gain = quantised(inverse @ G.T)
            self.leak = quantised(self.input_penalty * inverse)
        else:
            self.gain = quantised(F @ inverse @ GF.T)
            self.leak = quantised(self.input_penalty * (F @ inverse @ F.T))
        self.bounds = None
        if bounds is not None:
            try:
                lower, upper = bounds
                lower = np.broadcast_to(np.asarray(lower, float), (self.N,)).copy()
                upper = np.broadcast_to(np.asarray(upper, float), (self.N,)).copy()
            except (TypeError, ValueError) as exc:
                raise ValueError(f"bounds: expected (lower, upper), each a number or {self.N} "
                                 f"values: {exc}") from None
            if np.any(np.isnan(lower)) or np.any(np.isnan(upper)) or np.any(lower >= upper):
                raise ValueError("bounds: expected (lower, upper) with lower < upper, no NaN")
            self.bounds = (lower, upper)

    def contraction(self):
        r"""With ``rho = 0``: the factor by which each singular direction of the error shrinks
        per update on the model itself, :math:`1 - \gamma s^2 / (s^2 + \mu \|G\|^2)`, in the
        order of
        the singular values s, largest s first (so the smallest factor first);
        all lie in (1 - step, 1]."""
        if self.rho:
            raise ValueError("rho: the contraction factors hold for rho = 0 only; use "
                             "spectral_radius() for a law with an input penalty")
        if self.basis is not None:
            raise ValueError("basis: the contraction factors are for a law without a band; use "
                             "spectral_radius(), which is restricted to the band")
        s = np.linalg.svd(self.G, compute_uv=False)
        return 1.0 - self.step * np.square(s) / (np.square(s) + self.penalty)

    def spectral_radius(self, G=None, step=None):
        r"""Spectral radius of the trial-to-trial map of the input, :math:`I - \gamma\, (K G +
        L)`.

        ``K`` and ``L`` are this law's gains from the error and from the input; ``G`` the
        plant's lifted operator (default the law's own model). The input (and with it the error)
        converges on that plant if and only if the radius is below 1: the trial-domain
        counterpart of the lifted test of eq. (16). With ``G`` from a model identified on other
        data it tells whether the learning survives the model's error. With ``rho = 0`` and the
        own model it is 1 up to rounding for directions the model has no gain in.

        With a band (``basis`` F) the map is restricted to the inputs that are learnt,
        :math:`I - \gamma\, F^T (K G + L) F`: every input the learning produces lies in the span of
        F, so that is all the map acts on, and the radius certifies convergence of the whole learnt
        input."""
        return float(np.max(_libm.cabs(np.linalg.eigvals(self.trial_map(G, step)))))

    def trial_map(self, G=None, step=None):
        r"""The trial-to-trial map of the learnt input on a plant ``G``: :math:`I - \gamma\,
        (K G + L)`, or with a band its restriction :math:`I - \gamma\, F^T (K G + L) F` to the
        band's coordinates
        (:meth:`spectral_radius`). Its 2-norm below 1 is the condition for the input's
        distance to its limit to fall monotonically, trial by trial."""
        G = self.G if G is None else np.asarray(G, dtype=float)
        if G.shape != self.G.shape or not np.all(np.isfinite(G)):
            raise ValueError(f"G: expected a finite ({self.N}, {self.N}) matrix")
        step = self.step if step is None else _check_step(step)
        M = self.gain @ G + self.leak
        if self.basis is None:
            return np.eye(self.N) - step * M
        F = self.basis
        return np.eye(F.shape[1]) - step * (F.T @ M @ F)

    def update(self, delta_in, e, step=None):
        """The new input deviation ``delta_in + du`` from the current one and the error ``e``.

        ``step`` overrides the law's step size for this update (a decreasing schedule)."""
        delta_in = _finite_vector("delta_in", delta_in, self.N)
        e = _finite_vector("e", e, self.N)
        step = self.step if step is None else _check_step(step)
        if self.bounds is None:
            return delta_in + step * (matvec(self.gain, e) - matvec(self.leak, delta_in))
        lower, upper = self.bounds
        # optional: scipy.optimize only for a law with input bounds
        from scipy.optimize import lsq_linear, minimize

        if self.basis is not None:
            F = self.basis
            GF = self.G @ F
            H = GF.T @ GF + (self.penalty + self.input_penalty) * np.eye(F.shape[1])
            g = GF.T @ e - self.input_penalty * (F.T @ delta_in)
            start = np.linalg.solve(H, g)
            if np.all(delta_in + F @ start >= lower) and np.all(delta_in + F @ start <= upper):
                a = start
            else:
                found = minimize(lambda x: 0.5 * x @ H @ x - g @ x, np.zeros(F.shape[1]),
                                 jac=lambda x: H @ x - g, method="SLSQP",
                                 constraints=[{"type": "ineq", "fun": lambda x: delta_in + F @ x
                                               - lower, "jac": lambda x: F},
                                              {"type": "ineq", "fun": lambda x: upper - delta_in
                                               - F @ x, "jac": lambda x: -F}],
                                 options={"maxiter": 200, "ftol": 1e-14})
                a = found.x
                slack = min(np.min(delta_in + F @ a - lower), np.min(upper - delta_in - F @ a))
                if slack < -1e-9 * max(np.max(np.abs(upper - lower)), 1e-300):
                    raise ValueError("bounds: no input of the band keeps within the bounds from "
                                     "this input (a wider band, or wider bounds)")
            du = F @ a
            return delta_in + _feasible_step(delta_in, du, step, lower, upper) * du
        eye = np.eye(self.N)
        stacked = np.vstack([self.G, np.sqrt(self.penalty) * eye,
                             np.sqrt(self.input_penalty) * eye])
        target = np.concatenate([e, np.zeros(self.N), -np.sqrt(self.input_penalty) * delta_in])
        # the change that brings the input within bounds (an input outside is pulled back), then
        # the step; a step above 1 could overshoot the bounds, so the result is clipped to them
        du = lsq_linear(stacked, target, bounds=(lower - delta_in, upper - delta_in)).x
        return np.clip(delta_in + step * du, lower, upper)


def _feasible_step(x, du, step, lower, upper):
    """The step nearest ``step`` that keeps ``x + step du`` within the bounds, given that the
    step 1 does (the feasible steps along the change are an interval holding 1)."""
    low, high = -np.inf, np.inf
    for bound, sign in ((lower, 1.0), (upper, -1.0)):
        slack = sign * (x - bound)                     # >= 0 where x is within the bound
        rate = sign * du
        with np.errstate(divide="ignore", invalid="ignore"):
            t = -slack / rate
        high = min(high, np.min(t[rate < 0], initial=np.inf))
        low = max(low, np.max(t[rate > 0], initial=-np.inf))
    return float(np.clip(step, min(low, 1.0), max(high, 1.0)))


class OnlineLearning:
    r"""Learning from the last period while the plant runs, on top of a fixed input (beyond the
    paper).

    After each period k the correction of the next one is :math:`v_{k+1} = forget\; v_k +
    gain\; K e_k`, with :math:`K = (G^T G + \mu \|G\|^2 I)^{-1} G^T` the error gain of a
    :class:`NormOptimalILC` (the same learning direction as the trial-to-trial learning) and
    :math:`e_k` the error of period k. The input applied in period k is the fixed input plus
    :math:`v_k`. ``forget < 1`` bounds what the
    loop accumulates (a leaky integrator, the ``Q`` of a repetitive controller); ``gain`` is the
    step. On a plant whose lifted operator is ``G`` the corrections follow
    :math:`v_{k+1} = (forget\; I - gain\; K G)\, v_k + gain\; K (r_\Delta - G u - noise)`:
    the loop is stable
    if and only if :meth:`spectral_radius` of that plant is below 1 (periodic steady state within a
    period assumed, as for eq. 16's lifted test; the transient across the period boundary is not
    in it).

    Parameters
    ----------
    K : array_like, shape (N, N)
        The error gain (``NormOptimalILC.gain``).
    gain : float
        Step from the last period's error, in (0, 2).
    forget : float, optional
        Factor on the previous correction, in (0, 1] (default 0.9).
    basis : array_like, shape (N, m), optional
        The learning band of the law ``K`` comes from (:attr:`NormOptimalILC.basis`), for the
        stability check restricted to it; None (default) checks every direction.

    Raises
    ------
    ValueError
        ``K`` an identified model or not a finite square matrix, ``gain`` outside (0, 2),
        ``forget`` outside (0, 1].

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core import ident, learning
    >>> model = ident.ARXModel(A=np.array([1.0, -0.5]), B=np.array([0.5, 0.25]), delay=1)
    >>> G = learning.lifted_operator(model, 50)
    >>> law = learning.NormOptimalILC(G, mu=1e-3, step=0.5)
    >>> online = learning.OnlineLearning(law.gain, gain=0.5, forget=0.9)
    >>> round(online.spectral_radius(G), 3)          # on its own model: below 1
    0.437
    >>> e = np.ones(50)
    >>> v = online.update(np.zeros(50), e)           # the first correction: gain K e
    >>> bool(np.allclose(v, 0.5 * law.gain @ e))
    True
    """

    def __init__(self, K, gain, forget=0.9, basis=None):
        K = np.asarray(not_a_model("K", K, "the gain of a NormOptimalILC: law.gain"), dtype=float)
        if K.ndim != 2 or K.shape[0] != K.shape[1] or not np.all(np.isfinite(K)):
            raise ValueError(f"K: expected a finite square matrix, got shape {K.shape}")
        self.basis = _check_basis(basis, K.shape[0])
        gain, forget = float(gain), float(forget)
        if not (np.isfinite(gain) and 0 < gain < 2):
            raise ValueError(f"gain: must lie in (0, 2), got {gain}")
        if not (np.isfinite(forget) and 0 < forget <= 1):
            raise ValueError(f"forget: must lie in (0, 1], got {forget}")
        self.K, self.gain, self.forget = quantised(K), gain, forget
        self.N = K.shape[0]

    def update(self, v, e):
        """The correction of the next period from this one's correction ``v`` and error ``e``."""
        v = _finite_vector("v", v, self.N)
        e = _finite_vector("e", e, self.N)
        return self.forget * v + self.gain * matvec(self.K, e)

    def spectral_radius(self, G):
        r"""Spectral radius of :math:`forget\; I - gain\; K G`, the period-to-period map of the
        correction on a plant with lifted operator ``G`` (below 1: stable). With a band
        (``basis`` F, the learning law's, whose K maps into its span) the map restricted to it,
        :math:`forget\; I - gain\; F^T K G F`: the correction never leaves the band."""
        G = np.asarray(G, dtype=float)
        if G.shape != self.K.shape or not np.all(np.isfinite(G)):
            raise ValueError(f"G: expected a finite ({self.N}, {self.N}) matrix")
        if self.basis is None:
            T = self.forget * np.eye(self.N) - self.gain * (self.K @ G)
        else:
            F = self.basis
            T = self.forget * np.eye(F.shape[1]) - self.gain * (F.T @ self.K @ G @ F)
        return float(np.max(_libm.cabs(np.linalg.eigvals(T))))


def simulate_on_model(law, r_delta, steps=None):
    """The learning run on the law's own model: the error before each trial and after the last.

    Starting from a zero input deviation, ``u <- law.update(u, r_delta - G u, step)`` for each
    step of ``steps`` (default: ten of the law's own). Returns an array (trials + 1, N): what
    the offline simulation of the learning predicts, to set beside the rig (Figure 9's role for
    the repetitive controller).

    Parameters
    ----------
    law : NormOptimalILC
        The update rule; its ``G`` is the model simulated.
    r_delta : array_like, shape (N,)
        The perturbed reference, finite.
    steps : array_like, optional
        One step size in (0, 2) per trial (:func:`step_schedule`); its length is the number of
        trials (default ``[law.step] * 10``).

    Returns
    -------
    numpy.ndarray, shape (trials + 1, N)
        Row t is the error ``r_delta - G u`` before the trial t; the last row the error after the
        last update.

    Raises
    ------
    ValueError
        ``r_delta`` not N finite values, or a step outside (0, 2).

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core import ident, learning
    >>> model = ident.ARXModel(A=np.array([1.0, -0.5]), B=np.array([0.5, 0.25]), delay=1)
    >>> law = learning.NormOptimalILC(learning.lifted_operator(model, 50), mu=1e-3, step=0.5)
    >>> r_delta = 1e-4 * np.sin(2 * np.pi * np.arange(50) / 50)
    >>> errors = learning.simulate_on_model(law, r_delta)
    >>> errors.shape
    (11, 50)
    >>> np.round(1e6 * np.sqrt(np.mean(errors ** 2, axis=1))[:4], 3)   # RMS, micrometres
    array([70.711, 35.392, 17.714,  8.866])
    """
    r_delta = _finite_vector("r_delta", r_delta, law.N)
    steps = np.full(10, law.step) if steps is None else np.asarray(steps, dtype=float)
    u = np.zeros(law.N)
    errors = [r_delta.copy()]
    for step in steps:
        u = law.update(u, errors[-1], step=step)
        errors.append(r_delta - law.G @ u)
    return np.array(errors)


@dataclass
class LearningResult:
    """One run of the cycle-batch learning loop; arrays (n_cycles, N) in deviation units (m).

    ``inputs`` (n_trials + 1, N) holds the input of each trial and, last, the input after the
    final update (not yet applied); ``trial_errors`` (n_trials, N) the averaged error each update
    used.
    """

    error: np.ndarray
    output: np.ndarray
    input: np.ndarray
    inputs: np.ndarray
    trial_errors: np.ndarray
    hold: int

    @property
    def n_cycles(self):
        return self.error.shape[0]

    @property
    def n_trials(self):
        return self.trial_errors.shape[0]

    @property
    def final_input(self):
        """The input after the last update: what the next nominal would be built from."""
        return self.inputs[-1]

    def trial_rms(self):
        """RMS of each trial's averaged error (n_trials,)."""
        return np.sqrt(np.mean(np.square(self.trial_errors), axis=1))

    def best_trial(self, window=5):
        """The trial whose error, as a running median over ``window`` neighbouring trials, was
        lowest on the plant. The median makes the choice robust to single noisy trials; taking
        the best rather than the last input guards against a learning that wanders off late (the
        model's direction wrong far from where it was identified). Its input is
        ``inputs[best_trial()]``."""
        return int(np.argmin(self.running_median(window)))

    def running_median(self, window=5):
        """Each trial's RMS error on the plant as the median over ``window`` neighbouring trials
        (fewer at the ends): what :meth:`best_trial` chooses by."""
        if int(window) != window or window < 1:
            raise ValueError(f"window: must be a positive integer, got {window}")
        rms = self.trial_rms()
        half = int(window) // 2
        return np.array([np.median(rms[max(0, t - half):t + half + 1]) for t in range(rms.size)])


def step_schedule(first, last, trials):
    """Step sizes falling linearly from ``first`` to ``last`` over ``trials`` updates.

    Far from the noise floor a large step learns fast; near it every update also feeds the
    measured noise back into the input, and the repeatable error it leaves grows with the step
    (about ``sqrt(step / (2 - step))`` times the noise of one averaged trial for an exact model).
    A falling step averages that noise out (stochastic approximation).

    Parameters
    ----------
    first, last : float
        The steps of the first and of the last update, each in (0, 2).
    trials : int
        Number of updates, >= 1 (with one, the schedule is ``[first]``).

    Returns
    -------
    numpy.ndarray, shape (trials,)
        The step of each update.

    Raises
    ------
    ValueError
        A step outside (0, 2), or ``trials`` not a positive integer.

    Examples
    --------
    >>> from ehlib.core import learning
    >>> learning.step_schedule(1.0, 0.2, 5)
    array([1. , 0.8, 0.6, 0.4, 0.2])
    >>> learning.step_schedule(1.0, 0.2, 1)
    array([1.])
    """
    first, last = _check_step(first), _check_step(last)
    if int(trials) != trials or trials < 1:
        raise ValueError(f"trials: must be a positive integer, got {trials}")
    return np.linspace(first, last, int(trials)) if trials > 1 else np.array([first])


def run_learning(advance, law, r_delta, trials, hold=3, delta_in=None, steps=None):
    """The cycle-batch learning loop on a plant ``advance(k0, delta_in) -> delta_x``.

    Each trial applies the current input deviation for ``hold`` periods; the error
    ``e = r_delta - delta_x`` of the periods after the first (which carry the transient of the
    change) is averaged and passed to ``law.update``. With ``hold = 1`` the single period is used.

    Parameters
    ----------
    advance : callable
        ``advance(k0, delta_in_block)`` applies a block of input deviations from sample ``k0``
        on and returns the output deviations (:func:`ehlib.core.repetitive.rig_deviation_plant`,
        :func:`ehlib.core.repetitive.model_plant`, or your hardware).
    law : NormOptimalILC
        The update rule.
    r_delta : array_like, shape (N,)
        The perturbed reference.
    trials : int
        Number of updates (>= 1); the plant runs ``trials * hold`` periods.
    hold : int
        Periods each input is held (>= 1).
    delta_in : array_like, shape (N,), optional
        The first input deviation (default zero).
    steps : array_like, optional
        One step size per trial (:func:`step_schedule`); default the law's own step.

    Returns
    -------
    LearningResult

    Raises
    ------
    ValueError
        Shapes that do not match ``law.N``, NaN, ``trials`` or ``hold`` below 1, ``steps`` not
        of shape (trials,), a step outside (0, 2) (checked at that trial's update, after the
        plant has run the trial).

    Examples
    --------
    On the model itself (in periodic steady state after the first period of each trial) the
    loop reproduces :func:`simulate_on_model`:

    >>> import numpy as np
    >>> from ehlib.core import ident, learning, repetitive
    >>> model = ident.ARXModel(A=np.array([1.0, -0.5]), B=np.array([0.5, 0.25]), delay=1)
    >>> law = learning.NormOptimalILC(learning.lifted_operator(model, 50), mu=1e-3, step=0.5)
    >>> r_delta = 1e-4 * np.sin(2 * np.pi * np.arange(50) / 50)
    >>> plant = repetitive.model_plant(model, 4 * 3 * 50)
    >>> res = learning.run_learning(plant, law, r_delta, trials=4, hold=3)
    >>> res.error.shape, res.inputs.shape, res.trial_errors.shape
    ((12, 50), (5, 50), (4, 50))
    >>> np.round(1e6 * res.trial_rms(), 3)                             # micrometres
    array([70.711, 35.392, 17.714,  8.866])
    >>> predicted = learning.simulate_on_model(law, r_delta)[:4]
    >>> bool(np.allclose(res.trial_errors, predicted, rtol=0, atol=1e-12))     # m
    True
    """
    N = law.N
    r_delta = _finite_vector("r_delta", r_delta, N)
    u = np.zeros(N) if delta_in is None else _finite_vector("delta_in", delta_in, N)
    if int(trials) != trials or trials < 1:
        raise ValueError(f"trials: must be a positive integer, got {trials}")
    if int(hold) != hold or hold < 1:
        raise ValueError(f"hold: must be a positive integer, got {hold}")
    trials, hold = int(trials), int(hold)
    if steps is None:
        steps = np.full(trials, law.step)
    steps = np.asarray(steps, dtype=float)
    if steps.shape != (trials,):
        raise ValueError(f"steps: expected one step per trial ({trials}), got shape {steps.shape}")
    for step in steps:                      # all checked before the plant runs a trial
        _check_step(step)
    n_cycles = trials * hold
    y = np.zeros((n_cycles, N))
    u_all = np.zeros((n_cycles, N))
    inputs = [u.copy()]
    used = []
    for t in range(trials):
        k0 = t * hold * N
        block = np.tile(u, hold)
        y[t * hold:(t + 1) * hold] = np.asarray(advance(k0, block)).reshape(hold, N)
        u_all[t * hold:(t + 1) * hold] = u
        e = r_delta - y[t * hold:(t + 1) * hold]
        e_mean = e[1:].mean(axis=0) if hold > 1 else e[0]
        used.append(e_mean)
        u = law.update(u, e_mean, step=steps[t])
        inputs.append(u.copy())
    error = r_delta[None, :] - y
    return LearningResult(error=error, output=y, input=u_all, inputs=np.array(inputs),
                          trial_errors=np.array(used), hold=hold)


@dataclass
class Certificate:
    """What the learning's convergence check on a model certifies (:func:`certificate`).

    ``radius`` and ``norm`` are the largest spectral radius and 2-norm of the trial-to-trial map
    of the learnt input (:meth:`NormOptimalILC.trial_map`, restricted to the band when there is
    one) over the step sizes of the schedule, on the model ``G`` given; ``dimension`` the
    dimension of the subspace the input is learnt in (N without a band). ``input_peak`` is the
    largest absolute input of the trials simulated on ``G`` from no input (m), ``noise_peak``
    three standard deviations of the largest point's input that the measured noise adds by the
    last trial (m), for noise independent from trial to trial.
    """

    radius: float
    norm: float
    dimension: int
    input_peak: float
    noise_peak: float

    @property
    def certified(self):
        """True when the radius is below 1: on ``G`` the learnt input converges."""
        return bool(self.radius < 1)

    @property
    def input_bound(self):
        """``input_peak + noise_peak``: how far the input can go on ``G`` with that noise, m."""
        return self.input_peak + self.noise_peak


def certificate(law, G, r_delta, steps, noise_rms=0.0):
    """The convergence check of a learning law on a model it was not designed on.

    On the model ``G`` (the lifted operator of the model identified from an independent run):
    the spectral radius and 2-norm of the trial map of the learnt input, restricted to the band
    (``law.basis``) if the law has one, for each step of ``steps`` (the largest is reported; as
    ``|1 - s lambda|`` is convex in s, the schedule's first and last steps bound the rest); and
    the input the trials reach on ``G``: ``a <- (I - s X) a + s F^T K r_delta`` from a = 0 with
    ``X = F^T (K G + L) F``, and three standard deviations of the input that independent noise
    of ``noise_rms`` at each point of each trial's error adds, its covariance propagated through
    the same map (``S <- T S T^T + s^2 noise_rms^2 F^T K K^T F``).

    Without a band the radius is 1 up to rounding (the directions the model cannot move are
    never corrected and never decay), so it certifies nothing; with one, below 1 certifies that
    the whole learnt input converges on ``G``. Not covered: the difference between ``G`` and
    the plant (a second model is a sample of it, not a bound), noise correlated from trial to
    trial (the rig's slowly drifting supply), and the bounds of a bounded law.

    Parameters
    ----------
    law : NormOptimalILC
        The learning law (its gain, leak and band).
    G : array_like, shape (N, N)
        The model checked on.
    r_delta : array_like, shape (N,)
        The perturbed reference learnt.
    steps : array_like
        The step of each trial (:func:`step_schedule`), each in (0, 2).
    noise_rms : float, optional
        Standard deviation of each point of one trial's measured error, m, >= 0 (default 0).

    Returns
    -------
    Certificate

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core import ident, learning
    >>> model = ident.ARXModel(A=np.array([1.0, -0.5]), B=np.array([0.5, 0.25]), delay=1)
    >>> G = learning.lifted_operator(model, 50)
    >>> r = 1e-4 * np.sin(2 * np.pi * np.arange(50) / 50)
    >>> banded = learning.NormOptimalILC(G, basis=learning.harmonic_basis(50, 5))
    >>> c = learning.certificate(banded, 1.1 * G, r, learning.step_schedule(0.5, 0.1, 20))
    >>> c.certified, c.dimension, round(c.radius, 3)
    (True, 11, 0.892)
    """
    G = np.asarray(G, dtype=float)
    law.trial_map(G)                                       # checks G
    r_delta = _finite_vector("r_delta", r_delta, law.N)
    steps = np.asarray(steps, dtype=float).ravel()
    if steps.size < 1:
        raise ValueError("steps: expected at least one step")
    for s in steps:
        _check_step(s)
    if not (np.isfinite(noise_rms) and noise_rms >= 0):
        raise ValueError(f"noise_rms: must be finite and >= 0, got {noise_rms}")
    F = np.eye(law.N) if law.basis is None else law.basis
    maps = {float(s): law.trial_map(G, s) for s in (steps.max(), steps.min())}
    radius = max(float(np.max(_libm.cabs(np.linalg.eigvals(T)))) for T in maps.values())
    norm = max(float(np.linalg.norm(T, 2)) for T in maps.values())
    FK = F.T @ law.gain                                    # (m, N): the learnt coordinates
    X = F.T @ (law.gain @ G + law.leak) @ F
    drive = FK @ r_delta
    QQ = noise_rms * noise_rms * (FK @ FK.T)
    a = np.zeros(F.shape[1])
    S = np.zeros((F.shape[1], F.shape[1]))
    peak = 0.0
    eye = np.eye(F.shape[1])
    for s in steps:
        T = eye - s * X
        a = T @ a + s * drive
        S = T @ S @ T.T + s * s * QQ
        peak = max(peak, float(np.max(np.abs(F @ a))))
    spread = float(np.sqrt(max(np.max(np.einsum("ij,jk,ik->i", F, S, F)), 0.0)))
    return Certificate(radius=radius, norm=norm, dimension=int(F.shape[1]), input_peak=peak,
                       noise_peak=3.0 * spread)
