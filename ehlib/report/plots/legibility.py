"""What keeps a figure from being read in the book (the legibility test and the chapters' own
checks use it)."""
from __future__ import annotations

import matplotlib as mpl
import numpy as np
from matplotlib.collections import Collection
from matplotlib.lines import Line2D
from matplotlib.patches import Rectangle
from matplotlib.transforms import Bbox

from .appearance import MIN_FONT_PT, PNG_WIDTH_IN, drawn_text_sizes


def legibility_problems(fig):
    """What keeps ``fig`` from being read in the book, as sentences (none: legible): a PNG wider
    than :data:`PNG_WIDTH_IN` (its tight bounding box and savefig's pad), text below
    :data:`MIN_FONT_PT`, axes
    (with their tick labels and labels) running into each other, a legend over the data (a line,
    marker or bar of the axes it sits on, or of any axes for a figure legend)."""
    problems = []
    renderer = fig.canvas.get_renderer()
    fig.draw(renderer)
    width = fig.get_tightbbox(renderer).width + 2 * mpl.rcParams["savefig.pad_inches"]
    if width > PNG_WIDTH_IN + 0.01:
        problems.append(f"{width:.2f} in wide as a PNG (at most {PNG_WIDTH_IN:g})")
    sizes = drawn_text_sizes(fig)
    if sizes and min(sizes) < MIN_FONT_PT:
        problems.append(f"text at {min(sizes):g} pt (at least {MIN_FONT_PT:g})")
    problems += _colliding_axes(fig, renderer)
    for ax in fig.axes:
        legend = ax.get_legend()
        if legend is not None and legend.get_visible() and _covers_data(legend, [ax], renderer):
            problems.append(f"the legend of the axes “{_name(ax)}” covers its data")
    for legend in fig.legends:
        if _covers_data(legend, fig.axes, renderer):
            problems.append("the figure's legend covers data")
    return problems


def _name(ax):
    return (ax.get_title() or ax.get_ylabel() or ax.get_xlabel()
            or f"number {ax.figure.axes.index(ax) + 1}").replace("\n", " ")


def _colliding_axes(fig, renderer):
    """Pairs of axes (twins taken together) whose drawn extents overlap."""
    groups = {}
    for ax in fig.axes:
        if ax.get_visible():
            key = tuple(np.round(ax.get_position().bounds, 4))
            groups.setdefault(key, []).append(ax)
    boxes = [(axs, Bbox.union([a.get_tightbbox(renderer) for a in axs]))
             for axs in groups.values()]
    found = []
    for i, (first, a) in enumerate(boxes):
        for second, b in boxes[i + 1:]:
            overlap = Bbox.intersection(a, b)
            if overlap is not None and overlap.width > 1 and overlap.height > 1:
                found.append(f"the axes “{_name(first[0])}” and “{_name(second[0])}” run into "
                             "each other")
    return found


def _covers_data(legend, axes, renderer):
    """Whether ``legend`` lies over a line, marker or bar drawn in any of ``axes``."""
    box = legend.get_window_extent(renderer)
    for ax in axes:
        inside = ax.get_window_extent(renderer)
        for artist in ax.get_children():
            if not artist.get_visible() or artist is legend:
                continue
            if isinstance(artist, Line2D) and len(artist.get_xdata()):
                path = artist.get_transform().transform_path(artist.get_path())
                if path.intersects_bbox(box, filled=False) and path.intersects_bbox(inside):
                    return True
            elif isinstance(artist, Rectangle) and artist is not ax.patch:
                extent = artist.get_window_extent(renderer)
                if extent.overlaps(box) and extent.width > 0 and extent.height > 0:
                    return True
            elif isinstance(artist, Collection) and len(artist.get_offsets()):
                x, y = artist.get_offset_transform().transform(artist.get_offsets()).T
                if np.any((x >= box.x0) & (x <= box.x1) & (y >= box.y0) & (y <= box.y1)):
                    return True
    return False
