"""The README's numbers and verdicts are the executed book's and the claims ledger's.

The chapters glue every number of their prose (``tests/book_reproduces.py`` checks, on a fresh
execution, that they are still what the code gives); this test checks the README against the
glued values of the committed notebooks and against ``data/claims.csv``, at the precision the
README shows them, so that a README number or verdict is tied to the code.
"""
import pathlib

from ehlib.experiments import designs
from ehlib.report import ledger, paper, tables
from ehlib.rig import cam, params
from tests.claims import glued_values

ROOT = pathlib.Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
FLAT = " ".join(README.split())
CH7, CH8 = (glued_values(s) for s in ("07-second-iteration", "08-conclusions-and-beyond"))
#: The README's columns: the designs as the book names them.
DESIGNS = {"paper-selected": "the paper's method, structure chosen from data",
           "paper": "the paper's design (order 18)", "learning": "the headline design"}


def rows_of(header):
    """The rows of the README table whose header row starts with ``| header |``, as lists."""
    lines = README.splitlines()
    start = next(k for k, line in enumerate(lines) if line.startswith(f"| {header} |"))
    rows = []
    for line in lines[start:]:
        if not line.startswith("|"):
            break
        rows.append([c.strip() for c in line.strip().strip("|").split("|")])
    return rows[0], [r for r in rows[2:]]


def pair(a, b):
    return f"{float(a):.0f} / {float(b):.0f}"


def stage(key, k):
    """A cell of the book's Table 1: the nominal in force after stage k, the result in brackets."""
    text = pair(CH7[f"{key}_t1_{k}_max"], CH7[f"{key}_t1_{k}_rms"])
    if k:
        text += (f" (result {pair(CH7[f'{key}_res_{k}_max'], CH7[f'{key}_res_{k}_rms'])}, "
                 f"{CH7[f'{key}_verdict_{k}']})")
    return text


def test_the_verdict_table_is_the_ledgers():
    header, rows = rows_of("claim")
    assert header[1:] == list(DESIGNS.values())
    expected = tables.verdict_matrix(ledger.load(), DESIGNS)
    assert [r[0] for r in rows] == list(expected.index)
    for row in rows:
        assert row[1:] == list(expected.loc[row[0]]), row[0]


def test_table_1_is_the_books():
    header, rows = rows_of("stage")
    assert header == ["stage", "paper", *DESIGNS.values()]
    papers = [("nominal 11.4", "nominal"), ("after 1st", "1st"), ("after 2nd", "2nd")]
    keys = {"paper-selected": "selected", "paper": "paper", "learning": "headline"}
    assert [r[0] for r in rows] == [tables.stage_label(s) for s in
                                    ("nominal", "iteration 1", "iteration 2")]
    for k, row in enumerate(rows):
        case = papers[k][0]
        assert row[1] == pair(paper.value("max_error", case), paper.value("rms_error", case))
        assert row[2:] == [stage(keys[d], k) for d in DESIGNS], row[0]


def test_the_summary_in_words_is_the_books():
    expected = (f"after two iterations its median RMS error is {CH8['con_two_pct']:.0f}% of the "
                f"baseline's (the paper: {CH8['paper_two_pct']:.0f}%)")
    assert expected in FLAT
    assert f"its median error is {CH8['con_learn_pct']:.0f}% of the baseline's" in FLAT
    assert f"is {CH8['con_two_pct']:.0f}% of the baseline's (the paper: " in FLAT
    assert f"over {CH8['n_seeds']:.0f} seeds" in FLAT


def test_every_verdict_in_the_readmes_words_is_the_ledgers():
    """The sentences say of each claim what its verdict says (the clause of
    :data:`ehlib.report.ledger.SAID` the ledger's verdict chooses), the verdict in italics after it: a
    regenerated ledger whose verdict changes fails here until the sentence is rewritten."""
    claims = ledger.load()
    for name in ledger.SAID:
        clause = ledger.said(claims, name)
        assert clause in FLAT, f"the README should say: {clause}"
    for word in ("reproduce ", "reproduces", "reproduce:"):
        paragraph = FLAT[FLAT.index("In words, each claim"):FLAT.index("Table 1 on the simulated")]
        assert word not in paragraph, f"a typed judgement ({word.strip()!r}) in the summary"


def test_the_settings_named_in_the_readme_are_the_codes():
    p = params.load_rig_parameters()
    assert f"{cam.N_DEFAULT} points a revolution at {1 / p['sample_time'] / 1e3:.0f} kHz" in FLAT
    assert f"{cam.AMPLITUDES_MM[-1]} mm reference" in FLAT
    assert f"RK4 at {p['substeps'] / p['sample_time'] / 1e3:.0f} kHz" in FLAT
    s = designs.design("paper").scalings
    assert f"scalings {100 * min(s):.0f}-{100 * max(s):.0f}%" in FLAT
    assert "four named rig variants" in FLAT and len(params.rig_variants()) == 4
    assert f"cam harmonics 0-{designs.design('learning').band}" in FLAT
