"""The rider's five gains for one bicycle at one speed.

Inner gains (Moore, Hubbard and Hess 2016, section "Controller
description"): ``k_steer`` is such that the closed steer loop has a pole
pair of damping ratio 0.1289, and then ``k_rollrate`` such that the closed
steer and roll-rate loops have a pair of damping ratio 0.0855. Each
characteristic polynomial is affine in its gain, ``A(s) + k B(s)``, so a
pole on the ray ``s = omega u``, ``u = -zeta + j sqrt(1 - zeta**2)``, needs
``Im(A(omega u) conj(B(omega u))) = 0``, a real polynomial in ``omega``
whose positive roots give every real ``k`` that puts some pair on the ray
(:func:`ray_roots`). The equations have several roots; the branch is the
one reached by continuation (:func:`follow`):

* the steer gain is the largest positive root: the gain at which the pair
  that becomes the lightly damped steer resonance falls to damping 0.1289
  for good as the rider stiffens the steering (it comes from the weave
  pair; at low speed another pair can cross the ray and come back, and past
  this root the pair only loses damping). It gives gains that grow smoothly
  with speed, as HumanControl's tables do. If there is no positive root
  (the weave pair of the bicycle is already less damped than 0.1289, as in
  the 2016 paper's optimal design for 5 m/s) the root of smallest magnitude
  is taken, the least the rider must add to the bicycle; this reproduces
  the paper's HQM of that design;
* the roll-rate gain follows that pair from ``k_rollrate = 0`` (damping
  0.1289) in the direction in which its damping falls, to the first
  ``k_rollrate`` with damping 0.0855.

The other roots are kept (:class:`InnerGains`) for reports. Each gain is
polished by Newton's method on ``A(omega u) + k B(omega u) = 0``, two real
equations in ``(k, omega)``, the equations the exact derivatives
differentiate. The outer gains follow by exact crossover
(:mod:`bikecore.rider.crossover`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.polynomial import polynomial as npoly
from numpy.typing import NDArray

from bikecore.rider import loops
from bikecore.rider.crossover import FREQUENCIES, crossover_gain
from bikecore.rider.plant import Plant
from bikecore.rider.polynomials import array

#: Damping ratio of the pair the steer loop places (Moore, Hubbard and Hess 2016).
STEER_DAMPING = 0.1289

#: Damping ratio of the pair the roll-rate loop places (Moore, Hubbard and Hess 2016).
ROLL_RATE_DAMPING = 0.0855

#: The continuation's gains: |k| from 1e-8 to 1e6 in 1401 geometric steps.
_STEPS = np.logspace(-8.0, 6.0, 1401)


@dataclass(frozen=True)
class PolePlacement:
    """A gain that puts a pole pair on a damping-ratio ray, and the pair's frequency."""

    gain: float
    frequency: float

    def pole(self, zeta: float) -> complex:
        """The placed pole in the upper half plane, 1/s."""
        return self.frequency * ray(zeta)


def ray(zeta: float) -> complex:
    """The unit complex number of damping ratio ``zeta`` in the upper half plane."""
    return complex(-zeta, math.sqrt(1.0 - zeta * zeta))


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


@dataclass(frozen=True)
class InnerGains:
    """The two inner placements and every other real root of their equations."""

    steer: PolePlacement
    roll_rate: PolePlacement
    steer_roots: tuple[PolePlacement, ...]
    roll_rate_roots: tuple[PolePlacement, ...]


def inner_gains(plant: Plant) -> InnerGains | None:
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
    return InnerGains(steer, roll_rate, tuple(steer_roots),
                      tuple(ray_roots(a2, b2, ROLL_RATE_DAMPING)))


def outer_gains(plant: Plant, k_steer: float, k_rollrate: float) -> loops.Gains:
    """All five gains from the inner two, the outer three by exact crossover."""
    k_roll = crossover_gain(loops.roll_loop(plant, k_steer, k_rollrate),
                            FREQUENCIES["roll"])
    k_heading = crossover_gain(loops.heading_loop(plant, k_steer, k_rollrate, k_roll),
                               FREQUENCIES["heading"])
    partial = loops.Gains(k_steer, k_rollrate, k_roll, k_heading, 0.0)
    k_lateral = crossover_gain(loops.lateral_loop(plant, partial), FREQUENCIES["lateral"])
    return partial._replace(lateral=k_lateral)

