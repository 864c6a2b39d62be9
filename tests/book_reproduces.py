"""The book reproduces: every notebook, executed afresh, claims what its committed outputs claim.

Run by ``make numbers`` (part of ``make test``): each notebook is re-executed under two
floating-point configurations (:func:`tests.reexecute.configurations`: the machine's own BLAS
kernels and another set), all notebooks side by side, and compared claim by claim with the
committed notebook (:func:`tests.claims.compare`: glued numbers and checked outputs at the
precision the book shows them, words exactly). Not collected by the unit tests (its name does not
start with ``test_``).
"""
import json
import os

import pytest

from tests import claims, reexecute

CONFIGS = reexecute.configurations()
PATHS = {p.stem: p for p in reexecute.NOTEBOOKS}
STEMS = list(PATHS)


#: Real changes the comparison must catch: chapter 6 run with one setting changed.
_DESIGN = ("import dataclasses as _dc\nfrom ehlib import designs as _designs\n"
           "_designs.DESIGNS['learning'] = _dc.replace(_designs.DESIGNS['learning'], {})\n")
CHANGES = {
    "learning step 0.5 -> 0.4": _DESIGN.format("steps=((0.4, 0.1), (0.3, 0.05))"),
    "model order 2 -> 3": _DESIGN.format("order=3"),
    "seed 0 -> 1": ("import ehlib.procedure as _procedure\n_reproduce = _procedure.reproduce\n"
                    "_procedure.reproduce = lambda *a, seed=0, **k: _reproduce(*a, seed=seed + 1, **k)\n"),
}
CHANGED = PATHS["06-first-iteration"]


@pytest.fixture(scope="session")
def executed():
    own = next(iter(CONFIGS.values()))
    extra = [(f"changed: {name}", own, CHANGED, code) for name, code in CHANGES.items()]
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
    problems, compared = claims.compare(stem, committed, fresh, shown)
    print(f"{stem} under {config}: {compared} claims compared, {seconds:.0f} s")
    assert compared > 0, f"{stem}: nothing to compare"
    assert not problems, (f"{stem} under {config} ({CONFIGS[config]}): {len(problems)} of "
                          f"{compared} claims differ from the committed notebook:\n  "
                          + "\n  ".join(problems))


@pytest.mark.parametrize("change", list(CHANGES))
def test_a_changed_setting_fails_the_comparison(executed, shown, change):
    """The tolerances are not so wide that a real change passes: chapter 6 with one setting
    changed differs from the committed chapter in its claims (or, for a change that breaks the
    design, no longer executes: with order 3 the learning drives the rig out of its range, and
    the chapter's Figure 5 has no result to show)."""
    fresh, seconds, error = executed[(f"changed: {change}", CHANGED.stem)]
    if change.startswith("model order") and error is not None:
        assert "learning_result" in error, error[-2000:]      # Figure 5's cell, nothing earlier
        print(f"{change}: chapter 6 no longer executes ({error.strip().splitlines()[-1][:120]})")
        return
    assert error is None, f"chapter 6 with {change} failed to execute:\n{error[-2000:]}"
    committed = json.loads(CHANGED.read_text())
    problems, compared = claims.compare(CHANGED.stem, committed, fresh, shown)
    print(f"{change}: {len(problems)} of {compared} claims of chapter 6 differ: {problems[:3]}")
    assert problems, f"{change}: chapter 6 still claims what it claimed"


def test_both_configurations_were_run():
    if os.environ.get("EHLIB_FP_CONFIGS") == "own":
        pytest.skip("EHLIB_FP_CONFIGS=own: the second configuration was not asked for")
    assert len(CONFIGS) == 2
