"""Speed of the periodic least squares (eq. 13): one stacked solve against 200 separate lstsq calls.

N = 200 points, order 18 (na = nb = 18, 37 parameters), m_cycle = 100 cycles of synthetic data.
Run: ``python benchmarks/ident_speed.py``; the last line reads
``fit_periodic_arx_seconds=<x> loop_of_lstsq_seconds=<y>``.
"""
import time

import numpy as np

from ehlib.core import ident


def loop_of_lstsq(u, y, period, na, nb, delay):
    phi, lag = ident.regressors(u, y, na, nb, delay)
    out = []
    for j in range(period):
        rows = np.arange(j, y.size, period)
        rows = rows[rows >= lag]
        out.append(np.linalg.lstsq(phi[rows], y[rows], rcond=None)[0])
    return np.array(out)


def main():
    period, order, cycles = 200, 18, 100
    model = ident.random_periodic_arx(period, order, order, delay=2, seed=0)
    u = np.random.default_rng(1).standard_normal(period * cycles)
    y = model.simulate(u) + 1e-3 * np.random.default_rng(2).standard_normal(u.size)
    best = []
    for _ in range(5):
        t0 = time.perf_counter()
        fit = ident.fit_periodic_arx(u, y, period, order, order, 2)
        best.append(time.perf_counter() - t0)
    loop = []
    for _ in range(3):
        t0 = time.perf_counter()
        theta = loop_of_lstsq(u, y, period, order, order, 2)
        loop.append(time.perf_counter() - t0)
    same = np.allclose(theta[:, order:], fit.B, atol=1e-8)
    print(f"fit_periodic_arx (stacked QR, with per-point condition numbers): {min(best) * 1e3:.1f} ms")
    print(f"Python loop of {period} lstsq calls: {min(loop) * 1e3:.1f} ms (same estimates: {same})")
    print(f"fit_periodic_arx_seconds={min(best):.4f} loop_of_lstsq_seconds={min(loop):.4f}")


if __name__ == "__main__":
    main()
