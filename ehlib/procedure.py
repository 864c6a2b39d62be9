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
    """``n`` independent child seeds of an int or a ``numpy.random.SeedSequence``."""
    parent = seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(seed)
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
# Sections 5-7: periodic repetitive control about the nominal trajectories, and the iterations


@dataclass
class ScaledRun:
    """The periodic controller and feedforward run for one scaling s of the perturbed reference."""

    scaling: float
    r_delta: np.ndarray            # s * (r - x_nom), (N,)
    feedforward: np.ndarray        # delta_in_ff from the offline simulation, (N,)
    simulated_output: np.ndarray   # perturbed output of the offline simulation at convergence
    simulated_metrics: dict        # e_delta on the model (tracking_metrics of its last cycle)
    feedforward_cycles: int
    loop: repetitive.LoopResult    # the online run on the rig (deviation units)
    perturbed_metrics: dict        # e_delta = r_delta - delta_x on the rig, last cycles
    full_metrics: dict             # r - x_am on the rig, last cycles
    in_new: np.ndarray             # in_nom + mean total input deviation, last cycles
    x_new: np.ndarray              # mean measured x_am, last cycles
    failure: str = ""              # why the rig run stopped, when it diverged

    @property
    def diverged(self):
        return bool(self.failure)


@dataclass
class Iteration:
    """One identification-and-control iteration about nominal trajectories (Sections 6-7)."""

    index: int
    reference: np.ndarray
    data: PerturbationData
    identification: PeriodicIdentification
    controller: repetitive.RepetitiveController
    stability: object              # ehlib.lifted.LiftedStability
    runs: list = field(default_factory=list)
    design: str = "periodic"       # which model the controller and feedforward come from

    @property
    def nominal_error(self):
        """r - x_nom about which this iteration works."""
        return self.reference - self.data.x_nom

    @property
    def best(self):
        """The run whose full-reference RMS error on the rig is smallest (diverged runs excluded)."""
        ok = [run for run in self.runs if not run.diverged]
        if not ok:
            raise ValueError("runs: every scaling diverged on the rig")
        return min(ok, key=lambda run: run.full_metrics["rms"])

    def table(self):
        """One row a scaling: perturbed and full-reference errors on the rig and the model."""
        return pd.DataFrame([{
            "scaling": r.scaling,
            "perturbed rms (rig)": r.perturbed_metrics["rms"],
            "perturbed rms (model)": r.simulated_metrics["rms"],
            "full max (rig)": r.full_metrics["max"],
            "full rms (rig)": r.full_metrics["rms"],
            "feedforward cycles": r.feedforward_cycles} for r in self.runs]).set_index("scaling")


def _diverged():
    return {k: float("nan") for k in ("max", "rms", "max_mean", "rms_mean", "nonrepeatable_rms")}


def run_scaled(rig, iteration, scaling, cycles=150, average=10, settle_cycles=30, force=False):
    """Run the iteration's controller and feedforward on the rig for one scaling s.

    The rig is brought to the periodic steady state of the nominal input, then the feedforward
    and the online repetitive controller are switched on for ``cycles`` periods.
    """
    from . import lifted

    lifted.require_stable(iteration.controller, force=force)
    data = iteration.data
    N = data.period
    r_delta = scaling * iteration.nominal_error
    ff, ff_run = repetitive.feedforward(iteration.controller.model, r_delta,
                                        controller=iteration.controller)
    rig.reset()
    rig.advance(np.tile(data.in_nom, settle_cycles))
    plant = repetitive.rig_deviation_plant(rig, data.in_nom, data.x_nom)
    try:
        loop = repetitive.run_repetitive(plant, iteration.controller, r_delta, cycles,
                                         feedforward=ff)
    except (ValueError, RuntimeError) as exc:
        # the loop drove the rig out of its range: the design works on the model, not on the rig
        return ScaledRun(scaling=float(scaling), r_delta=r_delta, feedforward=ff,
                         simulated_output=ff_run.output[-1].copy(),
                         simulated_metrics=repetitive.tracking_metrics(ff_run.error, 1),
                         feedforward_cycles=ff_run.cycles_total, loop=None,
                         perturbed_metrics=_diverged(), full_metrics=_diverged(),
                         in_new=data.in_nom.copy(), x_new=data.x_nom.copy(), failure=str(exc))
    tail = slice(cycles - average, cycles)
    full_error = iteration.reference - (data.x_nom + loop.output)
    return ScaledRun(
        scaling=float(scaling), r_delta=r_delta, feedforward=ff,
        simulated_output=ff_run.output[-1].copy(),
        simulated_metrics=repetitive.tracking_metrics(ff_run.error, 1),
        feedforward_cycles=ff_run.cycles_total, loop=loop,
        perturbed_metrics=repetitive.tracking_metrics(loop.error, average),
        full_metrics=repetitive.tracking_metrics(full_error, average),
        in_new=data.in_nom + loop.input[tail].mean(axis=0),
        x_new=data.x_nom + loop.output[tail].mean(axis=0))


DESIGNS = ("periodic", "lti", "averaged")


def run_iteration(index, in_nom, reference, delay, excitation, seed, scalings=(0.25, 0.5, 0.75, 1.0),
                  m_cycle=100, order=18, nb=None, window=0, cycles=150, params=None, force=False,
                  scheduling="output", design="periodic"):
    """Identification about ``in_nom``, design, lifted check, runs for each scaling.

    ``design`` chooses the model the controller and the feedforward are built from: the
    ``"periodic"`` model (the paper), the ``"lti"`` model identified on the same perturbation data
    (a time-invariant design about the current nominal), or the periodic model ``"averaged"``
    over the period (the periodic identification without gain scheduling).
    """
    if design not in DESIGNS:
        raise ValueError(f"design: expected one of {DESIGNS}, got {design!r}")
    from . import lifted

    rig_seed, excitation_seed = _seeds(seed, 2)
    rig = Rig(seed=rig_seed, params=params)
    data = perturbation_experiment(rig, in_nom, excitation, m_cycle, seed=excitation_seed)
    fit = identify_periodic(data, delay, order=order, nb=nb, window=window)
    if design == "periodic":
        controller = repetitive.RepetitiveController(fit.periodic, scheduling=scheduling)
    else:
        model = fit.lti if design == "lti" else fit.periodic.mean_model()
        controller = repetitive.RepetitiveController(model, period=data.period)
    stability = lifted.lifted_stability(controller)
    it = Iteration(index=index, reference=np.asarray(reference, float), data=data,
                   identification=fit, controller=controller, stability=stability, design=design)
    for s in scalings:
        it.runs.append(run_scaled(rig, it, s, cycles=cycles, force=force))
    return it


@dataclass
class Reproduction:
    """The baseline and the successive iterations on the 11.4 mm profile (Table 1)."""

    baseline: Baseline
    iterations: list
    settings: dict

    @property
    def nominal(self):
        return self.baseline.case(11.4)

    def full_errors(self):
        """Repeatable full-reference errors r - x_am (N,) by stage: nominal, then each iteration."""
        errors = [self.nominal.nominal_error]
        errors += [it.reference - it.best.x_new for it in self.iterations]
        return errors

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
        """stage, max_error_um, rms_error_um, spectral_radius, scaling (full reference r - x_am)."""
        c = self.nominal
        rows = [{"stage": "nominal", "max_error_um": c.metrics["max"] * 1e6,
                 "rms_error_um": c.metrics["rms"] * 1e6, "spectral_radius": float("nan"),
                 "scaling": float("nan")}]
        for it in self.iterations:
            best = it.best
            rows.append({"stage": f"iteration {it.index}",
                         "max_error_um": best.full_metrics["max"] * 1e6,
                         "rms_error_um": best.full_metrics["rms"] * 1e6,
                         "spectral_radius": it.stability.spectral_radius,
                         "scaling": best.scaling})
        return pd.DataFrame(rows)


#: Excitation amplitude of iteration k (paper: 300 micron, then 100 micron).
EXCITATIONS = (300e-6, 100e-6)


def reproduce(seed=0, iterations=2, order=18, nb=None, window=0, scalings=(0.25, 0.5, 0.75, 1.0),
              scheduling="output", progress=None, params=None, design="periodic", cycles=150,
              stop_gain=None):
    """Baseline and ``iterations`` successive iterations (Sections 3, 6, 7); a :class:`Reproduction`.

    Iteration k is excited with ``EXCITATIONS[k-1]`` (the last value for later iterations); its
    nominal input is the previous iteration's best run (the baseline's steady state for k = 1).
    With ``stop_gain`` (e.g. 0.05) the iterations stop early once two in a row lower the RMS error
    by less than that fraction. ``progress`` is an optional callable receiving a line per stage.
    """
    say = progress or (lambda text: None)
    base_seed, *it_seeds = _seeds(seed, iterations + 1)
    baseline = run_baseline(seed=base_seed, amplitudes_mm=(11.4,), params=params)
    case = baseline.case(11.4)
    say(f"nominal: max {case.metrics['max'] * 1e6:.0f} um, rms {case.metrics['rms'] * 1e6:.0f} um")
    in_nom = case.in_nom
    done = []
    for k in range(1, iterations + 1):
        amp = EXCITATIONS[min(k, len(EXCITATIONS)) - 1]
        it = run_iteration(k, in_nom, case.reference, baseline.model.delay, amp, it_seeds[k - 1],
                           scalings=scalings, order=order, nb=nb, window=window,
                           scheduling=scheduling, params=params, design=design, cycles=cycles)
        done.append(it)
        best = it.best
        say(f"iteration {k}: rho {it.stability.spectral_radius:.3f}, best s {best.scaling:.2f}: "
            f"max {best.full_metrics['max'] * 1e6:.0f} um, rms {best.full_metrics['rms'] * 1e6:.0f} um")
        in_nom = best.in_new
        if stop_gain is not None and len(done) >= 3:
            rms = [case.metrics["rms"]] + [d.best.full_metrics["rms"] for d in done]
            gains = [1 - rms[i + 1] / rms[i] for i in range(len(rms) - 1)]
            if gains[-1] < stop_gain and gains[-2] < stop_gain:
                break
    settings = dict(seed=seed, order=order, nb=order if nb is None else nb, window=window,
                    scalings=tuple(scalings), scheduling=scheduling, design=design)
    return Reproduction(baseline=baseline, iterations=done, settings=settings)


def table1_beside_paper(reproduction):
    """Table 1 of the reproduction with the paper's values beside it (microns)."""
    from . import paper

    ours = reproduction.table1()
    cases = {"nominal": "nominal 11.4 mm", "iteration 1": "after 1st", "iteration 2": "after 2nd"}
    rows = []
    for row in ours.itertuples():
        case = cases.get(row.stage)
        rows.append({"stage": row.stage,
                     "max error (um)": round(row.max_error_um),
                     "paper max (um)": paper.value("max_error", case) if case else float("nan"),
                     "RMS error (um)": round(row.rms_error_um),
                     "paper RMS (um)": paper.value("rms_error", case) if case else float("nan"),
                     "spectral radius": round(row.spectral_radius, 3),
                     "scaling": row.scaling})
    return pd.DataFrame(rows).set_index("stage")


def seed_statistics(seeds, **kwargs):
    """Table 1 over several seeds: one row per (seed, stage), from :func:`reproduce` (kwargs)."""
    frames = []
    for seed in seeds:
        t = reproduce(seed=seed, **kwargs).table1()
        t.insert(0, "seed", seed)
        frames.append(t)
    return pd.concat(frames, ignore_index=True)


def progress_table(reproductions):
    """Full-reference max/RMS error by iteration for several labelled reproductions (microns).

    ``reproductions`` maps a label to a :class:`Reproduction`; one row per label, with the
    errors of each stage, the best stage and the number of iterations run.
    """
    rows = []
    for label, rep in reproductions.items():
        t = rep.table1()
        best = t.iloc[int(np.argmin(t["rms_error_um"].to_numpy()))]
        rows.append({"design": label, "iterations run": len(rep.iterations),
                     "RMS by stage (um)": " > ".join(f"{v:.0f}" for v in t["rms_error_um"]),
                     "max by stage (um)": " > ".join(f"{v:.0f}" for v in t["max_error_um"]),
                     "best stage": best["stage"], "best max (um)": round(best["max_error_um"]),
                     "best RMS (um)": round(best["rms_error_um"])})
    return pd.DataFrame(rows).set_index("design")


def seed_summary(stats):
    """Mean and standard deviation over seeds of Table 1 (from :func:`seed_statistics`)."""
    grouped = stats.groupby("stage", sort=False)[["max_error_um", "rms_error_um"]]
    return grouped.agg(["mean", "std", "min", "max"]).round(1)
