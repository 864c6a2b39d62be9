"""A controller out of ehlib and onto a target (issue 27, finding 4): the design of eq. (15) and its
feedforward as a controller file, exported as integer fixed-point tables with their scale, as
JSON, CSV and a C99 source with the interface of the issue, and run sample by sample by the
Python runtime (``ehlib.deploy.runtime.load_controller``) and by the compiled C against the loop of
:func:`ehlib.core.repetitive.run_repetitive` over 20 periods."""
import json
import shutil

import numpy as np
import pytest

from ehlib.core import ident, repetitive
from ehlib.deploy import export, runtime
from ehlib.files import controller_files, model_files
from ehlib.cli import main

PERIOD = 30
PERIODS = 20


def true_model():
    return ident.random_periodic_arx(period=PERIOD, na=2, nb=2, delay=1, seed=7)


def designed(tmp_path, nominal_input=None, nominal_output=None):
    """A model file, a reference and a nominal written; the controller designed from them."""
    model = true_model()
    model.dt, model.units = 1e-3, ("V", "m")
    model_files.save_model(model, tmp_path / "m.json")
    j = np.arange(PERIOD)
    reference = 1e-4 * np.sin(2 * np.pi * j / PERIOD) + 3e-5 * np.cos(6 * np.pi * j / PERIOD)
    (tmp_path / "ref.csv").write_text("reference\n" + "\n".join(map(repr, reference.tolist()))
                                      + "\n")
    u0 = np.zeros(PERIOD) if nominal_input is None else nominal_input
    y0 = np.zeros(PERIOD) if nominal_output is None else nominal_output
    rows = ["point,input,output,input_se,output_se"] + [
        f"{k},{a!r},{b!r},0.0,0.0" for k, (a, b) in enumerate(zip(u0.tolist(), y0.tolist()))]
    (tmp_path / "nominal.csv").write_text("\n".join(rows) + "\n")
    status = main(["design", str(tmp_path / "m.json"), "--reference", str(tmp_path / "ref.csv"),
                   "--nominal", str(tmp_path / "nominal.csv"), "--out",
                   str(tmp_path / "ctrl.json")])
    assert status == 0
    return model, tmp_path / "ctrl.json"


def reference_loop(ctrl_path, model):
    """The loop of run_repetitive with the controller file's own tables, on the model."""
    stored = controller_files.load_controller_file(ctrl_path)
    controller = repetitive.RepetitiveController(model, q_order=stored.q_order)
    assert np.array_equal(controller.W, stored.W)         # the file holds the design's weights
    r_delta = stored.reference - stored.nominal_output
    return stored, repetitive.run_repetitive(repetitive.model_plant(model, PERIODS * PERIOD),
                                             controller, r_delta, PERIODS,
                                             feedforward=stored.feedforward)


def closed_loop(step, model, stored, samples):
    """The runtime's ``step(measured) -> command`` on the model, sample by sample: the output
    of sample k depends on the commands before k (delay >= 1), so it is measured first. The
    model moves with the deviations about the nominal; returns the commands and outputs."""
    command, du, y = np.zeros(samples), np.zeros(samples), np.zeros(samples)
    for k in range(samples):
        j = k % PERIOD
        y[k] = model_output(model, du, y, k)
        command[k] = step(stored.nominal_output[j] + y[k])
        du[k] = command[k] - stored.nominal_input[j]
    return command, y


def model_output(model, u, y, k):
    j = k % model.period
    acc = 0.0
    for i in range(1, model.na + 1):
        if k - i >= 0:
            acc -= model.A[j, i] * y[k - i]
    for i in range(model.nb + 1):
        s = k - model.delay - i
        if s >= 0:
            acc += model.B[j, i] * u[s]
    return acc


def test_the_python_runtime_is_the_loop_of_run_repetitive_to_the_last_bit(tmp_path):
    """With a zero nominal the runtime does the very same additions in the same order."""
    model, ctrl = designed(tmp_path)
    stored, loop = reference_loop(ctrl, model)
    loaded = runtime.load_controller(ctrl)
    u, _ = closed_loop(loaded.step, model, stored, PERIODS * PERIOD)
    assert np.array_equal(u, loop.input.reshape(-1))
    assert np.any(loop.repetitive != 0)                 # the correction is in it


def test_the_python_runtime_with_a_nominal_agrees_to_rounding(tmp_path):
    j = np.arange(PERIOD)
    u0 = 0.3 + 0.1 * np.sin(2 * np.pi * j / PERIOD)
    y0 = 2e-3 + 1e-4 * np.cos(2 * np.pi * j / PERIOD)
    model, ctrl = designed(tmp_path, u0, y0)
    stored, loop = reference_loop(ctrl, model)
    loaded = runtime.load_controller(ctrl)
    u, _ = closed_loop(loaded.step, model, stored, PERIODS * PERIOD)
    expected = np.tile(stored.nominal_input, PERIODS) + loop.input.reshape(-1)
    np.testing.assert_allclose(u, expected, rtol=0, atol=1e-12 * np.max(np.abs(expected)))


def test_the_exported_tables_are_integers_with_their_scale(tmp_path):
    _, ctrl = designed(tmp_path)
    assert main(["export", str(ctrl), "--format", "json", "--out", str(tmp_path / "j")]) == 0
    data = json.loads((tmp_path / "j" / "controller.json").read_text())
    stored = controller_files.load_controller_file(ctrl)
    for name, values in (("weights", stored.W), ("feedforward", stored.feedforward),
                         ("reference", stored.reference)):
        table = data["tables"][name]
        ints = np.array(table["integers"])
        assert ints.dtype.kind == "i" and np.max(np.abs(ints)) < 2 ** 31
        assert np.array_equal(ints * 2.0 ** table["exponent"], values), name
    assert main(["export", str(ctrl), "--format", "csv", "--out", str(tmp_path / "c")]) == 0
    assert (tmp_path / "c" / "scales.csv").read_text().startswith("table,exponent,scale")


def test_the_compiled_c_runs_the_loop_as_the_python_runtime_does(tmp_path):
    compiler = shutil.which("gcc") or shutil.which("cc")
    if compiler is None:
        pytest.skip("NO C COMPILER (gcc or cc) ON PATH: the exported C is not compiled or run")
    j = np.arange(PERIOD)
    model, ctrl = designed(tmp_path, 0.3 + 0.1 * np.sin(2 * np.pi * j / PERIOD),
                           2e-3 + 1e-4 * np.cos(2 * np.pi * j / PERIOD))
    assert main(["export", str(ctrl), "--format", "c", "--out", str(tmp_path / "c")]) == 0
    header = (tmp_path / "c" / "ehlib_controller.h").read_text()
    for declaration in ("size_t ehlib_state_size(void);", "void ehlib_init(void *state);",
                        "double ehlib_step(void *state, double measured_output);"):
        assert declaration in header
    source = (tmp_path / "c" / "ehlib_controller.c").read_text()
    assert "malloc" not in source and "#include <stdlib.h>" not in source
    compiled = export.compile_c(tmp_path / "c", compiler=compiler)
    stored, loop = reference_loop(ctrl, model)
    u_c, _ = closed_loop(compiled.step, model, stored, PERIODS * PERIOD)
    u_py, _ = closed_loop(runtime.load_controller(ctrl).step, model, stored, PERIODS * PERIOD)
    assert np.array_equal(u_c, u_py)                      # the same arithmetic, bit for bit
    expected = np.tile(stored.nominal_input, PERIODS) + loop.input.reshape(-1)
    np.testing.assert_allclose(u_c, expected, rtol=0, atol=1e-12 * np.max(np.abs(expected)))
    compiled.init()                                        # ehlib_init starts again at point 0
    assert compiled.step(stored.nominal_output[0]) == u_py[0]


def test_design_refuses_a_radius_within_its_margin_and_writes_nothing(tmp_path, capsys):
    designed(tmp_path)
    base = ["design", str(tmp_path / "m.json"), "--reference", str(tmp_path / "ref.csv"),
            "--nominal", str(tmp_path / "nominal.csv")]
    stronger = true_model()
    stronger.B = 3.0 * stronger.B                       # a plant three times the model's gain
    model_files.save_model(stronger, tmp_path / "strong.json")
    capsys.readouterr()
    assert main(base + ["--plant", str(tmp_path / "strong.json"), "--out",
                        str(tmp_path / "no.json")]) == 1
    out = capsys.readouterr().out
    assert "on strong.json" in out and "unstable" in out and "refused" in out
    assert main(base + ["--margin", "0.95", "--out", str(tmp_path / "no.json")]) == 1
    assert "undecided" in capsys.readouterr().out
    assert not (tmp_path / "no.json").exists()


def test_learn_keeps_the_next_input_within_its_bounds_with_a_band_or_without(tmp_path,
                                                                                    capsys):
    model, _ = designed(tmp_path)
    table = np.full(PERIOD, 0.2)
    y = model.simulate(np.tile(table, 3))
    (tmp_path / "trial.csv").write_text("input,output\n" + "\n".join(
        f"{a!r},{b!r}" for a, b in zip(np.tile(table, 3).tolist(), y.tolist())) + "\n")
    args = ["learn", str(tmp_path / "m.json"), "--log", str(tmp_path / "trial.csv"),
            "--reference", str(tmp_path / "ref.csv"), "--out", str(tmp_path / "next.csv")]
    assert main(args + ["--bounds", "0.15,0.25"]) == 0
    nxt = np.loadtxt(tmp_path / "next.csv", delimiter=",", skiprows=1)[:, 1]
    assert np.all((nxt >= 0.15) & (nxt <= 0.25)) and np.ptp(nxt) > 0
    capsys.readouterr()
    # issue 35: bounds combine with a band (they were refused together)
    assert main(args + ["--bounds", "0.15,0.25", "--band", "3"]) == 0
    nxt = np.loadtxt(tmp_path / "next.csv", delimiter=",", skiprows=1)[:, 1]
    assert np.all((nxt >= 0.15 - 1e-12) & (nxt <= 0.25 + 1e-12)) and np.ptp(nxt) > 0


def test_a_time_invariant_model_keeps_its_nominal(tmp_path):
    from ehlib.cli import commands
    from ehlib.files import model_files
    from tests.test_commands import machine_log

    machine_log(tmp_path / "log.csv", 20, seed=3)
    done = commands.fit(tmp_path / "log.csv", 24, 2, 2, tmp_path / "lti.json", lti=True)
    kept = model_files.load_nominal(done.path)
    assert kept.period == 24 and np.array_equal(kept.output, done.nominal.output)
