"""Tables as a reader meets them: numbers rounded to what they mean, a dash where there is none.

The chapters display these DataFrames (rendered as HTML tables in the book, as text in a
terminal); nbval compares their text, so what a reader sees is what the code computed.
"""
from __future__ import annotations

import math

import pandas as pd

DASH = "–"


def _text(value, decimals):
    if isinstance(value, (bool,)) or type(value).__name__ == "bool_":
        return "yes" if value else "no"
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return DASH
    if isinstance(value, (int, float)) or hasattr(value, "dtype"):
        number = float(value)
        if math.isnan(number):
            return DASH
        return f"{number:.{decimals}f}" if decimals else f"{round(number):d}"
    return str(value)


def formatted(frame, decimals=0):
    """A copy of ``frame`` with every cell as text: numbers rounded to ``decimals`` (an int, or
    a dict column -> int, default 0 for columns not named), NaN as a dash, booleans as yes/no.

    The index keeps its labels but loses its name, so the table has a single header row.
    """
    if not isinstance(frame, pd.DataFrame):
        raise ValueError("frame: expected a pandas DataFrame")
    out = pd.DataFrame(index=frame.index.copy())
    for column in frame.columns:
        d = decimals.get(column, 0) if isinstance(decimals, dict) else int(decimals)
        out[column] = [_text(v, d) for v in frame[column]]
    out.index.name = None
    out.columns.name = None
    return out


#: Significant digits a glued float keeps: more than any precision the prose shows, fewer than
#: the last digits that differ from one CPU's rounding to another's.
GLUE_DIGITS = 6


def glue_numbers(values, decimals=0):
    """Glue each ``name: number`` of ``values`` for the chapter's prose and print them.

    The prose shows them with ``{glue:text}`name:.Nf``` (myst-nb's glue); a float is glued with
    :data:`GLUE_DIGITS` significant digits, not its full binary precision, so that the record
    holds the number a reader sees rather than the rounding of one machine. The printed lines are
    rounded to ``decimals`` (an int, or a dict name -> int). ``tests/book_reproduces.py`` compares
    the glued values of a fresh execution at the precision the prose shows them. Needs myst-nb
    (the book's environment).
    """
    from myst_nb import glue

    for name, value in values.items():
        d = decimals.get(name, 0) if isinstance(decimals, dict) else int(decimals)
        if hasattr(value, "item"):                 # numpy scalar -> Python (plain-text repr)
            value = value.item()
        if isinstance(value, float) and math.isfinite(value):
            value = float(f"{value:.{GLUE_DIGITS}g}")
        glue(name, value, display=False)
        print(f"{name} = {_text(value, d)}")


def decision_sentence(iteration):
    """An iteration's verdict as the prose states it, from its :class:`ehlib.evaluation.Decision`.

    "was accepted: ..." or "was not accepted (reason)"; a decision within the noise of its
    threshold (:attr:`~ehlib.evaluation.Decision.near_threshold`) is said to be so, with how it
    fell, so that no sentence presents such a verdict as a finding.
    """
    from .evaluation import EDGE

    d = iteration.decision
    if d is None:
        raise ValueError("iteration: it has no decision (it was not evaluated)")
    if not math.isfinite(d.rms_change):
        return f"was not accepted ({d.reason})"
    change = (f"{1e6 * abs(d.rms_change):.1f} µm RMS {'lower' if d.rms_change < 0 else 'higher'} "
              f"than the fresh measurement of the input in force, against a noise margin of "
              f"{1e6 * d.margin:.1f} µm")
    if d.near_threshold:
        return (f"fell within the noise of a threshold ({change}): it was "
                f"{'accepted' if d.accepted else 'not accepted'} ({d.reason}), less than "
                f"{EDGE:g} standard error{'' if EDGE == 1 else 's'} from \"{d.nearest}\", so which way it fell is not a finding "
                f"(chapter 8 gives the statistics over seeds)")
    if d.accepted:
        return f"was accepted ({change})"
    return f"was not accepted ({d.reason}: {change})"
