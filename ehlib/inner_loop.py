"""Linearised plant of eq. (1) and the inner H-infinity loop giving the plant P_o of eqs. (2)-(3).

The analog proportional loop (gain 1, paper Section 2) is part of the continuous physics
(:mod:`ehlib.hydraulics`); linearising it about rest gives P_o'(s) = x_am(s) / v_3m(s), eq. (1).
A mixed-sensitivity H-infinity controller is designed on that model (as the paper's inner loop
[4] was designed on the model of [7]) and implemented in discrete time at 2 kHz. The closed loop,
seen from ``in_xam`` to the encoder reading ``x_am``, is the discrete plant P_o(q^-1) of eq. (3).

These functions use the physics (they are the designer's model, as in the paper). Everything
downstream of the rig (identification, repetitive control) sees only ``ehlib.Rig``.
"""
from __future__ import annotations

import functools
import warnings

import control
import numpy as np

from . import hydraulics
from .params import load_rig_parameters

#: Mixed-sensitivity weights (continuous time, on the plant normalised to unit DC gain):
#: W1 = (s/M1 + wb) / (s + wb*A1) on S (near-integral action, S bandwidth wb, peak M1),
#: W2 = k_lo (s/wu + 1) / (s k_lo/(wu k_hi) + 1) on K S (control effort, rising from k_lo to k_hi),
#: W3 = (s + wt/M3) / (eps*s + wt) on T (roll-off above wt for the unmodelled valve dynamics).
#: ``wb`` is replaced by 2 pi times the rig parameter ``inner_loop_bandwidth`` (data file).
HINF_WEIGHTS = {"wb": 2 * np.pi * 20.0, "M1": 1.5, "A1": 1e-4,
                "k_lo": 0.01, "k_hi": 2.0, "wu": 2 * np.pi * 50.0,
                "wt": 2 * np.pi * 120.0, "M3": 1.5, "eps": 0.1}


def linearize(params=None, state=None, v3m=0.0, p_s=None):
    """Jacobian linearisation of the physics about ``state`` (default: rest at x = 0).

    Returns a continuous-time ``control.StateSpace`` with input ``v3m`` (V) and output the piston
    position x (m): the stabilised plant P_o'(s) of eq. (1) at that operating point.
    """
    params = load_rig_parameters() if params is None else params
    p = hydraulics.pack(params)
    p_s = params["supply_pressure"] if p_s is None else p_s
    state = hydraulics.rest_state(p_s, p) if state is None else np.asarray(state, float)
    if state.shape != (hydraulics.N_STATES,):
        raise ValueError(f"state: expected shape ({hydraulics.N_STATES},), got {state.shape}")
    jac, b_in, _ = hydraulics.jacobian(state, v3m, p_s, p)
    c = np.zeros((1, hydraulics.N_STATES))
    c[0, 7] = 1.0
    return control.ss(jac, b_in.reshape(-1, 1), c, [[0.0]])


def _weights(w):
    s = control.tf("s")
    w1 = (s / w["M1"] + w["wb"]) / (s + w["wb"] * w["A1"])
    w2 = w["k_lo"] * (s / w["wu"] + 1) / (s * w["k_lo"] / (w["wu"] * w["k_hi"]) + 1)
    w3 = (s + w["wt"] / w["M3"]) / (w["eps"] * s + w["wt"])
    return w1, w2, w3


@functools.lru_cache(maxsize=8)
def _design(param_items, weight_items):
    params = dict(param_items)
    w = dict(weight_items)
    # Design model: the linearisation at rest without the Coulomb term (friction is a disturbance
    # to the loop; its smoothed slope at v = 0 would hide the hydraulic resonance), reduced to its
    # 7 controllable and observable states (at x = 0 the common-mode chamber pressure cancels).
    plant = control.balred(linearize(dict(params, coulomb_friction=0.0)), 7)
    scale = params["sensor_gain"]              # normalise: v3m in V -> x in V, unit DC gain
    plant_n = control.ss(plant.A, plant.B, plant.C * scale, plant.D * scale)
    w1, w2, w3 = _weights(w)
    with warnings.catch_warnings():  # augw uses control.connect, deprecated in control 0.10
        warnings.simplefilter("ignore", FutureWarning)
        aug = control.augw(plant_n, w1, w2, w3)
    k_n, _, gamma, _ = control.hinfsyn(aug, 1, 1)
    # controller from e (m) to v3m (V): K = K_n * scale
    k_c = control.ss(k_n.A, k_n.B * scale, k_n.C, k_n.D * scale)
    # zero-order-hold equivalent: the central H-infinity controller has a pole far beyond the
    # Nyquist frequency, which Tustin would map onto z = -1 (a marginal mode); ZOH maps it to ~0
    k_d = control.c2d(k_c, params["sample_time"], method="zoh")
    return k_d, float(gamma)


def hinf_controller(params=None, weights=None):
    """The inner-loop controller K(z), from e = in_xam - x_am (m) to v3m (V), and its gamma.

    Mixed-sensitivity H-infinity (``control.augw`` + ``control.hinfsyn``) on the normalised
    linearisation of eq. (1) with the weights :data:`HINF_WEIGHTS`. The minimal design model has 7
    states and each weight one, so the controller has 7 + 3 = 10 states, as the paper's [4].
    Discretised as a zero-order-hold equivalent at the 2 kHz sample rate.
    """
    params = load_rig_parameters() if params is None else params
    if weights is None:
        weights = dict(HINF_WEIGHTS, wb=2 * np.pi * params["inner_loop_bandwidth"])
    return _design(tuple(sorted(params.items())), tuple(sorted(weights.items())))


def inner_plant(params=None, weights=None):
    """The discrete plant P_o(q^-1) of eqs. (2)-(3): from in_xam (m) to x_am (m), sampled at 2 kHz.

    Zero-order-hold discretisation of P_o'(s) (8 states) in negative feedback with the discrete
    H-infinity controller (10 states): an 18-state ``control.StateSpace`` with dt = sample time.
    As for the design, P_o'(s) is linearised without the Coulomb term: the slope of the smoothed
    friction law at v = 0 is a damper that a moving piston never sees.
    """
    params = load_rig_parameters() if params is None else params
    k_d, _ = hinf_controller(params, weights)
    g_d = control.c2d(linearize(dict(params, coulomb_friction=0.0)), params["sample_time"],
                      method="zoh")
    return control.feedback(g_d * k_d, 1)


def delay_of(sys_d, tol=1e-12):
    """Delay d of eq. (3): the index of the first non-negligible Markov parameter of ``sys_d``."""
    a, b, c, d = (np.asarray(m) for m in (sys_d.A, sys_d.B, sys_d.C, sys_d.D))
    markov = [float(d[0, 0])]
    x = b
    for _ in range(a.shape[0] + 1):
        markov.append(float((c @ x)[0, 0]))
        x = a @ x
    scale = max(abs(m) for m in markov)
    for k, m in enumerate(markov):
        if abs(m) > tol * scale:
            return k
    raise ValueError("sys_d: all Markov parameters vanish")


def linearize_along(record, indices, params=None):
    """Frozen linearisations P_o'(s) at samples ``indices`` of a physics record.

    ``record`` is a :class:`ehlib.rig.PhysicsRecord` (a run of the rig's insides, for the system
    description only). Returns a list of continuous ``control.StateSpace`` from v3m to x.
    """
    params = load_rig_parameters() if params is None else params
    out = []
    for k in indices:
        if not 0 <= k < record.states.shape[0]:
            raise ValueError(f"indices: {k} is outside the record of {record.states.shape[0]}")
        out.append(linearize(params, record.states[k], record.v3m[k], record.p_s[k]))
    return out


def load_pressure_gain(state, params=None):
    """Flow-gain factor sqrt((p_s - |p_L|) / p_s) of the valve at a state (Merritt eq. 5-47)."""
    params = load_rig_parameters() if params is None else params
    p_load = state[4] - state[5]
    return float(np.sqrt(max(params["supply_pressure"] - abs(p_load), 0.0) /
                         params["supply_pressure"]))
