"""The experiments on the rig as one procedure: the successive iterations and Table 1.

The stages live in their own modules: :mod:`ehlib.experiments.baseline` (Section 3, the
time-invariant baseline, :func:`~ehlib.experiments.baseline.run_baseline`) and
:mod:`ehlib.experiments.iteration` (Sections 4-7: the perturbation experiment, the identified
models and one safe iteration of a design, :func:`~ehlib.experiments.iteration.run_iteration`).
This module runs them in order (:func:`reproduce`) and returns a :class:`Reproduction`, a plain
result object that the figures and tables consume. Many reproductions at once, on the Dask
engine, are :func:`ehlib.studies.jobs.reproduce_many`.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, replace

import numpy as np
import pandas as pd

from ..core import ident
from ..core.evaluation import nan_metrics
from ..rig.params import resolve_parameters
from . import designs
from .baseline import Baseline, child_seeds, run_baseline
from .iteration import NominalInForce, run_iteration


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
        stability figure on the validation model, :meth:`ehlib.core.learning.OnlineLearning.spectral_radius`),
        slack_se (the decision's distance to another outcome, standard errors), verdict
        ("accepted", "not accepted" or "within the noise": :attr:`ehlib.core.evaluation.Decision.verdict`),
        order, window, scheduling (the structure of the iteration's models and controller:
        :attr:`Iteration.structure`) and criterion_um (for a design that chooses it, the chosen
        structure's criterion, :mod:`ehlib.experiments.structure_by_control`; NaN otherwise).
        The margins of the choices a run makes (issue 38: a choice a last bit of rounding can
        move is one draw): runner_up_criterion_um (the best criterion not chosen),
        runner_up_scaling and runner_up_rms_um (the scaling of the second-best run and its
        full-reference RMS error; NaN for a design without scalings), delay (the d the models
        were fitted with) and delay_runner_up_se (the largest FIR tap before it, in standard
        errors, against the threshold 4: :func:`ehlib.core.ident.delay_runner_up`).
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
                   "criterion_um": float("nan"), "runner_up_criterion_um": float("nan"),
                   "runner_up_scaling": float("nan"), "runner_up_rms_um": float("nan"),
                   "delay": int(self.baseline.model.delay),
                   "delay_runner_up_se": self.baseline.delay_runner_up_se}
            if k:
                it = self.iterations[k - 1]
                c = nan_metrics() if it.candidate is None else it.candidate.metrics
                chk = nan_metrics() if it.nominal_check is None else it.nominal_check.metrics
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
                           scheduling=it.design.method.scheduling(it),
                           criterion_um=(float("nan") if it.selection is None
                                         else it.selection.criterion_um),
                           runner_up_criterion_um=(float("nan") if it.selection is None
                                                   else it.selection.runner_up_criterion_um),
                           delay=int(it.identification.periodic.delay))
                second = it.runner_up if it.runs else None
                if second is not None:
                    row.update(runner_up_scaling=second.scaling,
                               runner_up_rms_um=second.full_metrics["rms"] * 1e6)
            rows.append(row)
        return pd.DataFrame(rows)


def iteration_seeds(seed, iterations=2):
    """The seed of each iteration of :func:`reproduce` of ``seed`` (a list of
    ``numpy.random.SeedSequence``; :func:`ehlib.experiments.iteration.run_iteration` draws the
    rig's, the excitation's and the validation run's from each): disjoint from the baseline's
    own draws of the same seed."""
    if int(iterations) != iterations or iterations < 0:
        raise ValueError(f"iterations: must be an integer >= 0, got {iterations}")
    return child_seeds(seed, 3)[2].spawn(int(iterations))


def reproduce(seed=0, iterations=2, design=designs.DEFAULT, params=None,
              progress=None, variant=None, **overrides):
    """Baseline and ``iterations`` successive iterations (Sections 3, 6, 7); a :class:`Reproduction`.

    ``design`` names one of :data:`ehlib.experiments.designs.DESIGNS` (or is a :class:`~ehlib.experiments.designs.Design`);
    ``overrides`` replace its settings for a study (``reproduce(design="paper-output", order=8)``), not
    per seed. Iteration k works about the nominal in force after k - 1 (the baseline's steady
    state for k = 1). ``progress`` is an optional callable receiving a line per stage. The rig is
    ``params`` or the named rig ``variant`` (not both; default the as-built rig).
    """
    d = designs.design(design)
    if overrides:
        d = replace(d, **overrides)
    if int(iterations) != iterations or iterations < 0:
        raise ValueError(f"iterations: must be an integer >= 0, got {iterations}")
    say = progress or (lambda text: None)
    params = resolve_parameters(params, variant)
    # The baseline is Section 3's run of the same seed, on all three profiles (so that every
    # chapter shows one baseline per seed); the iterations draw from seeds disjoint from its own.
    it_seeds = iteration_seeds(seed, iterations)
    baseline = run_baseline(seed=seed, params=params)
    case = baseline.case(11.4)
    nominal = NominalInForce("nominal", case.in_nom, case.evaluation)
    say(f"nominal: max {case.metrics['max'] * 1e6:.0f} um, rms {case.metrics['rms'] * 1e6:.0f} um")
    done, nominals = [], [nominal]
    for k in range(1, int(iterations) + 1):
        it = run_iteration(k, nominal, case.reference, baseline.model.delay, d, it_seeds[k - 1],
                           params=params)
        done.append(it)
        if it.accepted:
            nominal = NominalInForce(f"iteration {k}", it.candidate_input, it.report, it.online)
        nominals.append(nominal)
        if it.candidate is None:
            say(f"iteration {k}: no result ({it.failure})")
        else:
            c = it.candidate.metrics
            say(f"iteration {k}: result max {c['max'] * 1e6:.0f} um, rms {c['rms'] * 1e6:.0f} um, "
                f"{'accepted' if it.accepted else 'not accepted: ' + it.decision.reason}")
    settings = dict(seed=seed, design=d.name, iterations=int(iterations),
                    overrides=dict(overrides), variant=variant)
    return Reproduction(baseline=baseline, iterations=done, nominals=nominals, design=d,
                        settings=settings)
