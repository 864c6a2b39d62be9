"""The in-service checks over seeds: issue 41's "done when", measured on the follower
(:mod:`ehlib.report.follower`) for each of the seeds :data:`SEEDS` (disjoint from the tests' and
chapter 11's), with the settings of the tests for every seed: plug-in logs of 60 revolutions at
5, 7 and 9 rev/s taken with the machine's own controller running, ``fit --order auto --delay
auto --nb 1 --window 5 --dt 1/(v N)``, ``design`` with the second log's model as ``--plant``
and every other setting its default, ``family`` of the three. A seed draws the logs' noise and
excitation and the runs' noise.

Each row is one run of 40 revolutions against the machine's own controller under the same noise and
fault: at the designed speeds, at the speeds between and beyond them and through a 5 -> 9 rev/s
ramp, and after each fault at each designed speed (at revolution 20). Columns: ``seed``,
``condition``, ``speed`` (rev/s; NaN for the ramp), ``own_um`` and ``plugged_um`` (the RMS error of
the true position over the last 10 revolutions, µm), ``ratio``, ``worse`` (revolutions more than 1%
above the machine's own), ``trips`` (revolutions ended tripped), ``learnt_um`` and ``back_um`` (a
transient fault's 5 revolutions before it, and the 3 ending 10 revolutions after its end),
``healthy_back_um`` (those 3 revolutions of the run without the fault, at the same speed and seed:
the gain's drift moves the error from revolution to revolution, so "back to the learnt" is judged
against it; ``back_ratio`` is their ratio), ``radius`` (a designed speed's member: the largest
lifted radius its design found, on its model and on ``--plant``) and ``refused`` (a member the
design refused: no runs).

``.venv/bin/python scripts/service_study.py`` writes ``data/service_study.csv`` (about ten
minutes on two cores); ``tests/test_service_study.py`` reruns one seed against it.
"""
import pathlib
import sys
import tempfile
import warnings
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pandas as pd

from ehlib.cli import commands
from ehlib.report import follower as fw

ROOT = pathlib.Path(__file__).resolve().parents[1]
OUT = ROOT / "data" / "service_study.csv"
SEEDS = tuple(range(300, 320))
SPEEDS = (5.0, 7.0, 9.0)
BETWEEN = (4.5, 5.5, 6.0, 6.5, 7.5, 8.0, 8.5, 9.5)
PERIODS, LAST, FAULT_REVOLUTION = 40, 10, 20
WORSE = 1.01                      # as tests/test_plug_in.py: 1% above the machine's own
COLUMNS = ["seed", "condition", "speed", "own_um", "plugged_um", "ratio", "worse", "trips",
           "learnt_um", "back_um", "healthy_back_um", "back_ratio", "radius", "refused"]


def faults(speed):
    """The faults of the tests at revolution :data:`FAULT_REVOLUTION` at ``speed``: ``{name:
    (Faults, the sample the fault ends, None for a lasting one)}``; the valve stuck for 0.1 s
    is 0.1 v N samples."""
    at, n = FAULT_REVOLUTION * fw.N, fw.N
    stuck = int(round(0.1 * speed * n))
    return {"a NaN": (fw.Faults(nan_at=at + 7), at + 7),
            "noise x3 for two revolutions": (fw.Faults(noisy=(at, at + 2 * n)), at + 2 * n),
            "the valve stuck at +5 V for 0.1 s": (fw.Faults(stuck=(at, at + stuck)), at + stuck),
            "a missed point": (fw.Faults(missed=at + 5), at + 5),
            "a repeated point": (fw.Faults(repeated=at + 5), at + 5),
            "a plant 25% slower": (fw.Faults(slower_from=at), None)}


def _run(family, seed, condition, speed, fault=None, end=None, healthy=None):
    r = fw.load_controller(family)
    x, _, _, tripped = fw.Follower(speed=speed, seed=seed).run_plug_in(r, PERIODS, fault)
    plugged, own = fw.period_rms(x), fw.own_rms(PERIODS, speed=speed, seed=seed, faults=fault)
    row = {"seed": seed, "condition": condition,
           "speed": np.nan if callable(speed) else float(speed),
           "own_um": 1e6 * float(own[-LAST:].mean()),
           "plugged_um": 1e6 * float(plugged[-LAST:].mean()),
           "worse": int(np.sum(plugged > WORSE * own)), "trips": int(sum(tripped)),
           "learnt_um": np.nan, "back_um": np.nan, "healthy_back_um": np.nan,
           "back_ratio": np.nan, "radius": np.nan, "refused": ""}
    row["ratio"] = row["plugged_um"] / row["own_um"]
    if fault is not None:
        row["learnt_um"] = 1e6 * float(plugged[FAULT_REVOLUTION - 5:FAULT_REVOLUTION].mean())
        if end is not None:
            back = end // fw.N + 10
            row["back_um"] = 1e6 * float(plugged[back - 2:back + 1].mean())
            row["healthy_back_um"] = 1e6 * float(healthy[back - 2:back + 1].mean())
            row["back_ratio"] = row["back_um"] / row["healthy_back_um"]
    return row, plugged


def trial(seed):
    """Every row of one seed (module docstring)."""
    with tempfile.TemporaryDirectory() as tmp, warnings.catch_warnings():
        warnings.simplefilter("ignore")
        folder = pathlib.Path(tmp)
        fw.write_reference(folder / "lift.csv")
        members, refused, radius = [], [], {}
        for k, v in enumerate(SPEEDS):
            models = []
            for log in (1, 2):
                path = folder / f"log{v:g}_{log}.csv"
                fw.write_plug_in_log(path, *fw.plug_in_log(60, v, 10 * seed + 2 * k + log))
                models.append(commands.fit(path, fw.N, "auto", "auto", path.with_suffix(".json"),
                                           nb=1, window=5, dt=1.0 / (v * fw.N)).path)
            done = commands.design(models[0], folder / "lift.csv", folder / f"c{v:g}.json",
                                   plant=models[1])
            members.append((v, done.path))
            radius[v] = max(r.value for r in done.radii)
            if not done.accepted:
                refused.append(f"{v:g} rev/s: {done.reason[:80]}")
        if refused:
            return [{"seed": seed, "condition": "designed", "refused": "; ".join(refused)}]
        family = folder / "family.json"
        commands.family(members, family)
        rows, healthy = [], {}
        for v in SPEEDS:
            row, healthy[v] = _run(family, seed, "designed", v)
            rows.append(dict(row, radius=radius[v]))
        rows += [_run(family, seed, "between", v)[0] for v in BETWEEN]
        rows.append(_run(family, seed, "ramp 5 -> 9", lambda revolution: 5.0 + 4.0 * min(
            1.0, revolution / 30.0))[0])
        for v in SPEEDS:
            for name, (fault, end) in faults(v).items():
                rows.append(_run(family, seed, name, v, fault, end, healthy[v])[0])
        return rows


def main(seeds=SEEDS, out=OUT, workers=2):
    with ProcessPoolExecutor(workers) as pool:
        rows = [row for rows in pool.map(trial, seeds) for row in rows]
    table = pd.DataFrame(rows).reindex(columns=COLUMNS)
    table.to_csv(out, index=False, float_format="%.6g")
    print(f"wrote {out}: {len(table)} rows, seeds {seeds[0]}..{seeds[-1]}")
    return table


if __name__ == "__main__":
    main(workers=int(sys.argv[1]) if len(sys.argv) > 1 else 2)
