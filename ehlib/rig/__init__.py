"""The simulated rig that stands in for the hardware: physics, inner loop, parameters, the cam
and the named variants. The algorithms see only :class:`ehlib.rig.simulator.Rig`."""

__all__ = ["params", "hydraulics", "inner_controllers", "inner_loop", "faults", "simulator",
           "linearisation", "cam", "modes", "variant_facts"]
