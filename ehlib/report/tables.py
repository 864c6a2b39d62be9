"""Tables as a reader meets them: numbers rounded to what they mean, a dash where there is none.

The chapters display these DataFrames (rendered as HTML tables in the book, as text in a
terminal); nbval compares their text, so what a reader sees is what the code computed.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from ..core import harmonics
from ..core.evaluation import EDGE
from ..core.repetitive import learning_gain
from ..files import csv_tables
from . import ledger
from .ledger import CLAIMS, CRITERIA_FILE

DASH = "–"


def _text(value, decimals):
    if isinstance(value, (bool, np.bool_)):
        return "yes" if value else "no"
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return DASH
    if isinstance(value, (int, float)) or hasattr(value, "dtype"):
        number = float(value)
        if math.isnan(number):
            return DASH
        if math.isinf(number):                 # a run that gave no result
            return "no result" if number > 0 else "-inf"
        if abs(number) >= 1e6:                 # an unstable loop's radius, a condition number
            return f"{number:.2g}"
        return f"{number:.{decimals}f}" if decimals else f"{round(number):d}"
    return str(value)


def formatted(frame, decimals=0):
    """A copy of ``frame`` with every cell as text: numbers rounded to ``decimals`` (an int, or
    a dict column -> int, default 0 for columns not named), NaN as a dash, booleans as yes/no.

    The index keeps its labels but loses its name, so the table has a single header row.
    """
    if not isinstance(frame, pd.DataFrame):
        raise ValueError("frame: expected a pandas DataFrame")
    out = pd.DataFrame(index=frame.index.copy())
    for column in frame.columns:
        d = decimals.get(column, 0) if isinstance(decimals, dict) else int(decimals)
        out[column] = [_text(v, d) for v in frame[column]]
    out.index.name = None
    out.columns.name = None
    return out


#: Significant digits a glued float keeps: more than any precision the prose shows, fewer than
#: the last digits that differ from one CPU's rounding to another's.
GLUE_DIGITS = 6


def glue_numbers(values, decimals=0):
    """Glue each ``name: number`` of ``values`` for the chapter's prose and print them.

    The prose shows them by myst-nb's ``glue:text`` role with a format (``name:.Nf``); a
    float is glued with :data:`GLUE_DIGITS` significant digits, not its full binary precision, so
    that the record holds the number a reader sees rather than the rounding of one machine. The
    printed lines are rounded to ``decimals`` (an int, or a dict name -> int).
    ``tests/book_reproduces.py`` compares the glued values of a fresh execution at the precision
    the prose shows them. Needs myst-nb (the book's environment).
    """
    from myst_nb import glue

    for name, value in values.items():
        d = decimals.get(name, 0) if isinstance(decimals, dict) else int(decimals)
        if hasattr(value, "item"):                 # numpy scalar -> Python (plain-text repr)
            value = value.item()
        if isinstance(value, float) and math.isfinite(value):
            value = float(f"{value:.{GLUE_DIGITS}g}")
        glue(name, value, display=False)
        print(f"{name} = {_text(value, d)}")


#: The statistics :func:`glue_from` takes of a study's column over the rows it selects.
STATISTICS = {"median": np.median, "min": np.min, "max": np.max, "mean": np.mean,
              "count": len, "sum": np.sum, "only": None}
#: The suffix of the glued record that says where a number came from.
SOURCE = "__from"


def sourced(study, query, column, statistic="median", scale=1.0):
    """``statistic`` of ``column`` over the rows of the committed study ``data/<study>.csv``
    that ``query`` selects (:meth:`pandas.DataFrame.query`; "" selects every row), times
    ``scale``: the number :func:`glue_from` glues and ``tests/test_glue_sources.py`` re-reads.
    ``"only"`` is the one value of a single selected row (an error unless exactly one)."""
    if statistic not in STATISTICS:
        raise ValueError(f"statistic: expected one of {', '.join(STATISTICS)}, got {statistic!r}")
    path = csv_tables.DATA_DIR / f"{study}.csv"
    if not path.is_file():
        raise ValueError(f"study: no study {study!r} ({path} is missing)")
    table = csv_tables.read_frame(path)
    rows = table.query(query) if query else table
    if column not in rows.columns:
        raise ValueError(f"column: {study} has no column {column!r}")
    values = rows[column].dropna().to_numpy(float) if statistic != "count" else rows[column]
    if statistic == "only":
        if len(values) != 1:
            raise ValueError(f"query: {query!r} selects {len(values)} values of {column!r} in "
                             f"{study}, not one")
        return float(values[0]) * scale
    if not len(values) and statistic != "count":
        raise ValueError(f"query: {query!r} selects no value of {column!r} in {study}")
    return float(STATISTICS[statistic](values)) * scale


def glue_from(name, study, query, column, statistic="median", scale=1.0, decimals=0):
    """Glue the number :func:`sourced` gives, and beside it, as ``<name>__from``, where it came
    from (``study | query | column | statistic | scale``): issue 40's check that a sentence
    states of a number the iteration, rung and rig its data have (``tests/test_glue_sources.py``
    re-reads every such number from its source, and a name that says ``it1``, a rung or a rig
    must have a query that says so too). Returns the number."""
    value = sourced(study, query, column, statistic, scale)
    glue_numbers({name: value}, decimals={name: decimals})
    glue_numbers({name + SOURCE: f"{study} | {query} | {column} | {statistic} | {scale!r}"})
    return value


def decision_sentence(iteration):
    """An iteration's verdict as the prose states it, from its :class:`ehlib.core.evaluation.Decision`.

    "was accepted: ..." or "was not accepted (reason)"; a decision within the noise of its
    threshold (:attr:`~ehlib.core.evaluation.Decision.near_threshold`) is said to be so, with how it
    fell, so that no sentence presents such a verdict as a finding.
    """
    d = iteration.decision
    if d is None:
        raise ValueError("iteration: it has no decision (it was not evaluated)")
    if not math.isfinite(d.rms_change):
        return f"was not accepted ({d.reason})"
    # the figure that decided: the maximum when it alone is beyond its margin
    by_max = (d.reason.startswith("maximum") or (d.reason == "worse beyond the noise"
                                                 and d.rms_change <= d.margin))
    figure, delta, margin = (("maximum", d.max_change, d.max_margin) if by_max else
                             ("RMS", d.rms_change, d.margin))
    change = (f"{figure} error {1e6 * abs(delta):.1f} µm {'lower' if delta < 0 else 'higher'} "
              f"than the fresh measurement of the input in force, against a noise margin of "
              f"{1e6 * margin:.1f} µm")
    if d.near_threshold:
        return (f"fell within the noise of a threshold ({change}): it was "
                f"{'accepted' if d.accepted else 'not accepted'} ({d.reason}), less than "
                f"{EDGE:g} standard error{'' if EDGE == 1 else 's'} from \"{d.nearest}\", so which way it fell is not a finding "
                f"(chapter 8 gives the statistics over seeds)")
    if d.accepted:
        return f"was accepted ({change})"
    return f"was not accepted ({d.reason}: {change})"


# --------------------------------------------------------------------------------------------
# The chapters' tables, each behind one call

def drop_constant(frame):
    """``(frame without its constant columns, {column: the value it held})``: a column whose
    every cell is the same says one thing, which the prose says once instead."""
    if not isinstance(frame, pd.DataFrame):
        raise ValueError("frame: expected a pandas DataFrame")
    constant = {c: frame[c].iloc[0] for c in frame.columns
                if len(frame) > 1 and frame[c].astype(str).nunique() == 1}
    return frame.drop(columns=list(constant)), constant


def scaled_runs(iteration):
    """The repetitive design's runs on the rig, one row a scaling s of the perturbed reference
    (Figure 9's numbers), in µm: the perturbed RMS error on the rig and on the model, the
    full-reference maximum and RMS error on the rig (the online loop running, its last
    revolutions) and the feedforward's peak."""
    rows = {f"s = {100 * r.scaling:.0f}%": {
        "perturbed RMS, rig (µm)": r.perturbed_metrics["rms"] * 1e6,
        "perturbed RMS, model (µm)": r.simulated_metrics["rms"] * 1e6,
        "full-reference max, rig (µm)": r.full_metrics["max"] * 1e6,
        "full-reference RMS, rig (µm)": r.full_metrics["rms"] * 1e6,
        "feedforward peak (µm)": float(abs(r.feedforward).max()) * 1e6}
        for r in iteration.runs}
    return formatted(pd.DataFrame(rows).T)


STRUCTURE_COLUMNS = {"criterion_um": "criterion (µm)",
                     "held_out_prediction_um": "prediction, validation run (µm)",
                     "feedforward_converged": "feedforward converged",
                     "diverged": "validation models diverged", "chosen": "chosen"}


def structure_table(iteration):
    """Every candidate structure of a design that chose its structure from data
    (:meth:`ehlib.experiments.iteration.Iteration.structure_table`): its criterion and its model's held-out
    prediction error, one row per (order, window, scheduling); columns that are the same for
    every candidate are left out (:func:`drop_constant`) and returned beside the table."""
    table = iteration.structure_table().rename(columns=STRUCTURE_COLUMNS)
    table = table.set_index(["order", "window", "scheduling"])
    table, constant = drop_constant(table)
    return formatted(table, decimals={"criterion (µm)": 1,
                                      "prediction, validation run (µm)": 2}), constant


def decimals_apart(values, threshold, fewest=2, most=6):
    """The fewest decimals (from ``fewest`` to ``most``) at which none of ``values`` that differs
    from ``threshold`` is shown as the threshold: a spectral radius of 0.99994 against 1 is
    shown as 0.99994, not as 1.00.

    >>> from ehlib.report.tables import decimals_apart
    >>> decimals_apart((0.97, 0.95), 1.0), decimals_apart((0.99994, 0.9999), 1.0)
    (2, 4)
    """
    for d in range(fewest, most + 1):
        if all(not np.isfinite(v) or v == threshold or round(v, d) != round(threshold, d)
               for v in map(float, values)):
            return d
    return most


def ledger_rows(claims, claim_ids=None, designs=None, rigs=("as-built",), labels=None,
                changes=("",)):
    """Rows of the claims ledger (:func:`ehlib.report.ledger.read`) as a reader meets them: the claim,
    the design (``labels`` maps a design to its name in the chapter), the seeds that count for
    the claim, the median of the per-seed quantity and its exact interval, the range over the
    seeds, the paper's value of the same quantity and the two verdicts. ``changes``: the open
    choices whose rows are shown ("" the design as named; None every one, in a column).
    Returns ``(table, constant)`` as :func:`drop_constant` does: what every row shares is for
    the prose to say once."""
    t = claims
    if changes is not None:
        t = t[t.change.fillna("").isin(list(changes))]
    if claim_ids is not None:
        t = t[t.claim.isin(list(claim_ids))]
    if designs is not None:
        t = t[t.design.isin(list(designs))]
    if rigs is not None:
        t = t[t.rig.isin(list(rigs))]
    if t.empty:
        raise ValueError("claims: no ledger row for these claims, designs and rigs")
    labels = labels or {}
    d = [decimals_apart((m, a, b), CLAIMS[c].threshold)
         for c, m, a, b in zip(t.claim, t["median"], t.ci_low, t.ci_high)]
    out = pd.DataFrame({
        "claim": t.claim,
        "design": [labels.get(d, d) for d in t.design],
        **({"rig": t.rig} if rigs is None or len(rigs) > 1 else {}),
        **({"open choice": t.change.fillna("").replace("", "as written")}
           if changes is None or len(changes) > 1 else {}),
        "counts on": [f"{h}/{n}" for h, n in zip(t.holds, t.seeds)],
        "median": [_text(v, k) for v, k in zip(t["median"], d)],
        "interval": [f"{_text(a, k)} to {_text(b, k)}" for a, b, k in zip(t.ci_low, t.ci_high, d)],
        "seeds' range": [f"{_text(a, k)} to {_text(b, k)}"
                         for a, b, k in zip(t.seed_min, t.seed_max, d)],
        "paper": [_text(v, 2) for v in t.paper],
        "direction": t.direction, "size": t["size"]})
    out.index = range(1, len(out) + 1)
    return drop_constant(out) if len(out) > 1 else (out, {})


def constants_sentence(constant):
    """:func:`constants_said` as a sentence for after a table, "What every row shares: ..."; ""
    when the rows share nothing (the prose then says nothing)."""
    said = constants_said(constant)
    return "" if said == "none" else f"What every row shares: {said}."


def constants_said(constant):
    """What :func:`drop_constant` took out of a table, as the prose says it once:
    ``"feedforward converged: yes; validation models diverged: 1"`` ("none" if nothing)."""
    return "; ".join(f"{name}: {_text(value, 0)}" for name, value in constant.items()) or "none"


#: Table 1's rows as the paper names them (its first row is the time-invariant baseline, which
#: the paper calls the "nominal response").
STAGE_LABELS = {"nominal": "baseline (the paper's nominal response)",
                "iteration 1": "after the 1st iteration", "iteration 2": "after the 2nd iteration"}


def table1_over_seeds(study, labels):
    """Table 1 as medians over the seeds of the seed study (``data/seed_study.csv``): one row a
    stage, one column per design of ``labels`` (design -> column name), each cell the median
    maximum / median RMS error (µm) of the nominal in force after the stage, and for an
    iteration how many of the seeds' results were accepted."""
    rows = {}
    for stage, label in STAGE_LABELS.items():
        row = {}
        for design, name in labels.items():
            g = study[(study.design == design) & (study.stage == stage)]
            if g.empty:
                raise ValueError(f"study: no rows of {design!r} at {stage!r}")
            cell = f"{g.max_error_um.median():.0f} / {g.rms_error_um.median():.0f}"
            if stage != "nominal":
                cell += f" ({int(g.accepted.astype(str).eq('True').sum())}/{len(g)} accepted)"
            row[name] = cell
        rows[label] = row
    return pd.DataFrame(rows).T


def iterations_table(rep):
    """A reproduction's stages as a table (µm): the nominal in force after each stage, its
    repeatable and non-repeatable RMS, and the iteration's own result with its verdict."""
    columns = {"max_error_um": "max (µm)", "rms_error_um": "RMS (µm)",
               "repeatable_rms_um": "repeatable RMS (µm)",
               "nonrepeatable_rms_um": "non-repeatable RMS (µm)",
               "candidate_max_um": "result max (µm)", "candidate_rms_um": "result RMS (µm)",
               "verdict": "verdict"}
    table = rep.table1().set_index("stage")[list(columns)].rename(columns=columns)
    table.index = [stage_label(s) for s in table.index]
    return formatted(table)


def stage_label(stage):
    """A stage as Table 1 names it: ``"nominal"`` -> the baseline's row, ``"iteration k"`` ->
    "after the k-th iteration" (1st, 2nd, 3rd, 4th, ...)."""
    if stage == "nominal":
        return STAGE_LABELS["nominal"]
    k = int(str(stage).split()[-1])
    suffix = "th" if 10 <= k % 100 <= 20 else {1: "st", 2: "nd", 3: "rd"}.get(k % 10, "th")
    return f"after the {k}{suffix} iteration"


def verdict_matrix(claims, designs, rig="as-built", column="direction"):
    """The ledger's verdicts (``column``: ``direction`` or ``size``) as a matrix: one row a
    claim, one column per design of ``designs`` (design -> column name); a dash where the claim
    is not tested for a design."""
    t = ledger.named(claims)
    t = t[t.rig == rig]
    out = pd.DataFrame(index=pd.unique(t.claim))
    for design, name in designs.items():
        d = t[t.design == design].set_index("claim")[column]
        out[name] = [d.get(c, DASH) for c in out.index]
    out = out[(out != DASH).any(axis=1)]
    out.index.name = None
    return out


def ablation_table(study, labels):
    """The seed study's ablations (``labels``: design -> row name), one row each: the median
    maximum and RMS error after two iterations (µm) and the results accepted of the seeds'
    two iterations."""
    rows = {}
    for design, name in labels.items():
        g = study[study.design == design]
        if g.empty:
            raise ValueError(f"study: no rows of {design!r}")
        after, results = g[g.stage == "iteration 2"], g[g.stage != "nominal"]
        rows[name] = {"after 2 iterations, max: median (µm)": after.max_error_um.median(),
                      "after 2 iterations, RMS: median (µm)": after.rms_error_um.median(),
                      "results accepted": f"{int(results.accepted.astype(str).eq('True').sum())}"
                                          f"/{len(results)}"}
    return formatted(pd.DataFrame(rows).T)


def claim_list():
    """The claims of the ledger (:data:`ehlib.report.ledger.CLAIMS`): each id with what the paper says
    (or, beyond the paper, what we claim), where, the criterion the ledger tests it by, and the
    revision of the criterion in force (``data/criteria.csv``)."""
    cs = list(CLAIMS.values())
    table = pd.DataFrame({"claim": [c.id for c in cs], "the claim": [c.statement for c in cs],
                          "where": [c.source for c in cs],
                          "criterion: per seed": [c.criterion for c in cs],
                          "revision": [f"{c.revision} ({c.date})" for c in cs]})
    table.index = range(1, len(table) + 1)
    return table


def revisions_said():
    """How the criteria of ``data/criteria.csv`` were revised after they were first written, in
    words: on which dates, for how many of the claims, and which claims more than once.

    >>> from ehlib.report.tables import revisions_said
    >>> revisions_said().startswith("revised on ")
    True
    """
    rows = pd.read_csv(CRITERIA_FILE, keep_default_na=False)
    later = rows[rows.revision > 1]
    if later.empty:
        return "not revised since"
    times = later.groupby("claim").size()
    n = rows.claim.nunique()
    dates = " and ".join(sorted(set(later.date)))
    again = sorted(times[times > 1].index)
    text = (f"revised on {dates}, for {len(times)} of the {n} claims"
            if len(times) < n else f"revised on {dates}, for every claim")
    if again:
        text += f", {' and '.join(again)} more than once"
    return text


def criteria_revisions():
    """Every revision of the criteria (``data/criteria.csv``) after the first: the claim, the
    revision, its date (left out when every revision has the same one, which
    :func:`revisions_said` says) and its reason."""
    rows = pd.read_csv(CRITERIA_FILE, keep_default_na=False)
    rows = rows[rows.revision > 1][["claim", "revision", "date", "reason"]]
    rows.index = range(1, len(rows) + 1)
    if rows.date.nunique() == 1 and len(rows) > 1:     # said once, by revisions_said
        rows = rows.drop(columns="date")
    return rows


#: The rows of the rig variants' facts table: label -> column of
#: :func:`ehlib.studies.rig_facts.facts_table`, and the decimals it is shown with.
VARIANT_FACTS = {
    "oil-column mode (Hz)": ("oil_column_frequency_hz", 0),
    "velocity constant K_v (1/s)": ("velocity_constant", 2),
    "inner loop bandwidth (Hz)": ("inner_bandwidth_hz", 0),
    "inner loop gain margin (dB)": ("inner_gain_margin_db", 1),
    "inner loop phase margin (°)": ("inner_phase_margin_deg", 0),
    "|P_o| at 10 Hz": ("po_h1", 2), "|P_o| at 50 Hz": ("po_h5", 2),
    "|P_o| at 100 Hz": ("po_h10", 2),
    "nose load / supply, quasi-static": ("cam_nose_load", 2),
    "nose load / supply, tracking": ("tracked_nose_load", 2),
    "spool travel, tracking (of its stop)": ("tracked_spool_peak", 2),
    "spool on its stop (of the revolution)": ("tracked_spool_on_stop", 2),
    "baseline max, 9.6 mm (µm)": ("max_error_9.6_um", 0),
    "baseline max, 10.5 mm (µm)": ("max_error_10.5_um", 0),
    "baseline max, 11.4 mm (µm)": ("max_error_11.4_um", 0),
    "baseline RMS, 11.4 mm (µm)": ("rms_error_11.4_um", 0),
    "growth of the max error, 9.6 to 11.4 mm": ("growth", 2)}


def variant_facts(facts):
    """The rig variants' facts (:func:`ehlib.studies.rig_facts.facts_table`) as the chapter shows them:
    one row a fact of :data:`VARIANT_FACTS`, one column a variant."""
    rows = {label: [_text(v, d) for v in facts[column]]
            for label, (column, d) in VARIANT_FACTS.items()}
    return pd.DataFrame(rows, index=facts.index).T.rename_axis(None, axis=1)


def verdicts_by_rig(claims, claim_ids, column="direction"):
    """The ledger's verdicts (``column``) per rig: one row per (claim, design) of ``claim_ids``
    tested on the rig variants, one column a rig."""
    t = ledger.named(claims)
    t = t[t.claim.isin(list(claim_ids))]
    out = t.pivot_table(index=["claim", "design"], columns="rig", values=column,
                        aggfunc="first", sort=False)
    rigs = [r for r in pd.unique(t.rig)]
    out = out[rigs].fillna(DASH)
    out.index = [f"{c} ({d})" for c, d in out.index]
    out.columns.name = None
    return out


def error_harmonics(baseline, top=3):
    """Where the baseline's repeatable error is, one row a profile: the point of its largest
    error, its ``top`` strongest cam harmonics, their largest amplitude (µm) and the learning
    gain λ of the baseline's controller there (:func:`ehlib.core.repetitive.learning_gain`)."""
    rows = {}
    for case in baseline.cases:
        e = case.nominal_error
        strong, harm = harmonics.strongest(e, top)
        lam = learning_gain(baseline.model.B, 2 * np.pi * strong / e.size)
        rows[f"{case.amplitude * 1e3:.1f} mm"] = {
            "largest error at j": str(int(np.argmax(np.abs(e)))),
            "strongest harmonics": ", ".join(str(k) for k in strong),
            "their largest amplitude (µm)": f"{harm[strong].max() * 1e6:.0f}",
            "λ there": ", ".join(f"{x:.2f}" for x in lam)}
    return pd.DataFrame(rows).T
