"""A controller file exported as a real-time target holds it (``python -m ehlib export``).

Every table becomes integers with a power-of-two scale, ``value = integer * 2**exponent``, exact:
the tables of a controller file are on their fixed-point grid (:func:`ehlib.core.fixed_point.quantised`,
:data:`ehlib.core.fixed_point.TABLE_BITS` fractional bits below the table's full scale), so the integers
fit in 32 bits and the scale reproduces each value to the last bit. Three formats:

* ``json``: ``controller.json``, every table as ``{"integers": [...], "exponent": e, "scale":
  2**e}`` with the law, the period, the sample time, the units, L and the Q filter;
* ``csv``: ``tables.csv`` (one row a point: the integers of the nominal input and output, the
  reference and the feedforward), ``weights.csv`` (one row a point), ``q.csv`` and
  ``scales.csv`` (``table,exponent,scale``);
* ``c``: ``ehlib_controller.h`` and ``ehlib_controller.c``, plain C99, no allocation, no library
  at all, with exactly the interface::

      size_t ehlib_state_size(void);
      void ehlib_init(void *state);
      double ehlib_step(void *state, double measured_output);
      double ehlib_step_at(void *state, size_t point, double measured_output);
      void ehlib_set_speed(void *state, double revolutions_per_s);
      int ehlib_status(const void *state);
      void ehlib_applied(void *state, double value);
      int ehlib_rearm(void *state);
      unsigned long ehlib_irregular_points(void *state);

  ``ehlib_step_at`` is called at each encoder point (0 .. N-1) with the output measured there,
  and returns the command to apply (nominal + feedforward + repetitive correction, clamped to
  the bounds); a point skipped, repeated or out of order does not desynchronise it (what it
  does then: :mod:`ehlib.deploy.runtime`). ``ehlib_step`` counts the samples from point 0 after
  ``ehlib_init`` instead. ``ehlib_set_speed`` schedules a family between its speeds;
  ``ehlib_status`` reports the flags ``EHLIB_STATUS_WATCHDOG`` (tripped: the nominal input
  alone), ``EHLIB_STATUS_SPEED_OUT_OF_RANGE``, ``EHLIB_STATUS_POINT_IRREGULAR``,
  ``EHLIB_STATUS_CLAMPED``, ``EHLIB_STATUS_SENSOR`` (a measurement not finite: held over
  as a point skipped; the file's ``sensor_faults`` of them in one period trip the watchdog),
  ``EHLIB_STATUS_INPUT_LIMITED`` (``ehlib_applied`` told it the plant got another input than
  the command: the memory keeps what was applied) and ``EHLIB_STATUS_REARM_SAFE`` (tripped,
  and the last period under the fallback healthy: ``ehlib_rearm`` restores the memory of the
  last period that passed the watchdog). ``ehlib_irregular_points`` returns the points
  irregular since it was last called (``EHLIB_STATUS_POINT_IRREGULAR`` while not 0). The caller provides the state's memory, ``ehlib_state_size()`` bytes aligned for a
  ``double``. The arithmetic is the one of :class:`ehlib.deploy.runtime.Runtime`, term by term
  in the same order; compiled without contraction of multiply-adds (C99's default,
  ``-std=c99``) on an IEEE-754 machine it gives the same commands to the last bit.

:func:`compile_c` compiles the exported C into a shared library and runs it through ``ctypes``
(the tests and chapter 11 use it to run the C against the Python runtime).
"""
from __future__ import annotations

import ctypes
import json
import math
import pathlib
import shutil
import string
import subprocess

import numpy as np

from .._libm import ceil_log2
from ..core.checks import instance
from ..core.fixed_point import TABLE_BITS
from ..files.controller_files import TABLES, StoredController, load_controller_file
from ..files.family_files import ControllerFamily, is_family, load_family

FORMATS = ("c", "json", "csv")
HEADER = "ehlib_controller.h"
SOURCE = "ehlib_controller.c"
#: The C templates, filled by :func:`c_source`.
TEMPLATES = pathlib.Path(__file__).resolve().parent / "templates"


def integer_table(values, bits=TABLE_BITS):
    """``(integers, exponent)`` with ``values == integers * 2.0**exponent`` exactly.

    Parameters
    ----------
    values : array_like
        A table on its fixed-point grid (:func:`ehlib.core.fixed_point.quantised` with ``bits``).
    bits : int, optional
        Its fractional bits below the full scale (default :data:`ehlib.core.fixed_point.TABLE_BITS`).

    Returns
    -------
    integers : numpy.ndarray of int64
        The table's integers, each within +-2**bits.
    exponent : int
        The power of two of the scale (0 for an all-zero table).

    Raises
    ------
    ValueError
        A table that is not finite or not on its grid.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.deploy.export import integer_table
    >>> integer_table(np.array([0.75, 0.125, -0.3125]), bits=4)
    (array([12,  2, -5]), -4)
    """
    x = np.asarray(values, dtype=float)
    if not np.all(np.isfinite(x)):
        raise ValueError("values: a table must be finite")
    peak = float(np.max(np.abs(x))) if x.size else 0.0
    if peak == 0.0:
        return np.zeros(x.shape, dtype=np.int64), 0
    exponent = ceil_log2(peak) - int(bits)
    ints = np.round(np.ldexp(x, -exponent))
    if not np.array_equal(np.ldexp(ints, exponent), x):
        raise ValueError("values: not on the fixed-point grid of a stored table "
                         "(ehlib.core.fixed_point.quantised)")
    return ints.astype(np.int64), exponent


def tables(ctrl):
    """Every table of ``ctrl`` as ``name -> (integers, exponent)``: the nominal input and
    output, the reference, the feedforward, the weights of eq. (15) and the Q filter's taps
    (exact binary fractions: binomial coefficients over 4**q_order)."""
    instance("ctrl", ctrl, StoredController)
    out = {name: integer_table(getattr(ctrl, name)) for name in TABLES}
    out["weights"] = integer_table(ctrl.W) if ctrl.width else (np.zeros((ctrl.period, 0),
                                                                        np.int64), 0)
    taps = ctrl.q
    out["q"] = (np.round(np.ldexp(taps, 2 * ctrl.q_order)).astype(np.int64), -2 * ctrl.q_order)
    return out


def _header_data(ctrl):
    return {"law": ctrl.law, "period": ctrl.period, "dt": ctrl.dt,
            "units": None if ctrl.units is None else list(ctrl.units), "L": ctrl.L,
            "q_order": ctrl.q_order, "width": ctrl.width,
            "bounds": None if ctrl.bounds is None else list(ctrl.bounds),
            "watchdog": None if ctrl.nominal_rms is None else {
                "nominal_rms": ctrl.nominal_rms, "noise_rms": ctrl.noise_rms,
                "k": ctrl.watchdog_k, "threshold": ctrl.threshold},
            "sensor_faults": ctrl.sensor_faults}


def export(ctrl, fmt, folder):
    """Write ``ctrl`` in the format ``fmt`` into ``folder`` (made if it is missing).

    Parameters
    ----------
    ctrl : StoredController, ControllerFamily, str or pathlib.Path
        The controller, a family of them (``c`` or ``json``), or its file.
    fmt : {"c", "json", "csv"}
        The format (module docstring).
    folder : str or pathlib.Path
        Where the files go.

    Returns
    -------
    list of pathlib.Path
        The files written.

    Raises
    ------
    ValueError
        An unknown format, a controller file that is not valid, or a controller whose recorded
        stability checks are not all stable (a file must record at least one; a family: each
        member), a family as CSV.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> import numpy as np
    >>> from ehlib.files.controller_files import StoredController
    >>> from ehlib.deploy.export import export
    >>> z = np.zeros(4)
    >>> c = StoredController("learning", z + 1, z, z, z, np.zeros((4, 0)), L=0, q_order=0)
    >>> [p.name for p in export(c, "c", tempfile.mkdtemp())]
    ['ehlib_controller.h', 'ehlib_controller.c']
    """
    if fmt not in FORMATS:
        raise ValueError(f"fmt: expected one of {', '.join(FORMATS)}, got {fmt!r}")
    source = "ctrl"
    if not isinstance(ctrl, (StoredController, ControllerFamily)):
        source = str(ctrl)
        ctrl = load_family(ctrl) if is_family(ctrl) else load_controller_file(ctrl)
        members = ctrl.members if isinstance(ctrl, ControllerFamily) else [ctrl]
        if not all(m.radii for m in members):
            raise ValueError(f"{source}: radii: the file records no stability check; design "
                             f"it again")
    members = ctrl.members if isinstance(ctrl, ControllerFamily) else [ctrl]
    for m in members:
        unchecked = [r for r in m.radii if not isinstance(r, dict) or r.get("verdict") != "stable"]
        if unchecked:
            raise ValueError(f"{source}: radii: not every recorded check is stable ("
                             f"{unchecked[0]!r}): a controller is exported only when it is")
    folder = pathlib.Path(folder)
    if isinstance(ctrl, ControllerFamily) and fmt == "csv":
        raise ValueError("fmt: a family is exported as c or json (one table a member)")
    folder.mkdir(parents=True, exist_ok=True)
    if fmt == "json":
        def one(m):
            return dict(_header_data(m), tables={
                name: {"integers": ints.tolist(), "exponent": e, "scale": math.ldexp(1.0, e)}
                for name, (ints, e) in tables(m).items()})
        data = one(ctrl) if isinstance(ctrl, StoredController) else {
            "schedule": ctrl.schedule, "speeds": list(ctrl.speeds),
            "members": [one(m) for m in ctrl.members]}
        path = folder / "controller.json"
        path.write_text(json.dumps(data, indent=1) + "\n")
        return [path]
    if fmt == "csv":
        t = tables(ctrl)
        rows = ["point," + ",".join(TABLES)]
        for j in range(ctrl.period):
            rows.append(",".join([str(j)] + [str(int(t[name][0][j])) for name in TABLES]))
        paths = [folder / "tables.csv", folder / "weights.csv", folder / "q.csv",
                 folder / "scales.csv"]
        paths[0].write_text("\n".join(rows) + "\n")
        weights = ["point," + ",".join(f"w{l}" for l in range(ctrl.width))]
        weights += [",".join([str(j)] + [str(int(v)) for v in t["weights"][0][j]])
                    for j in range(ctrl.period)]
        paths[1].write_text("\n".join(weights) + "\n")
        paths[2].write_text("tap,q\n" + "\n".join(f"{c},{int(v)}" for c, v in
                                                   enumerate(t["q"][0])) + "\n")
        paths[3].write_text("table,exponent,scale\n" + "\n".join(
            f"{name},{e},{math.ldexp(1.0, e)!r}" for name, (_, e) in t.items()) + "\n")
        return paths
    header, source = c_source(ctrl)
    (folder / HEADER).write_text(header)
    (folder / SOURCE).write_text(source)
    return [folder / HEADER, folder / SOURCE]


def _c_array(name, ints, ctype="int32_t"):
    """A ``static const`` C array of integers of any number of dimensions."""
    ints = np.asarray(ints)

    def body(a, depth):
        if a.ndim == 1:
            return "{" + ", ".join(str(int(v)) for v in a) + "}"
        joint = ",\n" + "    " * (depth + 1)
        return "{\n" + "    " * (depth + 1) + joint.join(body(r, depth + 1) for r in a) + "}"

    dims = "".join(f"[{n}]" for n in ints.shape)
    if ints.ndim == 1:
        return f"static const {ctype} {name}{dims} = {body(ints, 0)};\n"
    return f"static const {ctype} {name}{dims} = {body(ints, 0)};\n"


def _scale(e):
    return f"{math.ldexp(1.0, e).hex()}  /* 2^{e} */"


def _template(name):
    """The text of ``templates/<name>`` beside this module, as a :class:`string.Template`."""
    return string.Template((TEMPLATES / name).read_text())


def _double(value):
    """A double as C99 writes it exactly (a hexadecimal floating constant)."""
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"value: not finite ({value})")
    return f"{value.hex()}  /* {value!r} */"


def _tables_c(members):
    """The C tables of ``members`` (one controller: plain tables; a family: one row a member)
    and the accessors the step reads them by."""
    family = len(members) > 1
    ts = [tables(m) for m in members]
    arrays, accessors = [], []
    used = [("nominal_input", "NOMINAL_INPUT", "NOMINAL"), ("feedforward", "FEEDFORWARD", "FF"),
            ("reference", "REFERENCE", "REFERENCE")]
    if members[0].width:
        used.append(("weights", "WEIGHTS", "WEIGHT"))
    width = max(m.width for m in members)
    for name, table, access in used:    # the nominal output is not used online: not in the C
        if name == "weights":           # each member's padded with zeros to the widest
            ints = [np.pad(t[name][0], ((0, 0), (0, width - t[name][0].shape[1])))
                    for t in ts]
        else:
            ints = [t[name][0] for t in ts]
        ints = np.array(ints) if family else ints[0]
        arrays.append(_c_array(table, ints))
        if family:
            scales = ", ".join(f"{math.ldexp(1.0, t[name][1]).hex()}" for t in ts)
            arrays.append(f"static const double {table}_SCALE[{len(members)}] = {{{scales}}};\n")
        else:
            arrays.append(f"static const double {table}_SCALE = {_scale(ts[0][name][1])};\n")
        index = "[p][l]" if name == "weights" else "[j]"
        args = "(s, p, l)" if name == "weights" else "(s, j)"
        if family:
            lo = f"({table}[(s)->lo]{index} * {table}_SCALE[(s)->lo])"
            hi = f"({table}[(s)->hi]{index} * {table}_SCALE[(s)->hi])"
            accessors.append(f"#define {access}{args} ((1.0 - (s)->a) * {lo} + (s)->a * {hi})")
        else:
            accessors.append(f"#define {access}{args} ({table}{index} * {table}_SCALE)")
    if family:
        arrays.append(f"static const unsigned int PREVIEWS[{len(members)}] = {{"
                      + ", ".join(str(m.L) for m in members) + "};  /* each member's L */\n")
        accessors.append("#define PREVIEW(s) PREVIEWS[(s)->lo]")
    else:
        accessors.append(f"#define PREVIEW(s) {members[0].L}")
    if members[0].width:
        ints, e = ts[0]["q"]
        arrays.append(_c_array("Q", ints[::-1]))
        arrays.append(f"static const double Q_SCALE = {_scale(e)};\n")
    watchdog = all(m.nominal_rms is not None for m in members)
    if watchdog:
        values = ", ".join(_double(m.threshold).split()[0] for m in members)
        arrays.append(f"static const double THRESHOLDS[{len(members)}] = {{{values}}};"
                      f"  /* k sqrt(nominal^2 + noise^2), RMS error */\n")
        accessors.append("#define THRESHOLD(s) ((1.0 - (s)->a) * THRESHOLDS[(s)->lo] + (s)->a * "
                         "THRESHOLDS[(s)->hi])" if family else "#define THRESHOLD(s) THRESHOLDS[0]")
    if members[0].bounds is not None:
        low, high = members[0].bounds
        arrays.append(f"static const double LOWER = {_double(low)};\n"
                      f"static const double UPPER = {_double(high)};\n")
    return "".join(arrays), "\n".join(accessors) + "\n", watchdog


def c_source(ctrl):
    """``(header, source)``: the C99 text of ``ctrl`` (module docstring), from the templates
    ``templates/ehlib_controller.h``, ``ehlib_controller.c`` and the step of its law
    (``step_repetitive.c`` or ``step_learning.c``, with ``command_of_*.c``), filled with its
    tables; a family's tables hold one row a member and its speeds.

    Parameters
    ----------
    ctrl : StoredController or ControllerFamily
        The controller, or a family of them.

    Returns
    -------
    header, source : str
        ``ehlib_controller.h`` and ``ehlib_controller.c``.

    Raises
    ------
    ValueError
        ``ctrl`` of another type.
    """
    if isinstance(ctrl, ControllerFamily):
        members, speeds, nearest = ctrl.members, ctrl.speeds, ctrl.schedule == "nearest"
    else:
        instance("ctrl", ctrl, StoredController)
        members, speeds, nearest = [ctrl], None, False
    first = members[0]
    N, width, h = first.period, max(max(m.width for m in members), 1), first.q_order
    about = (f"/* ehlib controller: law {first.law}, period {N} points"
             + (f", sample time {first.dt!r} s" if first.dt and speeds is None else "")
             + (f", input in {first.units[0]}, output in {first.units[1]}" if first.units else "")
             + ("" if speeds is None else
                f", a family over {len(speeds)} speeds, {speeds[0]:g} to {speeds[-1]:g} "
                f"revolutions a second ({ctrl.schedule})")
             + ".\n   Written by python -m ehlib export; call ehlib_step_at at each encoder "
               "point (or ehlib_step\n   once a sample from point 0) after ehlib_init, with the "
               "output measured there:\n   it returns the command to apply. */\n")
    header = _template(HEADER).substitute(
        about=about, period=N,
        sample_time=f"#define EHLIB_SAMPLE_TIME {first.dt!r}\n" if first.dt and speeds is None
        else "")
    arrays, accessors, watchdog = _tables_c(members)
    if speeds is not None:
        arrays += (f"static const double SPEEDS[{len(speeds)}] = {{"
                   + ", ".join(float(v).hex() for v in speeds) + "};  /* revolutions a second */\n")
    law = "repetitive" if first.width else "learning"
    step = (TEMPLATES / f"step_{law}.c").read_text()
    command_of = (TEMPLATES / f"command_of_{law}.c").read_text()
    source = _template(SOURCE).substitute(
        about=about, period=N, width=width, reach=h, ring=N + h + 1,
        members=len(members), nearest=int(nearest), watchdog=int(watchdog),
        sensor_faults=min(m.sensor_faults for m in members),
        ramp=first.ramp_periods * N, learning=int(law == "learning"),
        outside_nearest=int(speeds is not None and ctrl.outside == "nearest"),
        bounded=int(first.bounds is not None), tables=arrays, accessors=accessors, step=step,
        command_of=command_of)
    return header, source


class CompiledController:
    """The exported C, compiled into a shared library and called through ``ctypes``:
    :meth:`init`, :meth:`step`, :meth:`step_at`, :meth:`set_speed`, :meth:`status`,
    :meth:`applied`, :meth:`rearm` and :meth:`irregular_points` are ``ehlib_init``,
    ``ehlib_step``, ``ehlib_step_at``, ``ehlib_set_speed``, ``ehlib_status``, ``ehlib_applied``,
    ``ehlib_rearm`` and ``ehlib_irregular_points``
    on a state of ``ehlib_state_size()`` bytes held here."""

    def __init__(self, library):
        if not pathlib.Path(library).is_file():
            raise ValueError(f"library: no compiled controller at {library} (compile_c)")
        self.library = ctypes.CDLL(str(library))
        self.library.ehlib_state_size.restype = ctypes.c_size_t
        self.library.ehlib_step.restype = ctypes.c_double
        self.library.ehlib_step.argtypes = [ctypes.c_void_p, ctypes.c_double]
        self.library.ehlib_init.argtypes = [ctypes.c_void_p]
        self.library.ehlib_step_at.restype = ctypes.c_double
        self.library.ehlib_step_at.argtypes = [ctypes.c_void_p, ctypes.c_size_t, ctypes.c_double]
        self.library.ehlib_set_speed.argtypes = [ctypes.c_void_p, ctypes.c_double]
        self.library.ehlib_status.restype = ctypes.c_int
        self.library.ehlib_status.argtypes = [ctypes.c_void_p]
        self.library.ehlib_applied.argtypes = [ctypes.c_void_p, ctypes.c_double]
        self.library.ehlib_rearm.restype = ctypes.c_int
        self.library.ehlib_rearm.argtypes = [ctypes.c_void_p]
        self.library.ehlib_irregular_points.restype = ctypes.c_ulong
        self.library.ehlib_irregular_points.argtypes = [ctypes.c_void_p]
        size = self.library.ehlib_state_size()
        self.state = (ctypes.c_double * (-(-size // 8)))()      # aligned for a double
        self.init()

    def init(self):
        self.library.ehlib_init(self.state)

    def step(self, measured_output):
        return self.library.ehlib_step(self.state, float(measured_output))

    def step_at(self, point, measured_output):
        return self.library.ehlib_step_at(self.state, int(point), float(measured_output))

    def set_speed(self, revolutions_per_s):
        self.library.ehlib_set_speed(self.state, float(revolutions_per_s))

    def status(self):
        return int(self.library.ehlib_status(self.state))

    def applied(self, value):
        self.library.ehlib_applied(self.state, float(value))

    def rearm(self):
        return bool(self.library.ehlib_rearm(self.state))

    def irregular_points(self):
        return int(self.library.ehlib_irregular_points(self.state))


def compile_c(folder, compiler=None):
    """Compile the C that :func:`export` wrote into ``folder`` (``-std=c99 -O2 -Wall -Wextra
    -pedantic -Werror``, as a shared library with ``-lm``) and load it.

    Parameters
    ----------
    folder : str or pathlib.Path
        The folder holding ``ehlib_controller.c`` and ``.h``; the library is written there.
    compiler : str, optional
        The compiler (default ``gcc``, else ``cc``, on the PATH).

    Returns
    -------
    CompiledController

    Raises
    ------
    ValueError
        No source in ``folder``, no compiler, or a compilation that fails (its messages).
    """
    folder = pathlib.Path(folder)
    if not (folder / SOURCE).is_file():
        raise ValueError(f"folder: no {SOURCE} in {folder} (python -m ehlib export --format c)")
    compiler = compiler or shutil.which("gcc") or shutil.which("cc")
    if compiler is None:
        raise ValueError("compiler: no C compiler (gcc or cc) on the PATH")
    library = folder / "libehlib_controller.so"
    done = subprocess.run([compiler, "-std=c99", "-O2", "-Wall", "-Wextra", "-pedantic",
                           "-Werror", "-shared", "-fPIC", "-o", str(library), str(folder / SOURCE),
                           "-lm"], capture_output=True, text=True)
    if done.returncode:
        raise ValueError(f"compiler: {compiler} failed on {folder / SOURCE}:\n{done.stderr}")
    return CompiledController(library)
