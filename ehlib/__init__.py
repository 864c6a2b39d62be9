"""ehlib: identification and repetitive control of an electrohydraulic actuator as a linear
periodic system, with a physics-based simulated rig that stands in for the hardware.

The library core (:mod:`ehlib.ident`, :mod:`ehlib.repetitive`, :mod:`ehlib.lifted`,
:mod:`ehlib.learning`, with :mod:`ehlib.logs` and :mod:`ehlib.model_io` for logs and model files)
imports nothing of the simulated rig: ``ehlib.Rig`` is loaded only when it is asked for.
"""

__all__ = ["Rig"]
__version__ = "0.1.0"


def __getattr__(name):
    if name == "Rig":
        from .rig import Rig

        return Rig
    raise AttributeError(f"module 'ehlib' has no attribute {name!r}")
