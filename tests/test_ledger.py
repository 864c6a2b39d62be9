"""The claims ledger (ehlib.report.ledger, data/claims.csv): the rule, the interval, the quantities, and
the committed ledger against the studies it is computed from."""
import numpy as np
import pandas as pd
import pytest

from ehlib.report import ledger
from ehlib.files.csv_tables import DATA_DIR


def _read(name):
    return pd.read_csv(DATA_DIR / name, keep_default_na=False, na_values=[""])


# --------------------------------------------------------------------------------------------
# the rule

@pytest.mark.parametrize("low, high, holds, expected", [
    (0.5, 0.99, 18, "holds"),            # 18 of 20 is MOST (0.9) exactly
    (0.5, 0.99, 17, "holds in part"),
    (0.5, 1.0, 20, "undecided"),         # the threshold itself is not on the claim's side
    (1.0, 1.3, 0, "does not hold"),      # ... it is on the other
    (0.99, 1.3, 3, "undecided"),
])
def test_the_rule_at_each_edge_for_a_claim_below_its_threshold(low, high, holds, expected):
    assert ledger.verdict(low, high, holds, 20, "<", 1.0) == expected


def test_the_rule_for_the_other_sides():
    assert ledger.verdict(0.0, 20.0, 20, 20, "<=", 20.0) == "holds"
    assert ledger.verdict(20.5, 30.0, 0, 20, "<=", 20.0) == "does not hold"
    assert ledger.verdict(1.01, 2.0, 20, 20, ">", 1.0) == "holds"
    assert ledger.verdict(0.5, 1.0, 0, 20, ">", 1.0) == "does not hold"
    assert ledger.verdict(0.9, 1.1, 12, 20, ">", 1.0) == "undecided"


@pytest.mark.parametrize("kwargs, name", [
    (dict(side="=="), "side"), (dict(ci_low=2.0), "ci_low"), (dict(holds=21), "holds"),
    (dict(holds=1.5), "holds"), (dict(seeds=0, holds=0), "holds")])
def test_the_rule_refuses_bad_arguments(kwargs, name):
    args = dict(ci_low=0.5, ci_high=0.8, holds=19, seeds=20, side="<", threshold=1.0)
    args.update(kwargs)
    with pytest.raises(ValueError, match=f"^{name}:"):
        ledger.verdict(**args)


# --------------------------------------------------------------------------------------------
# the interval

def test_the_interval_is_the_same_on_every_run_and_brackets_the_median():
    q = np.random.default_rng(1).lognormal(size=20)
    a = ledger.bootstrap_interval(q, "x|y|z")
    assert a == ledger.bootstrap_interval(q, "x|y|z")
    assert a[0] <= np.median(q) <= a[1]


def test_the_interval_of_a_constant_is_that_constant_and_an_infinite_seed_stays_finite():
    assert ledger.bootstrap_interval(np.ones(20), "c") == (1.0, 1.0)
    q = np.r_[np.full(19, 0.5), np.inf]          # one seed failed: the median is still 0.5
    low, high = ledger.bootstrap_interval(q, "c")
    assert low == 0.5 and high == 0.5


def test_the_interval_covers_the_median_of_its_population_about_as_often_as_it_says():
    """The percentile interval of the median over 20 draws, against the known median of a
    lognormal (1): coverage within a few points of 95% over 400 samples."""
    rng = np.random.default_rng(7)
    hits = 0
    for k in range(400):
        low, high = ledger.bootstrap_interval(rng.lognormal(size=20), f"cov{k}", resamples=2000)
        hits += low <= 1.0 <= high
    assert 0.90 <= hits / 400 <= 0.995


@pytest.mark.parametrize("q, kwargs, name", [
    ([1.0], {}, "q"), ([1.0, np.nan], {}, "q"), ([1.0, 2.0], dict(resamples=10), "resamples"),
    ([1.0, 2.0], dict(level=1.0), "level")])
def test_the_interval_refuses_bad_arguments(q, kwargs, name):
    with pytest.raises(ValueError, match=f"^{name}:"):
        ledger.bootstrap_interval(np.array(q), "n", **kwargs)


# --------------------------------------------------------------------------------------------
# the per-seed quantities, by hand

def _rows(seed, **stages):
    """Study rows of one seed: ``stages`` maps a stage to its columns."""
    return [dict(seed=seed, stage=stage, **cols) for stage, cols in stages.items()]


def test_an_iteration_improves_by_its_result_against_the_fresh_measurement():
    rows = pd.DataFrame(
        _rows(0, **{"iteration 1": dict(candidate_rms_um=30.0, check_rms_um=60.0)})
        + _rows(1, **{"iteration 1": dict(candidate_rms_um=70.0, check_rms_um=60.0)})
        + _rows(2, **{"iteration 1": dict(candidate_rms_um=np.nan, check_rms_um=60.0)}))
    q = ledger.per_seed("iteration-1-improves", rows)
    assert q.tolist() == [0.5, 70 / 60, np.inf]                  # no result: fails
    r = ledger.row("iteration-1-improves", "d", "as-built", q, "test")
    assert (r["holds"], r["seeds"], r["median"]) == (1, 3, 70 / 60)


def test_stability_takes_the_larger_radius_of_the_two_iterations_and_a_certificate_first():
    rows = pd.DataFrame(
        _rows(0, nominal=dict(spectral_radius=np.nan, validation_spectral_radius=np.nan,
                              certificate_radius=np.nan),
              **{"iteration 1": dict(spectral_radius=0.9, validation_spectral_radius=35.0,
                                     certificate_radius=np.nan),
                 "iteration 2": dict(spectral_radius=0.95, validation_spectral_radius=0.5,
                                     certificate_radius=0.99)}))
    assert ledger.per_seed("lifted-stable", rows).tolist() == [0.95]
    assert ledger.per_seed("stable-on-validation-model", rows).tolist() == [35.0]


def test_the_nose_distance_wraps_around_the_period():
    rows = pd.DataFrame(_rows(0, **{"iteration 1": dict(pe_gap_point=82)})
                        + _rows(1, **{"iteration 1": dict(pe_gap_point=199)}))
    assert ledger.per_seed("largest-difference-near-nose", rows).tolist() == [2.0, 81.0]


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
        (410 / 180) / (11.4 / 9.6))


# --------------------------------------------------------------------------------------------
# the committed ledger

def test_one_row_of_the_committed_ledger_recomputed_from_the_seed_study_by_hand():
    """iteration-1-improves of the headline design: the result's RMS over the fresh
    measurement's, seed by seed, straight from data/seed_study.csv."""
    study = _read("seed_study.csv")
    first = study[(study.design == "learning") & (study.stage == "iteration 1")]
    q = (first.candidate_rms_um / first.check_rms_um).to_numpy()
    stored = ledger.lookup(ledger.read(DATA_DIR / "claims.csv"), "iteration-1-improves",
                           "learning")
    assert stored.seeds == len(q) >= 20
    assert stored.holds == int((q < 1).sum())
    assert stored["median"] == pytest.approx(np.median(q), rel=1e-5)
    low, high = ledger.bootstrap_interval(q, "iteration-1-improves|learning|as-built")
    assert (stored.ci_low, stored.ci_high) == pytest.approx((low, high), rel=1e-5)
    assert stored.verdict == ledger.verdict(low, high, stored.holds, len(q), "<", 1.0)


def test_the_committed_ledger_is_what_the_committed_studies_give():
    stored = ledger.read(DATA_DIR / "claims.csv")
    fresh = ledger.from_files(DATA_DIR)
    assert list(stored.columns) == list(ledger.COLUMNS)
    pd.testing.assert_frame_equal(stored[["claim", "design", "rig", "criterion", "verdict",
                                          "evidence"]],
                                  fresh[["claim", "design", "rig", "criterion", "verdict",
                                         "evidence"]].astype(object), check_dtype=False)
    for column in ("seeds", "holds", "median", "ci_low", "ci_high"):
        np.testing.assert_allclose(stored[column].astype(float), fresh[column].astype(float),
                                   rtol=1e-5, err_msg=column)


def test_every_as_built_row_rests_on_twenty_seeds_or_more_and_every_claim_has_a_row():
    table = ledger.read(DATA_DIR / "claims.csv")
    assert (table.seeds >= 20).all(), table[table.seeds < 20]
    assert set(table.claim) == set(ledger.CLAIMS)
    for claim in ("iteration-1-improves", "iteration-2-improves"):
        assert {"paper-output", "paper-input", "modified-structure", "learning"} <= set(table[table.claim == claim].design)
    sched = table[table.claim.str.startswith("scheduling")]
    assert {"modified-structure", "learning"} <= set(sched.design)      # both control laws


def test_a_hand_edited_ledger_is_refused(tmp_path):
    table = ledger.read(DATA_DIR / "claims.csv")
    bad = table.assign(verdict=["reproduces"] + list(table.verdict[1:]))
    path = tmp_path / "claims.csv"
    bad.to_csv(path, index=False)
    with pytest.raises(ValueError, match="claims.csv: unknown verdicts"):
        ledger.read(path)
    table.drop(columns="evidence").to_csv(path, index=False)
    with pytest.raises(ValueError, match="claims.csv: expected the columns"):
        ledger.read(path)
    with pytest.raises(ValueError, match="^folder:"):
        ledger.from_files(tmp_path)
