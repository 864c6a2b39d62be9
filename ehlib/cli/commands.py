"""The command line's jobs for your own machine, each as a function (``python -m ehlib CMD`` runs
the function of the same name and prints its result):

* :func:`nominal`: the nominal trajectories of a raw log (:mod:`ehlib.core.nominal`);
* :func:`fit`: the periodic ARX model of eq. (13) about the nominal, its order and delay given or
  chosen by cross-validation (:mod:`ehlib.core.structure_by_prediction`), with its sample time and units;
* :func:`validate`: its one-step and free-run fit on a second log (:mod:`ehlib.core.validation`);
* :func:`design`: the repetitive controller of eq. (15) with its feedforward, or the norm-optimal
  learning in a band, checked on the model and on a second model (:mod:`ehlib.core.stability`);
  refused unless every radius is below 1 by the margin;
* :func:`check`: those radii, by their names, with ``undecided`` within the margin of 1;
* :func:`export`: the controller as integer tables, JSON, CSV or C (:mod:`ehlib.deploy.export`);
* :func:`learn`: the norm-optimal update from a measured trial, for learning between trials.

A nominal is named the same way everywhere: ``"mean"`` (the periodic mean of the log at hand),
``"none"`` (the log is deviations already), ``"model"`` (the nominal kept in the model file by
:func:`fit`; none if it kept none) or the path of a nominal file.
"""
from __future__ import annotations

import dataclasses
import json
import pathlib
import warnings
from dataclasses import dataclass, field

import numpy as np

from ..core import ident, learning, lifted, repetitive, stability, validation
from ..core import robustness as robust
from ..core.checks import integer, number
from ..core.fixed_point import quantised
from ..core.ident import PeriodicARXModel
from ..core.learning import harmonic_basis
from ..core.nominal import Nominal, noise_rms as nominal_noise_rms, periodic_mean
from ..core.stability import MARGIN, check_model
from ..core.instrumental import fit_periodic_iv
from ..core.structure_by_prediction import METHODS, SEARCH, choose_by_prediction
from ..deploy import export as exporting
from ..files import logs, model_files
from ..files.controller_files import (MODES, RAMP_PERIODS, WATCHDOG_K, WATCHDOG_K_PLUG_IN,
                                     StoredController,
                                     load_controller_file, save_controller,
                                     sensor_faults_default)
from ..files.family_files import ControllerFamily, save_family
from ..files.csv_tables import LogError
from ..files.model_files import load_model, save_model
from ..files.nominal_files import read_nominal, write_nominal

#: The repetitive update gain ``design`` takes by default in plug-in mode (1, eq. 15, in table
#: mode), a modification of ours: on the follower of the tests and chapter 11
#: (:mod:`ehlib.report.follower`) gain 1 is stable for a plant at most 1.20 times as slow, 0.5
#: for one up to 1.38 times (the 7 rev/s member), and the issue's machine must survive a plant
#: 25% slower.
PLUG_IN_GAIN = 0.5
#: Trials of the learning law simulated on the model for the first input of ``design --law
#: learning``.
FIRST_TRIALS = 20
#: The largest spread of a trial's input between periods, relative to its largest value, that
#: :func:`learn` accepts as one input held for the trial.
HELD = 1e-6


def _periodic_mean(u, y, period, log):
    """:func:`ehlib.core.nominal.periodic_mean` of a log, its errors naming the file ``log``."""
    try:
        with np.errstate(over="raise", invalid="raise"):
            return periodic_mean(u, y, period)
    except FloatingPointError:
        raise ValueError(f"{log}: values too large to average (their squares overflow): a "
                         f"log in other units?") from None
    except ValueError as exc:
        raise ValueError(f"{log}: {exc}") from None


def _nominal(spec, period, u=None, y=None, model_path=None, log=None):
    """``(Nominal, what it is)`` for a nominal named as the module docstring says."""
    if spec == "none":
        return Nominal.zero(period), "none (the log is deviations)"
    if spec == "mean":
        if u is None:
            raise ValueError("nominal: 'mean' needs a log to take the periodic mean of")
        n = _periodic_mean(u, y, period, log)
        return n, f"the periodic mean of the log over its {n.periods} periods"
    if spec == "model":
        if model_path is None:
            raise ValueError("nominal: 'model' names the nominal a model file keeps, and there "
                             "is no model file here: use mean, none or a nominal file")
        kept = model_files.load_nominal(model_path)
        if kept is None:
            return Nominal.zero(period), "none (the model file keeps none)"
        return kept, f"the model file's ({pathlib.Path(model_path).name})"
    path = pathlib.Path(spec)
    return read_nominal(path, period), f"{path.name}"


def _period_of(model, period, model_path):
    """The period of ``model``: its own for a periodic model (a ``period`` given that differs
    is an error, not ignored), ``period`` for a time-invariant one."""
    if not isinstance(model, PeriodicARXModel):
        return integer("period", period, low=1)
    if period is not None and integer("period", period, low=1) != model.period:
        raise ValueError(f"period: {period} given, but {model_path} is a periodic model of "
                         f"{model.period} points; leave --period out")
    return model.period


def nominal(csv, period, out):
    """The nominal of a raw log (its periodic mean with standard errors), written to ``out``.

    Parameters
    ----------
    csv : str or pathlib.Path
        The raw log (:func:`ehlib.files.logs.read_log`).
    period : int
        The period N, in samples.
    out : str or pathlib.Path
        The nominal file to write (:func:`ehlib.files.nominal_files.write_nominal`).

    Returns
    -------
    ehlib.core.nominal.Nominal
        The nominal.

    Raises
    ------
    ValueError
        A bad log (naming the file and line) or a log of fewer than two periods.
    """
    u, y = logs.read_log(csv, period, excited=False)
    n = _periodic_mean(u, y, period, csv)
    write_nominal(n, out)
    return n


def fit_bands(csv, period, bands, out, **settings):
    """One model a speed band of a time-sampled log with a speed column (``fit --speed-bands``):
    each band's revolutions (:func:`ehlib.files.logs.split_by_speed`) written as a log of its
    own beside ``out`` (``<stem>_<speed>rps.csv``, one sample a point) and fitted by :func:`fit`
    with its sample time ``1 / (speed N)`` at the band's mean speed, into
    ``<stem>_<speed>rps.json``. Returns ``[(speed, Fitted)]`` for the bands with at least two
    revolutions; the others are named in a :class:`FitWarning`.

    Raises
    ------
    ValueError
        A bad log or band, no band with two revolutions, ``dt`` given (it is the band's).
    """
    period = integer("period", period, low=1)
    if settings.pop("dt", None) is not None:
        raise ValueError("dt: each band's sample time is 1 / (its mean speed x N): leave --dt "
                         "out with --speed-bands")
    parts = logs.split_by_speed(csv, period, bands)
    out = pathlib.Path(out)
    plug_in = logs.is_plug_in_log(csv)
    done = []
    for (lo, hi), part in zip(bands, parts):
        if part is None:
            warnings.warn(f"{csv}: fewer than two revolutions at {lo:g}..{hi:g} rev/s: no model "
                          f"for that band", FitWarning, stacklevel=2)
            continue
        u, y, v = part
        name = f"{out.stem}_{v:.4g}rps"
        log = out.with_name(name + ".csv")
        rows = ["sample," + ("correction" if plug_in else "input") + ",output"]
        rows += [f"{k % period},{a!r},{b!r}" for k, (a, b) in enumerate(zip(u.tolist(),
                                                                            y.tolist()))]
        log.parent.mkdir(parents=True, exist_ok=True)
        log.write_text("\n".join(rows) + "\n")
        done.append((v, fit(log, period, out=out.with_name(name + ".json"),
                            dt=1.0 / (v * period), **settings)))
    if not done:
        raise ValueError(f"bands: no band of {csv} holds two revolutions")
    return done


@dataclass
class Fitted:
    """What :func:`fit` made: the ``model``, the file ``path``, the ``nominal`` subtracted and
    ``nominal_source`` (what it is), the log's ``samples``, and ``choice``
    (:class:`ehlib.core.structure_by_prediction.StructureChoice`) when the order or the delay was chosen."""

    model: object
    path: pathlib.Path
    nominal: object
    nominal_source: str
    samples: int
    choice: object = None


#: A structure chosen by ``fit --order auto`` (or ``--delay auto``) at the largest candidate
#: widens the search by this many, at most :data:`WIDEN_TIMES` times.
WIDEN_BY = 2
WIDEN_TIMES = 2
#: A held-out free-run fit (%) below which ``fit`` warns, and ``design`` repeats it.
HELD_OUT_FIT = 50.0


class FitWarning(UserWarning):
    """A log that cannot give a good model as fitted: a low held-out fit, a structure at the edge
    of the widest search."""


def fit(csv, period, order, delay, out, nb=None, window=0, nominal="mean", dt=None, units=None,
        lti=False, max_order=6, max_delay=5, method="ls", bounds=None, allow_outliers=False,
        input_kind="commanded"):
    """Fit eq. (13) to a log about its nominal and save the model (``python -m ehlib fit``).

    Parameters
    ----------
    csv : str or pathlib.Path
        The log.
    period : int
        The period N, in samples.
    order, delay : int or "auto"
        Order n of A and the delay d; ``"auto"``: chosen by the rule
        of :mod:`ehlib.core.structure_by_prediction` among orders 1 .. ``max_order`` and delays 1 .. ``max_delay``
        (from 1: the controller measures a sample's output before it applies that sample's
        command).
    out : str or pathlib.Path
        The model file to write.
    nb : int or "auto", optional
        The degree m of B (default n); ``"auto"``: chosen with n and d by the same rule among
        0 .. n. The rule judges prediction, not the design: on the follower of
        :mod:`ehlib.report.follower` it chooses m = 2 .. 4, whose designs are refused or
        leave about half the machine's own error, where m = 1 leaves about a fifth (README, "The
        degree of B").
    window : int, optional
        Window of eq. (13) (0).
    nominal : str, optional
        ``"mean"`` (default), ``"none"`` or a nominal file (module docstring); kept in the
        model file.
    dt : float, optional
        Sample time, s, kept in the model (``to_control()`` uses it).
    units : tuple of str, optional
        ``(input unit, output unit)``, kept in the model.
    lti : bool, optional
        The time-invariant model of eq. (11) instead (order and delay given).
    max_order, max_delay : int, optional
        The largest candidates of ``"auto"`` (6 and 5).
    method : {"ls", "iv"}, optional
        Least squares of eq. (13) (default) or instrumental variables, which sensor noise does
        not bias (:mod:`ehlib.core.instrumental`), for the fit and for ``"auto"``'s candidates.
    bounds : tuple of float, optional
        ``(lower, upper)``: the machine's input limits; a log whose commands reach or pass them
        is warned about (:func:`ehlib.files.logs.saturation`), as is one whose commands sit at
        their extremes without them.
    allow_outliers : bool, optional
        Read a log with an isolated output sample far off its nominal, with a warning naming
        its line (default False: refused).
    input_kind : {"commanded", "applied"}, optional
        What the log's input holds: the command the controller asked for (default: where it
        sits at a limit the machine applied less, and the model is biased there) or the input
        the machine applied (after its limits: the model is fitted on what the plant got).

    Warns
    -----
    ehlib.core.validation.FeedbackWarning
        The input responds to the output (:func:`ehlib.core.validation.feedback_share`): a log
        taken in closed loop, where least squares is biased (a plug-in log, whose input is the
        correction, is not).
    FitWarning
        A held-out fit below :data:`HELD_OUT_FIT`, or a structure at the largest candidate
        after widening the search :data:`WIDEN_TIMES` times.

    Returns
    -------
    Fitted

    Raises
    ------
    ValueError
        A bad log, nominal file or argument, too few periods for the order.
    """
    period = integer("period", period, low=1)
    if nb is not None and nb != SEARCH:
        nb = integer("nb", nb, low=0)
    auto = order == "auto" or delay == "auto" or nb == SEARCH
    if auto and lti:
        raise ValueError("order: 'auto' chooses the structure of the periodic model; give "
                         "--order, --delay and --nb (or none) with --lti")
    order = order if order == "auto" else integer("order", order, low=0)
    delay = delay if delay == "auto" else integer("delay", delay, low=0)
    if dt is not None:
        number("dt", dt, low=0, low_open=True)
    if method not in METHODS:
        raise ValueError(f"method: expected one of {', '.join(METHODS)}, got {method!r}")
    if method == "iv" and lti:
        raise ValueError("method: iv fits the periodic model; use least squares with --lti")
    if input_kind not in ("commanded", "applied"):
        raise ValueError(f"input_kind: expected 'commanded' or 'applied', got {input_kind!r}")
    u, y = logs.read_log(csv, period, allow_outliers=allow_outliers)
    plug_in = logs.is_plug_in_log(csv)
    logs.warn_saturation(csv, u, bounds, applied=input_kind == "applied")
    n, source = _nominal(nominal, period, u, y, log=csv)
    du, dy = n.deviations(u, y)
    share = None
    if du.size >= 60:
        share = validation.feedback_share(du, dy)
        if share > validation.FEEDBACK_SHARE and not plug_in:
            warnings.warn(f"{csv}: the input responds to the output (the output explains "
                          f"{100 * share:.1f}% of the input's variance beyond the input's own "
                          f"past; an open-loop log gives under "
                          f"{100 * validation.FEEDBACK_SHARE:g}%): the log was taken in closed "
                          f"loop, with a controller feeding the measured output back, where "
                          f"least squares is biased by the output's noise. Log in plug-in mode "
                          f"(a correction column added to the controller's command, README) or "
                          f"fit with --method iv", validation.FeedbackWarning, stacklevel=2)
    choice = None
    if auto:
        top_order = integer("max_order", max_order, low=1)
        top_delay = integer("max_delay", max_delay, low=1)
        for widened in range(WIDEN_TIMES + 1):
            orders = range(1, top_order + 1) if order == "auto" else [order]
            delays = range(1, top_delay + 1) if delay == "auto" else [delay]
            if nominal == "mean":          # each fold about its own training periods' mean
                choice = choose_by_prediction(u, y, period, orders, delays, nb=nb,
                                              window=window, method=method)
            else:
                choice = choose_by_prediction(du, dy, period, orders, delays, nb=nb,
                                              window=window, estimate_nominal=False,
                                              method=method)
            edges = [name for name, auto_, got, top in (
                ("order", order == "auto", choice.order, top_order),
                ("delay", delay == "auto", choice.delay, top_delay)) if auto_ and got == top > 1]
            if not edges:
                break
            if widened == WIDEN_TIMES:
                warnings.warn(f"{csv}: the chosen {' and '.join(edges)} "
                              f"({', '.join(str(getattr(choice, e)) for e in edges)}) is the "
                              f"largest tried even after widening the search {WIDEN_TIMES} "
                              f"times: the log does not decide the structure (too noisy, too "
                              f"little excitation, or closed loop); give it with --order and "
                              f"--delay, or log more", FitWarning, stacklevel=2)
                break
            top_order += WIDEN_BY if "order" in edges else 0
            top_delay += WIDEN_BY if "delay" in edges else 0
        chosen_fit = float(choice.table[choice.table.chosen].iloc[0].fit_pct)
        if chosen_fit < HELD_OUT_FIT:
            warnings.warn(f"{csv}: the chosen structure's free-run fit on held-out periods is "
                          f"{chosen_fit:.1f}%, below {HELD_OUT_FIT:g}%: the model predicts "
                          f"the machine poorly (log more periods, excite more"
                          + ("" if plug_in else ", or log in plug-in mode if a controller ran")
                          + "); design will repeat this", FitWarning, stacklevel=2)
        order, delay, nb = choice.order, choice.delay, choice.nb
    model = fit_data(du, dy, period, order, delay, nb=nb, window=window, periodic=not lti,
                     source=csv, method=method)
    model = dataclasses.replace(model, dt=None if dt is None else float(dt),
                                units=None if units is None else tuple(units))
    fitted_on = {"log": pathlib.Path(csv).name, "samples": int(u.size), "period": period,
                 "nominal": source, "command": "python -m ehlib fit", "method": method,
                 "input": "correction" if plug_in else "input", "input_kind": input_kind}
    if share is not None:
        fitted_on["feedback_share"] = share
    try:                                   # the watchdog's noise (design): white on the output
        fitted_on["sensor_noise_rms"] = validation.sensor_noise_rms(model, du, dy, period=period)
    except ValueError:                     # a log too short to score: no estimate kept
        pass
    if choice is not None:
        fitted_on["held_out_fit_pct"] = float(
            choice.table[choice.table.chosen].iloc[0].fit_pct)
        rows = choice.table.round(4).to_dict(orient="records")
        fitted_on["structure"] = {"rule": choice.rule, "table": [
            {k: (v if not isinstance(v, float) or np.isfinite(v) else None) for k, v in r.items()}
            for r in rows]}
    path = save_model(model, out, fitted_on=fitted_on, nominal=None if nominal == "none" else n)
    return Fitted(model=model, path=path, nominal=n, nominal_source=source, samples=int(u.size),
                  choice=choice)


def validate(model_path, csv, nominal="model", period=None):
    """One-step and free-run error and fit % of a model file on a second log.

    Parameters
    ----------
    model_path : str or pathlib.Path
        The model file.
    csv : str or pathlib.Path
        The log it was not fitted on.
    nominal : str, optional
        The nominal subtracted from the log (module docstring; default ``"model"``); ``"none"``
        is refused for a model whose file keeps a nominal (its fit would flatter it).
    period : int, optional
        N, for a time-invariant model.

    Returns
    -------
    validation : ehlib.core.validation.Validation
        The figures, in the log's output unit.
    nominal_source : str
        What the nominal subtracted was.

    Raises
    ------
    ValueError
        A bad model file, log or nominal file.
    """
    model = load_model(model_path)
    N = _period_of(model, period, model_path)
    if nominal == "none" and model_files.load_nominal(model_path) is not None:
        raise ValueError(f"nominal: 'none' scores the raw log against {model_path}, a model of "
                         f"deviations about the nominal its file keeps: its fit would count the "
                         f"nominal's own swing as reproduced; use --nominal model (the default)")
    u, y = logs.read_log(csv, N)
    n, source = _nominal(nominal, N, u, y, model_path, log=csv)
    du, dy = n.deviations(u, y)
    return validation.validate(model, du, dy, period=N), source


def check(model_path, plants=(), band=None, margin=MARGIN, q_order=4, mu=1e-2, step=0.5,
          period=None):
    """The radii of the repetitive controller of eq. (15) and of the norm-optimal learning
    designed on a model file, on that model and on each model of ``plants``.

    Parameters
    ----------
    model_path : str or pathlib.Path
        The model file designed on.
    plants : sequence of str or pathlib.Path, optional
        Model files of the same machine from other logs, checked on too.
    band : int, optional
        The learning band (harmonics 0 .. band); without one the learning's radius is 1 up to
        rounding and its verdict ``undecided``.
    margin, q_order, mu, step : optional
        The verdicts' margin, the Q filter's order, the learning's penalty and step.
    period : int, optional
        N, for a time-invariant model.

    Returns
    -------
    list of ehlib.core.stability.Radius
        One for each law on each model.

    Raises
    ------
    ValueError
        A bad model file or argument.
    """
    model = load_model(model_path)
    period = _period_of(model, period, model_path)
    if band is not None:
        _band_basis(period, band)                # a band the period has, or an error naming it
    others = {pathlib.Path(p).name: _plant(p, period, model_path, periodic=False)
              for p in plants}
    result = check_model(model, period=period, mu=mu, step=step, plants=others, band=band,
                              margin=margin, q_order=q_order,
                              name=pathlib.Path(model_path).name)
    return result["radii"]


def plant_range(model_path, q_order=4, gain=1.0, margin=MARGIN, period=None):
    """The range of plant gain and time scale over which the repetitive controller of eq. (15)
    designed on a model file (Q of ``q_order``, update ``gain``) keeps its lifted radius below
    ``1 - margin`` (:func:`ehlib.core.robustness.robust_range`).

    Parameters
    ----------
    model_path : str or pathlib.Path
        The model file.
    q_order : int, optional
        The Q filter's order (4).
    gain : float, optional
        The update gain (1).
    margin : float, optional
        The margin.
    period : int, optional
        N, for a time-invariant model.

    Returns
    -------
    ehlib.core.robustness.RobustRange

    Raises
    ------
    ValueError
        A bad model file or argument.
    """
    model = load_model(model_path)
    period = _period_of(model, period, model_path)
    if not isinstance(model, PeriodicARXModel):
        model = PeriodicARXModel.from_lti(model, period)
    controller = repetitive.RepetitiveController(model, q_order=q_order, gain=gain)
    return robust.robust_range(robust.repetitive_radius_on(controller), model, margin)


def decisive(radii):
    """The radii that decide a check: all but the learning's without a band (1 up to rounding
    by construction, so ``undecided`` whatever the model)."""
    if isinstance(radii, (str, bytes)) or not all(isinstance(r, stability.Radius) for r in radii):
        raise ValueError("radii: expected a sequence of ehlib.core.stability.Radius")
    return [r for r in radii if not (r.law == "learning" and "(no band)" in r.name)]


def _stored_controller(stored):
    """The :class:`ehlib.core.repetitive.RepetitiveController` a controller file holds (its
    model and weights), for a check of the scheduled loop."""
    if stored.model is None:
        raise ValueError("model: the controller file keeps no model (an earlier ehlib's): "
                         "design it again")
    model = PeriodicARXModel(A=np.array(stored.model["A"], dtype=float),
                             B=np.array(stored.model["B"], dtype=float),
                             delay=int(stored.model["delay"]))
    controller = repetitive.RepetitiveController(model, q_order=stored.q_order)
    return controller.with_weights(stored.W)


def family(members, out, schedule=None, margin=MARGIN, points=5):
    """Join controllers designed at several speeds into one family (``python -m ehlib family``)
    and check the scheduled loop between the speeds; written only when it is stable at every
    speed checked.

    Parameters
    ----------
    members : sequence of (float, str or pathlib.Path)
        ``(speed in revolutions a second, controller file)`` of each member.
    out : str or pathlib.Path
        The family file to write.
    schedule : {"interpolate", "nearest"}, optional
        Between members (:mod:`ehlib.files.family_files`); default ``"interpolate"`` for
        members of one structure, ``"nearest"`` for members of unequal preview L or weights
        (of unequal order or delay: each runs its own tables).
    margin : float, optional
        The verdicts' margin.
    points : int, optional
        Speeds checked between two members (:func:`ehlib.core.robustness.scheduled_radii`).

    Returns
    -------
    Joined

    Raises
    ------
    ValueError
        Fewer than two members, a bad controller file, members of different structure, two
        members at one speed.
    """
    members = sorted(((float(v), pathlib.Path(p)) for v, p in members), key=lambda m: m[0])
    if len(members) < 2:
        raise ValueError("members: a family needs two or more speeds (--member SPEED=CTRL)")
    speeds = [v for v, _ in members]
    stored = [load_controller_file(p) for _, p in members]
    if schedule is None:
        equal = all(m.L == stored[0].L and m.width == stored[0].width for m in stored)
        schedule = "interpolate" if equal else "nearest"
    joined = ControllerFamily(speeds, stored, schedule=schedule)
    rows = []
    if stored[0].law == "repetitive":
        rows = robust.scheduled_radii([_stored_controller(c) for c in stored], speeds,
                                      schedule=schedule, margin=margin, points=points)
    stable = [r for r in rows if r["stable"]]
    ok = len(stable) == len(rows)
    joined.checks = {"margin": float(margin), "rows": rows, "all_stable": ok,
                     "checked": "lifted radius of the scheduled loop on each neighbour's model "
                                "time-scaled by the ratio of the speeds" if rows else
                                "not checked (the learning law has no loop between trials)"}
    path = save_family(joined, out) if ok else None
    return Joined(family=joined, rows=rows, accepted=ok, path=path)


@dataclass
class Joined:
    """What :func:`family` made: the ``family``, the ``rows`` of its scheduled check (speed,
    radius, stable), whether it was ``accepted`` and written (``path``)."""

    family: object
    rows: list
    accepted: bool
    path: object


@dataclass
class Designed:
    """What :func:`design` made: the controller (``ctrl``, an
    :class:`ehlib.files.controller_files.StoredController`), its ``radii``, whether it is
    ``accepted`` (every radius stable within the margin, and a feedforward that converged),
    ``reason`` when it is not, ``path`` (None unless accepted) and ``nominal_source``."""

    ctrl: object
    radii: list
    accepted: bool
    reason: str
    path: object
    nominal_source: str
    details: dict = field(default_factory=dict)


#: A reference whose range is more than this many times the output's it is compared with is
#: warned about: most likely in other units than the output's.
IMPLAUSIBLE = 10.0


def _plausible_reference(r, y, reference, what, refuse=False):
    """Warn (or, with ``refuse``, refuse) when the reference ``r`` spans more than
    :data:`IMPLAUSIBLE` times the range of ``y`` (``what`` it is): a reference in other units
    than the output's."""
    span, seen = float(np.ptp(r)), float(np.ptp(y))
    if seen > 0 and span > IMPLAUSIBLE * seen:
        message = (f"{reference}: the reference spans {span:.3g}, {span / seen:.0f} times "
                   f"{what} ({seen:.3g}): in the output's units?")
        if refuse:
            raise ValueError(message + " (a reference is the output itself, in its units)")
        warnings.warn(message, stacklevel=3)


def _band_basis(N, band):
    """The harmonic basis of the band 0 .. ``band`` of a period of ``N``, its error naming the
    band (the command's ``--band``)."""
    top = (N - 1) // 2
    band = integer("band", band, low=0)
    if band > top:
        raise ValueError(f"band: harmonics 0..{band} asked, but a period of {N} points has "
                         f"harmonics 0..{top} only")
    return harmonic_basis(N, band)


def _plant(path, period, model_path, periodic=True):
    """The model of the file ``path``, checked against ``model_path``'s period (and, with
    ``periodic``, required to be periodic), an error naming the file otherwise."""
    other = load_model(path)
    if isinstance(other, PeriodicARXModel):
        if other.period != period:
            raise ValueError(f"{path}: a periodic model of {other.period} points, but "
                             f"{model_path} has {period}")
    elif periodic:
        raise ValueError(f"{path}: expected a periodic model of the period {period}")
    return other


def _require(require):
    """``{"gain": (lo, hi), "timescale": (lo, hi)}`` from ``"gain=0.8:1.2,timescale=0.8:1.2"``
    (or that dict), each range around 1."""
    if require is None:
        return {}
    if isinstance(require, dict):
        items = list(require.items())
    else:
        items = []
        for part in str(require).split(","):
            name, _, span = part.partition("=")
            low, _, high = span.partition(":")
            try:
                items.append((name.strip(), (float(low), float(high))))
            except ValueError:
                raise ValueError(f"require: expected gain=LO:HI,timescale=LO:HI, got "
                                 f"{require!r}") from None
    out = {}
    for name, (low, high) in items:
        if name not in ("gain", "timescale"):
            raise ValueError(f"require: expected gain and/or timescale, got {name!r}")
        if not 0 < low <= 1 <= high:
            raise ValueError(f"require: the {name} range {low:g}:{high:g} must hold 1")
        out[name] = (float(low), float(high))
    return out


def _consistent(model, other, model_path, plant_path):
    """A plant model of another sample time or units than the model: an error naming both."""
    for name in ("dt", "units"):
        a, b = getattr(model, name), getattr(other, name)
        if a is not None and b is not None and a != b:
            raise ValueError(f"{plant_path}: {name} {b!r}, but {model_path} has {a!r}: models "
                             f"of one machine at one speed have one sample time and units")


def design(model_path, reference, out, nominal="model", q_order=4, plant=None, margin=MARGIN,
           law="repetitive", band=None, mu=1e-2, step=0.5, scheduling="output", gain="default",
           bounds=None, require=None, watchdog="default", robustness=True, noise=None,
           mode=None, ramp="default"):
    """Design a controller on a model file for a reference and write it, if it passes.

    The repetitive law: the controller of eq. (15) on the model (its update ``gain``) and its
    feedforward by offline simulation of it (:func:`ehlib.core.repetitive.feedforward`, within
    ``bounds``), checked by the lifted radius of eq. (16) on the model and on ``plant``. The
    learning law: the norm-optimal learning in the harmonics 0 .. ``band``
    (:class:`ehlib.core.learning.NormOptimalILC`), its first input the one :data:`FIRST_TRIALS`
    trials reach on the model, checked by its trial-to-trial radius on the model and on
    ``plant``. Both: the range of plant gain and time scale over which the radius stays below
    ``1 - margin`` (:func:`ehlib.core.robustness.robust_range`), refused when it does not cover
    ``require``; the nominal input's RMS error recorded for the runtime's watchdog. Written only
    when every radius is ``stable`` (below ``1 - margin``) and the range is as required.

    Parameters
    ----------
    model_path : str or pathlib.Path
        The periodic model file (its delay at least 1).
    reference : str or pathlib.Path
        The reference table (:func:`ehlib.files.logs.read_reference`), in the output's units;
        one that spans more than :data:`IMPLAUSIBLE` times the nominal output is refused
        (another unit?).
    out : str or pathlib.Path
        The controller file to write.
    nominal : str, optional
        The nominal (module docstring; default the model file's).
    q_order : int, optional
        The Q filter's order (4, eq. 15).
    plant : str or pathlib.Path, optional
        A model file of the machine from another log, checked on.
    margin : float, optional
        The verdicts' margin.
    law : {"repetitive", "learning"}, optional
        The control law.
    band : int, optional
        The learning band (required for ``law="learning"``).
    mu, step : float, optional
        The learning's penalty and step.
    scheduling : {"output", "input"}, optional
        Eq. (15)'s scheduling (:class:`ehlib.core.repetitive.RepetitiveController`).
    gain : float, optional
        The repetitive update gain in (0, 2) (default 1, eq. 15, in table mode; 0.5 in plug-in
        mode, :data:`PLUG_IN_GAIN`: a modification of ours, for a correction on top of a
        controller that already works, which must survive plant change more than learn fast).
    bounds : tuple of float, optional
        ``(lower, upper)``: the command's limits; the feedforward is learnt within them and
        the runtime clamps to them.
    require : str or dict, optional
        ``"gain=LO:HI,timescale=LO:HI"``: the plant change the design must be stable over.
    watchdog : float, optional
        The watchdog's factor k (default 1.5, in plug-in mode 1.2:
        :data:`ehlib.files.controller_files.WATCHDOG_K_PLUG_IN`); 0 or None: no watchdog.
    noise : float, optional
        The RMS of the sensor's noise over one period, in the output's units, that the watchdog
        adds to the nominal input's error (default: the estimate ``fit`` kept in the model file,
        :func:`ehlib.core.validation.sensor_noise_rms`; else the nominal's spread from period to
        period, :func:`ehlib.core.nominal.noise_rms`, when it was estimated from a log; else 0,
        with a warning).
    robustness : bool, optional
        Compute the range of plant change (default True; required by ``require``).
    mode : {"table", "plug-in"}, optional
        What the command is (:data:`ehlib.files.controller_files.MODES`): the machine's whole
        input (``table``), or a correction added to the command of the machine's own controller
        (``plug-in``: the nominal input is the zero correction, the nominal output the model's,
        the output under the machine's controller alone; the fallback a zero correction).
        Default: ``plug-in`` for a model fitted on a plug-in log (its input the correction,
        :func:`ehlib.files.logs.is_plug_in_log`), else ``table``.
    ramp : int, optional
        The periods over which the feedforward is ramped in after init (default in plug-in
        mode :data:`ehlib.files.controller_files.RAMP_PERIODS`, in table mode 0: at once, the
        paper's controller as it is).

    Returns
    -------
    Designed

    Raises
    ------
    ValueError
        A bad file or argument: a model with delay 0, a time-invariant model, another period,
        sample time or units in the plant, another period in the reference or the nominal, a
        reference in other units, a learning law without a band, a nominal outside the bounds.
    """
    if law not in ("repetitive", "learning"):
        raise ValueError(f"law: expected 'repetitive' or 'learning', got {law!r}")
    if law == "repetitive" and band is not None:
        raise ValueError("band: the repetitive law has no band (it is the learning law's, "
                         "--law learning)")
    required = _require(require)
    if required and not robustness:
        raise ValueError("require: needs the range of plant change (robustness=True)")
    if watchdog not in (None, 0, "default"):
        watchdog = number("watchdog", watchdog, low=1, low_open=True)
    if bounds is not None:
        low, high = (float(b) for b in bounds)
        if not low < high:
            raise ValueError(f"bounds: expected LO < HI, got {bounds!r}")
        bounds = (low, high)
    if not (isinstance(ramp, str) and ramp == "default"):
        ramp = integer("ramp", ramp, low=0)
    model = load_model(model_path)
    if not isinstance(model, PeriodicARXModel):
        raise ValueError(f"{model_path}: a time-invariant model: fit the periodic model (the "
                         f"controller is designed point by point)")
    kept = model_files.fitted_on(model_path)
    kept_input = kept.get("input", "input")
    held_out = kept.get("held_out_fit_pct")
    if isinstance(held_out, (int, float)) and held_out < HELD_OUT_FIT:
        warnings.warn(f"{model_path}: fitted with a free-run fit of {held_out:.1f}% on held-out "
                      f"periods (below {HELD_OUT_FIT:g}%): its radii are of a model that "
                      f"predicts the machine poorly", FitWarning, stacklevel=2)
    share = kept.get("feedback_share")
    if isinstance(share, (int, float)) and share > validation.FEEDBACK_SHARE \
            and kept_input != "correction":
        warnings.warn(f"{model_path}: fitted on a log taken in closed loop (the output explains "
                      f"{100 * share:.1f}% of the input's variance): least squares is biased "
                      f"there; refit on a plug-in log", validation.FeedbackWarning, stacklevel=2)
    if mode is None:
        mode = "plug-in" if kept_input == "correction" else "table"
    if mode not in MODES:
        raise ValueError(f"mode: expected one of {', '.join(MODES)}, got {mode!r}")
    if watchdog == "default":
        watchdog = WATCHDOG_K_PLUG_IN if mode == "plug-in" else WATCHDOG_K
    if isinstance(ramp, str):
        ramp = RAMP_PERIODS if mode == "plug-in" else 0
    if isinstance(gain, str) and gain == "default":
        gain = PLUG_IN_GAIN if mode == "plug-in" and law == "repetitive" else 1.0
    if model.delay < 1:
        raise ValueError(f"{model_path}: delay 0: the controller measures the output of a sample "
                         f"before it applies that sample's command, so the command cannot move "
                         f"that output; fit with --delay 1 or more")
    N = model.period
    other = None if plant is None else _plant(plant, N, model_path)
    if other is not None:
        _consistent(model, other, model_path, plant)
    r = quantised(logs.read_reference(reference, N))
    n, source = _nominal(nominal, N, model_path=model_path)
    u_nom, y_nom = quantised(n.input), quantised(n.output)
    if mode == "plug-in":                  # the nominal: the machine's own controller alone
        u_nom = np.zeros(N)
        source += "; plug-in: the zero correction and its output"
    _plausible_reference(r, y_nom, reference, "the nominal output", refuse=True)
    if bounds is not None and (u_nom.min() < bounds[0] or u_nom.max() > bounds[1]):
        raise ValueError(f"bounds: the nominal input spans {u_nom.min():.4g} .. "
                         f"{u_nom.max():.4g}, outside {bounds[0]:g} .. {bounds[1]:g}")
    r_delta = r - y_nom
    nominal_rms = float(np.sqrt(np.mean(np.square(r_delta))))
    kept_noise = model_files.fitted_on(model_path).get("sensor_noise_rms")
    if noise is not None:
        noise = number("noise", noise, low=0)
        noise_source = "as given"
    elif isinstance(kept_noise, (int, float)) and np.isfinite(kept_noise) and kept_noise >= 0:
        noise = float(kept_noise)
        noise_source = ("estimated by fit from the model's one-step error on its log, as white "
                        "noise on the measured output")
    elif nominal_noise_rms(n) is not None:
        noise = nominal_noise_rms(n)
        noise_source = (f"the nominal's spread over its {n.periods} periods, an upper bound "
                        f"where its log carries an excitation")
    else:
        noise, noise_source = 0.0, "none assumed"
        if watchdog not in (None, 0):
            warnings.warn(f"the watchdog assumes no sensor noise (the nominal, {source}, does "
                            f"not say how it spreads from period to period): a healthy machine "
                            f"measures its noise on top of the nominal's error, and a threshold "
                            f"without it can trip on the noise alone; give --noise RMS", stacklevel=2)
    names = (pathlib.Path(model_path).name, None if plant is None else pathlib.Path(plant).name)
    common = dict(nominal_input=u_nom, nominal_output=y_nom, reference=r, dt=model.dt,
                  units=model.units, margin=float(margin), bounds=bounds,
                  nominal_rms=nominal_rms if watchdog not in (None, 0) and nominal_rms > 0
                  else None, watchdog_k=WATCHDOG_K if watchdog in (None, 0) else watchdog,
                  noise_rms=noise, sensor_faults=sensor_faults_default(N), mode=mode,
                  ramp_periods=ramp,
                  model={"A": model.A.tolist(), "B": model.B.tolist(), "delay": model.delay},
                  source={"model": names[0], "plant": names[1],
                          "reference": pathlib.Path(reference).name, "nominal": source})
    details = {"nominal_rms": nominal_rms, "noise_rms": noise, "noise_source": noise_source,
               "mode": mode, "input": kept_input}
    deviation_bounds = None if bounds is None else (bounds[0] - u_nom, bounds[1] - u_nom)
    if law == "repetitive":
        controller = repetitive.RepetitiveController(model, q_order=q_order,
                                                     scheduling=scheduling, gain=gain)
        ff, run = repetitive.feedforward(model, r_delta, controller=controller,
                                         bounds=deviation_bounds)
        if bounds is not None:
            ff = quantised(np.clip(u_nom + ff, bounds[0], bounds[1]) - u_nom)
        radii = [stability.repetitive_radius(controller, None, names[0], margin)]
        if other is not None:
            radii.append(stability.repetitive_radius(controller, other, names[1], margin))
        radius_on = robust.repetitive_radius_on(controller)
        details.update({"feedforward_converged": bool(run.converged),
                        "feedforward_cycles": int(run.cycles_total),
                        "model_error_rms": float(np.sqrt(np.mean(np.square(run.error[-1])))),
                        "noise_fed_back": robust.noise_gain(controller), "gain": float(gain)})
        settings = {"scheduling": scheduling, "feedforward_cycles": int(run.cycles_total),
                    "gain": float(gain), "noise_fed_back": details["noise_fed_back"]}
        refused = None if run.converged else (
            f"the feedforward did not settle in {run.cycles_total} periods on the model")
        stored = dict(feedforward=ff, W=controller.W, L=controller.L, q_order=controller.q_half)
    else:
        if band is None:
            raise ValueError("band: the learning law needs its band (--band H): without one its "
                             "convergence cannot be checked")
        if gain != 1.0:
            raise ValueError("gain: the repetitive law's update gain (the learning law has "
                             "--step)")
        G = learning.lifted_operator(model)
        law_ = learning.NormOptimalILC(G, mu=mu, step=step, basis=_band_basis(N, band))
        u = np.zeros(N)
        for _ in range(FIRST_TRIALS):
            u = law_.update(u, r_delta - G @ u)
        if bounds is not None:
            u = np.clip(u_nom + u, bounds[0], bounds[1]) - u_nom
        radii = [stability.learning_radius(law_, None, names[0], margin)]
        if other is not None:
            radii.append(stability.learning_radius(law_, learning.lifted_operator(other),
                                                   names[1], margin))

        def radius_on(p):
            return law_.spectral_radius(learning.lifted_operator(p))

        details["model_error_rms"] = float(np.sqrt(np.mean(np.square(r_delta - G @ u))))
        settings = {"band": int(band), "mu": float(mu), "step": float(step),
                    "first_trials": FIRST_TRIALS}
        refused = None
        stored = dict(feedforward=quantised(u), W=np.zeros((N, 0)), L=0, q_order=0)
    unstable = [x for x in radii if x.verdict != "stable"]
    if unstable and refused is None:
        refused = "; ".join(f"{x.verdict} on {x.on} ({x.name}: "
                            f"{stability.radius_text(x.value)}, margin {x.margin:g})"
                            for x in unstable)
        if law == "repetitive":
            refused += "; " + why_refused(controller, model, gain=gain, q_order=q_order,
                                          scheduling=scheduling)
    found = robust.robust_range(radius_on, model, margin) if robustness else None
    if found is not None:
        details["robustness"] = found
        short = [f"{kind} {lo:g}:{hi:g}" for kind, (lo, hi) in required.items()
                 if not found.covers(kind, lo, hi)]
        if short and refused is None:
            refused = (f"the range of plant change is smaller than required ({', '.join(short)}:"
                       f" {found.text()}); a lower --gain widens it")
    ctrl = StoredController(law=law, radii=[x.as_dict() for x in radii], settings=settings,
                            robustness={} if found is None else found.as_dict(), **stored,
                            **common)
    path = None if refused else save_controller(ctrl, out)
    return Designed(ctrl=ctrl, radii=radii, accepted=refused is None, reason=refused or "",
                    path=path, nominal_source=source, details=details)


def why_refused(controller, model, gain, q_order, scheduling="output"):
    """What a refused repetitive design's radius is made of and what moves it, in words: the
    slowest mode of the lifted loop on the model (:func:`ehlib.core.lifted.slowest_mode`: its
    modulus, its harmonic of the period and the points where it is largest), and the radius
    the same design has at half the update gain, with a Q filter of twice the order, and (for a
    model whose B has degree above 1) the advice of a model with ``--nb 1``, whose learning is
    faster (on the book's rigs the degree of B decides the design, chapter 7).

    Examples
    --------
    >>> import numpy as np
    >>> from ehlib.core import ident, repetitive
    >>> from ehlib.cli.commands import why_refused
    >>> model = ident.PeriodicARXModel.from_lti(
    ...     ident.ARXModel(A=np.array([1.0, -0.5]), B=np.array([0.5, 0.25]), delay=1), 20)
    >>> c = repetitive.RepetitiveController(model)
    >>> why_refused(c, model, gain=1.0, q_order=4).startswith("the slowest mode")
    True
    """
    mode = lifted.slowest_mode(controller)
    points = mode["points"]
    span = (f"{points[0]}-{points[-1]}" if points == list(range(points[0], points[-1] + 1))
            else ", ".join(map(str, points)))
    text = (f"the slowest mode (modulus {mode['modulus']:.4f}, angle "
            f"{mode['angle_deg']:.0f} degrees a period) is mostly harmonic {mode['harmonic']} "
            f"of the period ({100 * mode['harmonic_share']:.0f}% of its command), largest at "
            f"points {span}; what moves it:")
    moves = []
    for label, kwargs in ((f"--gain {gain / 2:g}", {"gain": gain / 2, "q_order": q_order}),
                          (f"--q-order {2 * q_order}", {"gain": gain, "q_order": 2 * q_order})):
        other = repetitive.RepetitiveController(model, scheduling=scheduling, **kwargs)
        value = stability.repetitive_radius(other).value
        moves.append(f"{label} gives {stability.radius_text(value)}")
    if model.nb > 1:
        moves.append(f"the model's B has degree {model.nb}: one fitted with --nb 1 learns "
                     f"faster (on the book's rigs the degree of B decides the design, "
                     f"chapter 7)")
    moves.append("a longer log, if the second model's radius differs much from the first's")
    return text + " " + "; ".join(moves)


def export(ctrl_path, fmt, out):
    """Export a controller file (:func:`ehlib.deploy.export.export`); returns the files written.

    Parameters
    ----------
    ctrl_path : str or pathlib.Path
        The controller file.
    fmt : {"c", "json", "csv"}
        The format.
    out : str or pathlib.Path
        The folder.

    Returns
    -------
    list of pathlib.Path

    Raises
    ------
    ValueError
        A bad controller file or format.
    """
    return exporting.export(ctrl_path, fmt, out)


@dataclass
class Learnt:
    """What :func:`learn` made: the ``next_input`` (N,) and the file ``path`` (None when
    refused), the trial's ``trial_rms`` (the RMS of its error averaged over its periods after
    the first) and ``noise`` (the RMS standard error of that average, from the spread between
    the periods), ``predicted_rms`` (the error the model predicts for the next input), the
    law's ``radius`` (:class:`ehlib.core.stability.Radius`), ``periods`` used, whether it was
    ``accepted`` and the ``reason`` when not; with ``previous``, the ``previous_predicted`` and
    ``previous_trial`` RMS errors it was compared with."""

    next_input: np.ndarray
    path: object
    trial_rms: float
    predicted_rms: float
    radius: object
    periods: int
    noise: float = 0.0
    accepted: bool = True
    reason: str = ""
    previous_predicted: float | None = None
    previous_trial: float | None = None
    own_noise: float = 0.0
    state: object = None
    good_trials: int = 0


#: ``learn --previous`` stops when the measured error exceeds the prediction (or the trial
#: before) by more than this many times the noise of the trial's averaged error.
NOISE_ALLOWANCE = 3.0


#: The state file ``learn`` keeps beside the input it writes (unless given): the good trials.
LEARN_STATE = "learn_state.json"
#: A trial whose own noise estimate is more than this many times the good trials' is refused:
#: a fault (a stuck input, a failing sensor) inflates its own spread.
NOISIER = 3.0


def _read_learn_state(path, N):
    """The good trials kept in ``path`` (a list of dicts), [] when there is no such file."""
    path = pathlib.Path(path)
    if not path.is_file():
        return []
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path}: not a learn state file (not JSON: {exc})") from None
    good = data.get("good") if isinstance(data, dict) else None
    if not isinstance(good, list) or data.get("format") != "ehlib-learn-state" or not all(
            isinstance(g, dict) and len(g.get("input", [])) == N and
            isinstance(g.get("noise"), (int, float)) for g in good):
        raise ValueError(f"{path}: not a learn state file of {N} points (written by learn)")
    return good


def _write_learn_state(path, good):
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({"format": "ehlib-learn-state", "good": good}, indent=1) + "\n")


def _write_next(path, nxt, predicted, e):
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("point,input,predicted_error,trial_error\n" + "\n".join(
        f"{j},{v!r},{p!r},{m!r}" for j, (v, p, m) in
        enumerate(zip(np.asarray(nxt).tolist(), np.asarray(predicted).tolist(),
                      np.asarray(e).tolist()))) + "\n")
    return path


def revert(out, period, state=None):
    """Write the input of the last good trial ``learn`` kept (``python -m ehlib learn
    --revert``) to ``out``, as ``learn`` writes an input (its error as measured, predicted and
    trial error alike), so that the next trial runs it and ``learn --previous out`` compares
    with it. ``state`` defaults to :data:`LEARN_STATE` beside ``out``. Returns the good
    trial's record.

    Raises
    ------
    ValueError
        No state file, or one that keeps no good trial.
    """
    period = integer("period", period, low=1)
    state = pathlib.Path(state) if state is not None else pathlib.Path(out).parent / LEARN_STATE
    good = _read_learn_state(state, period)
    if not good:
        raise ValueError(f"state: {state} keeps no good trial to revert to (learn writes it "
                         f"when it accepts a trial)")
    last = good[-1]
    _write_next(out, last["input"], last["error"], last["error"])
    return last


def learn(model_path, log, reference, out, band=None, bounds=None, mu=1e-2, step=0.5,
          margin=MARGIN, previous=None, state=None):
    """The next trial's input from a measured trial: the norm-optimal update of
    :class:`ehlib.core.learning.NormOptimalILC` on the model's lifted operator, written with
    the error the model predicts for it.

    The trial log holds one input, repeated every period (checked: its spread between periods
    at most :data:`HELD` of its largest value); the error ``r - y`` is averaged over the
    periods after the first (its transient; with one period, that one), and the noise of that
    average is the RMS over the points of its standard error. The update is refused (nothing
    written) when the law's trial-to-trial radius on the model is not ``stable`` (without a
    band it is 1 up to rounding: give one). With ``previous`` (the file an earlier ``learn``
    wrote, whose input this trial ran) the trial's error is compared with what was predicted
    for it and with the trial before: when it exceeds either by more than
    :data:`NOISE_ALLOWANCE` times the noise, the model no longer describes the plant, and
    nothing is written. The file written has the columns ``point,input,predicted_error,
    trial_error`` (the error predicted for the next trial, and the one measured in this).

    Parameters
    ----------
    model_path : str or pathlib.Path
        The periodic model file.
    log : str or pathlib.Path
        The trial: a raw log of whole periods.
    reference : str or pathlib.Path
        The reference table.
    out : str or pathlib.Path
        The next input's table to write.
    band : int, optional
        The learning band (harmonics 0 .. band).
    bounds : tuple of float, optional
        ``(lower, upper)`` limits of the next input (with a band too: the change stays in it).
    mu, step, margin : float, optional
        The law's penalty and step, the verdict's margin.
    previous : str or pathlib.Path, optional
        The file of the ``learn`` that gave this trial's input.
    state : str or pathlib.Path, optional
        The state file of the good trials (default :data:`LEARN_STATE` beside ``out``): each
        accepted trial's input, error and noise is kept there; the guard's noise is the median
        of the good trials' (a faulty trial inflates its own spread, which would blind it), and
        a trial more than :data:`NOISIER` times noisier than them is refused as a fault.
        :func:`revert` writes the last good input back.

    Returns
    -------
    Learnt

    Raises
    ------
    ValueError
        A bad file or argument, an input that changes from period to period, a trial that
        did not run the input of ``previous``.
    """
    model = load_model(model_path)
    if not isinstance(model, PeriodicARXModel):
        raise ValueError(f"{model_path}: a time-invariant model: fit the periodic model")
    N = model.period
    u, y = logs.read_log(log, N, excited=False)          # a trial may hold a constant input
    r = logs.read_reference(reference, N)
    periods = u.size // N
    U = u.reshape(periods, N)
    held = U.mean(axis=0)
    spread = float(np.max(np.abs(U - held)))
    if spread > HELD * max(float(np.max(np.abs(held))), 1e-300):
        raise ValueError(f"{log}: the input changes from period to period (by up to "
                         f"{spread:.3g}): a learning trial holds one input for all its periods")
    Y = y.reshape(periods, N)
    _plausible_reference(r, y, reference, f"the output of {log}")
    used = Y[1:] if periods > 1 else Y
    e = r - used.mean(axis=0)
    noise = float(np.sqrt(np.mean(used.var(axis=0, ddof=1) / used.shape[0]))) \
        if used.shape[0] > 1 else 0.0
    own_noise = noise
    state = pathlib.Path(state) if state is not None else pathlib.Path(out).parent / LEARN_STATE
    good = _read_learn_state(state, N)
    if good:                               # the noise of the good trials, not this one's own
        noise = float(np.median([g["noise"] for g in good]))
    trial_rms = float(np.sqrt(np.mean(np.square(e))))
    G = learning.lifted_operator(model)
    basis = None if band is None else _band_basis(N, band)
    law = learning.NormOptimalILC(G, mu=mu, step=step, basis=basis, bounds=bounds)
    radius = stability.learning_radius(law, None, pathlib.Path(model_path).name, margin)
    nxt = law.update(held, e)
    predicted = e - G @ (nxt - held)
    done = Learnt(next_input=nxt, path=None, trial_rms=trial_rms,
                  predicted_rms=float(np.sqrt(np.mean(np.square(predicted)))), radius=radius,
                  periods=periods, noise=noise)
    done.own_noise, done.state, done.good_trials = own_noise, state, len(good)
    if radius.verdict != "stable":
        done.accepted = False
        done.reason = (f"the learning's radius on its own model is {radius.verdict} "
                       f"({stability.radius_text(radius.value)})"
                       + ("; without a band it decides nothing: give one (--band H)"
                          if band is None else ""))
        return done
    if previous is not None:
        before = logs.read_prediction(previous, N)
        moved = float(np.max(np.abs(before["input"] - held)))
        if moved > 1e-9 * max(float(np.max(np.abs(held))), 1e-300):
            raise ValueError(f"{log}: the trial's input differs from the input of {previous} "
                             f"(by up to {moved:.3g}): give the file whose input it ran")
        done.previous_predicted = float(np.sqrt(np.mean(np.square(before["predicted_error"]))))
        done.previous_trial = float(np.sqrt(np.mean(np.square(before["trial_error"]))))
        allowance = NOISE_ALLOWANCE * noise
        if good and own_noise > NOISIER * noise:
            done.accepted = False
            done.reason = (f"the trial's own noise {own_noise:.3g} is more than {NOISIER:g} "
                           f"times the {noise:.3g} of the {len(good)} good trials kept in "
                           f"{state.name}: a fault in the trial (a stuck input, a failing "
                           f"sensor)? --revert writes the last good input")
        elif trial_rms > done.previous_predicted + allowance:
            done.accepted = False
            done.reason = (f"the trial's RMS error {trial_rms:.4g} exceeds the "
                           f"{done.previous_predicted:.4g} its model predicted by more than "
                           f"the noise ({NOISE_ALLOWANCE:g} x {noise:.3g})")
        elif trial_rms > done.previous_trial + allowance:
            done.accepted = False
            done.reason = (f"the trial's RMS error {trial_rms:.4g} grew from the "
                           f"{done.previous_trial:.4g} of the trial before by more than the "
                           f"noise ({NOISE_ALLOWANCE:g} x {noise:.3g})")
        if not done.accepted:
            if "a fault in the trial" not in done.reason:
                done.reason += (": the model no longer describes the plant (fit it again), or "
                                "the trial was faulty (--revert writes the last good input)")
            return done
    good.append({"log": pathlib.Path(log).name, "trial_rms": trial_rms, "noise": own_noise,
                 "input": held.tolist(), "error": e.tolist()})
    _write_learn_state(state, good)
    done.path = _write_next(out, nxt, predicted, e)
    return done


# --------------------------------------------------------------------------------------------
# A model of a log

def fit_log(path, period, order, delay, nb=None, window=0, periodic=True):
    """The model of a log: periodic ARX (eq. 13) with ``window`` (or, ``periodic=False``, the
    time-invariant ARX of eq. 11), orders ``order`` and ``nb`` (default ``order``), ``delay``.

    Raises :class:`LogError` for a bad log (:func:`read_log`) and for too few periods for the
    order (each point of the period needs at least ``order + nb + 1`` periods, fewer with a
    window).

    Parameters
    ----------
    path : str or pathlib.Path
        The CSV log (:func:`read_log`).
    period : int
        Samples a period, N.
    order, delay : int
        Order n of A (and of B unless ``nb``) and the delay d of eq. (3).
    nb : int, optional
        Order m of B.
    window : int, optional
        Half-width of the window of neighbouring points (0: eq. 13).
    periodic : bool, optional
        False: the time-invariant model of eq. (11).

    Returns
    -------
    ehlib.core.ident.PeriodicARXModel or ehlib.core.ident.ARXModel
        The fitted model.

    Raises
    ------
    LogError
        A bad log, or too few periods for the order.
    """
    u, y = logs.read_log(path, period)
    return fit_data(u, y, period, order, delay, nb=nb, window=window, periodic=periodic,
                    source=path)


def fit_data(u, y, period, order, delay, nb=None, window=0, periodic=True, source="data",
             method="ls"):
    """:func:`fit_log` on data already read (``source`` names them in the errors); ``method``
    ``"iv"`` fits the periodic model by instrumental variables
    (:func:`ehlib.core.instrumental.fit_periodic_iv`)."""
    period = integer("period", period, low=1)
    order, delay = integer("order", order, low=0), integer("delay", delay, low=0)
    nb = order if nb is None else integer("nb", nb, low=0)
    window = integer("window", window, low=0)
    cycles, need = u.size // int(period), order + nb + 1
    if periodic and (cycles - 1) * (2 * int(window) + 1) <= need:   # the first period lacks history
        raise LogError(f"{source}: {cycles} periods give too few equations per point for "
                       f"{need} parameters (order {order}, nb {nb}, window {window}); log "
                       f"more periods or lower the order")
    try:
        if periodic and method == "iv":
            return fit_periodic_iv(u, y, period, order, nb, delay, window=window)
        if periodic:
            return ident.fit_periodic_arx(u, y, period=period, na=order, nb=nb, delay=delay,
                                          window=window)
        return ident.fit_arx(u, y, na=order, nb=nb, delay=delay)
    except ValueError as exc:                       # e.g. a lag longer than a period
        raise LogError(f"{source}: {exc}") from None
