"""ehlib: identification and repetitive control of an electrohydraulic actuator as a linear
periodic system, with a physics-based simulated rig that stands in for the hardware.

The package is in layers; a layer imports only the layers below it (``make test`` checks it):

* :mod:`ehlib.core` -- any periodic machine: identification (eqs. 9-14), the repetitive
  controller (eq. 15), the lifted stability test (eq. 16), learning, evaluation; no rig, no
  files, no plots;
* :mod:`ehlib.files` -- one CSV reader; logs, model files, nominal files, controller files;
* :mod:`ehlib.deploy` -- a controller as a real-time target runs it: the runtime and the export
  to C, JSON and CSV;
* :mod:`ehlib.rig.simulator` -- the simulated rig (physics, inner loop, parameters, cam, variants): the
  only door is :class:`ehlib.rig.simulator.Rig`;
* :mod:`ehlib.experiments` -- the paper's procedure on the rig: designs, the baseline, the
  iterations;
* :mod:`ehlib.studies.jobs` -- many seeds, variants and designs, as jobs on the Dask engine;
* :mod:`ehlib.report` -- figures, tables, prose made from numbers, the claims ledger;
* :mod:`ehlib.cli` -- ``python -m ehlib``: the book's experiments and your own machine's job.

Importing a layer loads none of its modules: ``from ehlib.core import ident``.

A short top-level API for a page or your own script, loaded only when a name is first used
(PEP 562), as python-control and pysindy expose theirs::

    import ehlib as eh
    rig = eh.Rig(seed=0)
    model = eh.fit_periodic_arx(du, dy, period=200, na=2, nb=2, delay=4)
    controller = eh.RepetitiveController(model)
    print(eh.lifted_stability(controller).spectral_radius)

:data:`API` lists those names and the module each comes from; the modules of the flat package
before the layers (``from ehlib import ident``, ``ehlib.repetitive``) are found too
(:data:`MODULES`).
"""
import importlib

__all__ = ["core", "files", "deploy", "rig", "experiments", "studies", "report", "cli"]
__version__ = "0.1.0"

#: The top-level names: name -> the module that defines it.
API = {
    # the rig and the paper's procedure
    "Rig": "ehlib.rig.simulator", "reference": "ehlib.rig.cam", "run_baseline": "ehlib.experiments.baseline",
    "reproduce": "ehlib.experiments.procedure", "design": "ehlib.experiments.designs",
    "DESIGNS": "ehlib.experiments.designs", "perturbation_experiment": "ehlib.experiments.iteration",
    "identify_periodic": "ehlib.experiments.iteration", "run_iteration": "ehlib.experiments.iteration",
    # identification, eqs. (9)-(14)
    "held_uniform": "ehlib.core.ident", "fit_arx": "ehlib.core.ident",
    "fit_periodic_arx": "ehlib.core.ident", "estimate_delay": "ehlib.core.ident",
    "prediction_error_stats": "ehlib.core.ident", "ARXModel": "ehlib.core.ident",
    "PeriodicARXModel": "ehlib.core.ident", "periodic_mean": "ehlib.core.nominal",
    # control, eqs. (15)-(16)
    "RepetitiveController": "ehlib.core.repetitive", "run_repetitive": "ehlib.core.repetitive",
    "feedforward": "ehlib.core.repetitive", "model_plant": "ehlib.core.repetitive",
    "rig_deviation_plant": "ehlib.core.repetitive", "tracking_metrics": "ehlib.core.repetitive",
    "learning_gain": "ehlib.core.repetitive", "point_learning_gains": "ehlib.core.repetitive",
    "lifted_stability": "ehlib.core.lifted", "repetitive_fixed_point": "ehlib.core.lifted",
    "plant_radius": "ehlib.core.lifted",
    # learning, beyond the paper
    "lifted_operator": "ehlib.core.learning", "NormOptimalILC": "ehlib.core.learning",
    "OnlineLearning": "ehlib.core.learning", "run_learning": "ehlib.core.learning",
    "harmonic_basis": "ehlib.core.learning",
    # evaluation, files, a controller in service
    "evaluate_input": "ehlib.core.evaluation", "accept": "ehlib.core.evaluation",
    "read_log": "ehlib.files.logs", "save_model": "ehlib.files.model_files",
    "load_model": "ehlib.files.model_files", "load_controller": "ehlib.deploy.runtime",
}
#: The flat package's modules before the layers, where they now are.
MODULES = {
    "ident": "ehlib.core.ident", "repetitive": "ehlib.core.repetitive",
    "lifted": "ehlib.core.lifted", "learning": "ehlib.core.learning",
    "stability": "ehlib.core.stability", "evaluation": "ehlib.core.evaluation",
    "nominal": "ehlib.core.nominal", "validation": "ehlib.core.validation",
    "harmonics": "ehlib.core.harmonics", "checks": "ehlib.core.checks",
    "elementary": "ehlib.core.elementary", "logs": "ehlib.files.logs",
    "model_io": "ehlib.files.model_files", "controller_file": "ehlib.files.controller_files",
    "export": "ehlib.deploy.export", "cam": "ehlib.rig.cam", "hydraulics": "ehlib.rig.hydraulics",
    "inner_loop": "ehlib.rig.inner_loop", "params": "ehlib.rig.params", "modes": "ehlib.rig.modes",
    "baseline": "ehlib.experiments.baseline", "iteration": "ehlib.experiments.iteration",
    "designs": "ehlib.experiments.designs", "procedure": "ehlib.experiments.procedure",
    "plots": "ehlib.report.plots", "tables": "ehlib.report.tables",
    "ledger": "ehlib.report.ledger", "paper": "ehlib.report.paper",
}


def __getattr__(name):
    if name in API:
        value = getattr(importlib.import_module(API[name]), name)
    elif name in MODULES:
        value = importlib.import_module(MODULES[name])
    else:
        raise AttributeError(f"module 'ehlib' has no attribute {name!r} (its names: "
                             f"ehlib.API, its modules: ehlib.MODULES and the layers "
                             f"{', '.join(__all__)})")
    globals()[name] = value                    # found once, then an attribute
    return value


def __dir__():
    return sorted(set(globals()) | set(API) | set(MODULES) | set(__all__))
