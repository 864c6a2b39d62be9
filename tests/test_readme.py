"""The README's numbers and verdicts are the committed data's.

Its results section is written by ``scripts/readme_results.py`` from the committed studies and
the claims ledger; this test fails when the README's section is not what that script writes from
them now (a regenerated study changes the README or this test fails), and checks that the
sentences say of each quoted claim what its verdicts say, and the settings the README names are
the code's.
"""
import importlib.util
import pathlib

from ehlib.experiments import designs
from ehlib.report import answer, ledger, prose
from ehlib.rig import cam, params

ROOT = pathlib.Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
FLAT = " ".join(README.split())


def _script():
    spec = importlib.util.spec_from_file_location("readme_results",
                                                  ROOT / "scripts" / "readme_results.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_results_section_is_what_the_committed_data_give():
    script = _script()
    section = README.split(script.BEGIN, 1)[1].split(script.END, 1)[0].strip("\n")
    assert section == script.section(), "run scripts/readme_results.py"


def _answer():
    start = FLAT.index("**Does the paper reproduce?**") + len("**Does the paper reproduce?**")
    return FLAT[start:FLAT.index("What each design did and what was kept")].strip()


def test_the_answer_is_short_plain_sentences():
    """Issue 40: at most about 200 words, and no parenthesis inside a parenthesis."""
    answer = _answer()
    assert len(answer.split()) <= 210, len(answer.split())
    depth = deepest = 0
    for ch in answer:
        depth += {"(": 1, ")": -1}.get(ch, 0)
        deepest = max(deepest, depth)
    assert deepest <= 1 and depth == 0, "a parenthesis inside a parenthesis"


def test_the_answer_says_what_the_ledger_says():
    """Its first sentence follows from the ledger (the paper's design keeps an improvement that
    holds on the rig as built, under either reading, or not), and every number of its table is
    the ledger's median: a regenerated ledger whose verdict changes fails here until the
    README is written again."""
    claims = ledger.load()
    rows = [ledger.lookup(claims, "two-iterations-improve", d)
            for d in ("paper-output", "paper-input")]
    holds = any(r.direction == "holds" and r.rounding != "moves" for r in rows)
    first = _answer().split(". ")[0]
    assert ("does not reproduce" not in first) == holds, first
    for label, design, change in answer.ANSWER_ROWS:
        for rig in ("as-built", "sized"):
            did = ledger.lookup(claims, "iteration-1-improves", design, rig, change)["median"]
            kept = ledger.lookup(claims, "two-iterations-improve", design, rig, change)["median"]
            cell = f"| {prose.ratio_words(did)} / {prose.ratio_words(kept)}"
            row = next(line for line in README.splitlines() if line.startswith(f"| {label} |"))
            assert cell in row, (label, rig, cell, row)


def test_the_modified_method_is_named_with_what_it_changes():
    for change in designs.MODIFIED:
        assert change in FLAT
    assert "not the paper's design" in FLAT


def test_the_settings_named_in_the_readme_are_the_codes():
    p = params.load_rig_parameters()
    assert f"{cam.N_DEFAULT} points a revolution at {1 / p['sample_time'] / 1e3:.0f} kHz" in FLAT
    assert f"{cam.AMPLITUDES_MM[-1]} mm reference" in FLAT
    assert f"RK4 at {p['substeps'] / p['sample_time'] / 1e3:.0f} kHz" in FLAT
    s = designs.design("paper-input").scalings
    assert f"scalings {100 * min(s):.0f}-{100 * max(s):.0f}%" in FLAT
    assert "--design paper-input" in FLAT and "--design modified-structure" in FLAT
