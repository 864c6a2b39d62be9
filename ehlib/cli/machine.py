"""Your own machine's job, one command a step (each also a function of
:mod:`ehlib.cli.commands`; each error a message naming the file, the line or the field, with exit
status 2, never a traceback):

* ``nominal --csv LOG --period N --out NOMINAL.csv``: the nominal input and output of a raw log
  (its periodic mean, with standard errors; :mod:`ehlib.core.nominal`);
* ``fit --csv LOG --period N --order n|auto --delay d|auto [--nb m|auto] [--window w] [--nominal
  NOMINAL.csv|mean|none] [--dt S] [--units IN,OUT] --out MODEL``: the periodic ARX model of
  eq. (13) about the nominal, ``auto`` choosing the structure by cross-validation over the log's
  periods (:mod:`ehlib.core.structure_by_prediction`; the candidates' table printed);
* ``validate MODEL --csv LOG2 [--json]``: one-step and free-run fit on a second log
  (:mod:`ehlib.core.validation`);
* ``design MODEL --reference REF.csv [--plant MODEL2] [--q-order q] [--margin m] [--law
  repetitive|learning] [--band H] --out CTRL``: the controller of eq. (15) and its feedforward (or
  the learning in a band), refused with exit status 1 unless every radius on the model and on
  ``--plant`` is below 1 by the margin (:mod:`ehlib.core.stability`);
* ``check MODEL [--plant MODEL2] [--band H] [--margin m] [--json]``: every radius by its name,
  ``undecided`` within the margin of 1; exit status 1 unless every one is stable;
* ``export CTRL --format c|json|csv --out DIR``: integer fixed-point tables, or C99
  (:mod:`ehlib.deploy.export`);
* ``learn MODEL --log TRIAL.csv --reference REF.csv [--band H] [--bounds LO,HI] --out NEXT.csv``:
  the next trial's input by the norm-optimal update.
"""
from __future__ import annotations

import argparse
import json
import pathlib

from ..core.stability import MARGIN
from ..files.family_files import is_family, load_family
from . import COMMANDS, commands
from .arguments import (bounds, integer_or_auto, joined_bounds, member, reported,
                        speed_bands, units)


def parser(name):
    """The argument parser of the machine command ``name``."""
    p = argparse.ArgumentParser(prog=f"python -m ehlib {name}", description=COMMANDS[name][1])
    _arguments(name, p)
    return p


def run(name, argv):
    """Parse ``argv`` for the command ``name`` and run it: its errors are messages (exit status
    2), its warnings printed; returns the exit status."""
    args = parser(name).parse_args(joined_bounds(list(argv)))
    return reported(RUNS[name], args)


def _arguments(name, p):
    if name == "nominal":
        p.add_argument("--csv", required=True, help="the raw log (header input,output[,sample])")
        p.add_argument("--period", type=int, required=True, help="samples a period, N")
        p.add_argument("--out", required=True, help="the nominal file to write (CSV)")
    elif name == "fit":
        p.add_argument("--csv", required=True, help="the log: header input,output[,sample]; whole "
                                                     "periods, the first sample at point 0")
        p.add_argument("--period", type=int, required=True, help="samples a period, N")
        p.add_argument("--order", type=integer_or_auto, required=True,
                       help="order n of A, or auto")
        p.add_argument("--delay", type=integer_or_auto, required=True,
                       help="the delay d, samples, or auto")
        p.add_argument("--nb", type=integer_or_auto, default=None,
                       help="degree m of B (default: n), or auto: chosen with n and d among 0 .. n")
        p.add_argument("--window", type=int, default=0,
                       help="fit each point on +-w neighbouring points too (default 0: eq. 13)")
        p.add_argument("--nominal", default="mean",
                       help="subtracted before the fit: mean (the log's periodic mean, default), "
                            "none (a log of deviations) or a nominal file")
        p.add_argument("--dt", type=float, default=None, help="sample time, s (kept in the model)")
        p.add_argument("--units", type=units, default=None,
                       help="IN,OUT: the input's and the output's units (kept in the model)")
        p.add_argument("--max-order", type=int, default=6, help="largest order auto tries (6)")
        p.add_argument("--max-delay", type=int, default=5, help="largest delay auto tries (5)")
        p.add_argument("--lti", action="store_true", help="a time-invariant model (eq. 11) instead")
        p.add_argument("--method", choices=("ls", "iv"), default="ls",
                       help="least squares (ls, eq. 13, default) or instrumental variables (iv: "
                            "not biased by sensor noise)")
        p.add_argument("--bounds", type=bounds, default=None,
                       help="LO,HI: the machine's input limits (a log whose commands reach them "
                            "is warned about)")
        p.add_argument("--speed-bands", type=speed_bands, default=None,
                       help="LO:HI,LO:HI,...: a time-sampled log with angle and speed columns "
                            "gives one model a band of speeds (rev/s), OUT_<speed>rps.json")
        p.add_argument("--input", choices=("commanded", "applied"), default="commanded",
                       help="what the log's input holds: the command asked for (default) or "
                            "the input the machine applied, after its limits")
        p.add_argument("--allow-outliers", action="store_true",
                       help="read a log with an isolated output sample far off its nominal "
                            "(warned, with its line) instead of refusing it")
        p.add_argument("--out", required=True, help="the model file to write (JSON)")
    elif name == "validate":
        p.add_argument("model", help="a model file written by `fit`")
        p.add_argument("--csv", required=True, help="a log the model was not fitted on")
        p.add_argument("--nominal", default="model",
                       help="model (the model file's, default), mean, none or a nominal file")
        p.add_argument("--period", type=int, default=None, help="N, for a time-invariant model")
        p.add_argument("--json", action="store_true",
                       help="end with one JSON line of the overall figures (and each per-point "
                            "figure's lowest and highest)")
        p.add_argument("--per-point", default=None,
                       help="write every point's figures to this CSV file")
    elif name == "design":
        p.add_argument("model", help="the periodic model file")
        p.add_argument("--reference", required=True,
                       help="CSV with a column reference, one row a point, in the output's units")
        p.add_argument("--nominal", default="model",
                       help="model (the model file's, default), none or a nominal file")
        p.add_argument("--q-order", type=int, default=4, help="order of the Q filter (4, eq. 15)")
        p.add_argument("--plant", default=None, help="a model fitted on another log: checked on")
        p.add_argument("--margin", type=float, default=MARGIN,
                       help="every radius must be below 1 - margin (default %(default)s)")
        p.add_argument("--law", choices=("repetitive", "learning"), default="repetitive")
        p.add_argument("--band", type=int, default=None,
                       help="the learning's band: harmonics 0..H (--law learning)")
        p.add_argument("--mu", type=float, default=1e-2, help="the learning's penalty (0.01)")
        p.add_argument("--step", type=float, default=0.5, help="the learning's step (0.5)")
        p.add_argument("--gain", type=float, default=None,
                       help="the repetitive update gain in (0, 2) (default 1, eq. 15; 0.5 in "
                            "plug-in mode): lower feeds back less noise and widens the range "
                            "of plant change")
        p.add_argument("--bounds", type=bounds, default=None,
                       help="LO,HI: the command's limits (the feedforward learnt within them, "
                            "the runtime clamps to them)")
        p.add_argument("--require", default=None,
                       help="gain=LO:HI,timescale=LO:HI: refuse a design whose range of plant "
                            "change is smaller")
        p.add_argument("--watchdog", type=float, default=None,
                       help="the runtime falls back to the nominal input (plug-in: a zero "
                            "correction) when two periods in a row measure an RMS error above "
                            "K sqrt(e^2 + s^2), e the nominal input's RMS error and s the "
                            "sensor's noise (default 1.5; plug-in 1.2: worse than the machine's "
                            "own controller; 0: none)")
        p.add_argument("--mode", choices=("plug-in", "table"), default=None,
                       help="plug-in: a correction added to the machine's own controller's "
                            "command (the default for a model fitted on a plug-in log, whose "
                            "input is its correction column); table: the machine's whole input")
        p.add_argument("--ramp", type=int, default=None,
                       help="periods over which the feedforward ramps in after init (plug-in "
                            "2, table 0)")
        p.add_argument("--noise", type=float, default=None,
                       help="s, the sensor's RMS noise in the output's units (default: fit's "
                            "estimate from the model's one-step error, kept in the model file; "
                            "else the nominal's spread from period to period; else 0, with a "
                            "warning)")
        p.add_argument("--out", required=True, help="the controller file to write (JSON)")
    elif name == "check":
        p.add_argument("model", help="a model file written by `fit` or model.save")
        p.add_argument("--plant", action="append", default=None,
                       help="a model fitted on another log, checked on too (repeatable)")
        p.add_argument("--band", type=int, default=None,
                       help="the learning's band: harmonics 0..H (without one: undecided)")
        p.add_argument("--margin", type=float, default=MARGIN,
                       help="stable below 1 - margin, unstable above 1 + margin, else undecided "
                            "(default %(default)s)")
        p.add_argument("--q-order", type=int, default=4, help="order of the Q filter (4)")
        p.add_argument("--mu", type=float, default=1e-2, help="the learning's penalty (0.01)")
        p.add_argument("--step", type=float, default=0.5, help="the learning's step (0.5)")
        p.add_argument("--period", type=int, default=None,
                       help="the period, for a time-invariant model")
        p.add_argument("--json", action="store_true", help="end with one JSON line of the radii")
        p.add_argument("--gain", type=float, default=1.0,
                       help="the repetitive update gain (1) of the range of plant change")
        p.add_argument("--no-range", action="store_true",
                       help="leave out the range of plant change (it takes a few seconds)")
    elif name == "family":
        p.add_argument("--member", action="append", required=True, type=member,
                       help="SPEED=CTRL.json: a controller designed at SPEED revolutions a "
                            "second (two or more)")
        p.add_argument("--schedule", choices=("interpolate", "nearest"), default=None,
                       help="between members: interpolate their tables (the default for "
                            "members of one structure) or take the nearer member's (the default, "
                            "and the only one, for members of unequal order or delay)")
        p.add_argument("--margin", type=float, default=MARGIN, help="the verdicts' margin")
        p.add_argument("--out", required=True, help="the family file to write (JSON)")
    elif name == "export":
        p.add_argument("ctrl", help="a controller file written by `design`")
        p.add_argument("--format", choices=("c", "json", "csv"), required=True)
        p.add_argument("--out", required=True, help="the folder to write into")
    elif name == "learn":
        p.add_argument("model", help="the periodic model file")
        p.add_argument("--log", default=None, help="the trial: a raw log, one input held")
        p.add_argument("--reference", default=None, help="the reference table")
        p.add_argument("--band", type=int, default=None, help="learn in harmonics 0..H only")
        p.add_argument("--bounds", type=bounds, default=None, help="LO,HI: the input's limits")
        p.add_argument("--mu", type=float, default=1e-2, help="penalty (0.01)")
        p.add_argument("--step", type=float, default=0.5, help="step (0.5)")
        p.add_argument("--margin", type=float, default=MARGIN, help="the verdict's margin")
        p.add_argument("--previous", default=None,
                       help="the table the learn before wrote (the input this trial ran, with "
                            "its predicted error): stop when the trial's error exceeds it")
        p.add_argument("--state", default=None,
                       help="the good trials' state file (default learn_state.json beside "
                            "--out): their noise is the guard's")
        p.add_argument("--revert", action="store_true",
                       help="write the last good trial's input to --out (no --log needed)")
        p.add_argument("--out", required=True,
                       help="the next input's table (point,input,predicted_error,trial_error)")


def _fit(args):
    settings = dict(nb=args.nb, window=args.window, nominal=args.nominal, units=args.units,
                    lti=args.lti, max_order=args.max_order, max_delay=args.max_delay,
                    method=args.method, bounds=args.bounds, allow_outliers=args.allow_outliers,
                    input_kind=args.input)
    if args.speed_bands is not None:
        fitted = commands.fit_bands(args.csv, args.period, args.speed_bands, args.out,
                                    order=args.order, delay=args.delay, dt=args.dt, **settings)
        for v, done in fitted:
            print(f"speed band at {v:.4g} rev/s (its revolutions' mean): {done.samples // args.period}"
                  f" revolutions written to {pathlib.Path(done.path).with_suffix('.csv').name}, "
                  f"dt 1 / ({v:.4g} x {args.period})")
            _fitted(args, done, pathlib.Path(done.path).with_suffix(".csv"))
        return 0
    done = commands.fit(args.csv, args.period, args.order, args.delay, args.out, dt=args.dt,
                        **settings)
    _fitted(args, done, args.csv)
    return 0


def _fitted(args, done, csv):
    model, N = done.model, args.period
    print(f"log: {csv}, {done.samples} samples, {done.samples // N} periods of {N}")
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


def _percent(value):
    """A fit % as the candidates' table prints it: a diverged free run as "diverged", too few
    periods for the candidate's parameters (or no spread) as "-"."""
    if value != value:
        return "-"
    return "diverged" if value == -float("inf") else f"{value:.2f}"


def _unit(model, index):
    return f" {model.units[index]}" if getattr(model, "units", None) else ""



def _nominal(args):
    n = commands.nominal(args.csv, args.period, args.out)
    print(f"nominal of {args.csv}: {n.period} points, the periodic mean over {n.periods} periods; "
          f"largest standard error: input {n.input_se.max():.3g}, output {n.output_se.max():.3g}"
          f": wrote {args.out}")
    return 0


def _validate(args):
    result, source = commands.validate(args.model, args.csv, nominal=args.nominal,
                                       period=args.period)
    unit = _unit(commands.load_model(args.model), 1)
    points = result.per_point["free_run_fit_pct"]
    print(f"model {args.model} on {args.csv} ({result.samples} samples scored; nominal "
          f"subtracted: {source})")
    print(f"one-step prediction: RMS error {result.one_step_rms:.4g}{unit}, fit "
          f"{result.one_step_fit_pct:.1f}%")
    print(f"free run:            RMS error {result.free_run_rms:.4g}{unit}, fit "
          f"{result.free_run_fit_pct:.1f}%")
    print(f"free-run fit by point: from {points.min():.1f}% (point {int(points.idxmin())}) to "
          f"{points.max():.1f}% (point {int(points.idxmax())})")
    if args.per_point:
        result.per_point.to_csv(args.per_point)
        print(f"per-point figures: wrote {args.per_point}")
    if args.json:
        print(json.dumps(result.as_dict(per_point=False)))
    return 0


def _design(args):
    done = commands.design(args.model, args.reference, args.out, nominal=args.nominal,
                           q_order=args.q_order, plant=args.plant, margin=args.margin,
                           law=args.law, band=args.band, mu=args.mu, step=args.step,
                           gain="default" if args.gain is None else args.gain,
                           bounds=args.bounds, require=args.require,
                           watchdog="default" if args.watchdog is None else args.watchdog,
                           noise=args.noise, mode=args.mode,
                           ramp="default" if args.ramp is None else args.ramp)
    print(f"design: {args.law} law on {args.model} (nominal: {done.nominal_source})")
    mode = done.details["mode"]
    print("  mode: " + ("plug-in: the command is a correction added to the machine's own "
                        "controller's command; the fallback is a zero correction (its "
                        "controller alone)" if mode == "plug-in" else
                        "table: the command is the machine's whole input; the fallback is the "
                        "nominal input, open loop")
          + (f"; the model's input is the log's {done.details['input']}"))
    if mode == "table" and done.details["input"] == "correction":
        print("  warning: the model was fitted on a plug-in log (its input the correction): "
              "as a table its command replaces the machine's own controller, which the model "
              "includes; --mode plug-in adds it to that controller's command instead")
    for radius in done.radii:
        print("  " + radius.text())
    if "robustness" in done.details:
        print(f"  range of plant change: {done.details['robustness'].text()} (on the model)")
    if args.law == "repetitive":
        settled = "settled" if done.details["feedforward_converged"] else "did not settle"
        print(f"  feedforward: {settled} in {done.details['feedforward_cycles']} periods on the "
              f"model")
        print(f"  update gain {done.details['gain']:g}: the loop feeds back "
              f"{done.details['noise_fed_back']:.2f} times the sensor's noise into the output "
              f"(on the model)")
    c, unit = done.ctrl, _unit(done.ctrl, 1)
    fallback = ("a zero correction (the machine's own controller)" if mode == "plug-in"
                else "the nominal input")
    print("  watchdog: " + ("none" if c.threshold is None else
                             f"falls back to {fallback} when two periods in a row measure "
                             f"an RMS error above {c.watchdog_k:g} x sqrt(e^2 + s^2) = "
                             f"{c.threshold:.4g}{unit}, with e = {c.nominal_rms:.4g}{unit} the "
                             f"nominal input's error and s = {c.noise_rms:.4g}{unit} the sensor's "
                             f"noise ({done.details['noise_source']}); {c.sensor_faults} "
                             f"measurements not finite in one period trip it, fewer are held "
                             f"over"))
    if not done.accepted:
        print(f"refused: {done.reason}; nothing written")
        return 1
    print(f"wrote {done.path}")
    return 0


def _check(args):
    if is_family(args.model):
        return _check_family(args)
    radii = commands.check(args.model, plants=args.plant or (), band=args.band,
                           margin=args.margin, q_order=args.q_order, mu=args.mu, step=args.step,
                           period=args.period)
    for radius in radii:
        print(radius.text())
    deciding = commands.decisive(radii)
    ok = all(r.verdict == "stable" for r in deciding)
    found = None
    if not args.no_range:
        found = commands.plant_range(args.model, q_order=args.q_order, gain=args.gain,
                                     margin=args.margin, period=args.period)
        print(f"range of plant change (repetitive controller, update gain {args.gain:g}): "
              f"{found.text()}")
    if len(deciding) < len(radii):
        print("(the learning's radius without a band decides nothing and is left out of the "
              "verdict: --band H checks it)")
    print("every radius is below 1 by the margin" if ok else
          "not every radius is below 1 by the margin: do not run these designs as they are")
    model = commands.load_model(args.model)
    repetitive_refused = any(r.verdict != "stable" and "repetitive" in r.name for r in deciding)
    if repetitive_refused and isinstance(model, commands.PeriodicARXModel):
        controller = commands.repetitive.RepetitiveController(model, q_order=args.q_order,
                                                              gain=args.gain)
        print("why: " + commands.why_refused(controller, model, gain=args.gain,
                                             q_order=args.q_order))
    print("(a radius on a model is not a proof on the machine: check on models fitted on other "
          "logs too, --plant)")
    if args.json:
        print(json.dumps({"margin": args.margin, "all_stable": ok,
                          "radii": [r.as_dict() for r in radii],
                          "range": None if found is None else found.as_dict()}))
    return 0 if ok else 1


def _check_family(args):
    fam = load_family(args.model)
    print(f"family {args.model}: {len(fam.speeds)} members at "
          f"{', '.join(f'{v:g}' for v in fam.speeds)} revolutions a second ({fam.schedule})")
    ok = True
    for v, m in zip(fam.speeds, fam.members):
        for r in m.radii:
            ok &= r.get("verdict") == "stable"
            radius = r.get("radius")
            shown = f"{radius:.4f}" if isinstance(radius, (int, float)) else f"{radius}"
            print(f"  at {v:g} rev/s: {r.get('name')} on {r.get('on')}: {shown}: "
                  f"{r.get('verdict')}")
    rows = fam.checks.get("rows", [])
    stable = [r["speed"] for r in rows if r["stable"]]
    if rows:
        print(f"scheduled loop: stable at {len(stable)} of {len(rows)} speeds checked"
              + (f", across {min(stable):g} .. {max(stable):g} rev/s" if stable else "")
              + f" (largest radius {max(r['radius'] for r in rows):.4f}; "
              + fam.checks.get("checked", "") + ")")
        ok &= len(stable) == len(rows)
    else:
        print(f"scheduled loop: {fam.checks.get('checked', 'not checked')}")
    rest = ("keeps the nearer end member running" if fam.outside == "nearest" else
            "falls back to a zero correction (the machine's own controller)"
            if fam.members[0].mode == "plug-in" else "falls back to the nominal input")
    print(f"outside {fam.speeds[0]:g} .. {fam.speeds[-1]:g} rev/s the runtime {rest} (status "
          f"EHLIB_STATUS_SPEED_OUT_OF_RANGE)")
    return 0 if ok else 1


def _family(args):
    done = commands.family(args.member, args.out, schedule=args.schedule, margin=args.margin)
    fam = done.family
    print(f"family of {len(fam.speeds)} controllers at {', '.join(f'{v:g}' for v in fam.speeds)}"
          f" revolutions a second ({fam.schedule})")
    if fam.schedule == "nearest" and args.schedule is None:
        print("  (members of unequal structure (preview L or weights): each runs its own "
              "tables, the nearer member's at each speed; tables are interpolated only "
              "between members of one structure)")
    for r in done.rows:
        on = "; ".join(f"{radius:.4f} on {name}" for name, radius in r.get("on", {}).items())
        print(f"  at {r['speed']:.4g} rev/s: lifted radius of the scheduled loop "
              f"{r['radius']:.4f}: {'stable' if r['stable'] else 'not stable'} ({on})")
    if not done.rows:
        print(f"  {fam.checks['checked']}")
    if not done.accepted:
        print("refused: the scheduled loop is not stable at every speed checked; nothing "
              "written")
        return 1
    print(f"wrote {done.path}")
    return 0


def _export(args):
    paths = commands.export(args.ctrl, args.format, args.out)
    print(f"exported {args.ctrl} as {args.format}: " + ", ".join(str(p) for p in paths))
    return 0


def _learn(args):
    if args.revert:
        model = commands.load_model(args.model)
        last = commands.revert(args.out, model.period, state=args.state)
        print(f"reverted: the input of the last good trial ({last['log']}, RMS error "
              f"{last['trial_rms']:.4g}): wrote {args.out}")
        return 0
    if args.log is None or args.reference is None:
        raise ValueError("log: learn needs the trial (--log) and the reference (--reference), "
                         "unless --revert")
    done = commands.learn(args.model, args.log, args.reference, args.out, band=args.band,
                          bounds=args.bounds, mu=args.mu, step=args.step, margin=args.margin,
                          previous=args.previous, state=args.state)
    source = (f"the median of the {done.good_trials} good trials' in {done.state.name}; this "
              f"trial's own {done.own_noise:.3g}" if done.good_trials else
              "from its own periods' spread: no good trial kept yet")
    print(f"trial {args.log}: {done.periods} periods, RMS error {done.trial_rms:.4g} (the RMS "
          f"of the error averaged over the periods after the first; its noise {done.noise:.3g}, "
          f"{source})")
    if done.previous_predicted is not None:
        print(f"  {args.previous} predicted {done.previous_predicted:.4g} for it; the trial "
              f"before measured {done.previous_trial:.4g}")
    print("  " + done.radius.text())
    if not done.accepted:
        print(f"refused: {done.reason}; nothing written")
        return 1
    print(f"next input: the model predicts an RMS error of {done.predicted_rms:.4g}: wrote "
          f"{done.path}")
    return 0


RUNS = {"nominal": _nominal, "fit": _fit, "validate": _validate, "design": _design,
        "check": _check, "family": _family, "export": _export, "learn": _learn}
