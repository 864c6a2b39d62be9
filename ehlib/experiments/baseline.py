"""Section 3, the time-invariant baseline: the first stage of the experiments on the rig.

Identify an LTI ARX model about the zero actuator position, design the repetitive controller of
eq. (15) and the feedforward from it, run them on the rig on the three cam profiles until steady
state, and keep the steady-state input and output as the nominal trajectories of the periodic
method (:func:`run_baseline`).

Steady state and averaging: the loop runs ``cycles`` periods; the figures are taken over the last
``average`` of them (:func:`ehlib.core.repetitive.tracking_metrics`): the maximum and RMS error of each
of those cycles, averaged, as the paper reports a period's error. The nominal trajectories are the
input and the measured output averaged over the same cycles.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from ..core import ident, repetitive
from ..core.evaluation import Evaluation
from ..rig import cam
from ..rig.simulator import Rig

N = cam.N_DEFAULT


def child_seeds(seed, n):
    """``n`` independent child seeds of an int or a ``numpy.random.SeedSequence``."""
    if isinstance(seed, np.random.SeedSequence):   # a copy: spawning advances the one spawned from
        parent = np.random.SeedSequence(seed.entropy, spawn_key=seed.spawn_key,
                                        pool_size=seed.pool_size)
    else:
        parent = np.random.SeedSequence(seed)
    return parent.spawn(n)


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
    average: int = 10             # the last cycles the metrics are taken over

    @property
    def nominal_error(self):
        """:math:`r - x_{nom}`: the repeatable tracking error of the steady state (Figure 2,
        bottom)."""
        return self.reference - self.x_nom

    @property
    def evaluation(self):
        """The last ``average`` cycles as an :class:`ehlib.core.evaluation.Evaluation` (about zero,
        the loop's error is the full-reference error)."""
        return Evaluation(error=self.loop.error[-self.average:], input=self.in_nom,
                          output=self.x_nom)


@dataclass
class Baseline:
    """The time-invariant baseline of Section 3."""

    model: ident.ARXModel
    controller: repetitive.RepetitiveController
    excitation: np.ndarray        # identification input (about zero), m
    response: np.ndarray          # measured x_am during identification, m
    cases: list = field(default_factory=list)
    seed: int = 0
    #: the margin of the estimated delay: the largest FIR tap before it, in standard errors
    #: (:func:`ehlib.core.ident.delay_runner_up`; the threshold is 4); NaN for a delay given
    delay_runner_up_se: float = float("nan")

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

    ``delay`` None estimates d from the same data (:func:`ehlib.core.ident.estimate_delay`).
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
                        feedforward_cycles=ff_run.cycles_total, average=average)


def run_baseline(seed=0, amplitudes_mm=cam.AMPLITUDES_MM, order=18, delay=None, excitation=300e-6,
                 m_cycle=100, cycles=200, average=10, params=None, variant=None):
    """The Section 3 baseline on a rig with the given seed; returns a :class:`Baseline`.

    The rig is ``params`` or the named rig ``variant`` (not both; default the as-built rig).
    """
    rig_seed, excitation_seed = child_seeds(seed, 2)
    rig = Rig(seed=rig_seed, params=params, variant=variant)
    model, du, y = identify_lti(rig, excitation, m_cycle, order, delay, seed=excitation_seed)
    controller = repetitive.RepetitiveController(model, period=N)
    runner_up = float("nan") if delay is not None else ident.delay_runner_up(du, y, model.delay)
    result = Baseline(model=model, controller=controller, excitation=du, response=y, seed=seed,
                      delay_runner_up_se=runner_up)
    for amp in amplitudes_mm:
        r = cam.reference(amp * 1e-3, N)
        result.cases.append(track(rig, controller, model, r, cycles, average, amp * 1e-3))
    return result
