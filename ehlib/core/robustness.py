r"""How much the plant may change before a design stops converging: the range a check states.

Two changes of a periodic ARX plant, each one number:

* **gain scale** g: every :math:`B_j` times g (:func:`gain_scaled`), a valve that gives more or
  less flow per volt, a drifting supply;
* **time scale** s: the plant s times slower (s > 1; faster below 1): every time constant of its
  continuous-time dynamics times s (:func:`time_scaled`). A periodic ARX model is slowed point
  by point on its frozen model: each pole z of :math:`A_j` (a continuous pole p with
  :math:`z = e^{p\,dt}`) becomes :math:`z^{1/s}` (:math:`e^{p\,dt/s}`), each zero of
  :math:`B_j` off the negative real axis likewise, while a zero on the negative real axis (a
  sampling zero, which belongs to the zero-order hold, not to the dynamics) and a pole there
  (no continuous-time equivalent) keep their place (a pole's modulus becomes
  :math:`|z|^{1/s}`); :math:`B_j` is scaled to keep the point's static gain, and the delay
  (the computation's, in samples) is kept. In the angle domain a machine turning ``v`` times
  faster than it was modelled at looks ``v`` times slower in points: the same map with s = v.

:func:`robust_range` bisects, for each change on each side of 1, the largest change over which
the design's radius (the lifted radius of eq. 16 for the repetitive controller, the trial radius
for the learning) stays below ``1 - margin``; :func:`noise_gain` measures on the model how much
of the sensor's noise a repetitive controller feeds back into the output;
:func:`scheduled_radii` checks a family of controllers between its speeds.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _libm
from .checks import callable_, integer, number
from .ident import PeriodicARXModel
from .lifted import lifted_stability
from .repetitive import RepetitiveController, model_plant, run_repetitive
from .stability import MARGIN

#: The changes :func:`robust_range` searches within, and the resolution of its edges.
GAINS = (0.05, 5.0)
TIMESCALES = (0.5, 2.0)
TOLERANCE = 0.02


def _periodic(model):
    if not isinstance(model, PeriodicARXModel):
        raise ValueError(f"model: expected a PeriodicARXModel, got {type(model).__name__}")
    return model


def gain_scaled(model, scale):
    """The periodic model with every :math:`B_j` times ``scale`` (module docstring).

    Parameters
    ----------
    model : PeriodicARXModel
        The model.
    scale : float
        The gain scale, > 0.

    Returns
    -------
    PeriodicARXModel

    Raises
    ------
    ValueError
        ``model`` of another type, ``scale`` not positive.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core import ident, robustness
    >>> m = ident.random_periodic_arx(4, 1, 1, seed=0)
    >>> bool(np.allclose(robustness.gain_scaled(m, 2.0).B, 2 * m.B))
    True
    """
    model = _periodic(model)
    scale = number("scale", scale, low=0, low_open=True)
    return PeriodicARXModel(A=model.A.copy(), B=scale * model.B, delay=model.delay,
                            dt=model.dt, units=model.units)


def _power(roots, exponent):
    """``roots`` to ``exponent`` (principal branch), those on the negative real axis kept on it
    (a zero kept where it is, a pole's modulus powered)."""
    roots = np.asarray(roots, dtype=complex)
    on_axis = (np.abs(roots.imag) <= 1e-12 * np.maximum(_libm.cabs(roots), 1e-300)) & (roots.real < 0)
    return np.where(on_axis, roots, _libm.cpower(roots, exponent)) if roots.size else roots


def time_scaled(model, scale):
    r"""The periodic model ``scale`` times slower (module docstring): each point's poles
    :math:`z \to z^{1/scale}`, its zeros off the negative real axis too, its static gain and
    the delay kept.

    Parameters
    ----------
    model : PeriodicARXModel
        The model.
    scale : float
        The time scale, > 0 (1.2: time constants 20% longer, "20% slower").

    Returns
    -------
    PeriodicARXModel

    Raises
    ------
    ValueError
        ``model`` of another type, ``scale`` not positive.

    Examples
    --------
    A first-order lag with the pole 0.9 (time constant 9.5 samples), twice as slow: the pole
    0.9 ** 0.5 (19 samples), the static gain kept.

    >>> import numpy as np
    >>> from ehlib.core import ident, robustness
    >>> lag = ident.ARXModel(A=np.array([1.0, -0.9]), B=np.array([0.1]), delay=1)
    >>> slow = robustness.time_scaled(ident.PeriodicARXModel.from_lti(lag, 3), 2.0)
    >>> np.round(slow.A[0], 4), np.round(slow.B[0], 4)
    (array([ 1.    , -0.9487]), array([0.0513]))
    """
    model = _periodic(model)
    scale = number("scale", scale, low=0, low_open=True)
    A, B = np.zeros_like(model.A), np.zeros_like(model.B)
    for j in range(model.period):
        a, b = model.A[j], model.B[j]
        poles = _power(np.roots(a), 1.0 / scale) if model.na else np.zeros(0)
        a_new = np.real(np.poly(poles)) if model.na else np.ones(1)
        nonzero = np.flatnonzero(b)
        if nonzero.size == 0:
            A[j], B[j] = a_new, b
            continue
        lead = int(nonzero[0])                      # leading zero coefficients kept
        zeros = _power(np.roots(b[lead:]), 1.0 / scale) if b.size - lead > 1 else np.zeros(0)
        shape = np.concatenate([np.zeros(lead), np.atleast_1d(np.real(np.poly(zeros)))])
        gain_old, gain_new = b.sum() / a.sum(), shape.sum() / a_new.sum()
        if abs(b.sum()) > 1e-9 * np.abs(b).sum() and abs(shape.sum()) > 0:
            factor = gain_old / gain_new
        else:                                       # no static gain: keep the size of B
            factor = np.abs(b).sum() / max(np.abs(shape).sum(), 1e-300)
        A[j], B[j] = a_new, factor * shape
    return PeriodicARXModel(A=A, B=B, delay=model.delay, dt=model.dt, units=model.units)


@dataclass
class RobustRange:
    """The changes of the plant over which a design's radius stays below ``1 - margin``
    (:func:`robust_range`): ``gain`` and ``timescale`` as ``(lowest, highest)`` checked stable,
    each edge within ``tolerance`` of where it turns; an edge equal to the search's bound
    (:data:`GAINS`, :data:`TIMESCALES`) means at least that far. ``radius`` is the design's on
    its own model; both ranges are None when that is not below ``1 - margin``."""

    gain: tuple | None
    timescale: tuple | None
    margin: float
    tolerance: float
    radius: float

    def covers(self, kind, low, high):
        """True when the range of ``kind`` ("gain" or "timescale") holds [low, high]."""
        found = getattr(self, kind)
        return found is not None and found[0] <= low and found[1] >= high

    def as_dict(self):
        return {"gain": None if self.gain is None else list(self.gain),
                "timescale": None if self.timescale is None else list(self.timescale),
                "margin": self.margin, "tolerance": self.tolerance, "radius": self.radius,
                "definition": "gain: B times g; timescale: the plant s times slower (poles "
                              "z -> z^(1/s), static gain and delay kept; ehlib.core.robustness)"}

    def text(self):
        def shown(r, bounds):
            if r is None:
                return "none"
            lo = f"<= {r[0]:.2f}" if r[0] <= bounds[0] else f"{r[0]:.2f}"
            hi = f">= {r[1]:.2f}" if r[1] >= bounds[1] else f"{r[1]:.2f}"
            return f"{lo} .. {hi}"
        if self.gain is None and self.timescale is None:
            return (f"not stable (radius below {1 - self.margin:g}) even on the model itself: "
                    f"no plant gain or time scale makes it stable")
        return (f"stable (radius below {1 - self.margin:g}) for a plant gain of "
                + ("no scale of the model's" if self.gain is None else
                   f"{shown(self.gain, GAINS)} times the model's")
                + " and a plant "
                + ("no time scale of the model's" if self.timescale is None else
                   f"{shown(self.timescale, TIMESCALES)} times as slow"))


def _edge(stable, inside, outside, tolerance):
    """The last scale found stable between ``inside`` (stable) and ``outside`` by bisection."""
    if stable(outside):
        return outside
    while abs(outside - inside) > tolerance:
        middle = 0.5 * (inside + outside)
        if stable(middle):
            inside = middle
        else:
            outside = middle
    return inside


def robust_range(radius_on, model, margin=MARGIN, gains=GAINS, timescales=TIMESCALES,
                 tolerance=TOLERANCE):
    """The range of gain scale and time scale of the plant (module docstring) over which the
    radius ``radius_on(plant)`` of a design on ``model`` stays below ``1 - margin``.

    Parameters
    ----------
    radius_on : callable
        ``radius_on(plant) -> float``, the design's radius on a periodic plant model (e.g.
        ``lambda p: lifted_stability(controller, p).spectral_radius``).
    model : PeriodicARXModel
        The model the design was made on.
    margin : float, optional
        Stable below ``1 - margin`` (default :data:`ehlib.core.stability.MARGIN`).
    gains, timescales : tuple of float, optional
        ``(lowest, highest)`` searched (default :data:`GAINS`, :data:`TIMESCALES`).
    tolerance : float, optional
        Resolution of each edge (default :data:`TOLERANCE`).

    Returns
    -------
    RobustRange

    Raises
    ------
    ValueError
        ``radius_on`` not a function, ``model`` of another type, bounds not around 1.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core import ident, lifted, repetitive, robustness
    >>> lti = ident.ARXModel(A=np.array([1.0, -0.5]), B=np.array([0.5, 0.25]), delay=1)
    >>> model = ident.PeriodicARXModel.from_lti(lti, 20)
    >>> c = repetitive.RepetitiveController(model)
    >>> r = robustness.robust_range(lambda p: lifted.lifted_stability(c, p).spectral_radius,
    ...                             model, tolerance=0.05)
    >>> r.gain[0] <= 0.05, round(r.gain[1], 1)
    (True, 2.0)
    """
    callable_("radius_on", radius_on)
    model = _periodic(model)
    margin = number("margin", margin, low=0, high=1, high_open=True)
    tolerance = number("tolerance", tolerance, low=0, low_open=True)
    for name, (low, high) in (("gains", gains), ("timescales", timescales)):
        if not 0 < low < 1 < high:
            raise ValueError(f"{name}: expected (lowest, highest) around 1, got {(low, high)}")
    limit = 1.0 - margin
    radius = float(radius_on(model))
    if not radius < limit:
        return RobustRange(None, None, margin, tolerance, radius)

    def by(change):
        return lambda s: float(radius_on(change(model, s))) < limit

    found = {}
    for name, change, (low, high) in (("gain", gain_scaled, gains),
                                      ("timescale", time_scaled, timescales)):
        stable = by(change)
        found[name] = (_edge(stable, 1.0, low, tolerance), _edge(stable, 1.0, high, tolerance))
    return RobustRange(found["gain"], found["timescale"], margin, tolerance, radius)


def repetitive_radius_on(controller):
    """``radius_on`` for :func:`robust_range`: the lifted radius (eq. 16) of ``controller`` on
    a plant."""
    if not isinstance(controller, RepetitiveController):
        raise ValueError(f"controller: expected a RepetitiveController, got "
                         f"{type(controller).__name__}")
    return lambda plant: lifted_stability(controller, plant).spectral_radius


def noise_gain(controller, plant=None, periods=60, seed=0):
    """How much sensor noise the repetitive loop feeds back into the output: the RMS of the
    output the controller's corrections cause when it measures white noise of unit standard
    deviation (and nothing else), on the model ``plant`` (default its own), over the last half
    of ``periods`` periods. 0 for a controller that feeds nothing back; about
    ``sqrt(g / (2 - g))`` for an update gain g on an exact model, below with the Q filter.

    Parameters
    ----------
    controller : RepetitiveController
        The controller.
    plant : PeriodicARXModel, optional
        The plant model (default the controller's).
    periods : int, optional
        Periods simulated (default 60), >= 4.
    seed : int, optional
        Seed of the noise.

    Returns
    -------
    float
        The RMS output per unit of noise.

    Raises
    ------
    ValueError
        ``controller`` of another type, ``periods`` below 4.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core import ident, repetitive, robustness
    >>> lti = ident.ARXModel(A=np.array([1.0, -0.5]), B=np.array([0.5, 0.25]), delay=1)
    >>> model = ident.PeriodicARXModel.from_lti(lti, 20)
    >>> full = robustness.noise_gain(repetitive.RepetitiveController(model))
    >>> half = robustness.noise_gain(repetitive.RepetitiveController(model, gain=0.5))
    >>> bool(half < full)
    True
    """
    if not isinstance(controller, RepetitiveController):
        raise ValueError(f"controller: expected a RepetitiveController, got "
                         f"{type(controller).__name__}")
    periods = integer("periods", periods, low=4)
    plant = controller.model if plant is None else _periodic(plant)
    N = controller.N
    total = periods * N
    rng = np.random.default_rng(seed)
    noise = rng.standard_normal(total)
    advance, caused = model_plant(plant, total), np.zeros(total)

    def measured(k0, du):
        y = advance(k0, du)
        caused[k0:k0 + du.size] = y
        return y + noise[k0:k0 + du.size]

    run_repetitive(measured, controller, np.zeros(N), periods)
    tail = caused[total // 2:]
    return float(np.sqrt(np.mean(np.square(tail))))


def scheduled_radii(controllers, speeds, schedule="interpolate", margin=MARGIN, points=5):
    """The lifted radius (eq. 16) of a family's scheduled controller between its speeds, on the
    plant each neighbouring member's model predicts there (the member's model :func:`time_scaled`
    by the ratio of the speeds: in the angle domain a faster machine is a slower plant in
    points).

    Parameters
    ----------
    controllers : sequence of RepetitiveController
        The members, each with its model (of one structure to be interpolated; ``nearest``
        runs each member's own weights, of any structure).
    speeds : sequence of float
        Their speeds, increasing.
    schedule : {"interpolate", "nearest"}, optional
        The runtime's schedule: weights interpolated linearly, or the nearer member's.
    margin : float, optional
        Stable below ``1 - margin``.
    points : int, optional
        Speeds checked between two members (default 5, >= 1), besides the members'.

    Returns
    -------
    list of dict
        One a speed checked: ``speed``, ``radius`` (the largest of ``on``), ``on`` (the radius
        on each model it was computed on, by name: at a member's speed that member's own
        model, as the member's own check; between two members each one's model time-scaled to
        the speed), ``stable``.

    Raises
    ------
    ValueError
        Fewer than two controllers, speeds not increasing, controllers of other structures.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core import ident, repetitive, robustness
    >>> lag = ident.ARXModel(A=np.array([1.0, -0.8]), B=np.array([0.2]), delay=1)
    >>> slow = ident.PeriodicARXModel.from_lti(lag, 20)
    >>> fast = robustness.time_scaled(slow, 1.5)
    >>> members = [repetitive.RepetitiveController(m) for m in (slow, fast)]
    >>> rows = robustness.scheduled_radii(members, [10.0, 15.0], points=1)
    >>> [r["speed"] for r in rows], all(r["stable"] for r in rows)
    ([10.0, 12.5, 15.0], True)
    """
    controllers = list(controllers)
    if len(controllers) < 2 or not all(isinstance(c, RepetitiveController) for c in controllers):
        raise ValueError("controllers: expected two or more RepetitiveControllers")
    speeds = [float(v) for v in speeds]
    if len(speeds) != len(controllers) or any(b <= a for a, b in zip(speeds, speeds[1:])):
        raise ValueError("speeds: expected one increasing speed a controller")
    first = controllers[0]
    if schedule == "interpolate" and any(
            c.W.shape != first.W.shape or c.L != first.L or c.q_half != first.q_half
            for c in controllers):
        raise ValueError("controllers: of other structures (period, L, width, Q filter): "
                         "their weights cannot be interpolated (schedule 'nearest' can)")
    margin = number("margin", margin, low=0, high=1, high_open=True)
    points = integer("points", points, low=1)
    rows = []
    for i in range(len(speeds) - 1):
        grid = np.linspace(speeds[i], speeds[i + 1], points + 2)
        for v in (grid if i == 0 else grid[1:]):
            a = (v - speeds[i]) / (speeds[i + 1] - speeds[i])
            if schedule == "nearest":
                a = 1.0 if a > 0.5 else 0.0
            lo, hi = controllers[i], controllers[i + 1]
            if schedule == "nearest":
                scheduled = hi if a == 1.0 else lo
            else:
                scheduled = lo.with_weights((1.0 - a) * lo.W + a * hi.W)
            own = [(k, at) for k, at in ((i, speeds[i]), (i + 1, speeds[i + 1])) if v == at]
            pairs = own or [(i, speeds[i]), (i + 1, speeds[i + 1])]
            on = {}
            for k, at in pairs:             # at a member's speed its own model, as its check
                member = controllers[k]
                plant = member.model if v == at else time_scaled(member.model, v / at)
                name = (f"the {at:g} rev/s member's model" if v == at else
                        f"the {at:g} rev/s member's model time-scaled by {v / at:.4g}")
                on[name] = float(lifted_stability(scheduled, plant).spectral_radius)
            worst = max(on.values())
            rows.append({"speed": float(v), "radius": float(worst), "on": on,
                         "stable": bool(worst < 1 - margin)})
    return rows
