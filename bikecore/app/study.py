"""The design study's callbacks: a study's TOML on the page, checked live, solved, shown.

The study is a TOML text on the page, in the format of study files
(``bikecore/docs/design.md``), first filled in with a shipped study
(:func:`bikecore.design.list_studies`). Every change is read by bikecore's
own reader (:func:`bikecore.design.study_from_text`, as
:func:`bikecore.design.load_study` reads a file), so that each error the
page shows is the library's. A study is solved by
:func:`bikecore.design.solve` when asked (what is built from a text is
cached with it). The page shows the solver's status and the optimum, the
report's table of the reference and each configuration at the named designs
and the optimum (:func:`bikecore.reports.design.design_table`, as
``bikecore design`` prints it), the eigenvalues against speed of the
reference and the configurations at the optimum (Figure 5 of the Midracer
paper redrawn) and, for a two-variable study with a weave target, the
design map (:mod:`bikecore.app.design_map`).
"""

from __future__ import annotations

import functools
import re
import time
from dataclasses import dataclass
from typing import Any

from dash import Input, Output, State, ctx, dcc, html, no_update

from bikecore.app import dynamics, figures, session
from bikecore.data import data_text
from bikecore.design import (
    DesignResult,
    Study,
    list_studies,
    named_designs,
    solve,
    study_from_text,
)
from bikecore.errors import BikecoreError, FileFormatError, ParameterError
from bikecore.reports.design import design_table
from bikecore.reports.names import bike_label, design_text, num, objective_unit, result_name

#: How the page's study is named in the reader's messages.
WHERE = "study on the page"
#: The largest study text the page reads, characters (the shipped ones are about 2 k).
MAX_TEXT = 100_000


@dataclass(frozen=True)
class StudyRun:
    """A solved study: the study, its result, the named designs, the wall time (s)."""

    study: Study
    result: DesignResult
    table: str
    seconds: float


def _known(name: Any) -> str:
    names = list_studies()
    if not isinstance(name, str) or name not in names:
        raise ParameterError(f"unknown study {session.shown(name)}: shipped studies are "
                             f"{', '.join(names)}")
    return str(name)


def study_text(name: Any) -> str:
    """The TOML file of the shipped study ``name``."""
    return data_text(f"studies/{_known(name)}.toml")


@functools.lru_cache(maxsize=16)
def _read(text: str, where: str) -> Study:
    return study_from_text(text, where)


def read_text(text: Any, where: str = WHERE) -> Study:
    """The study written in ``text`` (a study file's contents), read by bikecore.

    Raises
    ------
    FileFormatError, ParameterError
        As :func:`bikecore.design.load_study`, the messages starting with ``where``.
    """
    if not isinstance(text, str) or not text.strip():
        raise FileFormatError(f"{where}: empty: write a study, or choose a shipped one")
    if len(text) > MAX_TEXT:
        raise FileFormatError(f"{where}: {len(text)} characters: at most {MAX_TEXT} are "
                              f"read")
    return _read(text, where)


def shipped_study(name: str) -> Study:
    """The shipped study ``name``, read once (as :func:`bikecore.design.load_study`)."""
    return read_text(study_text(name), f"study {_known(name)}")


@functools.lru_cache(maxsize=8)
def _solved(study: Study) -> StudyRun:
    start = time.perf_counter()
    result = solve(study)
    table = design_table(study, result, named_designs(study))
    return StudyRun(study, result, table, time.perf_counter() - start)


def run(name: Any) -> StudyRun:
    """Solve the shipped study ``name`` and tabulate it; the time includes the table."""
    return _solved(shipped_study(_known(name)))


def run_text(text: Any) -> StudyRun:
    """Solve the study written in ``text`` (see :func:`read_text`) and tabulate it."""
    return _solved(read_text(text))


def file_name(study: Study) -> str:
    """``NAME.toml``: the study's name, other than letters, digits, . - and _, as _."""
    stem = re.sub(r"[^\w.-]", "_", study.name)[:60].strip("._")
    return f"{stem or 'study'}.toml"


def optimum_figure(done: StudyRun) -> dict[str, Any]:
    """Eigenvalues of the reference and each configuration at the optimum (Figure 5)."""
    study, result = done.study, done.result
    bikes = []
    if study.reference is not None:
        label = f"{study.bicycles.get('reference', 'reference')} (reference)"
        bikes.append(dynamics.analyse(study.reference, label).drawn())
    for cfg in study.configurations:
        bikes.append(dynamics.analyse(result.parameters[cfg], bike_label(study, cfg)).drawn())
    title = (f"{result_name(result)}: {design_text(study, result.variables)}; "
             f"J = {num(result.objective, '.1e')} {objective_unit(study)}")
    return figures.eigenvalue_figure(bikes, title)


def summary(done: StudyRun) -> html.Div:
    """Status, solver, optimum and time of a solved study."""
    r = done.result
    items: list[Any] = [html.Div([html.B(done.study.title)]),
             html.Div(f"status: {r.status} ({r.solver}); objective J = "
                      f"{num(r.objective, '.3e')} {objective_unit(done.study)}; "
                      f"solved and tabulated in {done.seconds * 1e3:.0f} ms",
                      id="study-status")]
    rows = [html.Tr([html.Th("variable"), html.Th("optimum")])]
    rows += [html.Tr([html.Td(k), html.Td(f"{v:.6f}", id=f"study-{k}")])
             for k, v in r.variables.items()]
    items.append(html.Table(rows, className="numbers"))
    items.append(html.Div([html.Button(f"edit {cfg} at the optimum",
                                       id={"type": "optimum", "name": cfg})
                           for cfg in done.study.configurations], className="buttons"))
    if not r.success:
        items.append(html.Div(r.message, className="warning"))
    return html.Div(items)


def with_current(text: Any, state: Any) -> str:
    """``text`` with the page's bicycle added as a configuration, ``current`` (``current2``...).

    The configuration is a ``parameters`` table of the bicycle's 26 benchmark
    parameters at full precision (``[configurations.NAME]``), so that the
    file runs anywhere; a variable of it is ``"NAME.head_angle"`` and so on.

    Raises
    ------
    ParameterError, ParameterTypeError
        If the session holds no valid bicycle.
    """
    pset = session.parameter_set(state)
    text = str(text or "")
    taken = set(re.findall(r"^\s*\[configurations\.([\w-]+)\]", text, re.M))
    taken |= set(re.findall(r"^\s*([\w-]+)\s*=", _configurations_table(text), re.M))
    name = next(f"current{k or ''}" for k in range(len(taken) + 2)
                if k != 1 and f"current{k or ''}" not in taken)
    values = ", ".join(f"{n} = {float(v)!r}" for n, v in pset.values.items())
    return (text.rstrip("\n") + f"\n\n# The page's bicycle, {pset.name or 'unnamed'}.\n"
            f"[configurations.{name}]\nparameters = {{ {values} }}\n")


def _configurations_table(text: str) -> str:
    """The body of the ``[configurations]`` table of ``text``, up to the next table."""
    found = re.search(r"^\s*\[configurations\]\s*$(.*?)(?=^\s*\[|\Z)", text, re.M | re.S)
    return found.group(1) if found else ""


def text_update(trigger: Any, name: Any, text: Any, state: Any) -> Any:
    """The study text after ``trigger``: a shipped study chosen, or the page's bicycle added."""
    if trigger == "add-current":
        try:
            return with_current(text, state), None
        except BikecoreError as err:
            return no_update, html.Div(str(err), className="error")
    try:
        return study_text(name), None
    except BikecoreError as err:
        return no_update, html.Div(str(err), className="error")


def check(text: Any) -> html.Div:
    """What the page says of the study text as it stands: the reader's error, or what it is."""
    try:
        s = read_text(text)
    except BikecoreError as err:
        return html.Div(str(err), className="error", id="study-error")
    return html.Div(f"a valid study: {s.name}, configurations {', '.join(s.configurations)}; "
                    f"free variables {', '.join(s.keys)}; {len(s.objective)} objective "
                    f"term(s), {len(s.constraints)} constraint(s)", className="note",
                    id="study-valid")


def update(n_clicks: Any, text: Any) -> tuple[Any, ...]:
    """The run callback: summary, table, figure, figure style."""
    if not n_clicks:
        return no_update, no_update, no_update, no_update
    try:
        done = run_text(text)
    except BikecoreError as err:
        return html.Div(str(err), className="error"), "", no_update, {"display": "none"}
    return summary(done), done.table, optimum_figure(done), {"height": "520px"}


def download(n_clicks: Any, text: Any) -> tuple[Any, Any]:
    """The study's TOML, as a download, if bikecore reads it; else the reader's error."""
    if not n_clicks:
        return no_update, no_update
    try:
        s = read_text(text)
    except BikecoreError as err:
        return no_update, html.Div(str(err), className="error")
    return dcc.send_string(str(text), file_name(s)), None


def register(app: Any) -> None:
    """Wire the study's controls of ``app``."""
    app.callback(Output("study-text", "value"), Output("study-add-message", "children"),
                 Input("study", "value"), Input("add-current", "n_clicks"),
                 State("study-text", "value"), State("bike", "data"))(
        lambda name, _, text, state: text_update(ctx.triggered_id, name, text, state))
    app.callback(Output("study-check", "children"), Input("study-text", "value"))(check)
    app.callback(Output("study-summary", "children"), Output("study-table", "children"),
                 Output("study-figure", "figure"), Output("study-figure", "style"),
                 Input("run-study", "n_clicks"), State("study-text", "value"),
                 prevent_initial_call=True)(update)
    app.callback(Output("download-study-file", "data"),
                 Output("study-download-message", "children"),
                 Input("download-study", "n_clicks"),
                 State("study-text", "value"), prevent_initial_call=True)(download)


__all__ = ["MAX_TEXT", "StudyRun", "WHERE", "check", "download", "file_name", "optimum_figure",
           "read_text", "register", "run", "run_text", "shipped_study", "study_text",
           "summary", "text_update", "update", "with_current"]
