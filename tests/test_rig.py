"""The simulated rig: linearisation, integration accuracy, physical sanity, input checks."""
import json
import os
import subprocess
import sys

import control
import numpy as np
import pytest

from ehlib.rig.simulator import Rig
from ehlib.core import ident
from ehlib.rig import cam, hydraulics, inner_loop, simulator
from ehlib.rig.params import load_rig_parameters

QUIET = dict(encoder_noise=0.0, encoder_resolution=1e-12, pressure_drift_rms=0.0,
             pressure_ripple=0.0)


def moving_state(params):
    """A state in motion, off centre, with unequal pressures and an open spool."""
    s = hydraulics.rest_state(params["supply_pressure"], hydraulics.pack(params))
    s[:] = [0.21, 0.01, 3.0, 0.2, 12.0e6, 5.0e6, 0.3, 4.0e-3]
    return s


@pytest.mark.parametrize("where, overlap", [("rest", 0.0), ("moving", 0.0), ("rest", 0.02),
                                            ("moving", 0.02)])
def test_jacobian_matches_finite_differences(where, overlap):
    params = load_rig_parameters(valve_overlap=overlap)
    p = hydraulics.pack(params)
    ps = params["supply_pressure"]
    s = hydraulics.rest_state(ps, p) if where == "rest" else moving_state(params)
    v3m = 0.0 if where == "rest" else 1.5
    jac, b_in, b_ps = hydraulics.jacobian(s, v3m, ps, p)
    scale = np.array([1.0, 0.01, 10.0, 0.1, 1e6, 1e6, 0.1, 1e-3])   # typical state sizes

    def f(state, u=v3m, supply=ps):
        out = np.zeros(8)
        hydraulics.derivatives(state, u, supply, p, out)
        return out

    for i in range(8):
        h = 1e-6 * scale[i]
        ds = np.zeros(8)
        ds[i] = h
        fd = (f(s + ds) - f(s - ds)) / (2 * h)
        np.testing.assert_allclose(jac[:, i], fd, rtol=1e-4, atol=1e-6 * np.abs(jac).max())
    fd_in = (f(s, v3m + 1e-6) - f(s, v3m - 1e-6)) / 2e-6
    np.testing.assert_allclose(b_in, fd_in, rtol=1e-5, atol=1e-9)
    fd_ps = (f(s, supply=ps + 10.0) - f(s, supply=ps - 10.0)) / 20.0
    np.testing.assert_allclose(b_ps, fd_ps, rtol=1e-4, atol=1e-12)


def test_overlap_is_a_deadband_and_refuses_an_underlap():
    """A lap o: no flow through a land until the spool has travelled o past null (eq. of the
    hydraulics docstring, a(z - o)); o = 0 is the critically lapped valve; o < 0 is refused."""
    p0 = hydraulics.pack(load_rig_parameters())
    p1 = hydraulics.pack(load_rig_parameters(valve_overlap=0.05))
    assert p0[hydraulics.P_LAP] == 0.0 and p1[hydraulics.P_LAP] == 0.05
    width = p0[hydraulics.P_U0]
    assert hydraulics.land_opening(0.03 - 0.05, width) < 0.01 * hydraulics.land_opening(0.03, width)
    with pytest.raises(ValueError, match="valve_overlap"):
        hydraulics.pack(load_rig_parameters(valve_overlap=-0.01))


def test_overlap_leaves_the_inner_loop_design_alone():
    """The inner loop is designed on the critically lapped valve: an overlapped rig runs the
    stored controller of the same rig without overlap."""
    base = inner_loop.stored_hinf_controller(load_rig_parameters())
    lapped = inner_loop.stored_hinf_controller(load_rig_parameters(valve_overlap=0.02))
    assert base is not None and lapped is not None
    np.testing.assert_array_equal(base[0].A, lapped[0].A)


@pytest.mark.parametrize("amplitude, friction, tol", [
    (2e-6, 0.0, 1e-3),      # inside the rounded null of the lands: linear to 0.1%
    (50e-6, 0.0, 0.02),     # the square-root law and the land rounding: 2%
    (300e-6, None, 0.30),   # with Coulomb friction (a relay at these speeds): about 20%
])
def test_small_signal_response_matches_linear_plant(amplitude, friction, tol):
    """Held random input of the given amplitude: RMS difference between the nonlinear rig and the
    linear P_o of eq. (3), relative to the RMS response, is below ``tol``."""
    u = ident.held_uniform(4000, amplitude, hold=7, seed=3)
    over = dict(QUIET) if friction is None else dict(QUIET, coulomb_friction=friction)
    params = load_rig_parameters(**over)
    y_rig = Rig(seed=0, params=params).run(u)
    y_lin = np.asarray(control.forced_response(inner_loop.inner_plant(params), U=u).outputs)
    rel = float(np.sqrt(np.mean((y_rig - y_lin) ** 2) / np.mean(y_lin ** 2)))
    assert rel < tol


def test_inner_plant_is_18th_order_with_delay_two():
    p_o = inner_loop.inner_plant()
    k_d, gamma = inner_loop.hinf_controller()
    assert k_d.nstates == 10
    assert p_o.nstates == 18
    assert inner_loop.delay_of(p_o) == 2          # strictly proper controller, ZOH plant
    assert np.max(np.abs(p_o.poles())) < 1.0
    assert abs(control.dcgain(p_o) - 1.0) < 1e-3
    assert np.isfinite(gamma)


def test_halving_the_step_changes_a_second_of_response_by_less_than_the_encoder():
    params = load_rig_parameters(**QUIET)
    u = np.concatenate([cam.reference(9.6e-3)] * 10)          # one second of the cam
    steps = int(params["substeps"])
    x1 = simulator.simulate(u, params=params, substeps=steps).states[:, 7]
    x2 = simulator.simulate(u, params=params, substeps=2 * steps).states[:, 7]
    assert np.max(np.abs(x1 - x2)) < 0.6e-6


def test_pressures_stay_within_supply_on_a_moderate_cam_and_never_below_cavitation():
    """On a 5 mm cam the chamber pressures stay within [0, p_s] up to the regularisation. On a
    9.6 mm cam driven without repetitive control the piston overshoots and decelerates through a
    nearly closed outlet land, which raises that chamber above the supply pressure (meter-out
    intensification, physical); no chamber ever goes below the cavitation pressure."""
    params = load_rig_parameters(**QUIET)
    slack = 3 * params["sqrt_regularisation"]
    rec = simulator.simulate(np.tile(cam.reference(5e-3), 10), params=params)
    pressures = rec.states[:, 4:6]
    assert pressures.min() > -slack and pressures.max() < params["supply_pressure"] + slack
    rec = simulator.simulate(np.tile(cam.reference(9.6e-3), 10), params=params)
    assert rec.states[:, 4:6].min() >= params["cavitation_pressure"] - 1e-6


def test_constant_input_settles_to_itself_with_flow_balance():
    params = load_rig_parameters(**QUIET)
    u = np.full(6000, 2.0e-3)
    rec = simulator.simulate(u, params=params)
    assert abs(rec.x_am[-1] - 2.0e-3) < 0.6e-6                # unit DC gain of the inner loop
    ds = np.zeros(8)
    p = hydraulics.pack(params)
    hydraulics.derivatives(rec.states[-1], rec.v3m[-1], rec.p_s[-1], p, ds)
    # at rest the chamber flows balance: pressure rates vanish compared with their scale
    assert np.max(np.abs(ds[4:6])) < 1e-3 * params["supply_pressure"]
    assert abs(rec.states[-1, 6]) < 1e-6


@pytest.mark.parametrize("bad, match", [
    (np.array([0.0, np.nan]), "NaN"),
    (np.zeros((10, 2)), "1-D"),
    (np.full(10, 0.5), "beyond"),
    (np.zeros(0), "empty"),
])
def test_rig_refuses_bad_input(bad, match):
    with pytest.raises(ValueError, match="in_xam"):
        Rig(seed=0).run(bad)
    with pytest.raises(ValueError, match=match):
        Rig(seed=0).run(bad)


def test_same_seed_same_measurement_other_seed_other_noise():
    u = cam.reference(5e-3)
    a = Rig(seed=4).run(np.tile(u, 3))
    b = Rig(seed=4).run(np.tile(u, 3))
    c = Rig(seed=5).run(np.tile(u, 3))
    np.testing.assert_array_equal(a, b)
    assert np.any(a != c)
    assert np.max(np.abs(a - c)) < 50e-6


def test_advance_continues_where_run_stopped():
    u = np.tile(cam.reference(5e-3), 4)
    whole = Rig(seed=2).run(u)
    r = Rig(seed=2)
    r.reset()
    first = r.advance(u[:300])
    # noise is drawn per call, so split runs differ from one call only through the noise
    params = load_rig_parameters(**QUIET)
    q1 = Rig(seed=2, params=params).run(u)
    q = Rig(seed=2, params=params)
    q2 = np.concatenate([q.advance(u[:300]), q.advance(u[300:])])
    np.testing.assert_allclose(q1, q2, atol=1e-12)
    assert first.shape == (300,) and whole.shape == u.shape


def test_compiled_and_plain_python_give_the_same_run():
    code = ("import json, numpy as np; from ehlib.rig import cam; from ehlib.rig.simulator import Rig;"
            "print(json.dumps(Rig(seed=7).run(np.tile(cam.reference(8e-3), 2)).tolist()))")
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True, timeout=600)
    plain = np.array(json.loads(out.stdout))
    compiled = Rig(seed=7).run(np.tile(cam.reference(8e-3), 2))
    np.testing.assert_allclose(plain, compiled, atol=1e-9)


def test_saved_cam_profile_is_the_generated_one():
    np.testing.assert_allclose(cam.load_profile() * 11.4e-3, cam.reference(11.4e-3), atol=1e-12)
    r = cam.reference(11.4e-3)
    _, a = cam.derivatives(r)
    assert np.argmax(r) == 80 and np.argmax(np.abs(a)) == 80


def test_the_rig_docstring_example_runs():
    """The Examples section of :class:`Rig` (numpydoc) runs as a doctest."""
    import doctest

    finder = doctest.DocTestFinder()
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    for test in finder.find(simulator.Rig, "Rig", globs={}):
        if test.name == "Rig":
            runner.run(test)
    assert runner.tries >= 5 and runner.failures == 0
