"""Every figure ehlib.report.plots draws is legible in the book at 1280 px: a PNG at most
plots.PNG_WIDTH_IN wide, no text below plots.MIN_FONT_PT, no axes running into each other, no
legend over the data (plots.legibility_problems). Each plotting function is drawn here from small
inputs of the shapes the chapters give it (the studies' own CSVs where they are read), and the
check itself is shown finding each kind of problem."""
import types

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

from ehlib.experiments import designs  # noqa: E402
from ehlib.report import ledger, known_answers, open_choices, plots, summaries
from ehlib.studies import kinds
from ehlib.core.ident import PeriodicARXModel  # noqa: E402
from ehlib.files.csv_tables import DATA_DIR  # noqa: E402

N = 200
J = np.arange(N)
WAVE = 1e-4 * np.sin(2 * np.pi * 3 * J / N) * np.exp(-((J - 90) / 40.0) ** 2)


def _signal(scale=1.0, shift=0):
    return scale * np.roll(WAVE, shift)


def _run():
    """What iteration_result reads of a scaling's run (metres)."""
    cycles = 12
    loop = types.SimpleNamespace(n_cycles=cycles, output=np.tile(_signal(0.9), (cycles, 1)),
                                 input=np.tile(_signal(3.0), (cycles, 1)),
                                 repetitive=np.tile(_signal(0.5, 5), (cycles, 1)))
    return types.SimpleNamespace(r_delta=_signal(), simulated_output=_signal(1.1, 3),
                                 feedforward=_signal(2.5), loop=loop)


def _iteration(index=1, method="repetitive"):
    """An iteration as result_title, scaling_rms, learning_result and learning_curve read it."""
    from ehlib.core.evaluation import Evaluation
    from ehlib.experiments.methods import METHODS

    error = np.vstack([_signal(1.0, k) for k in range(3)])
    check = Evaluation(error=error, input=np.zeros(N), output=-error.mean(axis=0))
    runs = [types.SimpleNamespace(scaling=s, perturbed_metrics={"rms": 1e-5 * (1 + s)},
                                  simulated_metrics={"rms": 8e-6 * s},
                                  full_metrics={"rms": 4e-5 * (1 - s / 2)})
            for s in (0.25, 0.5, 0.75, 1.0)]
    trials = 30
    rms = 5e-5 * np.exp(-np.arange(trials) / 8) + 1e-5
    learning = types.SimpleNamespace(n_trials=trials, trial_rms=lambda: rms,
                                     running_median=lambda window: rms * 1.02,
                                     best_trial=lambda window: trials - 3)
    data = types.SimpleNamespace(in_nom=np.zeros(N), x_nom=np.zeros(N))
    return types.SimpleNamespace(
        index=index, runs=runs, nominal_check=check, reference=_signal(), data=data,
        design=types.SimpleNamespace(method=METHODS[method]), structure=(18, 0, "output"),
        scaling=0.25,
        decision=types.SimpleNamespace(verdict="not accepted"), learning=learning,
        simulated_trial_rms=lambda: rms * 0.8, candidate_input=_signal(3.0),
        law=types.SimpleNamespace(G=np.eye(N) * 0.3),
        candidate=types.SimpleNamespace(output=_signal(0.2), metrics={"rms": 3.5e-5}))


def _reproduction(accepted=(True, True, False)):
    """What full_reference_errors_by_design and error_by_iteration read of a reproduction."""
    table = pd.DataFrame({"accepted": accepted,
                          "verdict": ["", "accepted", "not accepted"][:len(accepted)],
                          "max_error_um": [160.0, 60.0, 58.0][:len(accepted)],
                          "rms_error_um": [58.0, 25.0, 24.0][:len(accepted)]})
    errors = [_signal(1.5 / (k + 1), 2 * k) for k in range(len(accepted))]
    its = [types.SimpleNamespace(index=k, reference=np.zeros(N),
                                 candidate=types.SimpleNamespace(output=_signal(1.2 / k, k)))
           for k in range(1, len(accepted))]
    return types.SimpleNamespace(table1=lambda: table, full_errors=lambda: errors,
                                 iterations=its)


def _periodic_model(na=3, nb=5, seed=0):
    rng = np.random.default_rng(seed)
    A = np.hstack([np.ones((N, 1)), -0.5 + 0.1 * rng.standard_normal((N, na))])
    B = 1e-3 * (1 + 0.3 * rng.standard_normal((N, nb + 1)))
    return PeriodicARXModel(A=A, B=B, delay=1)


def _prediction_stats(labels):
    columns = pd.MultiIndex.from_product([labels, ["mean", "std", "rms"]])
    values = np.column_stack([f(_signal(k + 1)) for k in range(len(labels))
                              for f in (np.asarray, np.abs, lambda x: np.abs(x) * 1.2)])
    return pd.DataFrame(values * 1e-2, index=J, columns=columns)


def _structure_table():
    rows = [{"order": o, "window": w, "scheduling": s, "criterion_um": 20.0 + o * (1 + w) + k,
             "held_out_prediction_um": 2.4 / np.sqrt(o) + 0.01 * w, "chosen": False}
            for k, (w, s) in enumerate([(0, "output"), (0, "input"), (3, "output"), (3, "input")])
            for o in (2, 4, 8, 12, 18)]
    rows[0]["chosen"] = True
    return pd.DataFrame(rows)


def _drawings():
    """Name -> a function drawing one figure the way a chapter does."""
    import control

    true = known_answers.varying_stiffness_model(period=50)
    fitted = PeriodicARXModel(A=true.A * 1.01, B=true.B * 0.98, delay=true.delay)
    se = (np.full((50, true.na), 0.01), np.full((50, true.nb + 1), 0.002))
    grid = pd.DataFrame([{"cycles": c, "noise_um": n, "error": n * 1e-2 / np.sqrt(c)}
                         for n in (1, 5, 20) for c in (10, 30, 100, 300)])
    bands = pd.read_csv(DATA_DIR / "band_study.csv", keep_default_na=False, na_values=[""])
    cells = summaries.map_summary(pd.read_csv(DATA_DIR / "order_map.csv"))
    case = types.SimpleNamespace(reference=_signal() * 100, in_nom=_signal(105, 2),
                                 nominal_error=_signal(1.5))
    reps = {"the paper's design (order 18)": _reproduction((True, False, False)),
            "the paper's method, structure chosen from data": _reproduction(),
            "the headline design": _reproduction((True, True, True))}
    its = [_iteration(1), _iteration(2)]
    return {
        "block_diagram": lambda: plots.block_diagram(),
        "bode": lambda: plots.bode(
            [control.tf([1e3], [1, 30, 1e3]), control.tf([2], [1, 2]), control.tf([5], [1, 5])],
            ["$P_o'(s)$ (normalised, V/V)", "$H_\\infty$ controller (V/m)", "$P_o$ (m/m)"]),
        "nominal_response": lambda: plots.nominal_response(case),
        "iteration_illustration": lambda: plots.iteration_illustration(),
        "learning_gain_plot": lambda: plots.learning_gain_plot(np.array([0.02, 0.05, 0.03])),
        "prediction_errors": lambda: plots.prediction_errors(
            _prediction_stats(["new periodic model", "previous model"]),
            labels=("new periodic model", "previous model")),
        "periodic_coefficients": lambda: plots.periodic_coefficients(_periodic_model()),
        "iteration_result": lambda: plots.iteration_result(
            _run(), title=plots.result_title(_iteration())),
        "full_reference_errors": lambda: plots.full_reference_errors(
            [_signal(1.5), _signal(0.7, 3), _signal(0.4, 5)],
            ["nominal", "after iteration 1", "after iteration 2"]),
        "structure_choice": lambda: plots.structure_choice(_structure_table()),
        "order_map": lambda: plots.order_map(cells),
        "full_reference_errors_by_design": lambda: plots.full_reference_errors_by_design(reps),
        "scaling_rms": lambda: plots.scaling_rms(its, floor=1.2e-5),
        "error_by_iteration": lambda: plots.error_by_iteration(
            {"headline design": _reproduction((True, True, True))}, floor=1.2e-5),
        "learning_result": lambda: plots.learning_result(
            _iteration(method="learning"), title=plots.result_title(_iteration(2, "learning"))),
        "learning_curve": lambda: plots.learning_curve(its),
        "coefficients_against_truth": lambda: plots.coefficients_against_truth(true, fitted, se),
        "identification_error_grid": lambda: plots.identification_error_grid(grid),
        "convergence_against_prediction": lambda: plots.convergence_against_prediction(
            1e-3 * 0.3 ** np.arange(11), 0.3, 1e-4 * 0.8 ** np.arange(30),
            1e-4 * 0.8 ** np.arange(30)),
        "closed_loop_errors": lambda: plots.closed_loop_errors(
            {"nominal": 7e-4 * np.ones(10), "Python runtime": 6e-6 * np.ones(10) + 1e-7,
             "compiled C": 6e-6 * np.ones(10)}),
        "learning_trials": lambda: plots.learning_trials(
            7e-6 * 0.95 ** np.arange(8), {"above the band": 4.8e-6, "noise": 2.5e-6}),
        "relinearisation": lambda: plots.relinearisation(_prediction_stats(
            ["previous model", "previous structure, new nominal", "new model"])),
        "chamber_pressures": lambda: plots.chamber_pressures(
            _signal() * 100, np.column_stack([np.zeros(N)] * 4 + [
                1e7 + 1e6 * np.sin(2 * np.pi * J / N), 1e7 - 1e6 * np.sin(2 * np.pi * J / N),
                np.zeros(N), _signal() * 100]),
            {"supply_pressure": 1.86e7, "cavitation_pressure": 0.0}),
        "band_tradeoff": lambda: plots.band_tradeoff(
            summaries.band_summary(bands[bands.set == "choice"]),
            chosen=kinds.band_label(designs.LEARNING_BAND)),
        "claims_matrix": lambda: plots.claims_matrix(
            ledger.load(), {"paper-output": "paper, output", "paper-input": "paper, input",
                            "modified-structure": "modified", "learning": "headline",
                            "baseline": "baseline"}),
        "diagnosis_ladder": lambda: plots.diagnosis_ladder(_ladder()),
        "scaling_over_seeds": lambda: plots.scaling_over_seeds(
            summaries.read("seed_study"), "paper-input"),
        "choices_heatmap": lambda: plots.choices_heatmap(_choices()),
        "decides_scatter": lambda: plots.decides_scatter(_choices()),
    }


def _choices():
    """The open-choices study's summary, as chapter 7's second page draws it."""
    return open_choices.open_choices_summary(summaries.read("open_choices"))


def _ladder():
    """A diagnosis summary of the shape :func:`ehlib.report.summaries.diagnosis_summary` gives."""
    rows = []
    for rig in ("as-built", "paper-matched"):
        for k, rung in enumerate(("exact", "noise-free-400", "noise-free-100", "as-written")):
            for scheduling in ("output", "input"):
                m1, m2 = 0.5 + 0.2 * k, 0.3 + 0.25 * k
                rows.append({"rung": rung, "scheduling": scheduling, "rig": rig,
                             "it1_ratio_median": m1, "it1_ci_low": m1 - 0.05,
                             "it1_ci_high": m1 + 0.05 if k < 3 else np.inf,
                             "it2_ratio_median": m2, "it2_ci_low": m2 - 0.1,
                             "it2_ci_high": m2 + 0.1})
    return pd.DataFrame(rows)


DRAWINGS = _drawings()


def test_every_public_figure_function_is_drawn_here():
    """A new plotting function joins the drawings above (helpers, result_title, robust_range,
    control_ss and reproduction_figures, which draws through the others, draw no figure)."""
    import inspect

    helpers = {"style", "drawn_text_sizes", "png_bytes", "png_facts", "legibility_problems",
               "result_title", "robust_range", "control_ss", "reproduction_figures",
               "figure", "wrap", "legend_above", "legend_right", "legend_below", "legend_top",
               "set_title"}
    public = {name for name, f in inspect.getmembers(plots, inspect.isfunction)
              if f.__module__.startswith(plots.__name__ + ".") and not name.startswith("_")}
    assert public - helpers == set(DRAWINGS)


@pytest.mark.parametrize("name", sorted(DRAWINGS))
def test_the_figure_is_legible_in_the_book(name):
    plots.style()
    plt.close("all")
    drawn = DRAWINGS[name]()
    fig = np.ravel(drawn)[0].figure
    try:
        assert plots.legibility_problems(fig) == [], name
    finally:
        plt.close(fig)


def test_a_legible_figure_makes_a_png_within_the_width_and_with_its_text_recorded():
    plots.style()
    fig = np.ravel(DRAWINGS["scaling_rms"]())[0].figure
    facts = plots.png_facts(plots.png_bytes(fig))
    plt.close(fig)
    assert facts["width"] <= plots.PNG_WIDTH_IN * plots.DPI and facts["dpi"] == plots.DPI
    assert facts["smallest_text_pt"] == plots.MIN_FONT_PT


def test_the_legibility_check_finds_each_kind_of_problem():
    """A figure with one of each: 10 in wide, 6 pt text, two axes placed over each other and a
    legend over its line."""
    plots.style()
    fig = plt.figure(figsize=(10, 3))
    left = fig.add_axes([0.1, 0.15, 0.5, 0.75])
    right = fig.add_axes([0.45, 0.15, 0.5, 0.75])
    left.plot([0, 1], [0, 1], label="a line under its legend")
    left.legend(loc="center")
    right.set_ylabel("run into", fontsize=6)
    problems = plots.legibility_problems(fig)
    plt.close(fig)
    assert any(p.endswith("in wide as a PNG (at most 7)") for p in problems), problems
    assert "text at 6 pt (at least 9)" in problems
    assert "the axes “number 1” and “run into” run into each other" in problems
    assert "the legend of the axes “number 1” covers its data" in problems
