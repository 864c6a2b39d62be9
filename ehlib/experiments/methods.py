"""The strategies a design is made of: how an iteration turns its models into a new input (the
*method*), and which model the method works from (the *model*).

A :class:`~ehlib.experiments.designs.Design` holds one of each, by name or as the object:

* methods -- :data:`REPETITIVE` (the paper, Sections 5-7: the gain-scheduled periodic repetitive
  controller of eq. (15) online with the feedforward found offline on the model, each scaling of
  the perturbed reference tried on the rig, the best run kept) and :data:`LEARNING` (beyond the
  paper: the model gives only the learning direction, the input is learnt trial by trial from the
  error the rig measures). Each checks the design's settings it reads (:meth:`Repetitive.check`)
  and runs the iteration's design step on the rig (:meth:`Repetitive.step`);
* models -- :data:`PERIODIC` (the paper's linear periodic model, gain scheduled),
  :data:`TIME_INVARIANT` (a time-invariant model re-identified on the same perturbation data),
  :data:`AVERAGED` (the periodic model averaged over the period) and :data:`EXACT` (the rig's
  exact linearisation about the nominal, in the identified model's structure: what only a
  simulator has, :mod:`ehlib.experiments.exact`). Each gives the model the method uses from an
  identification (:meth:`PeriodicModel.of`) and fits the model of a candidate structure for a
  design that chooses its structure (:meth:`PeriodicModel.fitter`).

The step of a method fills in an :class:`~ehlib.experiments.iteration.Iteration` (its controller
or law, radii, runs and its input); a failure on the rig is recorded there, never raised.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ..core import ident, learning, lifted, repetitive
from ..core.evaluation import Evaluation, nan_metrics
from ..core.fixed_point import quantised
from ..rig.faults import RIG_FAULTS
from .exact import exact_model


# --------------------------------------------------------------------------------------------
# The methods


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
        """:math:`r - x_{am}` on the rig over the last cycles (NaN when the run failed)."""
        return nan_metrics() if self.evaluation is None else self.evaluation.metrics

    @property
    def in_new(self):
        return None if self.evaluation is None else self.evaluation.input

    @property
    def x_new(self):
        return None if self.evaluation is None else self.evaluation.output


def run_scaled(rig, iteration, scaling, cycles=150, average=10, settle_cycles=5):
    """:func:`run_scaled_on` with the iteration's controller, perturbation data and reference,
    and its design's offline simulation, online memory and gate."""
    d = iteration.design
    return run_scaled_on(rig, iteration.controller, iteration.data, iteration.reference, scaling,
                         cycles=cycles, average=average, settle_cycles=settle_cycles,
                         feedforward=d.feedforward, memory=d.memory,
                         skip_unconverged=d.gate == "ours")


#: The message of a run our gate does not make: the paper does not say it skips one.
UNCONVERGED = ("the offline simulation for the feedforward did not converge (our gate: not run "
               "on the rig)")


def offline_feedforward(controller, r_delta, mode="rule"):
    """The feedforward of eq. (15)'s offline simulation on the controller's own model, by the
    design's ``feedforward`` setting (:class:`~ehlib.experiments.designs.Design`): ``(ff,
    output, metrics, cycles, converged)``, the input as a real-time target holds it, the
    perturbed output and the error metrics it leaves on the model, the revolutions simulated
    (0 for the fixed point, solved) and whether the simulation's rate test passed
    (:func:`ehlib.core.repetitive.feedforward`; the fixed point and a fixed count count as
    converged: they have no test)."""
    model = controller.model
    if mode == "fixed-point":
        fp = lifted.repetitive_fixed_point(controller, r_delta)
        error = fp.error[None, :]
        return (quantised(fp.input), r_delta - fp.error,
                repetitive.tracking_metrics(error, 1), 0, True)
    if mode == "rule":
        ff, run = repetitive.feedforward(model, r_delta, controller=controller)
        return (ff, run.output[-1].copy(), repetitive.tracking_metrics(run.error, 1),
                run.cycles_total, run.converged)
    n = int(mode)
    run = repetitive.run_repetitive(repetitive.model_plant(model, n * r_delta.size), controller,
                                    r_delta, n)
    return (quantised(run.input[-1]), run.output[-1].copy(),
            repetitive.tracking_metrics(run.error, 1), n, True)


def run_scaled_on(rig, controller, data, reference, scaling, cycles=150, average=10,
                  settle_cycles=5, feedforward="rule", memory="zero", skip_unconverged=True):
    """Run a repetitive controller and its feedforward on the rig for one scaling s.

    The perturbed reference is ``s (reference - data.x_nom)``; the feedforward comes from the
    offline simulation of ``controller`` on its model (:func:`offline_feedforward`, by the
    ``feedforward`` setting); with ``skip_unconverged`` (our gate) a simulation that has not
    converged is taken for a feedforward that is no steady state of the design, and the run is
    not made. Otherwise the rig is brought to the periodic steady state of the nominal input
    ``data.in_nom``, then the feedforward and the online repetitive controller are switched on
    for ``cycles`` periods, the controller's memory starting from zero or holding the
    feedforward (``memory``); ``cycles`` 0 holds the feedforward alone for ``average`` + 5
    periods. A run that drives the rig out of its range is recorded with its reason, never
    raised.
    """
    r_delta = scaling * (reference - data.x_nom)
    ff, simulated, sim_metrics, ff_cycles, converged = offline_feedforward(controller, r_delta,
                                                                          feedforward)
    common = dict(scaling=float(scaling), r_delta=r_delta, feedforward=ff,
                  simulated_output=simulated, simulated_metrics=sim_metrics,
                  feedforward_cycles=ff_cycles, feedforward_converged=converged)
    if not converged and skip_unconverged:
        return ScaledRun(**common, loop=None, perturbed_metrics=nan_metrics(), evaluation=None,
                         failure=UNCONVERGED)
    rig.reset()
    rig.advance(np.tile(data.in_nom, settle_cycles))
    plant = repetitive.rig_deviation_plant(rig, data.in_nom, data.x_nom)
    try:
        if cycles == 0:                       # no online loop: the feedforward alone
            cycles = average + settle_cycles
            loop = repetitive.hold_input(plant, ff, r_delta, cycles)
        elif memory == "feedforward":
            loop = repetitive.run_repetitive(plant, controller, r_delta, cycles, memory=ff)
        else:
            loop = repetitive.run_repetitive(plant, controller, r_delta, cycles, feedforward=ff)
    except RIG_FAULTS as exc:
        # the loop drove the rig out of its range: the design works on the model, not on the rig
        return ScaledRun(**common, loop=None, perturbed_metrics=nan_metrics(), evaluation=None,
                         failure=str(exc))
    tail = slice(cycles - average, cycles)
    x_am = data.x_nom + loop.output[tail]
    evaluation = Evaluation(error=reference - x_am,
                            input=data.in_nom + loop.input[tail].mean(axis=0),
                            output=x_am.mean(axis=0))
    return ScaledRun(**common, loop=loop,
                     perturbed_metrics=repetitive.tracking_metrics(loop.error, average),
                     evaluation=evaluation)


class Repetitive:
    """The paper's method: the repetitive controller of eq. (15), checked on the lifted system
    (eq. 16), its feedforward from the offline simulation on the model, each scaling of the
    perturbed reference run on the rig; the best run's input is the iteration's result."""

    name = "repetitive"
    #: Whether the method chooses its model structure by control (a design's ``candidates``).
    chooses_structure = True

    def __repr__(self):
        return self.name

    def check(self, design):
        """Refuse settings of ``design`` this method cannot run (a ``ValueError`` naming one)."""
        if not design.scalings or not all(np.isfinite(v) and v > 0 for v in design.scalings):
            raise ValueError(f"scalings: expected positive scalings s, got {design.scalings}")
        if isinstance(design.cycles, bool) or int(design.cycles) != design.cycles or not (
                design.cycles == 0 or design.cycles >= 20):
            raise ValueError(f"cycles: expected 0 (the feedforward alone) or an integer >= 20 "
                             f"(the last 20 are evaluated), got {design.cycles}")
        ff = design.feedforward
        if not (ff in ("rule", "fixed-point") or (not isinstance(ff, bool) and isinstance(
                ff, (int, np.integer)) and ff >= 1)):
            raise ValueError(f"feedforward: expected 'rule', 'fixed-point' or a whole number of "
                             f"revolutions >= 1, got {ff!r}")
        if isinstance(design.q_order, bool) or int(design.q_order) != design.q_order \
                or design.q_order < 0:
            raise ValueError(f"q_order: expected a whole number >= 0, got {design.q_order!r}")
        if design.memory not in ("zero", "feedforward"):
            raise ValueError(f"memory: expected 'zero' or 'feedforward', got {design.memory!r}")
        if design.best_by not in ("full", "perturbed"):
            raise ValueError(f"best_by: expected 'full' or 'perturbed', got {design.best_by!r}")

    def step(self, it, rig, model, val_model):
        """The design step: controller, lifted check (once), scaled runs, the best kept."""
        d = it.design
        it.controller = repetitive.RepetitiveController(model, scheduling=it.structure[2],
                                                        q_order=d.q_order)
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

    def scaling(self, it):
        """The scaling s of the iteration's result (NaN when it has none)."""
        return float("nan") if it.candidate is None else it.best.scaling

    def scheduling(self, it):
        """The scheduling convention of eq. (15) the iteration's controller used."""
        return it.structure[2]


class Learning:
    """Beyond the paper: the identified model gives only the learning direction, through its
    lifted one-period operator; the input is learnt from the error the rig measures, trial by
    trial, with the norm-optimal update (:mod:`ehlib.core.learning`)."""

    name = "learning"
    chooses_structure = False

    def __repr__(self):
        return self.name

    def check(self, design):
        """Refuse settings of ``design`` this method cannot run (a ``ValueError`` naming one)."""
        for name, default in (("feedforward", "rule"), ("memory", "zero"), ("best_by", "full"),
                              ("q_order", 4)):
            if getattr(design, name) != default:
                raise ValueError(f"{name}: a setting of the repetitive method; the learning "
                                 f"method has no offline simulation, memory or scalings")
        if design.select not in ("best", "last"):
            raise ValueError(f"select: expected 'best' or 'last', got {design.select!r}")
        if not (np.isfinite(design.mu) and design.mu > 0):
            raise ValueError(f"mu: must be > 0, got {design.mu}")
        if not (np.isfinite(design.rho) and design.rho >= 0):
            raise ValueError(f"rho: must be >= 0, got {design.rho}")
        if not design.steps or not all(len(p) == 2 and all(0 < s < 2 for s in p)
                                       for p in design.steps):
            raise ValueError(f"steps: expected (first, last) pairs in (0, 2), got {design.steps}")
        if not (np.isfinite(design.online) and 0 <= design.online < 2):
            raise ValueError(f"online: expected a gain in [0, 2) (0: no online loop), "
                             f"got {design.online}")
        if not (np.isfinite(design.online_forget) and 0 < design.online_forget <= 1):
            raise ValueError(f"online_forget: expected a factor in (0, 1], "
                             f"got {design.online_forget}")
        if design.band is not None and (isinstance(design.band, bool) or int(design.band) !=
                                        design.band or design.band < 0):
            raise ValueError(f"band: expected the highest harmonic learnt, an integer >= 0, "
                             f"or None, got {design.band!r}")
        for name in ("trials", "hold"):
            values = getattr(design, name)
            if not values or not all(int(v) == v and v >= 1 for v in values):
                raise ValueError(f"{name}: expected positive integers, got {values}")

    def step(self, it, rig, model, val_model):
        """The design step: G, the norm-optimal law, learning on the rig, the input chosen."""
        d = it.design
        data = it.data
        first, last, trials, hold = d.learning_plan(it.index)
        try:
            G = learning.lifted_operator(model)
        except ValueError as exc:              # the identified model has no periodic steady state
            it.failure = f"no learning direction: {exc}"
            return
        basis = None if d.band is None else learning.harmonic_basis(G.shape[0], d.band)
        it.law = learning.NormOptimalILC(G, mu=d.mu, step=first, rho=d.rho, basis=basis)
        it.spectral_radius = it.law.spectral_radius()
        try:
            G_val = learning.lifted_operator(val_model)
        except ValueError:                     # the validation model has none: no check
            G_val = None
        it.validation_spectral_radius = (float("nan") if G_val is None
                                         else it.law.spectral_radius(G_val))
        if d.online:
            online = learning.OnlineLearning(it.law.gain, d.online, d.online_forget, basis=basis)
            if G_val is not None:
                it.online_validation_radius = online.spectral_radius(G_val)
            # run online only where the loop is stable on the model from the independent run
            if it.online_validation_radius < 1:
                it.online = online
        it.steps = learning.step_schedule(first, last, trials)
        if G_val is not None:
            # the noise of one trial's error: the nominal's non-repeatable RMS, not reduced for
            # the averaging over the trial's periods (the drifting supply correlates them)
            it.certificate = learning.certificate(
                it.law, G_val, it.reference - data.x_nom, it.steps,
                noise_rms=it.nominal_check.metrics["nonrepeatable_rms"])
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

    def scaling(self, it):
        """1: the learnt input is the whole correction (NaN when the iteration has none)."""
        return float("nan") if it.candidate is None else 1.0

    def scheduling(self, it):
        """None: the learning law is not eq. (15)."""
        return ""


REPETITIVE = Repetitive()
LEARNING = Learning()
#: The methods by name.
METHODS = {m.name: m for m in (REPETITIVE, LEARNING)}


# --------------------------------------------------------------------------------------------
# The models


def _quiet_fit(data, fit):
    du, dy = data.cycles(0, data.n_cycles)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ident.PoorExcitationWarning)
        return fit(du, dy)


class PeriodicModel:
    """The paper's linear periodic model (eq. 13), each point's model scheduled along the period."""

    name = "periodic"

    def __repr__(self):
        return self.name

    def of(self, fit, period, params=None):
        """The model the method works from, of an identification
        (:class:`~ehlib.experiments.iteration.PeriodicIdentification`) on the rig ``params``."""
        return fit.periodic

    def validation_of(self, fit, period, params=None):
        """The model the design is checked on, of the independent validation run's
        identification: the same kind of model as :meth:`of`."""
        return self.of(fit, period, params)

    def fitter(self, data, delay):
        """``fit(order, window)``: this kind of model of that structure identified from ``data``
        (:func:`ehlib.experiments.structure_by_control.choose_by_control`)."""
        return lambda order, window: _quiet_fit(data, lambda du, dy: ident.fit_periodic_arx(
            du, dy, data.period, order, order, delay, window=window))


class TimeInvariantModel(PeriodicModel):
    """A time-invariant model (eq. 11) re-identified on the same perturbation data, the same at
    every point."""

    name = "lti"

    def of(self, fit, period, params=None):
        return ident.PeriodicARXModel.from_lti(fit.lti, period)

    def fitter(self, data, delay):
        return lambda order, window: ident.PeriodicARXModel.from_lti(
            _quiet_fit(data, lambda du, dy: ident.fit_arx(du, dy, order, order, delay)),
            data.period)


class AveragedModel(PeriodicModel):
    """The periodic model averaged over the period: re-identified, not scheduled."""

    name = "averaged"

    def of(self, fit, period, params=None):
        return ident.PeriodicARXModel.from_lti(fit.periodic.mean_model(), period)

    def fitter(self, data, delay):
        periodic = super().fitter(data, delay)
        return lambda order, window: ident.PeriodicARXModel.from_lti(
            periodic(order, window).mean_model(), data.period)


class ExactModel(PeriodicModel):
    """The rig's exact linearisation about the iteration's nominal input, with the orders of the
    model identified and its own delay (the first sample its input moves, which noisy data may
    place later): what a perfect identification would find
    (:func:`ehlib.experiments.exact.exact_model`). Only a simulator has it: it reads the rig's
    parameters, which the paper's method never does."""

    name = "exact"

    def of(self, fit, period, params=None):
        m = fit.periodic
        model, _ = exact_model(fit.data.in_nom, params=params, na=m.na, nb=m.nb)
        return model

    def validation_of(self, fit, period, params=None):
        """The periodic model identified from the independent validation run: the design on
        the exact model is checked on a model the rig's data give."""
        return fit.periodic

    def fitter(self, data, delay):
        raise ValueError("model: the exact model has no structure to choose")


class ExactAveragedModel(ExactModel):
    """:class:`ExactModel` averaged over the period (:meth:`~ehlib.core.ident.PeriodicARXModel.mean_model`),
    checked on the validation run's model averaged likewise: the time-invariant eq. (15) on the
    rig's exact linearisation (the diagnosis ladder's ``exact-averaged`` rung)."""

    name = "exact-averaged"

    def of(self, fit, period, params=None):
        return ident.PeriodicARXModel.from_lti(super().of(fit, period, params).mean_model(),
                                               period)

    def validation_of(self, fit, period, params=None):
        return ident.PeriodicARXModel.from_lti(fit.periodic.mean_model(), period)


PERIODIC = PeriodicModel()
TIME_INVARIANT = TimeInvariantModel()
AVERAGED = AveragedModel()
EXACT = ExactModel()
EXACT_AVERAGED = ExactAveragedModel()
#: The models by name.
MODELS = {m.name: m for m in (PERIODIC, TIME_INVARIANT, AVERAGED, EXACT, EXACT_AVERAGED)}
