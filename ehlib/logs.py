"""Logs of a periodic machine as CSV, read with clear errors, and the models fitted on them.

A log is a CSV file with a header row and the columns ``input`` and ``output`` (any order), and
optionally ``sample``: one row a sample, whole periods, the first sample at point 0 of the period,
in the machine's units (raw, or deviations about the nominal trajectories of eqs. 6-7:
:mod:`ehlib.nominal` estimates the nominal of a raw log). :func:`read_log` checks it and says,
with the line number, what is wrong:

* the separator is ``,``, ``;`` or a tab (the header's decides; with ``;`` or a tab a decimal
  comma is read too); a UTF-8 byte-order mark is accepted;
* a blank line is refused: it is a dropped sample, and skipping it would move every later sample
  one point along the period (blank lines at the very end are allowed); a short or long row, a
  value that is not a finite number, a partial last period, a constant input are refused;
* a ``sample`` column is checked for gaps. It may count the samples (``k``, ``k + 1``, ...) or the
  points of the period (``0 .. N - 1``, then 0 again, as an encoder index does): then it must
  start at 0, and a log whose counter returns to 0 after another number of points than the
  period given is refused;
* a log that repeats clearly better with another period than the one given is warned about
  (:class:`PeriodWarning`): the share of each column's variance its periodic mean explains
  (:func:`repeat_share`) is compared over the periods from N/2 to 2N.

:func:`fit_log` fits the periodic ARX model of eq. (13) (or the time-invariant one of eq. 11);
:func:`check_model` designs the periodic repetitive controller of eq. (15) and the norm-optimal
learning on a model and gives their radii with their verdicts (:mod:`ehlib.stability`).
``python -m ehlib fit`` and ``python -m ehlib check`` run them from the command line.

This module uses only the library core (:mod:`ehlib.ident`, :mod:`ehlib.repetitive`,
:mod:`ehlib.lifted`, :mod:`ehlib.learning`): nothing of the simulated rig.
"""
from __future__ import annotations

import math
import pathlib
import warnings

import numpy as np

from .checks import integer

COLUMNS = ("input", "output")
SEPARATORS = (";", "\t", ",")
#: A log "repeats better" with another period when the periodic mean there explains this much
#: more of a column's variance (and at least :data:`REPEATS` of it).
BETTER_SHARE = 0.25
REPEATS = 0.5
#: A divisor of the best period whose share is this close to the best's is reported instead.
SAME_SHARE = 0.05


class LogError(ValueError):
    """A log that cannot be used, with the file (and line) in the message."""


class PeriodWarning(UserWarning):
    """The log repeats clearly better with another period than the one given."""


def _text(path):
    path = pathlib.Path(path)
    if not path.is_file():
        raise LogError(f"{path}: no such file")
    try:
        return path.read_bytes().decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise LogError(f"{path}: not UTF-8 text ({exc})") from None


def _cells(line, separator):
    return [c.strip().strip('"').strip() for c in line.split(separator)]


def _value(cell, separator):
    if separator != "," and cell.count(",") == 1 and "." not in cell:
        cell = cell.replace(",", ".")                     # a decimal comma
    return float(cell)


def read_table(path, required, optional=()):
    r"""The columns of a CSV table by name (the reading rules of the module docstring).

    Parameters
    ----------
    path : str or pathlib.Path
        The CSV file.
    required : sequence of str
        Column names the header must have (any order, case and surrounding spaces ignored).
    optional : sequence of str, optional
        Column names it may have.

    Returns
    -------
    dict of str to numpy.ndarray
        One float array a column present, one value a row.

    Raises
    ------
    LogError
        Naming the file and, where there is one, the line: a missing, empty or non-UTF-8 file,
        a header without a required column or with an unknown or repeated one, a blank line
        before the end, a row with another number of cells, a value that is not a finite
        number, no rows.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from ehlib.logs import read_table
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (folder / "t.csv").write_text("output;input\n1,5;2\n3;4\n")
    >>> table = read_table(folder / "t.csv", required=("input", "output"))
    >>> table["input"], table["output"]
    (array([2., 4.]), array([1.5, 3. ]))
    """
    if isinstance(required, str) or not required or not all(isinstance(c, str) for c in required):
        raise ValueError(f"required: expected a sequence of column names, got {required!r}")
    if isinstance(optional, str) or not all(isinstance(c, str) for c in optional):
        raise ValueError(f"optional: expected a sequence of column names, got {optional!r}")
    text = _text(path)
    lines = text.splitlines()
    if not lines or not lines[0].strip():
        raise LogError(f"{path}: the file is empty" if not lines
                       else f"{path}, line 1: expected a header row, got a blank line")
    separator = next((s for s in SEPARATORS if s in lines[0]), ",")
    header = [h.lower() for h in _cells(lines[0], separator)]
    allowed = list(required) + list(optional)
    expected = repr(",".join(required)) + (
        f" (and optionally {', '.join(repr(o) for o in optional)})" if optional else "")
    for name in header:
        if name not in allowed:
            raise LogError(f"{path}, line 1: expected the header {expected}, got "
                           f"{lines[0].strip()!r} (unknown column {name!r})")
        if header.count(name) > 1:
            raise LogError(f"{path}, line 1: the column {name!r} appears twice")
    missing = [name for name in required if name not in header]
    if missing:
        raise LogError(f"{path}, line 1: expected the header {expected}, got "
                       f"{lines[0].strip()!r} (no column {missing[0]!r})")
    last = len(lines)
    while last > 1 and not lines[last - 1].strip():           # blank lines at the very end
        last -= 1
    rows = []
    for number, line in enumerate(lines[1:last], start=2):
        if not line.strip():
            raise LogError(f"{path}, line {number}: a blank line: a dropped sample would move "
                           f"every later sample one point along the period; remove it if it is "
                           f"not a sample, or log the sample")
        cells = _cells(line, separator)
        if len(cells) < len(header) or not all(cells):
            raise LogError(f"{path}, line {number}: a short row: expected {len(header)} "
                           f"columns ({','.join(header)}), got {line.strip()!r}")
        if len(cells) > len(header):
            raise LogError(f"{path}, line {number}: expected {len(header)} columns "
                           f"({','.join(header)}), got {len(cells)}")
        try:
            values = [_value(c, separator) for c in cells]
        except ValueError:
            raise LogError(f"{path}, line {number}: not a number: {line.strip()!r}") from None
        if not all(math.isfinite(v) for v in values):
            raise LogError(f"{path}, line {number}: NaN or infinite value: {line.strip()!r}")
        rows.append(values)
    if not rows:
        raise LogError(f"{path}: the file has a header and no rows")
    data = np.array(rows)
    return {name: data[:, i].copy() for i, name in enumerate(header)}


def repeat_share(x, period):
    """The share of the variance of ``x`` that its periodic mean with ``period`` explains.

    Over the whole periods of ``x`` (at least two): the variance of the periodic mean, repeated
    over them, over the variance of ``x`` about its mean. Near 1 for a signal that repeats with
    ``period``; near 1 / (periods) for one that does not repeat (noise, or the wrong period,
    which averages the repeating part away).

    Parameters
    ----------
    x : array_like, shape (n,)
        The signal.
    period : int
        The period tried, in 1 .. n // 2.

    Returns
    -------
    float
        The share, in [0, 1]; 0 for a constant signal.

    Raises
    ------
    ValueError
        ``x`` not 1-D, or ``period`` not an integer in 1 .. n // 2.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.logs import repeat_share
    >>> x = np.sin(2 * np.pi * np.arange(2400) / 160)      # 15 periods of 160 samples
    >>> round(repeat_share(x, 160), 6), round(repeat_share(x, 150), 2)
    (1.0, 0.0)
    """
    x = np.asarray(x, dtype=float)
    if x.ndim != 1:
        raise ValueError(f"x: expected a 1-D array, got shape {x.shape}")
    period = integer("period", period, low=1, high=max(x.size // 2, 1))
    reps = x.size // period
    part = x[:reps * period]
    spread = part - part.mean()
    total = float(np.sum(spread ** 2))
    if total == 0:
        return 0.0
    mean = spread.reshape(reps, period).mean(axis=0)
    return float(reps * np.sum(mean ** 2) / total)


def best_period(x, period):
    """``(period, its share, the share at the given period)``: the period from N/2 to 2N
    (with at least three repetitions in ``x``) whose periodic mean explains most of the variance
    of ``x`` (or its shortest divisor within :data:`SAME_SHARE` of it: a signal that repeats with
    P repeats with 2P too), the check behind :class:`PeriodWarning`. Each share is
    :func:`repeat_share` less what a signal that does not repeat reaches by chance with R
    repetitions (1 / R), rescaled to [0, 1] (0: no better than chance)."""
    x = np.asarray(x, dtype=float)
    period = integer("period", period, low=1)

    def adjusted(p):
        reps = x.size // p
        return max(0.0, (repeat_share(x, p) - 1 / reps) / (1 - 1 / reps))

    trials = range(max(2, period // 2), min(2 * period, x.size // 3) + 1)
    shares = {p: adjusted(p) for p in trials}
    given = shares.get(period, adjusted(period) if 2 * period <= x.size else 0.0)
    if not shares:
        return period, given, given
    best = max(shares, key=shares.get)
    divisors = [best // m for m in range(2, best + 1) if best % m == 0 and best // m in shares
                and shares[best // m] >= shares[best] - SAME_SHARE]
    best = min(divisors, default=best)
    return best, shares[best], given


def _check_sample_column(path, sample, period):
    """Gaps in the ``sample`` column, and a point counter that contradicts the period."""
    if not np.all(sample == np.round(sample)):
        k = int(np.flatnonzero(sample != np.round(sample))[0])
        raise LogError(f"{path}, line {k + 2}: sample {sample[k]:g} is not a whole number")
    step = np.diff(sample)
    resets = np.flatnonzero(step < 0)
    if resets.size == 0:                                      # a running count of the samples
        gap = np.flatnonzero(step != 1)
        if gap.size:
            k = int(gap[0]) + 1
            lost = "a repeated sample" if step[k - 1] == 0 else f"{step[k - 1] - 1:g} missing"
            raise LogError(f"{path}, line {k + 2}: sample {sample[k]:g} follows sample "
                           f"{sample[k - 1]:g}: {lost}")
        return
    # a counter of the points of the period: 0 .. P - 1, then 0 again
    if sample[0] != 0:
        raise LogError(f"{path}, line 2: the sample column counts the points of the period "
                       f"(it returns to 0) and starts at point {sample[0]:g}: a log starts at "
                       f"point 0")
    points = int(sample[resets[0]]) + 1
    if points != period:
        raise LogError(f"{path}, line {int(resets[0]) + 3}: the sample column counts {points} "
                       f"points a period (it returns to 0 after {points - 1}), not the period "
                       f"{period} (--period, or the model's)")
    expected = np.arange(sample.size) % period
    wrong = np.flatnonzero(sample != expected)
    if wrong.size:
        k = int(wrong[0])
        raise LogError(f"{path}, line {k + 2}: point {sample[k]:g} follows point "
                       f"{sample[k - 1]:g}: a sample is missing or repeated")


def read_log(path, period, excited=True):
    r"""``(u, y)`` of a CSV log of whole periods (the rules of the module docstring).

    Parameters
    ----------
    path : str or pathlib.Path
        The CSV log.
    period : int
        Samples a period, N.
    excited : bool, optional
        Refuse a constant input (default True: a log to fit a model on; a learning trial may
        hold any input).

    Returns
    -------
    u, y : numpy.ndarray
        Input and output, whole periods.

    Raises
    ------
    LogError
        A bad log, with the file and line in the message: a missing or empty file, a header
        without ``input`` and ``output`` (or with a column other than ``sample``), a blank line,
        a short or long row, a value that is not a finite number (NaN included), a gap in the
        ``sample`` column or a point counter that returns to 0 after another number of points
        than ``period``, a partial last period, a constant input (with ``excited``).
    ValueError
        ``period`` not a positive integer.

    Warns
    -----
    PeriodWarning
        When a column repeats clearly better with another period (:func:`best_period`).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from ehlib import logs
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (folder / "log.csv").write_text("input,output\n1,0\n2,1\n1,0\n2,1\n")
    >>> logs.read_log(folder / "log.csv", period=2)
    (array([1., 2., 1., 2.]), array([0., 1., 0., 1.]))
    """
    period = integer("period", period, low=1)
    table = read_table(path, required=COLUMNS, optional=("sample",))
    if "sample" in table:
        _check_sample_column(path, table["sample"], period)
    u, y = table["input"], table["output"]
    if u.size % period:
        raise LogError(f"{path}: {u.size} samples are not whole periods of {period} (the "
                       f"last period has {u.size % period} samples); a log must start at "
                       f"point 0 and end with a whole period")
    if excited and np.ptp(u) == 0:
        raise LogError(f"{path}: the input is constant ({float(u[0])!r}): nothing excites the "
                       f"model")
    for name, x in (("input", u), ("output", y)):
        better, share, given = best_period(x, period)
        if share >= REPEATS and share - given >= BETTER_SHARE:
            warnings.warn(f"{path}: the {name} repeats with a period of {better} samples "
                          f"(its periodic mean explains {100 * share:.0f}% of its variance "
                          f"beyond chance) and not with the {period} given "
                          f"({100 * given:.0f}%): is the period right?", PeriodWarning,
                          stacklevel=2)
            break
    return u, y


def write_log(path, u, y):
    """Write a log ``input,output`` of ``(u, y)`` (shortest round-trip floats; the folder made if
    it is missing), as :func:`read_log` reads it; returns the path.

    Parameters
    ----------
    path : str or pathlib.Path
        The file.
    u, y : array_like, shape (n,)
        The input and output, finite.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    ValueError
        ``u`` and ``y`` not two finite 1-D arrays of one length.
    """
    u, y = np.asarray(u, dtype=float), np.asarray(y, dtype=float)
    if u.ndim != 1 or u.shape != y.shape or not (np.all(np.isfinite(u))
                                                 and np.all(np.isfinite(y))):
        raise ValueError(f"u, y: expected two finite 1-D arrays of one length, got {u.shape}, "
                         f"{y.shape}")
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    rows = ["input,output"] + [f"{a!r},{b!r}" for a, b in zip(u.tolist(), y.tolist())]
    path.write_text("\n".join(rows) + "\n")
    return path


def read_reference(path, period):
    """The reference of one period from a CSV table with the column ``reference`` (and
    optionally ``point``), one row a point, in the output's units.

    Parameters
    ----------
    path : str or pathlib.Path
        The table.
    period : int
        N: the rows it must have.

    Returns
    -------
    numpy.ndarray, shape (N,)
        The reference.

    Raises
    ------
    LogError
        A bad table (:func:`read_table`), points out of order, or another number of rows.
    """
    return _one_period(path, "reference", period)


def read_input_table(path, period):
    """The input of one period from a CSV table with the column ``input`` (and optionally
    ``point``): what ``python -m ehlib learn`` writes for the next trial.

    Parameters
    ----------
    path : str or pathlib.Path
        The table.
    period : int
        N: the rows it must have.

    Returns
    -------
    numpy.ndarray, shape (N,)
        The input.

    Raises
    ------
    LogError
        A bad table, points out of order, or another number of rows.
    """
    return _one_period(path, "input", period)


def _one_period(path, column, period):
    period = integer("period", period, low=1)
    table = read_table(path, required=(column,), optional=("point",))
    values = table[column]
    if "point" in table and not np.array_equal(table["point"], np.arange(values.size)):
        k = int(np.flatnonzero(table["point"] != np.arange(values.size))[0])
        raise LogError(f"{path}, line {k + 2}: point {table['point'][k]:g}: expected the points "
                       f"0 .. {values.size - 1} in order")
    if values.size != period:
        raise LogError(f"{path}: {values.size} rows, not one a point of the period ({period})")
    return values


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

    period = integer("period", period, low=1)
    order, delay = integer("order", order, low=0), integer("delay", delay, low=0)
    nb = order if nb is None else integer("nb", nb, low=0)
    window = integer("window", window, low=0)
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


def check_model(model, period=None, mu=1e-2, step=0.5, plants=None, band=None, margin=None,
                q_order=4, name="the model"):
    """The stability checks of the controllers designed on ``model``, by their names
    (:mod:`ehlib.stability`), on the model and on each of ``plants``.

    The periodic repetitive controller of eq. (15) (:class:`ehlib.repetitive.RepetitiveController`,
    Q of order ``q_order``): its lifted closed-loop spectral radius (eq. 16). The norm-optimal
    learning (penalty ``mu``, ``step``, :class:`ehlib.learning.NormOptimalILC`), restricted to
    the harmonics 0 .. ``band`` when given: its trial-to-trial spectral radius (without a band 1
    up to rounding, so ``undecided``). Each verdict is ``stable`` below ``1 - margin``,
    ``unstable`` above ``1 + margin``, else ``undecided``. On the model itself this is not a
    proof on the plant: check on a model fitted on another log too (``plants``).

    Parameters
    ----------
    model : ehlib.ident.PeriodicARXModel or ehlib.ident.ARXModel
        The model to design on and check.
    period : int, optional
        The period, for a time-invariant model.
    mu, step : float, optional
        Input penalty and step of the norm-optimal learning.
    plants : dict of str to model, optional
        Other models of the machine by name, checked on too.
    band : int, optional
        The learning band.
    margin : float, optional
        The verdicts' margin (default :data:`ehlib.stability.MARGIN`).
    q_order : int, optional
        The Q filter's order (4).
    name : str, optional
        The model's name in the results.

    Returns
    -------
    dict
        ``period, na, nb, delay, margin, radii`` (a list of :class:`ehlib.stability.Radius`),
        ``repetitive_radius``, ``learning_radius`` (on the model itself) and
        ``repetitive_stable``, ``learning_convergent`` (their verdicts are ``stable``).

    Raises
    ------
    ValueError
        A time-invariant model without ``period``, a plant of another period, bad settings.
    """
    from . import ident, learning, repetitive, stability

    margin = stability.MARGIN if margin is None else margin
    if isinstance(model, ident.ARXModel):
        if period is None:
            raise ValueError("period: a time-invariant model needs the period to be checked")
        model = ident.PeriodicARXModel.from_lti(model, int(period))
    plants = {} if plants is None else dict(plants)
    for key, plant in plants.items():
        if isinstance(plant, ident.ARXModel):
            plants[key] = ident.PeriodicARXModel.from_lti(plant, model.period)
    controller = repetitive.RepetitiveController(model, q_order=q_order)
    basis = None if band is None else learning.harmonic_basis(model.period, band)
    law = learning.NormOptimalILC(learning.lifted_operator(model), mu=mu, step=step, basis=basis)
    radii = [stability.repetitive_radius(controller, None, name, margin)]
    radii += [stability.repetitive_radius(controller, p, key, margin) for key, p in plants.items()]
    radii.append(stability.learning_radius(law, None, name, margin))
    radii += [stability.learning_radius(law, learning.lifted_operator(p), key, margin)
              for key, p in plants.items()]
    rc, ilc = radii[0], radii[1 + len(plants)]
    return {"period": model.period, "na": model.na, "nb": model.nb, "delay": model.delay,
            "margin": margin, "radii": radii, "repetitive_radius": rc.value,
            "repetitive_stable": rc.verdict == "stable", "learning_radius": ilc.value,
            "learning_convergent": ilc.verdict == "stable"}
