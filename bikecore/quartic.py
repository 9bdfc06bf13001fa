"""Eigenvalues and eigenvectors at many speeds at once, from the quartic.

The eigenvalues at speed ``v`` are the roots of the characteristic
polynomial ``P(s) = det(M s**2 + v C1 s + g K0 + v**2 K2)``, a quartic. For
many speeds at once they are found in closed form (Ferrari's method, as a
CasADi expression compiled to C: :mod:`bikecore.quartic_expr`), each root
polished by Newton's method on ``P``, and checked: a row whose roots do not
reproduce the polynomial's coefficients (Vieta's formulas) to near machine
precision is recomputed here with LAPACK's eigenvalue solver. An
eigenvector of a root ``s`` is ``[q, s q]`` with ``q`` spanning the null
space of the 2x2 matrix ``M s**2 + v C1 s + g K0 + v**2 K2``. This avoids
one LAPACK call per speed, which dominates the cost of a dense speed grid.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from bikecore import compiled
from bikecore.model import Linearized


def quartic_roots(a: NDArray) -> NDArray[np.complex128]:
    """Roots of ``a[:, 0] + a[:, 1] s + ... + a[:, 4] s**4`` for each row.

    The closed form, polish and check of :mod:`bikecore.quartic_expr`,
    compiled to C (CasADi's virtual machine without a compiler); rows that
    fail the check are recomputed with LAPACK.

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
    a = np.ascontiguousarray(a, dtype=float)
    out = compiled.batch("quartic_roots", a, compiled.output_length("quartic_roots"))
    if out is None:
        # The expression is built, with CasADi, only where there is no compiled path.
        from bikecore import quartic_expr

        f = quartic_expr.function()
        out = np.asarray(f.map(a.shape[0])(a.T)).T.reshape(a.shape[0], -1)
    roots = out[:, :4] + 1j * out[:, 4:8]
    bad = out[:, 8] == 0
    if bad.any():
        roots[bad] = companion_roots(a[bad])
    return roots


def companion_roots(a: NDArray) -> NDArray[np.complex128]:
    """Roots of the polynomial of each row of ``a`` (lowest power first), by LAPACK.

    The eigenvalues of the companion matrices; ``a`` has shape (n, d + 1)
    with ``a[:, d]`` nonzero, the result shape (n, d).
    """
    n, d = a.shape[0], a.shape[1] - 1
    C = np.zeros((n, d, d))
    C[:, 1:, :-1] = np.eye(d - 1)
    C[:, :, -1] = -a[:, :-1] / a[:, -1, None]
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
    s = roots(lin, v)
    return s, vectors(lin, v, s)


def roots(lin: Linearized, v: NDArray) -> NDArray[np.complex128]:
    """Eigenvalues (n, 4) of one bicycle at speeds ``v``, unordered."""
    return quartic_roots(characteristic_at(lin.coefficients, v))


def vectors(lin: Linearized, v: NDArray, s: NDArray) -> NDArray[np.complex128]:
    """Eigenvectors (n, 4, 4) of the eigenvalues ``s`` (n, 4) at speeds ``v``.

    ``[q, s q]`` with ``q`` spanning the null space of the 2x2 matrix
    ``M s**2 + v C1 s + g K0 + v**2 K2``, with unit norm.
    """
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
    return np.concatenate([q, s[:, None, :] * q], axis=1)
