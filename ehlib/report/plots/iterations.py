"""Figures of the iterations (Sections 6-7 and the headline design): a result, Table 1's errors,
the scaling study of Figure 9, the learning curves, and every figure of a reproduction."""
from __future__ import annotations

import numpy as np
from matplotlib.lines import Line2D

from ...experiments.methods import Learning, Repetitive
from .identification import prediction_errors
from .appearance import (MIN_FONT_PT, UM, figure, legend_above, legend_right, legend_top,
                         set_title, wrap)


def iteration_result(run, axes=None, title=None):
    """Figures 5 and 8: the perturbed reference and outputs (top), the perturbed inputs split into
    feedforward and repetitive correction (bottom); ``title`` (optional) above the figure, e.g.
    :func:`result_title`."""
    if axes is None:
        _, axes = figure(2, 1, height=5.4, sharex=True)
    j = np.arange(run.r_delta.size)
    tail = slice(run.loop.n_cycles - 10, run.loop.n_cycles)
    axes[0].plot(j, run.r_delta * UM, "k:", label="scaled perturbed reference")
    axes[0].plot(j, run.simulated_output * UM, "k--", label="simulated perturbed output")
    axes[0].plot(j, run.loop.output[tail].mean(axis=0) * UM, "k-", label="rig perturbed output")
    axes[0].set_ylabel("$\\mu$m")
    legend_right(axes[0], width=16)
    axes[1].plot(j, run.loop.input[tail].mean(axis=0) * UM, "k-", label="rig perturbed input")
    axes[1].plot(j, run.feedforward * UM, "k:", label="perturbed feedforward input")
    axes[1].plot(j, run.loop.repetitive[tail].mean(axis=0) * UM, "k--",
                 label="perturbed repetitive input")
    axes[1].set_ylabel("$\\mu$m")
    axes[1].set_xlabel("point of the period $j$")
    legend_right(axes[1], width=16)
    set_title(axes[0], title)
    return axes


def result_title(it):
    """A figure title from the code: the iteration's structure (for the repetitive method), the
    scaling of its result and the verdict, e.g. "iteration 1: order 2, window 3, output
    scheduling; best scaling 75% of the perturbed reference; result accepted"."""
    parts = []
    if isinstance(it.design.method, Repetitive):
        order, window, scheduling = it.structure
        parts.append(f"order {order}, window {window}, {scheduling} scheduling")
        if np.isfinite(it.scaling):
            parts.append(f"best scaling {100 * it.scaling:.0f}% of the perturbed reference")
    verdict = it.decision.verdict if it.decision is not None else "no result"
    parts.append(f"result {verdict}")
    return f"iteration {it.index}: " + "; ".join(parts)


def full_reference_errors(errors, labels, styles=(":", "--", "-"), ax=None):
    """Figure 7: tracking errors r - x_am for the full reference, one curve per stage (microns)."""
    if ax is None:
        _, ax = figure(height=3.6)
    for k, (e, label) in enumerate(zip(errors, labels)):
        ax.plot(np.arange(e.size), e * UM, color="k", linestyle=styles[k % len(styles)],
                label=label)
    ax.set_ylabel("tracking error ($\\mu$m)")
    ax.set_xlabel("point of the period $j$")
    legend_above(ax)
    return ax


def full_reference_errors_by_design(reproductions, axes=None):
    """Figure 7 for several labelled reproductions, one panel each: the repeatable error
    r - x_am (averaged over the revolutions of each stage's measurement) of the nominal in force
    after each stage. A stage whose iteration was not accepted leaves the previous curve in force:
    it is drawn in grey over it, and its verdict is named in the panel's title. Each iteration's
    own result, kept or not (what the design did), is drawn thin in colour. One legend, above
    the panels, for the line of each stage."""
    if axes is None:
        _, axes = figure(len(reproductions), 1, height=2.3 * len(reproductions) + 0.6,
                          sharex=True, sharey=True, squeeze=False)
        axes = axes[:, 0]
    styles = (":", "--", "-", "-.")
    stages = 0
    for ax, (label, rep) in zip(axes, reproductions.items()):
        table = rep.table1()
        set_aside = []
        for k, e in enumerate(rep.full_errors()):
            kept = k == 0 or bool(table["accepted"].iloc[k])
            if not kept:
                set_aside.append(f"iteration {k} {table['verdict'].iloc[k]}")
            ax.plot(np.arange(e.size), e * UM, color="k" if kept else "0.6",
                    linestyle=styles[k % len(styles)], lw=1.2 if kept else 2.4,
                    zorder=3 if kept else 2)
            stages = max(stages, k + 1)
        for it in rep.iterations:
            if it.candidate is not None:
                e = it.reference - it.candidate.output
                ax.plot(np.arange(e.size), e * UM, color=RESULT_COLOURS[(it.index - 1) % 4],
                        lw=0.9, zorder=4)
        title = label + (f" — {', '.join(set_aside)} (grey)" if set_aside else "")
        ax.set_title(wrap(title, 80), fontsize=10)
        ax.set_ylabel("error ($\\mu$m)")
    axes[-1].set_xlabel("point of the period $j$")
    handles = [Line2D([], [], color="k", ls=styles[k % len(styles)], lw=1.2)
               for k in range(stages)]
    labels = ["nominal"] + [f"after iteration {k}" for k in range(1, stages)]
    handles.append(Line2D([], [], color="0.6", lw=2.4))
    labels.append("not accepted: the previous curve stays in force")
    for k in range(1, stages):
        handles.append(Line2D([], [], color=RESULT_COLOURS[(k - 1) % 4], lw=0.9))
        labels.append(f"iteration {k}'s result, kept or not")
    legend_top(axes[0], handles, labels, ncol=2)
    return axes


#: The colours of each iteration's own result (Figure 7, Figure 9).
RESULT_COLOURS = ("tab:red", "tab:blue", "tab:green", "tab:purple")


def scaling_over_seeds(study, design, paper_best=50.0, axes=None):
    """Figure 9 over the seeds: for each iteration of ``design`` in a study's rows (the columns
    ``prms_sNN_um``, the scaled perturbed reference's RMS error on the rig, Figure 9's own
    measure, and ``rms_sNN_um``, the full reference's), the median over the seeds at each
    scaling tried with the band from the lowest to the highest seed, the paper's best scaling
    marked. Scalings that no seed ran are left out."""
    g = study[study.design == design] if "design" in study else study
    if g.empty:
        raise ValueError(f"design: no rows of {design!r}")
    if axes is None:
        _, axes = figure(2, 1, height=5.6, sharex=True)
    markers = ("o", "*", "s", "^")
    for panel, (prefix, ylabel) in enumerate((("prms", "perturbed RMS error ($\\mu$m)"),
                                              ("rms", "full-reference RMS error ($\\mu$m)"))):
        ax = axes[panel]
        for k, (stage, t) in enumerate(g[g.stage != "nominal"].groupby("stage", sort=True)):
            cols = sorted((int(c.split("_s")[1][:-3]), c) for c in t.columns
                          if c.startswith(f"{prefix}_s") and c.endswith("_um"))
            cols = [(s, c) for s, c in cols if t[c].notna().any()]
            s = np.array([p for p, _ in cols], float)
            v = t[[c for _, c in cols]].to_numpy(float)
            med = np.nanmedian(v, axis=0) * 1.0
            ax.fill_between(s, np.nanmin(v, axis=0), np.nanmax(v, axis=0),
                            color=RESULT_COLOURS[k % 4], alpha=0.18, lw=0)
            ax.plot(s, med, "-" + markers[k % 4], color=RESULT_COLOURS[k % 4],
                    label=f"{stage}: median over {len(t)} seeds (band: lowest to highest)")
        ax.axvline(paper_best, color="k", ls="--", lw=0.9)
        ax.set_ylabel(ylabel)
    axes[0].annotate("the paper's best, 50%", (paper_best, 1.0), xytext=(4, -12),
                     xycoords=("data", "axes fraction"), textcoords="offset points",
                     fontsize=MIN_FONT_PT)
    axes[-1].set_xlabel("scaling of the perturbed reference (%)")
    legend_above(axes[0], ncol=1)
    return axes


def scaling_rms(iterations, axes=None, floor=None):
    """Figure 9: RMS error against the scaling of the perturbed reference, from 0% ("do nothing":
    the nominal input) to the largest scaling tried. Top, the paper's figure: the perturbed
    error on the rig (markers) and in the simulation on the model (lines); at 0% the rig's is the
    nominal's own revolution-to-revolution variation and the simulation's zero. Below it (the
    second of two ``axes``), the full-reference RMS on the rig with the loop running, at 0% the
    fresh measurement of the nominal, which the result must beat, and the result itself (the
    best run's input held fixed and measured afresh: what the decision and Table 1 use), a cross
    for the first iteration and a plus for the second (a diamond, a triangle for more). With one
    ``axes`` (a single Axes) only the paper's panel is drawn.

    ``floor`` (m, optional): the non-repeatable RMS error of the rig, drawn as a labelled
    horizontal line (no input can bring the RMS error below it).
    """
    if floor is not None and (not np.isfinite(floor) or floor < 0):
        raise ValueError(f"floor: expected a non-negative RMS error in metres, got {floor}")
    if axes is None:
        _, axes = figure(2, 1, height=6.0, sharex=True)
    axes = np.atleast_1d(axes)
    markers, lines = ("o", "*", "s", "^"), (":", "--", "-.", "-")
    results, colours = ("x", "+", "D", "v"), ("tab:red", "tab:blue", "tab:green", "tab:purple")
    for k, it in enumerate(iterations):
        check = it.nominal_check
        # doing nothing: the perturbed error is the nominal's deviation from its own average
        quiet = np.mean(np.sqrt(np.mean((check.output[None, :] - (it.reference - check.error))
                                        ** 2, axis=1)))
        s = np.r_[0.0, [r.scaling for r in it.runs]] * 100
        rig = np.r_[quiet, [r.perturbed_metrics["rms"] for r in it.runs]] * UM
        sim = np.r_[0.0, [r.simulated_metrics["rms"] for r in it.runs]] * UM
        axes[0].plot(s, rig, "k" + markers[k % 4], ls="none", ms=7,
                     label=f"rig: iteration {it.index}")
        axes[0].plot(s, sim, "k" + lines[k % 4], label=f"simulation: iteration {it.index}")
        if axes.size > 1:
            full = np.r_[check.metrics["rms"], [r.full_metrics["rms"] for r in it.runs]] * UM
            axes[1].plot(s, full, "k" + lines[k % 4] + markers[k % 4], ms=6,
                         label=f"rig, loop running: iteration {it.index}")
            if it.candidate is not None and np.isfinite(it.scaling):
                axes[1].plot([100 * it.scaling], [it.candidate.metrics["rms"] * UM],
                             results[k % 4], color=colours[k % 4], ms=10, mew=2, ls="none",
                             label=f"result, input held fixed: iteration {it.index}")
    for k, ax in enumerate(axes):
        if floor is not None:
            ax.axhline(floor * UM, color="gray", ls="--", lw=1, label="non-repeatable RMS floor")
        legend_above(ax, ncol=3 if k == 0 else 2)
    axes[-1].set_xlabel("scaling of the perturbed reference (%)")
    axes[0].set_ylabel("perturbed RMS error ($\\mu$m)")
    if axes.size > 1:
        axes[1].set_ylabel("full-reference RMS error ($\\mu$m)")
    return axes


def error_by_iteration(reproductions, floor=None, axes=None):
    """Full-reference max and RMS error against iteration, one line per labelled reproduction."""
    if axes is None:
        _, axes = figure(1, 2, height=3.4)
    for label, rep in reproductions.items():
        t = rep.table1()
        k = np.arange(len(t))
        axes[0].plot(k, t["max_error_um"], "o-", ms=4, label=label)
        axes[1].plot(k, t["rms_error_um"], "o-", ms=4, label=label)
    if floor is not None:
        axes[1].axhline(floor * UM, color="gray", ls="--", lw=1, label="non-repeatable floor")
    axes[0].set_ylabel("max error ($\\mu$m)")
    axes[1].set_ylabel("RMS error ($\\mu$m)")
    for ax in axes:
        ax.set_xlabel("iteration (0: nominal)")
    handles, labels = axes[1].get_legend_handles_labels()
    legend_top(axes[0], handles, labels, ncol=len(labels))
    return axes


def learning_result(iteration, axes=None, title=None):
    """Figures 5 and 8 for the learning design: the perturbed reference, the output the model
    predicts for the learnt input and the rig's (top); the learnt perturbed input (bottom);
    ``title`` (optional) above the figure, e.g. :func:`result_title`."""
    if axes is None:
        _, axes = figure(2, 1, height=5.4, sharex=True)
    it = iteration
    du = it.candidate_input - it.data.in_nom        # the iteration's result (its best trial)
    r_delta = it.reference - it.data.x_nom
    j = np.arange(du.size)
    axes[0].plot(j, r_delta * UM, "k:", label="perturbed reference $r - x_{amNOM}$")
    axes[0].plot(j, it.law.G @ du * UM, "k--", label="perturbed output predicted by the model")
    axes[0].plot(j, (it.candidate.output - it.data.x_nom) * UM, "k-",
                 label="rig perturbed output")
    axes[0].set_ylabel("$\\mu$m")
    legend_right(axes[0], width=16)
    axes[1].plot(j, du * UM, "k-", label="learnt perturbed input $\\Delta in_{xam}$")
    axes[1].set_ylabel("$\\mu$m")
    axes[1].set_xlabel("point of the period $j$")
    legend_right(axes[1], width=16)
    set_title(axes[0], title)
    return axes


def learning_curve(iterations, ax=None, window=5):
    """Figure 9 for the learning design: RMS error of each trial on the rig (markers), its
    running median over ``window`` neighbouring trials (grey), the trial chosen as the result
    (the lowest running median, :meth:`ehlib.core.learning.LearningResult.best_trial`; ringed) and what
    the same updates give on the identified model (lines), one set per iteration."""
    if ax is None:
        _, ax = figure(height=3.8)
    markers, lines = ("o", "*", "s", "^"), (":", "--", "-.", "-")
    for k, it in enumerate(iterations):
        if it.learning is None:
            continue
        t = np.arange(it.learning.n_trials)          # trials counted from 1 on the axis
        rms = it.learning.trial_rms() * UM
        smooth = it.learning.running_median(window) * UM
        best = it.learning.best_trial(window)
        ax.plot(t + 1, rms, "k" + markers[k % 4], ls="none", ms=4, label=f"rig: iteration {it.index}")
        ax.plot(t + 1, smooth, color="0.6", lw=1.2,
                label=f"running median of {window}" if k == 0 else None)
        ax.plot([best + 1], [smooth[best]], "o", ms=11, mfc="none", mec="tab:red", mew=1.5,
                label=f"chosen: trial {best + 1} (iteration {it.index})")
        ax.plot(t + 1, it.simulated_trial_rms() * UM, "k" + lines[k % 4],
                label=f"model: iteration {it.index}")
    ax.set_xlabel("trial (each input held for a few revolutions)")
    ax.set_ylabel("RMS error ($\\mu$m)")
    legend_right(ax, width=18)
    return ax


def reproduction_figures(rep):
    """Name -> drawing function of Figures 4 to 9 for a reproduction (the command line's set)."""
    its = rep.iterations
    figures = {}
    if not its:
        return figures
    first = its[0]
    labels = ["nominal"] + [f"after iteration {it.index}" for it in its]
    figures["figure4"] = lambda: prediction_errors(first.identification.prediction_errors())
    figures["figure7"] = lambda: full_reference_errors(rep.full_errors(), labels,
                                                       styles=(":", "--", "-", "-."))
    learning = isinstance(rep.design.method, Learning)
    result = (lambda it: learning_result(it)) if learning else (lambda it: iteration_result(it.best))
    figures["figure9"] = (lambda: learning_curve(its)) if learning else (
        lambda: scaling_rms([it for it in its if it.runs]))
    for it, name in zip(its[:2], ("figure5", "figure8")):
        if it.candidate is not None:
            figures[name] = (lambda it=it: result(it))
    if len(its) > 1:
        figures["figure6"] = lambda: prediction_errors(
            rep.prediction_comparison(2), labels=("new periodic model", "previous model"))
    return figures
