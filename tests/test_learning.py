"""Learning control from the measured error (ehlib.core.learning): known answers and properties."""
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from ehlib.core import ident, learning, repetitive as rc

SETTINGS = settings(max_examples=25, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])


def test_lifted_operator_is_the_periodic_steady_state_of_the_model():
    """Known answer: G u equals the last period of a long simulation with u repeated."""
    model = ident.random_periodic_arx(30, 2, 2, delay=2, variation=0.6, seed=4)
    u = np.random.default_rng(0).standard_normal(30)
    y = model.simulate(np.tile(u, 200)).reshape(200, 30)
    G = learning.lifted_operator(model)
    np.testing.assert_allclose(G @ u, y[-1], rtol=1e-9, atol=1e-12)


def test_lifted_operator_of_a_time_invariant_model_is_circulant_with_its_frequency_response():
    model = ident.ARXModel(A=np.array([1.0, -0.7]), B=np.array([0.2, 0.1]), delay=1)
    N = 16
    G = learning.lifted_operator(model, period=N)
    for i in range(N):                                  # circulant: each row a shifted copy
        np.testing.assert_allclose(G[i], np.roll(G[0], i), atol=1e-12)
    k = 3                                               # the DFT diagonalises it
    z = np.exp(-2j * np.pi * k / N)
    response = (model.B[0] + model.B[1] * z) * z / (1 + model.A[1] * z)
    v = np.exp(2j * np.pi * k * np.arange(N) / N)
    np.testing.assert_allclose(G @ v, response * v, atol=1e-12)


def test_one_exact_update_with_vanishing_penalty_and_unit_step_cancels_the_error():
    model = ident.random_periodic_arx(40, 2, 1, delay=1, variation=0.4, seed=1)
    G = learning.lifted_operator(model)
    law = learning.NormOptimalILC(G, mu=1e-12, step=1.0)
    r_delta = np.sin(2 * np.pi * np.arange(40) / 40)
    plant = rc.model_plant(model, 40 * 6)
    result = learning.run_learning(plant, law, r_delta, trials=2, hold=3)
    # the second trial runs the updated input: its periods after the first track r_delta
    # to the resolution the gain is stored in (ehlib.core.fixed_point.quantised: 1e-6 of its largest entry)
    np.testing.assert_allclose(result.error[4:], 0.0, atol=1e-5)
    assert np.sqrt(np.mean(result.error[1] ** 2)) > 0.1          # the first trial did not


@SETTINGS
@given(seed=st.integers(0, 10_000), mu=st.floats(1e-4, 1.0), step=st.floats(0.01, 1.99),
       period=st.integers(8, 40))
def test_with_a_penalty_and_a_step_in_0_2_the_error_on_the_model_never_grows(seed, mu, step,
                                                                               period):
    model = ident.random_periodic_arx(period, 2, 2, delay=1, variation=0.5, seed=seed)
    G = learning.lifted_operator(model)
    law = learning.NormOptimalILC(G, mu=mu, step=step)
    r_delta = np.random.default_rng(seed).standard_normal(period)
    errors = learning.simulate_on_model(law, r_delta, np.full(15, step))
    norms = np.linalg.norm(errors, axis=1)
    assert np.all(np.diff(norms) <= 1e-9 * norms[0])
    assert np.all(law.contraction() >= 1 - step - 1e-12) and np.all(law.contraction() <= 1 + 1e-12)
    assert law.spectral_radius() <= 1 + 1e-9


def test_bounded_update_keeps_the_input_within_its_bounds():
    model = ident.random_periodic_arx(20, 1, 1, delay=1, seed=2)
    G = learning.lifted_operator(model)
    law = learning.NormOptimalILC(G, mu=1e-3, step=1.0, bounds=(-0.2, 0.2))
    u = law.update(np.zeros(20), 5 * np.ones(20))
    assert np.all(np.abs(u) <= 0.2 + 1e-9)
    free = learning.NormOptimalILC(G, mu=1e-3, step=1.0).update(np.zeros(20), 5 * np.ones(20))
    assert np.max(np.abs(free)) > 0.2


def test_the_loop_holds_each_input_and_learns_from_the_periods_after_the_first():
    model = ident.random_periodic_arx(25, 2, 2, delay=1, seed=5)
    law = learning.NormOptimalILC(learning.lifted_operator(model), mu=1e-2, step=0.5)
    r_delta = np.cos(2 * np.pi * np.arange(25) / 25)
    res = learning.run_learning(rc.model_plant(model, 25 * 4 * 10), law, r_delta, 10, hold=4,
                                steps=learning.step_schedule(0.5, 0.1, 10))
    assert res.error.shape == (40, 25) and res.inputs.shape == (11, 25)
    for t in range(10):
        np.testing.assert_array_equal(res.input[4 * t:4 * t + 4], np.tile(res.inputs[t], (4, 1)))
        np.testing.assert_allclose(res.trial_errors[t], res.error[4 * t + 1:4 * t + 4].mean(axis=0))
    assert res.trial_rms()[-1] < 0.5 * res.trial_rms()[0]


BAD = [
    ("lifted: model", lambda: learning.lifted_operator("model"), "model"),
    ("lifted: period", lambda: learning.lifted_operator(
        ident.ARXModel(A=np.array([1.0]), B=np.array([1.0]), delay=1)), "period"),
    ("lifted: no steady state", lambda: learning.lifted_operator(
        ident.ARXModel(A=np.array([1.0, -1.0]), B=np.array([1.0]), delay=1), period=10), "model"),
    ("law: not square", lambda: learning.NormOptimalILC(np.zeros((3, 4))), "G"),
    ("law: NaN", lambda: learning.NormOptimalILC(np.full((3, 3), np.nan)), "G"),
    ("law: mu zero", lambda: learning.NormOptimalILC(np.eye(3), mu=0.0), "mu"),
    ("law: mu negative", lambda: learning.NormOptimalILC(np.eye(3), mu=-1.0), "mu"),
    ("law: step 2", lambda: learning.NormOptimalILC(np.eye(3), step=2.0), "step"),
    ("law: step 0", lambda: learning.NormOptimalILC(np.eye(3), step=0.0), "step"),
    ("law: bounds", lambda: learning.NormOptimalILC(np.eye(3), bounds=(1.0, -1.0)), "bounds"),
    ("update: shape", lambda: learning.NormOptimalILC(np.eye(3)).update(np.zeros(4), np.zeros(3)),
     "delta_in"),
    ("update: NaN error", lambda: learning.NormOptimalILC(np.eye(3)).update(
        np.zeros(3), np.array([0.0, np.nan, 0.0])), "e"),
    ("update: step", lambda: learning.NormOptimalILC(np.eye(3)).update(
        np.zeros(3), np.zeros(3), step=2.5), "step"),
    ("loop: hold", lambda: learning.run_learning(None, learning.NormOptimalILC(np.eye(3)),
                                                 np.zeros(3), 1, hold=0), "hold"),
    ("loop: trials", lambda: learning.run_learning(None, learning.NormOptimalILC(np.eye(3)),
                                                   np.zeros(3), 0), "trials"),
    ("loop: r_delta", lambda: learning.run_learning(None, learning.NormOptimalILC(np.eye(3)),
                                                    np.zeros(4), 1), "r_delta"),
    ("loop: steps", lambda: learning.run_learning(None, learning.NormOptimalILC(np.eye(3)),
                                                  np.zeros(3), 2, steps=[0.5]), "steps"),
    ("schedule: step", lambda: learning.step_schedule(0.5, 2.0, 5), "step"),
    ("law: bounds shape", lambda: learning.NormOptimalILC(np.eye(3), bounds=(np.zeros(2), 1.0)),
     "bounds"),
    ("law: contraction with rho", lambda: learning.NormOptimalILC(np.eye(3), rho=0.1).contraction(),
     "rho"),
    ("loop: a bad step checked before running", lambda: learning.run_learning(
        None, learning.NormOptimalILC(np.eye(3)), np.zeros(3), 2, steps=[0.5, 2.5]), "step"),
    ("online: K not square", lambda: learning.OnlineLearning(np.ones((3, 2)), 0.5), "K"),
    ("online: K NaN", lambda: learning.OnlineLearning(np.full((3, 3), np.nan), 0.5), "K"),
    ("online: gain 0", lambda: learning.OnlineLearning(np.eye(3), 0.0), "gain"),
    ("online: gain 2", lambda: learning.OnlineLearning(np.eye(3), 2.0), "gain"),
    ("online: forget 0", lambda: learning.OnlineLearning(np.eye(3), 0.5, forget=0.0), "forget"),
    ("online: forget above 1", lambda: learning.OnlineLearning(np.eye(3), 0.5, forget=1.1),
     "forget"),
    ("online: update shape", lambda: learning.OnlineLearning(np.eye(3), 0.5).update(
        np.zeros(3), np.zeros(4)), "e"),
    ("online: G shape", lambda: learning.OnlineLearning(np.eye(3), 0.5).spectral_radius(
        np.eye(4)), "G"),
]


@pytest.mark.parametrize("call, argument", [c[1:] for c in BAD], ids=[c[0] for c in BAD])
def test_bad_input_raises_a_clear_value_error(call, argument):
    with pytest.raises(ValueError) as info:
        call()
    assert argument in str(info.value)


class _DriftingModelRig:
    """A stand-in rig: the model's periodic steady state plus a disturbance that drifts slowly
    from one period to the next (AR(1) over periods, correlation 0.9), like the rig's supply."""

    def __init__(self, G, seed):
        self.G, self.rng = G, np.random.default_rng(seed)
        self.d = np.zeros(G.shape[0])

    def advance(self, u):
        N = self.G.shape[0]
        out = []
        for k in range(u.size // N):
            self.d = 0.9 * self.d + np.sqrt(1 - 0.81) * 1e-5 * self.rng.standard_normal(N).cumsum() / 5
            out.append(self.G @ u[k * N:(k + 1) * N] + self.d)
        return np.concatenate(out)


def test_the_online_loop_is_stable_on_its_model_and_follows_a_slow_drift():
    from ehlib.core.evaluation import evaluate_input

    model = ident.ARXModel(A=np.array([1.0, -0.6]), B=np.array([0.3, 0.1]), delay=1)
    G = learning.lifted_operator(model, 40)
    law = learning.NormOptimalILC(G, mu=1e-2)
    online = learning.OnlineLearning(law.gain, gain=0.6, forget=0.9)
    # on its own model: forget I - gain K G, the eigenvalues of K G in [0, 1)
    assert online.spectral_radius(G) < 1
    s = np.linalg.svd(G, compute_uv=False)           # K G has eigenvalues s^2 / (s^2 + mu ||G||^2)
    expected = np.max(np.abs(0.9 - 0.6 * s ** 2 / (s ** 2 + law.penalty)))
    # to the precision the gain is stored in (ehlib.core.fixed_point.quantised): 1e-6 of its largest entry
    assert online.spectral_radius(G) == pytest.approx(expected, rel=1e-6)
    reference = 1e-4 * np.sin(2 * np.pi * np.arange(40) / 40)
    u = np.linalg.solve(G, reference)                   # the exact input: only the drift is left
    fixed = evaluate_input(_DriftingModelRig(G, 1), u, reference, cycles=200, settle=10)
    run = evaluate_input(_DriftingModelRig(G, 1), u, reference, cycles=200, settle=10,
                         online=online)
    assert run.metrics["rms"] < 0.8 * fixed.metrics["rms"]
    np.testing.assert_array_equal(run.input, u)         # the fixed part is what is reported
    # a drift that is not correlated from period to period cannot be followed: no gain
    class White(_DriftingModelRig):
        def advance(self, u):
            return np.tile(self.G @ u[:40], u.size // 40) + 1e-5 * self.rng.standard_normal(u.size)
    white_fixed = evaluate_input(White(G, 2), u, reference, cycles=200)
    white_online = evaluate_input(White(G, 2), u, reference, cycles=200, online=online)
    assert white_online.metrics["rms"] > white_fixed.metrics["rms"]


# --------------------------------------------------------------------------------------------
# the learning band: a harmonic basis, the law restricted to it, and its certificate

def test_the_harmonic_basis_is_orthonormal_and_spans_the_harmonics_it_names():
    F = learning.harmonic_basis(12, 3)
    assert F.shape == (12, 7)
    np.testing.assert_allclose(F.T @ F, np.eye(7), atol=1e-12)
    k = np.arange(12)
    inside = np.cos(2 * np.pi * 3 * k / 12) + 0.5
    outside = np.sin(2 * np.pi * 4 * k / 12)
    np.testing.assert_allclose(F @ (F.T @ inside), inside, atol=1e-12)     # kept whole
    np.testing.assert_allclose(F.T @ outside, 0.0, atol=1e-12)             # not in the band
    assert learning.harmonic_basis(12, 0).shape == (12, 1)
    assert learning.harmonic_basis(11, 5).shape == (11, 11)                # every harmonic
    for bad, name in (((12, 6), "harmonics"), ((12, -1), "harmonics"), ((12, 2.5), "harmonics"),
                      ((0, 0), "N"), ((12, True), "harmonics")):
        with pytest.raises(ValueError, match=f"^{name}: "):
            learning.harmonic_basis(*bad)


def test_a_banded_law_learns_only_within_its_band_and_is_the_restricted_optimum():
    model = ident.random_periodic_arx(20, 2, 1, delay=1, seed=4)
    G = learning.lifted_operator(model)
    F = learning.harmonic_basis(20, 3)
    law = learning.NormOptimalILC(G, mu=1e-2, step=1.0, basis=F)
    e = np.random.default_rng(0).standard_normal(20)
    du = law.update(np.zeros(20), e)
    np.testing.assert_allclose(F @ (F.T @ du), du, atol=1e-6 * np.max(np.abs(du)))   # in band
    # the minimiser of ||e - G F a||^2 + mu ||G||^2 ||a||^2, by the normal equations
    GF = G @ F
    a = np.linalg.solve(GF.T @ GF + 1e-2 * np.linalg.norm(G, 2) ** 2 * np.eye(7), GF.T @ e)
    np.testing.assert_allclose(du, F @ a, rtol=0, atol=1e-5 * np.max(np.abs(du)))
    assert law.basis is F or np.array_equal(law.basis, F)
    assert law.trial_map().shape == (7, 7)
    # issue 35: bounds combine with a band: the change stays in the band, the input within them
    top = 0.5 * float(np.max(np.abs(du)))
    bounded = learning.NormOptimalILC(G, mu=1e-2, step=1.0, basis=F, bounds=(-top, top))
    limited = bounded.update(np.zeros(20), e)
    assert np.all(np.abs(limited) <= top * (1 + 1e-9))
    np.testing.assert_allclose(F @ (F.T @ limited), limited, atol=1e-9 * top)
    with pytest.raises(ValueError, match="^basis: its columns must be orthonormal"):
        learning.NormOptimalILC(G, basis=2 * F)
    with pytest.raises(ValueError, match=r"^basis: expected a finite \(20, m\) matrix"):
        learning.NormOptimalILC(G, basis=F[:10])
    with pytest.raises(ValueError, match="^basis: the contraction factors are for a law"):
        law.contraction()


def test_the_band_makes_the_radius_certify_where_the_full_law_sits_at_one():
    """A plant that cannot move its highest harmonic: without a band the trial map keeps that
    direction at 1 for ever; within a band that leaves it out, the radius is below 1."""
    N = 12
    F_all = learning.harmonic_basis(N, 5)
    gains = np.ones(11)
    gains[-2:] = 0.0                                    # harmonic 5 (cos, sin): no gain at all
    G = F_all @ np.diag(gains) @ F_all.T + 1e-12 * np.eye(N)
    full = learning.NormOptimalILC(G, mu=1e-2, step=0.5)
    assert full.spectral_radius() == pytest.approx(1.0, abs=1e-6)
    banded = learning.NormOptimalILC(G, mu=1e-2, step=0.5, basis=learning.harmonic_basis(N, 4))
    assert banded.spectral_radius() == pytest.approx(1 - 0.5 / 1.01, rel=1e-5)
    online = learning.OnlineLearning(banded.gain, 0.5, forget=1.0, basis=banded.basis)
    assert online.spectral_radius(G) == pytest.approx(1 - 0.5 / 1.01, rel=1e-5)
    assert learning.OnlineLearning(banded.gain, 0.5, forget=1.0).spectral_radius(G) == \
        pytest.approx(1.0, abs=1e-6)                   # unrestricted: the unlearnt directions


def test_the_certificate_is_the_trial_map_and_its_noise_by_their_formulas():
    """G = 2 I (N = 3), mu = 0.01: K = 2 / 4.04 I, each point a <- (1 - s x) a + s K r with
    x = 4 / 4.04; the noise variance after n steps sigma^2 s^2 K^2 sum_j (1 - s x)^(2j)."""
    law = learning.NormOptimalILC(2 * np.eye(3), mu=0.01, step=0.5)
    r = np.array([1.0, -2.0, 0.5])
    steps = np.full(6, 0.5)
    c = learning.certificate(law, 2 * np.eye(3), r, steps, noise_rms=0.1)
    x, K = 4 / 4.04, 2 / 4.04
    assert c.radius == pytest.approx(1 - 0.5 * x, rel=1e-5)
    assert c.norm == pytest.approx(1 - 0.5 * x, rel=1e-5)
    assert c.dimension == 3 and c.certified
    a, peak = 0.0, 0.0
    for _ in steps:
        a = (1 - 0.5 * x) * a + 0.5 * K * 2.0          # the largest point, r = -2 (in size)
        peak = max(peak, a)
    assert c.input_peak == pytest.approx(peak, rel=1e-5)
    var = 0.1 ** 2 * 0.25 * K ** 2 * sum((1 - 0.5 * x) ** (2 * j) for j in range(6))
    assert c.noise_peak == pytest.approx(3 * np.sqrt(var), rel=1e-5)
    assert c.input_bound == pytest.approx(c.input_peak + c.noise_peak)
    # on a plant of the wrong sign the same law diverges, and the certificate says so
    assert not learning.certificate(law, -2 * np.eye(3), r, steps).certified
    for kwargs, name in (({"noise_rms": -1.0}, "noise_rms"), ({"steps": []}, "steps"),
                         ({"steps": [2.5]}, "step"), ({"r_delta": np.zeros(4)}, "r_delta")):
        args = dict(law=law, G=2 * np.eye(3), r_delta=r, steps=steps) | kwargs
        with pytest.raises(ValueError, match=f"^{name}: "):
            learning.certificate(**args)


def test_a_design_band_is_a_nonnegative_integer_or_none():
    from ehlib.experiments import designs
    from dataclasses import replace

    base = designs.design("learning")
    assert base.band == designs.LEARNING_BAND
    assert replace(base, band=None).band is None
    for bad in (-1, 2.5, True):
        with pytest.raises(ValueError, match="^band: "):
            replace(base, band=bad)
