"""CSV tables: the one reader of every table of the project, with errors that name the file and line.

* :func:`read_table`: numeric columns by name (logs, references, nominals, input tables): the
  separator is ``,``, ``;`` or a tab (the header's decides; with ``;`` or a tab a decimal comma is
  read too), a UTF-8 byte-order mark is accepted, a blank line before the end, a short or long
  row and a value that is not a finite number are refused (:class:`LogError`);
* :func:`read_rows`: a table of text cells as a list of dicts (the rig's parameter and variant
  files, whose cells hold names and reasons);
* :func:`read_frame`: a study's table as a ``pandas.DataFrame``, an empty cell NaN and nothing
  else (the committed studies and the claims ledger).

:data:`DATA_DIR` is the project's data folder.
"""
from __future__ import annotations

import csv
import math
import pathlib

import numpy as np
import pandas as pd

#: The project's data folder (``data/`` beside the package).
DATA_DIR = pathlib.Path(__file__).resolve().parents[2] / "data"
SEPARATORS = (";", "\t", ",")


class LogError(ValueError):
    """A log that cannot be used, with the file (and line) in the message."""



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


def header_names(path):
    """The column names of a CSV table's header row, lower case (its separator found as
    :func:`read_table` finds it); an empty list for a missing or empty file (the reader then
    says what is wrong)."""
    if not isinstance(path, (str, pathlib.PurePath)):
        raise ValueError(f"path: expected a file name, got {type(path).__name__}")
    try:
        lines = _text(path).splitlines()
    except LogError:
        return []
    if not lines or not lines[0].strip():
        return []
    separator = next((s for s in SEPARATORS if s in lines[0]), ",")
    return [h.lower() for h in _cells(lines[0], separator)]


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
    >>> from ehlib.files.csv_tables import read_table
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
        if len(cells) == len(header) and not all(cells):
            empty = header[cells.index("")]
            raise LogError(f"{path}, line {number}: an empty value in the column {empty!r} "
                           f"({line.strip()!r}): a NaN written as nothing? every value must be "
                           f"a finite number")
        if len(cells) < len(header):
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


def read_rows(path):
    """The rows of a CSV table of text cells as a list of dicts, header -> cell (``csv`` module);
    a ``ValueError`` naming ``path`` when there is no such file."""
    path = pathlib.Path(path)
    if not path.is_file():
        raise ValueError(f"path: no table at {path}")
    with path.open(newline="") as handle:
        return list(csv.DictReader(handle))


def read_frame(path):
    """A study's table (CSV) as a ``pandas.DataFrame``: an empty cell is NaN, nothing else is
    (a cell "NA" or "nan" stays text); a ``ValueError`` naming ``path`` when there is no such
    file."""
    path = pathlib.Path(path)
    if not path.is_file():
        raise ValueError(f"path: no table at {path}")
    return pd.read_csv(path, keep_default_na=False, na_values=[""])
