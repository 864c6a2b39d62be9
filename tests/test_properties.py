"""Property tests (hypothesis): random stable periodic systems, orders, delays and periods."""
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from ehlib.core import fixed_point, ident, lifted, repetitive as rc

SETTINGS = settings(max_examples=25, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])


@SETTINGS
@given(period=st.integers(6, 40), na=st.integers(0, 3), nb=st.integers(0, 2),
       delay=st.integers(0, 3), seed=st.integers(0, 10_000))
def test_periodic_least_squares_recovers_any_noise_free_system(period, na, nb, delay, seed):
    true = ident.random_periodic_arx(period, na, nb, delay=delay, seed=seed)
    cycles = 2 * (na + nb + 1) + 4
    u = np.random.default_rng(seed + 1).standard_normal(period * cycles)
    est = ident.fit_periodic_arx(u, true.simulate(u), period, na, nb, delay)
    assert est.A.shape == (period, na + 1) and est.B.shape == (period, nb + 1)
    assert np.all(est.A[:, 0] == 1.0)
    np.testing.assert_allclose(est.A, true.A, atol=1e-6)
    np.testing.assert_allclose(est.B, true.B, atol=1e-6)


@SETTINGS
@given(na=st.integers(0, 3), nb=st.integers(0, 3), delay=st.integers(0, 3),
       seed=st.integers(0, 10_000))
def test_lti_least_squares_recovers_any_noise_free_system(na, nb, delay, seed):
    true = ident.random_periodic_arx(1, na, nb, delay=delay, seed=seed).point(0)
    u = np.random.default_rng(seed).standard_normal(300)
    est = ident.fit_arx(u, true.simulate(u), na, nb, delay)
    np.testing.assert_allclose(est.A, true.A, atol=1e-7)
    np.testing.assert_allclose(est.B, true.B, atol=1e-7)


@SETTINGS
@given(na=st.integers(0, 3), nb=st.integers(0, 3), delay=st.integers(0, 3),
       seed=st.integers(0, 10_000))
def test_zpetc_learning_gain_is_real_and_at_most_one(na, nb, delay, seed):
    model = ident.random_periodic_arx(1, na, nb, delay=delay, seed=seed).point(0)
    M, L, b = rc.zpetc(model.A, model.B, model.delay)
    w = np.linspace(0, np.pi, 33)
    z = np.exp(1j * w)
    plant = z ** -delay * np.polyval(model.B[::-1], 1 / z) / np.polyval(model.A[::-1], 1 / z)
    loop = plant * z ** L * np.polyval(M[::-1], 1 / z)
    np.testing.assert_allclose(loop.imag, 0, atol=1e-9)
    assert np.all(loop.real >= -1e-12) and np.all(loop.real <= 1 + 1e-9)


@settings(max_examples=10, deadline=None)
@given(period=st.integers(20, 40), na=st.integers(1, 2), nb=st.integers(0, 2),
       delay=st.integers(1, 2), seed=st.integers(0, 10_000),
       scheduling=st.sampled_from(["output", "input"]))
def test_controller_shapes_and_lti_special_case(period, na, nb, delay, seed, scheduling):
    model = ident.random_periodic_arx(period, na, nb, delay=delay, seed=seed)
    ctrl = rc.RepetitiveController(model, scheduling=scheduling)
    assert ctrl.M.shape == ctrl.W.shape == (period, na + nb + 1)
    assert ctrl.horizon == period - ctrl.L - 4
    lti = model.point(0)
    a = rc.RepetitiveController(lti, period=period, scheduling=scheduling)
    # every phase the same weights, the LTI inverse as a target stores it (ehlib.core.fixed_point.quantised)
    assert np.array_equal(a.W, np.tile(a.W[0], (period, 1)))
    np.testing.assert_allclose(a.W[0], a.M[0], rtol=0,
                               atol=np.max(np.abs(a.M)) * 2.0 ** -fixed_point.TABLE_BITS)
    verdict = lifted.lifted_stability(ctrl)
    # the radius is that of the monodromy matrix, its dominant eigenvalues first
    eig = np.linalg.eigvals(lifted.monodromy(ctrl))
    assert verdict.spectral_radius == pytest.approx(np.max(np.abs(eig)), rel=1e-9)
    assert verdict.dominant.size <= 6
    assert abs(verdict.dominant[0]) == pytest.approx(verdict.spectral_radius, rel=1e-12)
    assert np.all(np.diff(np.abs(verdict.dominant)) <= 1e-12)
