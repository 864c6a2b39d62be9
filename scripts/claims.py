"""The claims ledger (:mod:`ehlib.report.ledger`): writes ``data/claims.csv`` from the study CSVs.

Reads ``data/seed_study.csv``, ``data/baseline_study.csv`` and ``data/variant_study.csv``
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
    counts = table["verdict"].value_counts().to_dict()
    print(f"wrote {args.out}: {len(table)} rows; " +
          ", ".join(f"{v}: {counts.get(v, 0)}" for v in ledger.VERDICTS))


if __name__ == "__main__":
    main()
