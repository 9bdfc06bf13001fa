"""Figures of one or several bicycles: eigenvalues against speed, side views.

:func:`eigenvalue_figure` plots the eigenvalues of the linearized Whipple
bicycle ``M q'' + v C1 q' + (g K0 + v**2 K2) q = 0`` against forward speed,
real parts black and imaginary parts gray, several bicycles overlaid with
solid, dashed and dotted lines, the self-stable speed range shaded, like
Figures 4 and 5 of "On the design of a recumbent bicycle with a perspective
on handling qualities" and the eigenvalue plot of Meijaard et al. (2007),
doi:10.1098/rspa.2007.1857, its branches labelled by mode by
:func:`bikecore.eig.modes`. :func:`track_eigenvalues` orders eigenvalues
from elsewhere (any (n, k) array over increasing speeds) into continuous
branches by nearest continuation. :func:`side_view_figure` (from
:mod:`bikecore.plots.side_view`) draws a bicycle's geometry and mass centres to
scale, like the sketches above
those papers' parameter tables. Each takes the data and an optional ``ax``;
colours and line styles come from :mod:`bikecore.plots.style`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, cast

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import linear_sum_assignment

from bikecore.eig import modes
from bikecore.errors import ParameterTypeError, SpeedError
from bikecore.model import ParameterInput, one_bicycle
from bikecore.parameters.inputs import speed_vector
from bikecore.parameters.parameter_set import ParameterSet
from bikecore.plots.canvas import new_axes
from bikecore.plots.style import (
    FIGSIZES,
    IMAG_COLOR,
    MONOCHROME_BIKES,
    REAL_COLOR,
    STABLE_COLOR,
    BikeLook,
    bike_look,
)
from bikecore.speeds import critical_speeds

#: Default forward speeds of :func:`eigenvalue_figure`, m/s.
DEFAULT_SPEEDS = np.linspace(0.0, 10.0, 501)


def _named(bike: Any, default: str) -> tuple[str, ParameterInput]:
    """(label, parameters) of a parameter set (by its name) or of plain parameters."""
    if isinstance(bike, ParameterSet):
        return bike.name or default, bike.values
    return default, bike


def _as_bikes(bikes: Any, labels: Sequence[str] | None) -> list[tuple[str, ParameterInput]]:
    """Return ``bikes`` as a list of (label, parameters)."""
    if isinstance(bikes, ParameterSet):
        bikes = [bikes]
    if isinstance(bikes, Mapping):
        values = list(bikes.values())
        if values and all(isinstance(v, (int, float, np.integer, np.floating))
                          for v in values):
            items: list[tuple[str, ParameterInput]] = [("bicycle", bikes)]
        else:
            items = [(str(k), _named(v, str(k))[1]) for k, v in bikes.items()]
    else:
        items = []
        for k, bike in enumerate(bikes):
            if isinstance(bike, tuple) and len(bike) == 2 and isinstance(bike[0], str):
                items.append((bike[0], _named(bike[1], bike[0])[1]))
            else:
                items.append(_named(bike, f"bicycle {k + 1}"))
    if not items:
        raise ParameterTypeError(
            "bikes is empty: give a list of (label, parameters) or a dict "
            "label -> parameters with at least one bicycle")
    if labels is not None:
        labels = list(labels)
        if len(labels) != len(items):
            raise ParameterTypeError(
                f"labels has {len(labels)} entries for {len(items)} bicycles: "
                f"give one label per bicycle")
        items = [(str(lab), p) for lab, (_, p) in zip(labels, items)]
    return items


def track_eigenvalues(eigs: ArrayLike) -> NDArray[np.complex128]:
    """Order the eigenvalues at successive speeds into continuous branches.

    The first row is sorted by real, then imaginary part; each following
    row is matched to a linear extrapolation of the two rows before it by
    the assignment of least total distance
    (:func:`scipy.optimize.linear_sum_assignment`), so that a branch
    follows one eigenvalue through crossings and through the speeds where
    two real eigenvalues meet and become a complex pair.

    Parameters
    ----------
    eigs : array_like
        Complex array of shape (n, k): ``k`` eigenvalues, in any order, at
        each of ``n`` increasing speeds (as from :func:`bikecore.eigenvalues`).

    Returns
    -------
    numpy.ndarray
        Complex array of shape (n, k) whose column ``j`` is one branch.

    Examples
    --------
    >>> track_eigenvalues([[2, 1], [0.9, 2.1], [0.8, 2.2]]).real.tolist()
    [[1.0, 2.0], [0.9, 2.1], [0.8, 2.2]]
    """
    eigs = np.asarray(eigs, dtype=complex)
    out = np.empty_like(eigs)
    first = eigs[0]
    out[0] = first[np.lexsort((first.imag, first.real))]
    for i in range(1, len(eigs)):
        guess = out[i - 1] if i == 1 else 2 * out[i - 1] - out[i - 2]
        cost = np.abs(guess[:, None] - eigs[i][None, :])
        _, cols = linear_sum_assignment(cost)
        out[i] = eigs[i][cols]
    return out


def _speed_grid(speeds: ArrayLike | None, extra: Sequence[float]) -> NDArray[np.float64]:
    """Sorted unique speeds, with the ``extra`` speeds inside their range."""
    v = DEFAULT_SPEEDS if speeds is None else speed_vector(speeds)
    v = np.unique(v)
    if v.size < 2:
        raise SpeedError(
            f"speeds has {v.size} distinct value: an eigenvalue plot needs at "
            f"least two speeds, for example numpy.linspace(0, 10, 501)")
    inside = [s for s in extra if v[0] < s < v[-1]]
    return np.unique(np.concatenate([v, inside])) if inside else v


def _fmt_speed(symbol: str, v: float | None) -> str:
    return f"no {symbol}" if v is None else f"{symbol} = {v:.2f} m/s"


def _plot_branches(ax: Axes, v: NDArray, branches: NDArray, label: str,
                   look: BikeLook) -> None:
    """Real parts of every branch, and the imaginary parts where positive.

    A complex pair's real part is drawn once, by its member with the positive
    imaginary part: two dashed lines on top of each other would look solid.
    """
    scale = 1.0 + np.abs(branches)
    for j in range(branches.shape[1]):
        lam = branches[:, j]
        ax.plot(v, np.where(lam.imag < -1e-6 * scale[:, j], np.nan, lam.real),
                color=look.real, linestyle=look.linestyle, linewidth=1.3,
                gid=f"{label}/real/{j}", zorder=3)
        show = lam.imag > 1e-6 * scale[:, j]
        # Start and end each imaginary branch on zero, where it is born.
        show[:-1] |= show[1:]
        show[1:] |= show[:-1].copy()
        if show.any():
            ax.plot(v, np.where(show, lam.imag, np.nan), color=look.imag,
                    linestyle=look.linestyle, linewidth=1.3, gid=f"{label}/imag/{j}",
                    zorder=2)


def _shade_stable(ax: Axes, crit: Any, span: tuple[float, float], label: str,
                  bikes: int) -> None:
    """Shade the self-stable speed ranges inside ``span``, lighter for more bikes."""
    lo, hi = span
    ranges = getattr(crit, "stable_ranges", ()) or (
        (crit.stable_range,) if crit.stable_range else ())
    for a, b in ranges:
        a, b = max(a, lo), min(b, hi)
        if a < b:
            ax.axvspan(a, b, color=STABLE_COLOR, alpha=1.0 / bikes ** 0.5,
                       linewidth=0, zorder=0, gid=f"{label}/stable")


def _mark_speeds(ax: Axes, crit: Any, span: tuple[float, float], label: str,
                 look: BikeLook) -> None:
    """Mark the weave (o) and capsize (square) speeds on the zero line."""
    lo, hi = span
    for speed, marker, mode in ((crit.weave, "o", "weave"),
                                (crit.capsize, "s", "capsize")):
        if speed is not None and lo <= speed <= hi:
            ax.axvline(speed, color=look.edge, linestyle=look.linestyle, linewidth=0.9,
                       zorder=1, gid=f"{label}/{mode} speed")
            ax.plot([speed], [0.0], linestyle="none", marker=marker, markersize=6,
                    markerfacecolor="white", markeredgecolor=look.real,
                    markeredgewidth=1.2, zorder=4, gid=f"{label}/{mode}")


def _legend_keys(coloured: bool) -> list[Any]:
    """The legend entries that explain the lines, shading and markers."""
    real, imag = ("real part: full colour", "imaginary part: paler") if coloured else (
        "real part", "imaginary part")
    return [
        Line2D([], [], color=REAL_COLOR, linewidth=1.3, label=real),
        Line2D([], [], color=IMAG_COLOR, linewidth=1.3, label=imag),
        Patch(color=STABLE_COLOR, label="self-stable"),
        Line2D([], [], linestyle="none", marker="o", markerfacecolor="white",
               markeredgecolor=REAL_COLOR, label="weave speed $v_w$"),
        Line2D([], [], linestyle="none", marker="s", markerfacecolor="white",
               markeredgecolor=REAL_COLOR, label="capsize speed $v_c$"),
    ]


def _draw_bike(ax: Axes, bike: tuple[str, ParameterInput], speeds: ArrayLike | None,
               look: BikeLook, bikes: int
               ) -> tuple[NDArray, tuple[list[str], NDArray], Line2D]:
    """Draw one bicycle's branches, stable ranges and critical speeds.

    The branches are the eigenvalues labelled by mode (:func:`bikecore.eig.modes`).
    Returns its speeds, its branches' labels and values, and its legend entry.
    """
    label, p = bike
    lin = one_bicycle(p)
    crit = critical_speeds(lin)
    v = _speed_grid(speeds, [d.speed for d in crit.double_roots])
    names, branches = modes(lin, v).branches()
    _plot_branches(ax, v, branches, label, look)
    _shade_stable(ax, crit, (v[0], v[-1]), label, bikes)
    _mark_speeds(ax, crit, (v[0], v[-1]), label, look)
    handle = Line2D([], [], color=look.real, linestyle=cast(Any, look.linestyle),
                    linewidth=1.3,
                    label=(f"{label}: {_fmt_speed('$v_w$', crit.weave)}, "
                           f"{_fmt_speed('$v_c$', crit.capsize)}"))
    return v, (names, branches), handle


def eigenvalue_figure(bikes: Any, speeds: ArrayLike | None = None,
                      labels: Sequence[str] | None = None, ax: Axes | None = None,
                      *, ylim: tuple[float, float] | None = (-10.0, 10.0),
                      mode_labels: bool = True) -> Figure:
    """Plot eigenvalues against forward speed, one or several bicycles.

    The roots ``s`` of ``det(M s**2 + v C1 s + g K0 + v**2 K2) = 0``: real parts
    black, non-negative imaginary parts gray, the first bicycle solid, the second
    dashed, the third dotted, as in Figures 4 and 5 of the Midracer design study;
    four or more each have a colour too (:func:`bikecore.plots.style.bike_look`).
    Self-stable ranges are shaded; weave (o) and capsize (square) speeds marked.

    Parameters
    ----------
    bikes : list or dict
        A list of ``(label, parameters)`` pairs or of parameters (a
        :class:`~bikecore.parameters.ParameterSet` labelled by its ``name``,
        other parameters "bicycle 1", ...), a dict ``label -> parameters``, or
        one bicycle's parameters. Parameters as for :func:`bikecore.eigenvalues`.
    speeds : array_like, optional
        Forward speeds in m/s, at least two; default 501 from 0 to 10 m/s. The
        speeds where two real eigenvalues meet are added, so branches meet sharply.
    labels : sequence of str, optional
        Legend labels, one per bicycle, replacing those in ``bikes``.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into; default a new figure.
    ylim : (float, float) or None, optional
        Range of the eigenvalue axis in 1/s, default (-10, 10), which cuts off
        the fast caster mode (-25/s at 10 m/s on the benchmark); ``None``: all.
    mode_labels : bool, optional
        Name the weave, capsize and castering modes of the first bicycle (default
        True) where the highest speed tells them apart: one pair, two real.

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn into. Its eigenvalue lines carry ``gid``
        ``"<label>/real/<branch>"`` and ``"<label>/imag/<branch>"``.

    Examples
    --------
    >>> import bikecore
    >>> fig = eigenvalue_figure({"benchmark": bikecore.benchmark_parameters()})
    >>> fig.axes[0].get_xlabel()
    'forward speed v [m/s]'
    """
    items = _as_bikes(bikes, labels)
    fig, ax = new_axes(ax, FIGSIZES["eigenvalues"])
    if ylim is not None:
        ax.set_ylim(*ylim)
    handles: list[Any] = []
    for k, (label, p) in enumerate(items):
        look = bike_look(k, len(items))
        v, branches, handle = _draw_bike(ax, (label, p), speeds, look, len(items))
        if k == 0 and mode_labels:
            _label_modes(ax, v, branches, ylim)
        handles.append(handle)
    _finish_eigenvalue_axes(ax, handles, (v[0], v[-1]), len(items) > MONOCHROME_BIKES)
    return fig


def _finish_eigenvalue_axes(ax: Axes, handles: list[Any], span: tuple[float, float],
                            coloured: bool) -> None:
    """The zero line, the legend below the axes, the speed range, the labels."""
    ax.axhline(0.0, color=REAL_COLOR, linewidth=0.6, zorder=1)
    ax.legend(handles=handles + _legend_keys(coloured), loc="upper center",
              bbox_to_anchor=(0.5, -0.12), ncols=2, fontsize="small", frameon=False)
    ax.set_xlim(*span)
    ax.set_xlabel("forward speed v [m/s]")
    ax.set_ylabel("eigenvalues λ [1/s]")


def _label_modes(ax: Axes, v: NDArray, labelled: tuple[list[str], NDArray],
                 ylim: tuple[float, float] | None) -> None:
    """Name the weave, capsize and castering branches next to their lines."""
    names, branches = labelled
    if not {"weave", "capsize", "caster"} <= set(names):
        return
    weave, capsize, caster = (names.index(n) for n in ("weave", "capsize", "caster"))
    lo, hi = ylim if ylim is not None else ax.get_ylim()
    span = hi - lo
    i = int(0.85 * (len(v) - 1))
    style: dict[str, Any] = dict(fontsize="small", fontstyle="italic", zorder=5)

    def put(x: float, y: float, text: str, **how: Any) -> None:
        if lo < y < hi:  # a label beyond the eigenvalue axis would only stretch the layout
            ax.text(x, y, text, **how, **style)

    put(v[i], branches[i, weave].real - 0.03 * span, "weave", ha="center", va="top")
    imag = np.abs(branches[:, weave].imag)
    up = np.flatnonzero(imag > hi - 0.3 * span)
    m = up[0] if up.size else i
    put(v[m] - 0.02 * (v[-1] - v[0]), imag[m], "weave", ha="right", va="bottom",
        color=IMAG_COLOR)
    put(v[i], branches[i, capsize].real + 0.03 * span, "capsize", ha="center",
        va="bottom")
    down = np.flatnonzero(branches[:, caster].real < lo + 0.07 * span)
    j = down[0] if down.size else i
    put(v[j] - 0.02 * (v[-1] - v[0]), branches[j, caster].real, "castering",
        ha="right", va="top")

__all__ = ["eigenvalue_figure", "track_eigenvalues"]
