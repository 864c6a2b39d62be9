"""Sections 4-7, one iteration about the nominal trajectories: the second stage of the experiments.

The perturbation experiment of Section 4 about the nominal (:func:`perturbation_experiment`) and
the models identified from it (:func:`identify_periodic`, eq. 13 and eq. 11), then one iteration
of a design (:func:`run_iteration`): identification, validation run, the design's step (the
repetitive controller of eq. (15) with its feedforward and scalings, or learning from the
measured error), the result evaluated on the rig and accepted only beyond the noise
(:func:`ehlib.core.evaluation.accept`). :mod:`ehlib.experiments.procedure` runs the successive iterations.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from ..core import ident, learning, lifted, repetitive
from ..core.evaluation import (Decision, Evaluation, accept, batch_standard_error, evaluate_input)
from ..rig.linearisation import deterministic, linearise
from ..rig.simulator import RIG_FAULTS, Rig
from . import designs
from .baseline import child_seeds
from .structure_by_control import choose_by_control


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

    def nominal_evaluation(self, reference):
        """The nominal as it was measured in this experiment, before the excitation: the periods
        ``x_nom`` was averaged over, as an :class:`ehlib.core.evaluation.Evaluation` of the error
        ``reference - x_am`` (the fresh measurement an iteration's result is judged against)."""
        return Evaluation(error=np.asarray(reference, float)[None, :] - self.nominal_output,
                          input=self.in_nom, output=self.x_nom)

    def x_nom_standard_error(self):
        """RMS over the period of the standard error of x_nom (m), by batch means
        (:func:`ehlib.core.evaluation.batch_standard_error`); NaN when x_nom was given, not measured."""
        if self.nominal_output.shape[0] == 0:
            return float("nan")
        return float(np.sqrt(np.mean(np.square(batch_standard_error(self.nominal_output)))))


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
class NominalInForce:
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
class Iteration:
    """One identification-and-control iteration about nominal trajectories (Sections 6-7).

    ``candidate_input`` is the input the iteration produced and ``candidate`` its evaluation on
    the rig as a fixed input (None when the design failed on the rig); ``decision`` compares it
    with ``nominal_check``, the nominal measured afresh on the same rig at the start of the
    iteration (:func:`ehlib.core.evaluation.accept`). An accepted input is measured once more,
    independently, as ``report``: the figures Table 1 shows (the decision's own measurement would
    be biased low, since a lucky one is likelier to pass). ``spectral_radius`` is the design's stability figure on its
    own model, ``validation_spectral_radius`` the same loop on the model identified from the
    independent validation run: eq. (16) of the lifted repetitive loop for the repetitive method,
    the trial-to-trial map of the input ``I - step (K G + L)`` for the learning method
    (:meth:`ehlib.core.learning.NormOptimalILC.spectral_radius`).
    """

    index: int
    design: designs.Design
    reference: np.ndarray
    nominal: NominalInForce                # the nominal in force before this iteration
    data: PerturbationData
    validation: PerturbationData
    identification: PeriodicIdentification
    validation_identification: PeriodicIdentification
    spectral_radius: float
    validation_spectral_radius: float
    candidate_input: np.ndarray = None
    candidate: Evaluation = None
    decision: object = None                # ehlib.core.evaluation.Decision
    report: Evaluation = None              # the accepted input measured again
    controller: repetitive.RepetitiveController = None    # repetitive method
    lifted: object = None                  # ehlib.core.lifted.LiftedStability (repetitive method)
    runs: list = field(default_factory=list)               # repetitive method, one per scaling
    law: learning.NormOptimalILC = None    # learning method
    online: learning.OnlineLearning = None  # learning method: the online loop run with the result
    online_validation_radius: float = float("nan")   # its stability figure on the validation model
    check: Evaluation = None               # the nominal measured with its online loop, if any
    online_candidate: Evaluation = None    # the result with its online loop, when that was worse
    online_decision: object = None         # and its decision; the fixed input was then decided on
    learning: learning.LearningResult = None
    steps: np.ndarray = None               # learning method: the step of each trial
    certificate: object = None             # learning method: learning.Certificate on the
    #                                        validation model (None without one)
    selection: object = None               # ehlib.experiments.structure_by_control.Selection (a design with candidates)
    failure: str = ""

    @property
    def structure(self):
        """``(order, window, scheduling)`` of the models and controller: chosen from data, or
        the design's fixed ones."""
        if self.selection is not None:
            return self.selection.chosen
        return self.design.order, self.design.window, self.design.scheduling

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
        return self.data.nominal_evaluation(self.reference)

    def _ranked(self):
        """The runs that ran, best first by the design's measure (``best_by``: the full
        reference's RMS error on the rig, or the scaled perturbed reference's, Figure 9's);
        ties in the order the scalings were tried."""
        key = "full_metrics" if self.design.best_by == "full" else "perturbed_metrics"
        return sorted((run for run in self.runs if not run.diverged),
                      key=lambda run: getattr(run, key)["rms"])

    @property
    def best(self):
        """Repetitive method: the best scaling's run (:meth:`_ranked`), the paper's choice."""
        ok = self._ranked()
        if not ok:
            raise ValueError("runs: no scaling ran on the rig" + (f" ({self.failure})"
                                                                  if self.failure else ""))
        return ok[0]

    @property
    def runner_up(self):
        """Repetitive method: the second-best run (the margin of the choice of scaling), or
        None with fewer than two runs."""
        ok = self._ranked()
        return ok[1] if len(ok) > 1 else None

    @property
    def scaling(self):
        """The scaling s of the iteration's result (1 for learning; NaN if it failed)."""
        if self.candidate is None:
            return float("nan")
        return self.design.method.scaling(self)

    def table(self):
        """Repetitive method: one row a scaling, perturbed and full-reference errors (m)."""
        return pd.DataFrame([{
            "scaling": r.scaling,
            "perturbed rms (rig)": r.perturbed_metrics["rms"],
            "perturbed rms (model)": r.simulated_metrics["rms"],
            "full max (rig)": r.full_metrics["max"],
            "full rms (rig)": r.full_metrics["rms"],
            "feedforward cycles": r.feedforward_cycles} for r in self.runs]).set_index("scaling")

    def structure_table(self):
        """A design that chose its structure: every candidate's criterion (:mod:`ehlib.experiments.structure_by_control`)
        beside what prediction would have chosen, the one-step prediction error (eq. 14, RMS over
        the period, µm) of the candidate's model on the independent validation run
        (``held_out_prediction_um``). One row per candidate; None for a fixed structure."""
        if self.selection is None:
            return None
        v = self.validation
        held = {}
        for (order, window), model in self.selection.models.items():   # as the selection fitted
            stats = ident.prediction_error_stats(model, v.delta_in, v.delta_x, v.period)
            held[(order, window)] = float(stats["rms"].mean()) * 1e6
        table = self.selection.table.copy()
        table["held_out_prediction_um"] = [held[(o, w)] for o, w in zip(table.order, table.window)]
        return table

    def simulated_trial_rms(self):
        """Learning method: the RMS error each trial would leave on the identified model itself
        (the same updates from the same start), beside ``learning.trial_rms()`` on the rig."""
        e0 = self.reference - self.data.x_nom
        errors = learning.simulate_on_model(self.law, e0, self.steps)
        return np.sqrt(np.mean(np.square(errors[:-1]), axis=1))


def run_iteration(index, nominal, reference, delay, design=designs.DEFAULT, seed=None,
                  params=None):
    """Identification about the nominal, design, stability checks, result on the rig, decision.

    The rig (seeded from ``seed``) runs the nominal input: ``x_nom`` is measured, the perturbation
    experiment of Section 4 identifies the models (eq. 13, and eq. 11 for a time-invariant one),
    and a second, independent excitation run about the same nominal identifies the validation
    models. The design (:mod:`ehlib.experiments.designs`) then produces a new input: the best scaled run of
    the repetitive controller (eq. 15) with its feedforward, or the input learnt from the measured
    error. That result is evaluated on the rig and accepted only if it beats ``nominal`` by more
    than the noise (:func:`ehlib.core.evaluation.accept`: our gate, not the paper's; a design with
    ``gate="none"`` accepts any result that ran, as the paper's procedure is written). ``delay``
    is the baseline's estimate; a design whose ``delay`` is ``"structural"`` or a whole number
    fits its models with that instead.
    Never raises for a design that fails on the rig: the failure is recorded. Returns an
    :class:`Iteration`.
    """
    d = designs.design(design)
    delay = design_delay(d, delay, nominal.in_nom, params)
    rig_seed, excitation_seed, validation_seed = child_seeds(seed, 3)
    rig = Rig(seed=rig_seed, params=params)
    # the identification runs on the rig, or (what only a simulator can do) on the rig without
    # its noise, quantisation, ripple and drift
    quiet = rig if d.identification == "rig" else Rig(seed=rig_seed,
                                                      params=deterministic(params))
    amp = d.excitation(index)
    data = perturbation_experiment(quiet, nominal.in_nom, amp, d.m_cycle, seed=excitation_seed,
                                   nominal_cycles=d.nominal_cycles)
    validation = perturbation_experiment(quiet, nominal.in_nom, amp, d.validation_cycles,
                                         seed=validation_seed, x_nom=data.x_nom)
    N = data.period
    chosen, no_choice = None, ""
    if d.candidates:
        r_delta = np.asarray(reference, float) - data.x_nom
        try:
            chosen = choose_by_control(d.model.fitter(data, delay), d.model.fitter(validation, delay),
                                      r_delta, d.candidates)
        except ValueError as exc:              # no candidate's design ran: no result
            no_choice = f"no structure chosen: {exc}"
    order, window = (d.order, d.window) if chosen is None else chosen.chosen[:2]
    nb = d.nb if chosen is None else None
    fit = identify_periodic(data, delay, order=order, nb=nb, window=window)
    val_fit = identify_periodic(validation, delay, order=order, nb=nb, window=window)
    model = d.model.of(fit, N, params)
    val_model = d.model.validation_of(val_fit, N, params)
    it = Iteration(index=index, design=d, reference=np.asarray(reference, float), nominal=nominal,
                   data=data, validation=validation, identification=fit,
                   validation_identification=val_fit, spectral_radius=float("nan"),
                   validation_spectral_radius=float("nan"), selection=chosen,
                   failure=no_choice)
    if quiet is not rig:                       # the nominal as the rig with its noise gives it
        rig.reset()
        rig.advance(np.tile(data.in_nom, 5))
        it.check = evaluate_input(rig, data.in_nom, it.reference, cycles=d.nominal_cycles)
    if not no_choice:
        d.method.step(it, rig, model, val_model)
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
    if d.gate == "ours":
        it.decision = accept(it.candidate, it.nominal_check)
        if it.online is not None and it.candidate_input is not None and not it.decision.accepted \
                and (it.candidate is None or it.decision.reason == "worse beyond the noise"):
            _without_online(it, rig)
    else:
        ok = it.candidate is not None
        it.decision = Decision(ok, 0.0, float("nan"), float("nan"),
                               "kept without our gate" if ok else "no result on the rig")
    if it.decision.accepted:
        try:
            it.report = evaluate_input(rig, it.candidate_input, it.reference,
                                       cycles=d.report_cycles, online=it.online)
        except RIG_FAULTS as exc:
            it.failure = f"the result drove the rig out of its range when measured again: {exc}"
            it.decision = Decision(False, it.decision.margin, it.decision.rms_change,
                                   it.decision.max_change, "failed when measured again")
    return it


def design_delay(design, estimated, in_nom, params=None):
    """The delay d the design fits its models with (:attr:`~ehlib.experiments.designs.Design.delay`):
    ``estimated`` (the baseline's, from data), the rig's structural delay (the first sample its
    linearisation about ``in_nom`` moves: only a simulator has it) or the design's number."""
    if design.delay == "estimated":
        return int(estimated)
    if design.delay == "structural":
        return structural_delay(in_nom, params)
    return int(design.delay)


def structural_delay(in_nom, params=None):
    """The rig's own delay about the nominal ``in_nom``: the first Markov parameter of its exact
    linearisation that moves (:func:`ehlib.core.ident.markov_delay`; what only a simulator has)."""
    loop = linearise(in_nom, params=params)
    return int(ident.markov_delay(loop.A, loop.B, loop.C))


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


def design_by_order(data, delay, r_delta, orders):
    """The paper's design on its own model for each model order (window 0, output scheduling):
    one row an order, the median over the points of the learning gain at DC that the
    normalisation of eq. (15) leaves (:func:`ehlib.core.repetitive.point_learning_gains`), the points
    where it is below 1%, the lifted spectral radius on the model (eq. 16), the revolutions its
    offline feedforward took and the perturbed error it leaves on the model, RMS over that of
    ``r_delta``."""
    rows = {}
    for order in orders:
        f = identify_periodic(data, delay, order=order)
        c = repetitive.RepetitiveController(f.periodic)
        _, run = repetitive.feedforward(f.periodic, r_delta, controller=c)
        gain = repetitive.point_learning_gains(f.periodic)
        rows[order] = {"median learning gain at DC": float(np.median(gain)),
                       "points with gain below 1%": int(np.sum(gain < 0.01)),
                       "spectral radius": lifted.lifted_stability(c).spectral_radius,
                       "feedforward cycles": run.cycles_total,
                       "model error / reference (RMS)": float(np.sqrt(
                           np.mean(np.square(run.error[-1])) / np.mean(np.square(np.asarray(r_delta)))))}
    return pd.DataFrame(rows).T.rename_axis("order")
