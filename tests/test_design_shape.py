"""A study's CasADi functions are built once per shape and take its numbers as inputs."""

from __future__ import annotations

import copy
import tomllib
from importlib import resources

import pytest

from bikecore import design
from bikecore.design import problem, shape
from bikecore.speeds import critical_speeds


@pytest.fixture(scope="module")
def midracer_data() -> dict:
    text = resources.files("bikecore.data.studies").joinpath("midracer.toml").read_text()
    return tomllib.loads(text)


def _with(data: dict, **changes) -> design.Study:
    out = copy.deepcopy(data)
    out.update(copy.deepcopy(changes))
    return design.study_from_dict(out)


def test_numbers_are_inputs_and_the_functions_are_shared(midracer_data):
    base = _with(midracer_data)
    # Other bounds, start, target value, weight, offsets and reference: one shape.
    variant = _with(
        midracer_data, reference="benchmark",
        objective=[{"term": "weave_match", "value": 4.55, "weight": 2.0}],
        variables={"short.head_angle": {"start": 74.0, "lower": 65.0, "upper": 84.0},
                   "short.trail": {"start": 0.06, "lower": 0.01, "upper": 0.11}},
        couplings={"long.head_angle": {"from": "short.head_angle", "offset": 2.5},
                   "long.trail": {"from": "short.trail", "offset": -0.014}})
    other_target = _with(midracer_data,
                         objective=[{"term": "weave_match", "value": 4.6, "weight": 2.0}])
    assert shape.shape_of(variant) == shape.shape_of(other_target)
    assert shape.shape_of(variant) != shape.shape_of(base)  # a given value, not the reference's
    first, second = design.problem_of(variant), design.problem_of(other_target)
    assert first is not second and first.square is second.square
    assert list(first.fixed) != list(second.fixed)
    for s, target in ((variant, 4.55), (other_target, 4.6)):
        r = design.run_study(s)
        assert r.status == "success", r.message
        for cfg, p in r.parameters.items():
            assert critical_speeds(p).weave == pytest.approx(target, abs=1e-9), cfg
        assert r.variables["long.head_angle"] - r.variables["short.head_angle"] == \
            pytest.approx(s.couplings[0].offset)


def test_shared_functions_give_what_functions_built_for_the_study_give(midracer_data):
    s = _with(midracer_data, objective=[{"term": "weave_match", "value": 4.6, "weight": 3.0}])
    warm = _with(midracer_data, objective=[{"term": "weave_match", "value": 4.4,
                                            "weight": 0.5}])
    design.run_study(warm)  # builds the shape's functions with other numbers
    shared = design.run_study(s)
    problem.functions_of.cache_clear()
    alone = design.run_study(design.study_from_dict(copy.deepcopy(
        {**midracer_data, "objective": [{"term": "weave_match", "value": 4.6,
                                         "weight": 3.0}]})))
    assert shared.variables == alone.variables
    assert shared.objective == alone.objective


def test_configuration_parameters_belong_to_the_shape(midracer_data):
    a = _with(midracer_data)
    b = _with(midracer_data, configurations={
        "short": {"bicycle": "midracer-short", "set": {"w": 1.2}}, "long": "midracer-long"})
    assert shape.shape_of(a) != shape.shape_of(b)
    assert design.problem_of(a).square is not design.problem_of(b).square


def test_number_labels_name_every_input(midracer_data):
    s = _with(midracer_data, objective=[{"term": "weave_match", "value": 4.6, "weight": 2.0}])
    prob = design.problem_of(s)
    assert prob.number_labels == ["long.head_angle offset", "long.trail offset",
                                  "objective[0].weight", "objective[0].value"]
    assert list(prob.fixed) == [2.6, -0.015, 2.0, 4.6]
    assert prob.n_ref == 0 and prob.numbers().size == 4
