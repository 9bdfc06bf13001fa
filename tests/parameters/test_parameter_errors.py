"""Parameter vectors and sets that cannot be evaluated get a clear error."""

from __future__ import annotations

import math

import numpy as np
import pytest

import bikecore
from bikecore import ParameterError, ParameterTypeError, SpeedError


def test_wrong_length_vector(benchmark):
    vec = bikecore.parameter_vector(benchmark)[:-1]
    with pytest.raises(ParameterTypeError, match=r"shape \(25,\): expected \(26,\)"):
        bikecore.canonical_matrices(vec)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_value_named(benchmark, bad):
    p = dict(benchmark, IBxz=bad)
    with pytest.raises(ParameterError, match=rf"parameter IBxz = {bad}: it must be a finite"):
        bikecore.canonical_matrices(p)
    vec = bikecore.parameter_vector(benchmark)
    vec[3] = bad
    with pytest.raises(ParameterError, match=r"parameter g = "):
        bikecore.eigenvalues(vec, [1.0])


def test_non_finite_in_batch_names_the_bicycle(benchmark):
    vec = np.tile(bikecore.parameter_vector(benchmark), (4, 1))
    vec[2, 0] = math.nan
    with pytest.raises(ParameterError, match=r"parameter w of bicycle 2 = nan"):
        bikecore.canonical_matrices(vec)


def test_missing_and_unknown_names(benchmark):
    p = dict(benchmark)
    del p["rF"]
    with pytest.raises(ParameterError, match="lacks rF"):
        bikecore.canonical_matrices(p)
    with pytest.raises(ParameterError, match="unknown parameter name trail"):
        bikecore.canonical_matrices(dict(benchmark, trail=0.1))


def test_wrong_type_value(benchmark):
    with pytest.raises(ParameterTypeError, match=r"parameter c = '0.08' is a str"):
        bikecore.canonical_matrices(dict(benchmark, c="0.08"))
    with pytest.raises(ParameterTypeError,
                       match=r"vector \(a list\) has dtype <U1 \(strings\), not real numbers"):
        bikecore.canonical_matrices(["a"] * 26)


def test_input_is_not_changed(benchmark):
    p = dict(benchmark)
    vec = bikecore.parameter_vector(p)
    before = vec.copy()
    bikecore.eigenvalues(vec, [1.0, 2.0])
    bikecore.canonical_matrices(p)
    assert p == benchmark
    np.testing.assert_array_equal(vec, before)


@pytest.mark.parametrize("speeds, message", [
    ([], "speed grid is empty"),
    ([1.0, math.nan], "speed nan is not finite"),
    ([[1.0, 2.0]], r"speeds have shape \(1, 2\)"),
    (["fast"], r"speed grid \(a list\) has dtype <U4 \(strings\), not real numbers: give forward"),
])
def test_bad_speeds(benchmark, speeds, message):
    with pytest.raises(SpeedError, match=message):
        bikecore.eigenvalues(benchmark, speeds)


def test_one_bicycle_only(benchmark):
    vec = np.tile(bikecore.parameter_vector(benchmark), (2, 1))
    with pytest.raises(ParameterTypeError, match="takes one bicycle"):
        bikecore.eigenvalues(vec, [1.0])
