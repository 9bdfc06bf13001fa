"""The handling panel's answer, read back against the rider model called directly.

The peak HQM against speed of :func:`bikecore.app.handling.shown` is that of
:func:`bikecore.rider.handling` at each speed, stable closed loops joined and
unstable ones crosses (judged here from the closed loop's poles); the dot on
the HQM against frequency is the curve's maximum (checked on a dense grid of
frequencies around it, sampled here), and the curve drawn rises to it through
points dense about it, each the rider model's HQM; each local maximum of a
design with two is drawn to its height on a dense grid; the gains' table prints
the library's gains. A box out of range is a message naming it.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import bikecore
from bikecore.app import bicycle, handling
from bikecore.errors import SpeedError
from bikecore.rider import handling as rider_handling
from bikecore.rider import hqm_curve
from bikecore.rider.analysis import at_speed


def _state(name):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", bikecore.PhysicalSenseWarning)
        return bicycle.load_shipped(name).state


def _answer(name="lowracer", choice="loaded", speed=5.0):
    figures, table = handling.shown(_state(name), choice, [], speed)
    peaks, frequencies = (card.children.figure for card in figures.children)
    return peaks, frequencies, table


def _values(name):
    return dict(_state(name)["values"])


def test_peaks_are_the_rider_models_stable_ones_joined_unstable_ones_crosses():
    peaks, _, _ = _answer("lowracer")
    results = rider_handling(_values("lowracer"), list(handling.SPEEDS))
    unstable = [r.poles is not None and bool(np.max(r.poles.real) >= 0) for r in results]
    assert any(unstable) and not all(unstable)  # the Lowracer has both in this range
    # The page's bicycle (the only one here) is drawn last, after the legend's entry.
    assert peaks["data"][0]["name"] == "closed loop unstable (not joined)"
    line, crosses = peaks["data"][1], peaks["data"][2]
    assert line["x"] == pytest.approx(list(handling.SPEEDS), abs=1e-12)
    for r, bad, y in zip(results, unstable, line["y"], strict=True):
        if bad or r.hqm_peak is None:
            assert y is None  # not joined
        else:
            assert y == pytest.approx(r.hqm_peak, rel=1e-9)
    expected = [(r.speed, r.hqm_peak) for r, bad in zip(results, unstable) if bad]
    assert crosses["marker"]["symbol"] == "x"
    assert crosses["x"] == pytest.approx([v for v, _ in expected], abs=1e-12)
    assert crosses["y"] == pytest.approx([y for _, y in expected], rel=1e-9)
    # The level bands are bounded at 5 and 8.
    bands = [s for s in peaks["layout"]["shapes"] if s["type"] == "rect"]
    assert [b["y1"] for b in bands[:2]] == [5.0, 8.0]


def test_the_marked_peak_is_the_curves_maximum_and_the_gains_the_models():
    speed = 4.0
    _, frequencies, table = _answer("benchmark", "none", speed)
    curve, dot = frequencies["data"]
    top, value = dot["x"][0], dot["y"][0]
    dense = np.linspace(0.9 * top, 1.1 * top, 4001)
    sampled = hqm_curve(_values("benchmark"), speed, dense)
    assert value == pytest.approx(float(np.max(sampled)), rel=1e-7)
    assert value >= float(np.max(sampled)) * (1 - 1e-12)
    assert max(y for y in curve["y"] if y is not None) <= value * (1 + 1e-4)
    # The table's column of the page's bicycle prints the library's gains.
    now = at_speed(_values("benchmark"), speed)
    cells = {td.id: td.children for tr in table.children.children for td in tr.children
             if getattr(td, "id", None)}
    for key, _, _ in handling.GAIN_ROWS:
        assert float(cells[f"handling-{key}"]) == pytest.approx(getattr(now.gains, key),
                                                                rel=1e-3)
    assert float(cells["handling-peak"]) == pytest.approx(now.hqm_peak, rel=1e-3)


def test_a_speed_out_of_range_is_a_message_naming_it():
    with pytest.raises(SpeedError, match=r"handling at speed \[m/s\] 30: give a number "
                                         r"from 0\.5 to 20"):
        handling.shown(_state("benchmark"), "none", [], 30)


#: The figures' numbers are rounded to 4 decimals (bikecore.app.figures.DRAWN_DECIMALS).
ROUNDED = 0.51e-4


def _jump(omega, hqm, top, within=1.05):
    """The largest change of log HQM between neighbours within a factor ``within`` of ``top``."""
    near = (omega > top / within) & (omega < top * within)
    return float(np.max(np.abs(np.diff(np.log(hqm[near])))))


# The sharpest peaks of the shipped bicycles' (about 1.5 per cent wide at half height).
@pytest.mark.parametrize(("name", "speed"), [("fisher", 5.0), ("crescendo", 5.0)])
def test_the_drawn_hqm_curve_rises_smoothly_to_the_exact_peak(name, speed):
    _, frequencies, _ = _answer(name, "none", speed)
    curve, dot = frequencies["data"]
    x, y = np.array(curve["x"], dtype=float), np.array(curve["y"], dtype=float)
    now = at_speed(_values(name), speed)
    top = now.hqm_peak_frequency
    # The curve's largest value is the exact peak (the dot), where the dot is.
    assert dot["x"][0] == pytest.approx(top, rel=1e-12)
    assert float(np.max(y)) == pytest.approx(now.hqm_peak, abs=ROUNDED)
    assert x[np.argmax(y)] == pytest.approx(top, abs=ROUNDED)
    # Dense about the peak: points within 1 per cent of it, the nearest within 0.02 per cent.
    assert np.count_nonzero(np.abs(np.log(x / top)) < 0.01) >= 40
    assert np.min(np.abs(np.log(x[x != np.round(top, 4)] / top))) < 2e-4
    # A sharp peak: on the grid with the peak added, the HQM changes by a factor of
    # more than exp(0.4), 1.49, between neighbours near the peak; as drawn, by at most
    # exp(0.25), 1.28.
    grid = np.sort(np.append(handling.FREQUENCIES, top))
    assert _jump(grid, hqm_curve(_values(name), speed, grid), top) > 0.4
    assert _jump(x, y, top) < 0.25
    # Every point drawn is the rider model's HQM at its frequency (each rounded: the
    # HQM at the rounded frequency, give or take the rounding, lies between the HQM
    # either side of it).
    low, high = (hqm_curve(_values(name), speed, x + d) for d in (-ROUNDED, ROUNDED))
    apart = np.abs(x - top) > ROUNDED
    assert np.all(y[apart] >= np.minimum(low, high)[apart] - ROUNDED)
    assert np.all(y[apart] <= np.maximum(low, high)[apart] + ROUNDED)


#: A small-wheel design at 10 m/s whose HQM has two nearly equal local maxima, near
#: 4.6 and 28 rad/s (the least peak the optimal-handling search finds there).
TWO_MAXIMA = {"c": 0.6283, "w": 0.3580, "lam": -0.6020, "rF": 0.0183}


def test_each_local_maximum_is_drawn_to_its_height():
    values = dict(_values("benchmark"), **TWO_MAXIMA)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", bikecore.PhysicalSenseWarning)
        b = handling.bike(values, "two maxima", 10.0)
        assert b.curve is not None
        omega, hqm = b.curve
        dense = np.geomspace(0.1, 100.0, 400001)
        ref = hqm_curve(values, 10.0, dense)
    assert np.all(np.diff(omega) > 0)
    inner = np.flatnonzero((ref[1:-1] > ref[:-2]) & (ref[1:-1] > ref[2:])) + 1
    assert len(inner) == 2 and dense[inner[1]] > 3 * dense[inner[0]]
    for i in inner:
        near = np.abs(np.log(omega / dense[i])) < 0.01
        assert np.count_nonzero(near) >= 40
        # The drawn top is the maximum's: at least the dense grid's, and within its spacing.
        assert float(np.max(hqm[near])) >= ref[i] * (1 - 1e-12)
        assert float(np.max(hqm[near])) == pytest.approx(ref[i], rel=1e-6)
    assert len(omega) < len(handling.FREQUENCIES) + 200
