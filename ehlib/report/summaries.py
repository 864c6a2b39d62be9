"""The committed studies read and summarised as the chapters show them.

* :func:`read` -- a study's committed table (``data/<name>.csv``);
* over seeds -- :func:`stage_summary` (Table 1 over seeds), :func:`remeasured` (the same input
  measured twice), :func:`table1_side_by_side` (Table 1 of several reproductions beside the
  paper's) and :func:`verdict_said` (an iteration's verdict as Table 1 says it);
* the map of the paper's fixed-order design -- :func:`map_summary`, :func:`map_effects`;
* the learning band -- :func:`band_per_seed`, :func:`band_summary`;
* Table 1 under other BLAS kernels -- :func:`fp_spread_summary`;
* the paper's diagnosis -- :func:`diagnosis_summary`, :func:`ladder_parts`, :func:`ladder_said`;
  the valid radii of Figure 3 -- :func:`valid_radii`;
* the open choices and the mechanism -- :mod:`ehlib.report.open_choices`; what a design did and what
  was kept, and the answer -- :mod:`ehlib.report.answer`;
* a rounding perturbation's reach -- :func:`rounding_reach`.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from ..core.evaluation import EDGE
from ..files import csv_tables
from ..studies.kinds import ITERATIONS
from . import ledger, paper
from .ledger import median_interval
from .prose import count, ratio_words, stability_said
from .tables import DASH, stage_label


def read(name):
    """A study's committed table, ``data/<name>.csv`` (``"seed_study"``, ``"baseline_study"``,
    ``"variant_study"``, ...), as the chapters read it: an empty cell is NaN, nothing else is.
    The folder is :data:`ehlib.files.csv_tables.DATA_DIR` as it is when called."""
    path = csv_tables.DATA_DIR / f"{name}.csv"
    if not path.is_file():
        raise ValueError(f"name: no study {name!r} ({path} is missing)")
    return csv_tables.read_frame(path)


def remeasured(study):
    """Two measurements of the same input, seed by seed: where an iteration's result was
    accepted, Table 1's measurement of it (``reported_*``, over the design's report cycles) and
    the next iteration's fresh measurement of the same input, now the nominal (``again_*``).
    One row per (design, seed) that has both, µm."""
    rows = []
    for (design, seed), g in study.groupby(["design", "seed"], sort=False):
        g = g.set_index("stage")
        for k in range(1, ITERATIONS):
            now, nxt = g.loc[f"iteration {k}"], g.loc[f"iteration {k + 1}"]
            if str(now.accepted) == "True":
                rows.append({"design": design, "seed": seed, "iteration": k,
                             "reported_rms_um": now.rms_error_um, "again_rms_um": nxt.check_rms_um,
                             "reported_max_um": now.max_error_um,
                             "again_max_um": nxt.check_max_um})
    return pd.DataFrame(rows)


def map_effects(summary):
    """How much each axis of the map moves it: for each of order, revolutions, excitation and
    scheduling, the range (largest minus smallest) over the axis's levels of the median over
    the other cells of the error share after two iterations (``rms_ratio``)."""
    axes = ("order", "revolutions", "excitation_um", "scheduling", "noise")
    return {a: float(summary.groupby(a).rms_ratio.median().max()
                     - summary.groupby(a).rms_ratio.median().min()) for a in axes}


def map_summary(table):
    """One row per cell: the median over seeds of the error after two iterations as a share of
    the nominal (``rms_ratio``, ``max_ratio``) and the share of the iterations' results that were
    accepted (``accepted``), from :func:`order_map`'s rows."""
    keys = ["noise", "scheduling", "order", "revolutions", "excitation_um"]
    wide = table.pivot_table(index=keys + ["seed"], columns="stage",
                             values=["rms_error_um", "max_error_um"])
    last = f"iteration {ITERATIONS}"
    ratios = pd.DataFrame({
        "rms_ratio": wide[("rms_error_um", last)] / wide[("rms_error_um", "nominal")],
        "max_ratio": wide[("max_error_um", last)] / wide[("max_error_um", "nominal")]})
    out = ratios.groupby(level=keys, sort=False).median()
    results = table[table.stage != "nominal"]
    out["accepted"] = results.groupby(keys, sort=False)["accepted"].apply(
        lambda a: float(np.mean([v in (True, "True") for v in a])))
    return out.reset_index()


def band_per_seed(table):
    """One row per (band, seed) of :func:`band_study`'s rows: the error after two iterations as
    a share of the nominal (``rms_ratio``, ``max_ratio``), whether the first iteration's result
    was accepted (``improved``), and the final input's spectrum, peak and spool travel (the
    ``input_*`` and ``spool_peak`` columns of :func:`band_job`, of the last stage)."""
    last = f"iteration {ITERATIONS}"
    spectral = [c for c in table.columns if c.startswith("input_") or c == "spool_peak"]
    rows = []
    for (band, seed), group in table.groupby(["band", "seed"], sort=False):
        stage = group.groupby("stage")[["rms_error_um", "max_error_um"] + spectral].mean()
        first = group[group.stage == "iteration 1"]["accepted"]
        row = {"band": band, "seed": seed,
               "rms_ratio": float(stage.loc[last, "rms_error_um"]
                                  / stage.loc["nominal", "rms_error_um"]),
               "max_ratio": float(stage.loc[last, "max_error_um"]
                                  / stage.loc["nominal", "max_error_um"]),
               "improved": bool(any(v in (True, "True") for v in first))}
        row.update({c: float(stage.loc[last, c]) for c in spectral})
        rows.append(row)
    return pd.DataFrame(rows)


#: The spread over seeds that :func:`band_summary` gives beside each median: these quantiles.
SPREAD = (0.25, 0.75)


def band_summary(table):
    """One row per band: the median over seeds of the error after two iterations as a share of
    the nominal (``rms_ratio``, ``max_ratio``), the seeds whose first iteration was accepted
    (``improved``, of ``seeds``), and the medians of the final input's spectrum, peak and spool
    travel (:func:`band_per_seed`); beside each median its spread over the seeds, the quartiles
    of :data:`SPREAD` (columns ``<name>_q25`` and ``<name>_q75``)."""
    per_seed = band_per_seed(table)
    values = [c for c in per_seed.columns if c not in ("band", "seed", "improved")]
    out = []
    for band, group in per_seed.groupby("band", sort=False):
        median = {c: float(group[c].median()) for c in values}
        row = {"band": band, "rms_ratio": median.pop("rms_ratio"),
               "max_ratio": median.pop("max_ratio"), "improved": int(group["improved"].sum()),
               "seeds": int(group.shape[0]), **median}
        for q in SPREAD:
            row.update({f"{c}_q{100 * q:.0f}": float(group[c].quantile(q)) for c in values})
        out.append(row)
    return pd.DataFrame(out)


def fp_spread_summary(spread):
    """How far the kernel sets moved Table 1 (``data/fp_spread.csv``), as the reproduction notes
    state it: the seeds and the kernel sets, the largest spread (largest minus smallest value
    over the kernel sets) of the baseline's figures and of the iterations' maximum and RMS
    errors (µm), and in words how many verdicts and chosen structures differed."""
    numbers = ["max_error_um", "rms_error_um", "candidate_max_um", "candidate_rms_um"]
    by_cell = spread.groupby(["design", "stage", "seed"])
    width = (by_cell[numbers].max() - by_cell[numbers].min()).groupby(["design", "stage"]).max()
    iterations = width.drop(index="nominal", level="stage")
    results = spread[spread.stage != "nominal"]
    cells = results.groupby(["design", "stage", "seed"])
    structure = (results.order.astype(str) + results.scheduling.fillna("").astype(str))
    flips = int(cells.verdict.nunique().gt(1).sum())
    moved = int(structure.groupby([results.design, results.stage, results.seed]).nunique()
                .gt(1).sum())
    chose = results[results.design == "modified-structure"].groupby(["stage", "seed"]).ngroups
    return {"fp_seeds": f"{spread.seed.min()}-{spread.seed.max()}",
            "fp_core_count": int(spread.core_type.nunique()),
            "fp_core_types": ", ".join(dict.fromkeys(spread.core_type)),
            "fp_nominal_spread": float(width.xs("nominal", level="stage")[numbers[:2]].max().max()),
            "fp_max_spread": float(iterations[["max_error_um", "candidate_max_um"]].max().max()),
            "fp_rms_spread": float(iterations[["rms_error_um", "candidate_rms_um"]].max().max()),
            "fp_flips": count(flips, cells.ngroups, "verdicts"),
            "fp_structures": count(moved, max(chose, 1), "choices")}


def verdict_said(verdict, accepted):
    """An iteration's verdict as Table 1 says it: "accepted", "not accepted", or, within the
    noise of its threshold, which way it fell with that said: "not accepted, within the noise".

    >>> from ehlib.report.summaries import verdict_said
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


def stage_summary(stats, groups=("design",)):
    """Table 1 over seeds, one row per group and stage: the median and range (min-max) of the
    maximum and RMS error, the median non-repeatable RMS, and how many results were accepted.

    ``stats`` has the columns of :meth:`Reproduction.table1` and the ``groups`` columns (from
    :func:`reproduce_many`); rows are labelled "group, ..., stage" (µm, as text where a range).
    """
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


#: The columns of ``data/paper_diagnosis.csv`` (:func:`diagnosis_summary`).
DIAGNOSIS_COLUMNS = ("rung", "scheduling", "rig", "seeds", "it1_ratio_median", "it1_ci_low",
                     "it1_ci_high", "it1_accepted", "it2_ratio_median", "it2_ci_low",
                     "it2_ci_high", "it2_accepted", "two_ratio_median", "radius_1_median",
                     "radius_2_median", "radius_exact_1_median", "radius_exact_2_median",
                     "cond_median", "se_b_rel_median")

#: The rungs designed on the rig's exact linearisation: no least squares of eq. (13) behind them,
#: so no condition number or standard error of B (the summary leaves them empty).
EXACT_RUNGS = ("exact", "exact-averaged", "exact-no-q")


def diagnosis_summary(study):
    """The diagnosis ladder (``data/diagnosis_study.csv``) summarised, one row per rung,
    scheduling convention and rig (:data:`DIAGNOSIS_COLUMNS`), each over its seeds:

    * ``it1_ratio`` and ``it2_ratio``: the RMS error of the iteration's own result on the rig
      (``candidate_rms_um``) over the baseline's (the paper: 50/95 = 0.53 after the first,
      22/95 = 0.23 after the second); a result that did not run counts as infinitely bad. The
      median and its distribution-free 95% interval (:func:`ehlib.report.ledger.median_interval`);
      ``itK_accepted`` how many were accepted (beyond the noise, on the rig);
    * ``two_ratio_median``: the error of the nominal in force after two iterations over the
      baseline's (a result not accepted leaves the previous one in force);
    * ``radius_K_median``: the K-th iteration's lifted spectral radius of the design's loop on
      its own model (eq. 16), quoted beside that iteration's result; ``radius_exact_K_median`` the
      same loop on the rig's exact model about the nominal (``radius_exact``); infinite where
      none was designed;
    * ``cond_median``: the median over the points of the condition number of the first
      iteration's least squares (eq. 13), ``se_b_rel_median`` the standard error of B relative
      to B, both medians over the seeds; empty on the rungs of :data:`EXACT_RUNGS`, which fit
      nothing.
    """
    rows = []
    for (rung, scheduling, rig), g in study.groupby(["rung", "scheduling", "rig"], sort=False):
        by = {stage: t.set_index("seed") for stage, t in g.groupby("stage")}
        base = by["nominal"]["rms_error_um"]
        row = {"rung": rung, "scheduling": scheduling, "rig": rig, "seeds": int(base.size)}
        for k in (1, 2):
            it = by[f"iteration {k}"]
            q = (it["candidate_rms_um"] / base).fillna(np.inf)
            low, high, _ = median_interval(q.to_numpy())
            row.update({f"it{k}_ratio_median": float(np.median(q)), f"it{k}_ci_low": low,
                        f"it{k}_ci_high": high,
                        f"it{k}_accepted": int(it["accepted"].astype(str).eq("True").sum())})
        row["two_ratio_median"] = float(np.median(by["iteration 2"]["rms_error_um"] / base))
        for k in (1, 2):
            it = by[f"iteration {k}"]
            for name, column in (("radius", "spectral_radius"), ("radius_exact", "radius_exact")):
                row[f"{name}_{k}_median"] = float(np.median(it[column].fillna(np.inf)))
        first = by["iteration 1"]
        fitted = rung not in EXACT_RUNGS
        row["cond_median"] = float(first["cond_median"].median()) if fitted else np.nan
        row["se_b_rel_median"] = float(first["se_b_rel_median"].median()) if fitted else np.nan
        rows.append(row)
    return pd.DataFrame(rows, columns=list(DIAGNOSIS_COLUMNS))


def valid_radii(study, design):
    """The valid radii R1, R2 of the paper's Figure 3, estimated from the scaling study of
    Figure 9, one row per iteration of ``design`` in ``study`` (a seed study's rows), over its
    seeds: the size (RMS over the period, µm) of the largest scaled perturbed reference
    s (r - x_nom) whose result on the rig still tracks the full reference better than the
    nominal it perturbs (its full-reference RMS below the nominal's measured afresh,
    ``check_rms_um``): ``radius_median`` and the seeds' range ``radius_low``, ``radius_high``
    (0 where no scaling helped), the same for the best scaling's perturbation (``best_*``), and
    the size of the whole gap r - x_nom (``gap_median``). Rows where no scaling ran count 0."""
    g = study[(study.design == design) & (study.stage != "nominal")]
    if g.empty:
        raise ValueError(f"study: no iteration rows of {design!r}")
    cols = sorted((int(c[5:-3]), c) for c in g.columns if c.startswith("rms_s") and c.endswith("_um"))
    if not cols:
        raise ValueError("study: no rms_sNN_um columns (each scaling's RMS)")
    rows = []
    for stage, t in g.groupby("stage", sort=True):
        rms = t[[c for _, c in cols]].to_numpy(float)
        s = np.array([p for p, _ in cols]) / 100
        helped = rms < t.check_rms_um.to_numpy(float)[:, None]       # NaN compares False
        largest = np.where(helped, s[None, :], 0.0).max(axis=1)
        filled = np.where(np.isnan(rms), np.inf, rms)
        best = np.where(np.isfinite(filled.min(axis=1)), s[filled.argmin(axis=1)], 0.0)
        gap = t.gap_rms_um.to_numpy(float)
        radius, best_size = largest * gap, best * gap
        rows.append({"stage": stage, "seeds": len(t), "gap_median": float(np.nanmedian(gap)),
                     "radius_median": float(np.nanmedian(radius)),
                     "radius_low": float(np.nanmin(radius)), "radius_high": float(np.nanmax(radius)),
                     "best_median": float(np.nanmedian(best_size)),
                     "best_low": float(np.nanmin(best_size)),
                     "best_high": float(np.nanmax(best_size)),
                     "largest_scaling_median": float(np.median(largest))})
    return pd.DataFrame(rows).set_index("stage")


def baseline_against_paper(study):
    """A baseline study's rows (``variant, seed, amplitude_mm, max_error_um, rms_error_um``, one
    rig) against the paper's six baseline numbers: one row per figure and profile ("max, 9.6
    mm", ...), the median over the seeds (``ours, median (µm)``), the seeds' range (``ours,
    lowest``, ``ours, highest``), the paper's number and the difference of the median in per
    cent."""
    if study.variant.nunique() != 1:
        raise ValueError(f"study: expected the rows of one rig, got {sorted(set(study.variant))}")
    rows = {}
    for figure, column, name in (("max", "max_error_um", "max_error"),
                                 ("RMS", "rms_error_um", "rms_error")):
        for a, g in study.groupby("amplitude_mm"):
            ours = float(g[column].median())
            theirs = paper.value(name, f"nominal {a:.1f} mm")
            rows[f"{figure}, {a:.1f} mm"] = {"ours, median (µm)": ours,
                                             "ours, lowest": float(g[column].min()),
                                             "ours, highest": float(g[column].max()),
                                             "the paper (µm)": theirs,
                                             "difference (%)": 100 * (ours / theirs - 1)}
    return pd.DataFrame(rows).T


#: The diagnosis ladder's rungs as the prose names them, in the ladder's order: the two
#: variants of the method on the exact model, the exact model, then down to the paper's design as
#: written.
RUNG_WORDS = {"exact-averaged": "the exact model averaged over the period",
              "exact-no-q": "the exact model without Q", "exact": "the exact model",
              "noise-free-400": "noise-free from 400 revolutions",
              "noise-free-100": "noise-free from 100", "as-written": "as written"}
#: How far above 1 a lifted radius is before the ladder's words call the loop unstable (the rule
#: of :func:`ehlib.report.prose.stability_said`).
UNSTABLE_MARGIN = 0.02
#: The ladder proper, from the exact model down to the design as written (only the model changes).
LADDER = ("exact", "noise-free-400", "noise-free-100", "as-written")


def _improves(row, k):
    """Whether the k-th iteration's result beat the baseline on the rung ``row``: the interval
    of its median ratio wholly below 1."""
    return bool(row[f"it{k}_ci_high"] < 1)


def ladder_parts(summary):
    """What the diagnosis ladder (:func:`diagnosis_summary`) says, in words from its numbers:
    one ``(rig, steps, where)`` a rig. ``steps``: the median first-iteration ratio (result over
    the baseline's RMS error) on each rung of :data:`LADDER` under both scheduling conventions;
    ``where``: where the improvement is lost (the first rung of the ladder, from the exact model
    down, on which neither convention's interval lies below 1) and, where not even the exact
    model improves it, what the two variants on the exact model do (period-averaged, without
    Q) by the same interval rule, with the loops that are not stable on their own model named
    (:func:`ehlib.report.prose.stability_said`)."""
    missing = [r for r in RUNG_WORDS if r not in set(summary.rung)]
    if missing:
        raise ValueError(f"summary: expected the rungs {', '.join(RUNG_WORDS)}; missing "
                         f"{', '.join(missing)}")
    schedulings = list(dict.fromkeys(summary.scheduling))
    paper_first = ledger.CLAIMS["iteration-1-improves"].paper

    def pair(g, r):
        return " and ".join(ratio_words(g.loc[(r, sch), "it1_ratio_median"])
                            for sch in schedulings)

    def verdict(g, r):
        good = [sch for sch in schedulings if _improves(g.loc[(r, sch)], 1)]
        if len(good) == len(schedulings):
            return "improves it under both"
        if good:
            return f"improves it {good[0]}-scheduled only"
        return "does not improve it"

    parts = []
    for rig in dict.fromkeys(summary.rig):
        g = summary[summary.rig == rig].set_index(["rung", "scheduling"])
        steps = "; ".join(f"{RUNG_WORDS[r]} {pair(g, r)}" for r in LADDER)
        good = [any(_improves(g.loc[(r, sch)], 1) for sch in schedulings) for r in LADDER]
        if all(good):
            where = "Every rung improves it."
        elif good[0]:
            where = f"The improvement is lost at {RUNG_WORDS[LADDER[good.index(False)]]}."
        else:
            unstable = []
            for r in ("exact-averaged", "exact-no-q"):
                radii = {sch: g.loc[(r, sch), "radius_1_median"] for sch in schedulings}
                over = [sch for sch in schedulings if radii[sch] > 1 + UNSTABLE_MARGIN]
                word = RUNG_WORDS[r].removeprefix('the exact model ')
                if len(over) == len(schedulings) and len(set(radii.values())) == 1:
                    # one loop under both readings (the averaged model has no scheduling)
                    unstable.append(f"{word} is " + stability_said(radii[over[0]], "its model"))
                    continue
                unstable += [f"{word} {sch}-scheduled is "
                             + stability_said(radii[sch], "its model") for sch in over]
            where = (f"Not even the exact model improves it, so identification is not what "
                     f"fails. On the same exact model, eq. (15) averaged over the period "
                     f"{verdict(g, 'exact-averaged')} ({pair(g, 'exact-averaged')}), and "
                     f"without Q it {verdict(g, 'exact-no-q')} ({pair(g, 'exact-no-q')})."
                     + (f" Of those loops, {'; '.join(unstable)}." if unstable else ""))
        parts.append((rig, steps, where))
    return parts


def ladder_said(summary):
    """:func:`ladder_parts` as a paragraph: what the ratios are, then one sentence a rig."""
    schedulings = list(dict.fromkeys(summary.scheduling))
    paper_first = ledger.CLAIMS["iteration-1-improves"].paper
    return (f"The first iteration's result over the baseline's RMS error, the median over the "
            f"seeds, {' and '.join(s + '-scheduled' for s in schedulings)} (the paper: "
            f"{paper_first:.2f}; no result: on most seeds the design gave no result on the rig). "
            + " ".join(f"{rig[0].upper()}{rig[1:]}: {steps}. {where}"
                       for rig, steps, where in ladder_parts(summary)))


#: The choices a run makes, as the study rows record them (the columns that say what was
#: chosen), with the figure of their margin.
CHOICES = {"acceptance": (("accepted",), "slack_se"), "scaling": (("scaling",), None),
           "structure": (("order", "window", "scheduling"), None), "delay": (("delay",), None)}


def rounding_reach(study, perturbed, keys=("design", "seed", "stage")):
    """How many of the choices a study's runs made a last bit of rounding moves: the rows of
    ``study`` and of the same study run under the rounding perturbation (``perturbed``), joined
    on ``keys``; one row a kind of choice (:data:`CHOICES`: the acceptance, the scaling, the
    structure and the delay, of every iteration), with ``made`` (choices compared), ``moved``
    (how many the perturbation made otherwise) and, for the acceptance, how many of the moved
    were within :data:`~ehlib.core.evaluation.EDGE` standard errors of the other outcome in
    either run (``near``: "within the noise", the book never quotes them as findings). Also the
    median and 90th percentile over the iterations of the relative change of the RMS error in
    force (``rms_moved_median``, ``rms_moved_p90``, on the ``acceptance`` row)."""
    joined = study.merge(perturbed, on=list(keys), suffixes=("", "_perturbed"))
    it = joined[joined.stage != "nominal"]
    if it.empty:
        raise ValueError("perturbed: no iteration rows in common with the study")
    rows = []
    for kind, (columns, margin) in CHOICES.items():
        ran = it[columns[0]].notna() & it[f"{columns[0]}_perturbed"].notna()
        moved = ran & np.any([it[c].fillna("").astype(str) != it[f"{c}_perturbed"].fillna(
            "").astype(str) for c in columns], axis=0)
        row = {"choice": kind, "made": int(ran.sum()), "moved": int(moved.sum())}
        if margin is not None:
            near = (it[margin] < EDGE) | (it[f"{margin}_perturbed"] < EDGE)
            row["near"] = int((moved & near).sum())
            change = (it.rms_error_um_perturbed / it.rms_error_um - 1).abs()
            row.update(rms_moved_median=float(change.median()),
                       rms_moved_p90=float(change.quantile(0.9)))
        rows.append(row)
    return pd.DataFrame(rows).set_index("choice")


