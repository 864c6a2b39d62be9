"""Speed of the rig simulation: closed loop with its inner loops, against plain solve_ivp stepping.

Prints the time for 10 s of rig time (20,000 samples of the 11.4 mm cam), the real-time factor,
and the time that ``scipy.integrate.solve_ivp`` (RK45) needs for the same sampled loop at equal
accuracy (both within the encoder resolution of a 40-substep RK4 reference). The last line reads
``realtime_factor=<x> solve_ivp_speedup=<y>``.

Run: ``python benchmarks/rig_speed.py``
"""
import time

import numpy as np
from scipy.integrate import solve_ivp

from ehlib.rig.simulator import Rig
from ehlib.rig import cam, hydraulics, simulator
from ehlib.rig.params import load_rig_parameters

QUIET = dict(encoder_noise=0.0, encoder_resolution=1e-12, pressure_drift_rms=0.0,
             pressure_ripple=0.0)


def solve_ivp_loop(u, params, rtol, atol):
    """The same sampled loop as ehlib.rig.simulator, each sample integrated by solve_ivp (RK45)."""
    r = Rig(seed=0, params=params)
    a_k, b_k, c_k, d_k = r._k          # the benchmark reads the controller to rebuild the loop
    p = hydraulics.pack(params)
    ts = params["sample_time"]
    s = hydraulics.rest_state(params["supply_pressure"], p)
    xi = np.zeros(b_k.size)
    ps = params["supply_pressure"]
    out = np.empty(u.size)
    ds = np.zeros(8)

    def f(t, state, v3m):
        hydraulics.derivatives(state, v3m, ps, p, ds)
        return ds.copy()

    for k in range(u.size):
        x_meas = s[7]
        e = u[k] - x_meas
        v3m = float(c_k @ xi + d_k * e)
        xi = a_k @ xi + b_k * e
        sol = solve_ivp(f, (0.0, ts), s, args=(v3m,), method="RK45", rtol=rtol, atol=atol)
        s = sol.y[:, -1]
        s[3] = min(max(s[3], -p[hydraulics.P_XS_MAX]), p[hydraulics.P_XS_MAX])
        out[k] = x_meas
    return out


def main():
    params = load_rig_parameters()
    u10 = np.tile(cam.reference(11.4e-3), 100)          # 10 s
    r = Rig(seed=0)
    r.run(u10[:400])                                      # compile / warm up
    t0 = time.perf_counter()
    r.run(u10)
    t_rk4 = time.perf_counter() - t0
    factor = 10.0 / t_rk4
    print(f"rig, 10 s of closed-loop time (RK4, {int(params['substeps'])} substeps/sample): "
          f"{t_rk4:.3f} s  -> {factor:.0f} x real time")

    quiet = load_rig_parameters(**QUIET)
    u1 = u10[:2000]                                       # 1 s for the accuracy comparison
    ref = simulator.simulate(u1, params=quiet, substeps=40).states[:, 7]
    x_rk4 = simulator.simulate(u1, params=quiet).states[:, 7]
    err_rk4 = np.max(np.abs(x_rk4 - ref))
    atol = np.array([1e-6, 1e-6, 1e-4, 1e-6, 1.0, 1.0, 1e-6, 1e-9])
    for rtol in (1e-4, 1e-5, 1e-6):
        t0 = time.perf_counter()
        x_ivp = solve_ivp_loop(u1, quiet, rtol, atol)
        t_ivp = time.perf_counter() - t0
        err_ivp = np.max(np.abs(x_ivp - ref))
        print(f"solve_ivp RK45 rtol={rtol:g}: 1 s in {t_ivp:.2f} s, max error {err_ivp * 1e6:.3f} um "
              f"(RK4: {err_rk4 * 1e6:.3f} um)")
        if err_ivp <= max(err_rk4, 0.6e-6):
            break
    speedup = (t_ivp * 10.0) / t_rk4
    print(f"realtime_factor={factor:.1f} solve_ivp_speedup={speedup:.0f}")


if __name__ == "__main__":
    main()
