"""The ``eigenvalue_match`` term: eigenvalues like the reference's over a speed range.

``weight`` times the mean over ``speeds`` of ``sum |s - s_ref|**2`` over
``configurations`` and ``modes``, ``s_ref`` the reference bicycle's
eigenvalue of the same mode at the same speed.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

from bikecore.design.study import EIGENVALUE_MODES, Quantity
from bikecore.design.tables import configuration_list, fail, speeds
from bikecore.design.terms.base import QuantityOf, References, Term, square_distance
from bikecore.design.terms.base import weighted_residuals as _weighted


@dataclass(frozen=True, kw_only=True)
class EigenvalueMatch(Term):
    """Least-squares match of eigenvalues to the reference's, speed by speed."""

    kind: ClassVar[str] = "eigenvalue_match"
    keys: ClassVar[tuple[str, ...]] = ("term", "weight", "configurations", "speeds", "modes")

    configurations: tuple[str, ...] = ()
    speeds: tuple[float, ...] = ()
    modes: tuple[str, ...] = ()

    @classmethod
    def _fields(cls, where: str, entry: str, table: Mapping[str, Any],
                configurations: Mapping[str, Any]) -> dict[str, Any]:
        cfgs = configuration_list(where, f"{entry}.configurations",
                                  table.get("configurations"), configurations)
        if "speeds" not in table:
            raise fail(where, f"{entry} needs speeds: a list (m/s) or "
                       f"{{start, stop, count}}")
        values = speeds(where, f"{entry}.speeds", table["speeds"])
        modes = table.get("modes", ["weave", "capsize"])
        if isinstance(modes, str) or not isinstance(modes, Sequence) or not modes \
                or any(m not in EIGENVALUE_MODES for m in modes):
            raise fail(where, f"{entry}.modes = {modes!r}: give a list of "
                       f"{', '.join(EIGENVALUE_MODES)}")
        return {"configurations": cfgs, "speeds": values, "modes": tuple(dict.fromkeys(modes))}

    def quantities(self) -> list[Quantity]:  # noqa: D102
        return [Quantity("eigenvalue", c, s, m) for c in self.configurations
                for s in self.speeds for m in self.modes]

    def reference_quantities(self) -> list[Quantity]:  # noqa: D102
        return [Quantity("eigenvalue", None, s, m) for s in self.speeds for m in self.modes]

    def objective(self, q: QuantityOf, ref: References) -> Any:  # noqa: D102
        total = 0
        for c in self.configurations:
            for s in self.speeds:
                for m in self.modes:
                    total = total + square_distance(q(Quantity("eigenvalue", c, s, m)),
                                                    ref[Quantity("eigenvalue", None, s, m)])
        return self.weight * total / len(self.speeds)

    def residuals(self, q: QuantityOf, ref: References) -> list[Any]:  # noqa: D102
        pairs = [(q(a), ref[a.of(None)]) for a in self.quantities()]
        return _weighted(self.weight / len(self.speeds), pairs)

    def value_unit(self) -> str:  # noqa: D102
        return "(1/s)²"
