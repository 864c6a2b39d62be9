"""The paper's design diagnosed rung by rung: ``python -m ehlib study diagnosis`` writes
``data/diagnosis_study.csv`` (each rung under both scheduling conventions on the as-built and the
paper-matched rig) summarised into ``data/paper_diagnosis.csv``
(:func:`ehlib.report.summaries.diagnosis_summary`). Run after the study:

    .venv/bin/python scripts/paper_diagnosis.py [--study] [study options ...]

``--study`` runs the study first (``scripts/*.py`` are the study command with its defaults).
"""
import sys

from ehlib.cli.study import regenerate
from ehlib.files.csv_tables import DATA_DIR, read_frame
from ehlib.report.summaries import diagnosis_summary
from ehlib.studies.jobs import csv_text


def main(argv):
    if argv[:1] == ["--study"]:
        status = regenerate("diagnosis", argv[1:])
        if status:
            return status
    table = diagnosis_summary(read_frame(DATA_DIR / "diagnosis_study.csv"))
    path = DATA_DIR / "paper_diagnosis.csv"
    path.write_text(csv_text(table))
    print(table.to_string(index=False))
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
