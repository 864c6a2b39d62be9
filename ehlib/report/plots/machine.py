"""Figures of "Your own periodic system" (chapter 11): coefficients against the truth, the
identification error grid, convergence against prediction, the closed loop and the trials."""
from __future__ import annotations

import numpy as np

from .appearance import UM, figure, legend_above, legend_right


def coefficients_against_truth(true, fitted, se=None, axes=None):
    """The coefficients of a periodic model along the period against the true ones: A_1 .. A_na
    (top), B_0 .. B_nb (bottom); a coefficient the true model does not have is zero there. The
    identified ones with bars of ``se`` (a pair (se_A, se_B) of
    :func:`ehlib.core.ident.periodic_standard_errors`, drawn at four standard errors) if given."""
    if axes is None:
        _, axes = figure(2, 1, height=5.0, sharex=True)

    def padded(values, width):
        out = np.zeros((values.shape[0], width))
        out[:, :values.shape[1]] = values
        return out

    j = np.arange(true.period)
    tA = padded(true.A[:, 1:], fitted.na)
    tB = padded(true.B, fitted.nb + 1)
    for ax, t, f, s, name in ((axes[0], tA, fitted.A[:, 1:], None if se is None else se[0], "A"),
                              (axes[1], tB, fitted.B, None if se is None else se[1], "B")):
        for i in range(f.shape[1]):
            k = i + 1 if name == "A" else i
            ax.plot(j, t[:, i], "-", color=f"C{i}", lw=1.2, label=f"${name}_{k}$ true")
            if s is None:
                ax.plot(j, f[:, i], ".", color=f"C{i}", label=f"${name}_{k}$ identified")
            else:
                ax.errorbar(j, f[:, i], yerr=4 * s[:, i], fmt=".", color=f"C{i}", ms=3,
                            elinewidth=0.6, label=f"${name}_{k}$ identified, ±4 s.e.")
        legend_right(ax, width=20)
    axes[1].set_xlabel("point of the period $j$")
    return axes


def identification_error_grid(table, ax=None):
    """The largest coefficient error against the periods of data, one line per noise level
    (``table``: columns ``cycles``, ``noise_um``, ``error``), log-log, with a 1/sqrt(periods)
    guide."""
    if ax is None:
        _, ax = figure(height=3.6)
    for k, (noise, g) in enumerate(table.groupby("noise_um")):
        ax.loglog(g["cycles"], g["error"], "o-", color=f"C{k}", label=f"noise {noise:g} µm")
    c = np.array(sorted(table["cycles"].unique()), dtype=float)
    top = table[table["cycles"] == c[0]]["error"].max()
    ax.loglog(c, top * np.sqrt(c[0] / c), "k:", lw=1.0,
              label=r"$\propto 1/\sqrt{\mathrm{periods}}$")
    ax.set_xlabel("periods of data")
    ax.set_ylabel("largest coefficient error")
    legend_right(ax, width=16)
    return ax


def convergence_against_prediction(rc_measured, rc_predicted_rate, ilc_measured, ilc_predicted,
                                   axes=None):
    """Left: the repetitive loop's change of the error from cycle to cycle (norm) on the true
    plant, with the decay its lifted spectral radius predicts; right: the learning trials' RMS
    error measured on the true plant and predicted by the lifted trial-domain recursion."""
    if axes is None:
        _, axes = figure(1, 2, height=3.4)
    k = np.arange(len(rc_measured))
    axes[0].semilogy(k, rc_measured, "o", ms=4, label="measured")
    axes[0].semilogy(k, rc_measured[0] * rc_predicted_rate ** k, "k--", lw=1.0,
                     label="lifted radius")
    axes[0].set_xlabel("cycle")
    axes[0].set_ylabel(r"$\|e_{k+1} - e_k\|$")
    legend_above(axes[0], ncol=1)
    t = np.arange(len(ilc_measured))
    axes[1].semilogy(t, ilc_measured, "o", ms=4, label="measured")
    axes[1].semilogy(t, ilc_predicted, "k--", lw=1.0, label="lifted prediction")
    axes[1].set_xlabel("trial")
    axes[1].set_ylabel("RMS error")
    legend_above(axes[1], ncol=1)
    return axes


def closed_loop_errors(runs, ax=None):
    """Chapter 11: the RMS error of each period of each run of the machine (µm, log scale);
    ``runs`` maps a label to the per-period RMS errors (m)."""
    if ax is None:
        _, ax = figure(height=3.4)
    styles = [("o-", 5), ("s-", 4), ("x--", 6)]
    for k, (label, values) in enumerate(runs.items()):
        marker, size = styles[k % len(styles)]
        ax.semilogy(np.arange(1, len(values) + 1), UM * np.asarray(values), marker, ms=size,
                    lw=1.0, color=f"C{k}", label=label)
    ax.set_xlabel("period")
    ax.set_ylabel("RMS error (µm)")
    legend_above(ax, ncol=len(runs))
    return ax


def learning_trials(trial_rms, levels=None, ax=None):
    """Chapter 11: the RMS error of each learning trial (µm, markers), with reference levels
    (``levels``: label -> value in m, dashed lines)."""
    if ax is None:
        _, ax = figure(height=3.4)
    t = np.arange(1, len(trial_rms) + 1)
    ax.plot(t, UM * np.asarray(trial_rms), "o-", ms=5, lw=1.0, label="learning trial")
    for k, (label, value) in enumerate((levels or {}).items()):
        ax.axhline(UM * value, color=f"C{k + 1}", ls="--", lw=1.2, label=label)
    ax.set_ylim(0, None)
    ax.set_xlabel("trial")
    ax.set_ylabel("RMS error (µm)")
    legend_above(ax, ncol=1 + len(levels or {}))
    return ax
