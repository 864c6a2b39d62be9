"""Logs of a periodic machine as CSV, read with clear errors, and the models fitted on them.

A log is a CSV file with a header row and the columns ``input`` and ``output`` (any order), and
optionally ``sample``: one row a sample, whole periods, the first sample at point 0 of the period,
in the machine's units (raw, or deviations about the nominal trajectories of eqs. 6-7:
:mod:`ehlib.core.nominal` estimates the nominal of a raw log). A *plug-in log*, taken while the
machine's own controller runs and ehlib adds a correction to its command, has the columns
``correction`` (the signal added, excitation included) and ``output`` instead, and optionally
``input`` (the whole command applied): its correction is the model's input, which the machine's
feedback does not correlate with the output's noise. :func:`read_log` checks it and says,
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
  (:func:`repeat_share`) is compared over the periods from N/2 to 2N;
* an isolated output sample far off both its point's nominal (the median over the periods) and
  its neighbours, more than :data:`OUTLIER` robust standard deviations on both counts (a sensor
  glitch: a finite value NaN checks cannot see), is refused naming its line, or with
  ``allow_outliers`` read with a warning (:class:`OutlierWarning`, :func:`isolated_outliers`);
* a log sampled in time, with a column ``angle`` (the encoder angle in degrees, wrapping at
  360) instead of one sample a point, is resampled to the N points of every whole revolution it
  covers (:func:`ehlib.core.angle_domain.resample_to_points`); a log with neither ``angle`` nor
  ``sample`` is taken as one sample a point, and one whose length is not whole periods is
  refused, not guessed at.

:func:`saturation` and :func:`warn_saturation` say when a log's commands reach the machine's
input limits, or sit at their extremes (:class:`SaturationWarning`).

The reading rules of every table are those of :func:`ehlib.files.csv_tables.read_table`; a model
is fitted on a log by :func:`ehlib.cli.commands.fit_log` (``python -m ehlib fit``).
"""
from __future__ import annotations

import pathlib
import warnings

import numpy as np

from ..core.angle_domain import resample_to_points
from ..core.checks import integer
from .csv_tables import LogError, header_names, read_table

COLUMNS = ("input", "output")
#: A plug-in log's columns: the correction added to the machine's own controller's command
#: (excitation included) and the output; optionally ``input``, the whole command applied.
PLUG_IN_COLUMNS = ("correction", "output")
#: A log "repeats better" with another period when the periodic mean there explains this much
#: more of a column's variance (and at least :data:`REPEATS` of it).
BETTER_SHARE = 0.25
REPEATS = 0.5
#: A divisor of the best period whose share is this close to the best's is reported instead.
SAME_SHARE = 0.05


#: An isolated sample is an outlier beyond this many robust standard deviations (1.4826 times
#: the median absolute deviation) off its point's median over the periods and off its
#: neighbours' mean.
OUTLIER = 10.0
#: A log "sits at a limit" when more than this share of its commands reach it (or, without
#: limits given, repeat its largest or smallest value exactly).
AT_LIMIT = 0.005


class PeriodWarning(UserWarning):
    """The log repeats clearly better with another period than the one given."""


class OutlierWarning(UserWarning):
    """An isolated output sample far off its nominal, read because outliers were allowed."""


class SaturationWarning(UserWarning):
    """The log's commands reach the machine's input limits (or sit at their extremes)."""


def _robust_spread(x, scale):
    """1.4826 times the median absolute deviation of ``x``, at least a millionth of ``scale``
    (a log without noise has none)."""
    spread = 1.4826 * float(np.median(np.abs(x - np.median(x))))
    return max(spread, 1e-4 * scale, 1e-300)


def isolated_outliers(y, period, threshold=OUTLIER):
    """The samples of ``y`` that lie more than ``threshold`` robust standard deviations off
    both the median of their point over the periods and the mean of their two neighbours: a
    spike, not a transient (which its neighbours follow) nor a feature of the cycle (which
    every period repeats). The first period is not searched (it may hold the transient of the
    machine's start, which a log from rest has), and neither spread is taken below a
    ten-thousandth of the signal's range (a log without noise has none).

    Parameters
    ----------
    y : array_like, shape (n,)
        The signal, whole periods.
    period : int
        The period N, points a period.
    threshold : float, optional
        In robust standard deviations (default :data:`OUTLIER`).

    Returns
    -------
    indices : numpy.ndarray of int
        The outliers' samples (none with fewer than three periods).
    deviations : numpy.ndarray
        How far each lies off its point's median, in robust standard deviations.

    Raises
    ------
    ValueError
        ``y`` not whole periods, ``threshold`` not positive.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.files.logs import isolated_outliers
    >>> y = np.tile(np.sin(np.linspace(0, 6.28, 20)), 5)
    >>> y += 0.01 * np.random.default_rng(0).standard_normal(100)
    >>> y[67] += 50.0                                   # a glitch
    >>> isolated_outliers(y, 20)[0]
    array([67])
    """
    y = np.asarray(y, dtype=float)
    period = integer("period", period, low=1)
    if not (isinstance(threshold, (int, float)) and threshold > 0):
        raise ValueError(f"threshold: must be a positive number, got {threshold!r}")
    if y.ndim != 1 or y.size % period:
        raise ValueError(f"y: expected whole periods of {period}")
    periods = y.size // period
    if periods < 3 or y.size < 3:
        return np.zeros(0, int), np.zeros(0)
    Y = y.reshape(periods, period)
    off_nominal = (Y - np.median(Y, axis=0)).ravel()
    off_neighbours = np.empty(y.size)
    off_neighbours[1:-1] = y[1:-1] - 0.5 * (y[:-2] + y[2:])
    off_neighbours[0], off_neighbours[-1] = y[0] - y[1], y[-1] - y[-2]
    scale = float(np.ptp(y))
    z = np.abs(off_nominal) / _robust_spread(off_nominal, scale)
    z_local = np.abs(off_neighbours) / _robust_spread(off_neighbours, scale)
    found = np.flatnonzero((z > threshold) & (z_local > threshold))
    found = found[found >= period]          # the first period may hold the start's transient
    return found, z[found]


def saturation(u, bounds=None):
    """``(share at or beyond the lower limit, share at or beyond the upper limit, lower,
    upper)`` of the commands ``u``; without ``bounds`` the limits are the log's own smallest
    and largest values, and a share counts the samples exactly equal to them (a command that
    was clipped repeats its limit exactly; a random one does not).

    Parameters
    ----------
    u : array_like, shape (n,)
        The commands.
    bounds : tuple of float, optional
        ``(lower, upper)``, the machine's input limits.

    Returns
    -------
    tuple
        ``(low_share, high_share, lower, upper)``.

    Raises
    ------
    ValueError
        ``u`` empty or ``bounds`` not ``lower < upper``.

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.files.logs import saturation
    >>> u = np.clip(np.sin(np.linspace(0, 20, 1000)) * 9.0, -7.0, 7.0)
    >>> [round(v, 3) for v in saturation(u, (-7.0, 7.0))[:2]]
    [0.204, 0.217]
    """
    u = np.asarray(u, dtype=float)
    if u.ndim != 1 or u.size == 0:
        raise ValueError("u: expected a 1-D array of commands")
    if bounds is None:
        lower, upper = float(u.min()), float(u.max())
        return (float(np.mean(u == lower)), float(np.mean(u == upper)), lower, upper)
    lower, upper = (float(b) for b in bounds)
    if not lower < upper:
        raise ValueError(f"bounds: expected lower < upper, got {bounds!r}")
    return float(np.mean(u <= lower)), float(np.mean(u >= upper)), lower, upper


def warn_saturation(path, u, bounds=None, applied=False):
    """Warn (:class:`SaturationWarning`, naming ``path``) when more than :data:`AT_LIMIT` of the
    commands ``u`` reach a limit (:func:`saturation`). A log of the commands asked for
    (``applied`` False): the machine did not apply what the log says, and a model fitted on it
    is biased there. A log of the input applied (``applied``, ``fit --input applied``): the
    model is fitted on what the plant got, but the machine sat at its limit there, where a
    controller cannot act. Returns the shares."""
    low, high, lower, upper = saturation(u, bounds)
    for share, limit, side in ((low, lower, "lower"), (high, upper, "upper")):
        if share > AT_LIMIT:
            given = "the limit given" if bounds is not None else (
                "its extreme value, repeated exactly: a clipped command?")
            what = ("the log holds the input applied, so the model is fitted on what the plant "
                    "got, but the machine sat at its limit there: excite within the limits"
                    if applied else
                    "the machine applied less than the log says there (if the log holds the "
                    "input applied, say so: --input applied): excite within the limits")
            warnings.warn(f"{path}: {100 * share:.1f}% of the commands sit at the {side} limit "
                          f"{limit:g} ({given}); {what}", SaturationWarning, stacklevel=2)
    return low, high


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
    >>> from ehlib.files.logs import repeat_share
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
    total = float(np.sum(np.square(spread)))
    if total == 0:
        return 0.0
    mean = spread.reshape(reps, period).mean(axis=0)
    return float(reps * np.sum(np.square(mean)) / total)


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


def _log_table(path):
    """The columns of a log (a plug-in log's correction as ``input``)."""
    if is_plug_in_log(path):
        table = read_table(path, required=PLUG_IN_COLUMNS,
                           optional=("sample", "angle", "input", "speed"))
        table["input"] = table.pop("correction")
    else:
        table = read_table(path, required=COLUMNS, optional=("sample", "angle", "speed"))
    return table


def split_by_speed(path, period, bands):
    """The revolutions of a time-sampled log with a ``speed`` column (revolutions a second, each
    sample's) and an ``angle`` column, resampled to the encoder's ``period`` points
    (:func:`ehlib.core.angle_domain.resample_to_points`) and grouped by the speed band their
    mean speed falls in: one ``(u, y, mean speed)`` a band, whole periods, the band's
    revolutions in order (where a band's revolutions are not consecutive, the model fitted on
    them joins them: their first samples carry a transient of the join).

    Parameters
    ----------
    path : str or pathlib.Path
        The log (a plug-in log's correction is the input).
    period : int
        N, the encoder's points a revolution.
    bands : sequence of (float, float)
        ``(low, high)`` speeds of each band, revolutions a second, ``low < high``; a revolution
        at ``low <= v < high`` (the last band's ``high`` included).

    Returns
    -------
    list of (numpy.ndarray, numpy.ndarray, float) or None
        One a band, None for a band with fewer than two revolutions.

    Raises
    ------
    LogError
        A bad log, one without ``angle`` and ``speed`` columns.
    ValueError
        ``bands`` not pairs ``low < high``, or ``period`` not a positive integer.
    """
    period = integer("period", period, low=1)
    try:
        bands = [(float(lo), float(hi)) for lo, hi in bands]
    except (TypeError, ValueError):
        raise ValueError(f"bands: expected (low, high) pairs, got {bands!r}") from None
    if not bands or not all(lo < hi for lo, hi in bands):
        raise ValueError(f"bands: expected (low, high) pairs with low < high, got {bands!r}")
    table = _log_table(path)
    if "angle" not in table or "speed" not in table:
        raise LogError(f"{path}, line 1: a log split by speed is sampled in time, with the "
                       f"columns angle (degrees) and speed (revolutions a second)")
    try:
        u, y = resample_to_points(table["angle"], table["input"], table["output"], period)
        v, _ = resample_to_points(table["angle"], table["speed"], table["speed"], period)
    except ValueError as exc:
        raise LogError(f"{path}: {exc}") from None
    speeds = v.reshape(-1, period).mean(axis=1)
    U, Y = u.reshape(-1, period), y.reshape(-1, period)
    out = []
    for i, (lo, hi) in enumerate(bands):
        last = i == len(bands) - 1
        inside = (speeds >= lo) & ((speeds <= hi) if last else (speeds < hi))
        if inside.sum() < 2:
            out.append(None)
            continue
        out.append((U[inside].ravel(), Y[inside].ravel(), float(speeds[inside].mean())))
    return out


def is_plug_in_log(path):
    """True when the log at ``path`` is a plug-in log: its header has a ``correction`` column
    (the signal ehlib adds to the command of the machine's own controller, excitation
    included), read as the input of the model by :func:`read_log`."""
    return "correction" in header_names(path)


def read_log(path, period, excited=True, allow_outliers=False):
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
    allow_outliers : bool, optional
        Read a log with an isolated output outlier (:func:`isolated_outliers`), with an
        :class:`OutlierWarning` naming its line (default False: refused).

    Returns
    -------
    u, y : numpy.ndarray
        Input and output, whole periods; of a plug-in log (:func:`is_plug_in_log`) the
        correction is the input (a log whose correction is zero gives the output under the
        machine's own controller alone).

    Raises
    ------
    LogError
        A bad log, with the file and line in the message: a missing or empty file, a header
        without ``input`` and ``output`` (or with a column other than ``sample``), a blank line,
        a short or long row, a value that is not a finite number (NaN included), a gap in the
        ``sample`` column or a point counter that returns to 0 after another number of points
        than ``period``, a partial last period, a constant input (with ``excited``), an
        isolated output outlier (without ``allow_outliers``), an ``angle`` column that cannot
        be resampled (or beside a ``sample`` column).
    ValueError
        ``period`` not a positive integer.

    Warns
    -----
    PeriodWarning
        When a column repeats clearly better with another period (:func:`best_period`).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from ehlib.files import logs
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (folder / "log.csv").write_text("input,output\n1,0\n2,1\n1,0\n2,1\n")
    >>> logs.read_log(folder / "log.csv", period=2)
    (array([1., 2., 1., 2.]), array([0., 1., 0., 1.]))
    """
    period = integer("period", period, low=1)
    table = _log_table(path)
    if "speed" in table:
        raise LogError(f"{path}, line 1: a speed column: a log of several speeds gives one model "
                       f"a speed band (fit --speed-bands LO:HI,...; logs.split_by_speed)")
    if "sample" in table and "angle" in table:
        raise LogError(f"{path}, line 1: a sample column and an angle column: a log is one "
                       f"sample a point (sample) or sampled in time with its angle (angle)")
    if "sample" in table:
        _check_sample_column(path, table["sample"], period)
    u, y = table["input"], table["output"]
    lines = np.arange(u.size) + 2
    if "angle" in table:
        try:
            u, y = resample_to_points(table["angle"], u, y, period)
        except ValueError as exc:
            raise LogError(f"{path}: {exc}") from None
        lines = None
    if u.size % period:
        raise LogError(f"{path}: {u.size} samples are not whole periods of {period} (the "
                       f"last period has {u.size % period} samples); a log must start at "
                       f"point 0 and end with a whole period")
    if excited and np.ptp(u) == 0:
        raise LogError(f"{path}: the input is constant ({float(u[0])!r}): nothing excites the "
                       f"model")
    _outliers(path, y, period, lines, allow_outliers)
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


def _outliers(path, y, period, lines, allow):
    """Refuse (or, with ``allow``, warn about) the isolated outliers of the output ``y``."""
    found, z = isolated_outliers(y, period)
    if not found.size:
        return
    k = int(found[0])
    where = (f"line {lines[k]}" if lines is not None else
             f"revolution {k // period}, point {k % period} (resampled)")
    more = f" (and {found.size - 1} more)" if found.size > 1 else ""
    message = (f"{path}, {where}: the output {y[k]:.6g} lies {z[0]:.0f} standard deviations off "
               f"its point's nominal and off its neighbours{more}: a sensor glitch?")
    if not allow:
        raise LogError(message + " (--allow-outliers reads the log with it)")
    warnings.warn(message + " Read as it is (outliers allowed).", OutlierWarning, stacklevel=3)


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


def read_prediction(path, period):
    """What ``python -m ehlib learn`` wrote: the next trial's ``input``, the error its model
    predicts for that trial (``predicted_error``) and the error measured in the trial it was
    learnt from (``trial_error``), each (N,), as a dict.

    Parameters
    ----------
    path : str or pathlib.Path
        The table ``point,input,predicted_error,trial_error``.
    period : int
        N: the rows it must have.

    Returns
    -------
    dict of str to numpy.ndarray

    Raises
    ------
    LogError
        A bad table, points out of order, another number of rows, or a table without the
        predicted and measured errors (an input table of an earlier ehlib).
    """
    period = integer("period", period, low=1)
    table = read_table(path, required=("input",),
                       optional=("point", "predicted_error", "trial_error"))
    missing = [c for c in ("predicted_error", "trial_error") if c not in table]
    if missing:
        raise LogError(f"{path}: no column {missing[0]!r}: not a table `learn` wrote with its "
                       f"prediction")
    values = _one_period(path, "input", period, table)
    return {"input": values, "predicted_error": table["predicted_error"],
            "trial_error": table["trial_error"]}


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


def _one_period(path, column, period, table=None):
    period = integer("period", period, low=1)
    optional = ("point", "predicted_error", "trial_error") if column == "input" else ("point",)
    if table is None:
        table = read_table(path, required=(column,), optional=optional)
    values = table[column]
    if "point" in table and not np.array_equal(table["point"], np.arange(values.size)):
        k = int(np.flatnonzero(table["point"] != np.arange(values.size))[0])
        raise LogError(f"{path}, line {k + 2}: point {table['point'][k]:g}: expected the points "
                       f"0 .. {values.size - 1} in order")
    if values.size != period:
        raise LogError(f"{path}: {values.size} rows, not one a point of the period ({period})")
    return values
