"""The characteristic polynomial of the bicycle and its stability conditions.

The eigenvalues ``s`` at forward speed ``v`` are the roots of

    P(s, v) = det(M s**2 + v C1 s + g K0 + v**2 K2)
            = sum over (k, j) of P[k, j] s**k v**j,

where only the nine coefficients in :data:`TERMS` can be nonzero: ``a4``
is constant, ``a3`` and ``a1`` are odd and ``a2`` and ``a0`` even
polynomials in ``v``. Every function here is written once, with arithmetic
and indexing only, and serves three callers: NumPy arrays of one bicycle or a
stack of many (the critical speeds, the eigen-analysis, sweeps) and CasADi
SX expressions (exact derivatives for sensitivities and design). Definitions
follow Meijaard et al. (2007), doi:10.1098/rspa.2007.1857, Section 3.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from bikecore.parameters.facts import GRAVITY
from bikecore.parameters.kinds import both, where

#: The (power of s, power of v) of every coefficient of P that can be nonzero.
TERMS: tuple[tuple[int, int], ...] = (
    (4, 0), (3, 1), (2, 0), (2, 2), (1, 1), (1, 3), (0, 0), (0, 2), (0, 4))

Terms = dict[tuple[int, int], Any]


def _entry(A: Any, i: int, j: int) -> Any:
    """Entry (i, j) of a 2x2 matrix or of each matrix of a NumPy stack.

    One matrix gives a scalar, whose arithmetic is much cheaper than that
    of a zero-dimensional array.
    """
    return A[..., i, j] if isinstance(A, np.ndarray) and A.ndim > 2 else A[i, j]


def _det(A: Any) -> Any:
    return _entry(A, 0, 0) * _entry(A, 1, 1) - _entry(A, 0, 1) * _entry(A, 1, 0)


def _mixed(A: Any, B: Any) -> Any:
    """``det(A + B) - det(A) - det(B)``."""
    return (_entry(A, 0, 0) * _entry(B, 1, 1) + _entry(B, 0, 0) * _entry(A, 1, 1)
            - _entry(A, 0, 1) * _entry(B, 1, 0) - _entry(B, 0, 1) * _entry(A, 1, 0))


def terms(M: Any, C1: Any, K0: Any, K2: Any, g: Any) -> Terms:
    """The nonzero coefficients ``P[k, j]`` of ``s**k v**j``, by (k, j).

    Parameters
    ----------
    M, C1, K0, K2 : numpy.ndarray or casadi.SX
        Canonical matrices: 2x2, a NumPy stack (n, 2, 2), or 2x2 CasADi SX.
    g : float, numpy.ndarray or casadi.SX
        Gravity, m/s**2 (shape (n,) for a stack).
    """
    if isinstance(K0, np.ndarray):
        G = np.asarray(g, dtype=float)[..., None, None] * K0
    else:
        G = g * K0
    return {
        (4, 0): _det(M), (3, 1): _mixed(M, C1),
        (2, 0): _mixed(M, G), (2, 2): _mixed(M, K2) + _det(C1),
        (1, 1): _mixed(C1, G), (1, 3): _mixed(C1, K2),
        (0, 0): _det(G), (0, 2): _mixed(G, K2), (0, 4): _det(K2),
    }


def coefficients(M: NDArray, C1: NDArray, K0: NDArray, K2: NDArray,
                 g: float | NDArray) -> NDArray[np.float64]:
    """Return the coefficients ``P[k, j]`` of ``s**k v**j`` as an array.

    Parameters
    ----------
    M, C1, K0, K2 : numpy.ndarray
        Canonical matrices, shape (2, 2) or (n, 2, 2).
    g : float or numpy.ndarray
        Gravity, m/s**2, scalar or shape (n,).

    Returns
    -------
    numpy.ndarray
        Shape (5, 5) or (n, 5, 5); zero outside :data:`TERMS`.
    """
    found = terms(M, C1, K0, K2, g)
    shape = np.broadcast_shapes(*(np.shape(x) for x in found.values()))
    P = np.zeros(shape + (5, 5))
    for (k, j), value in found.items():
        P[..., k, j] = value
    return P


def terms_of(P: NDArray) -> Terms:
    """The nonzero coefficients of an array from :func:`coefficients`.

    Scalars for one bicycle's (5, 5) array, arrays for a stack.
    """
    if P.ndim == 2:
        return {(k, j): P[k, j] for k, j in TERMS}
    return {(k, j): P[..., k, j] for k, j in TERMS}


def at_speed(t: Terms, v: Any) -> list[Any]:
    """Coefficients ``[a0, a1, a2, a3, a4]`` of P(s) in powers of s at speed v."""
    V = v * v
    return [t[0, 0] + t[0, 2] * V + t[0, 4] * V * V,
            t[1, 1] * v + t[1, 3] * v * V,
            t[2, 0] + t[2, 2] * V,
            t[3, 1] * v,
            t[4, 0] + 0 * V]


def value(a: list[Any], s: Any) -> Any:
    """P(s) from its coefficients in powers of s (Horner)."""
    return (((a[4] * s + a[3]) * s + a[2]) * s + a[1]) * s + a[0]


def derivatives(t: Terms, s: Any, v: Any) -> dict[str, Any]:
    """P and its partial derivatives at ``(s, v)``: ``P, Ps, Pv, Pss, Psv``.

    ``Ps`` is dP/ds, ``Pv`` dP/dv, ``Pss`` d2P/ds2 and ``Psv`` d2P/ds dv;
    for NumPy arrays (elementwise) or numbers.
    """
    a = at_speed(t, v)
    V = v * v
    # da_k/dv, from the powers of v in each coefficient.
    da = [2 * t[0, 2] * v + 4 * t[0, 4] * v * V, t[1, 1] + 3 * t[1, 3] * V,
          2 * t[2, 2] * v, t[3, 1] + 0 * v, 0 * v]
    return {"P": value(a, s), "Ps": ((4 * a[4] * s + 3 * a[3]) * s + 2 * a[2]) * s + a[1],
            "Pv": value(da, s), "Pss": (12 * a[4] * s + 6 * a[3]) * s + 2 * a[2],
            "Psv": ((4 * da[4] * s + 3 * da[3]) * s + 2 * da[2]) * s + da[1]}


def hopf_stabilizing(t: Terms, omega: Any, v: Any) -> Any:
    """Whether a pair ``+-i omega`` on the imaginary axis at speed ``v`` becomes stable.

    The real part of ``ds/dv = -P_v / P_s`` at ``s = i omega`` is negative
    where ``Re(P_v conj(P_s)) > 0``; written in real arithmetic (with
    ``s**2 = -omega**2``), so that it serves CasADi expressions too.
    """
    a = at_speed(t, v)
    V, W = v * v, omega * omega
    ps_re = a[1] - 3 * a[3] * W
    ps_im = (2 * a[2] - 4 * a[4] * W) * omega
    pv_re = 2 * t[0, 2] * v + 4 * t[0, 4] * v * V - 2 * t[2, 2] * v * W
    pv_im = (t[1, 1] + 3 * t[1, 3] * V - t[3, 1] * W) * omega
    return pv_re * ps_re + pv_im * ps_im > 0


def _times(*polys: list[Any]) -> list[Any]:
    """Product of polynomials given as coefficient lists, lowest power first."""
    out = polys[0]
    for q in polys[1:]:
        prod: list[Any] = [0] * (len(out) + len(q) - 1)
        for i, x in enumerate(out):
            for j, y in enumerate(q):
                if not (isinstance(x, int) and x == 0) and not (isinstance(y, int) and y == 0):
                    prod[i + j] = prod[i + j] + x * y
        out = prod
    return out


def discriminant_in_V(t: Terms) -> list[Any]:
    """The discriminant in ``s`` of P(s, v) as 7 coefficients in ``V = v**2``.

    Two real eigenvalues meet (a complex pair is born or dies) at its
    positive roots. The discriminant of ``a4 s^4 + a3 s^3 + a2 s^2 + a1 s +
    a0`` is the classical 16-term polynomial in the coefficients; here each
    ``a_k`` is a polynomial in ``v``, so the products are of polynomials.
    For numbers or CasADi expressions.
    """
    a = [[t[0, 0], 0, t[0, 2], 0, t[0, 4]], [0, t[1, 1], 0, t[1, 3]], [t[2, 0], 0, t[2, 2]],
         [0, t[3, 1]], [t[4, 0]]]
    a0, a1, a2, a3, a4 = a
    terms = [
        (256, (a4, a4, a4, a0, a0, a0)), (-192, (a4, a4, a3, a1, a0, a0)),
        (-128, (a4, a4, a2, a2, a0, a0)), (144, (a4, a4, a2, a0, a1, a1)),
        (-27, (a4, a4, a1, a1, a1, a1)), (144, (a4, a3, a3, a2, a0, a0)),
        (-6, (a4, a3, a3, a1, a1, a0)), (-80, (a4, a3, a2, a2, a1, a0)),
        (18, (a4, a3, a2, a1, a1, a1)), (16, (a4, a2, a2, a2, a2, a0)),
        (-4, (a4, a2, a2, a2, a1, a1)), (-27, (a3, a3, a3, a3, a0, a0)),
        (18, (a3, a3, a3, a2, a1, a0)), (-4, (a3, a3, a3, a1, a1, a1)),
        (-4, (a3, a3, a2, a2, a2, a0)), (1, (a3, a3, a2, a2, a1, a1)),
    ]
    disc: list[Any] = [0] * 13
    for coef, polys in terms:
        for k, x in enumerate(_times(*polys)):
            if not (isinstance(x, int) and x == 0):
                disc[k] = disc[k] + coef * x
    return disc[::2]  # the discriminant is even in v: degree 6 in V


def hurwitz_determinant(a: list[Any]) -> Any:
    """The Hurwitz determinant ``a3 a2 a1 - a4 a1**2 - a0 a3**2`` of P(s).

    A complex pair crosses the imaginary axis (a Hopf bifurcation, such as
    the weave speed) where it vanishes and ``a1 / a3 > 0``; the pair is then
    ``+-i sqrt(a1 / a3)``.
    """
    a0, a1, a2, a3, a4 = a
    return a3 * a2 * a1 - a4 * a1**2 - a0 * a3**2


def hurwitz_in_V(t: Terms) -> tuple[Any, Any, Any]:
    """``(q0, q1, q2)``: the Hurwitz determinant is ``v**2 (q0 + q1 V + q2 V**2)``.

    With ``V = v**2``; from :func:`hurwitz_determinant` and the powers of
    v in each coefficient.
    """
    a4, a3_, b0, b2 = t[4, 0], t[3, 1], t[2, 0], t[2, 2]
    c1, c3, d0, d2, d4 = t[1, 1], t[1, 3], t[0, 0], t[0, 2], t[0, 4]
    q2 = a3_ * b2 * c3 - a4 * c3**2 - a3_**2 * d4
    q1 = a3_ * (b0 * c3 + b2 * c1) - 2 * a4 * c1 * c3 - a3_**2 * d2
    q0 = a3_ * b0 * c1 - a4 * c1**2 - a3_**2 * d0
    return q0, q1, q2


def characteristic_expressions(p: Any, v: Any) -> list[Any]:
    """CasADi SX coefficients ``[a0, a1, a2, a3, a4]`` of P(s) at speed ``v``.

    ``p`` is the SX parameter vector (in :data:`bikecore.PARAMETERS` order);
    the matrices are the generated ones of ``make derive``.
    """
    # The generated expressions import CasADi, needed only to build expressions.
    from bikecore.generated import whipple

    M, C1, K0, K2 = whipple.canonical_expressions(p)
    return at_speed(terms(M, C1, K0, K2, p[GRAVITY]), v)


def is_stable(a: list[Any]) -> Any:
    """Routh-Hurwitz: whether every root of P(s) has a negative real part.

    ``a`` holds NumPy arrays (or floats) or CasADi expressions
    ``[a0, ..., a4]``; the result is elementwise.
    """
    sign = where(a[4] < 0, -1.0, 1.0)
    a0, a1, a2, a3, a4 = (sign * x for x in a)
    with np.errstate(invalid="ignore", over="ignore"):
        conditions = [a4 > 0, a3 > 0, a2 > 0, a1 > 0, a0 > 0, a3 * a2 - a4 * a1 > 0,
                      hurwitz_determinant([a0, a1, a2, a3, a4]) > 0]
    out = conditions[0]
    for c in conditions[1:]:
        out = both(out, c)
    return out


__all__ = ["TERMS", "at_speed", "characteristic_expressions", "coefficients",
           "derivatives", "discriminant_in_V", "hopf_stabilizing", "hurwitz_determinant",
           "hurwitz_in_V", "is_stable", "terms", "terms_of", "value"]
