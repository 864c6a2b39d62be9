"""A machine in service, simulated for the tests: an electrohydraulic camless engine-valve actuator.

Like the one issue 35 describes, and written without looking at ehlib's models: N = 240 encoder
points a revolution (at the nominal 16.7 revolutions a second, 4 kHz); a third-order plant, a
valve lag in series with a mode whose frequency moves between 180 and 260 Hz along the cycle,
whose gain varies by +-40% along the cycle; the command computed at a point acts two points
later (a two-sample computational delay, so that with the zero-order hold the sampled model has
delay 3 and a non-minimum-phase sampling zero); the command saturates at +-7 V; the position is
measured with white noise of 2% of the lift; the gain may drift by 10% over a run::

    tau(s) f' = g(theta) (1 + drift t / T) sat(u(t - 2 points)) - f
    x''       = w(theta)^2 / s^2 (K f - x) - 2 zeta w(theta) / s x'

``s`` slows the plant (every time constant times s; ``slow=1.2`` is "20% slower"). The machine
is sampled in the angle domain, one sample at each encoder point: at a speed of v revolutions a
second the time between points is 1 / (v N), so at another speed the same plant stretches in
points. Each step is the exact zero-order-hold discretisation of the plant frozen at that point.
:func:`time_log` samples it in time instead (4 kHz), with the encoder angle logged beside.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.linalg import expm

N = 240
RATE = 4000.0                       # Hz: the sample rate at the nominal speed
SPEED = RATE / N                    # revolutions a second
DELAY = 2                           # points from the command to its action
LIMIT = 7.0                         # V
LIFT = 5e-3                         # m
NOISE = 0.02 * LIFT                 # m: 2% of the output's peak-to-peak
DRIFT = 0.10                        # of the gain over DRIFT_CYCLES
DRIFT_CYCLES = 60
K_STATIC = 1.6e-3                   # m/V: the mean static gain
TAU = 0.8e-3                        # s: the valve lag
ZETA = 0.12
#: The true discrete structure: na 3 (three states), nb 2 (relative degree 3, zero-order hold),
#: delay DELAY + 1.
TRUE_ORDER, TRUE_NB, TRUE_DELAY = 3, 2, DELAY + 1


def theta(j):
    return 2 * math.pi * j / N


def gain(th):
    """The valve's gain along the cycle, relative: +-40%."""
    return 1.0 + 0.4 * math.sin(th + 2.5)


def mode_hz(th):
    """The mode's frequency along the cycle: 180 .. 260 Hz."""
    return 220.0 + 40.0 * math.sin(2 * th)


def reference():
    """The valve lift, m, one value a point: closed, then a smooth opening event of 5 mm."""
    j = np.arange(N)
    phase = (j - 40) / 100.0
    inside = (phase > 0) & (phase < 1)
    return np.where(inside, LIFT * np.sin(np.pi * np.clip(phase, 0, 1)) ** 2, 0.0)


def nominal_input():
    """The command a first guess gives: the lift over the mean static gain, V."""
    return reference() / K_STATIC


def _continuous(th, slow):
    w = 2 * math.pi * mode_hz(th) / slow
    tau = TAU * slow
    A = np.array([[-1 / tau, 0.0, 0.0],
                  [0.0, 0.0, 1.0],
                  [w * w * K_STATIC, -w * w, -2 * ZETA * w]])
    B = np.array([gain(th) / tau, 0.0, 0.0])
    return A, B


def _zoh(th, dt, slow):
    A, B = _continuous(th, slow)
    M = np.zeros((4, 4))
    M[:3, :3], M[:3, 3] = A, B
    E = expm(M * dt)
    return E[:3, :3], E[:3, 3]


_CACHE = {}


def _points(speed, slow):
    key = (float(speed), float(slow))
    if key not in _CACHE:
        dt = 1.0 / (speed * N)
        _CACHE[key] = [tuple(map(lambda a: a.tolist(), _zoh(theta(j), dt, slow)))
                       for j in range(N)]
    return _CACHE[key]


class EngineValve:
    """The machine, one encoder point at a time: :meth:`measure` gives the position measured at
    the present point, :meth:`apply` applies the command computed there (it acts two points
    later, saturated) and moves to the next point.

    Parameters
    ----------
    speed : float
        Revolutions a second (default the nominal).
    slow : float
        Time constants times ``slow`` (1.2: 20% slower).
    seed : int
        Seed of the noise.
    noise : float
        Standard deviation of the measurement noise, m.
    drift : float
        The gain's relative change over ``DRIFT_CYCLES`` revolutions (linear in time).
    """

    def __init__(self, speed=SPEED, slow=1.0, seed=0, noise=NOISE, drift=0.0):
        self.table = _points(speed, slow)
        self.rng = np.random.default_rng(seed)
        self.noise, self.drift = float(noise), float(drift)
        self.state = [0.0, 0.0, 0.0]
        self.pending = [0.0] * DELAY
        self.k = 0
        self.position = 0.0
        self.saturated = 0

    def measure(self):
        self.position = self.state[1]
        return self.position + self.noise * float(self.rng.standard_normal())

    def apply(self, command):
        u = self.pending.pop(0)
        self.pending.append(float(command))
        if u > LIMIT or u < -LIMIT:
            self.saturated += 1
            u = LIMIT if u > 0 else -LIMIT
        u *= 1.0 + self.drift * self.k / (DRIFT_CYCLES * N)
        Ad, Bd = self.table[self.k % N]
        s = self.state
        self.state = [Ad[i][0] * s[0] + Ad[i][1] * s[1] + Ad[i][2] * s[2] + Bd[i] * u
                      for i in range(3)]
        self.k += 1

    def run(self, commands):
        """Apply ``commands`` one a point; the positions measured at those points."""
        out = np.empty(len(commands))
        for i, c in enumerate(commands):
            out[i] = self.measure()
            self.apply(c)
        return out

    def run_controller(self, step, samples, skip=()):
        """Close the loop for ``samples`` points: ``command = step(point, measured)`` at each
        point, except at the points ``skip`` (sample indices) where the controller is not called
        and the last command is held. Returns (measured, true positions, commands)."""
        y, x, u = np.empty(samples), np.empty(samples), np.empty(samples)
        skip, last = set(skip), 0.0
        for i in range(samples):
            y[i] = self.measure()
            x[i] = self.position
            if i not in skip:
                last = step(i % N, y[i])
            u[i] = last
            self.apply(last)
        return y, x, u


def raw_log(periods, seed, speed=SPEED, amplitude=1.5, settle=5, noise=NOISE, slow=1.0,
            hold=1):
    """A raw angle-domain log: the nominal command plus uniform white excitation of
    ``amplitude`` V (each level held ``hold`` points), ``periods`` revolutions after ``settle``
    of the nominal alone; (u, y), the first sample at point 0."""
    rng = np.random.default_rng(seed + 1000)
    machine = EngineValve(speed=speed, seed=seed, noise=noise, slow=slow)
    machine.run(np.tile(nominal_input(), settle))
    levels = rng.uniform(-amplitude, amplitude, -(-periods * N // hold))
    u = np.tile(nominal_input(), periods) + np.repeat(levels, hold)[:periods * N]
    return u, machine.run(u)


def time_log(seconds, speed, seed, amplitude=1.5, rate=RATE, noise=NOISE):
    """A log sampled in time at ``rate`` Hz while the machine turns at ``speed`` revolutions a
    second: ``(angle in degrees, u, y)``, the command the nominal at the present angle plus
    white excitation, the plant frozen at the angle of each sample."""
    rng = np.random.default_rng(seed + 2000)
    noise_rng = np.random.default_rng(seed)
    dt = 1.0 / rate
    samples = int(seconds * rate)
    nominal = nominal_input()
    state, pending = [0.0, 0.0, 0.0], [0.0] * DELAY
    angle, u, y = np.empty(samples), np.empty(samples), np.empty(samples)
    for k in range(samples):
        turns = speed * k * dt
        angle[k] = 360.0 * (turns % 1.0)
        point = turns % 1.0 * N
        lo = int(point) % N
        frac = point - int(point)
        u[k] = (1 - frac) * nominal[lo] + frac * nominal[(lo + 1) % N] \
            + amplitude * rng.uniform(-1, 1)
        y[k] = state[1] + noise * float(noise_rng.standard_normal())
        v = pending.pop(0)
        pending.append(u[k])
        v = max(-LIMIT, min(LIMIT, v))
        Ad, Bd = _zoh(2 * math.pi * (turns % 1.0), dt, 1.0)
        state = (Ad @ np.array(state) + Bd * v).tolist()
    return angle, u, y


def write_log(path, u, y, angle=None, sample=False):
    """The log as a CSV file: ``input,output`` (with ``sample``: a first column counting the
    encoder points; with ``angle``: a last column of the encoder angle, degrees)."""
    header = (["sample"] if sample else []) + ["input", "output"] + (
        ["angle"] if angle is not None else [])
    rows = [",".join(header)]
    for i, (a, b) in enumerate(zip(np.asarray(u).tolist(), np.asarray(y).tolist())):
        cells = ([str(i % N)] if sample else []) + [repr(a), repr(b)]
        if angle is not None:
            cells.append(repr(float(angle[i])))
        rows.append(",".join(cells))
    path.write_text("\n".join(rows) + "\n")
    return path


def period_rms(reference, y):
    """The RMS of ``reference - y`` in each period, m."""
    e = np.asarray(reference)[None, :] - np.asarray(y).reshape(-1, N)
    return np.sqrt(np.mean(e ** 2, axis=1))
