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

from . import cam, designs, ident, learning, lifted, repetitive
from .evaluation import Decision, Evaluation, accept, evaluate_input
from .rig import OutOfRange, Rig, RigFault

#: What a design can do to the rig that is a result, not a bug: a command beyond its range, the
#: piston on its end stop, a diverged simulation.
RIG_FAULTS = (OutOfRange, RigFault)

N = cam.N_DEFAULT


def _seeds(seed, n):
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
        """r - x_nom: the repeatable tracking error of the steady state (Figure 2, bottom)."""
        return self.reference - self.x_nom

    @property
    def evaluation(self):
        """The last ``average`` cycles as an :class:`ehlib.evaluation.Evaluation` (about zero,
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
                        feedforward_cycles=ff_run.cycles_total, average=average)


def run_baseline(seed=0, amplitudes_mm=cam.AMPLITUDES_MM, order=18, delay=None, excitation=300e-6,
                 m_cycle=100, cycles=200, average=10, params=None, variant=None):
    """The Section 3 baseline on a rig with the given seed; returns a :class:`Baseline`.

    The rig is ``params`` or the named rig ``variant`` (not both; default the as-built rig).
    """
    rig_seed, excitation_seed = _seeds(seed, 2)
    rig = Rig(seed=rig_seed, params=params, variant=variant)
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
    nominal_output: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)), repr=False)
    # the measured x_am of the periods x_nom was averaged over, (nominal_cycles, N)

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

    def x_nom_standard_error(self):
        """RMS over the period of the standard error of x_nom (m), by batch means
        (:func:`ehlib.evaluation.batch_standard_error`); NaN when x_nom was given, not measured."""
        from .evaluation import batch_standard_error

        if self.nominal_output.shape[0] == 0:
            return float("nan")
        return float(np.sqrt(np.mean(batch_standard_error(self.nominal_output) ** 2)))


def perturbation_experiment(rig, in_nom, amplitude=300e-6, m_cycle=100, hold=7, seed=None,
                            settle_cycles=5, nominal_cycles=60, x_nom=None):
    """Excite the rig about the nominal input and return the deviation data (Section 4).

    The rig starts from rest and runs the nominal input alone: ``settle_cycles`` periods for the
    start-up transient (the rig settles in about three), then ``nominal_cycles`` periods whose
    measured output, averaged, is the nominal output ``x_nom`` (the linearisation point the
    periodic model is about; its noise falls with the root of the number of periods, see
    :meth:`PerturbationData.x_nom_standard_error`). Then, continuing, the held uniform excitation
    is added for ``m_cycle`` periods: ``delta_in`` is the excitation and
    ``delta_x = x_am - x_nom``. With ``x_nom`` given (a validation run about the same nominal)
    only the settling periods are run before the excitation.
    """
    in_nom = np.asarray(in_nom, dtype=float)
    if in_nom.ndim != 1 or not np.all(np.isfinite(in_nom)):
        raise ValueError("in_nom: expected a finite 1-D nominal input over one period")
    if int(settle_cycles) != settle_cycles or settle_cycles < 0:
        raise ValueError(f"settle_cycles: must be an integer >= 0, got {settle_cycles}")
    period = in_nom.size
    rig.reset()
    if settle_cycles:
        rig.advance(np.tile(in_nom, int(settle_cycles)))
    if x_nom is None:
        if int(nominal_cycles) != nominal_cycles or nominal_cycles < 1:
            raise ValueError(f"nominal_cycles: must be a positive integer, got {nominal_cycles}")
        nominal_output = rig.advance(np.tile(in_nom, int(nominal_cycles))).reshape(-1, period)
        x_nom = nominal_output.mean(axis=0)
    else:
        x_nom = np.asarray(x_nom, dtype=float)
        if x_nom.shape != in_nom.shape or not np.all(np.isfinite(x_nom)):
            raise ValueError(f"x_nom: expected {period} finite values")
        nominal_output = np.zeros((0, period))
    du = ident.held_uniform(m_cycle * period, amplitude, hold=hold, seed=seed)
    y = rig.advance(np.tile(in_nom, m_cycle) + du)
    return PerturbationData(delta_in=du, delta_x=y - np.tile(x_nom, m_cycle), in_nom=in_nom,
                            x_nom=x_nom, amplitude=amplitude, hold=hold,
                            nominal_output=nominal_output)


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


def identify_periodic(data, delay, order=18, m_cycle=None, nb=None, window=0):
    """Fit the periodic model (eq. 13) and a time-invariant one (eq. 11) to perturbation data.

    ``order`` is na, and nb too unless ``nb`` is given. ``delay`` is the plant's d, a structural property best
    estimated on clean data about rest (the baseline's identification; on data about a large
    trajectory the periodic variation masks the first taps). ``m_cycle`` uses only the first
    cycles.
    """
    m_cycle = data.n_cycles if m_cycle is None else int(m_cycle)
    du, dy = data.cycles(0, m_cycle)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ident.PoorExcitationWarning)
        nb = order if nb is None else nb
        periodic = ident.fit_periodic_arx(du, dy, data.period, order, nb, delay, window=window)
        lti = ident.fit_arx(du, dy, order, nb, delay)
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


# --------------------------------------------------------------------------------------------
# Sections 5-7: one iteration about the nominal trajectories, and the successive iterations


@dataclass
class Nominal:
    """The nominal trajectories in force at a stage, with the evaluation that accepted them."""

    stage: str                    # "nominal", "iteration 1", ...
    in_nom: np.ndarray            # nominal input in_xam (N,), m
    evaluation: Evaluation        # the rig's full-reference error with it (periods, N)
    online: object = None         # the online loop it is operated with (learning.OnlineLearning)

    @property
    def x_nom(self):
        return self.evaluation.output

    @property
    def metrics(self):
        return self.evaluation.metrics


@dataclass
class ScaledRun:
    """The periodic controller and feedforward run for one scaling s of the perturbed reference."""

    scaling: float
    r_delta: np.ndarray            # s * (r - x_nom), (N,)
    feedforward: np.ndarray        # delta_in_ff from the offline simulation, (N,)
    simulated_output: np.ndarray   # perturbed output of the offline simulation at convergence
    simulated_metrics: dict        # e_delta on the model (tracking_metrics of its last cycle)
    feedforward_cycles: int
    feedforward_converged: bool
    loop: repetitive.LoopResult    # the online run on the rig (deviation units); None if not run
    perturbed_metrics: dict        # e_delta = r_delta - delta_x on the rig, last cycles
    evaluation: Evaluation         # r - x_am on the rig, last cycles (None if not run)
    failure: str = ""              # why the rig run was not made or stopped

    @property
    def diverged(self):
        return bool(self.failure)

    @property
    def full_metrics(self):
        """r - x_am on the rig over the last cycles (NaN when the run failed)."""
        return _nan_metrics() if self.evaluation is None else self.evaluation.metrics

    @property
    def in_new(self):
        return None if self.evaluation is None else self.evaluation.input

    @property
    def x_new(self):
        return None if self.evaluation is None else self.evaluation.output


def _nan_metrics():
    return {k: float("nan") for k in ("max", "rms", "max_mean", "rms_mean", "nonrepeatable_rms")}


def run_scaled(rig, iteration, scaling, cycles=150, average=10, settle_cycles=5):
    """Run the iteration's repetitive controller and feedforward on the rig for one scaling s.

    The feedforward comes from the offline simulation of the controller on its model
    (:func:`ehlib.repetitive.feedforward`); when that simulation has not converged the
    feedforward is not a steady state of the design and the run is not made. Otherwise the rig is
    brought to the periodic steady state of the nominal input, then the feedforward and the online
    repetitive controller are switched on for ``cycles`` periods. A run that drives the rig out of
    its range is recorded with its reason, never raised.
    """
    data = iteration.data
    N = data.period
    r_delta = scaling * (iteration.reference - data.x_nom)
    ff, ff_run = repetitive.feedforward(iteration.controller.model, r_delta,
                                        controller=iteration.controller)
    common = dict(scaling=float(scaling), r_delta=r_delta, feedforward=ff,
                  simulated_output=ff_run.output[-1].copy(),
                  simulated_metrics=repetitive.tracking_metrics(ff_run.error, 1),
                  feedforward_cycles=ff_run.cycles_total, feedforward_converged=ff_run.converged)
    if not ff_run.converged:
        return ScaledRun(**common, loop=None, perturbed_metrics=_nan_metrics(), evaluation=None,
                         failure="the offline simulation for the feedforward did not converge")
    rig.reset()
    rig.advance(np.tile(data.in_nom, settle_cycles))
    plant = repetitive.rig_deviation_plant(rig, data.in_nom, data.x_nom)
    try:
        loop = repetitive.run_repetitive(plant, iteration.controller, r_delta, cycles,
                                         feedforward=ff)
    except RIG_FAULTS as exc:
        # the loop drove the rig out of its range: the design works on the model, not on the rig
        return ScaledRun(**common, loop=None, perturbed_metrics=_nan_metrics(), evaluation=None,
                         failure=str(exc))
    tail = slice(cycles - average, cycles)
    x_am = data.x_nom + loop.output[tail]
    evaluation = Evaluation(error=iteration.reference - x_am,
                            input=data.in_nom + loop.input[tail].mean(axis=0),
                            output=x_am.mean(axis=0))
    return ScaledRun(**common, loop=loop,
                     perturbed_metrics=repetitive.tracking_metrics(loop.error, average),
                     evaluation=evaluation)


@dataclass
class Iteration:
    """One identification-and-control iteration about nominal trajectories (Sections 6-7).

    ``candidate_input`` is the input the iteration produced and ``candidate`` its evaluation on
    the rig as a fixed input (None when the design failed on the rig); ``decision`` compares it
    with ``nominal_check``, the nominal measured afresh on the same rig at the start of the
    iteration (:func:`ehlib.evaluation.accept`). An accepted input is measured once more,
    independently, as ``report``: the figures Table 1 shows (the decision's own measurement would
    be biased low, since a lucky one is likelier to pass). ``spectral_radius`` is the design's stability figure on its
    own model, ``validation_spectral_radius`` the same loop on the model identified from the
    independent validation run: eq. (16) of the lifted repetitive loop for the repetitive method,
    the trial-to-trial map of the input ``I - step (K G + L)`` for the learning method
    (:meth:`ehlib.learning.NormOptimalILC.spectral_radius`).
    """

    index: int
    design: designs.Design
    reference: np.ndarray
    nominal: Nominal                       # the nominal in force before this iteration
    data: PerturbationData
    validation: PerturbationData
    identification: PeriodicIdentification
    validation_identification: PeriodicIdentification
    spectral_radius: float
    validation_spectral_radius: float
    candidate_input: np.ndarray = None
    candidate: Evaluation = None
    decision: object = None                # ehlib.evaluation.Decision
    report: Evaluation = None              # the accepted input measured again
    controller: repetitive.RepetitiveController = None    # repetitive method
    lifted: object = None                  # ehlib.lifted.LiftedStability (repetitive method)
    runs: list = field(default_factory=list)               # repetitive method, one per scaling
    law: learning.NormOptimalILC = None    # learning method
    online: learning.OnlineLearning = None  # learning method: the online loop run with the result
    online_validation_radius: float = float("nan")   # its stability figure on the validation model
    check: Evaluation = None               # the nominal measured with its online loop, if any
    online_candidate: Evaluation = None    # the result with its online loop, when that was worse
    online_decision: object = None         # and its decision; the fixed input was then decided on
    learning: learning.LearningResult = None
    steps: np.ndarray = None               # learning method: the step of each trial
    failure: str = ""

    @property
    def accepted(self):
        return bool(self.decision is not None and self.decision.accepted)

    @property
    def nominal_check(self):
        """The nominal measured afresh at the start of this iteration (the periods x_nom was
        averaged over; with its online loop, if it has one, just before the result is
        evaluated): beside ``nominal.evaluation`` it shows how much a figure moves when the
        same input is measured again."""
        if self.check is not None:
            return self.check
        y = self.data.nominal_output
        return Evaluation(error=self.reference[None, :] - y, input=self.data.in_nom,
                          output=self.data.x_nom)

    @property
    def best(self):
        """Repetitive method: the run whose full-reference RMS error on the rig is smallest."""
        ok = [run for run in self.runs if not run.diverged]
        if not ok:
            raise ValueError("runs: no scaling ran on the rig" + (f" ({self.failure})"
                                                                  if self.failure else ""))
        return min(ok, key=lambda run: run.full_metrics["rms"])

    @property
    def scaling(self):
        """The scaling s of the iteration's result (1 for learning; NaN if it failed)."""
        if self.candidate is None:
            return float("nan")
        return self.best.scaling if self.design.method == "repetitive" else 1.0

    def table(self):
        """Repetitive method: one row a scaling, perturbed and full-reference errors (m)."""
        return pd.DataFrame([{
            "scaling": r.scaling,
            "perturbed rms (rig)": r.perturbed_metrics["rms"],
            "perturbed rms (model)": r.simulated_metrics["rms"],
            "full max (rig)": r.full_metrics["max"],
            "full rms (rig)": r.full_metrics["rms"],
            "feedforward cycles": r.feedforward_cycles} for r in self.runs]).set_index("scaling")

    def simulated_trial_rms(self):
        """Learning method: the RMS error each trial would leave on the identified model itself
        (the same updates from the same start), beside ``learning.trial_rms()`` on the rig."""
        e0 = self.reference - self.data.x_nom
        errors = learning.simulate_on_model(self.law, e0, self.steps)
        return np.sqrt(np.mean(errors[:-1] ** 2, axis=1))


def _model_of(fit, design, period):
    if design.model == "periodic":
        return fit.periodic
    model = fit.lti if design.model == "lti" else fit.periodic.mean_model()
    return ident.PeriodicARXModel.from_lti(model, period)


def run_iteration(index, nominal, reference, delay, design=designs.DEFAULT, seed=None,
                  params=None, guard=True):
    """Identification about the nominal, design, stability checks, result on the rig, decision.

    The rig (seeded from ``seed``) runs the nominal input: ``x_nom`` is measured, the perturbation
    experiment of Section 4 identifies the models (eq. 13, and eq. 11 for a time-invariant one),
    and a second, independent excitation run about the same nominal identifies the validation
    models. The design (:mod:`ehlib.designs`) then produces a new input: the best scaled run of
    the repetitive controller (eq. 15) with its feedforward, or the input learnt from the measured
    error. That result is evaluated on the rig and accepted only if it beats ``nominal`` by more
    than the noise (:func:`ehlib.evaluation.accept`; ``guard=False`` accepts any result that ran).
    Never raises for a design that fails on the rig: the failure is recorded. Returns an
    :class:`Iteration`.
    """
    d = designs.design(design)
    rig_seed, excitation_seed, validation_seed = _seeds(seed, 3)
    rig = Rig(seed=rig_seed, params=params)
    amp = d.excitation(index)
    data = perturbation_experiment(rig, nominal.in_nom, amp, d.m_cycle, seed=excitation_seed,
                                   nominal_cycles=d.nominal_cycles)
    validation = perturbation_experiment(rig, nominal.in_nom, amp, d.validation_cycles,
                                         seed=validation_seed, x_nom=data.x_nom)
    fit = identify_periodic(data, delay, order=d.order, nb=d.nb, window=d.window)
    val_fit = identify_periodic(validation, delay, order=d.order, nb=d.nb, window=d.window)
    N = data.period
    model, val_model = _model_of(fit, d, N), _model_of(val_fit, d, N)
    it = Iteration(index=index, design=d, reference=np.asarray(reference, float), nominal=nominal,
                   data=data, validation=validation, identification=fit,
                   validation_identification=val_fit, spectral_radius=float("nan"),
                   validation_spectral_radius=float("nan"))
    if d.method == "repetitive":
        _repetitive_result(it, rig, model, val_model)
    else:
        _learning_result(it, rig, model, val_model)
    if it.candidate_input is not None:
        try:
            rig.reset()                        # a failed run may have left the rig anywhere
            rig.advance(np.tile(data.in_nom, 5))
            if nominal.online is not None:     # compared as operated: with its online loop
                it.check = evaluate_input(rig, data.in_nom, it.reference,
                                          cycles=d.nominal_cycles, online=nominal.online)
        except RIG_FAULTS as exc:
            it.failure = f"the result drove the rig out of its range: {exc}"
        else:
            _measure_candidate(it, rig)
    if guard:
        it.decision = accept(it.candidate, it.nominal_check)
        if it.online is not None and it.candidate_input is not None and not it.decision.accepted \
                and (it.candidate is None or it.decision.reason == "worse beyond the noise"):
            _without_online(it, rig)
    else:
        ok = it.candidate is not None
        it.decision = Decision(ok, 0.0, float("nan"), float("nan"),
                               "unguarded" if ok else "no result on the rig")
    if it.decision.accepted:
        try:
            it.report = evaluate_input(rig, it.candidate_input, it.reference,
                                       cycles=d.report_cycles, online=it.online)
        except RIG_FAULTS as exc:
            it.failure = f"the result drove the rig out of its range when measured again: {exc}"
            it.decision = Decision(False, it.decision.margin, it.decision.rms_change,
                                   it.decision.max_change, "failed when measured again")
    return it


def _measure_candidate(it, rig):
    """``it.candidate``: the result measured over the design's evaluation cycles as it is
    operated (with ``it.online``, if any); a rig fault leaves None and records the failure."""
    try:
        it.candidate = evaluate_input(rig, it.candidate_input, it.reference,
                                      cycles=it.design.evaluation_cycles, online=it.online)
    except RIG_FAULTS as exc:
        it.candidate = None
        it.failure = f"the result drove the rig out of its range: {exc}"


def _without_online(it, rig):
    """The online loop made the result worse (a valve on its stop winds it up): the fixed input
    alone is evaluated and decided on; the online evaluation is kept as ``online_candidate``."""
    it.online_candidate, it.online_decision, it.online = it.candidate, it.decision, None
    it.failure = ""
    _measure_candidate(it, rig)
    it.decision = accept(it.candidate, it.nominal_check)


def _repetitive_result(it, rig, model, val_model):
    """The paper's design step: controller, lifted check (once), scaled runs, the best kept."""
    d = it.design
    it.controller = repetitive.RepetitiveController(model)
    it.lifted = lifted.lifted_stability(it.controller)
    it.spectral_radius = it.lifted.spectral_radius
    it.validation_spectral_radius = lifted.lifted_stability(it.controller,
                                                            plant=val_model).spectral_radius
    if not it.lifted.stable:
        it.failure = (f"unstable on its own model: lifted spectral radius "
                      f"{it.spectral_radius:.4f} >= 1 (eq. 16); not run on the rig")
        return
    for s in d.scalings:
        it.runs.append(run_scaled(rig, it, s, cycles=d.cycles, average=20))
    if all(run.diverged for run in it.runs):
        it.failure = "every scaling failed on the rig: " + it.runs[-1].failure
        return
    it.candidate_input = it.best.in_new


def _learning_result(it, rig, model, val_model):
    """The learning design step: G, the norm-optimal law, learning on the rig, evaluation."""
    d = it.design
    data = it.data
    N = data.period
    first, last, trials, hold = d.learning_plan(it.index)
    try:
        G = learning.lifted_operator(model)
    except ValueError as exc:                  # the identified model has no periodic steady state
        it.failure = f"no learning direction: {exc}"
        return
    it.law = learning.NormOptimalILC(G, mu=d.mu, step=first, rho=d.rho)
    it.spectral_radius = it.law.spectral_radius()
    try:
        G_val = learning.lifted_operator(val_model)
    except ValueError:                         # the validation model has none: no check
        G_val = None
    it.validation_spectral_radius = (float("nan") if G_val is None
                                     else it.law.spectral_radius(G_val))
    if d.online:
        online = learning.OnlineLearning(it.law.gain, d.online, d.online_forget)
        if G_val is not None:
            it.online_validation_radius = online.spectral_radius(G_val)
        # run online only where the loop is stable on the model from the independent run
        if it.online_validation_radius < 1:
            it.online = online
    it.steps = learning.step_schedule(first, last, trials)
    rig.reset()
    rig.advance(np.tile(data.in_nom, 5))
    plant = repetitive.rig_deviation_plant(rig, data.in_nom, data.x_nom)
    try:
        it.learning = learning.run_learning(plant, it.law, it.reference - data.x_nom, trials,
                                            hold=hold, steps=it.steps)
    except RIG_FAULTS as exc:
        it.failure = f"the learning drove the rig out of its range: {exc}"
        return
    if d.select == "best":
        it.candidate_input = data.in_nom + it.learning.inputs[it.learning.best_trial()]
    else:
        it.candidate_input = data.in_nom + it.learning.final_input


@dataclass
class Reproduction:
    """The baseline and the successive iterations on the 11.4 mm profile (Table 1).

    ``nominals[k]`` is the nominal in force after stage k (0: the baseline's steady state); an
    iteration whose result was not accepted leaves the previous one in force.
    """

    baseline: Baseline
    iterations: list
    nominals: list
    design: designs.Design
    settings: dict

    @property
    def nominal(self):
        return self.baseline.case(11.4)

    def full_errors(self):
        """Repeatable full-reference errors r - x_am (N,) of the nominal in force at each stage."""
        return [n.evaluation.repeatable_error for n in self.nominals]

    def prediction_comparison(self, k):
        """Figure 6 data: prediction-error statistics of iteration k's periodic model and of
        iteration k-1's, both on iteration k's perturbation data."""
        if not 2 <= k <= len(self.iterations):
            raise ValueError(f"k: needs an iteration with a previous one (2..{len(self.iterations)})")
        new, old = self.iterations[k - 1], self.iterations[k - 2]
        d = new.data
        stats = {label: ident.prediction_error_stats(m, d.delta_in, d.delta_x, d.period)
                 for label, m in (("new periodic model", new.identification.periodic),
                                  ("previous model", old.identification.periodic))}
        return pd.concat(stats, axis=1)

    def table1(self):
        """Table 1, one row a stage (microns): the nominal in force after the stage, the
        iteration's own result (``candidate_*``) and whether it was accepted.

        Columns: stage, max_error_um, rms_error_um, spectral_radius, scaling, repeatable_rms_um,
        nonrepeatable_rms_um, accepted, candidate_max_um, candidate_rms_um,
        validation_spectral_radius, margin_um, online (the result, or the nominal in force for
        the first row, operated with an online loop), online_validation_radius (that loop's
        stability figure on the validation model, :meth:`ehlib.learning.OnlineLearning.spectral_radius`),
        slack_se (the decision's distance to another outcome, standard errors) and verdict
        ("accepted", "not accepted" or "within the noise": :attr:`ehlib.evaluation.Decision.verdict`).
        """
        rows = []
        for k, nominal in enumerate(self.nominals):
            m = nominal.metrics
            row = {"stage": "nominal" if k == 0 else f"iteration {k}",
                   "max_error_um": m["max"] * 1e6, "rms_error_um": m["rms"] * 1e6,
                   "spectral_radius": float("nan"), "scaling": float("nan"),
                   "repeatable_rms_um": m["rms_mean"] * 1e6,
                   "nonrepeatable_rms_um": m["nonrepeatable_rms"] * 1e6, "accepted": True,
                   "candidate_max_um": float("nan"), "candidate_rms_um": float("nan"),
                   "validation_spectral_radius": float("nan"), "margin_um": float("nan"),
                   "online": nominal.online is not None,
                   "online_validation_radius": float("nan"), "slack_se": float("nan"),
                   "verdict": ""}
            if k:
                it = self.iterations[k - 1]
                c = _nan_metrics() if it.candidate is None else it.candidate.metrics
                row.update(spectral_radius=it.spectral_radius, scaling=it.scaling,
                           accepted=it.accepted, candidate_max_um=c["max"] * 1e6,
                           candidate_rms_um=c["rms"] * 1e6,
                           validation_spectral_radius=it.validation_spectral_radius,
                           margin_um=it.decision.margin * 1e6, online=it.online is not None,
                           online_validation_radius=it.online_validation_radius,
                           slack_se=it.decision.slack, verdict=it.decision.verdict)
            rows.append(row)
        return pd.DataFrame(rows)


def reproduce(seed=0, iterations=2, design=designs.DEFAULT, params=None, guard=True,
              progress=None, variant=None, **overrides):
    """Baseline and ``iterations`` successive iterations (Sections 3, 6, 7); a :class:`Reproduction`.

    ``design`` names one of :data:`ehlib.designs.DESIGNS` (or is a :class:`~ehlib.designs.Design`);
    ``overrides`` replace its settings for a study (``reproduce(design="paper", order=8)``), not
    per seed. Iteration k works about the nominal in force after k - 1 (the baseline's steady
    state for k = 1). ``progress`` is an optional callable receiving a line per stage. The rig is
    ``params`` or the named rig ``variant`` (not both; default the as-built rig).
    """
    from dataclasses import replace

    from .params import resolve_parameters

    d = designs.design(design)
    if overrides:
        d = replace(d, **overrides)
    if int(iterations) != iterations or iterations < 0:
        raise ValueError(f"iterations: must be an integer >= 0, got {iterations}")
    say = progress or (lambda text: None)
    params = resolve_parameters(params, variant)
    base_seed, *it_seeds = _seeds(seed, int(iterations) + 1)
    baseline = run_baseline(seed=base_seed, amplitudes_mm=(11.4,), params=params)
    case = baseline.case(11.4)
    nominal = Nominal("nominal", case.in_nom, case.evaluation)
    say(f"nominal: max {case.metrics['max'] * 1e6:.0f} um, rms {case.metrics['rms'] * 1e6:.0f} um")
    done, nominals = [], [nominal]
    for k in range(1, int(iterations) + 1):
        it = run_iteration(k, nominal, case.reference, baseline.model.delay, d, it_seeds[k - 1],
                           params=params, guard=guard)
        done.append(it)
        if it.accepted:
            nominal = Nominal(f"iteration {k}", it.candidate_input, it.report, it.online)
        nominals.append(nominal)
        if it.candidate is None:
            say(f"iteration {k}: no result ({it.failure})")
        else:
            c = it.candidate.metrics
            say(f"iteration {k}: result max {c['max'] * 1e6:.0f} um, rms {c['rms'] * 1e6:.0f} um, "
                f"{'accepted' if it.accepted else 'not accepted: ' + it.decision.reason}")
    settings = dict(seed=seed, design=d.name, iterations=int(iterations), guard=guard,
                    overrides=dict(overrides), variant=variant)
    return Reproduction(baseline=baseline, iterations=done, nominals=nominals, design=d,
                        settings=settings)


def table1_side_by_side(reproductions):
    """Table 1 of several labelled reproductions beside the paper's, as text (µm, "max / RMS").

    One column per label: the nominal in force after each stage and, for an iteration, its own
    result (what was measured for the decision) and its verdict (accepted, not accepted, or
    within the noise of the threshold, whichever way it fell); for the last label
    also a column with the non-repeatable RMS of the nominal in force. A dash where there is none.
    """
    from . import paper
    from .tables import DASH

    def pair(a, b):
        return DASH if not (np.isfinite(a) and np.isfinite(b)) else f"{a:.0f} / {b:.0f}"

    cases = {"nominal": "nominal 11.4 mm", "iteration 1": "after 1st", "iteration 2": "after 2nd"}
    tables = {label: rep.table1().set_index("stage") for label, rep in reproductions.items()}
    stages = max((t.index for t in tables.values()), key=len)
    rows = []
    for stage in stages:
        case = cases.get(stage)
        row = {"paper": pair(paper.value("max_error", case), paper.value("rms_error", case))
               if case else DASH}
        for k, (label, t) in enumerate(tables.items()):
            if stage not in t.index:
                row[label] = DASH
                continue
            r = t.loc[stage]
            text = pair(r.max_error_um, r.rms_error_um)
            if stage != "nominal":
                text += f" (result {pair(r.candidate_max_um, r.candidate_rms_um)}, {r.verdict})"
            row[label] = text
            if k == len(tables) - 1:
                row[f"{label}: non-repeatable RMS"] = f"{r.nonrepeatable_rms_um:.0f}"
        rows.append(dict(stage=stage, **row))
    out = pd.DataFrame(rows).set_index("stage")
    out.index.name = None
    return out


def labelled(table, label):
    """``table`` with the columns of the dict ``label`` put in front (in order), each constant."""
    for key, value in reversed(list(label.items())):
        table.insert(0, key, value)
    return table


def _reproduce_table(job):
    """One (label, kwargs) job of :func:`reproduce_many`: the Table 1 of that reproduction."""
    label, kwargs = job
    return labelled(reproduce(**kwargs).table1(), label)


def reproduce_many(jobs, processes=None):
    """Table 1 of several reproductions, one row per (job, stage), optionally in parallel.

    ``jobs`` is a list of ``(label, kwargs)``: ``label`` a dict of columns to put in front (e.g.
    ``{"variant": ..., "seed": ...}``), ``kwargs`` the arguments of :func:`reproduce`. Every job
    carries its own seed, so the result does not depend on ``processes`` (None or 1: in this
    process; n > 1: a pool of n processes).
    """
    return pd.concat(run_jobs(_reproduce_table, jobs, processes), ignore_index=True)


def run_jobs(func, jobs, processes=None):
    """``[func(job) for job in jobs]``, in this process (``processes`` None or 1) or in a pool of
    ``processes`` worker processes, in the order of ``jobs``. ``func`` must be a module-level
    function and each job carry its own seed, so the results do not depend on ``processes``."""
    jobs = list(jobs)
    if processes is None or processes <= 1 or len(jobs) <= 1:
        return [func(job) for job in jobs]
    import multiprocessing

    with multiprocessing.Pool(min(int(processes), len(jobs))) as pool:
        return pool.map(func, jobs, chunksize=1)


def stage_summary(stats, groups=("design",)):
    """Table 1 over seeds, one row per group and stage: the median and range (min-max) of the
    maximum and RMS error, the median non-repeatable RMS, and how many results were accepted.

    ``stats`` has the columns of :meth:`Reproduction.table1` and the ``groups`` columns (from
    :func:`reproduce_many`); rows are labelled "group, ..., stage" (µm, as text where a range).
    """
    from .tables import DASH

    rows = {}
    for key, g in stats.groupby(list(groups) + ["stage"], sort=False):
        stage = key[-1]
        rows[", ".join(str(k) for k in key)] = {
            "max: median (µm)": g["max_error_um"].median(),
            "max: range (µm)": f'{g["max_error_um"].min():.0f}-{g["max_error_um"].max():.0f}',
            "RMS: median (µm)": g["rms_error_um"].median(),
            "RMS: range (µm)": f'{g["rms_error_um"].min():.0f}-{g["rms_error_um"].max():.0f}',
            "non-repeatable RMS: median (µm)": g["nonrepeatable_rms_um"].median(),
            "accepted": DASH if stage == "nominal" else f'{int(g["accepted"].sum())}/{len(g)}'}
    return pd.DataFrame(rows).T
