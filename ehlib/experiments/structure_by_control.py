"""The model structure chosen from data by control: the modification of the paper's method in the
design ``modified-structure`` (the paper fixes order 18, each point fitted on its own).

The paper fixes the order of its point models at 18. On our rig that choice fails, and the
standard criteria do not find a better one: one-step prediction and free-run simulation error on
independent data both fall with the order, and pick the highest (the book's chapter 6). What the
design needs is not the model that predicts best but the one whose *controller* works on the plant.
So each candidate structure (order, window of eq. 13, scheduling convention of eq. 15) is judged by
what its design does on models it was not fitted to:

1. fit the candidate's periodic model on the identification run (eq. 13) and design the
   repetitive controller of eq. (15) and its feedforward on it, as the paper does;
2. run that controller with that feedforward, for the perturbed reference ``r - x_nom``, on each
   model identified from the *independent validation run*, one per candidate structure (an
   ensemble of plausible plants, none fitted to the data the design came from), for
   :data:`CYCLES` revolutions;
3. the criterion is the median over the ensemble of the perturbed RMS error of the last
   :data:`LAST` revolutions (infinite where the loop diverges); the candidate with the lowest
   criterion is chosen.

One fixed rule for every seed, iteration and rig variant. The candidate set and the ensemble are
:data:`CANDIDATES`. Order 1 is left out: a first-order point model cannot hold the oil column's
second-order mode, its validation models cannot either, and the ensemble then rates order-1
designs best while they were the worst on the rig (86-382 µm perturbed RMS at full scaling on
seeds 0-5, against 30-86 µm for order 2). The measurements behind the rule (seeds 2-5, every
candidate also run on the rig at full scaling): the criterion's rank correlation with the rig's
perturbed error was 0.90-0.95 per seed, against 0.5-0.9 for the design's error on its own model,
on one validation model of its own structure, or for the feedforward alone.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from ..core import repetitive
from .designs import CANDIDATES

#: Revolutions each candidate's loop is run on each validation model, and those evaluated.
CYCLES = 40
LAST = 5


@dataclass
class Selection:
    """The candidates' criterion values and the chosen structure.

    ``table`` has one row per candidate: ``order``, ``window``, ``scheduling``,
    ``feedforward_converged`` (the offline simulation on its own model, as the paper's design
    needs it), ``criterion_um`` (the median perturbed RMS over the validation ensemble, µm;
    infinite where the feedforward did not converge or the loop diverged on most models),
    ``diverged`` (on how many of the ensemble's models the loop diverged) and ``chosen``.
    ``models`` holds each structure's model from the identification run, by ``(order, window)``.
    """

    table: pd.DataFrame
    chosen: tuple
    models: dict = field(default_factory=dict)

    @property
    def order(self):
        return int(self.chosen[0])

    @property
    def window(self):
        return int(self.chosen[1])

    @property
    def scheduling(self):
        return str(self.chosen[2])

    @property
    def criterion_um(self):
        return float(self.table.loc[self.table.chosen, "criterion_um"].iloc[0])

    @property
    def runner_up_criterion_um(self):
        """The best criterion among the structures not chosen (the margin of the choice; NaN
        with one candidate)."""
        others = self.table.loc[~self.table.chosen, "criterion_um"]
        return float(others.min()) if len(others) else float("nan")


def ensemble_error(controller, feedforward, r_delta, plants, cycles=CYCLES, last=LAST):
    """Perturbed RMS error (m) of ``controller`` with ``feedforward`` on each of ``plants``.

    Each plant (a :class:`~ehlib.core.ident.PeriodicARXModel`) is run from rest for ``cycles`` periods
    with the loop of eq. (15) (:func:`ehlib.core.repetitive.run_repetitive`); the figure is the mean
    per-period RMS of ``r_delta - delta_x`` over the ``last`` periods, ``inf`` where the loop
    diverged (a non-finite error, or one above 100 times the reference's peak). Returns an array,
    one value per plant.
    """
    r_delta = np.asarray(r_delta, dtype=float)
    bound = 100.0 * max(float(np.max(np.abs(r_delta))), 1e-300)
    out = []
    for plant in plants:
        with np.errstate(all="ignore"):
            res = repetitive.run_repetitive(repetitive.model_plant(plant, cycles * r_delta.size),
                                            controller, r_delta, cycles, feedforward=feedforward)
            e = res.error[-int(last):]
            rms = float(np.mean(np.sqrt(np.mean(np.square(e), axis=1))))
        out.append(rms if np.isfinite(rms) and np.all(np.abs(e) < bound) else np.inf)
    return np.array(out)


def choose_by_control(fit, validation_fit, r_delta, candidates=CANDIDATES, cycles=CYCLES,
                     last=LAST):
    """Choose the candidate structure whose design works best on the validation ensemble.

    ``fit(order, window)`` and ``validation_fit(order, window)`` return the periodic models of
    that structure identified from the identification run and from the independent validation
    run; ``r_delta`` is the perturbed reference ``r - x_nom`` (N,). Implements the rule of the
    module docstring and returns a :class:`Selection`. Raises ``ValueError`` for an empty or
    malformed ``candidates``, or when no candidate's feedforward converged.
    """
    candidates = [tuple(c) for c in candidates]
    if not candidates or not all(len(c) == 3 and c[2] in ("output", "input") for c in candidates):
        raise ValueError("candidates: expected (order, window, scheduling) triples, scheduling "
                         f"'output' or 'input'; got {candidates!r}")
    structures = list(dict.fromkeys((int(o), int(w)) for o, w, _ in candidates))
    models = {s: fit(*s) for s in structures}
    ensemble = [validation_fit(*s) for s in structures]
    rows = []
    for order, window, scheduling in candidates:
        model = models[(int(order), int(window))]
        row = dict(order=int(order), window=int(window), scheduling=scheduling,
                   feedforward_converged=False, criterion_um=np.inf, diverged=len(ensemble))
        try:
            controller = repetitive.RepetitiveController(model, scheduling=scheduling)
            with np.errstate(all="ignore"):
                ff, run = repetitive.feedforward(model, r_delta, controller=controller)
        except ValueError:
            rows.append(row)
            continue
        row["feedforward_converged"] = bool(run.converged and np.all(np.isfinite(ff)))
        if row["feedforward_converged"]:
            errors = ensemble_error(controller, ff, r_delta, ensemble, cycles, last)
            row.update(criterion_um=float(np.median(errors)) * 1e6,
                       diverged=int(np.sum(~np.isfinite(errors))))
        rows.append(row)
    table = pd.DataFrame(rows)
    if not np.isfinite(table["criterion_um"]).any():
        raise ValueError("candidates: no candidate's design ran on the validation ensemble")
    best = int(table["criterion_um"].idxmin())
    table["chosen"] = table.index == best
    chosen = tuple(table.loc[best, ["order", "window", "scheduling"]])
    return Selection(table=table, chosen=(int(chosen[0]), int(chosen[1]), str(chosen[2])),
                     models=models)
