"""The rig's exact linearisation about a periodic orbit: what only a simulator has.

A perfect identification about a nominal input would find the discrete-time linear periodic
system that the deterministic rig (no encoder noise, no quantisation, no pump ripple, no supply
drift: :data:`DETERMINISTIC`) follows for small deviations about the periodic orbit that the
nominal input reaches. This module computes it from the rig's insides, which no algorithm of the
paper may read: it is here to tell the method's own limit from the limits of identification
(the book's diagnosis of the paper's design), and it is labelled so wherever it is used.

One sample k of the loop (:mod:`ehlib.rig.simulator`) maps the physical state s (8, at the start
of the sample), the inner controller's state xi (10) and the command in_xam(k) to the next
states: the encoder reading is y(k) = x(kT) (exactly, here), e = in_xam - y, v3m = C_K xi +
D_K e, xi+ = A_K xi + B_K e, and s+ is ``substeps`` RK4 steps of the physics with v3m held. Its
Jacobian about the orbit is, with F_k = ds+/ds and g_k = ds+/dv3m (the RK4 steps differentiated
exactly, stage by stage, from :func:`ehlib.rig.hydraulics.jacobian`) and c the row that picks x::

    [ds+ ]   [F_k - g_k D_K c   g_k C_K] [ds ]   [g_k D_K]
    [dxi+] = [   -B_K c           A_K  ] [dxi] + [  B_K  ] d in_xam(k),    dy(k) = [c 0] [ds; dxi]

18 states a point (8 physical, 10 of the inner controller), N points a period
(:class:`LinearisedLoop`). A component clamped in the step (the spool on its stop, a chamber at
the cavitation floor) has a zero row: at a kink the one-sided derivative of the branch taken.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _libm
from . import hydraulics
from .params import resolve_parameters
from .simulator import inner_controller, simulate

#: The overrides that make the rig deterministic: no encoder noise and no quantisation (a
#: resolution of 0), no pump ripple, no supply drift.
DETERMINISTIC = {"encoder_noise": 0.0, "encoder_resolution": 0.0, "pressure_drift_rms": 0.0,
                 "pressure_ripple": 0.0}


def deterministic(params=None, variant=None):
    """The parameters of ``params`` (or of the rig ``variant``) with :data:`DETERMINISTIC`."""
    return dict(resolve_parameters(params, variant), **DETERMINISTIC)


@dataclass
class LinearisedLoop:
    """The rig's loop linearised about a periodic orbit, one point of the period a row.

    ``A`` (N, 18, 18), ``B`` (N, 18) and ``C`` (18,): ``z(k + 1) = A[k mod N] z(k) + B[k mod
    N] u(k)``, ``y(k) = C z(k)``, in deviations from the orbit (m for the input and output); the
    states are s (8, SI units) then xi. ``in_nom`` and ``x_nom`` (N,) are the orbit's input and
    output, ``periodicity`` the largest change of the piston position from the orbit's last
    period to the one before (m): how far the orbit is from periodic. ``kinks`` counts the
    points of the period at which a state is clamped in the step (the spool on its stop, a
    chamber at the cavitation floor): there the linearisation holds only for deviations that
    stay on the side of the kink the orbit is on.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    in_nom: np.ndarray
    x_nom: np.ndarray
    periodicity: float
    kinks: int = 0

    @property
    def period(self):
        return self.A.shape[0]

    def simulate(self, u):
        """The output deviations for the input deviations ``u`` from zero initial states."""
        u = np.asarray(u, dtype=float)
        z = np.zeros(self.A.shape[1])
        y = np.empty(u.size)
        for k in range(u.size):
            j = k % self.period
            y[k] = self.C @ z
            z = self.A[j] @ z + self.B[j] * u[k]
        return y

    def monodromy_radius(self):
        """The spectral radius of the product of the period's A: below 1, the orbit is stable."""
        M = np.eye(self.A.shape[1])
        for A in self.A:
            M = A @ M
        return float(np.max(_libm.cabs(np.linalg.eigvals(M))))


def _step_jacobian(s, v3m, p_s, p, h, n_sub):
    """``(clamped, F, g)``: whether a state was clamped in the ``n_sub`` RK4 steps of length
    ``h`` from ``s`` with ``v3m`` held, and their exact derivatives with respect to ``s`` (8x8)
    and ``v3m`` (8,)."""
    eye = np.eye(hydraulics.N_STATES)
    F = eye.copy()
    g = np.zeros(hydraulics.N_STATES)
    s = np.array(s, dtype=float)
    any_clamped = False
    work = [np.zeros(hydraulics.N_STATES) for _ in range(5)]

    def f(x):
        out = np.zeros(hydraulics.N_STATES)
        hydraulics.derivatives(x, v3m, p_s, p, out)
        jac, b_in, _ = hydraulics.jacobian(x, v3m, p_s, p)
        return out, jac, b_in

    for _ in range(n_sub):
        k1, J1, b1 = f(s)
        d1, e1 = J1, b1
        k2, J2, b2 = f(s + 0.5 * h * k1)
        d2, e2 = J2 @ (eye + 0.5 * h * d1), J2 @ (0.5 * h * e1) + b2
        k3, J3, b3 = f(s + 0.5 * h * k2)
        d3, e3 = J3 @ (eye + 0.5 * h * d2), J3 @ (0.5 * h * e2) + b3
        k4, J4, b4 = f(s + h * k3)
        d4, e4 = J4 @ (eye + h * d3), J4 @ (h * e3) + b4
        M = eye + h / 6.0 * (d1 + 2.0 * d2 + 2.0 * d3 + d4)
        m = h / 6.0 * (e1 + 2.0 * e2 + 2.0 * e3 + e4)
        before = s.copy()
        hydraulics.rk4_step(s, v3m, p_s, p, h, *work)     # the rig's own step, with its clamps
        free = before + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        clamped = s != free
        any_clamped = any_clamped or bool(clamped.any())
        M[clamped] = 0.0
        m[clamped] = 0.0
        F = M @ F
        g = M @ g + m
    return any_clamped, F, g


def linearise(in_nom, params=None, variant=None, periods=40):
    """The deterministic rig's loop linearised about the orbit of the nominal input ``in_nom``
    (one period, m): a :class:`LinearisedLoop`.

    The rig (``params`` or ``variant``, made deterministic) runs ``in_nom`` from rest for
    ``periods`` periods; the last one is the orbit (its states recorded at the start of each
    sample), about which each sample's step is differentiated (module docstring).

    Raises
    ------
    ValueError
        ``in_nom`` not a finite 1-D period, ``periods`` not an integer >= 2, or an orbit that
        has not settled (its position changing by more than a nanometre from one period to the
        next: a loop that does not converge to a periodic orbit has no linearisation about one).
    """
    in_nom = np.asarray(in_nom, dtype=float)
    if in_nom.ndim != 1 or in_nom.size < 2 or not np.all(np.isfinite(in_nom)):
        raise ValueError("in_nom: expected one period of the nominal input, finite values")
    if isinstance(periods, bool) or int(periods) != periods or periods < 2:
        raise ValueError(f"periods: expected an integer >= 2, got {periods!r}")
    pr = deterministic(params, variant)
    N = in_nom.size
    rec = simulate(np.tile(in_nom, int(periods)), params=pr)
    states = rec.states.reshape(int(periods), N, hydraulics.N_STATES)
    x = rec.x_am.reshape(int(periods), N)
    periodicity = float(np.max(np.abs(x[-1] - x[-2])))
    if periodicity > 1e-9:
        raise ValueError(f"in_nom: the rig has not settled on a periodic orbit after {periods} "
                         f"periods (its position moves by {periodicity:.2g} m from one to the "
                         f"next)")
    p = hydraulics.pack(pr)
    n_sub = int(pr["substeps"])
    h = pr["sample_time"] / n_sub
    a_k, b_k, c_k, d_k = inner_controller({k: v for k, v in pr.items() if k != "substeps"})
    n_s, n_xi = hydraulics.N_STATES, a_k.shape[0]
    c = np.zeros(n_s)
    c[7] = 1.0
    A = np.zeros((N, n_s + n_xi, n_s + n_xi))
    B = np.zeros((N, n_s + n_xi))
    v3m = rec.v3m.reshape(int(periods), N)[-1]
    kinks = 0
    for k in range(N):
        clamped, F, g = _step_jacobian(states[-1, k], v3m[k], pr["supply_pressure"], p, h,
                                       n_sub)
        kinks += clamped
        A[k, :n_s, :n_s] = F - np.outer(g * d_k, c)
        A[k, :n_s, n_s:] = np.outer(g, c_k)
        A[k, n_s:, :n_s] = -np.outer(b_k, c)
        A[k, n_s:, n_s:] = a_k
        B[k, :n_s] = g * d_k
        B[k, n_s:] = b_k
    C = np.concatenate([c, np.zeros(n_xi)])
    return LinearisedLoop(A=A, B=B, C=C, in_nom=in_nom.copy(), x_nom=x[-1].copy(),
                          periodicity=periodicity, kinks=int(kinks))
