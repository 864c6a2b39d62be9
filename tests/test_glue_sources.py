"""Every number a page glues from a study says where it came from, and still is what that
source gives (issue 40): :func:`ehlib.report.tables.glue_from` glues ``<name>__from``
(``study | query | column | statistic | scale``) beside each number. Here each is re-read from
the committed study, and a name that states an iteration, a rung of the ladder or a rig must
have a query that selects the same: the sentence and its data say the same thing."""
import ast
import json
import re

import pytest

from ehlib.report import tables
from ehlib.rig.params import rig_variants
from ehlib.studies.kinds import RUNGS
from tests import claims
from tests.reexecute import NOTEBOOKS

#: What a glued name may state, and what its query must then contain.
ITERATIONS = {r"(?:^|_)it1(?:_|$)": "iteration 1", r"(?:^|_)it2(?:_|$)": "iteration 2"}
RUNG_TOKENS = {rung.replace("-", "_"): rung for rung in RUNGS}
RIG_TOKENS = {rig.replace("-", "_"): rig for rig in rig_variants()}


def sources(path):
    """``(name, value, (study, query, column, statistic, scale))`` of each sourced glue."""
    glue, _ = claims.claims(json.loads(path.read_text()))
    out = []
    for name, text in glue.items():
        if not name.endswith(tables.SOURCE):
            continue
        base = name[:-len(tables.SOURCE)]
        study, query, column, statistic, scale = (p.strip() for p in
                                                  ast.literal_eval(text).split(" | "))
        text = glue[base].strip()              # "inf" (no result) is a name to literal_eval
        value = float(text) if text in ("inf", "-inf", "nan") else ast.literal_eval(text)
        out.append((base, value, (study, query, column, statistic, float(scale))))
    return out


def mismatches(name, query, column=""):
    """What ``name`` states that ``query`` does not select (an iteration may be stated by the
    column instead: ``it1_ratio_median`` of a summary with one row per rung)."""
    out = []
    for pattern, stage in ITERATIONS.items():
        if re.search(pattern, name) and stage not in query and not re.search(pattern, column):
            out.append(stage)
    for token, rung in RUNG_TOKENS.items():
        if re.search(rf"(?:^|_){token}(?:_|$)", name) and f"'{rung}'" not in query:
            out.append(rung)
    for token, rig in RIG_TOKENS.items():
        if re.search(rf"(?:^|_){token}(?:_|$)", name) and f"'{rig}'" not in query:
            out.append(rig)
    return out


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.name for p in NOTEBOOKS])
def test_every_sourced_number_is_what_its_source_gives_and_says_what_it_selects(path):
    problems = []
    for name, value, (study, query, column, statistic, scale) in sources(path):
        fresh = tables.sourced(study, query, column, statistic, scale)
        if not (fresh == value or abs(fresh - value) <= 1e-5 * max(abs(fresh), 1e-12)):
            problems.append(f"{name}: glued {value}, its source gives {fresh}")
        said = mismatches(name, query, column)
        if said:
            problems.append(f"{name} says {', '.join(said)}; its query selects {query!r}")
    assert not problems, "\n".join(problems)


def test_the_check_catches_a_name_against_its_query():
    assert mismatches("ladder_nf400_it1_radius", "rung == 'noise-free-400' & stage == 'iteration 2'") \
        == ["iteration 1"]
    assert mismatches("r1_sized", "rig == 'as-built'") == ["sized"]
    assert not mismatches("exact_it2_rms", "rung == 'exact' & stage == 'iteration 2'")
    assert not mismatches("ladder_exact_it1", "rung == 'exact'", "it1_ratio_median")
    assert mismatches("ladder_exact_it1", "rung == 'exact'", "it2_ratio_median") == ["iteration 1"]
