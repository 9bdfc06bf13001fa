"""Compiled C against the CasADi virtual machine; batched against scalar speeds."""

from __future__ import annotations

import math

import numpy as np
import pytest
from strategies import random_bicycle

import bikecore
from bikecore import compiled, crossings, quartic, quartic_expr, registry, speeds
from bikecore.eig import modes
from bikecore.model import linearize
from bikecore.speeds import critical_speeds, critical_speeds_batch


@pytest.fixture(scope="module")
def bikes():
    rng = np.random.default_rng(99)
    return np.array([bikecore.parameter_vector(random_bicycle(rng)) for _ in range(2000)])


def test_compiled_matches_casadi(bikes):
    if not compiled.available():
        pytest.skip("no C compiler on this machine")
    c = bikecore.canonical_matrices(bikes, backend="c")
    vm = bikecore.canonical_matrices(bikes, backend="casadi")
    for name, a, b in zip(("M", "C1", "K0", "K2"), c, vm):
        scale = np.maximum(np.abs(b), 1.0)
        assert (np.abs(a - b) / scale).max() <= 1e-14, name


def test_compiled_critical_speeds_match_casadi(bikes):
    """The critical speeds' C and CasADi's virtual machine: one expression, two runs."""
    if not compiled.available():
        pytest.skip("no C compiler on this machine")
    c = speeds.evaluate(bikes, backend="c")
    vm = speeds.evaluate(bikes, backend="casadi")
    np.testing.assert_allclose(c, vm, rtol=1e-13, atol=1e-13)  # inf where unbounded
    # Every kind of answer is in the sample: found and missing crossings.
    hopf = c[:, crossings.output_slices()["hopf_speeds"]]
    assert np.isnan(hopf).any() and np.isfinite(hopf).any()


def test_compiled_quartic_matches_casadi(bikes):
    if not compiled.available():
        pytest.skip("no C compiler on this machine")
    v = np.linspace(0.0, 20.0, 50)
    a = np.concatenate([quartic.characteristic_at(linearize(b).coefficients, v)
                        for b in bikes[:40]])
    c = compiled.batch("quartic_roots", a, quartic_expr.N_OUTPUTS)
    vm = np.asarray(quartic_expr.function().map(a.shape[0])(a.T)).T
    np.testing.assert_allclose(c, vm, rtol=1e-13, atol=1e-13)
    assert c[:, 8].mean() > 0.99  # the closed form passes its check almost everywhere


def test_modes_without_compiler(bikes, monkeypatch):
    v = np.linspace(0.0, 10.0, 101)
    compiled_modes = modes(bikes[7], v)
    monkeypatch.setenv("BIKECORE_COMPILED", "0")
    compiled._library.cache_clear()
    try:
        fallback = modes(bikes[7], v)
    finally:
        monkeypatch.delenv("BIKECORE_COMPILED")
        compiled._library.cache_clear()
    np.testing.assert_allclose(fallback.eigenvalues, compiled_modes.eigenvalues,
                               rtol=1e-13, atol=1e-13)
    assert (fallback.labels == compiled_modes.labels).all()


def test_critical_speeds_without_compiler(bikes, monkeypatch):
    monkeypatch.setenv("BIKECORE_COMPILED", "0")
    compiled._library.cache_clear()
    try:
        fallback = critical_speeds(bikes[:50])
        with pytest.raises(bikecore.ParameterTypeError, match="backend 'c' is not available"):
            speeds.evaluate(bikes[:2], backend="c")
    finally:
        monkeypatch.delenv("BIKECORE_COMPILED")
        compiled._library.cache_clear()
    np.testing.assert_allclose(fallback.as_arrays()["weave"],
                               critical_speeds(bikes[:50]).as_arrays()["weave"], rtol=1e-13)


def test_fallback_without_compiler(bikes, monkeypatch):
    monkeypatch.setenv("BIKECORE_COMPILED", "0")
    compiled._library.cache_clear()
    try:
        assert not compiled.available()
        vm = bikecore.canonical_matrices(bikes[:10])  # auto falls back
        np.testing.assert_array_equal(vm.M[3], bikecore.canonical_matrices(bikes[3]).M)
        with pytest.raises(bikecore.ParameterTypeError, match="backend 'c' is not available"):
            bikecore.canonical_matrices(bikes[:10], backend="c")
    finally:
        monkeypatch.delenv("BIKECORE_COMPILED")
        compiled._library.cache_clear()


def test_unknown_backend(bikes):
    with pytest.raises(bikecore.ParameterTypeError, match="backend 'gpu' is unknown"):
        bikecore.canonical_matrices(bikes[:2], backend="gpu")


def test_batched_speeds_match_scalar(bikes):
    out = critical_speeds_batch(bikes)
    for i, vec in enumerate(bikes):
        s = critical_speeds(vec)
        lo, hi = s.stable_range if s.stable_range else (None, None)
        for key, want in (("weave", s.weave), ("weave_frequency", s.weave_frequency),
                          ("capsize", s.capsize), ("stable_low", lo), ("stable_high", hi)):
            got = out[key][i]
            if want is None:
                assert math.isnan(got), (i, key)
            else:
                assert got == pytest.approx(want, rel=1e-9), (i, key)


def test_batched_speeds_of_the_benchmark(reference, benchmark):
    out = critical_speeds_batch(bikecore.parameter_vector(benchmark))
    assert out["weave"][0] == pytest.approx(reference["speeds"]["weave"], abs=1e-10)
    assert out["capsize"][0] == pytest.approx(reference["speeds"]["capsize"], abs=1e-10)


def test_output_lengths_are_the_functions():
    for name, length in crossings.OUTPUT_LENGTHS.items():
        assert registry.BUILDERS[name]().nnz_out(0) == length, name
    assert quartic_expr.function().nnz_out(0) == quartic_expr.N_OUTPUTS
