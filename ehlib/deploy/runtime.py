"""A controller file's controller run point by point, as the exported C runs it.

:class:`Runtime` is the Python twin of the C that :mod:`ehlib.deploy.export` writes: the same
arithmetic, term by term in the same order, on the tables of a controller file
(:mod:`ehlib.files.controller_files`) or of a family of them over speeds
(:mod:`ehlib.files.family_files`); :func:`load_controller` reads either into one.

What a machine in service needs beside the law (issue 35):

* **the encoder's point.** :meth:`Runtime.step_at` takes the point 0 .. N-1 the sample was taken
  at; :meth:`Runtime.step` counts samples instead (the point it expects next). Let j be the
  point expected next. A point s ahead of it (1 <= s <= N/2: points skipped) first steps the
  s skipped points blind (the error held at its last measured value, their commands not
  returned), then this one: the memory stays on the encoder's points. A point behind it
  (repeated, or out of order) changes nothing: it returns the command computed last for that
  point. Either sets :data:`POINT_IRREGULAR`. A point >= N is taken modulo N (and flagged).
* **a watchdog.** The RMS error of each period (over the points measured in it) is compared
  with the file's threshold, ``k`` times the nominal input's error with the sensor's noise on
  top (:attr:`ehlib.files.controller_files.StoredController.threshold`; ``k`` 1.5 by default):
  two periods above it in a row latch :data:`WATCHDOG`, and from then on the command is the
  nominal input alone, until :meth:`Runtime.rearm` or :meth:`Runtime.init`.
* **a measurement that is not finite** sets :data:`SENSOR` and is stepped as a point skipped
  is (its error held at the last one measured, the law's command returned: one lost sample
  does not move the command to another table); the file's ``sensor_faults`` of them within
  one period latch :data:`WATCHDOG` as above (a sensor that keeps failing).
* **input limits.** With bounds the command is clamped to them (:data:`CLAMPED`), and the
  repetitive memory keeps what was applied (anti-windup).
* **speed.** A family schedules between its members by :meth:`Runtime.set_speed`
  (interpolating their tables, or taking the nearer member's, as the file says). Outside its
  speeds :data:`SPEED_OUT_OF_RANGE` is set and the nearer end member runs on, or (the file's
  ``outside`` "fallback", and until a speed is set) the command is that member's nominal input
  with the correction memory cleared. A controller of one speed ignores the speed.

* **the input applied** (issue 41). :meth:`Runtime.applied` tells it what the plant received
  for the last command (after the machine's limits; in plug-in mode the correction received):
  the repetitive memory keeps that (anti-windup) and :data:`INPUT_LIMITED` is set.
* **recovery.** A trip latches the fallback (in table mode the nominal input, in plug-in mode a
  zero correction: the machine's own controller alone) until :meth:`Runtime.rearm`, which is
  safe once the status has :data:`REARM_SAFE` (the last whole period under the fallback was
  healthy); it restores the memory of the last period that passed the watchdog. A trip within
  :data:`PROBATION` periods of a rearm latches until init.
* **the ramp.** The feedforward ramps in over the file's ``ramp_periods`` after init.
* **irregular points** are counted since the last :meth:`Runtime.irregular_points`.
* **unequal members.** A family scheduled ``nearest`` may join members of unequal L and weights'
  width (each member's weights padded with zeros to the widest).

:meth:`Runtime.status` is the sum of the flags (``int ehlib_status(const void *state)``).
"""
from __future__ import annotations

import math

from ..files.controller_files import StoredController, load_controller_file
from ..files.family_files import ControllerFamily, is_family, load_family, schedule_of

#: Status flags (ehlib_status): the watchdog tripped: the fallback alone (latched until
#: :meth:`Runtime.rearm` or init).
WATCHDOG = 1
#: The speed is outside the family's speeds, or not set yet (while it is).
SPEED_OUT_OF_RANGE = 2
#: A point was skipped, repeated or out of order since the count was last read
#: (:meth:`Runtime.irregular_points`).
POINT_IRREGULAR = 4
#: A command was clamped to the bounds since init.
CLAMPED = 8
#: A measurement was not finite since init (held over; ``sensor_faults`` in a period trip the
#: watchdog).
SENSOR = 16
#: The plant received another input than the command (:meth:`Runtime.applied`) since init: a
#: limit of the machine's, or a stuck valve.
INPUT_LIMITED = 32
#: Tripped, and the last whole period under the fallback was healthy (every sample measured, no
#: point irregular, every input applied as commanded): :meth:`Runtime.rearm` is safe. Its error
#: is not judged: under the fallback it is the fallback's (in plug-in mode the machine's own
#: controller's, which may exceed the design's threshold at another speed or under drift).
REARM_SAFE = 64
#: A value told to :meth:`Runtime.applied` within this much of the command, relative to
#: ``1 + |command|``, is the command (the rounding of a total minus the machine's own command).
APPLIED_ROUNDING = 1e-9
#: A trip within this many periods of a rearm latches for good (no :data:`REARM_SAFE` until
#: init): a fault that persists is not rearmed into again and again.
PROBATION = 20
#: The periods above the watchdog's threshold in a row that trip it.
TRIP_PERIODS = 2


class Runtime:
    """A controller (or a family of them) run point by point, as the exported C runs it.

    ``step(measured_output)`` is called once a sample, from point 0 of the period after
    construction or :meth:`init`, with the output measured at that sample (or
    ``step_at(point, measured_output)`` with the encoder's point); it returns the command to
    apply at that sample. For the repetitive law (eq. 15, :mod:`ehlib.files.controller_files`),
    with j = k mod N, the weights W, the preview L and the Q taps q of reach h::

        e(k)     = r[j] - y(k)
        w(k - L) = sum_l W[(k - L) mod N, l] e(k - l)                  (once k >= L)
        u_rep(k) = sum_c q[c] (u_rep + w)(k - N - h + c),  c = 0 .. 2h
        command  = in_nom[j] + (ff[j] + u_rep(k))

    each sum accumulated from its first term to its last, the same additions in the same order
    as :func:`ehlib.core.repetitive.run_repetitive` makes them (with a zero nominal the commands are
    equal to the last bit); samples before the first are zero. The learning law returns
    ``in_nom[j] + ff[j]``. The watchdog, the encoder's point, the bounds and the speed act as
    the module docstring says.

    Parameters
    ----------
    ctrl : ehlib.files.controller_files.StoredController or ehlib.files.family_files.ControllerFamily
        The controller, or a family of them.

    Attributes
    ----------
    k : int
        Samples (points stepped, skipped ones included) since :meth:`init`.

    Raises
    ------
    ValueError
        ``ctrl`` of another type.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.files.controller_files import StoredController
    >>> from ehlib.deploy.runtime import Runtime
    >>> table = np.array([1.0, 2.0, 3.0])
    >>> c = StoredController("learning", table, 0 * table, 0 * table, 0.5 * table,
    ...                      np.zeros((3, 0)), L=0, q_order=0)
    >>> r = Runtime(c)
    >>> [r.step(0.0) for _ in range(4)]       # in_nom + ff, point by point, then again
    [1.5, 3.0, 4.5, 1.5]
    >>> r.step_at(0, 0.0), r.status()         # point 0 again (repeated): its last command
    (1.5, 4)
    >>> r.step_at(2, 0.0)                     # point 1 skipped: stepped blind, then point 2
    4.5
    """

    def __init__(self, ctrl):
        if isinstance(ctrl, ControllerFamily):
            members, self.speeds, self.schedule = ctrl.members, ctrl.speeds, ctrl.schedule
            self.outside = ctrl.outside
        elif isinstance(ctrl, StoredController):
            members, self.speeds, self.schedule = [ctrl], None, "nearest"
            self.outside = "fallback"
        else:
            raise ValueError(f"ctrl: expected a StoredController or a ControllerFamily, got "
                             f"{type(ctrl).__name__}")
        first = members[0]
        self.law, self.mode = first.law, first.mode
        self.N, self.L = first.period, first.L
        self.width = max(m.width for m in members)          # each member's W padded with 0
        self.h = first.q_order
        self.ring = self.N + self.h + 1
        self.q = first.q[::-1].tolist()
        self.bounds = first.bounds
        self.ramp_len = first.ramp_periods * self.N
        self.members = [{"W": [row + [0.0] * (self.width - m.width) for row in m.W.tolist()],
                         "L": m.L, "r": m.reference.tolist(),
                         "u_nom": m.nominal_input.tolist(), "ff": m.feedforward.tolist(),
                         "threshold": m.threshold}
                        for m in members]
        self.sensor_faults = min(m.sensor_faults for m in members)
        self.watchdog = all(m["threshold"] is not None for m in self.members)
        self.init()

    # --- the state ---------------------------------------------------------------------

    def init(self):
        """Back to point 0 with no history and no flag (what ``ehlib_init`` does); a family
        waits for its speed."""
        self.k = 0
        self.since = 0
        self.flags = 0
        self.tripped = False
        self.safe = False
        self.irregular = 0
        self.events = 0
        self.limited = 0
        self.last = None
        self._clear()
        self.cur = [0.0] * self.N
        self.good = None
        self.probation, self.latched = 0, False
        self.sum_sq, self.count, self.over = 0.0, 0, 0
        self.bad = 0
        self.in_range = self.speeds is None
        self.out_of_range = self.speeds is not None
        self._select(0, 0, 0.0)

    def _clear(self):
        self.e = [0.0] * max(self.width, 1)
        self.u_rep = [0.0] * self.ring
        self.w = [0.0] * self.ring

    def _select(self, lo, hi, a):
        """The tables of the members ``lo`` and ``hi`` with ``hi``'s weight ``a``, each entry
        ``(1 - a) x_lo + a x_hi`` as the C computes it (a member's own with one member)."""
        self.lo, self.hi, self.a = lo, hi, a
        one, two = self.members[lo], self.members[hi]
        self.L = one["L"]                          # one L between members interpolated
        if len(self.members) == 1:
            self.r, self.u_nom, self.ff = one["r"], one["u_nom"], one["ff"]
            self.W, self.threshold = one["W"], one["threshold"]
            return

        def mix(x, y):
            return (1.0 - a) * x + a * y

        self.r = [mix(x, y) for x, y in zip(one["r"], two["r"])]
        self.u_nom = [mix(x, y) for x, y in zip(one["u_nom"], two["u_nom"])]
        self.ff = [mix(x, y) for x, y in zip(one["ff"], two["ff"])]
        self.W = [[mix(x, y) for x, y in zip(p, q)] for p, q in zip(one["W"], two["W"])]
        self.threshold = (mix(one["threshold"], two["threshold"]) if self.watchdog else None)

    def set_speed(self, revolutions_per_s):
        """Select the speed (``ehlib_set_speed``): between a family's members their tables
        interpolated (or the nearer member's, as the family's schedule says). Outside their
        speeds (or not a finite number) :data:`SPEED_OUT_OF_RANGE` is set, and, as the family's
        ``outside`` says, the nearer end member runs on (``"nearest"``) or the command is its
        nominal input alone with the correction memory cleared (``"fallback"``: in plug-in
        mode a zero correction, the machine's own controller alone). A controller of one speed
        ignores it."""
        if self.speeds is None:
            return
        v = float(revolutions_per_s)
        chosen = schedule_of(self.speeds, self.schedule, v)
        if chosen is None:
            end = len(self.speeds) - 1 if v == v and v > self.speeds[-1] else 0
            self.out_of_range = True
            if self.outside == "nearest" and v == v:
                self.in_range = True
                self._select(end, end, 0.0)
                return
            if self.in_range:
                self._clear()
            self.in_range = False
            self._select(end, end, 0.0)
            self.sum_sq, self.count, self.over = 0.0, 0, 0
            return
        self.in_range, self.out_of_range = True, False
        self._select(*chosen)

    def status(self):
        """The flags (module docstring) as one integer, what ``ehlib_status`` returns."""
        return (self.flags | (SPEED_OUT_OF_RANGE if self.out_of_range else 0)
                | (POINT_IRREGULAR if self.irregular else 0)
                | (REARM_SAFE if self.tripped and self.safe and not self.latched else 0))

    def irregular_points(self):
        """The points skipped, repeated or out of order since the last call (or init), and
        the count back to 0 (``ehlib_irregular_points``): :data:`POINT_IRREGULAR` is set
        while it is not 0."""
        count, self.irregular = self.irregular, 0
        return count

    def rearm(self):
        """Leave the fallback after a trip (``ehlib_rearm``; call it once the status has
        :data:`REARM_SAFE`): the correction memory is restored by point from the last whole
        period that passed the watchdog (cleared, and the feedforward ramped in again, when
        none did), the error history cleared and the watchdog counted afresh. Returns True
        when it left the fallback (False when it was not tripped)."""
        if not self.tripped:
            return False
        self.tripped, self.safe = False, False
        self.probation = PROBATION
        self.flags &= ~WATCHDOG
        self.over, self.bad = 0, 0
        self.sum_sq, self.count = 0.0, 0
        self.last = None
        self._clear()
        if self.good is None:
            self.since = 0
            self.cur = [0.0] * self.N
            return True
        k, N = self.k, self.N
        for t in range(k - N - self.h, k):
            if t >= 0:
                self.u_rep[t % self.ring] = self.good[t % N]
        self.cur = list(self.good)
        return True

    def applied(self, value):
        """Tell the runtime the input the plant received for the last command returned
        (``ehlib_applied``; in table mode the command after the machine's limits, in plug-in
        mode the correction it received). When it differs from the command by more than rounding
        (:data:`APPLIED_ROUNDING`),
        :data:`INPUT_LIMITED` is set and the repetitive memory keeps what was applied
        (anti-windup); a value that is not finite is ignored but flagged. Without a call the
        runtime takes its command as applied."""
        v = float(value)
        last, self.last = self.last, None
        if last is None:
            return
        slot, j, base, ff, command = last
        if not math.isfinite(v):
            self.flags |= INPUT_LIMITED
            self.limited += 1
            return
        d = v - command
        if d < 0.0:
            d = -d
        if not d > APPLIED_ROUNDING * (1.0 + (command if command >= 0.0 else -command)):
            return                                      # the command, up to rounding
        self.flags |= INPUT_LIMITED
        self.limited += 1
        if self.law == "learning" or slot < 0:          # no memory: the fallback's command
            return
        kept = (v - base) - ff
        self.u_rep[slot] = kept
        self.cur[j] = kept

    # --- one sample --------------------------------------------------------------------

    def step(self, measured_output):
        """The command of this sample from the output measured at it: :meth:`step_at` at the
        point expected next (class docstring)."""
        return self.step_at(self.k % self.N, measured_output)

    def _irregular(self):
        self.irregular += 1
        self.events += 1

    def step_at(self, point, measured_output):
        """The command of the encoder's ``point`` from the output measured there (module
        docstring: a point skipped, repeated or out of order)."""
        if isinstance(point, bool) or int(point) != point or point < 0:
            raise ValueError(f"point: expected an encoder point 0 .. {self.N - 1}, got {point!r}")
        point, N = int(point), self.N
        if point >= N:
            point %= N
            self._irregular()
        y = float(measured_output)
        finite = math.isfinite(y)
        if not finite:
            self.flags |= SENSOR
        ahead = (point - self.k % N) % N
        if ahead > N // 2:                                 # repeated, or out of order
            self._irregular()
            self.last = None
            return self._command_of(point, N - ahead)
        if ahead:
            self._irregular()
        for _ in range(ahead):
            self._boundary()
            self._advance(None)
        self._boundary()
        if not finite:                                     # held over, as a point skipped
            self.bad += 1
            if self.bad >= self.sensor_faults and not self.tripped:
                self.tripped, self.safe = True, False
                self.flags |= WATCHDOG
            return self._advance(None)
        return self._advance(y)

    def _boundary(self):
        """At the first point of a period: the watchdog's verdict on the period before, the
        snapshot of a period that passed it, and (tripped) whether a rearm is safe."""
        if self.k % self.N or self.k == 0:
            return
        healthy = (self.bad == 0 and self.events == 0 and self.limited == 0
                   and self.count > 0)
        if self.tripped:
            self.safe = healthy and self.in_range
        elif self.watchdog and self.in_range and self.count:
            limit = self.threshold
            above = self.sum_sq > limit * limit * self.count
            self.over = self.over + 1 if above else 0
            if self.over >= TRIP_PERIODS:
                self.tripped, self.safe = True, False
                self.flags |= WATCHDOG
                if self.probation:
                    self.latched = True
            elif healthy and not above:
                # the last period that passed: the memory follows the machine's drift, and an
                # older one restored can be worse than the machine's own (on the follower, a
                # rule that kept only periods within 1.5625 of the best restored one 5 to 10
                # periods old, the revolution after the rearm above the machine's own)
                self.good = list(self.cur)
            if self.probation:
                self.probation -= 1
        self.bad, self.events, self.limited = 0, 0, 0
        self.sum_sq, self.count = 0.0, 0

    def _clamped(self, command):
        if self.bounds is None:
            return command
        low, high = self.bounds
        if command < low or command > high:
            self.flags |= CLAMPED
            return low if command < low else high
        return command

    def _ramped(self, j, since):
        """The feedforward of point ``j`` ramped in over the file's ``ramp_periods``:
        ``(since / ramp) ff[j]`` for the first ``ramp`` samples after init."""
        ff = self.ff[j]
        if since < self.ramp_len:
            ff = (since / self.ramp_len) * ff
        return ff

    def _command_of(self, point, back):
        """The command computed last for ``point``, ``back`` samples before the next."""
        if self.tripped or not self.in_range:
            return self._clamped(self.u_nom[point])
        ff = self._ramped(point, self.since - back if self.since >= back else 0)
        if self.law == "learning":
            return self._clamped(self.u_nom[point] + ff)
        kp = self.k - back
        u = self.u_rep[kp % self.ring] if kp >= 0 else 0.0
        return self._clamped(self.u_nom[point] + (ff + u))

    def _advance(self, y):
        """One sample at the point expected: measured (``y``) or blind (None, a point skipped:
        its error held); returns its command."""
        k, N = self.k, self.N
        j = k % N
        since = self.since
        self.k = k + 1
        self.since = since + 1
        self.last = None
        if y is not None:
            error = self.r[j] - y
            self.sum_sq = self.sum_sq + error * error
            self.count += 1
        if self.tripped or not self.in_range:
            if not self.in_range:
                self._clear()
            command = self._clamped(self.u_nom[j])
            self.last = (-1, j, self.u_nom[j], 0.0, command)
            return command
        ff = self._ramped(j, since)
        if self.law == "learning":
            command = self._clamped(self.u_nom[j] + ff)
            self.last = (0, j, self.u_nom[j], ff, command)
            return command
        width, ring = self.width, self.ring
        if y is None:
            error = self.e[(k + width - 1) % width] if k else 0.0
        self.e[k % width] = error
        if k >= self.L:
            kw = k - self.L
            row = self.W[kw % N]
            acc = row[0] * self.e[k % width]
            for l in range(1, width):
                acc = acc + row[l] * self.e[(k + width - l) % width]
            self.w[kw % ring] = acc
        first = k + 1                                   # k - N - h, modulo the ring
        acc = self.q[0] * (self.u_rep[first % ring] + self.w[first % ring])
        for c in range(1, 2 * self.h + 1):
            i = (first + c) % ring
            acc = acc + self.q[c] * (self.u_rep[i] + self.w[i])
        self.u_rep[k % ring] = acc
        command = self.u_nom[j] + (ff + acc)
        if self.bounds is not None:
            applied = self._clamped(command)
            if applied != command:                      # the memory keeps what was applied
                acc = (applied - self.u_nom[j]) - ff
                self.u_rep[k % ring] = acc
            command = applied
        self.cur[j] = acc
        self.last = (k % ring, j, self.u_nom[j], ff, command)
        return command


def load_controller(path):
    """The controller (or family) of a file written by ``python -m ehlib design`` (or
    ``family``) as a :class:`Runtime`: ``load_controller(path).step(measured_output) ->
    command``, once a sample from point 0.

    Parameters
    ----------
    path : str or pathlib.Path
        The controller file (:mod:`ehlib.files.controller_files`) or family file
        (:mod:`ehlib.files.family_files`).

    Returns
    -------
    Runtime

    Raises
    ------
    ValueError
        The file is missing or not a valid controller or family file
        (:func:`ehlib.files.controller_files.load_controller_file`).
    """
    if is_family(path):
        return Runtime(load_family(path))
    return Runtime(load_controller_file(path))
