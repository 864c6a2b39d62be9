"""The choices the paper leaves open, measured: the open-choices study cell by cell
(:func:`open_choices_summary`), as a table (:func:`choices_table`), what each choice moves
(:func:`choice_effects`) against the noise of a cell (:func:`screen_noise`), the best of them
(:func:`best_choices`); the mechanism study on the rig's exact linearisation
(:func:`mechanism_summary`, :func:`mechanism_table`); and how well one property orders the
results (:func:`rank_correlation`)."""
from __future__ import annotations

import numpy as np
import pandas as pd

from ..studies.kinds import COMBINED, OPEN_CHOICES


#: The columns of :func:`open_choices_summary`, one row a cell (seeds set, choice, scheduling,
#: rig): medians over its seeds.
OPEN_COLUMNS = ("seeds", "choice", "scheduling", "rig", "n", "did_1", "did_2", "kept",
                "kept_max", "accepted_1", "accepted_2", "radius_1", "dc_learning_gain",
                "b_ratio", "scaling_1")


def open_choices_summary(study):
    """The open-choices study (``data/open_choices.csv``) cell by cell, medians over the seeds:
    ``did_1`` and ``did_2``, what each iteration's result did (its RMS error over the fresh
    measurement of the nominal it was judged against: the design's own doing, no gate of ours),
    ``kept`` and ``kept_max``, what was kept after two iterations (the nominal in force over the
    baseline, RMS and maximum: what our gate let through), ``accepted_1``, ``accepted_2`` (on how
    many seeds), ``radius_1`` (the first iteration's lifted radius on its own model),
    ``dc_learning_gain``, ``b_ratio`` (of the first iteration's models,
    :func:`ehlib.studies.jobs.mechanism_columns`) and ``scaling_1`` (its best scaling)."""
    keys = ["seeds", "choice", "scheduling", "rig"]
    rows = []
    for key, g in study.groupby(keys, sort=False):
        by = {st: t.set_index("seed") for st, t in g.groupby("stage")}
        one, two, nom = by["iteration 1"], by["iteration 2"], by["nominal"]
        rows.append(dict(zip(keys, key), n=len(nom),
                         did_1=float((one.candidate_rms_um / one.check_rms_um).median()),
                         did_2=float((two.candidate_rms_um / two.check_rms_um).median()),
                         kept=float((two.rms_error_um / nom.rms_error_um).median()),
                         kept_max=float((two.max_error_um / nom.max_error_um).median()),
                         accepted_1=int(one.accepted.astype(str).eq("True").sum()),
                         accepted_2=int(two.accepted.astype(str).eq("True").sum()),
                         radius_1=float(one.spectral_radius.median()),
                         dc_learning_gain=float(one.dc_learning_gain.median()),
                         b_ratio=float(one.b_ratio.median()),
                         scaling_1=float(one.scaling.median())))
    return pd.DataFrame(rows, columns=list(OPEN_COLUMNS))


def best_choices(summary, exclude=("as written", "no gate", *COMBINED), top=3):
    """The single choices of the screening that did most for the paper's design: ranked by the
    median, over its cells (every rig and scheduling of the ``screen`` set), of what was kept
    after two iterations (``kept``), the best choice of each setting only (two values of m are
    not combined; the combinations of :data:`~ehlib.studies.kinds.COMBINED`, screened too, are
    not single choices). Returns the choice names, best first (at most ``top``)."""
    s = summary[(summary.seeds == "screen") & ~summary.choice.isin(list(exclude))]
    if s.empty:
        raise ValueError("summary: no screened choices")
    ranked = s.groupby("choice").kept.median().sort_values(kind="stable")
    chosen, settings = [], set()
    for choice in ranked.index:
        fields = set(OPEN_CHOICES[choice])
        if fields & settings:
            continue
        chosen.append(choice)
        settings |= fields
        if len(chosen) == top:
            break
    return chosen


def choices_table(summary, value="kept", seeds="screen"):
    """One open-choices figure (``value`` of :func:`open_choices_summary`: ``kept``, ``did_1``,
    ...) as a table: one row a choice (in the study's order), one column a rig and scheduling
    (``"as-built, output"``), for the ``seeds`` set."""
    s = summary[summary.seeds == seeds]
    if s.empty:
        raise ValueError(f"seeds: no cells of the set {seeds!r}")
    out = s.pivot_table(index="choice", columns=["rig", "scheduling"], values=value, sort=False)
    out.columns = [f"{rig}, {sch}" for rig, sch in out.columns]
    out.index.name = None
    return out


def choice_effects(summary, value="did_1", seeds="screen", rigs=None):
    """How much each open choice moves what the paper's design does, from
    :func:`open_choices_summary`: for every choice, over the cells (rig and scheduling; ``rigs``
    all when None) of the ``seeds`` set where both it and ``as written`` have a ``value``, the
    median of the choice's ``value`` minus the design's as written in the same cell, and the
    cells compared (``cells``). Sorted from the largest fall (most negative) up; ``as written``
    itself left out."""
    s = summary[summary.seeds == seeds]
    if rigs is not None:
        s = s[s.rig.isin(list(rigs))]
    if s.empty:
        raise ValueError(f"seeds: no cells of the set {seeds!r}")
    base = s[s.choice == "as written"].set_index(["rig", "scheduling"])[value]
    if base.empty:
        raise ValueError("summary: no 'as written' cells to compare the choices with")
    rows = []
    for choice, g in s[s.choice != "as written"].groupby("choice", sort=False):
        diff = (g.set_index(["rig", "scheduling"])[value] - base).dropna()
        rows.append({"choice": choice, "change": float(diff.median()) if len(diff) else np.nan,
                     "cells": int(len(diff))})
    return pd.DataFrame(rows).sort_values("change", kind="stable").set_index("choice")


def screen_noise(study, seeds="screen", choice="as written"):
    """The noise of one cell's median in the open-choices study (``data/open_choices.csv``):
    over the cells (rig and scheduling) of ``choice`` in the ``seeds`` set, the median of the
    standard error of a median of the first iteration's result over the fresh nominal
    (1.2533 times the standard deviation over the cell's seeds, over the square root of their
    number; the seeds without a result left out). What a change of a cell's median smaller than
    about twice this cannot tell from the seeds' spread."""
    g = study[(study.seeds == seeds) & (study.choice == choice) & (study.stage == "iteration 1")]
    if g.empty:
        raise ValueError(f"study: no first iterations of {choice!r} in the set {seeds!r}")
    ratio = (g.candidate_rms_um / g.check_rms_um).rename("ratio")
    per_cell = pd.concat([g[["rig", "scheduling"]], ratio], axis=1).dropna().groupby(
        ["rig", "scheduling"]).ratio.agg(lambda v: 1.2533 * v.std(ddof=1) / np.sqrt(len(v))
                                         if len(v) > 1 else np.nan)
    return float(per_cell.median())


def rank_correlation(x, y):
    """Spearman's rank correlation of two equally long sequences (NaN pairs dropped) and the
    pairs used: ``(rho, n)``. Ties share their mean rank."""
    d = pd.DataFrame({"x": np.asarray(x, float), "y": np.asarray(y, float)}).dropna()
    if len(d) < 3:
        raise ValueError(f"x, y: fewer than three pairs with both values ({len(d)})")
    return float(np.corrcoef(d.x.rank(), d.y.rank())[0, 1]), int(len(d))


#: The loops of the mechanism study as the mechanism table names them.
MECHANISM_LOOP_WORDS = {"scheduled": "eq. (15) scheduled", "averaged": "averaged over the period",
                        "no Q": "scheduled, without Q"}


def mechanism_summary(study):
    """The mechanism study (``data/mechanism.csv``) as medians over its seeds, one row per rig,
    degree m of B, scheduling and loop: ``dc_learning_gain``, ``b_ratio``, ``radius``,
    ``fixed_point_share`` (the fixed point's RMS error over the perturbed reference's on the
    exact model) and ``fixed_point_um``; ``seeds`` counted."""
    keys = ["rig", "m", "scheduling", "loop"]
    g = study.groupby(keys, sort=False)
    out = g[["dc_learning_gain", "b_ratio", "radius", "fixed_point_share",
             "fixed_point_um"]].median()
    out["seeds"] = g.seed.nunique()
    return out.reset_index()


def mechanism_table(study, m=18):
    """The mechanism study (``data/mechanism.csv``) for the degree ``m`` of B, one row per rig
    and scheduling, medians over the seeds (:func:`mechanism_summary`): the exact model's DC
    learning gain and b ratio (``dc_learning_gain``, ``b_ratio``, of the point-by-point model
    the scheduled loop is designed on), and for each loop of :data:`MECHANISM_LOOP_WORDS` its
    fixed point's RMS error over the perturbed reference's (``share, <loop>``) and its lifted
    radius (``radius, <loop>``)."""
    s = mechanism_summary(study)
    s = s[s.m == m]
    if s.empty:
        raise ValueError(f"m: no mechanism rows with m = {m}")
    rows = []
    for (rig, scheduling), g in s.groupby(["rig", "scheduling"], sort=False):
        g = g.set_index("loop")
        row = {"rig": rig, "scheduling": scheduling,
               "dc_learning_gain": float(g.loc["scheduled", "dc_learning_gain"]),
               "b_ratio": float(g.loc["scheduled", "b_ratio"]),
               "seeds": int(g.seeds.min())}
        for loop in MECHANISM_LOOP_WORDS:
            row[f"share, {loop}"] = float(g.loc[loop, "fixed_point_share"])
            row[f"radius, {loop}"] = float(g.loc[loop, "radius"])
        rows.append(row)
    return pd.DataFrame(rows)
