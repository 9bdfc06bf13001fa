"""The motion panel: the page's bicycle pushed, hands free, and its steady turns.

The button ``push`` starts the bicycle upright at a forward speed (the box
``push-speed``, :data:`SPEEDS`) with a lean rate (the box ``push-size``,
:data:`PUSHES`) and lets it go, hands free, for :data:`DURATION` seconds or
until an event ends the run (:func:`bikecore.motion.simulate.simulate`, the
nonlinear bicycle and the linear one). :func:`motion_figure` draws lean and
steer against time, the nonlinear run solid and the linear one dashed, with a
play button and a slider over time that move a cursor along them
(:data:`FRAMES` frames). :func:`turn_figure` draws beside it the steer torque
of the steady turns at that speed against their lateral acceleration, for the
page's bicycle, its reference and the bicycles kept to compare
(:mod:`bikecore.app.compare`), each in its colour, stable stretches thick
(:func:`bikecore.plots.turns.torque_curve`); each bicycle's turns are kept
(:func:`turns`). Nothing runs on an edit: only a push runs the motion, so that
an edit stays one quick answer.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from typing import Any

import dash
import numpy as np
from dash import Input, Output, dcc, html

from bikecore.app import dynamics, figures, session
from bikecore.errors import BikecoreError, SpeedError
from bikecore.model import ParameterInput
from bikecore.motion.simulate import simulate
from bikecore.motion.trajectory import Trajectory
from bikecore.parameters import ParameterSet
from bikecore.parameters.shipped import load_shipped
from bikecore.plots.turns import torque_curve

#: The push's forward speed by default and the speeds allowed, m/s.
SPEED, SPEEDS = 5.0, (0.5, 20.0)
#: The push by default, the initial lean rate, and the rates allowed, rad/s.
PUSH, PUSHES = 0.5, (-3.0, 3.0)
#: How long the bicycle is let go, unless an event ends the run first, s.
DURATION = 5.0
#: The frames of the played motion (and the runs' time steps over :data:`DURATION`).
FRAMES = 100
#: The two runs: their names, line styles and whether each is linear.
RUNS = (("nonlinear", "solid", False), ("linear", "dash", True))
#: The variables drawn against time: state name and axis title.
DRAWN = (("lean", "lean [rad]"), ("steer", "steer [rad]"))
#: What ended a run, in words, by event (:data:`bikecore.motion_names.EVENTS`).
EVENT_WORDS = {"lean_limit": "the lean reached its limit: the bicycle fell over",
               "steer_stop": "the steer reached its stop",
               "rear_lift": "the rear wheel left the ground",
               "front_lift": "the front wheel left the ground"}
#: A bicycle's steady turns, as :func:`bikecore.plots.turns.torque_curve` returns them.
Curve = tuple[np.ndarray, np.ndarray, np.ndarray]
_FONT = {"family": "Helvetica, Arial, sans-serif", "size": 13}
#: Line widths of stable and unstable steady turns, px.
STABLE_WIDTH, UNSTABLE_WIDTH = 4.0, 1.5


def number(value: Any, default: float, allowed: tuple[float, float], what: str) -> float:
    """A number from one of the panel's boxes (None: ``default``), within ``allowed``.

    Raises
    ------
    SpeedError
        If it is not a number within ``allowed``; ``what`` names it and its unit.
    """
    lo, hi = allowed
    if value is None:
        return default
    if isinstance(value, bool) or not isinstance(value, int | float) \
            or math.isnan(value) or not lo <= value <= hi:
        raise SpeedError(f"{what} {session.shown(value)}: give a number from {lo:g} to {hi:g}")
    return float(value)


def runs(p: ParameterInput, speed: float, push: float) -> tuple[Trajectory, Trajectory]:
    """The nonlinear and the linear run of ``p`` pushed at ``speed`` with lean rate ``push``."""
    out = [session.quietly(functools.partial(
        simulate, p, speed=speed, initial={"lean_rate": push}, duration=DURATION,
        linear=linear, step=DURATION / FRAMES)) for _, _, linear in RUNS]
    return out[0], out[1]


def ending(name: str, run: Trajectory) -> str:
    """How run ``name`` ended, in words."""
    if run.event is None:
        return f"{name}: ran {DURATION:g} s"
    return f"{name}: stopped at {run.event_time or 0.0:.2f} s, {EVENT_WORDS[run.event]}"


def _lines(k: int, run: Trajectory, name: str, dash_style: str) -> list[dict[str, Any]]:
    """The lean and steer lines of run ``k``, then its two cursors."""
    t = figures.nulls(run.time)
    lines, cursors = [], []
    for j, (var, _) in enumerate(DRAWN):
        axes = {"xaxis": "x", "yaxis": "y" if j == 0 else "y2"}
        colour = figures.colours(j)[0]
        y = figures.nulls(run[var])
        lines.append({"type": "scatter", "mode": "lines", "x": t, "y": y, "name": f"{var}, {name}",
                      "line": {"color": colour, "dash": dash_style, "width": 2}, **axes})
        cursors.append({"type": "scatter", "mode": "markers", "x": [t[0]],
                        "y": [y[0]], "showlegend": False, "hoverinfo": "skip",
                        "marker": {"color": colour, "size": 9,
                                   "symbol": "circle" if k == 0 else "circle-open"}, **axes})
    return lines + cursors


def _frames(drawn: Sequence[Trajectory]) -> list[dict[str, Any]]:
    """The frames of the cursors: frame ``k`` at time ``k * DURATION / FRAMES``."""
    per_run = 2 * len(DRAWN)
    cursors = [k * per_run + len(DRAWN) + i for k in range(len(drawn)) for i in range(len(DRAWN))]
    frames = []
    for f in range(FRAMES + 1):
        data = []
        for run in drawn:
            at = min(f, len(run.time) - 1)
            data += [{"x": figures.nulls(run.time[at:at + 1]),
                      "y": figures.nulls(run[var][at:at + 1])} for var, _ in DRAWN]
        frames.append({"name": str(f), "data": data, "traces": cursors})
    return frames


def _player() -> dict[str, Any]:
    """The play button and the slider over time."""
    play = {"frame": {"duration": 40, "redraw": False}, "fromcurrent": True,
            "transition": {"duration": 0}, "mode": "immediate"}
    step = DURATION / FRAMES
    steps = [{"method": "animate", "label": f"{f * step:.2f}",
              "args": [[str(f)], {"frame": {"duration": 0, "redraw": False},
                                  "mode": "immediate", "transition": {"duration": 0}}]}
             for f in range(FRAMES + 1)]
    return {
        "updatemenus": [{"type": "buttons", "showactive": False, "x": 0.0, "y": -0.2,
                         "xanchor": "left", "yanchor": "top", "direction": "left",
                         "buttons": [{"label": "▶ play", "method": "animate",
                                      "args": [None, play]}]}],
        "sliders": [{"steps": steps, "x": 0.16, "len": 0.84, "y": -0.14, "ticklen": 0,
                     "font": {"color": "rgba(0,0,0,0)", "size": 1},
                     "minorticklen": 0, "pad": {"t": 0},
                     "currentvalue": {"prefix": "t = ", "suffix": " s", "xanchor": "left",
                                      "font": {**_FONT, "color": "#222"}}}],
    }


def motion_figure(nonlinear: Trajectory, linear: Trajectory, speed: float, push: float
                  ) -> dict[str, Any]:
    """Lean and steer against time of both runs, with their frames to play."""
    traces = []
    for k, (run, (name, dash_style, _)) in enumerate(zip((nonlinear, linear), RUNS)):
        traces += _lines(k, run, name, dash_style)
    axis = {"showline": True, "linecolor": "#444", "mirror": True, "zeroline": True,
            "zerolinecolor": "#bbb", "gridcolor": "#eee"}
    layout = {
        "title": {"text": f"Pushed at {speed:g} m/s, lean rate {push:g} rad/s, hands free",
                  "font": {"size": 15}},
        "xaxis": {**axis, "title": {"text": "time [s]"}, "range": [0.0, DURATION],
                  "anchor": "y2"},
        "yaxis": {**axis, "title": {"text": DRAWN[0][1]}, "domain": [0.56, 1.0]},
        "yaxis2": {**axis, "title": {"text": DRAWN[1][1]}, "domain": [0.0, 0.44]},
        "legend": {"orientation": "h", "y": 1.12}, "font": _FONT,
        "margin": {"l": 60, "r": 20, "t": 80, "b": 120},
        "plot_bgcolor": "white", "paper_bgcolor": "white", **_player(),
    }
    return {"data": traces, "layout": layout, "frames": _frames((nonlinear, linear))}


def _turn_traces(k: int, name: str, curve: Curve) -> list[dict[str, Any]]:
    """Bicycle ``k``'s steady turns: a thin line through all, a thick one where stable."""
    a, torque, stable = curve
    colour, dash_style = figures.colours(k)[0], figures.DASHES[k % len(figures.DASHES)]
    thick = np.where(stable, torque, np.nan)
    x = figures.nulls(a)
    return [{"type": "scatter", "mode": "lines", "x": x, "y": figures.nulls(torque),
             "name": name, "legendgroup": name,
             "line": {"color": colour, "dash": dash_style, "width": UNSTABLE_WIDTH}},
            {"type": "scatter", "mode": "lines", "x": x, "y": figures.nulls(thick),
             "name": f"{name}, stable", "legendgroup": name, "showlegend": False,
             "line": {"color": colour, "dash": dash_style, "width": STABLE_WIDTH}}]


def turn_figure(curves: Sequence[tuple[str, Curve] | None], speed: float
                ) -> dict[str, Any]:
    """Steer torque against lateral acceleration of steady turns at ``speed``.

    ``curves`` are ``(name, curve)`` pairs, each curve as
    :func:`bikecore.plots.turns.torque_curve` returns it, bicycle ``k`` in its
    colour (:func:`bikecore.app.figures.colours`); None is a bicycle not drawn,
    whose colour no other takes.
    """
    traces = []
    for k, named in enumerate(curves):
        if named is not None:
            traces += _turn_traces(k, *named)
    axis = {"showline": True, "linecolor": "#444", "mirror": True, "zeroline": True,
            "zerolinecolor": "#bbb", "gridcolor": "#eee"}
    return {"data": traces, "layout": {
        "title": {"text": f"Steady turns at {speed:g} m/s, leaning right (thick: stable)",
                  "font": {"size": 15}},
        "xaxis": {**axis, "title": {"text": "lateral acceleration v²/R [m/s²]"}},
        "yaxis": {**axis, "title": {"text": "steer torque [N m]"}},
        # Below the axes, where the names of four bicycles have room.
        "legend": {"orientation": "h", "x": 0, "y": -0.2, "yanchor": "top"}, "font": _FONT,
        "margin": {"l": 60, "r": 20, "t": 50, "b": 150},
        "plot_bgcolor": "white", "paper_bgcolor": "white"}}


def _reference_set(now: session.State, choice: str) -> ParameterSet:
    """The reference chosen (valid, not none) with its uncertainties, as turns judge a set."""
    if choice == dynamics.AS_LOADED:
        return session.checked(session.loaded_values(now), now)[0]
    return session.quietly(lambda: load_shipped(choice))


@functools.lru_cache(maxsize=32)
def turns(pset: ParameterSet, speed: float) -> Curve:
    """The steady turns of ``pset`` at ``speed`` (:func:`bikecore.plots.turns.torque_curve`).

    Each bicycle's are kept (a set is hashed by its values, uncertainties and
    names), so that an edit of the page's bicycle leaves the kept ones' as they were.

    Raises
    ------
    BikecoreError
        If the nonlinear model refuses the bicycle (:func:`bikecore.motion.rigid.check`).
    """
    curve = torque_curve(pset, speed)
    for a in curve:
        a.flags.writeable = False
    return curve


def _same(pset: ParameterSet) -> ParameterSet:
    """The set itself: a kept bicycle's, checked when its state came back."""
    return pset


def _drawn(which: str, name: str, make: Callable[[], ParameterSet], speed: float
           ) -> tuple[tuple[str, Curve] | None, list[str]]:
    """The ``(name, curve)`` of a bicycle beside the page's, or None and why it has none."""
    try:
        return (name, turns(make(), speed)), []
    except BikecoreError as err:
        return None, [f"{which} {name} has no steady turns: {err}"]


def _others(now: session.State, choice: Any, compared: Any, speed: float
            ) -> tuple[list[tuple[str, Curve] | None], list[str]]:
    """The reference's steady turns and the kept bicycles', and why any are missing.

    A bicycle without turns keeps its place (None), so that each keeps its colour.

    Raises
    ------
    BikecoreError
        If the reference choice or a kept bicycle is refused.
    """
    ref = dynamics.reference(now, choice)
    kept = [(str(s["name"]), session.parameter_set(s)) for s in dynamics.kept(compared)]
    drawn = [] if ref is None else [
        _drawn("the reference", ref.label, lambda: _reference_set(now, choice), speed)]
    drawn += [_drawn("the kept bicycle", name, functools.partial(_same, k), speed)
              for name, k in kept]
    return [d for d, _ in drawn], [n for _, note in drawn for n in note]


def curves(state: Any, choice: Any, compared: Any, speed: float
           ) -> tuple[ParameterSet, list[tuple[str, Curve] | None], str]:
    """The page's bicycle, its steady turns, its reference's and the kept bicycles'.

    Returns the page's set, the ``(name, curve)`` of each bicycle (None: one
    without turns) and why those are missing.

    Raises
    ------
    BikecoreError
        If the state, the reference or a kept bicycle is refused, or the page's
        bicycle has no turns.
    """
    now = session.from_browser(state)
    pset = session.parameter_set(now)
    found = [(dynamics.label(now, pset.name), turns(pset, speed))]
    others, notes = _others(now, choice, compared, speed)
    return pset, [*found, *others], "; ".join(notes)


def push(state: Any, choice: Any, compared: Any, speed: Any, size: Any) -> list[Any]:
    """The panel's answer to a push: its two figures and what ended each run.

    The turns are drawn of the page's bicycle ``state``, its reference
    ``choice`` and the bicycles kept to compare (``compared``, the store ``kept``).

    Raises
    ------
    BikecoreError
        If a box, the state, the reference or a kept bicycle is refused, or the
        simulation refuses the bicycle (:func:`bikecore.motion.rigid.check`).
    """
    v = number(speed, SPEED, SPEEDS, "push at speed [m/s]")
    rate = number(size, PUSH, PUSHES, "push of lean rate [rad/s]")
    pset, found, note = curves(state, choice, compared, v)
    nonlinear, linear = runs(pset, v, rate)
    said = "; ".join([ending("nonlinear", nonlinear), ending("linear", linear)]
                     + ([note] if note else []))
    return [html.Div([
        html.Div(dcc.Graph(id="motion-runs", figure=motion_figure(nonlinear, linear, v, rate),
                           style={"height": "520px"}), className="card"),
        html.Div(dcc.Graph(id="turn-curve", figure=turn_figure(found, v),
                           style={"height": "520px"}), className="card")],
        className="figures"), html.Div(said, className="note", id="motion-ending")]


def panel() -> html.Div:
    """The panel in its place on the page (``motion``), before any push."""
    box: dict[str, Any] = {"type": "number", "debounce": True, "step": "any",
                           "style": {"width": "70px"}}
    return html.Div([
        html.Div([html.H2("A push, hands free"),
                  html.Div(["at ", dcc.Input(id="push-speed", value=SPEED, **box),
                            " m/s, lean rate ", dcc.Input(id="push-size", value=PUSH, **box),
                            " rad/s ", html.Button("push", id="push")],
                           style={"fontSize": "13px"}),
                  html.Div(id="motion-result")], className="card")], id="motion")


def register(app: Any) -> None:
    """Wire the button ``push`` of ``app`` to the panel's result."""

    @app.callback(Output("motion-result", "children"), Input("push", "n_clicks"),
                  dash.State("bike", "data"), dash.State("reference", "value"),
                  dash.State("kept", "data"), dash.State("push-speed", "value"),
                  dash.State("push-size", "value"), prevent_initial_call=True)
    def pushed(_push: Any, state: Any, choice: Any, compared: Any, speed: Any, size: Any
               ) -> Any:
        try:
            return push(state, choice, compared, speed, size)
        except BikecoreError as err:
            return html.Div(str(err), className="error")


__all__ = ["curves", "motion_figure", "number", "panel", "push", "register", "runs",
           "turn_figure", "turns"]
