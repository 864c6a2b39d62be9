"""``import ehlib as eh`` (issue 40): the short top-level API the pages use, loaded only when a
name is first used (PEP 562), and the flat package's module names of before the layers."""
import subprocess
import sys

import pytest

import ehlib


@pytest.mark.parametrize("name", sorted(ehlib.API))
def test_every_top_level_name_is_the_one_its_module_defines(name):
    import importlib

    assert getattr(ehlib, name) is getattr(importlib.import_module(ehlib.API[name]), name)


def test_the_old_module_names_are_the_layers_modules():
    from ehlib import ident, repetitive

    assert ident is sys.modules["ehlib.core.ident"] and repetitive.__name__ == "ehlib.core.repetitive"
    assert all(getattr(ehlib, m).__name__ == path for m, path in ehlib.MODULES.items())


def test_importing_ehlib_loads_none_of_its_modules_and_a_wrong_name_says_where_to_look():
    code = ("import sys, ehlib; print(sorted(m for m in sys.modules if m.startswith('ehlib.')));"
            "print('numpy' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True).stdout
    assert out.split("\n")[:2] == ["[]", "False"]
    with pytest.raises(AttributeError, match="ehlib.API"):
        ehlib.no_such_name
    assert "Rig" in dir(ehlib) and "core" in dir(ehlib)
