"""Issue 27, done when: on a machine ehlib was not written for (the crank-driven flexible follower
of :mod:`tests.crank_follower`: its mass, stiffness, damping and gain varying with the crank
angle, a repeating load, an actuator lag, a cubic spring, one sample of computation delay, 0.5 µm
of noise), the commands take raw logs to a compiled C controller whose closed-loop RMS error is
well below the nominal input's, with the C and the Python runtimes agreeing to rounding; and the
learning between trials, from the command line, lowers the error trial by trial."""
import shutil

import numpy as np
import pytest

from ehlib.deploy import export, runtime
from ehlib.files import logs, model_files
from ehlib.cli import main
from tests import crank_follower as cf

PERIODS = 30           # of the closed loop
LAST = 5               # periods the closed-loop error is measured over


def run(*args):
    status = main([str(a) for a in args])
    assert status == 0, f"python -m ehlib {' '.join(map(str, args))}: exit {status}"


@pytest.fixture(scope="module")
def job(tmp_path_factory):
    """The engineer's job up to the controller file: raw logs, nominal, fit, validation, design."""
    d = tmp_path_factory.mktemp("crank")
    u, y = cf.raw_log(40, seed=1)
    cf.write_log(d / "run1.csv", u, y, separator=";", sample=True)
    u, y = cf.raw_log(40, seed=2)
    cf.write_log(d / "run2.csv", u, y)
    (d / "lift.csv").write_text("reference\n" + "\n".join(map(repr, cf.reference().tolist()))
                                + "\n")
    run("nominal", "--csv", d / "run1.csv", "--period", cf.N, "--out", d / "nominal.csv")
    run("fit", "--csv", d / "run1.csv", "--period", cf.N, "--order", "auto", "--delay", "auto",
        "--nominal", d / "nominal.csv", "--dt", cf.DT, "--units", "V,m", "--out",
        d / "model.json")
    model = model_files.load_model(d / "model.json")
    run("fit", "--csv", d / "run2.csv", "--period", cf.N, "--order", model.na, "--delay",
        model.delay, "--out", d / "plant.json")
    run("design", d / "model.json", "--reference", d / "lift.csv", "--plant", d / "plant.json",
        "--out", d / "ctrl.json")
    return d, model


def rms(e):
    return float(np.sqrt(np.mean(np.square(e))))


def nominal_error():
    machine = cf.CrankFollower(seed=7)
    y = machine.run(np.tile(cf.nominal_input(), PERIODS)).reshape(PERIODS, cf.N)
    return rms(cf.reference() - y[-LAST:])


def test_the_fit_reproduces_a_second_log(job, capsys):
    d, model = job
    capsys.readouterr()
    run("validate", d / "model.json", "--csv", d / "run2.csv", "--json")
    import json

    result = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert result["free_run_fit_pct"] > 85, result["free_run_fit_pct"]
    assert model.dt == cf.DT and model.units == ("V", "m") and model.delay >= 2


def test_raw_logs_to_a_compiled_controller_well_below_the_nominal_error(job):
    d, _ = job
    python = cf.CrankFollower(seed=7)
    y_py, u_py = python.run_controller(runtime.load_controller(d / "ctrl.json").step,
                                       PERIODS * cf.N)
    closed = rms(cf.reference() - y_py.reshape(PERIODS, cf.N)[-LAST:])
    before = nominal_error()
    print(f"closed loop {1e6 * closed:.2f} µm RMS against the nominal input's "
          f"{1e6 * before:.2f} µm")
    assert closed < 0.1 * before, (closed, before)
    compiler = shutil.which("gcc") or shutil.which("cc")
    if compiler is None:
        pytest.skip("NO C COMPILER (gcc or cc) ON PATH: the Python runtime ran; the C did not")
    run("export", d / "ctrl.json", "--format", "c", "--out", d / "c")
    compiled = export.compile_c(d / "c", compiler=compiler)
    y_c, u_c = cf.CrankFollower(seed=7).run_controller(compiled.step, PERIODS * cf.N)
    np.testing.assert_allclose(u_c, u_py, rtol=0, atol=1e-12 * np.max(np.abs(u_py)))
    print(f"C against Python: largest difference of the commands "
          f"{np.max(np.abs(u_c - u_py)):.3g} V")
    assert rms(cf.reference() - y_c.reshape(PERIODS, cf.N)[-LAST:]) < 0.1 * before


def test_learning_between_trials_from_the_command_line_lowers_the_error(job):
    d, _ = job
    run("design", d / "model.json", "--reference", d / "lift.csv", "--plant", d / "plant.json",
        "--law", "learning", "--band", 10, "--out", d / "first.json")
    first = runtime.load_controller(d / "first.json")
    table = np.array([first.step(0.0) for _ in range(cf.N)])      # the first trial's input
    machine = cf.CrankFollower(seed=9)
    errors = []
    for trial in range(4):
        y = machine.run(np.tile(table, 3))
        errors.append(rms(cf.reference() - y.reshape(3, cf.N)[1:]))
        cf.write_log(d / f"trial{trial}.csv", np.tile(table, 3), y)
        run("learn", d / "model.json", "--log", d / f"trial{trial}.csv", "--reference",
            d / "lift.csv", "--band", 10, "--out", d / f"next{trial}.csv")
        table = logs.read_input_table(d / f"next{trial}.csv", cf.N)
    print(f"learning trials, RMS error (µm): {np.round(1e6 * np.array(errors), 2)}; nominal "
          f"{1e6 * nominal_error():.2f}")
    assert errors[-1] < 0.5 * errors[0] and errors[0] < 0.5 * nominal_error(), errors
