"""The rider's neuromuscular system: command to steer torque, a second-order lag.

``G_nm(s) = omega**2 / (s**2 + 2 zeta omega s + omega**2)`` with
``omega = 30 rad/s`` and ``zeta = 0.707`` (Hess, Moore and Hubbard 2012,
IEEE Trans. SMC-A 42(3):545-557; Moore, Hubbard and Hess 2016, "An optimal
handling bicycle", Bicycle and Motorcycle Dynamics 2016, eq. 1; the same
values in HumanControl's ``generate_data.m``, ``neuroNum``/``neuroDen``).
"""

from __future__ import annotations

import math

from bikecore.rider.polynomials import Poly

#: Natural frequency of the neuromuscular model, rad/s.
FREQUENCY = 30.0

#: Damping ratio of the neuromuscular model.
DAMPING = 0.707

#: Numerator and denominator of G_nm (ascending powers of s).
NUMERATOR: Poly = [FREQUENCY ** 2]
DENOMINATOR: Poly = [FREQUENCY ** 2, 2 * DAMPING * FREQUENCY, 1.0]


def pole() -> complex:
    """The neuromuscular pole in the upper half plane, 1/s."""
    return complex(-DAMPING * FREQUENCY, FREQUENCY * math.sqrt(1 - DAMPING ** 2))

