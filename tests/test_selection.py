"""The structure of the paper's design chosen from data (ehlib.experiments.structure_by_control, design modified-structure)."""
import dataclasses

import numpy as np
import pytest

from ehlib.core import fixed_point, ident, learning, repetitive
from ehlib.experiments import designs, structure_by_control

N = 40


def periodic(order, seed):
    return ident.random_periodic_arx(period=N, na=order, nb=order, delay=1, seed=seed)


def reference():
    j = np.arange(N)
    return 1e-4 * (np.sin(2 * np.pi * j / N) ** 3 + 0.3 * np.cos(4 * np.pi * j / N))


def test_ensemble_error_is_small_on_the_design_model_and_infinite_on_a_diverging_loop():
    model = periodic(2, 0)
    c = repetitive.RepetitiveController(model)
    ff, run = repetitive.feedforward(model, reference(), controller=c)
    assert run.converged
    unstable = dataclasses.replace(model, B=-model.B)          # the learning gain's sign flipped
    errors = structure_by_control.ensemble_error(c, ff, reference(), [model, unstable], cycles=200)
    assert errors[0] < 0.05 * np.sqrt(np.mean(reference() ** 2))
    assert errors[1] == np.inf


def test_the_structure_whose_design_works_on_the_validation_models_is_chosen():
    true = periodic(2, 1)
    wrong = dataclasses.replace(true, B=-true.B)               # a design that diverges on the plant

    def fit(order, window):
        return true if order == 2 else wrong

    def validation_fit(order, window):                          # every independent model: the plant
        return true

    chosen = structure_by_control.choose_by_control(fit, validation_fit, reference(),
                                        candidates=[(4, 0, "output"), (2, 0, "input"),
                                                    (4, 3, "input")])
    assert chosen.chosen == (2, 0, "input")
    assert (chosen.order, chosen.window, chosen.scheduling) == (2, 0, "input")
    t = chosen.table
    assert list(t.chosen) == [False, True, False]
    assert np.isfinite(chosen.criterion_um) and chosen.criterion_um == t.criterion_um.min()
    assert (t.loc[~t.chosen, "criterion_um"] > chosen.criterion_um).all()


def test_select_structure_refuses_bad_candidates_and_a_choice_of_nothing():
    with pytest.raises(ValueError, match="candidates"):
        structure_by_control.choose_by_control(None, None, reference(), candidates=[])
    with pytest.raises(ValueError, match="candidates"):
        structure_by_control.choose_by_control(None, None, reference(), candidates=[(2, 0, "both")])
    bad = periodic(2, 2)
    bad = dataclasses.replace(bad, B=-bad.B)
    with pytest.raises(ValueError, match="no candidate"):
        structure_by_control.choose_by_control(lambda o, w: periodic(2, 2), lambda o, w: bad, reference(),
                                   candidates=[(2, 0, "output")])


def test_the_design_with_candidates_is_checked():
    d = designs.design("modified-structure")
    assert d.candidates == designs.CANDIDATES and d.method.name == "repetitive"
    assert {c[2] for c in d.candidates} == {"output", "input"}        # both conventions
    assert min(c[0] for c in d.candidates) == 2 and max(c[0] for c in d.candidates) == 18
    with pytest.raises(ValueError, match="candidates"):
        dataclasses.replace(designs.design("learning"), candidates=((2, 0, "output"),))
    with pytest.raises(ValueError, match="candidates"):
        dataclasses.replace(d, candidates=((2, 0, "sideways"),))
    with pytest.raises(ValueError, match="scheduling"):
        dataclasses.replace(d, scheduling="both")


def test_pooled_fit_equals_the_least_squares_of_the_pooled_equations():
    """eq. (13) with a window, solved through stacked triangular factors, against a direct
    least-squares solution of the pooled equations of each point."""
    rng = np.random.default_rng(3)
    period, cycles, na, nb, delay, w = 8, 30, 2, 1, 1, 2
    u = rng.standard_normal(period * cycles)
    true = ident.random_periodic_arx(period=period, na=na, nb=nb, delay=delay, seed=4)
    y = true.simulate(u) + 1e-2 * rng.standard_normal(u.size)
    m = ident.fit_periodic_arx(u, y, period, na, nb, delay, window=w)
    phi, lag = ident.regressors(u, y, na, nb, delay)
    k = np.arange(y.size)
    for j in range(period):
        rows = (k >= lag) & np.isin(k % period, [(j + s) % period for s in range(-w, w + 1)])
        theta = np.linalg.lstsq(phi[rows], y[rows], rcond=None)[0]
        np.testing.assert_allclose(np.r_[m.A[j, 1:], m.B[j]], theta, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(m.condition_numbers[j], np.linalg.cond(phi[rows]), rtol=1e-9)


def test_an_iteration_of_paper_selected_records_its_choice():
    from ehlib.experiments import procedure

    rep = procedure.reproduce(seed=0, iterations=1, design="modified-structure")
    it = rep.iterations[0]
    t = rep.table1().set_index("stage")
    assert it.selection is not None and it.structure == it.selection.chosen
    assert it.structure in designs.CANDIDATES
    assert it.controller.scheduling == it.structure[2]
    assert it.controller.model.na == it.structure[0]
    row = t.loc["iteration 1"]
    assert (row.order, row.window, row.scheduling) == it.structure
    assert row.criterion_um == pytest.approx(it.selection.table.criterion_um.min())
    fixed = procedure.reproduce(seed=0, iterations=0, design="paper-output").table1()
    assert np.isnan(fixed.criterion_um).all()


def test_a_stored_table_is_fixed_point_below_its_full_scale():
    x = np.array([0.75, 0.1, -0.3])
    np.testing.assert_array_equal(fixed_point.quantised(x, bits=4), [0.75, 0.125, -0.3125])
    y = np.array([3.0, -1e-9, 1.0 + 2.0 ** -30])          # full scale 4, steps of 4 * 2^-20
    s = fixed_point.quantised(y)
    assert s[0] == 3.0 and s[1] == 0.0 and s[2] == 1.0
    assert np.all(np.abs(s - y) <= 2.0 ** (2 - fixed_point.TABLE_BITS) / 2)
    assert np.array_equal(fixed_point.quantised(s), s)            # stored once for all
    np.testing.assert_array_equal(fixed_point.quantised(np.zeros(3)), np.zeros(3))
    # last-bit differences between two machines fall on the same grid point
    rng = np.random.default_rng(0)
    g = rng.standard_normal(10_000)
    assert np.array_equal(fixed_point.quantised(g), fixed_point.quantised(g * (1 + 1e-15)))
    with pytest.raises(ValueError, match="x"):
        fixed_point.quantised(np.array([1.0, np.nan]))


def test_the_controllers_and_gains_are_stored_as_tables():
    def is_stored(x):
        return np.array_equal(x, fixed_point.quantised(x))

    model = periodic(2, 5)
    c = repetitive.RepetitiveController(model)
    ff, _ = repetitive.feedforward(model, reference(), controller=c)
    law = learning.NormOptimalILC(learning.lifted_operator(model), mu=1e-2, rho=1e-3)
    online = learning.OnlineLearning(law.gain, 0.5)
    assert is_stored(c.W) and is_stored(ff) and is_stored(law.gain) and is_stored(law.leak)
    assert is_stored(online.K)
    # and they act through sums in a fixed order, equal to the products to rounding
    e = reference() * 1e3
    np.testing.assert_allclose(law.update(np.zeros(N), e, step=1.0), law.gain @ e, rtol=1e-12,
                               atol=1e-15)
    np.testing.assert_allclose(online.update(np.zeros(N), e), 0.5 * law.gain @ e, rtol=1e-12,
                               atol=1e-15)


def test_fixed_order_sums_are_the_products_and_add_left_to_right():
    a = np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])
    b = np.array([[1.0, 0.0, -1.0], [0.5, 0.5, 0.5]])
    np.testing.assert_array_equal(fixed_point.rowwise_dot(a, b), [-2.0, 7.5])
    np.testing.assert_array_equal(fixed_point.matvec(a, np.array([1.0, -1.0, 2.0])), [5.0, 11.0])
    # left to right: (1e16 + 1) - 1e16 loses the 1, as a left-to-right sum must
    big = np.array([[1e16, 1.0, -1e16]])
    assert fixed_point.matvec(big, np.ones(3))[0] == 0.0
    assert fixed_point.rowwise_dot(big, np.ones((1, 3)))[0] == 0.0


def test_the_loop_is_the_per_sample_law_of_eq_15_for_a_periodic_model():
    """The block loop, with its windowed sums, against eq. (15) written out sample by sample
    with the controller's weights: a periodic model, both scheduling conventions."""
    model = periodic(2, 6)
    r = reference()
    for scheduling in ("output", "input"):
        c = repetitive.RepetitiveController(model, scheduling=scheduling)
        cycles = 4
        out = repetitive.run_repetitive(repetitive.model_plant(model, cycles * N), c, r, cycles)
        total = cycles * N
        u_rep, w, e, y = (np.zeros(total) for _ in range(4))
        h = c.q_half
        for k in range(total):
            u_rep[k] = sum(c.q[i + h] * (u_rep[k - N + i] + w[k - N + i])
                           for i in range(-h, h + 1) if k - N + i >= 0)
            j = k % N
            y[k] = -sum(model.A[j, i] * y[k - i] for i in range(1, model.na + 1) if k - i >= 0)
            y[k] += sum(model.B[j, i] * u_rep[k - model.delay - i]
                        for i in range(model.nb + 1) if k - model.delay - i >= 0)
            e[k] = r[j] - y[k]
            kw = k - c.L
            if kw >= 0:
                w[kw] = sum(c.W[kw % N, l] * e[kw + c.L - l] for l in range(c.W.shape[1])
                            if kw + c.L - l >= 0)
        np.testing.assert_allclose(out.repetitive.ravel(), u_rep, rtol=1e-12, atol=1e-18)
        np.testing.assert_allclose(out.error.ravel(), e, rtol=1e-12, atol=1e-18)


def test_a_cell_of_the_order_map_reproduces_its_file():
    """Chapter 8 reads data/order_map.csv (`python -m ehlib study order-map`); one cell rerun
    here."""
    import pandas as pd
    from ehlib.studies import jobs, kinds
    from ehlib.files.csv_tables import DATA_DIR
    from tests.claims import compare_rows

    stored = pd.read_csv(DATA_DIR / "order_map.csv")
    assert len(stored) == len(kinds.map_cells()) * len(kinds.MAP_SEEDS) * (1 + kinds.ITERATIONS)
    key = (8, 100, 300, "input", "none")
    mask = np.ones(len(stored), bool)
    for column, value in zip(["order", "revolutions", "excitation_um", "scheduling", "noise"], key):
        mask &= stored[column] == value
    cell = stored[mask & (stored.seed == 1)].reset_index(drop=True)
    fresh = jobs.map_job((key, 1)).round(4)
    fresh["verdict"] = fresh["verdict"].replace("", np.nan)
    problems = compare_rows("order_map.csv", cell, fresh,
                            ["max_error_um", "rms_error_um", "candidate_max_um", "candidate_rms_um",
                             "verdict"])
    assert not problems, "\n".join(problems)


def test_the_map_summary_counts_what_it_says():
    import pandas as pd
    from ehlib.report import summaries

    rows = []
    for seed, (nominal, second, acc) in enumerate([(50.0, 25.0, (True, False)),
                                                    (40.0, 40.0, (False, False)),
                                                    (60.0, 15.0, (True, True))]):
        base = dict(noise="none", scheduling="input", order=2, revolutions=100, excitation_um=300,
                    seed=seed, max_error_um=2 * nominal)
        rows.append(dict(base, stage="nominal", rms_error_um=nominal, accepted=True))
        rows.append(dict(base, stage="iteration 1", rms_error_um=nominal, accepted=acc[0]))
        rows.append(dict(base, stage="iteration 2", rms_error_um=second, accepted=acc[1],
                         max_error_um=2 * second))
    summary = summaries.map_summary(pd.DataFrame(rows))
    assert len(summary) == 1
    assert summary.rms_ratio.iloc[0] == pytest.approx(0.5)      # median of 0.5, 1.0, 0.25
    assert summary.max_ratio.iloc[0] == pytest.approx(0.5)
    assert summary.accepted.iloc[0] == pytest.approx(3 / 6)


def test_the_command_line_writes_the_choice_of_every_iteration(tmp_path):
    import pandas as pd
    from ehlib.cli import main

    assert main(["reproduce", "--out", str(tmp_path), "--design", "modified-structure",
                 "--iterations", "1", "--seed", "3"]) == 0
    table = pd.read_csv(tmp_path / "table1.csv")
    chosen = pd.read_csv(tmp_path / "selection.csv")
    assert len(chosen) == len(designs.CANDIDATES) and (chosen.iteration == 1).all()
    row = chosen[chosen.chosen].iloc[0]
    assert (row.order, row.window, row.scheduling) == tuple(
        table.loc[1, ["order", "window", "scheduling"]])
    assert table.loc[1, "criterion_um"] == pytest.approx(chosen.criterion_um.min(), abs=1e-3)
