"""Speeds where two real eigenvalues of the bicycle meet.

Two real eigenvalues meet (and a complex pair is born or dies, as the weave
pair is at the bifurcation speed of Meijaard et al. (2007),
doi:10.1098/rspa.2007.1857, Table 2) where P(s, v) has a real double root
in ``s``: where the discriminant of P in ``s``, a polynomial of degree 6 in
``V = v**2``, vanishes. Each root of the discriminant is polished as a
double root ``(s, v)`` of ``P = dP/ds = 0`` by Newton's method in both
unknowns; whether a pair is born there follows from the local form
``(s - s0)**2 = -2 P_v (v - v0) / P_ss``.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from bikecore import polynomial
from bikecore.speeds import MAX_SPEED, DoubleRoot


def double_roots(P: NDArray[np.float64]) -> tuple[DoubleRoot, ...]:
    """Real double roots of P(s, v) at positive speeds, in increasing speed.

    ``P`` holds the (5, 5) coefficients of ``s**k v**j`` of one bicycle
    (:func:`bikecore.polynomial.coefficients`).
    """
    found = (_double_root(P, v) for v in _positive_square_roots(_discriminant_in_V(P)))
    return tuple(d for d in found if d is not None)


def _positive_square_roots(coeffs_low_to_high: NDArray) -> list[float]:
    """Positive real v with V = v**2 a root of the polynomial in V."""
    c = [float(x) for x in coeffs_low_to_high]
    while c and c[-1] == 0.0:
        c.pop()
    scale = max((abs(x) for x in c), default=0.0)
    if len(c) < 2 or scale == 0.0:
        return []
    roots = np.polynomial.polynomial.polyroots(np.array(c) / scale)
    out = [math.sqrt(V.real) for V in np.atleast_1d(roots).astype(complex)
           if abs(V.imag) <= 1e-7 * max(1.0, abs(V.real)) and V.real > 0]
    return sorted({v for v in out if 0 < v <= MAX_SPEED})


def _discriminant_in_V(P: NDArray) -> NDArray:
    """Discriminant in s of P(s, v), as coefficients in V = v**2.

    The discriminant of ``a4 s^4 + a3 s^3 + a2 s^2 + a1 s + a0`` is the
    classical 16-term polynomial in the coefficients; each ``a_k`` is here
    a polynomial in v, so the products are convolutions.
    """
    conv = np.convolve
    a0, a1, a2, a3, a4 = (P[k] for k in range(5))
    a00, a11, a22, a33, a44 = (conv(a, a) for a in (a0, a1, a2, a3, a4))
    a20, a21, a31, a32 = conv(a2, a0), conv(a2, a1), conv(a3, a1), conv(a3, a2)

    def prod(*polys: NDArray) -> NDArray:
        out = polys[0]
        for q in polys[1:]:
            out = conv(out, q)
        return out

    terms = [
        (256, (a44, a4, a00, a0)), (-192, (a44, a31, a00)),
        (-128, (a44, a22, a00)), (144, (a44, a20, a11)),
        (-27, (a44, a11, a11)), (144, (a4, a33, a20, a0)),
        (-6, (a4, a33, a11, a0)), (-80, (a4, a32, a21, a0)),
        (18, (a4, a32, a11, a1)), (16, (a4, a22, a22, a0)),
        (-4, (a4, a22, a21, a1)), (-27, (a33, a33, a00)),
        (18, (a33, a3, a21, a0)), (-4, (a33, a3, a11, a1)),
        (-4, (a33, a22, a20)), (1, (a33, a22, a11)),
    ]
    disc = np.zeros(25)
    for coef, polys in terms:
        term = prod(*polys)
        disc[:term.size] += coef * term
    return disc[::2]  # the discriminant is even in v


def _newton_2d(t: polynomial.Terms, s: float, v: float) -> tuple[float, float]:
    """Newton's method on ``P = dP/ds = 0`` in (s, v) from (s, v)."""
    for _ in range(50):
        d = polynomial.derivatives(t, s, v)
        J = np.array([[d["Ps"], d["Pv"]], [d["Pss"], d["Psv"]]])
        try:
            step = np.linalg.solve(J, [d["P"], d["Ps"]])
        except np.linalg.LinAlgError:
            break
        s, v = s - step[0], v - step[1]
        if abs(step[0]) <= 1e-15 * max(1, abs(s)) and abs(step[1]) <= 1e-15 * max(1, abs(v)):
            break
    return s, v


def _double_root(P: NDArray, v0: float) -> DoubleRoot | None:
    """Polish a real double root (s, v) of P near speed v0."""
    roots = np.polynomial.polynomial.polyroots(P @ (v0 ** np.arange(5)))
    # The two closest roots are the double root's estimate.
    best = min(((abs(roots[i] - roots[j]), i, j) for i in range(4)
                for j in range(i + 1, 4)), key=lambda t: t[0])
    s = 0.5 * (roots[best[1]] + roots[best[2]])
    if abs(s.imag) > 1e-6 * max(1.0, abs(s)):
        return None  # two complex pairs coinciding
    t = {k: float(x) for k, x in polynomial.terms_of(P).items()}
    s_, v = _newton_2d(t, float(s.real), v0)
    if not (math.isfinite(v) and 0 < v <= MAX_SPEED and abs(v - v0) < 1e-3 * max(1, v0)):
        return None
    d = polynomial.derivatives(t, s_, v)
    # Near the double root (s - s0)**2 = -2 P_v (v - v0) / P_ss.
    return DoubleRoot(float(v), float(s_), bool(d["Pv"] / d["Pss"] > 0))
