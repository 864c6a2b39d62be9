"""Known answers for the paper's equations and the procedure's rules, computed independently of
the implementation: by hand, from the defining formula, or by brute force."""
import numpy as np
import pytest

from ehlib.core import fixed_point, ident, learning, repetitive
from ehlib.core.evaluation import Evaluation, accept, batch_standard_error


def stored_close(actual, expected):
    """Equal to the resolution a target stores a table with (ehlib.core.fixed_point.quantised)."""
    scale = np.max(np.abs(expected))
    np.testing.assert_allclose(actual, expected, rtol=0, atol=scale * 2.0 ** -fixed_point.TABLE_BITS)


# --------------------------------------------------------------------------------------------
# eq. (15): the weights of the scheduled controller, by hand, for a model of three points

A1 = np.array([-0.5, -0.3, -0.7])           # A_t = 1 + a_t q^-1
B0 = np.array([0.2, 0.4, 0.1])              # B_t = b0_t + b1_t q^-1
B1 = np.array([0.1, -0.2, 0.3])
D = 1                                        # delay: L = d + nb = 2


def three_point_model():
    A = np.column_stack([np.ones(3), A1])
    B = np.column_stack([B0, B1])
    return ident.PeriodicARXModel(A=A, B=B, delay=D)


def test_input_scheduling_uses_the_whole_inverse_of_the_point_u_k_moves_first():
    """W[k] = M_j with j = (k + d) mod N and M_j = A_j(q^-1) q^-1 B_j(q) / b_j, written out:
    M_j = [b1, b0 + a b1, a b0] / (|b0| + |b1|)^2 in powers of q^-1."""
    c = repetitive.RepetitiveController(three_point_model(), q_order=0, scheduling="input")
    expected = np.zeros((3, 3))
    for k in range(3):
        j = (k + D) % 3
        b = (abs(B0[j]) + abs(B1[j])) ** 2
        expected[k] = [B1[j] / b, (B0[j] + A1[j] * B1[j]) / b, A1[j] * B0[j] / b]
    assert c.L == 2
    stored_close(c.W, expected)


def test_output_scheduling_applies_each_coefficient_at_its_own_output_point():
    """w(k) = sum_l B_l(t) v(t) / b_t at t = k + d + l, v(t) = e(t) + a_t e(t - 1); with
    w(k) = sum_m W[k, m] e(k + L - m):
    l = 0, t = k + 1: b0_t / b_t (e(k + 1) + a_t e(k))      -> m = 1 and m = 2;
    l = 1, t = k + 2: b1_t / b_t (e(k + 2) + a_t e(k + 1))  -> m = 0 and m = 1."""
    c = repetitive.RepetitiveController(three_point_model(), q_order=0, scheduling="output")
    b = (np.abs(B0) + np.abs(B1)) ** 2
    expected = np.zeros((3, 3))
    for k in range(3):
        t0, t1 = (k + 1) % 3, (k + 2) % 3
        expected[k, 1] += B0[t0] / b[t0]
        expected[k, 2] += B0[t0] * A1[t0] / b[t0]
        expected[k, 0] += B1[t1] / b[t1]
        expected[k, 1] += B1[t1] * A1[t1] / b[t1]
    stored_close(c.W, expected)
    # the two conventions differ for a periodic model (and agree for a time-invariant one)
    assert not np.allclose(expected, repetitive.RepetitiveController(
        three_point_model(), q_order=0, scheduling="input").W)


def test_a_correction_is_the_weighted_future_error():
    """corrections(e, k0, k1)[k] = sum_m W[k mod N, m] e(k + L - m), e before 0 is zero."""
    c = repetitive.RepetitiveController(three_point_model(), q_order=0)
    e = np.arange(1.0, 13.0)
    w = c.corrections(e, 0, 8)
    for k in range(8):
        expected = sum(c.W[k % 3, m] * e[k + c.L - m] for m in range(3) if k + c.L - m >= 0)
        assert w[k] == pytest.approx(expected, rel=1e-14)


# --------------------------------------------------------------------------------------------
# the learning laws against their formulas

def test_the_norm_optimal_gain_is_its_formula_for_a_g_whose_norm_is_not_one():
    rng = np.random.default_rng(7)
    G = 3.0 * rng.standard_normal((12, 12))
    norm = np.linalg.norm(G, 2)
    assert abs(norm - 1) > 1
    mu, rho = 0.05, 0.01
    law = learning.NormOptimalILC(G, mu=mu, rho=rho, step=0.7)
    inverse = np.linalg.inv(G.T @ G + (mu + rho) * norm ** 2 * np.eye(12))
    stored_close(law.gain, inverse @ G.T)
    stored_close(law.leak, rho * norm ** 2 * inverse)
    # one update: delta_in + step (K e - L delta_in)
    e, delta_in = rng.standard_normal(12), rng.standard_normal(12)
    np.testing.assert_allclose(law.update(delta_in, e),
                               delta_in + 0.7 * (law.gain @ e - law.leak @ delta_in), rtol=1e-12)
    np.testing.assert_allclose(law.update(delta_in, e, step=0.2),
                               delta_in + 0.2 * (law.gain @ e - law.leak @ delta_in), rtol=1e-12)


def test_the_online_loop_forgets_its_previous_correction_and_adds_the_new_one():
    rng = np.random.default_rng(8)
    K = rng.standard_normal((6, 6))
    online = learning.OnlineLearning(K, gain=0.4, forget=0.8)
    v, e = rng.standard_normal(6), rng.standard_normal(6)
    np.testing.assert_allclose(online.update(v, e), 0.8 * v + 0.4 * (online.K @ e), rtol=1e-12)
    # its stability figure: the spectral radius of forget I - gain K G
    G = rng.standard_normal((6, 6))
    expected = np.max(np.abs(np.linalg.eigvals(0.8 * np.eye(6) - 0.4 * online.K @ G)))
    assert online.spectral_radius(G) == pytest.approx(expected, rel=1e-10)


# --------------------------------------------------------------------------------------------
# the evaluation: batch means and the acceptance rule at its margin

def test_batch_means_of_a_series_whose_answer_is_known():
    series = np.r_[np.full(10, 1.0), np.full(10, 3.0), np.full(5, 100.0)]   # the last 5 unused
    # batch means 1 and 3: their spread sqrt(2) over sqrt(2 batches)
    assert batch_standard_error(series) == pytest.approx(1.0, rel=1e-14)
    assert batch_standard_error(series[:20], batch=5) == pytest.approx(
        np.std([1, 1, 3, 3], ddof=1) / 2, rel=1e-14)
    assert np.isnan(batch_standard_error(series[:19]))                       # one batch only


PEAK = 30.0


def periods(rms, peak=PEAK):
    """An Evaluation whose period i has the RMS rms[i] and the maximum ``peak`` (4 points: three
    at a level l_i and one at the peak, l_i chosen for the RMS): only the RMS figure varies."""
    rms = np.asarray(rms, float)
    level = np.sqrt((4 * rms ** 2 - peak ** 2) / 3)
    assert np.all(level < peak)
    error = np.column_stack([level, level, level, np.full(rms.size, peak)])
    return Evaluation(error=error, input=np.zeros(4), output=np.zeros(4))


@pytest.mark.parametrize("offset, accepted", [(-0.01, True), (0.01, False)])
def test_the_acceptance_rule_just_inside_and_just_outside_its_margin(offset, accepted):
    """Current: periods of RMS 24 then 26 (mean 25, batch SE 1); candidate: x then x + 2 (SE 1);
    the same maximum throughout. The difference has SE sqrt(2); with k = 2 the RMS must be lower
    by 2 sqrt(2): accepted for x + 1 < 25 - 2 sqrt(2), not just above, and either way the
    decision is within the noise of its threshold."""
    current = periods([24.0] * 10 + [26.0] * 10)
    x = 24.0 - 2.0 * np.sqrt(2.0) + offset
    d = accept(periods([x] * 10 + [x + 2.0] * 10), current, k=2.0)
    assert d.accepted is accepted
    assert d.margin == pytest.approx(2.0 * np.sqrt(2.0), rel=1e-12)
    assert d.rms_change == pytest.approx(x + 1.0 - 25.0, rel=1e-12)
    assert d.max_change == 0.0
    assert d.slack == pytest.approx(0.01 / np.sqrt(2.0), rel=1e-6)
    assert d.verdict == "within the noise" and d.near_threshold
    far = accept(periods([18.0] * 10 + [20.0] * 10), current, k=2.0)     # 6 lower
    assert far.accepted and far.verdict == "accepted"
    assert far.slack == pytest.approx((6.0 - 2.0 * np.sqrt(2.0)) / np.sqrt(2.0), rel=1e-9)


def test_a_worse_result_is_refused_for_being_worse_not_for_being_noisy():
    current = periods([24.0] * 10 + [26.0] * 10)
    worse = periods([29.0] * 10 + [31.0] * 10, peak=40.0)        # both figures higher
    d = accept(worse, current)
    assert not d.accepted and d.reason == "worse beyond the noise"
    assert accept(None, current).accepted is False


# --------------------------------------------------------------------------------------------
# the rig's encoder

def test_the_rig_reads_on_the_encoders_grid():
    from ehlib.rig.params import load_rig_parameters
    from ehlib.rig.simulator import Rig

    resolution = load_rig_parameters()["encoder_resolution"]
    rig = Rig(seed=3)
    y = rig.advance(1e-4 * np.sin(2 * np.pi * np.arange(400) / 200))
    steps = y / resolution
    np.testing.assert_allclose(steps, np.round(steps), atol=1e-6)
    assert len(np.unique(np.round(steps))) > 20                    # it moved across the grid


# --------------------------------------------------------------------------------------------
# eq. (16): the monodromy matrix, by simulating unit initial states through the loop

def simulate_one_period(controller, plant, u_past, y_past):
    """The homogeneous loop (reference and feedforward zero, e = -y) run sample by sample for one
    period from the past inputs u(-1), u(-2), ... and outputs y(-1), y(-2), ... (eq. 15 and the
    plant's ARX recursion written out); returns the same state after the period."""
    N, h, L, W, q = controller.N, controller.q_half, controller.L, controller.W, controller.q
    n_u, n_y = len(u_past), len(y_past)
    u = {-(i + 1): u_past[i] for i in range(n_u)}
    y = {-(i + 1): y_past[i] for i in range(n_y)}
    for k in range(N):
        total = 0.0
        for i in range(-h, h + 1):
            s = k - N + i                                     # the sample a period back
            w = sum(W[s % N, l] * -y.get(s + L - l, 0.0) for l in range(W.shape[1]))
            total += q[i + h] * (u.get(s, 0.0) + w)
        u[k] = total
        j = k % N
        y[k] = (-sum(plant.A[j, i] * y.get(k - i, 0.0) for i in range(1, plant.na + 1))
                + sum(plant.B[j, i] * u.get(k - plant.delay - i, 0.0) for i in range(plant.nb + 1)))
    return np.r_[[u[N - 1 - i] for i in range(n_u)], [y[N - 1 - i] for i in range(n_y)]]


@pytest.mark.parametrize("scheduling", ["output", "input"])
def test_the_monodromy_matrix_is_the_loop_run_from_each_unit_initial_state(scheduling):
    from ehlib.core import lifted

    model = ident.random_periodic_arx(6, 2, 1, delay=1, variation=0.4, seed=2)
    plant = ident.random_periodic_arx(6, 2, 1, delay=1, variation=0.4, seed=3)   # another plant
    c = repetitive.RepetitiveController(model, q_order=1, scheduling=scheduling)
    X = lifted.monodromy(c, plant)
    n_u, n_y = lifted._sizes(c, plant)
    assert X.shape == (n_u + n_y, n_u + n_y)
    for col in range(n_u + n_y):
        x0 = np.zeros(n_u + n_y)
        x0[col] = 1.0
        np.testing.assert_allclose(X[:, col], simulate_one_period(c, plant, x0[:n_u], x0[n_u:]),
                                   rtol=1e-12, atol=1e-12)
    rho = lifted.lifted_stability(c, plant).spectral_radius
    assert rho == pytest.approx(np.max(np.abs(np.linalg.eigvals(X))), rel=1e-12)


# --------------------------------------------------------------------------------------------
# the figures the design steps are judged by, against their formulas

def test_the_learning_laws_stability_figures_are_their_formulas():
    rng = np.random.default_rng(9)
    G = 2.0 * rng.standard_normal((8, 8))
    law = learning.NormOptimalILC(G, mu=0.1, step=0.6)
    expected = np.max(np.abs(np.linalg.eigvals(np.eye(8) - 0.6 * (law.gain @ G + law.leak))))
    assert law.spectral_radius() == pytest.approx(expected, rel=1e-10)
    other = G + 0.3 * rng.standard_normal((8, 8))
    expected = np.max(np.abs(np.linalg.eigvals(np.eye(8) - 0.25 * law.gain @ other)))
    assert law.spectral_radius(other, step=0.25) == pytest.approx(expected, rel=1e-10)
    # with rho = 0: each singular direction shrinks by 1 - step s^2 / (s^2 + mu ||G||^2)
    s = np.linalg.svd(G, compute_uv=False)
    np.testing.assert_allclose(law.contraction(),
                               1 - 0.6 * s ** 2 / (s ** 2 + 0.1 * s[0] ** 2), rtol=1e-12)
    with pytest.raises(ValueError, match="rho"):
        learning.NormOptimalILC(G, mu=0.1, rho=0.01).contraction()
    with pytest.raises(ValueError, match="G"):
        law.spectral_radius(np.ones((7, 7)))


def test_the_learning_gain_of_eq_15_is_the_normalised_squared_response():
    B = np.array([0.2, -0.1, 0.05])
    w = np.array([0.0, 0.3, np.pi])
    response = B[0] + B[1] * np.exp(-1j * w) + B[2] * np.exp(-2j * w)
    expected = np.abs(response) ** 2 / (0.2 + 0.1 + 0.05) ** 2
    np.testing.assert_allclose(repetitive.learning_gain(B, w), expected, rtol=1e-12)
    model = three_point_model()
    np.testing.assert_allclose(repetitive.point_learning_gains(model, 0.3),
                               [repetitive.learning_gain(model.B[j], [0.3])[0] for j in range(3)])
    np.testing.assert_allclose(repetitive.point_learning_gains(model),
                               (B0 + B1) ** 2 / (np.abs(B0) + np.abs(B1)) ** 2, rtol=1e-12)


def test_the_cycle_multiplier_is_q_times_one_minus_the_learning_gain():
    B = np.array([0.3, 0.1])
    N = 20
    m = repetitive.cycle_multiplier(B, N, q_order=2, harmonics=5)
    w = 2 * np.pi * np.arange(6) / N
    expected = np.abs(np.cos(w / 2) ** 4 * (1 - repetitive.learning_gain(B, w)))
    np.testing.assert_allclose(m, expected, rtol=1e-12)
    assert repetitive.cycle_multiplier(B, N).size == N // 2 + 1


def test_the_best_trial_is_the_lowest_running_median():
    errors = np.array([5.0, 4.0, 3.0, 9.0, 2.0, 2.5, 6.0, 7.0])[:, None] * np.ones((1, 4))
    result = learning.LearningResult(error=None, output=None, input=None,
                                     inputs=np.zeros((9, 4)), trial_errors=errors, hold=1)
    # running medians over 3: 4.5, 4, 4, 3, 2.5, 2.5, 6, 6.5 -> first minimum at trial 4
    assert result.best_trial(window=3) == 4
    assert result.best_trial(window=1) == 4                 # the single lowest trial
    assert result.best_trial(window=7) == 2                 # medians over 7 favour the middle
    with pytest.raises(ValueError, match="window"):
        result.best_trial(window=0)


def test_require_stable_refuses_an_unstable_loop_and_only_warns_when_forced():
    from ehlib.core import lifted

    model = ident.random_periodic_arx(6, 2, 1, delay=1, variation=0.4, seed=2)
    c = repetitive.RepetitiveController(model, q_order=1)
    assert lifted.require_stable(c).stable
    flipped = ident.PeriodicARXModel(A=model.A, B=-model.B, delay=model.delay)
    with pytest.raises(ValueError, match="unstable"):
        lifted.require_stable(c, flipped)
    with pytest.warns(RuntimeWarning, match="unstable"):
        result = lifted.require_stable(c, flipped, force=True)
    assert not result.stable and result.spectral_radius >= 1


# --------------------------------------------------------------------------------------------
# eq. (13) and its standard errors: each point's own least squares, written out by hand

def test_the_periodic_fit_and_its_standard_errors_are_each_points_own_least_squares():
    period, na, nb, delay = 4, 2, 1, 1
    rng = np.random.default_rng(11)
    u = rng.standard_normal(period * 15)
    y = ident.random_periodic_arx(period, na, nb, delay=delay, seed=12).simulate(u)
    y = y + 1e-2 * rng.standard_normal(y.size)                 # noise: nonzero residuals
    model = ident.fit_periodic_arx(u, y, period, na, nb, delay)
    se_A, se_B = ident.periodic_standard_errors(model, u, y)
    assert se_A.shape == (period, na) and se_B.shape == (period, nb + 1)
    lag = max(na, delay + nb)
    for j in range(period):
        rows, target_ = [], []
        for k in range(lag, y.size):
            if k % period == j:
                rows.append([-y[k - 1], -y[k - 2], u[k - 1], u[k - 2]])
                target_.append(y[k])
        P, t = np.array(rows), np.array(target_)
        theta = np.linalg.solve(P.T @ P, P.T @ t)
        np.testing.assert_allclose(model.A[j, 1:], theta[:na], rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(model.B[j], theta[na:], rtol=1e-9, atol=1e-12)
        residual = t - P @ theta
        sigma2 = residual @ residual / (len(t) - 4)
        se = np.sqrt(sigma2 * np.diag(np.linalg.inv(P.T @ P)))
        np.testing.assert_allclose(se_A[j], se[:na], rtol=1e-8)
        np.testing.assert_allclose(se_B[j], se[na:], rtol=1e-8)
