r"""Repetitive control (eq. 15), time-invariant or gain-scheduled periodic, and its feedforward.

The controller of Tsao and Tomizuka [8], eq. (15), acting on deviations from the nominal
trajectories:

.. math::

    u_{rep}(k) &= Q(q, q^{-1}) \left[ u_{rep}(k - N) + w(k - N) \right], \qquad
    w(k) = q^L M_{s(k)}(q^{-1})\, e(k), \\
    M_j(q^{-1}) &= A_j(q^{-1})\, q^{-m} B_j(q) / b_j, \qquad
    b_j = (|B_{0,j}| + \dots + |B_{m,j}|)^2, \qquad L = d + m, \\
    Q(q, q^{-1}) &= (0.25\, q + 0.5 + 0.25\, q^{-1})^4 \quad \text{(zero phase)},

so :math:`w(k) = \sum_l M_{s(k),l}\, e(k + L - l)`. :math:`e = r_\Delta - \Delta x` is the
tracking error of the perturbed output, the total input is :math:`in_{xam} = in_{nom} + \Delta
in_{ff} + u_{rep}`.

Scheduling (which point's coefficients act on which sample). Write the inverse of one point as
:math:`q^L M_j = A_j(q^{-1}) B_j(q) q^d / b_j`: a filter A on the error, then the reversed B.
In a periodic system each coefficient belongs to an output sample: :math:`A_t` and :math:`B_t`
are the coefficients of the model that predicts the output at the point t. The default
``scheduling="output"`` applies each coefficient at its own point (:math:`u(k)` moves
:math:`y(k+d+l)` through the :math:`B_l` there):

.. math::

    v(t) = \sum_i A_i(t)\, e(t - i), \qquad
    w(k) = \sum_l B_l(k + d + l)\, v(k + d + l) / b(k + d + l),

the time-varying counterpart of ZPETC (:math:`w = B^T A e / b` in lifted form). The
paper-literal alternative, ``scheduling="input"``, builds the correction for the input sample k
with the whole inverse :math:`M_j` of the single point :math:`j = (k + d) \bmod N`, the first
output sample :math:`u(k)` moves. Both reduce to eq. (15) exactly for a time-invariant model, and
both are written as one weight vector per phase, :math:`w(k) = \sum_l W_{k \bmod N,\, l}\, e(k +
L - l)`, which the loop and the lifted stability test use. The time-invariant controller is the
special case of a periodic model whose points are all equal; there is one code path for both.

Causality: :math:`u_{rep}(k)` needs e up to :math:`k - N + L + 4` (Q reaches 4 samples ahead), so
a whole block of :math:`N - L - 4` inputs can be computed before the block runs.
:func:`run_repetitive` runs the loop block by block, which is the same as running it sample by
sample.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _libm
from .checks import callable_, integer, number
from .ident import ARXModel, PeriodicARXModel, arx_recursion
from .fixed_point import quantised, rowwise_dot


def q_filter_taps(order=4):
    r"""Taps of :math:`Q = (0.25\, q + 0.5 + 0.25\, q^{-1})^{order}`, from :math:`q^{order}`
    down to :math:`q^{-order}` (sum 1).

    Parameters
    ----------
    order : int, optional
        The power of the zero-phase filter, >= 0 (default 4, eq. 15; 0: no filter).

    Returns
    -------
    numpy.ndarray, shape (2 order + 1,)
        The taps, exact binary fractions (binomial coefficients over 4^order).

    Raises
    ------
    ValueError
        ``order`` not an integer >= 0.

    Examples
    --------
    >>> from ehlib.core import repetitive
    >>> repetitive.q_filter_taps(1)
    array([0.25, 0.5 , 0.25])
    """
    taps = np.array([1.0])
    for _ in range(integer("order", order, low=0)):
        taps = np.convolve(taps, [0.25, 0.5, 0.25])
    return taps


def zpetc(A, B, delay):
    r"""ZPETC inverse of eq. (15) for one model: returns (M, L, b).

    ``M`` holds the coefficients of :math:`M(q^{-1}) = A(q^{-1})\, q^{-m} B(q) / b` in powers of
    :math:`q^{-1}` (length na + nb + 1), :math:`L = d + m` and :math:`b = (|B_0| + \dots +
    |B_m|)^2`. Then :math:`q^L M(q^{-1})` times the plant :math:`q^{-d} B(q^{-1}) / A(q^{-1})` is
    :math:`B(q^{-1}) B(q) / b`: zero phase, gain at most 1.

    Parameters
    ----------
    A : array_like, shape (na + 1,)
        Denominator of the model in powers of :math:`q^{-1}`, ``A[0] == 1`` (module
        :mod:`ehlib.core.ident`).
    B : array_like, shape (nb + 1,)
        Numerator in powers of :math:`q^{-1}`, not all zero.
    delay : int
        The delay d of the model.

    Returns
    -------
    M : numpy.ndarray, shape (na + nb + 1,)
        Coefficients of :math:`M(q^{-1})`.
    L : int
        The preview ``d + nb``.
    b : float
        The normalisation :math:`(|B_0| + \dots + |B_{n_b}|)^2`.

    Raises
    ------
    ValueError
        ``A`` not 1-D with ``A[0] == 1``, ``B`` not 1-D or all zero, or ``delay`` not an
        integer >= 0.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core import repetitive
    >>> M, L, b = repetitive.zpetc([1.0, -0.5], [0.5, 0.25], delay=1)
    >>> np.round(M, 4), L, b         # (1 - 0.5 q^-1)(0.25 + 0.5 q^-1) / 0.75^2
    (array([ 0.4444,  0.6667, -0.4444]), 2, 0.5625)
    """
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    if A.ndim != 1 or A.size < 1 or A[0] != 1.0:
        raise ValueError("A: expected a 1-D array with A[0] == 1")
    if B.ndim != 1 or B.size < 1 or not np.any(B):
        raise ValueError("B: expected a 1-D array, not all zero")
    b = float(np.square(np.sum(np.abs(B))))
    return np.convolve(A, B[::-1]) / b, integer("delay", delay, low=0) + B.size - 1, b


def learning_gain(B, omega):
    r"""Gain :math:`|B(e^{j\omega})|^2 / b` of the learning loop at normalised frequencies
    ``omega`` (rad/sample); ``B`` a 1-D array, not all zero (a ``ValueError`` naming it
    otherwise)."""
    B = np.asarray(B, dtype=float)
    if B.ndim != 1 or not np.any(B) or not np.all(np.isfinite(B)):
        raise ValueError("B: expected a finite 1-D array, not all zero")
    z = _libm.unit_circle(-np.outer(np.atleast_1d(omega), np.arange(B.size)))
    h = z @ B
    return (h.real * h.real + h.imag * h.imag) / np.square(np.sum(np.abs(B)))


def point_learning_gains(model, omega=0.0):
    r"""Learning gain :math:`|B_j(e^{j\omega})|^2 / b_j` of every point's model at one
    frequency (rad/sample)."""
    if not isinstance(model, PeriodicARXModel):
        raise ValueError(f"model: expected a PeriodicARXModel, got {type(model).__name__}")
    return np.array([learning_gain(model.B[j], [omega])[0] for j in range(model.period)])


class RepetitiveController:
    r"""Gain-scheduled periodic repetitive controller of eq. (15) for a periodic ARX model.

    ``model`` is a :class:`~ehlib.core.ident.PeriodicARXModel` (or an :class:`~ehlib.core.ident.ARXModel`
    together with ``period``, for the time-invariant controller); ``scheduling`` is ``"output"``
    or ``"input"`` (module docstring). Attributes: ``M`` (N, na+nb+1) the per-point inverses of
    eq. (15), ``W`` the weights applied at each phase, ``L``, ``b`` (N,), ``q`` (the Q taps),
    ``horizon`` (inputs computable ahead).

    Parameters
    ----------
    model : PeriodicARXModel or ARXModel
        The identified model; every point needs ``A_j[0] == 1`` and ``B_j`` not all zero.
    period : int, optional
        The period N; needed with an :class:`~ehlib.core.ident.ARXModel`, ignored with a periodic one.
    q_order : int, optional
        Power of the zero-phase filter :math:`0.25\, q + 0.5 + 0.25\, q^{-1}`, an integer >= 0
        (default 4, eq. 15; 0 leaves the filter out).
    scheduling : {"output", "input"}, optional
        Which point's coefficients act on which sample (module docstring; default "output").
    gain : float, optional
        The repetitive update gain g in (0, 2): the weights times g, :math:`w(k) = g\, q^L
        M_{s(k)} e(k)` (default 1, eq. 15). Below 1 the loop learns more slowly and feeds
        less of the sensor's noise back (:func:`ehlib.core.robustness.noise_gain`), and it
        stays stable over a wider range of plant gain.

    Attributes
    ----------
    model : PeriodicARXModel
        The model (a time-invariant one repeated over the period).
    N : int
        The period.
    M : numpy.ndarray, shape (N, na + nb + 1)
        The inverse :math:`M_j` of each point (:func:`zpetc`).
    W : numpy.ndarray, shape (N, na + nb + 1)
        ``W[k, l]``, the weight of :math:`e(k + L - l)` in the correction :math:`w(k)` at the
        phase k.
    L : int
        The preview :math:`d + n_b`.
    b : numpy.ndarray, shape (N,)
        The normalisation :math:`b_j` of each point.
    q : numpy.ndarray, shape (2 q_order + 1,)
        The taps of Q, from :math:`q^{q\_order}` down to :math:`q^{-q\_order}`.
    q_half : int
        The reach of Q, ``q_order``.
    horizon : int
        ``N - L - q_half``: inputs computable before the block runs.
    scheduling : str
        The ``scheduling`` given.

    Raises
    ------
    ValueError
        ``q_order`` not an integer >= 0, a time-invariant model without ``period``, a model
        of another type, a point with
        ``A_j[0] != 1`` or ``B_j`` all zero, ``L + q_half >= N`` (no causal horizon), or an
        unknown ``scheduling``.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core import ident, repetitive
    >>> model = ident.ARXModel(A=np.array([1.0, -0.5]), B=np.array([0.5, 0.25]), delay=1)
    >>> c = repetitive.RepetitiveController(model, period=20)
    >>> c.N, c.L, c.horizon, c.W.shape, c.q.size
    (20, 2, 14, (20, 3), 9)
    >>> round(float(c.q.sum()), 12)          # Q has unit gain at DC
    1.0
    """

    def __init__(self, model, period=None, q_order=4, scheduling="output", gain=1.0):
        q_order = integer("q_order", q_order, low=0)
        gain = number("gain", gain, low=0, high=2, low_open=True, high_open=True)
        if isinstance(model, ARXModel):
            if period is None:
                raise ValueError("period: needed with a time-invariant model")
            model = PeriodicARXModel.from_lti(model, int(period))
        if not isinstance(model, PeriodicARXModel):
            raise ValueError("model: expected an ARXModel or a PeriodicARXModel")
        self.model = model
        self.N = model.period
        rows = [zpetc(model.A[j], model.B[j], model.delay) for j in range(self.N)]
        self.M = np.array([r[0] for r in rows])
        self.L = rows[0][1]
        self.b = np.array([r[2] for r in rows])
        self.q = q_filter_taps(q_order)
        self.q_half = (self.q.size - 1) // 2
        self.horizon = self.N - self.L - self.q_half
        if self.horizon < 1:
            raise ValueError(f"model: L = {self.L} plus the Q filter's reach {self.q_half} leaves "
                             f"no causal horizon within the period N = {self.N}")
        if scheduling not in ("output", "input"):
            raise ValueError(f"scheduling: expected 'output' or 'input', got {scheduling!r}")
        self.scheduling = scheduling
        self.gain = gain
        self.W = quantised(self._weights() if gain == 1.0 else gain * self._weights())

    def with_weights(self, W):
        """A copy of this controller with the weights ``W`` (of the same shape) instead of its
        own: a scheduled controller between designs of one structure
        (:func:`ehlib.core.robustness.scheduled_radii`)."""
        W = np.asarray(W, dtype=float)
        if W.shape != self.W.shape or not np.all(np.isfinite(W)):
            raise ValueError(f"W: expected a finite table of shape {self.W.shape}")
        other = object.__new__(RepetitiveController)
        other.__dict__.update(self.__dict__)
        other.W = W
        return other

    def _weights(self):
        """W[k, l]: weight of e(k + L - l) in the correction w(k), for each phase k of the period."""
        N, m = self.N, self.model
        if self.scheduling == "input":
            return self.M[(np.arange(N) + m.delay) % N].copy()
        W = np.zeros_like(self.M)
        for k in range(N):
            for l in range(m.nb + 1):
                t = (k + m.delay + l) % N
                # e(t_abs - i) = e(k + L - (nb - l + i)) with t_abs = k + d + l
                W[k, m.nb - l:m.nb - l + m.na + 1] += m.B[t, l] * m.A[t] / self.b[t]
        return W

    def corrections(self, e, k_from, k_to):
        r""":math:`w(k) = \sum_l W_{k \bmod N,\, l}\; e(k + L - l)` for k in ``[k_from, k_to)``;
        e before 0 is zero."""
        k = np.arange(k_from, k_to)
        width = self.M.shape[1]
        lo, hi = k_from + self.L - width + 1, k_to + self.L
        vals = _windows(e[max(lo, 0):max(hi, 0)], lo, hi, width, reverse=True)
        return rowwise_dot(self.W[k % self.N], vals)

    def inputs(self, u_rep, w, k_from, k_to):
        r""":math:`u_{rep}(k) = \sum_i q_i\, [u_{rep} + w](k - N + i)` for k in ``[k_from, k_to)``
        (before 0: zero)."""
        lo = k_from - self.N - self.q_half
        hi = k_to - self.N + self.q_half
        a, b = max(lo, 0), max(hi, 0)
        vals = _windows(u_rep[a:b] + w[a:b], lo, hi, self.q.size)
        return rowwise_dot(np.broadcast_to(self.q[::-1], vals.shape), vals)


def _windows(seg, lo, hi, width, reverse=False):
    """Rows ``[x(i), ..., x(i + width - 1)]`` (reversed with ``reverse``) for i = lo .. hi - width
    of a signal x that is zero before 0, given ``seg`` = x(max(lo, 0) .. hi - 1): the sliding
    windows of the correction and of the Q filter, as one gather."""
    if lo < 0:
        seg = np.concatenate([np.zeros(min(-lo, hi - lo)), seg])
    rows = hi - lo - width + 1
    cols = np.arange(width)[::-1] if reverse else np.arange(width)
    return seg[np.arange(rows)[:, None] + cols[None, :]]


@dataclass
class LoopResult:
    """One run of the repetitive loop; arrays of shape (n_cycles, N), deviation units (m)."""

    error: np.ndarray          # e = r_delta - delta_x
    output: np.ndarray         # delta_x
    input: np.ndarray          # total delta_in = feedforward + u_rep
    repetitive: np.ndarray     # u_rep
    feedforward: np.ndarray    # (N,) the feedforward used

    @property
    def n_cycles(self):
        return self.error.shape[0]


def run_repetitive(advance, controller, r_delta, n_cycles, feedforward=None, bounds=None,
                   memory=None):
    """Run the repetitive loop for ``n_cycles`` periods against a plant.

    ``advance(k0, delta_in)`` applies the block of input deviations starting at sample ``k0`` and
    returns the output deviations (the rig, through :func:`rig_deviation_plant`, or a model,
    through :func:`model_plant`). ``r_delta`` is the perturbed reference (N,), ``feedforward`` an
    optional fixed input (N,). Returns a :class:`LoopResult`.

    Parameters
    ----------
    advance : callable
        ``advance(k0, delta_in_block) -> delta_x_block``, called with consecutive blocks of at
        most ``controller.horizon`` samples.
    controller : RepetitiveController
        The controller of eq. (15).
    r_delta : array_like, shape (N,)
        The perturbed reference (m), finite.
    n_cycles : int
        Number of periods to run, >= 1.
    feedforward : array_like, shape (N,), optional
        A fixed input deviation added to the repetitive input (default zero).
    bounds : tuple of array_like, optional
        ``(lower, upper)``, each a number or N values: limits of the total input deviation at
        each point. The input is clipped to them and the repetitive memory keeps what was
        applied (``u_rep = clipped input - feedforward``: anti-windup), as the runtime does
        with a controller's bounds (default None: no limits).
    memory : array_like, shape (N,), optional
        The repetitive memory the loop starts from: the repetitive input of the period before
        the run, its corrections zero (default None: zero). With ``memory`` the feedforward, and
        the first period's input is ``Q memory``.

    Returns
    -------
    LoopResult
        Error, output, total input and repetitive input, each (n_cycles, N), and the
        feedforward (N,).

    Raises
    ------
    ValueError
        ``r_delta`` or ``feedforward`` not N finite values, ``n_cycles`` not a positive integer,
        ``controller`` not a :class:`RepetitiveController`, ``advance`` not a function or a block
        it returns not of the block's length (``None`` included).

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core import ident, repetitive
    >>> model = ident.ARXModel(A=np.array([1.0, -0.5]), B=np.array([0.5, 0.25]), delay=1)
    >>> N = 100
    >>> c = repetitive.RepetitiveController(model, period=N)
    >>> r_delta = 1e-4 * np.sin(2 * np.pi * np.arange(N) / N)
    >>> res = repetitive.run_repetitive(repetitive.model_plant(model, 30 * N), c, r_delta, 30)
    >>> res.error.shape
    (30, 100)
    >>> np.round(1e6 * np.max(np.abs(res.error), axis=1)[[0, 9, 29]], 3)   # micrometres
    array([100.   ,   0.394,   0.394])
    """
    if not isinstance(controller, RepetitiveController):
        raise ValueError(f"controller: expected a RepetitiveController, got "
                         f"{type(controller).__name__}")
    N = controller.N
    r_delta = np.asarray(r_delta, dtype=float)
    if r_delta.shape != (N,):
        raise ValueError(f"r_delta: expected shape ({N},), got {r_delta.shape}")
    if not np.all(np.isfinite(r_delta)):
        raise ValueError("r_delta: contains NaN or infinite values")
    ff = np.zeros(N) if feedforward is None else np.asarray(feedforward, dtype=float)
    if ff.shape != (N,) or not np.all(np.isfinite(ff)):
        raise ValueError(f"feedforward: expected {N} finite values, got shape {ff.shape}")
    if int(n_cycles) != n_cycles or n_cycles < 1:
        raise ValueError(f"n_cycles: must be a positive integer, got {n_cycles}")
    callable_("advance", advance)
    lead = 0
    if memory is not None:
        memory = np.asarray(memory, dtype=float)
        if memory.shape != (N,) or not np.all(np.isfinite(memory)):
            raise ValueError(f"memory: expected {N} finite values, got shape {memory.shape}")
        lead = N                               # the period before the run, its memory given
    if bounds is not None:
        try:
            lower = np.broadcast_to(np.asarray(bounds[0], dtype=float), (N,))
            upper = np.broadcast_to(np.asarray(bounds[1], dtype=float), (N,))
        except (TypeError, ValueError, IndexError):
            raise ValueError(f"bounds: expected (lower, upper), each a number or {N} "
                             f"values") from None
        if np.any(np.isnan(lower)) or np.any(np.isnan(upper)) or np.any(lower >= upper):
            raise ValueError("bounds: expected lower < upper at every point, no NaN")
    total = int(n_cycles) * N + lead
    e = np.zeros(total)
    y = np.zeros(total)
    u_rep = np.zeros(total)
    w = np.zeros(total)
    u_all = np.zeros(total)
    if lead:
        u_rep[:N] = memory
    w_done = lead
    k0 = lead
    while k0 < total:
        k1 = min(k0 + controller.horizon, total)
        u_rep[k0:k1] = controller.inputs(u_rep, w, k0, k1)
        j = np.arange(k0, k1) % N
        u_all[k0:k1] = ff[j] + u_rep[k0:k1]
        if bounds is not None:
            clipped = np.minimum(np.maximum(u_all[k0:k1], lower[j]), upper[j])
            moved = clipped != u_all[k0:k1]
            u_all[k0:k1] = clipped
            u_rep[k0:k1] = np.where(moved, clipped - ff[j], u_rep[k0:k1])
        y[k0:k1] = _advanced(advance, k0 - lead, u_all[k0:k1])
        e[k0:k1] = r_delta[j] - y[k0:k1]
        w_to = max(w_done, k1 - controller.L)
        w[w_done:w_to] = controller.corrections(e, w_done, w_to)
        w_done = w_to
        k0 = k1
    shape = (int(n_cycles), N)
    return LoopResult(error=e[lead:].reshape(shape), output=y[lead:].reshape(shape),
                      input=u_all[lead:].reshape(shape), repetitive=u_rep[lead:].reshape(shape),
                      feedforward=ff.copy())


def hold_input(advance, delta_in, r_delta, n_cycles):
    """The fixed input deviation ``delta_in`` (N,) held for ``n_cycles`` periods against a
    plant (:func:`run_repetitive`'s ``advance``), no repetitive loop: a :class:`LoopResult`
    whose repetitive input is zero.

    >>> import numpy as np
    >>> from ehlib.core import ident, repetitive
    >>> model = ident.ARXModel(A=np.array([1.0, -0.5]), B=np.array([0.5]), delay=1)
    >>> res = repetitive.hold_input(repetitive.model_plant(model, 100), np.ones(10), np.ones(10), 10)
    >>> round(float(res.output[-1, 0]), 6), float(res.repetitive.max())
    (1.0, 0.0)
    """
    delta_in = np.asarray(delta_in, dtype=float)
    r_delta = np.asarray(r_delta, dtype=float)
    N = r_delta.size
    if r_delta.ndim != 1 or delta_in.shape != (N,) or not np.all(np.isfinite(delta_in)):
        raise ValueError(f"delta_in: expected {N} finite values, one period, got shape "
                         f"{delta_in.shape}")
    n_cycles = integer("n_cycles", n_cycles, low=1)
    callable_("advance", advance)
    u = np.tile(delta_in, n_cycles)
    y = _advanced(advance, 0, u).reshape(n_cycles, N)
    return LoopResult(error=r_delta[None, :] - y, output=y, input=u.reshape(n_cycles, N),
                      repetitive=np.zeros((n_cycles, N)), feedforward=delta_in.copy())


def _advanced(advance, k0, block):
    """The outputs ``advance`` returns for a block, checked: one number per input sample (a
    plant whose loop diverges may return infinities; a function that returns nothing may not)."""
    out = advance(k0, block)
    if out is None:
        raise ValueError(f"advance: returned None for the block at sample {k0}; it must return "
                         f"the {block.size} outputs of the block")
    try:
        out = np.asarray(out, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"advance: returned {type(out).__name__} for the block at sample "
                         f"{k0}, not {block.size} numbers") from None
    if out.shape != block.shape:
        raise ValueError(f"advance: returned shape {out.shape} for the block at sample {k0} of "
                         f"{block.size} inputs")
    return out


def model_plant(model, n_samples):
    """An ``advance(k0, u)`` for :func:`run_repetitive` that simulates an ARX model.

    ``model`` is an :class:`~ehlib.core.ident.ARXModel` or :class:`~ehlib.core.ident.PeriodicARXModel`;
    the periodic model's point j acts at the samples k with k mod N == j; ``n_samples`` (an
    integer >= 1) is the longest run it is used for.
    """
    n_samples = integer("n_samples", n_samples, low=1)
    if isinstance(model, ARXModel):
        A, B = model.A[None, :], model.B[None, :]
    else:
        A, B = model.A, model.B
    A = np.ascontiguousarray(A, dtype=float)
    B = np.ascontiguousarray(B, dtype=float)
    u = np.zeros(int(n_samples))
    y = np.zeros(int(n_samples))

    def advance(k0, du):
        k1 = k0 + du.size
        u[k0:k1] = du
        arx_recursion(A, B, int(model.delay), u, y, k0, k1)
        return y[k0:k1].copy()

    return advance


def rig_deviation_plant(rig, in_nom, x_nom):
    r"""An ``advance(k0, delta_in)`` that runs the rig about the nominal trajectories (N,).

    The rig continues from its present state; the caller resets it (or brings it to the nominal
    periodic steady state) first. Returns :math:`\Delta x = x_{am} - x_{nom}`.
    """
    in_nom = np.asarray(in_nom, dtype=float)
    x_nom = np.asarray(x_nom, dtype=float)
    if in_nom.shape != x_nom.shape or in_nom.ndim != 1:
        raise ValueError("in_nom, x_nom: expected two 1-D arrays of the period's length")
    N = in_nom.size

    def advance(k0, du):
        j = np.arange(k0, k0 + du.size) % N
        return rig.advance(in_nom[j] + du) - x_nom[j]

    return advance


def feedforward(model, r_delta, max_cycles=400, tol=1e-3, controller=None, bounds=None):
    """Feedforward input by offline simulation of the repetitive controller on ``model``.

    Runs the controller for ``model`` (or the given ``controller``) on the model itself with the
    perturbed reference for 20, 40, 80, ... cycles (each run from rest) until the input changes by
    less than ``tol`` times its peak from one cycle to the next, or ``max_cycles`` is reached.
    Returns ``(delta_in_ff, result)``: the converged one-period input, as a real-time target
    would store it (:func:`ehlib.core.fixed_point.quantised`), and the :class:`LoopResult`
    of the last run, with two added attributes, ``cycles_total`` (its length) and ``converged``.

    Parameters
    ----------
    model : PeriodicARXModel or ARXModel
        The model the controller is simulated on (and, without ``controller``, designed for).
    r_delta : numpy.ndarray, shape (N,)
        The perturbed reference (m); its length sets the period.
    max_cycles : int, optional
        Longest run (default 400); the first run has 20 cycles even if ``max_cycles`` is smaller.
    tol : float, optional
        Convergence threshold on the last cycle-to-cycle input change, relative to the input's
        peak (default 1e-3).
    controller : RepetitiveController, optional
        The controller to simulate (default ``RepetitiveController(model, period=N)``).
    bounds : tuple, optional
        Limits of the input deviation (:func:`run_repetitive`): the feedforward learnt within
        them, and clipped to them.

    Returns
    -------
    delta_in_ff : numpy.ndarray, shape (N,)
        The input deviation of the last cycle.
    result : LoopResult
        The last run, with ``cycles_total`` (int) and ``converged`` (bool) added.

    Raises
    ------
    ValueError
        ``r_delta`` not 1-D, ``max_cycles`` not an integer >= 1, ``tol`` negative, or from
        :class:`RepetitiveController` or :func:`run_repetitive`: an unusable model, or a
        reference that is not finite.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core import ident, repetitive
    >>> model = ident.ARXModel(A=np.array([1.0, -0.5]), B=np.array([0.5, 0.25]), delay=1)
    >>> r_delta = 1e-4 * np.sin(2 * np.pi * np.arange(100) / 100)
    >>> ff, res = repetitive.feedforward(model, r_delta)
    >>> ff.shape, res.cycles_total, res.converged
    ((100,), 20, True)
    >>> y = model.simulate(np.tile(ff, 5))[-100:]           # the feedforward alone, on the model
    >>> round(1e6 * float(np.max(np.abs(r_delta - y))), 3)   # micrometres
    0.394
    """
    r_delta = np.asarray(r_delta, dtype=float)
    if r_delta.ndim != 1:
        raise ValueError(f"r_delta: expected one period, a 1-D array, got shape {r_delta.shape}")
    max_cycles = integer("max_cycles", max_cycles, low=1)
    number("tol", tol, low=0)
    period = r_delta.size
    controller = RepetitiveController(model, period=period) if controller is None else controller
    n = 20
    while True:
        res = run_repetitive(model_plant(model, n * period), controller, r_delta, n,
                             bounds=bounds)
        change = np.max(np.abs(res.input[-1] - res.input[-2]))
        peak = max(np.max(np.abs(res.input[-1])), 1e-300)
        if change <= tol * peak or n >= max_cycles:
            break
        n = min(2 * n, max_cycles)
    res.cycles_total = n
    res.converged = bool(change <= tol * peak)
    return quantised(res.input[-1]), res


def tracking_metrics(error, last=10):
    """Steady-state error figures from per-cycle errors (n_cycles, N), over the last cycles.

    Returns a dict: ``max`` and ``rms`` (the mean over the last ``last`` cycles of each cycle's
    maximum absolute and RMS error, the paper's figures), ``max_mean`` and ``rms_mean`` (of the
    cycle-averaged error: the repeatable part), and ``nonrepeatable_rms`` (RMS of each cycle's
    deviation from that average).

    Parameters
    ----------
    error : array_like, shape (n_cycles, N)
        The error of each cycle (m, or any unit: the figures are in the same unit).
    last : int, optional
        Number of final cycles used, 1 .. n_cycles (default 10). With ``last = 1`` the
        non-repeatable part is 0.

    Returns
    -------
    dict of str to float
        Keys ``max``, ``rms``, ``max_mean``, ``rms_mean``, ``nonrepeatable_rms``.

    Raises
    ------
    ValueError
        ``error`` not 2-D, or ``last`` not an integer in 1 .. n_cycles.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core import repetitive
    >>> error = np.array([[1.0, -1.0, 1.0, -1.0],
    ...                   [0.5, -0.5, 0.5, -0.5]])
    >>> m = repetitive.tracking_metrics(error, last=2)
    >>> {key: round(value, 3) for key, value in m.items()}
    {'max': 0.75, 'rms': 0.75, 'max_mean': 0.75, 'rms_mean': 0.75, 'nonrepeatable_rms': 0.25}
    """
    error = np.asarray(error, dtype=float)
    if error.ndim != 2:
        raise ValueError(f"error: expected (n_cycles, N), got shape {error.shape}")
    if int(last) != last or not 1 <= last <= error.shape[0]:
        raise ValueError(f"last: must be an integer in 1..{error.shape[0]}, got {last}")
    tail = error[-int(last):]
    mean = tail.mean(axis=0)
    return {
        "max": float(np.mean(np.max(np.abs(tail), axis=1))),
        "rms": float(np.mean(np.sqrt(np.mean(np.square(tail), axis=1)))),
        "max_mean": float(np.max(np.abs(mean))),
        "rms_mean": float(np.sqrt(np.mean(np.square(mean)))),
        "nonrepeatable_rms": float(np.sqrt(np.mean(np.square(tail - mean)))) if last > 1 else 0.0,
    }


def cycle_multiplier(B, N, q_order=4, harmonics=None):
    r"""Per-cycle error multiplier :math:`|Q\, (1 - |B|^2/b)|` of the LTI loop on its own
    model, by harmonic.

    With an exact model, the error at cam harmonic k evolves from one cycle to the next as
    :math:`e_{i+1} = (1 - Q)\, r + Q\, (1 - \lambda)\, e_i` (:math:`\lambda` the learning
    gain), so the largest multiplier
    is the slowest mode of the loop, the frequency-domain counterpart of the spectral radius of
    eq. (16) for a time-invariant plant. Returns an array over k = 0..harmonics (default N/2).
    """
    N = integer("N", N, low=1)
    harmonics = N // 2 if harmonics is None else integer("harmonics", harmonics, low=0)
    w = 2 * np.pi * np.arange(harmonics + 1) / N
    return np.abs(q_gain(w, q_order) * (1.0 - learning_gain(B, w)))


def q_gain(omega, q_order=4):
    r"""The gain of the zero-phase low-pass Q of eq. (15) at the frequencies ``omega``
    (rad/sample): :math:`Q(e^{j\omega}) = \cos^{2 q}(\omega / 2)` for
    :math:`Q = [0.25 q + 0.5 + 0.25 q^{-1}]^{q}` (the paper's q = 4: :math:`\cos^8`).

    >>> from ehlib.core.repetitive import q_gain
    >>> [round(float(g), 4) for g in q_gain([0.0, 3.141592653589793 / 2])]
    [1.0, 0.0625]
    """
    w = np.asarray(omega, dtype=float)
    return _libm.ipow(_libm.cos(w / 2), 2 * integer("q_order", q_order, low=0))
