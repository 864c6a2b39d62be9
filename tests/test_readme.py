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
from ehlib.report import ledger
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


def test_every_quoted_verdict_is_the_ledgers_with_its_size():
    """The summary quotes each clause of :data:`ehlib.report.ledger.SUMMARY` as the ledger's
    direction chooses it, with the size in the same brackets: a regenerated ledger whose verdict
    changes fails here until the sentence is rewritten."""
    claims = ledger.load()
    for name in ("out_two", "in_two", "mod_two", "learn_two"):
        clause = ledger.said(claims, name, mark="")
        assert clause in FLAT, f"the README should say: {clause}"
    paragraph = FLAT[FLAT.index("Does the paper reproduce?"):FLAT.index("How each claim is judged")]
    for word in ("reproduces", "reproduced"):
        assert word not in paragraph, f"a typed judgement ({word!r}) in the answer"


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
