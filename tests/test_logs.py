"""ehlib for your own periodic machine: models that save and load, python-control objects, logs
read with clear errors, and the command line (python -m ehlib fit / check)."""
import json
import subprocess
import sys

import control
import numpy as np
import pytest

from ehlib.cli import commands
from ehlib.core import ident, stability
from ehlib.files import csv_tables, logs, model_files

PERIOD = 20


def true_model():
    return ident.random_periodic_arx(period=PERIOD, na=2, nb=1, delay=1, seed=0)


def write_log(path, u, y, header="input,output"):
    rows = [header] + [f"{float(a)!r},{float(b)!r}" for a, b in zip(u, y)]
    path.write_text("\n".join(rows) + "\n")
    return path


def excitation(cycles, seed=1):
    return 1e-4 * np.random.default_rng(seed).standard_normal(cycles * PERIOD)


def cli(*args):
    return subprocess.run([sys.executable, "-m", "ehlib", *map(str, args)], capture_output=True,
                          text=True, timeout=300)


def assert_same(a, b):
    assert type(a) is type(b)
    for name in a.__dataclass_fields__:
        x, y = getattr(a, name), getattr(b, name)
        if isinstance(x, np.ndarray):
            assert x.dtype.kind == y.dtype.kind and np.array_equal(x, y, equal_nan=True), name
        else:
            assert x == y or (x != x and y != y), name


def test_a_periodic_model_saves_and_loads_exactly(tmp_path):
    u = excitation(12)
    noise = 1e-7 * np.random.default_rng(2).standard_normal(u.size)
    fitted = ident.fit_periodic_arx(u, true_model().simulate(u, noise=noise), PERIOD, 2, 1, 1,
                                    window=1)
    path = model_files.save_model(fitted, tmp_path / "m.json", fitted_on={"log": "run.csv"})
    assert_same(fitted, model_files.load_model(path))
    assert model_files.fitted_on(path) == {"log": "run.csv"}


def test_a_time_invariant_model_saves_and_loads_exactly(tmp_path):
    lti = ident.ARXModel(A=np.array([1.0, -1.2, 0.5]), B=np.array([0.3, 0.2]), delay=2)
    u = np.random.default_rng(0).standard_normal(300)
    fitted = ident.fit_arx(u, lti.simulate(u) + 1e-3 * np.random.default_rng(1).standard_normal(300),
                           na=2, nb=1, delay=2)
    assert_same(fitted, model_files.load_model(model_files.save_model(fitted, tmp_path / "lti.json")))
    assert_same(lti, model_files.load_model(model_files.save_model(lti, tmp_path / "plain.json")))   # NaN condition number


def test_a_file_that_is_not_a_model_or_is_newer_is_a_clear_error(tmp_path):
    (tmp_path / "x.json").write_text('{"hello": 1}')
    with pytest.raises(ValueError, match="not an ehlib model file"):
        model_files.load_model(tmp_path / "x.json")
    (tmp_path / "y.json").write_text("A,B\n1,2\n")
    with pytest.raises(ValueError, match="not JSON"):
        model_files.load_model(tmp_path / "y.json")
    data = model_files.model_to_dict(true_model())
    data["version"] = model_files.VERSION + 1
    (tmp_path / "z.json").write_text(json.dumps(data))
    with pytest.raises(ValueError, match="newer than this ehlib reads"):
        model_files.load_model(tmp_path / "z.json")
    with pytest.raises(ValueError, match="no model file"):
        model_files.load_model(tmp_path / "missing.json")


def test_to_control_gives_what_python_control_users_expect():
    lti = ident.ARXModel(A=np.array([1.0, -0.5]), B=np.array([0.5]), delay=1)
    tf = lti.to_control(0.5e-3)
    assert isinstance(tf, control.TransferFunction) and tf.dt == 0.5e-3
    assert tf.input_labels == ["delta_in"] and tf.output_labels == ["delta_x"]
    model = true_model()
    lifted = model.to_control(0.5e-3)
    assert isinstance(lifted, control.StateSpace) and lifted.dt == PERIOD * 0.5e-3
    assert (lifted.ninputs, lifted.noutputs) == (PERIOD, PERIOD)
    u = excitation(4)
    out = control.forced_response(lifted, U=u.reshape(4, PERIOD).T).outputs
    np.testing.assert_allclose(np.asarray(out).T.reshape(-1), model.simulate(u), rtol=0,
                               atol=1e-15)


def test_noise_free_data_give_the_true_coefficients_through_the_command_line(tmp_path):
    model, u = true_model(), excitation(10)
    log = write_log(tmp_path / "log.csv", u, model.simulate(u))
    done = cli("fit", "--csv", log, "--period", PERIOD, "--order", 2, "--nb", 1, "--delay", 1,
               "--nominal", "none", "--out", tmp_path / "m.json")
    assert done.returncode == 0, done.stderr
    fitted = model_files.load_model(tmp_path / "m.json")
    assert np.max(np.abs(fitted.A - model.A)) < 1e-9 and np.max(np.abs(fitted.B - model.B)) < 1e-9
    # the same model as the library gives on the same log
    assert_same(fitted, commands.fit_log(log, PERIOD, 2, 1, nb=1))
    check = cli("check", tmp_path / "m.json", "--band", 3)
    radius = stability.check_model(fitted)["repetitive_radius"]
    assert (f"lifted closed-loop spectral radius of the repetitive controller of eq. (15) "
            f"(eq. 16) on m.json: {radius:.4f}: stable") in check.stdout
    assert check.returncode == 0, check.stdout


@pytest.mark.parametrize("edit, message", [
    (lambda rows: rows[:3] + ["1e-4,nan"] + rows[4:], "line 4: NaN or infinite value"),
    (lambda rows: rows[:-7], "not whole periods of 20"),
    (lambda rows: rows[:5] + ["1e-4,2e-4,3e-4"] + rows[6:], "line 6: expected 2 columns"),
    (lambda rows: ["input,output"] + ["1e-4,0.0"] * (len(rows) - 1), "the input is constant"),
    (lambda rows: rows[:1 + 3 * PERIOD], "too few equations per point"),
    (lambda rows: ["u,y"] + rows[1:], "line 1: expected the header 'input,output'"),
    (lambda rows: rows[:8] + ["1e-4,abc"] + rows[9:], "line 9: not a number"),
])
def test_a_bad_log_is_a_clear_error_naming_the_problem(tmp_path, edit, message):
    model, u = true_model(), excitation(10)
    good = write_log(tmp_path / "good.csv", u, model.simulate(u)).read_text().splitlines()
    bad = tmp_path / "bad.csv"
    bad.write_text("\n".join(edit(good)) + "\n")
    with pytest.raises(csv_tables.LogError, match=message):
        commands.fit_log(bad, PERIOD, 2, 1, nb=1)


def test_the_command_line_says_what_is_wrong_with_a_log_and_writes_nothing(tmp_path):
    model, u = true_model(), excitation(10)
    rows = write_log(tmp_path / "good.csv", u, model.simulate(u)).read_text().splitlines()
    bad = tmp_path / "bad.csv"
    bad.write_text("\n".join(rows[:3] + ["1e-4,nan"] + rows[4:]) + "\n")
    done = cli("fit", "--csv", bad, "--period", PERIOD, "--order", 2, "--nb", 1, "--delay", 1,
               "--out", tmp_path / "m.json")
    assert done.returncode == 2
    assert f"error: {bad}, line 4: NaN or infinite value" in done.stderr
    assert not (tmp_path / "m.json").exists()


def test_the_library_core_imports_nothing_of_the_rig_the_procedure_or_the_plots():
    """What an engineer imports for their own machine (every module of the core, files and
    deploy layers, and the command line's functions) loads nothing of the simulated rig, the
    experiments, the studies or the report, and neither matplotlib nor Dask (the import-linter
    contracts say so of the code; this says so of a run)."""
    code = ("import importlib, sys, ehlib.core, ehlib.files, ehlib.deploy\n"
            "for layer in (ehlib.core, ehlib.files, ehlib.deploy):\n"
            "    for m in layer.__all__: importlib.import_module(f'{layer.__name__}.{m}')\n"
            "import ehlib.cli.commands\n"
            "print(' '.join(sorted(m for m in sys.modules if m.startswith(('ehlib', 'matplotlib', "
            "'dask', 'distributed')))))")
    loaded = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            check=True).stdout.split()
    forbidden = ("ehlib.rig", "ehlib.experiments", "ehlib.studies", "ehlib.report", "matplotlib",
                 "dask", "distributed")
    assert not [m for m in loaded if m.startswith(forbidden)], loaded
    assert "ehlib.core.ident" in loaded and "ehlib.deploy.export" in loaded


def test_the_example_plant_is_the_zoh_discretisation_of_its_resonance():
    from ehlib.report import known_answers

    A, B = known_answers.resonance_arx(2 * np.pi * 40.0, 0.2, 1e-3)
    w = 2 * np.pi * 40.0
    tf = control.c2d(control.tf([w ** 2], [1, 2 * 0.2 * w, w ** 2]), 1e-3, "zoh")
    np.testing.assert_allclose(A, tf.den[0][0], rtol=1e-12)
    np.testing.assert_allclose(B, tf.num[0][0], rtol=1e-10)


# --- issue 27, finding 7: a log read as it was written, or refused where it says what is wrong ---

def _rows(cycles=10):
    model, u = true_model(), excitation(cycles)
    return u, model.simulate(u)


def test_a_blank_line_is_refused_with_its_line_number_not_skipped(tmp_path):
    """A blank line is a dropped sample: skipping it moves every later sample one point."""
    u, y = _rows()
    rows = write_log(tmp_path / "good.csv", u, y).read_text().splitlines()
    bad = tmp_path / "bad.csv"
    bad.write_text("\n".join(rows[:30] + [""] + rows[30:]) + "\n")    # 200 samples: whole periods
    with pytest.raises(csv_tables.LogError, match=r"line 31: a blank line"):
        logs.read_log(bad, PERIOD)


def test_a_short_row_is_refused_with_its_line_number(tmp_path):
    u, y = _rows()
    rows = write_log(tmp_path / "good.csv", u, y).read_text().splitlines()
    bad = tmp_path / "bad.csv"
    bad.write_text("\n".join(rows[:12] + ["1e-4,"] + rows[13:]) + "\n")
    with pytest.raises(csv_tables.LogError, match=r"line 13: .*(short|empty)"):
        logs.read_log(bad, PERIOD)


@pytest.mark.parametrize("separator", [";", "\t"])
def test_semicolon_and_tab_separators_and_a_byte_order_mark_are_read(tmp_path, separator):
    u, y = _rows()
    text = write_log(tmp_path / "good.csv", u, y).read_text().replace(",", separator)
    path = tmp_path / "other.csv"
    path.write_bytes(b"\xef\xbb\xbf" + text.encode())
    u2, y2 = logs.read_log(path, PERIOD)
    assert np.array_equal(u2, u) and np.array_equal(y2, y)


def test_a_sample_column_with_a_gap_is_refused_with_its_line(tmp_path):
    u, y = _rows()
    rows = ["sample,input,output"] + [f"{i},{a!r},{b!r}" for i, (a, b) in
                                      enumerate(zip(u.tolist(), y.tolist()))]
    del rows[57]                                                    # the sample 56 is lost
    rows += ["200,1e-4,1e-6"]                                        # still whole periods
    path = tmp_path / "gap.csv"
    path.write_text("\n".join(rows) + "\n")
    with pytest.raises(csv_tables.LogError, match=r"line 58: sample 57 follows sample 55: 1 missing"):
        logs.read_log(path, PERIOD)


def test_a_log_that_repeats_with_another_period_warns_and_a_sample_column_refuses(tmp_path):
    """--period 150 on a 160-sample machine: the length divides by 150, the log repeats at 160."""
    true_period, cycles = 160, 15
    j = np.arange(true_period * cycles) % true_period
    rng = np.random.default_rng(0)
    u = np.sin(2 * np.pi * j / true_period) + 0.05 * rng.standard_normal(j.size)
    y = np.cos(2 * np.pi * j / true_period) + 0.05 * rng.standard_normal(j.size)
    path = write_log(tmp_path / "machine.csv", u, y)
    with pytest.warns(logs.PeriodWarning, match="160"):
        logs.read_log(path, 150)
    rows = ["sample,input,output"] + [f"{k % true_period},{a!r},{b!r}" for k, (a, b) in
                                      enumerate(zip(u.tolist(), y.tolist()))]
    (tmp_path / "points.csv").write_text("\n".join(rows) + "\n")
    with pytest.raises(csv_tables.LogError, match="160 points a period.*--period|period 150"):
        logs.read_log(tmp_path / "points.csv", 150)
    logs.read_log(tmp_path / "points.csv", 160)          # the right period: read


def test_the_command_line_writes_into_a_missing_folder_or_says_why_not_without_traceback(
        tmp_path):
    u, y = _rows()
    log = write_log(tmp_path / "log.csv", u, y)
    done = cli("fit", "--csv", log, "--period", PERIOD, "--order", 2, "--nb", 1, "--delay", 1,
               "--out", tmp_path / "new" / "folder" / "m.json")
    assert "Traceback" not in done.stderr
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "new" / "folder" / "m.json").is_file()
