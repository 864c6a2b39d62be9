"""The book's figure style: the one-line chapter setup, figure and legend helpers, and the PNGs
that record the smallest text drawn in them.

Legible in the book: every figure's PNG is at most :data:`PNG_WIDTH_IN` wide and every text in
it at least :data:`MIN_FONT_PT`, so that the book's column at 1280 px (672 CSS px for a cell's
output), which shows a 150 dpi figure of that width scaled down, shows its smallest text at
9 pt (12 CSS px) or more; the figures are drawn :data:`FIGURE_WIDTH_IN` wide, with legends
outside the data. In a notebook, :func:`style` has every figure's PNG record the smallest
text drawn in it (:data:`SMALLEST_TEXT_KEY`), which the book's browser test reads.
"""
from __future__ import annotations

import io
import struct
import textwrap
import zlib

import matplotlib as mpl
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.backends.backend_agg import RendererAgg
from matplotlib.figure import Figure


UM = 1e6   # metres -> micrometres, at the plotting edge only


MM = 1e3   # metres -> millimetres


#: The smallest text in a figure, in points at the figure's own size.
MIN_FONT_PT = 9.0


#: The widest PNG of a figure, in inches: 1050 px at 150 dpi, shown at 672 px in the book's
#: column, keeps :data:`MIN_FONT_PT` at 9 pt there (9 pt x 150/72 px/pt x 672/1050 x 0.75 pt/px).
PNG_WIDTH_IN = 7.0


#: The width the figures are drawn at: their PNG adds savefig's pad (0.1 in) on each side.
FIGURE_WIDTH_IN = 6.8


DPI = 150


#: The PNG text chunk in which a figure's PNG records the smallest text drawn in it, in points.
SMALLEST_TEXT_KEY = "ehlib:smallest-text-pt"


def style():
    """The one-line setup at the top of every chapter: figure style and print options.

    Figures are drawn and saved at :data:`DPI` (150 dpi), no text smaller than
    :data:`MIN_FONT_PT`. In a notebook (IPython with the inline backend) every figure shown is
    drawn by :func:`png_bytes`, which records its smallest text in the PNG. Tables show every
    cell in full (pandas would cut text longer than 50 characters with "...").
    """
    mpl.rcParams.update({
        "figure.figsize": (FIGURE_WIDTH_IN, 3.6),
        "figure.dpi": DPI,
        "savefig.dpi": DPI,
        "axes.grid": True,
        "grid.alpha": 0.3,
        "axes.spines.top": False,
        "axes.spines.right": False,
        "font.size": 10,
        "axes.titlesize": 10,
        "xtick.labelsize": MIN_FONT_PT,
        "ytick.labelsize": MIN_FONT_PT,
        "legend.fontsize": MIN_FONT_PT,
        "legend.title_fontsize": MIN_FONT_PT,
        "legend.frameon": False,
        "lines.linewidth": 1.4,
    })
    np.set_printoptions(precision=4, suppress=True, linewidth=100)
    pd.set_option("display.max_colwidth", None)
    _show_figures_with_their_smallest_text()


def drawn_text_sizes(fig):
    """The size in points of every text drawing ``fig`` draws: tick labels, axis labels, titles,
    legends, annotations (each non-empty string the renderer is given; mathtext counts at its
    nominal size, its sub- and superscripts being smaller by the usual typographic ratio)."""
    sizes = []

    class Recording(RendererAgg):
        def draw_text(self, gc, x, y, s, prop, *args, **kwargs):
            if s.strip():
                sizes.append(prop.get_size_in_points())
            return super().draw_text(gc, x, y, s, prop, *args, **kwargs)

    width, height = fig.bbox.size
    fig.draw(Recording(width, height, fig.dpi))
    return sizes


def png_bytes(fig, **kwargs):
    """``fig`` as PNG bytes (IPython's drawing: tight bounding box, the figure's dpi and colours;
    ``kwargs`` for ``savefig``), with the smallest text drawn in it recorded in the text chunk
    :data:`SMALLEST_TEXT_KEY` ("none" for a figure without text)."""
    sizes = drawn_text_sizes(fig)
    record = f"{min(sizes):.2f}" if sizes else "none"
    options = dict(format="png", dpi=fig.dpi, bbox_inches="tight",
                   facecolor=fig.get_facecolor(), edgecolor=fig.get_edgecolor())
    options.update(kwargs)
    metadata = dict(options.pop("metadata", None) or {}, **{SMALLEST_TEXT_KEY: record})
    buffer = io.BytesIO()
    fig.savefig(buffer, metadata=metadata, **options)
    return buffer.getvalue()


def png_facts(data):
    """What a PNG says of its size: ``{"width", "height"}`` (pixels), ``"dpi"`` (its pHYs chunk,
    None without one) and ``"smallest_text_pt"`` (:data:`SMALLEST_TEXT_KEY`: a float, ``"none"``
    for a figure without text, None if not recorded)."""
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError("not a PNG")
    facts = {"dpi": None, "smallest_text_pt": None}
    at = 8
    while at + 8 <= len(data):
        length, kind = struct.unpack(">I4s", data[at:at + 8])
        body = data[at + 8:at + 8 + length]
        if kind == b"IHDR":
            facts["width"], facts["height"] = struct.unpack(">II", body[:8])
        elif kind == b"pHYs" and body[8] == 1:          # unit 1: pixels per metre
            facts["dpi"] = round(struct.unpack(">I", body[:4])[0] * 0.0254, 1)
        elif kind in (b"tEXt", b"zTXt", b"iTXt"):
            key, _, value = body.partition(b"\0")
            if key.decode("latin-1") == SMALLEST_TEXT_KEY:
                text = (zlib.decompress(value[1:]) if kind == b"zTXt" else
                        value.split(b"\0", 3)[-1] if kind == b"iTXt" else value).decode()
                facts["smallest_text_pt"] = text if text == "none" else float(text)
        at += 12 + length
    return facts


def _show_figures_with_their_smallest_text():
    """In an IPython kernel with the inline backend, draw the PNG of every figure shown (or
    glued) with :func:`png_bytes`, in place of the backend's own PNG drawing."""
    try:
        from IPython import get_ipython          # optional: only in a notebook's kernel
    except ImportError:
        return
    shell = get_ipython()
    inline = ("inline", "module://matplotlib_inline.backend_inline")
    try:
        backend = mpl.get_backend(auto_select=False)
    except TypeError:                               # matplotlib < 3.10
        backend = mpl.rcParams._get("backend")
    if shell is None or backend not in inline:
        return
    # optional: the inline backend of a notebook's kernel (importing it registers its formatters)
    from matplotlib_inline.backend_inline import InlineBackend

    config = InlineBackend.instance()
    if "png" not in config.figure_formats:
        return
    kwargs = dict(config.print_figure_kwargs)
    shell.display_formatter.formatters["image/png"].for_type(
        Figure, lambda fig: png_bytes(fig, **kwargs) if fig.axes or fig.lines else None)


def figure(nrows=1, ncols=1, height=3.4, **kwargs):
    """A new figure :data:`FIGURE_WIDTH_IN` wide, laid out by matplotlib's constrained layout
    (axes, labels and outside legends kept apart), and its axes."""
    return plt.subplots(nrows, ncols, figsize=(FIGURE_WIDTH_IN, height), layout="constrained",
                        **kwargs)


def wrap(text, width):
    """``text`` broken into lines of about ``width`` characters, never inside $...$."""
    parts = text.split("$")
    kept = "$".join(p.replace(" ", "\0") if k % 2 else p for k, p in enumerate(parts))
    return textwrap.fill(kept, width, break_long_words=False).replace("\0", " ")


def legend_above(ax, ncol=None, handles=None, labels=None):
    """The legend of ``ax`` above its plotting area, off the data, in ``ncol`` columns (default:
    one row)."""
    if handles is None:
        handles, labels = ax.get_legend_handles_labels()
    return ax.legend(handles, labels, loc="lower left", bbox_to_anchor=(0.0, 1.0),
                     ncol=ncol or max(1, len(labels)), borderaxespad=0.2, columnspacing=1.2,
                     handlelength=2.4)


def legend_right(ax, width=22, handles=None, labels=None):
    """The legend of ``ax`` to the right of its plotting area, labels wrapped at ``width``."""
    if handles is None:
        handles, labels = ax.get_legend_handles_labels()
    return ax.legend(handles, [wrap(label, width) for label in labels], loc="upper left",
                     bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, handlelength=2.4)


def legend_below(ax, ncol=2):
    """The legend of ``ax`` under its x-axis label, in ``ncol`` columns; in a figure laid out by
    :func:`figure` it spans the figure's width (a figure legend at its foot)."""
    handles, labels = ax.get_legend_handles_labels()
    engine = ax.figure.get_layout_engine()
    if engine is not None and type(engine).__name__ == "ConstrainedLayoutEngine":
        return ax.figure.legend(handles, labels, loc="outside lower center", ncol=ncol)
    return ax.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, -0.18),
                     ncol=ncol)


def legend_top(ax, handles, labels, ncol):
    """A legend for the whole figure of ``ax`` above its panels (a figure legend in a figure of
    :func:`figure`, else above ``ax``)."""
    engine = ax.figure.get_layout_engine()
    if engine is not None and type(engine).__name__ == "ConstrainedLayoutEngine":
        return ax.figure.legend(handles, labels, loc="outside upper center", ncol=ncol)
    return legend_above(ax, ncol=ncol, handles=handles, labels=labels)


def set_title(ax, title):
    """``title`` (if any) over the figure of ``ax``, wrapped to the figure's width."""
    if title:
        ax.figure.suptitle(wrap(title, 90), fontsize=MIN_FONT_PT)
