"""The derived model against the published benchmark (Meijaard et al. 2007)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment

import bikecore


@pytest.mark.parametrize("name", ["M", "C1", "K0", "K2"])
def test_canonical_matrices_match_published_values(reference, benchmark, name):
    got = getattr(bikecore.canonical_matrices(benchmark), name)
    expected = np.array(reference["matrices"][name])
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-12)


def _pair(got, expected):
    """Order ``got`` to match ``expected`` (nearest assignment)."""
    cost = np.abs(got[:, None] - expected[None, :])
    rows, cols = linear_sum_assignment(cost)
    out = np.empty_like(expected)
    out[cols] = got[rows]
    return out


def test_eigenvalues_match_table_2(reference, benchmark):
    table = reference["eigenvalues"]
    speeds = np.array(table["speeds"])
    got = bikecore.eigenvalues(benchmark, speeds)
    for k, v in enumerate(speeds):
        expected = np.array([complex(re, im) for re, im in table[f"v{int(v)}"]])
        paired = _pair(got[k], expected)
        np.testing.assert_allclose(paired.real, expected.real, rtol=0, atol=1e-11,
                                   err_msg=f"real parts at v = {v}")
        np.testing.assert_allclose(paired.imag, expected.imag, rtol=0, atol=1e-11,
                                   err_msg=f"imaginary parts at v = {v}")


def test_state_space_agrees_with_canonical_form(benchmark):
    speeds = np.linspace(0, 10, 7)
    A, B = bikecore.state_space(benchmark, speeds)
    M, C1, K0, K2 = bikecore.canonical_matrices(benchmark)
    g = benchmark["g"]
    for k, v in enumerate(speeds):
        # A x = x' must satisfy the canonical equations with f = 0.
        lhs = M @ A[k, 2:, :] + np.hstack([g * K0 + v**2 * K2, v * C1])
        np.testing.assert_allclose(lhs, 0, atol=1e-12)
        np.testing.assert_allclose(A[k, :2], [[0, 0, 1, 0], [0, 0, 0, 1]])
    np.testing.assert_allclose(M @ B[2:], np.eye(2), atol=1e-13)
    np.testing.assert_allclose(B[:2], 0)
    np.testing.assert_allclose(bikecore.state_matrices(benchmark, speeds), A,
                               rtol=1e-13, atol=1e-13)


def test_scalar_speed_gives_one_matrix(benchmark):
    A, B = bikecore.state_space(benchmark, 3.0)
    assert A.shape == (4, 4) and B.shape == (4, 2)
    assert bikecore.eigenvalues(benchmark, 3.0).shape == (1, 4)
