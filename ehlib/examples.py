"""A periodic machine that is not the hydraulic rig, for the chapter "Your own periodic system".

A mass on a spring whose stiffness varies along the cycle (a cam follower, a press, a flexible
arm at changing pose): at the point j of the period the plant is the resonance

    m x'' + c x' + k_j x = u,    k_j = k_0 (1 + depth sin(2 pi j / N)),

sampled with a zero-order hold at ``dt``, and its true model is the periodic ARX model whose point
j holds the exact discretisation of that frozen resonance (:func:`varying_stiffness_model`), an
order-2 model with delay 1, normalised to unit DC gain at every point. It is known exactly, so
what identification recovers and what the lifted checks predict can be measured against it.
Only the library core is used (no rig).
"""
from __future__ import annotations

import numpy as np

from .ident import PeriodicARXModel


def resonance_arx(omega_n, zeta, dt):
    """``(A, B)`` of the ZOH discretisation of ``omega_n^2 / (s^2 + 2 zeta omega_n s +
    omega_n^2)`` (unit DC gain), in powers of q^-1 with delay 1: ``A = [1, a1, a2]``,
    ``B = [b0, b1]`` acting on u(k-1), u(k-2): the poles exp((-sigma +- j omega) dt), and B
    from the step response, which a zero-order-hold model matches at the samples.

    Parameters
    ----------
    omega_n : float
        Natural frequency, rad/s, > 0.
    zeta : float
        Damping ratio in (0, 1).
    dt : float
        Sample time, s, > 0.

    Returns
    -------
    A, B : numpy.ndarray
        Shapes (3,) and (2,).
    """
    if not (omega_n > 0 and 0 < zeta < 1 and dt > 0):
        raise ValueError(f"omega_n, zeta, dt: expected omega_n > 0, 0 < zeta < 1, dt > 0, got "
                         f"{omega_n}, {zeta}, {dt}")
    sigma, omega = zeta * omega_n, omega_n * np.sqrt(1 - zeta ** 2)
    r, theta = np.exp(-sigma * dt), omega * dt
    a1, a2 = -2 * r * np.cos(theta), r ** 2

    def step(t):        # the continuous step response, which the ZOH model matches at samples
        return 1 - np.exp(-sigma * t) * (np.cos(omega * t) + sigma / omega * np.sin(omega * t))

    b0 = step(dt)                              # y(1) = b0
    b1 = step(2 * dt) + a1 * b0 - b0           # y(2) = -a1 y(1) + b0 + b1
    return np.array([1.0, a1, a2]), np.array([b0, b1])


#: The relative stiffness variation along the cycle of the example's machine.
DEPTH = 0.5
#: The bound chapter 10 states for the identified coefficients: within this many standard errors.
BOUND_SE = 4.0


def varying_stiffness_model(period=50, dt=1e-3, f0=40.0, zeta=0.2, depth=DEPTH):
    """The true periodic ARX model of the example (module docstring).

    Parameters
    ----------
    period : int, optional
        Points a cycle, N (default 50).
    dt : float, optional
        Sample time, s (default 1 ms).
    f0 : float, optional
        Natural frequency at the nominal stiffness k_0, Hz (default 40).
    zeta : float, optional
        Damping ratio at k_0 (default 0.2); the damping c is fixed, so zeta_j = zeta sqrt(k_0/k_j).
    depth : float, optional
        Relative stiffness variation along the cycle, in [0, 1) (default 0.5).

    Returns
    -------
    ehlib.ident.PeriodicARXModel
        Order 2, nb 1, delay 1, unit DC gain at every point.
    """
    if int(period) != period or period < 2:
        raise ValueError(f"period: must be an integer >= 2, got {period}")
    if not 0 <= depth < 1:
        raise ValueError(f"depth: must be in [0, 1), got {depth}")
    k = 1 + depth * np.sin(2 * np.pi * np.arange(int(period)) / period)   # k_j / k_0
    rows = [resonance_arx(2 * np.pi * f0 * np.sqrt(kj), zeta / np.sqrt(kj), dt) for kj in k]
    return PeriodicARXModel(A=np.array([a for a, _ in rows]), B=np.array([b for _, b in rows]),
                            delay=1)


def simulated_log(model, cycles, amplitude=1.0, noise=0.0, seed=0):
    """``(u, y)``: the model excited by uniform white noise of ``amplitude``, with white equation
    noise of standard deviation ``noise`` (A_j y = B_j u + e), ``cycles`` whole periods."""
    rng = np.random.default_rng(seed)
    n = int(cycles) * model.period
    u = amplitude * rng.uniform(-1.0, 1.0, n)
    e = noise * rng.standard_normal(n)
    return u, model.simulate(u, noise=e)


def coefficient_error(model, true):
    """Largest absolute difference of the coefficients (A and B) of two periodic models."""
    return float(max(np.max(np.abs(model.A - true.A)), np.max(np.abs(model.B - true.B))))


def worst_standard_errors(model, true, se):
    """The largest coefficient error of ``model`` against ``true`` in standard errors ``se``
    (the pair (se_A, se_B) of :func:`ehlib.ident.periodic_standard_errors`)."""
    se_a, se_b = se
    return float(max(np.max(np.abs(model.A[:, 1:] - true.A[:, 1:]) / se_a),
                     np.max(np.abs(model.B - true.B) / se_b)))


def natural_frequencies(model, dt):
    """The natural frequency of each point's poles, Hz: the largest pole angle over 2 pi dt."""
    return np.array([np.angle(np.roots(a)).max() for a in model.A]) / (2 * np.pi * dt)


def geometric_rate(values, first, last):
    """The per-step factor of a geometric decay fitted to ``values[first:last]`` (least squares
    on the logarithm): the measured counterpart of a spectral radius."""
    v = np.asarray(values, dtype=float)[first:last]
    if v.size < 2 or np.any(v <= 0):
        raise ValueError("values: need at least two positive values to fit a rate")
    slope = np.polyfit(np.arange(v.size), np.log(v), 1)[0]
    return float(np.exp(slope))


#: The log of the chapter (``scripts/periodic_example_log.py`` -> ``data/periodic_example_log.csv``):
#: cycles, input amplitude (m, uniform), equation-noise standard deviation (m), seed.
LOG = {"cycles": 100, "amplitude": 1e-3, "noise": 1e-5, "seed": 0}
#: The model a user fits to it: the true structure (order 2, nb 1, delay 1, no window).
LOG_FIT = {"period": 50, "order": 2, "nb": 1, "delay": 1, "window": 0}


def identification_grid(true, cycles=(10, 30, 100, 300), noises=(1e-6, 1e-5, 1e-4), seed=0):
    """The largest coefficient error of the periodic fit (true structure, no window) against the
    periods of data and the equation-noise level (m), one fresh log per cell; a DataFrame with
    columns ``cycles``, ``noise_um``, ``error`` and ``worst_se`` (the largest error in standard
    errors of :func:`ehlib.ident.periodic_standard_errors`)."""
    import pandas as pd

    from .ident import fit_periodic_arx, periodic_standard_errors

    rows = []
    for noise in noises:
        for n in cycles:
            u, y = simulated_log(true, n, amplitude=LOG["amplitude"], noise=noise, seed=seed)
            fit = fit_periodic_arx(u, y, true.period, true.na, true.nb, true.delay)
            z = worst_standard_errors(fit, true, periodic_standard_errors(fit, u, y))
            rows.append({"cycles": int(n), "noise_um": noise * 1e6,
                         "error": coefficient_error(fit, true), "worst_se": z})
    return pd.DataFrame(rows)


def convergence(true, fitted, reference, rc_cycles=12, trials=30, mu=1e-2, step=0.5, hold=3):
    """The periodic repetitive controller (eq. 15) and the norm-optimal learning designed on
    ``fitted``, run on the ``true`` plant (noise-free, so that the rates are the loops' own), and
    what the lifted analysis predicts for them. A dict:

    * ``rc_change``: the norm of the change of the error from one cycle to the next, measured;
      ``rc_radius``: the lifted spectral radius of the loop on the true plant (eq. 16);
      ``rc_rate``: the rate fitted to ``rc_change`` (:func:`geometric_rate`, cycles 1 to
      ``rc_cycles - 1``);
    * ``ilc_rms``: the RMS error of each learning trial, measured on the true plant (time domain,
      each trial held ``hold`` periods); ``ilc_predicted``: the same from the lifted trial-domain
      recursion ``e_{k+1} = (I - step G_true K) e_k`` started from the first trial's error;
      ``ilc_rate``, ``ilc_rate_predicted``: the mean factor per trial over the run of each;
      ``ilc_radius``: the spectral radius of that recursion (it is 1 to many digits: the
      directions the plant barely moves, near the Nyquist frequency, are barely learnt);
      ``gain_ratio``: the smallest over the largest singular value of the true G;
    * ``mu``, ``step``, ``hold``: the learning's settings.
    """
    from . import learning, lifted, repetitive

    N = true.period
    controller = repetitive.RepetitiveController(fitted)
    run = repetitive.run_repetitive(repetitive.model_plant(true, N * rc_cycles), controller,
                                    reference, rc_cycles)
    change = np.linalg.norm(np.diff(run.error, axis=0), axis=1)
    radius = lifted.lifted_stability(controller, plant=true).spectral_radius
    law = learning.NormOptimalILC(learning.lifted_operator(fitted), mu=mu, step=step)
    result = learning.run_learning(repetitive.model_plant(true, N * hold * (trials + 1)), law,
                                   reference, trials, hold=hold)
    measured = result.trial_rms()
    recursion = np.eye(N) - step * learning.lifted_operator(true) @ law.gain
    e, predicted = result.trial_errors[0], []
    for _ in range(trials):
        predicted.append(np.sqrt(np.mean(e ** 2)))
        e = recursion @ e
    predicted = np.array(predicted)
    gain = np.linalg.svd(learning.lifted_operator(true), compute_uv=False)
    return {"mu": mu, "step": step, "hold": hold, "gain_ratio": float(gain.min() / gain.max()),
            "rc_change": change, "rc_radius": float(radius),
            "rc_rate": geometric_rate(change, 1, rc_cycles - 1),
            "ilc_rms": measured, "ilc_predicted": predicted,
            "ilc_rate": float((measured[-1] / measured[0]) ** (1 / (trials - 1))),
            "ilc_rate_predicted": float((predicted[-1] / predicted[0]) ** (1 / (trials - 1))),
            "ilc_radius": float(law.spectral_radius(learning.lifted_operator(true)))}
