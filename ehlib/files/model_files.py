r"""Identified models as files: one plain JSON format for :class:`~ehlib.core.ident.ARXModel` and
:class:`~ehlib.core.ident.PeriodicARXModel`, so that a model fitted on hardware can be kept, shared and
checked later (``python -m ehlib fit`` writes one, ``python -m ehlib check`` reads one).

The file is a JSON object::

    {"format": "ehlib-arx-model", "version": 3,
     "kind": "lti" | "periodic",
     "period": N (periodic only), "na": n, "nb": m, "delay": d, "window": w (periodic only),
     "A": [...] or [[...], ...], "B": [...] or [[...], ...],
     "dt": sample time in s or null, "units": [input unit, output unit] or null,
     "nominal": {"input": [N values], "output": [N values]} (optional: the nominal trajectories
                the model's deviations are about, eqs. 6-7, when the fit subtracted one),
     "fitted_on": {...}   (what the model was fitted on: free-form, e.g. the log and its length)
     ... and the fit's diagnostics (condition numbers, cycles used, prediction errors),
     "checksum": "sha256:..." (of the rest, as a controller file's)}

Coefficients follow the convention of :mod:`ehlib.core.ident`: powers of :math:`q^{-1}`,
``A[..., 0] == 1``, :math:`A(q^{-1})\, y(k) = B(q^{-1})\, u(k - d)`, in the units of ``units``.
Floats are written with Python's shortest round-trip representation, so ``load_model(path)``
after ``model.save(path)`` gives the same numbers to the last bit. A file is checked field by
field when it is read (types, integers, ``delay >= 0``, shapes, finite coefficients, the sample
time, the units, the format version): an error names the file, the field and, for a coefficient,
the point and its index. The ``checksum`` (:func:`ehlib.files.controller_files.checksum`) is
checked last: a file whose fields are each well formed but changed by hand after ``fit`` wrote
it (a B times 3, another ``dt``) is refused, since no field alone can show it. Version 1 and 2
files (no checksum; version 1 no sample time, units or nominal either) are read as well.
"""
from __future__ import annotations

import json
import math
import pathlib

import numpy as np

from ..core.checks import integer
from ..core.ident import ARXModel, PeriodicARXModel
from ..core.nominal import Nominal
from .controller_files import checksum, write_json

FORMAT = "ehlib-arx-model"
VERSION = 3
#: The first version whose files carry a checksum.
CHECKSUMMED = 3


class ModelFileError(ValueError):
    """A model file that cannot be used; the message names the file and the field."""


def _floats(values):
    """A nested list of floats, NaN and infinities as strings (JSON has none)."""
    def one(v):
        v = float(v)
        return v if math.isfinite(v) else repr(v)
    arr = np.asarray(values, dtype=float)
    return [one(v) for v in arr] if arr.ndim == 1 else [_floats(row) for row in arr]


def model_to_dict(model, fitted_on=None, nominal=None):
    """The file's content for ``model`` as a dict (see the module docstring); ``nominal`` (an
    :class:`ehlib.core.nominal.Nominal`, optional) is kept with it."""
    if not isinstance(model, (ARXModel, PeriodicARXModel)):
        raise ValueError(f"model: expected an ARXModel or a PeriodicARXModel, got "
                         f"{type(model).__name__}")
    fitted = {} if fitted_on is None else dict(fitted_on)
    meta = {"dt": None if model.dt is None else float(model.dt),
            "units": None if model.units is None else list(model.units)}
    if isinstance(model, PeriodicARXModel):
        data = {"format": FORMAT, "version": VERSION, "kind": "periodic",
                "period": int(model.period), "na": int(model.na), "nb": int(model.nb),
                "delay": int(model.delay), "window": int(model.window),
                "A": _floats(model.A), "B": _floats(model.B), **meta,
                "cycles_used": [int(c) for c in model.cycles_used],
                "condition_numbers": _floats(model.condition_numbers), "fitted_on": fitted}
    elif isinstance(model, ARXModel):
        data = {"format": FORMAT, "version": VERSION, "kind": "lti", "na": int(model.na),
                "nb": int(model.nb), "delay": int(model.delay),
                "A": _floats(model.A), "B": _floats(model.B), **meta,
                "condition_number": _floats([model.condition_number])[0],
                "prediction_error": _floats(model.prediction_error), "fitted_on": fitted}
    else:
        raise ValueError(f"model: expected an ARXModel or a PeriodicARXModel, got "
                         f"{type(model).__name__}")
    if nominal is not None:
        data["nominal"] = {"input": _floats(nominal.input), "output": _floats(nominal.output),
                           "input_se": _floats(nominal.input_se),
                           "output_se": _floats(nominal.output_se),
                           "periods": int(nominal.periods)}
    data["checksum"] = checksum(data)
    return data


def save_model(model, path, fitted_on=None, nominal=None):
    """Write ``model`` to ``path`` (JSON, see the module docstring); the folder is made if it is
    missing.

    Parameters
    ----------
    model : ehlib.core.ident.ARXModel or ehlib.core.ident.PeriodicARXModel
        The model.
    path : str or pathlib.Path
        The file to write.
    fitted_on : dict, optional
        What the model was fitted on (kept in the file).
    nominal : ehlib.core.nominal.Nominal, optional
        The nominal trajectories the model's deviations are about.

    Returns
    -------
    pathlib.Path
        The path written.

    Raises
    ------
    ValueError
        ``model`` of another type.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> import numpy as np
    >>> from ehlib.core import ident
    >>> from ehlib.files.model_files import load_model, save_model
    >>> model = ident.ARXModel(A=np.array([1.0, -0.5]), B=np.array([0.5]), delay=1, dt=0.5e-3)
    >>> path = save_model(model, pathlib.Path(tempfile.mkdtemp()) / "model.json")
    >>> again = load_model(path)
    >>> bool(np.array_equal(again.A, model.A)), again.dt
    (True, 0.0005)
    """
    return write_json(model_to_dict(model, fitted_on, nominal), path)


def _field(data, name, source):
    if name not in data:
        raise ModelFileError(f"{source}: {name}: missing")
    return data[name]


def _integer(data, name, source, low=0, default=None):
    value = data.get(name, default) if default is not None else _field(data, name, source)
    try:
        return integer(name, value, low=low)
    except ValueError as exc:
        raise ModelFileError(f"{source}: {exc}") from None


def _number(value, where, finite=True):
    """A number of the file: a JSON number, or (for a diagnostic) "nan", "inf" or "-inf"."""
    if isinstance(value, str) and not finite and value in ("nan", "inf", "-inf"):
        return float(value)
    if isinstance(value, str) and value in ("nan", "inf", "-inf"):
        raise ModelFileError(f"{where}: not finite ({value})")
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ModelFileError(f"{where}: expected a number, got {value!r}")
    value = float(value)
    if finite and not math.isfinite(value):
        raise ModelFileError(f"{where}: not finite ({value})")
    return value


def _coefficients(data, name, shape, source):
    """The coefficient array ``name`` of the shape (points, coefficients) or (coefficients,)."""
    values = _field(data, name, source)
    rows = shape[0] if len(shape) == 2 else None
    width = shape[-1]
    expected = (f"expected {rows} points of {width} coefficients" if rows is not None
                else f"expected {width} coefficients")
    if not isinstance(values, list) or (rows is not None and len(values) != rows) \
            or (rows is None and len(values) != width):
        raise ModelFileError(f"{source}: {name}: {expected}")
    table = values if rows is not None else [values]
    out = np.zeros((len(table), width))
    for p, row in enumerate(table):
        at = f"{source}: {name}" + (f", point {p}" if rows is not None else "")
        if not isinstance(row, list) or len(row) != width:
            got = f"{len(row)}" if isinstance(row, list) else type(row).__name__
            raise ModelFileError(f"{at}: expected {width} coefficients, got {got}")
        for i, value in enumerate(row):
            out[p, i] = _number(value, f"{at}, coefficient {i}")
    return out if rows is not None else out[0]


def _diagnostics(data, name, size, source, kind=float):
    """An optional list of diagnostics (empty, or one a point): numbers, NaN and inf allowed."""
    values = data.get(name, [])
    if not isinstance(values, list) or (values and len(values) != size):
        raise ModelFileError(f"{source}: {name}: expected a list of {size} values or none")
    if kind is int:
        return np.array([_integer({name: v}, name, source) for v in values], dtype=int)
    return np.array([_number(v, f"{source}: {name}, point {p}", finite=False)
                     for p, v in enumerate(values)], dtype=float)


def _meta(data, source, version):
    """``(dt, units)`` of the file (version 2; None in a version 1 file)."""
    dt, units = data.get("dt"), data.get("units")
    if dt is not None and (isinstance(dt, bool) or not isinstance(dt, (int, float))
                           or not math.isfinite(dt) or dt <= 0):
        raise ModelFileError(f"{source}: dt: must be a positive sample time in s, got {dt!r}")
    if units is not None and (not isinstance(units, list) or len(units) != 2
                              or not all(isinstance(u, str) and u for u in units)):
        raise ModelFileError(f"{source}: units: expected [input unit, output unit], two "
                             f"non-empty strings, got {units!r}")
    return (None if dt is None else float(dt)), (None if units is None else tuple(units))


def model_from_dict(data, source="data"):
    """The model a dict of the file's content describes, every field checked (module docstring).

    Parameters
    ----------
    data : dict
        The file's content.
    source : str, optional
        The file's name, which every error starts with.

    Returns
    -------
    ehlib.core.ident.ARXModel or ehlib.core.ident.PeriodicARXModel
        The model.

    Raises
    ------
    ModelFileError
        (a ``ValueError``) naming ``source``, the field and the point: not a model file, a
        newer version, a missing field, a field of the wrong type or range, coefficients of the
        wrong shape, not numbers or not finite, ``A[..., 0] != 1``.
    """
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise ModelFileError(f"{source}: not an ehlib model file (no \"format\": \"{FORMAT}\")")
    version = data.get("version")
    if isinstance(version, bool) or not isinstance(version, int) or version < 1:
        raise ModelFileError(f"{source}: version: must be an integer >= 1, got {version!r}")
    if version > VERSION:
        raise ModelFileError(f"{source}: model file format version {version} is newer than this "
                             f"ehlib reads ({VERSION}); upgrade ehlib")
    kind = _field(data, "kind", source)
    if kind not in ("lti", "periodic"):
        raise ModelFileError(f"{source}: kind: expected 'lti' or 'periodic', got {kind!r}")
    na, nb = _integer(data, "na", source), _integer(data, "nb", source)
    delay = _integer(data, "delay", source)
    dt, units = _meta(data, source, version)
    if kind == "periodic":
        period = _integer(data, "period", source, low=1)
        window = _integer(data, "window", source, default=0)
        A = _coefficients(data, "A", (period, na + 1), source)
        B = _coefficients(data, "B", (period, nb + 1), source)
        bad = np.flatnonzero(A[:, 0] != 1.0)
        if bad.size:
            raise ModelFileError(f"{source}: A, point {bad[0]}, coefficient 0: must be 1 "
                                 f"(A(q^-1) = 1 + A_1 q^-1 + ...), got {A[bad[0], 0]!r}")
        if "nominal" in data:
            _nominal(data["nominal"], period, source)
        _check_sum(data, source, version)
        return PeriodicARXModel(
            A=A, B=B, delay=delay, window=window, dt=dt, units=units,
            cycles_used=_diagnostics(data, "cycles_used", period, source, kind=int),
            condition_numbers=_diagnostics(data, "condition_numbers", period, source))
    A = _coefficients(data, "A", (na + 1,), source)
    B = _coefficients(data, "B", (nb + 1,), source)
    if A[0] != 1.0:
        raise ModelFileError(f"{source}: A, coefficient 0: must be 1, got {A[0]!r}")
    condition = _number(data.get("condition_number", "nan"), f"{source}: condition_number",
                        finite=False)
    errors = data.get("prediction_error", [])
    if not isinstance(errors, list):
        raise ModelFileError(f"{source}: prediction_error: expected a list of numbers")
    _check_sum(data, source, version)
    return ARXModel(A=A, B=B, delay=delay, dt=dt, units=units, condition_number=condition,
                    prediction_error=np.array([_number(v, f"{source}: prediction_error, sample "
                                                          f"{k}", finite=False)
                                               for k, v in enumerate(errors)], dtype=float))


def _check_sum(data, source, version):
    """A file of a version with checksums whose checksum does not match (or is missing)."""
    if version < CHECKSUMMED:
        return
    try:
        expected = checksum(data)
    except ValueError as exc:
        raise ModelFileError(f"{source}: not as fit wrote it ({exc})") from None
    if data.get("checksum") != expected:
        said = "missing" if "checksum" not in data else "does not match"
        raise ModelFileError(f"{source}: checksum: {said}: the model file was changed after "
                             f"`fit` wrote it (edited by hand: its coefficients, sample time or "
                             f"units?); fit it again")


def _nominal(data, period, source):
    """The ``nominal`` record of a file as an :class:`ehlib.core.nominal.Nominal`, checked."""
    if not isinstance(data, dict):
        raise ModelFileError(f"{source}: nominal: expected an object with input and output")
    values = {}
    for name in ("input", "output", "input_se", "output_se"):
        column = data.get(name)
        if not isinstance(column, list) or len(column) != period:
            raise ModelFileError(f"{source}: nominal {name}: expected {period} values, one a "
                                 f"point")
        values[name] = np.array([_number(v, f"{source}: nominal {name}, point {p}")
                                 for p, v in enumerate(column)])
    periods = _integer(data, "periods", f"{source}: nominal", low=1)
    return Nominal(periods=periods, **values)


def load_model(path):
    """Read a model written by :func:`save_model` (or ``model.save``).

    Parameters
    ----------
    path : str or pathlib.Path
        The model file.

    Returns
    -------
    ehlib.core.ident.ARXModel or ehlib.core.ident.PeriodicARXModel
        The model, the same numbers to the last bit.

    Raises
    ------
    ValueError
        Naming the file: it is missing, not JSON, not a model, or of a newer format version;
        a :class:`ModelFileError` naming the file, the field and the point for a field that is
        missing, of the wrong type or range, or not finite (:func:`model_from_dict`).
    """
    return model_from_dict(_read(path), source=str(path))


def _read(path):
    path = pathlib.Path(path)
    if not path.is_file():
        raise ValueError(f"path: no model file at {path}")
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ModelFileError(f"{path}: not a model file (not JSON: {exc})") from None


def load_nominal(path):
    """The nominal trajectories kept in a model file (:class:`ehlib.core.nominal.Nominal`), or None
    when the model was fitted on deviations without one; checked as :func:`load_model` checks
    the model."""
    data = _read(path)
    model = model_from_dict(data, source=str(path))
    if "nominal" not in data:
        return None
    record = data["nominal"]
    period = getattr(model, "period", None)         # a time-invariant model: the record's own
    if period is None:
        period = len(record.get("input", [])) if isinstance(record, dict) else 0
    return _nominal(record, period, str(path))


def fitted_on(path):
    """The ``fitted_on`` record of a model file (a dict); ``ValueError`` naming ``path`` when it
    is missing or not JSON."""
    return dict(_read(path).get("fitted_on", {}))
