"""The time-invariant baseline of Section 3 on the rig (about 15 s a run)."""
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from ehlib.rig import cam
from ehlib.experiments.baseline import run_baseline


@pytest.fixture(scope="module")
def baseline():
    return run_baseline(seed=0)


def test_closed_loop_is_stable_and_settled_for_all_three_profiles(baseline):
    assert [round(c.amplitude * 1e3, 1) for c in baseline.cases] == list(cam.AMPLITUDES_MM)
    for case in baseline.cases:
        rms = np.sqrt(np.mean(case.loop.error ** 2, axis=1))
        assert np.all(np.isfinite(rms))
        assert rms[-10:].mean() < 1.1 * rms[-30:-20].mean()       # not growing at the end
        assert rms[-10:].mean() < 0.15 * rms[0]      # the online loop removed most of the error
        assert case.metrics["max"] < 1e-3


def test_error_grows_faster_than_the_amplitude(baseline):
    maxima = [c.metrics["max"] for c in baseline.cases]
    assert maxima[0] < maxima[1] < maxima[2]
    assert maxima[2] / maxima[0] > 11.4 / 9.6


def test_nominal_trajectories_are_the_steady_state(baseline):
    case = baseline.case(11.4)
    assert case.in_nom.shape == (200,) and case.x_nom.shape == (200,)
    np.testing.assert_allclose(case.nominal_error, case.loop.error[-10:].mean(axis=0), atol=1e-12)


def test_a_second_seed_changes_the_errors_by_about_the_noise(baseline):
    other = run_baseline(seed=1)
    for a, b in zip(baseline.cases, other.cases):
        noise = max(a.metrics["nonrepeatable_rms"], b.metrics["nonrepeatable_rms"])
        assert abs(a.metrics["rms"] - b.metrics["rms"]) < noise


def test_command_line_writes_the_baseline_table(tmp_path, baseline):
    subprocess.run([sys.executable, "-m", "ehlib", "baseline", "--out", str(tmp_path),
                    "--seed", "0"], check=True, capture_output=True, timeout=600)
    table = pd.read_csv(tmp_path / "baseline.csv")
    assert list(table.columns) == ["amplitude_mm", "max_error_um", "rms_error_um"]
    np.testing.assert_allclose(table["amplitude_mm"], cam.AMPLITUDES_MM)
    np.testing.assert_allclose(table["max_error_um"], baseline.table()["max_error_um"], atol=0.01)
