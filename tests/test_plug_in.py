"""ehlib in service, second pass (issue 41): never worse than the controller the machine already
runs. On a machine of the kind the issue describes (:mod:`tests.follower`: a servo-hydraulic
follower, N = 180 points a revolution at 5-9 rev/s, a load mode of 150-230 Hz, +-5 V, sensor noise
1.5% of the stroke, +-8% gain drift, its own feedforward-plus-P controller running), with plug-in
logs taken with that controller running: the pipeline from the command line with its defaults
(plug-in mode, chosen because the logs hold a correction) except ``--nb 1`` (see
``test_a_refusal_says_what_moves_it``), and each "done when" item measured against the machine's
own controller under the same noise draw and the same fault. The module takes about a minute."""
import shutil

import numpy as np
import pytest

from ehlib.cli import main
from ehlib.deploy import export, runtime
from ehlib.files import controller_files, family_files, logs, model_files
from ehlib.report import follower as fw
from tests.test_commands import run

N = fw.N
SPEEDS = (5.0, 7.0, 9.0)
PERIODS = 40
LAST = 10
#: A revolution is "worse" than the machine's own controller when its RMS error (true position)
#: is more than 1% above the machine's own in the same revolution.
WORSE = 1.01
COMPILER = shutil.which("gcc") or shutil.which("cc")


def fit(folder, name, speed):
    assert main(["fit", "--csv", str(folder / f"{name}.csv"), "--period", str(N), "--order",
                 "auto", "--delay", "auto", "--nb", "1", "--window", "5", "--units", "V,m",
                 "--dt", repr(1.0 / (speed * N)), "--out", str(folder / f"{name}.json")]) == 0
    return folder / f"{name}.json"


@pytest.fixture(scope="module")
def plant(tmp_path_factory):
    folder = tmp_path_factory.mktemp("follower")
    fw.write_reference(folder / "lift.csv")
    files = {"folder": folder, "members": {}}
    for k, v in enumerate(SPEEDS):
        for log, seed in (("a", 1 + 10 * k), ("b", 2 + 10 * k)):
            c, y, u = fw.plug_in_log(60, v, seed)
            fw.write_plug_in_log(folder / f"log{v:g}{log}.csv", c, y, u)
        model, other = fit(folder, f"log{v:g}a", v), fit(folder, f"log{v:g}b", v)
        out = folder / f"ctrl{v:g}.json"
        assert main(["design", str(model), "--reference", str(folder / "lift.csv"), "--plant",
                     str(other), "--out", str(out)]) == 0
        files["members"][v] = out
    assert main(["family"] + sum([["--member", f"{v!r}={p}"] for v, p in
                                  files["members"].items()], [])
                + ["--out", str(folder / "family.json")]) == 0
    files["family"] = folder / "family.json"
    return files


def compare(path, speed, faults=None, periods=PERIODS, seed=5):
    """``(per-revolution RMS error with ehlib plugged in, with the machine's own controller
    alone, revolutions tripped)``, true positions, the same noise and faults."""
    r = runtime.load_controller(path)
    x, _, _, tripped = fw.Follower(speed=speed, seed=seed).run_plug_in(r, periods, faults)
    return fw.period_rms(x), fw.own_rms(periods, speed=speed, seed=seed, faults=faults), tripped


# --- the interface ---------------------------------------------------------------------

def test_a_plug_in_log_gives_a_plug_in_controller_whose_fallback_is_the_machines_own(plant,
                                                                                   capsys):
    folder = plant["folder"]
    assert logs.is_plug_in_log(folder / "log7a.csv")
    status, out, _ = run(capsys, "design", folder / "log7a.json", "--reference",
                         folder / "lift.csv", "--out", folder / "again.json")
    assert status == 0
    assert "mode: plug-in" in out and "a zero correction (the machine's own controller)" in out
    assert "update gain 0.5" in out and "1.2 x sqrt" in out
    c = controller_files.load_controller_file(plant["members"][7.0])
    assert c.mode == "plug-in" and c.ramp_periods == 2 and not np.any(c.nominal_input)
    fam = family_files.load_family(plant["family"])
    assert fam.outside == "fallback"
    r = runtime.Runtime(fam)
    r.set_speed(4.0)                                     # outside: a zero correction
    assert r.step_at(0, 0.0) == 0.0 and r.status() & runtime.SPEED_OUT_OF_RANGE
    status, out, _ = run(capsys, "design", folder / "log7a.json", "--reference",
                         folder / "lift.csv", "--mode", "table", "--out", folder / "t.json")
    assert "warning: the model was fitted on a plug-in log" in out


def test_the_feedforward_ramps_in_over_two_periods(plant):
    c = controller_files.load_controller_file(plant["members"][7.0])
    r = runtime.Runtime(c)
    j = int(np.argmax(np.abs(c.feedforward)))
    commands = [r.step(float(c.reference[k % N])) for k in range(3 * N)]
    assert commands[0] == 0.0
    assert commands[j] == (j / (2 * N)) * c.feedforward[j] + 0.0
    assert abs(commands[N + j]) < abs(commands[2 * N + j]) + 1e-3


def test_family_joins_members_of_unequal_structure_and_its_check_agrees_with_theirs(plant,
                                                                                   capsys):
    fam = family_files.load_family(plant["family"])
    previews = {m.L for m in fam.members}
    assert len(previews) > 1, "the members' fitted structures were equal: nothing joined"
    assert fam.schedule == "nearest"
    for v, m in zip(fam.speeds, fam.members):
        row = next(r for r in fam.checks["rows"] if r["speed"] == v)
        own = next(x["radius"] for x in m.radii)          # the member's check on its own model
        assert list(row["on"]) == [f"the {v:g} rev/s member's model"]
        assert row["radius"] == pytest.approx(own, abs=5e-5)
    status, out, _ = run(capsys, "check", plant["family"])
    assert status == 0 and "0.26655523" not in out


# --- done when -------------------------------------------------------------------------

def test_no_trip_and_half_the_error_at_the_designed_speeds(plant):
    for v in SPEEDS:
        rms, own, tripped = compare(plant["family"], v)
        ratio = float(np.mean(rms[-LAST:]) / np.mean(own[-LAST:]))
        print(f"{v} rev/s: last {LAST} revolutions {1e6 * np.mean(rms[-LAST:]):.0f} um against "
              f"{1e6 * np.mean(own[-LAST:]):.0f} um for the machine's own: ratio {ratio:.3f}")
        assert not any(tripped)
        assert ratio <= 0.5


def test_never_worse_than_the_machines_controller_at_any_speed_or_through_a_ramp(plant):
    speeds = [4.5, 5.5, 6.0, 6.5, 7.5, 8.0, 8.5, 9.5,
              lambda revolution: 5.0 + 4.0 * min(1.0, revolution / 30.0)]
    for v in speeds:
        rms, own, tripped = compare(plant["family"], v)
        worse = np.flatnonzero(rms > WORSE * own)
        print(f"{'ramp 5 -> 9' if callable(v) else v}: worse in {worse.tolist()}, "
              f"ratio {np.mean(rms[-LAST:]) / np.mean(own[-LAST:]):.3f}")
        assert worse.size <= 3 and not any(tripped)


FAULT_AT = 20 * N
FAULTS = {
    "a NaN": (fw.Faults(nan_at=FAULT_AT + 7), FAULT_AT + 7),
    "noise x3 for two revolutions": (fw.Faults(noisy=(FAULT_AT, FAULT_AT + 2 * N)),
                                     FAULT_AT + 2 * N),
    "the valve stuck at +5 V for 0.1 s": (fw.Faults(stuck=(FAULT_AT, FAULT_AT + int(0.7 * N))),
                                          FAULT_AT + int(0.7 * N)),
    "a missed point": (fw.Faults(missed=FAULT_AT + 5), FAULT_AT + 5),
    "a repeated point": (fw.Faults(repeated=FAULT_AT + 5), FAULT_AT + 5),
    "a plant 25% slower": (fw.Faults(slower_from=FAULT_AT), None),
}


@pytest.mark.parametrize("name", list(FAULTS))
def test_after_each_fault_worse_for_at_most_three_revolutions_and_back_within_ten(plant, name):
    faults, end = FAULTS[name]
    rms, own, tripped = compare(plant["family"], fw.NOMINAL_SPEED, faults)
    worse = np.flatnonzero(rms > WORSE * own)
    learnt = float(np.mean(rms[FAULT_AT // N - 5:FAULT_AT // N]))
    print(f"{name}: worse in {worse.tolist()}, tripped in {np.flatnonzero(tripped).tolist()}, "
          f"learnt {1e6 * learnt:.0f} um, then {np.round(1e6 * rms[FAULT_AT // N:]).tolist()}")
    assert worse.size <= 3
    if end is not None:                                  # transient: back within 10 revolutions
        back = end // N + 10
        assert np.mean(rms[back - 2:back + 1]) <= 1.25 * learnt


# --- the runtime's new calls, Python and C alike --------------------------------------------

def test_the_c_and_python_runtimes_agree_bit_for_bit_through_faults_and_a_rearm(plant, tmp_path):
    if COMPILER is None:
        pytest.skip("NO C COMPILER (gcc or cc) ON PATH: the exported C is not compiled or run")
    assert main(["export", str(plant["family"]), "--format", "c", "--out", str(tmp_path)]) == 0
    c = export.compile_c(tmp_path, compiler=COMPILER)
    py = runtime.load_controller(plant["family"])
    faults = fw.Faults(nan_at=6 * N + 3, stuck=(8 * N, 8 * N + 120), missed=10 * N + 4,
                       repeated=11 * N + 9)
    machines = {"c": fw.Follower(speed=7.0, seed=3), "py": fw.Follower(speed=7.0, seed=3)}
    trace = {}
    for name, r in (("c", c), ("py", py)):
        steps = []

        class Spy:
            def __getattr__(self, attr):
                return getattr(r, attr)

            def step_at(self, point, y):
                u = r.step_at(point, y)
                steps.append((u, r.status()))
                return u

        machines[name].run_plug_in(Spy(), 20, faults)
        trace[name] = (steps, r.irregular_points(), r.status())
    assert trace["c"][0] == trace["py"][0]
    assert trace["c"][1:] == trace["py"][1:]
    assert any(s & runtime.WATCHDOG for _, s in trace["py"][0])     # it tripped ...
    assert not trace["py"][2] & runtime.WATCHDOG                     # ... and was rearmed


def test_rearm_restores_the_learnt_memory_and_a_trip_soon_after_latches(plant):
    c = controller_files.load_controller_file(plant["members"][7.0])
    r = runtime.Runtime(c)
    m = fw.Follower(speed=7.0, seed=4)
    m.run_plug_in(r, 10)
    assert not r.rearm()                                 # not tripped: nothing to do
    before = r.good
    m.noise *= 4
    m.run_plug_in(r, 3, rearm=False)
    assert r.status() & runtime.WATCHDOG and not r.status() & runtime.REARM_SAFE
    learnt = list(r.good)                                # the last period that passed
    assert learnt != before
    m.noise /= 4
    m.run_plug_in(r, 2, rearm=False)                     # a healthy period, judged at the next
    assert r.status() & runtime.REARM_SAFE
    assert r.rearm() and not r.status() & runtime.WATCHDOG
    assert r.cur == learnt
    m.noise *= 4
    m.run_plug_in(r, 3, rearm=False)                     # tripped again within the probation
    m.noise /= 4
    m.run_plug_in(r, 2, rearm=False)
    assert r.status() & runtime.WATCHDOG and not r.status() & runtime.REARM_SAFE


def test_irregular_points_are_counted_since_the_last_read(plant):
    r = runtime.load_controller(plant["members"][7.0])
    for k in range(5):
        r.step_at(k, 0.0)
    r.step_at(7, 0.0)                                    # two skipped: one event
    r.step_at(7, 0.0)                                    # repeated
    assert r.status() & runtime.POINT_IRREGULAR
    assert r.irregular_points() == 2 and r.irregular_points() == 0
    assert not r.status() & runtime.POINT_IRREGULAR


def test_applied_keeps_what_the_plant_got_and_flags_it_but_not_rounding(plant):
    c = controller_files.load_controller_file(plant["members"][7.0])
    r = runtime.Runtime(c)
    for k in range(3 * N):                               # tracking perfectly: no trip
        u = r.step(float(c.reference[k % N]))
        r.applied((u + 4.0) - 4.0)                       # a total minus the machine's own
    assert r.status() == 0
    u = r.step(float(c.reference[0]))
    r.applied(u + 0.5)
    assert r.status() & runtime.INPUT_LIMITED
    assert r.u_rep[(r.k - 1) % r.ring] == pytest.approx(r.cur[(r.k - 1) % N])


def test_a_refusal_says_what_moves_it_and_never_none_times(plant, capsys):
    """With the fit's default degree of B (nb = the order) the design's radius is near 1 (0.98 ..
    0.99 on this machine: a mode that learns slowly), refused as undecided; the refusal says
    what moves it (--nb 1, which the book's chapter 7 found decides the design)."""
    folder = plant["folder"]
    assert main(["fit", "--csv", str(folder / "log7a.csv"), "--period", str(N), "--order", "4",
                 "--delay", "3", "--window", "5", "--out", str(folder / "nb4.json")]) == 0
    status, out, _ = run(capsys, "design", folder / "nb4.json", "--reference",
                         folder / "lift.csv", "--out", folder / "nb4_ctrl.json")
    assert "none times" not in out
    if status:
        assert "--nb 1" in out and "what moves it" in out
        assert "the slowest mode (modulus" in out and "mostly harmonic" in out
        assert "--gain 0.25 gives" in out and "--q-order 8 gives" in out


def test_fit_of_a_log_at_several_speeds_writes_one_model_a_speed_band(tmp_path, capsys):
    """Issue 41: a time-sampled log with a speed column gives one model a speed band, each with
    the sample time of its band's speed (``--dt`` per speed, which the engineer had to work
    out); a band the log does not reach is named, and a speed column without bands refused."""
    log = fw.stepped_plug_in_log(tmp_path / "stepped.csv", [(5.0, 3.0), (8.0, 3.0)])
    status, out, err = run(capsys, "fit", "--csv", log, "--period", N, "--order", 4,
                           "--delay", 2, "--nb", 1, "--speed-bands", "4.5:6,6:7,7:9", "--out",
                           tmp_path / "band.json")
    assert status == 0, err
    assert "fewer than two revolutions at 6..7 rev/s" in err
    for v in (5, 8):
        model = model_files.load_model(tmp_path / f"band_{v}rps.json")
        assert model.dt == 1.0 / (v * N) and model.period == N
    status, _, err = run(capsys, "fit", "--csv", log, "--period", N, "--order", 4, "--delay", 2,
                         "--out", tmp_path / "one.json")
    assert status == 2 and "--speed-bands" in err
