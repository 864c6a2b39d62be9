"""The book reproduces: every notebook, executed afresh, claims what its committed outputs claim.

Run by ``make numbers`` (part of ``make test``): each notebook is re-executed under two
floating-point configurations (:func:`tests.reexecute.configurations`: the machine's own, and
the rounding perturbation with another set of BLAS kernels), all notebooks side by side, and
compared claim by claim with the committed notebook (:func:`tests.claims.compare`: glued
numbers and checked outputs at the precision the book shows them, words exactly; under the
perturbation, the claims of the cells tagged ``draw`` at the seeds' spread). Not collected by
the unit tests (its name does not start with ``test_``).
"""
import json
import os

import pytest

from tests import claims, reexecute

CONFIGS = reexecute.configurations()
PATHS = {p.stem: p for p in reexecute.NOTEBOOKS}
STEMS = list(PATHS)


#: Real changes the comparison must catch: a chapter run with one setting changed.
_DESIGN = ("import dataclasses as _dc\nfrom ehlib.experiments import designs as _designs\n"
           "_designs.DESIGNS['learning'] = _dc.replace(_designs.DESIGNS['learning'], {})\n")
HEADLINE, FIRST = PATHS["09-learning-from-the-measured-error"], PATHS["06-first-iteration"]
CHANGES = {
    "learning step 0.5 -> 0.4": (HEADLINE, _DESIGN.format("steps=((0.4, 0.1), (0.3, 0.05))")),
    "model order 2 -> 3": (HEADLINE, _DESIGN.format("order=3")),
    "the shown seed + 1": (FIRST, "import ehlib.experiments.procedure as _procedure\n"
                    "_reproduce = _procedure.reproduce\n"
                    "_procedure.reproduce = lambda *a, seed=0, **k: _reproduce(*a, seed=seed + 1, **k)\n"),
}

#: A study's CSV edited so that a sentence the prose writes out no longer holds: chapter 8 says
#: that the identification revolutions move the map of the paper's fixed design less than the
#: order does, and guards it (ehlib.report.prose.require). The prelude runs the chapter on a copy of
#: data/ whose order map has the 400-revolution cells' errors cut to a third.
STALE = ("import pathlib as _pl, shutil as _sh, tempfile as _tf\nimport pandas as _pd\n"
         "import ehlib.files.csv_tables as _tables\n"
         "_dir = _pl.Path(_tf.mkdtemp()) / 'data'\n_sh.copytree(_tables.DATA_DIR, _dir)\n"
         "_m = _pd.read_csv(_dir / 'order_map.csv')\n"
         "_m.loc[(_m.revolutions == 400) & (_m.stage == 'iteration 2'), 'rms_error_um'] /= 3\n"
         "_m.to_csv(_dir / 'order_map.csv', index=False)\n_tables.DATA_DIR = _dir\n")
STALE_CHAPTER = PATHS["08-conclusions-and-beyond"]


@pytest.fixture(scope="session")
def executed():
    own = next(iter(CONFIGS.values()))
    extra = [(f"changed: {name}", own, path, code) for name, (path, code) in CHANGES.items()]
    extra.append(("stale: order map edited", own, STALE_CHAPTER, STALE))
    return reexecute.execute_all(CONFIGS, extra=extra)


@pytest.fixture(scope="session")
def shown():
    return claims.prose_decimals(claims.book_prose())


@pytest.mark.parametrize("config", list(CONFIGS))
@pytest.mark.parametrize("stem", STEMS)
def test_the_notebook_reproduces_its_committed_claims(executed, shown, stem, config):
    fresh, seconds, error = executed[(config, stem)]
    assert error is None, f"{stem} failed to execute under {config}:\n{error}"
    committed = json.loads(PATHS[stem].read_text())
    spreads = claims.load_spreads() if reexecute.is_perturbed(config) else None
    stats = {}
    problems, compared = claims.compare(stem, committed, fresh, shown, spreads=spreads,
                                        stats=stats)
    print(f"{stem} under {config}: {compared} claims compared ({stats['draws']} of them one "
          f"draw's; the words of {stats['draw_words_changed']} draws moved), {seconds:.0f} s")
    assert compared > 0, f"{stem}: nothing to compare"
    assert not problems, (f"{stem} under {config} ({CONFIGS[config]}): {len(problems)} of "
                          f"{compared} claims differ from the committed notebook:\n  "
                          + "\n  ".join(problems))


@pytest.mark.parametrize("change", list(CHANGES))
def test_a_changed_setting_fails_the_comparison(executed, shown, change):
    """The tolerances are not so wide that a real change passes: a chapter with one setting
    changed differs from the committed chapter in its claims (or, for a change that breaks the
    design, no longer executes: with order 3 the learning drives the rig out of its range, and
    the chapter's first figure of the learning has no result to show; with another seed chapter
    6 stops at its check that its seed is the seed study's run of that seed)."""
    path = CHANGES[change][0]
    fresh, seconds, error = executed[(f"changed: {change}", path.stem)]
    if change.startswith("model order") and error is not None:
        assert "learning_result" in error, error[-2000:]      # its first figure, nothing earlier
        print(f"{change}: {path.stem} no longer executes ({error.strip().splitlines()[-1][:120]})")
        return
    if change.startswith("the shown seed") and error is not None:
        # the chapter checks that its seed's run is the seed study's run of it, and stops
        assert "ClaimNoLongerHolds" in error and "the seed of this chapter" in error, \
            error[-2000:]
        print(f"{change}: {path.stem} stops at its check against the seed study")
        return
    assert error is None, f"{path.stem} with {change} failed to execute:\n{error[-2000:]}"
    committed = json.loads(path.read_text())
    problems, compared = claims.compare(path.stem, committed, fresh, shown)
    print(f"{change}: {len(problems)} of {compared} claims of {path.stem} differ: {problems[:3]}")
    assert problems, f"{change}: {path.stem} still claims what it claimed"


def test_a_study_edited_against_a_guarded_sentence_stops_the_book(executed):
    """Item 3 of the book's rules: a sentence that judges numbers and is written out is guarded
    (ehlib.report.prose.require); with the study behind it edited so that it no longer holds, the
    chapter stops, naming the sentence."""
    fresh, seconds, error = executed[("stale: order map edited", STALE_CHAPTER.stem)]
    assert error is not None, "chapter 8 ran through with an order map that contradicts it"
    assert "ClaimNoLongerHolds" in error and "More revolutions" in error, error[-2000:]


def test_both_configurations_were_run():
    if os.environ.get("EHLIB_FP_CONFIGS") == "own":
        pytest.skip("EHLIB_FP_CONFIGS=own: the second configuration was not asked for")
    assert len(CONFIGS) == 2
