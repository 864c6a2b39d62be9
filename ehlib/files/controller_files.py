"""A designed controller as a file: what ``python -m ehlib design`` writes and ``export`` and
:func:`ehlib.deploy.runtime.load_controller` read.

Two laws, both run once a sample from point 0 of the period:

* ``repetitive``: the repetitive controller of eq. (15) with its feedforward, the command of the
  sample k at the point j = k mod N being ``in_nom[j] + ff[j] + u_rep(k)``; ``u_rep`` from the
  weights ``W`` (one row a phase) and the Q filter of order ``q_order``, from the error
  ``e = r - y`` of the measured output (the reference ``r`` in the output's units);
* ``learning``: a fixed input, ``in_nom[j] + ff[j]``, learnt between trials
  (``python -m ehlib learn`` writes the next one); the measured output is not used online.

The file is a JSON object::

    {"format": "ehlib-controller", "version": 2, "law": "repetitive" | "learning",
     "period": N, "dt": s or null, "units": [input, output] or null,
     "q_order": q, "L": d + nb, "tables": {"nominal_input": [N], "nominal_output": [N],
     "reference": [N], "feedforward": [N], "weights": [[...] N rows] (repetitive)},
     "bounds": [lower, upper] or null,
     "watchdog": {"nominal_rms": e, "noise_rms": s, "k": 1.5} or null, "sensor_faults": M,
     "mode": "table" | "plug-in", "ramp_periods": R,
     "robustness": {...the range of plant change checked...}, "model": {...} or null,
     "radii": [...the checks it passed...], "margin": m, "settings": {...}, "source": {...},
     "checksum": "sha256:..."}

``bounds`` are the command's limits (the runtime clamps its command to them); ``watchdog``
the RMS error of one period that the nominal input gave at the design (``nominal_rms``, the
nominal's periodic mean against the reference), the RMS of the sensor's noise in one period
that the design assumed (``noise_rms``; 0 in a file of before it) and the factor ``k``: the
runtime falls back to the nominal input once two periods in a row measure an RMS error above
the threshold ``k sqrt(nominal_rms^2 + noise_rms^2)`` (:attr:`StoredController.threshold`: a
healthy machine measures its noise on top of the nominal's error, so a threshold without it
trips on the noise alone); ``sensor_faults`` the non-finite measurements in one period that
latch the fallback (fewer are each stepped as a point skipped: :mod:`ehlib.deploy.runtime`;
absent in a file of before it: 1, a single one latches); ``robustness`` the range of gain and time scale of the
plant over which the design's lifted radius stays below ``1 - margin``
(:func:`ehlib.core.robustness.robust_range`); ``model`` the periodic model designed on (A, B,
delay), so that a family of controllers can be checked between its speeds; ``mode`` what the
command is (:data:`MODES`: the machine's whole input, or a correction added to its own
controller's command, whose fallback is a zero correction); ``ramp_periods`` the periods over
which the feedforward is ramped in after init. A version 1 file (no bounds, no watchdog) is read
as well, and a file of before ``mode`` and ``ramp_periods`` as a table with no ramp.

Every table is held as a real-time target holds it (:func:`ehlib.core.fixed_point.quantised`: fixed point
with :data:`ehlib.core.fixed_point.TABLE_BITS` fractional bits below its full scale), which is what makes
the integer tables of :mod:`ehlib.deploy.export` exact; a file whose tables are not on their grid (edited
by hand) is refused, as is every field of the wrong type or range, naming the file and the field.
The ``checksum`` (SHA-256 of the rest of the file, :func:`checksum`) is checked last: a file
whose fields are each well formed but edited after the design (its ``L`` against its weights,
its recorded radii) is refused too, since no field alone can show that it no longer is the
design that was checked.
"""
from __future__ import annotations

import hashlib
import json
import math
import pathlib
from dataclasses import dataclass, field

import numpy as np

from ..core.checks import integer
from ..core.fixed_point import quantised
from ..core.repetitive import q_filter_taps

FORMAT = "ehlib-controller"
VERSION = 2
#: The watchdog's factor by default: a period whose RMS error exceeds this many times the
#: nominal input's, twice in a row, trips it.
WATCHDOG_K = 1.5
#: ... in plug-in mode, where the nominal is the machine's own controller: a correction that
#: makes the measured error 20% worse than that controller's falls back to it.
WATCHDOG_K_PLUG_IN = 1.2


def sensor_faults_default(period):
    """The non-finite measurements in one period that latch the fallback by default: 5% of the
    period's points, at least one (a few lost samples are each held over; a sensor that keeps
    failing is not)."""
    return max(1, integer("period", period, low=1) // 20)
LAWS = ("repetitive", "learning")
#: What the command is: the machine's whole input (``table``: the nominal input plus the
#: correction, the fallback the nominal input alone) or a correction added to the command of a
#: controller the machine already runs (``plug-in``: the nominal input is zero, and the fallback
#: a zero correction, the machine's own controller alone).
MODES = ("table", "plug-in")
#: The periods over which a design's feedforward is ramped in by default after init.
RAMP_PERIODS = 2
TABLES = ("nominal_input", "nominal_output", "reference", "feedforward")


class ControllerFileError(ValueError):
    """A controller file that cannot be used; the message names the file and the field."""


@dataclass
class StoredController:
    """A controller as its file holds it (module docstring).

    Parameters
    ----------
    law : {"repetitive", "learning"}
        The control law.
    nominal_input, nominal_output, reference, feedforward : numpy.ndarray, shape (N,)
        The tables of one period, each on its fixed-point grid.
    W : numpy.ndarray, shape (N, width)
        The weights of eq. (15) (:attr:`ehlib.core.repetitive.RepetitiveController.W`); (N, 0) for
        the learning law.
    L : int
        The preview d + nb of the weights.
    q_order : int
        The order of the Q filter.
    dt : float, optional
        Sample time, s.
    units : tuple of str, optional
        ``(input unit, output unit)``.
    radii : list of dict, optional
        The checks the design passed (:meth:`ehlib.core.stability.Radius.as_dict`).
    margin : float, optional
        Their margin.
    settings, source : dict, optional
        The design's settings and what it was designed from.
    bounds : tuple of float, optional
        ``(lower, upper)``: the command's limits, clamped to by the runtime (None: none).
    nominal_rms : float, optional
        The RMS error of one period with the nominal input, recorded at the design for the
        watchdog (None: no watchdog).
    watchdog_k : float, optional
        The watchdog's factor (default :data:`WATCHDOG_K`).
    noise_rms : float, optional
        The RMS of the sensor's noise over one period the design assumed (default 0: none).
    sensor_faults : int, optional
        The non-finite measurements in one period that latch the fallback (default 1, as a
        file of before this field: a single one).
    mode : {"table", "plug-in"}, optional
        What the command is (:data:`MODES`; default ``"table"``, as a file of before it).
    ramp_periods : int, optional
        The periods over which the feedforward is ramped in after init (default 0, as a file
        of before it: at once).
    robustness : dict, optional
        The range of plant change checked (:func:`ehlib.core.robustness.robust_range`).
    model : dict, optional
        The periodic model designed on: ``{"A": [[...]], "B": [[...]], "delay": d}``.

    Attributes
    ----------
    period : int
        The period N, in samples.
    width : int
        Columns of ``W``.
    q : numpy.ndarray
        The Q filter's taps (:func:`ehlib.core.repetitive.q_filter_taps`).

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.files.controller_files import StoredController
    >>> z = np.zeros(4)
    >>> c = StoredController("learning", z, z, z, z, np.zeros((4, 0)), L=0, q_order=0)
    >>> c.period, c.width
    (4, 0)
    """

    law: str
    nominal_input: np.ndarray
    nominal_output: np.ndarray
    reference: np.ndarray
    feedforward: np.ndarray
    W: np.ndarray
    L: int
    q_order: int
    dt: float | None = None
    units: tuple | None = None
    radii: list = field(default_factory=list)
    margin: float = 0.02
    settings: dict = field(default_factory=dict)
    source: dict = field(default_factory=dict)
    bounds: tuple | None = None
    nominal_rms: float | None = None
    watchdog_k: float = WATCHDOG_K
    noise_rms: float = 0.0
    sensor_faults: int = 1
    robustness: dict = field(default_factory=dict)
    model: dict | None = None
    mode: str = "table"
    ramp_periods: int = 0

    def __post_init__(self):
        if self.law not in LAWS:
            raise ValueError(f"law: expected 'repetitive' or 'learning', got {self.law!r}")
        n = np.shape(self.nominal_input)[0] if np.ndim(self.nominal_input) == 1 else 0
        if n < 1:
            raise ValueError("nominal_input: expected one value a point of the period")
        for name in TABLES:
            value = np.asarray(getattr(self, name), dtype=float)
            if value.shape != (n,) or not np.all(np.isfinite(value)):
                raise ValueError(f"{name}: expected {n} finite values, got shape {value.shape}")
            setattr(self, name, value)
        W = np.asarray(self.W, dtype=float)
        if W.ndim != 2 or W.shape[0] != n or not np.all(np.isfinite(W)):
            raise ValueError(f"W: expected a finite ({n}, width) table, got shape {W.shape}")
        if self.law == "repetitive" and W.shape[1] < 1:
            raise ValueError("W: the repetitive law needs its weights")
        self.W = W
        self.L = integer("L", self.L, low=0)
        self.q_order = integer("q_order", self.q_order, low=0)
        if self.law == "repetitive" and n - self.L - self.q_order < 1:
            raise ValueError(f"L: {self.L} plus the Q filter's reach {self.q_order} leaves no "
                             f"causal horizon within the period {n}")
        if self.bounds is not None:
            try:
                low, high = (float(b) for b in self.bounds)
            except (TypeError, ValueError):
                raise ValueError(f"bounds: expected (lower, upper), got {self.bounds!r}") from None
            if not (math.isfinite(low) and math.isfinite(high) and low < high):
                raise ValueError(f"bounds: expected finite lower < upper, got {self.bounds!r}")
            self.bounds = (low, high)
        if self.nominal_rms is not None:
            value = self.nominal_rms
            if isinstance(value, bool) or not isinstance(value, (int, float, np.floating)) \
                    or not math.isfinite(value) or value <= 0:
                raise ValueError(f"nominal_rms: expected a positive RMS error, got {value!r}")
            self.nominal_rms = float(value)
        k = self.watchdog_k
        if isinstance(k, bool) or not isinstance(k, (int, float, np.floating)) \
                or not math.isfinite(k) or k <= 1:
            raise ValueError(f"watchdog_k: expected a factor > 1, got {k!r}")
        self.watchdog_k = float(k)
        s = self.noise_rms
        if isinstance(s, bool) or not isinstance(s, (int, float, np.floating)) \
                or not math.isfinite(s) or s < 0:
            raise ValueError(f"noise_rms: expected an RMS noise >= 0, got {s!r}")
        self.noise_rms = float(s)
        self.sensor_faults = integer("sensor_faults", self.sensor_faults, low=1)
        if self.mode not in MODES:
            raise ValueError(f"mode: expected one of {', '.join(MODES)}, got {self.mode!r}")
        if self.mode == "plug-in" and np.any(self.nominal_input != 0.0):
            raise ValueError("nominal_input: a plug-in controller's nominal input is the zero "
                             "correction (the machine's own controller alone)")
        self.ramp_periods = integer("ramp_periods", self.ramp_periods, low=0)

    @property
    def threshold(self):
        """The watchdog's threshold on one period's measured RMS error,
        ``k sqrt(nominal_rms^2 + noise_rms^2)`` (``k nominal_rms`` exactly without noise), or
        None without a watchdog."""
        if self.nominal_rms is None:
            return None
        if self.noise_rms == 0.0:
            return self.watchdog_k * self.nominal_rms
        e, s = self.nominal_rms, self.noise_rms
        return self.watchdog_k * math.sqrt(e * e + s * s)

    @property
    def period(self):
        return self.nominal_input.size

    @property
    def width(self):
        return self.W.shape[1]

    @property
    def q(self):
        return q_filter_taps(self.q_order)


def _floats(values):
    arr = np.asarray(values, dtype=float)
    return [float(v) for v in arr] if arr.ndim == 1 else [_floats(row) for row in arr]


def write_json(data, path):
    """Write the file content ``data`` (a dict) to ``path`` as the JSON files of this layer are
    written (indent 1, a final newline), the folder made if it is missing; returns the path."""
    if not isinstance(data, dict):
        raise ValueError(f"data: expected a dict, got {type(data).__name__}")
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data, indent=1) + "\n")
    return path


def checksum(data):
    """``"sha256:<hex>"`` of a controller file's content ``data`` (a dict) without its
    ``checksum`` field: the SHA-256 of its JSON with sorted keys (floats as JSON writes them,
    which reads back to the same numbers)."""
    if not isinstance(data, dict):
        raise ValueError(f"data: expected a dict, got {type(data).__name__}")
    body = {k: v for k, v in data.items() if k != "checksum"}
    text = json.dumps(body, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return "sha256:" + hashlib.sha256(text.encode("utf-8")).hexdigest()


def controller_to_dict(ctrl):
    """The file's content for ``ctrl`` (a :class:`StoredController`) as a dict, with its
    :func:`checksum`."""
    if not isinstance(ctrl, StoredController):
        raise ValueError(f"ctrl: expected a StoredController, got {type(ctrl).__name__}")
    tables = {name: _floats(getattr(ctrl, name)) for name in TABLES}
    tables["weights"] = _floats(ctrl.W)
    data = {"format": FORMAT, "version": VERSION, "law": ctrl.law, "period": ctrl.period,
            "dt": ctrl.dt, "units": None if ctrl.units is None else list(ctrl.units),
            "q_order": ctrl.q_order, "L": ctrl.L, "tables": tables, "radii": list(ctrl.radii),
            "margin": ctrl.margin, "settings": dict(ctrl.settings), "source": dict(ctrl.source),
            "bounds": None if ctrl.bounds is None else list(ctrl.bounds),
            "watchdog": None if ctrl.nominal_rms is None else {"nominal_rms": ctrl.nominal_rms,
                                                               "noise_rms": ctrl.noise_rms,
                                                               "k": ctrl.watchdog_k},
            "sensor_faults": ctrl.sensor_faults, "mode": ctrl.mode,
            "ramp_periods": ctrl.ramp_periods,
            "robustness": dict(ctrl.robustness), "model": ctrl.model}
    data["checksum"] = checksum(data)
    return data


def save_controller(ctrl, path):
    """Write ``ctrl`` to ``path`` (JSON; the folder is made if it is missing).

    Parameters
    ----------
    ctrl : StoredController
        The controller.
    path : str or pathlib.Path
        The file.

    Returns
    -------
    pathlib.Path
        The path written.

    Raises
    ------
    ValueError
        ``ctrl`` of another type.
    """
    return write_json(controller_to_dict(ctrl), path)


def _table(tables, name, shape, source):
    values = tables.get(name)
    if values is None:
        raise ControllerFileError(f"{source}: tables.{name}: missing")
    try:
        arr = np.array(values, dtype=float)
    except (TypeError, ValueError):
        raise ControllerFileError(f"{source}: tables.{name}: expected numbers") from None
    if any(isinstance(v, (bool, str)) for v in np.ravel(np.array(values, dtype=object))):
        raise ControllerFileError(f"{source}: tables.{name}: expected numbers")
    if arr.shape != shape:
        raise ControllerFileError(f"{source}: tables.{name}: expected shape {shape}, got "
                                  f"{arr.shape}")
    bad = np.argwhere(~np.isfinite(arr))
    if bad.size:
        raise ControllerFileError(f"{source}: tables.{name}, point {bad[0][0]}: not finite")
    if not np.array_equal(quantised(arr), arr):
        raise ControllerFileError(f"{source}: tables.{name}: not on its fixed-point grid "
                                  f"(ehlib.core.fixed_point.quantised): edited by hand? design it again")
    return arr


def load_controller_file(path):
    """The :class:`StoredController` of a file written by :func:`save_controller`, checked.

    Parameters
    ----------
    path : str or pathlib.Path
        The controller file.

    Returns
    -------
    StoredController

    Raises
    ------
    ControllerFileError
        (a ``ValueError``) naming the file and the field: a missing file, not JSON, not a
        controller, a newer version, a field of the wrong type, range or shape, a table that is
        not finite or not on its fixed-point grid, a checksum that does not match (the file was
        changed after the design wrote it).
    """
    path = pathlib.Path(path)
    source = str(path)
    if not path.is_file():
        raise ControllerFileError(f"path: no controller file at {source}")
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ControllerFileError(f"{source}: not a controller file (not JSON: {exc})") from None
    return controller_from_dict(data, source)


def controller_from_dict(data, source="data"):
    """The :class:`StoredController` a dict of a controller file's content describes, every
    field and the checksum checked (:func:`load_controller_file`; ``source`` names it in the
    errors)."""
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise ControllerFileError(f"{source}: not an ehlib controller file (no \"format\": "
                                  f"\"{FORMAT}\"; a model file? design a controller from it)")
    try:
        version = integer("version", data.get("version"), low=1)
        if version > VERSION:
            raise ValueError(f"version: {version} is newer than this ehlib reads ({VERSION})")
        period = integer("period", data.get("period"), low=1)
        L = integer("L", data.get("L"), low=0)
        q_order = integer("q_order", data.get("q_order"), low=0)
    except ValueError as exc:
        raise ControllerFileError(f"{source}: {exc}") from None
    law = data.get("law")
    if law not in LAWS:
        raise ControllerFileError(f"{source}: law: expected 'repetitive' or 'learning', got "
                                  f"{law!r}")
    dt, units = data.get("dt"), data.get("units")
    if dt is not None and (isinstance(dt, bool) or not isinstance(dt, (int, float))
                           or not math.isfinite(dt) or dt <= 0):
        raise ControllerFileError(f"{source}: dt: must be a positive sample time in s, got "
                                  f"{dt!r}")
    if units is not None and (not isinstance(units, list) or len(units) != 2
                              or not all(isinstance(u, str) and u for u in units)):
        raise ControllerFileError(f"{source}: units: expected [input unit, output unit]")
    tables = data.get("tables")
    if not isinstance(tables, dict):
        raise ControllerFileError(f"{source}: tables: missing")
    arrays = {name: _table(tables, name, (period,), source) for name in TABLES}
    weights = tables.get("weights")
    width = len(weights[0]) if isinstance(weights, list) and weights and \
        isinstance(weights[0], list) else 0
    W = _table(tables, "weights", (period, width), source) if width else np.zeros((period, 0))
    watchdog = data.get("watchdog")
    if watchdog is not None and not isinstance(watchdog, dict):
        raise ControllerFileError(f"{source}: watchdog: expected {{\"nominal_rms\": e, \"k\": "
                                  f"k}} or null")
    for name in ("robustness", "model"):
        if data.get(name) is not None and not isinstance(data.get(name), dict):
            raise ControllerFileError(f"{source}: {name}: expected an object")
    try:
        ctrl = StoredController(law=law, W=W, L=L, q_order=q_order,
                                dt=None if dt is None else float(dt),
                                units=None if units is None else tuple(units),
                                radii=list(data.get("radii", [])),
                                margin=float(data.get("margin", 0.02)),
                                settings=dict(data.get("settings", {})),
                                source=dict(data.get("source", {})),
                                bounds=data.get("bounds"),
                                nominal_rms=None if watchdog is None
                                else watchdog.get("nominal_rms"),
                                watchdog_k=WATCHDOG_K if watchdog is None
                                else watchdog.get("k", WATCHDOG_K),
                                noise_rms=0.0 if watchdog is None
                                else watchdog.get("noise_rms", 0.0),
                                sensor_faults=data.get("sensor_faults", 1),
                                mode=data.get("mode", "table"),
                                ramp_periods=data.get("ramp_periods", 0),
                                robustness=dict(data.get("robustness") or {}),
                                model=data.get("model"), **arrays)
    except ValueError as exc:
        raise ControllerFileError(f"{source}: {exc}") from None
    try:
        expected = checksum(data)
    except ValueError as exc:                  # a NaN or infinity somewhere outside the tables
        raise ControllerFileError(f"{source}: not as design wrote it ({exc})") from None
    if data.get("checksum") != expected:
        if "checksum" not in data:
            raise ControllerFileError(f"{source}: checksum: missing (a file of an earlier ehlib, "
                                      f"or edited by hand): design it again")
        raise ControllerFileError(f"{source}: checksum: does not match: the file was changed "
                                  f"after the design wrote it (edited by hand?); design it again")
    return ctrl
