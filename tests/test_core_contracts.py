"""Contracts of the library core (ident, repetitive, lifted, learning, evaluation) that no other
test pinned down, each with an answer known independently of the implementation: by hand, from the
defining formula, by brute force, or from an identity the documented behaviour implies (the same
plant written two ways, the same numbers given as floats and as another numeric type).

Written against the survivors of the mutation run (scripts/mutation_test.py, mutmut): every test
here fails on at least one plausible slip that the rest of the suite let through - a default, a
boundary one off, a dropped ``dtype=float``, an axis lost, a reversed sum. The mutants left
standing are either listed, with the reason they behave exactly as the original, in
tests/equivalent_mutants.csv, or reported by the triage. Fast (well under 10 s), no rig runs.
"""
import inspect
import os
import warnings
from fractions import Fraction

import numpy as np
import pytest

from ehlib.core import evaluation, ident, learning, lifted, repetitive
from ehlib.files import model_files
from ehlib.core.evaluation import Evaluation
from ehlib.files.model_files import fitted_on
from ehlib.core.fixed_point import quantised

LTI = ident.ARXModel(A=np.array([1.0, -0.5]), B=np.array([0.5, 0.25]), delay=1)


def frac(values):
    """The same numbers as exact fractions (an object array, which numpy only turns into floats
    when asked to: ``np.asarray(..., dtype=float)``)."""
    return np.array([Fraction(float(v)) for v in np.ravel(values)],
                    dtype=object).reshape(np.shape(values))


def defaults(function):
    return {name: p.default for name, p in inspect.signature(function).parameters.items()
            if p.default is not inspect.Parameter.empty}


# --------------------------------------------------------------------------------------------
# documented defaults, read from the signature and exercised by calls that leave them out

def test_the_documented_defaults_of_the_learning_laws():
    assert defaults(learning.NormOptimalILC) == {"mu": 1e-2, "step": 0.5, "rho": 0.0,
                                                 "bounds": None, "basis": None}
    assert defaults(learning.OnlineLearning) == {"forget": 0.9, "basis": None}
    assert defaults(learning.certificate) == {"noise_rms": 0.0}
    assert defaults(ident.held_uniform)["hold"] == 7
    assert defaults(ident.estimate_delay) == {"max_delay": 10, "n_taps": 60, "significance": 4.0,
                                              "floor": 1e-6}
    assert defaults(learning.run_learning)["hold"] == 3
    assert defaults(repetitive.feedforward) == {"max_cycles": 400, "tol": 1e-3,
                                                "controller": None, "bounds": None}
    assert defaults(evaluation.evaluate_input) == {"cycles": 10, "settle": 3, "online": None}


def test_held_uniform_holds_each_level_seven_samples_by_default():
    u = ident.held_uniform(28, 1.0, seed=0)
    levels = u.reshape(4, 7)
    assert np.all(levels == levels[:, :1])                     # each level held 7 samples
    assert np.all(np.diff(levels[:, 0]) != 0)                  # and then a new one


def test_estimate_delay_default_search_and_threshold():
    rng = np.random.default_rng(5)
    u = rng.standard_normal(600)
    # a response at lag 11 only: beyond the default max_delay of 10
    y = np.concatenate([np.zeros(11), u[:-11]]) + 0.01 * rng.standard_normal(600)
    with pytest.raises(ValueError, match="^u, y: no significant response within 10 samples"):
        ident.estimate_delay(u, y)
    # a response at lag 2 whose coefficient is 4.5 standard errors: significant at the
    # default 4 (and not at 5)
    # y = g u(k-2) + noise: the residual is the noise's own (g u(k-2) is a regressor), so the
    # standard errors do not depend on g, and h[2] = g + the noise's coefficient
    noise = rng.standard_normal(600)
    h, se = _fir(u, noise, 60)
    y = (4.5 * se[2] - h[2]) * np.concatenate([np.zeros(2), u[:-2]]) + noise
    h, se = _fir(u, y, 60)
    t = np.abs(h) / se
    assert np.all(t[:2] < 4.0) and t[2] == pytest.approx(4.5)
    assert ident.estimate_delay(u, y) == 2
    assert _delay_or_none(u, y, significance=5.0) != 2


def _delay_or_none(u, y, **kwargs):
    try:
        return ident.estimate_delay(u, y, **kwargs)
    except ValueError as err:
        assert str(err).startswith("u, y: no significant response")
        return None


def _fir(u, y, n_taps):
    """FIR least squares and the coefficients' standard errors, from the textbook formula
    (sigma^2 the residual sum of squares over n - p)."""
    rows = np.arange(n_taps, u.size)
    phi = np.array([[u[k - i] for i in range(n_taps)] for k in rows])
    target = y[rows]
    h = np.linalg.solve(phi.T @ phi, phi.T @ target)
    resid = target - phi @ h
    sigma2 = resid @ resid / (rows.size - n_taps)
    return h, np.sqrt(sigma2 * np.diag(np.linalg.inv(phi.T @ phi)))


def test_run_learning_holds_each_input_three_periods_by_default():
    law = learning.NormOptimalILC(0.5 * np.eye(4), mu=1.0, step=1.0)
    calls = []

    def plant(k0, block):
        calls.append((k0, block.size))
        return 0.5 * block
    res = learning.run_learning(plant, law, np.ones(4), trials=2)
    assert calls == [(0, 12), (12, 12)] and res.hold == 3 and res.error.shape == (6, 4)


def test_feedforward_default_tolerance_and_length():
    r = 1e-4 * np.sin(2 * np.pi * np.arange(40) / 40)
    ff, res = repetitive.feedforward(LTI, r)
    change = np.max(np.abs(res.input[-1] - res.input[-2]))
    assert res.converged == bool(change <= 1e-3 * np.max(np.abs(res.input[-1])))
    # slow loops: the documented search with the default tolerance and limit; one converges
    # after 80 cycles, the slower one is cut at 400 (20, 40, 80, 160, 320, then 400)
    r = 1e-4 * (1 + np.sin(2 * np.pi * np.arange(30) / 30))
    for b1, expected in ((-0.3, (80, True)), (-0.45, (400, False))):
        slow = ident.ARXModel(A=np.array([1.0, -0.5]), B=np.array([0.5, b1]), delay=1)
        n, done, _ = _documented_feedforward(slow, r, 400, 1e-3,
                                             repetitive.RepetitiveController(slow, period=30))
        ff, res = repetitive.feedforward(slow, r)
        assert (res.cycles_total, res.converged) == (n, done) == expected


def test_evaluate_input_settles_three_periods_and_measures_ten_by_default():
    rig = _Counting(5)
    ev = evaluation.evaluate_input(rig, np.zeros(5), np.zeros(5))
    assert rig.calls == [13 * 5] and ev.n_cycles == 10
    # the measured periods are 3..12: the output is the input plus the period's index
    np.testing.assert_array_equal(ev.error[:, 0], -np.arange(3.0, 13.0))


class _Counting:
    """A stand-in rig whose output in period p is its input plus p (m): which periods were kept
    shows in the error."""

    def __init__(self, N):
        self.N, self.calls = N, []

    def advance(self, in_xam):
        self.calls.append(in_xam.size)
        return in_xam + np.repeat(np.arange(in_xam.size // self.N), self.N)


def test_tracking_metrics_uses_the_last_ten_cycles_by_default():
    error = np.zeros((12, 3))
    error[:2] = 100.0                       # the first two cycles are left out
    error[2:] = np.arange(10.0)[:, None]
    m = repetitive.tracking_metrics(error)
    assert m["max"] == pytest.approx(4.5) and m["max_mean"] == pytest.approx(4.5)


def test_best_trial_takes_a_running_median_over_five_trials_by_default():
    # trial RMS 9 9 9 1 1 9 9 9 3 3 3 3. Medians over five (t-2 .. t+2): the pair of 1s never
    # holds a window's middle (t = 3: 9 9 1 1 9 -> 9), and the first window of 3s is t = 8
    # (9 9 3 3 3). Over six or seven (half 3) t = 6 already has 1 1 9 9 9 3 3 -> 3.
    rms = np.array([9, 9, 9, 1, 1, 9, 9, 9, 3, 3, 3, 3], float)
    res = learning.LearningResult(error=np.zeros((12, 1)), output=np.zeros((12, 1)),
                                  input=np.zeros((12, 1)), inputs=np.zeros((13, 1)),
                                  trial_errors=rms[:, None], hold=1)
    assert res.best_trial() == 8
    assert res.best_trial(window=7) == 6


def test_q_filter_taps_default_is_the_fourth_power():
    taps = repetitive.q_filter_taps()
    expected = np.array([1, 8, 28, 56, 70, 56, 28, 8, 1]) / 256      # binomial(8, k) / 4^4
    np.testing.assert_array_equal(taps, expected)


def test_cycle_multiplier_defaults_to_the_fourth_power_of_q_and_half_the_period():
    B = np.array([0.5, 0.25])
    N = 11                                   # odd: harmonics 0 .. 5, all below Nyquist
    got = repetitive.cycle_multiplier(B, N)
    w = 2 * np.pi * np.arange(6) / N
    gain = np.abs(B[0] + B[1] * np.exp(-1j * w)) ** 2 / 0.75 ** 2
    np.testing.assert_allclose(got, np.cos(w / 2) ** 8 * np.abs(1 - gain), rtol=1e-12)


def test_windows_are_in_time_order_unless_reversed():
    seg = np.arange(1.0, 6.0)               # x(0..4)
    np.testing.assert_array_equal(repetitive._windows(seg, 0, 5, 3),
                                  [[1, 2, 3], [2, 3, 4], [3, 4, 5]])
    np.testing.assert_array_equal(repetitive._windows(seg, 0, 5, 3, reverse=True),
                                  [[3, 2, 1], [4, 3, 2], [5, 4, 3]])


# --------------------------------------------------------------------------------------------
# evaluation

def test_slack_in_standard_errors_for_k_below_one():
    m = 1e-7
    # accepted on the RMS (d_rms = -1.5 m); with k = 0.5 a standard error is m / 0.5 = 2e-7:
    # the RMS is 0.5e-7 = 0.25 standard errors from the threshold -m, beyond which it would be
    # "not better by more than the noise"; the maximum (margin 1e-6, se 2e-6) is 0.5 from its
    d = evaluation._slack(-1.5 * m, 0.0, m, 1e-6, 0.5)
    assert d[0] == pytest.approx(0.25) and d[1] == "not better by more than the noise"
    d = evaluation._slack(-1.5 * m, 0.0, m, 1e-6, 2.0)          # se m / 2: 1 standard error
    assert d[0] == pytest.approx(1.0) and d[1] == "not better by more than the noise"


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
def test_a_figure_that_overflows_is_not_finite_even_if_the_other_is():
    ok = Evaluation(np.ones((3, 4)) * 1e-6, np.zeros(4), np.zeros(4))
    error = np.ones((3, 4)) * 1e-6
    error[:, 0] = 1e200                     # squared it overflows: RMS inf, maximum 1e200
    bad = Evaluation(error, np.zeros(4), np.zeros(4))
    assert np.isinf(bad.metrics["rms"]) and np.isfinite(bad.metrics["max"])
    d = evaluation.accept(bad, ok, batch=1)
    assert not d.accepted and d.reason == "not finite"


def test_batch_standard_error_is_computed_in_double_precision():
    values = np.random.default_rng(0).uniform(1, 2, 40).astype(np.float32)
    exact = values.astype(float)
    means = exact.reshape(4, 10).mean(axis=1)
    expected = np.sqrt(np.sum((means - means.mean()) ** 2) / 3) / 2
    assert evaluation.batch_standard_error(values, 10) == pytest.approx(expected, rel=1e-13)
    assert evaluation.batch_standard_error(frac(exact), 10) == pytest.approx(expected, rel=1e-13)


def test_batch_standard_error_of_a_series_is_a_float_also_when_nan():
    short = evaluation.batch_standard_error(np.arange(15.0), 10)     # one batch only
    assert type(short) is float and np.isnan(short)
    assert type(evaluation.batch_standard_error(np.arange(20.0), 10)) is float
    two_d = evaluation.batch_standard_error(np.zeros((15, 3)), 10)
    assert two_d.shape == (3,) and np.all(np.isnan(two_d))


def test_evaluation_figures_are_in_double_precision():
    error = np.random.default_rng(1).standard_normal((4, 30)).astype(np.float32)
    exact = error.astype(float)
    ev = Evaluation(error, np.zeros(30), np.zeros(30))
    np.testing.assert_allclose(ev.per_cycle("rms"), np.sqrt(np.mean(exact ** 2, axis=1)),
                               rtol=1e-14)
    np.testing.assert_allclose(ev.repeatable_error, exact.mean(axis=0), rtol=1e-13, atol=1e-15)
    with pytest.raises(ValueError, match="^key: expected 'rms' or 'max', got 'mean'"):
        ev.per_cycle("mean")


def test_evaluate_input_output_is_the_mean_over_the_measured_periods():
    rig = _Counting(4)
    in_xam = np.array([1.0, 2.0, 3.0, 4.0])
    ev = evaluation.evaluate_input(rig, in_xam, np.zeros(4), cycles=2, settle=1)
    # measured periods 1 and 2: output in_xam + 1.5
    np.testing.assert_array_equal(ev.output, in_xam + 1.5)


# --------------------------------------------------------------------------------------------
# ident

def test_fits_take_the_numbers_not_their_storage_type():
    """Unsigned integers (raw counts) and exact fractions are numbers like floats: the same fit."""
    rng = np.random.default_rng(2)
    u = rng.integers(0, 5, 60).astype(float)
    y = np.round(LTI.simulate(u) * 4)           # integers 0 .. about 30
    ref = ident.fit_arx(u, y, 1, 1, 1)
    for uu, yy in ((u, y.astype(np.uint8)), (frac(u), y), (u, frac(y))):
        m = ident.fit_arx(uu, yy, 1, 1, 1)
        np.testing.assert_allclose(np.r_[m.A, m.B], np.r_[ref.A, ref.B], rtol=1e-12)
    m = ident.fit_periodic_arx(u, y.astype(np.uint8), 5, 1, 1, 1)
    np.testing.assert_allclose(m.A, ident.fit_periodic_arx(u, y, 5, 1, 1, 1).A, rtol=1e-12)


def test_estimate_delay_threshold_is_strict_and_searches_up_to_n_taps_minus_one():
    rng = np.random.default_rng(3)
    u = rng.standard_normal(400)
    # no response at all: every coefficient and its standard error are exactly 0, and 0 is not
    # "more than" 0 standard errors
    with pytest.raises(ValueError, match="^u, y: no significant response"):
        ident.estimate_delay(u, np.zeros(400), n_taps=5)
    # a response at lag 4 = n_taps - 1 is found with max_delay beyond it
    y = np.concatenate([np.zeros(4), u[:-4]]) + 0.1 * rng.standard_normal(400)
    assert ident.estimate_delay(u, y, max_delay=10, n_taps=5) == 4
    # noise only: the search stops at lag n_taps - 1 and reports it
    with pytest.raises(ValueError, match="^u, y: no significant response within 10 samples"):
        ident.estimate_delay(u, rng.standard_normal(400), max_delay=10, n_taps=5)


def test_estimate_delay_matches_the_textbook_t_statistics():
    rng = np.random.default_rng(4)
    u = rng.standard_normal(400)
    y = 0.3 * np.concatenate([np.zeros(2), u[:-2]]) + 0.5 * rng.standard_normal(400)
    h, se = _fir(u, y, 60)
    t = np.abs(h) / se
    assert max(t[0], t[1]) < 0.9 * t[2]
    assert ident.estimate_delay(u, y, significance=0.99 * t[2]) == 2
    assert _delay_or_none(u, y, significance=1.01 * t[2]) != 2


def test_a_well_excited_fit_does_not_warn():
    rng = np.random.default_rng(5)
    u = rng.standard_normal(200)
    y = LTI.simulate(u)
    with warnings.catch_warnings():
        warnings.simplefilter("error", ident.PoorExcitationWarning)
        ident.fit_arx(u, y, 1, 1, 1)
        ident.fit_periodic_arx(u, y, 10, 1, 1, 1)
        ident.fit_periodic_arx(u, y, 10, 1, 1, 1, window=2)


def test_a_condition_number_of_exactly_the_limit_does_not_warn():
    """Warns when the condition number *exceeds* ILL_CONDITIONED: rows [0, 1e8] and [1, 0]
    (na = 1, nb = 0, delay 1: [-y(k-1), u(k-1)]) have singular values 1e8 and 1 exactly."""
    u = np.array([1e8, 0.0, 0.0])
    y = np.array([0.0, -1.0, 0.0])
    phi, lag = ident.regressors(u, y, 1, 0, 1)
    assert np.linalg.cond(phi[lag:]) == ident.ILL_CONDITIONED
    with warnings.catch_warnings():
        warnings.simplefilter("error", ident.PoorExcitationWarning)
        m = ident.fit_arx(u, y, 1, 0, 1)
        p = ident.fit_periodic_arx(u, y, 1, 1, 0, 1)
    assert m.condition_number == ident.ILL_CONDITIONED
    assert p.condition_numbers[0] == pytest.approx(ident.ILL_CONDITIONED, rel=1e-15)


def test_the_window_must_be_narrower_than_half_the_period():
    rng = np.random.default_rng(6)
    u = rng.standard_normal(60)
    y = LTI.simulate(u)
    for period in (2, 3):
        ident.fit_periodic_arx(u, y, period, 1, 1, 1, window=0)
        with pytest.raises(ValueError, match=r"^window: must be an integer in 0\.\.0, got 1"):
            ident.fit_periodic_arx(u, y, period, 1, 1, 1, window=1)
    with pytest.raises(ValueError, match=r"^window: must be an integer in 0\.\.0, got 1"):
        ident.fit_periodic_arx(u, y, 1, 1, 1, 1, window=1)


def test_a_window_pools_2w_plus_1_points_of_equations_and_no_more():
    rng = np.random.default_rng(7)
    u = rng.standard_normal(12)
    y = rng.standard_normal(12)
    # period 6, two cycles, lag 3: points 0-2 have one equation each; with window 1 a point
    # pools 3 points' worth: 3 equations for 3 parameters (na=1, nb=1) is enough ...
    ident.fit_periodic_arx(u, y, 6, 1, 1, 2, window=1)
    # ... and 3 for 4 parameters (na=1, nb=2, lag 3) is not
    with pytest.raises(ValueError, match="^u, y: 2 cycles give as few as 1 equations"):
        ident.fit_periodic_arx(u, y, 6, 1, 2, 1, window=1)


def test_the_samples_without_history_take_no_part_in_the_fit():
    """At the micrometre scale of the rig's deviations the fit of noiseless data is exact to
    rounding: the left-out samples do not enter (least squares is scale-invariant)."""
    rng = np.random.default_rng(8)
    true = ident.random_periodic_arx(5, 2, 1, delay=1, seed=3)
    u = 1e-6 * rng.standard_normal(5 * 12)
    y = true.simulate(u)
    for window in (0, 1):
        m = ident.fit_periodic_arx(u, y, 5, 2, 1, 1, window=window)
        if window == 0:
            np.testing.assert_allclose(m.A, true.A, rtol=0, atol=1e-12)
            np.testing.assert_allclose(m.B, true.B, rtol=0, atol=1e-12)
        scaled = ident.fit_periodic_arx(1e6 * u, 1e6 * y, 5, 2, 1, 1, window=window)
        np.testing.assert_allclose(m.A, scaled.A, rtol=0, atol=1e-12)
        np.testing.assert_allclose(m.B, scaled.B, rtol=0, atol=1e-12)


def test_standard_errors_with_one_residual_degree_of_freedom():
    # period 2, na = nb = 0, delay 0: y(k) = B_j u(k); two cycles give each point 2 equations
    # for 1 parameter. Point 0: u = (1, 2), y = (1, 3): B = 7/5, residuals (-0.4, 0.2),
    # sigma^2 = 0.2 / 1, se = sqrt(0.2 / 5) = 0.2
    u = np.array([1.0, 1.0, 2.0, 1.0])
    y = np.array([1.0, 2.0, 3.0, 2.0])
    m = ident.fit_periodic_arx(u, y, 2, 0, 0, 0)
    assert m.B[0, 0] == pytest.approx(1.4)
    se_A, se_B = ident.periodic_standard_errors(m, u, y)
    assert se_A.shape == (2, 0) and se_B[0, 0] == pytest.approx(0.2) and se_B[1, 0] == pytest.approx(0, abs=1e-12)
    one = ident.fit_periodic_arx(u[:2], y[:2], 2, 0, 0, 0)
    with pytest.raises(ValueError, match="^u, y: point 0 has no residual degrees of freedom"):
        ident.periodic_standard_errors(one, u[:2], y[:2])


def test_free_run_with_an_equation_error_given_as_integers():
    A = np.array([[1.0, -0.5]])
    B = np.array([[0.0]])
    # an impulse of equation error at k = 0: y = 1, 0.5, 0.25, ...
    y = ident.predict_free_run(A, B, 1, np.zeros(4), noise=[1, 0, 0, 0])
    np.testing.assert_array_equal(y, [1.0, 0.5, 0.25, 0.125])
    ref = ident.predict_free_run(LTI.A[None, :], LTI.B[None, :], 1, np.arange(5.0))
    got = ident.predict_free_run(frac(LTI.A[None, :]), frac(LTI.B[None, :]), 1,
                                 frac(np.arange(5.0)), noise=frac(np.zeros(5)))
    np.testing.assert_array_equal(got, ref)


def test_prediction_error_stats_by_hand():
    # y(k) = u(k-1) + u(k-2) (na = 0, nb = 1, delay 1: lag 2); period 2, three cycles
    model = ident.ARXModel(A=np.array([1.0]), B=np.array([1.0, 1.0]), delay=1)
    u = np.zeros(6)
    err = np.array([7.0, 9.0, 1.0, -2.0, 3.0, -4.0])           # y is its own error
    stats = ident.prediction_error_stats(model, u, err, period=2)
    # default skip = delay + nb = 2: point 0 has (1, 3), point 1 (-2, -4)
    np.testing.assert_allclose(stats["mean"], [2.0, -3.0])
    np.testing.assert_allclose(stats["std"], [1.0, 1.0])
    np.testing.assert_allclose(stats["rms"], [np.sqrt(5.0), np.sqrt(10.0)])
    stats = ident.prediction_error_stats(model, u, err, period=2, skip=0)
    np.testing.assert_allclose(stats["mean"], [11 / 3, 1.0])
    stats = ident.prediction_error_stats(model, u, err, period=1)       # one point
    assert stats.shape == (1, 3)
    assert stats["mean"].iloc[0] == pytest.approx(-0.5)
    with pytest.raises(ValueError, match="^period: "):
        ident.prediction_error_stats(model, np.zeros(10), np.zeros(10), period=2.5)


def test_random_periodic_arx_checks_its_period():
    with pytest.raises(ValueError, match="^period: must be a positive integer, got 0"):
        ident.random_periodic_arx(0, 1, 1, seed=0)
    with pytest.raises(ValueError, match="^period: must be a positive integer, got 2.5"):
        ident.random_periodic_arx(2.5, 1, 1, seed=0)


def test_random_periodic_arx_is_stable_and_varies_smoothly_around_the_period():
    gen = np.random.default_rng(9)
    m = ident.random_periodic_arx(40, 3, 1, delay=2, variation=0.3, seed=gen)
    assert m.A.shape == (40, 4) and m.B.shape == (40, 2) and m.delay == 2
    assert np.all(m.A[:, 0] == 1)
    assert max(np.abs(np.roots(a)).max() for a in m.A) < 1           # frozen models stable
    # the periodic system is stable: an impulse of equation error dies out
    impulse = np.zeros(40 * 30)
    impulse[0] = 1.0
    assert np.max(np.abs(m.simulate(np.zeros(40 * 30), noise=impulse)[-40:])) < 1e-6
    # every coefficient of A varies along the period, smoothly and around it: the step from
    # the last point back to the first is like the others
    for col in range(1, 4):
        a = m.A[:, col]
        assert np.ptp(a) > 1e-3
        steps = np.abs(np.diff(np.r_[a, a[0]]))
        assert steps[-1] <= 1.5 * np.max(steps[:-1])
    # B_j = B_0 (1 + variation cos(...)): relative amplitude the variation
    rel = m.B / m.B.mean(axis=0) - 1
    np.testing.assert_allclose(np.max(np.abs(rel), axis=0), 0.3, rtol=0.01)


def test_random_periodic_arx_without_poles():
    m = ident.random_periodic_arx(6, 0, 1, seed=0)
    np.testing.assert_array_equal(m.A, np.ones((6, 1)))


def test_one_step_prediction_before_the_delay_has_no_input():
    model = ident.ARXModel(A=np.array([1.0]), B=np.array([2.0]), delay=3)
    u = np.arange(1.0, 7.0)
    y = -np.arange(1.0, 7.0)
    np.testing.assert_array_equal(model.predict(u, y), [0, 0, 0, 2, 4, 6])


def test_a_saved_model_keeps_what_it_was_fitted_on(tmp_path):
    path = model_files.save_model(LTI, tmp_path / "m.json", fitted_on={"log": "run1", "samples": 400})
    assert fitted_on(path) == {"log": "run1", "samples": 400}
    assert model_files.load_model(path).B.tolist() == LTI.B.tolist()


def test_to_tf_when_the_denominator_is_the_longer_polynomial():
    m = ident.ARXModel(A=np.array([1.0, -0.5, 0.06]), B=np.array([0.5]), delay=1)
    tf = m.to_tf(1e-3)
    np.testing.assert_allclose(np.ravel(tf.num[0][0]), [0.5, 0.0])       # z^-1 0.5 z^2 / z^2
    np.testing.assert_allclose(np.ravel(tf.den[0][0]), [1.0, -0.5, 0.06])


def test_mean_model_averages_each_coefficient():
    m = ident.PeriodicARXModel(A=np.array([[1.0, -0.4], [1.0, -0.6]]),
                               B=np.array([[1.0, 2.0], [3.0, 4.0]]), delay=1)
    mean = m.mean_model()
    np.testing.assert_allclose(mean.A, [1.0, -0.5])
    np.testing.assert_allclose(mean.B, [2.0, 3.0])


def test_lifted_model_signal_names_follow_to_tf():
    sys = ident.PeriodicARXModel.from_lti(LTI, 3).to_control(1e-3)
    assert sys.input_labels == ["delta_in[0]", "delta_in[1]", "delta_in[2]"]
    assert sys.output_labels == ["delta_x[0]", "delta_x[1]", "delta_x[2]"]
    assert sys.name == "lifted_arx" and sys.dt == pytest.approx(3e-3)


# --------------------------------------------------------------------------------------------
# lifted

def _plant(A, B, delay, N):
    return ident.PeriodicARXModel.from_lti(ident.ARXModel(A=np.array(A), B=np.array(B),
                                                          delay=delay), N)


def test_a_plant_is_the_same_whichever_way_its_delay_is_written():
    """Leading zeros of B are delay: delay 0 with B = [0, b] is delay 1 with B = [b]. The loop's
    spectral radius is the same."""
    N = 12
    c = repetitive.RepetitiveController(LTI, period=N)
    zero = lifted.lifted_stability(c, _plant([1.0, -0.5], [0.0, 0.5, 0.25], 0, N))
    one = lifted.lifted_stability(c, _plant([1.0, -0.5], [0.5, 0.25], 1, N))
    assert zero.spectral_radius == pytest.approx(one.spectral_radius, rel=1e-9)


def _simulated_rate(controller, plant, periods=30):
    """Per-period growth of the loop's transient, by simulation: the differences of successive
    periods' errors follow the homogeneous loop, whose rate is the spectral radius."""
    N = controller.N
    r = np.sin(2 * np.pi * np.arange(N) / N) + 0.3 * np.cos(6 * np.pi * np.arange(N) / N)
    res = repetitive.run_repetitive(repetitive.model_plant(plant, periods * N), controller, r,
                                    periods)
    d = np.linalg.norm(np.diff(res.error, axis=0), axis=1)
    p1, p2 = 4, periods - 2
    return (d[p2] / d[p1]) ** (1 / (p2 - p1))


@pytest.mark.parametrize("B, delay", [([0.3, 0.2], 0), ([0.2, 0.1, 0, 0, 0, 0, 0, 0, 0.15], 0),
                                      ([0.5] + [0.0] * 11 + [0.1], 0), ([0.0] * 16 + [0.3], 1)])
def test_the_spectral_radius_is_the_simulated_rate(B, delay):
    """Plants without delay (one whose direct term and lag-12 term act on the same past input
    u(k - N)), and one whose input history (delay + nb = 17) is longer than the controller's
    (N + 4 = 16)."""
    N = 12
    c = repetitive.RepetitiveController(LTI, period=N)
    plant = _plant([1.0, -0.5], B, delay, N)
    rho = lifted.lifted_stability(c, plant).spectral_radius
    assert _simulated_rate(c, plant) == pytest.approx(rho, rel=0.02)


def test_require_stable_warns_from_the_callers_line():
    c = repetitive.RepetitiveController(LTI, period=12, q_order=1)
    flipped = _plant([1.0, -0.5], [-0.5, -0.25], 1, 12)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        lifted.require_stable(c, flipped, force=True)
    ours = [w for w in caught if issubclass(w.category, RuntimeWarning)]
    assert len(ours) == 1
    if "MUTANT_UNDER_TEST" not in os.environ:       # mutmut's trampoline adds a frame
        assert ours[0].filename == __file__                              # stacklevel 2


# --------------------------------------------------------------------------------------------
# learning

def test_a_one_point_law_by_hand():
    # N = 1, G = 2: ||G|| = 2, penalty mu ||G||^2 = 4 for mu = 1, K = 2 / (4 + 4) = 0.25
    law = learning.NormOptimalILC([[2.0]], mu=1.0, step=1.0)
    assert law.N == 1 and law.gain[0, 0] == 0.25
    assert law.update([0.0], [1.0])[0] == 0.25


def test_the_law_is_computed_in_double_precision():
    rng = np.random.default_rng(10)
    G32 = (np.eye(6) + 0.3 * rng.standard_normal((6, 6))).astype(np.float32)
    G = G32.astype(float)
    law32, law = learning.NormOptimalILC(G32, mu=1e-4), learning.NormOptimalILC(G, mu=1e-4)
    assert law32.norm == law.norm
    np.testing.assert_array_equal(law32.contraction(), law.contraction())
    np.testing.assert_array_equal(law32.gain, law.gain)


def _box_least_squares(M, t, lower, upper):
    """min ||M x - t|| on a box, by brute force over which bounds are active (small n)."""
    import itertools

    best, n = None, M.shape[1]
    for active in itertools.product((None, "lo", "hi"), repeat=n):
        x = np.zeros(n)
        fixed = [i for i in range(n) if active[i]]
        for i in fixed:
            x[i] = lower[i] if active[i] == "lo" else upper[i]
        free = [i for i in range(n) if not active[i]]
        if free:
            x[free] = np.linalg.lstsq(M[:, free], t - M[:, fixed] @ x[fixed], rcond=None)[0]
        if np.all(x >= lower - 1e-12) and np.all(x <= upper + 1e-12):
            cost = np.sum((M @ x - t) ** 2)
            if best is None or cost < best[0] - 1e-15:
                best = (cost, x)
    return best[1]


@pytest.mark.parametrize("step", [1.0, 0.5, 1.8])
def test_the_bounded_update_is_the_box_least_squares_scaled_and_clipped(step):
    G = np.array([[1.0, 0.8], [0.6, 1.0]])
    law = learning.NormOptimalILC(G, mu=0.05, bounds=(-1.0, 1.0))
    e = np.array([1.5, -2.0])
    p = law.penalty
    M = np.vstack([G, np.sqrt(p) * np.eye(2)])
    t = np.concatenate([e, np.zeros(2)])
    for delta_in in (np.zeros(2), np.array([0.5, -0.6]), np.array([0.9, 0.2])):
        du = _box_least_squares(M, t, -1.0 - delta_in, 1.0 - delta_in)
        expected = np.clip(delta_in + step * du, -1.0, 1.0)
        np.testing.assert_allclose(law.update(delta_in, e, step=step), expected, atol=1e-8)


def test_the_bounded_update_overshooting_either_bound_is_clipped():
    law = learning.NormOptimalILC(np.eye(2), mu=1e-6, bounds=([-1.0, -1.0], [1.0, 1.0]))
    # the box solution takes delta_in to (1, -1) exactly; a step of 1.8 would overshoot both
    np.testing.assert_allclose(law.update([0.5, -0.5], [5.0, -5.0], step=1.8), [1.0, -1.0])


def test_run_learning_uses_each_trials_step_and_leaves_out_the_first_period():
    # plant y = 0.5 u, plus a transient of 1 in the first period of each trial; law on
    # G = 0.5 I with mu = 1: K = 0.5 / (0.25 + 0.25) = 1, so u <- u + step e
    law = learning.NormOptimalILC(0.5 * np.eye(2), mu=1.0, step=0.5)

    def plant(k0, block):
        y = 0.5 * block
        y[:2] += 1.0
        return y
    r = np.array([1.0, 2.0])
    res = learning.run_learning(plant, law, r, trials=2, hold=2, steps=[1.0, 0.2])
    u1 = r                                    # e = r (second period), step 1
    u2 = u1 + 0.2 * (r - 0.5 * u1)
    np.testing.assert_allclose(res.inputs, [[0, 0], u1, u2])
    np.testing.assert_allclose(res.trial_errors, [r, r - 0.5 * u1])


def test_a_step_schedule_of_one_trial():
    np.testing.assert_array_equal(learning.step_schedule(0.7, 0.1, 1), [0.7])


# --------------------------------------------------------------------------------------------
# repetitive

def test_zpetc_normalisation_in_double_precision_and_its_checks():
    B32 = np.array([0.3, 0.7, 0.11], dtype=np.float32)
    B = B32.astype(float)
    M, L, b = repetitive.zpetc([1.0, -0.5], B32, 1)
    assert b == np.sum(np.abs(B)) ** 2
    np.testing.assert_array_equal(M, repetitive.zpetc([1.0, -0.5], B, 1)[0])
    assert repetitive.learning_gain(B32, [0.3])[0] == repetitive.learning_gain(B, [0.3])[0]
    M_exact = repetitive.zpetc(frac([1.0, -0.5]), B, 1)[0]
    assert M_exact.dtype == np.float64
    np.testing.assert_array_equal(M_exact, repetitive.zpetc([1.0, -0.5], B, 1)[0])
    for A, B_, message in (([[1.0, -0.5]], [0.5], "A: expected a 1-D array with A[0] == 1"),
                           ([], [0.5], "A: expected a 1-D array with A[0] == 1"),
                           ([1.0], [[0.5]], "B: expected a 1-D array, not all zero"),
                           ([1.0], [0.0, 0.0], "B: expected a 1-D array, not all zero")):
        with pytest.raises(ValueError) as err:
            repetitive.zpetc(A, B_, 1)
        assert str(err.value) == message


def test_the_controller_refuses_other_models_by_name():
    with pytest.raises(ValueError) as err:
        repetitive.RepetitiveController("model", period=10)
    assert str(err.value) == "model: expected an ARXModel or a PeriodicARXModel"


def test_the_smallest_controller_one_point_a_period():
    c = repetitive.RepetitiveController(ident.ARXModel(A=np.array([1.0]), B=np.array([2.0]),
                                                       delay=0), period=1, q_order=0)
    assert (c.N, c.L, c.horizon) == (1, 0, 1)
    # u_rep(k) = u_rep(k-1) + w(k-1), w = e / b * B = e / 2: the error halves each period
    res = repetitive.run_repetitive(repetitive.model_plant(c.model, 4), c, [1.0], 4)
    np.testing.assert_allclose(res.error[:, 0], [1.0, 0.0, 0.0, 0.0])


def test_the_q_filter_sums_oldest_sample_first():
    """``inputs`` is u_rep(k) = sum_i q_i x(k - N + i), i ascending, accumulated left to right
    as the real-time target does (ehlib.core.fixed_point): the same additions in the same order."""
    c = repetitive.RepetitiveController(LTI, period=20)
    rng = np.random.default_rng(11)
    u_rep, w = rng.standard_normal(60), rng.standard_normal(60)
    got = c.inputs(u_rep, w, 30, 40)
    x = u_rep + w
    h = c.q_half
    expected = []
    for k in range(30, 40):
        acc = c.q[0] * x[k - 20 - h]
        for i in range(-h + 1, h + 1):
            acc = acc + c.q[i + h] * x[k - 20 + i]
        expected.append(acc)
    np.testing.assert_array_equal(got, expected)


def test_run_repetitive_result_fields():
    c = repetitive.RepetitiveController(LTI, period=20)
    r = 1e-4 * np.sin(2 * np.pi * np.arange(20) / 20)
    ff = 1e-5 * np.ones(20)
    res = repetitive.run_repetitive(repetitive.model_plant(LTI, 60), c, r, 3, feedforward=ff)
    assert res.output.shape == res.repetitive.shape == res.input.shape == (3, 20)
    np.testing.assert_allclose(res.output, r - res.error, rtol=0, atol=1e-20)
    np.testing.assert_array_equal(res.input, ff + res.repetitive)
    np.testing.assert_array_equal(res.feedforward, ff)
    assert res.feedforward is not ff
    np.testing.assert_array_equal(res.output.ravel(), LTI.simulate(res.input.ravel()))
    one = repetitive.run_repetitive(repetitive.model_plant(LTI, 20), c, r, 1)   # the smallest
    assert one.error.shape == (1, 20)
    np.testing.assert_array_equal(one.output[0], LTI.simulate(one.input[0]))
    exact = repetitive.run_repetitive(repetitive.model_plant(LTI, 60), c, frac(r), 3,
                                      feedforward=frac(ff))
    np.testing.assert_array_equal(exact.error, res.error)


def _documented_feedforward(model, r, max_cycles, tol, controller):
    """feedforward's documented search, written out: runs of 20, 40, 80, ... cycles until the
    last cycle-to-cycle change is within tol of the peak (or max_cycles)."""
    n = 20
    while True:
        res = repetitive.run_repetitive(repetitive.model_plant(model, n * r.size), controller,
                                        r, n)
        done = (np.max(np.abs(res.input[-1] - res.input[-2]))
                <= tol * np.max(np.abs(res.input[-1])))
        if done or n >= max_cycles:
            return n, done, res
        n = min(2 * n, max_cycles)


@pytest.mark.parametrize("tol, max_cycles", [(1e-2, 400), (1e-3, 60)])
def test_feedforward_follows_its_documented_search(tol, max_cycles):
    slow = ident.ARXModel(A=np.array([1.0, -0.5]), B=np.array([0.5, -0.3]), delay=1)
    r = 1e-4 * (1 + np.sin(2 * np.pi * np.arange(30) / 30))
    c = repetitive.RepetitiveController(slow, period=30, q_order=2)
    n, done, ref = _documented_feedforward(slow, r, max_cycles, tol, c)
    ff, res = repetitive.feedforward(slow, r, max_cycles=max_cycles, tol=tol, controller=c)
    assert (res.cycles_total, res.converged) == (n, done)
    assert n > 20                                    # the search went past its first run
    np.testing.assert_array_equal(res.input, ref.input)
    np.testing.assert_array_equal(ff, quantised(ref.input[-1]))


def test_feedforward_measures_the_last_change_against_the_last_peak():
    """A tolerance between two candidate criteria decides at the first run of 20 cycles: the
    change of the last cycle (not over the last two) relative to the last cycle's peak (not the
    one before)."""
    slow = ident.ARXModel(A=np.array([1.0, -0.5]), B=np.array([0.5, -0.3]), delay=1)
    r = 1e-4 * (1 + np.sin(2 * np.pi * np.arange(30) / 30))
    c = repetitive.RepetitiveController(slow, period=30)
    first = repetitive.run_repetitive(repetitive.model_plant(slow, 600), c, r, 20).input
    change = np.max(np.abs(first[-1] - first[-2]))
    over_two = np.max(np.abs(first[-1] - first[-3]))
    peak, peak_before = np.max(np.abs(first[-1])), np.max(np.abs(first[-2]))
    assert change < over_two and peak != peak_before
    ff, res = repetitive.feedforward(slow, r, tol=(change + over_two) / 2 / peak)
    assert res.cycles_total == 20 and res.converged
    tol = (change / peak + change / peak_before) / 2
    ff, res = repetitive.feedforward(slow, r, tol=tol)
    assert (res.cycles_total == 20) == bool(change <= tol * peak) == res.converged


def test_feedforward_of_a_zero_reference_converges_at_once_even_with_tol_zero():
    ff, res = repetitive.feedforward(LTI, np.zeros(20), tol=0.0)
    assert res.converged and res.cycles_total == 20 and np.all(ff == 0)


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
def test_tracking_metrics_last_one_and_its_range():
    error = np.array([[1.0, -3.0], [np.inf, 2.0], [2.0, -2.0]])
    m = repetitive.tracking_metrics(error, last=1)
    assert m["max"] == 2.0 and m["nonrepeatable_rms"] == 0.0          # documented: 0
    m = repetitive.tracking_metrics(error[:, :1].T, last=1)           # one cycle, inf in it
    assert m["nonrepeatable_rms"] == 0.0
    with pytest.raises(ValueError) as err:
        repetitive.tracking_metrics(np.zeros((3, 5)), last=4)
    assert str(err.value) == "last: must be an integer in 1..3, got 4"
    e32 = np.random.default_rng(12).standard_normal((3, 7)).astype(np.float32)
    m32, m64 = repetitive.tracking_metrics(e32, 3), repetitive.tracking_metrics(e32.astype(float), 3)
    assert m32 == m64


# --------------------------------------------------------------------------------------------
# exact numbers are numbers: the same results as floats

def test_exact_fractions_are_taken_as_floats():
    G = learning.lifted_operator(LTI, 8)
    law = learning.NormOptimalILC(G, mu=1e-2)
    r = 1e-4 * np.sin(2 * np.pi * np.arange(8) / 8)
    # OnlineLearning's gain and plant, the law's plant and bounds, learning vectors
    online = learning.OnlineLearning(frac(law.gain), gain=0.5)
    ref = learning.OnlineLearning(law.gain, gain=0.5)
    assert online.spectral_radius(frac(G)) == ref.spectral_radius(G)
    assert law.spectral_radius(frac(G)) == law.spectral_radius(G)
    bounded = learning.NormOptimalILC(G, bounds=(frac(-1e-4 * np.ones(8)), Fraction(1, 10000)))
    np.testing.assert_array_equal(bounded.bounds[0], -1e-4 * np.ones(8))
    assert bounded.bounds[1].dtype == float
    np.testing.assert_array_equal(learning.simulate_on_model(law, frac(r)),
                                  learning.simulate_on_model(law, r))
    np.testing.assert_array_equal(law.update(frac(np.zeros(8)), frac(r)),
                                  law.update(np.zeros(8), r))
    ev = Evaluation(frac(np.ones((2, 3))), np.zeros(3), np.zeros(3))
    assert ev.per_cycle("rms").tolist() == [1.0, 1.0]
    m = repetitive.tracking_metrics(frac(np.ones((2, 3))), 2)
    assert m["rms"] == 1.0
    plant = repetitive.model_plant(ident.ARXModel(A=frac(LTI.A), B=frac(LTI.B), delay=1), 5)
    np.testing.assert_array_equal(plant(0, np.ones(5)), LTI.simulate(np.ones(5)))


class _Mirror:
    """A stand-in rig whose output is its input (the evaluation module's doctest rig)."""

    def advance(self, in_xam):
        return in_xam.copy()


def test_the_rig_plant_works_in_floats_from_exact_nominal_trajectories():
    in_nom = np.array([1.0, 2.0, 3.0])
    x_nom = np.array([0.5, 0.25, 0.125])
    advance = repetitive.rig_deviation_plant(_Mirror(), frac(in_nom), frac(x_nom))
    delta = advance(2, np.array([0.1, 0.2]))               # points 2 and 0
    assert delta.dtype == np.float64
    np.testing.assert_array_equal(delta, [3.0 + 0.1 - 0.125, 1.0 + 0.2 - 0.5])


# --------------------------------------------------------------------------------------------
# the learning band and the certificate

def test_harmonic_basis_columns_and_range():
    F = learning.harmonic_basis(1, 0)                      # the smallest: the mean of one point
    np.testing.assert_array_equal(F, [[1.0]])
    k = np.arange(6)
    F = learning.harmonic_basis(6, 2)
    np.testing.assert_allclose(F[:, 0], 1 / np.sqrt(6))
    np.testing.assert_allclose(F[:, 3], np.sqrt(2 / 6) * np.cos(4 * np.pi * k / 6), atol=1e-15)
    np.testing.assert_allclose(F[:, 4], np.sqrt(2 / 6) * np.sin(4 * np.pi * k / 6), atol=1e-15)
    for N, h, message in ((True, 0, "N: must be a positive integer, got True"),
                          (0, 0, "N: must be a positive integer, got 0"),
                          (5, 3, "harmonics: must be an integer in 0..2, got 3"),
                          (6, 3, "harmonics: must be an integer in 0..2, got 3")):
        with pytest.raises(ValueError) as err:
            learning.harmonic_basis(N, h)
        assert str(err.value) == message


def test_a_basis_of_one_column_and_one_of_all_n():
    G = learning.lifted_operator(LTI, 8)
    mean_only = learning.NormOptimalILC(G, basis=learning.harmonic_basis(8, 0))
    assert mean_only.basis.shape == (8, 1)
    # the whole space as the band is no band: the same gains
    full = learning.NormOptimalILC(G, basis=np.eye(8))
    plain = learning.NormOptimalILC(G)
    np.testing.assert_allclose(full.gain, plain.gain, rtol=0, atol=4 * 2.0 ** -20)
    exact = learning.NormOptimalILC(G, basis=frac(learning.harmonic_basis(8, 2)))
    assert exact.basis.dtype == np.float64
    online = learning.OnlineLearning(plain.gain, 0.5, basis=frac(learning.harmonic_basis(8, 2)))
    assert online.basis.dtype == np.float64


@pytest.mark.parametrize("basis, message", [
    (np.zeros((8, 0)), "basis: expected a finite (8, m) matrix with 1 <= m <= 8, got shape (8, 0)"),
    (np.full((8, 1), np.nan), "basis: expected a finite (8, m) matrix with 1 <= m <= 8, "
                              "got shape (8, 1)"),
    (np.ones((8, 1)) / 2, "basis: its columns must be orthonormal (harmonic_basis)"),   # norm sqrt 2
    (np.eye(8)[:, :2] + np.eye(8)[:, 1:3] / 2, "basis: its columns must be orthonormal "
                                               "(harmonic_basis)"),
])
def test_a_basis_that_is_not_an_orthonormal_n_by_m_matrix_is_refused(basis, message):
    with pytest.raises(ValueError) as err:
        learning.NormOptimalILC(np.eye(8), basis=basis)
    assert str(err.value) == message


def test_the_banded_law_by_its_formula():
    """K = F (F^T G^T G F + (mu + rho) ||G||^2 I)^-1 F^T G^T, L = rho ||G||^2 F (...)^-1 F^T."""
    G = learning.lifted_operator(LTI, 10)
    F = learning.harmonic_basis(10, 2)
    law = learning.NormOptimalILC(G, mu=0.02, rho=0.05, basis=F)
    s2 = np.linalg.norm(G, 2) ** 2
    inner = np.linalg.inv(F.T @ G.T @ G @ F + 0.07 * s2 * np.eye(5))
    np.testing.assert_allclose(law.gain, F @ inner @ F.T @ G.T, rtol=0, atol=1e-5)
    np.testing.assert_allclose(law.leak, 0.05 * s2 * F @ inner @ F.T, rtol=0, atol=1e-5)
    # the default step, 0.5, on the one-point law of the by-hand test: 0.5 x 0.25
    assert learning.NormOptimalILC([[2.0]], mu=1.0).update([0.0], [1.0])[0] == 0.125


def _certificate_by_brute_force(law, G, r, steps, noise_rms):
    """The trials on G written out in the input itself: u <- u + s (K (r - G u + n) - L u) from
    u = 0 (law.update), the noise's covariance as the sum over trials of each trial's noise
    carried through the later trials' maps, and the radius and norm at every step."""
    N = law.N
    M = law.gain @ G + law.leak
    u, peak = np.zeros(N), 0.0
    for s in steps:
        u = law.update(u, r - G @ u, step=s)
        peak = max(peak, np.max(np.abs(u)))
    cov = np.zeros((N, N))
    for t, s in enumerate(steps):
        carry = np.eye(N)
        for later in steps[t + 1:]:
            carry = (np.eye(N) - later * M) @ carry
        inject = carry @ (s * law.gain)
        cov += noise_rms ** 2 * inject @ inject.T
    maps = [law.trial_map(G, s) for s in steps]
    return (max(np.max(np.abs(np.linalg.eigvals(T))) for T in maps),
            max(np.linalg.norm(T, 2) for T in maps), peak, 3 * np.sqrt(np.max(np.diag(cov))))


@pytest.mark.parametrize("banded", [False, True])
def test_the_certificate_is_the_trials_written_out(banded):
    N = 12
    G = learning.lifted_operator(LTI, N)
    basis = learning.harmonic_basis(N, 3) if banded else None
    law = learning.NormOptimalILC(G, mu=0.01, rho=0.02, basis=basis)
    r = 1e-4 * np.sin(2 * np.pi * np.arange(N) / N) + 2e-5
    steps = learning.step_schedule(0.9, 0.2, 6)
    plant = 1.2 * G
    c = learning.certificate(law, plant, r, steps, noise_rms=1e-6)
    radius, norm, peak, noise = _certificate_by_brute_force(law, plant, r, steps, 1e-6)
    assert c.radius == pytest.approx(radius, rel=1e-9)
    assert c.norm == pytest.approx(norm, rel=1e-9)
    assert c.input_peak == pytest.approx(peak, rel=1e-6)
    assert c.noise_peak == pytest.approx(noise, rel=1e-6)
    assert c.dimension == (7 if banded else N) and c.certified == (c.radius < 1)
    assert c.input_bound == c.input_peak + c.noise_peak
    quiet = learning.certificate(law, plant, r, steps)               # default: no noise
    assert quiet.noise_peak == 0.0 and quiet.input_peak == c.input_peak
    same = learning.certificate(law, frac(plant), frac(r), frac(steps), noise_rms=1e-6)
    assert (same.radius, same.norm, same.input_peak, same.noise_peak) == \
        (c.radius, c.norm, c.input_peak, c.noise_peak)


def test_the_certificate_reports_a_wrong_model_first():
    law = learning.NormOptimalILC(np.eye(4))
    with pytest.raises(ValueError, match=r"^G: expected a finite \(4, 4\) matrix"):
        learning.certificate(law, np.eye(3), np.zeros(5), [])


def test_contraction_factors_are_refused_with_a_band_by_name():
    law = learning.NormOptimalILC(np.eye(6), basis=learning.harmonic_basis(6, 1))
    with pytest.raises(ValueError) as err:
        law.contraction()
    assert str(err.value) == ("basis: the contraction factors are for a law without a band; "
                              "use spectral_radius(), which is restricted to the band")


def test_random_periodic_arx_default_delay_is_one():
    assert ident.random_periodic_arx(4, 1, 0, seed=0).delay == 1
