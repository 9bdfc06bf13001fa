"""The text reports print round-off as the bound it is below, never as digits.

An objective at round-off (about 1e-29 at the Midracer's exact optimum) and
the differences from the benchmark paper's 14-decimal values (about 1e-14)
change their digits with the CPU; the reports say ``< 1e-20`` and
``< 1e-11`` instead (:mod:`bikecore.reports.names`).
"""

from __future__ import annotations

import re

import pytest

from bikecore.design import load_study
from bikecore.reports.bicycles import benchmark_report
from bikecore.reports.design import design_study_report
from bikecore.reports.names import (
    ROUND_OFF_OBJECTIVE,
    ROUND_OFF_PUBLISHED,
    below,
    objective_phrase,
    objective_value,
)

_NUMBER = re.compile(r"-?\d+\.\d+(?:e[-+]?\d+)?|-?\d+e[-+]?\d+")


def _small_numbers(text: str, bound: float) -> list[str]:
    """Printed numbers that are not zero and smaller in size than ``bound``."""
    return [t for t in _NUMBER.findall(text) if 0 < abs(float(t)) < bound]


@pytest.mark.parametrize(("j", "table", "phrase"), [
    (7.888609052210118e-30, "< 1e-20", "J < 1e-20 (m/s)² (round-off)"),
    (-3e-31, "< 1e-20", "J < 1e-20 (m/s)² (round-off)"),
    (0.0, "< 1e-20", "J < 1e-20 (m/s)² (round-off)"),
    (1.7e-20, "1.70e-20", "J = 1.7e-20 (m/s)²"),
    (7.63e-14, "7.63e-14", "J = 7.6e-14 (m/s)²"),
    (2.18e-3, "2.18e-03", "J = 2.2e-03 (m/s)²"),
    (None, "none", "J = none (m/s)²"),
    (float("nan"), "none", "J = none (m/s)²"),
])
def test_objective_at_round_off_reads_as_such(j, table, phrase):
    assert objective_value(j) == table
    assert objective_phrase(j, "(m/s)²") == phrase


def test_the_bounds():
    assert below(ROUND_OFF_PUBLISHED * 0.99, ROUND_OFF_PUBLISHED) == "< 1e-11"
    assert below(ROUND_OFF_PUBLISHED, ROUND_OFF_PUBLISHED) == "1.0e-11"
    assert objective_value(ROUND_OFF_OBJECTIVE) == "1.00e-20"


def test_benchmark_report_prints_no_round_off():
    text = benchmark_report()
    assert _small_numbers(text, ROUND_OFF_PUBLISHED) == []
    assert "max |computed - published| < 1e-11" in text
    assert "difference < 1e-11" in text
    assert text.endswith("Largest difference from the published values: < 1e-11 "
                         "(round-off: the paper prints 14 decimals)")


@pytest.mark.slow
def test_design_report_prints_the_exact_optimum_as_round_off():
    result, text, _ = design_study_report(load_study("midracer"))
    assert result.objective < ROUND_OFF_OBJECTIVE  # the solver's number is kept
    assert _small_numbers(text, ROUND_OFF_OBJECTIVE) == []
    assert "8.1057      < 1e-20" in text
    assert "J < 1e-20: zero to round-off" in text
    assert "short 75.83°, 59.3 mm, J < 1e-20 (round-off)" in text
    assert "7.63e-14" in text  # Nelder-Mead's objective is a result, not round-off
