"""The command line's outputs stay as recorded (see ``tests/golden.py``)."""

from __future__ import annotations

import difflib
import json

import pytest
from golden import GOLDEN, cases, run_case

CASES = cases()


def test_recorded_cases_are_the_cases():
    assert json.loads((GOLDEN / "cases.json").read_text()) == CASES


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(CASES))
def test_output_unchanged(name):
    expected = (GOLDEN / f"{name}.txt").read_text()
    got = run_case(CASES[name])
    if got != expected:
        diff = "".join(difflib.unified_diff(
            expected.splitlines(True), got.splitlines(True),
            f"recorded {name}", f"now {name}"))
        pytest.fail(f"output of `bikecore {' '.join(CASES[name])}` changed:\n{diff}")
