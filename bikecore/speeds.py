"""Critical speeds, exactly, from the characteristic polynomial.

The eigenvalues ``s`` at forward speed ``v`` are the roots of

    P(s, v) = det(M s**2 + v C1 s + g K0 + v**2 K2)
            = a4 s**4 + a3(v) s**3 + a2(v) s**2 + a1(v) s + a0(v),

where ``a4`` is constant, ``a3`` and ``a1`` are odd and ``a2`` and ``a0``
even polynomials in ``v``. Every critical speed is a root of a polynomial in
``V = v**2``, found without scanning a speed grid and then polished by
Newton's method:

* a real eigenvalue crosses zero where ``a0 = 0`` (quadratic in V);
* a complex pair crosses the imaginary axis (a Hopf bifurcation, such as the
  weave speed) where the Hurwitz determinant
  ``a3 a2 a1 - a4 a1**2 - a0 a3**2`` vanishes (``v**2`` times a quadratic
  in V) and ``a1 / a3 > 0``; the pair is then ``+-i sqrt(a1 / a3)``;
* two real eigenvalues meet (and a complex pair is born or dies) where the
  discriminant of P in ``s`` vanishes (degree 6 in V) at a real double root.

Which way an eigenvalue crosses follows from implicit differentiation,
``ds/dv = -P_v / P_s``, and the speed ranges in which every eigenvalue has a
negative real part follow from the crossings. Definitions follow Meijaard et
al. (2007), doi:10.1098/rspa.2007.1857, Section 3 and Table 2.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from bikecore.model import ParameterInput, _one_bicycle, canonical_matrices

#: Speeds above this (m/s) are not reported; no bicycle is ridden there.
MAX_SPEED = 1000.0


@dataclass(frozen=True)
class HopfCrossing:
    """A complex pair crossing the imaginary axis at ``speed``."""

    speed: float  #: m/s
    frequency: float  #: |imaginary part| at the crossing, rad/s
    stabilizing: bool  #: real part goes from positive to negative with speed


@dataclass(frozen=True)
class RealCrossing:
    """A real eigenvalue crossing zero at ``speed``."""

    speed: float  #: m/s
    stabilizing: bool  #: the eigenvalue goes from positive to negative


@dataclass(frozen=True)
class DoubleRoot:
    """Two real eigenvalues meeting at ``eigenvalue`` at ``speed``."""

    speed: float  #: m/s
    eigenvalue: float  #: the double eigenvalue, 1/s
    birth: bool  #: a complex pair exists just above this speed


@dataclass(frozen=True)
class CriticalSpeeds:
    """Critical speeds of one bicycle, in m/s (``None`` where there is none).

    ``weave`` is the lowest speed at which a complex pair becomes stable,
    ``weave_frequency`` its frequency there (rad/s). ``capsize`` is the
    lowest speed above the weave speed (above zero if there is no weave
    speed) at which a real eigenvalue becomes unstable. ``bifurcation`` is
    the last speed at or below the weave speed at which two real eigenvalues
    meet and a complex pair is born (the first such speed if there is no
    weave speed), with ``bifurcation_eigenvalue`` the double eigenvalue.
    ``stable_range`` is the first speed interval in which every eigenvalue
    has a negative real part (its upper end may be ``inf``); all crossings
    and stable intervals are kept, in increasing speed, in the other fields.
    The double roots (and so ``bifurcation``) are found on first use.
    """

    weave: float | None
    weave_frequency: float | None
    capsize: float | None
    stable_range: tuple[float, float] | None
    hopf: tuple[HopfCrossing, ...] = field(default=())
    real: tuple[RealCrossing, ...] = field(default=())
    stable_ranges: tuple[tuple[float, float], ...] = field(default=())
    #: Coefficients of P(s, v), see :func:`characteristic_coefficients`.
    coefficients: NDArray = field(default_factory=lambda: np.zeros((5, 5)),
                                  repr=False, compare=False)

    @functools.cached_property
    def double_roots(self) -> tuple[DoubleRoot, ...]:
        """Speeds where two real eigenvalues meet, in increasing order."""
        P = self.coefficients
        found = (_double_root(P, v) for v in _positive_square_roots(_discriminant_in_V(P)))
        return tuple(d for d in found if d is not None)

    @functools.cached_property
    def _bifurcation(self) -> DoubleRoot | None:
        births = [d for d in self.double_roots if d.birth]
        if self.weave is not None:
            below = [d for d in births if d.speed <= self.weave]
            return below[-1] if below else None
        return births[0] if births else None

    @property
    def bifurcation(self) -> float | None:
        """Speed at which the weave pair is born (m/s)."""
        return None if self._bifurcation is None else self._bifurcation.speed

    @property
    def bifurcation_eigenvalue(self) -> float | None:
        """The double eigenvalue at :attr:`bifurcation` (1/s)."""
        return None if self._bifurcation is None else self._bifurcation.eigenvalue


def characteristic_coefficients(M: NDArray, C1: NDArray, K0: NDArray,
                                K2: NDArray, g: float | NDArray) -> NDArray:
    """Return the coefficients ``P[k, j]`` of ``s**k v**j`` in P(s, v).

    Parameters
    ----------
    M, C1, K0, K2 : numpy.ndarray
        Canonical matrices, shape (2, 2) or (n, 2, 2).
    g : float or numpy.ndarray
        Gravity, m/s**2, scalar or shape (n,).

    Returns
    -------
    numpy.ndarray
        Shape (5, 5) or (n, 5, 5).
    """
    G = np.asarray(g, dtype=float)[..., None, None] * K0

    def det(A: NDArray) -> NDArray:
        return A[..., 0, 0] * A[..., 1, 1] - A[..., 0, 1] * A[..., 1, 0]

    def mixed(A: NDArray, B: NDArray) -> NDArray:
        # det(A + B) - det(A) - det(B)
        return (A[..., 0, 0] * B[..., 1, 1] + B[..., 0, 0] * A[..., 1, 1]
                - A[..., 0, 1] * B[..., 1, 0] - B[..., 0, 1] * A[..., 1, 0])

    shape = np.broadcast_shapes(M.shape, C1.shape, K0.shape, K2.shape)[:-2]
    P = np.zeros(shape + (5, 5))
    # det(M s^2 + v C1 s + G + v^2 K2), collected by powers of s and v.
    P[..., 4, 0] = det(M)
    P[..., 3, 1] = mixed(M, C1)
    P[..., 2, 0] = mixed(M, G)
    P[..., 2, 2] = mixed(M, K2) + det(C1)
    P[..., 1, 1] = mixed(C1, G)
    P[..., 1, 3] = mixed(C1, K2)
    P[..., 0, 0] = det(G)
    P[..., 0, 2] = mixed(G, K2)
    P[..., 0, 4] = det(K2)
    return P


def _poly_value(P: NDArray, s: complex, v: float) -> tuple[complex, complex, complex, complex]:
    """P, dP/ds, dP/dv and d2P/ds2 at (s, v)."""
    a = [sum(P[k, j] * v**j for j in range(5)) for k in range(5)]
    da = [sum(j * P[k, j] * v ** (j - 1) for j in range(1, 5)) for k in range(5)]
    val = (((a[4] * s + a[3]) * s + a[2]) * s + a[1]) * s + a[0]
    ds = ((4 * a[4] * s + 3 * a[3]) * s + 2 * a[2]) * s + a[1]
    dv = (((da[4] * s + da[3]) * s + da[2]) * s + da[1]) * s + da[0]
    dss = (12 * a[4] * s + 6 * a[3]) * s + 2 * a[2]
    return val, ds, dv, dss


def _quadratic_roots(c0: float, c1: float, c2: float) -> list[float]:
    """Real roots of c0 + c1 x + c2 x**2, without cancellation."""
    if c2 == 0:
        return [] if c1 == 0 else [-c0 / c1]
    disc = c1 * c1 - 4 * c2 * c0
    if disc < 0:
        return []
    q = -0.5 * (c1 + math.copysign(math.sqrt(disc), c1))
    if q == 0:
        return [0.0]
    return [q / c2, c0 / q]


def _positive_square_roots(coeffs_low_to_high, residual=None) -> list[float]:
    """Positive real v with V = v**2 a root of the polynomial in V.

    ``residual(v)`` returns the defining function and its derivative, used
    to polish each root by Newton's method; without it roots are returned
    as found.
    """
    c = [float(x) for x in coeffs_low_to_high]
    while c and c[-1] == 0.0:
        c.pop()
    scale = max((abs(x) for x in c), default=0.0)
    if len(c) < 2 or scale == 0.0:
        return []
    if len(c) <= 3:
        roots = [complex(V) for V in _quadratic_roots(*(c + [0.0] * (3 - len(c))))]
    else:
        roots = list(np.polynomial.polynomial.polyroots(np.array(c) / scale))
    out = []
    for V in roots:
        if abs(V.imag) > 1e-7 * max(1.0, abs(V.real)) or V.real <= 0:
            continue
        v: float | None = math.sqrt(V.real)
        if residual is not None:
            v = _newton_1d(residual, math.sqrt(V.real))
        if v is not None and 0 < v <= MAX_SPEED:
            out.append(float(v))
    return sorted(set(out))


def _newton_1d(f, v: float, steps: int = 30) -> float | None:
    """Polish a root of ``f`` (returning value and derivative) at ``v``."""
    for _ in range(steps):
        val, der = f(v)
        if der == 0 or not math.isfinite(val):
            break
        step = val / der
        v -= step
        if abs(step) <= 1e-15 * max(1.0, abs(v)):
            break
    return v if math.isfinite(v) else None


def _hurwitz(P: NDArray):
    """Hurwitz determinant divided by v**2, and its derivative, as f(v)."""
    a4, a3_, b0, b2, c1, c3 = (float(P[k, j]) for k, j in
                               ((4, 0), (3, 1), (2, 0), (2, 2), (1, 1), (1, 3)))
    d0, d2, d4 = float(P[0, 0]), float(P[0, 2]), float(P[0, 4])
    q2 = a3_ * b2 * c3 - a4 * c3**2 - a3_**2 * d4
    q1 = a3_ * (b0 * c3 + b2 * c1) - 2 * a4 * c1 * c3 - a3_**2 * d2
    q0 = a3_ * b0 * c1 - a4 * c1**2 - a3_**2 * d0

    def f(v: float) -> tuple[float, float]:
        V = v * v
        return q0 + q1 * V + q2 * V * V, (q1 + 2 * q2 * V) * 2 * v

    return [q0, q1, q2], f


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


def critical_speeds(p: ParameterInput) -> CriticalSpeeds:
    """Return the critical speeds of the bicycle ``p``.

    Parameters
    ----------
    p : mapping or array_like
        Benchmark parameters of one bicycle.

    Returns
    -------
    CriticalSpeeds
        Weave and capsize speeds, the weave frequency, the speed where the
        weave pair is born, the self-stable speed range and every crossing.

    Examples
    --------
    >>> import bikecore
    >>> s = critical_speeds(bikecore.benchmark_parameters())
    >>> print(f"{s.weave:.12f} {s.capsize:.12f}")
    4.292382536341 6.024262015388
    """
    vec = _one_bicycle(p)
    M, C1, K0, K2 = canonical_matrices(vec)
    g = vec[3]
    P = characteristic_coefficients(M, C1, K0, K2, g)
    return _from_coefficients(P)


def _from_coefficients(P: NDArray) -> CriticalSpeeds:
    Pl = P.tolist()
    # Real eigenvalue through zero: a0(v) = 0, and ds/dv = -a0'(v) / a1(v).
    d0, d2, d4 = Pl[0][0], Pl[0][2], Pl[0][4]

    def a0_f(v: float) -> tuple[float, float]:
        V = v * v
        return d0 + d2 * V + d4 * V * V, (d2 + 2 * d4 * V) * 2 * v

    real = []
    for v in _positive_square_roots((d0, d2, d4), a0_f):
        a1 = Pl[1][1] * v + Pl[1][3] * v**3
        real.append(RealCrossing(v, bool(a0_f(v)[1] / a1 > 0)))

    # Complex pair through the imaginary axis.
    hq, h_f = _hurwitz(P)
    hopf = []
    for v in _positive_square_roots(hq, h_f):
        w2 = (Pl[1][1] + Pl[1][3] * v * v) / Pl[3][1]
        if not w2 > 0:
            continue  # a real pair +-sigma, not a crossing
        omega = math.sqrt(w2)
        _, ds, dv, _ = _poly_value(P, 1j * omega, v)
        hopf.append(HopfCrossing(v, float(omega), bool((-dv / ds).real < 0)))

    ranges = _stable_ranges(Pl, [c.speed for c in real] + [c.speed for c in hopf])
    weave = next((c for c in hopf if c.stabilizing), None)
    above = weave.speed if weave else 0.0
    capsize = next((c for c in real if not c.stabilizing and c.speed > above), None)
    return CriticalSpeeds(
        weave=weave.speed if weave else None,
        weave_frequency=weave.frequency if weave else None,
        capsize=capsize.speed if capsize else None,
        stable_range=ranges[0] if ranges else None,
        hopf=tuple(hopf), real=tuple(real), stable_ranges=tuple(ranges),
        coefficients=P)


def _double_root(P: NDArray, v0: float) -> DoubleRoot | None:
    """Polish a real double root (s, v) of P near speed v0 by Newton."""
    roots = np.polynomial.polynomial.polyroots(P @ (v0 ** np.arange(5)))
    # The two closest roots are the double root's estimate.
    best = min(((abs(roots[i] - roots[j]), i, j) for i in range(4)
                for j in range(i + 1, 4)), key=lambda t: t[0])
    s = 0.5 * (roots[best[1]] + roots[best[2]])
    if abs(s.imag) > 1e-6 * max(1.0, abs(s)):
        return None  # two complex pairs coinciding
    s, v = s.real, v0
    for _ in range(50):
        val, ds, dv, dss = (complex(x).real for x in _poly_value(P, s, v))
        # d(ds)/dv: derivative of P_s with respect to v
        k = np.arange(5)
        dsv = ((k[1:] * s ** (k[1:] - 1)) @ P[1:, 1:]
               @ (k[1:] * v ** (k[1:] - 1)))
        J = np.array([[ds, dv], [dss, dsv]])
        try:
            step = np.linalg.solve(J, [val, ds])
        except np.linalg.LinAlgError:
            break
        s, v = s - step[0], v - step[1]
        if abs(step[0]) <= 1e-15 * max(1, abs(s)) and abs(step[1]) <= 1e-15 * max(1, abs(v)):
            break
    if not (math.isfinite(v) and 0 < v <= MAX_SPEED and abs(v - v0) < 1e-3 * max(1, v0)):
        return None
    _, _, dv, dss = (complex(x).real for x in _poly_value(P, s, v))
    # Near the double root (s - s0)**2 = -2 P_v (v - v0) / P_ss.
    return DoubleRoot(float(v), float(s), bool(dv / dss > 0))


def _stable_ranges(Pl: list[list[float]], crossings: list[float]) -> list[tuple[float, float]]:
    """Speed intervals in which every eigenvalue has a negative real part."""
    edges = [0.0] + sorted(set(crossings)) + [math.inf]
    out: list[tuple[float, float]] = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        # Stability is constant between crossings: test one speed in each.
        mid = 0.5 * (lo + hi) if math.isfinite(hi) else 2.0 * lo + 1.0
        if _hurwitz_stable([sum(Pl[k][j] * mid**j for j in range(5)) for k in range(5)]):
            if out and out[-1][1] == lo:
                out[-1] = (out[-1][0], hi)
            else:
                out.append((lo, hi))
    return out


def _hurwitz_stable(a: list[float]) -> bool:
    """Routh-Hurwitz: every root of sum(a[k] s**k) has a negative real part."""
    if a[4] < 0:
        a = [-x for x in a]
    a0, a1, a2, a3, a4 = a
    return (a4 > 0 and a3 > 0 and a2 > 0 and a1 > 0 and a0 > 0
            and a3 * a2 - a4 * a1 > 0 and a3 * a2 * a1 - a4 * a1 * a1 - a0 * a3 * a3 > 0)


def critical_speeds_batch(p: NDArray) -> dict[str, NDArray[np.float64]]:
    """Critical speeds of many bicycles at once, vectorized.

    The same definitions as :func:`critical_speeds` (weave: the lowest
    stabilizing Hopf crossing; capsize: the lowest destabilizing real
    crossing above it; the first stable interval), computed for every row
    with array operations and polished by Newton's method. The speed where
    the weave pair is born is not computed here.

    Parameters
    ----------
    p : array_like
        Parameter vectors, shape (n, 26), in :data:`bikecore.PARAMETERS` order.

    Returns
    -------
    dict
        Arrays of shape (n,), NaN where the speed does not exist: ``weave``,
        ``weave_frequency``, ``capsize`` (m/s, rad/s), ``stable_low`` and
        ``stable_high`` (the first stable interval; ``stable_high`` may be
        inf).

    Examples
    --------
    >>> import numpy as np, bikecore
    >>> vec = bikecore.parameter_vector(bikecore.benchmark_parameters())
    >>> out = critical_speeds_batch(np.tile(vec, (3, 1)))
    >>> print(f"{out['weave'][2]:.10f} {out['capsize'][2]:.10f}")
    4.2923825363 6.0242620154
    """
    from bikecore.model import parameter_vector

    vec = parameter_vector(p)
    if vec.ndim == 1:
        vec = vec[None, :]
    M, C1, K0, K2 = canonical_matrices(vec)
    return _batch_from_coefficients(characteristic_coefficients(M, C1, K0, K2, vec[:, 3]))


def _batch_quadratic_V(c0: NDArray, c1: NDArray, c2: NDArray) -> NDArray:
    """Both roots V of c0 + c1 V + c2 V**2 per row (NaN where not real), (n, 2)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        disc = c1 * c1 - 4 * c2 * c0
        sq = np.sqrt(np.where(disc >= 0, disc, np.nan))
        q = -0.5 * (c1 + np.copysign(sq, c1))
        r1 = np.where(c2 != 0, q / c2, -c0 / c1)
        r2 = np.where(c2 != 0, c0 / q, np.nan)
    return np.stack([r1, r2], axis=1)


def _batch_speeds(V: NDArray, f, steps: int = 3) -> NDArray:
    """Positive speeds from roots V, Newton-polished on ``f(v) -> (F, F')``."""
    with np.errstate(invalid="ignore"):
        v = np.sqrt(np.where(V > 0, V, np.nan))
    for _ in range(steps):
        val, der = f(v)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = np.where(der != 0, val / der, 0.0)
        v = v - step
    return np.where((v > 0) & (v <= MAX_SPEED), v, np.nan)


def _batch_from_coefficients(P: NDArray) -> dict[str, NDArray[np.float64]]:
    n = P.shape[0]
    a4, a3_, b0, b2 = P[:, 4, 0], P[:, 3, 1], P[:, 2, 0], P[:, 2, 2]
    c1, c3, d0, d2, d4 = P[:, 1, 1], P[:, 1, 3], P[:, 0, 0], P[:, 0, 2], P[:, 0, 4]

    # Real crossings: a0(V) = 0; stabilizing where a0'(v) / a1(v) > 0.
    def a0_f(v):
        V = v * v
        return (d0[:, None] + d2[:, None] * V + d4[:, None] * V * V,
                (d2[:, None] + 2 * d4[:, None] * V) * 2 * v)

    real_v = _batch_speeds(_batch_quadratic_V(d0, d2, d4), a0_f)
    with np.errstate(invalid="ignore", divide="ignore"):
        a1 = c1[:, None] * real_v + c3[:, None] * real_v**3
        real_stab = a0_f(real_v)[1] / a1 > 0

    # Hopf crossings: the Hurwitz quadratic in V, with a1 / a3 > 0.
    q2 = a3_ * b2 * c3 - a4 * c3**2 - a3_**2 * d4
    q1 = a3_ * (b0 * c3 + b2 * c1) - 2 * a4 * c1 * c3 - a3_**2 * d2
    q0 = a3_ * b0 * c1 - a4 * c1**2 - a3_**2 * d0

    def h_f(v):
        V = v * v
        return (q0[:, None] + q1[:, None] * V + q2[:, None] * V * V,
                (q1[:, None] + 2 * q2[:, None] * V) * 2 * v)

    hopf_v = _batch_speeds(_batch_quadratic_V(q0, q1, q2), h_f)
    with np.errstate(invalid="ignore", divide="ignore"):
        w2 = (c1[:, None] + c3[:, None] * hopf_v**2) / a3_[:, None]
    hopf_v = np.where(w2 > 0, hopf_v, np.nan)
    omega = np.sqrt(np.where(w2 > 0, w2, np.nan))
    # Direction from ds/dv = -P_v / P_s at s = i omega.
    s = 1j * omega
    v = hopf_v

    def coeff(k):
        return sum(P[:, k, j, None] * v**j for j in range(5))

    def dcoeff(k):
        return sum(j * P[:, k, j, None] * v ** (j - 1) for j in range(1, 5))

    with np.errstate(invalid="ignore", divide="ignore"):
        a = [coeff(k) for k in range(5)]
        da = [dcoeff(k) for k in range(5)]
        Ps = ((4 * a[4] * s + 3 * a[3]) * s + 2 * a[2]) * s + a[1]
        Pv = (((da[4] * s + da[3]) * s + da[2]) * s + da[1]) * s + da[0]
        hopf_stab = (-Pv / Ps).real < 0

    big = np.inf
    weave_v = np.where(hopf_stab & np.isfinite(hopf_v), hopf_v, big).min(axis=1)
    has_weave = np.isfinite(weave_v)
    pick = np.argmin(np.where(hopf_stab & np.isfinite(hopf_v), hopf_v, big), axis=1)
    freq = np.where(has_weave, omega[np.arange(n), pick], np.nan)
    floor = np.where(has_weave, weave_v, 0.0)
    cap_ok = (~real_stab) & np.isfinite(real_v) & (real_v > floor[:, None])
    capsize = np.where(cap_ok, real_v, big).min(axis=1)

    # First stable interval: stability is constant between crossings.
    edges = np.concatenate([np.zeros((n, 1)), real_v, hopf_v], axis=1)
    edges = np.sort(np.where(np.isfinite(edges), edges, np.inf), axis=1)
    uppers = np.concatenate([edges[:, 1:], np.full((n, 1), np.inf)], axis=1)
    lows = np.full(n, np.nan)
    highs = np.full(n, np.nan)
    for k in range(edges.shape[1]):
        lo, hi = edges[:, k], uppers[:, k]
        valid = np.isfinite(lo) & (hi > lo)
        mid = np.where(np.isfinite(hi), 0.5 * (lo + hi), 2.0 * lo + 1.0)
        stable = valid & _batch_hurwitz_stable(P, mid) & np.isnan(lows)
        lows = np.where(stable, lo, lows)
        highs = np.where(stable, hi, highs)
        # Extend over following stable intervals (crossing where nothing changes).
    # Merge: the interval may continue past its upper edge.
    for k in range(edges.shape[1]):
        lo, hi = edges[:, k], uppers[:, k]
        mid = np.where(np.isfinite(hi), 0.5 * (lo + hi), 2.0 * lo + 1.0)
        cont = (lo == highs) & np.isfinite(lo) & (hi > lo) & _batch_hurwitz_stable(P, mid)
        highs = np.where(cont, hi, highs)
    return {
        "weave": np.where(has_weave, weave_v, np.nan),
        "weave_frequency": freq,
        "capsize": np.where(np.isfinite(capsize), capsize, np.nan),
        "stable_low": lows,
        "stable_high": highs,
    }


def _batch_hurwitz_stable(P: NDArray, v: NDArray) -> NDArray[np.bool_]:
    with np.errstate(invalid="ignore", over="ignore"):
        a = [sum(P[:, k, j] * v**j for j in range(5)) for k in range(5)]
        sign = np.where(a[4] < 0, -1.0, 1.0)
        a0, a1, a2, a3, a4 = (sign * x for x in a)
        return ((a4 > 0) & (a3 > 0) & (a2 > 0) & (a1 > 0) & (a0 > 0)
                & (a3 * a2 - a4 * a1 > 0)
                & (a3 * a2 * a1 - a4 * a1 * a1 - a0 * a3 * a3 > 0))
