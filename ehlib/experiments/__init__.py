"""The paper's procedure on the rig: the named designs and their strategies, the time-invariant
baseline, the iterations (identify, design, check, run, accept) and Table 1."""

__all__ = ["exact", "methods", "designs", "structure_by_control", "baseline", "iteration", "procedure"]
