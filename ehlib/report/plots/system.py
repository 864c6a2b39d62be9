"""Figures of the system and the problem (Sections 2-3): the block diagram, Bode plots, the
nominal response, the iteration's illustration, the learning gain and the chamber pressures."""
from __future__ import annotations

import control
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Circle, FancyBboxPatch, Rectangle

from ...core.repetitive import learning_gain
from ...rig.inner_loop import frequency_response
from .appearance import FIGURE_WIDTH_IN, MIN_FONT_PT, MM, UM, figure, legend_above


def _box(ax, xy, w, h, text, fc="#eef3fb"):
    x, y = xy
    ax.add_patch(FancyBboxPatch((x - w / 2, y - h / 2), w, h, boxstyle="round,pad=0.02",
                                fc=fc, ec="#334", lw=1.0))
    ax.text(x, y, text, ha="center", va="center", fontsize=MIN_FONT_PT, linespacing=1.3)


def _sum(ax, xy, r=0.2):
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
    # the default scheduling="output" (ehlib.core.repetitive): each point's coefficients A_t, B_t act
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
    return sys if isinstance(sys, control.StateSpace) else control.ss(sys)


def bode(systems, labels, f_max=1000.0, axes=None):
    """Magnitude and phase of continuous or discrete LTI systems against frequency in Hz."""
    if axes is None:
        _, axes = figure(2, 1, height=4.8, sharex=True)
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
    legend_above(axes[0], ncol=min(len(labels), 3))
    return axes


def nominal_response(case, axes=None):
    """Figure 2: top, nominal input (dotted) and reference (solid); bottom, nominal error."""
    if axes is None:
        _, axes = figure(2, 1, height=4.8, sharex=True)
    j = np.arange(case.reference.size)
    axes[0].plot(j, case.reference * MM, "k-", label="reference trajectory")
    axes[0].plot(j, case.in_nom * MM, "k:", label="nominal input")
    axes[0].set_ylabel("mm")
    legend_above(axes[0])
    axes[1].plot(j, case.nominal_error * UM, "k-")
    axes[1].set_ylabel("nominal error ($\\mu$m)")
    axes[1].set_xlabel("point of the period $j$")
    return axes


def iteration_illustration(ax=None):
    """Figure 3: the successive iteration in function space and performance space."""
    if ax is None:
        _, ax = figure(height=3.8)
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
    """Learning gain ``|B(e^jw)|^2 / b`` of eq. (15) and Q's gain at the cam harmonics."""
    if ax is None:
        _, ax = figure(height=3.2)
    k = np.arange(harmonics + 1)
    w = 2 * np.pi * k / N
    ax.plot(k, learning_gain(B, w), "o-", ms=3, label=label or "learning gain $|B|^2/b$")
    ax.plot(k, np.cos(w / 2) ** 8, "k--", lw=1, label="$Q$")
    ax.set_xlabel("cam harmonic $k$ (10 Hz each)")
    ax.set_ylim(0, 1.05)
    legend_above(ax)
    return ax


def chamber_pressures(reference, states, params, axes=None):
    """One revolution of the physics: the reference and the piston (top, mm); the chamber
    pressures against the supply and the cavitation pressure (bottom, MPa), the stretch where
    chamber B is above the supply shaded. Legends above the panels."""
    if axes is None:
        _, axes = figure(2, 1, height=5.6, sharex=True)
    j = np.arange(len(reference))
    p_s = params["supply_pressure"]
    axes[0].plot(j, np.asarray(reference) * MM, "k:", label="reference $r$")
    axes[0].plot(j, states[:, 7] * MM, label="piston $x$")
    axes[0].set_ylabel("mm")
    legend_above(axes[0])
    axes[1].plot(j, states[:, 4] / 1e6, label="$p_A$")
    axes[1].plot(j, states[:, 5] / 1e6, label="$p_B$")
    axes[1].axhline(p_s / 1e6, color="gray", lw=0.8, ls="--", label="supply $p_s$")
    axes[1].axhline(params["cavitation_pressure"] / 1e6, color="gray", lw=0.8, ls=":",
                    label="cavitation")
    axes[1].fill_between(j, p_s / 1e6, states[:, 5] / 1e6, where=states[:, 5] > p_s, color="C3",
                         alpha=0.3, label="$p_B > p_s$: meter-out intensification")
    axes[1].set_ylabel("MPa")
    axes[1].set_xlabel("point of the period $j$")
    legend_above(axes[1], ncol=3)
    return axes
