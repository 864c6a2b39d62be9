"""Experiments on the rig, returning plain result objects that the notebooks plot.

Section 3 (the time-invariant baseline): identify an LTI ARX model about the zero actuator
position, design the repetitive controller of eq. (15) and the feedforward from it, run them on
the rig on the three cam profiles until steady state, and keep the steady-state input and output
as the nominal trajectories of the periodic method.

Steady state and averaging: the loop runs ``cycles`` periods; the figures are taken over the last
``average`` of them (:func:`ehlib.repetitive.tracking_metrics`): the maximum and RMS error of each
of those cycles, averaged, as the paper reports a period's error. The nominal trajectories are the
input and the measured output averaged over the same cycles.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from . import cam, ident, repetitive
from .rig import Rig

N = cam.N_DEFAULT


def _seeds(seed, n):
    return np.random.SeedSequence(seed).spawn(n)


@dataclass
class TrackingCase:
    """One profile run to steady state with a repetitive controller and feedforward."""

    amplitude: float              # peak of the reference, m
    reference: np.ndarray         # r (N,), m
    loop: repetitive.LoopResult   # per-cycle signals (deviation units; about zero here)
    metrics: dict                 # tracking_metrics over the last cycles, m
    in_nom: np.ndarray            # steady-state input in_xam (N,), m
    x_nom: np.ndarray             # steady-state measured output x_am (N,), m
    feedforward_cycles: int       # cycles the offline simulation took

    @property
    def nominal_error(self):
        """r - x_nom: the repeatable tracking error of the steady state (Figure 2, bottom)."""
        return self.reference - self.x_nom


@dataclass
class Baseline:
    """The time-invariant baseline of Section 3."""

    model: ident.ARXModel
    controller: repetitive.RepetitiveController
    excitation: np.ndarray        # identification input (about zero), m
    response: np.ndarray          # measured x_am during identification, m
    cases: list = field(default_factory=list)
    seed: int = 0

    def table(self):
        """amplitude_mm, max_error_um, rms_error_um (and the non-repeatable RMS), one row a case."""
        rows = [{"amplitude_mm": round(c.amplitude * 1e3, 3),
                 "max_error_um": c.metrics["max"] * 1e6,
                 "rms_error_um": c.metrics["rms"] * 1e6,
                 "nonrepeatable_rms_um": c.metrics["nonrepeatable_rms"] * 1e6}
                for c in self.cases]
        return pd.DataFrame(rows)

    def case(self, amplitude_mm):
        """The case with the given peak (mm)."""
        for c in self.cases:
            if abs(c.amplitude * 1e3 - amplitude_mm) < 1e-9:
                return c
        raise ValueError(f"amplitude_mm: no case at {amplitude_mm} mm")


def identify_lti(rig, amplitude=300e-6, m_cycle=100, order=18, delay=None, hold=7, seed=None,
                 in_nom=None):
    """Excite the rig about ``in_nom`` (default zero) and fit an LTI ARX model (eq. 11).

    ``delay`` None estimates d from the same data (:func:`ehlib.ident.estimate_delay`).
    Returns ``(model, excitation, response)`` where the model maps the input deviation to the
    output deviation; with ``in_nom`` None the deviations are the absolute signals.
    """
    du = ident.held_uniform(m_cycle * N, amplitude, hold=hold, seed=seed)
    base = np.zeros(m_cycle * N) if in_nom is None else np.tile(in_nom, m_cycle)
    rig.reset()
    y = rig.run(base + du)
    if delay is None:
        delay = ident.estimate_delay(du, y)
    with warnings.catch_warnings():
        # an 18th-order fit is ill-conditioned on a smooth plant; the condition number is kept
        warnings.simplefilter("ignore", ident.PoorExcitationWarning)
        model = ident.fit_arx(du, y, order, order, delay)
    return model, du, y


def track(rig, controller, model, reference, cycles=200, average=10, amplitude=None):
    """Run a repetitive controller with its model's feedforward on the rig from rest (about 0)."""
    ff, ff_run = repetitive.feedforward(model, reference, controller=controller)
    rig.reset()
    plant = repetitive.rig_deviation_plant(rig, np.zeros(N), np.zeros(N))
    loop = repetitive.run_repetitive(plant, controller, reference, cycles, feedforward=ff)
    tail = slice(cycles - average, cycles)
    return TrackingCase(amplitude=float(np.max(reference)) if amplitude is None else amplitude,
                        reference=np.asarray(reference, float), loop=loop,
                        metrics=repetitive.tracking_metrics(loop.error, average),
                        in_nom=loop.input[tail].mean(axis=0),
                        x_nom=loop.output[tail].mean(axis=0),
                        feedforward_cycles=ff_run.cycles_total)


def run_baseline(seed=0, amplitudes_mm=cam.AMPLITUDES_MM, order=18, delay=None, excitation=300e-6,
                 m_cycle=100, cycles=200, average=10, params=None):
    """The Section 3 baseline on a rig with the given seed; returns a :class:`Baseline`."""
    rig_seed, excitation_seed = _seeds(seed, 2)
    rig = Rig(seed=rig_seed, params=params)
    model, du, y = identify_lti(rig, excitation, m_cycle, order, delay, seed=excitation_seed)
    controller = repetitive.RepetitiveController(model, period=N)
    result = Baseline(model=model, controller=controller, excitation=du, response=y, seed=seed)
    for amp in amplitudes_mm:
        r = cam.reference(amp * 1e-3, N)
        result.cases.append(track(rig, controller, model, r, cycles, average, amp * 1e-3))
    return result


@dataclass
class PerturbationData:
    """Deviation data of a perturbation experiment about nominal trajectories (eqs. 6-7)."""

    delta_in: np.ndarray          # input deviation, whole periods, m
    delta_x: np.ndarray           # output deviation x_am - x_nom, m
    in_nom: np.ndarray            # nominal input (N,), m
    x_nom: np.ndarray             # nominal output (N,): the rig's periodic response to in_nom, m
    amplitude: float              # excitation amplitude, m
    hold: int

    @property
    def period(self):
        return self.in_nom.size

    @property
    def n_cycles(self):
        return self.delta_in.size // self.period

    def cycles(self, first, last):
        """The data of cycles first..last-1 as (delta_in, delta_x)."""
        sl = slice(first * self.period, last * self.period)
        return self.delta_in[sl], self.delta_x[sl]


def perturbation_experiment(rig, in_nom, amplitude=300e-6, m_cycle=100, hold=7, seed=None,
                            settle_cycles=30, nominal_cycles=10):
    """Excite the rig about the nominal input and return the deviation data (Section 4).

    The rig starts from rest and runs the nominal input alone for ``settle_cycles`` periods; the
    nominal output ``x_nom`` is its response averaged over the last ``nominal_cycles`` of them
    (the linearisation point the periodic model is about). Then, continuing, the held uniform
    excitation is added for ``m_cycle`` periods: ``delta_in`` is the excitation and
    ``delta_x = x_am - x_nom``.
    """
    in_nom = np.asarray(in_nom, dtype=float)
    if in_nom.ndim != 1 or not np.all(np.isfinite(in_nom)):
        raise ValueError("in_nom: expected a finite 1-D nominal input over one period")
    if not 1 <= nominal_cycles <= settle_cycles:
        raise ValueError(f"nominal_cycles: must be in 1..settle_cycles, got {nominal_cycles}")
    period = in_nom.size
    rig.reset()
    settle = rig.advance(np.tile(in_nom, settle_cycles)).reshape(settle_cycles, period)
    x_nom = settle[-nominal_cycles:].mean(axis=0)
    du = ident.held_uniform(m_cycle * period, amplitude, hold=hold, seed=seed)
    y = rig.advance(np.tile(in_nom, m_cycle) + du)
    return PerturbationData(delta_in=du, delta_x=y - np.tile(x_nom, m_cycle), in_nom=in_nom,
                            x_nom=x_nom, amplitude=amplitude, hold=hold)


@dataclass
class PeriodicIdentification:
    """A periodic and a time-invariant model fitted on the same perturbation data."""

    periodic: ident.PeriodicARXModel
    lti: ident.ARXModel
    data: PerturbationData

    def prediction_errors(self, data=None):
        """Per-point prediction-error statistics (eq. 14) of both models on ``data`` (default:
        the fitting data), as one DataFrame with a column level per model."""
        data = self.data if data is None else data
        per = ident.prediction_error_stats(self.periodic, data.delta_in, data.delta_x,
                                           data.period)
        lti = ident.prediction_error_stats(self.lti, data.delta_in, data.delta_x, data.period)
        return pd.concat({"periodic": per, "time-invariant": lti}, axis=1)


def identify_periodic(data, delay, order=18, m_cycle=None):
    """Fit the periodic model (eq. 13) and a time-invariant one (eq. 11) to perturbation data.

    ``order`` is used for both na and nb. ``delay`` is the plant's d, a structural property best
    estimated on clean data about rest (the baseline's identification; on data about a large
    trajectory the periodic variation masks the first taps). ``m_cycle`` uses only the first
    cycles.
    """
    m_cycle = data.n_cycles if m_cycle is None else int(m_cycle)
    du, dy = data.cycles(0, m_cycle)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ident.PoorExcitationWarning)
        periodic = ident.fit_periodic_arx(du, dy, data.period, order, order, delay)
        lti = ident.fit_arx(du, dy, order, order, delay)
    return PeriodicIdentification(periodic=periodic, lti=lti, data=data)


def order_study(data, validation, delay, orders=(2, 4, 8, 12, 18), m_cycles=(25, 50, 100)):
    """Held-out one-step prediction error (RMS over the period, m) by model order and m_cycle.

    Fits on the first ``m_cycle`` cycles of ``data`` and predicts ``validation`` (a fresh
    perturbation run about the same nominal). Returns a DataFrame indexed by (order, m_cycle).
    """
    rows = []
    for order in orders:
        for m in m_cycles:
            if m > data.n_cycles or m < 2 * order + 2:
                continue
            fit = identify_periodic(data, delay, order=order, m_cycle=m)
            val = fit.prediction_errors(validation)
            rows.append({"order": order, "m_cycle": m,
                         "periodic (fit)": fit.prediction_errors()["periodic"]["rms"].mean(),
                         "periodic (held out)": val["periodic"]["rms"].mean(),
                         "time-invariant (held out)": val["time-invariant"]["rms"].mean()})
    return pd.DataFrame(rows).set_index(["order", "m_cycle"])
