"""The rider's five nested loops around the bicycle, as polynomials in s.

The loops of Hess, Moore and Hubbard (2012) and Moore, Hubbard and Hess
(2016), inner to outer, each gain acting on the error of its own loop::

    psi_c   = k_lateral  (y_c     - yQ)       lateral position of the front contact
    phi_c   = k_heading  (psi_c   - psi)      heading
    phid_c  = k_roll     (phi_c   - phi)      roll angle
    delta_c = k_rollrate (phid_c  - phi')     roll rate
    u       = k_steer    (delta_c - delta)    steer angle
    T       = G_nm(s) u                        steer torque

(the same as HumanControl's ``analytic.py``). With the plant of
:mod:`bikecore.rider.plant`, ``D`` its denominator, ``N_phi`` and
``N_delta`` its lean and steer numerators, ``n / d`` the neuromuscular
model and ``h`` the heading and ``l`` the lateral numerators, the
characteristic polynomials as the loops close one by one are::

    steer      P1 = D d + k_steer n N_delta
    roll rate  P2 = P1 + k_steer k_rollrate n s N_phi
    roll       P3 = P2 + k_steer k_rollrate k_roll n N_phi
    heading    P4 = w s P3 + k_steer k_rollrate k_roll k_heading n h N_delta
    lateral    P5 = s P4 + k_steer k_rollrate k_roll k_heading k_lateral n l N_delta

P5 has the eight poles of the closed loop: the bicycle's four, heading,
lateral position and the two of the neuromuscular model.
"""

from __future__ import annotations

from typing import Any, NamedTuple

from bikecore.rider import neuromuscular as nm
from bikecore.rider.plant import Plant
from bikecore.rider.polynomials import Poly, add, mul, scale, times_s


class Gains(NamedTuple):
    """The five gains, inner to outer.

    ``steer`` (N m/rad) and ``roll_rate`` (rad/(rad/s)) are the inner gains,
    ``roll`` (1/s), ``heading`` (rad/rad) and ``lateral`` (rad/m) the outer.
    """

    steer: Any
    roll_rate: Any
    roll: Any
    heading: Any
    lateral: Any


class Loop(NamedTuple):
    """A loop broken at its gain: ``gain * numerator / denominator`` is its loop transfer."""

    numerator: Poly
    denominator: Poly


def _open(plant: Plant) -> Poly:
    """``D d``: the plant and the neuromuscular model with no loop closed."""
    return mul(plant.den, nm.DENOMINATOR)


def steer_parts(plant: Plant) -> tuple[Poly, Poly]:
    """``(A, B)`` with ``P1 = A + k_steer B``."""
    return _open(plant), scale(plant.steer, nm.NUMERATOR[0])


def roll_rate_parts(plant: Plant, k_steer: Any) -> tuple[Poly, Poly]:
    """``(A, B)`` with ``P2 = A + k_rollrate B`` at the given steer gain."""
    a, b = steer_parts(plant)
    return add(a, scale(b, k_steer)), scale(times_s(plant.lean), k_steer * nm.NUMERATOR[0])


def roll_rate_closed(plant: Plant, k_steer: Any, k_rollrate: Any) -> Poly:
    """P2, the characteristic polynomial with the steer and roll-rate loops closed."""
    a, b = roll_rate_parts(plant, k_steer)
    return add(a, scale(b, k_rollrate))


def _inner(k_steer: Any, k_rollrate: Any) -> Any:
    return k_steer * k_rollrate * nm.NUMERATOR[0]


def roll_loop(plant: Plant, k_steer: Any, k_rollrate: Any) -> Loop:
    """The roll loop broken at ``k_roll``: ``phi / phid_c`` with the inner loops closed."""
    return Loop(scale(plant.lean, _inner(k_steer, k_rollrate)),
                roll_rate_closed(plant, k_steer, k_rollrate))


def roll_closed(plant: Plant, k_steer: Any, k_rollrate: Any, k_roll: Any) -> Poly:
    """P3, with the steer, roll-rate and roll loops closed."""
    loop = roll_loop(plant, k_steer, k_rollrate)
    return add(loop.denominator, scale(loop.numerator, k_roll))


def heading_loop(plant: Plant, k_steer: Any, k_rollrate: Any, k_roll: Any) -> Loop:
    """The heading loop broken at ``k_heading``: ``psi / phi_c``."""
    gain = _inner(k_steer, k_rollrate) * k_roll
    return Loop(scale(mul(plant.heading, plant.steer), gain),
                scale(times_s(roll_closed(plant, k_steer, k_rollrate, k_roll)),
                      plant.wheelbase))


def heading_closed(plant: Plant, gains: Gains) -> Poly:
    """P4, with every loop but the lateral one closed."""
    loop = heading_loop(plant, gains.steer, gains.roll_rate, gains.roll)
    return add(loop.denominator, scale(loop.numerator, gains.heading))


def lateral_loop(plant: Plant, gains: Gains) -> Loop:
    """The lateral loop broken at ``k_lateral``: ``yQ / psi_c``."""
    gain = _inner(gains.steer, gains.roll_rate) * gains.roll * gains.heading
    return Loop(scale(mul(plant.lateral, plant.steer), gain),
                times_s(heading_closed(plant, gains)))


def closed(plant: Plant, gains: Gains) -> Poly:
    """P5, the characteristic polynomial of the closed loop (eight poles)."""
    loop = lateral_loop(plant, gains)
    return add(loop.denominator, scale(loop.numerator, gains.lateral))


__all__ = ["Gains"]
