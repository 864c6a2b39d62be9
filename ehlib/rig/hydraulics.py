"""The continuous-time physics of the rig: two-stage servovalve, double-rod actuator, analog loop.

This is the one implementation of the nonlinear model. The functions work on plain floats and
float arrays so that the same source runs as ordinary Python (``NUMBA_DISABLE_JIT=1``, or no numba)
and, when numba is installed, compiled (:func:`ehlib._jit.jit`).

State vector ``s`` (SI units; spool and current in units of their rated values)::

    s[0] i_n     torque-motor current / rated current
    s[1] theta   pilot stage (torque motor, flapper) deflection, in spool units
    s[2] dtheta  its rate, 1/s
    s[3] x_s     main spool position / rated travel (hard stop at +-spool_travel_limit)
    s[4] p_A     chamber A pressure, Pa
    s[5] p_B     chamber B pressure, Pa
    s[6] v       piston velocity, m/s
    s[7] x       piston position, m (x_am)

Inputs: ``v3m`` the voltage command of the analog proportional loop (paper Section 2) and the
supply pressure ``p_s``. Equations (Merritt, Hydraulic Control Systems, ch. 2, 5 and 6)::

    u      = sat(k_amp * k_p * (v3m - k_x * x))                      servo amplifier
    di/dt  = (u - i_n) / tau_c                                       coil
    theta'' = w_p^2 (i_n - x_s - theta) - 2 z_p w_p theta'            pilot with feedback wire
    x_s'   = w_s * theta                                             spool (first-order loop)
    Q_A    = K_v [ a(x_s) r(p_s - p_A) - a(-x_s) r(p_A - p_T) ]        orifice law, 4 lands
    Q_B    = K_v [ a(-x_s) r(p_s - p_B) - a(x_s) r(p_B - p_T) ]
    p_A'   = beta / (V_0 + A x) (Q_A - A v - C_i (p_A - p_B))     (held at p_cav when falling
    p_B'   = beta / (V_0 - A x) (Q_B + A v + C_i (p_A - p_B))      below it: cavitation)
    M v'   = A (p_A - p_B) - b v - F_c tanh(v / v_c)
    x'     = v

with ``a(z) = (z + sqrt(z^2 + u0^2)) / 2`` the open area of a metering land (a critically lapped
land, ``a -> max(z, 0)`` for ``|z| >> u0``, rounded over the null leakage width ``u0``: at null each
land gives half the flow gain, so the valve's gain at null equals its gain off null), a land
overlapped by ``o`` (``valve_overlap``, 0 for the critically lapped valve) opening as
``a(z - o)``: a deadband of ``2 o`` about null, and
``r(dp) = dp (dp^2 + delta^2)^(-1/4)`` the square-root law smoothed below ``delta``
(``r -> sign(dp) sqrt(|dp|)`` for ``|dp| >> delta``).
"""
from __future__ import annotations

import math

import numpy as np

from .._jit import jit
from .._libm import tanh1

N_STATES = 8
STATE_NAMES = ("i_n", "theta", "dtheta", "x_s", "p_A", "p_B", "v", "x")

# Layout of the packed parameter vector (index constants are read by compiled code).
(P_TAU_C, P_WP, P_ZP, P_WS, P_XS_MAX, P_KV, P_U0, P_DELTA, P_PT, P_A, P_V0, P_BETA, P_CI, P_M,
 P_B, P_FC, P_VC, P_KX, P_KAMP, P_KP, P_USAT, P_CAV, P_LAP) = range(23)
N_PARAMS = 23


def pack(params):
    """Pack a parameter dict (``ehlib.rig.params.load_rig_parameters``) into the vector the physics uses."""
    p = np.zeros(N_PARAMS)
    p[P_TAU_C] = params["coil_time_constant"]
    p[P_WP] = 2 * math.pi * params["pilot_natural_frequency"]
    p[P_ZP] = params["pilot_damping"]
    p[P_WS] = 2 * math.pi * params["spool_bandwidth"]
    p[P_XS_MAX] = params["spool_travel_limit"]
    # rated flow at the rated total drop, i.e. half of it across each of the two metering lands
    p[P_KV] = params["valve_rated_flow"] / math.sqrt(params["valve_rated_drop"] / 2)
    p[P_U0] = params["valve_underlap"]
    p[P_DELTA] = params["sqrt_regularisation"]
    p[P_PT] = params["tank_pressure"]
    p[P_A] = params["piston_area"]
    p[P_V0] = params["dead_volume"] + params["piston_area"] * params["half_stroke"]
    p[P_BETA] = params["bulk_modulus"]
    p[P_CI] = params["leakage_coefficient"]
    p[P_M] = params["moving_mass"]
    p[P_B] = params["viscous_friction"]
    p[P_FC] = params["coulomb_friction"]
    p[P_VC] = params["coulomb_velocity"]
    p[P_KX] = params["sensor_gain"]
    p[P_KAMP] = params["amplifier_gain"]
    p[P_KP] = params["proportional_gain"]
    p[P_USAT] = params["amplifier_saturation"]
    p[P_CAV] = params["cavitation_pressure"]
    p[P_LAP] = params["valve_overlap"]
    if not p[P_LAP] >= 0.0:
        raise ValueError(f"valve_overlap: expected a lap >= 0 (fraction of rated travel; an "
                         f"underlap is valve_underlap), got {params['valve_overlap']!r}")
    return p


@jit
def smooth_sqrt(dp, delta):
    """Regularised orifice law r(dp) = dp (dp^2 + delta^2)^(-1/4)."""
    return dp / math.sqrt(math.sqrt(dp * dp + delta * delta))


@jit
def smooth_sqrt_slope(dp, delta):
    """dr/d(dp) = (dp^2/2 + delta^2) (dp^2 + delta^2)^(-5/4)."""
    q = dp * dp + delta * delta
    return (0.5 * dp * dp + delta * delta) / (q * math.sqrt(math.sqrt(q)))


@jit
def land_opening(z, width):
    """Open area of a metering land, a(z) = (z + sqrt(z^2 + width^2)) / 2 (spool units)."""
    return 0.5 * (z + math.sqrt(z * z + width * width))


@jit
def land_opening_slope(z, width):
    """da/dz = (1 + z / sqrt(z^2 + width^2)) / 2."""
    return 0.5 * (1.0 + z / math.sqrt(z * z + width * width))


@jit
def derivatives(s, v3m, p_s, p, ds):
    """Write ds/dt of the state ``s`` into ``ds`` (the equations of the module docstring)."""
    x = s[7]
    v = s[6]
    u = p[P_KAMP] * p[P_KP] * (v3m - p[P_KX] * x)
    if u > p[P_USAT]:
        u = p[P_USAT]
    elif u < -p[P_USAT]:
        u = -p[P_USAT]
    wp = p[P_WP]
    ds[0] = (u - s[0]) / p[P_TAU_C]
    ds[1] = s[2]
    ds[2] = wp * wp * (s[0] - s[3] - s[1]) - 2.0 * p[P_ZP] * wp * s[2]
    dxs = p[P_WS] * s[1]
    if (s[3] >= p[P_XS_MAX] and dxs > 0.0) or (s[3] <= -p[P_XS_MAX] and dxs < 0.0):
        dxs = 0.0
    ds[3] = dxs
    xs = s[3]
    u0 = p[P_U0]
    lap = p[P_LAP]
    delta = p[P_DELTA]
    p_a = s[4]
    p_b = s[5]
    pt = p[P_PT]
    open_pos = land_opening(xs - lap, u0)
    open_neg = land_opening(-xs - lap, u0)
    q_a = p[P_KV] * (open_pos * smooth_sqrt(p_s - p_a, delta) - open_neg * smooth_sqrt(p_a - pt, delta))
    q_b = p[P_KV] * (open_neg * smooth_sqrt(p_s - p_b, delta) - open_pos * smooth_sqrt(p_b - pt, delta))
    area = p[P_A]
    q_leak = p[P_CI] * (p_a - p_b)
    ds[4] = p[P_BETA] / (p[P_V0] + area * x) * (q_a - area * v - q_leak)
    ds[5] = p[P_BETA] / (p[P_V0] - area * x) * (q_b + area * v + q_leak)
    # cavitation: a chamber at the vapour / air-release pressure cannot fall further
    if p_a <= p[P_CAV] and ds[4] < 0.0:
        ds[4] = 0.0
    if p_b <= p[P_CAV] and ds[5] < 0.0:
        ds[5] = 0.0
    force = area * (p_a - p_b) - p[P_B] * v - p[P_FC] * tanh1(v / p[P_VC])
    ds[6] = force / p[P_M]
    ds[7] = v


def jacobian(s, v3m, p_s, p):
    """Analytic Jacobians (A, b_v3m, b_ps) of :func:`derivatives` at (s, v3m, p_s).

    A is d(ds)/ds (8x8), b_v3m and b_ps the derivatives with respect to the two inputs. At a
    kink of the model (amplifier or spool limit) the one-sided derivative of the branch that
    :func:`derivatives` evaluates is returned.
    """
    jac = np.zeros((N_STATES, N_STATES))
    b_in = np.zeros(N_STATES)
    b_ps = np.zeros(N_STATES)
    x, v, xs, p_a, p_b = s[7], s[6], s[3], s[4], s[5]
    gain = p[P_KAMP] * p[P_KP]
    u = gain * (v3m - p[P_KX] * x)
    saturated = abs(u) > p[P_USAT]
    wp = p[P_WP]
    jac[0, 0] = -1.0 / p[P_TAU_C]
    if not saturated:
        jac[0, 7] = -gain * p[P_KX] / p[P_TAU_C]
        b_in[0] = gain / p[P_TAU_C]
    jac[1, 2] = 1.0
    jac[2, 0] = wp * wp
    jac[2, 1] = -wp * wp
    jac[2, 3] = -wp * wp
    jac[2, 2] = -2.0 * p[P_ZP] * wp
    dxs = p[P_WS] * s[1]
    if not ((xs >= p[P_XS_MAX] and dxs > 0.0) or (xs <= -p[P_XS_MAX] and dxs < 0.0)):
        jac[3, 1] = p[P_WS]
    u0, delta, pt, kv, area = p[P_U0], p[P_DELTA], p[P_PT], p[P_KV], p[P_A]
    lap = p[P_LAP]
    open_pos = land_opening(xs - lap, u0)
    open_neg = land_opening(-xs - lap, u0)
    d_pos = land_opening_slope(xs - lap, u0)      # d open_pos / d xs
    d_neg = -land_opening_slope(-xs - lap, u0)    # d open_neg / d xs
    r_sa, r_at = smooth_sqrt(p_s - p_a, delta), smooth_sqrt(p_a - pt, delta)
    r_sb, r_bt = smooth_sqrt(p_s - p_b, delta), smooth_sqrt(p_b - pt, delta)
    g_sa, g_at = smooth_sqrt_slope(p_s - p_a, delta), smooth_sqrt_slope(p_a - pt, delta)
    g_sb, g_bt = smooth_sqrt_slope(p_s - p_b, delta), smooth_sqrt_slope(p_b - pt, delta)
    dqa_dxs = kv * (d_pos * r_sa - d_neg * r_at)
    dqa_dpa = kv * (-open_pos * g_sa - open_neg * g_at)
    dqa_dps = kv * open_pos * g_sa
    dqb_dxs = kv * (d_neg * r_sb - d_pos * r_bt)
    dqb_dpb = kv * (-open_neg * g_sb - open_pos * g_bt)
    dqb_dps = kv * open_neg * g_sb
    q_a = kv * (open_pos * r_sa - open_neg * r_at)
    q_b = kv * (open_neg * r_sb - open_pos * r_bt)
    ci = p[P_CI]
    va = p[P_V0] + area * x
    vb = p[P_V0] - area * x
    ka = p[P_BETA] / va
    kb = p[P_BETA] / vb
    net_a = q_a - area * v - ci * (p_a - p_b)
    net_b = q_b + area * v + ci * (p_a - p_b)
    jac[4, 3] = ka * dqa_dxs
    jac[4, 4] = ka * (dqa_dpa - ci)
    jac[4, 5] = ka * ci
    jac[4, 6] = -ka * area
    jac[4, 7] = -p[P_BETA] * area / (va * va) * net_a
    b_ps[4] = ka * dqa_dps
    jac[5, 3] = kb * dqb_dxs
    jac[5, 4] = kb * ci
    jac[5, 5] = kb * (dqb_dpb - ci)
    jac[5, 6] = kb * area
    jac[5, 7] = p[P_BETA] * area / (vb * vb) * net_b
    b_ps[5] = kb * dqb_dps
    if p_a <= p[P_CAV] and net_a < 0.0:
        jac[4, :] = 0.0
        b_ps[4] = 0.0
    if p_b <= p[P_CAV] and net_b < 0.0:
        jac[5, :] = 0.0
        b_ps[5] = 0.0
    mass = p[P_M]
    friction = tanh1(v / p[P_VC])
    sech2 = 1.0 - friction * friction
    jac[6, 4] = area / mass
    jac[6, 5] = -area / mass
    jac[6, 6] = (-p[P_B] - p[P_FC] * sech2 / p[P_VC]) / mass
    jac[7, 6] = 1.0
    return jac, b_in, b_ps


@jit
def rk4_step(s, v3m, p_s, p, h, k1, k2, k3, k4, tmp):
    """One classical Runge-Kutta step of length ``h`` in place on ``s`` (work arrays given)."""
    derivatives(s, v3m, p_s, p, k1)
    for i in range(N_STATES):
        tmp[i] = s[i] + 0.5 * h * k1[i]
    derivatives(tmp, v3m, p_s, p, k2)
    for i in range(N_STATES):
        tmp[i] = s[i] + 0.5 * h * k2[i]
    derivatives(tmp, v3m, p_s, p, k3)
    for i in range(N_STATES):
        tmp[i] = s[i] + h * k3[i]
    derivatives(tmp, v3m, p_s, p, k4)
    for i in range(N_STATES):
        s[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
    lim = p[P_XS_MAX]
    if s[3] > lim:
        s[3] = lim
    elif s[3] < -lim:
        s[3] = -lim
    if s[4] < p[P_CAV]:
        s[4] = p[P_CAV]
    if s[5] < p[P_CAV]:
        s[5] = p[P_CAV]


def rest_state(p_s, p):
    """The state at rest at x = 0: centred spool, both chambers at half supply pressure."""
    s = np.zeros(N_STATES)
    s[4] = 0.5 * (p_s + p[P_PT])
    s[5] = 0.5 * (p_s + p[P_PT])
    return s
