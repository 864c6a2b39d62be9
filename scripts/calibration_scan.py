"""Calibration scan of the rig (Section 3): baseline errors over valve size and moving mass.

Writes ``data/calibration_scan.csv`` (one row a parameter pair and profile). The book shows this
table as the record of the calibration; it takes a few minutes, so the book does not rerun it.

Run: ``python scripts/calibration_scan.py [--seed S]``
"""
import argparse
import itertools

import pandas as pd

from ehlib.files.csv_tables import DATA_DIR
from ehlib.rig.params import load_rig_parameters
from ehlib.experiments.baseline import run_baseline

FLOWS_LPM = (9.0, 10.0, 12.0, 14.0, 20.0)
MASSES_KG = (35.0, 40.0, 42.0)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--flows", type=float, nargs="+", default=FLOWS_LPM, help="L/min")
    parser.add_argument("--masses", type=float, nargs="+", default=MASSES_KG, help="kg")
    parser.add_argument("--out", default=str(DATA_DIR / "calibration_scan.csv"))
    args = parser.parse_args()
    rows = []
    for flow, mass in itertools.product(args.flows, args.masses):
        params = load_rig_parameters(valve_rated_flow=flow * 1e-3 / 60, moving_mass=mass)
        try:
            table = run_baseline(seed=args.seed, params=params).table()
        except (ValueError, RuntimeError) as exc:       # a diverging loop is a result too
            print(f"{flow} L/min, {mass} kg: {exc}")
            continue
        for _, row in table.iterrows():
            rows.append({"valve_rated_flow_lpm": flow, "moving_mass_kg": mass, **row.to_dict()})
        print(f"{flow} L/min, {mass} kg:", table.round(1).to_dict("records"), flush=True)
    pd.DataFrame(rows).round(2).to_csv(args.out, index=False)


if __name__ == "__main__":
    main()
