"""The rig variants' facts with the Section 3 baseline (the book's rig-variants chapter).

* :func:`baseline_facts` -- the Section 3 baseline on the three cams (max error growth) and, from
  a run of the physics with its steady-state input, the load pressure and spool travel while the
  piston tracks the 11.4 mm cam;
* :func:`facts_table` -- those and the linear facts (:func:`ehlib.rig.variant_facts.linear_facts`),
  one row a variant.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from ..experiments.baseline import run_baseline
from ..rig.params import load_rig_parameters
from ..rig.variant_facts import HARMONICS, linear_facts, names, physics_run


def baseline_facts(name, seed=0):
    """The Section 3 baseline on the variant ``name`` and the load while it tracks (plain dict).

    ``table``: one dict per cam (``amplitude_mm``, ``max_error_um``, ``rms_error_um``,
    ``nonrepeatable_rms_um``) from :func:`ehlib.experiments.baseline.run_baseline` (``seed``);
    ``growth``: the 11.4 mm max error over the 9.6 mm one (the paper's is 2.3). Then a run of the
    physics with the 11.4 mm case's steady-state input ``in_nom``, the piston now tracking the
    cam: at the piston's peak, ``tracked_nose_load`` (``|p_A - p_B| / p_s``), and over the revolution
    ``tracked_peak_load``, ``tracked_peak_chamber_pressure`` (relative to supply: above 1 when the
    decelerating mass pressurises the meter-out chamber), ``tracked_spool_peak`` (relative to the
    stop), ``tracked_spool_on_stop`` (fraction of the samples that start with the spool within
    0.1% of its stop: the physics clamps it there within the sample) and ``tracked_cavitating``
    (fraction with a chamber at the cavitation floor).
    """
    params = load_rig_parameters(variant=name)
    result = run_baseline(seed=seed, params=params)
    table = result.table()
    rows = [{k: float(v) for k, v in row.items()} for row in table.to_dict("records")]
    by_amp = {round(r["amplitude_mm"], 3): r for r in rows}
    facts = {"variant": name, "seed": seed, "table": rows,
             "growth": by_amp[11.4]["max_error_um"] / by_amp[9.6]["max_error_um"]}
    run = physics_run(result.case(11.4).in_nom, params, seed)
    for key, value in run.items():
        facts["tracked_" + key] = value
    return facts


def facts_table(variants=None, baseline=True, seed=0):
    """:func:`linear_facts` (and :func:`baseline_facts`) of ``variants`` (default all), one row a
    variant: a ``pandas.DataFrame`` of the scalar facts, the harmonics as ``po_h1`` .. ``po_h10``
    and the baseline's max errors as ``max_error_<amplitude>_um``."""
    rows = []
    for name in names() if variants is None else variants:
        facts = linear_facts(name, seed=seed)
        row = {k: v for k, v in facts.items() if np.isscalar(v)}
        for h, value in zip(HARMONICS, facts["po_harmonics"]):
            row[f"po_h{h}"] = value
        if baseline:
            base = baseline_facts(name, seed=seed)
            for r in base["table"]:
                row[f"max_error_{r['amplitude_mm']:g}_um"] = r["max_error_um"]
                row[f"rms_error_{r['amplitude_mm']:g}_um"] = r["rms_error_um"]
            row.update({k: v for k, v in base.items() if np.isscalar(v) and k != "variant"})
        rows.append(row)
    return pd.DataFrame(rows).set_index("variant")


def with_study_medians(facts, baseline_study):
    """``facts`` (:func:`facts_table`) with the baseline's figures as the medians over the seeds
    of ``baseline_study`` (``data/baseline_study.csv``: findings, where a table of one seed's run
    gives one draw): ``max_error_<a>_um``, ``rms_error_<a>_um`` and ``growth`` (the median over
    the seeds of the 11.4 mm max error over the 9.6 mm one)."""
    out = facts.copy()
    for variant, g in baseline_study.groupby("variant"):
        if variant not in out.index:
            continue
        by = g.pivot_table(index="seed", columns="amplitude_mm", values="max_error_um")
        for amplitude, rows in g.groupby("amplitude_mm"):
            out.loc[variant, f"max_error_{amplitude:g}_um"] = float(rows.max_error_um.median())
            out.loc[variant, f"rms_error_{amplitude:g}_um"] = float(rows.rms_error_um.median())
        out.loc[variant, "growth"] = float((by[max(by.columns)] / by[min(by.columns)]).median())
    return out
