"""What every objective term is: a weight, its quantities, value, residuals, misses.

An objective term kind is one subclass of :class:`Term` in one module of
:mod:`bikecore.design.terms`, registered in its table
(:data:`bikecore.design.terms.TERM_KINDS`). A term reads itself from its
``[[objective]]`` table (:meth:`Term.from_table`), says which quantities of
the configurations and of the reference bicycle it uses, and gives its
value (:meth:`Term.objective`), its residuals (for Newton's method and least
squares) and the targets it misses. The same methods work on numbers and on CasADi expressions:
``q`` maps a :class:`~bikecore.design.study.Quantity` to its value (a float,
a complex number, an SX or an ``(re, im)`` pair of SX), and ``ref`` maps the
reference's quantities to theirs. A term's own numbers (its weight and a
given target value, :meth:`Term.numbers`) can be CasADi symbols too
(:meth:`Term.with_numbers`), so that the problem builder builds a term's
expressions once per study shape (:meth:`Term.shape`) and takes the numbers
as parameters.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

from bikecore.design.study import QUANTITIES, Quantity
from bikecore.design.tables import check_keys, configuration_list, fail, finite, number

#: Default tolerance of a target (in the target's units): a solution further
#: from a target than this has status ``"target_not_met"``.
TARGET_TOLERANCE = 1e-6

#: A quantity's value at a design (number, complex, SX or (re, im) of SX).
QuantityOf = Callable[[Quantity], Any]
#: The reference bicycle's quantities' values.
References = Mapping[Quantity, Any]


def square_distance(a: Any, b: Any) -> Any:
    """``|a - b|**2`` for numbers, complex numbers or (re, im) pairs."""
    if isinstance(a, tuple) or isinstance(b, tuple) or isinstance(a, complex) \
            or isinstance(b, complex):
        ar, ai = (a.real, a.imag) if not isinstance(a, tuple) else a
        br, bi = (b.real, b.imag) if not isinstance(b, tuple) else b
        return (ar - br) ** 2 + (ai - bi) ** 2
    return (a - b) ** 2


def differences(a: Any, b: Any) -> list[Any]:
    """``a - b`` as a list of real numbers whose squares sum to ``|a - b|**2``."""
    if isinstance(a, tuple) or isinstance(b, tuple) or isinstance(a, complex) \
            or isinstance(b, complex):
        ar, ai = (a.real, a.imag) if not isinstance(a, tuple) else a
        br, bi = (b.real, b.imag) if not isinstance(b, tuple) else b
        return [ar - br, ai - bi]
    return [a - b]


def fmt_value(v: Any) -> str:
    """A target's value for a message: ``4.50414`` or ``-1+3i``."""
    if isinstance(v, tuple):
        v = complex(*v)
    if isinstance(v, complex):
        return f"{v.real:.6g}{v.imag:+.6g}i"
    return f"{v:.6g}"


@dataclass(frozen=True, kw_only=True)
class Term:
    """One objective term; the objective is the sum of the terms.

    Subclasses set :attr:`kind` (the ``term`` key of the study file),
    :attr:`keys` (the keys their table allows) and whether they are targets
    with a tolerance (:attr:`has_tolerance`), and implement
    :meth:`_fields`, :meth:`quantities`, :meth:`objective` and what else differs
    from the defaults here.
    """

    kind: ClassVar[str] = ""
    keys: ClassVar[tuple[str, ...]] = ("term", "weight")
    #: A target: it has a tolerance (default :data:`TARGET_TOLERANCE`).
    has_tolerance: ClassVar[bool] = False

    weight: float = 1.0
    tolerance: float | None = None

    @property
    def term(self) -> str:
        """The term kind's name, as in the study file."""
        return self.kind

    @classmethod
    def from_table(cls, where: str, entry: str, table: Mapping[str, Any],
                   configurations: Mapping[str, Any], has_reference: bool) -> Term:
        """Read a term from its ``[[objective]]`` table (entry ``objective[k]``)."""
        check_keys(where, entry, table, cls.keys)
        weight = finite(where, f"{entry}.weight", table.get("weight", 1.0))
        if weight <= 0:
            raise fail(where, f"{entry}.weight = {weight:g}: it must be positive")
        tolerance = None
        if "tolerance" in table or cls.has_tolerance:
            tolerance = number(where, f"{entry}.tolerance",
                               table.get("tolerance", TARGET_TOLERANCE))
            if not tolerance > 0:
                raise fail(where, f"{entry}.tolerance = {tolerance:g}: it must be positive")
        out = cls(weight=weight, tolerance=tolerance,
                  **cls._fields(where, entry, table, configurations))
        if out.reference_quantities() and not has_reference:
            raise fail(where, f"{entry} ({cls.kind}) compares with the reference bicycle, "
                       f"but the study has none: add reference = \"<bicycle>\"")
        return out

    @classmethod
    def _fields(cls, where: str, entry: str, table: Mapping[str, Any],
                configurations: Mapping[str, Any]) -> dict[str, Any]:
        """The kind's own fields, read from its table."""
        raise NotImplementedError

    def quantities(self) -> list[Quantity]:
        """The configurations' quantities the term uses."""
        raise NotImplementedError

    def reference_quantities(self) -> list[Quantity]:
        """The reference bicycle's quantities the term uses."""
        return []

    def objective(self, q: QuantityOf, ref: References) -> Any:
        """The term's value: its part of the objective."""
        raise NotImplementedError

    def targets(self, ref: References) -> list[tuple[Quantity, Any]]:
        """(quantity, target value) pairs the term matches; none for other terms."""
        return []

    def residuals(self, q: QuantityOf, ref: References) -> list[Any] | None:
        """Residuals whose squares sum to the value; None if it is not a sum of squares."""
        return None

    def misses(self, q: QuantityOf, ref: References) -> list[str]:
        """The targets further from their values than the tolerance, in words."""
        if self.tolerance is None:
            return []
        out = []
        for quantity, target in self.targets(ref):
            miss = math.sqrt(float(square_distance(q(quantity), target)))
            if not miss <= self.tolerance:
                out.append(f"{quantity.label} is {miss:.3g} from its target "
                           f"{fmt_value(target)} (tolerance {self.tolerance:g})")
        return out

    def weave_targets(self, ref: References) -> dict[str, float]:
        """Configuration -> weave-speed target the term sets (for the weave curves)."""
        return {}

    def numbers(self) -> list[float]:
        """The numbers that enter the term's value: its weight, then its given target value.

        A target value is one number, or two (``re, im``) for an eigenvalue;
        none when the target is the reference's (those are the reference's
        quantities, :meth:`reference_quantities`).
        """
        value = getattr(self, "value", None)
        if value is None:
            return [self.weight]
        return [self.weight, *(value if isinstance(value, tuple) else (value,))]

    def with_numbers(self, numbers: Sequence[Any]) -> Term:
        """The same term with :meth:`numbers` replaced, in order (e.g. by CasADi symbols).

        The tolerance, which does not enter the value, is dropped.
        """
        changes: dict[str, Any] = {"weight": numbers[0], "tolerance": None}
        value = getattr(self, "value", None)
        if value is not None:
            changes["value"] = tuple(numbers[1:]) if isinstance(value, tuple) else numbers[1]
        return dataclasses.replace(self, **changes)

    def shape(self) -> Term:
        """The term without its numbers (all 0): what its expressions' structure depends on."""
        return self.with_numbers([0.0] * len(self.numbers()))

    def value_unit(self) -> str:
        """The unit of the term's value, as a report writes it (``(m/s)²``)."""
        raise NotImplementedError


def weighted_residuals(weight: float, pairs: Sequence[tuple[Any, Any]]) -> list[Any]:
    """``sqrt(weight) * (a - b)``, real and imaginary parts apart, for each pair."""
    w = math.sqrt(weight) if isinstance(weight, (int, float)) else weight.sqrt()
    return [w * d for a, b in pairs for d in differences(a, b)]


@dataclass(frozen=True, kw_only=True)
class MatchEach(Term):
    """``weight * sum_i (q_i - value)**2``: one quantity of each configuration, one target.

    Subclasses set :attr:`quantity_kind`; ``value`` is the reference
    bicycle's same quantity unless given.
    """

    keys: ClassVar[tuple[str, ...]] = ("term", "weight", "configurations", "value",
                                       "tolerance")
    has_tolerance: ClassVar[bool] = True
    quantity_kind: ClassVar[str] = ""

    configurations: tuple[str, ...] = ()
    value: float | None = None  #: None for the reference's value

    @classmethod
    def _fields(cls, where: str, entry: str, table: Mapping[str, Any],
                configurations: Mapping[str, Any]) -> dict[str, Any]:
        cfgs = configuration_list(where, f"{entry}.configurations",
                                  table.get("configurations"), configurations)
        value = table.get("value", "reference")
        if value == "reference":
            return {"configurations": cfgs, "value": None}
        return {"configurations": cfgs,
                "value": finite(where, f"{entry}.value", value, QUANTITIES[cls.quantity_kind])}

    def _target(self, ref: References) -> Any:
        return self.value if self.value is not None else ref[Quantity(self.quantity_kind, None)]

    def quantities(self) -> list[Quantity]:  # noqa: D102
        return [Quantity(self.quantity_kind, c) for c in self.configurations]

    def reference_quantities(self) -> list[Quantity]:  # noqa: D102
        return [Quantity(self.quantity_kind, None)] if self.value is None else []

    def objective(self, q: QuantityOf, ref: References) -> Any:
        """``weight * sum_i |q_i - value|**2``."""
        target = self._target(ref)
        return self.weight * sum(square_distance(q(Quantity(self.quantity_kind, c)), target)
                                 for c in self.configurations)

    def targets(self, ref: References) -> list[tuple[Quantity, Any]]:  # noqa: D102
        target = self._target(ref)
        return [(Quantity(self.quantity_kind, c), target) for c in self.configurations]

    def residuals(self, q: QuantityOf, ref: References) -> list[Any]:  # noqa: D102
        return weighted_residuals(self.weight, [(q(a), b) for a, b in self.targets(ref)])

    def value_unit(self) -> str:  # noqa: D102
        return f"({QUANTITIES[self.quantity_kind]})²"
