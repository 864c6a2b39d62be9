"""Figures of the studies: the map of the paper's fixed-order design and the learning band's
trade-off."""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.lines import Line2D

from ...studies.kinds import SPECTRUM_BANDS_HZ
from .appearance import FIGURE_WIDTH_IN, MIN_FONT_PT, MM, UM, figure, legend_above


def order_map(summary, axes=None, value="rms_ratio"):
    """Heat maps of where the paper's fixed-order design works (:func:`ehlib.report.summaries.map_summary`):
    one panel per noise setting, one above the other; rows order x scheduling, columns
    identification revolutions x excitation; the colour and the upper number the median ``value``
    (the error after two iterations as a share of the nominal), the lower the share of accepted
    results."""
    noises = list(dict.fromkeys(summary["noise"]))
    rows = list(dict.fromkeys(zip(summary.order, summary.scheduling)))
    cols = list(dict.fromkeys(zip(summary.revolutions, summary.excitation_um)))
    if axes is None:
        _, axes = figure(len(noises), 1, height=0.4 * len(rows) * len(noises) + 1.4,
                          sharex=True, squeeze=False)
        axes = axes[:, 0]
    image = None
    for ax, noise in zip(axes, noises):
        g = summary[summary.noise == noise].set_index(["order", "scheduling", "revolutions",
                                                       "excitation_um"])
        grid = np.array([[g.loc[r + c, value] for c in cols] for r in rows])
        share = np.array([[g.loc[r + c, "accepted"] for c in cols] for r in rows])
        image = ax.imshow(np.clip(grid, 0, 2), cmap="RdYlGn_r", vmin=0.2, vmax=1.8,
                          aspect="auto")
        for i in range(len(rows)):
            for j in range(len(cols)):
                ax.text(j, i, f"{grid[i, j]:.2f}  {share[i, j]:.0%}", ha="center", va="center",
                        fontsize=MIN_FONT_PT)
        ax.set_xticks(range(len(cols)), [f"{m} rev\n{a:.0f} µm" for m, a in cols])
        ax.set_yticks(range(len(rows)), [f"order {o}, {sch}" for o, sch in rows])
        ax.set_title(f"rig noise: {noise}", fontsize=10)
        ax.grid(False)
    axes[-1].set_xlabel("identification revolutions and excitation")
    ax.figure.colorbar(image, ax=list(axes), shrink=0.8,
                       label="error after 2 iterations / nominal (median RMS)")
    return axes


def band_tradeoff(summary, chosen=None, spool_limit=1.0, axes=None):
    """The learning band's trade-off (:func:`ehlib.report.summaries.band_summary`), four panels over the
    bands compared (the highest cam harmonic learnt): the error after two iterations as a share
    of the nominal (RMS and maximum); the final input deviation's RMS in each frequency band (µm);
    its peak (mm); and the main spool's peak travel against its stop (``spool_limit``, in rated
    travel). Markers are the medians over the seeds, bars their quartiles (the summary's
    ``_q25`` and ``_q75`` columns, where it has them); the ``chosen`` band is shaded."""


    if axes is None:
        _, axes = figure(2, 2, height=5.8, sharex=True)
    axes = np.asarray(axes).ravel()
    labels = list(summary["band"])
    x = np.arange(len(labels))

    def spread(ax, column, dx=0.0, scale=1.0, **style):
        median = summary[column].to_numpy() * scale
        if f"{column}_q25" in summary and f"{column}_q75" in summary:
            low = median - summary[f"{column}_q25"].to_numpy() * scale
            high = summary[f"{column}_q75"].to_numpy() * scale - median
            return ax.errorbar(x + dx, median, yerr=[low, high], capsize=2, elinewidth=1.0,
                               **style)
        return ax.plot(x + dx, median, **style)

    spread(axes[0], "rms_ratio", -0.06, fmt="o-", label="RMS")
    spread(axes[0], "max_ratio", 0.06, fmt="s--", label="maximum")
    axes[0].set_ylabel("error after 2 iterations\n/ nominal")
    legend_above(axes[0])
    colours = plt.cm.viridis(np.linspace(0.0, 0.9, len(SPECTRUM_BANDS_HZ)))
    offsets = np.linspace(-0.2, 0.2, len(SPECTRUM_BANDS_HZ))
    for (lo, hi), colour, dx in zip(SPECTRUM_BANDS_HZ, colours, offsets):
        spread(axes[1], f"input_{lo}_{hi}_hz_um", dx, fmt="o-", ms=3, color=colour,
               label=f"{lo}-{hi} Hz")
    axes[1].set_ylabel("input deviation, RMS\nin each band ($\\mu$m)")
    legend_above(axes[1], ncol=2)
    spread(axes[2], "input_peak_um", scale=MM / UM, fmt="k^-")
    axes[2].set_ylabel("input deviation,\npeak (mm)")
    axes[2].set_ylim(0, None)
    spread(axes[3], "spool_peak", fmt="o-")
    axes[3].axhline(spool_limit, color="r", ls=":", label="spool stop")
    axes[3].set_ylabel("main spool peak travel\n/ rated")
    axes[3].set_ylim(0.8, 1.05 * spool_limit)
    legend_above(axes[3])
    short = [label.replace("H = ", "") for label in labels]
    for ax in axes:
        ax.set_xticks(x, short)
        if chosen is not None and chosen in labels:
            ax.axvspan(labels.index(chosen) - 0.4, labels.index(chosen) + 0.4, color="0.9",
                       zorder=0)
    for ax in axes[2:]:
        ax.set_xlabel("highest cam harmonic learnt $H$")
    return axes


#: The colour of each direction verdict in the claims matrix (:func:`claims_matrix`).
DIRECTION_COLOURS = {"holds": "#1a9850", "holds in part": "#a6d96a",
                     "no material effect": "#c7c7c7", "undecided": "#fee08b",
                     "does not hold": "#d73027", "not applicable": "#f4f4f4",
                     "not testable here": "#ffffff"}
#: The mark of each size verdict (the paper's value against our seeds' range).
SIZE_MARKS = {"matches the paper": "=", "above the paper's value": "▲",
              "below the paper's value": "▼", "not comparable": ""}


def claims_matrix(claims, designs, rig="as-built", ax=None):
    """The claims ledger (:func:`ehlib.report.ledger.read`) as a picture: one row a claim, one
    column per design of ``designs`` (design -> column name), on ``rig``; each cell coloured by
    its direction verdict, with our median over the seeds and, where the paper gives one, the
    paper's value after a size mark (= the paper's value within our seeds' range, ▲ every seed
    above it, ▼ every seed below it). A blank cell: the claim is not tested for that design."""
    named = claims.change.fillna("") == "" if "change" in claims else True
    t = claims[named & (claims.rig == rig)]          # the designs as named, no open choice
    if t.empty:
        raise ValueError(f"rig: no ledger rows on {rig!r}")
    rows = [c for c in dict.fromkeys(t.claim) if set(t[t.claim == c].design) & set(designs)]
    cols = list(designs)
    if ax is None:
        height = 0.42 * len(rows) + 1.9
        fig, ax = plt.subplots(figsize=(FIGURE_WIDTH_IN, height))
        # the claims' names inside the figure's width (9 pt: about 0.07 in a character)
        fig.subplots_adjust(left=min(0.55, 0.07 * max(map(len, rows)) / FIGURE_WIDTH_IN + 0.01),
                            right=0.995, top=1 - 0.75 / height, bottom=1.05 / height)
    ax.set_xlim(-0.5, len(cols) - 0.5)
    ax.set_ylim(len(rows) - 0.5, -0.5)
    for i, claim in enumerate(rows):
        for j, design in enumerate(cols):
            hit = t[(t.claim == claim) & (t.design == design)]
            if hit.empty:
                continue
            r = hit.iloc[0]
            untestable = r.direction == "not testable here"
            ax.add_patch(plt.Rectangle((j - 0.5, i - 0.5), 1, 1,
                                       facecolor=DIRECTION_COLOURS[r.direction],
                                       edgecolor="0.7" if untestable else "white", linewidth=1.5,
                                       hatch="//" if untestable else None))
            # a quantity of whole numbers (points, per cent) is shown as one
            whole = all(float(v).is_integer() for v in (r.seed_min, r.seed_max, r.paper)
                        if np.isfinite(v))
            text = _short(r["median"], whole)
            if np.isfinite(r.paper) and r.direction not in ("not testable here",
                                                             "not applicable"):
                text += f"\n{SIZE_MARKS[r['size']]} {_short(r.paper, whole)}"
            ax.text(j, i, text, ha="center", va="center", fontsize=MIN_FONT_PT)
    ax.set_xticks(range(len(cols)), [designs[d].replace(", ", ",\n") for d in cols])
    ax.xaxis.tick_top()
    ax.set_yticks(range(len(rows)), rows)
    ax.tick_params(length=0)
    ax.grid(False)
    for side in ("top", "right", "bottom", "left"):
        ax.spines[side].set_visible(False)
    handles = [plt.Rectangle((0, 0), 1, 1, facecolor=c, edgecolor="#999999",
                             hatch="//" if v == "not testable here" else None)
               for v, c in DIRECTION_COLOURS.items()]
    ax.legend(handles, list(DIRECTION_COLOURS), loc="upper right", bbox_to_anchor=(1.0, -0.01),
              ncol=3, fontsize=MIN_FONT_PT, frameon=False, handlelength=1.2,
              columnspacing=0.8)
    return ax


def _short(v, whole=False):
    """A number as the matrix shows it: two decimals below 10, none above ("no result" where
    infinite); a quantity of ``whole`` numbers as it is (a median may end in .5)."""
    if not np.isfinite(v):
        return "no result"
    if whole:
        return f"{v:g}"
    return f"{v:.0f}" if abs(v) >= 10 else f"{v:.2f}"


def diagnosis_ladder(summary, paper_first=50 / 95, paper_second=22 / 95, axes=None):
    """The diagnosis ladder of the paper's design (:func:`ehlib.report.summaries.diagnosis_summary`):
    one panel per rig, one above the other; along the horizontal axis the rungs, from the rig's
    exact linearisation to the paper's design as written; for each scheduling convention the
    median over the seeds of the first and the second iteration's result over the baseline (RMS),
    with its distribution-free 95% interval; the paper's two values and 1 (no improvement) as
    lines. A median beyond the axis is a triangle at the top edge with its value beside it; a
    rung whose median is no result (on most seeds the design gave none) a cross there; an
    interval end beyond the axis ends there. The legend says both."""
    rigs = list(dict.fromkeys(summary.rig))
    rungs = list(dict.fromkeys(summary.rung))
    schedulings = list(dict.fromkeys(summary.scheduling))
    if axes is None:
        _, axes = figure(len(rigs), 1, height=2.6 * len(rigs) + 0.8, sharex=True, squeeze=False)
        axes = axes[:, 0]
    top = 1.6
    marks = {1: "o", 2: "s"}
    colours = {s: c for s, c in zip(schedulings, ("#1f77b4", "#d62728", "#2ca02c"))}
    width = 0.32
    for ax, rig in zip(axes, rigs):
        g = summary[summary.rig == rig].set_index(["rung", "scheduling"])
        for a, scheduling in enumerate(schedulings):
            for b, k in enumerate((1, 2)):
                x = np.arange(len(rungs)) + (a - 0.5) * width + (b - 0.5) * width / 2
                m = np.array([g.loc[(r, scheduling), f"it{k}_ratio_median"] for r in rungs])
                lo = np.array([g.loc[(r, scheduling), f"it{k}_ci_low"] for r in rungs])
                hi = np.array([g.loc[(r, scheduling), f"it{k}_ci_high"] for r in rungs])
                none = ~np.isfinite(m)
                beyond = (m >= top) & ~none
                shown = m.copy()
                m, lo, hi = (np.minimum(np.where(np.isfinite(v), v, top), top)
                             for v in (m, lo, hi))
                face = "white" if k == 2 else colours[scheduling]
                inside = ~beyond & ~none
                ax.errorbar(x[inside], m[inside], yerr=[(m - lo)[inside], (hi - m)[inside]],
                            fmt=marks[k], color=colours[scheduling], markerfacecolor=face,
                            capsize=2, linewidth=1, label=f"{scheduling}-scheduled, iteration {k}")
                ax.plot(x[beyond], m[beyond], "^", color=colours[scheduling],
                        markerfacecolor=face, ls="none")
                for xi, v in zip(x[beyond], shown[beyond]):
                    ax.annotate(_short(v), (xi, top), xytext=(0, -11), textcoords="offset points",
                                ha="center", fontsize=MIN_FONT_PT, color=colours[scheduling])
                ax.plot(x[none], m[none], "x", color=colours[scheduling], ls="none", mew=1.5)
        ax.axhline(1.0, color="black", linewidth=0.8)
        ax.axhline(paper_first, color="grey", linestyle="--", linewidth=0.8)
        ax.axhline(paper_second, color="grey", linestyle=":", linewidth=0.8)
        ax.text(len(rungs) - 0.45, paper_first, "paper, 1st", va="bottom", ha="right",
                fontsize=MIN_FONT_PT, color="grey")
        ax.text(len(rungs) - 0.45, paper_second, "paper, 2nd", va="bottom", ha="right",
                fontsize=MIN_FONT_PT, color="grey")
        ax.set_ylim(0, top * 1.02)
        ax.set_ylabel(f"result / baseline\n(RMS), {rig}")
    axes[-1].set_xticks(range(len(rungs)), rungs)
    axes[-1].set_xlabel("the model the design is built on")
    handles, labels = axes[0].get_legend_handles_labels()
    handles += [Line2D([], [], marker="^", color="0.4", ls="none"),
                Line2D([], [], marker="x", color="0.4", ls="none", mew=1.5)]
    labels += ["median beyond the axis (its value beside)", "no result on most seeds"]
    legend_above(axes[0], ncol=2, handles=handles, labels=labels)
    return axes


def choices_heatmap(summary, value="did_1", seeds="screen", ax=None,
                    label="result / fresh nominal (median RMS)", vmax=1.8):
    """The open choices as a heat map (:func:`ehlib.report.open_choices.open_choices_summary`): one
    row a choice (in the study's order), one column a rig, the output-scheduled columns left of
    the input-scheduled ones; the colour and the number the median ``value`` over the ``seeds``
    set (green below 1: better than the nominal); grey with "–" where no seed gave a result."""
    s = summary[summary.seeds == seeds]
    if s.empty:
        raise ValueError(f"seeds: no cells of the set {seeds!r}")
    choices = list(dict.fromkeys(s.choice))
    rigs = list(dict.fromkeys(s.rig))
    schedulings = list(dict.fromkeys(s.scheduling))
    columns = [(sch, r) for sch in schedulings for r in rigs]
    g = s.set_index(["choice", "scheduling", "rig"])[value]
    grid = np.array([[g.get((c, *k), np.nan) for k in columns] for c in choices], float)
    if ax is None:
        _, ax = figure(height=0.26 * len(choices) + 2.4)
    cmap = plt.get_cmap("RdYlGn_r").copy()
    cmap.set_bad("0.85")
    image = ax.imshow(np.ma.masked_invalid(np.clip(grid, 0, vmax)), cmap=cmap, vmin=2 - vmax,
                      vmax=vmax, aspect="auto")
    for i in range(grid.shape[0]):
        for j in range(grid.shape[1]):
            v = grid[i, j]
            ax.text(j, i, "–" if not np.isfinite(v) else (f"{v:.2f}" if v < 10 else f"{v:.0f}"),
                    ha="center", va="center", fontsize=MIN_FONT_PT)
    for k in range(1, len(schedulings)):
        ax.axvline(k * len(rigs) - 0.5, color="black", linewidth=1.5)
    ax.set_xticks(range(len(columns)), [r for _, r in columns], rotation=40, ha="left",
                  rotation_mode="anchor")
    ax.tick_params(axis="x", labelsize=MIN_FONT_PT, top=True, labeltop=True, bottom=False,
                   labelbottom=False)
    ax.set_yticks(range(len(choices)), choices)
    ax.tick_params(axis="y", labelsize=MIN_FONT_PT)
    for k, sch in enumerate(schedulings):
        ax.text((k + 0.5) * len(rigs) - 0.5, len(choices) - 0.4, f"{sch}-scheduled",
                ha="center", va="top", fontsize=MIN_FONT_PT + 1)
    ax.grid(False)
    ax.figure.colorbar(image, ax=ax, orientation="horizontal", shrink=0.7, pad=0.06,
                       aspect=40, label=label)
    return ax


def decides_scatter(summary, by="dc_learning_gain", value="did_1", seeds="screen", ax=None):
    """What one property of the paper's design says of what it does
    (:func:`ehlib.report.open_choices.open_choices_summary`): each cell of the ``seeds`` set
    (choice, rig, scheduling) at its median ``by`` (log scale) and median ``value``; one colour
    a rig, filled output-scheduled, open input-scheduled; 1 (no change) as a line."""
    s = summary[summary.seeds == seeds].dropna(subset=[by, value])
    if s.empty:
        raise ValueError(f"summary: no cells of {seeds!r} with {by} and {value}")
    if ax is None:
        _, ax = figure(height=3.6)
    colours = dict(zip(dict.fromkeys(s.rig), plt.rcParams["axes.prop_cycle"].by_key()["color"]))
    for (rig, scheduling), g in s.groupby(["rig", "scheduling"], sort=False):
        filled = scheduling == "output"
        ax.scatter(g[by], np.minimum(g[value], 2.0), s=22, color=colours[rig],
                   facecolors=colours[rig] if filled else "none", linewidths=1.1,
                   label=f"{rig}, {scheduling}-scheduled")
    ax.set_xscale("log")
    ax.axhline(1.0, color="black", linewidth=0.8)
    ax.set_ylim(0, 2.05)
    ax.set_xlabel("DC learning gain of the first iteration's models (median over points)"
                  if by == "dc_learning_gain" else by)
    ax.set_ylabel("result / fresh nominal\n(median RMS, at most 2)" if value == "did_1"
                  else value)
    legend_above(ax, ncol=2)
    return ax
