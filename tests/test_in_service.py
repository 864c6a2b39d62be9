"""ehlib on a machine in service (issue 35), on a machine of our own like the one the issue
describes (:mod:`tests.engine_valve`: a camless engine-valve actuator, 240 encoder points a
revolution, a third-order plant whose gain varies +-40% along the cycle, a mode moving between
180 and 260 Hz, a two-point delay, a +-7 V input limit, 2% sensor noise, 10% gain drift over a
run). Each finding of the issue has a test that fails on the behaviour found, and each "done
when" item a test that measures it. The module takes about a minute (four designs, each with
its range of plant change, and the instrumental-variable structure search)."""
import json
import shutil

import numpy as np
import pytest

from ehlib.cli import main
from ehlib.core import lifted, repetitive, robustness
from ehlib.deploy import export, runtime
from ehlib.files import controller_files, csv_tables, logs, model_files
from tests import engine_valve as ev
from tests.test_commands import run

N = ev.N
SLOW_SPEED, FAST_SPEED = 4000.0 / 300, 4000.0 / 200      # the N = 300 and N = 200
MIDDLE = ev.SPEED                                          # between them: N = 240
PERIODS = 40                                               # a closed-loop run
LAST = 10                                                  # periods the figures average
RATE_POINTS = ev.RATE                                      # points a second at the nominal speed
COMPILER = shutil.which("gcc") or shutil.which("cc")


def write_reference(path):
    path.write_text("reference\n" + "\n".join(map(repr, ev.reference().tolist())) + "\n")
    return path


def fitted(folder, speed, name, seed):
    """Two angle-domain logs at ``speed``, the model fitted on the first and the plant on the
    second (order 3, delay 3, a window of five points either way)."""
    for k, log in enumerate(("run1.csv", "run2.csv")):
        u, y = ev.raw_log(60, seed=seed + k, speed=speed, hold=7)
        ev.write_log(folder / f"{name}_{log}", u, y, sample=True)
    for log, out in (("run1.csv", f"{name}_model.json"), ("run2.csv", f"{name}_plant.json")):
        assert main(["fit", "--csv", str(folder / f"{name}_{log}"), "--period", str(N),
                     "--order", "3", "--delay", "3", "--window", "5", "--units", "V,m",
                     "--dt", repr(1.0 / (speed * N)), "--out", str(folder / out)]) == 0
    return folder / f"{name}_model.json", folder / f"{name}_plant.json"


def designed(folder, model, plant, out, *extra):
    status = main(["design", str(model), "--reference", str(folder / "lift.csv"), "--plant",
                   str(plant), "--bounds=-7,7", "--out", str(folder / out), *map(str, extra)])
    assert status == 0
    return folder / out


@pytest.fixture(scope="module")
def machine(tmp_path_factory):
    """The job at the nominal speed (one controller, gain 1) and at two speeds (a family of
    controllers with update gain 0.5), as files."""
    folder = tmp_path_factory.mktemp("engine")
    write_reference(folder / "lift.csv")
    files = {"folder": folder}
    model, plant = fitted(folder, MIDDLE, "middle", seed=1)
    files["model"], files["plant"] = model, plant
    files["single"] = designed(folder, model, plant, "single.json")
    for name, speed, seed in (("slow", SLOW_SPEED, 11), ("fast", FAST_SPEED, 21)):
        model, plant = fitted(folder, speed, name, seed)
        files[name] = designed(folder, model, plant, f"{name}.json", "--gain", 0.5)
    assert main(["family", "--member", f"{SLOW_SPEED!r}={files['slow']}", "--member",
                 f"{FAST_SPEED!r}={files['fast']}", "--out", str(folder / "family.json")]) == 0
    files["family"] = folder / "family.json"
    return files


def compiled(ctrl, folder):
    if COMPILER is None:
        pytest.skip("NO C COMPILER (gcc or cc) ON PATH: the exported C is not compiled or run")
    assert main(["export", str(ctrl), "--format", "c", "--out", str(folder)]) == 0
    return export.compile_c(folder, compiler=COMPILER)


def closed_loop(step, speed=MIDDLE, slow=1.0, seed=5, skip=(), drift=ev.DRIFT,
                periods=PERIODS):
    """``(per-period RMS of the true position's error, of the measured one, commands)``."""
    machine = ev.EngineValve(speed=speed, slow=slow, seed=seed, drift=drift)
    y, x, u = machine.run_controller(step, periods * N, skip=skip)
    return ev.period_rms(ev.reference(), x), ev.period_rms(ev.reference(), y), u


def nominal_rms(speed=MIDDLE, slow=1.0, seed=5, drift=ev.DRIFT, periods=PERIODS):
    """The per-period RMS error of the true position with the nominal input alone."""
    machine = ev.EngineValve(speed=speed, slow=slow, seed=seed, drift=drift)
    x = np.empty(periods * N)
    for k, c in enumerate(np.tile(ev.nominal_input(), periods)):
        machine.measure()
        x[k] = machine.position
        machine.apply(c)
    return ev.period_rms(ev.reference(), x)


# --- 1. point-indexed stepping -------------------------------------------------------------

def test_a_point_never_stepped_once_leaves_the_error_where_it_was(machine, tmp_path):
    """Finding: ``ehlib_step`` counts samples, so one missed call at sample 3000 left the
    controller a point behind for the rest of the run. ``ehlib_step_at`` steps by the encoder's
    point: a point never stepped leaves the final error within 20% of a run without the miss."""
    c = compiled(machine["single"], tmp_path / "c")
    c.init()
    clean, _, _ = closed_loop(c.step_at)
    c.init()
    missed, _, _ = closed_loop(c.step_at, skip={3000})
    assert c.status() & runtime.POINT_IRREGULAR
    c.init()
    counted, _, _ = closed_loop(lambda point, y: c.step(y), skip={3000})
    final = {name: float(np.mean(rms[-LAST:])) for name, rms in
             (("clean", clean), ("missed", missed), ("counted", counted))}
    print("missed point: final RMS um", {k: round(1e6 * v, 1) for k, v in final.items()})
    assert final["missed"] <= 1.2 * final["clean"]
    assert final["counted"] > 1.2 * final["clean"]          # the finding, with ehlib_step


def test_a_repeated_or_out_of_order_point_returns_its_last_command_and_moves_nothing(machine):
    r = runtime.load_controller(machine["single"])
    commands_ = [r.step_at(j, 1e-3) for j in range(10)]
    k = r.k
    assert r.step_at(9, 1e-3) == commands_[9] and r.step_at(5, 2e-3) == commands_[5]
    assert r.k == k and r.status() & runtime.POINT_IRREGULAR
    assert r.step_at(10, 1e-3) != 0.0 and r.k == k + 1         # back on track
    assert r.step_at(N + 11, 1e-3) and r.k == k + 2            # a point >= N: modulo, flagged


def test_the_c_and_python_runtimes_agree_bit_for_bit_through_an_irregular_run(machine,
                                                                              tmp_path):
    """Skipped, repeated and out-of-order points, a sensor NaN (held over), a failing sensor
    (the watchdog trips), a family scheduled across and out of its speeds, clamping: the same
    commands and status."""
    rng = np.random.default_rng(0)
    for name, folder in (("single", "cs"), ("family", "cf")):
        c = compiled(machine[name], tmp_path / folder)
        py = runtime.load_controller(machine[name])
        c.init()
        points = list(range(3 * N)) + [5, 5, 7, 6, 30, 29, 200, 250] + list(range(3 * N))
        faults = controller_files.load_controller_file(machine["single"]).sensor_faults
        burst = range(len(points) - N + 5, len(points) - N + 5 + faults)   # one period's
        speeds = np.linspace(SLOW_SPEED - 1, FAST_SPEED + 1, len(points))
        for i, p in enumerate(points):
            if name == "family" and i % 97 == 0:
                c.set_speed(speeds[i])
                py.set_speed(speeds[i])
            y = ev.reference()[p % N] + 1e-4 * rng.standard_normal() + (
                0.05 if i % 211 == 0 else 0.0)
            if i == 2 * N + 10 or i in burst:
                y = float("nan")
            assert c.step_at(p, y) == py.step_at(p, y), (name, i, p)
            assert c.status() == py.status(), (name, i)
        assert py.status() & runtime.SENSOR and py.status() & runtime.WATCHDOG


def test_a_lost_measurement_is_held_over_and_only_a_failing_sensor_trips(machine, tmp_path):
    """Finding (issue 41): one NaN latched the fallback until init, worse than the machine's own
    control for the rest of the run. A measurement that is not finite is held over as a point
    skipped: the final error within 20% of a run without it and no trip; the file's
    ``sensor_faults`` of them in one period trip the watchdog, one fewer does not."""
    stored = controller_files.load_controller_file(machine["single"])
    faults = stored.sensor_faults
    assert faults == controller_files.sensor_faults_default(N) > 1
    c = compiled(machine["single"], tmp_path / "c")

    def lossy(lost):
        state = {"i": 0}

        def step(point, y):
            i = state["i"]
            state["i"] = i + 1
            return c.step_at(point, float("nan") if i in lost else y)
        return step

    finals, status = {}, {}
    for name, lost in (("clean", ()), ("one", {3000}), ("fewer", range(3000, 3000 + faults - 1)),
                       ("failing", range(3000, 3000 + faults))):
        c.init()
        rms, _, _ = closed_loop(lossy(set(lost)))
        finals[name], status[name] = float(np.mean(rms[-LAST:])), c.status()
    print("lost measurements: final RMS um", {k: round(1e6 * v, 1) for k, v in finals.items()},
          "status", status)
    assert 3000 % N + faults <= N                          # the burst lies within one period
    assert status["clean"] & runtime.SENSOR == 0
    for name in ("one", "fewer"):
        assert status[name] & runtime.SENSOR and not status[name] & runtime.WATCHDOG
        assert finals[name] <= 1.2 * finals["clean"]
    assert status["failing"] & runtime.WATCHDOG


def test_the_watchdog_counts_the_sensor_noise_and_a_healthy_noisy_machine_does_not_trip(
        machine, tmp_path, capsys):
    """Finding (issue 41): the threshold was k times the nominal's noise-free error, while each
    period's measured error is at least the sensor's noise: with more noise than error the
    watchdog tripped on a healthy machine within a few periods. The threshold now adds the
    noise fit estimated from the model's one-step error (design prints it). A job whose
    reference lies 0.1 mm RMS from the nominal output of its log, on a machine whose noise is
    three times the book machine's (0.3 mm), designed from its own logs: the measured error
    exceeds the old threshold in most periods, and the watchdog does not trip."""
    folder = tmp_path
    noisy = 3 * ev.NOISE
    for k, log in enumerate(("run1.csv", "run2.csv")):
        u, y = ev.raw_log(60, seed=31 + k, noise=noisy, hold=7)
        ev.write_log(folder / log, u, y, sample=True)
    for log, out in (("run1.csv", "model.json"), ("run2.csv", "plant.json")):
        assert main(["fit", "--csv", str(folder / log), "--period", str(N), "--order", "3",
                     "--delay", "3", "--window", "5", "--units", "V,m",
                     "--dt", repr(1.0 / (MIDDLE * N)), "--out", str(folder / out)]) == 0
    kept = model_files.load_nominal(folder / "model.json").output
    near = kept + 1e-4 * np.sqrt(2) * np.sin(2 * np.pi * np.arange(N) / N)
    (folder / "lift.csv").write_text("reference\n" + "\n".join(map(repr, near.tolist())) + "\n")
    capsys.readouterr()
    status, out, _ = run(capsys, "design", folder / "model.json", "--reference",
                         folder / "lift.csv", "--plant", folder / "plant.json", "--bounds=-7,7",
                         "--out", folder / "noisy.json")
    assert status == 0 and "the sensor's noise" in out and "s = " in out
    stored = controller_files.load_controller_file(folder / "noisy.json")
    assert 0.8 * noisy < stored.noise_rms < 1.25 * noisy      # fit's estimate of it
    r = runtime.load_controller(folder / "noisy.json")
    machine_ = ev.EngineValve(seed=41, noise=noisy, drift=ev.DRIFT)
    y, x, _ = machine_.run_controller(r.step_at, PERIODS * N)
    measured = ev.period_rms(near, y)
    old = stored.watchdog_k * stored.nominal_rms
    print(f"noise {1e6 * noisy:.0f} um: threshold {1e6 * stored.threshold:.0f} um (old "
          f"{1e6 * old:.0f}), measured per period {1e6 * np.median(measured):.0f} um (median), "
          f"true {1e6 * np.median(ev.period_rms(near, x)):.0f} um")
    assert np.mean(measured > old) > 0.5                       # the old threshold: a trip
    assert not r.status() & runtime.WATCHDOG


# --- 2 and 3. robustness a check states, and the watchdog ---------------------------------

def test_design_states_its_range_and_require_refuses_a_smaller_one_the_gain_widens(machine,
                                                                                   capsys):
    folder = machine["folder"]
    stored = controller_files.load_controller_file(machine["single"])
    span = stored.robustness["timescale"]
    assert span[0] < 1 < span[1] and stored.robustness["gain"][1] > 1
    args = ["design", folder / "middle_model.json", "--reference", folder / "lift.csv",
            "--require", f"timescale=0.9:{span[1] + 0.1:.2f}"]
    status, out, err = run(capsys, *args, "--out", folder / "no.json")
    assert status == 1 and "smaller than required" in out and not (folder / "no.json").exists()
    status, out, err = run(capsys, *args, "--gain", 0.5, "--out", folder / "yes.json")
    assert status == 0, out + err
    low_gain = controller_files.load_controller_file(folder / "yes.json")
    assert low_gain.robustness["timescale"][1] > span[1] + 0.1
    assert "feeds back" in out and low_gain.settings["noise_fed_back"] < \
        stored.settings["noise_fed_back"]
    radius_low = low_gain.radii[0]["radius"]
    assert radius_low > stored.radii[0]["radius"]            # slower, and said so
    print(f"gain 1: timescale {span}, noise fed back {stored.settings['noise_fed_back']:.2f}, "
          f"radius {stored.radii[0]['radius']:.3f}; gain 0.5: timescale "
          f"{low_gain.robustness['timescale']}, noise {low_gain.settings['noise_fed_back']:.2f}"
          f", radius {radius_low:.3f}")


@pytest.mark.parametrize("slow", [1.1, 1.6])
def test_check_agrees_with_a_simulation_of_the_slowed_plant(machine, slow):
    """A plant k% slower, as ``ehlib.core.robustness.time_scaled`` defines it, against the
    machine whose every time constant is k% longer, run noise-free without the watchdog."""
    model = model_files.load_model(machine["model"])
    controller = repetitive.RepetitiveController(model)
    predicted = lifted.lifted_stability(controller,
                                        robustness.time_scaled(model, slow)).spectral_radius
    r = runtime.load_controller(machine["single"])
    r.watchdog = False
    machine_ = ev.EngineValve(slow=slow, noise=0.0)
    _, x, _ = machine_.run_controller(r.step_at, PERIODS * N)
    rms = ev.period_rms(ev.reference(), x)
    grows = rms[-LAST:].mean() > 3 * rms.min()
    print(f"slow {slow}: predicted radius {predicted:.3f}; error {1e6 * rms.min():.0f} -> "
          f"{1e6 * rms[-LAST:].mean():.0f} um")
    assert grows == (predicted > 1)


@pytest.mark.parametrize("seed", [5, 6])
def test_a_plant_slower_than_the_range_trips_the_watchdog_and_does_no_harm(machine, seed):
    """Finding: on a plant 20% slower the controller diverged (1.69x a period, the input at its
    limit). On a plant 20% slower than the design's range the loop is stable or its watchdog
    trips within 3 periods of the measured error passing its threshold (k times the nominal's
    error with the sensor's noise on top); its final error is at most 1.2 times the nominal
    input's on that plant."""
    stored = controller_files.load_controller_file(machine["single"])
    slow = 1.2 * stored.robustness["timescale"][1]
    c = runtime.load_controller(machine["single"])
    rms, measured, _ = closed_loop(c.step_at, slow=slow, seed=seed)
    nominal = nominal_rms(slow=slow, seed=seed)
    above = np.flatnonzero(measured > stored.threshold)
    tripped = bool(c.status() & runtime.WATCHDOG)
    ratio = rms[-LAST:].mean() / nominal[-LAST:].mean()
    worse = np.flatnonzero(rms > nominal)
    print(f"slow {slow:.2f}, seed {seed}: tripped {tripped}, periods measured above the threshold "
          f"{above.tolist()}, first period worse than the nominal {worse[:1].tolist()}, "
          f"final / nominal {ratio:.3f}")
    assert tripped or not above.size
    if tripped:
        assert above.size <= 3
    assert ratio <= 1.2


def test_status_reports_the_trip_and_the_speed_out_of_range(machine, tmp_path):
    c = compiled(machine["family"], tmp_path / "c")
    c.init()
    assert c.status() == runtime.SPEED_OUT_OF_RANGE             # no speed yet
    c.set_speed(2 * FAST_SPEED)
    fam = json.loads(machine["family"].read_text())
    end = controller_files.controller_from_dict(fam["members"][-1])
    assert fam["outside"] == "nearest"                          # table mode: the end member runs
    assert c.step_at(0, 0.0) == end.nominal_input[0] + (end.feedforward[0] + 0.0)
    assert c.status() == runtime.SPEED_OUT_OF_RANGE
    c.set_speed(MIDDLE)
    assert c.status() == 0
    c.step_at(1, float("inf"))
    assert c.status() == runtime.SENSOR                         # held over, not tripped
    stored = controller_files.controller_from_dict(fam["members"][0])
    for point in range(2, 2 + stored.sensor_faults):
        c.step_at(point, float("nan"))
    assert c.status() == runtime.WATCHDOG | runtime.SENSOR      # a sensor that keeps failing


# --- 1. speeds: a family ----------------------------------------------------------------

def test_a_family_tracks_at_its_speeds_and_does_no_harm_between_them(machine, tmp_path, capsys):
    """Done when: at each member's speed at most 15% of the nominal input's error (true
    position, last periods, 10% gain drift over the run); between them at most 1.2 times. Also
    the finding: the N = 240 controller at another speed."""
    status, out, _ = run(capsys, "check", machine["family"])
    assert status == 0 and "scheduled loop: stable at" in out
    c = compiled(machine["family"], tmp_path / "c")
    single = runtime.load_controller(machine["single"])
    rows = {}
    for speed in (SLOW_SPEED, MIDDLE, FAST_SPEED):
        c.init()
        c.set_speed(speed)
        rms, measured, u = closed_loop(c.step_at, speed=speed)
        single.init()
        alone, _, _ = closed_loop(single.step_at, speed=speed)
        nominal = nominal_rms(speed=speed)[-LAST:].mean()
        rows[speed] = (rms[-LAST:].mean() / nominal, measured[-LAST:].mean() / nominal,
                       alone[-LAST:].mean() / nominal)
        assert c.status() & ~runtime.CLAMPED == 0 and np.max(np.abs(u)) <= 7.0
    print("speed: family true / nominal, measured / nominal, the 240-point controller alone")
    for speed, (a, b, s) in rows.items():
        print(f"  {speed:.2f} rev/s: {a:.3f}, {b:.3f}, {s:.3f}")
    assert rows[SLOW_SPEED][0] <= 0.15 and rows[FAST_SPEED][0] <= 0.15
    assert rows[MIDDLE][0] <= 1.2


def test_family_refuses_members_of_another_structure(machine, tmp_path, capsys):
    folder = machine["folder"]
    assert main(["design", str(folder / "fast_model.json"), "--reference",
                 str(folder / "lift.csv"), "--q-order", "2", "--out",
                 str(tmp_path / "q2.json")]) == 0
    status, _, err = run(capsys, "family", "--member", f"{SLOW_SPEED}={machine['slow']}",
                         "--member", f"{FAST_SPEED}={tmp_path / 'q2.json'}", "--out",
                         tmp_path / "f.json")
    assert status == 2 and "same structure" in err


def test_a_time_sampled_log_with_an_angle_column_is_resampled_to_the_points(tmp_path):
    """At 20 revolutions a second a 4 kHz log has 200 samples a revolution, not 240: with the
    encoder's angle beside it, the log is read at the 240 points of each whole revolution, and
    its nominal response is the one the machine sampled at its encoder points gives."""
    angle, u, y = ev.time_log(1.5, FAST_SPEED, seed=3, noise=0.0, amplitude=0.0)
    u[::7] += 0.5                                     # an input that is not constant
    ev.write_log(tmp_path / "time.csv", u, y, angle=angle)
    u_r, y_r = logs.read_log(tmp_path / "time.csv", N)
    assert u_r.size % N == 0 and u_r.size // N >= 25
    y_a = ev.EngineValve(speed=FAST_SPEED, noise=0.0).run(np.tile(ev.nominal_input(), 20))
    last, angle_last = y_r.reshape(-1, N)[-1], y_a.reshape(-1, N)[-1]
    assert np.corrcoef(last, angle_last)[0, 1] > 0.99


# --- 2. learning that stops when its model no longer describes the plant ----------------

def test_learn_previous_refuses_a_trial_worse_than_predicted_and_writes_nothing(machine,
                                                                                 capsys):
    """Finding: on a plant the model no longer describes, the trials' error grew from 356 to
    5196 um while learn printed "stable" and predicted a falling error every trial."""
    folder = machine["folder"]
    model = folder / "middle_model.json"
    table = ev.nominal_input()
    right = ev.EngineValve(seed=8)
    for trial in range(2):
        y = right.run(np.tile(table, 3))
        logs.write_log(folder / f"trial{trial}.csv", np.tile(table, 3), y)
        extra = ["--previous", folder / f"next{trial - 1}.csv"] if trial else []
        status, out, err = run(capsys, "learn", model, "--log", folder / f"trial{trial}.csv",
                               "--reference", folder / "lift.csv", "--band", 12,
                               "--bounds=-7,7", "--out", folder / f"next{trial}.csv", *extra)
        assert status == 0, out + err
        prediction = logs.read_prediction(folder / f"next{trial}.csv", N)
        table = prediction["input"]
    wrong = ev.EngineValve(seed=9, slow=2.5)                   # not the plant of the model
    y = wrong.run(np.tile(table, 3))
    logs.write_log(folder / "trial2.csv", np.tile(table, 3), y)
    status, out, err = run(capsys, "learn", model, "--log", folder / "trial2.csv", "--reference",
                           folder / "lift.csv", "--band", 12, "--bounds=-7,7", "--previous",
                           folder / "next1.csv", "--out", folder / "next2.csv")
    print(out)
    assert status == 1 and "no longer describes the plant" in out
    assert not (folder / "next2.csv").exists()


def test_learn_refuses_a_faulty_trial_at_once_and_revert_restores_the_last_good_input(
        machine, tmp_path, capsys):
    """Finding (issue 41): a trial with the input stuck at the limit printed "RMS error 0.00199
    (... its noise 0.00198)": the fault inflated its own noise estimate, the guard passed it,
    the refusal came a trial late and nothing reverted. The guard's noise is now the good
    trials' (kept in a state file), and ``--revert`` writes the last good input."""
    folder = machine["folder"]
    model = folder / "middle_model.json"
    table = ev.nominal_input()
    right = ev.EngineValve(seed=18)
    base = ["--reference", folder / "lift.csv", "--band", 12, "--bounds=-7,7"]
    for trial in range(3):
        y = right.run(np.tile(table, 3))
        logs.write_log(tmp_path / f"trial{trial}.csv", np.tile(table, 3), y)
        extra = ["--previous", tmp_path / f"next{trial - 1}.csv"] if trial else []
        status, out, err = run(capsys, "learn", model, "--log", tmp_path / f"trial{trial}.csv",
                               *base, "--out", tmp_path / f"next{trial}.csv", *extra)
        assert status == 0, out + err
        ran, table = table, logs.read_prediction(tmp_path / f"next{trial}.csv", N)["input"]
    assert "good trials' in learn_state.json" in out
    stuck = np.tile(table, 3)
    stuck[N + 40:N + 40 + int(0.1 * RATE_POINTS)] = 7.0           # the valve stuck for 0.1 s
    y = right.run(stuck)
    logs.write_log(tmp_path / "bad.csv", np.tile(table, 3), y)
    status, out, err = run(capsys, "learn", model, "--log", tmp_path / "bad.csv", *base,
                           "--previous", tmp_path / "next2.csv", "--out", tmp_path / "next3.csv")
    print(out)
    assert status == 1 and "refused" in out and not (tmp_path / "next3.csv").exists()
    status, out, err = run(capsys, "learn", model, "--revert", "--out", tmp_path / "back.csv")
    assert status == 0, err
    back = logs.read_prediction(tmp_path / "back.csv", N)["input"]
    np.testing.assert_allclose(back, ran, rtol=1e-12, atol=0)      # the last good trial's input


def test_learn_without_a_band_refuses_an_undecided_radius(machine, capsys):
    folder = machine["folder"]
    y = ev.EngineValve(seed=8).run(np.tile(ev.nominal_input(), 3))
    logs.write_log(folder / "plain.csv", np.tile(ev.nominal_input(), 3), y)
    status, out, _ = run(capsys, "learn", folder / "middle_model.json", "--log",
                         folder / "plain.csv", "--reference", folder / "lift.csv", "--out",
                         folder / "never.csv")
    assert status == 1 and "give one (--band H)" in out and not (folder / "never.csv").exists()


# --- 4. noise: instrumental variables -----------------------------------------------------

@pytest.mark.parametrize("seed", [1, 2])
def test_iv_finds_the_order_within_one_where_least_squares_takes_the_largest(tmp_path, capsys,
                                                                             seed):
    """Finding: under 2% sensor noise least squares is biased, the true structure (3, 2,
    delay 3) scores 29% held-out fit and --order auto ends at the largest order tried. Issue
    41: the search is widened (twice, by two orders) and then warned about, naming it."""
    u, y = ev.raw_log(120, seed=seed, hold=7)
    ev.write_log(tmp_path / "log.csv", u, y)
    base = ["fit", "--csv", tmp_path / "log.csv", "--period", N, "--order", "auto", "--delay",
            "auto", "--max-order", 5, "--max-delay", 4]
    status, out, err = run(capsys, *base, "--out", tmp_path / "ls.json")
    assert status == 0, err
    assert "the largest tried even after widening the search 2 times" in err
    ls = model_files.load_model(tmp_path / "ls.json")
    status, out, err = run(capsys, *base, "--method", "iv", "--window", 20, "--out",
                           tmp_path / "iv.json")
    assert status == 0, err
    iv = model_files.load_model(tmp_path / "iv.json")
    print(f"seed {seed}: least squares order {ls.na} delay {ls.delay}; iv order {iv.na} delay "
          f"{iv.delay}")
    assert ls.na == 5 + 2 * 2                                # the finding, widened
    assert abs(iv.na - ev.TRUE_ORDER) <= 1 and iv.na < 5


# --- 5. input limits ------------------------------------------------------------------------

def test_the_command_stays_within_the_bounds_and_fit_warns_when_a_log_sits_at_a_limit(
        machine, tmp_path, capsys):
    stored = controller_files.load_controller_file(machine["single"])
    assert stored.bounds == (-7.0, 7.0)
    assert np.all(np.abs(stored.nominal_input + stored.feedforward) <= 7.0)
    u, y = ev.raw_log(20, seed=4, amplitude=6.0)               # commands beyond 7 V
    ev.write_log(tmp_path / "hot.csv", u, y)
    status, _, err = run(capsys, "fit", "--csv", tmp_path / "hot.csv", "--period", N, "--order",
                         3, "--delay", 3, "--bounds=-7,7", "--out", tmp_path / "m.json")
    assert status == 0 and "sit at the upper limit 7" in err, err
    clipped = np.clip(u, -7.0, 7.0)
    ev.write_log(tmp_path / "clipped.csv", clipped, y)
    status, _, err = run(capsys, "fit", "--csv", tmp_path / "clipped.csv", "--period", N,
                         "--order", 3, "--delay", 3, "--out", tmp_path / "m2.json")
    assert status == 0 and "repeated exactly" in err, err


# --- 6. bad input -------------------------------------------------------------------------

def test_a_finite_sensor_glitch_is_named_with_its_line(tmp_path, capsys):
    u, y = ev.raw_log(10, seed=2)
    y[1234] += 50e-3                                           # 50 mm
    ev.write_log(tmp_path / "glitch.csv", u, y)
    base = ["fit", "--csv", tmp_path / "glitch.csv", "--period", N, "--order", 3, "--delay", 3]
    status, _, err = run(capsys, *base, "--out", tmp_path / "m.json")
    assert status == 2 and "glitch.csv, line 1236: the output" in err and "glitch" in err
    status, _, err = run(capsys, *base, "--allow-outliers", "--out", tmp_path / "m.json")
    assert status == 0 and "line 1236" in err and "outliers allowed" in err


@pytest.mark.parametrize("field", ["B", "dt"])
def test_a_model_file_edited_by_hand_is_refused(machine, tmp_path, capsys, field):
    """Finding: B x 3 was accepted (the first cycle 664 um), and an edited dt reached the C
    header while the plant said 0.00025."""
    data = json.loads(machine["model"].read_text())
    data[field] = (np.array(data["B"]) * 3).tolist() if field == "B" else 1e-3
    (tmp_path / "edited.json").write_text(json.dumps(data))
    status, _, err = run(capsys, "design", tmp_path / "edited.json", "--reference",
                         machine["folder"] / "lift.csv", "--out", tmp_path / "c.json")
    assert status == 2 and "edited.json: checksum: does not match" in err


def test_the_smaller_problems(machine, tmp_path, capsys):
    folder = machine["folder"]
    # a reference in mm instead of m: refused, not a controller with a warning
    (tmp_path / "mm.csv").write_text("reference\n" + "\n".join(
        map(repr, (1e3 * ev.reference()).tolist())) + "\n")
    status, _, err = run(capsys, "design", machine["model"], "--reference", tmp_path / "mm.csv",
                         "--out", tmp_path / "c.json")
    assert status == 2 and "in the output's units?" in err and not (tmp_path / "c.json").exists()
    # validate --nominal none on a model about a nominal: refused, not a flattering fit
    status, _, err = run(capsys, "validate", machine["model"], "--csv",
                         folder / "middle_run2.csv", "--nominal", "none")
    assert status == 2 and err.startswith("error: nominal: 'none'")
    # fit on a one-period log names the log, not "None"
    rows = (folder / "middle_run1.csv").read_text().splitlines()[:N + 1]
    (tmp_path / "one.csv").write_text("\n".join(rows) + "\n")
    status, _, err = run(capsys, "fit", "--csv", tmp_path / "one.csv", "--period", N, "--order",
                         1, "--delay", 1, "--out", tmp_path / "m.json")
    assert status == 2 and "None" not in err and "one.csv" in err, err
    # a NaN written as an empty field is named as one
    rows = (folder / "middle_run1.csv").read_text().splitlines()
    rows[7] = rows[7].rsplit(",", 1)[0] + ","
    (tmp_path / "empty.csv").write_text("\n".join(rows) + "\n")
    with pytest.raises(csv_tables.LogError, match="line 8: an empty value in the column 'output'"):
        logs.read_log(tmp_path / "empty.csv", N)
    # a log without a sample column whose length is not whole periods: refused, not guessed
    rows = (folder / "middle_run1.csv").read_text().splitlines()
    (tmp_path / "partial.csv").write_text("\n".join(
        ["input,output"] + [r.split(",", 1)[1] for r in rows[1:N * 3 + 7]]) + "\n")
    with pytest.raises(csv_tables.LogError, match="not whole periods"):
        logs.read_log(tmp_path / "partial.csv", N)
