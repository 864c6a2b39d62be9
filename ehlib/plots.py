"""Paper-style figures. Notebooks call these; plotting boilerplate stays out of the chapters.

Conventions: SI inside ehlib, micrometres and millimetres only on the axes drawn here. No titles
are baked into the figures (the book's captions carry them).

Legible in the book: every figure's PNG is at most :data:`PNG_WIDTH_IN` wide and every text in
it at least :data:`MIN_FONT_PT`, so that the book's column at 1280 px (672 CSS px for a cell's
output), which shows a 150 dpi figure of that width scaled down, shows its smallest text at
9 pt (12 CSS px) or more; the figures are drawn :data:`FIGURE_WIDTH_IN` wide, with legends
outside the data. In a notebook, :func:`style` has every figure's PNG record the smallest
text drawn in it (:data:`SMALLEST_TEXT_KEY`), which the book's browser test reads.
"""
from __future__ import annotations

import io

import matplotlib as mpl
import numpy as np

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
    import pandas as pd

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
    from matplotlib.backends.backend_agg import RendererAgg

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
    import struct
    import zlib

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
        from IPython import get_ipython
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
    from matplotlib.figure import Figure
    from matplotlib_inline.backend_inline import InlineBackend   # registers its formatters once

    config = InlineBackend.instance()
    if "png" not in config.figure_formats:
        return
    kwargs = dict(config.print_figure_kwargs)
    shell.display_formatter.formatters["image/png"].for_type(
        Figure, lambda fig: png_bytes(fig, **kwargs) if fig.axes or fig.lines else None)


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
    from matplotlib.transforms import Bbox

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
    from matplotlib.collections import Collection
    from matplotlib.lines import Line2D
    from matplotlib.patches import Rectangle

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


def _figure(nrows=1, ncols=1, height=3.4, **kwargs):
    """A new figure :data:`FIGURE_WIDTH_IN` wide, laid out by matplotlib's constrained layout
    (axes, labels and outside legends kept apart), and its axes."""
    import matplotlib.pyplot as plt

    return plt.subplots(nrows, ncols, figsize=(FIGURE_WIDTH_IN, height), layout="constrained",
                        **kwargs)


def _wrap(text, width):
    """``text`` broken into lines of about ``width`` characters, never inside $...$."""
    import textwrap

    parts = text.split("$")
    kept = "$".join(p.replace(" ", "\0") if k % 2 else p for k, p in enumerate(parts))
    return textwrap.fill(kept, width, break_long_words=False).replace("\0", " ")


def _legend_above(ax, ncol=None, handles=None, labels=None):
    """The legend of ``ax`` above its plotting area, off the data, in ``ncol`` columns (default:
    one row)."""
    if handles is None:
        handles, labels = ax.get_legend_handles_labels()
    return ax.legend(handles, labels, loc="lower left", bbox_to_anchor=(0.0, 1.0),
                     ncol=ncol or max(1, len(labels)), borderaxespad=0.2, columnspacing=1.2,
                     handlelength=2.4)


def _legend_right(ax, width=22, handles=None, labels=None):
    """The legend of ``ax`` to the right of its plotting area, labels wrapped at ``width``."""
    if handles is None:
        handles, labels = ax.get_legend_handles_labels()
    return ax.legend(handles, [_wrap(label, width) for label in labels], loc="upper left",
                     bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, handlelength=2.4)


def _box(ax, xy, w, h, text, fc="#eef3fb"):
    from matplotlib.patches import FancyBboxPatch
    x, y = xy
    ax.add_patch(FancyBboxPatch((x - w / 2, y - h / 2), w, h, boxstyle="round,pad=0.02",
                                fc=fc, ec="#334", lw=1.0))
    ax.text(x, y, text, ha="center", va="center", fontsize=MIN_FONT_PT, linespacing=1.3)


def _sum(ax, xy, r=0.2):
    from matplotlib.patches import Circle
    ax.add_patch(Circle(xy, r, fc="white", ec="#334", lw=1.0))
    ax.text(xy[0], xy[1], "+", ha="center", va="center", fontsize=MIN_FONT_PT)


def _arrow(ax, a, b, color="#334"):
    ax.annotate("", xy=b, xytext=a, arrowprops=dict(arrowstyle="-|>", lw=1.0, color=color,
                                                   shrinkA=0, shrinkB=0))


def _label(ax, xy, text, **kwargs):
    ax.text(*xy, text, fontsize=MIN_FONT_PT, **kwargs)


def block_diagram(ax=None):
    """Figure 1: the control system block diagram, drawn from boxes and arrows. Top, the periodic
    method: the perturbed output's error, the periodic repetitive controller of eq. (15) with its
    gain scheduling, the nominal and feedforward inputs; bottom, the rig it drives (the inner
    H-infinity loop around the proportional loop, valve and actuator), whose output returns."""
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle
    if ax is None:
        _, ax = plt.subplots(figsize=(FIGURE_WIDTH_IN, 4.9))
        ax.set_position([0.0, 0.0, 1.0, 1.0])
    ax.set_xlim(0, 14.0)
    ax.set_ylim(0, 9.8)
    ax.axis("off")
    line = dict(color="#334", lw=1.0)
    # the perturbed output and its error: dx = x_am - x_amNOM, e = r_dx - dx
    ya, yb, x0 = 7.4, 5.3, 1.3
    _sum(ax, (x0, ya))
    _sum(ax, (x0, yb))
    _arrow(ax, (0.1, ya), (x0 - 0.2, ya))
    _label(ax, (0.1, ya + 0.22), "$x_{amNOM}$")
    _label(ax, (x0 - 0.55, ya - 0.55), "$-$")
    _arrow(ax, (x0, ya - 0.2), (x0, yb + 0.2))
    _label(ax, (x0 + 0.15, (ya + yb) / 2), "$\\Delta x_{am}$")
    _label(ax, (x0 + 0.22, yb + 0.22), "$-$")
    _arrow(ax, (0.1, yb), (x0 - 0.2, yb))
    _label(ax, (0.1, yb + 0.22), "$r_{\\Delta xam}$")
    # the periodic repetitive controller, its gain scheduling, the nominal and feedforward inputs
    xc, xs = 4.7, 8.4
    _arrow(ax, (x0 + 0.2, yb), (xc - 1.9, yb))
    _label(ax, (x0 + 0.35, yb - 0.55), "$e_{\\Delta xam}$")
    _box(ax, (xc, yb), 3.8, 1.5, "periodic repetitive\ncontroller, eq. (15)\n"
         "$Q\\,[q^{-N}(\\cdot) + q^{-N+L} M_j]$")
    # the default scheduling="output" (ehlib.repetitive): each point's coefficients A_t, B_t act
    # at the output sample t they predict
    _box(ax, (xc, 3.75), 3.8, 0.9, "gain scheduling: $A_t$, $B_t$\nat output point $t$",
         fc="#fff6e5")
    _arrow(ax, (xc, 4.2), (xc, yb - 0.75))
    _sum(ax, (xs, yb))
    _arrow(ax, (xc + 1.9, yb), (xs - 0.2, yb))
    _label(ax, (xc + 1.95, yb + 0.22), "$\\Delta in_{xamrep}$")
    _box(ax, (xc, 8.45), 3.8, 0.65, "nominal input $in_{xamNOM}$")
    _box(ax, (xc, 7.4), 3.8, 0.65, "feedforward $\\Delta in_{xamff}$")
    ax.plot([xc + 1.9, xs], [8.45, 8.45], **line)
    _arrow(ax, (xs, 8.45), (xs, yb + 0.2))
    ax.plot([xc + 1.9, xs - 0.35], [7.4, 7.4], **line)
    _arrow(ax, (xs - 0.35, 7.4), (xs - 0.14, yb + 0.14))
    # in_xam down to the rig
    yw, yr = 3.0, 1.5
    ax.plot([xs, xs, 0.5, 0.5], [yb - 0.2, yw, yw, yr], **line)
    _label(ax, (xc + 2.2, yw + 0.2), "$in_{xam}$")
    _arrow(ax, (0.5, yr), (1.1, yr))
    # the rig: H-infinity loop around the proportional loop, valve and actuator
    ax.add_patch(Rectangle((0.9, 0.15), 12.0, 2.45, fc="#f7f7f7", ec="#999", ls="--", lw=0.8))
    _label(ax, (12.8, 2.25), "rig: plant $P_o$, eqs. (2)-(3)", ha="right", color="#555")
    _sum(ax, (1.5, yr))
    _box(ax, (3.5, yr), 2.6, 1.0, "$H_\\infty$ controller\n(10th order)")
    _box(ax, (7.3, yr), 3.2, 1.0, "proportional loop\n(gain 1), eq. (1)")
    _box(ax, (11.0, yr), 2.6, 1.0, "servovalve +\nactuator")
    _arrow(ax, (1.7, yr), (2.2, yr))
    _arrow(ax, (4.8, yr), (5.7, yr))
    _label(ax, (5.25, yr + 0.2), "$v_{3m}$", ha="center")
    _arrow(ax, (8.9, yr), (9.7, yr))
    ax.plot([12.3, 12.55, 12.55, 1.5, 1.5], [yr, yr, 0.45, 0.45, yr - 0.2], **line)
    _label(ax, (1.05, 0.75), "$-$")
    _label(ax, (7.3, 0.6), "laser encoder, 0.6 $\\mu$m", ha="center")
    # the output x_am, and back to the error
    _arrow(ax, (12.55, yr), (13.9, yr))
    _label(ax, (13.65, yr - 0.5), "$x_{am}$", ha="center")
    ax.plot([13.45, 13.45, x0], [yr, 9.4, 9.4], **line)
    _arrow(ax, (x0, 9.4), (x0, ya + 0.2))
    _label(ax, (x0 + 0.15, 8.6), "$x_{am}$")
    return ax


def control_ss(sys):
    """A python-control system as a state-space one (transfer functions are converted)."""
    import control
    return sys if isinstance(sys, control.StateSpace) else control.ss(sys)


def bode(systems, labels, f_max=1000.0, axes=None):
    """Magnitude and phase of continuous or discrete LTI systems against frequency in Hz."""
    if axes is None:
        _, axes = _figure(2, 1, height=4.8, sharex=True)
    from .inner_loop import frequency_response
    f = np.logspace(-1, np.log10(f_max), 400)
    for sys, label in zip(systems, labels):
        # evaluated by a balanced direct solve: python-control's own evaluation loses all
        # accuracy on these models, which mix pressures (1e7 Pa) and positions (1e-3 m)
        ff = f[f < 0.5 / sys.dt] if sys.isdtime(strict=True) else f
        resp = frequency_response(control_ss(sys), ff)
        axes[0].loglog(ff, np.abs(resp), label=label)
        axes[1].semilogx(ff, np.degrees(np.unwrap(np.angle(resp))), label=label)
    axes[0].set_ylabel("magnitude")
    axes[1].set_ylabel("phase (deg)")
    axes[1].set_xlabel("frequency (Hz)")
    _legend_above(axes[0], ncol=min(len(labels), 3))
    return axes


def nominal_response(case, axes=None):
    """Figure 2: top, nominal input (dotted) and reference (solid); bottom, nominal error."""
    if axes is None:
        _, axes = _figure(2, 1, height=4.8, sharex=True)
    j = np.arange(case.reference.size)
    axes[0].plot(j, case.reference * MM, "k-", label="reference trajectory")
    axes[0].plot(j, case.in_nom * MM, "k:", label="nominal input")
    axes[0].set_ylabel("mm")
    _legend_above(axes[0])
    axes[1].plot(j, case.nominal_error * UM, "k-")
    axes[1].set_ylabel("nominal error ($\\mu$m)")
    axes[1].set_xlabel("point of the period $j$")
    return axes


def iteration_illustration(ax=None):
    """Figure 3: the successive iteration in function space and performance space."""
    from matplotlib.patches import Circle
    if ax is None:
        _, ax = _figure(height=3.8)
    xs = np.array([1.0, 3.2, 5.2, 7.4])
    ys = np.array([4.2, 2.6, 1.5, 0.35])
    radii = [1.0, 0.85, 0.7]
    for i in range(3):
        ax.add_patch(Circle((xs[i], ys[i]), radii[i], fc="#eef3fb", ec="#6b8cc7", lw=1.0))
        ax.annotate("", xy=(xs[i + 1], ys[i + 1]), xytext=(xs[i], ys[i]),
                    arrowprops=dict(arrowstyle="-|>", lw=1.1, color="#334"))
        ax.text(xs[i] + 0.1, ys[i] + radii[i] + 0.15, f"$R_{i + 1}$", fontsize=10,
                color="#6b8cc7")
    labels = ["$(in^{(1)}_{xam}, x^{(1)}_{am})$", "$(in^{(2)}_{xam}, x^{(2)}_{am})$",
              "$(in^{(3)}_{xam}, x^{(3)}_{am})$", "$(in^{*}_{xam}, x_{amref})$"]
    for x, y, lab in zip(xs, ys, labels):
        ax.plot(x, y, "ko", ms=4)
        ax.text(x + 0.12, y - 0.32, lab, fontsize=MIN_FONT_PT)
    ax.plot(xs[-1], ys[-1], "k*", ms=10)
    ax.set_xlim(0, 9.5)
    ax.set_ylim(0, 5.6)
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_xlabel("iterations  /  input trajectory (function space)")
    ax.set_ylabel("tracking error  /  output trajectory")
    ax.grid(False)
    return ax


def learning_gain_plot(B, N=200, harmonics=30, ax=None, label=None):
    """Learning gain |B(e^jw)|^2 / b of eq. (15) and Q's gain at the cam harmonics."""
    from .repetitive import learning_gain
    if ax is None:
        _, ax = _figure(height=3.2)
    k = np.arange(harmonics + 1)
    w = 2 * np.pi * k / N
    ax.plot(k, learning_gain(B, w), "o-", ms=3, label=label or "learning gain $|B|^2/b$")
    ax.plot(k, np.cos(w / 2) ** 8, "k--", lw=1, label="$Q$")
    ax.set_xlabel("cam harmonic $k$ (10 Hz each)")
    ax.set_ylim(0, 1.05)
    _legend_above(ax)
    return ax


def prediction_errors(stats, labels=("periodic", "time-invariant"), styles=("-", ":"), axes=None):
    """Mean and standard deviation of the one-step prediction error at each point (microns).

    ``stats`` is a DataFrame with one column level per model, each with ``mean`` and ``std``
    columns (``ehlib.iteration.PeriodicIdentification.prediction_errors``).
    """
    if axes is None:
        _, axes = _figure(2, 1, height=4.8, sharex=True)
    for label, style in zip(labels, styles):
        axes[0].plot(stats.index, stats[label]["mean"] * UM, "k" + style, label=label)
        axes[1].plot(stats.index, stats[label]["std"] * UM, "k" + style, label=label)
    axes[0].set_ylabel("mean ($\\mu$m)")
    axes[1].set_ylabel("std. dev. ($\\mu$m)")
    axes[1].set_xlabel("point of the period $j$")
    _legend_above(axes[0])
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
        _, axes = _figure(3, 1, height=6.0, sharex=True)
    j = np.arange(model.period)
    for i in range(1, min(4, model.na + 1)):
        axes[0].plot(j, model.A[:, i], label=f"$A_{i}$")
    _legend_above(axes[0])
    for i in range(min(6, model.nb + 1)):
        axes[1].plot(j, model.B[:, i] * 1e3, label=f"$B_{i}$")
    axes[1].set_ylabel("$\\times 10^{-3}$")
    _legend_above(axes[1])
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
        _legend_above(axes[2])
    return axes


def iteration_result(run, axes=None, title=None):
    """Figures 5 and 8: the perturbed reference and outputs (top), the perturbed inputs split into
    feedforward and repetitive correction (bottom); ``title`` (optional) above the figure, e.g.
    :func:`result_title`."""
    if axes is None:
        _, axes = _figure(2, 1, height=5.4, sharex=True)
    j = np.arange(run.r_delta.size)
    tail = slice(run.loop.n_cycles - 10, run.loop.n_cycles)
    axes[0].plot(j, run.r_delta * UM, "k:", label="scaled perturbed reference")
    axes[0].plot(j, run.simulated_output * UM, "k--", label="simulated perturbed output")
    axes[0].plot(j, run.loop.output[tail].mean(axis=0) * UM, "k-", label="rig perturbed output")
    axes[0].set_ylabel("$\\mu$m")
    _legend_right(axes[0], width=16)
    axes[1].plot(j, run.loop.input[tail].mean(axis=0) * UM, "k-", label="rig perturbed input")
    axes[1].plot(j, run.feedforward * UM, "k:", label="perturbed feedforward input")
    axes[1].plot(j, run.loop.repetitive[tail].mean(axis=0) * UM, "k--",
                 label="perturbed repetitive input")
    axes[1].set_ylabel("$\\mu$m")
    axes[1].set_xlabel("point of the period $j$")
    _legend_right(axes[1], width=16)
    _title(axes[0], title)
    return axes


def _title(ax, title):
    """``title`` (if any) over the figure of ``ax``, wrapped to the figure's width."""
    if title:
        ax.figure.suptitle(_wrap(title, 90), fontsize=MIN_FONT_PT)


def result_title(it):
    """A figure title from the code: the iteration's structure (for the repetitive method), the
    scaling of its result and the verdict, e.g. "iteration 1: order 2, window 3, output
    scheduling; best scaling 75% of the perturbed reference; result accepted"."""
    parts = []
    if it.design.method == "repetitive":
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
        _, ax = _figure(height=3.6)
    for k, (e, label) in enumerate(zip(errors, labels)):
        ax.plot(np.arange(e.size), e * UM, color="k", linestyle=styles[k % len(styles)],
                label=label)
    ax.set_ylabel("tracking error ($\\mu$m)")
    ax.set_xlabel("point of the period $j$")
    _legend_above(ax)
    return ax


def structure_choice(table, axes=None):
    """The structure chosen from data (:meth:`ehlib.iteration.Iteration.structure_table`) against
    the order: left, the selection criterion (the design's perturbed RMS error on the validation
    ensemble, :mod:`ehlib.selection`), one line per window and scheduling, the chosen candidate
    circled; right, the one-step prediction error of each structure's model on the validation
    run, which would choose otherwise."""
    if axes is None:
        _, axes = _figure(1, 2, height=4.2)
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
    _legend_below(axes[0], ncol=2)
    _legend_above(axes[1])
    for ax in axes:
        ax.set_xlabel("model order")
    return axes


def _legend_below(ax, ncol=2):
    """The legend of ``ax`` under its x-axis label, in ``ncol`` columns; in a figure laid out by
    :func:`_figure` it spans the figure's width (a figure legend at its foot)."""
    handles, labels = ax.get_legend_handles_labels()
    engine = ax.figure.get_layout_engine()
    if engine is not None and type(engine).__name__ == "ConstrainedLayoutEngine":
        return ax.figure.legend(handles, labels, loc="outside lower center", ncol=ncol)
    return ax.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, -0.18),
                     ncol=ncol)


def order_map(summary, axes=None, value="rms_ratio"):
    """Heat maps of where the paper's fixed-order design works (:func:`ehlib.studies.map_summary`):
    one panel per noise setting, one above the other; rows order x scheduling, columns
    identification revolutions x excitation; the colour and the upper number the median ``value``
    (the error after two iterations as a share of the nominal), the lower the share of accepted
    results."""
    noises = list(dict.fromkeys(summary["noise"]))
    rows = list(dict.fromkeys(zip(summary.order, summary.scheduling)))
    cols = list(dict.fromkeys(zip(summary.revolutions, summary.excitation_um)))
    if axes is None:
        _, axes = _figure(len(noises), 1, height=0.4 * len(rows) * len(noises) + 1.4,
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


def full_reference_errors_by_design(reproductions, axes=None):
    """Figure 7 for several labelled reproductions, one panel each: the repeatable error
    r - x_am (averaged over the revolutions of each stage's measurement) of the nominal in force
    after each stage. A stage whose iteration was not accepted leaves the previous curve in force:
    it is drawn in grey over it, and its verdict is named in the panel's title. One legend, above
    the panels, for the line of each stage."""
    from matplotlib.lines import Line2D

    if axes is None:
        _, axes = _figure(len(reproductions), 1, height=2.3 * len(reproductions) + 0.6,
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
        title = label + (f" — {', '.join(set_aside)} (grey)" if set_aside else "")
        ax.set_title(_wrap(title, 80), fontsize=10)
        ax.set_ylabel("error ($\\mu$m)")
    axes[-1].set_xlabel("point of the period $j$")
    handles = [Line2D([], [], color="k", ls=styles[k % len(styles)], lw=1.2)
               for k in range(stages)]
    labels = ["nominal"] + [f"after iteration {k}" for k in range(1, stages)]
    handles.append(Line2D([], [], color="0.6", lw=2.4))
    labels.append("not accepted: the previous curve stays in force")
    _legend_top(axes[0], handles, labels, ncol=3)
    return axes


def _legend_top(ax, handles, labels, ncol):
    """A legend for the whole figure of ``ax`` above its panels (a figure legend in a figure of
    :func:`_figure`, else above ``ax``)."""
    engine = ax.figure.get_layout_engine()
    if engine is not None and type(engine).__name__ == "ConstrainedLayoutEngine":
        return ax.figure.legend(handles, labels, loc="outside upper center", ncol=ncol)
    return _legend_above(ax, ncol=ncol, handles=handles, labels=labels)


def scaling_rms(iterations, axes=None, floor=None):
    """Figure 9: RMS error against the scaling of the perturbed reference, from 0% ("do nothing":
    the nominal input) to the largest scaling tried. Left, the paper's figure: the perturbed
    error on the rig (markers) and in the simulation on the model (lines); at 0% the rig's is the
    nominal's own revolution-to-revolution variation and the simulation's zero. Below it (the
    second of two ``axes``), the full-reference RMS on the rig with the loop running, at 0% the
    fresh measurement of the nominal, which the result must beat, and the result itself (the
    best run's input held fixed and measured afresh: what the decision and Table 1 use) as a
    cross. With one ``axes`` (a single Axes) only the paper's panel is drawn.

    ``floor`` (m, optional): the non-repeatable RMS error of the rig, drawn as a labelled
    horizontal line (no input can bring the RMS error below it).
    """
    if floor is not None and (not np.isfinite(floor) or floor < 0):
        raise ValueError(f"floor: expected a non-negative RMS error in metres, got {floor}")
    if axes is None:
        _, axes = _figure(2, 1, height=6.0, sharex=True)
    axes = np.atleast_1d(axes)
    markers, lines = ("o", "*", "s", "^"), (":", "--", "-.", "-")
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
                axes[1].plot([100 * it.scaling], [it.candidate.metrics["rms"] * UM], "x",
                             color="tab:red", ms=9, mew=2,
                             label=f"result, input held fixed: iteration {it.index}")
    for k, ax in enumerate(axes):
        if floor is not None:
            ax.axhline(floor * UM, color="gray", ls="--", lw=1, label="non-repeatable RMS floor")
        _legend_above(ax, ncol=3 if k == 0 else 2)
    axes[-1].set_xlabel("scaling of the perturbed reference (%)")
    axes[0].set_ylabel("perturbed RMS error ($\\mu$m)")
    if axes.size > 1:
        axes[1].set_ylabel("full-reference RMS error ($\\mu$m)")
    return axes



def error_by_iteration(reproductions, floor=None, axes=None):
    """Full-reference max and RMS error against iteration, one line per labelled reproduction."""
    if axes is None:
        _, axes = _figure(1, 2, height=3.4)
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
    _legend_top(axes[0], handles, labels, ncol=len(labels))
    return axes



def learning_result(iteration, axes=None, title=None):
    """Figures 5 and 8 for the learning design: the perturbed reference, the output the model
    predicts for the learnt input and the rig's (top); the learnt perturbed input (bottom);
    ``title`` (optional) above the figure, e.g. :func:`result_title`."""
    if axes is None:
        _, axes = _figure(2, 1, height=5.4, sharex=True)
    it = iteration
    du = it.candidate_input - it.data.in_nom        # the iteration's result (its best trial)
    r_delta = it.reference - it.data.x_nom
    j = np.arange(du.size)
    axes[0].plot(j, r_delta * UM, "k:", label="perturbed reference $r - x_{amNOM}$")
    axes[0].plot(j, it.law.G @ du * UM, "k--", label="perturbed output predicted by the model")
    axes[0].plot(j, (it.candidate.output - it.data.x_nom) * UM, "k-",
                 label="rig perturbed output")
    axes[0].set_ylabel("$\\mu$m")
    _legend_right(axes[0], width=16)
    axes[1].plot(j, du * UM, "k-", label="learnt perturbed input $\\Delta in_{xam}$")
    axes[1].set_ylabel("$\\mu$m")
    axes[1].set_xlabel("point of the period $j$")
    _legend_right(axes[1], width=16)
    _title(axes[0], title)
    return axes



def learning_curve(iterations, ax=None, window=5):
    """Figure 9 for the learning design: RMS error of each trial on the rig (markers), its
    running median over ``window`` neighbouring trials (grey), the trial chosen as the result
    (the lowest running median, :meth:`ehlib.learning.LearningResult.best_trial`; ringed) and what
    the same updates give on the identified model (lines), one set per iteration."""
    if ax is None:
        _, ax = _figure(height=3.8)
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
    _legend_right(ax, width=18)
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
    learning = rep.design.method == "learning"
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


def coefficients_against_truth(true, fitted, se=None, axes=None):
    """The coefficients of a periodic model along the period against the true ones: A_1 .. A_na
    (top), B_0 .. B_nb (bottom); a coefficient the true model does not have is zero there. The
    identified ones with bars of ``se`` (a pair (se_A, se_B) of
    :func:`ehlib.ident.periodic_standard_errors`, drawn at four standard errors) if given."""
    if axes is None:
        _, axes = _figure(2, 1, height=5.0, sharex=True)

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
        _legend_right(ax, width=20)
    axes[1].set_xlabel("point of the period $j$")
    return axes



def identification_error_grid(table, ax=None):
    """The largest coefficient error against the periods of data, one line per noise level
    (``table``: columns ``cycles``, ``noise_um``, ``error``), log-log, with a 1/sqrt(periods)
    guide."""
    if ax is None:
        _, ax = _figure(height=3.6)
    for k, (noise, g) in enumerate(table.groupby("noise_um")):
        ax.loglog(g["cycles"], g["error"], "o-", color=f"C{k}", label=f"noise {noise:g} µm")
    c = np.array(sorted(table["cycles"].unique()), dtype=float)
    top = table[table["cycles"] == c[0]]["error"].max()
    ax.loglog(c, top * np.sqrt(c[0] / c), "k:", lw=1.0,
              label=r"$\propto 1/\sqrt{\mathrm{periods}}$")
    ax.set_xlabel("periods of data")
    ax.set_ylabel("largest coefficient error")
    _legend_right(ax, width=16)
    return ax



def convergence_against_prediction(rc_measured, rc_predicted_rate, ilc_measured, ilc_predicted,
                                   axes=None):
    """Left: the repetitive loop's change of the error from cycle to cycle (norm) on the true
    plant, with the decay its lifted spectral radius predicts; right: the learning trials' RMS
    error measured on the true plant and predicted by the lifted trial-domain recursion."""
    if axes is None:
        _, axes = _figure(1, 2, height=3.4)
    k = np.arange(len(rc_measured))
    axes[0].semilogy(k, rc_measured, "o", ms=4, label="measured")
    axes[0].semilogy(k, rc_measured[0] * rc_predicted_rate ** k, "k--", lw=1.0,
                     label="lifted radius")
    axes[0].set_xlabel("cycle")
    axes[0].set_ylabel(r"$\|e_{k+1} - e_k\|$")
    _legend_above(axes[0], ncol=1)
    t = np.arange(len(ilc_measured))
    axes[1].semilogy(t, ilc_measured, "o", ms=4, label="measured")
    axes[1].semilogy(t, ilc_predicted, "k--", lw=1.0, label="lifted prediction")
    axes[1].set_xlabel("trial")
    axes[1].set_ylabel("RMS error")
    _legend_above(axes[1], ncol=1)
    return axes


def closed_loop_errors(runs, ax=None):
    """Chapter 11: the RMS error of each period of each run of the machine (µm, log scale);
    ``runs`` maps a label to the per-period RMS errors (m)."""
    if ax is None:
        _, ax = _figure(height=3.4)
    styles = [("o-", 5), ("s-", 4), ("x--", 6)]
    for k, (label, values) in enumerate(runs.items()):
        marker, size = styles[k % len(styles)]
        ax.semilogy(np.arange(1, len(values) + 1), UM * np.asarray(values), marker, ms=size,
                    lw=1.0, color=f"C{k}", label=label)
    ax.set_xlabel("period")
    ax.set_ylabel("RMS error (µm)")
    _legend_above(ax, ncol=len(runs))
    return ax


def learning_trials(trial_rms, levels=None, ax=None):
    """Chapter 11: the RMS error of each learning trial (µm, markers), with reference levels
    (``levels``: label -> value in m, dashed lines)."""
    if ax is None:
        _, ax = _figure(height=3.4)
    t = np.arange(1, len(trial_rms) + 1)
    ax.plot(t, UM * np.asarray(trial_rms), "o-", ms=5, lw=1.0, label="learning trial")
    for k, (label, value) in enumerate((levels or {}).items()):
        ax.axhline(UM * value, color=f"C{k + 1}", ls="--", lw=1.2, label=label)
    ax.set_ylim(0, None)
    ax.set_xlabel("trial")
    ax.set_ylabel("RMS error (µm)")
    _legend_above(ax, ncol=1 + len(levels or {}))
    return ax



def band_tradeoff(summary, chosen=None, spool_limit=1.0, axes=None):
    """The learning band's trade-off (:func:`ehlib.studies.band_summary`), four panels over the
    bands compared (the highest cam harmonic learnt): the error after two iterations as a share
    of the nominal (RMS and maximum); the final input deviation's RMS in each frequency band (µm);
    its peak (mm); and the main spool's peak travel against its stop (``spool_limit``, in rated
    travel). Markers are the medians over the seeds, bars their quartiles (the summary's
    ``_q25`` and ``_q75`` columns, where it has them); the ``chosen`` band is shaded."""
    import matplotlib.pyplot as plt

    from .studies import SPECTRUM_BANDS_HZ

    if axes is None:
        _, axes = _figure(2, 2, height=5.8, sharex=True)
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
    _legend_above(axes[0])
    colours = plt.cm.viridis(np.linspace(0.0, 0.9, len(SPECTRUM_BANDS_HZ)))
    offsets = np.linspace(-0.2, 0.2, len(SPECTRUM_BANDS_HZ))
    for (lo, hi), colour, dx in zip(SPECTRUM_BANDS_HZ, colours, offsets):
        spread(axes[1], f"input_{lo}_{hi}_hz_um", dx, fmt="o-", ms=3, color=colour,
               label=f"{lo}-{hi} Hz")
    axes[1].set_ylabel("input deviation, RMS\nin each band ($\\mu$m)")
    _legend_above(axes[1], ncol=2)
    spread(axes[2], "input_peak_um", scale=MM / UM, fmt="k^-")
    axes[2].set_ylabel("input deviation,\npeak (mm)")
    axes[2].set_ylim(0, None)
    spread(axes[3], "spool_peak", fmt="o-")
    axes[3].axhline(spool_limit, color="r", ls=":", label="spool stop")
    axes[3].set_ylabel("main spool peak travel\n/ rated")
    axes[3].set_ylim(0.8, 1.05 * spool_limit)
    _legend_above(axes[3])
    short = [label.replace("H = ", "") for label in labels]
    for ax in axes:
        ax.set_xticks(x, short)
        if chosen is not None and chosen in labels:
            ax.axvspan(labels.index(chosen) - 0.4, labels.index(chosen) + 0.4, color="0.9",
                       zorder=0)
    for ax in axes[2:]:
        ax.set_xlabel("highest cam harmonic learnt $H$")
    return axes



def relinearisation(stats, axes=None):
    """Figure 6 with its two effects apart (:meth:`ehlib.procedure.Reproduction.relinearisation`):
    the RMS one-step prediction error at each point on the second iteration's validation run.
    (a) The re-linearisation alone: the previous model against a model of the same structure
    identified about the new nominal. (b) The structure: that model against the one chosen now.
    The panels are stacked, each with its legend above it."""
    if axes is None:
        _, axes = _figure(2, 1, height=5.6, sharex=True, sharey=True)
    pairs = ((("previous model", ":"), ("previous structure, new nominal", "-")),
             (("previous structure, new nominal", ":"), ("new model", "-")))
    titles = ("(a) same structure, new nominal", "(b) the structure chosen anew")
    for ax, pair, title in zip(axes, pairs, titles):
        for label, line in pair:
            ax.plot(stats.index, stats[label]["rms"] * UM, "k" + line, lw=1.2,
                    label=f"{label}: mean {stats[label]['rms'].mean() * UM:.2f} $\\mu$m")
        ax.set_ylabel("RMS error ($\\mu$m)")
        _legend_above(ax, ncol=1)
        ax.set_title(title, fontsize=10, loc="right")
    axes[-1].set_xlabel("point of the period $j$")
    return axes


def chamber_pressures(reference, states, params, axes=None):
    """One revolution of the physics: the reference and the piston (top, mm); the chamber
    pressures against the supply and the cavitation pressure (bottom, MPa), the stretch where
    chamber B is above the supply shaded. Legends above the panels."""
    if axes is None:
        _, axes = _figure(2, 1, height=5.6, sharex=True)
    j = np.arange(len(reference))
    p_s = params["supply_pressure"]
    axes[0].plot(j, np.asarray(reference) * MM, "k:", label="reference $r$")
    axes[0].plot(j, states[:, 7] * MM, label="piston $x$")
    axes[0].set_ylabel("mm")
    _legend_above(axes[0])
    axes[1].plot(j, states[:, 4] / 1e6, label="$p_A$")
    axes[1].plot(j, states[:, 5] / 1e6, label="$p_B$")
    axes[1].axhline(p_s / 1e6, color="gray", lw=0.8, ls="--", label="supply $p_s$")
    axes[1].axhline(params["cavitation_pressure"] / 1e6, color="gray", lw=0.8, ls=":",
                    label="cavitation")
    axes[1].fill_between(j, p_s / 1e6, states[:, 5] / 1e6, where=states[:, 5] > p_s, color="C3",
                         alpha=0.3, label="$p_B > p_s$: meter-out intensification")
    axes[1].set_ylabel("MPa")
    axes[1].set_xlabel("point of the period $j$")
    _legend_above(axes[1], ncol=3)
    return axes
