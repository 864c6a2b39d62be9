"""Command line: the book's experiments (``baseline``, ``reproduce``) and your own machine's job.

``baseline`` runs the Section 3 experiment (LTI identification about zero, repetitive control and
feedforward on the three cam profiles) and writes ``DIR/baseline.csv`` with the columns
``amplitude_mm,max_error_um,rms_error_um``.

``reproduce`` runs the baseline on the 11.4 mm profile and K successive iterations (default 2) of
a named design (``--design``, default the learning design; ``designs`` lists them) and writes
``DIR/table1.csv`` (the columns of :meth:`ehlib.procedure.Reproduction.table1`) and the figures 4
to 9 as PNG files; a design that chooses its model structure from data (``paper-selected``) also
writes ``DIR/selection.csv``, every candidate's criterion in each iteration (:mod:`ehlib.selection`).
``DIR/inputs.csv`` holds what would go to the valve: one row per point of the period, the column
``nominal`` (the baseline's input) and one column per iteration (``iteration 1``, ...) with the
fixed input in force after it, in m (:meth:`ehlib.procedure.Reproduction.inputs_table`).

For your own machine (each command also a function of :mod:`ehlib.commands`; each error a
message naming the file, the line or the field, with exit status 2, never a traceback):

* ``nominal --csv LOG --period N --out NOMINAL.csv``: the nominal input and output of a raw log
  (its periodic mean, with standard errors; :mod:`ehlib.nominal`);
* ``fit --csv LOG --period N --order n|auto --delay d|auto [--nb m] [--window w] [--nominal
  NOMINAL.csv|mean|none] [--dt S] [--units IN,OUT] --out MODEL``: the periodic ARX model of
  eq. (13) about the nominal, ``auto`` choosing the structure by cross-validation over the log's
  periods (:mod:`ehlib.structure`; the candidates' table printed);
* ``validate MODEL --csv LOG2 [--json]``: one-step and free-run fit on a second log
  (:mod:`ehlib.validation`);
* ``design MODEL --reference REF.csv [--plant MODEL2] [--q-order q] [--margin m] [--law
  repetitive|learning] [--band H] --out CTRL``: the controller of eq. (15) and its feedforward (or
  the learning in a band), refused with exit status 1 unless every radius on the model and on
  ``--plant`` is below 1 by the margin (:mod:`ehlib.stability`);
* ``check MODEL [--plant MODEL2] [--band H] [--margin m] [--json]``: every radius by its name,
  ``undecided`` within the margin of 1; exit status 1 unless every one is stable;
* ``export CTRL --format c|json|csv --out DIR``: integer fixed-point tables, or C99
  (:mod:`ehlib.export`);
* ``learn MODEL --log TRIAL.csv --reference REF.csv [--band H] [--bounds LO,HI] --out NEXT.csv``:
  the next trial's input by the norm-optimal update.

``--rig`` names the rig variant both run on (default ``as-built``); ``rigs`` lists the variants
(``data/rig_variants.csv``) with their one-line descriptions and overrides.

``study seeds|baseline|variants|order-map|band|fp-spread --out DIR [--seeds 0-199] [--designs a,b]
[--rigs ...] [--scheduler tcp://HOST:PORT] [--workers K] [--quiet]`` runs a study on the Dask
engine (:mod:`ehlib.study_runs`): a local cluster on this machine's cores, or the running cluster
of ``--scheduler`` (or ``EHLIB_SCHEDULER``). Every finished job is kept in ``DIR``; the same
command again resumes, other arguments into the same folder are refused; ``DIR/study.csv`` has
the columns and order of the committed file of that study. Exit status 1 when jobs failed
(``DIR/failed.csv``).

For ``fit``, ``check`` and ``study``, an error in the arguments or the files given is a message
naming them, exit status 2 (never a traceback).
"""
from __future__ import annotations

import argparse
import pathlib
import sys
import time

from .designs import DEFAULT, DESIGNS
from .params import DEFAULT_VARIANT, rig_variants, variant_table
from .stability import MARGIN


def _baseline(args):
    from .procedure import run_baseline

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
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from . import plots
    from .procedure import reproduce

    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    print(f"reproduce: rig {args.rig}, design {args.design}, seed {args.seed}, "
          f"{args.iterations} iterations", flush=True)
    rep = reproduce(seed=args.seed, iterations=args.iterations, design=args.design,
                    guard=not args.unguarded, progress=lambda line: print("  " + line, flush=True),
                    variant=args.rig)
    table = rep.table1()
    table.round(3).to_csv(out / "table1.csv", index=False)
    rep.inputs_table().to_csv(out / "inputs.csv", index=False, float_format="%.9g")
    chosen = [it.selection.table.assign(iteration=it.index) for it in rep.iterations
              if it.selection is not None]
    if chosen:                        # a design that chose its structure: every candidate's figure
        import pandas as pd

        pd.concat(chosen)[["iteration", *chosen[0].columns.drop("iteration")]].round(3).to_csv(
            out / "selection.csv", index=False)
    plots.style()
    figures = plots.reproduction_figures(rep)
    for name, draw in sorted(figures.items()):
        draw()
        plt.savefig(out / f"{name}.png", bbox_inches="tight")
        plt.close("all")
    shown = table[["stage", "max_error_um", "rms_error_um", "nonrepeatable_rms_um", "accepted",
                   "candidate_max_um", "candidate_rms_um", "order", "scheduling"]]
    print(shown.round(1).to_string(index=False))
    print(f"wrote {out / 'table1.csv'}, {out / 'inputs.csv'} and {len(figures)} figures in "
          f"{time.perf_counter() - t0:.1f} s")
    return 0


def _fit(args):
    from . import commands

    done = commands.fit(args.csv, args.period, args.order, args.delay, args.out, nb=args.nb,
                        window=args.window, nominal=args.nominal, dt=args.dt, units=args.units,
                        lti=args.lti, max_order=args.max_order, max_delay=args.max_delay)
    model, N = done.model, args.period
    print(f"log: {args.csv}, {done.samples} samples, {done.samples // N} periods of {N}")
    print(f"nominal subtracted: {done.nominal_source}")
    if done.choice is not None:
        table = done.choice.table.assign(chosen=done.choice.table.chosen.map({True: "<--",
                                                                              False: ""}))
        for column in ("fit_pct", "fit_se", "worst_pct"):
            table[column] = table[column].map(_percent)
        print(f"structure chosen by {done.choice.rule}:")
        print(table.to_string(index=False))
        chosen = done.choice.table[done.choice.table.chosen].iloc[0]
        print(f"chosen: order {done.choice.order}, nb {done.choice.nb}, delay "
              f"{done.choice.delay} (free-run fit {chosen.fit_pct:.1f}% on held-out periods)")
        tried = done.choice.table
        if args.order == "auto" and done.choice.order == tried.order.max() > 1:
            print(f"note: the chosen order is the largest tried ({done.choice.order}); "
                  f"--max-order tries more")
        if args.delay == "auto" and done.choice.delay == tried.delay.max() > 1:
            print(f"note: the chosen delay is the largest tried ({done.choice.delay}); "
                  f"--max-delay tries more")
    kind = "time-invariant" if args.lti else f"periodic ({model.period} points)"
    meta = (f", dt {model.dt:g} s" if model.dt else ", no sample time (--dt)") + (
        f", units {model.units[0]} -> {model.units[1]}" if model.units else "")
    print(f"{kind} ARX model, na {model.na}, nb {model.nb}, delay {model.delay}"
          + ("" if args.lti else f", window {model.window}") + f"{meta}: wrote {done.path}")
    return 0


def _percent(value):
    """A fit % as the candidates' table prints it: a diverged free run as "diverged", too few
    periods for the candidate's parameters (or no spread) as "-"."""
    if value != value:
        return "-"
    return "diverged" if value == -float("inf") else f"{value:.2f}"


def _unit(model, index):
    return f" {model.units[index]}" if getattr(model, "units", None) else ""


def _nominal(args):
    from . import commands

    n = commands.nominal(args.csv, args.period, args.out)
    print(f"nominal of {args.csv}: {n.period} points, the periodic mean over {n.periods} periods; "
          f"largest standard error: input {n.input_se.max():.3g}, output {n.output_se.max():.3g}"
          f": wrote {args.out}")
    return 0


def _validate(args):
    import json

    from . import commands
    from .model_io import load_model

    result, source = commands.validate(args.model, args.csv, nominal=args.nominal,
                                       period=args.period)
    unit = _unit(load_model(args.model), 1)
    points = result.per_point["free_run_fit_pct"]
    print(f"model {args.model} on {args.csv} ({result.samples} samples scored; nominal "
          f"subtracted: {source})")
    print(f"one-step prediction: RMS error {result.one_step_rms:.4g}{unit}, fit "
          f"{result.one_step_fit_pct:.1f}%")
    print(f"free run:            RMS error {result.free_run_rms:.4g}{unit}, fit "
          f"{result.free_run_fit_pct:.1f}%")
    print(f"free-run fit by point: from {points.min():.1f}% (point {int(points.idxmin())}) to "
          f"{points.max():.1f}% (point {int(points.idxmax())})")
    if args.json:
        print(json.dumps(result.as_dict()))
    return 0


def _design(args):
    from . import commands

    done = commands.design(args.model, args.reference, args.out, nominal=args.nominal,
                           q_order=args.q_order, plant=args.plant, margin=args.margin,
                           law=args.law, band=args.band, mu=args.mu, step=args.step)
    print(f"design: {args.law} law on {args.model} (nominal: {done.nominal_source})")
    for radius in done.radii:
        print("  " + radius.text())
    if args.law == "repetitive":
        settled = "settled" if done.details["feedforward_converged"] else "did not settle"
        print(f"  feedforward: {settled} in {done.details['feedforward_cycles']} periods on the "
              f"model")
    if not done.accepted:
        print(f"refused: {done.reason}; nothing written")
        return 1
    print(f"wrote {done.path}")
    return 0


def _check(args):
    import json

    from . import commands

    radii = commands.check(args.model, plants=args.plant or (), band=args.band,
                           margin=args.margin, q_order=args.q_order, mu=args.mu, step=args.step,
                           period=args.period)
    for radius in radii:
        print(radius.text())
    ok = all(r.verdict == "stable" for r in radii)
    print("every radius is below 1 by the margin" if ok else
          "not every radius is below 1 by the margin: do not run these designs as they are")
    print("(a radius on a model is not a proof on the machine: check on models fitted on other "
          "logs too, --plant)")
    if args.json:
        print(json.dumps({"margin": args.margin, "all_stable": ok,
                          "radii": [r.as_dict() for r in radii]}))
    return 0 if ok else 1


def _export(args):
    from . import commands

    paths = commands.export(args.ctrl, args.format, args.out)
    print(f"exported {args.ctrl} as {args.format}: " + ", ".join(str(p) for p in paths))
    return 0


def _learn(args):
    from . import commands

    done = commands.learn(args.model, args.log, args.reference, args.out, band=args.band,
                          bounds=args.bounds, mu=args.mu, step=args.step, margin=args.margin)
    print(f"trial {args.log}: {done.periods} periods, RMS error {done.trial_rms:.4g} (the RMS "
          f"of the error averaged over the periods after the first)")
    print("  " + done.radius.text())
    print(f"next input: the model predicts an RMS error of {done.predicted_rms:.4g}: wrote "
          f"{done.path}")
    return 0


def _study(args):
    from .study_runs import axis_options, run_study

    given = {option: getattr(args, _dest(option)) for option in axis_options()
             if getattr(args, _dest(option)) is not None}
    return run_study(args.kind, given, args.out, scheduler=args.scheduler, workers=args.workers,
                     quiet=args.quiet)


def _dest(option):
    return option.lstrip("-").replace("-", "_")


def _add_study(sub):
    from .engine import cores
    from .study_runs import KINDS, axis_options, format_values

    stu = sub.add_parser("study", help="run a study on the Dask engine into a folder that keeps "
                                       "every finished job (the same command resumes)")
    stu.add_argument("kind", choices=list(KINDS), help="; ".join(
        f"{k.name}: {k.summary} (data/{k.file})" for k in KINDS.values()))
    for option, kinds in axis_options().items():
        axes = [(name, a) for name in kinds for a in KINDS[name].axes if a.option == option]
        stu.add_argument(option, default=None, metavar="VALUES", help="; ".join(
            f"{name}: {a.help} (default {format_values(a.default)})" for name, a in axes))
    stu.add_argument("--out", required=True, help="folder of the run: study.json, one record "
                                                  "a finished job, study.csv")
    stu.add_argument("--scheduler", default=None,
                     help="address of a running Dask scheduler, tcp://HOST:PORT (default: "
                          "$EHLIB_SCHEDULER, else a local cluster)")
    stu.add_argument("--workers", type=int, default=None,
                     help=f"worker processes of the local cluster (default: the cores, {cores()})")
    stu.add_argument("--quiet", action="store_true", help="no progress bar")
    stu.set_defaults(func=_study)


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


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m ehlib", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    base = sub.add_parser("baseline", help="the time-invariant baseline of Section 3")
    base.add_argument("--out", required=True, help="folder for baseline.csv")
    base.add_argument("--seed", type=int, default=0, help="seed of the rig's noise and excitation")
    base.add_argument("--rig", default=DEFAULT_VARIANT, choices=list(rig_variants()),
                      help="the rig variant (default: %(default)s); see `rigs`")
    base.set_defaults(func=_baseline)
    rep = sub.add_parser("reproduce", help="baseline and successive iterations (Table 1, Fig. 4-9)")
    rep.add_argument("--out", required=True, help="folder for table1.csv and the figures")
    rep.add_argument("--seed", type=int, default=0, help="seed of the rig's noise and excitation")
    rep.add_argument("--iterations", type=int, default=2, help="number of iterations K")
    rep.add_argument("--design", default=DEFAULT, choices=list(DESIGNS),
                     help="the design of each iteration (default: %(default)s); see `designs`")
    rep.add_argument("--unguarded", action="store_true",
                     help="accept every result that ran, better or not (default: only results "
                          "that beat the nominal by more than the noise)")
    rep.add_argument("--rig", default=DEFAULT_VARIANT, choices=list(rig_variants()),
                     help="the rig variant (default: %(default)s); see `rigs`")
    rep.set_defaults(func=_reproduce)
    nom = sub.add_parser("nominal", help="the nominal input and output of a raw log (its "
                                         "periodic mean, with standard errors)")
    nom.add_argument("--csv", required=True, help="the raw log (header input,output[,sample])")
    nom.add_argument("--period", type=int, required=True, help="samples a period, N")
    nom.add_argument("--out", required=True, help="the nominal file to write (CSV)")
    nom.set_defaults(func=_nominal)
    fit = sub.add_parser("fit", help="fit a periodic ARX model (eq. 13) to a CSV log")
    fit.add_argument("--csv", required=True, help="the log: header input,output[,sample]; whole "
                                                   "periods, the first sample at point 0")
    fit.add_argument("--period", type=int, required=True, help="samples a period, N")
    fit.add_argument("--order", type=_integer_or_auto, required=True,
                     help="order n of A (and of B unless --nb), or auto")
    fit.add_argument("--delay", type=_integer_or_auto, required=True,
                     help="the delay d, samples, or auto")
    fit.add_argument("--nb", type=int, default=None, help="order m of B (default: --order)")
    fit.add_argument("--window", type=int, default=0,
                     help="fit each point on +-w neighbouring points too (default 0: eq. 13)")
    fit.add_argument("--nominal", default="mean",
                     help="subtracted before the fit: mean (the log's periodic mean, default), "
                          "none (a log of deviations) or a nominal file")
    fit.add_argument("--dt", type=float, default=None, help="sample time, s (kept in the model)")
    fit.add_argument("--units", type=_units, default=None,
                     help="IN,OUT: the input's and the output's units (kept in the model)")
    fit.add_argument("--max-order", type=int, default=6, help="largest order auto tries (6)")
    fit.add_argument("--max-delay", type=int, default=5, help="largest delay auto tries (5)")
    fit.add_argument("--lti", action="store_true", help="a time-invariant model (eq. 11) instead")
    fit.add_argument("--out", required=True, help="the model file to write (JSON)")
    fit.set_defaults(func=_fit)
    val = sub.add_parser("validate", help="one-step and free-run fit of a model on a second log")
    val.add_argument("model", help="a model file written by `fit`")
    val.add_argument("--csv", required=True, help="a log the model was not fitted on")
    val.add_argument("--nominal", default="model",
                     help="model (the model file's, default), mean, none or a nominal file")
    val.add_argument("--period", type=int, default=None, help="N, for a time-invariant model")
    val.add_argument("--json", action="store_true",
                     help="end with one JSON line of every figure")
    val.set_defaults(func=_validate)
    dsg = sub.add_parser("design", help="the repetitive controller of eq. (15) and its "
                                        "feedforward (or the learning law), checked and written")
    dsg.add_argument("model", help="the periodic model file")
    dsg.add_argument("--reference", required=True,
                     help="CSV with a column reference, one row a point, in the output's units")
    dsg.add_argument("--nominal", default="model",
                     help="model (the model file's, default), none or a nominal file")
    dsg.add_argument("--q-order", type=int, default=4, help="order of the Q filter (4, eq. 15)")
    dsg.add_argument("--plant", default=None, help="a model fitted on another log: checked on")
    dsg.add_argument("--margin", type=float, default=MARGIN,
                     help="every radius must be below 1 - margin (default %(default)s)")
    dsg.add_argument("--law", choices=("repetitive", "learning"), default="repetitive")
    dsg.add_argument("--band", type=int, default=None,
                     help="the learning's band: harmonics 0..H (--law learning)")
    dsg.add_argument("--mu", type=float, default=1e-2, help="the learning's penalty (0.01)")
    dsg.add_argument("--step", type=float, default=0.5, help="the learning's step (0.5)")
    dsg.add_argument("--out", required=True, help="the controller file to write (JSON)")
    dsg.set_defaults(func=_design)
    chk = sub.add_parser("check", help="the radii of the controllers designed on a model, by "
                                       "their names, with their verdicts")
    chk.add_argument("model", help="a model file written by `fit` or model.save")
    chk.add_argument("--plant", action="append", default=None,
                     help="a model fitted on another log, checked on too (repeatable)")
    chk.add_argument("--band", type=int, default=None,
                     help="the learning's band: harmonics 0..H (without one: undecided)")
    chk.add_argument("--margin", type=float, default=MARGIN,
                     help="stable below 1 - margin, unstable above 1 + margin, else undecided "
                          "(default %(default)s)")
    chk.add_argument("--q-order", type=int, default=4, help="order of the Q filter (4)")
    chk.add_argument("--mu", type=float, default=1e-2, help="the learning's penalty (0.01)")
    chk.add_argument("--step", type=float, default=0.5, help="the learning's step (0.5)")
    chk.add_argument("--period", type=int, default=None,
                     help="the period, for a time-invariant model")
    chk.add_argument("--json", action="store_true", help="end with one JSON line of the radii")
    chk.set_defaults(func=_check)
    exp = sub.add_parser("export", help="a controller as integer tables: C, JSON or CSV")
    exp.add_argument("ctrl", help="a controller file written by `design`")
    exp.add_argument("--format", choices=("c", "json", "csv"), required=True)
    exp.add_argument("--out", required=True, help="the folder to write into")
    exp.set_defaults(func=_export)
    lrn = sub.add_parser("learn", help="the next trial's input from a measured trial "
                                       "(norm-optimal learning)")
    lrn.add_argument("model", help="the periodic model file")
    lrn.add_argument("--log", required=True, help="the trial: a raw log, one input held")
    lrn.add_argument("--reference", required=True, help="the reference table")
    lrn.add_argument("--band", type=int, default=None, help="learn in harmonics 0..H only")
    lrn.add_argument("--bounds", type=_bounds, default=None, help="LO,HI: the input's limits")
    lrn.add_argument("--mu", type=float, default=1e-2, help="penalty (0.01)")
    lrn.add_argument("--step", type=float, default=0.5, help="step (0.5)")
    lrn.add_argument("--margin", type=float, default=MARGIN, help="the verdict's margin")
    lrn.add_argument("--out", required=True, help="the next input's table (point,input)")
    lrn.set_defaults(func=_learn)
    des = sub.add_parser("designs", help="list the designs and their settings")
    des.set_defaults(func=_designs)
    rigs = sub.add_parser("rigs", help="list the rig variants and their parameter overrides")
    rigs.set_defaults(func=_rigs)
    _add_study(sub)
    args = parser.parse_args(_joined_bounds(sys.argv[1:] if argv is None else list(argv)))
    if args.command not in MACHINE + ("study",):
        return args.func(args)
    import warnings

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            status = args.func(args)
        except (ValueError, OSError) as exc:
            status = 2
            error = exc
        else:
            error = None
    for w in caught:
        print(f"warning: {w.message}", file=sys.stderr)
    if error is not None:
        print(f"error: {error}", file=sys.stderr)
    return status


def run(line):
    """Run one command line ``python -m ehlib ...`` in this process, as a shell would: its output
    printed, its exit status returned (a notebook walks the command line with it).

    Parameters
    ----------
    line : str
        The command line, starting ``python -m ehlib`` (quoted as a POSIX shell quotes).

    Returns
    -------
    int
        The exit status (0: done, 1: refused, 2: an error, with its message).

    Raises
    ------
    ValueError
        ``line`` not a ``python -m ehlib`` command line.
    """
    import shlex

    words = shlex.split(line) if isinstance(line, str) else []
    if words[:3] != ["python", "-m", "ehlib"]:
        raise ValueError(f"line: expected 'python -m ehlib ...', got {line!r}")
    try:
        status = main(words[3:])
    except SystemExit as exc:                     # argparse's usage errors: status 2
        status = int(exc.code or 0)
    if status:
        print(f"(exit status {status})")
    return status


#: The commands for your own machine: their errors are messages (exit status 2), never tracebacks.
MACHINE = ("nominal", "fit", "validate", "design", "check", "export", "learn")


def _integer_or_auto(text):
    if text == "auto":
        return text
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer >= 0 or auto, got {text!r}") \
            from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected an integer >= 0 or auto, got {text!r}")
    return value


def _units(text):
    parts = [p.strip() for p in text.split(",")]
    if len(parts) != 2 or not all(parts):
        raise argparse.ArgumentTypeError(f"expected IN,OUT (e.g. V,m), got {text!r}")
    return tuple(parts)


def _joined_bounds(argv):
    """``--bounds LO,HI`` as ``--bounds=LO,HI``: argparse takes a value that starts with "-"
    and is not a plain number ("-1,2") for an option, so negative bounds would need the "="."""
    out, k = [], 0
    while k < len(argv):
        if argv[k] == "--bounds" and k + 1 < len(argv) and argv[k + 1].startswith("-") \
                and "," in argv[k + 1]:
            out.append(f"--bounds={argv[k + 1]}")
            k += 2
            continue
        out.append(argv[k])
        k += 1
    return out


def _bounds(text):
    try:
        low, high = (float(p) for p in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected LO,HI (two numbers), got {text!r}") from None
    if not low < high:
        raise argparse.ArgumentTypeError(f"expected LO < HI, got {text!r}")
    return low, high


if __name__ == "__main__":
    sys.exit(main())
