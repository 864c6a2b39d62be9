"""Successive identification and control on the rig (Sections 6-7): designs, the safe procedure
and the command line."""
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

from ehlib.experiments import designs
from ehlib.core.evaluation import Evaluation, accept
from ehlib.experiments.procedure import reproduce
from ehlib.studies.jobs import reproduce_many

TABLE1 = ["stage", "max_error_um", "rms_error_um", "spectral_radius", "scaling",
          "repeatable_rms_um", "nonrepeatable_rms_um", "accepted", "candidate_max_um",
          "candidate_rms_um", "candidate_nonrepeatable_um", "check_max_um", "check_rms_um",
          "validation_spectral_radius", "margin_um", "online",
          "online_validation_radius", "slack_se", "verdict", "order", "window", "scheduling",
          "criterion_um", "runner_up_criterion_um", "runner_up_scaling", "runner_up_rms_um",
          "delay", "delay_runner_up_se"]


@pytest.fixture(scope="module")
def headline():
    return reproduce(seed=0, iterations=2)


@pytest.fixture(scope="module")
def low_order_rc():
    return reproduce(seed=0, iterations=1, design="low-order-rc")


def test_the_default_design_is_the_learning_design_and_lowers_the_error(headline):
    assert headline.design.name == designs.DEFAULT == "learning"
    t = headline.table1().set_index("stage")
    assert list(headline.table1().columns) == TABLE1
    nominal, first = t.loc["nominal"], t.loc["iteration 1"]
    assert first["accepted"]
    assert first["rms_error_um"] < nominal["rms_error_um"]
    assert first["max_error_um"] < nominal["max_error_um"]
    it = headline.iterations[0]
    assert it.learning.n_trials == it.design.learning_plan(1)[2]
    assert it.learning.trial_rms()[-10:].mean() < it.learning.trial_rms()[0]


def test_the_table_shows_the_nominal_in_force_and_the_candidates_beside_it(headline):
    t = headline.table1()
    for k, it in enumerate(headline.iterations, start=1):
        row = t.iloc[k]
        cand = it.candidate.metrics
        assert row["candidate_rms_um"] == pytest.approx(cand["rms"] * 1e6)
        if row["accepted"]:
            # reported: the accepted input measured once more, not the measurement that decided
            assert row["rms_error_um"] == pytest.approx(it.report.metrics["rms"] * 1e6)
            assert it.candidate.n_cycles == it.design.evaluation_cycles
            assert it.report.n_cycles == it.design.report_cycles
            np.testing.assert_array_equal(it.report.input, it.candidate_input)
            assert not np.array_equal(it.report.error, it.candidate.error)
        else:                                    # the previous nominal stays in force
            assert it.report is None
            assert row["rms_error_um"] == t.iloc[k - 1]["rms_error_um"]
            assert row["max_error_um"] == t.iloc[k - 1]["max_error_um"]
    # the repeatable and non-repeatable parts make up the RMS figure (within the cycle spread)
    for row in t.itertuples():
        assert row.repeatable_rms_um <= row.rms_error_um + 1e-9
        assert np.hypot(row.repeatable_rms_um, row.nonrepeatable_rms_um) == pytest.approx(
            row.rms_error_um, rel=0.15)


def test_the_decision_compares_with_the_nominal_measured_afresh(headline):
    it = headline.iterations[0]
    check = it.nominal_check
    assert check.n_cycles == it.design.nominal_cycles
    np.testing.assert_allclose(check.output, it.data.x_nom)
    assert it.decision.rms_change == pytest.approx(it.candidate.metrics["rms"]
                                                   - check.metrics["rms"])


def test_x_nom_is_averaged_well_below_the_noise_floor(headline):
    it = headline.iterations[0]
    floor = it.candidate.metrics["nonrepeatable_rms"]
    assert it.data.nominal_output.shape[0] == it.design.nominal_cycles
    assert it.data.x_nom_standard_error() < 0.35 * floor


def test_the_learning_is_checked_on_an_independent_validation_model(headline):
    it = headline.iterations[0]
    assert it.validation.n_cycles == it.design.validation_cycles
    assert not np.array_equal(it.validation.delta_in[:200], it.data.delta_in[:200])
    np.testing.assert_array_equal(it.validation.x_nom, it.data.x_nom)
    assert np.isfinite(it.validation_spectral_radius)
    # the learning loop on its own model never grows (rho = 0: 1 up to rounding)
    assert it.spectral_radius <= 1 + 1e-9


def test_the_headline_result_runs_with_its_online_loop_and_is_compared_as_operated(headline):
    first, second = headline.iterations
    assert first.online is not None and first.online.gain == first.design.online
    assert first.online_validation_radius < 1
    t = headline.table1().set_index("stage")
    assert not t.loc["nominal", "online"] and t.loc["iteration 1", "online"]
    assert first.accepted                     # seed 0: iteration 2 works about it, online
    assert headline.nominals[1].online is first.online
    check = second.nominal_check
    assert check is second.check and check.n_cycles == second.design.nominal_cycles
    np.testing.assert_array_equal(check.input, first.candidate_input)
    # what x_nom is measured with is still the fixed input (the linearisation point)
    assert second.data.nominal_output.shape[0] == second.design.nominal_cycles


def test_an_online_loop_that_makes_the_result_worse_is_dropped_for_the_fixed_input():
    """gain 1.5 passes the steady-state check on the validation model but winds up on the rig."""
    it = reproduce(seed=0, iterations=1, online=1.5).iterations[0]
    assert it.online_validation_radius < 1
    assert it.online_decision.reason == "worse beyond the noise"
    assert it.online is None and it.accepted
    assert it.candidate.metrics["rms"] < it.online_candidate.metrics["rms"]
    assert it.report is not None


def test_the_fixed_ablation_is_the_headline_without_its_online_loop():
    fixed = designs.design("learning-fixed")
    assert fixed.online == 0 and replace(designs.design("learning"), name="learning-fixed",
                                         summary=fixed.summary, online=0.0) == fixed


def test_a_repetitive_design_records_its_scalings_and_one_lifted_check(low_order_rc):
    it = low_order_rc.iterations[0]
    assert it.lifted.stable and it.spectral_radius == it.lifted.spectral_radius
    assert [r.scaling for r in it.runs] == list(it.design.scalings)
    for run in it.runs:
        np.testing.assert_allclose(run.r_delta, run.scaling * (it.reference - it.data.x_nom))
        assert run.feedforward_converged
        if not run.diverged:
            assert run.loop.error.shape == (it.design.cycles, 200)
    ratios = [r.simulated_metrics["rms"] / r.scaling for r in it.runs]
    np.testing.assert_allclose(ratios, ratios[0], rtol=1e-3)   # linear on the model


def test_the_procedure_survives_a_design_that_fails_on_every_scaling():
    wild = replace(designs.design("low-order-rc"), name="wild", scalings=(60.0, 80.0))
    rep = reproduce(seed=3, iterations=2, design=wild)
    t = rep.table1()
    assert not t["accepted"].iloc[1:].any()
    assert t["candidate_rms_um"].iloc[1:].isna().all()
    assert (t["rms_error_um"] == t["rms_error_um"].iloc[0]).all()
    assert all(it.failure for it in rep.iterations)


def test_seed_2024_low_order_rc_three_iterations_does_not_raise():
    """It raised a ValueError before the safe procedure; now a failure is recorded."""
    rep = reproduce(seed=2024, iterations=3, design="low-order-rc")
    assert len(rep.table1()) == 4


def test_acceptance_needs_more_than_the_noise():
    rng = np.random.default_rng(0)
    base = rng.normal(0, 20e-6, (20, 200))
    current = Evaluation(error=base, input=np.zeros(200), output=np.zeros(200))
    same = Evaluation(error=rng.normal(0, 20e-6, (20, 200)), input=np.zeros(200),
                      output=np.zeros(200))
    better = Evaluation(error=0.5 * base, input=np.zeros(200), output=np.zeros(200))
    assert not accept(same, current).accepted
    assert accept(better, current).accepted
    assert not accept(None, current).accepted
    assert not accept(better, current, k=1e9).accepted


def test_runs_here_and_on_a_local_cluster_give_the_same_numbers():
    """reproduce_many in this process and on two Dask worker processes (ehlib.studies.engine): every
    number bit for bit, the rows in job order."""
    from ehlib.studies.engine import connect

    jobs = [({"seed": s}, {"seed": s, "iterations": 1}) for s in (5, 6)]
    here = reproduce_many(jobs)
    with connect(workers=2) as client:
        there = reproduce_many(jobs, client)
    assert list(here.seed) == [5, 5, 6, 6]
    pd.testing.assert_frame_equal(here, there, check_exact=True)


def test_table_1_is_in_microns_of_the_measurements_it_comes_from(headline):
    """Each column against the metrics of the objects it reports (m -> µm), not against a table
    built by the same code."""
    t = headline.table1()
    for k, nominal in enumerate(headline.nominals):
        m = nominal.evaluation.metrics
        assert t["max_error_um"].iloc[k] == pytest.approx(m["max"] * 1e6, rel=1e-12)
        assert t["rms_error_um"].iloc[k] == pytest.approx(m["rms"] * 1e6, rel=1e-12)
        assert t["repeatable_rms_um"].iloc[k] == pytest.approx(m["rms_mean"] * 1e6, rel=1e-12)
        assert t["nonrepeatable_rms_um"].iloc[k] == pytest.approx(
            m["nonrepeatable_rms"] * 1e6, rel=1e-12)
        assert 10 < t["rms_error_um"].iloc[k] < 100          # microns, not metres or nanometres
    for k, it in enumerate(headline.iterations, start=1):
        c = it.candidate.metrics
        assert t["candidate_max_um"].iloc[k] == pytest.approx(c["max"] * 1e6, rel=1e-12)
        assert t["candidate_rms_um"].iloc[k] == pytest.approx(c["rms"] * 1e6, rel=1e-12)
        assert t["margin_um"].iloc[k] == pytest.approx(it.decision.margin * 1e6, rel=1e-12)


def test_command_line_reproduce_is_deterministic(tmp_path, headline):
    cmd = [sys.executable, "-m", "ehlib", "reproduce", "--out", str(tmp_path), "--seed", "0"]
    subprocess.run(cmd, check=True, capture_output=True, timeout=900)
    table = pd.read_csv(tmp_path / "table1.csv")
    assert list(table.columns) == TABLE1
    # against the measurements themselves, in µm (a table the same code builds would hide a
    # wrong unit shared by both)
    rms = [n.evaluation.metrics["rms"] * 1e6 for n in headline.nominals]
    np.testing.assert_allclose(table["rms_error_um"], np.round(rms, 3), atol=1e-3)
    for k in (4, 5, 6, 7, 8, 9):
        assert (tmp_path / f"figure{k}.png").is_file()
    # what would go to the valve: the baseline's input and the fixed input after each iteration
    inputs = pd.read_csv(tmp_path / "inputs.csv")
    assert list(inputs.columns) == ["point", "nominal", "iteration 1", "iteration 2"]
    np.testing.assert_array_equal(inputs["point"], np.arange(200))
    in_force = {n.stage: n.in_nom for n in headline.nominals}
    np.testing.assert_allclose(inputs["nominal"], headline.nominals[0].in_nom, rtol=1e-8)
    current = headline.nominals[0].in_nom
    for k in (1, 2):
        current = in_force.get(f"iteration {k}", current)
        np.testing.assert_allclose(inputs[f"iteration {k}"], current, rtol=1e-8, atol=1e-15)
    assert 5e-3 < inputs["nominal"].abs().max() < 20e-3          # metres: the 11.4 mm cam


def test_command_line_paper_design_runs_end_to_end(tmp_path):
    from ehlib.cli import main       # in this process (the deterministic test runs a child)

    assert main(["reproduce", "--out", str(tmp_path), "--seed", "7", "--design", "paper-output"]) == 0
    table = pd.read_csv(tmp_path / "table1.csv")
    assert list(table["stage"]) == ["nominal", "iteration 1", "iteration 2"]
    assert np.isfinite(table["spectral_radius"].iloc[1:]).all()


def test_unknown_design_is_a_clear_error():
    with pytest.raises(ValueError, match="design: unknown 'other'; known: learning"):
        reproduce(design="other")


def test_a_failed_scaling_does_not_spoil_the_evaluation_of_a_good_one():
    """The rig is reset after a run that drove it out of range, before the best run is measured."""
    mixed = replace(designs.design("low-order-rc"), name="mixed", scalings=(0.25, 60.0))
    rep = reproduce(seed=3, iterations=1, design=mixed)
    it = rep.iterations[0]
    assert it.runs[1].diverged and not it.runs[0].diverged
    assert it.candidate is not None and not it.failure
    assert np.isfinite(it.candidate.metrics["rms"])


def test_seeding_with_a_seed_sequence_does_not_change_it():
    from ehlib.experiments.baseline import child_seeds

    parent = np.random.SeedSequence(12)
    first = [s.spawn_key for s in child_seeds(parent, 3)]
    assert first == [s.spawn_key for s in child_seeds(parent, 3)]


def test_a_learning_that_drives_the_rig_out_of_range_is_recorded_not_raised():
    """Order 3 without a learning band on seed 0: the learning trials leave the rig's range (with
    the band they do not); with an online loop configured, the fall-back without it used to
    re-measure an input that did not exist."""
    rep = reproduce(seed=0, iterations=1, order=3, band=None)
    it = rep.iterations[0]
    assert it.candidate_input is None and it.candidate is None
    assert "out of its range" in it.failure and not it.accepted
    assert rep.table1()["verdict"].iloc[1] == "not accepted"


def test_the_headline_learning_is_certified_on_the_validation_model_within_its_band(headline):
    """Restricted to the band the trial map's radius on the validation model decides the
    certificate (it is 1 without a band), the subspace has 2 H + 1 dimensions, and the online
    loop is stable there. On seed 0 the first iteration is certified and the second is not
    (radius 1.0014: the claims ledger counts the seeds on which it is, stable-on-validation-model)."""
    for it in headline.iterations:
        c = it.certificate
        assert c.dimension == 2 * it.design.band + 1
        assert c.certified == (c.radius < 1) and it.online_validation_radius < 1
        assert 0 < c.input_peak < c.input_bound
        # the input the law learnt lies in the band: nothing above harmonic H
        du = it.learning.inputs[-1]
        spectrum = np.abs(np.fft.rfft(du))
        assert np.max(spectrum[it.design.band + 1:]) < 1e-3 * np.max(spectrum)
    first, second = headline.iterations
    assert first.certificate.certified and not second.certificate.certified
