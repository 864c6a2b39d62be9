"""Nominal files: the nominal trajectories of a log (:class:`ehlib.core.nominal.Nominal`) as a
CSV table ``point,input,output,input_se,output_se``, one row a point of the period."""
from __future__ import annotations

import pathlib

import numpy as np

from ..core.checks import integer
from ..core.nominal import Nominal
from .csv_tables import LogError, read_table

COLUMNS = ("point", "input", "output", "input_se", "output_se")


def write_nominal(nominal, path):
    """Write ``nominal`` as a CSV table ``point,input,output,input_se,output_se`` (the folder is
    made if it is missing); returns the path.

    Parameters
    ----------
    nominal : Nominal
        The nominal.
    path : str or pathlib.Path
        The file to write.

    Returns
    -------
    pathlib.Path
        The path written.

    Raises
    ------
    ValueError
        ``nominal`` not a :class:`Nominal`.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> import numpy as np
    >>> from ehlib.core.nominal import periodic_mean
    >>> from ehlib.files.nominal_files import read_nominal, write_nominal
    >>> u = np.tile([0.0, 1.0, 2.0], 4)
    >>> path = write_nominal(periodic_mean(u, 2 * u, 3), pathlib.Path(tempfile.mkdtemp()) / "n.csv")
    >>> read_nominal(path, period=3).output
    array([0., 2., 4.])
    """
    if not isinstance(nominal, Nominal):
        raise ValueError(f"nominal: expected a Nominal, got {type(nominal).__name__}")
    path = pathlib.Path(path)
    rows = [",".join(COLUMNS)]
    columns = [c.tolist() for c in (nominal.input, nominal.output, nominal.input_se,
                                    nominal.output_se)]
    for j in range(nominal.period):
        rows.append(",".join([str(j)] + [repr(c[j]) for c in columns]))
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(rows) + "\n")
    return path


def read_nominal(path, period=None):
    """The nominal a file of :func:`write_nominal` holds (the ``*_se`` columns optional).

    Parameters
    ----------
    path : str or pathlib.Path
        The CSV table.
    period : int, optional
        N, checked against the number of rows.

    Returns
    -------
    Nominal
        With ``periods`` 1 (the file does not say how many periods it was averaged over).

    Raises
    ------
    ehlib.files.csv_tables.LogError
        A bad table (naming the file and the line), points not 0, 1, ..., N - 1 in order, or
        another number of rows than ``period``.
    """
    period = None if period is None else integer("period", period, low=1)
    table = read_table(path, required=("point", "input", "output"),
                       optional=("input_se", "output_se"))
    points = table["point"]
    n = points.size
    if not np.array_equal(points, np.arange(n)):
        first = int(np.flatnonzero(points != np.arange(n))[0])
        raise LogError(f"{path}, line {first + 2}: point {points[first]:g}: expected the points "
                       f"0, 1, ..., N - 1 in order (this row is point {first})")
    if period is not None and n != period:
        raise LogError(f"{path}: {n} points, not the period's {period}")
    zeros = np.zeros(n)
    for name in ("input_se", "output_se"):
        negative = np.flatnonzero(table.get(name, zeros) < 0)
        if negative.size:
            raise LogError(f"{path}, line {int(negative[0]) + 2}: {name} "
                           f"{table[name][negative[0]]:g}: a standard error is not negative")
    return Nominal(input=table["input"], output=table["output"],
                   input_se=table.get("input_se", zeros), output_se=table.get("output_se", zeros),
                   periods=1)
