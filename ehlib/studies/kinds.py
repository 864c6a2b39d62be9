"""What each study is: its axes, with the values the committed file was made with as defaults,
its jobs in the order of that file, the labels of a job and the file (plain data, no simulation).

The kinds are ``python -m ehlib study KIND`` (:mod:`ehlib.studies.runs` runs them,
:mod:`ehlib.studies.jobs` holds what one job computes):

* ``seeds`` -- the seed study: every design and ablation on :data:`SEEDS` (the claims ledger);
* ``baseline`` -- the time-invariant baseline of Section 3 on the three profiles, per rig
  variant and seed;
* ``variants`` -- the paper's claims on each rig variant;
* ``order-map`` -- the map of the paper's fixed-order design, over its model order,
  identification revolutions, excitation, scheduling convention and the rig's noise;
* ``band`` -- the learning band of the headline design;
* ``diagnosis`` -- the paper's design as written, rung by rung from the rig's exact
  linearisation to the paper's noisy identification (:data:`RUNGS`);
* ``fp-spread`` -- Table 1 under other sets of BLAS kernels (the reproduction notes);
* ``open-choices`` -- the paper's design as written with one choice the paper leaves open
  changed at a time (:data:`OPEN_CHOICES`), on every rig variant under both readings of its
  scheduling: screened on :data:`SCREEN_SEEDS`, the choices the book quotes judged on
  :data:`SEEDS`;
* ``mechanism`` -- what eq. (15) and its fixed point do on the rig's exact linearisation about
  the baseline, per rig variant and seed (chapter 7's mechanism table).
"""
from __future__ import annotations

import re
import shlex
from dataclasses import dataclass
from typing import Callable

from ..experiments.designs import DESIGNS as REGISTRY
from ..experiments.designs import LEARNING_BAND
from ..rig.params import rig_variants

#: The seeds of the seed study, the claims ledger's: every design and every ablation is run on
#: all of them, and no setting of any design was chosen on them (:data:`CHOSEN_ON` says which
#: seeds each setting was chosen on). The chapters show the first, one draw of the rig's noise.
SEEDS = tuple(range(200, 220))
#: The seed the chapters run and show: the first of the ledger's.
SHOWN_SEED = SEEDS[0]
#: Which seeds decided which setting: every seed a choice was made on, so that the ledger's are
#: disjoint from all of them (issue 39).
CHOSEN_ON = {
    "the headline design's settings (order 2, window 3, mu, steps, trials, holds, online gain "
    "and forgetting, the evaluation lengths)": tuple(range(20)),
    "the headline design's learning band (cam harmonics 0-20)": tuple(range(10)),
    "the modified method's candidate structures and criterion": tuple(range(10)),
    "the paper-matched rig's three parameters (its scan)": (0, 1, 2),
    "the combinations of open choices the open-choices study judges": tuple(range(5)),
}
#: The seeds a setting was checked on, not chosen on: the band's fresh seeds and the
#: paper-matched rig's check (chapter 10).
CHECKED_ON = {"the headline design's learning band": tuple(range(1000, 1010)),
              "the paper-matched rig": tuple(range(100, 120))}
#: The compared designs: the paper's design as written under each reading of its scheduling, the
#: modified method and the headline design.
DESIGNS = ("paper-output", "paper-input", "modified-structure", "learning")
#: The ablations, with the label the chapters give them: the headline design without its online
#: loop, and each control law (learning, repetitive) with its model periodic (scheduled),
#: time-invariant (re-identified about each nominal) or the periodic model averaged over the
#: period, for the headline design, the paper's design as written (both readings), the modified
#: method and the low-order repetitive design.
ABLATIONS = {"learning": "learning, periodic", "learning-fixed": "learning, periodic, held fixed",
             "learning-lti": "learning, time-invariant", "learning-averaged": "learning, averaged",
             "low-order-rc": "repetitive (order 2), periodic",
             "rc-lti": "repetitive (order 2), time-invariant",
             "rc-averaged": "repetitive (order 2), averaged",
             "paper-output": "the paper's design (output-scheduled), periodic",
             "paper-output-lti": "the paper's design (output-scheduled), time-invariant",
             "paper-output-averaged": "the paper's design (output-scheduled), averaged",
             "paper-input": "the paper's design (input-scheduled), periodic",
             "paper-input-lti": "the paper's design (input-scheduled), time-invariant",
             "paper-input-averaged": "the paper's design (input-scheduled), averaged",
             "modified-structure": "the modified method, periodic",
             "modified-structure-lti": "the modified method, time-invariant",
             "modified-structure-averaged": "the modified method, averaged"}
#: Every design of the seed study, in file order.
STUDY_DESIGNS = DESIGNS + tuple(d for d in ABLATIONS if d not in DESIGNS)
ITERATIONS = 2


#: The map's axes: the order of the point models (window 0, eq. 13), the identification
#: revolutions, the first iteration's excitation amplitude (µm; the second's is a third of it,
#: as the paper's 300 -> 100), the scheduling convention of eq. (15) and the rig's noise.
MAP_ORDERS = (2, 4, 8, 18)
MAP_REVOLUTIONS = (100, 400)
MAP_EXCITATIONS_UM = (100, 300, 600)
MAP_SCHEDULINGS = ("output", "input")
#: "none": the supply's slow drift, the pump's ripple and the encoder's white noise switched off
#: (the encoder's 0.6 µm quantisation stays: it is the sensor's resolution, not a noise source).
MAP_NOISE = {"as built": {}, "none": {"pressure_drift_rms": 0.0, "pressure_ripple": 0.0,
                                      "encoder_noise": 0.0}}
MAP_SEEDS = (0, 1, 2)


#: The bands compared: the highest cam harmonic learnt (None: every one, no band).
BAND_HARMONICS = (9, 12, 15, 20, 30, None)
#: The seeds the band is chosen on, and fresh seeds it is then checked on.
BAND_SEEDS = tuple(range(10))
BAND_FRESH_SEEDS = tuple(range(1000, 1010))
#: Frequency bands of the input's spectrum (Hz; cam harmonic h is h x 10 Hz): below the cam's
#: error, cam harmonics 6-9 (where the error is), around the 108 Hz oil-column mode, and above.
SPECTRUM_BANDS_HZ = ((0, 55), (55, 95), (95, 125), (125, 205), (205, 305), (305, 1000))


def band_label(harmonics):
    """The column label of a band: ``"H = 12"``, or ``"none"``."""
    return "none" if harmonics is None else f"H = {int(harmonics)}"


#: OpenBLAS picks its kernels for the CPU it runs on (``"own"``); ``OPENBLAS_CORETYPE`` forces
#: a set, so that one machine computes what others would.
FP_CORE_TYPES = ("own", "Prescott", "Nehalem", "SandyBridge", "Haswell", "SkylakeX")
FP_DESIGNS = ("paper-output", "modified-structure", "learning")
FP_SEEDS = tuple(range(5))
#: The columns of Table 1 the reproduction notes compare.
FP_COLUMNS = ["stage", "max_error_um", "rms_error_um", "nonrepeatable_rms_um", "candidate_max_um",
              "candidate_rms_um", "accepted", "verdict", "slack_se", "margin_um", "order",
              "scheduling"]


#: The variant study: the rigs, the designs and the seeds (the seed study's: every claim of the
#: ledger on as many).
VARIANTS = ("as-built", "sized", "fast-inner", "saturating", "paper-matched")
VARIANT_DESIGNS = ("paper-output", "paper-input", "modified-structure", "learning")
VARIANT_SEEDS = SEEDS

#: The diagnosis of the paper's design: the rungs of the ladder (only the model changes from one
#: to the next; every rung is run, judged and accepted on the rig with its noise), each the
#: settings that replace the paper's design's (ehlib.experiments.designs):
#:
#: * ``exact`` -- eq. (15) and its feedforward designed on the rig's exact linearisation about
#:   each iteration's nominal, in the identified model's structure (what only a simulator has,
#:   ehlib.experiments.exact): the method's own limit on this rig;
#: * ``exact-averaged`` -- the same on the exact model averaged over the period: the
#:   time-invariant eq. (15) (issue 39: its fixed point leaves far less error than the
#:   scheduled one's);
#: * ``exact-no-q`` -- the scheduled eq. (15) on the exact model without Q (its fixed point
#:   leaves no error on the model; input-scheduled it is unstable);
#: * ``noise-free-400``, ``noise-free-100`` -- order 18 identified from runs of the rig without
#:   its noise, quantisation, ripple and drift, over 400 and 100 revolutions;
#: * ``as-written`` -- the paper's design as written (100 revolutions, with the rig's noise).
RUNGS = {"exact": {"model": "exact"},
         "exact-averaged": {"model": "exact-averaged"},
         "exact-no-q": {"model": "exact", "q_order": 0},
         "noise-free-400": {"identification": "noise-free", "m_cycle": 400},
         "noise-free-100": {"identification": "noise-free", "m_cycle": 100},
         "as-written": {}}
DIAGNOSIS_SCHEDULINGS = ("output", "input")
DIAGNOSIS_RIGS = ("as-built", "paper-matched")
DIAGNOSIS_SEEDS = SEEDS


#: The open-choices study's grid of scalings, down to 5% (the paper's: 25-100%).
FINE_SCALINGS = (0.05, 0.1, 0.15, 0.25, 0.5, 0.75, 1.0)
#: The choices the paper leaves open (issue 39), each the settings that change the paper's design
#: as written (``paper-output``, ``paper-input``) in that one choice; ``as written`` changes none.
#: m is the degree of B (eq. 8 fixes n = 18 and leaves m open); d the delay of eq. (3).
OPEN_CHOICES = {
    "as written": {},
    **{f"m={m}": {"nb": m} for m in (0, 1, 2, 4, 8, 17)},
    "m=17, d=1": {"nb": 17, "delay": 1},
    "offline 1 revolution": {"feedforward": 1},
    "offline 20 revolutions": {"feedforward": 20},
    "offline fixed point": {"feedforward": "fixed-point"},
    "online 0 revolutions": {"cycles": 0},
    "online 600 revolutions": {"cycles": 600},
    "memory from the feedforward": {"memory": "feedforward"},
    "scalings 5-100%": {"scalings": FINE_SCALINGS},
    "delay structural": {"delay": "structural"},
    "delay 1": {"delay": 1},
    "best by the perturbed reference": {"best_by": "perturbed"},
    "no gate": {"gate": "none"},
}
#: The best choices of the screening together: the three single choices that kept the most
#: (:func:`ehlib.report.open_choices.best_choices`: the lowest median over the screened cells of
#: the error kept after two iterations over the baseline's, one value a setting), the best two
#: and all three, chosen on :data:`SCREEN_SEEDS` and judged on the ledger's seeds.
COMBINED = {"m=1, scalings 5-100%": {"nb": 1, "scalings": FINE_SCALINGS},
            "m=1, scalings 5-100%, offline 20 revolutions": {"nb": 1, "scalings": FINE_SCALINGS,
                                                             "feedforward": 20}}
OPEN_CHOICES.update(COMBINED)
#: The seeds every choice is screened on (5: enough to see a large effect, not to judge one).
SCREEN_SEEDS = tuple(range(5))
#: The choices the book quotes, judged on the ledger's seeds (:data:`SEEDS`): the degree m of B
#: (the screening's best, 1; the 4 of issue 39's probe; 17, and 17 with d = 1, the readings of
#: eqs. 9-10 and of a zero-order hold), the offline simulation run to its fixed point, the
#: scalings down to 5%, the paper's procedure without our gates, and the combined choices.
#: The design as written is the variant study's (the same runs).
JUDGED_CHOICES = ("m=1", "m=4", "m=17", "m=17, d=1", "offline fixed point", "scalings 5-100%",
                  "no gate", *COMBINED)
OPEN_SCHEDULINGS = ("output", "input")
OPEN_RIGS = VARIANTS


def open_choice_jobs(choices=tuple(OPEN_CHOICES), schedulings=OPEN_SCHEDULINGS, rigs=OPEN_RIGS,
                     seeds=SCREEN_SEEDS, judged=JUDGED_CHOICES, judge_seeds=SEEDS):
    """The open-choices study's jobs ``(set, choice, scheduling, rig, seed)``, in file order:
    every choice on the screening seeds (set ``screen``), then the judged ones on the ledger's
    (set ``judge``)."""
    return ([("screen", c, sch, r, int(s)) for c in choices for sch in schedulings for r in rigs
             for s in seeds]
            + [("judge", c, sch, r, int(s)) for c in judged for sch in schedulings for r in rigs
               for s in judge_seeds])


#: The mechanism study's rigs and seeds (the ledger's).
MECHANISM_RIGS = VARIANTS
MECHANISM_SEEDS = SEEDS


def map_cells():
    """The map's cells ``(order, revolutions, excitation_um, scheduling, noise)``, in file order."""
    return [(o, m, a, sch, n) for n in MAP_NOISE for sch in MAP_SCHEDULINGS for o in MAP_ORDERS
            for m in MAP_REVOLUTIONS for a in MAP_EXCITATIONS_UM]


def seed_jobs(designs=STUDY_DESIGNS, seeds=SEEDS):
    """The ``(design, seed)`` jobs of the seed study, in file order."""
    return [(d, int(s)) for d in designs for s in seeds]


def read_ints(text, option, empty=False):
    """``"0-5,8"`` -> ``[0, 1, 2, 3, 4, 5, 8]`` (whole numbers >= 0, ranges inclusive); with
    ``empty``, ``"none"`` -> ``[]``. A ``ValueError`` naming ``option`` otherwise."""
    if empty and text.strip() == "none":
        return []
    values = []
    for item in text.split(","):
        m = re.fullmatch(r"\s*(\d+)\s*(?:-\s*(\d+)\s*)?", item)
        if not m or (m.group(2) is not None and int(m.group(2)) < int(m.group(1))):
            raise ValueError(f"{option}: expected whole numbers and ranges like 0-5,8, got "
                             f"{text!r}")
        first = int(m.group(1))
        values.extend(range(first, int(m.group(2) if m.group(2) is not None else first) + 1))
    return values


def read_names(text, option, known):
    """``"a,b"`` -> ``["a", "b"]``, each one of ``known``; a ``ValueError`` naming ``option``
    and the known values otherwise."""
    values = [item.strip() for item in text.split(",")]
    unknown = [v for v in values if v not in known]
    if unknown:
        raise ValueError(f"{option}: unknown {', '.join(map(repr, unknown))}; known: "
                         f"{', '.join(map(str, known))}")
    return values


def read_bands(text, option):
    """``"9,12,none"`` -> ``[9, 12, None]``: the highest cam harmonic learnt, or none (no band)."""
    if not re.fullmatch(r"\s*(\d+|none)\s*(,\s*(\d+|none)\s*)*", text):
        raise ValueError(f"{option}: expected harmonics (whole numbers) or none, got {text!r}")
    return [None if v.strip() == "none" else int(v) for v in text.split(",")]


@dataclass(frozen=True)
class Axis:
    """One axis of a study: its command-line ``option``, the values it takes by ``default`` and
    ``read``, which turns the option's text into values (raising a ``ValueError`` naming it)."""

    option: str
    default: tuple
    read: Callable[[str, str], list]
    help: str


def _ints(option, default, help, empty=False):
    return Axis(option, tuple(default), lambda text, o: read_ints(text, o, empty), help)


def _names(option, default, known, help):
    return Axis(option, tuple(default), lambda text, o: read_names(text, o, tuple(known)), help)


def _names_or_none(option, default, known, help):
    def read(text, o):
        return [] if text.strip() == "none" else read_names(text, o, tuple(known))
    return Axis(option, tuple(default), read, help)


def _positive(option, default, help):
    def read(text, o):
        values = read_ints(text, o)
        if 0 in values:
            raise ValueError(f"{o}: must be at least 1, got {text!r}")
        return values
    return Axis(option, tuple(default), read, help)


@dataclass(frozen=True)
class Kind:
    """A kind of study: its ``axes``, ``jobs`` (the values of the axes, a dict option -> list ->
    the jobs in the committed file's order), ``labels`` (a job -> its key columns, a dict), the
    committed ``file`` under ``data/`` and a one-line ``summary``. What runs one of its jobs is
    :data:`ehlib.runs.RUNNERS` (the simulations, loaded only to run them)."""

    name: str
    axes: tuple
    jobs: Callable[[dict], list]
    labels: Callable[[tuple], dict]
    file: str
    summary: str


SEEDS_OPTION = "--seeds"
_DESIGN_NAMES = tuple(REGISTRY)
_RIG_NAMES = tuple(rig_variants())


def _map_jobs(a):
    cells = [(o, m, x, sch, n) for n in a["--noises"] for sch in a["--schedulings"]
             for o in a["--orders"] for m in a["--revolutions"] for x in a["--excitations"]]
    return [(c, s) for c in cells for s in a["--seeds"]]


def _band_jobs(a):
    chosen = LEARNING_BAND
    return ([("choice", h, s) for h in a["--bands"] for s in a["--seeds"]]
            + [("fresh", chosen, s) for s in a["--fresh-seeds"]])


KINDS = {k.name: k for k in [
    Kind("seeds",
         (_names("--designs", STUDY_DESIGNS, _DESIGN_NAMES, "designs and ablations"),
          _ints(SEEDS_OPTION, SEEDS, "seeds")),
         lambda a: seed_jobs(a["--designs"], a[SEEDS_OPTION]),
         lambda j: {"design": j[0], "seed": j[1]}, "seed_study.csv",
         "every design and ablation on every seed (the claims ledger)"),
    Kind("baseline",
         (_names("--rigs", _RIG_NAMES, _RIG_NAMES, "rig variants"),
          _ints(SEEDS_OPTION, SEEDS, "seeds")),
         lambda a: [(v, s) for v in a["--rigs"] for s in a[SEEDS_OPTION]],
         lambda j: {"variant": j[0], "seed": j[1]}, "baseline_study.csv",
         "Section 3's baseline on the three profiles, per rig variant and seed"),
    Kind("variants",
         (_names("--rigs", VARIANTS, _RIG_NAMES, "rig variants"),
          _names("--designs", VARIANT_DESIGNS, _DESIGN_NAMES, "designs"),
          _ints(SEEDS_OPTION, VARIANT_SEEDS, "seeds")),
         lambda a: [(v, d, s) for v in a["--rigs"] for d in a["--designs"]
                    for s in a[SEEDS_OPTION]],
         lambda j: {"variant": j[0], "design": j[1], "seed": j[2]}, "variant_study.csv",
         "the paper's claims on each rig variant (the rig-variants chapter)"),
    Kind("order-map",
         (_positive("--orders", MAP_ORDERS, "model orders"),
          _positive("--revolutions", MAP_REVOLUTIONS, "identification revolutions"),
          _positive("--excitations", MAP_EXCITATIONS_UM, "excitation amplitudes, µm"),
          _names("--schedulings", MAP_SCHEDULINGS, MAP_SCHEDULINGS,
                 "scheduling conventions of eq. (15)"),
          _names("--noises", MAP_NOISE, MAP_NOISE, "the rig's noise"),
          _ints(SEEDS_OPTION, MAP_SEEDS, "seeds")),
         _map_jobs,
         lambda j: dict(zip(["order", "revolutions", "excitation_um", "scheduling", "noise"],
                            j[0]), seed=j[1]), "order_map.csv",
         "the map of the paper's fixed-order design"),
    Kind("band",
         (Axis("--bands", BAND_HARMONICS, read_bands,
               "highest cam harmonics learnt (none: no band), on the choice seeds"),
          _ints(SEEDS_OPTION, BAND_SEEDS, "the seeds the band is chosen on"),
          _ints("--fresh-seeds", BAND_FRESH_SEEDS,
                "fresh seeds the design's band is checked on (none: no fresh set)", empty=True)),
         _band_jobs,
         lambda j: {"set": j[0], "band": band_label(j[1]), "seed": j[2]},
         "band_study.csv", "the learning band of the headline design (chapter 8)"),
    Kind("diagnosis",
         (_names("--rungs", tuple(RUNGS), tuple(RUNGS), "the rungs of the ladder"),
          _names("--schedulings", DIAGNOSIS_SCHEDULINGS, MAP_SCHEDULINGS,
                 "scheduling conventions of eq. (15)"),
          _names("--rigs", DIAGNOSIS_RIGS, _RIG_NAMES, "rig variants"),
          _ints(SEEDS_OPTION, DIAGNOSIS_SEEDS, "seeds")),
         lambda a: [(r, sch, v, s) for r in a["--rungs"] for sch in a["--schedulings"]
                    for v in a["--rigs"] for s in a[SEEDS_OPTION]],
         lambda j: {"rung": j[0], "scheduling": j[1], "rig": j[2], "seed": j[3]},
         "diagnosis_study.csv", "the paper's design diagnosed rung by rung (chapter 7)"),
    Kind("open-choices",
         (_names_or_none("--choices", tuple(OPEN_CHOICES), tuple(OPEN_CHOICES),
                 "the open choices screened (changed one at a time from the paper's design as "
                 "written)"),
          _names("--schedulings", OPEN_SCHEDULINGS, MAP_SCHEDULINGS,
                 "scheduling conventions of eq. (15)"),
          _names("--rigs", OPEN_RIGS, _RIG_NAMES, "rig variants"),
          _ints(SEEDS_OPTION, SCREEN_SEEDS, "the seeds every choice is screened on"),
          _names_or_none("--judge", JUDGED_CHOICES, tuple(OPEN_CHOICES),
                         "the choices judged on the ledger's seeds (none: no judged set)"),
          _ints("--judge-seeds", SEEDS, "the ledger's seeds the quoted choices are judged on")),
         lambda a: open_choice_jobs(a["--choices"], a["--schedulings"], a["--rigs"],
                                    a[SEEDS_OPTION], a["--judge"], a["--judge-seeds"]),
         lambda j: {"seeds": j[0], "choice": j[1], "scheduling": j[2], "rig": j[3],
                    "seed": j[4]},
         "open_choices.csv",
         "the paper's design with one open choice changed at a time, on every rig (chapter 7)"),
    Kind("mechanism",
         (_names("--rigs", MECHANISM_RIGS, _RIG_NAMES, "rig variants"),
          _ints(SEEDS_OPTION, MECHANISM_SEEDS, "seeds")),
         lambda a: [(r, s) for r in a["--rigs"] for s in a[SEEDS_OPTION]],
         lambda j: {"rig": j[0], "seed": j[1]}, "mechanism.csv",
         "eq. (15) and its fixed point on the rig's exact linearisation (chapter 7)"),
    Kind("fp-spread",
         (_names("--core-types", FP_CORE_TYPES, FP_CORE_TYPES,
                 "OpenBLAS kernel sets (own: the CPU's choice)"),
          _names("--designs", FP_DESIGNS, _DESIGN_NAMES, "designs"),
          _ints(SEEDS_OPTION, FP_SEEDS, "seeds (one job runs them all, in one process)")),
         lambda a: [(c, d, tuple(a[SEEDS_OPTION])) for c in a["--core-types"]
                    for d in a["--designs"]],
         lambda j: {"core_type": j[0], "design": j[1], "seeds": format_values(j[2])},
         "fp_spread.csv", "Table 1 under six sets of BLAS kernels (the reproduction notes)"),
]}


def axis_options():
    """Every axis option of any kind, with the kinds that have it: ``{option: [kind, ...]}``."""
    out = {}
    for kind in KINDS.values():
        for axis in kind.axes:
            out.setdefault(axis.option, []).append(kind.name)
    return out


def resolve(kind, given):
    """The values of every axis of ``kind`` (a :class:`Kind` or its name): ``given`` (a dict
    option -> the option's text) read, the defaults for the others. A ``ValueError`` names an
    option the kind has not, or a value it cannot take."""
    kind = KINDS[kind] if isinstance(kind, str) else kind
    axes = {a.option: a for a in kind.axes}
    for option in given:
        if option not in axes:
            raise ValueError(f"{option}: the {kind.name} study has no such axis (its axes: "
                             f"{', '.join(axes)})")
    values = {o: list(a.read(given[o], o)) if o in given else list(a.default)
              for o, a in axes.items()}
    if not kind.jobs(values):
        raise ValueError(f"{', '.join(given) or 'axes'}: no job left to run")
    return values


def format_values(values):
    """Axis values as an option's text: runs of whole numbers as ranges (``0-5,8``), ``none``
    for None (or for no values at all)."""
    values = list(values)
    if not values:
        return "none"
    if all(isinstance(v, int) and not isinstance(v, bool) for v in values):
        parts, start = [], 0
        for k in range(1, len(values) + 1):
            if k == len(values) or values[k] != values[k - 1] + 1:
                a, b = values[start], values[k - 1]
                parts.append(str(a) if a == b else f"{a}-{b}")
                start = k
        return ",".join(parts)
    return ",".join("none" if v is None else str(v) for v in values)


def command(kind_name, axes):
    """The ``study`` command that asks for these axes, as text (every axis spelt out)."""
    words = ["study", kind_name]
    for option, values in axes.items():
        words += [option, format_values(values)]
    return " ".join(shlex.quote(w) for w in words)
