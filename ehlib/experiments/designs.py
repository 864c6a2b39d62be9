"""The named designs of the successive iteration: one fixed set of settings each, for every seed.

A design says how one iteration turns the identification about the nominal trajectories into a
new input (Sections 5-7), by one of two methods, each a strategy object of
:mod:`ehlib.experiments.methods` that checks the settings it reads and runs the iteration's step
(a design names it, ``method="repetitive"``, or holds it):

* ``"repetitive"`` -- the paper: the gain-scheduled periodic repetitive controller of eq. (15)
  runs online on the rig with the feedforward found by simulating it offline on the identified
  model, for the perturbed reference ``s (r - x_nom)`` at each scaling s tried; the best run on
  the rig is the iteration's result.
* ``"learning"`` -- beyond the paper (:mod:`ehlib.core.learning`): the identified model gives only the
  learning direction, through its lifted one-period operator; the input is learnt from the error
  the rig measures, trial by trial, with the norm-optimal update.

``paper-output`` and ``paper-input`` are the paper's design as written (order 18, every point
fitted on its own, the paper's excitation and revolutions, the scalings of Figure 9), one for
each reading of its scheduling (the paper does not say which point's coefficients act on which
sample). ``modified-structure`` is the paper's method modified (:data:`MODIFIED` lists what it
changes): the structure of the models (order 2-18, window 0 or 3, output or input scheduling of
eq. 15) chosen by what each candidate's controller and feedforward do on the models identified
from the independent validation run (:mod:`ehlib.experiments.structure_by_control`, where the
rule and the measurements behind it are). On seeds 0-9 (seeds 0-7 are the book's seed study) its median error
after two iterations was 0.53 of the nominal RMS and 0.57 of the maximum, iteration 1 accepted on
9 of 10; on fresh seeds 1000-1009, never used for a choice, 0.52 and 0.57, iteration 1 accepted
on 10 of 10. Baseline and two iterations take 1.9
times as long as the fixed-order design's (``benchmarks/iteration_speed.py``).

``model`` is the model the controller or the learning direction comes from, also a strategy of
:mod:`ehlib.experiments.methods`: ``"periodic"`` (the paper's linear periodic model, gain
scheduled), ``"lti"`` (a time-invariant model re-identified on the same perturbation data) or
``"averaged"`` (the periodic model averaged over the period).

The settings are chosen once, for all seeds and rig variants, and not tuned per seed. The
learning design's, with their reasons:

* order 2 periodic models fitted on a window of +-3 points (eq. 13 with pooled neighbours): the
  model of the low-order repetitive design; order 18 point by point is over-fitted on 100 cycles
  (its repetitive loop, stable on its own model, is unstable on a model from an independent run);
  as a learning direction orders 4-18 wandered off or diverged on the rig;
* ``mu = 1e-2``: 1e-3 diverged on some seeds, 3e-2 learnt too slowly in the low-gain directions
  at cam harmonics 6-9, where the baseline's error lies;
* ``rho = 0``: an input penalty (1e-3, 3e-3 tried) bounds the input but leaves the error of the
  low-gain directions, which is most of it;
* steps falling from 0.5 to 0.1 over 90 trials of 3 periods in the first iteration: fast far from
  the floor, averaging the noise near it (:func:`ehlib.core.learning.step_schedule`); from the second
  on, which start near the floor, steps from 0.3 to 0.05 over 50 trials of 6 periods (5 averaged),
  as the paper refines its excitation from 300 to 100 µm: with the first plan the repeatable
  error left after six iterations exceeded 1.2 times the non-repeatable one on 2 of 6 seeds, with
  this one on none of 12;
* ``online = 0.6``, ``online_forget = 0.9`` (:class:`ehlib.core.learning.OnlineLearning`): the
  result runs with a loop that learns from the last revolution, through the same gain. The rig's
  non-repeatable error at the nose is correlated 0.74-0.78 from one revolution to the next (its
  supply drifts slowly), so the loop follows part of it. On seeds 0-9 the median error after
  two iterations, as a share of the nominal (measured before the learning band), went from
  0.38 (RMS) / 0.46 (max) without it to
  0.33 / 0.42 with gain 0.3, 0.31 / 0.40 with 0.6 and 0.30 / 0.39 with 0.9 (corrections half
  as large again); forget 0.8 and 0.97 did no differently. Where the loop makes the result worse
  beyond the noise (a valve on its stop winds it up: the ``saturating`` rig), the fixed input is
  evaluated instead;
* ``band = 20`` (:data:`LEARNING_BAND`): the input is learnt in cam harmonics 0-20 only (up to
  200 Hz; :func:`ehlib.core.learning.harmonic_basis`), by the learning law and its online loop. The
  ILC literature's robustness filter, made exact as a basis (basis-function ILC): what the
  learning put above the band did not lower the error and is noise and model error fed back,
  and with the band the convergence check on the validation model certifies the whole learnt
  input (:func:`ehlib.core.learning.certificate`). Chosen on seeds 0-9 (``scripts/band_study.py``,
  ``data/band_study.csv``, chapter 8's trade-off figure) among harmonics 0-9, 0-12, 0-15, 0-20,
  0-30 and no band: 0-20 gave the lowest median error after two iterations, RMS and maximum.
  Cutting at harmonic 9 leaves the neighbourhood of the oil-column mode (95-125 Hz), where the
  learnt input does work, unlearnt;
* ``select="best"``: the iteration's input is the trial input with the lowest running-median
  error, not the last one, which guards against a learning that wanders off late;
* results evaluated over 100 revolutions, against the nominal measured afresh over 100
  (:func:`ehlib.core.evaluation.accept`, batch means of 10); an accepted result is measured again over
  120 for the table (a drift of the supply can last a second, so a short window can be an unlucky
  one). With 60 and 40 revolutions the noise margins were so wide that a mediocre first result
  stayed in force on 2 of 12 seeds for six iterations;

The study behind them (seeds 0-19, the as-built rig) is summarised in the book's chapter 8.
Use :func:`design` to look a design up and ``dataclasses.replace`` to study a variation.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .methods import METHODS, MODELS

#: The candidate structures ``(order, window, scheduling)`` of a design that chooses its structure
#: by control (:mod:`ehlib.experiments.structure_by_control`): orders 2-18, the paper's
#: point-by-point fit (window 0) and pooled neighbours (window 3), both scheduling conventions of
#: eq. (15).
CANDIDATES = tuple((order, window, scheduling) for order in (2, 4, 8, 12, 18)
                   for window in (0, 3) for scheduling in ("output", "input"))


@dataclass(frozen=True)
class Design:
    """The settings of one design (module docstring); all lengths in periods or samples."""

    name: str
    summary: str
    method: object                   # a method of ehlib.experiments.methods, or its name:
    #                                  "repetitive" (eq. 15, the paper) or "learning" (beyond)
    model: object = "periodic"       # a model of ehlib.experiments.methods, or its name:
    #                                  "periodic", "lti" or "averaged"
    order: int = 2                   # na of the ARX models (and nb unless given)
    nb: int | None = None
    window: int = 0                  # pooled neighbouring points in eq. (13), 0 = the paper
    scheduling: str = "output"       # eq. (15)'s convention (ehlib.core.repetitive), repetitive method
    # the structure chosen from data in every iteration among these (order, window, scheduling)
    # triples (ehlib.experiments.structure_by_control); empty: the fixed order, window and scheduling above
    candidates: tuple = ()
    excitations: tuple = (300e-6, 100e-6)   # perturbation amplitude of iteration 1, 2 (and later)
    # where the perturbation experiments run: "rig" (the paper) or "noise-free" (the rig without
    # its noise, quantisation, ripple and drift: what only a simulator has; ehlib.rig.linearisation)
    identification: str = "rig"
    m_cycle: int = 100               # identification cycles (paper: 100)
    validation_cycles: int = 40      # cycles of the independent validation run
    nominal_cycles: int = 100        # periods the nominal is measured over (x_nom, the check)
    evaluation_cycles: int = 100     # periods an iteration's result is evaluated over (decision)
    report_cycles: int = 120         # periods an accepted result is measured over for Table 1
    # the delay d of eq. (3) the models are fitted with: "estimated" (from the baseline's
    # identification data, ehlib.core.ident.estimate_delay), "structural" (the rig's own, from
    # its linearisation about the nominal: only a simulator has it) or a whole number (eq. 9 as
    # written, its regressors starting at k - 1: d = 1). The paper does not say.
    delay: object = "estimated"
    # what is accepted (ehlib.experiments.iteration): "ours", our two gates (a result is kept only
    # if it beats the nominal measured afresh by more than the noise; a scaling whose offline
    # simulation did not converge is not run), or "none", the paper's procedure as written (every
    # scaling run, the best result kept whatever it is, the next iteration about it)
    gate: str = "ours"
    # repetitive method
    q_order: int = 4                 # the power of eq. (15)'s Q (the paper's 4; 0: no Q)
    scalings: tuple = (0.25, 0.5, 0.75, 1.0)
    cycles: int = 150                # online cycles per scaling (0: the feedforward alone)
    # the offline simulation the feedforward comes from: "rule" (runs of 20, 40, ... revolutions
    # from rest until the input changes by less than 1e-3 of its peak from one revolution to the
    # next, at most 400: ehlib.core.repetitive.feedforward), a whole number of revolutions, or
    # "fixed-point" (where it would end, solved on the lifted model:
    # ehlib.core.lifted.repetitive_fixed_point). The paper does not say.
    feedforward: object = "rule"
    # the online loop's memory when it starts: "zero" (the feedforward a separate input, as
    # Figure 5's legend draws them) or "feedforward" (the memory holds it, Q filtering it too)
    memory: str = "zero"
    # which run is the best scaling: "full" (the full reference's RMS error) or "perturbed" (the
    # scaled perturbed reference's RMS error, Figure 9's measure)
    best_by: str = "full"
    # learning method
    mu: float = 1e-2                 # penalty on the input change, relative to ||G||^2
    rho: float = 0.0                 # penalty on the input deviation, relative to ||G||^2
    # per iteration (the last entry for later ones), as the excitation amplitudes are:
    steps: tuple = ((0.5, 0.1), (0.3, 0.05))   # step size at the first and last trial (linear)
    trials: tuple = (90, 50)         # updates
    hold: tuple = (3, 6)             # periods each input is held; the first is not averaged
    select: str = "best"             # the iteration's input: the "best" trial or the "last" update
    online: float = 0.0              # gain of the online loop run with the result (0: none)
    online_forget: float = 0.9       # its factor on the previous correction
    # the learning band: the highest cam harmonic the input is learnt in (None: every one),
    # for the learning law and its online loop (ehlib.core.learning.harmonic_basis)
    band: int | None = None

    def __post_init__(self):
        # per-iteration settings may be given as one value for every iteration
        for name in ("excitations", "scalings", "trials", "hold"):
            value = getattr(self, name)
            if np.isscalar(value):
                object.__setattr__(self, name, (value,))
        if len(self.steps) == 2 and all(np.isscalar(v) for v in self.steps):
            object.__setattr__(self, "steps", (tuple(self.steps),))
        for name, known in (("method", METHODS), ("model", MODELS)):
            value = getattr(self, name)
            if isinstance(value, str):
                if value not in known:
                    raise ValueError(f"{name}: expected {_either(known)}, got {value!r}")
                object.__setattr__(self, name, known[value])
            elif value not in known.values():
                raise ValueError(f"{name}: expected {_either(known)}, got {value!r}")
        _positive_ints(self, "order", "window", minimum=0)
        if self.identification not in ("rig", "noise-free"):
            raise ValueError(f"identification: expected 'rig' or 'noise-free', got "
                             f"{self.identification!r}")
        if self.scheduling not in ("output", "input"):
            raise ValueError(f"scheduling: expected 'output' or 'input', got {self.scheduling!r}")
        if self.candidates:
            if not self.method.chooses_structure:
                raise ValueError(f"candidates: the structure is chosen for the repetitive method "
                                 f"only (ehlib.experiments.structure_by_control), not for "
                                 f"{self.method.name}")
            ok = all(len(c) == 3 and int(c[0]) == c[0] and c[0] >= 1 and int(c[1]) == c[1]
                     and c[1] >= 0 and c[2] in ("output", "input") for c in self.candidates)
            if not ok:
                raise ValueError("candidates: expected (order >= 1, window >= 0, 'output' or "
                                 f"'input') triples, got {self.candidates!r}")
        _positive_ints(self, "order", "m_cycle", "validation_cycles", "evaluation_cycles",
                       "report_cycles", "nominal_cycles")
        if self.nb is not None:
            _positive_ints(self, "nb", minimum=0)
        if not self.excitations or not all(np.isfinite(a) and a > 0 for a in self.excitations):
            raise ValueError(f"excitations: expected positive amplitudes (m), got {self.excitations}")
        if not (self.delay in ("estimated", "structural") or (
                not isinstance(self.delay, bool) and isinstance(self.delay, (int, np.integer))
                and self.delay >= 0)):
            raise ValueError(f"delay: expected 'estimated', 'structural' or a whole number >= 0, "
                             f"got {self.delay!r}")
        if self.gate not in ("ours", "none"):
            raise ValueError(f"gate: expected 'ours' or 'none', got {self.gate!r}")
        self.method.check(self)

    def excitation(self, k):
        """Perturbation amplitude of iteration k (1-based; the last value for later ones)."""
        return _of_iteration(self.excitations, k)

    def learning_plan(self, k):
        """``(first step, last step, trials, hold)`` of iteration k (learning method)."""
        first, last = _of_iteration(self.steps, k)
        return first, last, int(_of_iteration(self.trials, k)), int(_of_iteration(self.hold, k))

    @property
    def nb_order(self):
        return self.order if self.nb is None else self.nb


def _either(names):
    """``'a' or 'b'``, ``'a', 'b' or 'c'``: the names a setting may take, as a message says them."""
    quoted = [repr(n) for n in names]
    return quoted[0] if len(quoted) == 1 else ", ".join(quoted[:-1]) + " or " + quoted[-1]


def _positive_ints(design, *names, minimum=1):
    for name in names:
        value = getattr(design, name)
        if isinstance(value, bool) or not np.isscalar(value) or int(value) != value \
                or value < minimum:
            raise ValueError(f"{name}: expected an integer >= {minimum}, got {value!r}")


def _of_iteration(values, k):
    if int(k) != k or k < 1:
        raise ValueError(f"k: iterations count from 1, got {k}")
    return values[min(int(k), len(values)) - 1]


_LOW_ORDER = dict(order=2, window=3)
#: The learning band of the headline design: cam harmonics 0-20 (up to 200 Hz), chosen on seeds
#: 0-9 from data/band_study.csv (module docstring).
LEARNING_BAND = 20
_LEARNING = dict(online=0.6, band=LEARNING_BAND, **_LOW_ORDER)   # shared by its model ablations

#: The paper's design as written (Sections 5-7): order 18 periodic models fitted point by point
#: (eq. 13, window 0), eq. (15) with its offline feedforward, the scalings 25-100% tried on the
#: rig, 100 revolutions of excitation at 300 then 100 µm. The paper does not say which point's
#: coefficients act on which sample (ehlib.core.repetitive, "Scheduling"): both readings are
#: designs, ``paper-output`` and ``paper-input``.
_PAPER = dict(order=18, window=0)
#: What the modified method changes from the paper's design (said wherever it is reported): the
#: model's order (2-18 instead of 18), its fit (neighbouring points pooled, window 0 or 3,
#: instead of each point on its own) and the scheduling convention, chosen in every iteration by
#: a criterion the paper does not have: what each candidate's controller and feedforward do on
#: models identified from an independent validation run (ehlib.experiments.structure_by_control).
MODIFIED = ("the model's order chosen among 2-18 (the paper: 18)",
            "neighbouring points pooled in the fit, window 0 or 3 (the paper: each point on its "
            "own)", "the scheduling convention of eq. (15) chosen (the paper does not say)",
            "the choice made in every iteration by the controller's error on models from an "
            "independent validation run, a criterion the paper does not have")


def _paper(scheduling):
    return (f"the paper's design as written, {scheduling}-scheduled: order 18 periodic models "
            f"fitted point by point (eq. 13), periodic repetitive control (eq. 15) + offline "
            f"feedforward, scalings 25-100% tried on the rig")


#: The designs by name. ``learning`` is the book's headline (beyond the paper); ``paper-output``
#: and ``paper-input`` are the paper's design as written under each reading of its scheduling;
#: ``modified-structure`` is the paper's method modified (:data:`MODIFIED`).
DESIGNS = {d.name: d for d in (
    Design("learning", "learning from the measured error in cam harmonics 0-20; periodic model "
           "(order 2, window 3) as the learning direction, the result run with an online loop "
           "from the last revolution (beyond the paper; the default)", "learning", **_LEARNING),
    Design("paper-output", _paper("output"), "repetitive", scheduling="output", **_PAPER),
    Design("paper-input", _paper("input"), "repetitive", scheduling="input", **_PAPER),
    Design("modified-structure", "the paper's method modified: periodic models (eq. 13) and "
           "repetitive control (eq. 15) + offline feedforward, scalings tried on the rig, with "
           "the order, window and scheduling chosen in every iteration by the design's error on "
           "models from an independent validation run (" + "; ".join(MODIFIED) + ")",
           "repetitive", candidates=CANDIDATES, **_PAPER),
    Design("low-order-rc", "the paper's repetitive control (eq. 15) from order 2 periodic "
           "models fitted on a window of +-3 points (a modification: the paper fits order 18 "
           "point by point)", "repetitive", **_LOW_ORDER),
    Design("learning-fixed", "ablation: the learning design with its result held fixed (no "
           "online loop)", "learning", band=LEARNING_BAND, **_LOW_ORDER),
    Design("learning-lti", "ablation: learning with a time-invariant model re-identified about "
           "each nominal", "learning", model="lti", **_LEARNING),
    Design("learning-averaged", "ablation: learning with the periodic model averaged over the "
           "period (no scheduling)", "learning", model="averaged", **_LEARNING),
    Design("rc-lti", "ablation: repetitive control from a time-invariant model re-identified "
           "about each nominal", "repetitive", model="lti", **_LOW_ORDER),
    Design("rc-averaged", "ablation: repetitive control from the averaged periodic model",
           "repetitive", model="averaged", **_LOW_ORDER),
    *(Design(f"paper-{sch}-{model}", f"ablation: the paper's design as written, {sch}-scheduled, "
             f"with {what}", "repetitive", model=model, scheduling=sch, **_PAPER)
      for sch in ("output", "input")
      for model, what in (("lti", "a time-invariant model re-identified about each nominal "
                                  "instead of the periodic one"),
                          ("averaged", "the periodic model averaged over the period (no "
                                       "scheduling)"))),
    *(Design(f"paper-{sch}-no-gate", f"the paper's design as written, {sch}-scheduled, and its "
             f"procedure as written: every scaling run and the best result kept whatever it is, "
             f"the next iteration about it (none of our gates)", "repetitive",
             scheduling=sch, gate="none", **_PAPER) for sch in ("output", "input")),
    Design("modified-structure-lti", "ablation: the modified method (its structure chosen) from "
           "time-invariant models re-identified about each nominal", "repetitive",
           model="lti", candidates=CANDIDATES, **_PAPER),
    Design("modified-structure-averaged", "ablation: the modified method (its structure chosen) "
           "from the periodic models averaged over the period (no scheduling)", "repetitive",
           model="averaged", candidates=CANDIDATES, **_PAPER),
)}

DEFAULT = "learning"


def design(name):
    """The :class:`Design` of that name (a ``Design`` is returned as it is)."""
    if isinstance(name, Design):
        return name
    if name not in DESIGNS:
        raise ValueError(f"design: unknown {name!r}; known: {', '.join(DESIGNS)}")
    return DESIGNS[name]


# --------------------------------------------------------------------------------------------
# Any setting from the command line: `reproduce --set name=value`

def _int(text):
    return int(text)


def _int_or_none(text):
    return None if text.strip().lower() == "none" else int(text)


def _int_or(*names):
    def parse(text):
        return text if text in names else int(text)
    parse.__name__ = f"{' / '.join(names)} or a whole number"
    return parse


def _choice(*names):
    def parse(text):
        if text not in names:
            raise ValueError(f"expected {_either(names)}")
        return text
    parse.__name__ = " / ".join(names)
    return parse


def _floats(text):
    return tuple(float(v) for v in text.split(","))


def _ints(text):
    return tuple(int(v) for v in text.split(","))


def _pairs(text):
    return tuple(tuple(float(x) for x in pair.split(":")) for pair in text.split(","))


def _triples(text):
    out = []
    for item in text.split(","):
        order, window, scheduling = item.split(":")
        out.append((int(order), int(window), scheduling))
    return tuple(out)


#: Every setting ``--set`` may change, with how its value is written: what each is is said in
#: the :class:`Design` class.
SETTABLE = {
    "method": (_choice(*METHODS), "repetitive / learning"),
    "model": (_choice(*MODELS), " / ".join(MODELS)),
    "order": (_int, "a whole number (na; nb too unless nb is set)"),
    "nb": (_int_or_none, "a whole number, the order m of B, or none (the order)"),
    "window": (_int, "a whole number of neighbouring points pooled"),
    "scheduling": (_choice("output", "input"), "output / input"),
    "candidates": (_triples, "order:window:scheduling triples, comma-separated"),
    "excitations": (_floats, "amplitudes in m, one an iteration, comma-separated"),
    "identification": (_choice("rig", "noise-free"), "rig / noise-free"),
    "m_cycle": (_int, "a whole number of revolutions"),
    "validation_cycles": (_int, "a whole number of revolutions"),
    "nominal_cycles": (_int, "a whole number of revolutions"),
    "evaluation_cycles": (_int, "a whole number of revolutions"),
    "report_cycles": (_int, "a whole number of revolutions"),
    "delay": (_int_or("estimated", "structural"), "estimated / structural / a whole number"),
    "gate": (_choice("ours", "none"), "ours / none"),
    "q_order": (_int, "a whole number, the power of Q (0: no Q)"),
    "scalings": (_floats, "scalings s, comma-separated"),
    "cycles": (_int, "online revolutions per scaling (0: the feedforward alone)"),
    "feedforward": (_int_or("rule", "fixed-point"), "rule / fixed-point / a whole number of "
                                                     "revolutions"),
    "memory": (_choice("zero", "feedforward"), "zero / feedforward"),
    "best_by": (_choice("full", "perturbed"), "full / perturbed"),
    "mu": (float, "a number > 0"), "rho": (float, "a number >= 0"),
    "steps": (_pairs, "first:last step pairs, one an iteration, comma-separated"),
    "trials": (_ints, "whole numbers, one an iteration"), "hold": (_ints, "whole numbers, one "
                                                                           "an iteration"),
    "select": (_choice("best", "last"), "best / last"),
    "online": (float, "a gain in [0, 2)"), "online_forget": (float, "a factor in (0, 1]"),
    "band": (_int_or_none, "the highest harmonic learnt, or none"),
}


def _valid_fields():
    return "; ".join(f"{name}: {what}" for name, (_, what) in SETTABLE.items())


def parse_settings(pairs, of=None):
    """``["nb=4", "scalings=0.1,0.25,0.5"]`` -> ``{"nb": 4, "scalings": (0.1, 0.25, 0.5)}``:
    the settings of ``--set``, each parsed as its field is written (:data:`SETTABLE`); with
    ``of`` (a design's name or a :class:`Design`) also checked by making the design with them. A
    wrong name or value is a ``ValueError`` naming ``--set`` and listing the valid fields and
    how each is written.

    >>> from ehlib.experiments.designs import parse_settings
    >>> parse_settings(["nb=4", "scalings=0.1,0.25", "delay=1", "gate=none"], "paper-output")
    {'nb': 4, 'scalings': (0.1, 0.25), 'delay': 1, 'gate': 'none'}
    """
    out = {}
    for pair in pairs:
        name, sep, text = str(pair).partition("=")
        name, text = name.strip(), text.strip()
        if not sep or name not in SETTABLE:
            raise ValueError(f"--set: {pair!r} is not name=value of a setting; the settings are "
                             f"{_valid_fields()}")
        parse, what = SETTABLE[name]
        try:
            out[name] = parse(text)
        except (ValueError, TypeError) as exc:
            raise ValueError(f"--set: {name}={text!r}: {name} is written as {what}"
                             + (f" ({exc})" if str(exc).startswith("expected") else "")) from None
    if of is not None and out:
        try:
            replace(design(of), **out)
        except ValueError as exc:
            raise ValueError(f"--set: {exc}") from None
    return out


def settings_text(overrides):
    """The ``--set`` list that gives ``overrides`` (a dict of :data:`SETTABLE` fields), in their
    order, as :func:`parse_settings` reads it back; a study row records it."""
    out = []
    for name, value in overrides.items():
        if name not in SETTABLE:
            raise ValueError(f"overrides: {name!r} is not a setting ({', '.join(SETTABLE)})")
        if value is None:
            text = "none"
        elif isinstance(value, tuple) and value and isinstance(value[0], tuple):
            text = ",".join(":".join(f"{x:g}" if isinstance(x, float) else str(x) for x in v)
                            for v in value)
        elif isinstance(value, tuple):
            text = ",".join(f"{v:g}" if isinstance(v, float) else str(v) for v in value)
        elif isinstance(value, float):
            text = f"{value:g}"
        else:
            text = str(getattr(value, "name", value))
        out.append(f"{name}={text}")
    return out
