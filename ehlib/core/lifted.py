r"""Stability of the periodic repetitive control loop on the lifted system, eq. (16).

The closed loop of a periodic ARX plant and the repetitive controller of eq. (15) (with its
N-sample memory, the zero-phase Q filter and the scheduling of the inverses :math:`M_j`) is a
linear periodic system. Its state at sample k, before :math:`u(k)` is computed, holds the past
inputs and outputs the loop still needs (h the half-width of Q):

.. math::

    x_k = [\, u(k-1), \dots, u(k-n_u),\; y(k-1), \dots, y(k-n_y) \,], \qquad
    n_u = \max(N + h,\, d + n_b), \quad n_y = \max(N + h + n_a - d,\, n_a)

(u the repetitive input, y the output deviation; the reference and the feedforward do not enter
the homogeneous loop, :math:`e = -y`). One sample maps :math:`x_{k+1} = \Phi_k x_k`; the product
of the N maps over a period is the monodromy matrix, the system matrix of the lifted
(time-invariant) loop, and the loop is stable if and only if its spectral radius is below one, eq.
(16). For N = 200 and order 18 the state has about 420 entries; the maps are applied as row
operations and the eigenvalues come from one dense solve.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from .. import _libm
from .checks import integer
from .ident import PeriodicARXModel
from .learning import lifted_operator
from .repetitive import RepetitiveController


@dataclass
class LiftedStability:
    """Spectral radius of the lifted closed loop and its dominant eigenvalues."""

    spectral_radius: float
    dominant: np.ndarray        # the largest eigenvalues by modulus (at most 6)
    n_states: int

    @property
    def stable(self):
        return self.spectral_radius < 1.0


def _sizes(controller, plant):
    h = controller.q_half
    own = controller.model                 # its weights reach back by its own model's orders
    n_u = max(controller.N + h, plant.delay + plant.nb)
    n_y = max(controller.N + h + max(plant.na - plant.delay, own.na - own.delay), plant.na)
    return n_u, n_y


def _loop(controller, plant):
    """The controller and the plant of the loop, checked (a model is not a controller)."""
    if not isinstance(controller, RepetitiveController):
        raise ValueError(f"controller: expected a RepetitiveController, got "
                         f"{type(controller).__name__} (design one on the model: "
                         f"repetitive.RepetitiveController(model))")
    plant = controller.model if plant is None else plant
    if not isinstance(plant, PeriodicARXModel):
        raise ValueError(f"plant: expected a PeriodicARXModel, got {type(plant).__name__} (a "
                         f"time-invariant model: PeriodicARXModel.from_lti(model, period))")
    return controller, plant


def monodromy(controller, plant=None):
    r"""The monodromy matrix over one period (starting at the point j = 0) of the closed loop.

    ``controller`` is an :class:`ehlib.core.repetitive.RepetitiveController`, ``plant`` a
    :class:`ehlib.core.ident.PeriodicARXModel` (default: the controller's own model, as in the
    paper's simulation check; pass another model to check the loop on a different plant).

    Parameters
    ----------
    controller : RepetitiveController
        The repetitive controller of eq. (15).
    plant : PeriodicARXModel, optional
        The plant the loop is closed on, of the controller's period (default
        ``controller.model``).

    Returns
    -------
    numpy.ndarray, shape (n_u + n_y, n_u + n_y)
        The product of the N one-sample maps :math:`\Phi_k`, with :math:`n_u` and :math:`n_y` of
        the module docstring.

    Raises
    ------
    ValueError
        ``controller`` not a :class:`~ehlib.core.repetitive.RepetitiveController`, ``plant`` not a
        :class:`~ehlib.core.ident.PeriodicARXModel`, or the plant's period differs from the
        controller's.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core import ident, lifted, repetitive
    >>> model = ident.ARXModel(A=np.array([1.0, -0.5]), B=np.array([0.5, 0.25]), delay=1)
    >>> c = repetitive.RepetitiveController(model, period=20)
    >>> X = lifted.monodromy(c)
    >>> X.shape                  # n_u = n_y = N + 4 = 24
    (48, 48)
    >>> round(float(np.max(np.abs(np.linalg.eigvals(X)))), 4)
    0.0758
    """
    controller, plant = _loop(controller, plant)
    N = controller.N
    if plant.period != N:
        raise ValueError(f"plant: period {plant.period} differs from the controller's {N}")
    n_u, n_y = _sizes(controller, plant)
    dim = n_u + n_y
    h, L, W = controller.q_half, controller.L, controller.W
    q = controller.q                                   # q[i + h] multiplies index k - N + i
    X = np.eye(dim)
    for k in range(N):
        row_u = np.zeros(dim)
        for i in range(-h, h + 1):
            row_u[N - i - 1] += q[i + h]               # u(k - N + i)
            phase = (k - N + i) % N
            for l in range(W.shape[1]):
                m = N - i - L + l                      # e(k - N + i + L - l) = -y(k - m)
                row_u[n_u + m - 1] -= q[i + h] * W[phase, l]
        j = k % N
        row_y = np.zeros(dim)
        for i in range(1, plant.na + 1):
            row_y[n_u + i - 1] -= plant.A[j, i]
        for i in range(plant.nb + 1):
            lag = plant.delay + i
            if lag == 0:
                row_y += plant.B[j, i] * row_u
            else:
                row_y[lag - 1] += plant.B[j, i]
        new_u = row_u @ X
        new_y = row_y @ X
        X[1:n_u] = X[0:n_u - 1].copy()
        X[0] = new_u
        X[n_u + 1:] = X[n_u:dim - 1].copy()
        X[n_u] = new_y
    return X


def plant_radius(plant):
    r"""The spectral radius of a periodic ARX model's own monodromy over one period, input held at
    zero: the product over the points of the companion matrices of :math:`A_j(q^{-1})`
    (eq. 8 with :math:`\Delta in = 0`). Below 1 the model is stable on its own; a model that is
    not cannot stand in for a stable plant in a check of a controller on it.

    Parameters
    ----------
    plant : PeriodicARXModel
        The model.

    Returns
    -------
    float

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core import ident, lifted
    >>> stable = ident.PeriodicARXModel.from_lti(
    ...     ident.ARXModel(A=np.array([1.0, -0.5]), B=np.array([0.5]), delay=1), 4)
    >>> round(lifted.plant_radius(stable), 6)          # 0.5 ** 4
    0.0625
    """
    if not isinstance(plant, PeriodicARXModel):
        raise ValueError(f"plant: expected a PeriodicARXModel, got {type(plant).__name__}")
    na = plant.A.shape[1] - 1
    if na == 0:
        return 0.0
    phi = np.eye(na)
    step = np.zeros((na, na))
    step[1:, :-1] = np.eye(na - 1)
    for j in range(plant.period):
        step[0, :] = -plant.A[j, 1:]
        phi = step @ phi
    return float(np.max(_libm.cabs(np.linalg.eigvals(phi))))


def lifted_stability(controller, plant=None, n_dominant=6):
    """Spectral radius rho(A_CL) of eq. (16) and the dominant eigenvalues of the lifted loop.

    A_CL is the monodromy matrix of the closed loop over one period (:func:`monodromy`); the loop
    is stable if and only if rho(A_CL) < 1.

    Parameters
    ----------
    controller : RepetitiveController
        The repetitive controller of eq. (15).
    plant : PeriodicARXModel, optional
        The plant the loop is closed on (default the controller's own model).
    n_dominant : int, optional
        Number of eigenvalues of largest modulus returned (default 6).

    Returns
    -------
    LiftedStability
        ``spectral_radius`` (float), ``dominant`` (complex array, largest modulus first),
        ``n_states`` (dimension of the lifted state) and the property ``stable``.

    Raises
    ------
    ValueError
        ``controller`` or ``plant`` of another type (:func:`monodromy`), the plant's period
        differs from the controller's, or ``n_dominant`` not an integer >= 1.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core import ident, lifted, repetitive
    >>> model = ident.ARXModel(A=np.array([1.0, -0.5]), B=np.array([0.5, 0.25]), delay=1)
    >>> c = repetitive.RepetitiveController(model, period=20)
    >>> s = lifted.lifted_stability(c)
    >>> round(s.spectral_radius, 4), s.stable, s.n_states, s.dominant.shape
    (0.0758, True, 48, (6,))

    The same controller on a plant with three times the model's gain is unstable:

    >>> strong = ident.ARXModel(A=model.A, B=3 * model.B, delay=1)
    >>> s = lifted.lifted_stability(c, plant=ident.PeriodicARXModel.from_lti(strong, 20))
    >>> round(s.spectral_radius, 3), s.stable
    (1.937, False)
    """

    n_dominant = integer("n_dominant", n_dominant, low=1)
    X = monodromy(controller, plant)
    eig = np.linalg.eigvals(X)
    order = np.argsort(-_libm.cabs(eig), kind="stable")
    return LiftedStability(spectral_radius=float(_libm.cabs(eig[order[0]])),
                           dominant=eig[order[:n_dominant]], n_states=X.shape[0])


def slowest_mode(controller, plant=None, points=5):
    """What the lifted loop's slowest mode is (the eigenvector of the eigenvalue of largest
    modulus of :func:`monodromy`): its modulus and angle, the harmonic of the period that holds
    most of its command (the DFT of the command part of the eigenvector over one period, which
    is the correction the mode repeats), that harmonic's share of the mode's energy, and the
    points where its command is largest. For a refusal that says why.

    Parameters
    ----------
    controller : RepetitiveController
        The repetitive controller of eq. (15).
    plant : PeriodicARXModel, optional
        The plant (default the controller's own model).
    points : int, optional
        How many points of largest command to name (5).

    Returns
    -------
    dict
        ``modulus``, ``angle_deg``, ``harmonic``, ``harmonic_share``, ``points`` (increasing).

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core import ident, lifted, repetitive
    >>> model = ident.ARXModel(A=np.array([1.0, -0.5]), B=np.array([0.5, 0.25]), delay=1)
    >>> c = repetitive.RepetitiveController(model, period=20)
    >>> sorted(lifted.slowest_mode(c))
    ['angle_deg', 'harmonic', 'harmonic_share', 'modulus', 'points']
    """
    points = integer("points", points, low=1)
    X = monodromy(controller, plant)
    eig, vectors = np.linalg.eig(X)
    k = int(np.argsort(-_libm.cabs(eig), kind="stable")[0])
    N = controller.N
    u = vectors[:N, k][::-1]                   # u(k - N) .. u(k - 1): points 0 .. N - 1
    size = _libm.cabs(np.fft.fft(u))
    full = size * size                          # a complex mode: harmonic h at bins h and N - h
    power = full[:N // 2 + 1].copy()
    power[1:(N + 1) // 2] += full[N - 1:N // 2:-1]
    total = float(np.sum(power))
    harmonic = int(np.argmax(power))
    size = _libm.cabs(u)
    top = np.sort(np.argsort(-size, kind="stable")[:points])
    return {"modulus": float(_libm.cabs(eig[k])),
            "angle_deg": float(_libm.angle(eig[k]) * (180.0 / np.pi)),
            "harmonic": harmonic, "harmonic_share": float(power[harmonic] / total) if total
            else 0.0, "points": [int(j) for j in top]}


def require_stable(controller, plant=None, force=False):
    """Raise ``ValueError`` unless the lifted loop is stable (``force=True`` only warns)."""
    result = lifted_stability(controller, plant)
    if not result.stable:
        message = (f"controller: the lifted closed loop has spectral radius "
                   f"{result.spectral_radius:.4f} >= 1 (eq. 16); the design is unstable and is "
                   f"not run on the rig unless forced")
        if not force:
            raise ValueError(message)
        warnings.warn(message, RuntimeWarning, stacklevel=2)
    return result


# --------------------------------------------------------------------------------------------
# The loop's fixed point (the offline simulation of eq. 15 run to its end)

@dataclass
class FixedPoint:
    """Where the repetitive loop of eq. (15) on a plant settles for a perturbed reference, in
    periodic steady state: the total input ``input`` (N,) and the error ``error`` (N,) it leaves
    on that plant (:func:`repetitive_fixed_point`)."""

    input: np.ndarray
    error: np.ndarray

    @property
    def error_rms(self):
        return float(np.sqrt(np.mean(np.square(self.error))))


def repetitive_operators(controller):
    r"""The two one-period operators of eq. (15) in periodic steady state, ``(Q, W)`` (N, N):
    :math:`u_{rep} = Q\,(u_{rep} + w)` one period later and :math:`w = W e`, the correction of
    the phase k from the errors of the period (:meth:`~ehlib.core.repetitive.RepetitiveController.corrections`,
    :meth:`~ehlib.core.repetitive.RepetitiveController.inputs`, the samples beyond the period's
    end wrapped round to its start)."""
    if not isinstance(controller, RepetitiveController):
        raise ValueError(f"controller: expected a RepetitiveController, got "
                         f"{type(controller).__name__}")
    N, h, width = controller.N, controller.q_half, controller.M.shape[1]
    rows = np.arange(N)
    Q = np.zeros((N, N))
    for c in range(controller.q.size):        # u_rep(k) = sum_c q[2h - c] x(k - N - h + c)
        np.add.at(Q, (rows, (rows - h + c) % N), controller.q[controller.q.size - 1 - c])
    W = np.zeros((N, N))
    for l in range(width):                    # w(k) = sum_l W[k, l] e(k + L - l)
        np.add.at(W, (rows, (rows + controller.L - l) % N), controller.W[:, l])
    return Q, W


def repetitive_fixed_point(controller, r_delta, plant=None):
    r"""The fixed point of the repetitive loop of eq. (15) on ``plant`` (default: the
    controller's own model) for the perturbed reference ``r_delta``: what the offline simulation
    of the feedforward converges to when it runs to its end, solved on the lifted operators
    instead of simulated. With G the plant's one-period operator
    (:func:`ehlib.core.learning.lifted_operator`) and Q, W of :func:`repetitive_operators`,
    :math:`u = Q (u + W (r - G u))`, so

    .. math::  (I - Q + Q W G)\, u^* = Q W r_\Delta, \qquad e^* = r_\Delta - G u^*.

    Without Q (``q_order = 0``) and with W G invertible the error is zero; with Q it is not,
    since Q and the point-by-point inverses do not commute. The loop need not converge to it
    (:func:`lifted_stability`); a singular system is a ``ValueError`` naming ``controller``.

    >>> import numpy as np
    >>> from ehlib.core import ident, lifted, repetitive
    >>> model = ident.ARXModel(A=np.array([1.0, -0.5]), B=np.array([0.5, 0.25]), delay=1)
    >>> c = repetitive.RepetitiveController(model, period=50)
    >>> r = 1e-4 * np.sin(2 * np.pi * np.arange(50) / 50)
    >>> fp = lifted.repetitive_fixed_point(c, r)
    >>> run = repetitive.run_repetitive(repetitive.model_plant(model, 400 * 50), c, r, 400)
    >>> bool(np.allclose(run.input[-1], fp.input, rtol=0, atol=1e-12))
    True
    """
    plant = controller.model if plant is None else plant
    r_delta = np.asarray(r_delta, dtype=float)
    if r_delta.shape != (controller.N,) or not np.all(np.isfinite(r_delta)):
        raise ValueError(f"r_delta: expected {controller.N} finite values, got shape "
                         f"{r_delta.shape}")
    G = lifted_operator(plant, controller.N)
    Q, W = repetitive_operators(controller)
    QW = Q @ W
    system = np.eye(controller.N) - Q + QW @ G
    cond = np.linalg.cond(system)
    if not np.isfinite(cond) or cond > 1e14:
        raise ValueError(f"controller: the loop has no unique fixed point on this plant "
                         f"(condition number {cond:.3g})")
    u = np.linalg.solve(system, QW @ r_delta)
    return FixedPoint(input=u, error=r_delta - G @ u)
