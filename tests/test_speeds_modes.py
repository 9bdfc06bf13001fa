"""Critical speeds and mode labels against Table 2 of Meijaard et al. (2007)."""

from __future__ import annotations

import numpy as np
import pytest

import bikecore
from bikecore.eig import modes
from bikecore.speeds import critical_speeds


def test_critical_speeds_match_table_2(reference, benchmark):
    s = critical_speeds(benchmark)
    ref = reference["speeds"]
    assert s.weave == pytest.approx(ref["weave"], abs=1e-10)
    assert s.capsize == pytest.approx(ref["capsize"], abs=1e-10)
    assert s.bifurcation == pytest.approx(ref["bifurcation"], abs=1e-10)
    assert s.weave_frequency == pytest.approx(ref["weave_frequency"], abs=1e-10)
    assert s.bifurcation_eigenvalue == pytest.approx(ref["bifurcation_eigenvalue"], abs=1e-10)
    assert s.stable_range == pytest.approx((ref["weave"], ref["capsize"]), abs=1e-10)
    assert len(s.hopf) == 1 and len(s.real) == 1 and len(s.double_roots) == 1


def test_mode_labels_match_table_2(reference, benchmark):
    """For v >= 1, Table 2 lists capsize, the weave pair and caster."""
    table = reference["eigenvalues"]
    speeds = np.array(table["speeds"])
    m = modes(benchmark, speeds)
    for k, v in enumerate(speeds):
        published = [complex(re, im) for re, im in table[f"v{int(v)}"]]
        if v == 0:
            # Real pairs: the positive two are the weave branch (they meet at
            # the bifurcation speed), -3.13 continues as capsize, -5.53 as caster.
            expected = {"caster": [published[0]], "capsize": [published[1]],
                        "weave": published[2:]}
        else:
            expected = {"capsize": [published[0]], "weave": published[1:3],
                        "caster": [published[3]]}
        for label, values in expected.items():
            got = np.sort_complex(m.eigenvalues[k][m.labels[k] == label])
            np.testing.assert_allclose(got, np.sort_complex(values), atol=1e-11,
                                       err_msg=f"{label} at v = {v}")


def test_labels_do_not_flip_on_a_fine_grid(benchmark):
    v = np.linspace(0, 12, 2401)
    m = modes(benchmark, v)
    for k in range(1, v.size):
        for label in ("capsize", "caster"):
            a = m.eigenvalues[k - 1][m.labels[k - 1] == label]
            b = m.eigenvalues[k][m.labels[k] == label]
            assert abs(a[0] - b[0]) < 0.1, (label, v[k])
    weave = m.of("weave")
    assert np.isnan(weave).sum() == 0
    assert np.abs(np.diff(weave.real, axis=0)).max() < 0.5


def test_eigenvectors_solve_the_eigenproblem(benchmark):
    v = np.array([0.5, 3.0, 8.0])
    m = modes(benchmark, v)
    A = bikecore.state_matrices(benchmark, v)
    for k in range(v.size):
        for j in range(4):
            x = m.eigenvectors[k, :, j]
            np.testing.assert_allclose(A[k] @ x, m.eigenvalues[k, j] * x, atol=1e-9)
            assert np.linalg.norm(x[:2]) == pytest.approx(1.0)


def test_capsize_eigenvector_is_lean_dominated(benchmark):
    m = modes(benchmark, [6.0])
    cap = m.eigenvectors[0][:, m.labels[0] == "capsize"][:, 0]
    cas = m.eigenvectors[0][:, m.labels[0] == "caster"][:, 0]
    assert abs(cap[0]) > abs(cap[1])
    assert abs(cas[1]) > abs(cas[0])


def test_negative_speeds_match_the_state_matrix(benchmark):
    """Riding backwards: the labelled eigenvalues are the state matrix's."""
    v = np.array([-10.0, -5.0, -1.0, -0.3, 0.0, 0.3, 1.0, 5.0])
    m = modes(benchmark, v)
    expected = np.linalg.eigvals(bikecore.state_matrices(benchmark, v))
    for got, want in zip(m.eigenvalues, expected):
        np.testing.assert_allclose(np.sort_complex(got), np.sort_complex(want), atol=1e-10)
    # At -5 m/s the weave pair is the mirror of the one at 5 m/s: unstable.
    weave = m.of("weave")
    np.testing.assert_allclose(weave[1], -np.conj(weave[-1]), atol=1e-12)
    assert weave[1, 0].imag > 0 and weave[1, 0].real > 0
    A = bikecore.state_matrices(benchmark, v)
    residual = A @ m.eigenvectors - m.eigenvectors * m.eigenvalues[:, None, :]
    assert np.abs(residual).max() < 1e-10
