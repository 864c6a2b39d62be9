"""The Examples sections of the public API run as doctests (issue #14).

Each example imports what it uses (``import numpy as np`` included), so the doctests run with an
empty namespace (``extraglobs`` is not needed); ELLIPSIS and NORMALIZE_WHITESPACE are the only
option flags.
"""
import doctest
import importlib
import importlib.util

import pytest

import ehlib

#: Every module of every layer, as the layers' __init__ files list them; the engineer's layers
#: (core, files, deploy) must hold examples in each module.
LAYERS = [importlib.import_module(f"ehlib.{layer}") for layer in ehlib.__all__]
MODULES = [f"{layer.__name__}.{m}" for layer in LAYERS for m in layer.__all__
           if importlib.util.find_spec(f"{layer.__name__}.{m}") is not None]
PUBLIC_API = ("ehlib.core.", "ehlib.files.", "ehlib.deploy.")

#: Public objects whose docstring must hold at least one example.
DOCUMENTED = {
    "ehlib.core.ident": ["fit_arx", "fit_periodic_arx", "prediction_error_stats", "ARXModel",
                    "ARXModel.to_tf", "PeriodicARXModel", "held_uniform", "estimate_delay"],
    "ehlib.core.repetitive": ["RepetitiveController", "run_repetitive", "feedforward",
                         "tracking_metrics", "zpetc"],
    "ehlib.core.lifted": ["lifted_stability", "monodromy"],
    "ehlib.core.learning": ["lifted_operator", "NormOptimalILC", "run_learning", "simulate_on_model",
                       "step_schedule", "OnlineLearning"],
    "ehlib.core.evaluation": ["Evaluation", "evaluate_input", "accept"],
    "ehlib.core.fixed_point": ["quantised"],
    "ehlib.deploy.runtime": ["Runtime"],
    "ehlib.files.logs": ["read_log", "read_table", "repeat_share"],
    "ehlib.core.nominal": ["periodic_mean", "Nominal"],
    "ehlib.core.structure_by_prediction": ["choose_by_prediction", "fit_without",
                                         "degrees_of_b"],
    "ehlib.core.validation": ["validate", "fit_percent", "free_run"],
    "ehlib.core.stability": ["verdict", "radius_text", "repetitive_radius", "learning_radius"],
    "ehlib.files.controller_files": ["StoredController"],
    "ehlib.deploy.export": ["integer_table", "export"],
    "ehlib.core.checks": ["integer", "number", "instance", "callable_"],
}

FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE


@pytest.mark.parametrize("name", MODULES)
def test_module_doctests_pass(name):
    module = importlib.import_module(name)
    # globs={} : an example may use only what it imports itself, not the module's globals
    finder = doctest.DocTestFinder()
    runner = doctest.DocTestRunner(optionflags=FLAGS)
    for test in finder.find(module, name, globs={}):
        runner.run(test)
    result = runner.summarize(verbose=False)
    if name.startswith(PUBLIC_API):
        assert result.attempted > 0, f"{name}: no doctest examples found"
    assert result.failed == 0, f"{name}: {result.failed} of {result.attempted} examples failed"


@pytest.mark.parametrize("name", MODULES)
def test_testmod_finds_and_passes_the_examples(name):
    """The same examples through ``doctest.testmod``, the way ``python -m doctest`` runs them."""
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=FLAGS)
    assert result.failed == 0
    assert result.attempted > 0 or not name.startswith(PUBLIC_API)


@pytest.mark.parametrize("name, qualname",
                         [(m, q) for m, names in DOCUMENTED.items() for q in names])
def test_public_api_has_numpydoc_sections_and_an_example(name, qualname):
    obj = importlib.import_module(name)
    for part in qualname.split("."):
        obj = getattr(obj, part)
    doc = obj.__doc__ or ""
    assert "Examples\n" in doc and ">>> " in doc, f"{qualname}: no Examples section"
    assert "Parameters\n" in doc, f"{qualname}: no Parameters section"
    if not isinstance(obj, type):          # every listed function validates its arguments
        assert "Returns\n" in doc, f"{qualname}: no Returns section"
        assert "Raises\n" in doc, f"{qualname}: no Raises section"
    examples = doctest.DocTestParser().get_examples(doc)
    assert examples, f"{qualname}: the Examples section holds no example"
