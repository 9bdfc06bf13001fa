"""The ``minimize`` term: make one quantity of one configuration small.

``weight * q`` for a real quantity (``eigenvalue_real`` or
``eigenvalue_imag``, not the complex ``eigenvalue``).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

from bikecore.design.study import QUANTITIES, Quantity
from bikecore.design.tables import fail, quantity
from bikecore.design.terms.base import QuantityOf, References, Term


@dataclass(frozen=True, kw_only=True)
class Minimize(Term):
    """``weight * quantity``."""

    kind: ClassVar[str] = "minimize"
    keys: ClassVar[tuple[str, ...]] = ("term", "weight", "quantity", "configuration",
                                       "speed", "mode")

    quantity: Quantity

    @classmethod
    def _fields(cls, where: str, entry: str, table: Mapping[str, Any],
                configurations: Mapping[str, Any]) -> dict[str, Any]:
        q = quantity(where, entry, table, configurations)
        if q.kind == "eigenvalue":
            raise fail(where, f"{entry}: {cls.kind} needs a real quantity; use "
                       f"eigenvalue_real or eigenvalue_imag")
        return {"quantity": q}

    def quantities(self) -> list[Quantity]:  # noqa: D102
        return [self.quantity]

    def objective(self, q: QuantityOf, ref: References) -> Any:  # noqa: D102
        return self.weight * q(self.quantity)

    def value_unit(self) -> str:  # noqa: D102
        return QUANTITIES[self.quantity.kind]
