"""A study's CasADi functions are built once per shape and take its numbers as inputs."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from bikecore import compiled, design
from bikecore.design import problem
from bikecore.design.study import shape_of
from bikecore.kernel import build
from bikecore.parameters.facts import PARAMETERS
from bikecore.speeds import critical_speeds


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
    assert shape_of(variant) == shape_of(other_target)
    assert shape_of(variant) != shape_of(base)  # a given value, not the reference's
    first, second = design.Problem(variant), design.Problem(other_target)
    assert first.number_labels == second.number_labels
    assert list(first.fixed) != list(second.fixed)
    for s, target in ((variant, 4.55), (other_target, 4.6)):
        r = design.solve(s)
        assert r.status == "success", r.message
        for cfg, p in r.parameters.items():
            assert critical_speeds(p).weave == pytest.approx(target, abs=1e-9), cfg
        assert r.variables["long.head_angle"] - r.variables["short.head_angle"] == \
            pytest.approx(s.couplings[0].offset)


def test_shared_functions_give_what_functions_built_for_the_study_give(midracer_data):
    s = _with(midracer_data, objective=[{"term": "weave_match", "value": 4.6, "weight": 3.0}])
    warm = _with(midracer_data, objective=[{"term": "weave_match", "value": 4.4,
                                            "weight": 0.5}])
    design.solve(warm)  # stores the shape's functions, with other numbers
    shared = design.solve(s)
    alone = design.solve(design.study_from_dict(copy.deepcopy(
        {**midracer_data, "objective": [{"term": "weave_match", "value": 4.6,
                                         "weight": 3.0}]})))
    assert shared.variables == alone.variables
    assert shared.objective == alone.objective


def _fresh_alone(data: dict) -> design.DesignResult:
    """The study solved with functions built for it alone (nothing stored)."""
    with pytest.MonkeyPatch.context() as m:
        m.setenv("BIKECORE_COMPILED", "0")
        return design.solve(design.study_from_dict(copy.deepcopy(data)))


def test_studies_of_other_bicycles_share_one_build(midracer_data, monkeypatch, tmp_path):
    other = {**midracer_data, "configurations": {
        "short": {"bicycle": "midracer-short", "set": {"w": 1.2, "xH": 0.95}},
        "long": {"bicycle": "midracer-long", "set": {"mB": 80.0}}}}
    a, b = _with(midracer_data), design.study_from_dict(copy.deepcopy(other))
    assert shape_of(a) == shape_of(b)
    compiled.available()  # the compiled critical speeds from the usual folder
    monkeypatch.setenv("BIKECORE_CACHE", str(tmp_path))  # no stored design functions
    builds = []
    made = problem.build_functions
    monkeypatch.setattr(problem, "build_functions", lambda s: builds.append(s) or made(s))
    shared = {"a": design.solve(a), "b": design.solve(b)}
    # Built once and stored; the second study's problem loads them.
    assert len(builds) == (1 if build.compiler() is not None else 2)
    assert list(design.Problem(a).fixed) != list(design.Problem(b).fixed)
    assert shared["a"].variables != shared["b"].variables
    monkeypatch.undo()
    for key, data in (("a", midracer_data), ("b", other)):
        alone = _fresh_alone(data)
        assert shared[key].status == alone.status == "success", alone.message
        assert shared[key].variables == alone.variables, key
        assert shared[key].objective == alone.objective, key


def test_the_optimum_is_that_of_the_functions_built_per_study(midracer_data):
    # Recorded with the functions built per study, the configurations'
    # parameters constants (before they were inputs): the optimum moved by
    # round-off only.
    before = {"midracer": (75.82994514354051, 0.059307606299691555),
              "midracer-text-sensitivities": (81.17933041321501, 0.08582422311119227)}
    for name, (head_angle, trail) in before.items():
        r = design.solve(design.load_study(name))
        assert r.variables["short.head_angle"] == pytest.approx(head_angle, rel=1e-9)
        assert r.variables["short.trail"] == pytest.approx(trail, rel=1e-9)


def test_number_labels_name_every_input(midracer_data):
    s = _with(midracer_data, objective=[{"term": "weave_match", "value": 4.6, "weight": 2.0}])
    prob = design.Problem(s)
    params = [f"{cfg}.{n}" for cfg in ("short", "long") for n in PARAMETERS]
    assert prob.number_labels == params + ["long.head_angle offset", "long.trail offset",
                                           "objective[0].weight", "objective[0].value"]
    assert list(prob.fixed[52:]) == [2.6, -0.015, 2.0, 4.6]
    assert list(prob.fixed[:26]) == [s.configurations["short"][n] for n in PARAMETERS]
    assert prob.n_ref == 0 and prob.numbers.size == 56


def test_direct_evaluations_compute_all_configurations_in_one_call(midracer_data,
                                                                   monkeypatch):
    from bikecore import speeds

    s = _with(midracer_data)
    prob = design.Problem(s)  # the reference's quantities, once per problem
    calls = []
    evaluate = speeds.evaluate
    monkeypatch.setattr(speeds, "evaluate", lambda vec, *a, **k: calls.append(len(vec))
                        or evaluate(vec, *a, **k))
    at = prob.state(np.array([74.0, 0.06]))
    assert calls == [2]
    design.solve_nelder_mead(prob, np.array([74.0, 0.06]), maxfev=20)
    assert set(calls) == {2}
    monkeypatch.undo()
    for cfg, p in at.parameters.items():
        crit = critical_speeds(p)
        assert at.values[cfg][("weave_speed",)] == crit.weave
        assert at.values[cfg][("capsize_speed",)] == crit.capsize
        assert at.values[cfg][("weave_frequency",)] == crit.weave_frequency
