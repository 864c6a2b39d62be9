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
  but libm, with exactly the interface::

      size_t ehlib_state_size(void);
      void ehlib_init(void *state);
      double ehlib_step(void *state, double measured_output);

  ``ehlib_step`` is called once a sample, from point 0 of the period after ``ehlib_init``, with
  the output measured at that sample, and returns the command to apply at that sample (nominal
  + feedforward + repetitive correction). The caller provides the state's memory,
  ``ehlib_state_size()`` bytes aligned for a ``double``. The arithmetic is the one of
  :class:`ehlib.deploy.runtime.Runtime`, term by term in the same order; compiled without contraction of
  multiply-adds (C99's default, ``-std=c99``) on an IEEE-754 machine it gives the same commands
  to the last bit. A measurement that is NaN gives a NaN command: check the sensor before the
  call.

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

from ..core.checks import instance
from ..core.fixed_point import TABLE_BITS
from ..files.controller_files import TABLES, StoredController, load_controller_file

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
    exponent = int(math.ceil(math.log2(peak))) - int(bits)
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
            "q_order": ctrl.q_order, "width": ctrl.width}


def export(ctrl, fmt, folder):
    """Write ``ctrl`` in the format ``fmt`` into ``folder`` (made if it is missing).

    Parameters
    ----------
    ctrl : StoredController or str or pathlib.Path
        The controller, or its file.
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
        stability checks are not all stable (a file must record at least one).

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
    if not isinstance(ctrl, StoredController):
        source = str(ctrl)
        ctrl = load_controller_file(ctrl)
        if not ctrl.radii:
            raise ValueError(f"{source}: radii: the file records no stability check; design "
                             f"it again")
    unchecked = [r for r in ctrl.radii if not isinstance(r, dict) or r.get("verdict") != "stable"]
    if unchecked:
        raise ValueError(f"{source}: radii: not every recorded check is stable ("
                         f"{unchecked[0]!r}): a controller is exported only when it is")
    folder = pathlib.Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    t = tables(ctrl)
    if fmt == "json":
        data = dict(_header_data(ctrl), tables={
            name: {"integers": ints.tolist(), "exponent": e, "scale": 2.0 ** e}
            for name, (ints, e) in t.items()})
        path = folder / "controller.json"
        path.write_text(json.dumps(data, indent=1) + "\n")
        return [path]
    if fmt == "csv":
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
            f"{name},{e},{2.0 ** e!r}" for name, (_, e) in t.items()) + "\n")
        return paths
    header, source = c_source(ctrl)
    (folder / HEADER).write_text(header)
    (folder / SOURCE).write_text(source)
    return [folder / HEADER, folder / SOURCE]


def _c_array(name, ints, ctype="int32_t"):
    ints = np.asarray(ints)
    if ints.ndim == 1:
        body = ", ".join(str(int(v)) for v in ints)
        return f"static const {ctype} {name}[{ints.size}] = {{{body}}};\n"
    rows = ",\n    ".join("{" + ", ".join(str(int(v)) for v in row) + "}" for row in ints)
    return (f"static const {ctype} {name}[{ints.shape[0]}][{ints.shape[1]}] = {{\n    "
            f"{rows}\n}};\n")


def _scale(e):
    return f"{float(2.0 ** e).hex()}  /* 2^{e} */"


def _template(name):
    """The text of ``templates/<name>`` beside this module, as a :class:`string.Template`."""
    return string.Template((TEMPLATES / name).read_text())


def c_source(ctrl):
    """``(header, source)``: the C99 text of ``ctrl`` (module docstring), from the templates
    ``templates/ehlib_controller.h``, ``ehlib_controller.c`` and the step of its law
    (``step_repetitive.c`` or ``step_learning.c``), filled with its tables.

    Parameters
    ----------
    ctrl : StoredController
        The controller.

    Returns
    -------
    header, source : str
        ``ehlib_controller.h`` and ``ehlib_controller.c``.

    Raises
    ------
    ValueError
        ``ctrl`` of another type.
    """
    t = tables(ctrl)
    N, L, width, h = ctrl.period, ctrl.L, max(ctrl.width, 1), ctrl.q_order
    about = (f"/* ehlib controller: law {ctrl.law}, period {N} samples"
             + (f", sample time {ctrl.dt!r} s" if ctrl.dt else "")
             + (f", input in {ctrl.units[0]}, output in {ctrl.units[1]}" if ctrl.units else "")
             + ".\n   Written by python -m ehlib export; call ehlib_step once a sample from "
               "point 0 after\n   ehlib_init, with the output measured at that sample: it "
               "returns the command to apply. */\n")
    header = _template(HEADER).substitute(
        about=about, period=N,
        sample_time=f"#define EHLIB_SAMPLE_TIME {ctrl.dt!r}\n" if ctrl.dt else "")
    arrays = []
    used = ("nominal_input", "feedforward") + (("reference",) if ctrl.width else ())
    for name in used:                    # the nominal output is not used online: not in the C
        ints, e = t[name]
        arrays.append(_c_array(name.upper(), ints))
        arrays.append(f"static const double {name.upper()}_SCALE = {_scale(e)};\n")
    if ctrl.width:
        ints, e = t["weights"]
        arrays.append(_c_array("WEIGHTS", ints))
        arrays.append(f"static const double WEIGHTS_SCALE = {_scale(e)};\n")
        ints, e = t["q"]
        arrays.append(_c_array("Q", ints[::-1]))
        arrays.append(f"static const double Q_SCALE = {_scale(e)};\n")
    step = (TEMPLATES / ("step_repetitive.c" if ctrl.width else "step_learning.c")).read_text()
    source = _template(SOURCE).substitute(about=about, period=N, preview=L, width=width, reach=h,
                                          ring=N + h + 1, tables="".join(arrays), step=step)
    return header, source


class CompiledController:
    """The exported C, compiled into a shared library and called through ``ctypes``:
    :meth:`init` and :meth:`step` are ``ehlib_init`` and ``ehlib_step`` on a state of
    ``ehlib_state_size()`` bytes held here."""

    def __init__(self, library):
        if not pathlib.Path(library).is_file():
            raise ValueError(f"library: no compiled controller at {library} (compile_c)")
        self.library = ctypes.CDLL(str(library))
        self.library.ehlib_state_size.restype = ctypes.c_size_t
        self.library.ehlib_step.restype = ctypes.c_double
        self.library.ehlib_step.argtypes = [ctypes.c_void_p, ctypes.c_double]
        self.library.ehlib_init.argtypes = [ctypes.c_void_p]
        size = self.library.ehlib_state_size()
        self.state = (ctypes.c_double * (-(-size // 8)))()      # aligned for a double
        self.init()

    def init(self):
        self.library.ehlib_init(self.state)

    def step(self, measured_output):
        return self.library.ehlib_step(self.state, float(measured_output))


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
