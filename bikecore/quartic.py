"""Eigenvalues and eigenvectors at many speeds at once, from the quartic.

The eigenvalues at speed ``v`` are the roots of the characteristic
polynomial ``P(s) = det(M s**2 + v C1 s + g K0 + v**2 K2)``, a quartic. For
many speeds at once they are found here in closed form (Ferrari's method,
vectorized over speeds), each root polished by Newton's method on ``P``, and
checked: a row whose roots do not reproduce the polynomial's coefficients
(Vieta's formulas) to near machine precision is recomputed with LAPACK's
eigenvalue solver. An eigenvector of a root ``s`` is ``[q, s q]`` with ``q``
spanning the null space of the 2x2 matrix ``M s**2 + v C1 s + g K0 +
v**2 K2``. This avoids one LAPACK call per speed, which dominates the cost
of a dense speed grid.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from bikecore.model import Linearized

#: Relative tolerance of the check against the coefficients.
CHECK_RTOL = 1e-10


def _cubic_largest_root(A: NDArray, B: NDArray, C: NDArray) -> NDArray:
    """Root of largest modulus of ``m**3 + A m**2 + B m + C`` (complex)."""
    P = B - A**2 / 3
    Q = 2 * A**3 / 27 - A * B / 3 + C
    disc = np.sqrt(Q**2 / 4 + P**3 / 27 + 0j)
    # Of -Q/2 +- disc take the larger, to avoid cancellation.
    u3 = np.where(np.abs(-Q / 2 + disc) >= np.abs(-Q / 2 - disc), -Q / 2 + disc, -Q / 2 - disc)
    u = u3 ** (1 / 3)
    best = np.zeros_like(u)
    for k in range(3):
        uk = u * np.exp(2j * np.pi * k / 3)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(uk != 0, uk - P / (3 * uk), 0)
        m = t - A / 3
        best = np.where(np.abs(m) > np.abs(best), m, best)
    for _ in range(2):  # Newton on the cubic
        f = ((best + A) * best + B) * best + C
        df = (3 * best + 2 * A) * best + B
        with np.errstate(divide="ignore", invalid="ignore"):
            step = np.where(df != 0, f / df, 0)
        best = best - step
    return best


def quartic_roots(a: NDArray) -> NDArray[np.complex128]:
    """Roots of ``a[:, 0] + a[:, 1] s + ... + a[:, 4] s**4`` for each row.

    Parameters
    ----------
    a : numpy.ndarray
        Real coefficients, shape (n, 5), lowest power first, ``a[:, 4]``
        nonzero.

    Returns
    -------
    numpy.ndarray
        Complex, shape (n, 4), unordered.
    """
    a = np.asarray(a, dtype=float)
    b, c, d, e = (a[:, k] / a[:, 4] for k in (3, 2, 1, 0))
    p = c - 3 * b**2 / 8
    q = d - b * c / 2 + b**3 / 8
    r = e - b * d / 4 + b**2 * c / 16 - 3 * b**4 / 256
    m = _cubic_largest_root(p, p**2 / 4 - r, -(q**2) / 8)
    w = np.sqrt(2 * m)
    roots = np.empty((a.shape[0], 4), dtype=complex)
    with np.errstate(divide="ignore", invalid="ignore"):
        for k, s1 in enumerate((1.0, -1.0)):
            root = np.sqrt(-(2 * p + 2 * m + s1 * 2 * q / w))
            roots[:, 2 * k] = (s1 * w + root) / 2 - b / 4
            roots[:, 2 * k + 1] = (s1 * w - root) / 2 - b / 4
    roots = _polish(a, roots)
    bad = ~_reproduces(a, roots)
    if bad.any():
        roots[bad] = _companion_roots(a[bad])
    return roots


def _polish(a: NDArray, roots: NDArray, steps: int = 2) -> NDArray:
    """Newton steps on the polynomial, skipped where they would not help."""
    for _ in range(steps):
        f = (((a[:, 4, None] * roots + a[:, 3, None]) * roots + a[:, 2, None]) * roots
             + a[:, 1, None]) * roots + a[:, 0, None]
        df = ((4 * a[:, 4, None] * roots + 3 * a[:, 3, None]) * roots
              + 2 * a[:, 2, None]) * roots + a[:, 1, None]
        with np.errstate(divide="ignore", invalid="ignore"):
            step = f / df
        ok = np.isfinite(step) & (np.abs(step) < 1e-3 * (1 + np.abs(roots)))
        roots = np.where(ok, roots - step, roots)
    return roots


def _reproduces(a: NDArray, roots: NDArray) -> NDArray[np.bool_]:
    """Whether the roots give back the coefficients (Vieta), row by row."""
    s = roots
    e1 = s.sum(axis=1)
    e2 = (s[:, 0] * (s[:, 1] + s[:, 2] + s[:, 3]) + s[:, 1] * (s[:, 2] + s[:, 3])
          + s[:, 2] * s[:, 3])
    e3 = (s[:, 0] * s[:, 1] * (s[:, 2] + s[:, 3]) + s[:, 2] * s[:, 3] * (s[:, 0] + s[:, 1]))
    e4 = s.prod(axis=1)
    mono = np.abs(s) + 1.0
    want = np.stack([-a[:, 3], a[:, 2], -a[:, 1], a[:, 0]], axis=1) / a[:, 4, None]
    got = np.stack([e1, e2, e3, e4], axis=1)
    # Scale of each symmetric function: the same sums of products of |s|+1.
    m = mono
    scale = np.stack([
        m.sum(axis=1),
        m[:, 0] * (m[:, 1] + m[:, 2] + m[:, 3]) + m[:, 1] * (m[:, 2] + m[:, 3]) + m[:, 2] * m[:, 3],
        m[:, 0] * m[:, 1] * (m[:, 2] + m[:, 3]) + m[:, 2] * m[:, 3] * (m[:, 0] + m[:, 1]),
        m.prod(axis=1)], axis=1)
    ok = np.abs(got - want) <= CHECK_RTOL * scale
    return ok.all(axis=1) & np.isfinite(roots).all(axis=1)


def _companion_roots(a: NDArray) -> NDArray[np.complex128]:
    n = a.shape[0]
    C = np.zeros((n, 4, 4))
    C[:, 1:, :3] = np.eye(3)
    C[:, :, 3] = -a[:, :4] / a[:, 4, None]
    return np.asarray(np.linalg.eigvals(C), dtype=complex)


def characteristic_at(P: NDArray, v: NDArray) -> NDArray:
    """Coefficients of P(s) at each speed: shape (n, 5), lowest power first.

    ``P`` holds the coefficients of ``s**k v**j``
    (:func:`bikecore.polynomial.coefficients`).
    """
    return (v[:, None] ** np.arange(5)) @ P.T


def eigen(lin: Linearized, v: NDArray) -> tuple[NDArray[np.complex128], NDArray[np.complex128]]:
    """Eigenvalues (n, 4) and eigenvectors (n, 4, 4) of one bicycle at speeds ``v``.

    ``eigenvectors[k, :, j]`` belongs to ``eigenvalues[k, j]``, in the
    state ``[phi, delta, phi', delta']``, with unit-norm ``[phi, delta]``.
    """
    s = quartic_roots(characteristic_at(lin.coefficients, v))
    vv = v[:, None]
    M, C1, K0, K2 = lin.matrices
    G = lin.gravity * K0
    X = [[M[i, j] * s**2 + C1[i, j] * vv * s + G[i, j] + K2[i, j] * vv**2
          for j in range(2)] for i in range(2)]
    # Null vector of X from either row; take the better conditioned.
    q_a = np.stack([X[0][1], -X[0][0]], axis=1)
    q_b = np.stack([X[1][1], -X[1][0]], axis=1)
    use_a = np.linalg.norm(q_a, axis=1) >= np.linalg.norm(q_b, axis=1)
    q = np.where(use_a[:, None, :], q_a, q_b)
    norm = np.linalg.norm(q, axis=1, keepdims=True)
    with np.errstate(divide="ignore", invalid="ignore"):
        q = np.where(norm > 0, q / norm, np.array([1.0, 0.0])[None, :, None])
    vecs = np.concatenate([q, s[:, None, :] * q], axis=1)
    return s, vecs
