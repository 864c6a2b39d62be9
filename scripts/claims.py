"""The claims ledger (:mod:`ehlib.report.ledger`): writes ``data/claims.csv`` from the study CSVs.

Reads the criteria (``data/criteria.csv``), ``data/seed_study.csv``, ``data/baseline_study.csv`` and ``data/variant_study.csv``
(``scripts/seed_study.py``, ``scripts/variant_study.py``); takes a second. A test recomputes the
ledger from the same files and compares it with the committed one.

Run: ``python scripts/claims.py``
"""
import argparse

from ehlib.report import ledger
from ehlib.files.csv_tables import DATA_DIR


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", default=str(DATA_DIR), help="folder of the study CSVs")
    parser.add_argument("--out", default=str(DATA_DIR / "claims.csv"))
    args = parser.parse_args()
    table = ledger.from_files(args.data)
    ledger.write(table, args.out)
    for column, names in (("direction", ledger.DIRECTIONS), ("size", ledger.SIZES)):
        counts = table[column].value_counts().to_dict()
        print(f"{column}: " + ", ".join(f"{v}: {counts[v]}" for v in names if v in counts))
    print(f"wrote {args.out}: {len(table)} rows")


if __name__ == "__main__":
    main()
