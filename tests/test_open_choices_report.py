"""The open-choices report (ehlib.report.open_choices) on small synthetic summaries."""
import pandas as pd
import pytest

from ehlib.report import open_choices
from ehlib.studies import kinds


def _summary(kept):
    """A screening summary: ``choice -> kept`` on two cells each."""
    return pd.DataFrame([{"seeds": "screen", "choice": c, "rig": rig, "scheduling": "output",
                          "kept": k} for c, k in kept.items() for rig in ("as-built", "sized")])


def test_the_best_choices_are_single_choices_one_a_setting():
    combined = list(kinds.COMBINED)[0]
    summary = _summary({combined: 0.5, "m=1": 0.6, "m=4": 0.65, "scalings 5-100%": 0.9,
                        "no gate": 0.1, "as written": 0.95, "offline 20 revolutions": 0.92,
                        "online 600 revolutions": 0.97})
    # the combination and no gate rank first but are not single choices; m=4 shares m=1's
    # setting
    assert open_choices.best_choices(summary) == ["m=1", "scalings 5-100%",
                                                  "offline 20 revolutions"]


def test_the_best_choices_need_a_screening():
    with pytest.raises(ValueError, match="summary"):
        open_choices.best_choices(_summary({"m=1": 0.6}).assign(seeds="judge"))
