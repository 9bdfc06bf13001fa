"""The ``weave_match`` term: every configuration weaves at one target speed (eq. 3).

``weight * sum_i (v_w,i - value)**2`` over ``configurations``, ``value`` the
reference bicycle's weave speed unless given: eq. 3 of the Raptobike
Midracer design study, ``J = (v_ws - v_w_ref)**2 + (v_wl - v_w_ref)**2``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from bikecore.design.terms.base import MatchEach, References


@dataclass(frozen=True, kw_only=True)
class WeaveMatch(MatchEach):
    """Match each configuration's weave speed (m/s) to one target."""

    kind: ClassVar[str] = "weave_match"
    quantity_kind: ClassVar[str] = "weave_speed"

    def weave_targets(self, ref: References) -> dict[str, float]:  # noqa: D102
        return {q.configuration: t for q, t in self.targets(ref)
                if q.configuration is not None}
