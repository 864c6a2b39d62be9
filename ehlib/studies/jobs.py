"""The studies behind the book's statistics, each a baseline and two iterations per cell.

* The seed study (:func:`seed_study`): the paper's design, the paper's method with its structure
  chosen from data and the headline design, and the ablations of each, all on the same
  :data:`SEEDS`. Its rows are the evidence of the claims ledger (:mod:`ehlib.report.ledger`,
  ``data/claims.csv``).
* The baseline study (:func:`baseline_study`): the time-invariant baseline of Section 3 on the
  three profiles, per rig variant and seed (the claim that the error grows with the amplitude).
* The map of the paper's fixed-order design (:func:`order_map`): where it works, over its
  model order, identification revolutions, excitation, scheduling convention and the rig's noise.
* The learning band (:func:`band_job`).
* Table 1 under other sets of BLAS kernels (:func:`fp_job`, the reproduction notes).

Each study is a list of jobs, each a tuple that carries its own seed, and a function that turns
one job into its rows (``seed_job``, ``baseline_job``, ``map_job``, ``band_job``, ``fp_job``, and
:func:`ehlib.studies.jobs.variant_job`). ``python -m ehlib study KIND`` (:mod:`ehlib.studies.runs`) runs
them on the Dask engine (:mod:`ehlib.studies.engine`) and writes the files under ``data/``; the chapters
read those files, and tests rerun a cell of each against them. The seed study has one row per
(design, seed, stage): ``design, seed`` in front, then the columns of :func:`study_rows`.
"""
from __future__ import annotations

import io
import os
import signal
import subprocess
import sys
import warnings

import numpy as np
import pandas as pd

from ..core import ident, lifted, repetitive
from ..core.harmonics import band_rms_hz
from ..experiments.baseline import run_baseline
from ..experiments.exact import exact_model
from ..experiments.procedure import reproduce
from ..rig import cam
from ..rig.params import load_rig_parameters
from ..rig.simulator import Rig, simulate
from .engine import ONE_THREAD, map_rows
from ..experiments.designs import settings_text
from .kinds import (FP_COLUMNS, FP_CORE_TYPES, ITERATIONS, MAP_NOISE, OPEN_CHOICES, RUNGS,
                    SPECTRUM_BANDS_HZ, band_label)

#: How the studies' CSVs store a float: nine significant digits, enough for a spectral radius
#: a few millionths below 1 and for an error in µm to a thousandth of a nanometre.
FLOAT_FORMAT = "%.9g"


def csv_text(table):
    """A study's table as the committed CSVs hold it (:data:`FLOAT_FORMAT`), as text."""
    return table.to_csv(index=False, float_format=FLOAT_FORMAT)


def labelled(table, label):
    """``table`` with the columns of the dict ``label`` put in front (in order), each constant."""
    for key, value in reversed(list(label.items())):
        table.insert(0, key, value)
    return table


def _mean_rms_um(model, data, points=slice(None)):
    """Mean over ``points`` of the per-point RMS one-step prediction error (eq. 14), µm."""
    stats = ident.prediction_error_stats(model, data.delta_in, data.delta_x, data.period)
    return float(stats["rms"].iloc[points].mean() * 1e6)


def prediction_columns(rep):
    """The measurements of the models the claims ledger needs, one dict per stage of
    :meth:`~ehlib.experiments.procedure.Reproduction.table1` (NaN where a stage has none), in µm:

    * ``pe_periodic_um``, ``pe_lti_um``: the iteration's periodic model (its structure) and the
      time-invariant model of the same order, on the iteration's independent validation run
      (data neither was fitted to): mean over the period of each point's RMS one-step error
      (eq. 14); ``pe_periodic_nose_um``, ``pe_lti_nose_um`` the same over the points near the nose (:func:`ehlib.rig.cam.near_nose`);
    * ``pe_gap_point``: the point where the time-invariant model's error exceeds the periodic
      one's most, on the identification data (the paper's Figure 4; it finds j = 80);
    * ``pe_previous_um`` (iteration 2 on): the previous iteration's periodic model on this
      iteration's validation run; ``pe_refit_um``: a model of the previous iteration's structure
      fitted about this iteration's nominal (its identification data), on the same run. Their
      ratio is what the re-linearisation alone did, with the structure held fixed.
    """
    rows = [dict.fromkeys(("pe_periodic_um", "pe_lti_um", "pe_periodic_nose_um",
                           "pe_lti_nose_um", "pe_gap_point", "pe_previous_um", "pe_refit_um"),
                          float("nan"))]
    for k, it in enumerate(rep.iterations):
        fit, v = it.identification, it.validation
        row = {"pe_periodic_um": _mean_rms_um(fit.periodic, v),
               "pe_lti_um": _mean_rms_um(fit.lti, v),
               "pe_periodic_nose_um": _mean_rms_um(fit.periodic, v, cam.near_nose()),
               "pe_lti_nose_um": _mean_rms_um(fit.lti, v, cam.near_nose())}
        own = fit.prediction_errors()
        gap = own["time-invariant"]["rms"] - own["periodic"]["rms"]
        row["pe_gap_point"] = int(np.argmax(gap.to_numpy()))
        row["pe_previous_um"] = row["pe_refit_um"] = float("nan")
        if k:
            previous = rep.iterations[k - 1].identification.periodic
            du, dy = it.data.cycles(0, it.data.n_cycles)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", ident.PoorExcitationWarning)
                refit = ident.fit_periodic_arx(du, dy, it.data.period, previous.na, previous.nb,
                                               previous.delay, window=previous.window)
            row["pe_previous_um"] = _mean_rms_um(previous, v)
            row["pe_refit_um"] = _mean_rms_um(refit, v)
        rows.append(row)
    return rows


#: The scalings of the perturbed reference a study row keeps the result of (Figure 9): the
#: paper's design tries 25-100%, the open-choices study a grid down to 5%
#: (:data:`~ehlib.studies.kinds.FINE_SCALINGS`), as the columns of :func:`scaling_columns`
#: name them.
SCALINGS = (0.05, 0.1, 0.15, 0.25, 0.5, 0.75, 1.0)


def scaling_columns(rep):
    """Figure 9 per seed: for each stage, the full-reference RMS error (µm) on the rig of each
    scaling s of :data:`SCALINGS` the iteration ran (``rms_s5_um`` ... ``rms_s100_um``) and the
    RMS error of the scaled perturbed reference, Figure 9's own measure (``prms_s5_um`` ...),
    NaN where the scaling was not run or failed (and for the nominal and the learning design),
    and the size of the perturbed reference at s = 1, ``r - x_nom`` about the iteration's nominal
    (``gap_rms_um``, ``gap_max_um``): a scaling s of it is a deviation of s times that size."""
    tags = [round(100 * s) for s in SCALINGS]
    names = ([f"rms_s{t}_um" for t in tags] + [f"prms_s{t}_um" for t in tags]
             + ["gap_rms_um", "gap_max_um"])
    rows = [dict.fromkeys(names, float("nan"))]
    for it in rep.iterations:
        row = dict.fromkeys(names, float("nan"))
        gap = it.reference - it.data.x_nom
        row["gap_rms_um"] = float(np.sqrt(np.mean(np.square(gap)))) * 1e6
        row["gap_max_um"] = float(np.max(np.abs(gap))) * 1e6
        for run in it.runs:
            tag = round(100 * run.scaling)
            if f"rms_s{tag}_um" in row and not run.diverged:
                row[f"rms_s{tag}_um"] = run.full_metrics["rms"] * 1e6
                row[f"prms_s{tag}_um"] = run.perturbed_metrics["rms"] * 1e6
        rows.append(row)
    return rows


def mechanism_columns(rep):
    r"""What the normalisation of eq. (15) leaves of each iteration's model (issue 39), one dict
    per stage (NaN for the nominal and a design without eq. 15): ``dc_learning_gain``, the median
    over the points of the learning gain at DC, :math:`|B_j(1)|^2 / b_j`
    (:func:`ehlib.core.repetitive.point_learning_gains`), and ``b_ratio``, the median over the
    points of :math:`|B_j(1)| / \sum_i |b_{j,i}|` (its square root: how far each point's B
    cancels at DC)."""
    names = ("dc_learning_gain", "b_ratio")
    rows = [dict.fromkeys(names, float("nan"))]
    for it in rep.iterations:
        row = dict.fromkeys(names, float("nan"))
        if it.controller is not None:
            model = it.controller.model
            row["dc_learning_gain"] = float(np.median(repetitive.point_learning_gains(model)))
            row["b_ratio"] = float(np.median(np.abs(model.B.sum(axis=1))
                                             / np.abs(model.B).sum(axis=1)))
        rows.append(row)
    return rows


def study_rows(rep):
    """A reproduction as the studies store it: the rows of its Table 1
    (:meth:`~ehlib.experiments.procedure.Reproduction.table1`) with :func:`prediction_columns`,
    :func:`scaling_columns` and :func:`mechanism_columns` beside, ``certificate_radius``: a learning iteration's
    convergence certificate on the validation model (:func:`ehlib.core.learning.certificate`;
    NaN for the other stages and designs), and ``validation_plant_radius``: the validation
    model's own open-loop radius (:func:`ehlib.core.lifted.plant_radius`; above 1 it is no
    stand-in for the stable rig)."""
    table = rep.table1()
    extra = pd.concat([pd.DataFrame(prediction_columns(rep)),
                       pd.DataFrame(scaling_columns(rep)),
                       pd.DataFrame(mechanism_columns(rep))], axis=1)
    extra["certificate_radius"] = [float("nan")] + [
        float("nan") if it.certificate is None else float(it.certificate.radius)
        for it in rep.iterations]
    extra["validation_plant_radius"] = [float("nan")] + [
        lifted.plant_radius(it.validation_identification.periodic) for it in rep.iterations]
    return pd.concat([table.reset_index(drop=True), extra], axis=1)


def seed_job(job):
    """One cell of the seed study: ``(design, seed)`` -> its :func:`study_rows`, labelled."""
    design, seed = job
    rep = reproduce(seed=seed, iterations=ITERATIONS, design=design)
    return labelled(study_rows(rep), {"design": design, "seed": int(seed)})


# --------------------------------------------------------------------------------------------
# The baseline of Section 3 on the three profiles, per rig variant and seed

def baseline_job(job):
    """``(variant, seed)`` -> the baseline's table (:meth:`ehlib.experiments.baseline.Baseline.table`),
    one row a profile, labelled. The same run as every reproduction's baseline of that seed."""
    variant, seed = job
    table = run_baseline(seed=seed, variant=variant).table()
    return labelled(table, {"variant": variant, "seed": int(seed)})


# --------------------------------------------------------------------------------------------
# The map of the paper's fixed-order design

def map_job(job):
    """One run of the map: ``(cell, seed)`` -> Table 1 rows of the paper's design with the cell's
    settings, labelled with the cell's columns and the seed."""
    (order, revolutions, excitation_um, scheduling, noise), seed = job
    rep = reproduce(seed=seed, iterations=ITERATIONS, design="paper-output", order=order, window=0,
                    m_cycle=revolutions, scheduling=scheduling,
                    excitations=(excitation_um * 1e-6, excitation_um * 1e-6 / 3),
                    params=load_rig_parameters(**MAP_NOISE[noise]))
    table = rep.table1().drop(columns=["order", "scheduling"])     # the labels say them
    return labelled(table, {"order": order, "revolutions": revolutions,
                                   "excitation_um": excitation_um, "scheduling": scheduling,
                                   "noise": noise, "seed": int(seed)})


# --------------------------------------------------------------------------------------------
# The learning band of the headline design (chapter 8): the error against the band

def band_job(job):
    """One cell of the band study: ``(harmonics, seed)`` -> the Table 1 rows of the headline
    design with that band, labelled, and for each stage the input in force as a deviation from
    the baseline's: its RMS in each of :data:`SPECTRUM_BANDS_HZ` (µm), its RMS above the band
    learnt, its peak, and the main spool's peak travel over three revolutions (from the rig's
    insides, :func:`ehlib.rig.simulator.simulate`: what a spool position sensor would show)."""
    harmonics, seed = job
    rep = reproduce(seed=seed, iterations=ITERATIONS, design="learning", band=harmonics)
    table = labelled(rep.table1(), {"band": band_label(harmonics), "seed": int(seed)})
    ts = Rig(seed=0).sample_time
    base = rep.nominals[0].in_nom
    N = base.size
    f_band = np.inf if harmonics is None else (harmonics + 0.5) / (N * ts)
    accepted = {n.stage: n.in_nom for n in rep.nominals}
    rows, in_force = [], base
    for stage in table["stage"]:               # an iteration not accepted leaves the last one
        in_force = accepted.get(stage, in_force)
        d = in_force - base
        row = dict(zip([f"input_{lo}_{hi}_hz_um" for lo, hi in SPECTRUM_BANDS_HZ],
                       1e6 * np.array(band_rms_hz(d, ts, SPECTRUM_BANDS_HZ))))
        row["input_above_band_um"] = 1e6 * band_rms_hz(d, ts, [(f_band, np.inf)])[0] \
            if np.isfinite(f_band) else 0.0
        row["input_peak_um"] = 1e6 * float(np.max(np.abs(d)))
        record = simulate(np.tile(in_force, 3), seed=seed)
        row["spool_peak"] = float(np.max(np.abs(record.states[N:, 3])))
        rows.append(row)
    return pd.concat([table.reset_index(drop=True), pd.DataFrame(rows)], axis=1)


def band_set_job(job):
    """``(set, harmonics, seed)`` -> :func:`band_job` of ``(harmonics, seed)`` with the column
    ``set`` in front: ``"choice"`` (the seeds the band is chosen on) or ``"fresh"``."""
    set_name, harmonics, seed = job
    return labelled(band_job((harmonics, seed)), {"set": set_name})


# --------------------------------------------------------------------------------------------
# Table 1 under other sets of BLAS kernels: how far rounding moves the book's numbers

def fp_rows(design, seeds):
    """Table 1 (:data:`FP_COLUMNS`) of ``design`` on each of ``seeds``, labelled with the design
    and the seed, computed in this process (with whatever BLAS kernels it loaded)."""
    tables = [labelled(reproduce(seed=s, iterations=ITERATIONS, design=design).table1()[FP_COLUMNS],
                       {"design": design, "seed": int(s)}) for s in seeds]
    return pd.concat(tables, ignore_index=True)


def fp_job(job):
    """``(core_type, design, seeds)`` -> :func:`fp_rows` of ``design`` on ``seeds`` computed in a
    fresh process whose OpenBLAS runs the kernels ``core_type`` (one thread), with the column
    ``core_type`` in front. The child writes its rows as CSV, read back here as before.

    A ``RuntimeError`` when the child fails; a core type this CPU cannot run (SkylakeX needs
    AVX-512) stops it with an illegal instruction, and the error says so.
    """
    core, design, seeds = job
    if core not in FP_CORE_TYPES:
        raise ValueError(f"core_type: unknown {core!r}; known: {', '.join(FP_CORE_TYPES)}")
    env = dict(os.environ, **ONE_THREAD)
    env.pop("OPENBLAS_CORETYPE", None)
    if core != "own":
        env["OPENBLAS_CORETYPE"] = core
    code = ("import sys; from ehlib.studies.jobs import fp_rows; "
            f"fp_rows({design!r}, {[int(s) for s in seeds]!r}).to_csv(sys.stdout, index=False)")
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    if done.returncode == -signal.SIGILL:
        raise RuntimeError(f"core type {core}: this CPU cannot run its kernels (illegal "
                           "instruction); leave it out with --core-types")
    if done.returncode:
        last = (done.stderr.strip().splitlines() or ["no message"])[-1]
        raise RuntimeError(f"core type {core}: the process failed (status {done.returncode}: "
                           f"{last})")
    return labelled(pd.read_csv(io.StringIO(done.stdout)), {"core_type": core})


def fp_csv_text(table):
    """The table of :func:`fp_job` rows as ``data/fp_spread.csv`` holds it: rounded to four
    decimals (what the reproduction notes compare; last-bit differences do not show)."""
    return table.round(4).to_csv(index=False)


# --------------------------------------------------------------------------------------------
# The paper's claims on each rig variant

def variant_job(job):
    """One cell of the study: ``(variant, design, seed)`` -> the reproduction's
    :func:`ehlib.studies.jobs.study_rows` (Table 1 and the models' held-out prediction errors),
    labelled. ``python -m ehlib study variants`` runs every :data:`~ehlib.studies.kinds.VARIANTS` x
    :data:`~ehlib.studies.kinds.VARIANT_DESIGNS` x seed and writes ``data/variant_study.csv`` (one row per cell and
    stage)."""
    variant, design, seed = job
    rep = reproduce(seed=seed, iterations=2, design=design, variant=variant)
    return labelled(study_rows(rep), {"variant": variant, "design": design, "seed": int(seed)})


# --------------------------------------------------------------------------------------------
# The paper's design diagnosed rung by rung

def _fit_conditioning(it):
    """The per-point conditioning of an iteration's periodic least squares (eq. 13): the median
    and largest condition number over the points, and the median over the points of the
    standard error of B relative to B (norms over the coefficients of each point)."""
    model = it.identification.periodic
    du, dy = it.data.cycles(0, it.data.n_cycles)
    _, se_b = ident.periodic_standard_errors(model, du, dy)
    rel = np.linalg.norm(se_b, axis=1) / np.linalg.norm(model.B, axis=1)
    return (float(np.median(model.condition_numbers)), float(np.max(model.condition_numbers)),
            float(np.median(rel)))


def diagnosis_job(job):
    """One cell of the diagnosis: ``(rung, scheduling, rig, seed)`` -> the study rows of the
    paper's design (``paper-<scheduling>``) with the rung's settings
    (:data:`~ehlib.studies.kinds.RUNGS`) on the rig, labelled, with for each iteration the lifted
    radius of its controller on the rig's exact model about its nominal (``radius_exact``,
    eq. 16; the exact model with the design's orders and its own delay) and its fit's
    conditioning (``cond_median``, ``cond_max``, ``se_b_rel_median``)."""
    rung, scheduling, rig, seed = job
    rep = reproduce(seed=seed, iterations=ITERATIONS, design=f"paper-{scheduling}",
                    variant=rig, **RUNGS[rung])
    table = study_rows(rep)
    names = ("radius_exact", "cond_median", "cond_max", "se_b_rel_median")
    extra = [dict.fromkeys(names, float("nan"))]
    for it in rep.iterations:
        row = dict(zip(names[1:], _fit_conditioning(it)))
        row["radius_exact"] = float("nan")
        if it.controller is not None:
            m = it.identification.periodic
            exact, _ = exact_model(it.data.in_nom, variant=rig, na=m.na, nb=m.nb)
            row["radius_exact"] = lifted.lifted_stability(it.controller,
                                                          plant=exact).spectral_radius
        extra.append(row)
    table = pd.concat([table, pd.DataFrame(extra)], axis=1).drop(columns=["scheduling"])
    return labelled(table, {"rung": rung, "scheduling": scheduling, "rig": rig,
                            "seed": int(seed)})


# --------------------------------------------------------------------------------------------
# Many reproductions at once

def _reproduce_table(job):
    """One (label, kwargs) job of :func:`reproduce_many`: the Table 1 of that reproduction."""
    label, kwargs = job
    return labelled(reproduce(**kwargs).table1(), label)


def reproduce_many(jobs, client=None):
    """Table 1 of several reproductions, one row per (job, stage), in this process or on a Dask
    client.

    ``jobs`` is a list of ``(label, kwargs)``: ``label`` a dict of columns to put in front (e.g.
    ``{"variant": ..., "seed": ...}``), ``kwargs`` the arguments of :func:`reproduce`. Every job
    carries its own seed, so the result does not depend on where the jobs run (``client`` None:
    here, one after the other; a ``dask.distributed.Client``, e.g. from
    :func:`ehlib.studies.engine.connect`: on its workers).
    """
    return pd.concat(map_rows(_reproduce_table, jobs, client), ignore_index=True)




# --------------------------------------------------------------------------------------------
# The choices the paper leaves open, and the mechanism on the exact model

def open_choice_job(job):
    """One cell of the open-choices study: ``(seeds, choice, scheduling, rig, seed)`` -> the
    study rows of the paper's design as written (``paper-<scheduling>``) with the one choice of
    :data:`~ehlib.studies.kinds.OPEN_CHOICES` changed, on the rig, labelled, with ``settings``:
    the ``--set`` list that gives it (``python -m ehlib reproduce --design paper-<scheduling>
    --rig <rig> --seed <seed> <settings>`` reproduces the row)."""
    seeds, choice, scheduling, rig, seed = job
    overrides = OPEN_CHOICES[choice]
    rep = reproduce(seed=seed, iterations=ITERATIONS, design=f"paper-{scheduling}",
                    variant=rig, **overrides)
    table = study_rows(rep).drop(columns=["scheduling"])
    settings = " ".join(f"--set {s}" for s in settings_text(overrides))
    return labelled(table, {"seeds": seeds, "choice": choice, "scheduling": scheduling,
                            "rig": rig, "seed": int(seed), "settings": settings})


#: The loops of eq. (15) the mechanism study solves on the exact model: the paper's (scheduled,
#: Q of order 4), the time-invariant one on the model averaged over the period, and the
#: scheduled one without Q.
MECHANISM_LOOPS = ("scheduled", "averaged", "no Q")
#: The degrees m of B the mechanism study fits the exact model with (n = 18).
MECHANISM_DEGREES = (18, 17, 4)
#: The scaling of the perturbed reference it solves for: the paper's best, 50%.
MECHANISM_SCALING = 0.5


def mechanism_job(job):
    r"""One cell of the mechanism study: ``(rig, seed)`` -> one row per degree m of B
    (:data:`MECHANISM_DEGREES`), scheduling and loop (:data:`MECHANISM_LOOPS`), labelled.

    About the baseline's nominal of the seed (its steady state on the 11.4 mm cam), the rig's
    exact linearisation in the paper's per-point ARX form (n = 18, degree m, its own delay:
    :func:`ehlib.experiments.exact.exact_model`): ``delay``; ``dc_learning_gain`` and ``b_ratio``
    (medians over the points of :math:`|B_j(1)|^2/b_j` and :math:`|B_j(1)|/\sum|b_{j,i}|`, of
    the model the loop is designed on); the loop's fixed point for the perturbed reference
    ``0.5 (r - x_nom)`` on that model (:func:`ehlib.core.lifted.repetitive_fixed_point`: where
    the offline simulation ends), its error ``fixed_point_um`` (RMS) and ``fixed_point_share``
    (over the reference's RMS); and the loop's lifted radius on that model (eq. 16,
    ``radius``: whether the simulation gets there)."""
    rig, seed = job
    baseline = run_baseline(seed=seed, variant=rig)
    case = baseline.case(11.4)
    r_delta = MECHANISM_SCALING * (case.reference - case.x_nom)
    size = float(np.sqrt(np.mean(np.square(r_delta))))
    rows = []
    for m in MECHANISM_DEGREES:
        exact, _ = exact_model(case.in_nom, variant=rig, na=18, nb=m)
        averaged = ident.PeriodicARXModel.from_lti(exact.mean_model(), exact.period)
        for scheduling in ("output", "input"):
            loops = {"scheduled": (exact, 4), "averaged": (averaged, 4), "no Q": (exact, 0)}
            for name in MECHANISM_LOOPS:
                plant, q_order = loops[name]
                controller = repetitive.RepetitiveController(plant, q_order=q_order,
                                                             scheduling=scheduling)
                row = {"m": m, "scheduling": scheduling, "loop": name, "delay": plant.delay,
                       "dc_learning_gain": float(np.median(
                           repetitive.point_learning_gains(plant))),
                       "b_ratio": float(np.median(np.abs(plant.B.sum(axis=1))
                                                  / np.abs(plant.B).sum(axis=1))),
                       "radius": lifted.lifted_stability(controller).spectral_radius,
                       "reference_um": size * 1e6}
                try:
                    fp = lifted.repetitive_fixed_point(controller, r_delta)
                    row.update(fixed_point_um=fp.error_rms * 1e6,
                               fixed_point_share=fp.error_rms / size)
                except ValueError:
                    row.update(fixed_point_um=float("nan"), fixed_point_share=float("nan"))
                rows.append(row)
    return labelled(pd.DataFrame(rows), {"rig": rig, "seed": int(seed)})
