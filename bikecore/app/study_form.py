"""The study's form: one line per kind of entry, each adding its TOML to the study's text.

A line of the form writes one entry of a study file (``docs/design.md``)
at the end of the page's study text: a configuration (a name and a shipped
bicycle), a free variable (``"CONFIGURATION.NAME"``, a benchmark parameter
or ``head_angle``/``trail``, with start and bounds), a coupling (which
variable follows which, with an offset), an objective term (a kind of
:data:`bikecore.design.TERM_KINDS` and its fields) or a constraint (a
quantity of :data:`bikecore.design.QUANTITIES` of a configuration, with
bounds). The form checks only what it needs to write TOML (numbers are
numbers, extra fields are TOML); the study text is then read by bikecore's
reader as any edit is (:func:`bikecore.app.study.check`), so every error
about the study is the reader's.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from dash import Input, Output, State, ctx, dcc, html, no_update

from bikecore.design import QUANTITIES, TERM_KINDS
from bikecore.errors import BikecoreError, FileFormatError
from bikecore.parameters.formats.toml import toml_string

#: The kinds of entry the form adds, by the id of their button.
KINDS = {"add-configuration": "configuration", "add-variable": "variable",
         "add-coupling": "coupling", "add-objective": "objective",
         "add-constraint": "constraint"}
#: Each kind's number boxes, in order.
NUMBERS = {"configuration": (), "variable": ("start", "lower", "upper"),
           "coupling": ("offset",), "objective": ("weight",),
           "constraint": ("lower", "upper")}


@dataclass(frozen=True)
class Entry:
    """What one line of the form says.

    ``name``: the configuration's name or the variable's key; ``choice``: the
    configuration's bicycle, the coupling's ``from``, the term's kind or the
    constraint's quantity; ``other``: the constraint's configuration;
    ``numbers``: the kind's :data:`NUMBERS` (None where left empty);
    ``fields``: more fields as TOML, ``key = value, ...``.
    """

    kind: str
    name: str = ""
    choice: str = ""
    other: str = ""
    numbers: Sequence[Any] = field(default_factory=tuple)
    fields: str = ""


def _value(x: Any) -> str:
    if isinstance(x, bool):
        return "true" if x else "false"
    if isinstance(x, str):
        return toml_string(x)
    if isinstance(x, int | float):
        return repr(x) if not isinstance(x, float) or math.isfinite(x) else (
            "inf" if x > 0 else "-inf" if x < 0 else "nan")
    if isinstance(x, list):
        return "[" + ", ".join(_value(v) for v in x) + "]"
    if isinstance(x, Mapping):
        return "{ " + ", ".join(f"{toml_string(k)} = {_value(v)}" for k, v in x.items()) + " }"
    raise FileFormatError(f"form: cannot write {x!r} as TOML")


def _fields(text: str) -> dict[str, Any]:
    """The extra fields ``key = value, ...``, read as a TOML inline table."""
    if not text.strip():
        return {}
    try:
        return dict(tomllib.loads(f"fields = {{ {text} }}")["fields"])
    except tomllib.TOMLDecodeError as err:
        raise FileFormatError(f"form: more fields {text!r} are not TOML key = value pairs, "
                              f"separated by commas: {err}") from None


def _numbers(entry: Entry) -> dict[str, float]:
    names = NUMBERS[entry.kind]
    given = list(entry.numbers) + [None] * (len(names) - len(entry.numbers))
    out = {}
    for n, x in zip(names, given):
        if x is None or x == "":
            continue
        if isinstance(x, bool) or not isinstance(x, int | float):
            raise FileFormatError(f"form: {entry.kind} {n} = {x!r}: give a number")
        out[n] = float(x)
    return out


def _needs(entry: Entry, what: str, value: str) -> str:
    if not str(value or "").strip():
        raise FileFormatError(f"form: the {entry.kind} needs {what}")
    return str(value).strip()


def _lines(entry: Entry) -> list[str]:
    """The TOML of one entry, a table header and its keys."""
    nums, extra = _numbers(entry), _fields(entry.fields)
    if entry.kind == "configuration":
        name = _needs(entry, "a name", entry.name)
        bike = _needs(entry, "a bicycle", entry.choice)
        return [f"[configurations.{toml_string(name)}]", f"bicycle = {toml_string(bike)}"]
    if entry.kind == "variable":
        key = _needs(entry, "a variable, CONFIGURATION.NAME", entry.name)
        return [f"[variables.{toml_string(key)}]"] + [f"{k} = {v!r}" for k, v in nums.items()]
    if entry.kind == "coupling":
        key = _needs(entry, "a variable, CONFIGURATION.NAME", entry.name)
        src = _needs(entry, "the free variable it follows", entry.choice)
        return [f"[couplings.{toml_string(key)}]", f"from = {toml_string(src)}"] + [
            f"{k} = {v!r}" for k, v in nums.items()]
    if entry.kind == "objective":
        kind = _needs(entry, "a term", entry.choice)
        return ["[[objective]]", f"term = {toml_string(kind)}"] + [
            f"{k} = {v!r}" for k, v in nums.items()] + [
            f"{k} = {_value(v)}" for k, v in extra.items()]
    quantity = _needs(entry, "a quantity", entry.choice)
    cfg = _needs(entry, "a configuration", entry.other)
    return ["[[constraints]]", f"quantity = {toml_string(quantity)}",
            f"configuration = {toml_string(cfg)}"] + [f"{k} = {v!r}" for k, v in nums.items()] + [
            f"{k} = {_value(v)}" for k, v in extra.items() if k not in nums]


def added(text: Any, entry: Entry) -> str:
    """``text`` with ``entry``'s TOML at its end.

    Raises
    ------
    FileFormatError
        If the form cannot write the entry (a name left empty, a field that is
        not TOML); what the study makes of it is the reader's to say.
    """
    if entry.kind not in NUMBERS:
        raise FileFormatError(f"form: unknown entry {entry.kind!r}: choose one of "
                              f"{', '.join(NUMBERS)}")
    return str(text or "").rstrip("\n") + "\n\n" + "\n".join(_lines(entry)) + "\n"


def term_fields(kind: Any) -> str:
    """The fields the objective term ``kind`` takes, for the form's hint."""
    cls = TERM_KINDS.get(str(kind))
    if cls is None:
        return f"terms: {', '.join(TERM_KINDS)}"
    return f"{kind} takes " + ", ".join(k for k in cls.keys if k != "term")


#: The form's fields by kind: (name, choice, other, numbers..., fields) ids, "" where none.
FIELDS: Mapping[str, tuple[str, ...]] = {
    "configuration": ("form-cfg-name", "form-cfg-bicycle", ""),
    "variable": ("form-var-key", "", "", "form-var-start", "form-var-lower",
                 "form-var-upper"),
    "coupling": ("form-cpl-key", "form-cpl-from", "", "form-cpl-offset"),
    "objective": ("", "form-term", "", "form-term-weight", "form-term-fields"),
    "constraint": ("", "form-con-quantity", "form-con-cfg", "form-con-lower",
                   "form-con-upper", "form-con-fields"),
}
#: Every field's id, in the order the callback reads them.
FIELD_IDS = tuple(dict.fromkeys(i for ids in FIELDS.values() for i in ids if i))


def entry_of(button: Any, values: Mapping[str, Any]) -> Entry:
    """The entry the button ``button`` adds, from the form's ``values`` by id."""
    kind = KINDS.get(str(button), str(button))
    ids = FIELDS.get(kind, ("", "", ""))
    got = [values.get(i) if i else None for i in ids]
    n = len(NUMBERS.get(kind, ()))
    fields = got[3 + n] if len(got) > 3 + n else ""
    return Entry(kind, str(got[0] or ""), str(got[1] or ""), str(got[2] or ""),
                 tuple(got[3:3 + n]), str(fields or ""))


def add(button: Any, text: Any, values: Mapping[str, Any]) -> tuple[Any, Any]:
    """The form's callback: the study text with the entry added, and a message."""
    try:
        return added(text, entry_of(button, values)), None
    except BikecoreError as err:
        return no_update, html.Div(str(err), className="error")


def _box(i: str, text: str, width: str = "90px", kind: str = "number") -> Any:
    style = {"width": width, "fontSize": "13px", "marginRight": "4px"}
    if kind == "number":
        return dcc.Input(id=i, type="number", placeholder=text, step="any", style=style)
    return dcc.Input(id=i, type="text", placeholder=text, style=style)


def _pick(i: str, options: Sequence[str], text: str, width: str = "190px") -> Any:
    return dcc.Dropdown(id=i, options=list(options), placeholder=text, clearable=True,
                        style={"width": width, "display": "inline-block", "fontSize": "13px",
                               "verticalAlign": "middle", "marginRight": "4px"})


def _line(title: str, button: str, *controls: Any) -> html.Div:
    return html.Div([html.Span(title, style={"width": "110px", "display": "inline-block",
                                             "fontSize": "13px"}), *controls,
                     html.Button("add", id=button)],
                    style={"margin": "3px 0", "display": "flex", "alignItems": "center"})


def form(bicycles: Sequence[str]) -> html.Details:
    """The form: one line per kind of entry, each with its own add button."""
    return html.Details([
        html.Summary("add to the study: a form"),
        html.Div("Each line adds its entry at the end of the study's file above; the "
                 "study is then read as any edit is.", className="note"),
        _line("configuration", "add-configuration",
              _box("form-cfg-name", "name", "120px", "text"),
              _pick("form-cfg-bicycle", bicycles, "shipped bicycle")),
        _line("free variable", "add-variable",
              _box("form-var-key", "config.head_angle", "170px", "text"),
              _box("form-var-start", "start"), _box("form-var-lower", "lower"),
              _box("form-var-upper", "upper")),
        _line("coupling", "add-coupling",
              _box("form-cpl-key", "config.trail follows", "170px", "text"),
              _box("form-cpl-from", "free variable", "170px", "text"),
              _box("form-cpl-offset", "+ offset")),
        _line("objective term", "add-objective",
              _pick("form-term", tuple(TERM_KINDS), "term"),
              _box("form-term-weight", "weight"),
              _box("form-term-fields", 'configurations = ["short"]', "300px", "text")),
        html.Div(id="form-term-hint", className="note", style={"marginLeft": "110px"}),
        _line("constraint", "add-constraint",
              _pick("form-con-quantity", tuple(QUANTITIES), "quantity"),
              _box("form-con-cfg", "configuration", "120px", "text"),
              _box("form-con-lower", "lower"), _box("form-con-upper", "upper"),
              _box("form-con-fields", "speed = 5.0, mode = ...", "170px", "text")),
        html.Div(id="study-form-message"),
    ], open=True)


def register(app: Any) -> None:
    """Wire the form's lines of ``app`` to the study text."""
    @app.callback(Output("study-text", "value", allow_duplicate=True),
                  Output("study-form-message", "children"),
                  *(Input(b, "n_clicks") for b in KINDS), State("study-text", "value"),
                  *(State(i, "value") for i in FIELD_IDS), prevent_initial_call=True)
    def clicked(*args: Any) -> tuple[Any, Any]:
        text, values = args[len(KINDS)], dict(zip(FIELD_IDS, args[len(KINDS) + 1:]))
        return add(ctx.triggered_id, text, values)

    app.callback(Output("form-term-hint", "children"), Input("form-term", "value"))(
        term_fields)

