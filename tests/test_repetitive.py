"""Repetitive control of eq. (15): Q filter, ZPETC inverse, the loop, feedforward, metrics."""
import numpy as np
import pytest

from ehlib.core import ident, repetitive as rc

A = np.array([1.0, -1.5, 0.7])
B = np.array([0.1, 0.15, -0.05])        # one zero outside the unit circle: ZPETC territory
N = 50


def reference(N=N):
    j = np.arange(N)
    return np.sin(2 * np.pi * j / N) ** 3 + 0.3 * np.cos(4 * np.pi * j / N)


def test_q_filter_is_zero_phase_low_pass_with_unit_dc_gain():
    q = rc.q_filter_taps(4)
    assert q.size == 9 and np.isclose(q.sum(), 1.0)
    np.testing.assert_allclose(q, q[::-1])
    w = np.linspace(0, np.pi, 50)
    resp = np.exp(1j * np.outer(w, np.arange(-4, 5))) @ q[::-1]
    np.testing.assert_allclose(resp.imag, 0, atol=1e-12)
    np.testing.assert_allclose(resp.real, np.cos(w / 2) ** 8, atol=1e-12)


def test_zpetc_makes_the_loop_zero_phase_with_gain_at_most_one():
    M, L, b = rc.zpetc(A, B, delay=2)
    assert L == 2 + 2 and np.isclose(b, np.sum(np.abs(B)) ** 2)
    w = np.linspace(0.01, 3.1, 40)
    z = np.exp(1j * w)
    plant = z ** -2 * np.polyval(B[::-1], 1 / z) / np.polyval(A[::-1], 1 / z)
    inverse = z ** L * np.polyval(M[::-1], 1 / z)
    loop = plant * inverse
    np.testing.assert_allclose(loop.imag, 0, atol=1e-10)
    assert np.all(loop.real > 0) and np.all(loop.real <= 1 + 1e-12)
    np.testing.assert_allclose(loop.real, rc.learning_gain(B, w), atol=1e-10)


def test_zpetc_refuses_bad_polynomials():
    with pytest.raises(ValueError, match="A"):
        rc.zpetc([2.0, 0.1], B, 1)
    with pytest.raises(ValueError, match="B"):
        rc.zpetc(A, [0.0, 0.0], 1)


def test_periodic_code_on_an_lti_model_is_the_lti_controller():
    lti = ident.ARXModel(A=A, B=B, delay=1)
    per = ident.PeriodicARXModel.from_lti(lti, N)
    r = reference()
    out_lti = rc.run_repetitive(rc.model_plant(lti, 30 * N), rc.RepetitiveController(lti, N), r, 30)
    out_per = rc.run_repetitive(rc.model_plant(per, 30 * N), rc.RepetitiveController(per), r, 30)
    np.testing.assert_array_equal(out_lti.input, out_per.input)
    np.testing.assert_array_equal(out_lti.error, out_per.error)


def test_block_loop_equals_sample_by_sample_loop():
    """The block computation is only a faster way to run the causal per-sample law."""
    lti = ident.ARXModel(A=A, B=B, delay=1)
    ctrl = rc.RepetitiveController(lti, N)
    r = reference()
    out = rc.run_repetitive(rc.model_plant(lti, 6 * N), ctrl, r, 6)
    total = 6 * N
    u_rep, w, e, u = (np.zeros(total) for _ in range(4))
    y = np.zeros(total)
    q = ctrl.q
    for k in range(total):
        acc = 0.0
        for i in range(-4, 5):
            s = k - N + i
            if s >= 0:
                acc += q[i + 4] * (u_rep[s] + w[s])
        u_rep[k] = acc
        u[k] = u_rep[k]
        for i in range(1, 3):
            if k - i >= 0:
                y[k] -= A[i] * y[k - i]
        for i in range(3):
            if k - 1 - i >= 0:
                y[k] += B[i] * u[k - 1 - i]
        e[k] = r[k % N] - y[k]
        kw = k - ctrl.L                      # w(kw) needs e up to kw + L = k
        if kw >= 0:
            # the weights the controller runs: M as a target stores them (ehlib.core.fixed_point.quantised)
            w[kw] = sum(ctrl.W[0, l] * e[kw + ctrl.L - l] for l in range(ctrl.M.shape[1])
                        if kw + ctrl.L - l >= 0)
    np.testing.assert_allclose(out.repetitive.ravel(), u_rep, atol=1e-12)
    np.testing.assert_allclose(out.error.ravel(), e, atol=1e-12)


def test_exact_model_with_q_equal_one_drives_the_error_to_zero():
    lti = ident.ARXModel(A=A, B=B, delay=1)
    ctrl = rc.RepetitiveController(lti, N, q_order=0)
    out = rc.run_repetitive(rc.model_plant(lti, 400 * N), ctrl, reference(), 400)
    first = np.max(np.abs(out.error[0]))
    assert np.max(np.abs(out.error[-1])) < 1e-6 * first


def test_feedforward_reaches_the_q_limited_error_on_the_model():
    lti = ident.ARXModel(A=A, B=B, delay=1)
    r = reference()
    ff, res = rc.feedforward(lti, r, tol=1e-6, max_cycles=2000)
    assert res.converged
    # the converged loop satisfies the fixed point (1 - Q) u = Q M e of eq. (15)
    ctrl = rc.RepetitiveController(lti, N)
    e = r - lti.simulate(np.tile(ff, 40))[-N:]
    lhs = ff - np.convolve(np.concatenate([ff[-4:], ff, ff[:4]]), ctrl.q, "valid")
    qme = np.convolve(np.concatenate([e, e]), ctrl.M[0])[N:2 * N]        # periodic M e
    qme = np.roll(qme, -ctrl.L)
    rhs = np.convolve(np.concatenate([qme[-4:], qme, qme[:4]]), ctrl.q, "valid")
    np.testing.assert_allclose(lhs, rhs, atol=1e-4 * np.max(np.abs(ff)))
    assert np.max(np.abs(e)) < 0.1 * np.max(np.abs(r))


def test_tracking_metrics_separate_repeatable_and_random_parts():
    rng = np.random.default_rng(0)
    base = np.sin(2 * np.pi * np.arange(N) / N)
    err = base + 0.1 * rng.standard_normal((200, N))
    m = rc.tracking_metrics(err, last=200)
    assert abs(m["nonrepeatable_rms"] - 0.1) < 0.005
    assert abs(m["rms_mean"] - np.sqrt(0.5)) < 0.01
    assert m["max"] > m["max_mean"]
    with pytest.raises(ValueError, match="last"):
        rc.tracking_metrics(err, last=0)


def test_run_repetitive_refuses_bad_reference():
    lti = ident.ARXModel(A=A, B=B, delay=1)
    ctrl = rc.RepetitiveController(lti, N)
    with pytest.raises(ValueError, match="r_delta"):
        rc.run_repetitive(rc.model_plant(lti, N), ctrl, np.zeros(N + 1), 1)
    with pytest.raises(ValueError, match="r_delta"):
        rc.run_repetitive(rc.model_plant(lti, N), ctrl, np.full(N, np.nan), 1)
