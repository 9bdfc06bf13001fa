"""The command line's outputs stay as recorded (see ``tests/helpers/golden.py``).

Words and layout exactly, numbers to the tolerance ``golden`` states.
"""

from __future__ import annotations

import json

import pytest
from golden import ABSOLUTE, GOLDEN, RELATIVE, cases, differences, run_case

CASES = cases()


def test_recorded_cases_are_the_cases():
    assert json.loads((GOLDEN / "cases.json").read_text()) == CASES


@pytest.mark.parametrize(("old", "new"), [
    ("IBzz = 15.349185876611891\n", "IBzz = 15.34918587661189\n"),
    ("J = 7.89e-30 (m/s)²", "J = 1.26e-29 (m/s)²"),
    ("max dev  4.9e-15\n", "max dev  0.0e+00\n"),
    ("0.807740275199j", "0.807740275198j"),
    ("lam 0.1 0.35", "lam 0.09999999999999999 0.35"),
    ("same", "same"),
])
def test_round_off_is_not_a_difference(old, new):
    assert differences(old, new) == []


@pytest.mark.parametrize(("old", "new", "why"), [
    ("weave 4.5041 m/s", "weave 4.5042 m/s", "'4.5041' is now '4.5042' (relative difference"),
    ("weave 4.5041 m/s", "weave 4.504 m/s", "'4.5041' is printed as '4.504'"),
    ("weave 4.5041 m/s", "weave 4.5041  m/s", "words or layout differ"),
    ("status success", "status failure", "words or layout differ"),
    ("iterations 58", "iterations 59", "words or layout differ"),
    ("J = 7.63e-14", "J = 2.00e-12", "relative difference"),
    ("a\nb\n", "a\n", "2 lines recorded, 1 now"),
])
def test_differences_beyond_round_off_are_named(old, new, why):
    (found,) = differences(old, new)
    assert why in found


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(CASES))
def test_output_unchanged(name):
    expected = (GOLDEN / f"{name}.txt").read_text()
    found = differences(expected, run_case(CASES[name]))
    if found:
        pytest.fail(f"output of `bikecore {' '.join(CASES[name])}` changed (numbers "
                    f"compared to {RELATIVE:g} relative or {ABSOLUTE:g} absolute):\n"
                    + "\n".join(found[:20]))
