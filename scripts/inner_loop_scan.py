"""Inner-loop scan: margins and speed of the H-infinity loop over the bandwidth of its weight W1.

Writes ``data/inner_loop_scan.csv`` (one row a W1 bandwidth, the columns of
:func:`ehlib.rig.inner_loop.loop_margins`) and prints the largest bandwidth that keeps the design
margins on the rest linearisation: peak |S| <= 2 (6 dB), gain margin >= 6 dB, phase margin >= 45
degrees. That bandwidth is the ``fast-inner`` rig variant (``data/rig_variants.csv``). A minute or
two: each point is one H-infinity synthesis.

Run: ``python scripts/inner_loop_scan.py [--variant NAME]``
"""
import argparse

import numpy as np
import pandas as pd

from ehlib.rig.inner_loop import loop_margins
from ehlib.files.csv_tables import DATA_DIR
from ehlib.rig.params import load_rig_parameters

BANDWIDTHS_HZ = tuple(np.arange(20.0, 75.0, 5.0))
MARGINS = {"sensitivity_peak": 2.0, "gain_margin_db": 6.0, "phase_margin_deg": 45.0}


def meets(row):
    """The design margins: peak |S| at most 2, gain margin 6 dB, phase margin 45 degrees."""
    return (row["sensitivity_peak"] <= MARGINS["sensitivity_peak"]
            and row["gain_margin_db"] >= MARGINS["gain_margin_db"]
            and row["phase_margin_deg"] >= MARGINS["phase_margin_deg"])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--variant", default="as-built", help="rig variant the loop is designed on")
    parser.add_argument("--bandwidths", type=float, nargs="+", default=BANDWIDTHS_HZ, help="Hz")
    parser.add_argument("--out", default=str(DATA_DIR / "inner_loop_scan.csv"))
    args = parser.parse_args()
    rows = []
    for wb in args.bandwidths:
        params = load_rig_parameters(variant=args.variant, inner_loop_bandwidth=wb)
        row = {"inner_loop_bandwidth_hz": wb, **loop_margins(params)}
        row["meets_margins"] = meets(row)
        rows.append(row)
        print({k: round(v, 3) if isinstance(v, float) else v for k, v in row.items()}, flush=True)
    table = pd.DataFrame(rows)
    table.round(4).to_csv(args.out, index=False)
    ok = table[table["meets_margins"]]
    if ok.empty:
        print("no bandwidth of the scan meets the margins")
    else:
        print(f"largest W1 bandwidth meeting the margins: {ok['inner_loop_bandwidth_hz'].max()} Hz")


if __name__ == "__main__":
    main()
