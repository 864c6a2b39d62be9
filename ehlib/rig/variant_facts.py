"""Facts of the rig variants: what each named build (``data/rig_variants.csv``) is, in numbers.

The variants themselves are data, loaded by :func:`ehlib.rig.params.load_rig_parameters` (``variant=``)
and listed by ``python -m ehlib rigs``. This module measures them, for the system description and
the comparison of builds (not for algorithms, which see only :class:`ehlib.Rig`):

* :func:`linear_facts` -- from the parameters and the linearisation at rest: the oil-column mode
  and the other modes of P_o'(s), the loop velocity constant, the inner loop's margins and speed,
  ``|P_o|`` at the cam harmonics, and what the 11.4 mm cam asks of the load and the valve;
* :func:`physics_run` -- the load pressure and spool travel over a revolution of a periodic
  input (the baseline's facts, :func:`ehlib.studies.jobs.variant_study.baseline_facts`, run it with
  the baseline's steady-state input).

Everything is returned as plain dicts of floats (lists for per-harmonic values), in SI units unless
the key says otherwise (``_hz``, ``_deg``, ``_db``, ``_um``, ``_lpm``; pressures relative to the
supply pressure, spool travel relative to its stop).
"""
from __future__ import annotations

import math

import numpy as np

from .. import _libm
from . import cam, inner_loop
from .modes import named_poles
from .params import load_rig_parameters, rig_variants, variant_overrides
from .simulator import simulate

#: The state groups of :data:`ehlib.rig.hydraulics.STATE_NAMES` that name a mode of the linearisation.
_LABELS = {"coil": "torque-motor coil (current loop)",
           "pilot stage": "pilot stage (torque motor and flapper, with the feedback wire)",
           "spool": "main spool (first-order loop of the feedback wire)",
           "oil column": "oil column (hydraulic mode: mass on the oil springs)",
           "common-mode pressure": "common-mode chamber pressure (leakage and valve null flows)",
           "position loop": "position loop of the analog proportional controller (about K_v)"}
HARMONICS = tuple(range(1, 11))     # cam harmonics: 10 Hz each (200 samples at 2 kHz)
CAM_PEAK = 11.4e-3                  # the profile the load is sized on, m
ON_STOP = 1e-3                      # a spool within 0.1% of its travel of the stop is on it


def names():
    """The variant names, in the order of ``data/rig_variants.csv``."""
    return list(rig_variants())


def hydraulic_frequency(params):
    """Oil-column natural frequency at the centre, w_h = sqrt(4 beta A^2 / (V_t M)), rad/s.

    V_t = 2 (V_dead + A x_half) is the total oil volume of both chambers with the piston centred
    (Merritt eq. 6-11 for a symmetric actuator); the load is the moving mass alone.
    """
    area = params["piston_area"]
    v_total = 2.0 * (params["dead_volume"] + area * params["half_stroke"])
    return math.sqrt(4.0 * params["bulk_modulus"] * area * area / (v_total * params["moving_mass"]))


def velocity_constant(params):
    """Loop velocity constant of the analog proportional loop, K_v = k_amp k_p k_x K_q / A, 1/s.

    K_q = Q_r sqrt((p_s - p_T) / dp_r) is the valve's flow gain at null per unit of rated spool
    travel (rated flow Q_r at the rated total drop dp_r, half the supply across each land), and
    the current-to-spool gain of the two-stage valve is 1 at DC.
    """
    k_q = params["valve_rated_flow"] * math.sqrt(
        (params["supply_pressure"] - params["tank_pressure"]) / params["valve_rated_drop"])
    return (params["amplifier_gain"] * params["proportional_gain"] * params["sensor_gain"] * k_q
            / params["piston_area"])


def modes(params):
    """The modes of P_o'(s) at rest (the design model, without the Coulomb term), a list of dicts.

    Each pole is named by the states it lives in (:func:`ehlib.rig.modes.named_poles`, participation
    factors): ``mode`` (what it is, in words), ``frequency_hz`` (``|lambda| / 2 pi``), ``damping``
    (``-Re lambda / |lambda|``) and ``pole`` (complex, 1/s); one entry per real pole or complex pair,
    slowest first.
    """
    table = named_poles(inner_loop.linearize(dict(params, coulomb_friction=0.0)))
    return [{"mode": _LABELS[row.mode], "frequency_hz": float(row.frequency_hz),
             "damping": float(row.damping), "pole": complex(row.pole)}
            for row in table.itertuples()]


def cam_demand(params, peak=CAM_PEAK):
    """What tracking the cam exactly asks of the actuator, quasi-statically (plain dict).

    From the profile's velocity v and acceleration a (:func:`ehlib.rig.cam.derivatives`): the load
    pressure p_L = (M a + b v + F_c tanh(v / v_c)) / A, the flow A v, and the spool opening the
    orifice law needs for that flow, ``x_s = (A |v| / Q_r) sqrt(dp_r / (p_s - p_L sign v))`` (both
    lands, meter-in and meter-out, carry the same drop). ``nose_load`` is ``|p_L| / p_s`` at the nose
    (v = 0, the largest deceleration), the number the sizing rule of 2/3 applies to.
    """
    r = cam.reference(peak)
    v, a = cam.derivatives(r, params["sample_time"])
    area, ps = params["piston_area"], params["supply_pressure"]
    p_load = (params["moving_mass"] * a + params["viscous_friction"] * v
              + params["coulomb_friction"] * _libm.tanh(v / params["coulomb_velocity"])) / area
    drop = np.maximum(ps - params["tank_pressure"] - p_load * np.sign(v), 1e3)
    spool = area * np.abs(v) / params["valve_rated_flow"] * np.sqrt(params["valve_rated_drop"]
                                                                    / drop)
    nose = int(np.argmax(r))
    return {"peak_velocity": float(np.abs(v).max()),
            "peak_flow_lpm": float(area * np.abs(v).max() * 6e4),
            "nose_acceleration": float(a[nose]),
            "nose_load": float(abs(p_load[nose]) / ps),
            "peak_load": float(np.abs(p_load).max() / ps),
            "spool_demand": float(spool.max()) / params["spool_travel_limit"]}


def physics_run(in_period, params, seed, revolutions=4):
    """Load pressure and spool travel over the last of ``revolutions`` of a periodic input."""
    n = in_period.size
    rec = simulate(np.tile(in_period, revolutions), seed=seed, params=params)
    s = rec.states[-n:]
    p_s = rec.p_s[-n:]
    p_load = (s[:, 4] - s[:, 5]) / p_s
    limit = params["spool_travel_limit"]
    nose = int(np.argmax(s[:, 7]))
    return {"nose_index": nose,
            "nose_load": float(abs(p_load[nose])),
            "peak_load": float(np.abs(p_load).max()),
            "peak_chamber_pressure": float(np.max(s[:, 4:6]) / params["supply_pressure"]),
            "spool_peak": float(np.abs(s[:, 3]).max() / limit),
            "spool_on_stop": float(np.mean(np.abs(s[:, 3]) >= limit * (1 - ON_STOP))),
            "cavitating": float(np.mean(np.min(s[:, 4:6], axis=1)
                                        <= params["cavitation_pressure"] + 1e3))}


def linear_facts(name, seed=0):
    """The linear facts of the rig variant ``name`` (plain dict; see the module docstring).

    Keys: ``variant``, ``description``, ``overrides`` (SI); ``hydraulic_frequency_hz`` (the
    formula of :func:`hydraulic_frequency`); ``modes`` (:func:`modes`), with the oil column's
    ``oil_column_frequency_hz`` and ``oil_column_damping`` from the linearisation; the loop
    velocity constant ``velocity_constant`` (1/s, :func:`velocity_constant`), the slow pole it
    sets in the linearisation (``position_pole``, 1/s) and the stability limit 2 zeta_h w_h
    (``velocity_limit``, 1/s, Merritt sec. 7.2); the inner loop's margins and speed
    (:func:`ehlib.rig.inner_loop.loop_margins`, keys prefixed ``inner_``); ``po_harmonics`` and
    ``po_phase_deg``, ``|P_o|`` and its phase at the cam harmonics 1..10 (10..100 Hz); the quasi-static
    demand of the 11.4 mm cam (:func:`cam_demand`, prefixed ``cam_``); and, from a run of the
    physics with the 11.4 mm cam itself as ``in_xam`` (the inner loop alone, without repetitive
    control: the piston lags the cam by some milliseconds), the load pressure at the piston's peak
    and over the revolution and the spool travel (prefixed ``cam_input_``).
    """
    params = load_rig_parameters(variant=name)
    facts = {"variant": name, "description": rig_variants()[name],
             "overrides": variant_overrides(name),
             "hydraulic_frequency_hz": hydraulic_frequency(params) / (2 * np.pi)}
    facts["modes"] = modes(params)
    oil = [m for m in facts["modes"] if m["mode"].startswith("oil column")]
    slow = [m for m in facts["modes"] if m["mode"].startswith("position loop")]
    if oil:
        facts["oil_column_frequency_hz"] = oil[0]["frequency_hz"]
        facts["oil_column_damping"] = oil[0]["damping"]
        facts["velocity_limit"] = -2.0 * oil[0]["pole"].real
    facts["velocity_constant"] = velocity_constant(params)
    if slow:
        facts["position_pole"] = -slow[0]["pole"].real
    for key, value in inner_loop.loop_margins(params).items():
        facts["inner_" + key] = value
    response = inner_loop.frequency_response(
        inner_loop.inner_plant(params),
        [h / (cam.N_DEFAULT * params["sample_time"]) for h in HARMONICS])
    facts["po_harmonics"] = [float(x) for x in _libm.cabs(response)]
    facts["po_phase_deg"] = [float(x) for x in np.degrees(np.unwrap(_libm.angle(response)))]
    for key, value in cam_demand(params).items():
        facts["cam_" + key] = value
    run = physics_run(cam.reference(CAM_PEAK), params, seed)
    for key, value in run.items():
        facts["cam_input_" + key] = value
    return facts
