"""The claims ledger: each claim of the paper, its criterion, its evidence over seeds, two verdicts.

A claim is tested on a *paired per-seed quantity* ``q``: for each seed, one number computed from
that seed's runs (a ratio of two errors of the same seed, a spectral radius, ...), and a
threshold that ``q`` must be on one side of for the claim to hold on that seed. The criteria
(text, side, threshold, margins, premise, and every revision with its date and reason) are kept
in ``data/criteria.csv`` (:func:`read_criteria`; the latest revision of each claim is in force);
the quantities are computed here (:func:`per_seed`). :func:`ledger` then computes, for each
claim and design (and rig variant), over the seeds of the studies:

* ``holds``: the number of seeds that count for the claim: those on which the criterion holds
  (beyond its ``margin``) and, for the improvement claims (``counts`` = ``accepted``), whose
  result the acceptance rule accepted (a drop within the noise does not count);
* ``median`` of ``q`` and its distribution-free confidence interval ``ci_low``, ``ci_high`` at
  coverage ``coverage`` >= 95% (:func:`median_interval`: order statistics, exact for any
  continuous distribution), which decides the verdicts; beside it, for comparison, the
  percentile bootstrap interval ``boot_low``, ``boot_high`` (:func:`bootstrap_interval`);
  ``seed_min``, ``seed_max``: the smallest and largest per-seed value;
* ``direction``, decided in this order (:func:`direction`):

  - ``not testable here``: the rig lacks the claim's cause (the criterion's ``testable``);
  - ``not applicable``: the claim's premise (``premise``) fails on most seeds;
  - ``no material effect``: the interval lies within the claim's ``equivalence`` margin of the
    threshold (1 +- 0.05 for a ratio);
  - ``holds``: the whole interval lies on the claim's side of the threshold, beyond its
    ``margin``, and the claim counts on at least :data:`MOST` of the seeds;
  - ``holds in part``: the same on fewer seeds;
  - ``does not hold``: the whole interval lies on the other side, beyond the margin;
  - ``undecided``: the interval reaches across (or into the margin about) the threshold;

* ``seeds_to_decide``, for an undecided row, about how many seeds would decide it
  (:func:`seeds_to_decide`; infinite: more than it tries), NaN for the others;
* ``size`` (:func:`size`): the paper's number is one run on hardware, so it is compared with our
  single runs, not with our median: ``matches the paper`` when it lies within the range of the
  per-seed values (with 20 seeds, a 90% prediction interval for one more run), ``above the
  paper's value`` / ``below the paper's value`` when every seed's quantity is above / below it
  (said of the quantity, e.g. the error ratio, not of the effect), ``not comparable`` where the
  paper gives no value or the claim is not testable or not applicable.

A seed whose run gave no result (an iteration that failed on the rig) counts as a seed on which
the claim does not hold, with ``q`` infinitely far on the failing side.

``scripts/claims.py`` writes the ledger to ``data/claims.csv`` from the study CSVs; the book's
*Claims ledger* page shows it, and the chapters glue its verdicts.
"""
from __future__ import annotations

import datetime
import math
import pathlib
import re
import statistics
import zlib
from dataclasses import dataclass
from math import comb

import numpy as np
import pandas as pd

from ..files import csv_tables
from ..rig import cam
from .prose import claim_said
from .prose import count as count_words

#: Bootstrap resamples of the median's interval (the interval shown beside the exact one).
RESAMPLES = 10000
#: The intervals' coverage (at least).
LEVEL = 0.95
#: "holds" needs the claim to count on at least this share of the seeds (else "holds in part").
MOST = 0.9
#: The direction verdicts, in the order the rule tries them.
DIRECTIONS = ("not testable here", "not applicable", "no material effect", "holds",
              "holds in part", "does not hold", "undecided")
#: The size verdicts.
SIZES = ("matches the paper", "above the paper's value", "below the paper's value",
         "not comparable")
#: The ledger's columns, in order.
COLUMNS = ("claim", "design", "rig", "change", "criterion", "seeds", "holds", "median", "ci_low", "ci_high",
           "coverage", "boot_low", "boot_high", "seed_min", "seed_max", "direction", "size",
           "seeds_to_decide", "paper", "revision", "evidence", "rounding",
           "perturbed_direction", "perturbed_size", "perturbed_median")
#: What the ``rounding`` column says of a row: its verdicts on the studies run again under the
#: rounding perturbation (``EHLIB_ROUNDING=perturbed``, scripts/rounding_study.py) are the same,
#: or one of them moves (the row is then not quoted as decided), or there is no such run.
ROUNDING = ("same", "moves", "not run")
#: The criteria file's columns, in order.
CRITERIA_COLUMNS = ("claim", "revision", "date", "statement", "source", "quantity", "side",
                    "threshold", "margin", "equivalence", "paper", "premise", "testable",
                    "counts", "reason")
#: The premises a criterion may name: premise -> what it is, said of a seed.
PREMISES = {"first-accepted": "the first iteration's result was accepted",
            "validation-stable": "the models identified from the independent runs are stable on "
                                 "their own (open-loop radius below 1) in both iterations"}
#: The file the criteria are kept in.
CRITERIA_FILE = csv_tables.DATA_DIR / "criteria.csv"


@dataclass(frozen=True)
class Claim:
    """One claim (a row of ``data/criteria.csv``, its latest revision): its id, the paper's words
    (or, beyond the paper, ours), where it is said, and the criterion: the per-seed quantity
    (``quantity``, text), the side (``"<"``, ``"<="``, ``">"``) of the ``threshold`` on which it
    holds, the ``margin`` beyond the threshold a seed and the interval must reach, the
    ``equivalence`` margin within which the effect is immaterial (NaN: none), the paper's own
    value of the quantity (NaN where the paper gives none), the ``premise`` (a key of
    :data:`PREMISES`, or ""), whether the rig can test it (``testable``: ""; else the reason it
    cannot), which seeds count (``counts``: ``"criterion"`` or ``"accepted"``), and the revision
    in force with its date."""

    id: str
    statement: str
    source: str
    quantity: str
    side: str
    threshold: float
    paper: float = float("nan")
    margin: float = 0.0
    equivalence: float = float("nan")
    premise: str = ""
    untestable: str = ""
    counts: str = "criterion"
    revision: int = 1
    date: str = ""

    @property
    def criterion(self):
        """The criterion as the ledger writes it."""
        text = f"{self.quantity} {self.side} {self.threshold:g}"
        if self.margin:
            text += f" (margin {self.margin:g})"
        if math.isfinite(self.equivalence):
            text += f"; no material effect within {self.equivalence:g}"
        if self.counts == "accepted":
            text += "; a seed counts when its result was accepted"
        return text


def _number(path, line, name, cell, empty=float("nan")):
    if cell.strip() == "":
        return empty
    try:
        value = float(cell)
    except ValueError:
        raise ValueError(f"{path}: line {line}: {name}: expected a number, got {cell!r}") from None
    if not math.isfinite(value):
        raise ValueError(f"{path}: line {line}: {name}: expected a finite number, got {cell!r}")
    return value


def read_criteria(path=CRITERIA_FILE):
    """The criteria in force, ``claim id -> Claim`` (the latest revision of each), from
    ``path`` (``data/criteria.csv``: :data:`CRITERIA_COLUMNS`, one line a revision), checked:
    revisions numbered 1, 2, ... per claim in order with ISO dates that do not go back, a known
    side, finite numbers, margins >= 0, a known premise and ``counts``, ``testable`` "yes" or
    "no: <reason>", a reason for every revision, and every claim :func:`per_seed` computes
    present; an error naming the file, line and column otherwise."""
    path = pathlib.Path(path)
    rows = csv_tables.read_rows(path)
    if not rows or tuple(rows[0]) != CRITERIA_COLUMNS:
        got = ", ".join(rows[0]) if rows else "no rows"
        raise ValueError(f"{path}: expected the columns {', '.join(CRITERIA_COLUMNS)}, got {got}")
    claims, last = {}, {}
    for line, r in enumerate(rows, 2):
        if None in r or any(v is None for v in r.values()):
            raise ValueError(f"{path}: line {line}: expected {len(CRITERIA_COLUMNS)} cells")
        cid = r["claim"].strip()
        if cid not in QUANTITIES:
            raise ValueError(f"{path}: line {line}: claim: no quantity is computed for {cid!r} "
                             f"(known: {', '.join(QUANTITIES)})")
        revision = _number(path, line, "revision", r["revision"], empty=-1)
        expected = last.get(cid, (0, ""))[0] + 1
        if revision != expected:
            raise ValueError(f"{path}: line {line}: revision: expected {expected} for {cid!r}, "
                             f"got {r['revision']!r}")
        try:
            datetime.date.fromisoformat(r["date"])
        except ValueError:
            raise ValueError(f"{path}: line {line}: date: expected YYYY-MM-DD, got "
                             f"{r['date']!r}") from None
        if r["date"] < last.get(cid, (0, ""))[1]:
            raise ValueError(f"{path}: line {line}: date: {r['date']} is before the revision "
                             f"it follows ({last[cid][1]})")
        if r["side"] not in ("<", "<=", ">"):
            raise ValueError(f"{path}: line {line}: side: expected <, <= or >, got {r['side']!r}")
        margin = _number(path, line, "margin", r["margin"], empty=0.0)
        equivalence = _number(path, line, "equivalence", r["equivalence"])
        if margin < 0 or equivalence <= 0:
            raise ValueError(f"{path}: line {line}: margin, equivalence: expected margin >= 0 "
                             f"and equivalence > 0 or empty, got {margin!r}, {equivalence!r}")
        if r["premise"] and r["premise"] not in PREMISES:
            raise ValueError(f"{path}: line {line}: premise: expected one of "
                             f"{', '.join(PREMISES)} or empty, got {r['premise']!r}")
        if r["counts"] not in ("criterion", "accepted"):
            raise ValueError(f"{path}: line {line}: counts: expected criterion or accepted, got "
                             f"{r['counts']!r}")
        testable = r["testable"]
        if testable != "yes" and not (testable.startswith("no: ") and testable[4:].strip()):
            raise ValueError(f"{path}: line {line}: testable: expected 'yes' or 'no: <the "
                             f"reason>', got {testable!r}")
        for name in ("statement", "source", "quantity", "reason"):
            if not r[name].strip():
                raise ValueError(f"{path}: line {line}: {name}: empty")
        claims[cid] = Claim(cid, r["statement"], r["source"], r["quantity"], r["side"],
                            _number(path, line, "threshold", r["threshold"], empty=None),
                            _number(path, line, "paper", r["paper"]), margin, equivalence,
                            r["premise"], "" if testable == "yes" else testable[4:],
                            r["counts"], int(revision), r["date"])
        last[cid] = (int(revision), r["date"])
    missing = [c for c in QUANTITIES if c not in claims]
    if missing:
        raise ValueError(f"{path}: no criterion for {', '.join(missing)}")
    if any(c.threshold is None for c in claims.values()):
        raise ValueError(f"{path}: threshold: empty")
    return {cid: claims[cid] for cid in QUANTITIES}


# --------------------------------------------------------------------------------------------
# The per-seed quantities

def _stage(rows, stage, column):
    """``column`` of ``stage`` per seed (a Series indexed by seed)."""
    g = rows[rows.stage == stage]
    if g.seed.duplicated().any():
        raise ValueError(f"rows: seed repeated for stage {stage!r}")
    values = g.set_index("seed")[column]
    if values.dtype == object:                 # True/False read back as text
        values = values.map({"True": 1.0, "False": 0.0, True: 1.0, False: 0.0})
    return values.astype(float)


def _accepted(rows, stage):
    """Whether ``stage``'s result was accepted, per seed (bool)."""
    return _stage(rows, stage, "accepted").fillna(0.0) > 0


def _scalings(rows):
    """The scalings (per cent) of the study's ``rms_sNN_um`` columns (Figure 9)."""
    found = sorted(int(m.group(1)) for c in rows.columns
                   if (m := re.fullmatch(r"rms_s(\d+)_um", c)))
    if 50 not in found or 100 not in found:
        raise ValueError("rows: the scaling claims need the columns rms_s50_um and rms_s100_um "
                         "(each scaling's RMS, ehlib.studies.jobs.scaling_columns)")
    return found


def _scaling_rms(rows, stage):
    """``stage``'s full-reference RMS per scaling, a frame: seed x scaling (per cent)."""
    return pd.DataFrame({s: _stage(rows, stage, f"rms_s{s}_um") for s in _scalings(rows)})


def _larger_worsens(rows):
    tables = [_scaling_rms(rows, st) for st in ("iteration 1", "iteration 2")]
    return pd.concat([t[100] / t[50] for t in tables], axis=1).min(axis=1, skipna=False)


def _best_scaling_distance(rows):
    out = []
    for st in ("iteration 1", "iteration 2"):
        t = _scaling_rms(rows, st)
        values = t.to_numpy(float)
        ran = ~np.isnan(values).all(axis=1)
        best = np.array(t.columns, float)[np.argmin(np.where(np.isnan(values), np.inf, values),
                                                    axis=1)]
        out.append(pd.Series(np.where(ran, np.abs(best - 50), np.nan), index=t.index))
    return pd.concat(out, axis=1).max(axis=1, skipna=False)


def _nose_distance(rows):
    j = _stage(rows, "iteration 1", "pe_gap_point")
    return j.map(lambda p: cam.distance_to_nose(int(p)) if np.isfinite(p) else np.nan)


def _radius(rows, claim_id):
    r = rows[rows.stage != "nominal"]
    learning_design = str(r.design.iloc[0]).startswith("learning") if "design" in r else False
    if claim_id == "lifted-stable":          # a learning design: its online loop's radius
        radius = r["online_validation_radius"] if learning_design else r["spectral_radius"]
    else:                                    # a learning design's certificate where it has one
        radius = r["certificate_radius"].fillna(r["validation_spectral_radius"])
    return radius.astype(float).groupby(r["seed"]).agg(
        lambda v: np.inf if v.isna().any() else v.max())


_IT1, _IT2 = "iteration 1", "iteration 2"

#: Each claim's per-seed quantity from one design's study rows: claim -> function(rows).
#: (The paired claims, :data:`PAIRS`, and the amplitude claim are computed in :func:`per_seed`.)
QUANTITIES = {
    "periodic-model-predicts-better":
        lambda r: _stage(r, _IT1, "pe_periodic_um") / _stage(r, _IT1, "pe_lti_um"),
    "largest-difference-near-nose": _nose_distance,
    "lifted-stable": lambda r: _radius(r, "lifted-stable"),
    "stable-on-validation-model": lambda r: _radius(r, "stable-on-validation-model"),
    "iteration-1-improves":
        lambda r: _stage(r, _IT1, "candidate_rms_um") / _stage(r, _IT1, "check_rms_um"),
    "iteration-2-improves":
        lambda r: _stage(r, _IT2, "candidate_rms_um") / _stage(r, _IT2, "check_rms_um"),
    "two-iterations-improve":
        lambda r: _stage(r, _IT2, "rms_error_um") / _stage(r, "nominal", "rms_error_um"),
    "iteration-1-improves-max":
        lambda r: _stage(r, _IT1, "candidate_max_um") / _stage(r, _IT1, "check_max_um"),
    "iteration-2-improves-max":
        lambda r: _stage(r, _IT2, "candidate_max_um") / _stage(r, _IT2, "check_max_um"),
    "two-iterations-improve-max":
        lambda r: _stage(r, _IT2, "max_error_um") / _stage(r, "nominal", "max_error_um"),
    "new-model-predicts-better":
        lambda r: _stage(r, _IT2, "pe_refit_um") / _stage(r, _IT2, "pe_previous_um"),
    "periodic-model-agrees-best":
        lambda r: _stage(r, _IT2, "pe_periodic_um") / _stage(r, _IT2, "pe_lti_um"),
    "nonrepeatable-falls":
        lambda r: (_stage(r, _IT2, "candidate_nonrepeatable_um")
                   / _stage(r, _IT1, "candidate_nonrepeatable_um")),
    "larger-scaling-worsens": _larger_worsens,
    "best-scaling-is-half": _best_scaling_distance,
    "scheduling-beats-time-invariant": None,
    "scheduling-beats-averaged": None,
    "error-grows-with-amplitude": None,
    "online-loop-helps": None,
    "learning-beats-modified-structure": None,
}

#: The seeds whose result was accepted, for a claim that counts only those: claim -> stages
#: (a seed counts when any of them was accepted).
ACCEPTED_STAGES = {"iteration-1-improves": (_IT1,), "iteration-2-improves": (_IT2,),
                   "two-iterations-improve": (_IT1, _IT2),
                   "iteration-1-improves-max": (_IT1,), "iteration-2-improves-max": (_IT2,),
                   "two-iterations-improve-max": (_IT1, _IT2)}

CLAIMS = read_criteria()

#: Which designs each claim is tested for. The scheduling claims pair a design with its
#: ablation (``PAIRS``); the amplitude claim is of the baseline; Figure 9's claims are of the
#: designs that search the scaling on the rig.
MAIN = ("paper-output", "paper-input", "modified-structure", "learning")
SCALED = ("paper-output", "paper-input", "modified-structure")
#: The claims judged for each choice of the open-choices study that is judged on the ledger's
#: seeds (a row per choice, rig and scheduling; ``change`` names the choice). The choice "no
#: gate" is the paper's procedure as written, without our gates: what the design did, beside
#: what our gate kept (the design as named).
OPEN_CLAIMS = ("lifted-stable", "iteration-1-improves", "iteration-2-improves",
               "two-iterations-improve",
               "iteration-1-improves-max", "two-iterations-improve-max")
_PER_DESIGN = ("periodic-model-predicts-better", "largest-difference-near-nose", "lifted-stable",
               "stable-on-validation-model", "iteration-1-improves", "iteration-2-improves",
               "two-iterations-improve", "iteration-1-improves-max", "iteration-2-improves-max",
               "two-iterations-improve-max", "new-model-predicts-better",
               "periodic-model-agrees-best", "nonrepeatable-falls")
APPLIES = {**{c: MAIN for c in _PER_DESIGN},
           "larger-scaling-worsens": SCALED, "best-scaling-is-half": SCALED,
           "scheduling-beats-time-invariant": ("paper-output", "paper-input", "modified-structure",
                                               "low-order-rc", "learning"),
           "scheduling-beats-averaged": ("paper-output", "paper-input", "modified-structure",
                                         "low-order-rc", "learning"),
           "error-grows-with-amplitude": ("baseline",),
           "online-loop-helps": ("learning",), "learning-beats-modified-structure": ("learning",)}
#: The designs a paired claim compares each design with.
PAIRS = {"scheduling-beats-time-invariant": {"paper-output": "paper-output-lti",
                                             "paper-input": "paper-input-lti",
                                             "modified-structure": "modified-structure-lti",
                                             "low-order-rc": "rc-lti",
                                             "learning": "learning-lti"},
         "scheduling-beats-averaged": {"paper-output": "paper-output-averaged",
                                       "paper-input": "paper-input-averaged",
                                       "modified-structure": "modified-structure-averaged",
                                       "low-order-rc": "rc-averaged",
                                       "learning": "learning-averaged"},
         "online-loop-helps": {"learning": "learning-fixed"},
         "learning-beats-modified-structure": {"learning": "modified-structure"}}
#: The claims of the paper's Sections 3-8 about one design's iterations, in the ledger's order.
ITERATION_CLAIMS = _PER_DESIGN + ("larger-scaling-worsens", "best-scaling-is-half")
#: The claims tested on the rig variants too (from the variant study's designs).
ON_VARIANTS = ("periodic-model-predicts-better", "largest-difference-near-nose",
               "lifted-stable", "stable-on-validation-model",
               "iteration-1-improves", "iteration-2-improves", "two-iterations-improve",
               "iteration-1-improves-max", "two-iterations-improve-max",
               "periodic-model-agrees-best", "larger-scaling-worsens", "best-scaling-is-half",
               "nonrepeatable-falls", "error-grows-with-amplitude")


#: The claims in the groups the claims page shows them in.
GROUPS = {"Prediction": ("periodic-model-predicts-better", "largest-difference-near-nose",
                         "new-model-predicts-better", "periodic-model-agrees-best"),
          "Stability": ("lifted-stable", "stable-on-validation-model"),
          "Improvement: Table 1": ("iteration-1-improves", "iteration-2-improves",
                                   "two-iterations-improve", "iteration-1-improves-max",
                                   "iteration-2-improves-max", "two-iterations-improve-max",
                                   "nonrepeatable-falls"),
          "The scalings: Figure 9": ("larger-scaling-worsens", "best-scaling-is-half"),
          "What the periodic model buys": ("scheduling-beats-time-invariant",
                                           "scheduling-beats-averaged"),
          "The baseline and beyond the paper": ("error-grows-with-amplitude", "online-loop-helps",
                                                "learning-beats-modified-structure")}


def _claim(claim):
    if isinstance(claim, Claim):
        return claim
    if claim not in CLAIMS:
        raise ValueError(f"claim: expected one of {', '.join(CLAIMS)}, got {claim!r}")
    return CLAIMS[claim]


def per_seed(claim, rows, paired=None, baseline=None):
    """The per-seed quantity ``q`` of ``claim`` (a Series indexed by seed).

    ``rows`` are one design's study rows (``stage`` and the columns of
    :func:`ehlib.studies.jobs.study_rows`), ``paired`` the rows of the design it is compared with
    (:data:`PAIRS`), ``baseline`` the baseline study's rows of the rig (for the amplitude claim).
    """
    c = _claim(claim)
    if c.id in PAIRS:
        if paired is None:
            raise ValueError(f"paired: claim {c.id!r} compares two designs; give the rows of "
                             "the second")
        a, b = _stage(rows, _IT2, "rms_error_um"), _stage(paired, _IT2, "rms_error_um")
        if set(a.index) != set(b.index):
            raise ValueError(f"paired: the two designs were run on different seeds "
                             f"({sorted(a.index)} and {sorted(b.index)})")
        q = a / b.loc[a.index]
    elif c.id == "error-grows-with-amplitude":
        if baseline is None:
            raise ValueError("baseline: the amplitude claim needs the baseline study's rows")
        small, large = cam.AMPLITUDES_MM[0], cam.AMPLITUDES_MM[-1]
        by = baseline.pivot_table(index="seed", columns="amplitude_mm", values="max_error_um")
        q = (by[large] / by[small]) / (large / small)
    else:
        q = QUANTITIES[c.id](rows)
    q = pd.Series(q, dtype=float).sort_index(kind="stable")
    # a seed without a result fails the claim: infinitely far on the failing side
    return q.fillna(-np.inf if c.side == ">" else np.inf)


def counted(claim, q, rows=None):
    """Which seeds count for ``claim`` (bool Series like ``q``): the criterion holds beyond its
    margin and, where the claim counts only accepted results, ``rows`` say one was accepted."""
    c = _claim(claim)
    ok = pd.Series(_holds(q, c.side, c.threshold, c.margin), index=q.index)
    if c.counts == "accepted":
        if rows is None:
            raise ValueError(f"rows: claim {c.id!r} counts accepted results; give the rows")
        acc = pd.concat([_accepted(rows, st) for st in ACCEPTED_STAGES[c.id]], axis=1).any(axis=1)
        ok &= acc.reindex(q.index, fill_value=False)
    return ok


def premise_share(claim, rows):
    """The share of seeds on which ``claim``'s premise holds (None: it has none)."""
    c = _claim(claim)
    if not c.premise:
        return None
    if c.premise == "first-accepted":
        return float(_accepted(rows, _IT1).mean())
    if c.premise == "validation-stable":
        r = rows[rows.stage != "nominal"]
        if "validation_plant_radius" not in r:
            raise ValueError("rows: the premise needs the column validation_plant_radius "
                             "(ehlib.studies.jobs.study_rows)")
        ok = r.validation_plant_radius.astype(float).groupby(r.seed).agg(lambda v: (v < 1).all())
        return float(ok.mean())
    raise ValueError(f"claim: unknown premise {c.premise!r}")   # pragma: no cover - checked


# --------------------------------------------------------------------------------------------
# The intervals and the verdicts

def _holds(q, side, threshold, margin=0.0):
    q = np.asarray(q, dtype=float)
    return {"<": q < threshold - margin, "<=": q <= threshold - margin,
            ">": q > threshold + margin}[side]


def median_interval(q, level=LEVEL):
    """The distribution-free confidence interval of the median of the values ``q`` at coverage
    at least ``level``: the order statistics ``(q_(k), q_(n + 1 - k))``, k the largest rank with
    ``P(Binomial(n, 1/2) < k) <= (1 - level) / 2`` (exact for any continuous distribution; ties
    and infinite values are allowed). Returns ``(low, high, coverage)``, the coverage the exact
    one of those ranks.

    >>> from ehlib.report.ledger import median_interval
    >>> low, high, coverage = median_interval(range(1, 21))
    >>> low, high, round(coverage, 3)                 # ranks 6 and 15 of 20
    (6.0, 15.0, 0.959)
    """
    q = np.sort(np.asarray(q, dtype=float))
    if q.ndim != 1 or q.size < 2 or np.isnan(q).any():
        raise ValueError(f"q: expected at least two values without NaN, got {q!r}")
    if not 0 < level < 1:
        raise ValueError(f"level: expected a coverage in (0, 1), got {level!r}")
    n = q.size
    # cdf[i] = P(Binomial(n, 1/2) <= i)
    cdf = np.cumsum([comb(n, i) for i in range(n + 1)]) / math.ldexp(1.0, n)
    k = 0
    while k + 1 <= n // 2 and cdf[k] <= (1 - level) / 2:   # P(B <= k) = P(B < k + 1)
        k += 1
    if k == 0:
        return float(q[0]), float(q[-1]), float(1 - 2 * math.ldexp(1.0, -n))
    coverage = 1 - 2 * cdf[k - 1]
    return float(q[k - 1]), float(q[n - k]), float(coverage)


def bootstrap_interval(q, name, resamples=RESAMPLES, level=LEVEL):
    """The percentile bootstrap interval ``(low, high)`` of the median of ``q`` over
    ``resamples`` resamples of its entries with replacement; the generator is seeded from
    ``name`` (CRC-32), so the same row gives the same interval on every run. Shown beside the
    exact interval (:func:`median_interval`), which decides."""
    q = np.asarray(q, dtype=float)
    if q.ndim != 1 or q.size < 2 or np.isnan(q).any():
        raise ValueError(f"q: expected at least two per-seed values without NaN, got {q!r}")
    if int(resamples) != resamples or resamples < 100:
        raise ValueError(f"resamples: expected an integer >= 100, got {resamples!r}")
    if not 0 < level < 1:
        raise ValueError(f"level: expected a coverage in (0, 1), got {level!r}")
    rng = np.random.default_rng(zlib.crc32(name.encode()))
    picks = rng.integers(0, q.size, size=(int(resamples), q.size))
    medians = np.median(q[picks], axis=1)
    tail = 100 * (1 - level) / 2
    # the order statistics either side (no interpolation, which an infinite median would spoil)
    return (float(np.percentile(medians, tail, method="lower")),
            float(np.percentile(medians, 100 - tail, method="higher")))


def direction(ci_low, ci_high, holds, seeds, side, threshold, margin=0.0,
              equivalence=float("nan"), untestable="", premise=None):
    """The direction verdict, by the rule of the module docstring, in its order: ``not testable
    here`` (``untestable`` names why), ``not applicable`` (the ``premise`` holds on fewer than
    half the seeds: its share, None for a claim without one), ``no material effect`` (the
    interval within ``equivalence`` of ``threshold``), then ``holds`` / ``holds in part`` when
    the whole interval is beyond ``threshold`` by ``margin`` on the claim's side (``holds``
    needs ``holds`` of the ``seeds`` to be at least :data:`MOST` of them), ``does not hold`` when
    it is beyond it on the other side, ``undecided`` otherwise.

    >>> from ehlib.report.ledger import direction
    >>> direction(0.5, 0.8, 19, 20, "<", 1.0), direction(0.5, 0.8, 15, 20, "<", 1.0)
    ('holds', 'holds in part')
    >>> direction(1.0, 1.2, 2, 20, "<", 1.0), direction(0.9, 1.1, 10, 20, "<", 1.0)
    ('does not hold', 'undecided')
    >>> direction(0.97, 1.01, 5, 20, "<", 1.0, equivalence=0.05)
    'no material effect'
    >>> direction(0.985, 0.99, 20, 20, "<", 1.0, margin=0.02)   # within the margin of 1
    'undecided'
    >>> direction(1.2, 1.9, 20, 20, ">", 1.0)
    'holds'
    """
    if side not in ("<", "<=", ">"):
        raise ValueError(f"side: expected '<', '<=' or '>', got {side!r}")
    if not ci_low <= ci_high:
        raise ValueError(f"ci_low: must not exceed ci_high, got {ci_low!r} > {ci_high!r}")
    if int(seeds) != seeds or seeds < 1 or int(holds) != holds or not 0 <= holds <= seeds:
        raise ValueError(f"holds: expected 0 <= holds <= seeds, got {holds!r} of {seeds!r}")
    if not (math.isfinite(margin) and margin >= 0):
        raise ValueError(f"margin: expected a finite number >= 0, got {margin!r}")
    if premise is not None and not 0 <= premise <= 1:
        raise ValueError(f"premise: expected a share in [0, 1] or None, got {premise!r}")
    if untestable:
        return "not testable here"
    if premise is not None and premise < 0.5:
        return "not applicable"
    if math.isfinite(equivalence) and \
            threshold - equivalence <= ci_low and ci_high <= threshold + equivalence:
        return "no material effect"
    lo, hi = threshold - margin, threshold + margin
    inside = {"<": ci_high < lo, "<=": ci_high <= lo, ">": ci_low > hi}[side]
    outside = {"<": ci_low >= hi, "<=": ci_low > hi, ">": ci_high <= lo}[side]
    if inside:
        return "holds" if holds >= MOST * seeds else "holds in part"
    if outside:
        return "does not hold"
    return "undecided"


def size(q, paper, verdict="holds"):
    """The size verdict of the per-seed values ``q`` against the paper's one value ``paper``
    (module docstring): ``not comparable`` when ``paper`` is NaN or the direction ``verdict``
    is ``not testable here`` or ``not applicable``.

    >>> from ehlib.report.ledger import size
    >>> size([0.4, 0.5, 0.7], 0.53), size([0.8, 0.9], 0.44), size([0.8, 0.9], float("nan"))
    ('matches the paper', "above the paper's value", 'not comparable')
    """
    q = np.asarray(q, dtype=float)
    if q.ndim != 1 or q.size < 1 or np.isnan(q).any():
        raise ValueError(f"q: expected per-seed values without NaN, got {q!r}")
    if verdict not in DIRECTIONS:
        raise ValueError(f"verdict: expected one of {', '.join(DIRECTIONS)}, got {verdict!r}")
    if math.isnan(paper) or verdict in ("not testable here", "not applicable"):
        return "not comparable"
    if q.min() > paper:
        return "above the paper's value"
    if q.max() < paper:
        return "below the paper's value"
    return "matches the paper"


def smaller_than_paper(side, size_verdict):
    """Whether a size verdict says the effect is smaller than the paper's: the quantity above
    the paper's value for a claim that holds below its threshold, below it for one above."""
    return size_verdict == ("above the paper's value" if side in ("<", "<=")
                            else "below the paper's value")


def seeds_to_decide(q, claim, level=LEVEL, largest=5120):
    """About how many seeds would decide an undecided row: the smallest n of 20, 40, 80, ...
    (up to ``largest``) at which the order-statistic interval, at the ranks n/2 +- z sqrt(n)/2
    of the distribution ``q`` shows, lies wholly on one side of the threshold beyond its margin,
    or within its equivalence margin. None when even ``largest`` would not (the median sits on
    the threshold). An estimate: the spread over seeds is taken to be the one observed."""
    c = _claim(claim)
    q = np.sort(np.asarray(q, dtype=float))
    z = statistics.NormalDist().inv_cdf(1 - (1 - level) / 2)
    n = 20
    while n <= largest:
        half = z * 0.5 / math.sqrt(n)
        lo = np.quantile(q, max(0.0, 0.5 - half), method="lower")
        hi = np.quantile(q, min(1.0, 0.5 + half), method="higher")
        d = direction(lo, hi, 0, 1, c.side, c.threshold, c.margin, c.equivalence)
        if d != "undecided":
            return n
        n *= 2
    return None


#: (claim, design) whose per-seed quantity is not the one the paper's value is of: the learning
#: design's stability row measures its online loop, not the loop of eq. (16).
OTHER_QUANTITY = {("lifted-stable", "learning")}


def row(claim, design, rig, q, evidence, rows=None, change=""):
    """One ledger row (a dict of :data:`COLUMNS`) from the per-seed quantity ``q`` (``rows``:
    the design's study rows, for the claims that count accepted results or have a premise;
    ``change``: the open choice the design was run with, "" for the design as named)."""
    c = _claim(claim)
    q = pd.Series(q, dtype=float)
    low, high, coverage = median_interval(q.to_numpy())
    boot_low, boot_high = bootstrap_interval(q.to_numpy(), f"{c.id}|{design}|{rig}")
    holds = int(counted(c, q, rows).sum())
    share = premise_share(c, rows) if c.premise else None
    d = direction(low, high, holds, q.size, c.side, c.threshold, c.margin, c.equivalence,
                  c.untestable, share)
    decide = float("nan")
    if d == "undecided":
        n = seeds_to_decide(q.to_numpy(), c)
        decide = float("inf") if n is None else float(n)
    paper = c.paper if (c.id, design) not in OTHER_QUANTITY else float("nan")
    return {"claim": c.id, "design": design, "rig": rig, "change": change,
            "criterion": c.criterion,
            "seeds": int(q.size), "holds": holds, "median": float(np.median(q)),
            "ci_low": low, "ci_high": high, "coverage": coverage,
            "boot_low": boot_low, "boot_high": boot_high,
            "seed_min": float(q.min()), "seed_max": float(q.max()),
            "direction": d, "size": size(q.to_numpy(), paper, d), "seeds_to_decide": decide,
            "paper": paper, "revision": c.revision, "evidence": evidence}


# --------------------------------------------------------------------------------------------
# The ledger

def _design_rows(study, design):
    rows = study[study.design == design]
    if rows.empty:
        raise ValueError(f"study: no rows of the design {design!r}")
    return rows


def ledger(seed_study, baseline_study, variant_study=None, perturbed=None, open_choices=None):
    """The ledger as a DataFrame of :data:`COLUMNS`, one row per claim, design and rig, in the
    order of :data:`CLAIMS` (the as-built rig first).

    ``seed_study`` (``data/seed_study.csv``) gives the as-built rows; ``baseline_study``
    (``data/baseline_study.csv``) the amplitude claim on every rig in it; ``variant_study``
    (``data/variant_study.csv``, optional) the claims of :data:`ON_VARIANTS` on every rig
    variant but the as-built one, which the seed study covers with the same runs.
    ``open_choices`` (``data/open_choices.csv``, optional): the rows of the choices judged on
    the ledger's seeds, the claims of :data:`OPEN_CLAIMS` for the paper's design with each
    choice (``change``) on each rig. ``perturbed``: the same studies run under the rounding
    perturbation (``data/*_perturbed.csv``, in the order of :data:`STUDY_FILES`): each row's
    ``rounding`` says whether its verdicts there are the same (:data:`ROUNDING`), beside them
    and the median there.
    """
    table = _ledger(seed_study, baseline_study, variant_study, open_choices)
    if perturbed is None:
        return table.assign(rounding="not run", perturbed_direction="", perturbed_size="",
                            perturbed_median=float("nan"))[list(COLUMNS)]
    other = _ledger(*perturbed).set_index(["claim", "design", "rig", "change"])
    keys = list(zip(table.claim, table.design, table.rig, table.change))
    ran = np.array([k in other.index for k in keys])
    missing = [k for k, r in zip(keys, ran) if not r and not k[3]]
    if missing:
        raise ValueError(f"perturbed: the perturbed studies have no rows for {missing[:3]}")
    # an open choice the perturbed run did not judge (scripts/rounding_study.py runs the one
    # the answer quotes) is "not run" there, and said so
    there = other.reindex(keys)
    table = table.assign(perturbed_direction=there.direction.fillna("").to_numpy(),
                         perturbed_size=there["size"].fillna("").to_numpy(),
                         perturbed_median=there["median"].to_numpy())
    same = (table.direction == table.perturbed_direction) & (table["size"] == table.perturbed_size)
    return table.assign(rounding=np.where(~ran, "not run", np.where(same, "same", "moves"))
                        )[list(COLUMNS)]


def _ledger(seed_study, baseline_study, variant_study=None, open_choices=None):
    out = []
    for cid, designs in APPLIES.items():
        c = CLAIMS[cid]
        if cid == "error-grows-with-amplitude":
            for rig, b in baseline_study.groupby("variant", sort=False):
                out.append(row(c, "baseline", rig, per_seed(c, None, baseline=b),
                               "baseline_study.csv"))
            continue
        for design in designs:
            paired = _design_rows(seed_study, PAIRS[cid][design]) if cid in PAIRS else None
            rows = _design_rows(seed_study, design)
            q = per_seed(c, rows, paired=paired)
            out.append(row(c, design, "as-built", q, "seed_study.csv", rows))
        if variant_study is None or cid not in ON_VARIANTS:
            continue
        for rig, v in variant_study.groupby("variant", sort=False):
            for design in (d for d in designs if rig != "as-built" and d in set(v.design)):
                rows = _design_rows(v, design)
                out.append(row(c, design, rig, per_seed(c, rows), "variant_study.csv", rows))
    if open_choices is not None:
        judged = open_choices[open_choices.seeds == "judge"]
        for (choice, scheduling, rig), g in judged.groupby(["choice", "scheduling", "rig"],
                                                           sort=False):
            for cid in OPEN_CLAIMS:
                c = CLAIMS[cid]
                out.append(row(c, f"paper-{scheduling}", rig, per_seed(c, g),
                               "open_choices.csv", g, change=choice))
    return pd.DataFrame(out, columns=list(COLUMNS[:COLUMNS.index("rounding")]))


def quantity(claim, design, seed_study, baseline_study, variant_study=None, rig="as-built"):
    """The per-seed quantity of one ledger row, from the studies :func:`ledger` reads (a Series
    indexed by seed): for :func:`seeds_to_decide`, and for a reader who checks a row."""
    c = _claim(claim)
    if c.id == "error-grows-with-amplitude":
        b = baseline_study[baseline_study.variant == rig]
        if b.empty:
            raise ValueError(f"rig: no baseline rows of {rig!r}")
        return per_seed(c, None, baseline=b)
    if rig == "as-built":
        study = seed_study
    elif variant_study is None:
        raise ValueError(f"variant_study: the rows of {rig!r} come from the variant study")
    else:
        study = variant_study[variant_study.variant == rig]
    paired = _design_rows(study, PAIRS[c.id][design]) if c.id in PAIRS else None
    return per_seed(c, _design_rows(study, design), paired=paired)


def named(table):
    """The rows of the designs as named, without the open choices' (``change`` "")."""
    if "change" not in table:
        return table
    return table[table.change.fillna("") == ""]


def of_choices(table):
    """The rows of the open choices judged on the ledger's seeds (``change`` not "")."""
    return table[table.change.fillna("") != ""]


def lookup(table, claim, design, rig="as-built", change=""):
    """The ledger row of ``claim``, ``design``, ``rig`` and the open choice ``change`` ("": the
    design as named) (a Series); an error naming what is missing when there is none."""
    changes = table.change.fillna("") if "change" in table else pd.Series("", index=table.index)
    hit = table[(table.claim == claim) & (table.design == design) & (table.rig == rig)
                & (changes == change)]
    if len(hit) != 1:
        raise ValueError(f"claim: no single ledger row for ({claim!r}, {design!r}, {rig!r}"
                         f"{', ' + repr(change) if change else ''})")
    return hit.iloc[0]


def verdicts(table, design, rig="as-built", pct=True, count=True, **ids):
    """The ledger rows of ``design`` (on ``rig``) named for the prose: for each ``key=claim`` of
    ``ids``, ``key`` (the direction verdict), ``key_size`` (the size verdict), ``key_median``
    and, with ``pct``, ``key_pct`` (the median in per cent), with ``count``, ``key_count`` (on
    how many seeds the claim counts, in words). A dict, for
    :func:`ehlib.report.tables.glue_numbers`."""
    out = {}
    for key, claim in ids.items():
        r = lookup(table, claim, design, rig)
        out.update({key: r.direction, f"{key}_size": r["size"], f"{key}_median": r["median"]})
        if pct:
            out[f"{key}_pct"] = 100 * r["median"]
        if count:
            out[f"{key}_count"] = count_words(r.holds, r.seeds)
    return out


def rigs_where(table, claim, design, rigs, ok=("holds", "holds in part")):
    """On which of ``rigs`` the claim's direction for ``design`` is one of ``ok``, in words: "all
    4 rigs", or a count with the rigs named (each that holds only in part said so). A row whose
    verdict another rounding moves (``rounding`` "moves") is not counted, and is named as not
    decided."""
    t = named(table)
    mine = t[(t.claim == claim) & (t.design == design)].set_index("rig")
    rows = mine.direction
    moves = (mine.rounding == "moves") if "rounding" in mine else pd.Series(False, mine.index)
    rigs = list(rigs)
    good = [r for r in rigs if rows.get(r) in ok and not moves.get(r, False)]
    moved = [r for r in rigs if rows.get(r) in ok and moves.get(r, False)]
    said = [r if rows[r] == "holds" else f"{r} in part" for r in good]
    listed = len(good) not in (0, len(rigs)) or any(rows[r] != "holds" for r in good)
    inside = ", ".join(said) if listed or moved else ""
    if moved:
        inside += ("; " if inside else "") + (f"{', '.join(moved)} not decided: another "
                                               f"rounding moves its verdict")
    return count_words(len(good), len(rigs), "rigs") + (f" ({inside})" if inside else "")


#: The unit of a claim's quantity where a bare number would not say what it counts.
UNITS = {"largest-difference-near-nose": " points from the nose",
         "best-scaling-is-half": " percentage points from 50%"}


def size_said(r, mark="*"):
    """A ledger row's size verdict as the prose says it, with the paper's value and the range of
    ours: "size: *above the paper's value*, the paper 0.44 against ours 0.61 to 1.05 over 20
    seeds"; "" where the size is not comparable. The paper's value has two decimals (none for a
    quantity of whole numbers); ours as many as tell the ends of the range apart."""
    if r["size"] == "not comparable":
        return ""
    ends = [v for v in (r.seed_min, r.seed_max) if math.isfinite(v)]
    whole = all(float(v).is_integer() for v in ends + [r.paper])
    digits = 0 if whole else 2
    paper = f"{r.paper:.{digits}f}"
    while digits < 4 and len(ends) == 2 and ends[0] != ends[1] \
            and round(ends[0], digits) == round(ends[1], digits):
        digits += 1                            # the digits that tell the range's ends apart
    f = lambda v: f"{v:.{digits}f}" if math.isfinite(v) else "no result"  # noqa: E731
    unit = UNITS.get(r.claim, "")
    ours = (f"ours {f(r.seed_min)} on every seed" if r.seed_min == r.seed_max
            else f"ours {f(r.seed_min)} to {f(r.seed_max)}{unit} over {int(r.seeds)} seeds")
    return f"size: {mark}{r['size']}{mark}, the paper {paper}{unit} against {ours}"


#: The clauses a sentence says of a claim, by its direction: claim -> (if it holds, if it does
#: not, if undecided), of a design's iterations (the subject, "its ...", is the design).
CLAUSES = {
    "periodic-model-predicts-better": (
        "its periodic model predicts the rig better than a time-invariant one on data neither "
        "was fitted to",
        "its periodic model does not predict the rig better than a time-invariant one on data "
        "neither was fitted to",
        "its periodic model predicts the rig no measurably better than a time-invariant one on "
        "data neither was fitted to"),
    "largest-difference-near-nose": (
        "the periodic model's largest advantage lies near the nose",
        "the periodic model's largest advantage does not lie near the nose",
        "the periodic model's largest advantage lies no measurably nearer the nose than "
        "elsewhere"),
    "lifted-stable": ("it is stable on its own model", "it is unstable on its own model",
                      "its radius on its own model is too close to 1 to tell"),
    "stable-on-validation-model": (
        "it is stable on a model identified from an independent run",
        "it is unstable on a model identified from an independent run",
        "its radius on a model identified from an independent run is too close to 1 to tell"),
    "iteration-1-improves": ("its first iteration improves the tracking",
                             "its first iteration does not improve the tracking",
                             "its first iteration changes the tracking by less than the spread "
                             "over seeds"),
    "iteration-2-improves": ("its second iteration improves the tracking further",
                             "its second iteration does not improve the tracking further",
                             "its second iteration changes the tracking by less than the "
                             "spread over seeds"),
    "two-iterations-improve": ("its two iterations improve on the baseline",
                               "its two iterations do not improve on the baseline",
                               "its two iterations change the baseline's error by less than the "
                               "spread over seeds"),
    "iteration-1-improves-max": ("its first iteration reduces the maximum error",
                                 "its first iteration does not reduce the maximum error",
                                 "its first iteration changes the maximum error by less than "
                                 "the spread over seeds"),
    "two-iterations-improve-max": ("its two iterations reduce the baseline's maximum error",
                                   "its two iterations do not reduce the baseline's maximum "
                                   "error",
                                   "its two iterations change the baseline's maximum error by "
                                   "less than the spread over seeds"),
    "new-model-predicts-better": (
        "a model identified about the improved trajectory predicts better than the previous one",
        "a model identified about the improved trajectory does not predict better than the "
        "previous one",
        "a model identified about the improved trajectory predicts no measurably better than "
        "the previous one"),
    "periodic-model-agrees-best": (
        "in the second iteration too its periodic model predicts better than a time-invariant "
        "one",
        "in the second iteration its periodic model does not predict better than a "
        "time-invariant one",
        "in the second iteration its periodic model predicts no measurably better than a "
        "time-invariant one"),
    "larger-scaling-worsens": ("its tracking worsens for larger scalings",
                               "its tracking does not worsen for larger scalings",
                               "its tracking changes with the scaling by less than the spread "
                               "over seeds"),
    "best-scaling-is-half": ("its best scaling is 50%", "its best scaling is not 50%",
                             "its best scaling is no measurably nearer 50% than not"),
    "scheduling-beats-time-invariant": (
        "its scheduled periodic model tracks better than a time-invariant one",
        "its scheduled periodic model does not track better than a time-invariant one",
        "its scheduled periodic model tracks no measurably better than a time-invariant one"),
    "scheduling-beats-averaged": (
        "its scheduled periodic model tracks better than the periodic model averaged over the "
        "period",
        "its scheduled periodic model tracks no better than the periodic model averaged over "
        "the period",
        "its scheduled periodic model tracks no measurably better than the periodic model "
        "averaged over the period"),
    "online-loop-helps": ("its online loop helps", "its online loop does not help",
                          "its online loop changes the tracking by less than the spread over "
                          "seeds"),
    "learning-beats-modified-structure": (
        "it tracks better than the modified method", "it does not track better than the "
        "modified method", "it tracks no measurably better than the modified method"),
    "error-grows-with-amplitude": (
        "the time-invariant design's error grows faster than the profile",
        "the time-invariant design's error does not grow faster than the profile",
        "the time-invariant design's error grows no measurably faster than the profile"),
}
#: The designs by the short key :func:`said` names them with.
KEYS = {"out": "paper-output", "in": "paper-input", "mod": "modified-structure",
        "learn": "learning", "rc": "low-order-rc", "base": "baseline"}
#: The claims by the short key :func:`said` names them with.
PARTS = {"pred": "periodic-model-predicts-better", "nose": "largest-difference-near-nose",
         "own": "lifted-stable", "val": "stable-on-validation-model",
         "it1": "iteration-1-improves", "it2": "iteration-2-improves",
         "two": "two-iterations-improve", "it1max": "iteration-1-improves-max",
         "twomax": "two-iterations-improve-max", "new": "new-model-predicts-better",
         "agree": "periodic-model-agrees-best", "s9": "larger-scaling-worsens",
         "half": "best-scaling-is-half", "lti": "scheduling-beats-time-invariant",
         "avg": "scheduling-beats-averaged", "online": "online-loop-helps",
         "beats": "learning-beats-modified-structure", "growth": "error-grows-with-amplitude"}
#: What a summary may say: ``"<design key>_<claim key>"`` -> (claim, design, said if it holds,
#: if it does not, if undecided) (:func:`ehlib.report.prose.claim_said`; :func:`said` makes the
#: clauses), for every claim the ledger tests for the design.
SAID = {f"{k}_{p}": (claim, design, *CLAUSES[claim])
        for k, design in KEYS.items() for p, claim in PARTS.items()
        if design in APPLIES[claim]}
#: The clauses the README, the introduction and chapter 8 quote (``tests/test_readme.py``).
SUMMARY = ("base_growth", "out_it1", "out_two", "out_own", "out_val", "in_it1", "in_two",
           "in_own", "in_val", "out_pred", "mod_it1", "mod_it2", "mod_two", "mod_lti",
           "mod_avg", "learn_two")


def said(table, name, mark="*", rig="as-built", with_size=True, detail=False):
    """The clause :data:`SAID` ``name`` as the ledger ``table``'s direction verdict on ``rig``
    says it, the verdict in brackets after it, wrapped in ``mark``
    (:func:`ehlib.report.prose.claim_said`): a plain sentence for the chapters. With ``detail``
    (the claims page, where each row is read one at a time) the brackets also hold, with
    ``with_size``, its size verdict (:func:`size_said`: a direction that holds is never said
    alone where the effect is smaller than the paper's), and for an undecided row about how
    many seeds would decide it (``seeds_to_decide``). A row whose verdict a last bit of
    rounding moves (``rounding`` "moves") is said as not decided, either way."""
    if name not in SAID:
        raise ValueError(f"name: expected one of {', '.join(SAID)}, got {name!r}")
    claim, design, holds, fails, undecided = SAID[name]
    r = lookup(table, claim, design, rig)
    if getattr(r, "rounding", "not run") == "moves":
        # a verdict that a last bit of rounding moves is not a finding: never said as decided
        moved = ("not decided: a last bit of rounding moves its verdict" if not detail else
                 f"not decided: under another rounding of the last bit its verdicts are "
                 f"{r.perturbed_direction} and {r.perturbed_size}, here {r.direction} and "
                 f"{r['size']}")
        return claim_said("undecided", holds, fails, undecided, mark=mark, size=moved)
    if not detail:
        return claim_said(r.direction, holds, fails, undecided, k=int(r.holds),
                          n=int(r.seeds), mark=mark)
    extra = size_said(r, mark) if with_size else ""
    if r.direction == "undecided":
        n = r.seeds_to_decide
        more = (f"about {n:.0f} seeds would decide it" if math.isfinite(n)
                else "more seeds would not decide it: its median lies on the threshold or "
                     "within its margin")
        extra = f"{more}; {extra}" if extra else more
    return claim_said(r.direction, holds, fails, undecided, k=int(r.holds), n=int(r.seeds),
                      mark=mark, size=extra)


#: Significant digits of the stored numbers: more than the page shows, fewer than the last
#: digits a machine's rounding would touch.
DIGITS = 6


#: The studies the ledger reads, and their runs under the rounding perturbation.
STUDY_FILES = ("seed_study.csv", "baseline_study.csv", "variant_study.csv", "open_choices.csv")
PERTURBED_FILES = tuple(n.replace(".csv", "_perturbed.csv") for n in STUDY_FILES)


def from_files(folder):
    """:func:`ledger` of the study CSVs in ``folder`` (``seed_study.csv``,
    ``baseline_study.csv`` and, if present, ``variant_study.csv``), with their runs under the
    rounding perturbation (:data:`PERTURBED_FILES`) where all of those are there; some of them
    only is an error naming the missing (scripts/rounding_study.py writes them)."""
    folder = pathlib.Path(folder)
    missing = [n for n in STUDY_FILES[:2] if not (folder / n).is_file()]
    if missing:
        raise ValueError(f"folder: {folder} has no {', '.join(missing)} (scripts/seed_study.py)")

    def read(names):
        return [csv_tables.read_frame(folder / n) if (folder / n).is_file() else None
                for n in names]

    studies = read(STUDY_FILES)
    if studies[3] is not None:                # the perturbed run holds the judged choices only
        studies[3] = studies[3][studies[3].seeds == "judge"]
    here = [(folder / n).is_file() for n, s, study in zip(PERTURBED_FILES, STUDY_FILES, studies)
            if s in STUDY_FILES[:2] or study is not None]
    if any(here) and not all(here):
        absent = [n for n in PERTURBED_FILES if not (folder / n).is_file()]
        raise ValueError(f"folder: {folder} has some of the perturbed studies but not "
                         f"{', '.join(absent)} (scripts/rounding_study.py)")
    perturbed = read(PERTURBED_FILES) if all(here) else None
    if perturbed is not None:
        perturbed = [p if s is not None else None for p, s in zip(perturbed, studies)]
    return ledger(*studies[:3], perturbed=perturbed, open_choices=studies[3])


def write(table, path):
    """Write the ledger to ``path`` (CSV, numbers to :data:`DIGITS` significant digits)."""
    table.to_csv(path, index=False, float_format=f"%.{DIGITS}g")


def load():
    """The committed ledger, ``data/claims.csv`` in :data:`ehlib.files.csv_tables.DATA_DIR` as it
    is when called (:func:`read`)."""
    return read(csv_tables.DATA_DIR / "claims.csv")


def read(path):
    """The ledger from ``path``, checked: the columns of :data:`COLUMNS`, every direction one of
    :data:`DIRECTIONS`, every size one of :data:`SIZES`, every claim one of :data:`CLAIMS` at
    the revision in force; an error naming the file otherwise."""
    table = csv_tables.read_frame(path)
    if tuple(table.columns) != COLUMNS:
        raise ValueError(f"{path}: expected the columns {', '.join(COLUMNS)}, got "
                         f"{', '.join(table.columns)}")
    bad = (sorted(set(table.direction) - set(DIRECTIONS)) + sorted(set(table["size"]) - set(SIZES))
           + sorted(set(table.claim) - set(CLAIMS)) + sorted(set(table.rounding) - set(ROUNDING)))
    if bad:
        raise ValueError(f"{path}: unknown verdicts or claims: {bad}")
    stale = sorted({c for c, rev in zip(table.claim, table.revision) if rev != CLAIMS[c].revision})
    if stale:
        raise ValueError(f"{path}: written under an older revision of the criteria of "
                         f"{', '.join(stale)} (data/criteria.csv): run scripts/claims.py")
    return table
