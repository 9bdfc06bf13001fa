"""Figures of handling qualities: HQM against frequency, and its peak against speed.

:func:`hqm_figure` draws one bicycle's HQM against frequency at several
speeds, each exact peak marked; :func:`peak_figure` draws the peak HQM of
one or more bicycles against speed over the three handling levels
(bounded at 5 and 8, :data:`bikecore.rider.hqm.LEVEL_BOUNDARIES`).
Axes come from :func:`bikecore.plots.canvas.new_axes`, line styles from
:mod:`bikecore.plots.style`.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib import colormaps
from matplotlib.axes import Axes
from matplotlib.cm import ScalarMappable
from matplotlib.colors import Normalize
from matplotlib.figure import Figure

from bikecore.model import ParameterInput
from bikecore.plots.canvas import new_axes
from bikecore.plots.style import bike_look
from bikecore.rider.analysis import SpeedHandling, hqm_curve
from bikecore.rider.hqm import LEVEL_BOUNDARIES

#: Fills of handling Levels 1, 2 and 3 (little, moderate, significant compensation).
LEVEL_COLORS: tuple[str, str, str] = ("#d9ecd9", "#fbf0c9", "#f6d5d0")

#: Colour map of the speeds in the HQM-against-frequency figure.
SPEED_CMAP = "viridis"

#: Frequencies of the HQM curves, rad/s.
FREQUENCIES = np.geomspace(0.1, 100.0, 600)


def hqm_figure(p: ParameterInput, results: Sequence[SpeedHandling], name: str = "",
               ax: Axes | None = None) -> Figure:
    """The HQM of bicycle ``p`` against frequency at each speed of ``results``.

    Log-log axes; one colour per speed (a colour bar for more than eight);
    each exact peak a dot, drawn into its curve (a peak at zero frequency is
    a triangle at the left edge).
    """
    fig, ax = new_axes(ax, (6.4, 4.2))
    shown = [r for r in results if r.gains is not None and r.hqm_peak is not None]
    speeds = [r.speed for r in shown] or [0.0, 1.0]
    norm = Normalize(min(speeds), max(speeds) if max(speeds) > min(speeds) else min(speeds) + 1)
    cmap = colormaps[SPEED_CMAP]
    for r in shown:
        top = float(r.hqm_peak_frequency or 0.0)
        omega = np.sort(np.append(FREQUENCIES, top)) if top > 0 else FREQUENCIES
        curve = hqm_curve(p, r.speed, omega)
        if curve is None:
            continue
        color = cmap(norm(r.speed))
        value = float(r.hqm_peak or 0.0)
        ax.plot(omega, curve, color=color, linewidth=1.2, label=f"{r.speed:g} m/s")
        if top > 0:
            ax.plot([top], [value], "o", color=color, markersize=4)
        else:
            ax.plot([FREQUENCIES[0]], [value], "<", color=color, markersize=5)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_ylim(bottom=1e-2)
    ax.set_xlabel("frequency (rad/s)")
    ax.set_ylabel("HQM")
    ax.set_title(f"Handling quality metric{': ' + name if name else ''} (dots: exact peaks)")
    if len(shown) <= 8:
        ax.legend(fontsize="small")
    else:
        fig.colorbar(ScalarMappable(norm=norm, cmap=cmap), ax=ax, label="speed (m/s)")
    ax.grid(True, which="both", linewidth=0.3)
    return fig


def peak_figure(series: Sequence[tuple[str, Sequence[SpeedHandling]]],
                ax: Axes | None = None) -> Figure:
    """Peak HQM against speed for each ``(name, results)``, over the levels."""
    fig, ax = new_axes(ax, (6.4, 4.2))
    peaks = [r.hqm_peak for _, rs in series for r in rs if r.hqm_peak is not None]
    top = max([*peaks, LEVEL_BOUNDARIES[1] * 1.5])
    bottom = min([*peaks, LEVEL_BOUNDARIES[0] / 2]) / 1.3
    edges = (bottom, *LEVEL_BOUNDARIES, top * 1.3)
    for k, color in enumerate(LEVEL_COLORS):
        ax.axhspan(edges[k], edges[k + 1], color=color, zorder=0)
        ax.text(0.01, (edges[k] * min(edges[k + 1], top)) ** 0.5, f"Level {k + 1}",
                transform=ax.get_yaxis_transform(), fontsize="small", va="center")
    marked = False
    for i, (name, results) in enumerate(series):
        speeds = [r.speed for r in results]
        values = [np.nan if r.hqm_peak is None else r.hqm_peak for r in results]
        look = bike_look(i, len(series))  # colours too for more than three
        ax.plot(speeds, values, color=look.real, linestyle=look.linestyle, marker=".",
                label=name)
        unstable = [(r.speed, r.hqm_peak) for r in results
                    if r.hqm_peak is not None and r.closed_loop_stable is False]
        if unstable:
            ax.plot(*zip(*unstable, strict=True), "x", color="#b2182b", markersize=8,
                    label=None if marked else "closed loop unstable")
            marked = True
    ax.set_yscale("log")
    ax.set_ylim(edges[0], edges[-1])
    ax.set_xlabel("speed (m/s)")
    ax.set_ylabel("peak HQM")
    ax.set_title("Peak handling quality metric against speed")
    ax.legend(fontsize="small", loc="upper right")
    return fig


__all__ = ["hqm_figure", "peak_figure"]
