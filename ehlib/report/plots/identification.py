"""Figures of the identification (Sections 4, 6 and 7): prediction errors, the periodic
coefficients, the structure chosen and the re-linearisation."""
from __future__ import annotations

import numpy as np

from .appearance import MIN_FONT_PT, UM, figure, legend_above, legend_below


def prediction_errors(stats, labels=("periodic", "time-invariant"), styles=("-", ":"), axes=None,
                      mark=None):
    """Mean and standard deviation of the one-step prediction error at each point (microns).

    ``stats`` is a DataFrame with one column level per model, each with ``mean`` and ``std``
    columns (``ehlib.experiments.iteration.PeriodicIdentification.prediction_errors``).
    ``mark``: a point of the period marked on both panels (the paper's $j = 80$, where it
    finds the largest difference), or None.
    """
    if axes is None:
        _, axes = figure(2, 1, height=4.8, sharex=True)
    for label, style in zip(labels, styles):
        axes[0].plot(stats.index, stats[label]["mean"] * UM, "k" + style, label=label)
        axes[1].plot(stats.index, stats[label]["std"] * UM, "k" + style, label=label)
    if mark is not None:
        for ax in axes:
            ax.axvline(mark, color="tab:red", lw=0.9, ls="--", zorder=0)
        axes[1].annotate(f"the paper's $j = {mark:.0f}$", (mark, 1.0), xytext=(4, -12),
                         xycoords=("data", "axes fraction"), textcoords="offset points",
                         color="tab:red", fontsize=MIN_FONT_PT)
    axes[0].set_ylabel("mean ($\\mu$m)")
    axes[1].set_ylabel("std. dev. ($\\mu$m)")
    axes[1].set_xlabel("point of the period $j$")
    legend_above(axes[0])
    return axes


def robust_range(values, percentiles=(5.0, 95.0), margin=0.5):
    """A plotting range that a few spikes do not set: the ``percentiles`` of the finite
    ``values``, widened on each side by ``margin`` times their spread. Returns ``(low, high)``."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        raise ValueError("values: no finite value to take a range of")
    low, high = np.percentile(v, percentiles)
    spread = high - low if high > low else max(abs(high), 1.0)
    return float(low - margin * spread), float(high + margin * spread)


def periodic_coefficients(model, axes=None, percentiles=(5.0, 95.0)):
    """Coefficients of a periodic ARX model along the period: A_1..A_3, B, and the local gain.

    The local static gain B_j(1)/A_j(1) of a high-order model has spikes where A_j(1) nearly
    vanishes; its axis shows the robust range of :func:`robust_range` (``percentiles``) and
    marks the points outside it with triangles at the edge, pointing the way they leave.
    """
    if axes is None:
        _, axes = figure(3, 1, height=6.0, sharex=True)
    j = np.arange(model.period)
    for i in range(1, min(4, model.na + 1)):
        axes[0].plot(j, model.A[:, i], label=f"$A_{i}$")
    legend_above(axes[0])
    for i in range(min(6, model.nb + 1)):
        axes[1].plot(j, model.B[:, i] * 1e3, label=f"$B_{i}$")
    axes[1].set_ylabel("$\\times 10^{-3}$")
    legend_above(axes[1])
    gain = model.B.sum(axis=1) / model.A.sum(axis=1)
    low, high = robust_range(gain, percentiles)
    axes[2].plot(j, np.clip(gain, low, high), "k", lw=1.0)
    above, below = gain > high, gain < low
    if above.any():
        axes[2].plot(j[above], np.full(above.sum(), high), "v", color="C3", ms=5,
                     label=f"beyond the axis ({above.sum() + below.sum()} points)")
    if below.any():
        axes[2].plot(j[below], np.full(below.sum(), low), "^", color="C3", ms=5,
                     label=None if above.any() else f"beyond the axis ({below.sum()} points)")
    axes[2].set_ylim(low, high)
    axes[2].set_ylabel("$B_j(1)/A_j(1)$")
    axes[2].set_xlabel("point of the period $j$")
    if above.any() or below.any():
        legend_above(axes[2])
    return axes


def structure_choice(table, axes=None):
    """The structure chosen from data (:meth:`ehlib.experiments.iteration.Iteration.structure_table`) against
    the order: left, the selection criterion (the design's perturbed RMS error on the validation
    ensemble, :mod:`ehlib.experiments.structure_by_control`), one line per window and scheduling, the chosen candidate
    circled; right, the one-step prediction error of each structure's model on the validation
    run, which would choose otherwise."""
    if axes is None:
        _, axes = figure(1, 2, height=4.2)
    styles = {(0, "output"): "k-o", (0, "input"): "k--s", (3, "output"): "-o", (3, "input"): "--s"}
    for (window, scheduling), g in table.groupby(["window", "scheduling"], sort=False):
        style = styles.get((window, scheduling), "-^")
        color = "k" if window == 0 else "tab:blue"
        axes[0].plot(g.order, g.criterion_um, style.lstrip("k"), color=color, ms=4,
                     label=f"window {window}, {scheduling} scheduling")
    chosen = table[table.chosen]
    axes[0].plot(chosen.order, chosen.criterion_um, "o", ms=13, mfc="none", color="tab:red",
                 label="chosen")
    axes[0].set_yscale("log")
    axes[0].set_ylabel("criterion: perturbed RMS on\nthe validation models ($\\mu$m)")
    for window, g in table.drop_duplicates(["order", "window"]).groupby("window"):
        axes[1].plot(g.order, g.held_out_prediction_um, "-o", ms=4,
                     color="k" if window == 0 else "tab:blue", label=f"window {window}")
    axes[1].set_ylabel("one-step prediction RMS,\nvalidation run ($\\mu$m)")
    legend_below(axes[0], ncol=2)
    legend_above(axes[1])
    for ax in axes:
        ax.set_xlabel("model order")
    return axes


def relinearisation(stats, axes=None):
    """Figure 6 with its two effects apart (:meth:`ehlib.experiments.procedure.Reproduction.relinearisation`):
    the RMS one-step prediction error at each point on the second iteration's validation run.
    (a) The re-linearisation alone: the previous model against a model of the same structure
    identified about the new nominal. (b) The structure: that model against the one chosen now.
    The panels are stacked, each with its legend above it."""
    if axes is None:
        _, axes = figure(2, 1, height=5.6, sharex=True, sharey=True)
    pairs = ((("previous model", ":"), ("previous structure, new nominal", "-")),
             (("previous structure, new nominal", ":"), ("new model", "-")))
    titles = ("(a) same structure, new nominal", "(b) the structure chosen anew")
    for ax, pair, title in zip(axes, pairs, titles):
        for label, line in pair:
            ax.plot(stats.index, stats[label]["rms"] * UM, "k" + line, lw=1.2,
                    label=f"{label}: mean {stats[label]['rms'].mean() * UM:.2f} $\\mu$m")
        ax.set_ylabel("RMS error ($\\mu$m)")
        legend_above(ax, ncol=1)
        ax.set_title(title, fontsize=10, loc="right")
    axes[-1].set_xlabel("point of the period $j$")
    return axes
