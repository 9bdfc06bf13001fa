"""Exact derivatives of the handling quantities against central finite differences.

Every one of the 26 benchmark parameters is stepped by 1e-6 of its size
(at least 1e-8) in both directions and the whole computation (gains by
continuation and polishing, exact crossover, HQM peak, closed-loop poles)
is redone; the implicit derivatives must agree to the finite differences'
own error.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from bikecore.parameters.facts import PARAMETERS
from bikecore.rider.analysis import SpeedHandling, at_speed
from bikecore.rider.derivatives import QUANTITIES, derivatives


def _quantities(h: SpeedHandling) -> np.ndarray:
    assert h.gains is not None and h.least_stable_pole is not None
    return np.array([*h.gains, h.hqm_peak, h.hqm_peak_frequency, h.least_stable_pole.real])


def _check(benchmark: dict[str, float], speed: float) -> None:
    exact = derivatives(benchmark, speed)
    assert exact is not None
    vec = np.array([benchmark[n] for n in PARAMETERS])
    base = _quantities(at_speed(vec, speed))
    np.testing.assert_allclose([exact.values[q] for q in QUANTITIES], base, rtol=1e-10)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for i, name in enumerate(PARAMETERS):
            step = 1e-6 * max(abs(vec[i]), 1e-2)
            up, down = vec.copy(), vec.copy()
            up[i] += step
            down[i] -= step
            fd = (_quantities(at_speed(up, speed)) - _quantities(at_speed(down, speed))) / (
                2 * step)
            ours = np.array([exact.gradients[q][name] for q in QUANTITIES])
            # Finite differences carry ~1e-9 of the value per unit step of error.
            np.testing.assert_allclose(ours, fd, rtol=2e-4, atol=1e-7 * np.abs(base).max()
                                       / max(abs(vec[i]), 1e-2), err_msg=name)


def test_derivatives_at_5_m_per_s(benchmark: dict[str, float]) -> None:
    _check(benchmark, 5.0)


@pytest.mark.slow
def test_derivatives_at_3_and_8_m_per_s(benchmark: dict[str, float]) -> None:
    _check(benchmark, 3.0)
    _check(benchmark, 8.0)


def test_unused_parameters_have_zero_derivative(benchmark: dict[str, float]) -> None:
    exact = derivatives(benchmark, 5.0)
    assert exact is not None
    for q in QUANTITIES:
        assert exact.gradients[q]["IByy"] == 0.0
        assert exact.gradients[q]["IHyy"] == 0.0
