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
"""

__all__ = ["core", "files", "deploy", "rig", "experiments", "studies", "report", "cli"]
__version__ = "0.1.0"
