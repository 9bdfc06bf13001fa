"""The peak HQM minimised as an epigraph over its local maxima in frequency.

At 10 m/s the designs of least peak near a small-wheel design have two equal
maxima of the HQM over frequency (near 4.6 and 28 rad/s): a kink of the peak.
The polish must end at the kink (the two maxima equal), and no
derivative-free search (Nelder-Mead from a small simplex around it, an
independent method that needs no gradient) may find a lower peak nearby. The
local maxima's values are checked against a dense frequency grid of the HQM
curve and their gradients against central differences.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy import optimize

from bikecore.model import one_bicycle
from bikecore.parameters.facts import PARAMETERS
from bikecore.rider.analysis import hqm_curve, hqm_maxima
from bikecore.rider.derivatives import derivatives
from bikecore.rider.global_optimal import search_box
from bikecore.rider.optimal import STABILITY_MARGIN, VARIABLES, penalized_peak
from bikecore.rider.peak_epigraph import Rounds, polish

#: Two starts near the small-wheel designs at 10 m/s (c, w, lam, rF), m and rad.
STARTS = ((0.6, 0.4, -0.55, 0.02), (0.3, 0.45, -0.4, 0.015))


@pytest.fixture(scope="module")
def polished(benchmark: dict[str, float]) -> list[tuple[np.ndarray, float, int]]:
    vec = one_bicycle(benchmark).vector
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # small wheels bend rigid-body rules
        return [polish(vec, 10.0, np.array(x0), search_box(benchmark), Rounds())
                for x0 in STARTS]


def _design(benchmark: dict[str, float], x: np.ndarray) -> dict[str, float]:
    return dict(benchmark, **dict(zip(VARIABLES, x.tolist(), strict=True)))


def _grid_maxima(p: dict[str, float], speed: float) -> list[tuple[float, float]]:
    w = np.geomspace(0.05, 100.0, 40001)
    h = hqm_curve(p, speed, w)
    i = np.flatnonzero((h[1:-1] > h[:-2]) & (h[1:-1] > h[2:])) + 1
    return [(float(w[j]), float(h[j])) for j in i]


def test_the_polish_ends_at_a_kink_with_two_equal_maxima(benchmark, polished) -> None:
    for x, peak, spent in polished:
        assert x is not None and 0 < spent <= 6 * 61
        p = _design(benchmark, x)
        assert penalized_peak(one_bicycle(benchmark).vector, x, 10.0) == pytest.approx(
            peak, rel=1e-12)
        tops = sorted(_grid_maxima(p, 10.0), key=lambda m: -m[1])[:2]
        (w1, _), (w2, _) = tops
        assert max(w1, w2) > 3 * min(w1, w2)  # two distinct maxima
        assert tops[1][1] == pytest.approx(tops[0][1], rel=1e-6)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            d = derivatives(p, 10.0)
        assert d is not None and d.values["least_stable_real"] <= -STABILITY_MARGIN


def test_both_starts_reach_the_same_design(polished) -> None:
    (xa, pa, _), (xb, pb, _) = polished
    assert pb == pytest.approx(pa, rel=1e-9)
    assert np.max(np.abs(xa - xb)) < 1e-5


def test_no_derivative_free_search_lowers_the_peak_nearby(benchmark, polished) -> None:
    vec = one_bicycle(benchmark).vector
    x, peak, _ = polished[0]
    simplex = x + np.vstack([np.zeros(4), 1e-3 * np.eye(4)])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        nm = optimize.minimize(lambda y: penalized_peak(vec, y, 10.0), x, method="Nelder-Mead",
                               options={"initial_simplex": simplex, "xatol": 1e-9,
                                        "fatol": 1e-13, "maxfev": 1500})
    assert nm.fun >= peak * (1 - 1e-9)


def test_local_maxima_and_their_gradients(benchmark, polished) -> None:
    """Each maximum's value on a dense grid; its gradient by central differences."""
    x = polished[0][0] + np.array([0.01, 0.0, 0.01, 0.0])  # the two maxima apart
    p = _design(benchmark, x)
    grid = _grid_maxima(p, 10.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        d = derivatives(p, 10.0, [w for w, _ in grid])
        assert d is not None and len(d.local_peaks) == len(grid) >= 2
        for (w, h), lp in zip(grid, d.local_peaks, strict=True):
            assert lp is not None
            assert lp.frequency == pytest.approx(w, rel=1e-3)
            assert lp.value == pytest.approx(h, rel=1e-6)  # the grid's top is a little lower
            assert lp.value >= h
            for name in ("c", "w", "lam", "rF", "mB"):
                k, e = PARAMETERS.index(name), 1e-6
                sides = []
                for sign in (1, -1):
                    q = dict(p, **{name: p[name] + sign * e})
                    dd = derivatives(q, 10.0, [lp.frequency])
                    assert dd is not None and dd.local_peaks[0] is not None
                    sides.append(dd.local_peaks[0].value)
                fd = (sides[0] - sides[1]) / (2 * e)
                assert lp.gradient[k] == pytest.approx(fd, rel=1e-5, abs=1e-8)


def test_a_start_far_from_any_maximum_finds_none(benchmark) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        d = derivatives(benchmark, 5.0, [1e-3])
    assert d is not None and d.local_peaks == (None,)


#: A design near the 2 m/s optimum whose peak HQM is at zero frequency (c, w, lam, rF).
ZERO_FREQUENCY_PEAK = {"c": 0.05867, "w": 0.60164, "lam": -0.156, "rF": 0.00623}


def test_a_peak_at_zero_frequency_has_its_gradient(benchmark) -> None:
    """The HQM is even in frequency: its largest value at 0 rad/s stays there."""
    p = dict(benchmark, **ZERO_FREQUENCY_PEAK)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        d = derivatives(p, 2.0, [0.0])
        assert d is not None and d.values["hqm_peak_frequency"] == 0.0
        assert d.values["hqm_peak"] == pytest.approx(hqm_curve(p, 2.0, [1e-9])[0], rel=1e-9)
        assert d.values["hqm_peak"] > hqm_curve(p, 2.0, np.geomspace(1e-3, 100, 2001)).max()
        assert d.local_peaks[0] is not None and d.local_peaks[0].value == d.values["hqm_peak"]
        for name in ("c", "w", "lam", "rF"):
            e = 1e-7
            sides = [hqm_curve(dict(p, **{name: p[name] + s * e}), 2.0, [1e-9])[0]
                     for s in (1, -1)]
            fd = (sides[0] - sides[1]) / (2 * e)
            assert d.gradients["hqm_peak"][name] == pytest.approx(fd, rel=1e-5, abs=1e-9)
            assert d.gradients["hqm_peak_frequency"][name] == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize(("design", "speed"), [("benchmark", 3.0), ("benchmark", 5.0),
                                               ("benchmark", 8.0), ("polished", 10.0)])
def test_hqm_maxima_are_the_dense_grids(benchmark, polished, design, speed) -> None:
    """Every local maximum a grid of 40001 frequencies shows, and no other, to 1e-3."""
    p = benchmark if design == "benchmark" else _design(benchmark, polished[0][0])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        found = hqm_maxima(p, speed)
        grid = [w for w, _ in _grid_maxima(p, speed)]
    assert found is not None and len(found) == len(grid) >= 1
    for w, g in zip(found, grid, strict=True):
        assert w == pytest.approx(g, rel=1e-3)
