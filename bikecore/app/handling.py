"""The handling panel: the rider in the loop, peak HQM against speed, HQM against frequency.

The rider model of Hess, Moore and Hubbard (2012), "Modeling the manually
controlled bicycle", IEEE Trans. SMC-A 42(3):545-557, with the gains and the
handling quality metric (HQM) as Moore, Hubbard and Hess (2016), "An optimal
handling bicycle", Bicycle and Motorcycle Dynamics 2016, set them
(:mod:`bikecore.rider`). For the page's bicycle, its reference and the
bicycles kept to compare: the peak HQM at each speed of :data:`SPEEDS`
(:func:`bikecore.rider.handling`) over the three handling levels (bounded
at :data:`bikecore.rider.LEVEL_BOUNDARIES`), a speed whose closed loop is
unstable a cross not joined to the others (as :func:`bikecore.plots.handling.peak_figure`
draws it); at one chosen speed, the HQM against frequency
(:func:`bikecore.rider.hqm_curve`) with its exact peak marked, drawn through
frequencies dense about each local maximum
(:func:`bikecore.plots.handling.drawn_curve`), and the five gains
in a table. Closing the loops takes a while at each speed, so the
panel is computed only while it is shown (its box ticked), over a coarse
list of speeds, and each bicycle's results are kept (:func:`peaks`).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from dash import Input, Output, dcc, html

from bikecore.app import dynamics, figures, motion, session
from bikecore.errors import BikecoreError
from bikecore.parameters.facts import PARAMETERS
from bikecore.plots.handling import FREQUENCIES, LEVEL_COLORS, drawn_curve, plain_log_ticks
from bikecore.rider import LEVEL_BOUNDARIES, SpeedHandling, handling
from bikecore.rider.analysis import at_speed

#: The speeds of the peak HQM against speed, m/s: those of ``bikecore handling``'s
#: range (2 to 10 m/s), every half m/s.
SPEEDS = tuple(float(v) for v in np.linspace(2.0, 10.0, 17))
#: The chosen speed by default and the speeds allowed, m/s.
SPEED, SPEED_RANGE = 5.0, (0.5, 20.0)
#: The gains of the table: field of :class:`bikecore.rider.Gains`, name, unit.
GAIN_ROWS = (("steer", "steer k_δ", "N m/rad"), ("roll_rate", "roll rate k_φ'", "rad/(rad/s)"),
             ("roll", "roll k_φ", "1/s"), ("heading", "heading k_ψ", "rad/rad"),
             ("lateral", "lateral k_y", "rad/m"))
#: What the panel says, for a frame builder.
WORDS = ("HQM (handling quality metric): how hard a rider must work to keep the bicycle "
         "upright and on its line, from a model of the rider's steering; lower is easier.",
         f"Level 1 (peak HQM below {LEVEL_BOUNDARIES[0]:g}): little effort; level 2 "
         f"({LEVEL_BOUNDARIES[0]:g} to {LEVEL_BOUNDARIES[1]:g}): moderate; level 3 (above "
         f"{LEVEL_BOUNDARIES[1]:g}): significant effort. A cross: the rider model cannot "
         "hold the bicycle at that speed (its closed loop is unstable).")
_FONT = {"family": "Helvetica, Arial, sans-serif", "size": 13}
_AXIS = {"showline": True, "linecolor": "#444", "mirror": True, "ticks": "outside",
         "showgrid": False, "zeroline": False}


#: A bicycle's HQM curve: frequencies, rad/s, and the HQM at each.
Curve = tuple[np.ndarray, np.ndarray]


@dataclass(frozen=True)
class Bike:
    """One bicycle of the panel: its name, the peaks over :data:`SPEEDS` and at the speed."""

    label: str
    peaks: Sequence[SpeedHandling]
    now: SpeedHandling
    curve: Curve | None


@functools.lru_cache(maxsize=32)
def peaks(vector: tuple[float, ...]) -> tuple[SpeedHandling, ...]:
    """The rider-in-the-loop results of the bicycle ``vector`` at each of :data:`SPEEDS`."""
    return tuple(handling(np.array(vector), SPEEDS))


@functools.lru_cache(maxsize=64)
def _at(vector: tuple[float, ...], speed: float) -> tuple[SpeedHandling, Curve | None]:
    """The results at ``speed`` and the HQM curve drawn (None: no gains).

    The curve is :func:`bikecore.plots.handling.drawn_curve`'s.
    """
    vec = np.array(vector)
    now = at_speed(vec, speed)
    return now, drawn_curve(vec, now)


def bike(values: Any, label: str, speed: float) -> Bike:
    """The panel's results of one checked bicycle (benchmark parameters by name)."""
    vector = tuple(float(values[n]) for n in PARAMETERS)
    now, curve = _at(vector, speed)
    return Bike(label, peaks(vector), now, curve)


def _log_axis(lo: float, hi: float, title: str, extra: Sequence[float] = LEVEL_BOUNDARIES
              ) -> dict[str, Any]:
    """A log axis from ``lo`` to ``hi`` read in plain numbers, ``extra`` ticked too."""
    ticks = plain_log_ticks(lo, hi, extra)
    return {**_AXIS, "type": "log", "range": [math.log10(lo), math.log10(hi)],
            "tickvals": ticks, "ticktext": [f"{t:g}" for t in ticks],
            "title": {"text": title}}


def _peak_traces(k: int, b: Bike) -> list[dict[str, Any]]:
    """Bicycle ``k``'s peaks: stable closed loops joined, unstable ones crosses."""
    colour, dash_style = figures.colours(k)[0], figures.DASHES[k % len(figures.DASHES)]
    bad = [r.hqm_peak is not None and r.closed_loop_stable is False for r in b.peaks]
    joined = [None if r.hqm_peak is None or x else r.hqm_peak for r, x in zip(b.peaks, bad)]
    crosses = [r for r, x in zip(b.peaks, bad) if x]
    hover = "%{x:g} m/s: peak HQM %{y:.3f}<extra>" + b.label + "</extra>"
    out: list[dict[str, Any]] = [
        {"type": "scatter", "mode": "lines+markers", "x": list(SPEEDS), "y": joined,
            "name": b.label, "legendgroup": f"bike{k}", "hovertemplate": hover,
            "line": {"color": colour, "dash": dash_style, "width": 1.8},
            "marker": {"color": colour, "size": 6}}]
    if crosses:
        out.append({"type": "scatter", "mode": "markers", "x": [r.speed for r in crosses],
                    "y": [r.hqm_peak for r in crosses], "legendgroup": f"bike{k}",
                    "showlegend": False, "hovertemplate": hover.replace(
                        "<extra>", " (closed loop unstable)<extra>"),
                    "marker": {"symbol": "x", "color": colour, "size": 9}})
    return out


def _bands(edges: Sequence[float]) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """The level bands (shapes) and their names in the right margin (annotations)."""
    shapes, notes = [], []
    for k, colour in enumerate(LEVEL_COLORS):
        shapes.append({"type": "rect", "xref": "paper", "yref": "y", "x0": 0, "x1": 1,
                       "y0": edges[k], "y1": edges[k + 1], "fillcolor": colour,
                       "line": {"width": 0}, "layer": "below"})
        notes.append({"xref": "paper", "yref": "y", "x": 1.01, "xanchor": "left",
                      "y": math.log10((edges[k] * edges[k + 1]) ** 0.5), "showarrow": False,
                      "text": f"level {k + 1}", "font": {"size": 11, "color": "#555"}})
    return shapes, notes


def peak_figure(bikes: Sequence[Bike | None], speed: float) -> dict[str, Any]:
    """Peak HQM against speed of each bicycle (None: one not drawn), over the levels."""
    drawn = [(k, b) for k, b in enumerate(bikes) if b is not None]
    values = [r.hqm_peak for _, b in drawn for r in b.peaks if r.hqm_peak is not None]
    lo = min([*values, LEVEL_BOUNDARIES[0] / 2]) / 1.3
    hi = max([*values, LEVEL_BOUNDARIES[1] * 1.5]) * 1.3
    # The page's bicycle drawn last, on top; the legend reversed back.
    traces = [t for k, b in reversed(drawn) for t in _peak_traces(k, b)]
    if any(t.get("marker", {}).get("symbol") == "x" for t in traces):
        traces.insert(0, {"type": "scatter", "mode": "markers", "x": [None], "y": [None],
                          "name": "closed loop unstable (not joined)",
                          "marker": {"symbol": "x", "color": "black", "size": 9}})
    shapes, notes = _bands((lo, *LEVEL_BOUNDARIES, hi))
    shapes.append({"type": "line", "xref": "x", "yref": "paper", "x0": speed, "x1": speed,
                   "y0": 0, "y1": 1, "line": {"color": "#888", "width": 1, "dash": "dot"}})
    return {"data": traces, "layout": {
        "title": {"text": "Peak HQM against speed", "font": {"size": 15}},
        "xaxis": {**_AXIS, "title": {"text": "forward speed v [m/s]"},
                  "range": [SPEEDS[0] - 0.25, SPEEDS[-1] + 0.25]},
        "yaxis": _log_axis(lo, hi, "peak HQM"), "shapes": shapes, "annotations": notes,
        "legend": {"orientation": "h", "x": 0, "y": -0.2, "yanchor": "top",
                   "traceorder": "reversed"},
        "margin": {"l": 60, "r": 60, "t": 40, "b": 100}, "font": _FONT,
        "plot_bgcolor": "white", "paper_bgcolor": "white", "uirevision": "peaks"}}


def _curve_traces(k: int, b: Bike) -> list[dict[str, Any]]:
    """Bicycle ``k``'s HQM against frequency and its exact peak (a triangle at 0 rad/s)."""
    if b.curve is None or b.now.hqm_peak is None:
        return []
    colour, dash_style = figures.colours(k)[0], figures.DASHES[k % len(figures.DASHES)]
    top = float(b.now.hqm_peak_frequency or 0.0)
    omega, hqm = b.curve
    at = [top] if top > 0 else [float(FREQUENCIES[0])]
    return [{"type": "scatter", "mode": "lines", "x": figures.nulls(omega),
             "y": figures.nulls(hqm), "name": b.label, "legendgroup": f"bike{k}",
             "line": {"color": colour, "dash": dash_style, "width": 1.8},
             "hovertemplate": "%{x:.3g} rad/s: HQM %{y:.3f}<extra>" + b.label + "</extra>"},
            {"type": "scatter", "mode": "markers", "x": at, "y": [b.now.hqm_peak],
             "legendgroup": f"bike{k}", "showlegend": False,
             "marker": {"symbol": "circle" if top > 0 else "triangle-left", "size": 10,
                        "color": colour, "line": {"color": "white", "width": 1}},
             "hovertemplate": f"peak {b.now.hqm_peak:.4f} at {top:.4f} rad/s"
                              f"<extra>{b.label}</extra>"}]


def frequency_figure(bikes: Sequence[Bike | None], speed: float) -> dict[str, Any]:
    """HQM against frequency at ``speed`` of each bicycle, each exact peak a dot."""
    drawn = [(k, b) for k, b in enumerate(bikes) if b is not None]
    values = [float(np.max(b.curve[1])) for _, b in drawn if b.curve is not None]
    hi = max([*values, LEVEL_BOUNDARIES[1]]) * 1.5
    lo = 1e-2
    shapes, _ = _bands((lo, *LEVEL_BOUNDARIES, hi))
    return {"data": [t for k, b in reversed(drawn) for t in _curve_traces(k, b)], "layout": {
        "title": {"text": f"HQM against frequency at {speed:g} m/s (dots: exact peaks)",
                  "font": {"size": 15}},
        "xaxis": _log_axis(float(FREQUENCIES[0]), float(FREQUENCIES[-1]),
                           "frequency ω [rad/s]", ()),
        "yaxis": _log_axis(lo, hi, "HQM"), "shapes": shapes,
        "legend": {"orientation": "h", "x": 0, "y": -0.2, "yanchor": "top",
                   "traceorder": "reversed"},
        "margin": {"l": 60, "r": 60, "t": 40, "b": 100}, "font": _FONT,
        "plot_bgcolor": "white", "paper_bgcolor": "white", "uirevision": "frequencies"}}


def _g(x: Any, digits: int = 4) -> str:
    return "none" if x is None else f"{float(x):.{digits}g}"


def _column(r: SpeedHandling) -> dict[str, str]:
    """One bicycle's cells of the gains' table at the chosen speed, by row."""
    gains = r.gains._asdict() if r.gains is not None else {}
    out = {key: _g(gains.get(key)) for key, _, _ in GAIN_ROWS}
    stable = {None: "none", True: "stable", False: "unstable"}[r.closed_loop_stable]
    out |= {"peak": _g(r.hqm_peak), "frequency": _g(r.hqm_peak_frequency),
            "level": "none" if r.level is None else str(r.level), "stable": stable}
    return out


#: The rows of the gains' table after the gains: key and what it says.
RESULT_ROWS = (("peak", "peak HQM"), ("frequency", "at frequency [rad/s]"),
               ("level", "level"), ("stable", "closed loop"))


def gains_table(bikes: Sequence[Bike | None], speed: float) -> html.Div:
    """The five gains and the peak of each bicycle at ``speed`` (the page's cells with ids)."""
    drawn = [(k, b) for k, b in enumerate(bikes) if b is not None]
    columns = [(k, _column(b.now)) for k, b in drawn]
    head = [html.Th(f"at {speed:g} m/s")] + [
        html.Th([html.Span("■ ", style={"color": figures.colours(k)[0]}), b.label])
        for k, b in drawn]
    rows = [html.Tr(head)]
    for key, text in [(k, f"{t} [{u}]") for k, t, u in GAIN_ROWS] + list(RESULT_ROWS):
        rows.append(html.Tr([html.Td(text)] + [
            html.Td(c[key], id=f"handling-{key}" if k == 0 else None) if k == 0
            else html.Td(c[key]) for k, c in columns]))
    return html.Div(html.Table(rows, className="numbers"))


def bikes(state: Any, choice: Any, compared: Any, speed: float) -> list[Bike | None]:
    """The page's bicycle, its reference (None where the same) and the kept ones.

    Raises
    ------
    BikecoreError
        If the state, the reference or a kept bicycle is refused.
    """
    now = session.from_browser(state)
    pset = session.parameter_set(now)
    out: list[Bike | None] = [bike(pset.values, dynamics.label(now, pset.name), speed)]
    ref = dynamics.reference(now, choice)
    if ref is not None:
        same = dict(ref.values) == dict(pset.values)
        out.append(None if same else bike(ref.values, f"reference: {ref.label}", speed))
    out += [bike(session.parameter_set(s).values, str(s["name"]), speed)
            for s in dynamics.kept(compared)]
    return out


def shown(state: Any, choice: Any, compared: Any, speed: Any) -> list[Any]:
    """The panel's figures and table (raises :class:`BikecoreError` as :func:`bikes`)."""
    v = motion.number(speed, SPEED, SPEED_RANGE, "handling at speed [m/s]")
    drawn = bikes(state, choice, compared, v)
    graph: dict[str, Any] = {"config": {"displaylogo": False}, "style": {"height": "440px"}}
    return [html.Div([html.Div(dcc.Graph(id="handling-peaks", figure=peak_figure(drawn, v),
                                         **graph), className="card"),
                      html.Div(dcc.Graph(id="handling-frequencies",
                                         figure=frequency_figure(drawn, v), **graph),
                               className="card")], className="figures"),
            gains_table(drawn, v)]


def panel() -> html.Div:
    """The panel in its place on the page (``handling``), not shown until asked."""
    return html.Div([
        html.H2("Handling: a rider in the loop"),
        html.Div([dcc.Checklist(id="handling-show", options=[
            {"label": " show the handling (closes the rider's loops at each speed)",
             "value": "show"}], value=[],
            style={"display": "inline-block"}),
            html.Span(" at ", style={"marginLeft": "12px"}),
            dcc.Input(id="handling-speed", type="number", value=SPEED, debounce=True,
                      step="any", style={"width": "70px"}), " m/s"],
            style={"fontSize": "13px"}),
        *(html.Div(w, className="note") for w in WORDS),
        dcc.Store(id="handling-bike", storage_type="memory"),
        html.Div(id="handling-result")], className="card", id="handling")


#: The browser's side: the page's bicycle into the store ``handling-bike`` only
#: while the panel is shown, so that a hidden panel sends no request on an edit.
_WHILE_SHOWN = """function(show, bike) {
    return (show && show.length) ? bike : window.dash_clientside.no_update;
}"""


def register(app: Any) -> None:
    """Wire the panel of ``app`` to the page's bicycle, its reference and the kept ones."""
    app.clientside_callback(_WHILE_SHOWN, Output("handling-bike", "data"),
                            Input("handling-show", "value"), Input("bike", "data"))

    @app.callback(Output("handling-result", "children"), Input("handling-show", "value"),
                  Input("handling-bike", "data"), Input("reference", "value"),
                  Input("kept", "data"), Input("handling-speed", "value"))
    def drawn(show: Any, state: Any, choice: Any, compared: Any, speed: Any) -> Any:
        if not show:
            return html.Div("not shown: tick the box to draw it", className="note")
        try:
            return shown(state, choice, compared, speed)
        except BikecoreError as err:
            return html.Div(str(err), className="error")


__all__ = ["bike", "bikes", "frequency_figure", "gains_table", "panel", "peak_figure", "peaks",
           "register", "shown"]
