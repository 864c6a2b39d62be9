"""Lifted stability of the periodic repetitive loop, eq. (16), checked two independent ways."""
import control
import numpy as np
import pytest

from ehlib.core import ident, lifted, repetitive as rc

A = np.array([1.0, -1.5, 0.7])
B = np.array([0.1, 0.15, -0.05])
N = 50


def lti_loop_poles(ctrl, A, B, delay):
    """Poles of the same LTI loop built with python-control transfer functions in z."""
    h, L = ctrl.q_half, ctrl.L
    q = ctrl.q
    num_c = np.convolve(np.concatenate([np.zeros(N - L - h), q]), ctrl.M[0])
    den_c = np.zeros(N - h + q.size)
    den_c[0] = 1.0
    den_c[N - h:] -= q
    size = max(num_c.size, den_c.size)
    c = control.tf(np.pad(num_c, (0, size - num_c.size)), np.pad(den_c, (0, size - den_c.size)), 1)
    num_p = np.concatenate([np.zeros(delay), B])
    size = max(num_p.size, A.size)
    p = control.tf(np.pad(num_p, (0, size - num_p.size)), np.pad(A, (0, size - A.size)), 1)
    return control.feedback(p * c, 1).poles()


def test_lifted_radius_matches_python_control_poles_for_an_lti_plant():
    lti = ident.ARXModel(A=A, B=B, delay=1)
    ctrl = rc.RepetitiveController(lti, N)
    rho = lifted.lifted_stability(ctrl).spectral_radius
    poles = lti_loop_poles(ctrl, A, B, 1)
    assert rho == pytest.approx(np.max(np.abs(poles)) ** N, rel=2e-3)


def test_lifted_radius_matches_the_decay_of_a_long_simulation():
    plant = ident.random_periodic_arx(N, 2, 2, delay=1, variation=1.5, seed=3)
    ctrl = rc.RepetitiveController(plant)
    rho = lifted.lifted_stability(ctrl).spectral_radius
    assert 0.8 < rho < 1.0                   # a slow design, so the decay is measurable
    r = np.sin(2 * np.pi * np.arange(N) / N)
    out = rc.run_repetitive(rc.model_plant(plant, 400 * N), ctrl, r, 400)
    step = np.linalg.norm(np.diff(out.input, axis=0), axis=1)
    rate = (step[350] / step[150]) ** (1 / 200)
    assert rate == pytest.approx(rho, abs=0.01)


def test_lifted_test_tells_a_stable_design_from_an_unstable_one():
    plant = ident.random_periodic_arx(N, 2, 2, delay=1, variation=1.5, seed=3)
    periodic = rc.RepetitiveController(plant)
    averaged = rc.RepetitiveController(plant.mean_model(), period=N)
    assert lifted.lifted_stability(periodic).stable
    verdict = lifted.lifted_stability(averaged, plant)
    assert not verdict.stable
    r = np.sin(2 * np.pi * np.arange(N) / N)
    out = rc.run_repetitive(rc.model_plant(plant, 300 * N), averaged, r, 300)
    assert np.max(np.abs(out.error[-1])) > 100 * np.max(np.abs(out.error[0]))
    with pytest.raises(ValueError, match="spectral radius"):
        lifted.require_stable(averaged, plant)
    with pytest.warns(RuntimeWarning):
        lifted.require_stable(averaged, plant, force=True)


def test_lifted_radius_of_an_lti_model_as_periodic_equals_the_lti_one():
    lti = ident.ARXModel(A=A, B=B, delay=2)
    a = lifted.lifted_stability(rc.RepetitiveController(lti, N)).spectral_radius
    per = ident.PeriodicARXModel.from_lti(lti, N)
    b = lifted.lifted_stability(rc.RepetitiveController(per)).spectral_radius
    assert a == pytest.approx(b, rel=1e-12)


def test_monodromy_refuses_a_plant_of_another_period():
    ctrl = rc.RepetitiveController(ident.ARXModel(A=A, B=B, delay=1), N)
    other = ident.PeriodicARXModel.from_lti(ident.ARXModel(A=A, B=B, delay=1), N + 1)
    with pytest.raises(ValueError, match="period"):
        lifted.monodromy(ctrl, other)


@pytest.mark.parametrize("plant_A, plant_B, delay", [([1.0, -0.5], [0.5], 2), ([1.0], [0.5], 1)])
def test_the_lifted_check_on_a_plant_of_more_delay_or_lower_order_than_the_model(plant_A, plant_B,
                                                                               delay):
    """The controller's weights reach back by its own model's orders, not the plant's: on a plant
    with more delay or lower order the monodromy matrix used to be too small (an IndexError).
    Its spectral radius is the loop's decay rate per period, measured by running it."""
    from ehlib.core.repetitive import RepetitiveController, model_plant, run_repetitive

    model = ident.ARXModel(A=np.array([1.0, -0.5]), B=np.array([0.5, 0.25]), delay=1)
    controller = RepetitiveController(model, period=12)
    plant = ident.PeriodicARXModel.from_lti(
        ident.ARXModel(A=np.array(plant_A), B=np.array(plant_B), delay=delay), 12)
    rho = max(abs(np.linalg.eigvals(lifted.monodromy(controller, plant))))
    r = np.sin(2 * np.pi * np.arange(12) / 12) + 0.3 * np.cos(np.pi * np.arange(12) / 2)
    run = run_repetitive(model_plant(plant, 12 * 30), controller, r, 30)
    step = np.linalg.norm(np.diff(run.error, axis=0), axis=1)
    rate = (step[25] / step[15]) ** 0.1              # ten periods, before rounding sets in
    assert rate == pytest.approx(rho, rel=0.05)
