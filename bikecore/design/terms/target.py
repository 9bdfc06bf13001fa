"""The ``target`` term: one quantity of one configuration at a target value.

``weight * |q - value|**2``, ``value`` a number, ``(re, im)`` for a complex
``eigenvalue``, or the reference bicycle's same quantity
(``value = "reference"``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

from bikecore.design.study import QUANTITIES, Quantity
from bikecore.design.tables import fail, finite, quantity
from bikecore.design.terms.base import (
    QuantityOf,
    References,
    Term,
    square_distance,
    weighted_residuals,
)

_QUANTITY_KEYS = ("quantity", "configuration", "speed", "mode")


def _eigenvalue_value(where: str, entry: str, raw: Any) -> tuple[float, ...]:
    if isinstance(raw, (int, float)) and not isinstance(raw, bool):
        raw = [raw, 0.0]
    if not isinstance(raw, Sequence) or isinstance(raw, str) or len(raw) != 2:
        raise fail(where, f"{entry}.value = {raw!r}: an eigenvalue "
                   f"target is [real, imaginary] (1/s) or \"reference\"")
    return tuple(finite(where, f"{entry}.value", r, "1/s") for r in raw)


@dataclass(frozen=True, kw_only=True)
class Target(Term):
    """``weight * |quantity - value|**2``."""

    kind: ClassVar[str] = "target"
    keys: ClassVar[tuple[str, ...]] = ("term", "weight", "value", "tolerance") + _QUANTITY_KEYS
    has_tolerance: ClassVar[bool] = True

    quantity: Quantity
    value: Any = None  #: float, (re, im), or None for the reference's value

    @classmethod
    def _fields(cls, where: str, entry: str, table: Mapping[str, Any],
                configurations: Mapping[str, Any]) -> dict[str, Any]:
        q = quantity(where, entry, table, configurations)
        if "value" not in table:
            raise fail(where, f"{entry} needs a value: a number, "
                       f"[re, im] for an eigenvalue, or \"reference\"")
        raw = table["value"]
        value: Any
        if raw == "reference":
            value = None
        elif q.kind == "eigenvalue":
            value = _eigenvalue_value(where, entry, raw)
        else:
            value = finite(where, f"{entry}.value", raw, QUANTITIES[q.kind])
        return {"quantity": q, "value": value}

    def quantities(self) -> list[Quantity]:  # noqa: D102
        return [self.quantity]

    def reference_quantities(self) -> list[Quantity]:  # noqa: D102
        return [self.quantity.of(None)] if self.value is None else []

    def targets(self, ref: References) -> list[tuple[Quantity, Any]]:  # noqa: D102
        target = self.value if self.value is not None else ref[self.quantity.of(None)]
        return [(self.quantity, target)]

    def objective(self, q: QuantityOf, ref: References) -> Any:  # noqa: D102
        ((quantity, target),) = self.targets(ref)
        return self.weight * square_distance(q(quantity), target)

    def residuals(self, q: QuantityOf, ref: References) -> list[Any]:  # noqa: D102
        return weighted_residuals(self.weight, [(q(a), b) for a, b in self.targets(ref)])

    def weave_targets(self, ref: References) -> dict[str, float]:  # noqa: D102
        if self.quantity.kind != "weave_speed" or self.quantity.configuration is None:
            return {}
        return {self.quantity.configuration: self.targets(ref)[0][1]}

    def value_unit(self) -> str:  # noqa: D102
        return f"({QUANTITIES[self.quantity.kind]})²"
