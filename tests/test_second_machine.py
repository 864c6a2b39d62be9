"""What a second engineer found on a machine of their own (a printing roller, 120 points a
revolution): each answer that was silently wrong, each traceback and each message that named
the wrong thing has a test here that fails on the behaviour found.

Silently wrong: a controller file edited by hand (its preview L against its weights, its
recorded radii) was exported and run, and drove the machine unstable; arguments that contradict
the model (``--period`` of another period, ``--band`` with the repetitive law) were ignored; a
nominal file with a negative standard error was read; a reference in other units than the
output's passed without a word. A traceback: ``fit --nominal model``. Messages: an overflowing
log and a one-period log named no file; a band out of range was named by an internal name; a
plant of another period named no file; negative ``--bounds`` needed an "=".
"""
import json

import numpy as np
import pytest

from ehlib.deploy import export, runtime
from ehlib.files import controller_files, model_files
from ehlib.cli import main
from tests.test_commands import PERIOD, machine_log, run
from tests.test_export import designed


def edited(path, **fields):
    """A copy of the controller file at ``path`` with ``fields`` changed, as a hand would."""
    data = json.loads(path.read_text())
    data.update(fields)
    out = path.with_name("edited.json")
    out.write_text(json.dumps(data, indent=1))
    return out


@pytest.mark.parametrize("field, value", [("L", 0), ("margin", 5.0), ("radii", [])])
def test_a_controller_file_edited_by_hand_is_refused_by_export_and_by_the_runtime(tmp_path,
                                                                                  capsys, field,
                                                                                  value):
    _, ctrl = designed(tmp_path)
    assert main(["export", str(ctrl), "--format", "c", "--out", str(tmp_path / "ok")]) == 0
    bad = edited(ctrl, **{field: value})
    status, out, err = run(capsys, "export", bad, "--format", "c", "--out", tmp_path / "c")
    assert status == 2 and "edited.json: checksum: does not match" in err, err
    assert not (tmp_path / "c").exists()
    with pytest.raises(controller_files.ControllerFileError, match="checksum: does not match"):
        runtime.load_controller(bad)


def test_a_controller_file_without_a_checksum_is_refused(tmp_path):
    _, ctrl = designed(tmp_path)
    data = json.loads(ctrl.read_text())
    del data["checksum"]
    ctrl.write_text(json.dumps(data))
    with pytest.raises(controller_files.ControllerFileError, match="checksum: missing"):
        controller_files.load_controller_file(ctrl)


def test_a_controller_that_records_an_unstable_check_is_not_exported(tmp_path):
    _, ctrl = designed(tmp_path)
    stored = controller_files.load_controller_file(ctrl)
    stored.radii = [dict(stored.radii[0], verdict="unstable", radius=1.7)]
    with pytest.raises(ValueError, match="radii: not every recorded check is stable"):
        export.export(stored, "c", tmp_path / "c")
    stored.radii[0]["verdict"] = "stable"
    assert export.export(stored, "c", tmp_path / "c")


@pytest.fixture
def fitted(tmp_path, capsys):
    machine_log(tmp_path / "log.csv", 30, seed=0)
    machine_log(tmp_path / "log2.csv", 30, seed=1)
    status, _, err = run(capsys, "fit", "--csv", tmp_path / "log.csv", "--period", PERIOD,
                         "--order", 3, "--delay", 2, "--out", tmp_path / "m.json")
    assert status == 0, err
    j = np.arange(PERIOD)
    (tmp_path / "ref.csv").write_text("reference\n" + "\n".join(
        repr(v) for v in (1e-4 * np.sin(2 * np.pi * j / PERIOD)).tolist()) + "\n")
    return tmp_path


@pytest.mark.parametrize("command", ["validate", "check"])
def test_a_period_that_contradicts_the_model_is_refused_not_ignored(fitted, capsys, command):
    extra = ["--csv", fitted / "log2.csv"] if command == "validate" else []
    status, _, err = run(capsys, command, fitted / "m.json", *extra, "--period", PERIOD + 1)
    assert status == 2 and err.startswith(f"error: period: {PERIOD + 1} given"), err
    status, _, err = run(capsys, command, fitted / "m.json", *extra, "--period", PERIOD)
    assert status in (0, 1) and "error" not in err, err


def test_a_band_with_the_repetitive_law_is_refused_and_a_band_out_of_range_named(fitted,
                                                                                 capsys):
    args = ["design", fitted / "m.json", "--reference", fitted / "ref.csv", "--out",
            fitted / "c.json"]
    status, _, err = run(capsys, *args, "--band", 3)
    assert status == 2 and err.startswith("error: band: the repetitive law has no band"), err
    status, _, err = run(capsys, *args, "--law", "learning", "--band", 500)
    assert status == 2 and err.startswith("error: band: harmonics 0..500 asked"), err
    status, _, err = run(capsys, "check", fitted / "m.json", "--band", 500)
    assert status == 2 and err.startswith("error: band:"), err


def test_fit_with_the_nominal_of_a_model_it_has_not_made_says_so(fitted, capsys):
    status, _, err = run(capsys, "fit", "--csv", fitted / "log.csv", "--period", PERIOD,
                         "--order", 3, "--delay", 2, "--nominal", "model", "--out",
                         fitted / "m2.json")
    assert status == 2 and err.startswith("error: nominal: 'model' names the nominal"), err


def test_a_nominal_file_with_a_negative_standard_error_is_refused(fitted, capsys):
    assert main(["nominal", "--csv", str(fitted / "log.csv"), "--period", str(PERIOD),
                 "--out", str(fitted / "n.csv")]) == 0
    lines = (fitted / "n.csv").read_text().splitlines()
    cells = lines[3].split(",")
    cells[3] = "-0.5"
    lines[3] = ",".join(cells)
    (fitted / "n.csv").write_text("\n".join(lines) + "\n")
    status, _, err = run(capsys, "fit", "--csv", fitted / "log.csv", "--period", PERIOD,
                         "--order", 3, "--delay", 2, "--nominal", fitted / "n.csv", "--out",
                         fitted / "m2.json")
    assert status == 2 and "n.csv, line 4: input_se -0.5" in err, err


def test_logs_that_cannot_be_averaged_name_their_file(tmp_path, capsys):
    u, y = machine_log(tmp_path / "log.csv", 30, seed=0)
    rows = ["input,output"] + [f"{a!r},{b!r}" for a, b in zip((u * 1e306).tolist(), y.tolist())]
    (tmp_path / "huge.csv").write_text("\n".join(rows) + "\n")
    (tmp_path / "one.csv").write_text("\n".join(["input,output"] + [
        f"{a!r},{b!r}" for a, b in zip(u[:PERIOD].tolist(), y[:PERIOD].tolist())]) + "\n")
    for name, says in (("huge.csv", "values too large to average"),
                       ("one.csv", "not two or more whole periods")):
        status, _, err = run(capsys, "nominal", "--csv", tmp_path / name, "--period", PERIOD,
                             "--out", tmp_path / "n.csv")
        assert status == 2 and f"{name}: " in err and says in err, err


def test_a_plant_of_another_period_is_named(fitted, capsys):
    machine_log(fitted / "log3.csv", 30, seed=2)
    other = fitted / "other.json"
    from ehlib.core import ident

    model_files.save_model(ident.random_periodic_arx(period=PERIOD - 4, na=3, nb=3, delay=2, seed=1), other)
    status, _, err = run(capsys, "check", fitted / "m.json", "--plant", other)
    assert status == 2 and "other.json: a periodic model of 20 points" in err, err


def test_negative_bounds_need_no_equals_sign_and_a_reference_in_other_units_is_warned(fitted,
                                                                                      capsys):
    table = np.full(PERIOD, 2e-4)
    from tests.test_commands import true_model

    y = true_model().simulate(np.tile(table, 3))
    (fitted / "trial.csv").write_text("input,output\n" + "\n".join(
        f"{a!r},{b!r}" for a, b in zip(np.tile(table, 3).tolist(), y.tolist())) + "\n")
    args = ["learn", fitted / "m.json", "--log", fitted / "trial.csv", "--out", fitted / "n.csv"]
    status, _, err = run(capsys, *args, "--reference", fitted / "ref.csv", "--bounds",
                         "-1e-3,1e-3", "--band", 3)      # issue 35: learn without a band refuses
    assert status == 0, err
    assert "spans" not in err
    big = fitted / "ref_big.csv"
    values = [float(v) * 1e4 for v in (fitted / "ref.csv").read_text().split()[1:]]
    big.write_text("reference\n" + "\n".join(map(repr, values)) + "\n")
    status, _, err = run(capsys, *args, "--reference", big, "--band", 3)
    assert status == 0 and "ref_big.csv: the reference spans" in err, err
