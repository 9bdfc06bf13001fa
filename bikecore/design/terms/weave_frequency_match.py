"""The ``weave_frequency_match`` term: every configuration weaves at one frequency.

``weight * sum_i (omega_i - value)**2`` over ``configurations``, with
``omega_i`` configuration ``i``'s weave frequency (rad/s, the imaginary part
of the weave pair) at its own weave speed and ``value`` the reference
bicycle's weave frequency at the reference's weave speed unless given. At a
weave speed (a Hopf crossing) the weave pair is ``+- i omega`` with
``omega**2 = a1 / a3``, the coefficients of the characteristic polynomial
(``bikecore.speeds.critical_speeds(p).weave_frequency``; on CasADi
expressions the ``weave_frequency`` quantity of the problem builder).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from bikecore.design.terms.base import MatchEach


@dataclass(frozen=True, kw_only=True)
class WeaveFrequencyMatch(MatchEach):
    """Match each configuration's weave frequency (rad/s) at its weave speed to one target."""

    kind: ClassVar[str] = "weave_frequency_match"
    quantity_kind: ClassVar[str] = "weave_frequency"
