"""The comparison of a fresh execution with the committed notebooks (tests/claims.py) itself:
what it lets pass and what it catches, on small notebooks made here."""
import json

import nbformat
import pandas as pd
import pytest

from tests import claims, reexecute

ROOT = claims.ROOT


def notebook(glue=(), table=None, text=None):
    """A notebook whose cells glue ``(name, repr)`` records, show a table and print a line."""
    nb = nbformat.v4.new_notebook()
    outputs = [nbformat.v4.new_output(
        "display_data", data={claims.GLUE_MIME: value},
        metadata={"scrapbook": {"name": name, "mime_prefix": "application/papermill.record/"}})
        for name, value in glue]
    cell = nbformat.v4.new_code_cell("", metadata={"tags": [claims.CHECK_TAG]}, outputs=outputs)
    if table is not None:
        html = "<table><tr>" + "".join(f"<th>{h}</th>" for h in table[0]) + "</tr>" + "".join(
            "<tr>" + "".join(f"<td>{v}</td>" for v in row) + "</tr>" for row in table[1:]) + "</table>"
        cell.outputs.append(nbformat.v4.new_output("execute_result", data={"text/html": html},
                                                   execution_count=1))
    if text is not None:
        cell.outputs.append(nbformat.v4.new_output("stream", name="stdout", text=text))
    nb.cells.append(cell)
    return json.loads(nbformat.writes(nb))


def problems(old, new, decimals=None, tolerances=None):
    found, _ = claims.compare("nb", old, new, decimals or {}, tolerances or {})
    return found


def test_a_number_agrees_within_a_unit_of_its_last_shown_digit():
    shown = {("nb", "rho"): 3}
    old = notebook(glue=[("rho", "0.98749")])
    assert not problems(old, notebook(glue=[("rho", "0.98751")]), shown)       # 0.987 / 0.988
    assert not problems(old, notebook(glue=[("rho", "0.9884")]), shown)
    assert problems(old, notebook(glue=[("rho", "0.9915")]), shown)            # 0.987 / 0.992


def test_full_precision_noise_is_not_a_difference():
    shown = {("nb", "dc"): 4, ("nb", "step"): 1}
    old = notebook(glue=[("dc", "0.9999999910"), ("step", "5.0")])
    new = notebook(glue=[("dc", "0.9999999928"), ("step", "4.999999999999999")])
    assert not problems(old, new, shown)


def test_the_precision_comes_from_the_prose():
    texts = [("nb", "radius {glue:text}`rho:.2f` and {glue:text}`rho:.3f`"),
             (None, "{glue:text}`../notebooks/nb.ipynb::gain:.0f` and {glue:text}`name:s`")]
    assert claims.prose_decimals(texts) == {("nb", "rho"): 3, ("nb", "gain"): 0}


def test_counts_words_and_verdicts_must_be_equal():
    old = notebook(glue=[("trials", "90"), ("verdict", "'accepted'"), ("ok", "True")])
    assert problems(old, notebook(glue=[("trials", "91"), ("verdict", "'accepted'"), ("ok", "True")]))
    assert problems(old, notebook(glue=[("trials", "90"), ("verdict", "'within the noise'"),
                                        ("ok", "True")]))
    assert problems(old, notebook(glue=[("trials", "90"), ("verdict", "'accepted'"), ("ok", "False")]))
    assert not problems(old, notebook(glue=[("trials", "90"), ("verdict", "'accepted'"), ("ok", "True")]))


def test_a_missing_or_new_glued_name_is_a_difference():
    old = notebook(glue=[("a", "1.0")])
    assert problems(old, notebook(glue=[]))
    assert problems(old, notebook(glue=[("a", "1.0"), ("b", "2.0")]))


def test_numbers_inside_sentences_and_tables_are_compared_at_their_digits():
    old = notebook(table=[["", "max (µm)", "verdict"], ["iteration 1", "67", "accepted"]],
                   text="accepted: True - lower by 2.3 µm, range 33-98")
    same = notebook(table=[["", "max (µm)", "verdict"], ["iteration 1", "68", "accepted"]],
                    text="accepted: True - lower by 2.4 µm, range 33-98")
    assert not problems(old, same)
    moved = notebook(table=[["", "max (µm)", "verdict"], ["iteration 1", "70", "accepted"]],
                     text="accepted: True - lower by 2.3 µm, range 33-98")
    assert any("iteration 1 / max (µm)" in p for p in problems(old, moved))
    flipped = notebook(table=[["", "max (µm)", "verdict"], ["iteration 1", "67", "not accepted"]],
                       text="accepted: True - lower by 2.3 µm, range 33-98")
    assert problems(old, flipped)
    ranged = notebook(table=[["", "max (µm)", "verdict"], ["iteration 1", "67", "accepted"]],
                      text="accepted: True - lower by 2.3 µm, range 33-92")
    assert problems(old, ranged)


def test_a_named_tolerance_widens_only_its_quantity():
    tol = {("nb", "ff_peak"): claims.Tolerance("nb", "ff_peak", 0.0, 0.15, "9%", "why")}
    old = notebook(glue=[("ff_peak", "1695.4"), ("other", "1695.4")])
    new = notebook(glue=[("ff_peak", "1547.8"), ("other", "1695.4")])
    assert not problems(old, new, tolerances=tol)
    new = notebook(glue=[("ff_peak", "1695.4"), ("other", "1547.8")])
    assert problems(old, new, tolerances=tol)


def test_every_named_tolerance_has_its_spread_and_reason_and_names_a_real_quantity():
    tolerances = claims.load_tolerances()
    stems = {p.stem: p for p in reexecute.NOTEBOOKS}
    for (where, quantity), tol in tolerances.items():
        assert tol.spread and tol.reason and (tol.absolute > 0 or tol.relative > 0 or tol.factor > 1), quantity
        if where in stems:
            glue, outputs = claims.claims(json.loads(stems[where].read_text()))
            headers = {h for cell in outputs for kind, rows in cell if kind == "table"
                       for h in rows[0]}
            assert quantity in glue or quantity in headers, f"{where}: no quantity {quantity!r}"
        else:
            assert where in ("variant_study.csv", "seed_study.csv"), where
            design, _, column = quantity.partition(": ")
            stored = pd.read_csv(ROOT / "data" / where)
            assert column in stored.columns and design in set(stored.design), quantity


def test_a_factor_tolerance_bounds_both_ways_and_keeps_the_sign():
    tol = {("nb", "rho"): claims.Tolerance("nb", "rho", 0, 0, "27-124", "why", factor=10)}
    old = notebook(glue=[("rho", "123.5")])
    assert not problems(old, notebook(glue=[("rho", "27.4")]), tolerances=tol)
    assert problems(old, notebook(glue=[("rho", "0.9")]), tolerances=tol)      # stable now
    assert problems(old, notebook(glue=[("rho", "-123.5")]), tolerances=tol)


def test_labels_shapes_and_checked_cells_must_not_change():
    table = [["", "max (µm)"], ["iteration 1", "67"]]
    old = notebook(table=table)
    assert problems(old, notebook(table=[["", "max (µm)"], ["iteration 2", "67"]]))
    assert problems(old, notebook(table=[["", "RMS (µm)"], ["iteration 1", "67"]]))
    assert problems(old, notebook(table=table + [["iteration 2", "68"]]))
    assert problems(old, notebook())                       # the table is gone
    assert problems(old, json.loads(json.dumps(dict(old, cells=[]))))


def test_an_integer_against_a_float_is_a_difference():
    assert problems(notebook(glue=[("trials", "90")]), notebook(glue=[("trials", "90.9")]))


def test_decimals_of_a_number_as_written():
    assert [claims._decimals(t) for t in ("0.99", "164", "2.5e-07", "1e-06")] == [2, 0, 8, 6]


def test_study_rows_are_compared_cell_by_cell_and_by_their_keys():
    old = pd.DataFrame({"design": ["paper"], "seed": [1], "stage": ["nominal"],
                        "max_error_um": [67.4], "verdict": ["accepted"]})
    same = old.assign(max_error_um=[67.9])
    assert not claims.compare_rows("seed_study.csv", old, same, ["max_error_um", "verdict"])
    assert claims.compare_rows("seed_study.csv", old, old.assign(max_error_um=[69.0]),
                               ["max_error_um"])
    assert claims.compare_rows("seed_study.csv", old, old.assign(seed=[2]), ["max_error_um"])
    assert claims.compare_rows("seed_study.csv", old, old.assign(verdict=["within the noise"]),
                               ["verdict"])


@pytest.mark.parametrize("environ, machine, second", [
    ({}, "x86_64", {"OPENBLAS_CORETYPE": "Prescott"}),
    ({"OPENBLAS_CORETYPE": "Prescott"}, "x86_64", {"OPENBLAS_CORETYPE": "Nehalem"}),
    ({"OPENBLAS_CORETYPE": "Haswell"}, "x86_64", {"OPENBLAS_CORETYPE": "Prescott"}),
    ({}, "aarch64", {"OPENBLAS_NUM_THREADS": "2"}),
])
def test_the_second_configuration_differs_from_the_first(monkeypatch, environ, machine, second):
    monkeypatch.setattr(reexecute.platform, "machine", lambda: machine)
    configs = list(reexecute.configurations(environ).values())
    assert len(configs) == 2 and configs[0] != configs[1]
    assert second.items() <= configs[1].items()
    assert environ.get("OPENBLAS_CORETYPE") == configs[0].get("OPENBLAS_CORETYPE")
    assert len(reexecute.configurations(dict(environ, EHLIB_FP_CONFIGS="own"))) == 1


# --- findings and draws under the rounding perturbation (issue 38) --------------------------

def drawn(nb):
    """``nb`` with its one cell tagged as one draw."""
    nb["cells"][0]["metadata"]["tags"].append(claims.DRAW_TAG)
    return nb


SPREADS = [claims.Spread("nb", "*_rms", 0.0, 0.3, "seed_study.csv: stage == 'nominal': "
                                                  "rms_error_um", "an RMS error")]


def perturbed_problems(old, new, spreads=SPREADS, stats=None):
    found, _ = claims.compare("nb", old, new, {}, {}, spreads=spreads, stats=stats)
    return found


def test_one_draws_number_agrees_within_the_seeds_spread_and_no_further():
    old = drawn(notebook(glue=[("it1_rms", "57.0")]))
    assert not perturbed_problems(old, drawn(notebook(glue=[("it1_rms", "70.0")])))
    assert perturbed_problems(old, drawn(notebook(glue=[("it1_rms", "80.0")])))
    # under the machine's own rounding the same draw is compared at its shown precision
    assert problems(old, drawn(notebook(glue=[("it1_rms", "70.0")])))


def test_a_finding_must_not_move_under_the_perturbation():
    old = notebook(glue=[("median_rms", "57.0")])
    assert perturbed_problems(old, notebook(glue=[("median_rms", "58.5")]))


def test_a_draw_without_its_spread_is_a_problem_and_its_words_are_counted_not_compared():
    old = drawn(notebook(glue=[("it1_max", "160.0"), ("said", "'was accepted'")]))
    new = drawn(notebook(glue=[("it1_max", "161.0"), ("said", "'was not accepted'")]))
    stats = {}
    found = perturbed_problems(old, new, stats=stats)
    assert len(found) == 1 and "no spread" in found[0], found
    assert stats == {"draws": 2, "draw_words_changed": 1}


def test_a_draws_table_keeps_its_labels_and_compares_its_cells_at_the_spread():
    table = [["", "it1_rms"], ["seed 0", "57"]]
    old = drawn(notebook(table=table))
    assert not perturbed_problems(old, drawn(notebook(table=[["", "it1_rms"], ["seed 0", "66"]])))
    assert perturbed_problems(old, drawn(notebook(table=[["", "it1_rms"], ["seed 1", "57"]])))


def test_every_draw_spread_covers_the_spread_of_its_source_over_the_seeds():
    """The spreads are the seeds', not tuned to one perturbed run: each row names the study
    figure it is the spread of (``file: query: column``), and its relative tolerance must cover
    half the range of that figure over the seeds, relative to its median."""
    for row in claims.load_spreads():
        path, query, column = (p.strip() for p in row.source.split(":", 2))
        table = pd.read_csv(ROOT / "data" / path, keep_default_na=False, na_values=[""])
        values = (table.query(query) if query else table)[column].dropna()
        assert len(values) >= 10, (row.quantity, row.source)
        half_range = (values.max() - values.min()) / 2
        covered = row.absolute + row.relative * abs(values.median())
        assert covered >= half_range, (f"{row.notebook}, {row.quantity}: covers {covered:.3g} "
                                       f"of the seeds' half range {half_range:.3g} ({row.source})")
