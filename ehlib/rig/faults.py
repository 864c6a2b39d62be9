"""What a run on the rig can end in that is a result, not a bug: a command beyond the range the
rig accepts, the piston on its end stop, a diverged simulation. Plain exception classes, so that
a method can catch them without loading the simulator."""
from __future__ import annotations


class OutOfRange(ValueError):
    """A command beyond the range the rig accepts (a ``ValueError`` naming ``in_xam``)."""


class RigFault(RuntimeError):
    """The rig left its working range while running: the piston on its end stop, or the
    simulation diverged. The run is not valid; :meth:`Rig.reset` brings the rig back to rest."""


#: What a design can do to the rig that is a result, not a bug: a command beyond its range, the
#: piston on its end stop, a diverged simulation.
RIG_FAULTS = (OutOfRange, RigFault)
