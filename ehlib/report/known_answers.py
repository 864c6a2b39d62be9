"""Systems whose answer is known, to check the methods on before the rig: synthetic linear
periodic plants (chapters 4 and 5: :func:`identification_noise`, :func:`averaged_design`, on
:func:`ehlib.core.ident.random_periodic_arx`) and a periodic machine that is not the hydraulic rig
(chapter 11, "Your own periodic system").

A mass on a spring whose stiffness varies along the cycle (a cam follower, a press, a flexible
arm at changing pose): at the point j of the period the plant is the resonance

    m x'' + c x' + k_j x = u,    k_j = k_0 (1 + depth sin(2 pi j / N)),

sampled with a zero-order hold at ``dt``, and its true model is the periodic ARX model whose point
j holds the exact discretisation of that frozen resonance (:func:`varying_stiffness_model`), an
order-2 model with delay 1, normalised to unit DC gain at every point. It is known exactly, so
what identification recovers and what the lifted checks predict can be measured against it.
:class:`ExampleMachine` runs it as an engineer meets a machine, cycle after cycle with a nominal
command, a repeating load and noise, sample by sample; :func:`raw_log` logs it (the raw logs of
chapter 11, ``scripts/example_machine_logs.py``). Only the library core is used (no rig).
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from .. import _libm
from ..core import learning, lifted, repetitive
from ..core.ident import (PeriodicARXModel, fit_periodic_arx, periodic_standard_errors,
                          random_periodic_arx)


# --------------------------------------------------------------------------------------------
# Synthetic periodic plants (chapters 4 and 5)

def identification_noise(N=200, na=4, nb=3, delay=2, noise=0.05, cycles=(30, 120, 480), seed=1):
    """Eq. (13) on a known periodic plant: ``(exact, table)``. ``exact`` is the largest
    coefficient error from noise-free data over ``cycles[0]`` cycles (rounding error only);
    ``table`` has one row per number of cycles and the RMS error of the fitted B with white
    *equation* noise (what least squares assumes) and with the same noise added to the *output*
    (what an encoder does), of standard deviation ``noise``."""
    true = random_periodic_arx(N, na, nb, delay=delay, seed=seed)
    rng = np.random.default_rng(seed + 1)
    u = rng.standard_normal(N * cycles[0])
    fit = fit_periodic_arx(u, true.simulate(u), N, na, nb, delay)
    exact = max(np.abs(fit.A - true.A).max(), np.abs(fit.B - true.B).max())
    rows = {}
    for n in cycles:
        u = rng.standard_normal(N * n)
        e = noise * rng.standard_normal(u.size)
        eq = fit_periodic_arx(u, true.simulate(u, noise=e), N, na, nb, delay)
        out = fit_periodic_arx(u, true.simulate(u) + e, N, na, nb, delay)
        rows[n] = {"equation noise": float(np.sqrt(np.mean(np.square(eq.B - true.B)))),
                   "output noise": float(np.sqrt(np.mean(np.square(out.B - true.B))))}
    return float(exact), pd.DataFrame(rows).T.rename_axis("cycles")


def averaged_design(N=50, order=2, delay=1, variation=1.5, seed=3):
    """A periodic plant whose input coefficients swing by ``variation`` along the period, and
    the repetitive controllers of eq. (15) designed from its exact periodic model and from the
    model averaged over the period: ``(plant, {name: controller}, {name: LiftedStability on
    the true plant})``."""
    plant = random_periodic_arx(N, order, order, delay=delay, variation=variation, seed=seed)
    controllers = {"periodic design": repetitive.RepetitiveController(plant),
                   "averaged design": repetitive.RepetitiveController(plant.mean_model(),
                                                                      period=N)}
    verdicts = {name: lifted.lifted_stability(c, plant) for name, c in controllers.items()}
    return plant, controllers, verdicts


# --------------------------------------------------------------------------------------------
# A machine that is not the rig (chapter 11)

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
    sigma, omega = zeta * omega_n, omega_n * np.sqrt(1 - zeta * zeta)
    r, theta = _libm.exp(-sigma * dt), omega * dt
    a1, a2 = -2 * r * _libm.cos(theta), r * r

    def step(t):        # the continuous step response, which the ZOH model matches at samples
        return 1 - _libm.exp(-sigma * t) * (_libm.cos(omega * t) + sigma / omega * _libm.sin(omega * t))

    b0 = step(dt)                              # y(1) = b0
    b1 = step(2 * dt) + a1 * b0 - b0           # y(2) = -a1 y(1) + b0 + b1
    return np.array([1.0, a1, a2]), np.array([b0, b1])


#: The relative stiffness variation along the cycle of the example's machine.
DEPTH = 0.5
#: The bound chapter 11 states for the identified coefficients: within this many standard errors.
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
    ehlib.core.ident.PeriodicARXModel
        Order 2, nb 1, delay 1, unit DC gain at every point.
    """
    if int(period) != period or period < 2:
        raise ValueError(f"period: must be an integer >= 2, got {period}")
    if not 0 <= depth < 1:
        raise ValueError(f"depth: must be in [0, 1), got {depth}")
    k = 1 + depth * _libm.sin(2 * np.pi * np.arange(int(period)) / period)   # k_j / k_0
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
    (the pair (se_A, se_B) of :func:`ehlib.core.ident.periodic_standard_errors`)."""
    se_a, se_b = se
    return float(max(np.max(np.abs(model.A[:, 1:] - true.A[:, 1:]) / se_a),
                     np.max(np.abs(model.B - true.B) / se_b)))


def natural_frequencies(model, dt):
    """The natural frequency of each point's poles, Hz: the largest pole angle over 2 pi dt."""
    return np.array([_libm.angle(np.roots(a)).max() for a in model.A]) / (2 * np.pi * dt)


def geometric_rate(values, first, last):
    """The per-step factor of a geometric decay fitted to ``values[first:last]`` (least squares
    on the logarithm): the measured counterpart of a spectral radius."""
    v = np.asarray(values, dtype=float)[first:last]
    if v.size < 2 or np.any(v <= 0):
        raise ValueError("values: need at least two positive values to fit a rate")
    slope = np.polyfit(np.arange(v.size), _libm.log(v), 1)[0]
    return float(_libm.exp(slope))


#: A deviation log of the true model (:func:`simulated_log`), the one the identification grid
#: starts from: cycles, input amplitude (m, uniform), equation-noise standard deviation (m), seed.
LOG = {"cycles": 100, "amplitude": 1e-3, "noise": 1e-5, "seed": 0}


def identification_grid(true, cycles=(10, 30, 100, 300), noises=(1e-6, 1e-5, 1e-4), seed=0):
    """The largest coefficient error of the periodic fit (true structure, no window) against the
    periods of data and the equation-noise level (m), one fresh log per cell; a DataFrame with
    columns ``cycles``, ``noise_um``, ``error`` and ``worst_se`` (the largest error in standard
    errors of :func:`ehlib.core.ident.periodic_standard_errors`)."""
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
        predicted.append(np.sqrt(np.mean(np.square(e))))
        e = recursion @ e
    predicted = np.array(predicted)
    gain = np.linalg.svd(learning.lifted_operator(true), compute_uv=False)
    return {"mu": mu, "step": step, "hold": hold, "gain_ratio": float(gain.min() / gain.max()),
            "rc_change": change, "rc_radius": float(radius),
            "rc_rate": geometric_rate(change, 1, rc_cycles - 1),
            "ilc_rms": measured, "ilc_predicted": predicted,
            "ilc_rate": float(_libm.power(measured[-1] / measured[0], 1 / (trials - 1))),
            "ilc_rate_predicted": float(_libm.power(predicted[-1] / predicted[0], 1 / (trials - 1))),
            "ilc_radius": float(law.spectral_radius(learning.lifted_operator(true)))}


# --- The machine run as an engineer meets it: raw logs, a nominal command, a repeating load ---

#: The machine of chapter 11's walk: points a cycle, sample time (s), the reference's lift (m),
#: the excitation's amplitude (m, uniform white), the repeating load's size (m of equation
#: error), the equation noise (m, standard deviation), the periods of each raw log and the
#: periods the machine runs before a log starts.
MACHINE = {"period": 50, "dt": 1e-3, "lift": 1e-3, "excitation": 2e-4, "load": 2e-5,
           "noise": 2e-7, "log_periods": 60, "run_in": 3}
#: The raw logs of the walk (``scripts/example_machine_logs.py`` -> ``data/``): the log's name
#: and the seed of its excitation and noise.
RAW_LOGS = {"run1.csv": 1, "run2.csv": 2}


def lift(period=MACHINE["period"]):
    """The reference of the walk, m, one value a point: a cam-like lift of :data:`MACHINE`'s size
    with a dwell (harmonics 0-3)."""
    theta = 2 * np.pi * np.arange(int(period)) / period
    return MACHINE["lift"] * (0.5 * (1 - _libm.cos(theta)) + 0.1 * _libm.sin(3 * theta))


def repeating_load(period=MACHINE["period"]):
    """The load the machine meets at every point of its cycle (an equation error, m)."""
    theta = 2 * np.pi * np.arange(int(period)) / period
    return MACHINE["load"] * (_libm.sin(2 * theta + 0.3) + 0.6 * _libm.cos(5 * theta))


class ExampleMachine:
    """The varying-stiffness resonance (:func:`varying_stiffness_model`) as a machine that runs
    cycle after cycle: the command ``u`` is the position of the spring's base (m), the output the
    mass's position (m); at each sample ``A_j(q^-1) y(k) = B_j(q^-1) u(k-1) + load_j + e(k)`` with
    the repeating load of :func:`repeating_load` and white equation noise ``e`` of standard
    deviation ``MACHINE["noise"]`` (seeded). :meth:`measure` gives the output of the present
    sample, :meth:`apply` applies its command and moves to the next; the deviations about any
    nominal follow the true model exactly (the machine is linear), which is what chapter 11
    measures the commands against."""

    def __init__(self, seed=0, true=None, noise=None):
        self.true = varying_stiffness_model(MACHINE["period"]) if true is None else true
        self.load = repeating_load(self.true.period)
        self.noise = MACHINE["noise"] if noise is None else float(noise)
        self.rng = np.random.default_rng(seed)
        self.k = 0
        self.u, self.y = [], []

    def measure(self):
        """The output of the present sample, m."""
        k = self.k
        if len(self.y) == k:
            j, A, B, d = k % self.true.period, self.true.A, self.true.B, self.true.delay
            acc = self.load[j] + self.noise * float(self.rng.standard_normal())
            for i in range(1, self.true.na + 1):
                if k - i >= 0:
                    acc -= A[j, i] * self.y[k - i]
            for i in range(self.true.nb + 1):
                if k - d - i >= 0:
                    acc += B[j, i] * self.u[k - d - i]
            self.y.append(acc)
        return self.y[k]

    def apply(self, command):
        """Apply the command of the present sample (m) and move to the next sample."""
        self.measure()
        self.u.append(float(command))
        self.k += 1

    def run(self, commands):
        """Apply ``commands`` one a sample; the outputs measured at those samples."""
        out = np.empty(len(commands))
        for i, c in enumerate(commands):
            out[i] = self.measure()
            self.apply(c)
        return out

    def run_controller(self, step, samples):
        """``command = step(measured)`` each sample for ``samples``: (outputs, commands)."""
        y, u = np.empty(int(samples)), np.empty(int(samples))
        for i in range(int(samples)):
            y[i] = self.measure()
            u[i] = step(y[i])
            self.apply(u[i])
        return y, u


#: The speed of chapter 11's machine, revolutions a second: one cycle of MACHINE["period"]
#: points at MACHINE["dt"].
SPEED = 1.0 / (MACHINE["period"] * MACHINE["dt"])


def at_speed(speed=SPEED, slow=1.0):
    """The true model of the machine turning at ``speed`` revolutions a second, sampled at its
    encoder's points (the angle domain: a sample every ``1 / (speed N)`` s, so that a faster
    machine's resonance takes more points), with every time constant of the resonance times
    ``slow`` (1.2: 20% slower)."""
    N = MACHINE["period"]
    return varying_stiffness_model(N, dt=1.0 / (float(speed) * N), f0=40.0 / float(slow))


def raw_log(seed, periods=MACHINE["log_periods"], true=None, excitation=None):
    """A raw log of the machine (of the true model ``true``, default chapter 11's): ``(u, y)``
    over ``periods`` from point 0, the nominal command (the lift itself: unit static gain) plus
    uniform white excitation of ``excitation`` (default ``MACHINE["excitation"]``), after
    ``MACHINE["run_in"]`` periods of the nominal command alone."""
    excitation = MACHINE["excitation"] if excitation is None else float(excitation)
    machine = ExampleMachine(seed=seed, true=true)
    nominal = lift()
    machine.run(np.tile(nominal, MACHINE["run_in"]))
    rng = np.random.default_rng(seed + 100)
    u = np.tile(nominal, periods) + excitation * rng.uniform(-1, 1, periods * nominal.size)
    return u, machine.run(u)


def period_rms(reference, y):
    """The RMS error of each period of a run, ``reference - y`` (m): an array, one a period."""
    reference = np.asarray(reference, dtype=float)
    e = reference - np.asarray(y, dtype=float).reshape(-1, reference.size)
    return np.sqrt(np.mean(np.square(e), axis=1))


def nonrepeatable_rms(reference, y):
    """The RMS of the part of a run's error that changes from period to period (m): each
    period's error less the error averaged over the periods (the noise floor a controller that
    learns from period to period cannot go below)."""
    reference = np.asarray(reference, dtype=float)
    e = reference - np.asarray(y, dtype=float).reshape(-1, reference.size)
    return float(np.sqrt(np.mean(np.square(e - e.mean(axis=0)))))


def with_orders(true, na, nb):
    """The periodic model ``true`` written with the orders ``na`` and ``nb`` (>= its own): the
    coefficients it does not have are zero, so that a model fitted with those orders can be held
    against it coefficient by coefficient."""
    if na < true.na or nb < true.nb:
        raise ValueError(f"na, nb: expected at least the true orders ({true.na}, {true.nb}), got "
                         f"{na}, {nb}")
    A = np.zeros((true.period, na + 1))
    B = np.zeros((true.period, nb + 1))
    A[:, :true.na + 1], B[:, :true.nb + 1] = true.A, true.B
    return PeriodicARXModel(A=A, B=B, delay=true.delay, dt=true.dt, units=true.units)


def band_split(error, harmonics):
    """``(in band, above it)``: the RMS (m) of an error of one period (N,) in the harmonics
    0 .. ``harmonics`` of the period and in the harmonics above."""
    e = np.asarray(error, dtype=float)
    spectrum = np.fft.rfft(e)
    low = spectrum.copy()
    low[int(harmonics) + 1:] = 0
    inside = np.fft.irfft(low, n=e.size)
    return float(np.sqrt(np.mean(np.square(inside)))), float(np.sqrt(np.mean(np.square(e - inside))))
