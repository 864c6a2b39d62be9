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

from .checks import integer
from .ident import PeriodicARXModel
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
    return float(np.max(np.abs(np.linalg.eigvals(phi))))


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
    order = np.argsort(-np.abs(eig))
    return LiftedStability(spectral_radius=float(np.abs(eig[order[0]])),
                           dominant=eig[order[:n_dominant]], n_states=X.shape[0])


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
