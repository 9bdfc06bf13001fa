"""Parameter sets and dicts to parameter vectors: the same values and errors on every path."""

from __future__ import annotations

import collections

import numpy as np
import pytest

from bikecore.errors import ParameterError, ParameterTypeError
from bikecore.model import parameter_vector
from bikecore.parameters import ParameterSet, load
from bikecore.parameters.facts import PARAMETERS


def test_vector_is_the_values_in_order(benchmark):
    ps = ParameterSet(benchmark)
    np.testing.assert_array_equal(ps.vector(), [benchmark[n] for n in PARAMETERS])
    assert ps.vector().dtype == np.float64


def test_vector_is_a_new_array_each_time(benchmark):
    ps = ParameterSet(benchmark)
    v = ps.vector()
    v[:] = -1.0
    assert ps.vector()[0] == benchmark["w"] and ps.values["w"] == benchmark["w"]
    assert ps.vector() is not ps.vector()
    assert ps.vector().flags.writeable


@pytest.mark.parametrize("make", [
    lambda ps: ps.with_values(c=0.1),
    lambda ps: load("lowracer"),
    lambda ps: load("tests/data/example.toml"),
    lambda ps: load("tests/data/ExampleBenchmark.txt"),
])
def test_every_way_of_making_a_set_knows_its_vector(benchmark, make):
    ps = make(ParameterSet(benchmark))
    np.testing.assert_array_equal(ps.vector(), [ps.values[n] for n in PARAMETERS])


def test_the_cached_vector_is_not_compared_or_shown(benchmark):
    a, b = ParameterSet(benchmark, name="x"), ParameterSet(dict(benchmark), name="x")
    assert a == b and hash(a) == hash(b)
    assert "_vector" not in repr(a)


@pytest.mark.parametrize("change", [
    {},                                   # Python floats: the fast path
    {"w": 1},                             # an int
    {"c": np.float32(0.08)},              # NumPy scalars
    {"mB": np.int64(85)},
])
def test_dict_paths_agree(benchmark, change):
    p = dict(benchmark, **change)
    expected = np.array([float(p[n]) for n in PARAMETERS])
    np.testing.assert_array_equal(parameter_vector(p), expected)
    np.testing.assert_array_equal(parameter_vector(ParameterSet(p).values), expected)


@pytest.mark.parametrize("change, error, message", [
    ({"w": True}, ParameterTypeError, r"parameter w = True is a bool"),
    ({"c": "0.08"}, ParameterTypeError, r"parameter c = '0.08' is a str"),
    ({"c": float("nan")}, ParameterError, r"parameter c = nan: it must be a finite"),
    ({"zz": 1.0}, ParameterError, r"unknown parameter name zz"),
])
def test_dict_errors_are_as_before(benchmark, change, error, message):
    with pytest.raises(error, match=message):
        parameter_vector(dict(benchmark, **change))


def test_missing_name_is_named_and_the_dict_is_not_changed(benchmark):
    p = collections.defaultdict(float, benchmark)
    del p["mB"]
    p["zz"] = 1.0  # 26 names, one of them unknown
    with pytest.raises(ParameterError, match="parameter set lacks mB"):
        parameter_vector(p)
    assert "mB" not in p and len(p) == 26
