"""Periodic identification on the rig about the baseline's 11.4 mm trajectories (Section 4)."""
import numpy as np
import pytest

from ehlib.experiments.baseline import run_baseline
from ehlib.experiments.iteration import identify_periodic, perturbation_experiment
from ehlib.rig.simulator import Rig


@pytest.fixture(scope="module")
def setting():
    baseline = run_baseline(seed=0, amplitudes_mm=(11.4,))
    nominal = baseline.cases[0]
    data = perturbation_experiment(Rig(seed=21), nominal.in_nom, seed=22)
    validation = perturbation_experiment(Rig(seed=23), nominal.in_nom, seed=24)
    return baseline, data, validation


def test_perturbation_data_are_deviations_about_the_nominal(setting):
    baseline, data, _ = setting
    assert data.delta_in.size == 100 * 200 and data.delta_x.size == data.delta_in.size
    assert np.max(np.abs(data.delta_in)) <= 300e-6
    # the excitation moves the output by a few hundred microns, not millimetres
    assert 20e-6 < np.std(data.delta_x) < 500e-6


def test_periodic_model_predicts_better_than_lti_on_fitting_and_held_out_data(setting):
    baseline, data, validation = setting
    fit = identify_periodic(data, baseline.model.delay)
    on_fit = fit.prediction_errors()
    held = fit.prediction_errors(validation)
    assert on_fit["periodic"]["rms"].mean() < 0.7 * on_fit["time-invariant"]["rms"].mean()
    assert held["periodic"]["rms"].mean() < 0.9 * held["time-invariant"]["rms"].mean()
    gap = on_fit["time-invariant"]["rms"] - on_fit["periodic"]["rms"]
    assert 70 <= gap.idxmax() <= 110          # near the nose, where the dynamics change most
