"""The ``maximize`` term: make one quantity of one configuration large.

``-weight * q``, the table as for ``minimize``
(:class:`~bikecore.design.terms.minimize.Minimize`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

from bikecore.design.terms.base import QuantityOf, References
from bikecore.design.terms.minimize import Minimize


@dataclass(frozen=True, kw_only=True)
class Maximize(Minimize):
    """``-weight * quantity``."""

    kind: ClassVar[str] = "maximize"

    def objective(self, q: QuantityOf, ref: References) -> Any:  # noqa: D102
        return -self.weight * q(self.quantity)
