"""ehlib: identification and repetitive control of an electrohydraulic actuator as a linear
periodic system, with a physics-based simulated rig that stands in for the hardware."""
from .rig import Rig

__all__ = ["Rig"]
__version__ = "0.1.0"
