"""A family of controllers over speeds as a file: what ``python -m ehlib family`` writes and
``export``, ``check`` and :func:`ehlib.deploy.runtime.load_controller` read.

Each member is a controller file's content (:mod:`ehlib.files.controller_files`, its own
checksum kept), designed at one speed in revolutions a second, on logs taken in the angle
domain (one sample at each of the encoder's N points a revolution). The runtime schedules
between them by the speed it is given (``ehlib_set_speed``): with ``"interpolate"`` every table
is interpolated linearly between the two members around the speed, with ``"nearest"`` the
nearer member's tables are used. Outside the members' speeds it says so in its status and, as
the file's ``outside`` says, keeps the nearer end member running (``"nearest"``, the default in
table mode) or falls back to that member's nominal input (``"fallback"``, the default in plug-in
mode: a zero correction, the machine's own controller alone; a file of before the field). Every member has the same period,
law, Q filter, bounds, mode and ramp; members interpolated have the same preview L and
weights' width too, while with ``"nearest"`` each member runs its own (members of unequal order
or delay, as ``fit --order auto --delay auto`` may choose at different speeds). The file is a JSON object::

    {"format": "ehlib-controller-family", "version": 1, "schedule": "interpolate" | "nearest",
     "speeds": [v_1, ..., v_M] (increasing), "members": [controller, ...],
     "outside": "nearest" | "fallback",
     "checks": {...the speeds across which the scheduled loop was found stable...},
     "checksum": "sha256:..."}
"""
from __future__ import annotations

import json
import math
import pathlib
from dataclasses import dataclass, field

from .controller_files import (ControllerFileError, StoredController, checksum, write_json,
                               controller_from_dict, controller_to_dict)

FORMAT = "ehlib-controller-family"
VERSION = 1
SCHEDULES = ("interpolate", "nearest")
#: Outside the members' speeds: the nearer end member runs on (``nearest``), or its nominal
#: input alone (``fallback``: in plug-in mode a zero correction, the machine's own controller).
OUTSIDE = ("nearest", "fallback")


@dataclass
class ControllerFamily:
    """Controllers designed at several speeds, scheduled between by the speed (module
    docstring).

    Parameters
    ----------
    speeds : sequence of float
        The members' speeds, revolutions a second, increasing, at least two.
    members : sequence of StoredController
        One controller a speed, of one structure.
    schedule : {"interpolate", "nearest"}, optional
        Between members: interpolate their tables (default) or take the nearer member's.
    outside : {"nearest", "fallback"}, optional
        Outside the members' speeds (:data:`OUTSIDE`; default: ``"fallback"`` for plug-in
        members, ``"nearest"`` for tables).
    checks : dict, optional
        What ``family`` found of the scheduled loop between the speeds
        (:func:`ehlib.core.robustness.scheduled_radii`).

    Attributes
    ----------
    period : int
        The period N, points a period.

    Raises
    ------
    ValueError
        Fewer than two members, speeds not positive and increasing, members of different
        structure (period, law, Q filter, bounds, mode, ramp; with ``"interpolate"`` L and
        width too), an unknown schedule.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.files.controller_files import StoredController
    >>> from ehlib.files.family_files import ControllerFamily
    >>> z = np.zeros(4)
    >>> slow = StoredController("learning", z + 1, z, z, z, np.zeros((4, 0)), L=0, q_order=0)
    >>> fast = StoredController("learning", z + 2, z, z, z, np.zeros((4, 0)), L=0, q_order=0)
    >>> ControllerFamily([10.0, 20.0], [slow, fast]).period
    4
    """

    speeds: tuple
    members: list
    schedule: str = "interpolate"
    checks: dict = field(default_factory=dict)
    outside: str | None = None

    def __post_init__(self):
        if self.schedule not in SCHEDULES:
            raise ValueError(f"schedule: expected one of {', '.join(SCHEDULES)}, got "
                             f"{self.schedule!r}")
        members = list(self.members)
        if len(members) < 2 or not all(isinstance(m, StoredController) for m in members):
            raise ValueError("members: expected two or more StoredControllers")
        try:
            speeds = tuple(float(v) for v in self.speeds)
        except (TypeError, ValueError):
            raise ValueError(f"speeds: expected numbers, got {self.speeds!r}") from None
        if len(speeds) != len(members):
            raise ValueError(f"speeds: {len(speeds)} speeds for {len(members)} members")
        if not all(math.isfinite(v) and v > 0 for v in speeds) \
                or any(b <= a for a, b in zip(speeds, speeds[1:])):
            raise ValueError(f"speeds: expected positive, increasing speeds, got {speeds}")
        first = members[0]
        shared = ("period", "law", "q_order", "bounds", "mode", "ramp_periods")
        if self.schedule == "interpolate":
            shared += ("L", "width")
        for v, m in zip(speeds[1:], members[1:]):
            for name in shared:
                if getattr(m, name) != getattr(first, name):
                    raise ValueError(f"members: the member at {v:g} rev/s has {name} "
                                     f"{getattr(m, name)!r}, the one at {speeds[0]:g} rev/s "
                                     f"{getattr(first, name)!r}: "
                                     + ("interpolated tables need one structure (order, "
                                        "delay): schedule 'nearest' runs each member's own"
                                        if name in ("L", "width") else
                                        "design every member with the same structure of "
                                        "--q-order, --bounds, --mode and --ramp"))
        self.speeds, self.members = speeds, members
        if self.outside is None:
            self.outside = "fallback" if first.mode == "plug-in" else "nearest"
        if self.outside not in OUTSIDE:
            raise ValueError(f"outside: expected one of {', '.join(OUTSIDE)}, got "
                             f"{self.outside!r}")

    @property
    def period(self):
        return self.members[0].period


def family_to_dict(family):
    """The file's content of ``family`` as a dict, with its checksum."""
    if not isinstance(family, ControllerFamily):
        raise ValueError(f"family: expected a ControllerFamily, got {type(family).__name__}")
    data = {"format": FORMAT, "version": VERSION, "schedule": family.schedule,
            "speeds": list(family.speeds),
            "members": [controller_to_dict(m) for m in family.members],
            "checks": dict(family.checks), "outside": family.outside}
    data["checksum"] = checksum(data)
    return data


def save_family(family, path):
    """Write ``family`` to ``path`` (JSON; the folder made if it is missing); returns the path.

    Parameters
    ----------
    family : ControllerFamily
        The family.
    path : str or pathlib.Path
        The file.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    ValueError
        ``family`` of another type.
    """
    return write_json(family_to_dict(family), path)


def is_family(path):
    """True when ``path`` is a JSON file whose format is a family's (False for anything else,
    a missing file included: the reader then says what it is)."""
    if not isinstance(path, (str, pathlib.PurePath)):
        raise ValueError(f"path: expected a file name, got {type(path).__name__}")
    try:
        data = json.loads(pathlib.Path(path).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return False
    return isinstance(data, dict) and data.get("format") == FORMAT


def load_family(path):
    """The :class:`ControllerFamily` of a file written by :func:`save_family`, every member and
    the checksum checked.

    Parameters
    ----------
    path : str or pathlib.Path
        The family file.

    Returns
    -------
    ControllerFamily

    Raises
    ------
    ControllerFileError
        (a ``ValueError``) naming the file and the field: missing, not JSON, not a family, a
        newer version, a member that is not a valid controller, members of different
        structure, a checksum that does not match.
    """
    path = pathlib.Path(path)
    source = str(path)
    if not path.is_file():
        raise ControllerFileError(f"path: no family file at {source}")
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ControllerFileError(f"{source}: not a family file (not JSON: {exc})") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise ControllerFileError(f"{source}: not an ehlib controller family")
    version = data.get("version")
    if isinstance(version, bool) or not isinstance(version, int) or not 1 <= version <= VERSION:
        raise ControllerFileError(f"{source}: version: expected 1..{VERSION}, got {version!r}")
    members = data.get("members")
    if not isinstance(members, list):
        raise ControllerFileError(f"{source}: members: expected a list of controllers")
    loaded = [controller_from_dict(m, f"{source}: members[{i}]") for i, m in enumerate(members)]
    try:
        family = ControllerFamily(speeds=data.get("speeds"), members=loaded,
                                  schedule=data.get("schedule"),
                                  checks=dict(data.get("checks") or {}),
                                  outside=data.get("outside", "fallback"))
    except ValueError as exc:
        raise ControllerFileError(f"{source}: {exc}") from None
    if data.get("checksum") != checksum(data):
        raise ControllerFileError(f"{source}: checksum: does not match: the file was changed "
                                  f"after `family` wrote it (edited by hand?); make it again")
    return family


def member_weights(family, speed):
    """``(lo, hi, a)``: the members around ``speed`` and the weight of ``hi`` (the runtime's
    schedule, module docstring), or None outside the family's speeds.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.files.controller_files import StoredController
    >>> from ehlib.files.family_files import ControllerFamily, member_weights
    >>> z = np.zeros(4)
    >>> c = StoredController("learning", z + 1, z, z, z, np.zeros((4, 0)), L=0, q_order=0)
    >>> member_weights(ControllerFamily([10.0, 20.0], [c, c]), 12.5)
    (0, 1, 0.25)
    """
    if not isinstance(family, ControllerFamily):
        raise ValueError(f"family: expected a ControllerFamily, got {type(family).__name__}")
    return schedule_of(family.speeds, family.schedule, speed)


def schedule_of(speeds, schedule, speed):
    """``(lo, hi, a)`` of :func:`member_weights` from the speeds themselves (as the runtimes
    compute it: the first pair whose upper speed is not below ``speed``)."""
    if schedule not in SCHEDULES:
        raise ValueError(f"schedule: expected one of {', '.join(SCHEDULES)}, got {schedule!r}")
    v = float(speed)
    if not (math.isfinite(v) and speeds[0] <= v <= speeds[-1]):
        return None
    i = 0
    while i < len(speeds) - 2 and v > speeds[i + 1]:
        i += 1
    a = (v - speeds[i]) / (speeds[i + 1] - speeds[i])
    if schedule == "nearest":
        nearest = i + 1 if a > 0.5 else i
        return nearest, nearest, 0.0
    return i, i + 1, a
