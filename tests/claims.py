"""What the book claims, and whether a fresh execution still claims it at the precision shown.

A notebook's *claims* are what a reader can see of its numbers: every glued value (the prose
shows it with ``{glue:text}`name:.Nf```), and the outputs of the cells tagged
``nbval-check-output`` (tables, printed verdicts). :func:`compare` holds a fresh execution
against the committed notebook claim by claim:

* a number agrees when it is within its tolerance: one unit of the last digit it is shown with
  (two values a hair apart can round either side of a boundary) plus :data:`RELATIVE` of its
  size, the floating-point noise of a well-conditioned result; a quantity that moves more between
  floating-point configurations has a wider tolerance in ``tests/tolerances.csv``, one row with
  its measured spread and the reason;
* words agree exactly (a verdict, a label, a sentence), whitespace aside;
* the precision shown is the prose's format where a glued name is cited (the finest one, if it
  is cited more than once), else the digits the notebook printed;
* a glued integer (a count, an index, a setting) agrees only when it is equal.

This replaces nbval's comparison, which matches output text exactly (its sanitizers are regular
expressions: they cannot say "within 0.1 µm"), so that a full-precision float recorded by glue
failed on every other CPU. The notebooks are re-executed with nbclient (:mod:`tests.reexecute`),
several at a time.

**Findings and draws** (issue 38). Under the rounding perturbation (``EHLIB_ROUNDING=perturbed``,
the second configuration of :mod:`tests.reexecute`) a run of the rig is another draw of its
noise: a seed's numbers move as another seed's would. The claims of a cell tagged ``draw`` (seed
0's Table 1, its figures' numbers: the page labels them as one draw) are then compared at the
spread the seeds show, ``tests/draw_spreads.csv`` (one row a quantity, by a pattern of its glued
name or its table column, with the seed study's column it is the spread of: a test checks it
against that study), and their words (which way one draw's decision fell) are not compared but
counted. Every other claim is a *finding* (a verdict, a median or a range over seeds, a count of
seeds) and must not move beyond its shown precision under either configuration.
"""
from __future__ import annotations

import ast
import csv
import fnmatch
import math
import pathlib
import re
from dataclasses import dataclass

ROOT = pathlib.Path(__file__).resolve().parents[1]
TOLERANCE_FILE = pathlib.Path(__file__).with_name("tolerances.csv")
SPREAD_FILE = pathlib.Path(__file__).with_name("draw_spreads.csv")
GLUE_MIME = "application/papermill.record/text/plain"
CHECK_TAG = "nbval-check-output"
#: The tag of a cell whose claims are one draw of the rig's noise (seed 0's numbers).
DRAW_TAG = "draw"
#: The relative part of the default tolerance: the spread of a well-conditioned result over BLAS
#: kernels is far below it (see the reproduction notes, "Computational environment").
RELATIVE = 2e-3

#: A number as written; a sign only where it cannot be a dash between two numbers ("33-98")
_NUMBER = re.compile(r"(?:(?<![\w.])[-+])?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")
_GLUE_REF = re.compile(r"\{glue:text\}`(?:([^`:]+?)::)?(\w+)(?::([^`]*))?`")


@dataclass(frozen=True)
class Tolerance:
    """A wider tolerance for one quantity: ``absolute`` (in the unit shown) + ``relative``, or a
    ``factor``: the fresh value within factor^-1 .. factor times the committed one (for a number
    whose claim is its order of magnitude, e.g. the spectral radius of an unstable loop)."""

    notebook: str
    quantity: str
    absolute: float
    relative: float
    spread: str
    reason: str
    factor: float = 0.0


def load_tolerances(path=TOLERANCE_FILE):
    """``(notebook, quantity) -> Tolerance`` from ``tests/tolerances.csv`` (``*``: any notebook)."""
    out = {}
    with pathlib.Path(path).open(newline="") as handle:
        for row in csv.DictReader(handle):
            if not row["reason"].strip() or not row["spread"].strip():
                raise ValueError(f"{path}: {row['quantity']} needs its measured spread and reason")
            tol = Tolerance(row["notebook"], row["quantity"], float(row["absolute"] or 0),
                            float(row["relative"] or 0), row["spread"], row["reason"],
                            float(row.get("factor") or 0))
            if (tol.notebook, tol.quantity) in out:
                raise ValueError(f"{path}: {tol.notebook}, {tol.quantity} is named twice")
            out[(tol.notebook, tol.quantity)] = tol
    return out


@dataclass(frozen=True)
class Spread:
    """How far one draw's quantity moves from seed to seed: under the rounding perturbation a
    draw agrees when within ``absolute`` (in the unit shown) + ``relative`` of its size of the
    committed one. ``source`` names the seed study's figure it is the spread of
    (``file: query: column``), ``reason`` what the quantity is."""

    notebook: str
    quantity: str
    absolute: float
    relative: float
    source: str
    reason: str

    def matches(self, notebook, quantity):
        return (self.notebook in ("*", notebook)) and fnmatch.fnmatchcase(quantity, self.quantity)


def load_spreads(path=SPREAD_FILE):
    """The rows of ``tests/draw_spreads.csv``, in order (the first that matches a quantity wins)."""
    out = []
    with pathlib.Path(path).open(newline="") as handle:
        for row in csv.DictReader(handle):
            if not row["reason"].strip() or not row["source"].strip():
                raise ValueError(f"{path}: {row['quantity']} needs its source and reason")
            out.append(Spread(row["notebook"], row["quantity"], float(row["absolute"] or 0),
                              float(row["relative"] or 0), row["source"], row["reason"]))
    return out


def draws(nb):
    """What of a notebook (an nbformat dict) is one draw: ``(names, cells)``, the glued names of
    the cells tagged ``draw`` and, for each checked cell in order, whether it is tagged so."""
    names, cells = set(), []
    for cell in nb["cells"]:
        if cell["cell_type"] != "code":
            continue
        tags = cell.get("metadata", {}).get("tags", [])
        drawn = DRAW_TAG in tags
        if drawn:
            names |= {o.get("metadata", {}).get("scrapbook", {}).get("name")
                      for o in cell.get("outputs", []) if GLUE_MIME in o.get("data", {})}
        if CHECK_TAG in tags:
            cells.append(drawn)
    return names - {None}, cells


def _decimals(text):
    """The decimal place of the last digit of a number as it is written: 2 for "0.99", 0 for
    "164", 7 for "2.5e-07" (its unit is 10**-7)."""
    parts = re.split(r"[eE]", text, maxsplit=1)
    mantissa, exponent = parts[0], int(parts[1]) if len(parts) > 1 else 0
    places = len(mantissa.split(".")[1]) if "." in mantissa else 0
    return places - exponent


def prose_decimals(texts):
    """``(notebook stem or None, glue name) -> decimals`` of every ``{glue:text}`` citation.

    ``texts`` are ``(stem, markdown)`` pairs: ``stem`` the notebook the markdown is in (None for a
    prose page). A citation ``path::name`` names its notebook; a format without ``.Nf`` (a string)
    gives no decimals. The finest precision a name is cited with wins.
    """
    out = {}
    for stem, text in texts:
        for path, name, fmt in _GLUE_REF.findall(text):
            where = pathlib.Path(path).stem if path else stem
            m = re.fullmatch(r"\.(\d+)f", fmt or "")
            if m:
                key = (where, name)
                out[key] = max(out.get(key, 0), int(m.group(1)))
    return out


def book_prose():
    """``(stem, markdown)`` of every notebook's markdown cells and of the prose pages."""
    import json

    from tests.reexecute import NOTEBOOKS

    texts = []
    for path in NOTEBOOKS:
        nb = json.loads(path.read_text())
        texts.append((path.stem, "\n".join("".join(c["source"]) for c in nb["cells"]
                                           if c["cell_type"] == "markdown")))
    for path in sorted((ROOT / "book").glob("*.md")):
        texts.append((None, path.read_text()))
    return texts


def glued_values(stem):
    """``name -> value`` (a Python literal) of every glued value of a committed notebook."""
    import json

    glue, _ = claims(json.loads((ROOT / "notebooks" / f"{stem}.ipynb").read_text()))
    out = {}
    for name, text in glue.items():
        try:
            out[name] = ast.literal_eval(text)
        except (ValueError, SyntaxError):
            out[name] = text
    return out


def printed_decimals(nb, stem):
    """``(stem, name) -> decimals`` of the ``name = value`` lines glue printed in a notebook."""
    out = {}
    for cell in nb["cells"]:
        for o in cell.get("outputs", []):
            if o.get("output_type") == "stream":
                for line in "".join(o["text"]).splitlines():
                    m = re.fullmatch(r"(\w+) = (\S+)", line.strip())
                    if m and _NUMBER.fullmatch(m.group(2)):
                        out[(stem, m.group(1))] = _decimals(m.group(2))
    return out


def _table(html):
    """Rows of the first HTML table in ``html`` as lists of cell texts (header row first)."""
    from bs4 import BeautifulSoup

    table = BeautifulSoup(html, "html.parser").find("table")
    if table is None:
        return None
    return [[" ".join(c.get_text().split()) for c in tr.find_all(["th", "td"])]
            for tr in table.find_all("tr")]


def claims(nb):
    """The claims of a notebook (an nbformat dict): ``(glue, outputs)``.

    ``glue`` maps each glued name to the text of its value (a Python literal); ``outputs`` lists,
    for each checked cell in order, its outputs as ``("table", rows)``, ``("text", text)``, and
    last what it printed, as one text (the kernel splits its output into chunks as it likes); the
    ``name = value`` printouts of glued names are left out (the records are compared instead).
    """
    glue, outputs = {}, []
    names = {o.get("metadata", {}).get("scrapbook", {}).get("name") for cell in nb["cells"]
             for o in cell.get("outputs", []) if GLUE_MIME in o.get("data", {})}
    for cell in nb["cells"]:
        if cell["cell_type"] != "code":
            continue
        checked = CHECK_TAG in cell.get("metadata", {}).get("tags", [])
        cell_out, printed = [], []
        for out in cell.get("outputs", []):
            data = out.get("data", {})
            if GLUE_MIME in data:
                name = out.get("metadata", {}).get("scrapbook", {}).get("name")
                glue[name] = "".join(data[GLUE_MIME])
                continue
            if not checked:
                continue
            if out["output_type"] == "stream" and out.get("name") == "stdout":
                printed.append("".join(out["text"]))     # one text: the kernel splits it anyhow
            elif out["output_type"] in ("execute_result", "display_data"):
                rows = _table("".join(data["text/html"])) if "text/html" in data else None
                if rows is not None:
                    cell_out.append(("table", rows))
                elif "text/plain" in data:
                    cell_out.append(("text", "".join(data["text/plain"])))
            elif out["output_type"] == "error":
                cell_out.append(("text", f"{out['ename']}: {out['evalue']}"))
        lines = [l for l in "".join(printed).splitlines()
                 if l.strip() and l.split(" = ", 1)[0].strip() not in names]
        if lines:
            cell_out.append(("text", "\n".join(lines)))
        if checked:
            outputs.append(cell_out)
    return glue, outputs


class Comparison:
    """Compares claims of one notebook, collecting every disagreement as a line of text.

    ``spreads`` (:func:`load_spreads`) given: the comparison of a run under the rounding
    perturbation, in which the ``draw_*`` methods compare one draw's claims at the seeds' spread
    and count, in ``draw_words_changed``, the words that moved."""

    def __init__(self, notebook, decimals=None, tolerances=None, spreads=None):
        self.notebook = notebook
        self.decimals = decimals or {}
        self.tolerances = tolerances if tolerances is not None else load_tolerances()
        self.spreads = spreads
        self.problems = []
        self.compared = 0
        self.draws_compared = 0
        self.draw_words_changed = 0

    def spread(self, quantity):
        for row in self.spreads or ():
            if row.matches(self.notebook, quantity):
                return row
        return None

    def draw_number(self, quantity, old_text, new_text, label=None):
        """One draw's number: within the seeds' spread of ``quantity`` (``tests/draw_spreads.csv``)."""
        self.compared += 1
        self.draws_compared += 1
        old, new = float(old_text), float(new_text)
        if math.isnan(old) and math.isnan(new):
            return
        if abs(new - old) <= self.tolerance(quantity, old_text, old):
            return                              # it did not move: as a finding would not
        row = self.spread(quantity)
        if row is None:
            self.problems.append(f"{label or quantity}: one draw, and tests/draw_spreads.csv has "
                                 f"no spread for it ({new_text} against the committed {old_text})")
            return
        tol = self.tolerance(quantity, old_text, old) + row.absolute + row.relative * abs(old)
        if not (abs(new - old) <= tol):
            self.problems.append(f"{label or quantity}: one draw, {new_text} against the "
                                 f"committed {old_text}: beyond the seeds' spread (tolerance "
                                 f"{tol:.3g}; {row.source})")

    def draw_text(self, quantity, old, new, label=None):
        """One draw's words are not compared (which way one draw fell is not a finding; counted
        in ``draw_words_changed``); its numbers at the seeds' spread."""
        old_parts, new_parts = _NUMBER.split(old), _NUMBER.split(new)
        if [" ".join(p.split()) for p in old_parts] != [" ".join(p.split()) for p in new_parts]:
            self.compared += 1
            self.draws_compared += 1
            self.draw_words_changed += 1
            return
        for a, b in zip(_NUMBER.findall(old), _NUMBER.findall(new)):
            self.draw_number(quantity, a, b, label)

    def draw_glued(self, name, old, new):
        if new is None:
            self.problems.append(f"{name}: glued in the committed notebook, not by the fresh run")
            return
        try:
            old_v, new_v = ast.literal_eval(old), ast.literal_eval(new)
        except (ValueError, SyntaxError):
            old_v, new_v = old, new
        if isinstance(old_v, bool) or isinstance(new_v, bool):
            self.draws_compared += 1
            self.draw_words_changed += old_v is not new_v
        elif isinstance(old_v, (int, float)) and isinstance(new_v, (int, float)):
            self.draw_number(name, repr(old_v), repr(new_v))
        else:
            self.draw_text(name, str(old_v), str(new_v))

    def draw_table(self, label, old_rows, new_rows):
        """One draw's table: its shape, headers and row labels as they are; its cells at the
        seeds' spread of their column."""
        if len(old_rows) != len(new_rows) or any(len(a) != len(b)
                                                 for a, b in zip(old_rows, new_rows)):
            self.problems.append(f"{label}: the table's shape changed")
            return
        header = old_rows[0]
        for r, (old_row, new_row) in enumerate(zip(old_rows, new_rows)):
            for c, (a, b) in enumerate(zip(old_row, new_row)):
                column = header[c] if r and c < len(header) else "header"
                where = f"{label}, {old_row[0]} / {column}"
                if r == 0 or c == 0:
                    self.compared += 1
                    if " ".join(a.split()) != " ".join(b.split()):
                        self.problems.append(f"{where}: label {b!r} against the committed {a!r}")
                elif _NUMBER.fullmatch(a.strip()) and _NUMBER.fullmatch(b.strip()):
                    self.draw_number(column, a.strip(), b.strip(), where)
                else:
                    self.draw_text(column, a, b, where)

    def tolerance(self, quantity, committed_text, value):
        tol = self.tolerances.get((self.notebook, quantity)) or self.tolerances.get(("*", quantity))
        places = self.decimals.get((self.notebook, quantity))
        if places is None:
            places = _decimals(committed_text)
        unit = 10.0 ** -places
        extra = (tol.absolute + tol.relative * abs(value)) if tol else 0.0
        return unit + RELATIVE * abs(value) + extra

    def number(self, quantity, old_text, new_text, label=None):
        """``quantity`` names the tolerance, ``label`` (default the quantity) the message."""
        self.compared += 1
        old, new = float(old_text), float(new_text)
        if math.isnan(old) and math.isnan(new):
            return
        named = self.tolerances.get((self.notebook, quantity)) or self.tolerances.get(("*", quantity))
        if named is not None and named.factor:
            same_sign = (old > 0 and new > 0) or (old < 0 and new < 0)
            if not (old == new or (same_sign and 1 / named.factor <= new / old <= named.factor)):
                self.problems.append(f"{label or quantity}: {new_text} against the committed "
                                     f"{old_text} (within a factor {named.factor:g})")
            return
        tol = self.tolerance(quantity, old_text, old)
        if not (abs(new - old) <= tol):
            self.problems.append(f"{label or quantity}: {new_text} against the committed "
                                 f"{old_text} (tolerance {tol:.3g})")

    def text(self, quantity, old, new, label=None):
        """Word for word, numbers within their tolerance (that of ``quantity``)."""
        old_parts, new_parts = _NUMBER.split(old), _NUMBER.split(new)
        if [" ".join(p.split()) for p in old_parts] != [" ".join(p.split()) for p in new_parts]:
            self.compared += 1
            self.problems.append(f"{label or quantity}: {' '.join(new.split())!r} against the "
                                 f"committed {' '.join(old.split())!r}")
            return
        for a, b in zip(_NUMBER.findall(old), _NUMBER.findall(new)):
            self.number(quantity, a, b, label)

    def glued(self, name, old, new):
        if new is None:
            self.problems.append(f"{name}: glued in the committed notebook, not by the fresh run")
            return
        try:
            old_v, new_v = ast.literal_eval(old), ast.literal_eval(new)
        except (ValueError, SyntaxError):
            old_v, new_v = old, new
        if isinstance(old_v, bool) or isinstance(new_v, bool):
            self.compared += 1
            if old_v is not new_v:
                self.problems.append(f"{name}: {new} against the committed {old}")
        elif isinstance(old_v, int) or isinstance(new_v, int):
            self.compared += 1          # a count, an index, a setting: discrete, so exact
            if not (isinstance(old_v, (int, float)) and isinstance(new_v, (int, float))
                    and float(old_v).is_integer() and old_v == new_v):
                self.problems.append(f"{name}: {new_v} against the committed {old_v} (a count)")
        elif isinstance(old_v, (int, float)) and isinstance(new_v, (int, float)):
            self.number(name, old, str(new_v))
        else:
            self.text(name, str(old_v), str(new_v))

    def table(self, label, old_rows, new_rows):
        if len(old_rows) != len(new_rows) or any(len(a) != len(b)
                                                 for a, b in zip(old_rows, new_rows)):
            self.problems.append(f"{label}: the table's shape changed")
            return
        header = old_rows[0]
        for r, (old_row, new_row) in enumerate(zip(old_rows, new_rows)):
            for c, (a, b) in enumerate(zip(old_row, new_row)):
                column = header[c] if r and c < len(header) else "header"
                where = f"{label}, {old_row[0]} / {column}"
                if r == 0 or c == 0:            # headers and row labels: word for word
                    self.compared += 1
                    if " ".join(a.split()) != " ".join(b.split()):
                        self.problems.append(f"{where}: label {b!r} against the committed {a!r}")
                elif _NUMBER.fullmatch(a.strip()) and _NUMBER.fullmatch(b.strip()):
                    self.number(column, a.strip(), b.strip(), where)
                else:
                    self.text(column, a, b, where)


def compare(notebook, committed, fresh, decimals=None, tolerances=None, spreads=None,
            stats=None):
    """Disagreements (a list of lines; empty: it reproduces) and the count of numbers compared.

    ``committed`` and ``fresh`` are nbformat dicts of the same notebook, ``notebook`` its stem.
    ``spreads`` given (:func:`load_spreads`): ``fresh`` ran under the rounding perturbation, and
    the claims of the committed notebook's ``draw`` cells are compared as one draw's (module
    docstring). ``stats``, a dict, receives ``draws`` (draw claims compared) and
    ``draw_words_changed``.
    """
    shown = printed_decimals(committed, notebook)
    shown.update(decimals or {})
    cmp = Comparison(notebook, shown, tolerances, spreads)
    old_glue, old_out = claims(committed)
    new_glue, new_out = claims(fresh)
    drawn_names, drawn_cells = draws(committed) if spreads is not None else (set(), [])
    for name, old in old_glue.items():
        if name in drawn_names:
            cmp.draw_glued(name, old, new_glue.get(name))
        else:
            cmp.glued(name, old, new_glue.get(name))
    for name in sorted(set(new_glue) - set(old_glue)):
        cmp.problems.append(f"{name}: glued by the fresh run, not in the committed notebook")
    if len(old_out) != len(new_out):
        cmp.problems.append("the number of checked cells changed")
    for i, (old_cell, new_cell) in enumerate(zip(old_out, new_out)):
        label = f"checked cell {i + 1}"
        if [k for k, _ in old_cell] != [k for k, _ in new_cell]:
            cmp.problems.append(f"{label}: its outputs changed kind "
                                f"({[k for k, _ in new_cell]} against {[k for k, _ in old_cell]})")
            continue
        drawn = i < len(drawn_cells) and drawn_cells[i]
        for (kind, old), (_, new) in zip(old_cell, new_cell):
            if kind == "table":
                (cmp.draw_table if drawn else cmp.table)(label, old, new)
            else:
                (cmp.draw_text if drawn else cmp.text)(label, old, new)
    if stats is not None:
        stats.update(draws=cmp.draws_compared, draw_words_changed=cmp.draw_words_changed)
    return cmp.problems, cmp.compared


def compare_rows(source, committed, fresh, columns, decimals=0, label="design"):
    """Disagreements between rows of a study file and the same cell rerun (two DataFrames with
    the same rows in the same order), each number at the precision the book shows it
    (``decimals``: an int, or a dict column -> int) with the tolerances of ``source`` (the file's
    name in ``tests/tolerances.csv``; a quantity there is ``"<label value>: <column>"``, so that
    a design whose results move more has its own). Verdicts must agree word for word.
    """
    cmp = Comparison(source, tolerances=None)
    if len(committed) != len(fresh):
        return [f"{source}: {len(fresh)} rows rerun against {len(committed)} in the file"]
    for (_, old), (_, new) in zip(committed.iterrows(), fresh.iterrows()):
        where = f"{old.get(label, '')}, seed {old.get('seed', '')}, {old.get('stage', '')}"
        keys = [k for k in (label, "seed", "stage", "variant") if k in committed.columns]
        if [old[k] for k in keys] != [new[k] for k in keys]:
            cmp.problems.append(f"{where}: rerun as {[new[k] for k in keys]}")
            continue
        for column in columns:
            places = decimals.get(column, 0) if isinstance(decimals, dict) else int(decimals)
            quantity = f"{old.get(label, '')}: {column}"
            cmp.decimals[(source, quantity)] = places
            a, b = old[column], new[column]
            if isinstance(a, str) or isinstance(b, str):
                cmp.text(quantity, str(a), str(b), f"{where}: {column}")
            else:
                cmp.number(quantity, repr(float(a)), repr(float(b)), f"{where}: {column}")
    return cmp.problems
