"""The app's server time per parameter change, beside the plain library calls.

A change of one parameter in the browser makes two requests: the bicycle's
callback (check the new value, return the session state and every control)
and the dynamics' callback (eigenvalues over the figure's speeds, critical
speeds and sensitivities of the bicycle, the reference's from the cache, the
two figures and the tables). Both are sent here to the app's own server
in-process (Flask's test client, the JSON Dash's page sends), so the times
include Dash's dispatch and the JSON both ways but no network or browser. The
head angle is moved over ``--changes`` values (each new, so no cache helps the
bicycle itself), and the median and largest times are printed per request and
for the pair. For comparison, the same changes through the library alone:
:class:`bikecore.parameters.ParameterSet`, :func:`bikecore.eig.modes` over the
same speeds, :func:`bikecore.speeds.critical_speeds` and
:func:`bikecore.sensitivity.speed_sensitivities`.

The Midracer study run from the page (:func:`bikecore.app.study.run`: read,
solved, tabulated) is timed too, the first run (which builds the study's
functions) and the median of the next five.

Run: ``python -m benchmarks.app [--changes 50]`` (``make bench-app``).
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from typing import Any

import numpy as np

from bikecore.app import create_app, dynamics, layout, study
from bikecore.app.bicycle import control_values, load_shipped
from bikecore.app.controls import PAPER_TERMS
from bikecore.app.dynamics import SPEEDS, TOP_SPEED
from bikecore.eig import modes
from bikecore.model import linearize
from bikecore.parameters import ParameterSet
from bikecore.parameters.facts import PARAMETERS
from bikecore.sensitivity import speed_sensitivities
from bikecore.speeds import critical_speeds

_KINDS = (("slider", PARAMETERS, "benchmark"), ("number", PARAMETERS, "benchmark"),
          ("paper-slider", tuple(PAPER_TERMS), "paper"),
          ("paper-number", tuple(PAPER_TERMS), "paper"))


def _wild(kind: str, names: tuple[str, ...], prop: str, values: Any = None) -> list[Any]:
    out = []
    for n in names:
        item: dict[str, Any] = {"id": {"name": n, "type": kind}, "property": prop}
        if values is not None:
            item["value"] = values[n]
        out.append(item)
    return out


def _bicycle_request(key: str, state: dict[str, Any], term: str, value: float
                     ) -> dict[str, Any]:
    """The JSON of the bicycle's callback after the paper slider ``term`` moved."""
    controls = control_values(state)
    outputs: list[Any] = [{"id": "bike", "property": "data"},
                          {"id": "message", "property": "children"}]
    inputs: list[Any] = [{"id": "shipped", "property": "value", "value": layout.START},
                         {"id": "upload", "property": "contents", "value": None}]
    for kind, names, group in _KINDS:
        props = ("value", "min", "max", "step") if "slider" in kind else ("value",)
        outputs += [_wild(kind, names, p) for p in props]
        field = "slider" if "slider" in kind else "value"
        shown = {n: controls[group][n][field] for n in names}
        if kind == "paper-slider":
            shown[term] = value
        inputs.append(_wild(kind, names, "value", shown))
    outputs += [{"id": "upload", "property": "contents"},
                {"id": "shipped", "property": "value"}]
    inputs.append([])  # no study has run: no optimum to edit
    changed = json.dumps({"name": term, "type": "paper-slider"}, separators=(",", ":"),
                         sort_keys=True)
    return {"output": key, "outputs": outputs, "inputs": inputs,
            "changedPropIds": [f"{changed}.value"],
            "state": [{"id": "upload", "property": "filename", "value": None},
                      {"id": "study-text", "property": "value",
                       "value": study.study_text("midracer")},
                      {"id": "bike", "property": "data", "value": state}]}


def _dynamics_request(key: str, state: dict[str, Any]) -> dict[str, Any]:
    outputs = [{"id": i, "property": p} for i, p in (
        ("eigenvalues", "figure"), ("side-view", "figure"), ("speeds", "children"),
        ("sensitivities", "children"), ("differences", "children"))]
    return {"output": key, "outputs": outputs,
            "inputs": [{"id": "bike", "property": "data", "value": state},
                       {"id": "reference", "property": "value", "value": dynamics.AS_LOADED},
                       {"id": "top-speed", "property": "value", "value": TOP_SPEED}],
            "changedPropIds": ["bike.data"], "state": []}


def _post(client: Any, body: dict[str, Any]) -> tuple[float, dict[str, Any]]:
    start = time.perf_counter()
    reply = client.post("/_dash-update-component", json=body)
    elapsed = time.perf_counter() - start
    if reply.status_code != 200:
        raise SystemExit(f"the server answered {reply.status_code}: {reply.data[:500]!r}")
    return elapsed, reply.get_json()


def serve_changes(head_angles: np.ndarray) -> tuple[list[float], list[float]]:
    """Seconds of the bicycle's and the dynamics' requests for each head angle."""
    app = create_app()
    keys = list(app.callback_map)
    client = app.server.test_client()
    state = load_shipped(layout.START).state
    assert state is not None
    _post(client, _dynamics_request(keys[1], state))  # compile, warm the caches
    bike_t, dyn_t = [], []
    for h in head_angles:
        t1, reply = _post(client, _bicycle_request(keys[0], state, "head_angle", float(h)))
        state = reply["response"]["bike"]["data"]
        t2, _ = _post(client, _dynamics_request(keys[1], state))
        bike_t.append(t1)
        dyn_t.append(t2)
    return bike_t, dyn_t


def library_changes(head_angles: np.ndarray) -> list[float]:
    """Seconds of the library's calls for each head angle."""
    pset = load_shipped(layout.START).state
    assert pset is not None
    values = dict(pset["values"])
    out = []
    for h in head_angles:
        start = time.perf_counter()
        p = ParameterSet({**values, "lam": float(np.radians(90.0 - h))})
        lin = linearize(p.values)
        crit = critical_speeds(lin)
        modes(lin, SPEEDS)
        speed_sensitivities(lin)
        out.append(time.perf_counter() - start)
        assert crit.weave is not None
    return out


def _line(what: str, times: list[float]) -> str:
    return (f"  {what:<52}{1e3 * statistics.median(times):9.1f} ms"
            f"{1e3 * max(times):9.1f} ms")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--changes", type=int, default=50,
                        help="head angles to move through (default 50)")
    args = parser.parse_args(argv)
    angles = np.linspace(68.0, 76.0, args.changes)
    library_changes(angles[:2])  # compile the C, warm the caches
    bike_t, dyn_t = serve_changes(angles)
    lib_t = library_changes(angles)
    print(f"One change of the head angle, {args.changes} changes from 68 to 76 deg, "
          f"the benchmark bicycle, reference as loaded; {SPEEDS.size} speeds")
    print(f"  {'':<52}{'median':>12}{'largest':>12}")
    print(_line("server: the bicycle's request", bike_t))
    print(_line("server: the dynamics' request", dyn_t))
    print(_line("server: both, per change", [a + b for a, b in zip(bike_t, dyn_t)]))
    print(_line("library: check, modes, critical speeds, sensitivities", lib_t))
    first = time.perf_counter()
    study.run("midracer")
    first = time.perf_counter() - first
    again = [study.run("midracer").seconds for _ in range(5)]
    print(f"The Midracer study from the page: first run {1e3 * first:.0f} ms (builds its "
          f"functions), then {1e3 * statistics.median(again):.0f} ms")


if __name__ == "__main__":
    main()
