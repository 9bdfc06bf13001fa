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
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from bikecore import polynomial, quartic
from bikecore.crossings import MAX_SPEED


@dataclass(frozen=True)
class DoubleRoot:
    """Two real eigenvalues meeting at ``eigenvalue`` at ``speed``."""

    speed: float  #: m/s
    eigenvalue: float  #: the double eigenvalue, 1/s
    birth: bool  #: a complex pair exists just above this speed


def double_roots(P: NDArray[np.float64],
                 discriminant: NDArray[np.float64]) -> tuple[DoubleRoot, ...]:
    """Real double roots of P(s, v) at positive speeds, in increasing speed.

    ``P`` holds the (5, 5) coefficients of ``s**k v**j`` of one bicycle
    (:func:`bikecore.polynomial.coefficients`) and ``discriminant`` the 7
    coefficients in ``V = v**2`` of its discriminant in ``s``
    (:func:`bikecore.polynomial.discriminant_in_V`).
    """
    found = (_double_root(P, v) for v in _positive_square_roots(discriminant))
    return tuple(d for d in found if d is not None)


def _positive_square_roots(coeffs_low_to_high: NDArray) -> list[float]:
    """Positive real v with V = v**2 a root of the polynomial in V."""
    c = [float(x) for x in coeffs_low_to_high]
    scale = max((abs(x) for x in c), default=0.0)
    if scale == 0.0:
        return []
    # Scaled first: a leading coefficient lost beside the others (zero but for
    # round-off, as where the trail is 1e-245 m) is dropped; its roots, beyond
    # 1e300, are no speeds, and dividing by it would overflow.
    c = [x / scale for x in c]
    while c and abs(c[-1]) < 1e-300:
        c.pop()
    if len(c) < 2:
        return []
    roots = quartic.companion_roots(np.array(c)[None, :])[0]
    out = [math.sqrt(V.real) for V in roots
           if abs(V.imag) <= 1e-7 * max(1.0, abs(V.real)) and V.real > 0]
    return sorted({v for v in out if 0 < v <= MAX_SPEED})


def _newton_2d(t: polynomial.Terms, s: float, v: float) -> tuple[float, float]:
    """Newton's method on ``P = dP/ds = 0`` in (s, v) from (s, v)."""
    for _ in range(50):
        d = polynomial.derivatives(t, s, v)
        # The 2x2 Newton system [[Ps, Pv], [Pss, Psv]] step = [P, Ps], by Cramer's rule.
        det = d["Ps"] * d["Psv"] - d["Pv"] * d["Pss"]
        if det == 0 or not math.isfinite(det):
            break
        ds = (d["P"] * d["Psv"] - d["Pv"] * d["Ps"]) / det
        dv = (d["Ps"] * d["Ps"] - d["P"] * d["Pss"]) / det
        s, v = s - ds, v - dv
        if abs(ds) <= 1e-15 * max(1, abs(s)) and abs(dv) <= 1e-15 * max(1, abs(v)):
            break
    return s, v


def _double_root(P: NDArray, v0: float) -> DoubleRoot | None:
    """Polish a real double root (s, v) of P near speed v0."""
    roots = quartic.quartic_roots((P @ (v0 ** np.arange(5)))[None, :])[0]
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


__all__ = ["DoubleRoot", "double_roots"]
