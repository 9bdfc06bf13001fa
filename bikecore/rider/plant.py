"""The bicycle seen by the rider: steer torque to lean, steer, heading and lateral position.

The linearized Whipple model (Meijaard et al. 2007) in the Laplace domain,
``H(s) q = f`` with ``H(s) = M s**2 + v C1 s + g K0 + v**2 K2``, gives for a
steer torque ``T`` alone ``q = adj(H) [0, T] / det H``::

    lean  phi   = -H01 / det H  T,        steer delta = H00 / det H  T.

Two ignorable coordinates are added with the kinematics of the same
linearization (Meijaard et al. 2007, the kinematic equation of the yaw angle):

* heading ``psi' = (v delta + c delta') cos(lam) / w``, so
  ``psi = cos(lam) (v + c s) / (w s) delta``;
* the rear contact's lateral position ``yP' = v psi``, and the front
  contact's ``yQ = yP + w psi - c cos(lam) delta``, whose rate is
  ``v (psi + cos(lam) delta)``, the front wheel's direction of travel. Then
  ``yQ = cos(lam) v (v + (c + w) s) / (w s**2) delta``.

:class:`Plant` holds these polynomials (ascending powers of ``s``) for one
bicycle at one speed, with numbers or CasADi expressions as coefficients.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from bikecore.model import Linearized, one_bicycle
from bikecore.parameters.facts import PARAMETERS
from bikecore.parameters.inputs import speed_vector
from bikecore.rider.polynomials import Poly, add, mul, scale

_W, _C, _LAM = (PARAMETERS.index(n) for n in ("w", "c", "lam"))
_G = PARAMETERS.index("g")


@dataclass(frozen=True)
class Plant:
    """Transfer polynomials of one bicycle at one speed (ascending powers of s).

    ``lean / den`` and ``steer / den`` are lean and steer per unit steer
    torque; heading is ``heading / (w s)`` and the front contact's lateral
    position ``lateral / (w s**2)`` per unit steer angle.
    """

    den: Poly
    lean: Poly
    steer: Poly
    heading: Poly
    lateral: Poly
    wheelbase: Any
    speed: Any


def _assemble(mats: Any, g: Any, v: Any, w: Any, c: Any, cos_lam: Any) -> Plant:
    M, C1, K0, K2 = mats
    h = [[[g * K0[i, j] + v ** 2 * K2[i, j], v * C1[i, j], M[i, j]] for j in range(2)]
         for i in range(2)]
    den = add(mul(h[0][0], h[1][1]), scale(mul(h[0][1], h[1][0]), -1))
    return Plant(
        den=den, lean=scale(h[0][1], -1), steer=list(h[0][0]),
        heading=[cos_lam * v, cos_lam * c],
        lateral=[cos_lam * v * v, cos_lam * v * (c + w)],
        wheelbase=w, speed=v)


def plant(p: Any, speed: float) -> Plant:
    """The plant of the bicycle ``p`` (parameters or :class:`Linearized`) at ``speed`` m/s."""
    lin: Linearized = one_bicycle(p)
    v = float(speed_vector(speed)[0])
    vec = lin.vector
    return _assemble(lin.matrices, float(vec[_G]), v, float(vec[_W]), float(vec[_C]),
                     float(np.cos(vec[_LAM])))


def symbolic_plant(p: ca.SX, v: ca.SX) -> Plant:
    """The plant as CasADi expressions of the parameter vector ``p`` and speed ``v``."""
    from bikecore.generated import whipple  # CasADi's generated functions: only for derivatives

    return _assemble(whipple.canonical_expressions(p), p[_G], v, p[_W], p[_C],
                     ca.cos(p[_LAM]))

