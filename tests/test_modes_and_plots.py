"""Named poles of the rig's linearisation (ehlib.rig.modes) and the figure helpers' new options."""
import io
import types

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from ehlib.report import plots  # noqa: E402
from ehlib.rig import inner_loop, modes, params
from ehlib.core.ident import PeriodicARXModel  # noqa: E402


@pytest.fixture(scope="module")
def rest():
    p = params.load_rig_parameters()
    return p, modes.named_poles(inner_loop.linearize(dict(p, coulomb_friction=0.0)))


def test_participation_shares_sum_to_one_and_pairs_are_listed_once(rest):
    _, table = rest
    shares = table[list(modes.STATE_NAMES)].sum(axis=1)
    assert np.allclose(shares, 1.0)
    assert all(s.imag >= 0 for s in table["pole"])
    assert len(table) + int(table["oscillatory"].sum()) == 8


def test_rest_poles_are_named_by_their_states(rest):
    p, table = rest
    pilot = table[(table["mode"] == "pilot stage") & table["oscillatory"]]
    oil = table[(table["mode"] == "oil column") & table["oscillatory"]]
    assert len(pilot) == 1 and len(oil) == 1
    # the pilot pair sits near the pilot's own natural frequency (lowered by the feedback wire)
    assert 0.8 * p["pilot_natural_frequency"] < pilot["frequency_hz"].iloc[0] < p["pilot_natural_frequency"]
    # the oil column is the hydraulic resonance, far below the pilot stage
    assert oil["frequency_hz"].iloc[0] < 0.3 * pilot["frequency_hz"].iloc[0]
    assert (table["mode"] == "common-mode pressure").sum() == 1
    assert modes.mode(inner_loop.linearize(dict(p, coulomb_friction=0.0)), "coil")["frequency_hz"] == \
        pytest.approx(1 / (2 * np.pi * p["coil_time_constant"]), rel=1e-3)


def test_participation_refuses_a_model_of_another_size():
    sys = types.SimpleNamespace(A=np.eye(3))
    with pytest.raises(ValueError, match="states"):
        modes.participation(sys)


def test_robust_range_ignores_spikes():
    values = np.r_[np.ones(95), 1e3, -1e3, np.nan, 1.1, 0.9]
    low, high = plots.robust_range(values)
    assert -1 < low < 1 < high < 3
    with pytest.raises(ValueError):
        plots.robust_range([np.nan])


def test_static_gain_panel_clips_and_marks_spikes():
    N = 40
    A = np.tile([1.0, -0.5], (N, 1))
    B = np.tile([0.5], (N, 1))
    A[7, 1] = -0.999                           # A_j(1) nearly zero: a spike of the static gain
    fig, axes = plt.subplots(3, 1)
    plots.periodic_coefficients(PeriodicARXModel(A=A, B=B, delay=1), axes=axes)
    low, high = axes[2].get_ylim()
    assert high < 100                          # the spike (500) does not set the axis
    marked = [line for line in axes[2].get_lines() if line.get_marker() in ("v", "^")]
    assert marked and marked[0].get_xdata()[0] == 7
    plt.close(fig)


def fake_iteration():
    """An iteration of two scalings and a nominal measured over two revolutions (metres)."""
    from ehlib.core.evaluation import Evaluation

    reference = np.zeros(4)
    error = np.array([[1.0, -1.0, 1.0, -1.0], [3.0, -3.0, 3.0, -3.0]]) * 1e-6   # RMS 1 and 3
    check = Evaluation(error=error, input=np.zeros(4), output=-error.mean(axis=0))
    runs = [types.SimpleNamespace(scaling=s, perturbed_metrics={"rms": p * 1e-6},
                                  simulated_metrics={"rms": m * 1e-6},
                                  full_metrics={"rms": f * 1e-6})
            for s, p, m, f in ((0.5, 20, 15, 30), (1.0, 40, 30, 50))]
    result = types.SimpleNamespace(metrics={"rms": 33e-6})      # the best run's input, held fixed
    return types.SimpleNamespace(index=1, runs=runs, nominal_check=check, reference=reference,
                                 candidate=result, scaling=0.5)


def test_scaling_rms_starts_at_doing_nothing_and_draws_the_floor():
    it = fake_iteration()
    fig, ax = plt.subplots()
    plots.scaling_rms([it], ax)                # one Axes: the paper's panel only
    rig, sim = ax.get_lines()[:2]
    assert list(rig.get_xdata()) == [0.0, 50.0, 100.0]
    # at 0% the rig's perturbed error is the nominal's deviation from its own average: 1 µm
    assert list(np.round(rig.get_ydata(), 6)) == [1.0, 20.0, 40.0]
    assert list(np.round(sim.get_ydata(), 6)) == [0.0, 15.0, 30.0]
    plt.close(fig)
    axes = plots.scaling_rms([it], floor=12e-6)
    full, cross = axes[1].get_lines()[:2]
    assert list(np.round(full.get_ydata(), 6)) == [2.0, 30.0, 50.0]      # the nominal's RMS: 2
    # the result held fixed, at its scaling: what the decision and Table 1 use
    assert list(cross.get_xdata()) == [50.0] and list(np.round(cross.get_ydata(), 6)) == [33.0]
    floor = [line for line in axes[0].get_lines() if line.get_label() == "non-repeatable RMS floor"]
    assert floor and floor[0].get_ydata()[0] == pytest.approx(12.0)
    with pytest.raises(ValueError):
        plots.scaling_rms([it], floor=float("nan"))
    plt.close("all")


def test_style_draws_at_150_dpi_with_readable_legends():
    plots.style()
    assert matplotlib.rcParams["figure.dpi"] == 150 and matplotlib.rcParams["savefig.dpi"] == 150
    assert matplotlib.rcParams["legend.fontsize"] >= 8


def test_a_figure_png_records_its_smallest_text_and_its_dpi():
    plots.style()
    fig, ax = plt.subplots(figsize=(4, 2))
    ax.plot([0, 1])
    ax.set_xlabel("$x_{am}$ ($\\mu$m)")
    ax.annotate("small", (0.5, 0.5), fontsize=6.5)
    assert min(plots.drawn_text_sizes(fig)) == 6.5
    facts = plots.png_facts(plots.png_bytes(fig))
    assert facts["smallest_text_pt"] == 6.5 and facts["dpi"] == plots.DPI
    ax.texts[0].set_visible(False)                 # what is not drawn does not count
    assert plots.png_facts(plots.png_bytes(fig))["smallest_text_pt"] == plots.MIN_FONT_PT
    plt.close(fig)
    fig, ax = plt.subplots()
    ax.axis("off")
    assert plots.png_facts(plots.png_bytes(fig))["smallest_text_pt"] == "none"
    plain = io.BytesIO()
    fig.savefig(plain, format="png")
    assert plots.png_facts(plain.getvalue())["smallest_text_pt"] is None
    plt.close(fig)
    with pytest.raises(ValueError):
        plots.png_facts(b"GIF89a")
