"""The command line for your own machine (issue 27): the nominal of a raw log, the fit with its
order and delay chosen from data, its quality on a second log, and the checks by their names.

Each command runs in this process (``ehlib.cli.main``): what a shell shows is its standard
output and error and its exit status. Findings 1 (no nominal), 2 (no fit quality, no structure
choice) and 3 (``check`` decides by rounding) each have a test here."""
import json

import numpy as np
import pytest

from ehlib.core import ident
from ehlib.files import model_files
from ehlib.cli import main

PERIOD = 24


def run(capsys, *args):
    """``python -m ehlib ARGS`` in process: (exit status, stdout, stderr)."""
    try:
        status = main([str(a) for a in args])
    except SystemExit as exc:                  # argparse's own usage errors
        status = exc.code
    out = capsys.readouterr()
    assert "Traceback" not in out.err
    return status, out.out, out.err


def true_model():
    return ident.random_periodic_arx(period=PERIOD, na=3, nb=3, delay=2, seed=4)


def machine_log(path, cycles, seed, noise=1e-6):
    """A raw log of a linear periodic machine: a periodic nominal input and a repeating load on
    top of the model's response to white random excitation, with equation noise. (Excitation
    held for a number of samples that divides the period makes each point's regressors
    collinear: every point sees the same phase of the hold.)"""
    rng = np.random.default_rng(seed)
    run_in = 3                                 # the machine runs before the log starts
    j = np.arange((cycles + run_in) * PERIOD) % PERIOD
    u_nom = 1e-3 * np.sin(2 * np.pi * j / PERIOD)
    excitation = rng.uniform(-2e-4, 2e-4, j.size)
    load = 2e-5 * np.cos(4 * np.pi * j / PERIOD)
    u = u_nom + excitation
    y = true_model().simulate(u, noise=load + noise * rng.standard_normal(j.size))
    u, y = u[run_in * PERIOD:], y[run_in * PERIOD:]
    rows = ["input,output"] + [f"{a!r},{b!r}" for a, b in zip(u.tolist(), y.tolist())]
    path.write_text("\n".join(rows) + "\n")
    return u, y


def test_the_nominal_is_the_periodic_mean_with_its_standard_error(tmp_path, capsys):
    """Finding 1: nothing estimated the nominal; the engineer computed it by hand."""
    u, y = machine_log(tmp_path / "log.csv", 30, seed=0)
    status, out, err = run(capsys, "nominal", "--csv", tmp_path / "log.csv", "--period", PERIOD,
                           "--out", tmp_path / "nominal.csv")
    assert status == 0, err
    lines = (tmp_path / "nominal.csv").read_text().splitlines()
    assert lines[0] == "point,input,output,input_se,output_se" and len(lines) == PERIOD + 1
    table = np.array([[float(v) for v in line.split(",")] for line in lines[1:]])
    by_period = y.reshape(30, PERIOD)
    np.testing.assert_array_equal(table[:, 0], np.arange(PERIOD))
    np.testing.assert_allclose(table[:, 1], u.reshape(30, PERIOD).mean(axis=0), rtol=1e-12)
    np.testing.assert_allclose(table[:, 2], by_period.mean(axis=0), rtol=1e-12)
    np.testing.assert_allclose(table[:, 4], by_period.std(axis=0, ddof=1) / np.sqrt(30),
                               rtol=1e-12)
    assert "30 periods" in out


def test_auto_chooses_order_and_delay_on_data_the_fit_did_not_use_and_prints_the_table(
        tmp_path, capsys):
    """Finding 2: no order or delay selection (a sweep by hand found them)."""
    machine_log(tmp_path / "log.csv", 40, seed=1)
    status, out, err = run(capsys, "fit", "--csv", tmp_path / "log.csv", "--period", PERIOD,
                           "--order", "auto", "--delay", "auto", "--out", tmp_path / "m.json")
    assert status == 0, err
    model = model_files.load_model(tmp_path / "m.json")
    assert (model.na, model.nb, model.delay) == (3, 3, 2)
    assert "cross-validation" in out and "chosen" in out
    table = [line for line in out.splitlines() if line.strip().startswith(("1 ", "2 ", "3 "))]
    assert len(table) >= 9                      # orders 1-3 at least, every delay, one a row


def test_nb_auto_chooses_the_degree_of_b_with_the_order_and_the_delay(tmp_path, capsys):
    """The degree m of B is an open choice (issue 41, chapter 7): ``--nb auto`` tries every
    m from 0 to each candidate's order; a machine whose B has degree 1 gets m = 1, where the
    default (m = n) cannot give it."""
    true = ident.random_periodic_arx(period=PERIOD, na=2, nb=1, delay=2, seed=4)
    rng = np.random.default_rng(3)
    u = rng.uniform(-1, 1, 40 * PERIOD)
    y = true.simulate(u, noise=1e-4 * rng.standard_normal(u.size))
    rows = ["input,output"] + [f"{a!r},{b!r}" for a, b in zip(u.tolist(), y.tolist())]
    (tmp_path / "log.csv").write_text("\n".join(rows) + "\n")
    fitted = {}
    for nb in ("auto", None):
        status, out, err = run(capsys, "fit", "--csv", tmp_path / "log.csv", "--period", PERIOD,
                               "--order", "auto", "--delay", "auto", "--max-order", 3,
                               "--max-delay", 3, *(["--nb", nb] if nb else []),
                               "--out", tmp_path / f"{nb}.json")
        assert status == 0, err
        model = model_files.load_model(tmp_path / f"{nb}.json")
        fitted[nb] = (model.na, model.nb, model.delay)
        rows = [line.split() for line in out.splitlines() if line.strip()[:1].isdigit()]
        tried = {(int(r[0]), int(r[1])) for r in rows if len(r) > 3}
        if nb == "auto":
            assert tried == {(n, m) for n in (1, 2, 3) for m in range(n + 1)}
        else:
            assert tried == {(n, n) for n in (1, 2, 3)}
    assert fitted["auto"] == (2, 1, 2)
    assert fitted[None][0] == fitted[None][1]
    status, _, err = run(capsys, "fit", "--csv", tmp_path / "log.csv", "--period", PERIOD,
                         "--order", 2, "--delay", 2, "--nb", "two", "--out", tmp_path / "x.json")
    assert status == 2 and "--nb" in err


def test_validate_gives_one_step_and_free_run_fit_on_a_second_log(tmp_path, capsys):
    """Finding 2: no prediction error or fit % on a second log."""
    machine_log(tmp_path / "a.csv", 40, seed=1)
    u2, y2 = machine_log(tmp_path / "b.csv", 20, seed=2)
    status, _, err = run(capsys, "fit", "--csv", tmp_path / "a.csv", "--period", PERIOD,
                         "--order", 3, "--delay", 2, "--out", tmp_path / "m.json")
    assert status == 0, err
    status, out, err = run(capsys, "validate", tmp_path / "m.json", "--csv", tmp_path / "b.csv",
                           "--json", "--per-point", tmp_path / "points.csv")
    assert status == 0, err
    result = json.loads(out.strip().splitlines()[-1])
    assert {"free_run_fit_pct", "one_step_rms", "one_step_fit_pct", "free_run_rms"} <= set(result)
    assert len(out.strip().splitlines()[-1]) < 2000          # issue 35: not every point's figures
    assert result["per_point_range"]["free_run_fit_pct"]["lowest"] <= result["free_run_fit_pct"]
    assert len((tmp_path / "points.csv").read_text().splitlines()) == PERIOD + 1
    assert 90 < result["free_run_fit_pct"] <= 100
    assert result["one_step_fit_pct"] >= result["free_run_fit_pct"] - 1e-9
    # a structure below the truth fits worse on the second log
    run(capsys, "fit", "--csv", tmp_path / "a.csv", "--period", PERIOD, "--order", 1,
        "--delay", 2, "--out", tmp_path / "low.json")
    _, out, _ = run(capsys, "validate", tmp_path / "low.json", "--csv", tmp_path / "b.csv",
                    "--json")
    assert json.loads(out.strip().splitlines()[-1])["free_run_fit_pct"] < result[
        "free_run_fit_pct"] - 5


def test_check_names_each_radius_and_says_undecided_within_its_margin(tmp_path, capsys):
    """Finding 3: the learning's trial-map radius printed 1.000000 and was decided by rounding,
    under the name "lifted spectral radius (eq. 16)"; no second model, band or margin."""
    machine_log(tmp_path / "a.csv", 40, seed=1)
    machine_log(tmp_path / "b.csv", 40, seed=2)
    for log, name in (("a.csv", "m.json"), ("b.csv", "p.json")):
        status, _, err = run(capsys, "fit", "--csv", tmp_path / log, "--period", PERIOD,
                             "--order", 3, "--delay", 2, "--out", tmp_path / name)
        assert status == 0, err
    status, out, _ = run(capsys, "check", tmp_path / "m.json", "--json")
    result = json.loads(out.strip().splitlines()[-1])
    learning = [r for r in result["radii"] if r["law"] == "learning"]
    assert learning and all(r["verdict"] == "undecided" for r in learning)   # no band: 1 - tiny
    assert all("trial" in r["name"] and "eq. 16" not in r["name"] for r in learning)
    # issue 35: the learning's radius without a band decides nothing, and no longer fails a
    # check whose every repetitive radius is stable (a trap in a CI gate)
    assert status == 0 and "decides nothing and is left out of the verdict" in out
    status, out, err = run(capsys, "check", tmp_path / "m.json", "--plant", tmp_path / "p.json",
                           "--band", 4, "--margin", 0.01, "--json")
    result = json.loads(out.strip().splitlines()[-1])
    assert {r["on"] for r in result["radii"]} == {"m.json", "p.json"}
    assert all(r["verdict"] == "stable" for r in result["radii"]), out
    assert status == 0, err
    repetitive = [r for r in result["radii"] if r["law"] == "repetitive"]
    assert all("lifted" in r["name"] and "eq. 16" in r["name"] for r in repetitive)


@pytest.mark.parametrize("radius, verdict", [(1 - 1e-7, "undecided"), (1 + 1e-6, "undecided"),
                                             (0.97, "stable"), (1.03, "unstable"),
                                             (0.98, "undecided")])
def test_the_verdict_at_the_margin(radius, verdict):
    from ehlib.core import stability

    assert stability.verdict(radius, margin=0.02) == verdict


def test_the_chapters_raw_logs_are_what_their_script_writes():
    from ehlib.files import logs
    from ehlib.report import known_answers
    from ehlib.files.csv_tables import DATA_DIR

    N = known_answers.MACHINE["period"]
    for name, seed in known_answers.RAW_LOGS.items():
        u, y = known_answers.raw_log(seed)
        u_log, y_log = logs.read_log(DATA_DIR / f"example_machine_{name}", N)
        assert np.array_equal(u, u_log) and np.array_equal(y, y_log), name
    assert np.array_equal(logs.read_reference(DATA_DIR / "example_machine_lift.csv", N),
                          known_answers.lift())


def test_the_command_line_gives_the_chapters_model(tmp_path, capsys):
    """Chapter 11 runs nominal and fit --order auto --delay auto on its first raw log; the same
    commands here give the model whose structure and coefficient error the chapter glues."""
    from ehlib.report import known_answers
    from ehlib.files.csv_tables import DATA_DIR
    from tests.claims import glued_values

    log, N = DATA_DIR / "example_machine_run1.csv", known_answers.MACHINE["period"]
    run(capsys, "nominal", "--csv", log, "--period", N, "--out", tmp_path / "nominal.csv")
    status, _, err = run(capsys, "fit", "--csv", log, "--period", N, "--order", "auto",
                         "--delay", "auto", "--max-order", 4, "--max-delay", 3, "--nominal",
                         tmp_path / "nominal.csv", "--dt", 0.001, "--units", "m,m", "--out",
                         tmp_path / "model.json")
    assert status == 0, err
    model = model_files.load_model(tmp_path / "model.json")
    chapter = glued_values("11-your-own-periodic-system")
    assert (model.na, model.delay) == (chapter["ex_order"], chapter["ex_delay"])
    true = known_answers.varying_stiffness_model(N)
    error = known_answers.coefficient_error(model, known_answers.with_orders(true, model.na, model.nb))
    assert f"{error:.3f}" == f"{chapter['ex_error']:.3f}"
