"""The claims ledger (ehlib.report.ledger, data/claims.csv, data/criteria.csv): the rules, the
intervals, the quantities, the criteria file, and the committed ledger against the studies it
is computed from."""
import math

import numpy as np
import pandas as pd
import pytest

from ehlib.core import stability
from ehlib.files.csv_tables import DATA_DIR
from ehlib.report import ledger


def _read(name):
    return pd.read_csv(DATA_DIR / name, keep_default_na=False, na_values=[""])


# --------------------------------------------------------------------------------------------
# the direction rule

@pytest.mark.parametrize("low, high, holds, expected", [
    (0.5, 0.99, 18, "holds"),            # 18 of 20 is MOST (0.9) exactly
    (0.5, 0.99, 17, "holds in part"),
    (0.5, 1.0, 20, "undecided"),         # the threshold itself is not on the claim's side
    (1.0, 1.3, 0, "does not hold"),      # ... it is on the other
    (0.99, 1.3, 3, "undecided"),
])
def test_the_rule_at_each_edge_for_a_claim_below_its_threshold(low, high, holds, expected):
    assert ledger.direction(low, high, holds, 20, "<", 1.0) == expected


def test_the_rule_for_the_other_sides():
    assert ledger.direction(0.0, 20.0, 20, 20, "<=", 20.0) == "holds"
    assert ledger.direction(20.5, 30.0, 0, 20, "<=", 20.0) == "does not hold"
    assert ledger.direction(1.01, 2.0, 20, 20, ">", 1.0) == "holds"
    assert ledger.direction(0.5, 1.0, 0, 20, ">", 1.0) == "does not hold"
    assert ledger.direction(0.9, 1.1, 12, 20, ">", 1.0) == "undecided"


def test_the_rule_tries_its_verdicts_in_order():
    args = (0.97, 1.02, 5, 20, "<", 1.0)
    assert ledger.direction(*args, equivalence=0.05) == "no material effect"
    assert ledger.direction(*args, equivalence=0.05, premise=0.4) == "not applicable"
    assert ledger.direction(*args, equivalence=0.05, premise=0.5) == "no material effect"
    assert ledger.direction(*args, equivalence=0.05, untestable="why") == "not testable here"
    assert ledger.direction(*args) == "undecided"
    # an interval that reaches outside the equivalence margin is judged on its side as before
    assert ledger.direction(0.90, 0.97, 20, 20, "<", 1.0, equivalence=0.05) == "holds"
    assert ledger.direction(0.94, 1.01, 20, 20, "<", 1.0, equivalence=0.05) == "undecided"


def test_a_stability_margin_leaves_radii_near_one_undecided():
    m = stability.MARGIN
    assert ledger.direction(0.9, 0.97, 20, 20, "<", 1.0, margin=m) == "holds"
    assert ledger.direction(0.9, 0.99, 20, 20, "<", 1.0, margin=m) == "undecided"
    assert ledger.direction(0.99994, 0.99995, 20, 20, "<", 1.0, margin=m) == "undecided"
    assert ledger.direction(1.01, 1.5, 0, 20, "<", 1.0, margin=m) == "undecided"
    assert ledger.direction(1.03, 1.5, 0, 20, "<", 1.0, margin=m) == "does not hold"


@pytest.mark.parametrize("kwargs, name", [
    (dict(side="=="), "side"), (dict(ci_low=2.0), "ci_low"), (dict(holds=21), "holds"),
    (dict(holds=1.5), "holds"), (dict(seeds=0, holds=0), "holds"), (dict(margin=-0.1), "margin"),
    (dict(premise=1.5), "premise")])
def test_the_rule_refuses_bad_arguments(kwargs, name):
    args = dict(ci_low=0.5, ci_high=0.8, holds=19, seeds=20, side="<", threshold=1.0)
    args.update(kwargs)
    with pytest.raises(ValueError, match=f"^{name}:"):
        ledger.direction(**args)


# --------------------------------------------------------------------------------------------
# the size rule

def test_the_size_compares_the_papers_one_run_with_our_single_runs():
    q = [0.40, 0.48, 0.55, 0.61]
    assert ledger.size(q, 0.53) == "matches the paper"
    assert ledger.size(q, 0.40) == "matches the paper"           # the range's ends included
    assert ledger.size(q, 0.23) == "above the paper's value"
    assert ledger.size(q, 0.70) == "below the paper's value"
    assert ledger.size(q, math.nan) == "not comparable"
    assert ledger.size(q, 0.53, "not testable here") == "not comparable"
    assert ledger.size([0.5, np.inf], 0.53) == "matches the paper"  # a failed seed: no result
    assert ledger.smaller_than_paper("<", "above the paper's value")
    assert ledger.smaller_than_paper(">", "below the paper's value")
    assert not ledger.smaller_than_paper("<", "below the paper's value")
    with pytest.raises(ValueError, match="^verdict:"):
        ledger.size(q, 0.5, "reproduces")


# --------------------------------------------------------------------------------------------
# the intervals

def test_the_exact_interval_is_at_the_binomial_ranks():
    low, high, coverage = ledger.median_interval(np.arange(1, 21)[::-1])
    assert (low, high) == (6.0, 15.0)
    # P(6 <= B(20, 1/2) <= 14): the ranks 6 and 15 bracket the median with that probability
    exact = sum(math.comb(20, i) for i in range(6, 15)) / 2 ** 20
    assert coverage == pytest.approx(exact) and coverage >= ledger.LEVEL
    assert ledger.median_interval([3.0, 1.0]) == (1.0, 3.0, 0.5)
    assert ledger.median_interval(np.r_[np.full(19, 0.5), np.inf])[:2] == (0.5, 0.5)


def test_the_exact_interval_covers_the_median_at_least_as_often_as_it_says():
    """Against the known median of a lognormal (1): the exact interval's coverage is at least
    its nominal 95.9% up to sampling (600 samples of 20), unlike the percentile bootstrap."""
    rng = np.random.default_rng(7)
    samples = rng.lognormal(size=(600, 20))
    hits = sum(low <= 1.0 <= high for low, high, _ in map(ledger.median_interval, samples))
    assert hits / 600 >= 0.935          # 95.9% nominal; 3 standard errors below it


def test_the_bootstrap_interval_is_the_same_on_every_run_and_brackets_the_median():
    q = np.random.default_rng(1).lognormal(size=20)
    a = ledger.bootstrap_interval(q, "x|y|z")
    assert a == ledger.bootstrap_interval(q, "x|y|z")
    assert a[0] <= np.median(q) <= a[1]
    assert ledger.bootstrap_interval(np.ones(20), "c") == (1.0, 1.0)


@pytest.mark.parametrize("q, kwargs, name", [
    ([1.0], {}, "q"), ([1.0, np.nan], {}, "q"), ([1.0, 2.0], dict(resamples=10), "resamples"),
    ([1.0, 2.0], dict(level=1.0), "level")])
def test_the_intervals_refuse_bad_arguments(q, kwargs, name):
    with pytest.raises(ValueError, match=f"^{name}:"):
        ledger.bootstrap_interval(np.array(q), "n", **kwargs)
    if name != "resamples":
        with pytest.raises(ValueError, match=f"^{name}:"):
            ledger.median_interval(np.array(q), **kwargs)


def test_seeds_to_decide_grows_as_the_median_nears_the_threshold():
    rng = np.random.default_rng(3)
    spread = rng.normal(size=20)
    spread = (spread - np.median(spread)) * 0.1
    near, far = ledger.seeds_to_decide(0.97 + spread, "iteration-2-improves"), \
        ledger.seeds_to_decide(0.80 + spread, "iteration-2-improves")
    assert far is not None and near is not None and far < near
    assert ledger.seeds_to_decide(np.r_[spread, 0.0] + 1.0, "online-loop-helps") is not None


# --------------------------------------------------------------------------------------------
# the criteria file

def test_every_claim_has_its_criterion_and_every_revision_a_reason():
    rows = pd.read_csv(DATA_DIR / "criteria.csv", keep_default_na=False)
    assert set(rows.claim) == set(ledger.QUANTITIES) == set(ledger.CLAIMS)
    assert (rows.reason.str.len() > 20).all()
    latest = rows.groupby("claim").revision.max()
    assert all(ledger.CLAIMS[c].revision == r for c, r in latest.items())
    # the stability claims use the margin `design` refuses a radius by
    assert ledger.CLAIMS["lifted-stable"].margin == stability.MARGIN
    assert ledger.CLAIMS["stable-on-validation-model"].margin == stability.MARGIN
    assert ledger.CLAIMS["nonrepeatable-falls"].untestable


@pytest.mark.parametrize("edit, message", [
    (lambda t: t.assign(side=["=="] + list(t.side[1:])), "line 2: side"),
    (lambda t: t.drop(index=0), "revision: expected 1"),
    (lambda t: t.assign(date=["2027-01-01"] + list(t.date[1:])), "line 3: date"),
    (lambda t: t[t.claim != "best-scaling-is-half"], "no criterion for best-scaling-is-half"),
    (lambda t: t.assign(claim=["reproduces"] + list(t.claim[1:])), "claim: no quantity"),
    (lambda t: t.assign(threshold=["one"] + list(t.threshold[1:])), "threshold"),
    (lambda t: t.assign(testable=["no"] + list(t.testable[1:])), "testable"),
    (lambda t: t.assign(premise=["improved"] + list(t.premise[1:])), "premise"),
    (lambda t: t.assign(reason=[""] + list(t.reason[1:])), "reason: empty"),
    (lambda t: t.drop(columns="counts"), "expected the columns"),
])
def test_a_hand_edited_criteria_file_is_refused(tmp_path, edit, message):
    table = pd.read_csv(DATA_DIR / "criteria.csv", keep_default_na=False, dtype=str)
    path = tmp_path / "criteria.csv"
    edit(table).to_csv(path, index=False)
    with pytest.raises(ValueError, match=message):
        ledger.read_criteria(path)


# --------------------------------------------------------------------------------------------
# the per-seed quantities, by hand

def _rows(seed, **stages):
    """Study rows of one seed: ``stages`` maps a stage to its columns."""
    return [dict(seed=seed, stage=stage, **cols) for stage, cols in stages.items()]


def test_an_iteration_improves_by_its_result_against_the_fresh_measurement():
    rows = pd.DataFrame(
        _rows(0, **{"iteration 1": dict(candidate_rms_um=30.0, check_rms_um=60.0, accepted=True)})
        + _rows(1, **{"iteration 1": dict(candidate_rms_um=70.0, check_rms_um=60.0,
                                          accepted=False)})
        + _rows(2, **{"iteration 1": dict(candidate_rms_um=np.nan, check_rms_um=60.0,
                                          accepted=False)})
        + _rows(3, **{"iteration 1": dict(candidate_rms_um=58.0, check_rms_um=60.0,
                                          accepted=False)}))       # a drop within the noise
    q = ledger.per_seed("iteration-1-improves", rows)
    assert q.tolist() == [0.5, 70 / 60, np.inf, 58 / 60]          # no result: fails
    r = ledger.row("iteration-1-improves", "d", "as-built", q, "test", rows)
    assert (r["holds"], r["seeds"]) == (1, 4)                      # only the accepted counts
    assert r["median"] == pytest.approx(np.median(q))
    with pytest.raises(ValueError, match="^rows:"):
        ledger.row("iteration-1-improves", "d", "as-built", q, "test")


def test_stability_takes_the_larger_radius_of_the_two_iterations_and_a_certificate_first():
    stages = dict(nominal=dict(spectral_radius=np.nan, validation_spectral_radius=np.nan,
                               certificate_radius=np.nan, online_validation_radius=np.nan),
                  **{"iteration 1": dict(spectral_radius=0.9, validation_spectral_radius=35.0,
                                         certificate_radius=np.nan,
                                         online_validation_radius=0.7),
                     "iteration 2": dict(spectral_radius=0.95, validation_spectral_radius=0.5,
                                         certificate_radius=0.99,
                                         online_validation_radius=0.8)})
    rows = pd.DataFrame(_rows(0, **stages)).assign(design="paper-output")
    assert ledger.per_seed("lifted-stable", rows).tolist() == [0.95]
    assert ledger.per_seed("stable-on-validation-model", rows).tolist() == [35.0]
    # a learning design: its online loop's radius (its trial map contracts by construction)
    assert ledger.per_seed("lifted-stable", rows.assign(design="learning")).tolist() == [0.8]


def test_the_nose_distance_wraps_around_the_period():
    rows = pd.DataFrame(_rows(0, **{"iteration 1": dict(pe_gap_point=82)})
                        + _rows(1, **{"iteration 1": dict(pe_gap_point=199)})
                        + _rows(2, **{"iteration 1": dict(pe_gap_point=np.nan)}))
    assert ledger.per_seed("largest-difference-near-nose", rows).tolist() == [2.0, 81.0, np.inf]


def test_figure_9s_claims_from_each_scalings_rms():
    def stage(s25, s50, s75, s100):
        return dict(rms_s25_um=s25, rms_s50_um=s50, rms_s75_um=s75, rms_s100_um=s100)
    rows = pd.DataFrame(
        _rows(0, **{"iteration 1": stage(40, 30, 35, 45), "iteration 2": stage(20, 15, 18, 30)})
        + _rows(1, **{"iteration 1": stage(40, 30, 25, 28), "iteration 2": stage(20, 15, 18,
                                                                                 np.nan)}))
    worse = ledger.per_seed("larger-scaling-worsens", rows)
    assert worse.tolist() == [min(45 / 30, 30 / 15), -np.inf]     # a failed run fails the claim
    best = ledger.per_seed("best-scaling-is-half", rows)
    assert best.tolist() == [0.0, 25.0]                            # seed 1: best at 75% once


def test_a_premise_that_fails_on_most_seeds_makes_the_claim_not_applicable():
    rows = pd.DataFrame(sum((_rows(s, **{"iteration 1": dict(accepted=s < 3),
                                         "iteration 2": dict(pe_refit_um=1.0 + 0.01 * s,
                                                             pe_previous_um=2.0)})
                             for s in range(10)), []))
    q = ledger.per_seed("new-model-predicts-better", rows)
    r = ledger.row("new-model-predicts-better", "d", "as-built", q, "test", rows)
    assert r["direction"] == "not applicable" and r["size"] == "not comparable"


def test_a_paired_claim_needs_the_same_seeds():
    a = pd.DataFrame(_rows(0, **{"iteration 2": dict(rms_error_um=17.0)})
                     + _rows(1, **{"iteration 2": dict(rms_error_um=18.0)}))
    b = pd.DataFrame(_rows(0, **{"iteration 2": dict(rms_error_um=34.0)}))
    with pytest.raises(ValueError, match="^paired:"):
        ledger.per_seed("scheduling-beats-averaged", a, paired=b)
    with pytest.raises(ValueError, match="^paired:"):
        ledger.per_seed("scheduling-beats-averaged", a)
    q = ledger.per_seed("scheduling-beats-averaged", a.iloc[:1], paired=b)
    assert q.tolist() == [0.5]


def test_the_amplitude_claim_is_the_growth_over_the_lift_ratio():
    base = pd.DataFrame([dict(seed=0, amplitude_mm=9.6, max_error_um=100.0),
                         dict(seed=0, amplitude_mm=10.5, max_error_um=120.0),
                         dict(seed=0, amplitude_mm=11.4, max_error_um=237.5)])
    q = ledger.per_seed("error-grows-with-amplitude", None, baseline=base)
    assert q.tolist() == pytest.approx([2.375 / (11.4 / 9.6)])
    assert ledger.CLAIMS["error-grows-with-amplitude"].paper == pytest.approx(
        (410 / 180) / (11.4 / 9.6), rel=1e-5)


# --------------------------------------------------------------------------------------------
# the committed ledger

def test_one_row_of_the_committed_ledger_recomputed_from_the_seed_study_by_hand():
    """iteration-1-improves of the modified method: the result's RMS over the fresh
    measurement's, seed by seed, straight from data/seed_study.csv; a seed counts when its
    result was accepted; the exact interval at ranks 6 and 15 of 20."""
    study = _read("seed_study.csv")
    first = study[(study.design == "modified-structure") & (study.stage == "iteration 1")]
    q = np.sort((first.candidate_rms_um / first.check_rms_um).to_numpy())
    accepted = first.accepted.astype(str).eq("True").to_numpy()
    stored = ledger.lookup(ledger.load(), "iteration-1-improves", "modified-structure")
    assert stored.seeds == len(q) >= 20
    ratio = (first.candidate_rms_um / first.check_rms_um).to_numpy()
    assert stored.holds == int(((ratio < 1) & accepted).sum())
    assert stored["median"] == pytest.approx(np.median(q), rel=1e-5)
    if len(q) == 20:
        assert (stored.ci_low, stored.ci_high) == pytest.approx((q[5], q[14]), rel=1e-5)
    assert (stored.seed_min, stored.seed_max) == pytest.approx((q[0], q[-1]), rel=1e-5)
    assert stored.direction == ledger.direction(stored.ci_low, stored.ci_high, stored.holds,
                                                len(q), "<", 1.0, equivalence=0.05)


def test_the_committed_ledger_is_what_the_committed_studies_give():
    stored = ledger.load()
    fresh = ledger.from_files(DATA_DIR)
    assert list(stored.columns) == list(ledger.COLUMNS)
    words = ["claim", "design", "rig", "criterion", "direction", "size", "evidence"]
    pd.testing.assert_frame_equal(stored[words], fresh[words].astype(object), check_dtype=False)
    for column in ("seeds", "holds", "median", "ci_low", "ci_high", "seed_min", "seed_max",
                   "revision"):
        np.testing.assert_allclose(stored[column].astype(float), fresh[column].astype(float),
                                   rtol=1e-5, err_msg=column)


def test_every_row_rests_on_twenty_seeds_or_more_and_every_claim_has_a_row():
    table = ledger.load()
    assert (table.seeds >= 20).all(), table[table.seeds < 20]
    assert set(table.claim) == set(ledger.CLAIMS)
    for claim in ("iteration-1-improves", "iteration-2-improves", "two-iterations-improve"):
        for rig in ("as-built", "paper-matched"):
            assert {"paper-output", "paper-input", "modified-structure", "learning"} <= set(
                table[(table.claim == claim) & (table.rig == rig)].design), (claim, rig)
    sched = table[table.claim.str.startswith("scheduling")]
    assert {"paper-output", "paper-input", "modified-structure", "learning"} <= set(sched.design)
    assert set(table.direction) <= set(ledger.DIRECTIONS)
    nr = table[table.claim == "nonrepeatable-falls"]
    assert (nr.direction == "not testable here").all()


def test_a_hand_edited_ledger_is_refused(tmp_path):
    table = ledger.load()
    path = tmp_path / "claims.csv"
    table.assign(direction=["reproduces"] + list(table.direction[1:])).to_csv(path, index=False)
    with pytest.raises(ValueError, match="claims.csv: unknown verdicts"):
        ledger.read(path)
    table.assign(revision=0).to_csv(path, index=False)
    with pytest.raises(ValueError, match="older revision"):
        ledger.read(path)
    table.drop(columns="evidence").to_csv(path, index=False)
    with pytest.raises(ValueError, match="claims.csv: expected the columns"):
        ledger.read(path)
    with pytest.raises(ValueError, match="^folder:"):
        ledger.from_files(tmp_path)


def test_a_check_on_validation_models_unstable_on_their_own_is_not_applicable():
    stages = lambda s, r: _rows(s, nominal=dict(spectral_radius=np.nan,  # noqa: E731
                                               validation_spectral_radius=np.nan,
                                               certificate_radius=np.nan,
                                               validation_plant_radius=np.nan),
                                **{f"iteration {k}": dict(spectral_radius=0.9,
                                                          validation_spectral_radius=r * 1.1,
                                                          certificate_radius=np.nan,
                                                          validation_plant_radius=r)
                                   for k in (1, 2)})
    unstable = pd.DataFrame(sum((stages(s, 1183.0) for s in range(10)), [])).assign(design="d")
    q = ledger.per_seed("stable-on-validation-model", unstable)
    r = ledger.row("stable-on-validation-model", "d", "as-built", q, "test", unstable)
    assert r["direction"] == "not applicable"
    stable = pd.DataFrame(sum((stages(s, 0.1) for s in range(10)), [])).assign(design="d")
    r = ledger.row("stable-on-validation-model", "d", "as-built",
                   ledger.per_seed("stable-on-validation-model", stable), "test", stable)
    assert r["direction"] == "holds"
    with pytest.raises(ValueError, match="^rows: the premise needs"):
        ledger.premise_share("stable-on-validation-model", unstable.drop(
            columns="validation_plant_radius"))


def test_rigs_where_names_the_rigs_and_the_rows_in_part():
    t = pd.DataFrame({"claim": "iteration-1-improves", "design": "learning", "change": "",
                      "rig": ["as-built", "sized", "saturating"],
                      "direction": ["holds", "holds in part", "does not hold"]})
    said = ledger.rigs_where(t, "iteration-1-improves", "learning",
                             ["as-built", "sized", "saturating"])
    assert said.endswith("(as-built, sized in part)") and "2" in said


def test_rigs_where_does_not_count_a_verdict_that_rounding_moves():
    t = pd.DataFrame({"claim": "iteration-1-improves", "design": "learning", "change": "",
                      "rig": ["as-built", "sized"], "direction": ["holds", "holds in part"],
                      "rounding": ["same", "moves"]})
    said = ledger.rigs_where(t, "iteration-1-improves", "learning", ["as-built", "sized"])
    assert said == "1 of the 2 rigs (as-built; sized not decided: another rounding moves its verdict)", said
