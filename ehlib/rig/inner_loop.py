"""Linearised plant of eq. (1) and the inner H-infinity loop giving the plant P_o of eqs. (2)-(3).

The analog proportional loop (gain 1, paper Section 2) is part of the continuous physics
(:mod:`ehlib.rig.hydraulics`); linearising it about rest gives P_o'(s) = x_am(s) / v_3m(s), eq. (1).
A mixed-sensitivity H-infinity controller is designed on that model (as the paper's inner loop
[4] was designed on the model of [7]) and implemented in discrete time at 2 kHz. The closed loop,
seen from ``in_xam`` to the encoder reading ``x_am``, is the discrete plant P_o(q^-1) of eq. (3).

These functions use the physics (they are the designer's model, as in the paper). Everything
downstream of the rig (identification, repetitive control) sees only ``ehlib.Rig``.

The systems carry signal names: ``v3m`` (V) into the linearisation, ``x`` (m) out of it; ``e``
(m) into the controller, ``v3m`` out; ``in_xam`` into P_o and ``x_am`` out of it. Their frequency
responses are evaluated with :func:`frequency_response`, not by calling the system: the states
span pressures in Pa and positions in m, and python-control 0.10's evaluation of the 18-state P_o
(``sys(z)``, ``control.frequency_response``) is wrong there: ``|P_o|`` = 0.39 at 10 Hz and 0.006 at
50 Hz, where the impulse response, scipy and the rig give 0.98 and 0.70.
"""
from __future__ import annotations

import functools
import warnings

import control
import numpy as np
from scipy.linalg import matrix_balance

from .. import _libm
from . import hydraulics
# HINF_WEIGHTS is read here by chapter 2.
from .inner_controllers import HINF_WEIGHTS, design_key, stored_controller  # noqa: F401
from .params import load_rig_parameters

def linearize(params=None, state=None, v3m=0.0, p_s=None):
    """Jacobian linearisation of the physics about ``state`` (default: rest at x = 0).

    Returns a continuous-time ``control.StateSpace`` with input ``v3m`` (V) and output the piston
    position x (m): the stabilised plant P_o'(s) of eq. (1) at that operating point (signals
    ``v3m`` -> ``x``, states named as :data:`ehlib.rig.hydraulics.STATE_NAMES`, system ``P_o_prime``).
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
    return control.ss(jac, b_in.reshape(-1, 1), c, [[0.0]], inputs="v3m", outputs="x",
                      states=list(hydraulics.STATE_NAMES), name="P_o_prime")


def _weights(w):
    s = control.tf("s")
    w1 = (s / w["M1"] + w["wb"]) / (s + w["wb"] * w["A1"])
    w2 = w["k_lo"] * (s / w["wu"] + 1) / (s * w["k_lo"] / (w["wu"] * w["k_hi"]) + 1)
    w3 = (s + w["wt"] / w["M3"]) / (w["eps"] * s + w["wt"])
    return w1, w2, w3


@functools.lru_cache(maxsize=16)
def _design(param_items, weight_items):
    params = dict(param_items)
    w = dict(weight_items)
    # Design model: the linearisation at rest without the Coulomb term (friction is a disturbance
    # to the loop; its smoothed slope at v = 0 would hide the hydraulic resonance) and of the
    # catalogue's critically lapped valve (an overlap's deadband has no slope at null to design
    # on), reduced to its 7 controllable and observable states (at x = 0 the common-mode chamber
    # pressure cancels).
    plant = control.balred(linearize(dict(params, coulomb_friction=0.0, valve_overlap=0.0)), 7)
    scale = params["sensor_gain"]              # normalise: v3m in V -> x in V, unit DC gain
    plant_n = control.ss(plant.A, plant.B, plant.C * scale, plant.D * scale)
    w1, w2, w3 = _weights(w)
    with warnings.catch_warnings():  # augw uses control.connect, deprecated in control 0.10
        warnings.simplefilter("ignore", FutureWarning)
        aug = control.augw(plant_n, w1, w2, w3)
    k_n, _, gamma, _ = control.hinfsyn(aug, 1, 1)
    # controller from e (m) to v3m (V): K = K_n * scale
    k_c = control.ss(k_n.A, k_n.B * scale, k_n.C, k_n.D * scale, inputs="e", outputs="v3m",
                     name="K_hinf")
    # zero-order-hold equivalent: the central H-infinity controller has a pole far beyond the
    # Nyquist frequency, which Tustin would map onto z = -1 (a marginal mode); ZOH maps it to ~0
    k_d = control.c2d(k_c, params["sample_time"], method="zoh")
    return k_d, float(gamma)


def synthesize_hinf_controller(params=None, weights=None):
    """Design the inner-loop controller K(z) afresh: ``(K_d, gamma)``, see :func:`hinf_controller`.

    The synthesis (Riccati equations through slycot, a balanced reduction, a discretisation) runs
    on this machine's BLAS and LAPACK, so its last digits depend on the CPU; the rig itself runs
    the stored result (:func:`stored_hinf_controller`), as hardware runs the controller that was
    once designed and burnt into it.
    """
    design_params, weights = design_key(params, weights)
    return _design(tuple(sorted(design_params.items())), tuple(sorted(weights.items())))


def stored_hinf_controller(params=None, weights=None, path=None):
    """The stored as-built controller ``(K_d, gamma)`` designed for exactly these parameters and
    weights, as a ``control.StateSpace`` (:func:`ehlib.rig.inner_controllers.stored_controller`),
    or ``None`` when ``data/inner_controllers.json`` holds none for them (a rig whose design
    parameters were changed by hand: it is designed afresh, see :func:`hinf_controller`)."""
    found = stored_controller(params, weights, path)
    if found is None:
        return None
    (a, b, c, d), dt, gamma = found
    return (control.ss(a, b.reshape(-1, 1), c.reshape(1, -1), [[d]], dt, inputs="e",
                       outputs="v3m", name="K_hinf"), gamma)


def controller_entry(variant, params, weights=None):
    """One entry of the controller file: the variant's design inputs and its synthesised K(z)."""
    design_params, weights = design_key(params, weights)
    k_d, gamma = synthesize_hinf_controller(params, weights)
    return {"variant": variant, "design_parameters": design_params, "weights": weights,
            "gamma": gamma, "dt": float(k_d.dt),
            "A": np.asarray(k_d.A, dtype=float).tolist(),
            "B": np.asarray(k_d.B, dtype=float)[:, 0].tolist(),
            "C": np.asarray(k_d.C, dtype=float)[0].tolist(), "D": float(k_d.D[0, 0])}


def hinf_controller(params=None, weights=None):
    """The inner-loop controller K(z), from e = in_xam - x_am (m) to v3m (V), and its gamma.

    Mixed-sensitivity H-infinity (``control.augw`` + ``control.hinfsyn``) on the normalised
    linearisation of eq. (1) with the weights :data:`HINF_WEIGHTS`. The minimal design model has 7
    states and each weight one, so the controller has 7 + 3 = 10 states, as the paper's [4].
    Discretised as a zero-order-hold equivalent at the 2 kHz sample rate (signals ``e`` ->
    ``v3m``, system ``K_hinf``).

    The controller is part of the hardware: for the parameters of a named rig variant this is the
    design stored in ``data/inner_controllers.json`` (:func:`stored_hinf_controller`), the same
    bits on every machine; for any other parameters it is synthesised here
    (:func:`synthesize_hinf_controller`), whose last digits depend on the machine's BLAS.
    """
    stored = stored_hinf_controller(params, weights)
    return stored if stored is not None else synthesize_hinf_controller(params, weights)


def inner_plant(params=None, weights=None):
    """The discrete plant P_o(q^-1) of eqs. (2)-(3): from in_xam (m) to x_am (m), sampled at 2 kHz.

    Zero-order-hold discretisation of P_o'(s) (8 states) in negative feedback with the discrete
    H-infinity controller (10 states): an 18-state ``control.StateSpace`` with dt = sample time
    (signals ``in_xam`` -> ``x_am``, system ``P_o``).
    As for the design, P_o'(s) is linearised without the Coulomb term: the slope of the smoothed
    friction law at v = 0 is a damper that a moving piston never sees.
    """
    params = load_rig_parameters() if params is None else params
    k_d, _ = hinf_controller(params, weights)
    g_d = control.c2d(linearize(dict(params, coulomb_friction=0.0)), params["sample_time"],
                      method="zoh")
    return control.ss(control.feedback(g_d * k_d, 1), inputs="in_xam", outputs="x_am", name="P_o")


def balanced(sys):
    """``sys`` after a diagonal similarity that balances its A (``scipy.linalg.matrix_balance``).

    The rig's state-space models mix pressures (1e7 Pa) and positions (1e-3 m): rows and columns
    of A differ by ten orders of magnitude, and eigenvalue and zero computations on them lose most
    of their digits, differently with each CPU's BLAS kernels. The same system, balanced, has the
    same transfer function and well-determined poles and zeros.
    """
    a, b, c, d = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
    a_bal, t = matrix_balance(a, permute=False, separate=False)
    return control.ss(a_bal, np.linalg.solve(t, b), c @ t, d, sys.dt,
                      inputs=sys.input_labels, outputs=sys.output_labels, name=sys.name)


def zeros(sys):
    """Transmission zeros of ``sys``, computed on its balanced realisation (:func:`balanced`).

    On the unbalanced 18-state P_o, ``sys.zeros()`` returns zeros that move by orders of
    magnitude from one BLAS kernel set to another (a pair near ``|z|`` = 79 on one, 34 on another);
    balanced, they agree to many digits.
    """
    return balanced(sys).zeros()


def frequency_response(sys, f_hz):
    """Complex frequency response of a SISO ``control.StateSpace`` at frequencies ``f_hz`` (Hz).

    C (zI - A)^-1 B + D at z = exp(j 2 pi f T) (discrete) or s = j 2 pi f (continuous), solved
    after a diagonal balancing of A (``scipy.linalg.matrix_balance``): the rig's state-space
    models mix pressures (1e7 Pa) and positions (1e-3 m), on which python-control's own evaluation
    (``sys(z)``, ``frequency_response``) loses all accuracy.
    """
    f = np.atleast_1d(np.asarray(f_hz, dtype=float))
    if f.ndim != 1 or not np.all(np.isfinite(f)):
        raise ValueError("f_hz: expected finite frequencies in Hz")
    if sys.ninputs != 1 or sys.noutputs != 1:
        raise ValueError(f"sys: expected a single-input single-output system, got "
                         f"{sys.noutputs}x{sys.ninputs}")
    bal = balanced(sys)
    a_bal, b_bal, c_bal, d = (np.asarray(m, dtype=float) for m in (bal.A, bal.B, bal.C, bal.D))
    if sys.dt:
        points = _libm.unit_circle(2 * np.pi * f * sys.dt)
    else:
        points = 2j * np.pi * f
    eye = np.eye(a_bal.shape[0])
    return np.array([(c_bal @ np.linalg.solve(z * eye - a_bal, b_bal))[0, 0] + d[0, 0]
                     for z in points])


def loop_margins(params=None, weights=None, f_hz=None):
    """Margins and speed of the inner loop on the rest linearisation, as a dict of floats.

    The loop L(z) = P_o'(z) K(z) (the ZOH plant without the Coulomb term, as for the design, and
    the discrete H-infinity controller) on a grid ``f_hz`` (default 0.05 Hz steps up to the
    Nyquist frequency). Keys: ``gamma``; ``bandwidth_hz`` the -3 dB frequency of P_o = L / (1 + L)
    (relative to its DC gain); ``crossover_hz`` and ``phase_margin_deg`` at the lowest ``|L| = 1``;
    ``gain_margin_db`` the smallest ``1/|L|`` at a phase crossover (L real and negative) and
    ``phase_crossover_hz`` where; ``sensitivity_peak`` max ``|1/(1 + L)|`` and its frequency;
    ``complementary_peak`` max ``|P_o|``; ``spectral_radius`` of P_o (below 1: stable).
    """
    params = load_rig_parameters() if params is None else params
    ts = params["sample_time"]
    f = np.arange(0.05, 0.5 / ts, 0.05) if f_hz is None else np.asarray(f_hz, dtype=float)
    k_d, gamma = hinf_controller(params, weights)
    g_d = control.c2d(linearize(dict(params, coulomb_friction=0.0)), ts, method="zoh")
    loop = frequency_response(g_d, f) * frequency_response(k_d, f)
    sens = 1.0 / (1.0 + loop)
    comp = loop * sens
    mag = _libm.cabs(comp)
    below = np.nonzero(mag < mag[0] / np.sqrt(2.0))[0]
    bandwidth = float(f[below[0]]) if below.size else float("nan")
    cross = np.nonzero(np.diff(np.sign(_libm.cabs(loop) - 1.0)))[0]
    phase_cross = [i for i in np.nonzero(np.diff(np.sign(loop.imag)))[0] if loop[i].real < 0]
    if phase_cross:
        worst = min(phase_cross, key=lambda i: 1.0 / _libm.cabs(loop[i]))
        gain_margin, phase_f = -20 * _libm.log10(_libm.cabs(loop[worst])), f[worst]
    else:
        gain_margin, phase_f = float("inf"), float("nan")
    if cross.size:
        i = cross[0]
        crossover = f[i]
        phase_margin = 180.0 - abs(np.degrees(_libm.angle(loop[i])))
    else:
        crossover, phase_margin = float("nan"), float("inf")
    closed = control.feedback(g_d * k_d, 1)
    peak = int(np.argmax(_libm.cabs(sens)))
    return {"gamma": float(gamma), "bandwidth_hz": bandwidth, "crossover_hz": float(crossover),
            "phase_margin_deg": float(phase_margin), "gain_margin_db": float(gain_margin),
            "phase_crossover_hz": float(phase_f), "sensitivity_peak": float(_libm.cabs(sens[peak])),
            "sensitivity_peak_hz": float(f[peak]), "complementary_peak": float(mag.max()),
            "spectral_radius": float(np.max(_libm.cabs(np.linalg.eigvals(closed.A))))}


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

    ``record`` is a :class:`ehlib.rig.simulator.PhysicsRecord` (a run of the rig's insides, for the system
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
    """Flow-gain factor ``sqrt((p_s - |p_L|) / p_s)`` of the valve at a state (Merritt eq. 5-47)."""
    params = load_rig_parameters() if params is None else params
    p_load = state[4] - state[5]
    return float(np.sqrt(max(params["supply_pressure"] - abs(p_load), 0.0) /
                         params["supply_pressure"]))
