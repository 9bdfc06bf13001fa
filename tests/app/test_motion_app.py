"""The motion panel's answer to a push, against the library called directly.

The figures of :func:`bikecore.app.motion.push` are read back: the lean and
steer of both runs are those of :func:`bikecore.simulate` at the same push,
their frames the same runs' values at the frames' times, and the steady turns
those of :func:`bikecore.motion.steady_turn` at each lean of the library's
figure, for the page's bicycle, its reference and the bicycles kept (each in
the colour the handling panel gives it, and computed once). A request from the
page runs the same callback.
"""

from __future__ import annotations

import itertools
import math
import warnings

import numpy as np
import pytest

import bikecore
from bikecore.app import bicycle, compare, figures, handling, motion
from bikecore.motion import steady_turn
from bikecore.motion.turns import TurnError
from bikecore.plots.turns import LEANS

#: The figures' numbers are rounded to 4 decimals (bikecore.app.figures.DRAWN_DECIMALS).
ROUNDED = 0.51e-4


def _state(name):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", bikecore.PhysicalSenseWarning)
        return bicycle.load_shipped(name).state


def _answer(name="benchmark", choice="lowracer", speed=4.0, size=0.6, kept=None):
    shown, said = motion.push(_state(name) if isinstance(name, str) else name, choice, kept,
                              speed, size)
    runs_card, turns_card = shown.children
    return runs_card.children.figure, turns_card.children.figure, said.children


def _simulated(speed, size):
    return [bikecore.simulate("benchmark", speed=speed, initial={"lean_rate": size},
                              duration=5.0, linear=linear, step=0.05) for linear in (False, True)]


def test_the_runs_drawn_are_the_librarys():
    figure, _, said = _answer()
    expected = _simulated(4.0, 0.6)
    lines = [t for t in figure["data"] if t["mode"] == "lines"]
    assert [t["name"] for t in lines] == ["lean, nonlinear", "steer, nonlinear",
                                          "lean, linear", "steer, linear"]
    for k, run in enumerate(expected):
        for j, var in enumerate(("lean", "steer")):
            trace = lines[2 * k + j]
            np.testing.assert_allclose(trace["x"], run.time, atol=ROUNDED)
            np.testing.assert_allclose(trace["y"], run[var], atol=ROUNDED)
    assert said == "nonlinear: ran 5 s; linear: ran 5 s"
    # The two runs part: the linear model is not the nonlinear one.
    assert np.max(np.abs(expected[0]["lean"] - expected[1]["lean"])) > 1e-3


def test_the_frames_move_the_cursors_along_the_runs():
    figure, _, _ = _answer()
    expected = _simulated(4.0, 0.6)
    frames = figure["frames"]
    assert len(frames) == motion.FRAMES + 1
    cursors = [k for k, t in enumerate(figure["data"]) if t["mode"] == "markers"]
    for f in (0, 37, motion.FRAMES):
        assert frames[f]["traces"] == cursors
        got = [(d["x"][0], d["y"][0]) for d in frames[f]["data"]]
        want = [(run.time[f], run[var][f]) for run in expected for var in ("lean", "steer")]
        np.testing.assert_allclose(got, want, atol=ROUNDED)
        assert got[0][0] == pytest.approx(f * motion.DURATION / motion.FRAMES, abs=ROUNDED)


def test_a_fall_ends_the_run_and_is_said():
    figure, _, said = _answer(speed=2.0, size=1.0)
    runs = _simulated(2.0, 1.0)
    assert runs[0].event is not None and runs[1].event is not None
    assert said == "; ".join(motion.ending(n, r) for n, r in zip(("nonlinear", "linear"), runs))
    assert f"stopped at {runs[0].event_time:.2f} s" in said
    # The frames after the end hold the cursor at the run's last point.
    last = figure["frames"][-1]["data"][0]
    assert last["x"][0] == pytest.approx(runs[0].time[-1], abs=ROUNDED)


def _turns(name, speed):
    bike = bikecore.load(name) if isinstance(name, str) else name
    found = []
    for lean in LEANS:
        try:
            found.append(steady_turn(bike, speed, lean=float(lean)))
        except TurnError:
            break
    return found


def test_the_steady_turns_drawn_are_the_librarys():
    _, figure, _ = _answer()
    traces = figure["data"]
    assert [t["name"] for t in traces] == ["benchmark", "benchmark, stable",
                                          "lowracer", "lowracer, stable"]
    for k, name in enumerate(("benchmark", "lowracer")):
        turns = _turns(name, 4.0)
        thin, thick = traces[2 * k], traces[2 * k + 1]
        np.testing.assert_allclose(thin["x"], [t.lateral_acceleration for t in turns],
                                   atol=ROUNDED)
        np.testing.assert_allclose(thin["y"], [t.steer_torque for t in turns], atol=ROUNDED)
        assert [y is not None for y in thick["y"]] == [t.stable for t in turns]
        assert thick["line"]["width"] > thin["line"]["width"]
    # The two bicycles' turns differ: the curves are each bicycle's own.
    assert traces[0]["y"][5] != pytest.approx(traces[2]["y"][5], abs=1e-3)


def _edited(state, **values):
    return {**state, "values": {**state["values"], **values}}


def test_the_kept_bicycles_turns_are_drawn_in_their_colours():
    bench = _state("benchmark")
    kept, _ = compare.keep(_edited(bench, lam=math.radians(20.0)), [], "lowracer")
    kept, _ = compare.keep(_edited(bench, c=0.12), kept, "lowracer")
    page = _edited(bench, w=1.1)
    _, figure, said = _answer(page, kept=kept)
    traces = {t["name"]: t for t in figure["data"]}
    names = [t["name"] for t in figure["data"] if t.get("showlegend") is not False]
    assert names == ["benchmark (changed)", "lowracer", "kept 1: benchmark (changed)",
                     "kept 2: benchmark (changed)"]
    assert "steady turns" not in said
    # Each kept bicycle's thin and thick lines are its own turns, from the library.
    for k, (state, values) in enumerate(zip(kept, ({"lam": math.radians(20.0)}, {"c": 0.12}))):
        name = state["name"]
        turns = _turns({**bikecore.load("benchmark").values, **values}, 4.0)
        assert len(turns) >= 10
        thin, thick = traces[name], traces[f"{name}, stable"]
        np.testing.assert_allclose(thin["x"], [t.lateral_acceleration for t in turns],
                                   atol=ROUNDED)
        np.testing.assert_allclose(thin["y"], [t.steer_torque for t in turns], atol=ROUNDED)
        assert [y is not None for y in thick["y"]] == [t.stable for t in turns]
        # In the colour and line style of the page's other figures: the handling panel's.
        colour, dash_style = figures.colours(2 + k)[0], figures.DASHES[2 + k]
        assert thin["line"]["color"] == thick["line"]["color"] == colour
        assert thin["line"]["dash"] == dash_style
        peaks = handling.peak_figure(handling.bikes(page, "lowracer", kept, 4.0), 4.0)
        drawn = next(t for t in peaks["data"] if t.get("name") == name)
        assert (drawn["line"]["color"], drawn["line"]["dash"]) == (colour, dash_style)
    # The kept bicycles differ from each other and from the page's bicycle.
    ys = [traces[n]["y"][8] for n in names[:1] + names[2:]]
    assert min(abs(a - b) for a, b in itertools.combinations(ys, 2)) > 1e-3


def test_an_edit_recomputes_only_the_page_bicycles_turns():
    bench = _state("benchmark")
    kept, _ = compare.keep(_edited(bench, c=0.12), [], "lowracer")
    _answer(_edited(bench, w=1.05), kept=kept)
    before = motion.turns.cache_info()
    _, figure, _ = _answer(_edited(bench, w=1.07), kept=kept)
    after = motion.turns.cache_info()
    # One new bicycle (the page's, edited); the reference's and the kept one's kept.
    assert (after.misses - before.misses, after.hits - before.hits) == (1, 2)
    turns = _turns({**bikecore.load("benchmark").values, "w": 1.07}, 4.0)
    np.testing.assert_allclose(figure["data"][0]["y"], [t.steer_torque for t in turns],
                               atol=ROUNDED)


def test_a_kept_bicycle_without_turns_is_left_out_and_said_its_colour_kept():
    bench = _state("benchmark")
    kept, _ = compare.keep(_state("browser"), [], "none")
    kept, _ = compare.keep(_edited(bench, c=0.12), kept, "none")
    _, figure, said = _answer(bench, choice="none", kept=kept)
    names = [t["name"] for t in figure["data"]]
    assert names == ["benchmark", "benchmark, stable", "kept 2: benchmark (changed)",
                     "kept 2: benchmark (changed), stable"]
    assert figure["data"][2]["line"]["color"] == figures.colours(2)[0]
    assert "the kept bicycle kept 1: browser has no steady turns: " in said


def test_a_bicycle_rigid_only_through_IByy_is_refused_with_the_simulations_message():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", bikecore.PhysicalSenseWarning)
        browser = bikecore.load("browser")
    with pytest.raises(bikecore.ParameterError) as direct:
        bikecore.simulate(browser, speed=5.0, initial={"lean_rate": 0.5})
    with pytest.raises(bikecore.ParameterError) as shown:
        motion.push(_state("browser"), "none", [], 5.0, 0.5)
    assert str(shown.value) == str(direct.value)
    assert "enters the nonlinear equations" in str(shown.value)


def test_a_reference_without_turns_is_left_out_and_said():
    _, figure, said = _answer(choice="browser")
    assert [t["name"] for t in figure["data"]] == ["benchmark", "benchmark, stable"]
    assert said.startswith("nonlinear: ran 5 s; linear: ran 5 s; the reference browser has "
                           "no steady turns: ")
    assert said.endswith("kg m**2 repairs it") or "enters the nonlinear equations" in said


@pytest.mark.parametrize(("speed", "size", "words"), [
    ("5", 0.5, "push at speed [m/s] '5': give a number from 0.5 to 20"),
    (0.1, 0.5, "push at speed [m/s] 0.1: give a number from 0.5 to 20"),
    (5.0, True, "push of lean rate [rad/s] True: give a number from -3 to 3"),
    (5.0, 7.0, "push of lean rate [rad/s] 7.0: give a number from -3 to 3"),
])
def test_a_box_out_of_range_is_refused(speed, size, words):
    with pytest.raises(bikecore.SpeedError) as err:
        motion.push(_state("benchmark"), "loaded", None, speed, size)
    assert str(err.value) == words


def test_a_push_from_the_page(page):
    r = page.post(page.callback("motion-result.children"), {("push", "n_clicks"): 1})
    assert r.status_code == 200
    shown = r.get_json()["response"]["motion-result"]["children"]
    assert shown[1]["props"]["children"] == "nonlinear: ran 5 s; linear: ran 5 s"


def test_a_push_from_the_page_draws_the_kept_bicycles_turns(page):
    kept, _ = compare.keep(_edited(_state("benchmark"), c=0.12), [], "loaded")
    r = page.post(page.callback("motion-result.children"),
                  {("push", "n_clicks"): 1, ("kept", "data"): kept})
    assert r.status_code == 200
    figures_ = r.get_json()["response"]["motion-result"]["children"][0]["props"]["children"]
    turns = figures_[1]["props"]["children"]["props"]["figure"]["data"]
    assert [t["name"] for t in turns][::2] == ["benchmark", "as loaded",
                                               "kept 1: benchmark (changed)"]
    expected = _turns({**bikecore.load("benchmark").values, "c": 0.12}, 5.0)
    np.testing.assert_allclose(turns[4]["y"], [t.steer_torque for t in expected],
                               atol=ROUNDED)


def test_the_page_shows_the_simulations_refusal(page):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", bikecore.PhysicalSenseWarning)
        browser = bikecore.load("browser")
    with pytest.raises(bikecore.ParameterError) as direct:
        bikecore.simulate(browser, speed=5.0, initial={"lean_rate": 0.5})
    r = page.post(page.callback("motion-result.children"),
                  {("push", "n_clicks"): 1, ("bike", "data"): _state("browser")})
    assert r.status_code == 200
    shown = r.get_json()["response"]["motion-result"]["children"]
    assert shown["props"] == {"children": str(direct.value), "className": "error"}
