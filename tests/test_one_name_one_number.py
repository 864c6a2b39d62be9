"""One name, one number: a quantity glued in more than one chapter has one value.

Every chapter glues the numbers its prose shows (``ehlib.report.tables.glue_numbers``). Where two chapters
glue the same name, a reader comparing them expects the same quantity, so the values must be equal;
two measurements of one quantity that differ (another window, another run, quasi-static against
tracked) must be glued under distinct names, and the prose says which is which. The committed
notebooks are the record a reader sees (the re-execution test keeps them fresh)."""
import ast
import json
from collections import defaultdict

from tests import claims
from tests.reexecute import NOTEBOOKS


def _value(text):
    """A glued record as a value: 18 and 18.0 are one number, a string is itself."""
    try:
        return ast.literal_eval(text)
    except (ValueError, SyntaxError):
        return text


def glued_by_name():
    """``name -> {notebook stem: glued value}`` over every notebook of the book."""
    names = defaultdict(dict)
    for path in NOTEBOOKS:
        glue, _ = claims.claims(json.loads(path.read_text()))
        for name, text in glue.items():
            names[name][path.stem] = _value(text)
    return names


def shared(names):
    return {name: where for name, where in names.items() if len(where) > 1}


def test_every_quantity_glued_in_more_than_one_chapter_has_one_value():
    listed = shared(glued_by_name())
    print(f"{len(listed)} quantities are glued in more than one chapter:")
    for name, where in sorted(listed.items()):
        print(f"  {name}: " + ", ".join(f"{stem} = {value}" for stem, value in where.items()))
    differ = {name: where for name, where in listed.items() if len(set(where.values())) > 1}
    assert not differ, ("glued under one name with different values (give each measurement its "
                        f"own name and say in the prose which it is): {differ}")
    assert listed                   # the book does share quantities between chapters


def test_the_check_finds_a_name_glued_with_two_values():
    names = {"nominal_cycles": {"04-periodic-identification": 60, "06-first-iteration": 100},
             "delay": {"03-problem-formulation": 4, "04-periodic-identification": 4.0},
             "alone": {"02-system-description": 1}}
    listed = shared(names)
    assert set(listed) == {"nominal_cycles", "delay"}
    assert [n for n, w in listed.items() if len(set(w.values())) > 1] == ["nominal_cycles"]
