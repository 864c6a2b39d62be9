"""Every check at its boundary, every documented default, and the parts of a result that no other
test reads: the smallest valid value of each argument is accepted and the next one down refused,
and each returned field holds what its docstring says. Written against the survivors of the
mutation run (scripts/mutation_test.py): each test here fails on a plausible one-character bug."""
import inspect
import os
import warnings

import numpy as np
import pytest

from ehlib.core import evaluation, ident, learning, repetitive
from ehlib.core.evaluation import Evaluation, accept, batch_standard_error, evaluate_input


LTI = ident.ARXModel(A=np.array([1.0, -0.5]), B=np.array([0.5]), delay=1)
CTRL = repetitive.RepetitiveController(LTI, period=10)


def defaults(function):
    return {name: p.default for name, p in inspect.signature(function).parameters.items()
            if p.default is not inspect.Parameter.empty}


def test_the_documented_defaults():
    """The defaults the docstrings and the paper state (Section 6: levels held seven samples)."""
    assert defaults(ident.held_uniform)["hold"] == 7
    assert defaults(ident.estimate_delay) == {"max_delay": 10, "n_taps": 60, "significance": 4.0,
                                              "floor": 1e-6}
    assert defaults(learning.NormOptimalILC) == {"mu": 1e-2, "step": 0.5, "rho": 0.0,
                                                 "bounds": None, "basis": None}
    assert defaults(learning.run_learning)["hold"] == 3
    assert defaults(repetitive.feedforward) == {"max_cycles": 400, "tol": 1e-3,
                                                "controller": None, "bounds": None}
    assert defaults(evaluate_input) == {"cycles": 10, "settle": 3, "online": None}
    assert defaults(accept) == {"k": 2.0, "batch": evaluation.BATCH}


# --------------------------------------------------------------------------------------------
# the smallest valid value of each integer argument is accepted

def test_each_integer_argument_accepts_its_smallest_valid_value():
    assert ident.held_uniform(1, 1e-4, hold=1, seed=0).shape == (1,)
    assert np.all(ident.held_uniform(5, 0.0, seed=0) == 0.0)          # amplitude 0: all zero
    ev = Evaluation(np.arange(8.0)[:, None] * np.ones((8, 3)), np.zeros(3), np.zeros(3))
    assert batch_standard_error(ev.per_cycle(), batch=1) == pytest.approx(
        np.std(np.arange(8.0), ddof=1) / np.sqrt(8))
    assert accept(ev, ev, k=0.0, batch=1).margin == 0.0
    assert accept(ev, ev, k=1.0, batch=1).margin > 0.0
    with pytest.raises(ValueError, match="^batch: "):
        batch_standard_error(np.zeros(4), batch=0)
    with pytest.raises(ValueError, match="^batch: "):
        batch_standard_error(np.zeros(4), batch=1.5)
    with pytest.raises(ValueError, match="^k: "):
        accept(ev, ev, k=-1e-9)
    with pytest.raises(ValueError, match="^k: "):
        accept(ev, ev, k=float("inf"))


def test_ident_arguments_at_their_boundaries():
    rng = np.random.default_rng(0)
    u = rng.standard_normal(240)
    y = ident.ARXModel(A=np.array([1.0, -0.5]), B=np.array([0.5]), delay=2).simulate(u)
    assert ident.estimate_delay(u, y, n_taps=60) == 2                  # 240 = 4 x 60: enough
    with pytest.raises(ValueError, match="^u, y: 239 samples are too few for a 60-tap"):
        ident.estimate_delay(u[:239], y[:239])
    with pytest.raises(ValueError, match="^u, y: no significant response within 1 samples"):
        ident.estimate_delay(u, y, max_delay=1)
    assert ident.estimate_delay(u, y, max_delay=2) == 2                # the last lag searched
    # one period of one point: period 1 is the time-invariant fit
    m = ident.fit_periodic_arx(u, y, 1, 1, 0, 2)
    np.testing.assert_allclose(m.A[0], [1.0, -0.5], atol=1e-12)
    # the largest window is period // 2 - 1
    m = ident.fit_periodic_arx(u, y, 8, 1, 0, 2, window=3)
    assert m.window == 3
    with pytest.raises(ValueError, match=r"^window: must be an integer in 0\.\.3, got 4"):
        ident.fit_periodic_arx(u, y, 8, 1, 0, 2, window=4)
    with pytest.raises(ValueError, match="^period: "):
        ident.fit_periodic_arx(u, y, 0, 1, 0, 2)


def test_an_exactly_determined_point_is_refused_and_one_more_cycle_is_enough():
    """fit_periodic_arx needs at least as many equations per point as parameters."""
    rng = np.random.default_rng(1)
    period, na, nb = 5, 1, 1                         # 3 parameters a point
    u = rng.standard_normal(period * 4)
    y = ident.random_periodic_arx(period, na, nb, seed=2).simulate(u)
    # lag = delay + nb = 2: the first cycle loses points 0-1, which keep 3 cycles of 4
    m = ident.fit_periodic_arx(u, y, period, na, nb, 1)
    assert m.A.shape == (period, 2)
    with pytest.raises(ValueError, match="^u, y: "):
        ident.fit_periodic_arx(u[:period * 3], y[:period * 3], period, na, nb, 1)


def test_a_poorly_excited_fit_warns_with_its_own_category_from_the_callers_line():
    u = np.ones(400)                    # a constant input: u(k-1) and u(k-2) are one column
    y = ident.ARXModel(A=np.array([1.0, -0.5]), B=np.array([0.5]), delay=1).simulate(u)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        ident.fit_arx(u, y, 2, 2, 1)
        ident.fit_periodic_arx(u, y, 10, 2, 2, 1)
    ours = [w for w in caught if issubclass(w.category, ident.PoorExcitationWarning)]
    assert [w.message.args[0].split(":")[0] for w in ours] == ["fit_arx", "fit_periodic_arx"]
    if "MUTANT_UNDER_TEST" not in os.environ:       # mutmut's trampoline adds a frame
        assert all(w.filename == __file__ for w in ours)               # stacklevel 2


def test_fit_arx_refuses_one_equation_short_of_its_parameters():
    rng = np.random.default_rng(3)
    u = rng.standard_normal(9)
    y = rng.standard_normal(9)
    # na = nb = 2, delay 1: lag 3, 5 parameters; 8 samples give 5 equations, 7 give 4
    ident.fit_arx(u[:8], y[:8], 2, 2, 1)
    with pytest.raises(ValueError, match=r"^u, y: 7 samples give 4 equations for 5 parameters"):
        ident.fit_arx(u[:7], y[:7], 2, 2, 1)


def test_the_regressors_hold_exactly_the_lagged_samples():
    u = np.arange(1.0, 7.0)
    y = 10 * np.arange(1.0, 7.0)
    phi, lag = ident.regressors(u, y, na=2, nb=1, delay=2)
    assert lag == 3
    expected = np.array([[0, 0, 0, 0], [-10, 0, 0, 0], [-20, -10, 1, 0], [-30, -20, 2, 1],
                         [-40, -30, 3, 2], [-50, -40, 4, 3]], dtype=float)
    np.testing.assert_array_equal(phi, expected)
    phi, lag = ident.regressors(u[:2], y[:2], na=0, nb=1, delay=1)    # shift 2 = n: no column
    np.testing.assert_array_equal(phi, [[0, 0], [1, 0]])


def test_checks_name_their_argument_exactly():
    Z = np.zeros(10)
    cases = [
        (lambda: ident.fit_arx(np.zeros((2, 5)), np.zeros((2, 5)), 1, 1, 1), "u: expected a 1-D"),
        (lambda: ident.fit_arx(Z, np.zeros((2, 5)), 1, 1, 1), "y: expected a 1-D"),
        (lambda: ident.fit_arx(Z, np.full(10, np.inf), 1, 1, 1), "y: contains NaN or infinite"),
        (lambda: ident.fit_arx(Z, Z, 1.5, 1, 1), "na: must be an integer >= 0, got 1.5"),
        (lambda: ident.fit_arx(Z, Z, 1, -1, 1), "nb: must be an integer >= 0, got -1"),
        (lambda: ident.fit_arx(Z, Z, 1, 1, -1), "delay: must be an integer >= 0, got -1"),
        (lambda: ident.held_uniform(2.5, 1.0), "n: must be a positive integer, got 2.5"),
        (lambda: ident.held_uniform(0, 1.0), "n: must be a positive integer, got 0"),
        (lambda: ident.held_uniform(3, 1.0, hold=0), "hold: must be a positive integer, got 0"),
        (lambda: ident.held_uniform(3, np.nan), "amplitude: must be finite and >= 0, got nan"),
        (lambda: ident.held_uniform(3, -1e-9), "amplitude: must be finite and >= 0"),
        (lambda: ident.ARXModel(A=np.array([1.0]), B=np.array([1.0]), delay=0).to_tf(0.0),
         "dt: must be a positive sample time, got 0.0"),
        (lambda: ident.PeriodicARXModel.from_lti(
            ident.ARXModel(A=np.array([1.0]), B=np.array([1.0]), delay=0), 2).to_control(0.0),
         "dt: must be a positive sample time, got 0.0"),
        (lambda: ident.predict_free_run(np.ones((2, 1)), np.ones((2, 1)), 0, Z, noise=Z[:3]),
         "noise: expected shape (10,), got (3,)"),
        (lambda: evaluate_input(None, Z, Z[:5]),
         "in_xam, reference: expected two 1-D arrays of the period's length"),
        (lambda: evaluate_input(None, Z, Z, cycles=0), "cycles: must be an integer >= 1, got 0"),
        (lambda: evaluate_input(None, Z, Z, settle=-1), "settle: must be an integer >= 0, got -1"),
        (lambda: evaluate_input(None, Z, Z, cycles=1.5), "cycles: must be an integer >= 1"),
        (lambda: repetitive.rig_deviation_plant(None, Z, Z[:5]),
         "in_nom, x_nom: expected two 1-D arrays of the period's length"),
        (lambda: repetitive.rig_deviation_plant(None, np.zeros((2, 5)), np.zeros((2, 5))),
         "in_nom, x_nom: expected two 1-D arrays"),
        (lambda: learning.NormOptimalILC(np.eye(3)[:2]), "G: expected a square (N, N) matrix"),
        (lambda: learning.NormOptimalILC(np.zeros((0, 0))), "G: expected a square (N, N) matrix"),
        (lambda: learning.NormOptimalILC(np.ones(3)), "G: expected a square (N, N) matrix"),
        (lambda: learning.NormOptimalILC(np.full((2, 2), np.nan)),
         "G: contains NaN or infinite values"),
        (lambda: learning.NormOptimalILC(np.zeros((2, 2))),
         "G: is zero; the model has no gain to learn with"),
        (lambda: learning.NormOptimalILC(np.eye(2), rho=-1e-9), "rho: must be >= 0"),
        (lambda: learning.NormOptimalILC(np.eye(2), rho=np.inf), "rho: must be >= 0"),
        (lambda: learning.NormOptimalILC(np.eye(2), bounds=(1.0, 1.0)),
         "bounds: expected (lower, upper) with lower < upper, no NaN"),
        (lambda: learning.NormOptimalILC(np.eye(2), bounds=(np.nan, 1.0)),
         "bounds: expected (lower, upper) with lower < upper, no NaN"),
        (lambda: learning.NormOptimalILC(np.eye(2), bounds=(0.0, np.nan)),
         "bounds: expected (lower, upper) with lower < upper, no NaN"),
        (lambda: learning.NormOptimalILC(np.eye(2), bounds=(0.0, [1.0, 2.0, 3.0])),
         "bounds: expected (lower, upper), each a number or 2 values"),
        (lambda: learning.NormOptimalILC(np.eye(2), rho=0.1).contraction(),
         "rho: the contraction factors hold for rho = 0 only; use spectral_radius() for a law"),
        (lambda: learning.NormOptimalILC(np.eye(2)).update(np.zeros(3), np.zeros(2)),
         "delta_in: "),
        (lambda: learning.NormOptimalILC(np.eye(2)).update(np.zeros(2), np.zeros(3)), "e: "),
        (lambda: learning.OnlineLearning(np.eye(2), 0.5).update(np.zeros(3), np.zeros(2)), "v: "),
        (lambda: learning.OnlineLearning(np.eye(2), 0.5).update(np.zeros(2), [np.nan, 0]), "e: "),
        (lambda: learning.OnlineLearning(np.eye(2), 0.5, forget=1.0 + 1e-12), "forget: "),
        (lambda: learning.simulate_on_model(learning.NormOptimalILC(np.eye(2)), np.zeros(3)),
         "r_delta: "),
        (lambda: learning.run_learning(None, learning.NormOptimalILC(np.eye(2)), np.zeros(3), 1),
         "r_delta: "),
        (lambda: learning.run_learning(None, learning.NormOptimalILC(np.eye(2)), np.zeros(2), 1,
                                       delta_in=np.zeros(3)), "delta_in: "),
        (lambda: learning.run_learning(None, learning.NormOptimalILC(np.eye(2)), np.zeros(2), 1,
                                       hold=0), "hold: must be a positive integer, got 0"),
        (lambda: learning.run_learning(None, learning.NormOptimalILC(np.eye(2)), np.zeros(2), 0),
         "trials: must be a positive integer, got 0"),
        (lambda: learning.step_schedule(1.0, 0.5, 0), "trials: "),
        (lambda: learning.step_schedule(1.0, 0.5, 1.5), "trials: "),
        (lambda: repetitive.run_repetitive(None, CTRL, Z, n_cycles=0), "n_cycles: "),
        (lambda: repetitive.run_repetitive(None, CTRL, Z, n_cycles=1.5), "n_cycles: "),
        (lambda: repetitive.run_repetitive(None, CTRL, np.full(10, np.inf), 1),
         "r_delta: contains NaN or infinite values"),
        (lambda: repetitive.run_repetitive(None, CTRL, Z, 1, feedforward=np.zeros(9)),
         "feedforward: "),
        (lambda: repetitive.run_repetitive(None, CTRL, Z, 1, feedforward=np.full(10, np.nan)),
         "feedforward: "),
        (lambda: learning.lifted_operator(ident.ARXModel(A=np.array([1.0, -0.5]),
                                                         B=np.array([0.5]), delay=1)),
         "period: needed with a time-invariant model"),
        (lambda: learning.lifted_operator("model", period=3),
         "model: expected an ARXModel or a PeriodicARXModel"),
        (lambda: learning.lifted_operator(ident.PeriodicARXModel.from_lti(ident.ARXModel(
            A=np.array([1.0, np.inf]), B=np.array([0.5]), delay=1), 3)),
         "model: coefficients contain NaN or infinite values"),
    ]
    for call, start in cases:
        with pytest.raises(ValueError) as info:
            call()
        assert str(info.value).startswith(start), (start, str(info.value))


# --------------------------------------------------------------------------------------------
# the evaluation: what evaluate_input returns, batch means over several figures, the rule's edges

class Counter:
    """A rig whose output in period p is p micrometres at every point (p from 0): it shows
    which periods were kept, and how many samples were asked for."""

    def __init__(self, N):
        self.N, self.samples, self.inputs = N, 0, []

    def advance(self, in_xam):
        in_xam = np.asarray(in_xam, dtype=float)
        first = self.samples
        self.samples += in_xam.size
        self.inputs.append(in_xam.copy())
        return 1e-6 * (np.arange(first, self.samples) // self.N).astype(float)


def test_evaluate_input_discards_the_settling_periods_and_keeps_the_rest_in_order():
    rig = Counter(4)
    reference = np.array([1.0, 2.0, 3.0, 4.0]) * 1e-6
    ev = evaluate_input(rig, [1, 2, 3, 4], reference, cycles=3, settle=2)   # integers: floats
    np.testing.assert_allclose(ev.error, reference[None, :] - 1e-6 * np.array([[2], [3], [4]]))
    np.testing.assert_allclose(ev.output, np.full(4, 3e-6))                 # periods 2-4
    assert ev.input.dtype == float and rig.samples == 20
    np.testing.assert_array_equal(rig.inputs[0], np.tile([1.0, 2.0, 3.0, 4.0], 5))
    assert evaluate_input(Counter(4), np.zeros(4), np.zeros(4), cycles=1, settle=0).n_cycles == 1


def test_evaluate_input_with_its_online_loop_adds_the_learnt_correction_each_period():
    N = 3
    online = learning.OnlineLearning(np.eye(N), 0.5, forget=1.0)

    class Echo:                                 # output = input: the error halves each period
        def advance(self, in_xam):
            return np.asarray(in_xam, dtype=float).copy()

    reference = np.array([4.0, -2.0, 1.0])
    ev = evaluate_input(Echo(), np.zeros(N), reference, cycles=3, settle=1, online=online)
    # v after p periods is (1 - 0.5^p) r: outputs 0, r/2, 3r/4, 7r/8; the first is discarded
    np.testing.assert_allclose(ev.error, reference[None, :] * np.array([[0.5], [0.25], [0.125]]))
    np.testing.assert_array_equal(ev.input, np.zeros(N))                 # the fixed part only
    with pytest.raises(ValueError, match="^online: its gain is for 3 points a period, not 4"):
        evaluate_input(Echo(), np.zeros(4), np.zeros(4), online=online)


def test_batch_means_over_several_figures_are_taken_figure_by_figure():
    rng = np.random.default_rng(4)
    values = rng.standard_normal((40, 3))
    se = batch_standard_error(values, batch=10)
    assert se.shape == (3,)
    for i in range(3):
        assert se[i] == pytest.approx(batch_standard_error(values[:, i], batch=10), rel=1e-14)
    short = batch_standard_error(values[:19], batch=10)       # one batch: NaN for each figure
    assert short.shape == (3,) and np.all(np.isnan(short))
    assert isinstance(batch_standard_error(values[:, 0], batch=10), float)
    assert batch_standard_error([1, 3, 1, 3], batch=2) == 0.0               # integers accepted
    deep = batch_standard_error(rng.standard_normal((20, 2, 3)), batch=5)
    assert deep.shape == (2, 3)


def per_period(rms, max_, N=100):
    """An Evaluation whose periods have exactly the given RMS (a square wave +-rms) and maximum
    (one sample of each period raised to it)."""
    rows = []
    for r, m in zip(rms, max_):
        row = np.full(N, r, dtype=float)
        row[::2] = -r
        rows.append(row)
    ev = Evaluation(np.array(rows), np.zeros(N), np.zeros(N))
    # the maximum: replace one sample and rescale the rest to keep the RMS
    for i, (r, m) in enumerate(zip(rms, max_)):
        rest = np.sqrt((N * r ** 2 - m ** 2) / (N - 1))
        ev.error[i] = np.where(np.arange(N) % 2, rest, -rest)
        ev.error[i, 0] = m
    return ev


def test_the_rule_refuses_an_rms_gain_that_costs_more_than_the_noise_at_the_maximum():
    current = per_period(np.repeat([24.0, 26.0], 10), np.repeat([40.0, 44.0], 10))
    # RMS 5 lower beyond its margin (2 sqrt(2)); maximum higher by exactly 0, then by 3 and 9
    for d_max, accepted in ((0.0, True), (3.0, True), (9.0, False)):
        cand = per_period(np.repeat([19.0, 21.0], 10), np.repeat([40.0, 44.0], 10) + d_max)
        d = accept(cand, current, k=2.0)
        assert d.accepted is accepted, d_max
        assert d.margin == pytest.approx(2 * np.sqrt(2), rel=1e-9)
        assert d.rms_change == pytest.approx(-5.0, rel=1e-9)
        assert d.max_change == pytest.approx(d_max, abs=1e-9)


def test_a_lower_maximum_alone_is_accepted_with_its_own_reason():
    current = per_period(np.repeat([24.0, 26.0], 10), np.repeat([40.0, 44.0], 10))
    cand = per_period(np.repeat([24.0, 26.0], 10), np.repeat([30.0, 34.0], 10))
    d = accept(cand, current, k=2.0)
    assert d.accepted and d.reason == "maximum error lower beyond the noise"
    assert d.verdict == "accepted" and d.summary == "accepted - maximum error lower beyond the noise"
    # the slack: the per-period maxima 40, 44 have batch means 40 and 44 (SE 2 each, 2 sqrt 2
    # for the difference, margin 4 sqrt 2); the maximum is 10 lower, so moving it up by
    # 10 - 4 sqrt 2 makes it not accepted: (10 - 4 sqrt 2) / (2 sqrt 2) = 1.54 standard errors,
    # nearer than the RMS edge (2 standard errors)
    assert d.slack == pytest.approx((10 - 4 * np.sqrt(2)) / (2 * np.sqrt(2)), rel=1e-6)
    assert d.nearest == "not better by more than the noise"


@pytest.mark.parametrize("d_rms, d_max, expected", [
    (-1.0, 0.0, (False, "not better by more than the noise")),    # exactly at the RMS margin
    (-1.0 - 1e-12, 2.0, (True, "RMS error lower beyond the noise")),   # maximum at its margin
    (0.0, -2.0, (False, "not better by more than the noise")),    # exactly at the max margin
    (1.0, -2.0 - 1e-12, (True, "maximum error lower beyond the noise")),  # RMS at its margin
    (1.0, 0.0, (False, "not better by more than the noise")),     # RMS higher by its margin
    (0.0, 2.0, (False, "not better by more than the noise")),     # maximum higher by its margin
    (1.0 + 1e-12, 0.0, (False, "worse beyond the noise")),
    (0.0, 2.0 + 1e-12, (False, "worse beyond the noise")),
    (-5.0, 2.0 + 1e-12, (False, "worse beyond the noise")),
])
def test_the_verdict_on_each_edge_of_its_margins(d_rms, d_max, expected):
    assert evaluation._verdict(d_rms, d_max, 1.0, 2.0) == expected


def test_the_slack_is_the_distance_to_the_nearest_other_outcome_in_standard_errors():
    # margins 1 (RMS) and 2 (max) at k = 2: standard errors 0.5 and 1
    assert evaluation._slack(-3.0, 0.0, 1.0, 2.0, 2.0) == pytest.approx((2.0, "worse beyond the noise"))
    # RMS lower by 1.5: 0.5 / 0.5 = 1 SE from the RMS edge; the max edge is 2 SE away
    best, nearest = evaluation._slack(-1.5, 0.0, 1.0, 2.0, 2.0)
    assert best == pytest.approx(1.0) and nearest == "not better by more than the noise"
    best, nearest = evaluation._slack(0.0, 0.0, 1.0, 2.0, 2.0)     # not accepted: 2 SE to accept
    assert best == pytest.approx(2.0) and nearest == "RMS error lower beyond the noise"
    assert evaluation._slack(0.0, 0.0, 0.0, 0.0, 2.0) == (float("inf"), "")   # no noise measured
    assert evaluation._slack(0.0, 0.0, 1.0, 2.0, 0.0) == (float("inf"), "")   # k = 0
    best, _ = evaluation._slack(0.0, -3.0, 0.0, 2.0, 2.0)     # only the max has a margin
    assert best == pytest.approx(1.0)


def test_accept_without_enough_batches_or_with_a_failed_run():
    short = per_period([20.0] * 5, [30.0] * 5)
    d = accept(per_period([10.0] * 5, [20.0] * 5), short)
    assert d.accepted and d.margin == 0.0 and d.slack == float("inf")
    none = accept(None, short)
    assert none.reason == "no result on the rig" and not none.accepted
    assert np.isnan(none.margin) and np.isnan(none.rms_change) and np.isnan(none.max_change)
    nan = per_period([20.0] * 5, [30.0] * 5)
    nan.error[0, 3] = np.nan
    for cand, cur in ((nan, short), (short, nan)):
        d = accept(cand, cur)
        assert d.accepted is False and d.reason == "not finite" and d.margin == 0.0
        assert np.isnan(d.rms_change) and np.isnan(d.max_change)


# --------------------------------------------------------------------------------------------
# learning: bounds, the input penalty's sign, the loop's bookkeeping

def test_a_bounded_update_is_the_bounded_least_squares_and_is_clipped():
    """G = 2 I, mu = 0.01: the unbounded change is 2 e / (4 + 0.04); bounds [-1, 0.1] cut it."""
    law = learning.NormOptimalILC(2 * np.eye(3), mu=0.01, step=1.0, bounds=(-1.0, 0.1))
    e = np.array([1.0, -1.0, 0.01])
    u = law.update(np.zeros(3), e)
    free = 2 * e / 4.04
    np.testing.assert_allclose(u, np.clip(free, -1.0, 0.1), atol=1e-9)
    # from an input outside the bounds the change first brings it back: the upper bound wins
    u = law.update(np.array([0.5, 0.0, 0.0]), np.zeros(3))
    np.testing.assert_allclose(u, [0.1, 0.0, 0.0], atol=1e-9)
    # a step of 1.5 overshoots the bound and is clipped to it
    law = learning.NormOptimalILC(2 * np.eye(3), mu=0.01, step=1.5, bounds=([-1.0] * 3, [0.4] * 3))
    u = law.update(np.zeros(3), np.array([0.5, -0.5, 0.0]))
    np.testing.assert_allclose(u, [min(1.5 * 1.0 / 4.04, 0.4), -1.5 / 4.04, 0.0], atol=1e-9)
    lower, upper = law.bounds
    assert lower.shape == upper.shape == (3,) and lower.dtype == float


def test_the_input_penalty_leaks_the_input_towards_zero_with_the_formulas_weight():
    """G = I: gain 1 / (1 + mu + rho), leak rho / (1 + mu + rho) (norm 1)."""
    mu, rho, step = 0.1, 0.4, 0.5
    law = learning.NormOptimalILC(np.eye(2), mu=mu, rho=rho, step=step)
    u = law.update(np.array([1.0, -2.0]), np.zeros(2))
    np.testing.assert_allclose(u, np.array([1.0, -2.0]) * (1 - step * rho / (1 + mu + rho)),
                               rtol=1e-5)
    # the same with bounds (the least-squares path) gives the same input
    bounded = learning.NormOptimalILC(np.eye(2), mu=mu, rho=rho, step=step, bounds=(-10, 10))
    np.testing.assert_allclose(bounded.update(np.array([1.0, -2.0]), np.zeros(2)), u, rtol=1e-5)
    radius = law.spectral_radius()
    assert radius == pytest.approx(1 - step * (1 + rho) / (1 + mu + rho), rel=1e-5)
    assert law.spectral_radius(G=2 * np.eye(2), step=1.0) == pytest.approx(
        abs(1 - (2 + rho) / (1 + mu + rho)), rel=1e-5)
    online = learning.OnlineLearning(np.eye(2), 0.5, forget=0.9)
    assert online.N == 2
    assert online.spectral_radius(np.eye(2).tolist()) == pytest.approx(0.4)


def test_the_learning_loop_holds_each_input_and_learns_from_the_mean_of_all_but_the_first():
    N, calls = 2, []

    def advance(k0, block):
        calls.append((k0, np.array(block)))
        period = len(calls) - 1
        # the first period of a trial is off by 1 (a transient), the others exact
        out = np.tile([1.0, 2.0], block.size // N).reshape(-1, N) + period
        out[0] += 1.0
        return out.ravel()

    law = learning.NormOptimalILC(np.eye(N), mu=1e-9, step=1.0)
    start = np.array([0.1, 0.2])
    res = learning.run_learning(advance, law, np.zeros(N), 2, hold=3, delta_in=start,
                                steps=[1, 1])
    assert [k0 for k0, _ in calls] == [0, 3 * N]
    np.testing.assert_array_equal(calls[0][1], np.tile(start, 3))
    assert res.hold == 3 and res.n_cycles == 6 and res.n_trials == 2
    np.testing.assert_array_equal(res.input[:3], np.tile(start, (3, 1)))
    np.testing.assert_array_equal(res.output[0], [2.0, 3.0])
    # trial 0: periods [2,3], [1,2], [1,2]: the mean of the last two is [1, 2], error -[1, 2]
    np.testing.assert_allclose(res.trial_errors[0], [-1.0, -2.0])
    np.testing.assert_allclose(res.inputs[1], start - [1.0, 2.0], atol=1e-6)
    np.testing.assert_array_equal(res.input[3:], np.tile(res.inputs[1], (3, 1)))
    np.testing.assert_allclose(res.error, -res.output)
    # one period a trial: that period is the error learnt from
    calls.clear()
    res = learning.run_learning(advance, law, np.zeros(N), 1, hold=1)
    np.testing.assert_allclose(res.trial_errors[0], [-2.0, -3.0])
    with pytest.raises(ValueError, match=r"^steps: expected one step per trial \(2\)"):
        learning.run_learning(advance, law, np.zeros(N), 2, steps=[0.5])


def test_the_model_simulation_takes_the_steps_it_is_given():
    law = learning.NormOptimalILC(np.eye(2), mu=1e-9, step=0.5)
    r = np.array([1.0, -1.0])
    errors = learning.simulate_on_model(law, r)
    assert errors.shape == (11, 2)
    np.testing.assert_allclose(errors[1], 0.5 * r, rtol=1e-6)            # the law's own step
    errors = learning.simulate_on_model(law, r, steps=[1, 1])             # integers: floats
    assert errors.shape == (3, 2)
    np.testing.assert_allclose(errors[1], 0.0, atol=1e-6)
    np.testing.assert_allclose(learning.step_schedule(0.9, 0.3, 1), [0.9])
    np.testing.assert_allclose(learning.step_schedule(0.9, 0.3, 2), [0.9, 0.3])
    np.testing.assert_allclose(learning.step_schedule(0.9, 0.3, 4), [0.9, 0.7, 0.5, 0.3])


def test_the_lifted_operator_checks_the_period_it_is_given():
    model = ident.random_periodic_arx(4, 1, 0, seed=0)
    G = learning.lifted_operator(model, period=4)
    np.testing.assert_array_equal(G, learning.lifted_operator(model))
    with pytest.raises(ValueError, match="^period: "):
        learning.lifted_operator(model, period=5)


# --------------------------------------------------------------------------------------------
# ident: the generator argument, and the standard errors' guards

def test_a_generator_is_used_as_it_is_and_a_seed_makes_one():
    rng = np.random.default_rng(5)
    first = ident.held_uniform(6, 1.0, hold=2, seed=rng)
    second = ident.held_uniform(6, 1.0, hold=2, seed=rng)        # the same generator, moved on
    assert not np.array_equal(first, second)
    np.testing.assert_array_equal(ident.held_uniform(6, 1.0, hold=2, seed=5), first)


def test_the_standard_errors_refuse_what_they_do_not_cover():
    rng = np.random.default_rng(6)
    u = rng.standard_normal(8 * 6)
    y = ident.random_periodic_arx(8, 1, 0, seed=1).simulate(u)
    windowed = ident.fit_periodic_arx(u, y, 8, 1, 0, 1, window=1)
    with pytest.raises(ValueError, match="^model: standard errors are for a model fitted without"):
        ident.periodic_standard_errors(windowed, u, y)
    model = ident.fit_periodic_arx(u, y, 8, 1, 0, 1)
    with pytest.raises(ValueError, match="^u, y: length 47 is not a whole number of periods of 8"):
        ident.periodic_standard_errors(model, u[:47], y[:47])
    with pytest.raises(ValueError, match="^u: "):
        ident.periodic_standard_errors(model, u[:, None], y)
    two = ident.fit_periodic_arx(u[:24], y[:24], 8, 1, 0, 1)     # 3 cycles, point 0 has 2
    with pytest.raises(ValueError, match="^u, y: point 0 has no residual degrees of freedom"):
        ident.periodic_standard_errors(two, u[:16], y[:16])


# --------------------------------------------------------------------------------------------
# repetitive: the rig about its nominal trajectories, the feedforward's stopping rule

def test_the_rig_deviation_plant_adds_the_nominal_input_and_removes_the_nominal_output():
    rig = Counter(3)
    in_nom, x_nom = np.array([1.0, 2.0, 3.0]), 1e-6 * np.array([0.0, 1.0, 2.0])
    advance = repetitive.rig_deviation_plant(rig, in_nom.tolist(), x_nom.tolist())
    du = np.array([0.5, 0.5, 0.5, 0.5])
    dx = advance(2, du)                                       # samples 2..5: points 2, 0, 1, 2
    np.testing.assert_array_equal(rig.inputs[0], [3.5, 1.5, 2.5, 3.5])
    # the counter's own samples 0..2 read 0, its sample 3 reads 1 um
    np.testing.assert_allclose(dx, 1e-6 * (np.array([0, 0, 0, 1]) - np.array([2, 0, 1, 2])))


def test_the_feedforward_doubles_its_run_until_the_input_settles_and_says_so():
    model = ident.ARXModel(A=np.array([1.0, -0.5]), B=np.array([0.5]), delay=1)
    r = 1e-4 * np.sin(2 * np.pi * np.arange(20) / 20)
    ff, res = repetitive.feedforward(model, r)
    assert res.converged and res.cycles_total in (20, 40, 80, 160, 320, 400)
    np.testing.assert_allclose(ff, res.input[-1], atol=2e-6 * np.max(np.abs(ff)))
    change = np.max(np.abs(res.input[-1] - res.input[-2]))
    assert change <= 1e-3 * np.max(np.abs(res.input[-1]))
    # a tolerance that cannot be met stops at max_cycles, not converged
    ff, res = repetitive.feedforward(model, r, max_cycles=30, tol=0.0)
    assert res.cycles_total == 30 and not res.converged
    # the shortest run that meets the tolerance: the run before it did not
    ff, res = repetitive.feedforward(model, r, tol=1e-6)
    assert res.converged
    if res.cycles_total > 20:
        _, shorter = repetitive.feedforward(model, r, max_cycles=res.cycles_total // 2, tol=1e-6)
        assert not shorter.converged


def test_exactly_singular_regressors_give_the_minimum_norm_fit_and_a_warning_not_a_crash():
    """An input that is zero everywhere leaves the B columns of every point's regressors zero:
    the fit warns that the data do not excite the model and gives B = 0 (the minimum-norm
    solution) and the A of the output alone, on every machine (rounding decided, for nearly
    singular data, whether a raw LinAlgError came out instead)."""
    rng = np.random.default_rng(7)
    y = np.zeros(200)
    e = rng.standard_normal(200)
    for k in range(1, 200):
        y[k] = 0.5 * y[k - 1] + e[k]
    with pytest.warns(ident.PoorExcitationWarning, match="^fit_periodic_arx: "):
        warnings.simplefilter("error", RuntimeWarning)     # and no division warning of numpy's
        m = ident.fit_periodic_arx(np.zeros(200), y, 10, 1, 0, 1)
    assert np.all(np.isfinite(m.A)) and np.all(m.B == 0.0)
    for j in range(10):                         # each point's own regression of y on -y(k-1)
        rows = np.arange(j, 200, 10)
        rows = rows[rows >= 1]                  # lag 1: the first sample has no history
        a = -np.dot(y[rows - 1], y[rows]) / np.dot(y[rows - 1], y[rows - 1])
        assert m.A[j, 1] == pytest.approx(a, rel=1e-9)
