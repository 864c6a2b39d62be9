"""The claims ledger: each claim of the paper, its criterion, its evidence over seeds, a verdict.

A claim is tested on a *paired per-seed quantity* ``q``: for each seed, one number computed from
that seed's runs (a ratio of two errors of the same seed, a spectral radius, ...), and a
threshold that ``q`` must be on one side of for the claim to hold on that seed. The criterion is
written here, in code, before any study is read; :func:`ledger` then computes, for each claim
and design (and rig variant), over the seeds of the studies:

* ``holds``: the number of seeds on which the criterion holds;
* ``median`` of ``q`` and its 95% bootstrap interval ``ci_low``, ``ci_high`` (the percentile
  interval of the median over :data:`RESAMPLES` resamples of the seeds, with a generator seeded
  from the row's name, so that the interval is the same on every run);
* ``verdict``, by one rule for every row (:func:`verdict`):

  - ``holds``: the whole interval lies on the claim's side of the threshold, and the criterion
    holds on at least :data:`MOST` of the seeds;
  - ``holds in part``: the whole interval lies on the claim's side, on fewer seeds than that;
  - ``does not hold``: the whole interval lies on the other side (the threshold included);
  - ``undecided``: the interval reaches across the threshold: within the spread over seeds the
    numbers do not decide.

A seed whose run gave no result (an iteration that failed on the rig) counts as a seed on which
the claim does not hold, with ``q`` infinitely far on the failing side.

``scripts/claims.py`` writes the ledger to ``data/claims.csv`` from the study CSVs; the book's
*Claims ledger* page shows it, and the chapters glue its verdicts.
"""
from __future__ import annotations

import pathlib
import zlib
from math import comb
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..files import csv_tables
from ..rig import cam
from .prose import claim_said
from .prose import count as count_words

#: Bootstrap resamples of the median's interval.
RESAMPLES = 10000
#: The interval's coverage.
LEVEL = 0.95
#: "holds" needs the criterion to hold on at least this share of the seeds (else "holds in part").
MOST = 0.9
#: The verdicts, in the order the rule tries them.
VERDICTS = ("holds", "holds in part", "does not hold", "undecided")
#: The ledger's columns, in order.
COLUMNS = ("claim", "design", "rig", "criterion", "seeds", "holds", "median", "ci_low", "ci_high",
           "verdict", "paper", "evidence")


@dataclass(frozen=True)
class Claim:
    """One claim: its id, the paper's words (or, beyond the paper, ours), where it is said, and
    the criterion: the per-seed quantity (``quantity``, text), the side (``"<"``, ``"<="``,
    ``">"``) of the ``threshold`` on which it holds, and the paper's own value of the quantity
    where the paper gives one."""

    id: str
    statement: str
    source: str
    quantity: str
    side: str
    threshold: float
    paper: float = float("nan")

    @property
    def criterion(self):
        """The criterion as the ledger writes it."""
        return f"{self.quantity} {self.side} {self.threshold:g}"


def _ratio(a, b):
    return a / b


CLAIMS = {c.id: c for c in (
    Claim("periodic-model-predicts-better",
          "the identified periodic model provides better prediction errors than the "
          "time-invariant model", "Section 6, Figure 4",
          "held-out one-step prediction error, periodic / time-invariant model of the same order "
          "(iteration 1, mean RMS over the period, on the independent validation run)", "<", 1.0),
    Claim("largest-difference-near-nose",
          "the biggest difference can be seen near the peak amplitude (j = 80), the position of "
          "greatest acceleration", "Section 6, Figure 4",
          "distance in points from the cam's nose of the point where the time-invariant model's "
          "prediction error exceeds the periodic one's most (iteration 1, fitting data)",
          "<=", float(cam.NEAR_NOSE), 0.0),
    Claim("lifted-stable",
          "stability of the periodic control system is confirmed on the lifted system",
          "Sections 5-7, eq. (16)",
          "largest over the two iterations of the lifted spectral radius of the design's loop "
          "on its own model (eq. 16; for learning, the trial map's radius)", "<", 1.0, 0.98),
    Claim("stable-on-validation-model",
          "(beyond the paper) the design is stable on a model identified from an independent "
          "run about the same nominal", "chapters 6-7",
          "largest over the two iterations of the same radius on the validation model (for "
          "learning, its certificate within the band)", "<", 1.0),
    Claim("iteration-1-improves",
          "the first iteration improves the tracking (Table 1: 410/95 -> 190/50 µm)", "Table 1",
          "RMS error of the first iteration's result / RMS error of the nominal input measured "
          "afresh (the decision's two measurements)", "<", 1.0, 50 / 95),
    Claim("iteration-2-improves",
          "the second iteration improves the tracking further (Table 1: 190/50 -> 125/22 µm)",
          "Table 1",
          "RMS error of the second iteration's result / RMS error of the nominal input in force "
          "after the first, measured afresh", "<", 1.0, 22 / 50),
    Claim("two-iterations-improve",
          "after two iterations the tracking is better than the time-invariant baseline's "
          "(Table 1: 410/95 -> 125/22 µm)", "Table 1",
          "RMS error of the nominal in force after two iterations / the baseline's", "<", 1.0,
          22 / 95),
    Claim("new-model-predicts-better",
          "the new identified periodic model provides smaller prediction errors than the "
          "periodic model from the first iteration", "Section 7, Figure 6",
          "held-out one-step prediction error of a model of the first iteration's structure "
          "fitted about the second nominal / the first iteration's model (on the second "
          "iteration's validation run)", "<", 1.0),
    Claim("nonrepeatable-falls",
          "the non-repeatable part of the error falls from the first iteration to the second "
          "(12 -> 6 µm)", "Sections 6-7",
          "non-repeatable RMS of the second iteration's result / of the first's", "<", 1.0,
          6 / 12),
    Claim("scheduling-beats-time-invariant",
          "controllers from the linear periodic model, gain scheduled, track better than from a "
          "time-invariant model", "Sections 1, 5",
          "RMS error after two iterations with the periodic model / with a time-invariant model "
          "re-identified about each nominal (same seed, same design otherwise)", "<", 1.0),
    Claim("scheduling-beats-averaged",
          "the gain scheduling along the period is what helps, not only the re-identification",
          "Sections 1, 5",
          "RMS error after two iterations with the periodic model / with the periodic model "
          "averaged over the period (same seed, same design otherwise)", "<", 1.0),
    Claim("error-grows-with-amplitude",
          "the time-invariant design's tracking worsens for the larger profiles faster than "
          "their size (180 -> 410 µm for 9.6 -> 11.4 mm): the system is nonlinear", "Section 3",
          "the baseline's maximum error on the 11.4 mm profile / on the 9.6 mm one, over the "
          "ratio of the lifts (11.4 / 9.6)", ">", 1.0,
          (410 / 180) / (cam.AMPLITUDES_MM[-1] / cam.AMPLITUDES_MM[0])),
    Claim("online-loop-helps",
          "(beyond the paper) running the learnt input with the online loop (L2) tracks better "
          "than holding it fixed", "chapter 8",
          "RMS error after two iterations with the online loop / held fixed", "<", 1.0),
    Claim("learning-beats-paper-method",
          "(beyond the paper) learning from the measured error tracks better than the paper's "
          "method with its structure chosen from data", "chapter 8",
          "RMS error after two iterations, headline design / the paper's method with its "
          "structure chosen from data", "<", 1.0),
)}

#: Which designs each claim is tested for. The scheduling claims pair a design with its
#: ablation (``PAIRS``); the amplitude claim is of the baseline.
MAIN = ("paper-output", "paper-input", "modified-structure", "learning")
APPLIES = {"periodic-model-predicts-better": MAIN, "largest-difference-near-nose": MAIN,
           "lifted-stable": MAIN, "stable-on-validation-model": MAIN,
           "iteration-1-improves": MAIN, "iteration-2-improves": MAIN,
           "two-iterations-improve": MAIN, "new-model-predicts-better": MAIN,
           "nonrepeatable-falls": MAIN,
           "scheduling-beats-time-invariant": ("paper-output", "paper-input", "modified-structure",
                                               "low-order-rc", "learning"),
           "scheduling-beats-averaged": ("paper-output", "paper-input", "modified-structure",
                                         "low-order-rc", "learning"),
           "error-grows-with-amplitude": ("baseline",),
           "online-loop-helps": ("learning",), "learning-beats-paper-method": ("learning",)}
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
         "learning-beats-paper-method": {"learning": "modified-structure"}}
#: The claims of the paper's Sections 3-7 about one design's iterations, in the ledger's order.
ITERATION_CLAIMS = ("periodic-model-predicts-better", "largest-difference-near-nose",
                    "lifted-stable", "stable-on-validation-model", "iteration-1-improves",
                    "iteration-2-improves", "two-iterations-improve", "new-model-predicts-better",
                    "nonrepeatable-falls")
#: The claims tested on the rig variants too (from the variant study's designs).
ON_VARIANTS = ("periodic-model-predicts-better", "largest-difference-near-nose",
               "iteration-1-improves", "iteration-2-improves", "two-iterations-improve",
               "nonrepeatable-falls", "error-grows-with-amplitude")


# --------------------------------------------------------------------------------------------
# The per-seed quantities

def _stage(rows, stage, column):
    """``column`` of ``stage`` per seed (a Series indexed by seed)."""
    g = rows[rows.stage == stage]
    if g.seed.duplicated().any():
        raise ValueError(f"rows: seed repeated for stage {stage!r}")
    return g.set_index("seed")[column].astype(float)


def per_seed(claim, rows, paired=None, baseline=None):
    """The per-seed quantity ``q`` of ``claim`` (a Series indexed by seed).

    ``rows`` are one design's study rows (``stage`` and the columns of
    :func:`ehlib.studies.jobs.study_rows`), ``paired`` the rows of the design it is compared with
    (:data:`PAIRS`), ``baseline`` the baseline study's rows of the rig (for the amplitude claim).
    """
    c = claim if isinstance(claim, Claim) else CLAIMS[claim]
    it1, it2 = "iteration 1", "iteration 2"
    if c.id == "periodic-model-predicts-better":
        q = _stage(rows, it1, "pe_periodic_um") / _stage(rows, it1, "pe_lti_um")
    elif c.id == "largest-difference-near-nose":
        j = _stage(rows, it1, "pe_gap_point")
        q = pd.Series(cam.distance_to_nose(j.to_numpy()), index=j.index)
    elif c.id in ("lifted-stable", "stable-on-validation-model"):
        r = rows[rows.stage != "nominal"]
        if c.id == "lifted-stable":
            radius = r["spectral_radius"]
        else:                                # a learning design's certificate where it has one
            radius = r["certificate_radius"].fillna(r["validation_spectral_radius"])
        q = radius.astype(float).groupby(r["seed"]).agg(
            lambda v: np.inf if v.isna().any() else v.max())
    elif c.id == "iteration-1-improves":
        q = _stage(rows, it1, "candidate_rms_um") / _stage(rows, it1, "check_rms_um")
    elif c.id == "iteration-2-improves":
        q = _stage(rows, it2, "candidate_rms_um") / _stage(rows, it2, "check_rms_um")
    elif c.id == "two-iterations-improve":
        q = _stage(rows, it2, "rms_error_um") / _stage(rows, "nominal", "rms_error_um")
    elif c.id == "new-model-predicts-better":
        q = _stage(rows, it2, "pe_refit_um") / _stage(rows, it2, "pe_previous_um")
    elif c.id == "nonrepeatable-falls":
        q = (_stage(rows, it2, "candidate_nonrepeatable_um")
             / _stage(rows, it1, "candidate_nonrepeatable_um"))
    elif c.id in PAIRS:
        if paired is None:
            raise ValueError(f"paired: claim {c.id!r} compares two designs; give the rows of "
                             "the second")
        a, b = _stage(rows, it2, "rms_error_um"), _stage(paired, it2, "rms_error_um")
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
    else:                                    # pragma: no cover - every claim is listed above
        raise ValueError(f"claim: no quantity for {c.id!r}")
    q = pd.Series(q, dtype=float).sort_index()
    # a seed without a result fails the claim: infinitely far on the failing side
    return q.fillna(-np.inf if c.side == ">" else np.inf)


# --------------------------------------------------------------------------------------------
# The interval and the verdict

def _holds(q, side, threshold):
    q = np.asarray(q, dtype=float)
    return {"<": q < threshold, "<=": q <= threshold, ">": q > threshold}[side]


def bootstrap_interval(q, name, resamples=RESAMPLES, level=LEVEL):
    """The percentile bootstrap interval ``(low, high)`` of the median of ``q`` over
    ``resamples`` resamples of its entries with replacement; the generator is seeded from
    ``name`` (CRC-32), so the same row gives the same interval on every run."""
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


def verdict(ci_low, ci_high, holds, seeds, side, threshold):
    """The one rule (module docstring): ``holds`` / ``holds in part`` when the whole interval
    is on the claim's side of ``threshold`` (``holds`` needs the criterion on at least
    :data:`MOST` of the ``seeds``), ``does not hold`` when it is wholly on the other side (the
    threshold itself included), ``undecided`` otherwise.

    >>> from ehlib.report.ledger import verdict
    >>> verdict(0.5, 0.8, 19, 20, "<", 1.0), verdict(0.5, 0.8, 15, 20, "<", 1.0)
    ('holds', 'holds in part')
    >>> verdict(1.0, 1.2, 2, 20, "<", 1.0), verdict(0.9, 1.1, 10, 20, "<", 1.0)
    ('does not hold', 'undecided')
    >>> verdict(1.2, 1.9, 20, 20, ">", 1.0)
    'holds'
    """
    if side not in ("<", "<=", ">"):
        raise ValueError(f"side: expected '<', '<=' or '>', got {side!r}")
    if not ci_low <= ci_high:
        raise ValueError(f"ci_low: must not exceed ci_high, got {ci_low!r} > {ci_high!r}")
    if int(seeds) != seeds or seeds < 1 or int(holds) != holds or not 0 <= holds <= seeds:
        raise ValueError(f"holds: expected 0 <= holds <= seeds, got {holds!r} of {seeds!r}")
    inside = {"<": ci_high < threshold, "<=": ci_high <= threshold, ">": ci_low > threshold}[side]
    outside = {"<": ci_low >= threshold, "<=": ci_low > threshold,
               ">": ci_high <= threshold}[side]
    if inside:
        return "holds" if holds >= MOST * seeds else "holds in part"
    if outside:
        return "does not hold"
    return "undecided"


def row(claim, design, rig, q, evidence):
    """One ledger row (a dict of :data:`COLUMNS`) from the per-seed quantity ``q``."""
    c = claim if isinstance(claim, Claim) else CLAIMS[claim]
    q = pd.Series(q, dtype=float)
    low, high = bootstrap_interval(q.to_numpy(), f"{c.id}|{design}|{rig}")
    holds = int(_holds(q, c.side, c.threshold).sum())
    return {"claim": c.id, "design": design, "rig": rig, "criterion": c.criterion,
            "seeds": int(q.size), "holds": holds, "median": float(np.median(q)),
            "ci_low": low, "ci_high": high,
            "verdict": verdict(low, high, holds, q.size, c.side, c.threshold),
            "paper": c.paper, "evidence": evidence}


# --------------------------------------------------------------------------------------------
# The ledger

def _design_rows(study, design):
    rows = study[study.design == design]
    if rows.empty:
        raise ValueError(f"study: no rows of the design {design!r}")
    return rows


def ledger(seed_study, baseline_study, variant_study=None):
    """The ledger as a DataFrame of :data:`COLUMNS`, one row per claim, design and rig, in the
    order of :data:`CLAIMS` (the as-built rig first).

    ``seed_study`` (``data/seed_study.csv``) gives the as-built rows; ``baseline_study``
    (``data/baseline_study.csv``) the amplitude claim on every rig in it; ``variant_study``
    (``data/variant_study.csv``, optional) the claims of :data:`ON_VARIANTS` on every rig
    variant but the as-built one, which the seed study covers with the same runs.
    """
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
            q = per_seed(c, _design_rows(seed_study, design), paired=paired)
            out.append(row(c, design, "as-built", q, "seed_study.csv"))
        if variant_study is None or cid not in ON_VARIANTS:
            continue
        for rig, v in variant_study.groupby("variant", sort=False):
            for design in (d for d in designs if rig != "as-built" and d in set(v.design)):
                out.append(row(c, design, rig, per_seed(c, _design_rows(v, design)),
                               "variant_study.csv"))
    return pd.DataFrame(out, columns=list(COLUMNS))


def lookup(table, claim, design, rig="as-built"):
    """The ledger row of ``claim``, ``design`` and ``rig`` (a Series); an error naming what is
    missing when there is none."""
    hit = table[(table.claim == claim) & (table.design == design) & (table.rig == rig)]
    if len(hit) != 1:
        raise ValueError(f"claim: no single ledger row for ({claim!r}, {design!r}, {rig!r})")
    return hit.iloc[0]


def verdicts(table, design, rig="as-built", pct=True, count=True, **ids):
    """The ledger rows of ``design`` (on ``rig``) named for the prose: for each ``key=claim`` of
    ``ids``, ``key`` (the verdict), ``key_median`` and, with ``pct``, ``key_pct`` (the median in
    per cent), with ``count``, ``key_count`` (on how many seeds the criterion holds, in words).
    A dict, for :func:`ehlib.report.tables.glue_numbers`."""
    out = {}
    for key, claim in ids.items():
        r = lookup(table, claim, design, rig)
        out.update({key: r.verdict, f"{key}_median": r["median"]})
        if pct:
            out[f"{key}_pct"] = 100 * r["median"]
        if count:
            out[f"{key}_count"] = count_words(r.holds, r.seeds)
    return out


def rigs_where(table, claim, design, rigs, ok=("holds", "holds in part")):
    """On which of ``rigs`` the claim's verdict for ``design`` is one of ``ok``, in words: "all 4
    rigs", or a count with the rigs named (each that holds only in part said so)."""
    rows = table[(table.claim == claim) & (table.design == design)].set_index("rig").verdict
    rigs = list(rigs)
    good = [r for r in rigs if rows.get(r) in ok]
    named = [r if rows[r] == "holds" else f"{r} in part" for r in good]
    listed = len(good) not in (0, len(rigs)) or any(rows[r] != "holds" for r in good)
    return count_words(len(good), len(rigs), "rigs") + (f" ({', '.join(named)})" if listed else "")


#: What the book's summaries (the introduction, chapter 8, the README) say of a claim, by its
#: verdict: name -> (claim, design, said if it holds, if it does not, if undecided)
#: (:func:`ehlib.report.prose.claim_said`; :func:`said` makes the clauses).
SAID = {
    "growth": ("error-grows-with-amplitude", "baseline",
               "the time-invariant design's error grows faster than the profile",
               "the time-invariant design's error does not grow faster than the profile",
               "the time-invariant design's error grows no measurably faster than the profile"),
    "pred": ("periodic-model-predicts-better", "modified-structure",
             "the periodic model predicts the rig better than a time-invariant one on data neither "
             "was fitted to",
             "the periodic model does not predict the rig better than a time-invariant one on data "
             "neither was fitted to",
             "the periodic model predicts the rig no measurably better than a time-invariant one "
             "on data neither was fitted to"),
    "new": ("new-model-predicts-better", "modified-structure",
            "with the structure chosen from data, a model identified about the improved "
            "trajectory predicts better than the previous one",
            "with the structure chosen from data, a model identified about the improved "
            "trajectory does not predict better than the previous one",
            "with the structure chosen from data, a model identified about the improved "
            "trajectory predicts no measurably better than the previous one"),
    "it1": ("iteration-1-improves", "modified-structure", "the first iteration improves the tracking",
            "the first iteration does not improve the tracking",
            "the first iteration changes the tracking by less than the spread over seeds"),
    "it2": ("iteration-2-improves", "modified-structure", "the second improves it further",
            "the second does not improve it further",
            "the second changes it by less than the spread over seeds"),
    "lti": ("scheduling-beats-time-invariant", "modified-structure",
            "the scheduled periodic model tracks better than a time-invariant one",
            "the scheduled periodic model does not track better than a time-invariant one",
            "the scheduled periodic model tracks no measurably better than a time-invariant one"),
    "avg": ("scheduling-beats-averaged", "modified-structure",
            "better than the periodic model averaged over the period",
            "no better than the periodic model averaged over the period",
            "no measurably better than the periodic model averaged over the period"),
    "fix_own": ("lifted-stable", "paper-output", "it is stable on its own model",
                "it is unstable on its own model",
                "its radius on its own model is too close to 1 to tell"),
    "fix_val": ("stable-on-validation-model", "paper-output",
                "it is stable on a model identified from an independent run",
                "it is unstable on a model identified from an independent run",
                "its radius on a model identified from an independent run is too close to 1 to tell"),
    "fix_two": ("two-iterations-improve", "paper-output",
                "its two iterations improve on the baseline",
                "its two iterations do not improve on the baseline",
                "its two iterations change the baseline's error by less than the spread over seeds"),
}


def said(table, name, mark="*"):
    """The clause :data:`SAID` ``name`` as the ledger ``table``'s verdict says it, the verdict
    in brackets after it, wrapped in ``mark`` (:func:`ehlib.report.prose.claim_said`)."""
    if name not in SAID:
        raise ValueError(f"name: expected one of {', '.join(SAID)}, got {name!r}")
    claim, design, holds, fails, undecided = SAID[name]
    r = lookup(table, claim, design)
    return claim_said(r.verdict, holds, fails, undecided, k=int(r.holds), n=int(r.seeds),
                      mark=mark)


#: Significant digits of the stored numbers: more than the page shows, fewer than the last
#: digits a machine's rounding would touch.
DIGITS = 6


def from_files(folder):
    """:func:`ledger` of the study CSVs in ``folder`` (``seed_study.csv``,
    ``baseline_study.csv`` and, if present, ``variant_study.csv``)."""
    folder = pathlib.Path(folder)
    missing = [n for n in ("seed_study.csv", "baseline_study.csv") if not (folder / n).is_file()]
    if missing:
        raise ValueError(f"folder: {folder} has no {', '.join(missing)} (scripts/seed_study.py)")
    read = lambda name: csv_tables.read_frame(folder / name)  # noqa: E731
    variants = read("variant_study.csv") if (folder / "variant_study.csv").is_file() else None
    return ledger(read("seed_study.csv"), read("baseline_study.csv"), variants)


def write(table, path):
    """Write the ledger to ``path`` (CSV, numbers to :data:`DIGITS` significant digits)."""
    table.to_csv(path, index=False, float_format=f"%.{DIGITS}g")


def load():
    """The committed ledger, ``data/claims.csv`` in :data:`ehlib.files.csv_tables.DATA_DIR` as it is when
    called (:func:`read`)."""
    return read(csv_tables.DATA_DIR / "claims.csv")


def read(path):
    """The ledger from ``path``, checked: the columns of :data:`COLUMNS`, every verdict one of
    :data:`VERDICTS`, every claim one of :data:`CLAIMS`; an error naming the file otherwise."""
    table = csv_tables.read_frame(path)
    if tuple(table.columns) != COLUMNS:
        raise ValueError(f"{path}: expected the columns {', '.join(COLUMNS)}, got "
                         f"{', '.join(table.columns)}")
    bad = sorted(set(table.verdict) - set(VERDICTS)) + sorted(set(table.claim) - set(CLAIMS))
    if bad:
        raise ValueError(f"{path}: unknown verdicts or claims: {bad}")
    return table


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
    cdf = np.cumsum([comb(n, i) for i in range(n + 1)]) / 2.0 ** n
    k = 0
    while k + 1 <= n // 2 and cdf[k] <= (1 - level) / 2:   # P(B <= k) = P(B < k + 1)
        k += 1
    if k == 0:
        return float(q[0]), float(q[-1]), float(1 - 2 * 0.5 ** n)
    coverage = 1 - 2 * cdf[k - 1]
    return float(q[k - 1]), float(q[n - k]), float(coverage)
