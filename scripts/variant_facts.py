"""Facts of the rig variants: linear facts and the baseline, one row a variant.

Prints :func:`ehlib.studies.rig_facts.facts_table` (a few minutes: one H-infinity synthesis and one
baseline per variant) and writes it as CSV with ``--out``; ``--modes`` also prints the modes of
each variant's linearisation.

Run: ``python scripts/variant_facts.py [--variants NAME ...] [--no-baseline] [--out FILE]``
"""
import argparse

import pandas as pd

from ehlib.rig import variant_facts
from ehlib.studies import rig_facts


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--variants", nargs="+", default=None, choices=variant_facts.names())
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--no-baseline", action="store_true", help="linear facts only")
    parser.add_argument("--modes", action="store_true", help="print the modes of P_o'(s)")
    parser.add_argument("--out", default=None, help="CSV file for the table")
    args = parser.parse_args()
    names = args.variants or variant_facts.names()
    if args.modes:
        from ehlib.rig.params import load_rig_parameters

        for name in names:
            print(name)
            table = pd.DataFrame(variant_facts.modes(load_rig_parameters(variant=name)))
            print(table.drop(columns="pole").round(3).to_string(index=False))
    table = rig_facts.facts_table(names, baseline=not args.no_baseline, seed=args.seed)
    with pd.option_context("display.max_rows", None):
        print(table.T.to_string(float_format=lambda x: f"{x:.4g}"))
    if args.out:
        table.to_csv(args.out, float_format="%.6g")


if __name__ == "__main__":
    main()
