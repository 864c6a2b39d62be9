"""Learning control from the measured error, with the periodic model as the learning direction.

Beyond the paper. The paper learns *online* with the repetitive controller of eq. (15) and
computes its feedforward by simulating that controller on the identified model. Here the
identified model is used only to say *in which direction* to change the input; how far the
error has to go is measured on the plant itself. This is norm-optimal iterative learning control
(Amann, Owens and Rogers 1996; Owens 2016; the ``OptimizationILC`` of IterativeLearningControl2.jl)
written for a linear *periodic* model and a plant that runs continuously, cycle after cycle.

The pieces, each one small function or object:

* :func:`lifted_operator` -- the one-period operator ``G`` of a periodic (or time-invariant) ARX
  model in periodic steady state, ``delta_x = G delta_in`` for N-periodic signals. It is the
  lifted system of eq. (16) seen from input to output, with the wrap-around from the end of one
  period to the start of the next included.
* :class:`NormOptimalILC` -- one update rule::

      delta_in  <-  delta_in + gamma (G^T G + mu ||G||^2 I)^-1 G^T e

  the minimiser of ``||e - G du||^2 + mu ||G||^2 ||du||^2`` (the input change ``du`` penalised
  by ``mu`` relative to the largest gain), taken with the step size ``gamma`` in (0, 2). With an
  exact ``G`` the error then contracts in every direction, by ``1 - gamma s^2 / (s^2 + mu
  ||G||^2)`` for a singular value ``s``: it never grows. With ``bounds`` the minimisation is
  solved under ``lower <= delta_in + du <= upper`` by :func:`scipy.optimize.lsq_linear` (the
  constrained ILC of the literature).
* :func:`run_learning` -- the cycle-batch loop on any plant ``advance(k0, delta_in)`` (the rig
  about its nominal trajectories through :func:`ehlib.repetitive.rig_deviation_plant`, a model
  through :func:`ehlib.repetitive.model_plant`, or hardware): hold the input for ``hold``
  periods, average the error of the periods after the first (the transient), update, repeat.
* :class:`OnlineLearning` -- the same gain applied *while the plant runs*, from one period to
  the next, on top of a fixed input: ``v <- forget v + gain K e`` after every period. The rig's
  non-repeatable error is correlated from one revolution to the next (its supply drifts slowly),
  so learning from the last revolution follows part of it, as the paper's repetitive controller
  runs online beside its feedforward.

Signals are deviations about the nominal trajectories (eqs. 6-7): ``r_delta = r - x_nom``,
``e = r_delta - delta_x = r - x_am``, so with ``r_delta`` of scaling 1 the error learnt from is
the full-reference error measured on the plant, and the nominal output's own noise cancels.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .ident import ARXModel, PeriodicARXModel
from .target import matvec, stored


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
    """The one-period input-output operator G of an ARX model in periodic steady state.

    For N-periodic input and output deviations the model of each point j (eq. 8, our sign
    convention: ``A_j(q^-1) y(k) = B_j(q^-1) u(k-d)`` for k mod N = j) gives N linear equations
    ``Acal y = Bcal u`` in the N output samples of one period, with the samples before the start
    of the period taken from its end (wrap-around). ``G = Acal^-1 Bcal`` (N, N): column i is the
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
    >>> from ehlib import ident, learning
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


class NormOptimalILC:
    """Norm-optimal learning update with penalties on the input change and the input, and a step.

    ``du = step * argmin ||e - G du||^2 + mu ||G||^2 ||du||^2 + rho ||G||^2 ||delta_in + du||^2``,
    i.e. without bounds ``du = step (G^T G + (mu + rho) ||G||^2 I)^-1 (G^T e - rho ||G||^2
    delta_in)`` (module docstring). Beyond the paper.

    Parameters
    ----------
    G : array_like, shape (N, N)
        The lifted one-period operator of the model (:func:`lifted_operator`).
    mu : float, optional
        Penalty on the input change relative to ``||G||^2`` (the squared largest singular
        value); > 0 (default 1e-2). Small values learn fast in the directions the model knows
        little about.
    step : float, optional
        Step size gamma in (0, 2) (default 0.5); with an exact model and ``rho = 0`` the error
        contracts for any such step.
    rho : float, optional
        Penalty on the input deviation itself, relative to ``||G||^2``; >= 0 (default 0). It
        keeps the input from growing in directions where the plant has (almost) no gain, where
        the learning would otherwise push on without return, at the price of leaving the error
        in those directions; it makes the learning loop strictly contracting on its model.
    bounds : tuple of (array_like or float), optional
        ``(lower, upper)`` limits on the total input deviation after the update; the update is
        then the bounded least-squares solution (:func:`scipy.optimize.lsq_linear`) scaled by
        the step. Scalars apply to every sample.

    Attributes
    ----------
    G : numpy.ndarray, shape (N, N)
        The model's operator.
    N : int
        The period.
    mu, rho, step : float
        The parameters given.
    norm : float
        ``||G||``, the largest singular value of G.
    penalty, input_penalty : float
        ``mu ||G||^2`` and ``rho ||G||^2``.
    gain, leak : numpy.ndarray, shape (N, N)
        K and L of the unbounded update ``du = step (K e - L delta_in)``.
    bounds : tuple of numpy.ndarray or None
        ``(lower, upper)``, each of shape (N,), or None.

    Raises
    ------
    ValueError
        G not a finite square matrix or zero, mu <= 0, rho < 0, step outside (0, 2), or bounds
        with lower > upper or NaN.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib import learning
    >>> law = learning.NormOptimalILC(np.eye(3), mu=1e-2, step=1.0)
    >>> np.round(law.update(np.zeros(3), np.array([1.0, 0.0, -1.0])), 3)
    array([ 0.99,  0.  , -0.99])
    """

    def __init__(self, G, mu=1e-2, step=0.5, rho=0.0, bounds=None):
        G = np.asarray(G, dtype=float)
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
        self.penalty = self.mu * self.norm ** 2          # on the change du
        self.input_penalty = self.rho * self.norm ** 2   # on delta_in + du
        inverse = np.linalg.inv(G.T @ G + (self.penalty + self.input_penalty) * np.eye(self.N))
        # K from the error and L from the input itself, stored as the rig's real-time target
        # holds them (ehlib.target.stored): the same gains on every machine
        self.gain = stored(inverse @ G.T)
        self.leak = stored(self.input_penalty * inverse)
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
        """With ``rho = 0``: the factor by which each singular direction of the error shrinks
        per update on the model itself, ``1 - step s^2 / (s^2 + mu ||G||^2)``, in the order of
        the singular values s, largest s first (so the smallest factor first);
        all lie in (1 - step, 1]."""
        if self.rho:
            raise ValueError("rho: the contraction factors hold for rho = 0 only; use "
                             "spectral_radius() for a law with an input penalty")
        s = np.linalg.svd(self.G, compute_uv=False)
        return 1.0 - self.step * s ** 2 / (s ** 2 + self.penalty)

    def spectral_radius(self, G=None, step=None):
        """Spectral radius of the trial-to-trial map of the input, ``I - step (K G + L)``.

        ``K`` and ``L`` are this law's gains from the error and from the input; ``G`` the
        plant's lifted operator (default the law's own model). The input (and with it the error)
        converges on that plant if and only if the radius is below 1: the trial-domain
        counterpart of the lifted test of eq. (16). With ``G`` from a model identified on other
        data it tells whether the learning survives the model's error. With ``rho = 0`` and the
        own model it is 1 up to rounding for directions the model has no gain in."""
        G = self.G if G is None else np.asarray(G, dtype=float)
        if G.shape != self.G.shape or not np.all(np.isfinite(G)):
            raise ValueError(f"G: expected a finite ({self.N}, {self.N}) matrix")
        step = self.step if step is None else _check_step(step)
        T = np.eye(self.N) - step * (self.gain @ G + self.leak)
        return float(np.max(np.abs(np.linalg.eigvals(T))))

    def update(self, delta_in, e, step=None):
        """The new input deviation ``delta_in + du`` from the current one and the error ``e``.

        ``step`` overrides the law's step size for this update (a decreasing schedule)."""
        delta_in = _finite_vector("delta_in", delta_in, self.N)
        e = _finite_vector("e", e, self.N)
        step = self.step if step is None else _check_step(step)
        if self.bounds is None:
            return delta_in + step * (matvec(self.gain, e) - matvec(self.leak, delta_in))
        from scipy.optimize import lsq_linear

        lower, upper = self.bounds
        eye = np.eye(self.N)
        stacked = np.vstack([self.G, np.sqrt(self.penalty) * eye,
                             np.sqrt(self.input_penalty) * eye])
        target = np.concatenate([e, np.zeros(self.N), -np.sqrt(self.input_penalty) * delta_in])
        # the change that brings the input within bounds (an input outside is pulled back), then
        # the step; a step above 1 could overshoot the bounds, so the result is clipped to them
        du = lsq_linear(stacked, target, bounds=(lower - delta_in, upper - delta_in)).x
        return np.clip(delta_in + step * du, lower, upper)


class OnlineLearning:
    """Learning from the last period while the plant runs, on top of a fixed input (beyond the paper).

    After each period k the correction of the next one is ``v_{k+1} = forget v_k + gain K e_k``,
    with ``K = (G^T G + mu ||G||^2 I)^-1 G^T`` the error gain of a :class:`NormOptimalILC` (the
    same learning direction as the trial-to-trial learning) and ``e_k`` the error of period k.
    The input applied in period k is the fixed input plus ``v_k``. ``forget < 1`` bounds what the
    loop accumulates (a leaky integrator, the ``Q`` of a repetitive controller); ``gain`` is the
    step. On a plant whose lifted operator is ``G`` the corrections follow
    ``v_{k+1} = (forget I - gain K G) v_k + gain K (r_delta - G u - noise)``: the loop is stable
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

    Raises
    ------
    ValueError
        ``K`` not a finite square matrix, ``gain`` outside (0, 2), ``forget`` outside (0, 1].

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib import ident, learning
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

    def __init__(self, K, gain, forget=0.9):
        K = np.asarray(K, dtype=float)
        if K.ndim != 2 or K.shape[0] != K.shape[1] or not np.all(np.isfinite(K)):
            raise ValueError(f"K: expected a finite square matrix, got shape {K.shape}")
        gain, forget = float(gain), float(forget)
        if not (np.isfinite(gain) and 0 < gain < 2):
            raise ValueError(f"gain: must lie in (0, 2), got {gain}")
        if not (np.isfinite(forget) and 0 < forget <= 1):
            raise ValueError(f"forget: must lie in (0, 1], got {forget}")
        self.K, self.gain, self.forget = stored(K), gain, forget
        self.N = K.shape[0]

    def update(self, v, e):
        """The correction of the next period from this one's correction ``v`` and error ``e``."""
        v = _finite_vector("v", v, self.N)
        e = _finite_vector("e", e, self.N)
        return self.forget * v + self.gain * matvec(self.K, e)

    def spectral_radius(self, G):
        """Spectral radius of ``forget I - gain K G``, the period-to-period map of the correction
        on a plant with lifted operator ``G`` (below 1: stable)."""
        G = np.asarray(G, dtype=float)
        if G.shape != self.K.shape or not np.all(np.isfinite(G)):
            raise ValueError(f"G: expected a finite ({self.N}, {self.N}) matrix")
        T = self.forget * np.eye(self.N) - self.gain * (self.K @ G)
        return float(np.max(np.abs(np.linalg.eigvals(T))))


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
    >>> from ehlib import ident, learning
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
        return np.sqrt(np.mean(self.trial_errors ** 2, axis=1))

    def best_trial(self, window=5):
        """The trial whose error, as a running median over ``window`` neighbouring trials, was
        lowest on the plant. The median makes the choice robust to single noisy trials; taking
        the best rather than the last input guards against a learning that wanders off late (the
        model's direction wrong far from where it was identified). Its input is
        ``inputs[best_trial()]``."""
        if int(window) != window or window < 1:
            raise ValueError(f"window: must be a positive integer, got {window}")
        rms = self.trial_rms()
        half = int(window) // 2
        smooth = np.array([np.median(rms[max(0, t - half):t + half + 1]) for t in range(rms.size)])
        return int(np.argmin(smooth))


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
    >>> from ehlib import learning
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
        on and returns the output deviations (:func:`ehlib.repetitive.rig_deviation_plant`,
        :func:`ehlib.repetitive.model_plant`, or your hardware).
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
    >>> from ehlib import ident, learning, repetitive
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
