"""Handling quantities in design studies: reading them, and the midracer-handling solve.

The solve is checked without the problem builder: at the optimum the peak
HQM of both configurations is recomputed with :mod:`bikecore.rider`
(continuation, exact crossover, stationary points) from the configurations'
parameters, the objective rebuilt from them, and its gradient by central
finite differences of that direct computation must vanish.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from bikecore.design import load_study, solve, study_from_dict
from bikecore.design.study import config_vectors
from bikecore.errors import BikecoreError
from bikecore.parameters import load
from bikecore.rider import handling

SPEEDS = [5.0, 6.0, 7.0, 8.0]


def _study(**objective: object) -> dict[str, object]:
    return {"name": "t", "title": "t", "source": "t",
            "configurations": {"bike": "benchmark"},
            "variables": {"bike.c": {"start": 0.08, "lower": -0.1, "upper": 0.2}},
            "objective": [{"term": "minimize", "quantity": "hqm_peak",
                           "configuration": "bike", **objective}]}


def test_handling_quantity_needs_a_positive_speed() -> None:
    with pytest.raises(BikecoreError, match="hqm_peak needs a speed"):
        study_from_dict(_study())
    with pytest.raises(BikecoreError, match="forward speed > 0"):
        study_from_dict(_study(speed=0.0))
    with pytest.raises(BikecoreError, match="only eigenvalue quantities take a mode"):
        study_from_dict(_study(speed=5.0, mode="weave"))
    study = study_from_dict(_study(speed=5.0))
    assert study.objective[0].quantities()[0].label == "bike.hqm_peak[at 5 m/s]"


def _objective(study: object, x: np.ndarray, reference: list[float]) -> float:
    vecs = config_vectors(study, x)
    total = 0.0
    for vec in vecs:
        for h, ref in zip(handling(vec, SPEEDS), reference, strict=True):
            total += (h.hqm_peak - ref) ** 2
    return total / len(SPEEDS)


@pytest.mark.slow
def test_midracer_handling_optimum_is_stationary_by_direct_computation() -> None:
    study = load_study("midracer-handling")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        result = solve(study)
        assert result.status == "success"
        reference = [h.hqm_peak for h in handling(load("lowracer").values, SPEEDS)]
        x = np.array([result.variables[k] for k in study.keys])
        assert _objective(study, x, reference) == pytest.approx(result.objective, rel=1e-9)
        steps = np.array([1e-4, 1e-6])  # deg, m
        grad = []
        for i, h in enumerate(steps):
            up, down = x.copy(), x.copy()
            up[i] += h
            down[i] -= h
            grad.append((_objective(study, up, reference)
                         - _objective(study, down, reference)) / (2 * h))
    # Stationary: the gradient is small against the objective's own scale.
    assert abs(grad[0]) < 1e-5 and abs(grad[1]) < 1e-3
    assert math.isfinite(result.objective) and result.objective < 0.2


def test_handling_constraints_hold_at_the_solution() -> None:
    """Minimise the benchmark's peak HQM at 6 m/s over trail 0..0.2 m, with the peak
    at 4 m/s at most 6 and the closed loop's least stable pole left of -0.4 1/s at
    6 m/s; the start (c = 0.08 m, peak 7.35 at 4 m/s) breaks the first."""
    data = _study(speed=6.0)
    data["variables"] = {"bike.c": {"start": 0.08, "lower": 0.0, "upper": 0.2}}
    data["constraints"] = [
        {"quantity": "closed_loop_real", "configuration": "bike", "speed": 6.0,
         "upper": -0.4},
        {"quantity": "hqm_peak", "configuration": "bike", "speed": 4.0, "upper": 6.0}]
    study = study_from_dict(data)
    result = solve(study)
    assert result.status == "success"
    c = result.variables["bike.c"]
    h4, h6 = handling(dict(study.configurations["bike"], c=c), [4.0, 6.0])
    assert h4.hqm_peak <= 6.0 + 1e-6
    assert h6.least_stable_pole.real <= -0.4 + 1e-6
    assert result.objective == pytest.approx(h6.hqm_peak, rel=1e-9)
    # The peak at 6 m/s grows with trail here, so the optimum is the lower bound.
    assert c == pytest.approx(0.0, abs=1e-6)


def test_gain_quantities_match_the_direct_gains() -> None:
    """Targets on the gains: the rider's steer gain at 5 m/s set to 40 N m/rad by trail."""
    data = _study(speed=5.0)
    data["objective"] = [{"term": "target", "quantity": "steer_gain", "configuration": "bike",
                          "speed": 5.0, "value": 40.0}]
    data["variables"] = {"bike.c": {"start": 0.08, "lower": -0.1, "upper": 0.2}}
    study = study_from_dict(data)
    result = solve(study)
    assert result.status == "success"
    (h,) = handling(dict(study.configurations["bike"], c=result.variables["bike.c"]), [5.0])
    assert h.gains.steer == pytest.approx(40.0, abs=1e-6)
