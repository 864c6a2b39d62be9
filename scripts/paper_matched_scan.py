"""The scan behind the ``paper-matched`` rig variant (data/rig_variants.csv): the time-invariant
baseline of Section 3 on the three cams for each point of a grid of physical parameters, the
median over seeds 0-2, beside the paper's six numbers (max 180/290/410 µm, RMS 44/69/95 µm at
9.6/10.5/11.4 mm), with the squared log ratios summed (``cost``). Targets are the baseline only,
never a method's result. Writes data/paper_matched_scan.csv (about ten minutes, one core):

    .venv/bin/python scripts/paper_matched_scan.py
"""
import itertools
import sys

import numpy as np
import pandas as pd

from ehlib.core import elementary
from ehlib.experiments.baseline import run_baseline
from ehlib.files.csv_tables import DATA_DIR
from ehlib.report import paper
from ehlib.rig import cam
from ehlib.rig.faults import RIG_FAULTS
from ehlib.rig.params import load_rig_parameters

SEEDS = (0, 1, 2)
#: The grids scanned, one after the other: the valve and the mass, then the seal friction with
#: them, then the inner loop's bandwidth about the best (L/min, kg, N, Hz), all with the
#: catalogue's critically lapped valve; then, after the variant was chosen from those, the
#: spool's overlap (fraction of rated travel) about it, the candidate for a more peaked error.
GRIDS = ({"valve_rated_flow": (10, 11, 12, 13), "moving_mass": (42, 50, 60),
          "coulomb_friction": (100,), "inner_loop_bandwidth": (20,), "valve_overlap": (0.0,)},
         {"valve_rated_flow": (11, 12), "moving_mass": (46, 50, 54),
          "coulomb_friction": (100, 300, 600, 1000), "inner_loop_bandwidth": (20,),
          "valve_overlap": (0.0,)},
         {"valve_rated_flow": (11.5, 12, 12.5, 13), "moving_mass": (44, 46, 48),
          "coulomb_friction": (600,), "inner_loop_bandwidth": (15, 20, 25),
          "valve_overlap": (0.0,)},
         {"valve_rated_flow": (12, 13, 14), "moving_mass": (48,), "coulomb_friction": (600,),
          "inner_loop_bandwidth": (20,),
          "valve_overlap": (0.0025, 0.005, 0.0075, 0.01, 0.015, 0.02, 0.03)})


def point(values):
    over = dict(values, valve_rated_flow=values["valve_rated_flow"] * 1e-3 / 60)
    row = dict(values)
    try:
        tables = [run_baseline(seed=s, params=load_rig_parameters(**over)).table() for s in SEEDS]
    except RIG_FAULTS as exc:                    # the time-invariant design ran the rig off
        return dict(row, failure=str(exc)[:80])
    except ValueError as exc:                    # its identification found no response (an
        return dict(row, failure=str(exc)[:80])  # excitation inside the overlap's deadband)
    for name in ("max_error_um", "rms_error_um"):
        median = np.median([t[name].to_numpy() for t in tables], axis=0)
        row.update({f"{name[:3]}_{a:g}_um": v for a, v in zip(cam.AMPLITUDES_MM, median)})
    cost = 0.0
    for a in cam.AMPLITUDES_MM:
        for ours, theirs in (("max", "max_error"), ("rms", "rms_error")):
            ratio = row[f"{ours}_{a:g}_um"] / paper.value(theirs, f"nominal {a} mm")
            cost += np.square(elementary.log(ratio))
    return dict(row, cost=float(cost), failure="")


def main():
    rows, seen = [], set()
    for grid in GRIDS:
        for values in itertools.product(*grid.values()):
            if values in seen:
                continue
            seen.add(values)
            rows.append(point(dict(zip(grid, values))))
            print(rows[-1], flush=True)
    table = pd.DataFrame(rows).sort_values("cost", kind="stable")
    path = DATA_DIR / "paper_matched_scan.csv"
    table.to_csv(path, index=False, float_format="%.6g")
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
