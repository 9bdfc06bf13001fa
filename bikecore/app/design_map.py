"""The design map of a solved study: drawn by the library, shown and taken home as PNG and SVG.

A study with two free variables and a weave target has a design map, as
``bikecore design STUDY --plot DIR`` writes it (``<study>-design-map.png``,
:func:`bikecore.reports.figures.design_figure_paths`): the objective over
the variables' bounds (:func:`bikecore.design.objective_map` at
:data:`bikecore.reports.figures.MAP_GRID` points per variable), each
configuration's curve of designs meeting its weave target
(:func:`bikecore.design.weave_curves`), the optimum and the named designs,
drawn by :func:`bikecore.plots.design.design_figure` and tidied by
:func:`bikecore.plots.design.tidy_design_map`. The map evaluates a grid of
objectives (81 by 81 for the Midracer), so it is drawn only when asked; a
drawn map is cached with its study.
"""

from __future__ import annotations

import base64
import functools
import io
from typing import Any

from dash import Input, Output, State, ctx, dcc, html, no_update

from bikecore.app import study as study_app
from bikecore.app.study import StudyRun
from bikecore.design import ObjectiveMap, Study, objective_map
from bikecore.errors import BikecoreError
from bikecore.plots.design import design_figure, tidy_design_map
from bikecore.reports.figures import MAP_GRID, design_figure_paths

#: Button id -> the file format it sends.
FORMATS = {"download-map-png": "png", "download-map-svg": "svg"}


def has_map(done: StudyRun) -> bool:
    """Whether the study has a design map (as ``bikecore design --plot`` decides)."""
    return "map" in design_figure_paths(done.study, ".")


@functools.lru_cache(maxsize=4)
def _objective(study: Study) -> ObjectiveMap:
    return objective_map(study, n=MAP_GRID)


def figure(done: StudyRun) -> Any:
    """The design map of a solved study, a new matplotlib figure (the objective cached)."""
    study, result = done.study, done.result
    fig = design_figure(study, objective=_objective(study), result=result)
    tidy_design_map(fig, study, result)
    return fig


def map_image(done: StudyRun, fmt: str) -> bytes:
    """The design map of a solved study as PNG or SVG bytes (150 dpi, as the report's)."""
    buf = io.BytesIO()
    figure(done).savefig(buf, format=fmt, dpi=150)
    return buf.getvalue()


def file_name(done: StudyRun, fmt: str) -> str:
    """``<study>-design-map.<fmt>``, the name ``bikecore design --plot`` gives it."""
    return design_figure_paths(done.study, ".")["map"].with_suffix(f".{fmt}").name


def show(n_clicks: Any, text: Any) -> Any:
    """The map callback: the map as an image, or why there is none."""
    if not n_clicks:
        return no_update
    try:
        done = study_app.solved(text)
        if not has_map(done):
            return html.Div(f"study {done.study.name} has no design map: it needs two free "
                            f"variables and a weave target", className="note")
        png = base64.b64encode(map_image(done, "png")).decode("ascii")
    except BikecoreError as err:
        return html.Div(str(err), className="error")
    return html.Img(src=f"data:image/png;base64,{png}", id="design-map-image",
                    alt=f"design map of {done.study.name}",
                    style={"maxWidth": "min(100%, 900px)"})


def send(button: Any, text: Any) -> tuple[Any, Any]:
    """What a map download button sends, and a message."""
    fmt = FORMATS.get(str(button))
    if fmt is None:
        return no_update, no_update
    try:
        done = study_app.solved(text)
        if not has_map(done):
            return no_update, html.Div(f"study {done.study.name} has no design map",
                                       className="error")
        return dcc.send_bytes(map_image(done, fmt), file_name(done, fmt)), None
    except BikecoreError as err:
        return no_update, html.Div(str(err), className="error")


def register(app: Any) -> None:
    """Wire the design map's button and downloads of ``app``."""
    app.callback(Output("design-map", "children"), Input("draw-map", "n_clicks"),
                 State("study-text", "value"), prevent_initial_call=True)(show)

    @app.callback(Output("download-map", "data"), Output("map-message", "children"),
                  *(Input(b, "n_clicks") for b in FORMATS), State("study-text", "value"),
                  prevent_initial_call=True)
    def clicked(*args: Any) -> tuple[Any, Any]:
        return send(ctx.triggered_id, args[-1])

