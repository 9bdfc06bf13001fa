"""Closed-form eigenvalues and eigenvectors against LAPACK."""

from __future__ import annotations

import numpy as np
from strategies import random_bicycle

import bikecore
from bikecore.model import linearize
from bikecore.quartic import eigen, quartic_roots


def _matched_deviation(got, ref):
    return max(np.abs(g[:, None] - r[None, :]).min(axis=1).max() / max(1.0, np.abs(r).max())
               for g, r in zip(got, ref))


def test_eigenvalues_and_vectors_match_lapack_on_random_bicycles():
    rng = np.random.default_rng(5)
    v = np.linspace(0.0, 20.0, 401)
    for _ in range(200):
        p = bikecore.parameter_vector(random_bicycle(rng))
        s, vecs = eigen(linearize(p), v)
        A = bikecore.state_matrices(p, v)
        assert _matched_deviation(s, np.linalg.eigvals(A)) < 1e-10
        scale = np.maximum(1.0, np.abs(s))[:, None, :]
        residual = np.abs(A @ vecs - vecs * s[:, None, :]) / scale
        assert residual.max() < 1e-8


def test_repeated_and_awkward_roots_fall_back_correctly():
    # (s - 1)^2 (s + 2)^2, s^4 - 1, s^4, and roots spread over six decades.
    cases = [np.polynomial.polynomial.polyfromroots(r) for r in (
        [1, 1, -2, -2], [1, -1, 1j, -1j], [0, 0, 0, 0], [1e-3, -2.0, 30.0 + 4j, 30.0 - 4j],
        [1e3, -1e-3, 2.0, 5.0])]
    a = np.real(np.array(cases))
    got = quartic_roots(a)
    for row, coeffs in zip(got, a):
        ref = np.polynomial.polynomial.polyroots(coeffs)
        assert _matched_deviation([row], [ref]) < 1e-6
