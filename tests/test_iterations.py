"""Successive identification and control on the rig (Sections 6-7): the procedure and its CLI."""
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from ehlib.procedure import reproduce


@pytest.fixture(scope="module")
def one_iteration():
    return reproduce(seed=0, iterations=1, order=2, window=3)


def test_an_iteration_records_what_the_figures_need(one_iteration):
    it = one_iteration.iterations[0]
    assert it.stability.stable
    assert [r.scaling for r in it.runs] == [0.25, 0.5, 0.75, 1.0]
    for run in it.runs:
        assert run.r_delta.shape == (200,) and run.feedforward.shape == (200,)
        np.testing.assert_allclose(run.r_delta, run.scaling * it.nominal_error)
        if not run.diverged:
            assert run.loop.error.shape == (150, 200)
            assert np.isfinite(run.full_metrics["rms"])
    table = one_iteration.table1()
    assert list(table["stage"]) == ["nominal", "iteration 1"]


def test_the_simulated_perturbed_error_scales_with_the_reference(one_iteration):
    """On the linear model the loop is linear: the offline error is proportional to s."""
    runs = one_iteration.iterations[0].runs
    ratios = [r.simulated_metrics["rms"] / r.scaling for r in runs]
    np.testing.assert_allclose(ratios, ratios[0], rtol=1e-3)


def test_command_line_reproduce_is_deterministic(tmp_path, one_iteration):
    cmd = [sys.executable, "-m", "ehlib", "reproduce", "--out", str(tmp_path), "--seed", "0",
           "--iterations", "1", "--order", "2", "--window", "3"]
    subprocess.run(cmd, check=True, capture_output=True, timeout=900)
    table = pd.read_csv(tmp_path / "table1.csv")
    assert list(table.columns) == ["stage", "max_error_um", "rms_error_um", "spectral_radius",
                                   "scaling"]
    ours = one_iteration.table1()
    np.testing.assert_allclose(table["rms_error_um"], ours["rms_error_um"].round(3), atol=1e-3)
    assert (tmp_path / "figure4.png").is_file() and (tmp_path / "figure9.png").is_file()
