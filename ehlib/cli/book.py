"""The book's experiments on the simulated rig: ``baseline``, ``reproduce``, and the lists of the
designs and the rig variants (``designs``, ``rigs``).

``baseline`` runs the Section 3 experiment (LTI identification about zero, repetitive control and
feedforward on the three cam profiles) and writes ``DIR/baseline.csv`` with the columns
``amplitude_mm,max_error_um,rms_error_um``.

``reproduce`` runs the baseline on the 11.4 mm profile and K successive iterations (default 2) of
a named design (``--design``, default the learning design; ``designs`` lists them) and writes
``DIR/table1.csv`` (the columns of :meth:`ehlib.experiments.procedure.Reproduction.table1`) and
the figures 4 to 9 as PNG files; a design that chooses its model structure by control also
writes ``DIR/selection.csv``, every candidate's criterion in each iteration
(:mod:`ehlib.experiments.structure_by_control`). ``DIR/inputs.csv`` holds what would go to the
valve: one row per point of the period, the column ``nominal`` (the baseline's input) and one
column per iteration (``iteration 1``, ...) with the fixed input in force after it, in m
(:meth:`ehlib.experiments.procedure.Reproduction.inputs_table`).

``--rig`` names the rig variant both run on (default ``as-built``); ``rigs`` lists the variants
(``data/rig_variants.csv``) with their one-line descriptions and overrides.
"""
from __future__ import annotations

import argparse
import pathlib
import sys
import time

from ..core.nominal import Nominal
from ..experiments.designs import DEFAULT, DESIGNS, parse_settings, settings_text
from ..files.model_files import save_model
from ..files.nominal_files import read_nominal
from ..rig.params import DEFAULT_VARIANT, rig_variants, variant_table
from . import COMMANDS
from .arguments import integer_or_auto, reported


def parser(name):
    """The argument parser of the command ``name`` (``baseline``, ``reproduce``, ``designs`` or
    ``rigs``)."""
    p = argparse.ArgumentParser(prog=f"python -m ehlib {name}", description=COMMANDS[name][1])
    if name in ("baseline", "reproduce"):
        what = "baseline.csv" if name == "baseline" else "table1.csv and the figures"
        p.add_argument("--out", required=True, help=f"folder for {what}")
        p.add_argument("--seed", type=int, default=0,
                       help="seed of the rig's noise and excitation")
        p.add_argument("--rig", default=DEFAULT_VARIANT, choices=list(rig_variants()),
                       help="the rig variant (default: %(default)s); see `rigs`")
    if name == "linearise":
        p.add_argument("--rig", default=DEFAULT_VARIANT, choices=list(rig_variants()),
                       help="the rig variant (default: %(default)s); see `rigs`")
        p.add_argument("--nominal", required=True,
                       help="a nominal file (point,input[,output,...]): its input, one period, m")
        p.add_argument("--order", type=int, default=18, help="order n of A (default 18)")
        p.add_argument("--nb", type=int, default=None, help="order m of B (default: --order)")
        p.add_argument("--delay", type=integer_or_auto, default="auto",
                       help="the delay d, or auto: the linearisation's own (default)")
        p.add_argument("--out", required=True, help="the model file to write (JSON)")
    if name == "reproduce":
        p.add_argument("--iterations", type=int, default=2, help="number of iterations K")
        p.add_argument("--design", default=DEFAULT, choices=list(DESIGNS),
                       help="the design of each iteration (default: %(default)s); see `designs`")
        p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                       help="change one setting of the design (repeatable), e.g. --set nb=4 "
                            "--set scalings=0.1,0.25,0.5; a wrong name or value lists them all")
        p.add_argument("--no-gate", action="store_true",
                       help="the paper's procedure as written: every scaling run and the best "
                            "result kept, better or not, the next iteration about it (default: "
                            "our gates, a result kept only if it beats the nominal measured "
                            "afresh by more than the noise, and a scaling whose offline "
                            "simulation did not converge not run); the same as --set gate=none")
    return p


def run(name, argv):
    """Parse ``argv`` for the command ``name`` and run it; returns the exit status."""
    args = parser(name).parse_args(argv)
    if name == "linearise":
        return reported(_linearise, args)
    return {"baseline": _baseline, "reproduce": _reproduce, "designs": _designs,
            "rigs": _rigs}[name](args)


def _baseline(args):
    from ..experiments.baseline import run_baseline   # the rig, loaded to run it

    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    print(f"baseline: identifying and tracking on the rig {args.rig} (seed {args.seed}) ...",
          flush=True)
    result = run_baseline(seed=args.seed, variant=args.rig)
    table = result.table()[["amplitude_mm", "max_error_um", "rms_error_um"]].round(2)
    path = out / "baseline.csv"
    table.to_csv(path, index=False)
    print(table.to_string(index=False))
    print(f"wrote {path} in {time.perf_counter() - t0:.1f} s")
    return 0


def _reproduce(args):
    try:
        overrides = parse_settings(args.set + (["gate=none"] if args.no_gate else []),
                                   args.design)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    import matplotlib                                 # the figures, loaded to draw them
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import pandas as pd

    from ..experiments.procedure import reproduce     # the rig, loaded to run it
    from ..report import plots

    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    changed = " ".join(f"--set {s}" for s in settings_text(overrides))
    print(f"reproduce: rig {args.rig}, design {args.design}{' ' + changed if changed else ''}, "
          f"seed {args.seed}, {args.iterations} iterations", flush=True)
    rep = reproduce(seed=args.seed, iterations=args.iterations, design=args.design,
                    progress=lambda line: print("  " + line, flush=True), variant=args.rig,
                    **overrides)
    table = rep.table1()
    table.round(3).to_csv(out / "table1.csv", index=False)
    rep.inputs_table().to_csv(out / "inputs.csv", index=False, float_format="%.9g")
    chosen = [it.selection.table.assign(iteration=it.index) for it in rep.iterations
              if it.selection is not None]
    if chosen:                        # a design that chose its structure: every candidate's figure
        pd.concat(chosen)[["iteration", *chosen[0].columns.drop("iteration")]].round(3).to_csv(
            out / "selection.csv", index=False)
    plots.style()
    figures = plots.reproduction_figures(rep)
    for figure_name, draw in sorted(figures.items()):
        draw()
        plt.savefig(out / f"{figure_name}.png", bbox_inches="tight")
        plt.close("all")
    shown = table[["stage", "max_error_um", "rms_error_um", "nonrepeatable_rms_um", "accepted",
                   "candidate_max_um", "candidate_rms_um", "order", "scheduling"]]
    print(shown.round(1).to_string(index=False))
    print(f"wrote {out / 'table1.csv'}, {out / 'inputs.csv'} and {len(figures)} figures in "
          f"{time.perf_counter() - t0:.1f} s")
    return 0


def _linearise(args):
    from ..experiments.exact import exact_model         # the rig, loaded to linearise it

    nominal = read_nominal(args.nominal)
    delay = None if args.delay == "auto" else args.delay
    model, loop = exact_model(nominal.input, variant=args.rig, na=args.order, nb=args.nb,
                              delay=delay)
    orbit = Nominal(input=loop.in_nom, output=loop.x_nom, input_se=0 * loop.in_nom,
                    output_se=0 * loop.x_nom, periods=1)
    path = save_model(model, args.out, fitted_on={
        "linearisation": f"the exact linearisation of the rig {args.rig} (what only a simulator "
                         f"has)", "nominal": str(args.nominal), "kinks": loop.kinks,
        "periodicity_m": loop.periodicity, "monodromy_radius": loop.monodromy_radius()},
        nominal=orbit)
    print(f"linearise: the rig {args.rig} about {args.nominal} ({model.period} points): 18 states "
          f"(8 physical, 10 of the inner controller); the orbit's monodromy radius "
          f"{loop.monodromy_radius():.3g}, {loop.kinks} points at a kink")
    print(f"periodic ARX form na {model.na}, nb {model.nb}, delay {model.delay} (largest condition "
          f"number of its fit {model.condition_numbers.max():.3g}): wrote {path}")
    return 0


def _designs(args):
    for name, d in DESIGNS.items():
        print(f"{name:<18s} {d.summary}")
    return 0


def _rigs(args):
    rows = variant_table()
    for name, description in rig_variants().items():
        print(f"{name:<12s} {description}")
        for row in rows:
            if row["variant"] == name and row["name"] != "description":
                print(f"{'':<12s}   {row['name']} = {row['value']} {row['unit']}")
    return 0
