"""The 2016 paper's optimal design for 5 m/s, solved with exact gradients.

From the paper's printed optimum (c = -0.239 m, w = 1.507 m, lam = 0.678 rad,
rF = 0.188 m; Moore, Hubbard and Hess 2016, "Example optimal bicycle") the
exact-gradient solve must end at a local minimum no worse than HumanControl's
full-precision optimum (parameters/Optimal05Par.txt, peak HQM 0.40996 with
the gains reproduced in tests/rider/test_handling.py) and near it.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from bikecore.model import one_bicycle
from bikecore.rider.analysis import at_speed
from bikecore.rider.optimal import (
    STABILITY_MARGIN,
    VARIABLES,
    bounds,
    minimize_peak,
    penalized_peak,
)

PAPER = {"c": -0.239, "w": 1.507, "lam": 0.678, "rF": 0.188}
OPTIMAL_05 = {"w": 1.507286469014997, "c": -0.239348385100141, "lam": 0.678170610472069,
              "rF": 0.187689569212885}


#: Directions in (c, w, lam, rF) in which no step from the optimum may lower
#: the peak: the eight along the axes and eight fixed random unit vectors.
DIRECTIONS = np.vstack([np.eye(4), -np.eye(4),
                        (u := np.random.default_rng(0).normal(size=(8, 4)))
                        / np.linalg.norm(u, axis=1, keepdims=True)])


@pytest.mark.slow
def test_exact_solve_reaches_the_papers_optimum(benchmark: dict[str, float]) -> None:
    """The optimum itself, not SLSQP's success flag (which depends on round-off).

    The peak HQM is the larger of two peaks of the HQM curve, and they are
    equal at the optimum, so its gradient does not vanish there (a kink,
    not a flat bottom): the test is that every step of 1 mm (or 1 mrad)
    from the solver's point raises the peak, beside the point and the peak
    against HumanControl's.
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = minimize_peak(benchmark, 5.0, "exact", start=PAPER)
    assert r.hqm_peak == pytest.approx(0.40996, abs=1e-4)
    assert r.hqm_peak <= 0.40996 + 1e-6
    for name, value in OPTIMAL_05.items():
        assert r.variables[name] == pytest.approx(value, abs=1e-2), name
    vec = one_bicycle(benchmark).vector
    x = np.array([r.variables[n] for n in VARIABLES])
    poles = at_speed(dict(benchmark, **r.variables), 5.0).poles
    assert poles is not None and poles.real.max() <= -STABILITY_MARGIN
    rises = [penalized_peak(vec, x + 1e-3 * d, 5.0) - r.hqm_peak for d in DIRECTIONS]
    assert min(rises) > 0, rises


def test_bounds_are_the_papers(benchmark: dict[str, float]) -> None:
    b = bounds(benchmark)
    # (mH xH + mB xB) / (mH + mB) = (4 * 0.9 + 85 * 0.3) / 89 for the benchmark.
    assert b[1][0] == pytest.approx((4 * 0.9 + 85 * 0.3) / 89, rel=1e-15)
    assert b[0] == (None, None) and b[2][1] == pytest.approx(1.5707963267948966)
