"""The experiments on the rig as one procedure, returning plain result objects the notebooks plot.

The stages live in their own modules and are re-exported here, so that ``ehlib.procedure`` is the
one place to import from:

* :mod:`ehlib.baseline` (Section 3): the time-invariant baseline, :func:`run_baseline`;
* :mod:`ehlib.iteration` (Sections 4-7): the perturbation experiment, the identified models and
  one safe iteration of a design, :func:`run_iteration`;
* this module: the successive iterations (:func:`reproduce`, a :class:`Reproduction`), Table 1,
  and many reproductions at once (:func:`reproduce_many`, in this process or on the Dask engine,
  :mod:`ehlib.engine`) with their summary over seeds (:func:`stage_summary`).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from . import designs, ident
from .baseline import (N, RIG_FAULTS, Baseline, TrackingCase, _seeds, identify_lti,
                       run_baseline, track)
from .iteration import (Iteration, Nominal, PerturbationData, PeriodicIdentification,
                        ScaledRun, _nan_metrics, identify_periodic, order_study,
                        perturbation_experiment, run_iteration, run_scaled)

__all__ = ["N", "RIG_FAULTS", "Baseline", "TrackingCase", "identify_lti", "run_baseline", "track",
           "Iteration", "Nominal", "PerturbationData", "PeriodicIdentification", "ScaledRun",
           "identify_periodic", "order_study", "perturbation_experiment", "run_iteration",
           "run_scaled", "Reproduction", "reproduce", "table1_side_by_side", "labelled",
           "reproduce_many", "stage_summary"]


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
        """Repeatable full-reference errors :math:`r - x_{am}` (N,) of the nominal in force at
        each stage."""
        return [n.evaluation.repeatable_error for n in self.nominals]

    def inputs_table(self):
        """What would go to the valve: one row per point of the period (``point``, 0..N-1), the
        baseline's input (``nominal``) and, for each iteration k, the fixed input in force after
        it (``iteration k``: its own result if accepted, else the one before), in m. A design run
        with an online loop adds that loop's corrections to the fixed input while the rig runs;
        they are not in the table."""
        in_force = {n.stage: n.in_nom for n in self.nominals}
        columns = {"nominal": self.nominals[0].in_nom}
        current = self.nominals[0].in_nom
        for it in self.iterations:
            current = in_force.get(f"iteration {it.index}", current)
            columns[f"iteration {it.index}"] = current
        table = pd.DataFrame(columns)
        table.insert(0, "point", np.arange(table.shape[0]))
        return table

    def prediction_comparison(self, k, on="identification"):
        """Figure 6 data: prediction-error statistics of iteration k's periodic model and of
        iteration k-1's, both on iteration k's perturbation data: its identification run (the
        paper's comparison, the new model's own data) or, ``on="validation"``, its independent
        validation run, which neither model was fitted to."""
        if not 2 <= k <= len(self.iterations):
            raise ValueError(f"k: needs an iteration with a previous one (2..{len(self.iterations)})")
        if on not in ("identification", "validation"):
            raise ValueError(f"on: expected 'identification' or 'validation', got {on!r}")
        new, old = self.iterations[k - 1], self.iterations[k - 2]
        d = new.data if on == "identification" else new.validation
        stats = {label: ident.prediction_error_stats(m, d.delta_in, d.delta_x, d.period)
                 for label, m in (("new periodic model", new.identification.periodic),
                                  ("previous model", old.identification.periodic))}
        return pd.concat(stats, axis=1)

    def relinearisation(self, k):
        """Figure 6 with its two effects apart: per-point prediction-error statistics (eq. 14)
        on iteration k's independent validation run of three periodic models, one DataFrame with
        a column level per model:

        * ``"previous model"``: iteration k-1's, identified about the previous nominal;
        * ``"previous structure, new nominal"``: a model of that same structure (order, window)
          fitted to iteration k's identification data: against the first, what re-linearising
          about the new nominal did, the structure held fixed;
        * ``"new model"``: iteration k's own model (its structure chosen anew, for a design that
          chooses it): against the second, what the change of structure did.
        """
        import warnings

        if not 2 <= k <= len(self.iterations):
            raise ValueError(f"k: needs an iteration with a previous one (2..{len(self.iterations)})")
        new, old = self.iterations[k - 1], self.iterations[k - 2]
        prev = old.identification.periodic
        du, dy = new.data.cycles(0, new.data.n_cycles)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ident.PoorExcitationWarning)
            refit = ident.fit_periodic_arx(du, dy, new.data.period, prev.na, prev.nb, prev.delay,
                                           window=prev.window)
        v = new.validation
        models = (("previous model", prev), ("previous structure, new nominal", refit),
                  ("new model", new.identification.periodic))
        return pd.concat({label: ident.prediction_error_stats(m, v.delta_in, v.delta_x, v.period)
                          for label, m in models}, axis=1)

    def table1(self):
        """Table 1, one row a stage (microns): the nominal in force after the stage, the
        iteration's own result (``candidate_*``) and whether it was accepted.

        Columns: stage, max_error_um, rms_error_um, spectral_radius, scaling, repeatable_rms_um,
        nonrepeatable_rms_um, accepted, candidate_max_um, candidate_rms_um,
        candidate_nonrepeatable_um (the iteration's own result as measured for the decision),
        check_max_um, check_rms_um (the nominal the result is judged against: the input in force
        before the iteration, held fixed and measured afresh by the iteration),
        validation_spectral_radius, margin_um, online (the result, or the nominal in force for
        the first row, operated with an online loop), online_validation_radius (that loop's
        stability figure on the validation model, :meth:`ehlib.learning.OnlineLearning.spectral_radius`),
        slack_se (the decision's distance to another outcome, standard errors), verdict
        ("accepted", "not accepted" or "within the noise": :attr:`ehlib.evaluation.Decision.verdict`),
        order, window, scheduling (the structure of the iteration's models and controller:
        :attr:`Iteration.structure`) and criterion_um (for a design that chooses it, the chosen
        structure's criterion, :mod:`ehlib.selection`; NaN otherwise).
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
                   "candidate_nonrepeatable_um": float("nan"),
                   "check_max_um": float("nan"), "check_rms_um": float("nan"),
                   "validation_spectral_radius": float("nan"), "margin_um": float("nan"),
                   "online": nominal.online is not None,
                   "online_validation_radius": float("nan"), "slack_se": float("nan"),
                   "verdict": "", "order": np.nan, "window": np.nan, "scheduling": "",
                   "criterion_um": float("nan")}
            if k:
                it = self.iterations[k - 1]
                c = _nan_metrics() if it.candidate is None else it.candidate.metrics
                chk = _nan_metrics() if it.nominal_check is None else it.nominal_check.metrics
                row.update(spectral_radius=it.spectral_radius, scaling=it.scaling,
                           accepted=it.accepted, candidate_max_um=c["max"] * 1e6,
                           candidate_rms_um=c["rms"] * 1e6,
                           candidate_nonrepeatable_um=c["nonrepeatable_rms"] * 1e6,
                           check_max_um=chk["max"] * 1e6, check_rms_um=chk["rms"] * 1e6,
                           validation_spectral_radius=it.validation_spectral_radius,
                           margin_um=it.decision.margin * 1e6, online=it.online is not None,
                           online_validation_radius=it.online_validation_radius,
                           slack_se=it.decision.slack, verdict=it.decision.verdict,
                           order=it.structure[0], window=it.structure[1],
                           scheduling=it.structure[2] if it.design.method == "repetitive" else "",
                           criterion_um=(float("nan") if it.selection is None
                                         else it.selection.criterion_um))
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
    # The baseline is Section 3's run of the same seed, on all three profiles (so that every
    # chapter shows one baseline per seed); the iterations draw from seeds disjoint from its own.
    it_seeds = _seeds(seed, 3)[2].spawn(int(iterations))
    baseline = run_baseline(seed=seed, params=params)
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


def verdict_said(verdict, accepted):
    """An iteration's verdict as Table 1 says it: "accepted", "not accepted", or, within the
    noise of its threshold, which way it fell with that said: "not accepted, within the noise".

    >>> verdict_said("within the noise", False), verdict_said("accepted", True)
    ('not accepted, within the noise', 'accepted')
    """
    if verdict not in ("accepted", "not accepted", "within the noise"):
        raise ValueError(f"verdict: expected accepted, not accepted or within the noise, got "
                         f"{verdict!r}")
    if verdict != "within the noise":
        return verdict
    return f"{'accepted' if str(accepted) == 'True' else 'not accepted'}, within the noise"


def table1_side_by_side(reproductions):
    """Table 1 of several labelled reproductions beside the paper's, as text (µm, "max / RMS").

    One column per label: the nominal in force after each stage and, for an iteration, its own
    result (what was measured for the decision) and its verdict (accepted, not accepted, or
    within the noise of the threshold, whichever way it fell); for the last label
    also a column with the non-repeatable RMS of the nominal in force. A dash where there is none.
    """
    from . import paper
    from .tables import DASH, stage_label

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
                text += (f" (result {pair(r.candidate_max_um, r.candidate_rms_um)}, "
                         f"{verdict_said(r.verdict, r.accepted)})")
            row[label] = text
            if k == len(tables) - 1:
                row[f"{label}: non-repeatable RMS"] = f"{r.nonrepeatable_rms_um:.0f}"
        rows.append(dict(stage=stage, **row))
    out = pd.DataFrame(rows).set_index("stage")
    out.index = [stage_label(stage) for stage in out.index]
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


def reproduce_many(jobs, client=None):
    """Table 1 of several reproductions, one row per (job, stage), in this process or on a Dask
    client.

    ``jobs`` is a list of ``(label, kwargs)``: ``label`` a dict of columns to put in front (e.g.
    ``{"variant": ..., "seed": ...}``), ``kwargs`` the arguments of :func:`reproduce`. Every job
    carries its own seed, so the result does not depend on where the jobs run (``client`` None:
    here, one after the other; a ``dask.distributed.Client``, e.g. from
    :func:`ehlib.engine.connect`: on its workers).
    """
    from .engine import map_rows

    return pd.concat(map_rows(_reproduce_table, jobs, client), ignore_index=True)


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
