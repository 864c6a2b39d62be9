"""A machine with a controller of its own, simulated: a servo-hydraulic follower (the tests' and
chapter 11's machine in service).

The kind of machine issue 41 describes, written without looking at ehlib's models: N = 180
encoder points a revolution at 5 to 9 revolutions a second; a servovalve lag in series with a
load mode whose frequency moves between 150 and 230 Hz along the revolution and whose gain varies
+-12% along it; the command computed at a point acts one point later (the computation time); the
valve's input saturates at +-5 V; the position is measured with white noise of 1.5% of the
stroke; the gain drifts by +-8% over a run (a slow sine)::

    tau s f' = g(theta) (1 + drift(t)) sat(u(t - 1 point)) - f
    x''      = w(theta)^2 / s^2 (K f - x) - 2 zeta w(theta) / s x'

``s`` slows the plant (every time constant times s; ``slow=1.25``: "25% slower").

The machine already runs its own controller, feedforward plus P: at each point
``own = r[j] / K + KP (r[j] - y_measured)``. ehlib, in plug-in mode, adds a correction to it:
the valve gets ``sat(own + correction)``; the correction the plant actually received is
``sat(own + correction) - own`` (what :meth:`Follower.step` returns, for ``ehlib_applied``).
Its logs are taken with that controller running, a white correction added (:func:`plug_in_log`).

Faults for the tests (:class:`Faults`): a NaN measurement, the noise times 3, the valve stuck at
the limit, a missed and a repeated encoder point, the plant slower from a sample on.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy.linalg import expm

from .. import _libm
from ..deploy.runtime import REARM_SAFE, WATCHDOG, load_controller

N = 180
SPEEDS = (5.0, 9.0)                 # revolutions a second: the machine's range
NOMINAL_SPEED = 7.0
LIMIT = 5.0                         # V
STROKE = 8e-3                       # m
NOISE = 0.015 * STROKE              # m: 1.5% of the stroke
DRIFT = 0.08                        # +-8% of the gain ...
DRIFT_PERIODS = 40                  # ... a sine of this many revolutions
K_STATIC = 2.0e-3                   # m/V
KP = 200.0                          # V/m: the machine's own P gain (loop gain 0.4 at DC)
TAU = 1.5e-3                        # s: the valve's lag
ZETA = 0.15


def theta(j):
    return 2 * math.pi * j / N


def gain(th):
    """The valve's gain along the revolution, relative: +-12%."""
    return 1.0 + 0.12 * _libm.sin(th + 1.0)


def mode_hz(th):
    """The load mode's frequency along the revolution: 150 .. 230 Hz."""
    return 190.0 + 40.0 * _libm.sin(2 * th + 0.5)


def reference():
    """The follower's lift, m, one value a point: a rise over 60 points, a dwell of 30, a
    return over 60 and a dwell of 30 (a cam profile with a smooth acceleration)."""
    j = np.arange(N)
    rise = np.clip(j / 60.0, 0, 1)
    back = np.clip((j - 90) / 60.0, 0, 1)
    def s(x):                                                       # cycloidal motion
        return x - _libm.sin(2 * np.pi * x) / (2 * np.pi)
    return STROKE * (s(rise) - s(back))


def own_feedforward():
    """The machine's own feedforward: the lift over the static gain, V."""
    return reference() / K_STATIC


def _zoh(th, dt, slow):
    w = 2 * math.pi * mode_hz(th) / slow
    tau = TAU * slow
    A = np.array([[-1 / tau, 0.0, 0.0],
                  [0.0, 0.0, 1.0],
                  [w * w * K_STATIC, -w * w, -2 * ZETA * w]])
    B = np.array([gain(th) / tau, 0.0, 0.0])
    M = np.zeros((4, 4))
    M[:3, :3], M[:3, 3] = A, B
    E = expm(M * dt)
    return E[:3, :3].tolist(), E[:3, 3].tolist()


_CACHE = {}


def _tables(speed, slow):
    """The zero-order-hold step of each point at ``speed`` (rounded to 0.01 rev/s)."""
    key = (round(float(speed), 2), float(slow))
    if key not in _CACHE:
        dt = 1.0 / (key[0] * N)
        _CACHE[key] = [_zoh(theta(j), dt, slow) for j in range(N)]
    return _CACHE[key]


@dataclass
class Faults:
    """Faults injected into a run, by sample index (None: none).

    nan_at : a sample whose measurement is NaN; noisy : (first, last) samples with the noise
    times 3; stuck : (first, last) samples with the valve's input stuck at +LIMIT; missed : a
    sample at which the controller is not called (the last command held); repeated : a sample
    at which the controller is called with the previous point again; slower_from : the sample
    from which the plant is 25% slower."""

    nan_at: int | None = None
    noisy: tuple | None = None
    stuck: tuple | None = None
    missed: int | None = None
    repeated: int | None = None
    slower_from: int | None = None


class Follower:
    """The machine with its own controller, one encoder point at a time.

    Parameters
    ----------
    speed : float or callable
        Revolutions a second, or a function of the revolution count (a ramp).
    seed : int
        Seed of the noise.
    noise : float
        Standard deviation of the measurement noise, m.
    drift : float
        Amplitude of the gain's slow drift (relative).
    slow : float
        Time constants times ``slow``.
    """

    def __init__(self, speed=NOMINAL_SPEED, seed=0, noise=NOISE, drift=DRIFT, slow=1.0):
        self.speed = speed if callable(speed) else (lambda revolution, v=float(speed): v)
        self.rng = np.random.default_rng(seed)
        self.noise, self.drift, self.slow = float(noise), float(drift), float(slow)
        self.state = [0.0, 0.0, 0.0]
        self.pending = 0.0
        self.k = 0
        self.position = 0.0
        self.r, self.ff = reference().tolist(), own_feedforward().tolist()
        self.stuck = False
        self.noise_factor = 1.0

    def measure(self):
        self.position = self.state[1]
        return self.position + self.noise_factor * self.noise * float(self.rng.standard_normal())

    def own(self, measured):
        """The machine's own command at the present point from the output measured there."""
        j = self.k % N
        return self.ff[j] + KP * (self.r[j] - measured)

    def apply(self, command):
        """Apply the valve's command of this point (it acts one point later, saturated) and move
        on; returns the command as saturated."""
        u = self.pending
        applied = max(-LIMIT, min(LIMIT, float(command)))
        if self.stuck:
            applied = LIMIT
        self.pending = applied
        cycle = DRIFT_PERIODS * N
        u *= 1.0 + self.drift * _libm.sin(2 * math.pi * (self.k % cycle) / cycle)
        Ad, Bd = _tables(self.speed(self.k // N), self.slow)[self.k % N]
        s = self.state
        self.state = [Ad[i][0] * s[0] + Ad[i][1] * s[1] + Ad[i][2] * s[2] + Bd[i] * u
                      for i in range(3)]
        self.k += 1
        return applied

    def run_own(self, periods, correction=None):
        """``periods`` revolutions under the machine's own controller, ``correction`` (one
        value a sample, default zero) added; returns (measured, true, correction received,
        total command)."""
        n = periods * N
        c = np.zeros(n) if correction is None else np.asarray(correction, dtype=float)
        y, x, got, total = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
        for i in range(n):
            y[i] = self.measure()
            x[i] = self.position
            own = self.own(y[i])
            total[i] = self.apply(own + c[i])
            got[i] = total[i] - own
        return y, x, got, total

    def meet(self, faults, i):
        """The plant's side of ``faults`` (:class:`Faults`) at sample ``i``: slower from
        ``slower_from`` on, the noise times 3 and the valve stuck within their samples."""
        if faults.slower_from is not None and i == faults.slower_from:
            self.slow = 1.25
        self.noise_factor = 3.0 if faults.noisy and faults.noisy[0] <= i <= faults.noisy[1] else 1.0
        self.stuck = bool(faults.stuck and faults.stuck[0] <= i <= faults.stuck[1])

    def run_plug_in(self, runtime, periods, faults=None, rearm=True):
        """Close the loop with ``runtime`` (``step_at(point, y) -> correction``,
        ``applied(correction received)``, ``status()``, ``rearm()``, ``set_speed(v)`` at the
        first point of each revolution) for ``periods``
        revolutions, with ``faults``; with ``rearm``, the machine's code rearms the runtime at
        the first point of a revolution whose status says it is safe. Returns (true positions,
        corrections received, statuses at each revolution's end, revolutions tripped)."""
        f = faults or Faults()
        n = periods * N
        x, got = np.empty(n), np.empty(n)
        statuses, tripped = [], []
        last = 0.0
        for i in range(n):
            self.meet(f, i)
            y = self.measure()
            x[i] = self.position
            if i % N == 0:
                runtime.set_speed(self.speed(i // N))
            if rearm and i % N == 0 and runtime.status() & REARM_SAFE:
                runtime.rearm()
            if i != f.missed:
                point = (i - 1) % N if i == f.repeated else i % N
                measured = float("nan") if i == f.nan_at else y
                last = runtime.step_at(point, measured)
            own = self.own(y)
            total = self.apply(own + last)
            got[i] = total - own
            if i != f.missed and i != f.repeated:
                runtime.applied(got[i])
            if i % N == N - 1:
                statuses.append(runtime.status())
                tripped.append(bool(runtime.status() & WATCHDOG))
        return x, got, statuses, tripped


def plug_in_log(periods, speed, seed, amplitude=0.6, hold=3, settle=3):
    """A plug-in log at ``speed``: the machine's own controller running, a white correction of
    ``amplitude`` V (each level held ``hold`` points) added, ``periods`` revolutions after
    ``settle`` of its controller alone; the columns (correction received, output, total
    command)."""
    rng = np.random.default_rng(seed + 3000)
    machine = Follower(speed=speed, seed=seed)
    machine.run_own(settle)
    levels = rng.uniform(-amplitude, amplitude, -(-periods * N // hold))
    c = np.repeat(levels, hold)[:periods * N]
    y, _, got, total = machine.run_own(periods, c)
    return got, y, total


def write_plug_in_log(path, correction, output, total):
    """The log as the README's plug-in CSV: ``sample,correction,output,input``."""
    rows = ["sample,correction,output,input"]
    for i, (c, y, u) in enumerate(zip(np.asarray(correction).tolist(),
                                      np.asarray(output).tolist(), np.asarray(total).tolist())):
        rows.append(f"{i % N},{c!r},{y!r},{u!r}")
    path.write_text("\n".join(rows) + "\n")
    return path


def write_reference(path):
    path.write_text("reference\n" + "\n".join(map(repr, reference().tolist())) + "\n")
    return path


def period_rms(x):
    """The RMS of ``reference - x`` in each revolution, m."""
    e = reference()[None, :] - np.asarray(x).reshape(-1, N)
    return np.sqrt(np.mean(np.square(e), axis=1))


def own_rms(periods, speed=NOMINAL_SPEED, seed=5, faults=None):
    """The per-revolution RMS error of the true position under the machine's own controller
    alone, with the faults ``faults`` that reach it (the noise, the stuck valve, the slower
    plant; a NaN or an irregular point reaches only ehlib), the same noise draw as a plug-in
    run of the same seed."""
    f = faults or Faults()
    m = Follower(speed=speed, seed=seed)
    x = np.empty(periods * N)
    for i in range(periods * N):
        m.meet(f, i)
        y = m.measure()
        x[i] = m.position
        m.apply(m.own(y))
    return period_rms(x)


def stepped_plug_in_log(path, plan, seed=3, rate=2000.0, amplitude=0.6):
    """A plug-in log sampled in time at ``rate`` Hz while the machine turns at the speeds of
    ``plan`` (``[(revolutions a second, seconds), ...]``), its own controller running and a
    white correction added: the columns ``angle,speed,correction,output`` (the plant frozen at
    each sample's angle, the command acting one sample later)."""
    rng, noise = np.random.default_rng(seed + 4000), np.random.default_rng(seed)
    r = reference()
    state, pending, turns = [0.0, 0.0, 0.0], 0.0, 0.0
    rows = ["angle,speed,correction,output"]
    for v, seconds in plan:
        for _ in range(int(seconds * rate)):
            th = turns % 1.0
            point = th * N
            lo, frac = int(point) % N, point - int(point)
            ref = (1 - frac) * r[lo] + frac * r[(lo + 1) % N]
            y = state[1] + NOISE * float(noise.standard_normal())
            c = amplitude * rng.uniform(-1, 1)
            own = ref / K_STATIC + KP * (ref - y)
            u, pending = pending, max(-LIMIT, min(LIMIT, own + c))
            Ad, Bd = _zoh(2 * math.pi * th, 1.0 / rate, 1.0)
            state = [Ad[i][0] * state[0] + Ad[i][1] * state[1] + Ad[i][2] * state[2] + Bd[i] * u
                     for i in range(3)]
            rows.append(f"{360 * th!r},{v!r},{float(c)!r},{float(y)!r}")
            turns += v / rate
    path.write_text("\n".join(rows) + "\n")
    return path


def against_own(controller, speed, faults=None, periods=40, seed=5, last=10):
    """A controller or family file plugged into the follower for ``periods`` revolutions at
    ``speed`` (rev/s, or a function of the revolution), with ``faults``, against the machine's
    own controller alone under the same noise and faults: the RMS error of the true position
    over the ``last`` revolutions of each (µm), the revolutions where the plugged-in error is
    more than 1% above the machine's own, and the revolutions ended tripped."""
    r = load_controller(controller)
    x, _, _, tripped = Follower(speed=speed, seed=seed).run_plug_in(r, periods, faults)
    own = own_rms(periods, speed=speed, seed=seed, faults=faults)
    plugged = period_rms(x)
    return {"own controller (µm)": 1e6 * own[-last:].mean(),
            "plugged in (µm)": 1e6 * plugged[-last:].mean(),
            "revolutions worse": int(np.sum(plugged > 1.01 * own)),
            "trips": int(sum(tripped))}


#: A transient fault's run is "back to the learnt" when the 3 revolutions ending 10 after the
#: fault's end have at most this many times the error of the same revolutions without the fault
#: (as ``tests/test_plug_in.py`` judges one run against the revolutions before the fault).
BACK = 1.25


def service_summary(table):
    """The in-service study (``scripts/service_study.py``, ``data/service_study.csv``) by
    condition: the ``runs``, the ``largest ratio`` of the error over the last 10 revolutions to
    the machine's own controller's, the ``most worse`` revolutions than it in one run, the
    ``runs tripped``, and for a transient fault the largest error 10 revolutions after its end
    as a multiple of the run without the fault (``after / without``) and the runs ``above``
    :data:`BACK` times it. A pandas DataFrame,
    one row a condition (the designed speeds, the speeds between and beyond them with the ramp,
    each fault at every designed speed; the study's "a NaN" shown in words)."""
    need = {"condition", "ratio", "worse", "trips", "back_ratio"}
    if not isinstance(table, pd.DataFrame) or not need <= set(table.columns):
        raise ValueError(f"table: expected the service study's rows (columns "
                         f"{', '.join(sorted(need))} at least)")
    t = table.copy()
    t["condition"] = t["condition"].replace({"between": "other speeds and the ramp",
                                             "ramp 5 -> 9": "other speeds and the ramp",
                                             "designed": "the designed speeds",
                                             "a NaN": "a measurement not a number"})
    rows = {}
    for name, g in t.groupby("condition", sort=False):
        back = g["back_ratio"].dropna()
        rows[name] = {"runs": len(g), "largest ratio": g["ratio"].max(),
                      "most worse": int(g["worse"].max()),
                      "runs tripped": int((g["trips"] > 0).sum()),
                      "after / without": back.max() if len(back) else np.nan,
                      f"above {BACK:g}": int((back > BACK).sum()) if len(back) else np.nan}
    return pd.DataFrame.from_dict(rows, orient="index")
