"""Logs of a periodic machine as CSV, read with clear errors, and the models fitted on them.

A log is a CSV file with a header row and the columns ``input,output``: the input and output
deviations about the nominal trajectories, SI units, one row a sample, whole periods, the first
sample at point 0 of the period (eqs. 6-7). :func:`read_log` checks it and says, with the line
number, what is wrong; :func:`fit_log` fits the periodic ARX model of eq. (13) (or the
time-invariant one of eq. 11); :func:`check_model` designs the periodic repetitive controller of
eq. (15) and the norm-optimal learning on a model and gives their lifted spectral radii (eq. 16).
``python -m ehlib fit`` and ``python -m ehlib check`` run them from the command line.

This module uses only the library core (:mod:`ehlib.ident`, :mod:`ehlib.repetitive`,
:mod:`ehlib.lifted`, :mod:`ehlib.learning`): nothing of the simulated rig.
"""
from __future__ import annotations

import csv
import math
import pathlib

import numpy as np

COLUMNS = ("input", "output")


class LogError(ValueError):
    """A log that cannot be used, with the file (and line) in the message."""


def read_log(path, period):
    """``(u, y)`` of a CSV log of whole periods (see the module docstring).

    Raises :class:`LogError` (a ``ValueError``) naming the file and the line for: a missing or
    empty file, a header other than ``input,output``, a row with another number of columns, a
    value that is not a finite number (NaN included), a partial last period, and a constant
    input (nothing excites the model). ``period`` is checked to be a positive integer.

    Parameters
    ----------
    path : str or pathlib.Path
        The CSV log.
    period : int
        Samples a period, N.

    Returns
    -------
    u, y : numpy.ndarray
        Input and output deviations, whole periods.

    Raises
    ------
    LogError
        A bad log, with the file and line in the message.
    ValueError
        ``period`` not a positive integer.
    """
    if int(period) != period or period < 1:
        raise ValueError(f"period: must be a positive integer, got {period}")
    period = int(period)
    path = pathlib.Path(path)
    if not path.is_file():
        raise LogError(f"{path}: no such log file")
    with path.open(newline="") as handle:
        rows = list(csv.reader(handle))
    if not rows:
        raise LogError(f"{path}: the log is empty")
    header = [h.strip().lower() for h in rows[0]]
    if header != list(COLUMNS):
        raise LogError(f"{path}, line 1: expected the header 'input,output', got "
                       f"{','.join(rows[0])!r}")
    values = []
    for line, row in enumerate(rows[1:], start=2):
        if not row or all(not c.strip() for c in row):
            continue
        if len(row) != len(COLUMNS):
            raise LogError(f"{path}, line {line}: expected {len(COLUMNS)} columns (input,output), "
                           f"got {len(row)}")
        try:
            pair = [float(c) for c in row]
        except ValueError:
            raise LogError(f"{path}, line {line}: not a number: {','.join(row)!r}") from None
        if not all(math.isfinite(v) for v in pair):
            raise LogError(f"{path}, line {line}: NaN or infinite value: {','.join(row)!r}")
        values.append(pair)
    if not values:
        raise LogError(f"{path}: the log has a header and no samples")
    data = np.array(values)
    if data.shape[0] % period:
        raise LogError(f"{path}: {data.shape[0]} samples are not whole periods of {period} (the "
                       f"last period has {data.shape[0] % period} samples); a log must start at "
                       f"point 0 and end with a whole period")
    u, y = data[:, 0], data[:, 1]
    if np.ptp(u) == 0:
        raise LogError(f"{path}: the input is constant ({float(u[0])!r}): nothing excites the "
                       f"model")
    return u, y


def fit_log(path, period, order, delay, nb=None, window=0, periodic=True):
    """The model of a log: periodic ARX (eq. 13) with ``window`` (or, ``periodic=False``, the
    time-invariant ARX of eq. 11), orders ``order`` and ``nb`` (default ``order``), ``delay``.

    Raises :class:`LogError` for a bad log (:func:`read_log`) and for too few periods for the
    order (each point of the period needs at least ``order + nb + 1`` periods, fewer with a
    window).

    Parameters
    ----------
    path : str or pathlib.Path
        The CSV log (:func:`read_log`).
    period : int
        Samples a period, N.
    order, delay : int
        Order n of A (and of B unless ``nb``) and the delay d of eq. (3).
    nb : int, optional
        Order m of B.
    window : int, optional
        Half-width of the window of neighbouring points (0: eq. 13).
    periodic : bool, optional
        False: the time-invariant model of eq. (11).

    Returns
    -------
    ehlib.ident.PeriodicARXModel or ehlib.ident.ARXModel
        The fitted model.

    Raises
    ------
    LogError
        A bad log, or too few periods for the order.
    """
    u, y = read_log(path, period)
    return fit_data(u, y, period, order, delay, nb=nb, window=window, periodic=periodic,
                    source=path)


def fit_data(u, y, period, order, delay, nb=None, window=0, periodic=True, source="data"):
    """:func:`fit_log` on data already read (``source`` names them in the errors)."""
    from . import ident

    nb = order if nb is None else nb
    cycles, need = u.size // int(period), order + nb + 1
    if periodic and (cycles - 1) * (2 * int(window) + 1) <= need:   # the first period lacks history
        raise LogError(f"{source}: {cycles} periods give too few equations per point for "
                       f"{need} parameters (order {order}, nb {nb}, window {window}); log "
                       f"more periods or lower the order")
    try:
        if periodic:
            return ident.fit_periodic_arx(u, y, period=period, na=order, nb=nb, delay=delay,
                                          window=window)
        return ident.fit_arx(u, y, na=order, nb=nb, delay=delay)
    except ValueError as exc:                       # e.g. a lag longer than a period
        raise LogError(f"{source}: {exc}") from None


def check_model(model, period=None, mu=1e-2, step=0.5):
    """The lifted checks of eq. (16) for the controllers designed on ``model``, as a dict.

    ``repetitive_radius``: spectral radius of the lifted loop of the periodic repetitive
    controller of eq. (15) (:class:`ehlib.repetitive.RepetitiveController`) on the model;
    ``learning_radius``: spectral radius of the norm-optimal learning update (penalty ``mu``,
    ``step``) in the trial domain on the model (:class:`ehlib.learning.NormOptimalILC`). Below 1:
    stable / convergent on the model (not a proof on the plant: check on a model from another
    log too). A time-invariant model needs ``period``.

    Parameters
    ----------
    model : ehlib.ident.PeriodicARXModel or ehlib.ident.ARXModel
        The model to design on and check.
    period : int, optional
        The period, for a time-invariant model.
    mu, step : float, optional
        Input penalty and step of the norm-optimal learning.

    Returns
    -------
    dict
        ``period, na, nb, delay, repetitive_radius, repetitive_stable, learning_radius,
        learning_convergent``.

    Raises
    ------
    ValueError
        A time-invariant model without ``period``.
    """
    from . import ident, learning, lifted, repetitive

    if isinstance(model, ident.ARXModel):
        if period is None:
            raise ValueError("period: a time-invariant model needs the period to be checked")
        model = ident.PeriodicARXModel.from_lti(model, int(period))
    controller = repetitive.RepetitiveController(model)
    rc = float(lifted.lifted_stability(controller).spectral_radius)
    law = learning.NormOptimalILC(learning.lifted_operator(model), mu=mu, step=step)
    ilc = float(law.spectral_radius())
    return {"period": model.period, "na": model.na, "nb": model.nb, "delay": model.delay,
            "repetitive_radius": rc, "repetitive_stable": rc < 1,
            "learning_radius": ilc, "learning_convergent": ilc < 1}
