"""The README's numbers are the executed book's: each is checked against a glued value.

The chapters glue every number of their prose (``tests/book_reproduces.py`` checks, on a fresh
execution, that they are still what the code gives); this test checks the README against the
glued values of the committed notebooks, at the precision the README shows them, so a README
number is tied to the code through the executed notebooks.
"""
import pathlib

import pytest

from ehlib import cam, designs, paper, params
from tests.claims import glued_values

ROOT = pathlib.Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
CH6, CH7, CH8 = (glued_values(s) for s in ("06-first-iteration", "07-second-iteration",
                                           "08-conclusions-and-beyond"))


def row(label):
    line = next(l for l in README.splitlines() if l.startswith(f"| {label}"))
    return [c.strip() for c in line.strip("|").split("|")][1:]


def pair(a, b):
    return f"{float(a):.0f} / {float(b):.0f}"


def stage(key, k):
    """A cell of the book's Table 1: the nominal in force after stage k, the result in brackets."""
    return (pair(CH7[f"{key}_t1_{k}_max"], CH7[f"{key}_t1_{k}_rms"])
            + f" (result {pair(CH7[f'{key}_res_{k}_max'], CH7[f'{key}_res_{k}_rms'])}, "
            f"{CH7[f'{key}_verdict_{k}']})")


def test_results_at_a_glance_table_is_the_books_table_1():
    nominal, first, second = (row("nominal"), row("after the 1st iteration"),
                              row("after the 2nd iteration"))
    header = row("stage")
    assert header == ["paper", "the paper's design on our rig (order 18)",
                      "the paper's method, structure chosen from data", "the headline design"]
    assert nominal[0] == pair(paper.value("max_error", "nominal 11.4"), paper.value("rms_error", "nominal 11.4"))
    assert first[0] == pair(paper.value("max_error", "after 1st"), paper.value("rms_error", "after 1st"))
    assert second[0] == pair(paper.value("max_error", "after 2nd"), paper.value("rms_error", "after 2nd"))
    assert nominal[1] == nominal[2] == nominal[3] == pair(CH7["nominal_max"], CH7["nominal_rms"])
    assert first[1] == stage("paper", 1) and second[1] == stage("paper", 2)
    assert first[2] == stage("selected", 1) and second[2] == stage("selected", 2)
    assert first[3] == stage("headline", 1) and second[3] == stage("headline", 2)
    # the headline's cells are the chapter's prose numbers too
    assert f'{CH7["headline_t1_1_max"]:.0f}' == f'{CH7["after1_max"]:.0f}'
    assert f'{CH7["headline_t1_2_rms"]:.0f}' == f'{CH7["after2_rms"]:.0f}'
    assert CH7["headline_acc_2"] == CH7["headline_accepted_2"]


def test_the_paper_selected_summary_in_the_readme_is_the_books():
    words = {8: "eight", 5: "five", 10: "ten"}
    expected = (f"over {words[int(CH8['n_seeds'])]} seeds its median error after two iterations is "
                f"{CH8['ratio_rms_paper_selected_pct']:.0f}% of the nominal RMS and "
                f"{CH8['ratio_max_paper_selected_pct']:.0f}% of the nominal maximum")
    assert expected in " ".join(README.split())


@pytest.mark.parametrize("text", [
    "over {n} seeds its median error after two iterations is {rms}% of the nominal\nRMS and {max}% of the nominal maximum (the paper: {prms}% and {pmax}%)"])
def test_the_seed_summary_in_the_readme_is_the_books(text):
    words = {8: "eight", 5: "five", 10: "ten"}
    expected = text.format(n=words[int(CH8["n_seeds"])], rms=f'{CH8["ratio_rms_learning_pct"]:.0f}',
                           max=f'{CH8["ratio_max_learning_pct"]:.0f}', prms=f'{CH7["paper_ratio2_rms_pct"]:.0f}',
                           pmax=f'{CH7["paper_ratio2_max_pct"]:.0f}')
    assert " ".join(expected.split()) in " ".join(README.split())


def test_the_settings_named_in_the_readme_are_the_codes():
    p = params.load_rig_parameters()
    flat = " ".join(README.split())
    assert f"{cam.N_DEFAULT} points a revolution at {1 / p['sample_time'] / 1e3:.0f} kHz" in flat
    assert f"{cam.AMPLITUDES_MM[-1]} mm reference" in flat
    assert f"RK4 at {p['substeps'] / p['sample_time'] / 1e3:.0f} kHz" in flat
    s = designs.design("paper").scalings
    assert f"scalings {100 * min(s):.0f}-{100 * max(s):.0f}%" in flat
    assert "four named rig variants" in flat and len(params.rig_variants()) == 4
    assert f"cam harmonics 0-{designs.design('learning').band}" in flat
