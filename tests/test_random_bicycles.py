"""Generated matrices against the closed form of Meijaard et al. (2007).

The closed form (``closed_form.py``, the benchmark's appendix written out
independently) is the oracle; bicycles come from ``strategies.py``.
"""

from __future__ import annotations

import numpy as np
import pytest
from closed_form import canonical
from hypothesis import given, settings
from strategies import bicycles, random_bicycle

import bikecore

NAMES = ("M", "C1", "K0", "K2")


def _assert_close(got, expected, what):
    # Relative to the size of each matrix: entries that vanish analytically
    # (C1[0, 0], K2[:, 0]) are compared against the matrix's scale.
    scale = max(np.abs(expected).max(), 1e-300)
    err = np.abs(got - expected).max() / scale
    assert err <= 1e-10, f"{what}: relative deviation {err:.3g}\n{got}\n{expected}"


@pytest.mark.slow
@settings(max_examples=1000, deadline=None)
@given(bicycles())
def test_matrices_match_closed_form(p):
    got = bikecore.canonical_matrices(p)
    expected = canonical(p)
    for name, g, e in zip(NAMES, got, expected):
        _assert_close(g, e, name)
    M, K0 = got.M, got.K0
    np.testing.assert_array_equal(M, M.T)
    assert np.linalg.eigvalsh(M).min() > 0, M
    np.testing.assert_allclose(K0[0, 1], K0[1, 0], rtol=1e-12,
                               atol=1e-12 * np.abs(K0).max())


def test_batched_evaluation_matches_closed_form():
    rng = np.random.default_rng(20070901)
    bikes = [random_bicycle(rng) for _ in range(5000)]
    vec = np.array([[b[n] for n in bikecore.PARAMETERS] for b in bikes])
    got = bikecore.canonical_matrices(vec)
    expected = canonical({n: vec[:, i] for i, n in enumerate(bikecore.PARAMETERS)})
    for name, g, e in zip(NAMES, got, expected):
        scale = np.abs(e).reshape(len(bikes), -1).max(axis=1)
        err = (np.abs(g - e).reshape(len(bikes), -1).max(axis=1) / scale).max()
        assert err <= 1e-10, f"{name}: relative deviation {err:.3g}"
    # Batched and one-at-a-time evaluation agree exactly.
    one = bikecore.canonical_matrices(vec[17])
    for g, o in zip(got, one):
        np.testing.assert_array_equal(g[17], o)
