"""A study shape's functions stored on disk give the numbers of the functions built in memory.

The stored functions are CasADi's C of the built ones, compiled; what falls
back to the build (no compiler, ``BIKECORE_COMPILED=0``, an entry that is
corrupt or belongs to another shape) must give the same numbers, and a
corrupt entry is written anew.
"""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
import tomllib
from importlib import resources
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from bikecore import compiled, design
from bikecore.design import problem, store
from bikecore.design.study import Shape, design_vector, shape_of
from bikecore.kernel import build
from bikecore.speeds import critical_speeds

pytestmark = pytest.mark.skipif(build.compiler() is None, reason="no C compiler")


@pytest.fixture
def cache(tmp_path, monkeypatch):
    """An empty cache folder; the shapes' functions made anew in it."""
    compiled.available()  # the compiled critical speeds from the usual folder
    monkeypatch.setenv("BIKECORE_CACHE", str(tmp_path))
    monkeypatch.delenv("BIKECORE_COMPILED", raising=False)
    return tmp_path


def _midracer_shape() -> Shape:
    return shape_of(design.load_study("midracer"))


def _load(sh: Shape) -> SimpleNamespace:
    """A shape's layout and functions (loaded or built), as attributes."""
    return SimpleNamespace(**problem.load_functions(sh)[0])


def _inputs(study: design.Study, n: int = 5) -> list[np.ndarray]:
    """Inputs of the reduced objective and the square system around the study's start."""
    prob = design.Problem(study)
    x0 = np.array([v.start for v in study.variables])
    y, _ = prob.y_vector(prob.state(x0))
    assert y is not None
    rng = np.random.default_rng(7)
    return [np.concatenate([x0 * (1 + 0.01 * rng.standard_normal(x0.size)),
                            y * (1 + 0.01 * rng.standard_normal(y.size)), prob.numbers])
            for _ in range(n)]


def _agree(a: SimpleNamespace, b: SimpleNamespace, study: design.Study) -> None:
    """The reduced objective and the square system of ``a`` and ``b`` agree to 1e-12."""
    for w in _inputs(study):
        for name in ("reduced", "square"):
            fa, fb = getattr(a, name), getattr(b, name)
            ua, ub = np.asarray(fa(w)).ravel(), np.asarray(fb(w)).ravel()
            assert np.all(np.isfinite(ua))
            np.testing.assert_allclose(ub, ua, rtol=1e-12, atol=0, err_msg=name)


def test_stored_functions_give_the_numbers_of_the_built_ones(cache):
    sh = _midracer_shape()
    first = _load(sh)  # builds and stores
    assert first.reduced.class_name() == "SXFunction"
    entries = list(cache.glob("design-*.so"))
    assert len(entries) == 1
    stored = _load(sh)
    assert stored.reduced.class_name() == "External"
    assert stored.square is not None and stored.square.class_name() == "External"
    for k in problem.LAYOUT:
        assert getattr(stored, k) == getattr(first, k), k
    _agree(first, stored, design.load_study("midracer"))


def test_a_solve_from_stored_functions_needs_no_symbolic_build(cache):
    built = design.solve(design.load_study("midracer"))
    study = design.load_study("midracer")
    prob = design.Problem(study)
    x0 = design_vector(study, None)
    r = design.solve_auto(prob, x0)
    assert prob.reduced.class_name() == "External"
    assert prob._expressions is None  # Newton's method and the result need none
    assert r.status == built.status == "success"
    for k, v in built.variables.items():
        assert r.variables[k] == pytest.approx(v, rel=1e-12, abs=0), k
    np.testing.assert_allclose(r.hessian, built.hessian, rtol=1e-12, atol=0)
    # Both Midracer versions weave at the Lowracer's speed (the compiled critical speeds).
    target = critical_speeds(study.reference).weave
    for cfg, p in r.parameters.items():
        assert critical_speeds(p).weave == pytest.approx(target, abs=1e-9), cfg
    # IPOPT's NLP is built when first needed, from the expressions.
    ls = design.solve_ipopt(prob, x0)
    assert prob._expressions is not None
    assert ls.status == "success"
    for k, v in built.variables.items():
        assert ls.variables[k] == pytest.approx(v, rel=1e-8), k


def _corrupt(path: Path, how: str) -> None:
    if how == "garbage":
        path.write_bytes(b"not a shared library\n" * 50)
    elif how == "truncated":
        path.write_bytes(path.read_bytes()[:4096])
    else:
        path.write_bytes(b"")


@pytest.mark.parametrize("how", ["garbage", "truncated", "empty"])
def test_a_corrupt_entry_is_rebuilt(cache, how):
    sh = _midracer_shape()
    first = _load(sh)
    (entry,) = cache.glob("design-*.so")
    _corrupt(entry, how)
    again = _load(sh)  # does not crash: builds, and writes it anew
    assert again.reduced.class_name() == "SXFunction"
    _agree(first, again, design.load_study("midracer"))
    assert store.read(entry) is not None
    assert _load(sh).reduced.class_name() == "External"


def test_an_entry_of_another_shape_is_not_used(cache):
    study = design.load_study("midracer")
    text = resources.files("bikecore.data.studies").joinpath("midracer.toml").read_text()
    data = tomllib.loads(text)
    data["objective"] = [{"term": "weave_match", "value": 4.6, "weight": 2.0}]
    other = design.study_from_dict(data)  # a given target: another shape
    sh, sh_other = shape_of(study), shape_of(other)
    assert sh != sh_other
    _load(sh_other)
    (other_entry,) = cache.glob("design-*.so")
    path = store.entry(repr(sh))
    assert path is not None and path != other_entry
    path.write_bytes(other_entry.read_bytes())  # a library, but not recorded under this name
    assert store.read(path) is None
    fns = _load(sh)
    assert fns.reduced.class_name() == "SXFunction"
    r = design.solve(study)
    assert r.status == "success"
    # Written anew; the copy was refused by the record before it was loaded.
    assert store.read(path) is not None


@pytest.mark.parametrize("how", ["disabled", "no compiler"])
def test_without_the_compiled_path_the_functions_are_built(cache, monkeypatch, how):
    if how == "disabled":
        monkeypatch.setenv("BIKECORE_COMPILED", "0")
    else:
        monkeypatch.setattr(build, "compiler", lambda: None)
    sh = _midracer_shape()
    fns = _load(sh)
    assert fns.reduced.class_name() == "SXFunction"
    assert store.entry(repr(sh)) is None
    assert not list(cache.glob("design-*"))
    monkeypatch.undo()
    monkeypatch.setenv("BIKECORE_CACHE", str(cache))
    _load(sh)
    _agree(fns, _load(sh), design.load_study("midracer"))


def test_the_layout_is_stored_as_json_in_the_entry(cache):
    sh = _midracer_shape()
    built = _load(sh)
    (entry,) = cache.glob("design-*.so")
    found = store.read(entry)
    assert found is not None
    functions, layout = found
    assert sorted(functions) == ["design_reduced_derivatives", "design_square_system"]
    assert json.loads(json.dumps(layout)) == layout
    assert layout["y_keys"] == [[cfg, list(key)] for cfg, key in built.y_keys]


_SOLVE = """
import json
from bikecore import design
r = design.solve(design.load_study("midracer"))
print(json.dumps({"variables": r.variables, "kind": design.Problem(
    design.load_study("midracer")).reduced.class_name()}))
"""


@pytest.mark.slow
def test_concurrent_first_uses_and_a_fresh_process_agree(cache):
    env = {**os.environ, "BIKECORE_CACHE": str(cache)}
    # The compiled critical speeds first, so that only the design entry is raced for.
    subprocess.run([sys.executable, "-c", "from bikecore import compiled; compiled.available()"],
                   env=env, check=True)
    runs = [subprocess.Popen([sys.executable, "-c", _SOLVE], env=env, stdout=subprocess.PIPE,
                             text=True) for _ in range(2)]
    outs = [json.loads(p.communicate(timeout=300)[0]) for p in runs]
    assert all(p.returncode == 0 for p in runs)
    fresh = json.loads(subprocess.run([sys.executable, "-c", _SOLVE], env=env, check=True,
                                      capture_output=True, text=True).stdout)
    assert fresh["kind"] == "External"
    assert len(list(cache.glob("design-*.so"))) == 1
    assert not list(cache.glob(".design-*"))  # no temporary file left
    built = design.solve(design.load_study("midracer"))
    for out in [*outs, fresh]:
        for k, v in built.variables.items():
            assert out["variables"][k] == pytest.approx(v, rel=1e-12, abs=0), k


def test_a_changed_source_makes_another_entry(tmp_path, monkeypatch):
    source = tmp_path / "writer.py"
    source.write_text("A = 1\n")
    monkeypatch.setattr(store, "SOURCES", ("writer",))
    monkeypatch.setattr(store, "_files", lambda module: [str(source)])
    store._sources_digest.cache_clear()
    try:
        before = store.entry("shape")
        source.write_text("A = 22\n")  # another size
        store._sources_digest.cache_clear()
        after = store.entry("shape")
    finally:
        store._sources_digest.cache_clear()
    assert before is not None and after is not None and before != after
    assert store.entry("another shape") != store.entry("shape")


def test_only_square_studies_are_stored(cache):
    text = resources.files("bikecore.data.studies").joinpath("midracer.toml").read_text()
    data = tomllib.loads(text)
    data["objective"] = [{"term": "minimize", "quantity": "weave_speed",
                          "configuration": "short"}]
    study = design.study_from_dict(data)
    assert design.Problem(study).square is None  # IPOPT's NLP needs the expressions
    assert not list(cache.glob("design-*"))
    r = design.solve(study)
    assert r.solver == design.METHOD_LEAST_SQUARES


def test_a_cache_folder_that_cannot_be_written_builds(tmp_path, monkeypatch):
    compiled.available()
    blocked = tmp_path / "a file"
    blocked.write_text("")
    monkeypatch.setenv("BIKECORE_CACHE", str(blocked / "cache"))
    monkeypatch.setenv("HOME", str(blocked))  # and no private folder to fall back on
    sh = _midracer_shape()
    with pytest.warns(UserWarning, match="cannot be created.*nothing is compiled"):
        fns = _load(sh)
    assert fns.reduced.class_name() == "SXFunction"
    assert store.entry(repr(sh)) is None
    assert not store.write(blocked / "cache" / "design-0.so", [fns.reduced], {})
    assert design.solve(design.load_study("midracer")).status == "success"


_FOREIGN = r"""
#include <stdio.h>
__attribute__((constructor)) static void ran(void) {
    FILE* f = fopen("MARKER", "w");
    if (f) { fputs("the constructor ran\n", f); fclose(f); }
}
const char* bikecore_design_layout(void) { return "{}"; }
"""


@pytest.mark.parametrize("digest", ["rewritten", "none"])
def test_a_tampered_entry_is_not_loaded(cache, tmp_path_factory, digest):
    """The record of what this user compiled decides, not a digest in the entry."""
    sh = _midracer_shape()
    _load(sh)
    (entry,) = cache.glob("design-*.so")
    work = tmp_path_factory.mktemp("foreign")
    marker = work / "constructor-ran"
    (work / "foreign.c").write_text(_FOREIGN.replace("MARKER", str(marker)))
    cc = build.compiler()
    assert cc is not None
    subprocess.run([cc, "-shared", "-fPIC", "-o", str(work / "foreign.so"),
                    str(work / "foreign.c")], check=True)
    foreign = (work / "foreign.so").read_bytes()
    if digest == "rewritten":  # as the entry's own digest was written
        foreign += b"bikecore-design-entry" + hashlib.sha256(foreign).digest()
    entry.write_bytes(foreign)
    assert store.read(entry) is None
    assert not marker.exists()
    again = _load(sh)  # built, and written anew
    assert again.reduced.class_name() == "SXFunction"
    assert not marker.exists()
    assert store.read(entry) is not None


def test_the_entry_of_a_shape_is_named_by_its_text_alone():
    # repr of a shape names every part by value (no object address), so that
    # every process finds the same entry.
    for name in design.list_studies():
        text = repr(shape_of(design.load_study(name)))
        assert " at 0x" not in text and text == repr(shape_of(design.load_study(name)))
