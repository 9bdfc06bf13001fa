"""Polynomial algebra for the rider's loops, written once for numbers and CasADi.

A polynomial in the Laplace variable ``s`` is a list of coefficients in
ascending powers, ``[a0, a1, a2, ...]`` for ``a0 + a1 s + a2 s**2 + ...``.
The coefficients may be floats, NumPy arrays or CasADi ``SX`` expressions:
every function here uses only ``+``, ``-`` and ``*``, so the same code builds
the loops' characteristic polynomials for a number and for the exact
derivatives of :mod:`bikecore.rider.derivatives`. A polynomial is
evaluated at a complex ``s = re + j im`` on real pairs (CasADi has no
complex numbers).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

#: A polynomial: coefficients in ascending powers of s.
Poly = list[Any]


def add(a: Sequence[Any], b: Sequence[Any]) -> Poly:
    """``a + b``."""
    n = max(len(a), len(b))
    return [(a[i] if i < len(a) else 0) + (b[i] if i < len(b) else 0) for i in range(n)]


def scale(a: Sequence[Any], k: Any) -> Poly:
    """``k a`` for a scalar ``k``."""
    return [k * x for x in a]


def mul(a: Sequence[Any], b: Sequence[Any]) -> Poly:
    """``a b``."""
    out: Poly = [0] * (len(a) + len(b) - 1)
    for i, x in enumerate(a):
        for j, y in enumerate(b):
            out[i + j] = out[i + j] + x * y
    return out


def times_s(a: Sequence[Any], power: int = 1) -> Poly:
    """``s**power a``."""
    return [0] * power + list(a)


def evaluate(a: Sequence[Any], re: Any, im: Any) -> tuple[Any, Any]:
    """Real and imaginary parts of ``a(re + j im)``, by Horner's rule on pairs."""
    out_re: Any = 0
    out_im: Any = 0
    for coeff in reversed(a):
        out_re, out_im = out_re * re - out_im * im + coeff, out_re * im + out_im * re
    return out_re, out_im


def on_axis(a: Sequence[Any], omega: Any) -> tuple[Any, Any]:
    """Real and imaginary parts of ``a(j omega)``."""
    return evaluate(a, 0 * omega, omega)


def array(a: Sequence[Any]) -> NDArray[np.float64]:
    """The numeric coefficients of ``a`` as a float array (ascending powers)."""
    return np.array([float(x) for x in a])


def squared_magnitude_in_x(a: NDArray[np.float64], scale_omega: float = 1.0
                           ) -> NDArray[np.float64]:
    """Coefficients in ``x = (omega / scale_omega)**2`` of ``|a(j omega)|**2``.

    For real coefficients ``a(j w) = E(w) + j O(w)`` with ``E`` the even and
    ``O`` the odd powers, and ``E**2 + O**2`` is a polynomial in ``w**2``.
    """
    k = np.arange(a.size)
    signed = a * scale_omega ** k * np.where(k % 4 < 2, 1.0, -1.0)
    even = np.where(k % 2 == 0, signed, 0.0)
    odd = np.where(k % 2 == 1, signed, 0.0)
    square: NDArray[np.float64] = np.polynomial.polynomial.polyadd(
        np.polynomial.polynomial.polymul(even, even),
        np.polynomial.polynomial.polymul(odd, odd))
    return np.asarray(square[::2], dtype=float)

