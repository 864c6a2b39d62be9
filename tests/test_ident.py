"""Identification: LTI and periodic least squares, prediction-error statistics."""
import numpy as np
import pytest
from scipy.signal import lfilter

from ehlib.core import ident


def simulate_arx(A, B, delay, u, noise=None):
    """Equation-error ARX data: A y = B u(k - d) + e."""
    shifted = np.concatenate([np.zeros(delay), u[:u.size - delay]])
    y = lfilter(B, A, shifted)
    if noise is not None:
        y = y + lfilter([1.0], A, noise)
    return y


A_TRUE = np.array([1.0, -1.2, 0.5, -0.1])
B_TRUE = np.array([0.3, 0.2, -0.05])


@pytest.mark.parametrize("delay", [0, 1, 3])
def test_fit_arx_recovers_known_coefficients_exactly_without_noise(delay):
    u = np.random.default_rng(0).standard_normal(600)
    y = simulate_arx(A_TRUE, B_TRUE, delay, u)
    m = ident.fit_arx(u, y, 3, 2, delay)
    np.testing.assert_allclose(m.A, A_TRUE, atol=1e-10)
    np.testing.assert_allclose(m.B, B_TRUE, atol=1e-10)
    assert np.max(np.abs(m.prediction_error)) < 1e-10
    assert m.condition_number > 1


def test_fit_arx_is_consistent_with_equation_noise():
    """RMS parameter error over 8 noise draws falls like 1/sqrt(n): 5x for 25x the data."""
    errors = []
    for n in (2_000, 50_000):
        sq = []
        for seed in range(8):
            rng = np.random.default_rng([n, seed])
            u = rng.standard_normal(n)
            y = simulate_arx(A_TRUE, B_TRUE, 1, u, noise=0.1 * rng.standard_normal(n))
            m = ident.fit_arx(u, y, 3, 2, 1)
            sq.append(np.mean(np.concatenate([m.A - A_TRUE, m.B - B_TRUE]) ** 2))
        errors.append(np.sqrt(np.mean(sq)))
    assert errors[1] < errors[0] / 3 and errors[1] < 0.01


def test_fit_arx_warns_on_poor_excitation():
    u = np.ones(500)                       # a constant input cannot excite three B taps
    y = simulate_arx(A_TRUE, B_TRUE, 1, u)
    with pytest.warns(ident.PoorExcitationWarning):
        ident.fit_arx(u, y, 3, 2, 1)


def test_transfer_function_has_the_model_response():
    u = np.random.default_rng(1).standard_normal(300)
    m = ident.ARXModel(A=A_TRUE, B=B_TRUE, delay=2)
    tf = m.to_tf(0.5e-3)
    import control
    y_tf = control.forced_response(tf, U=u).outputs
    np.testing.assert_allclose(y_tf, m.simulate(u), atol=1e-12)


def periodic_system(period, na, nb, seed):
    rng = np.random.default_rng(seed)
    j = np.arange(period)
    A = np.zeros((period, na + 1))
    A[:, 0] = 1.0
    for i in range(1, na + 1):   # stable frozen models: small coefficients varying along the period
        A[:, i] = (0.5 / na) * np.cos(2 * np.pi * j / period + i) * rng.uniform(0.5, 1.0)
    B = 0.5 + 0.3 * np.sin(2 * np.pi * j[:, None] / period + np.arange(nb + 1)) \
        * rng.uniform(0.5, 1.0, nb + 1)
    return A, B


@pytest.mark.parametrize("period, na, nb, delay", [(10, 2, 1, 1), (25, 3, 2, 2), (8, 1, 0, 0)])
def test_fit_periodic_arx_recovers_known_periodic_system(period, na, nb, delay):
    A, B = periodic_system(period, na, nb, seed=period)
    cycles = 3 * (na + nb + 2)
    u = np.random.default_rng(2).standard_normal(cycles * period)
    y = ident.predict_free_run(A, B, delay, u)
    m = ident.fit_periodic_arx(u, y, period, na, nb, delay)
    np.testing.assert_allclose(m.A, A, atol=1e-8)
    np.testing.assert_allclose(m.B, B, atol=1e-8)
    assert m.A.shape == (period, na + 1) and np.all(m.A[:, 0] == 1)
    assert m.cycles_used.max() == cycles and m.cycles_used.min() >= cycles - 1


def test_fit_periodic_arx_of_lti_data_gives_the_same_model_everywhere():
    u = np.random.default_rng(3).standard_normal(20 * 50)
    y = simulate_arx(A_TRUE, B_TRUE, 1, u)
    m = ident.fit_periodic_arx(u, y, 20, 3, 2, 1)
    np.testing.assert_allclose(m.A, np.tile(A_TRUE, (20, 1)), atol=1e-8)
    np.testing.assert_allclose(m.B, np.tile(B_TRUE, (20, 1)), atol=1e-8)


def test_fit_periodic_arx_is_consistent_with_noise():
    A, B = periodic_system(12, 2, 1, seed=5)
    errs = []
    for cycles in (40, 1600):
        sq = []
        for seed in range(5):
            rng = np.random.default_rng([cycles, seed])
            u = rng.standard_normal(cycles * 12)
            y = ident.predict_free_run(A, B, 1, u) + 0.02 * rng.standard_normal(cycles * 12)
            m = ident.fit_periodic_arx(u, y, 12, 2, 1, 1)
            sq.append(np.mean((m.B - B) ** 2))
        errs.append(np.sqrt(np.mean(sq)))
    assert errs[1] < errs[0] / 3     # 40x the cycles: about 6x smaller


def test_periodic_prediction_beats_lti_on_periodic_data():
    A, B = periodic_system(20, 2, 1, seed=7)
    rng = np.random.default_rng(8)
    u = rng.standard_normal(20 * 60)
    y = ident.predict_free_run(A, B, 1, u) + 1e-3 * rng.standard_normal(u.size)
    per = ident.fit_periodic_arx(u, y, 20, 2, 1, 1)
    lti = ident.fit_arx(u, y, 2, 1, 1)
    s_per = ident.prediction_error_stats(per, u, y, 20)
    s_lti = ident.prediction_error_stats(lti, u, y, 20)
    assert list(s_per.columns) == ["mean", "std", "rms"] and len(s_per) == 20
    assert s_per["rms"].mean() < 0.2 * s_lti["rms"].mean()


@pytest.mark.parametrize("kwargs, match", [
    (dict(u=np.zeros(101), y=np.zeros(101), period=20), "whole number"),
    (dict(u=np.zeros(40), y=np.zeros(40), period=20), "more cycles"),
    (dict(u=np.zeros(40), y=np.zeros(41), period=20), "lengths differ"),
    (dict(u=np.full(40, np.nan), y=np.zeros(40), period=20), "NaN"),
    (dict(u=np.zeros(40), y=np.zeros(40), period=2.5), "period"),
])
def test_fit_periodic_arx_refuses_bad_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        ident.fit_periodic_arx(na=2, nb=1, delay=1, **kwargs)


def test_held_uniform_holds_and_bounds():
    x = ident.held_uniform(70, 3e-4, hold=7, seed=0)
    assert x.shape == (70,) and np.max(np.abs(x)) <= 3e-4
    assert np.all(x.reshape(10, 7) == x.reshape(10, 7)[:, :1])
    np.testing.assert_array_equal(x, ident.held_uniform(70, 3e-4, hold=7, seed=0))
    with pytest.raises(ValueError, match="hold"):
        ident.held_uniform(10, 1e-4, hold=0)


def test_estimate_delay_finds_the_first_significant_lag():
    rng = np.random.default_rng(4)
    u = rng.standard_normal(4000)
    y = simulate_arx(A_TRUE, B_TRUE, 3, u, noise=0.01 * rng.standard_normal(4000))
    assert ident.estimate_delay(u, y) == 3


def test_the_delay_of_noise_free_data_is_the_true_one_whatever_the_rounding():
    """On data without noise the FIR coefficients before the delay are rounding, and so are their
    standard errors: the floor relative to the largest coefficient decides, not the rounding."""
    rng = np.random.default_rng(3)
    u = rng.standard_normal(600)
    for delay in (1, 2, 3, 5):
        for A, B in (([1.0, -0.5], [0.5]), ([1.0, -1.2, 0.5], [0.3, 0.2]),
                     ([1.0, -0.9], [1e-3, 0.5])):
            y = ident.ARXModel(A=np.array(A), B=np.array(B), delay=delay).simulate(u)
            assert ident.estimate_delay(u, y) == delay, (delay, A, B)
            noisy = y + 1e-3 * np.std(y) * rng.standard_normal(y.size)
            assert ident.estimate_delay(u, noisy) == delay, (delay, A, B)


@pytest.mark.parametrize("core", ["SandyBridge", "Prescott", "Haswell"])
def test_the_docstring_example_of_the_delay_holds_on_other_blas_kernels(core):
    """The example that gave 2 instead of 3 under OPENBLAS_CORETYPE=SandyBridge."""
    import os
    import subprocess
    import sys

    code = ("import numpy as np; from ehlib.core import ident; "
            "u = np.random.default_rng(0).standard_normal(400); "
            "y = ident.ARXModel(A=np.array([1.0, -0.5]), B=np.array([0.5]), delay=3).simulate(u); "
            "print(ident.estimate_delay(u, y))")
    env = dict(os.environ, OPENBLAS_CORETYPE=core, OPENBLAS_NUM_THREADS="1")
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                          timeout=120)
    if done.returncode == -4:                        # an illegal instruction: not this CPU's kernels
        pytest.skip(f"this CPU cannot run the {core} kernels")
    assert done.stdout.strip() == "3", done.stderr[-500:]
