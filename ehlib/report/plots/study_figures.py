"""Figures of the studies: the map of the paper's fixed-order design and the learning band's
trade-off."""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from ...studies.kinds import SPECTRUM_BANDS_HZ
from .appearance import MIN_FONT_PT, MM, UM, figure, legend_above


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
