"""The roots of a real quartic as one CasADi expression, for compiling to C.

For ``a0 + a1 s + a2 s**2 + a3 s**3 + a4 s**4`` (the characteristic
polynomial at one speed) :func:`function` gives the four roots in closed
form by Ferrari's method in real arithmetic: the depressed quartic
``y**4 + p y**2 + q y + r`` (``s = y - a3 / (4 a4)``) factors into two real
quadratics ``y**2 +- w y + c`` with ``w = sqrt(2 m)`` and ``m`` the largest
real root of the resolvent cubic ``m**3 + p m**2 + (p**2/4 - r) m - q**2/8``
(trigonometric form for three real roots, Cardano's otherwise, then Newton
steps); each quadratic gives two real roots or a complex pair. Each root is
polished by Newton's method on the quartic (complex arithmetic written in
real and imaginary parts), and the roots are checked against the
coefficients by Vieta's formulas to :data:`CHECK_RTOL`: the last output is 1
where they pass, else 0, and :mod:`bikecore.quartic` recomputes those rows
with LAPACK. Outputs: the real parts of the four roots, their imaginary
parts, the check.
"""

from __future__ import annotations

import functools
from typing import Any

import casadi as ca

#: Length of the output: 4 real parts, 4 imaginary parts, the check.
N_OUTPUTS = 9

#: Relative tolerance of the check against the coefficients.
CHECK_RTOL = 1e-10

Complex = tuple[Any, Any]


def _mul(x: Complex, y: Complex) -> Complex:
    return x[0] * y[0] - x[1] * y[1], x[0] * y[1] + x[1] * y[0]


def _add(x: Complex, y: Complex) -> Complex:
    return x[0] + y[0], x[1] + y[1]


def _cubic_largest_root(A: Any, B: Any, C: Any) -> Any:
    """The largest real root of ``x**3 + A x**2 + B x + C`` (real coefficients)."""
    P = B - A * A / 3
    Q = 2 * A * A * A / 27 - A * B / 3 + C
    disc = Q * Q / 4 + P * P * P / 27
    # One real root (Cardano, without cancellation) ...
    big = -Q / 2 - ca.if_else(Q >= 0, 1, -1) * ca.sqrt(ca.fmax(disc, 0))
    u = ca.sign(big) * ca.power(ca.fabs(big), 1.0 / 3.0)
    one = u - P / (3 * ca.if_else(u != 0, u, 1))
    # ... or three (the trigonometric form; the largest is k = 0).
    R = ca.sqrt(ca.fmax(-P / 3, 0))
    cosine = ca.fmin(ca.fmax(-Q / (2 * ca.if_else(R != 0, R * R * R, 1)), -1), 1)
    three = 2 * R * ca.cos(ca.acos(cosine) / 3)
    x = ca.if_else(disc > 0, one, three) - A / 3
    for _ in range(2):  # Newton on the cubic
        f = ((x + A) * x + B) * x + C
        df = (3 * x + 2 * A) * x + B
        x = x - ca.if_else(df != 0, f / ca.if_else(df != 0, df, 1), 0)
    return x


def _closed_form(a: list[Any]) -> list[Complex]:
    """The four roots by Ferrari's method, unpolished."""
    b, c, d, e = (a[k] / a[4] for k in (3, 2, 1, 0))
    p = c - 3 * b * b / 8
    q = d - b * c / 2 + b * b * b / 8
    r = e - b * d / 4 + b * b * c / 16 - 3 * b * b * b * b / 256
    m = _cubic_largest_root(p, p * p / 4 - r, -(q * q) / 8)
    w = ca.sqrt(ca.fmax(2 * m, 0))
    roots: list[Complex] = []
    for s1 in (1.0, -1.0):
        D = -(2 * p + 2 * m + s1 * 2 * q / w)
        sq = ca.sqrt(ca.fabs(D))
        real = D >= 0
        for s2 in (1.0, -1.0):
            re = ca.if_else(real, (s1 * w + s2 * sq) / 2, s1 * w / 2) - b / 4
            im = ca.if_else(real, 0, s2 * sq / 2)
            roots.append((re, im))
    return roots


def _polish(a: list[Any], s: Complex) -> Complex:
    """Two Newton steps on the quartic, skipped where they would not help."""
    for _ in range(2):
        f: Complex = (a[4], 0)
        df: Complex = (4 * a[4], 0)
        for k in (3, 2, 1):
            f = _add(_mul(f, s), (a[k], 0))
            df = _add(_mul(df, s), (k * a[k], 0))
        f = _add(_mul(f, s), (a[0], 0))
        den = df[0] * df[0] + df[1] * df[1]
        safe = ca.if_else(den > 0, den, 1)
        step = ((f[0] * df[0] + f[1] * df[1]) / safe, (f[1] * df[0] - f[0] * df[1]) / safe)
        # |step| < 1e-3 (1 + |s|), in squares (within a factor of 2).
        size2 = step[0] * step[0] + step[1] * step[1]
        ok = ca.logic_and(ca.logic_and(den > 0, size2 < 1e-6 * (1 + s[0] * s[0] + s[1] * s[1])),
                          size2 < ca.inf)
        s = (ca.if_else(ok, s[0] - step[0], s[0]), ca.if_else(ok, s[1] - step[1], s[1]))
    return s


def _elementary(s: list[Complex]) -> list[Complex]:
    """The elementary symmetric functions e1..e4 of the four roots."""
    e: list[Complex] = [(1.0, 0.0), (0.0, 0.0), (0.0, 0.0), (0.0, 0.0), (0.0, 0.0)]
    for root in s:
        for k in range(4, 0, -1):
            e[k] = _add(e[k], _mul(e[k - 1], root))
    return e[1:]


def _reproduces(a: list[Any], s: list[Complex]) -> Any:
    """Whether the roots give back the coefficients (Vieta), to CHECK_RTOL."""
    got = _elementary(s)
    want = [-a[3] / a[4], a[2] / a[4], -a[1] / a[4], a[0] / a[4]]
    # The scale of each symmetric function: the same sums of products of
    # |Re s| + |Im s| + 1 (at least |s| + 1); compared in squares.
    mono = [(ca.fabs(x) + ca.fabs(y) + 1, 0) for x, y in s]
    scale = [x for x, _ in _elementary(mono)]
    ok: Any = 1
    for (gr, gi), w, sc in zip(got, want, scale):
        err2 = (gr - w) * (gr - w) + gi * gi
        ok = ca.logic_and(ok, err2 <= (CHECK_RTOL * sc) * (CHECK_RTOL * sc))
    return ok


@functools.cache
def function() -> ca.Function:
    """CasADi Function ``a -> out``: the roots of ``sum(a[k] s**k)``, and the check."""
    a_sym = ca.SX.sym("a", 5)
    a = [a_sym[k] for k in range(5)]
    roots = [_polish(a, s) for s in _closed_form(a)]
    out = [s[0] for s in roots] + [s[1] for s in roots] + [_reproduces(a, roots)]
    assert len(out) == N_OUTPUTS
    return ca.Function("quartic_roots", [a_sym], [ca.vertcat(*out)], ["a"], ["out"])


__all__ = ["CHECK_RTOL", "N_OUTPUTS", "function"]
