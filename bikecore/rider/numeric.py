"""The rows of :mod:`bikecore.rider.kernel` computed with NumPy, where no C compiler is found.

The same steps as the C, row by row, in the same layout (see
:mod:`bikecore.rider.kernel`): the real roots of the ray polynomials and
of the stationary-point polynomial and the closed loop's poles by
``numpy.polynomial.polynomial.polyroots`` (the companion matrix's
eigenvalues) in place of the Aberth-Ehrlich iteration, the roll-rate pair
followed by the same adaptive predictor-corrector, every placement
polished by the same Newton's method.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.polynomial import polynomial as npoly
from numpy.typing import NDArray

from bikecore.rider.crossover import crossover_gain
from bikecore.rider.gains import ray
from bikecore.rider.loops import Loop
from bikecore.rider.polynomials import squared_magnitude_in_x

_T_START, _T_END = math.log(1e-8), math.log(1e6)


def _damping(s: complex) -> float:
    return -s.real / abs(s)


def _val(a: NDArray[np.float64], s: complex) -> complex:
    return complex(npoly.polyval(s, a))


def _dval(a: NDArray[np.float64], s: complex) -> complex:
    return complex(npoly.polyval(s, npoly.polyder(a)))


def ray_roots(a: NDArray[np.float64], b: NDArray[np.float64], zeta: float
              ) -> list[tuple[float, float]]:
    """``(k, w)`` of every real gain putting a root of ``a + k b`` on the ray, by ``w``."""
    u = ray(zeta)
    cross: NDArray[np.float64] = npoly.polymul(
        a * u ** np.arange(a.size), np.conj(b * u ** np.arange(b.size))).imag[1:]
    cross = np.trim_zeros(cross, "b")
    out = []
    for z in (npoly.polyroots(cross) if cross.size > 1 else []):
        if z.real > 0 and abs(z.imag) <= 1e-9 * abs(z):
            s = z.real * u
            out.append((float((-_val(a, s) / _val(b, s)).real), float(z.real)))
    return sorted(out, key=lambda r: r[1])


def polish(a: NDArray[np.float64], b: NDArray[np.float64], zeta: float,
           k: float, w: float) -> tuple[float, float] | None:
    """Newton's method on ``a(w u) + k b(w u) = 0`` in ``(k, w)``."""
    u = ray(zeta)
    for _ in range(50):
        s = w * u
        fb = _val(b, s)
        f = _val(a, s) + k * fb
        fw = u * (_dval(a, s) + k * _dval(b, s))
        det = fb.real * fw.imag - fw.real * fb.imag
        if det == 0 or not math.isfinite(det):
            return None
        dk = (f.real * fw.imag - fw.real * f.imag) / det
        dw = (fb.real * f.imag - fb.imag * f.real) / det
        k, w = k - dk, w - dw
        if abs(dk) <= 1e-14 * abs(k) and abs(dw) <= 1e-14 * abs(w):
            return k, w
    return None


def _advance(a: NDArray[np.float64], b: NDArray[np.float64], k0: float, s0: complex,
             k1: float) -> complex | None:
    """The root at ``k1`` from the one at ``(k0, s0)``: Euler predictor, Newton corrector."""
    dp = _dval(a, s0) + k0 * _dval(b, s0)
    if dp == 0:
        return None
    pred = s0 - (k1 - k0) * _val(b, s0) / dp
    s = pred
    for _ in range(8):
        d = _dval(a, s) + k1 * _dval(b, s)
        if d == 0:
            return None
        step = (_val(a, s) + k1 * _val(b, s)) / d
        s -= step
        if not (math.isfinite(s.real) and math.isfinite(s.imag)):
            return None
        if abs(step) <= 1e-13 * abs(s):
            move = abs(s - s0)
            if move > 0.05 * abs(s0) or abs(s - pred) > 0.2 * move + 1e-12 * abs(s):
                return None
            return s
    return None


def _locate(a: NDArray[np.float64], b: NDArray[np.float64], zeta: float,
            lo: tuple[float, complex], hi: tuple[float, complex]) -> tuple[float, float] | None:
    """Bisect the damping crossing between ``lo`` and ``hi`` on the path, then polish."""
    (ka, sa), (kb, sb) = lo, hi
    above = _damping(sa) > zeta
    for _ in range(40):
        if abs(kb - ka) <= 1e-9 * abs(kb):
            break
        km = 0.5 * (ka + kb)
        sm = _advance(a, b, ka, sa, km)
        if sm is None:
            break
        if (_damping(sm) > zeta) == above:
            ka, sa = km, sm
        else:
            kb, sb = km, sm
    t = (_damping(sa) - zeta) / (_damping(sa) - _damping(sb))
    return polish(a, b, zeta, ka + t * (kb - ka), abs(sa + t * (sb - sa)))


def follow(a: NDArray[np.float64], b: NDArray[np.float64], start: complex, zeta: float
           ) -> tuple[float, float] | None:
    """Follow the root of ``a + k b`` at ``start`` (k = 0) until its damping is ``zeta``."""
    ds = -_val(b, start) / _dval(a, start)
    r = abs(start)
    dz = (-start.imag ** 2 * ds.real + start.real * start.imag * ds.imag) / r ** 3
    sign = 1.0 if (zeta - _damping(start)) * dz > 0 else -1.0
    above = _damping(start) > zeta
    t, h, k, s, first = _T_START, 0.05, 0.0, start, True
    while True:
        t1 = t if first else min(t + h, _T_END)
        k1 = sign * math.exp(t1)
        s1 = _advance(a, b, k, s, k1)
        if s1 is None:
            h *= 0.5
            if first or h < 1e-9:
                return None
            continue
        if abs(s1.imag) <= 1e-9 * abs(s1):
            return None
        if (_damping(s1) > zeta) != above:
            return _locate(a, b, zeta, (k, s), (k1, s1))
        if t1 >= _T_END:
            return None
        if not first:
            h = min(1.5 * h, 0.5)
        t, k, s, first = t1, k1, s1, False


def _magnitude2(a: NDArray[np.float64], scale: float) -> NDArray[np.float64]:
    """Coefficients in ``x = (omega/scale)**2`` of ``|a(j omega)|**2``, trailing zeros off."""
    return np.asarray(npoly.polytrim(squared_magnitude_in_x(a, scale), 0.0), dtype=float)


def _log_slope(num: NDArray[np.float64], den: NDArray[np.float64], w: float) -> float:
    s = 1j * w
    return float(2 * np.real(1j * (_dval(num, s) / _val(num, s) - _dval(den, s) / _val(den, s))))


def stationary_frequencies(num: NDArray[np.float64], den: NDArray[np.float64], scale: float
                           ) -> list[float]:
    """The frequencies > 0 where ``|num/den (j omega)|`` is stationary, rad/s.

    The real positive roots, in ``x = (omega/scale)**2``, of the numerator of
    the derivative of ``|num|**2 / |den|**2``.
    """
    n2, d2 = _magnitude2(num, scale), _magnitude2(den, scale)
    cross = npoly.polysub(npoly.polymul(npoly.polyder(n2), d2),
                          npoly.polymul(n2, npoly.polyder(d2)))
    cross = np.trim_zeros(cross / np.max(np.abs(cross)), "b")
    roots = npoly.polyroots(cross) if cross.size > 1 else np.array([])
    return [scale * math.sqrt(z.real) for z in roots
            if z.real > 0 and abs(z.imag) <= 1e-7 * abs(z)]


def local_maxima(num: NDArray[np.float64], den: NDArray[np.float64], scale: float
                 ) -> list[float]:
    """The frequencies of the local maxima of ``|num/den (j omega)|`` over omega > 0, rad/s."""
    def size(w: float) -> float:
        return abs(_val(num, 1j * w) / _val(den, 1j * w))

    return [w for w in stationary_frequencies(num, den, scale)
            if size(w) >= max(size(w * (1 - 1e-5)), size(w * (1 + 1e-5)))]


def peak_row(row: NDArray[np.float64]) -> NDArray[np.float64]:
    """``[peak, frequency]`` of the HQM transfer of a peak row (numerator 4, denominator 9)."""
    num, den, scale = row[:4], row[4:13], float(row[13])
    candidates = [0.0, *stationary_frequencies(num, den, scale)]
    values = [abs(_val(num, 1j * w) / _val(den, 1j * w)) for w in candidates]
    best = candidates[int(np.argmax(values))]
    for _ in range(20 if best > 0 else 0):
        h = 1e-6 * max(best, 1.0)
        g = _log_slope(num, den, best)
        dg = (_log_slope(num, den, best + h) - _log_slope(num, den, best - h)) / (2 * h)
        if dg == 0:
            break
        best -= g / dg
        if abs(g / dg) <= 1e-13 * max(best, 1.0):
            break
    return np.array([abs(_val(num, 1j * best) / _val(den, 1j * best)), best])


def _gain(num: NDArray[np.float64], den: NDArray[np.float64], omega: float) -> float:
    return float(crossover_gain(Loop(list(num), list(den)), omega))


def _put(out: NDArray[np.float64], at: int, roots: list[tuple[float, float]]) -> None:
    out[at] = len(roots)
    for i, (k, w) in enumerate(roots[:8]):
        out[at + 1 + 2 * i], out[at + 2 + 2 * i] = k, w


class _Plant:
    """The plant's polynomials of one input row (ascending powers of s)."""

    def __init__(self, row: NDArray[np.float64]) -> None:
        m = row[:16].reshape(4, 2, 2)
        g, v, self.w, c, cl = row[16:21]
        h = [[np.array([g * m[2][i, j] + v * v * m[3][i, j], v * m[1][i, j], m[0][i, j]])
              for j in range(2)] for i in range(2)]
        self.den = npoly.polysub(npoly.polymul(h[0][0], h[1][1]), npoly.polymul(h[0][1], h[1][0]))
        self.lean, self.steer = -h[0][1], h[0][0]
        self.heading = np.array([cl * v, cl * c])
        self.lateral = np.array([cl * v * v, cl * v * (c + self.w)])


def _outer(p: _Plant, k: NDArray[np.float64], a2: NDArray[np.float64],
           b2: NDArray[np.float64], out: NDArray[np.float64]) -> None:
    """Outer gains, peak and poles into ``out`` from the inner gains ``k[:2]``."""
    k1, k2, n0, wc, fn, fd, scale = k[0], k[1], k[2], k[3:6], k[6], k[7:10], k[10]
    p2 = npoly.polyadd(a2, k2 * b2)
    roll = p.lean * (k1 * k2 * n0)
    k_roll = _gain(roll, p2, wc[0])
    p3 = npoly.polyadd(p2, k_roll * roll)
    head = npoly.polymul(p.heading, p.steer) * (k1 * k2 * n0 * k_roll)
    hd = np.concatenate([[0.0], p3 * p.w])
    k_head = _gain(head, hd, wc[1])
    lat = npoly.polymul(p.lateral, p.steer) * (k1 * k2 * n0 * k_roll * k_head)
    ld = np.concatenate([[0.0], npoly.polyadd(hd, k_head * head)])
    k_lat = _gain(lat, ld, wc[2])
    out[1:6] = k1, k2, k_roll, k_head, k_lat
    rate = npoly.polyadd(np.concatenate([[0.0], p.lean]) * k2, p.steer)
    row = np.concatenate([rate * fn * (k1 * n0), npoly.polymul(p3, fd), [scale]])
    out[10:12] = peak_row(row)
    poles = npoly.polyroots(npoly.polyadd(ld, k_lat * lat))
    out[12:28:2], out[13:28:2] = poles.real, poles.imag


def handling_row(row: NDArray[np.float64]) -> NDArray[np.float64]:
    """One output row of :mod:`bikecore.rider.kernel` from one input row."""
    out = np.full(62, np.nan)
    _put(out, 28, [])
    _put(out, 45, [])
    p = _Plant(row)
    z1, z2, n0 = row[21:24]
    a = npoly.polymul(p.den, row[24:27])
    b = p.steer * n0
    roots = ray_roots(a, b, z1)
    _put(out, 28, roots)
    out[0] = 1
    if not roots:
        return out
    positive = [r for r in roots if r[0] > 0]
    best = max(positive) if positive else min(roots, key=lambda r: abs(r[0]))
    steer = polish(a, b, z1, *best)
    out[0] = 2
    if steer is None:
        return out
    a2 = npoly.polyadd(a, steer[0] * b)
    b2 = np.concatenate([[0.0], p.lean]) * (steer[0] * n0)
    rate = follow(a2, b2, steer[1] * ray(z1), z2)
    out[0] = 3
    if rate is None:
        return out
    _put(out, 45, ray_roots(a2, b2, z2))
    out[6:10] = *steer, *rate
    _outer(p, np.array([steer[0], rate[0], n0, *row[27:35]]), a2, b2, out)
    out[0] = 0
    return out
