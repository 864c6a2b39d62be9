"""The paper's design diagnosed: the rig's exact linearisation (what only a simulator has), its
per-point ARX form, eq. (15) at order 18 checked on it two independent ways, and the honest names
of the paper's design under both readings of its scheduling."""
import numpy as np
import pytest

from ehlib.cli import main
from ehlib.core import ident, lifted, repetitive
from ehlib.core.validation import fit_percent, validate
from ehlib.experiments import designs
from ehlib.experiments.baseline import run_baseline
from ehlib.experiments.exact import exact_model
from ehlib.files import model_files
from ehlib.report.known_answers import geometric_rate
from ehlib.rig.linearisation import deterministic, linearise
from ehlib.rig.simulator import Rig

N = 200


@pytest.fixture(scope="module")
def nominal():
    return run_baseline(seed=0).case(11.4).in_nom


@pytest.fixture(scope="module")
def exact(nominal):
    return exact_model(nominal)


def _deviation_run(in_nom, x_nom, du):
    rig = Rig(seed=0, params=deterministic())
    rig.reset()
    rig.advance(np.tile(in_nom, 40))
    periods = du.size // in_nom.size
    return rig.advance(np.tile(in_nom, periods) + du) - np.tile(x_nom, periods)


def test_the_linearisation_is_the_rigs_own_small_signal_response(nominal, exact):
    """The odd part of the deterministic rig's response to +-0.1 µm (second-order terms cancel)
    is the linearised loop's to a ten-thousandth: the Jacobians of the RK4 steps are exact."""
    _, loop = exact
    assert loop.periodicity < 1e-9 and loop.monodromy_radius() < 1
    assert loop.A.shape == (N, 18, 18)                   # 8 physical, 10 inner-controller states
    du = ident.held_uniform(10 * N, 1e-7, hold=7, seed=3)
    odd = (_deviation_run(nominal, loop.x_nom, du) - _deviation_run(nominal, loop.x_nom, -du)) / 2
    assert fit_percent(odd, ident.simulate_state_space(loop.A, loop.B, loop.C, du)) > 99.9


def test_the_exact_arx_form_runs_free_on_a_noise_free_log_of_small_perturbations(nominal, exact):
    model, loop = exact
    assert (model.na, model.nb, model.delay) == (18, 18, 2)
    du = ident.held_uniform(40 * N, 1e-7, hold=7, seed=4)
    result = validate(model, du, _deviation_run(nominal, loop.x_nom, du), N)
    assert result.free_run_fit_pct >= 98.0


def test_the_command_line_writes_the_exact_model_that_validate_and_check_accept(tmp_path,
                                                                                nominal):
    path = tmp_path / "nominal.csv"
    path.write_text("point,input,output\n" + "\n".join(f"{j},{v!r},0.0" for j, v in
                                                        enumerate(nominal.tolist())) + "\n")
    out = tmp_path / "exact.json"
    assert main(["linearise", "--nominal", str(path), "--out", str(out)]) == 0
    model = model_files.load_model(out)
    assert model.period == N and model.na == 18 and model.delay == 2
    assert "only a simulator" in model_files.fitted_on(out)["linearisation"]
    log = tmp_path / "log.csv"
    du = ident.held_uniform(20 * N, 1e-7, hold=7, seed=5)
    kept = model_files.load_nominal(out)
    y = _deviation_run(nominal, kept.output, du)
    u_abs, y_abs = np.tile(kept.input, 20) + du, np.tile(kept.output, 20) + y
    log.write_text("input,output\n" + "\n".join(f"{a!r},{b!r}" for a, b in zip(u_abs.tolist(),
                                                                            y_abs.tolist())) + "\n")
    assert main(["validate", str(out), "--csv", str(log)]) == 0     # about the nominal it keeps
    assert main(["linearise", "--nominal", str(tmp_path / "missing.csv"), "--out",
                 str(out)]) == 2


def simulated_radius(changes, rank=12):
    """The largest eigenvalue modulus of the period-to-period map that a simulated sequence of
    error changes (one row a period) follows, fitted on the snapshots themselves (dynamic mode
    decomposition): a second computation of eq. (16) from the loop's simulated error alone."""
    X, Y = changes[:-1].T, changes[1:].T
    u, s, vt = np.linalg.svd(X, full_matrices=False)
    u, s, vt = u[:, :rank], s[:rank], vt[:rank]
    reduced = u.T @ Y @ vt.T / s
    return float(np.max(np.abs(np.linalg.eigvals(reduced))))


@pytest.mark.parametrize("scheduling", ["output", "input"])
def test_eq_15_at_order_18_on_the_exact_model_is_stable_by_both_computations(exact, scheduling):
    """The lifted matrix of eq. (16) and the growth of the error of the loop simulated over many
    periods give the same radius, below 1: a failure of the paper's design on the rig is not a
    defect of our eq. (15)."""
    model, _ = exact
    controller = repetitive.RepetitiveController(model, scheduling=scheduling)
    radius = lifted.lifted_stability(controller).spectral_radius
    assert radius < 1
    cycles = 600
    r_delta = 1e-5 * np.random.default_rng(0).standard_normal(N)
    run = repetitive.run_repetitive(repetitive.model_plant(model, cycles * N), controller,
                                    r_delta, cycles)
    changes = np.diff(run.error, axis=0)[200:]
    assert simulated_radius(changes) == pytest.approx(radius, abs=1e-5)   # 5% of 1 - radius
    assert geometric_rate(np.linalg.norm(changes, axis=1), 0, changes.shape[0]) < 1


def test_eq_15_at_order_18_on_a_known_periodic_plant_is_stable_by_both_computations():
    plant = ident.random_periodic_arx(40, 18, 18, delay=2, variation=0.3, seed=2)
    controller = repetitive.RepetitiveController(plant)
    radius = lifted.lifted_stability(controller).spectral_radius
    cycles = 200
    run = repetitive.run_repetitive(repetitive.model_plant(plant, cycles * 40), controller,
                                    np.sin(np.arange(40)), cycles)
    change = np.linalg.norm(np.diff(run.error, axis=0), axis=1)
    assert radius < 1
    assert geometric_rate(change, 40, 120) == pytest.approx(radius, rel=1e-3)


def test_the_paper_is_two_designs_one_a_reading_and_the_modified_method_says_so():
    assert "paper" not in designs.DESIGNS and "paper-selected" not in designs.DESIGNS
    out, inp = designs.design("paper-output"), designs.design("paper-input")
    for d in (out, inp):
        assert (d.order, d.window, d.m_cycle, d.scalings) == (18, 0, 100, (0.25, 0.5, 0.75, 1.0))
        assert d.excitations == (300e-6, 100e-6) and not d.candidates
    assert (out.scheduling, inp.scheduling) == ("output", "input")
    modified = designs.design("modified-structure")
    assert modified.candidates and "modified" in modified.summary
    assert all(change in modified.summary for change in designs.MODIFIED)
    for sch in ("output", "input"):
        for model in ("lti", "averaged"):
            assert designs.design(f"paper-{sch}-{model}").scheduling == sch


def test_noise_free_identification_and_the_exact_model_are_settings_of_a_design():
    d = designs.design("paper-output")
    assert d.identification == "rig"
    from dataclasses import replace

    assert replace(d, identification="noise-free").identification == "noise-free"
    assert replace(d, model="exact").model.name == "exact"
    with pytest.raises(ValueError, match="^identification:"):
        replace(d, identification="quiet")


def test_the_linearisation_refuses_what_it_cannot_linearise():
    with pytest.raises(ValueError, match="^in_nom:"):
        linearise(np.array([0.0, np.nan]))
    with pytest.raises(ValueError, match="^periods:"):
        linearise(np.zeros(N), periods=1)
    with pytest.raises(ValueError, match="^noise:"):
        ident.identify_state_space(np.zeros((2, 1, 1)), np.ones((2, 1)), np.ones(1), 1, 0, 1,
                                   noise=-1.0)
