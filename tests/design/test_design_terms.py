"""Objective terms as classes, the new weave_frequency_match, and solve()'s vocabulary.

The weave frequency is checked against an independent computation: the
weave speed found by bisection on the real part of the complex pair of
``bikecore.eigenvalues`` (not the Hurwitz condition the package uses), and
the imaginary part of the eigenvalues there. A solve matching the
benchmark bicycle's weave speed and frequency from another geometry must
find the benchmark's own head angle and trail (Table 1: lam = pi/10, so
72 deg; c = 0.08 m).
"""

from __future__ import annotations

import copy
import dataclasses
import inspect
import math
import pathlib
import re

import numpy as np
import pytest
from scipy.optimize import brentq

import bikecore
from bikecore import design
from bikecore.design import terms
from bikecore.errors import FileFormatError, ParameterError

FREQUENCY_STUDY = {
    "name": "frequency",
    "reference": "benchmark",
    "configurations": {"short": {"bicycle": "benchmark",
                                 "set": {"head_angle": 70.0, "c": 0.07}}},
    "variables": {"short.head_angle": {"lower": 60.0, "upper": 85.0},
                  "short.trail": {"lower": 0.0, "upper": 0.15}},
    "objective": [{"term": "weave_frequency_match"}, {"term": "weave_match"}],
}


def _pair_real(p, v: float) -> float:
    eig = bikecore.eigenvalues(p, v)[0]
    return float(max(s.real for s in eig if abs(s.imag) > 1e-9))


def independent_weave(p) -> tuple[float, float]:
    """Weave speed (bisection on the pair's real part) and frequency there."""
    v = brentq(lambda s: _pair_real(p, s), 2.0, 7.0, xtol=1e-13, rtol=1e-14)
    eig = bikecore.eigenvalues(p, v)[0]
    return v, float(max(abs(s.imag) for s in eig))


# -- weave_frequency_match -------------------------------------------------------

def test_weave_frequency_is_the_imaginary_part_at_the_weave_speed(midracer_data):
    data = copy.deepcopy(midracer_data)
    data["objective"] = [{"term": "weave_frequency_match"}]
    s = design.study_from_dict(data)
    x = {"short.head_angle": 74.0, "short.trail": 0.06}
    e = design.evaluate(s, x, derivatives=False)
    ref_v, ref_w = independent_weave(s.reference)
    assert e.quantities["reference.weave_frequency"] == pytest.approx(ref_w, rel=1e-9)
    total = 0.0
    for cfg, p in design.design_parameters(s, x).items():
        v, w = independent_weave(p)
        assert e.weave_speeds[cfg] == pytest.approx(v, rel=1e-9)
        assert e.quantities[f"{cfg}.weave_frequency"] == pytest.approx(w, rel=1e-9)
        total += (w - ref_w) ** 2
    assert e.objective == pytest.approx(total, rel=1e-7)


@pytest.mark.parametrize("method", ["auto", "newton", "ipopt"])
def test_weave_frequency_match_finds_the_reference_geometry(method):
    s = design.study_from_dict(FREQUENCY_STUDY)
    r = design.solve(s, method)
    assert r.status == "success", r.message
    expected = design.METHOD_LEAST_SQUARES if method == "ipopt" else \
        design.METHOD_SQUARE
    assert r.method == method and r.solver == expected
    assert r.variables["short.head_angle"] == pytest.approx(72.0, abs=1e-7)
    assert r.variables["short.trail"] == pytest.approx(0.08, abs=1e-9)
    _, ref_w = independent_weave(s.reference)
    _, w = independent_weave(r.parameters["short"])
    assert w == pytest.approx(ref_w, abs=1e-8)


def test_weave_frequency_match_gradient_and_residuals(midracer_data):
    data = copy.deepcopy(midracer_data)
    data["objective"] = [{"term": "weave_frequency_match", "weight": 2.0},
                         {"term": "weave_frequency_match", "value": 3.0,
                          "configurations": ["long"]}]
    s = design.study_from_dict(data)
    x = {"short.head_angle": 71.0, "short.trail": 0.055}
    e = design.evaluate(s, x)
    for v in s.variables:
        h = 1e-6 * v.scale
        up, down = dict(x), dict(x)
        up[v.key] += h
        down[v.key] -= h
        fd = (design.evaluate(s, up, derivatives=False).objective
              - design.evaluate(s, down, derivatives=False).objective) / (2 * h)
        assert e.gradient[v.key] == pytest.approx(fd, rel=1e-5, abs=1e-9)
    at = design.Problem(s).state(design.study.design_vector(s, x))
    ref = design.Problem(s).reference
    for term, value in zip(s.objective, e.terms):
        assert sum(r ** 2 for r in term.residuals(at.q, ref)) == pytest.approx(value, rel=1e-12)
    # Three residuals for two free variables: not a square system.
    assert design.Problem(s).square is None


def test_weave_frequency_match_is_read_and_refused_like_weave_match(midracer_data):
    data = copy.deepcopy(midracer_data)
    data["objective"] = [{"term": "weave_frequency_match", "value": "fast"}]
    with pytest.raises(FileFormatError, match=r"objective\[0\].value = 'fast' is a str: "
                                              r"it must be a number \(rad/s\)"):
        design.study_from_dict(data, where="bad.toml")
    data["objective"] = [{"term": "weave_frequency_match", "speed": 3.0}]
    with pytest.raises(FileFormatError, match=r"unknown key speed in objective\[0\]"):
        design.study_from_dict(data, where="bad.toml")
    data.pop("reference")
    data["objective"] = [{"term": "weave_frequency_match"}]
    with pytest.raises(FileFormatError, match=r"\(weave_frequency_match\) compares with "
                                              r"the reference bicycle"):
        design.study_from_dict(data, where="bad.toml")


# -- one class per kind, all in one module ------------------------------------------

def test_each_kind_is_one_class_of_the_terms_module():
    assert design.TERMS == tuple(terms.TERM_KINDS)
    assert "weave_frequency_match" in design.TERMS
    for kind, cls in terms.TERM_KINDS.items():
        assert cls.kind == kind
        assert inspect.getmodule(cls) is terms
    classes = {c for _, c in inspect.getmembers(terms, inspect.isclass)
               if c.__module__ == terms.__name__}
    assert classes == {*terms.TERM_KINDS.values(), terms.Term, terms.MatchEach}


def test_no_code_outside_the_terms_names_a_kind():
    root = pathlib.Path(bikecore.__file__).parent
    pattern = re.compile("|".join(rf"[\"']{k}[\"']" for k in design.TERMS))
    for path in root.rglob("*.py"):
        if path.relative_to(root).as_posix() == "design/terms.py":
            continue
        assert not pattern.search(path.read_text(encoding="utf-8")), path


# -- the study holds no cache; solve()'s vocabulary -------------------------------------

def test_study_has_no_cache_and_each_problem_is_its_own():
    s = design.load_study("midracer")
    assert [f.name for f in dataclasses.fields(s) if f.name.startswith("_")] == []
    first, second = design.Problem(s), design.Problem(s)
    assert first is not second and first.study is second.study is s
    assert first.reference == second.reference and list(first.numbers) == list(second.numbers)


def test_solve_dispatches_on_the_lower_cased_method():
    s = design.load_study("midracer")
    by_method = {m: design.solve(s, m) for m in ("AUTO", "IPOPT", "Nelder-Mead")}
    assert [r.method for r in by_method.values()] == ["auto", "ipopt", "nelder-mead"]
    assert [r.solver for r in by_method.values()] == [
        design.METHOD_SQUARE, design.METHOD_LEAST_SQUARES, design.METHOD_NELDER_MEAD]
    for r in by_method.values():
        assert r.nit == r.iterations > 0
        assert r.nfev > 0
        assert isinstance(r.status, design.Status) and r.status.description
    auto, ls, nm = by_method.values()
    assert auto.nfev == auto.njev == auto.evaluations[design.results.SQUARE_CALLS]
    assert ls.nfev == ls.evaluations["n_call_nlp_f"] + ls.evaluations["n_call_nlp_g"]
    assert ls.nhev == ls.evaluations["n_call_nlp_hess_l"] > 0
    assert nm.njev == nm.nhev == 0 and nm.nfev == nm.evaluations["n_call_f"]


def test_solve_refuses_unknown_methods_and_non_square_newton(midracer_data):
    s = design.load_study("midracer")
    with pytest.raises(ParameterError, match=r"method = 'bfgs': choose one of auto, "
                                             r"newton, ipopt, nelder-mead"):
        design.solve(s, "bfgs")
    data = copy.deepcopy(midracer_data)
    data["objective"] = [{"term": "weave_match", "configurations": ["short"]}]
    with pytest.raises(ParameterError, match=r"is not a square system"):
        design.solve(design.study_from_dict(data), "newton")
    with pytest.raises(ParameterError, match=r"unknown Nelder-Mead option tol"):
        design.solve(s, "nelder-mead", tol=1e-3)


def test_every_status_has_a_message():
    assert set(design.STATUS_MESSAGES) == set(design.Status)
    assert set(design.results.IPOPT_STATUS.values()) <= set(design.Status)
    assert repr(design.Status.SUCCESS) == "'success'"


def test_parameter_units_come_from_the_facts_table():
    from bikecore.parameters import facts

    assert design.study.PARAMETER_UNITS == {n: facts.unit(n) for n in bikecore.PARAMETERS}
    assert math.isclose(design.evaluate(design.load_study("midracer")).objective, 0.4539,
                        rel_tol=1e-3)
    assert np.isfinite(design.evaluate(design.load_study("midracer")).hessian).all()
