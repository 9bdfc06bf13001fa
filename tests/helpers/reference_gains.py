"""The rider model's gains, exact HQM peak and poles as bikecore computed them in NumPy.

An independent re-implementation for the tests of the compiled rider
(:mod:`bikecore.rider.kernel`): the steer gain from the real roots of the
ray polynomial by ``numpy.polynomial.polynomial.polyroots``, the roll-rate
gain by following the pair over 1401 geometric steps of ``|k|`` from 1e-8
to 1e6 with a ``polyroots`` at each, the peak from the companion-matrix roots
of the stationary-point polynomial, the poles from those of ``P5``. It uses
only the loop polynomials of :mod:`bikecore.rider.loops`.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.polynomial import polynomial as npoly
from numpy.typing import NDArray

from bikecore.model import one_bicycle
from bikecore.rider import loops
from bikecore.rider.gains import (
    ROLL_RATE_DAMPING,
    STEER_DAMPING,
    PolePlacement,
    outer_gains,
    ray,
)
from bikecore.rider.hqm import OMEGA_SCALE, Peak, hqm, metric_transfer
from bikecore.rider.plant import Plant, plant
from bikecore.rider.polynomials import array, squared_magnitude_in_x

_OMEGA_SCALE = OMEGA_SCALE

#: The continuation's gains: |k| from 1e-8 to 1e6 in 1401 geometric steps.
_STEPS = np.logspace(-8.0, 6.0, 1401)


def ray_roots(a: NDArray[np.float64], b: NDArray[np.float64], zeta: float
              ) -> list[PolePlacement]:
    """Every real gain ``k`` for which ``a + k b`` has a root of damping ``zeta``.

    Sorted by frequency; found as the positive real roots of
    ``Im(a(w u) conj(b(w u))) / w``, a real polynomial in ``w``.
    """
    u = ray(zeta)
    au = a * u ** np.arange(a.size)
    bu = np.conj(b * u ** np.arange(b.size))
    cross: NDArray[np.float64] = npoly.polymul(au, bu).imag[1:]
    out = []
    for root in npoly.polyroots(np.trim_zeros(cross, "b")):
        if root.real > 0 and abs(root.imag) <= 1e-9 * abs(root):
            s = root.real * u
            k = -npoly.polyval(s, a) / npoly.polyval(s, b)
            out.append(PolePlacement(float(k.real), float(root.real)))
    return sorted(out, key=lambda r: r.frequency)


def _damping(s: complex) -> float:
    return -s.real / abs(s)


def _direction(a: NDArray[np.float64], b: NDArray[np.float64], start: complex,
               zeta: float) -> float:
    """The sign of k in which the damping of the root at ``start`` moves toward ``zeta``."""
    ds = -npoly.polyval(start, b) / npoly.polyval(start, npoly.polyder(a))
    r = abs(start)
    dzeta = (-start.imag ** 2 * ds.real + start.real * start.imag * ds.imag) / r ** 3
    return 1.0 if (zeta - _damping(start)) * dzeta > 0 else -1.0


def _polish(a: NDArray[np.float64], b: NDArray[np.float64], zeta: float,
            k: float, omega: float) -> PolePlacement | None:
    """Newton's method on ``a(w u) + k b(w u) = 0`` in ``(k, w)``."""
    u = ray(zeta)
    da, db = npoly.polyder(a), npoly.polyder(b)
    for _ in range(50):
        s = omega * u
        f = npoly.polyval(s, a) + k * npoly.polyval(s, b)
        fk = npoly.polyval(s, b)
        fw = u * (npoly.polyval(s, da) + k * npoly.polyval(s, db))
        jac = np.array([[fk.real, fw.real], [fk.imag, fw.imag]])
        try:
            step = np.linalg.solve(jac, [f.real, f.imag])
        except np.linalg.LinAlgError:
            return None
        k, omega = k - step[0], omega - step[1]
        if abs(step[0]) <= 1e-14 * abs(k) and abs(step[1]) <= 1e-14 * abs(omega):
            return PolePlacement(float(k), float(omega))
    return None


def follow(a: NDArray[np.float64], b: NDArray[np.float64], start: complex,
           zeta: float, sign: float | None = None) -> PolePlacement | None:
    """Follow the root of ``a + k b`` at ``start`` (k = 0) until its damping is ``zeta``.

    ``k`` moves away from 0 with the sign ``sign``, by default the direction
    in which the damping moves toward ``zeta``; the first crossing is
    polished by :func:`_polish`. None if the root reaches the real axis or
    ``|k| = 1e6`` first.
    """
    if sign is None:
        sign = _direction(a, b, start, zeta)
    above = _damping(start) > zeta
    prev_s, prev_k = start, 0.0
    for k in sign * _STEPS:
        roots = npoly.polyroots(npoly.polyadd(a, k * b))
        s = complex(roots[np.argmin(np.abs(roots - prev_s))])
        if abs(s.imag) <= 1e-9 * abs(s):
            return None
        if (_damping(s) > zeta) != above:
            t = (_damping(prev_s) - zeta) / (_damping(prev_s) - _damping(s))
            k0 = prev_k + t * (k - prev_k)
            return _polish(a, b, zeta, k0, abs(prev_s + t * (s - prev_s)))
        prev_s, prev_k = s, k
    return None


def inner_gains(plant: Plant) -> dict[str, Any] | None:
    """The steer and roll-rate gains of the plant, or None where no branch reaches its ray."""
    a, b = (array(x) for x in loops.steer_parts(plant))
    steer_roots = ray_roots(a, b, STEER_DAMPING)
    positive = [r for r in steer_roots if r.gain > 0]
    if positive:
        best = max(positive, key=lambda r: r.gain)
    elif steer_roots:
        best = min(steer_roots, key=lambda r: abs(r.gain))
    else:
        return None
    steer = _polish(a, b, STEER_DAMPING, best.gain, best.frequency)
    if steer is None:
        return None
    a2, b2 = (array(x) for x in loops.roll_rate_parts(plant, steer.gain))
    roll_rate = follow(a2, b2, steer.pole(STEER_DAMPING), ROLL_RATE_DAMPING)
    if roll_rate is None:
        return None
    return {"steer": steer, "roll_rate": roll_rate, "steer_roots": steer_roots,
            "roll_rate_roots": ray_roots(a2, b2, ROLL_RATE_DAMPING)}



def _stationary_frequencies(num: NDArray[np.float64], den: NDArray[np.float64]
                            ) -> NDArray[np.float64]:
    """Every omega >= 0 where d|num/den|**2/d omega = 0, from one polynomial in x."""
    n2 = npoly.polytrim(_mag2(num), 0.0)
    d2 = npoly.polytrim(_mag2(den), 0.0)
    cross = npoly.polysub(npoly.polymul(npoly.polyder(n2), d2),
                          npoly.polymul(n2, npoly.polyder(d2)))
    cross = cross / np.max(np.abs(cross))
    trimmed = np.trim_zeros(cross, "b")
    roots: list[complex] = list(npoly.polyroots(trimmed)) if trimmed.size > 1 else []
    xs = [r.real for r in roots if r.real > 0 and abs(r.imag) <= 1e-7 * abs(r)]
    return _OMEGA_SCALE * np.sqrt(np.array([0.0, *xs]))


def _mag2(a: NDArray[np.float64]) -> NDArray[np.float64]:
    return squared_magnitude_in_x(a, _OMEGA_SCALE)


def _log_slope(num: NDArray[np.float64], den: NDArray[np.float64], omega: float
               ) -> tuple[float, float]:
    """``g = d ln|H|**2 / d omega`` and ``dg/d omega`` at ``omega``, H = num / den."""
    def g(w: float) -> float:
        s = 1j * w
        dn = npoly.polyval(s, npoly.polyder(num)) / npoly.polyval(s, num)
        dd = npoly.polyval(s, npoly.polyder(den)) / npoly.polyval(s, den)
        return float(2 * np.real(1j * (dn - dd)))
    h = 1e-6 * max(omega, 1.0)
    return g(omega), (g(omega + h) - g(omega - h)) / (2 * h)


def _polish_peak(num: NDArray[np.float64], den: NDArray[np.float64], omega: float) -> float:
    for _ in range(20):
        g, dg = _log_slope(num, den, omega)
        if dg == 0:
            break
        step = g / dg
        omega -= step
        if abs(step) <= 1e-13 * max(omega, 1.0):
            break
    return omega


def peak(plant: Plant, gains: loops.Gains) -> Peak:
    """The HQM's maximum over all frequencies, at a stationary point (see the module)."""
    t = metric_transfer(plant, gains)
    num, den = array(t.numerator), array(t.denominator)
    candidates = _stationary_frequencies(num, den)
    values = hqm(plant, gains, candidates)
    best = float(candidates[int(np.argmax(values))])
    if best > 0:
        best = _polish_peak(num, den, best)
    return Peak(float(hqm(plant, gains, [best])[0]), best)



def reference(p: Any, speed: float) -> dict[str, Any] | None:
    """Every number of one bicycle at one speed, or None where the gains do not exist."""
    pl = plant(one_bicycle(p), speed)
    inner = inner_gains(pl)
    if inner is None:
        return None
    gains = outer_gains(pl, inner["steer"].gain, inner["roll_rate"].gain)
    top = peak(pl, gains)
    poles = npoly.polyroots(np.array([float(x) for x in loops.closed(pl, gains)]))
    return {**inner, "gains": gains, "peak": top, "poles": np.sort(poles)}
