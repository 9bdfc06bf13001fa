"""Figures of handling qualities: HQM against frequency, and its peak against speed.

:func:`hqm_figure` draws one bicycle's HQM against frequency at several
speeds, each exact peak marked; :func:`peak_figure` draws the peak HQM of
one or more bicycles against speed over the three handling levels
(bounded at 5 and 8, :data:`bikecore.rider.hqm.LEVEL_BOUNDARIES`).
Axes come from :func:`bikecore.plots.canvas.new_axes`, line styles from
:mod:`bikecore.plots.style`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from matplotlib import colormaps
from matplotlib.axes import Axes
from matplotlib.cm import ScalarMappable
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from matplotlib.ticker import FixedLocator, FuncFormatter, NullFormatter
from numpy.typing import NDArray

from bikecore.model import ParameterInput
from bikecore.plots.canvas import new_axes
from bikecore.plots.labels import distinct
from bikecore.plots.style import bike_look
from bikecore.rider import hqm as metric
from bikecore.rider.analysis import SpeedHandling
from bikecore.rider.hqm import LEVEL_BOUNDARIES
from bikecore.rider.plant import plant

#: Fills of handling Levels 1, 2 and 3 (little, moderate, significant compensation).
LEVEL_COLORS: tuple[str, str, str] = ("#d9ecd9", "#fbf0c9", "#f6d5d0")

#: Colour map of the speeds in the HQM-against-frequency figure.
SPEED_CMAP = "viridis"

#: Frequencies of the HQM curves, rad/s.
FREQUENCIES = np.geomspace(0.1, 100.0, 600)
#: The log-frequency step of :data:`FREQUENCIES`.
STEP = float(np.log(FREQUENCIES[1] / FREQUENCIES[0]))
#: About each local maximum of a drawn curve, :data:`SIDE` frequencies each
#: side, geometric from :data:`NEAREST` to :data:`FARTHEST` steps of the grid.
NEAREST, FARTHEST, SIDE = 1e-2, 8.0, 32


def drawn_curve(p: ParameterInput, result: SpeedHandling
                ) -> tuple[NDArray[np.float64], NDArray[np.float64]] | None:
    """The frequencies, rad/s, and the HQM an HQM curve of ``result`` is drawn with.

    ``result`` is ``p``'s at one speed (None if it has no gains). The
    frequencies are :data:`FREQUENCIES`, and each exact local maximum
    (:func:`bikecore.rider.hqm.local_maxima`) with a cluster of points about
    it, so that each peak is drawn smooth through its top down to a width of
    about :data:`NEAREST` steps of the grid.
    """
    if result.gains is None:
        return None
    pl = plant(p, result.speed)
    tops = np.asarray([w for w in metric.local_maxima(pl, result.gains) if w > 0], dtype=float)
    d = STEP * np.geomspace(NEAREST, FARTHEST, SIDE)
    offsets = np.exp(np.concatenate([-d[::-1], [0.0], d]))
    omega = np.unique(np.concatenate([FREQUENCIES, np.outer(tops, offsets).ravel()]))
    return omega, metric.hqm(pl, result.gains, omega)


#: Marker of a speed whose closed loop is unstable: its HQM is not joined to
#: its neighbours', as it describes no steady handling.
UNSTABLE_MARKER = "x"


#: The least distance of a plain tick from an extra one, as a share of the axis.
TICK_ROOM = 0.05


def plain_log_ticks(lo: float, hi: float, extra: Sequence[float] = ()) -> list[float]:
    """Ticks of a log axis from ``lo`` to ``hi``: 1, 2 and 5 times the powers of ten.

    With the ``extra`` ticks; a plain tick closer to an extra one than
    :data:`TICK_ROOM` of the axis (in decades) is left out, so that their
    labels do not overlap.

    >>> plain_log_ticks(1.2, 60.0, extra=(8.0,))
    [2.0, 5.0, 8.0, 10.0, 20.0, 50.0]
    >>> plain_log_ticks(1e-3, 20.0, extra=(5.0, 8.0))
    [0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 8.0, 20.0]
    """
    powers = range(math.floor(math.log10(lo)), math.ceil(math.log10(hi)) + 1)
    room = TICK_ROOM * math.log10(hi / lo)
    plain = {float(f"{m * 10.0 ** e:.12g}") for e in powers for m in (1, 2, 5)}
    kept = {t for t in plain
            if all(t == x or abs(math.log10(t / x)) >= room for x in extra)}
    return sorted(t for t in kept | set(extra) if lo <= t <= hi)


def _plain_numbers(axis: Any, lo: float, hi: float, extra: Sequence[float] = ()) -> None:
    """A log axis labelled in plain numbers (0.1, 2, 50), not powers of ten."""
    axis.set_major_locator(FixedLocator(plain_log_ticks(lo, hi, extra)))
    axis.set_major_formatter(FuncFormatter(lambda y, _: f"{y:g}"))
    axis.set_minor_formatter(NullFormatter())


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
        drawn = drawn_curve(p, r)
        if drawn is None:
            continue
        omega, curve = drawn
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
    ax.set_xlim(FREQUENCIES[0], FREQUENCIES[-1])
    _plain_numbers(ax.xaxis, FREQUENCIES[0], FREQUENCIES[-1])
    _plain_numbers(ax.yaxis, *ax.get_ylim())
    ax.set_xlabel("frequency [rad/s]")
    ax.set_ylabel("HQM")
    ax.set_title(f"Handling quality metric{': ' + name if name else ''} (dots: exact peaks)")
    if len(shown) <= 8:
        ax.legend(fontsize="small")
    else:
        fig.colorbar(ScalarMappable(norm=norm, cmap=cmap), ax=ax, label="speed [m/s]")
    ax.grid(True, which="both", linewidth=0.3)
    return fig


def peak_figure(series: Sequence[tuple[str, Sequence[SpeedHandling]]],
                ax: Axes | None = None) -> Figure:
    """Peak HQM against speed for each ``(name, results)``, over the levels.

    A speed whose closed loop is unstable is a cross in the bicycle's colour,
    not joined to the others; the levels are named in the right margin,
    clear of the points; the HQM axis reads in plain numbers.
    """
    fig, ax = new_axes(ax, (6.4, 4.2))
    peaks = [r.hqm_peak for _, rs in series for r in rs if r.hqm_peak is not None]
    top = max([*peaks, LEVEL_BOUNDARIES[1] * 1.5])
    bottom = min([*peaks, LEVEL_BOUNDARIES[0] / 2]) / 1.3
    edges = (bottom, *LEVEL_BOUNDARIES, top * 1.3)
    for k, color in enumerate(LEVEL_COLORS):
        ax.axhspan(edges[k], edges[k + 1], color=color, zorder=0)
        ax.text(1.01, (edges[k] * edges[k + 1]) ** 0.5, f"Level {k + 1}",
                transform=ax.get_yaxis_transform(), fontsize="small", va="center",
                ha="left", gid=f"level {k + 1}")
    unstable_drawn = False
    names = distinct([name for name, _ in series])  # one entry each, told apart
    for i, (name, (_, results)) in enumerate(zip(names, series, strict=True)):
        look = bike_look(i, len(series))  # colours too for more than three
        unstable_drawn |= _peak_series(ax, name, results, look)
    if unstable_drawn:
        ax.plot([], [], UNSTABLE_MARKER, color="black", markersize=8,
                label="closed loop unstable (not joined)")
    ax.set_yscale("log")
    ax.set_ylim(edges[0], edges[-1])
    _plain_numbers(ax.yaxis, edges[0], edges[-1], extra=LEVEL_BOUNDARIES)
    ax.set_xlabel("speed [m/s]")
    ax.set_ylabel("peak HQM")
    ax.set_title("Peak handling quality metric against speed")
    ax.legend(fontsize="small", loc="upper right")
    return fig


def _peak_series(ax: Axes, name: str, results: Sequence[SpeedHandling], look: Any) -> bool:
    """One bicycle's peaks: stable closed loops joined, unstable ones crosses.

    Returns whether it drew a cross.
    """
    speeds = [r.speed for r in results]
    unstable = [r.hqm_peak is not None and r.closed_loop_stable is False for r in results]
    values = [np.nan if r.hqm_peak is None or bad else r.hqm_peak
              for r, bad in zip(results, unstable, strict=True)]
    ax.plot(speeds, values, color=look.real, marker=".", label=name, gid=f"{name}/peaks",
            **look.line)
    crosses = [(r.speed, r.hqm_peak) for r, bad in zip(results, unstable, strict=True) if bad]
    if crosses:
        ax.plot(*zip(*crosses, strict=True), UNSTABLE_MARKER, color=look.real,
                markersize=8, gid=f"{name}/unstable")
    return bool(crosses)


__all__ = ["drawn_curve", "hqm_figure", "peak_figure", "plain_log_ticks"]
