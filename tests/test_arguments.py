"""The public API checks its arguments (issue 27, finding 6): integers where integers are meant
(numpy integers accepted), ranges and types, with an error whose message starts with the argument
it names. First the issue's cases, each of which passed silently or failed elsewhere; then one
wrong argument for every public function of the modules an engineer uses on their own machine,
and a test that no public function of those modules is left without one."""
import numpy as np
import pytest

from ehlib.core import ident, learning, lifted, repetitive as rc
from ehlib.files import model_files

LTI = ident.ARXModel(A=np.array([1.0, -0.5]), B=np.array([0.5, 0.2]), delay=1)
MODEL = ident.PeriodicARXModel.from_lti(LTI, 20)


def names(call, argument):
    with pytest.raises(ValueError) as info:
        call()
    assert str(info.value).startswith(argument + ":"), str(info.value)
    return str(info.value)


def test_a_negative_q_order_is_refused_not_a_controller_without_its_filter():
    """q_order=-1 removed the Q filter and the loop was reported stable at radius 0.99999999."""
    names(lambda: rc.RepetitiveController(MODEL, q_order=-1), "q_order")
    names(lambda: rc.q_filter_taps(-1), "order")


def test_a_fractional_q_order_is_refused():
    names(lambda: rc.RepetitiveController(MODEL, q_order=2.5), "q_order")
    assert rc.RepetitiveController(MODEL, q_order=np.int64(2)).q.size == 5   # numpy integer


def test_an_advance_that_returns_nothing_is_refused_not_a_result_full_of_nan():
    controller = rc.RepetitiveController(MODEL)
    message = names(lambda: rc.run_repetitive(lambda k0, u: None, controller, np.zeros(20), 2),
                    "advance")
    assert "None" in message
    names(lambda: rc.run_repetitive(lambda k0, u: np.zeros(u.size + 1), controller,
                                    np.zeros(20), 2), "advance")


def test_a_model_given_for_a_controller_is_named():
    """lifted_stability(model) raised an AttributeError."""
    message = names(lambda: lifted.lifted_stability(MODEL), "controller")
    assert "RepetitiveController" in message
    names(lambda: lifted.monodromy(rc.RepetitiveController(MODEL), plant="plant"), "plant")


def test_a_model_given_for_an_operator_is_named():
    """NormOptimalILC(model) raised a TypeError from float()."""
    message = names(lambda: learning.NormOptimalILC(MODEL), "G")
    assert "lifted_operator" in message
    names(lambda: learning.OnlineLearning(MODEL, gain=0.5), "K")


# --- one wrong argument for every public function of the modules used on your own machine ---

import importlib  # noqa: E402
import inspect  # noqa: E402

import ehlib.core  # noqa: E402
import ehlib.deploy  # noqa: E402
import ehlib.files  # noqa: E402
from ehlib.cli import commands  # noqa: E402
from ehlib.core import (angle_domain, checks, evaluation, fixed_point, harmonics,  # noqa: E402
                        instrumental, nominal, robustness, stability, structure_by_prediction,
                        validation)
from ehlib.deploy import export, runtime  # noqa: E402
from ehlib.files import (controller_files, csv_tables, family_files, logs,  # noqa: E402
                         nominal_files)

#: The modules used on your own machine, as their layers' __init__ files list them: the whole
#: core, files and deploy layers, and the command line's functions.
MODULES = ([f"{layer.__name__}.{m}" for layer in (ehlib.core, ehlib.files, ehlib.deploy)
            for m in layer.__all__] + ["ehlib.cli.commands"])
#: Public classes that are results or errors (built by the functions, not called with input).
RECORDS = {"PoorExcitationWarning", "LoopResult", "LiftedStability", "LearningResult",
           "Certificate", "LogError", "PeriodWarning", "ModelFileError", "StructureChoice",
           "Validation", "Radius", "ControllerFileError", "Fitted", "Designed", "Learnt",
           "Evaluation", "Decision", "Joined", "RobustRange", "OutlierWarning",
           "SaturationWarning", "FixedPoint", "FitWarning", "FeedbackWarning",
           "nan_metrics"}       # nan_metrics takes no argument
Z = np.zeros(40)
CTRL = rc.RepetitiveController(MODEL)
G = learning.lifted_operator(MODEL)
LAW = learning.NormOptimalILC(G)
STORED = controller_files.StoredController("learning", Z[:4] + 1, Z[:4], Z[:4], Z[:4],
                                          np.zeros((4, 0)), L=0, q_order=0)


@pytest.fixture
def files(tmp_path):
    u = np.random.default_rng(0).standard_normal(200)
    y = ident.random_periodic_arx(20, 1, 1, seed=0).simulate(u)
    log = tmp_path / "log.csv"
    log.write_text("input,output\n" + "\n".join(f"{a!r},{b!r}" for a, b in zip(u.tolist(),
                                                                            y.tolist())) + "\n")
    return {"log": log, "missing": tmp_path / "missing.json", "dir": tmp_path}


CASES = {
    "ident.held_uniform": (lambda f: ident.held_uniform(0, 1.0), "n"),
    "ident.estimate_delay": (lambda f: ident.estimate_delay(np.zeros((2, 2)), Z), "u"),
    "ident.regressors": (lambda f: ident.regressors(Z, Z, -1, 1, 1), "na"),
    "ident.ARXModel": (lambda f: ident.ARXModel(A=np.ones(1), B=np.ones(1), delay=-1), "delay"),
    "ident.fit_arx": (lambda f: ident.fit_arx(Z, Z, 1, 1, 2.5), "delay"),
    "ident.PeriodicARXModel": (lambda f: ident.PeriodicARXModel(A=np.ones((2, 1)),
                                                                B=np.ones((2, 1)), delay=1,
                                                                dt=-1.0), "dt"),
    "ident.predict_free_run": (lambda f: ident.predict_free_run(MODEL.A, MODEL.B, 1, Z, Z[:3]),
                               "noise"),
    "ident.fit_periodic_arx": (lambda f: ident.fit_periodic_arx(Z, Z, 2.5, 1, 1, 1), "period"),
    "ident.periodic_standard_errors": (lambda f: ident.periodic_standard_errors(
        ident.PeriodicARXModel(A=MODEL.A, B=MODEL.B, delay=1, window=1), Z, Z), "model"),
    "ident.prediction_error_stats": (lambda f: ident.prediction_error_stats(LTI, Z, Z, 3),
                                     "period"),
    "ident.random_periodic_arx": (lambda f: ident.random_periodic_arx(0, 1, 1), "period"),
    "repetitive.q_filter_taps": (lambda f: rc.q_filter_taps(1.5), "order"),
    "repetitive.zpetc": (lambda f: rc.zpetc([1.0], [1.0], -1), "delay"),
    "repetitive.learning_gain": (lambda f: rc.learning_gain([], [0.0]), "B"),
    "repetitive.point_learning_gains": (lambda f: rc.point_learning_gains(LTI), "model"),
    "repetitive.RepetitiveController": (lambda f: rc.RepetitiveController(MODEL, q_order=-1),
                                        "q_order"),
    "repetitive.run_repetitive": (lambda f: rc.run_repetitive(None, CTRL, Z[:20], 1), "advance"),
    "repetitive.model_plant": (lambda f: rc.model_plant(MODEL, 0), "n_samples"),
    "repetitive.rig_deviation_plant": (lambda f: rc.rig_deviation_plant(None, Z[:3], Z[:4]),
                                       "in_nom, x_nom"),
    "repetitive.feedforward": (lambda f: rc.feedforward(MODEL, Z[:20], max_cycles=0),
                               "max_cycles"),
    "repetitive.tracking_metrics": (lambda f: rc.tracking_metrics(Z), "error"),
    "repetitive.cycle_multiplier": (lambda f: rc.cycle_multiplier(LTI.B, 0), "N"),
    "repetitive.q_gain": (lambda f: rc.q_gain([0.0], q_order=-1), "q_order"),
    "lifted.monodromy": (lambda f: lifted.monodromy(MODEL), "controller"),
    "lifted.slowest_mode": (lambda f: lifted.slowest_mode(CTRL, points=0), "points"),
    "lifted.plant_radius": (lambda f: lifted.plant_radius(LTI), "plant"),
    "lifted.lifted_stability": (lambda f: lifted.lifted_stability(CTRL, n_dominant=0),
                                "n_dominant"),
    "lifted.require_stable": (lambda f: lifted.require_stable(MODEL), "controller"),
    "learning.lifted_operator": (lambda f: learning.lifted_operator("model"), "model"),
    "learning.harmonic_basis": (lambda f: learning.harmonic_basis(20, 10), "harmonics"),
    "learning.NormOptimalILC": (lambda f: learning.NormOptimalILC(G, mu=0), "mu"),
    "learning.OnlineLearning": (lambda f: learning.OnlineLearning(G, gain=2.0), "gain"),
    "learning.simulate_on_model": (lambda f: learning.simulate_on_model(LAW, Z[:3]), "r_delta"),
    "learning.step_schedule": (lambda f: learning.step_schedule(0.5, 0.1, 0), "trials"),
    "learning.run_learning": (lambda f: learning.run_learning(None, LAW, Z[:20], 1, hold=0),
                              "hold"),
    "learning.certificate": (lambda f: learning.certificate(LAW, G, Z[:20], [0.5],
                                                            noise_rms=-1.0), "noise_rms"),
    "csv_tables.read_table": (lambda f: csv_tables.read_table(f["log"], required="input"), "required"),
    "logs.repeat_share": (lambda f: logs.repeat_share(Z, 0), "period"),
    "logs.best_period": (lambda f: logs.best_period(Z, -3), "period"),
    "logs.read_log": (lambda f: logs.read_log(f["log"], 2.5), "period"),
    "logs.split_by_speed": (lambda f: logs.split_by_speed(f["log"], 4, []), "bands"),
    "commands.fit_bands": (lambda f: commands.fit_bands(f["log"], 0, [(1, 2)], f["dir"]), "period"),
    "logs.is_plug_in_log": (lambda f: logs.is_plug_in_log(3), "path"),
    "csv_tables.header_names": (lambda f: csv_tables.header_names(None), "path"),
    "logs.read_reference": (lambda f: logs.read_reference(f["log"], 0), "period"),
    "logs.write_log": (lambda f: logs.write_log(f["dir"] / "x.csv", Z, Z[:3]), "u, y"),
    "logs.read_input_table": (lambda f: logs.read_input_table(f["log"], True), "period"),
    "commands.fit_log": (lambda f: commands.fit_log(f["log"], 20, -1, 1), "order"),
    "commands.fit_data": (lambda f: commands.fit_data(Z, Z, 20, 1, 1.5), "delay"),
    "stability.check_model": (lambda f: stability.check_model(MODEL, margin=1.5), "margin"),
    "model_files.model_to_dict": (lambda f: model_files.model_to_dict("model"), "model"),
    "model_files.save_model": (lambda f: model_files.save_model(None, f["dir"] / "m.json"), "model"),
    "model_files.model_from_dict": (lambda f: model_files.model_from_dict([1, 2]), "data"),
    "model_files.load_model": (lambda f: model_files.load_model(f["missing"]), "path"),
    "model_files.load_nominal": (lambda f: model_files.load_nominal(f["missing"]), "path"),
    "model_files.fitted_on": (lambda f: model_files.fitted_on(f["missing"]), "path"),
    "nominal.Nominal": (lambda f: nominal.Nominal(Z[:3], Z[:3], Z[:3], Z[:3], periods=0),
                        "periods"),
    "nominal.periodic_mean": (lambda f: nominal.periodic_mean(Z, Z, 0), "period"),
    "nominal.noise_rms": (lambda f: nominal.noise_rms(Z), "nominal"),
    "nominal_files.write_nominal": (lambda f: nominal_files.write_nominal(None, f["dir"] / "n.csv"),
                              "nominal"),
    "nominal_files.read_nominal": (lambda f: nominal_files.read_nominal(f["log"], period=-1), "period"),
    "structure_by_prediction.rule": (lambda f: structure_by_prediction.rule(folds=1), "folds"),
    "structure_by_prediction.fit_without": (lambda f: structure_by_prediction.fit_without(Z, Z, 20, 1, 1, 1, Z), "held"),
    "structure_by_prediction.choose_by_prediction": (lambda f: structure_by_prediction.choose_by_prediction(Z, Z, 20, folds=1),
                                   "folds"),
    "structure_by_prediction.degrees_of_b": (lambda f: structure_by_prediction.degrees_of_b(2, "all"), "nb"),
    "validation.fit_percent": (lambda f: validation.fit_percent(Z[:3], Z[:4]), "y, y_hat"),
    "validation.lag": (lambda f: validation.lag("model"), "model"),
    "validation.sensor_noise_rms": (lambda f: validation.sensor_noise_rms("model", Z, Z), "model"),
    "validation.free_run": (lambda f: validation.free_run(LTI, Z, Z, -1), "start"),
    "validation.validate": (lambda f: validation.validate(G, Z, Z), "model"),
    "stability.verdict": (lambda f: stability.verdict(0.5, margin=1.0), "margin"),
    "stability.radius_text": (lambda f: stability.radius_text("one"), "radius"),
    "stability.repetitive_radius": (lambda f: stability.repetitive_radius(MODEL), "controller"),
    "stability.learning_radius": (lambda f: stability.learning_radius(G), "law"),
    "controller_files.StoredController": (lambda f: controller_files.StoredController(
        "pid", Z[:4], Z[:4], Z[:4], Z[:4], np.zeros((4, 0)), L=0, q_order=0), "law"),
    "controller_files.write_json": (lambda f: controller_files.write_json([1], f["dir"] / "x.json"),
                                    "data"),
    "controller_files.controller_to_dict": (lambda f: controller_files.controller_to_dict(CTRL),
                                           "ctrl"),
    "controller_files.save_controller": (lambda f: controller_files.save_controller(
        CTRL, f["dir"] / "c.json"), "ctrl"),
    "controller_files.checksum": (lambda f: controller_files.checksum([1]), "data"),
    "controller_files.sensor_faults_default": (
        lambda f: controller_files.sensor_faults_default(0), "period"),
    "controller_files.load_controller_file": (lambda f: controller_files.load_controller_file(
        f["missing"]), "path"),
    "fixed_point.quantised": (lambda f: fixed_point.quantised([np.nan]), "x"),
    "fixed_point.rowwise_dot": (lambda f: fixed_point.rowwise_dot(Z, Z), "a, b"),
    "fixed_point.matvec": (lambda f: fixed_point.matvec(G, Z), "A, x"),
    "runtime.Runtime": (lambda f: runtime.Runtime(CTRL), "ctrl"),
    "runtime.load_controller": (lambda f: runtime.load_controller(f["missing"]), "path"),
    "export.integer_table": (lambda f: export.integer_table([0.1 + 1e-12, 1.0]), "values"),
    "export.tables": (lambda f: export.tables(CTRL), "ctrl"),
    "export.export": (lambda f: export.export(STORED, "matlab", f["dir"]), "fmt"),
    "export.c_source": (lambda f: export.c_source(MODEL), "ctrl"),
    "export.CompiledController": (lambda f: export.CompiledController(f["missing"]), "library"),
    "export.compile_c": (lambda f: export.compile_c(f["dir"]), "folder"),
    "commands.nominal": (lambda f: commands.nominal(f["log"], 0, f["dir"] / "n.csv"), "period"),
    "commands.fit": (lambda f: commands.fit(f["log"], 20, "four", 1, f["dir"] / "m.json"),
                     "order"),
    "commands.validate": (lambda f: commands.validate(f["missing"], f["log"]), "path"),
    "commands.check": (lambda f: commands.check(f["missing"]), "path"),
    "commands.design": (lambda f: commands.design(f["missing"], f["log"], f["dir"] / "c.json",
                                                  law="pid"), "law"),
    "commands.export": (lambda f: commands.export(f["missing"], "c", f["dir"]), "path"),
    "commands.why_refused": (lambda f: commands.why_refused("c", None, 1.0, 4), "controller"),
    "commands.revert": (lambda f: commands.revert(f["dir"] / "x.csv", 0), "period"),
    "commands.learn": (lambda f: commands.learn(f["missing"], f["log"], f["log"],
                                                f["dir"] / "n.csv"), "path"),
    "checks.integer": (lambda f: checks.integer("order", "4"), "order"),
    "checks.number": (lambda f: checks.number("margin", 2.0, high=1), "margin"),
    "checks.instance": (lambda f: checks.instance("law", 3, str), "law"),
    "ident.not_a_model": (lambda f: ident.not_a_model("G", MODEL, "G"), "G"),
    "checks.callable_": (lambda f: checks.callable_("advance", 3), "advance"),
    "csv_tables.read_rows": (lambda f: csv_tables.read_rows(f["missing"]), "path"),
    "csv_tables.read_frame": (lambda f: csv_tables.read_frame(f["missing"]), "path"),
    "harmonics.harmonic_part": (lambda f: harmonics.harmonic_part(Z[:4], 3, 1), "low"),
    "harmonics.band_rms": (lambda f: harmonics.band_rms(Z[:1], 0, 0), "signal"),
    "harmonics.strongest": (lambda f: harmonics.strongest(Z[:20], 0), "top"),
    "harmonics.band_rms_hz": (lambda f: harmonics.band_rms_hz(Z, -1.0, [(0, 1)]), "sample_time"),
    "evaluation.batch_standard_error": (lambda f: evaluation.batch_standard_error(
        np.zeros((20, 4)), batch=0), "batch"),
    "evaluation.evaluate_input": (lambda f: evaluation.evaluate_input(None, Z[:3], Z[:4]),
                                  "in_xam, reference"),
    "evaluation.accept": (lambda f: evaluation.accept(None, "nominal"), "current"),
    # issue 35
    "angle_domain.turns": (lambda f: angle_domain.turns([1.0]), "angle"),
    "angle_domain.resample_to_points": (lambda f: angle_domain.resample_to_points(
        [0.0, 1.0], [0.0], [0.0], 0), "period"),
    "instrumental.fit_periodic_iv": (lambda f: instrumental.fit_periodic_iv(
        Z, Z, 20, 1, 1, 1, iterations=0), "iterations"),
    "instrumental.iv_solve": (lambda f: instrumental.iv_solve(
        np.zeros((4, 2)), np.zeros((4, 3)), np.zeros(4), np.ones(4, bool), 2), "phi, z"),
    "robustness.gain_scaled": (lambda f: robustness.gain_scaled(MODEL, -1.0), "scale"),
    "robustness.time_scaled": (lambda f: robustness.time_scaled(MODEL, 0.0), "scale"),
    "robustness.noise_gain": (lambda f: robustness.noise_gain(MODEL), "controller"),
    "robustness.repetitive_radius_on": (lambda f: robustness.repetitive_radius_on(MODEL),
                                        "controller"),
    "robustness.robust_range": (lambda f: robustness.robust_range(3, MODEL), "radius_on"),
    "robustness.scheduled_radii": (lambda f: robustness.scheduled_radii([CTRL], [1.0]),
                                   "controllers"),
    "logs.isolated_outliers": (lambda f: logs.isolated_outliers(Z, 20, threshold=-1.0),
                               "threshold"),
    "validation.feedback_share": (lambda f: validation.feedback_share(Z, Z, lags=0), "lags"),
    "logs.saturation": (lambda f: logs.saturation(np.zeros(0)), "u"),
    "logs.warn_saturation": (lambda f: logs.warn_saturation(f["log"], Z, (1.0, 0.0)), "bounds"),
    "logs.read_prediction": (lambda f: logs.read_prediction(f["log"], 0), "period"),
    "controller_files.controller_from_dict": (lambda f: controller_files.controller_from_dict(
        [1]), "data"),
    "family_files.ControllerFamily": (lambda f: family_files.ControllerFamily([1.0], [STORED]),
                                      "members"),
    "family_files.family_to_dict": (lambda f: family_files.family_to_dict("x"), "family"),
    "family_files.save_family": (lambda f: family_files.save_family(None, f["dir"] / "f.json"),
                                 "family"),
    "family_files.load_family": (lambda f: family_files.load_family(f["missing"]), "path"),
    "family_files.is_family": (lambda f: family_files.is_family(None), "path"),
    "family_files.member_weights": (lambda f: family_files.member_weights("x", 1.0), "family"),
    "family_files.schedule_of": (lambda f: family_files.schedule_of((1.0, 2.0), "spline", 1.5),
                                 "schedule"),
    "commands.decisive": (lambda f: commands.decisive("x"), "radii"),
    "commands.family": (lambda f: commands.family([], f["dir"] / "f.json"), "members"),
    "commands.plant_range": (lambda f: commands.plant_range(f["missing"]), "path"),
    # issue 33's functions, which had none
    "ident.simulate_state_space": (lambda f: ident.simulate_state_space(
        Z[:3], Z[:3], Z[:3], Z), "A, B, C"),
    "ident.identify_state_space": (lambda f: ident.identify_state_space(
        np.zeros((2, 1, 1)), np.zeros((2, 1)), np.ones(1), 1, 0, 1, amplitude=-1.0),
        "amplitude"),
    "ident.markov_delay": (lambda f: ident.markov_delay(Z[:3], Z[:3], Z[:3]), "A, B, C"),
    "ident.integer_cycles": (lambda f: ident.integer_cycles(1), "cycles"),
    # issues 38 and 39
    "ident.delay_runner_up": (lambda f: ident.delay_runner_up(Z, Z, -1), "delay"),
    "repetitive.hold_input": (lambda f: rc.hold_input(lambda k, u: u, Z[:3], Z[:4], 2),
                              "delta_in"),
    "lifted.repetitive_operators": (lambda f: lifted.repetitive_operators(MODEL), "controller"),
    "lifted.repetitive_fixed_point": (lambda f: lifted.repetitive_fixed_point(CTRL, Z[:3]),
                                      "r_delta"),
}


@pytest.mark.parametrize("qualname", sorted(CASES))
def test_a_wrong_argument_is_an_error_naming_it(qualname, files):
    call, argument = CASES[qualname]
    with pytest.raises(ValueError) as info:
        call(files)
    assert str(info.value).startswith(argument + ":"), str(info.value)


def test_every_public_function_has_its_wrong_argument():
    public = set()
    for name in MODULES:
        module = importlib.import_module(name)
        for attr, obj in vars(module).items():
            if attr.startswith("_") or attr in RECORDS:
                continue
            if (inspect.isfunction(obj) or inspect.isclass(obj)) and obj.__module__ == name:
                public.add(f"{name.split('.')[-1]}.{attr}")
    assert public - set(CASES) == set(), "public functions without a wrong-argument test"
    assert set(CASES) - public == set(), "cases for functions that are not public"


@pytest.mark.parametrize("command", sorted(__import__("ehlib.cli", fromlist=["COMMANDS"]).COMMANDS))
def test_every_command_prints_its_help(command, capsys):
    """``--help`` of every command prints and exits 0: argparse formats help with ``%``, so a
    help text naming ``scalings 5-100%`` once made ``study --help`` a traceback."""
    from ehlib.cli import main

    with pytest.raises(SystemExit) as stop:
        main([command, "--help"])
    assert stop.value.code == 0
    assert "usage:" in capsys.readouterr().out
