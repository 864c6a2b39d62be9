"""Command line: ``python -m ehlib baseline|reproduce --out DIR [--seed S] ...``.

``baseline`` runs the Section 3 experiment (LTI identification about zero, repetitive control and
feedforward on the three cam profiles) and writes ``DIR/baseline.csv`` with the columns
``amplitude_mm,max_error_um,rms_error_um``.

``reproduce`` runs the baseline on the 11.4 mm profile and K successive iterations (default 2) and
writes ``DIR/table1.csv`` (``stage,max_error_um,rms_error_um,spectral_radius,scaling``) and the
figures 4 to 9 as PNG files; ``--order``, ``--nb`` and ``--window`` set the periodic model.
"""
from __future__ import annotations

import argparse
import pathlib
import sys
import time


def _baseline(args):
    from .procedure import run_baseline

    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    print(f"baseline: identifying and tracking on the rig (seed {args.seed}) ...", flush=True)
    result = run_baseline(seed=args.seed)
    table = result.table()[["amplitude_mm", "max_error_um", "rms_error_um"]].round(2)
    path = out / "baseline.csv"
    table.to_csv(path, index=False)
    print(table.to_string(index=False))
    print(f"wrote {path} in {time.perf_counter() - t0:.1f} s")
    return 0


def _reproduce(args):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from . import plots
    from .procedure import reproduce

    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    print(f"reproduce: seed {args.seed}, {args.iterations} iterations, order {args.order}", flush=True)
    rep = reproduce(seed=args.seed, iterations=args.iterations, order=args.order, nb=args.nb,
                    window=args.window, design=args.design, stop_gain=args.stop_gain,
                    scalings=tuple(args.scalings),
                    progress=lambda line: print("  " + line, flush=True))
    table = rep.table1().round(3)
    table.to_csv(out / "table1.csv", index=False)
    plots.style()
    first = rep.iterations[0]
    figures = {"figure4": lambda: plots.prediction_errors(first.identification.prediction_errors()),
               "figure5": lambda: plots.iteration_result(first.best),
               "figure7": lambda: plots.full_reference_errors(
                   rep.full_errors(), ["nominal"] + [f"after iteration {it.index}"
                                                     for it in rep.iterations]),
               "figure9": lambda: plots.scaling_rms(rep.iterations)}
    if len(rep.iterations) > 1:
        second = rep.iterations[1]
        figures["figure6"] = lambda: plots.prediction_errors(
            rep.prediction_comparison(2), labels=("new periodic model", "previous model"))
        figures["figure8"] = lambda: plots.iteration_result(second.best)
    for name, draw in sorted(figures.items()):
        draw()
        plt.savefig(out / f"{name}.png", dpi=100, bbox_inches="tight")
        plt.close("all")
    print(table.to_string(index=False))
    print(f"wrote {out / 'table1.csv'} and {len(figures)} figures in {time.perf_counter() - t0:.1f} s")
    return 0


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m ehlib", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    base = sub.add_parser("baseline", help="the time-invariant baseline of Section 3")
    base.add_argument("--out", required=True, help="folder for baseline.csv")
    base.add_argument("--seed", type=int, default=0, help="seed of the rig's noise and excitation")
    base.set_defaults(func=_baseline)
    rep = sub.add_parser("reproduce", help="baseline and successive iterations (Table 1, Fig. 4-9)")
    rep.add_argument("--out", required=True, help="folder for table1.csv and the figures")
    rep.add_argument("--seed", type=int, default=0, help="seed of the rig's noise and excitation")
    rep.add_argument("--iterations", type=int, default=2, help="number of iterations K")
    rep.add_argument("--order", type=int, default=18, help="periodic ARX order na (paper: 18)")
    rep.add_argument("--nb", type=int, default=None, help="numerator order (default: --order)")
    rep.add_argument("--window", type=int, default=0,
                     help="pool the points j-w..j+w in each fit (0: eq. 13 as in the paper)")
    rep.add_argument("--design", default="periodic", choices=("periodic", "lti", "averaged"),
                     help="model the controller is built from (ablations of Section 8)")
    rep.add_argument("--scalings", type=float, nargs="+", default=[0.25, 0.5, 0.75, 1.0],
                     help="scalings s of the perturbed reference tried in each iteration")
    rep.add_argument("--stop-gain", type=float, default=None,
                     help="stop once two iterations in a row gain less than this RMS fraction")
    rep.set_defaults(func=_reproduce)
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
