"""What the paper reports (``data/paper_reported.csv``), to set beside our numbers."""
from __future__ import annotations

from ..files.csv_tables import DATA_DIR, read_frame

REPORTED_FILE = DATA_DIR / "paper_reported.csv"


def reported(quantity=None):
    """The paper's reported values as a DataFrame (columns quantity, case, value, unit, where)."""
    table = read_frame(REPORTED_FILE)
    if quantity is not None:
        if quantity not in set(table["quantity"]):
            raise ValueError(f"quantity: {quantity!r} is not reported "
                             f"(known: {', '.join(sorted(set(table['quantity'])))})")
        table = table[table["quantity"] == quantity].reset_index(drop=True)
    return table


def value(quantity, case_contains=""):
    """One reported value, by quantity and a fragment of its case description."""
    table = reported(quantity)
    rows = table[table["case"].fillna("").str.contains(case_contains, regex=False)]
    if len(rows) != 1:
        raise ValueError(f"case_contains: {case_contains!r} matches {len(rows)} rows of {quantity!r}")
    return float(rows["value"].iloc[0])
