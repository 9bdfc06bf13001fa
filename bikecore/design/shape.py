"""A study's shape: what its CasADi functions depend on, apart from its numbers.

Two studies have the same shape when they have the same configurations (by
name, in order, with the same benchmark parameters), free variables,
couplings (which variable follows which), objective terms (kinds,
configurations, quantities, whether a target is the reference's) and
constraints (quantities, and which are equalities). The problem builder
(:mod:`bikecore.design.problem`) builds the functions once per shape; the
study's other numbers are passed to them at call time, in the order of
:func:`number_labels`: the reference bicycle's quantities, then the
couplings' offsets, the terms' weights and given target values and the
equality constraints' values, equal numbers once. Bounds, starts and scales
do not enter the functions at all (the NLP's bounds; its scaling is a
parameter).

The configurations' benchmark parameters are constants of the functions,
not inputs: CasADi folds and simplifies expressions by the values of their
constants (``x * 1``, ``(a + b) - b`` where two folded constants are
equal), so that functions taking the parameters as inputs compute the same
quantities with other rounding (for the Midracer, 1e-15 relative in the
Jacobian, enough to move the 16th digit of the solution). With them as
constants a study's functions compute exactly what they computed when they
were built per study. The same holds for the other numbers that are 0, 1 or
-1 (:func:`pattern`): they stay constants too.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from bikecore.design.measure import Needs, needs_of
from bikecore.design.study import Quantity, Study
from bikecore.model import PARAMETERS

if TYPE_CHECKING:
    from bikecore.design.terms.base import Term


@dataclass(frozen=True)
class Shape:
    """The structure of a study, without its numbers (hashable: a cache key)."""

    configurations: tuple[str, ...]
    #: each configuration's 26 benchmark parameters (constants of the functions)
    parameters: tuple[tuple[float, ...], ...]
    variables: tuple[tuple[str, str], ...]  #: (configuration, name)
    couplings: tuple[tuple[str, str, str], ...]  #: (configuration, name, source key)
    objective: tuple[Term, ...]  #: each term's :meth:`~Term.shape`
    constraints: tuple[tuple[Quantity, bool], ...]  #: (quantity, is an equality)
    #: which numbers are 0, 1 or -1, and which are equal (:func:`pattern`)
    pattern: tuple[tuple[str, float], ...]

    @property
    def needs(self) -> Needs:
        """The quantities the study uses."""
        return needs_of(self.objective, [q for q, _ in self.constraints])

    @property
    def equalities(self) -> tuple[Quantity, ...]:
        """The quantities of the equality constraints."""
        return tuple(q for q, equal in self.constraints if equal)


def shape_of(study: Study) -> Shape:
    """The shape of a study."""
    return Shape(tuple(study.configurations),
                 tuple(tuple(float(p[name]) for name in PARAMETERS)
                       for p in study.configurations.values()),
                 tuple((v.configuration, v.name) for v in study.variables),
                 tuple((c.configuration, c.name, c.source) for c in study.couplings),
                 tuple(t.shape() for t in study.objective),
                 tuple((c.quantity, c.lower == c.upper) for c in study.constraints),
                 pattern(_slots(study)))


def _slots(study: Study) -> list[float]:
    """Every number of a study after the reference's, in :func:`slot_labels`'s order."""
    out = [float(c.offset) for c in study.couplings]
    out += [float(a) for t in study.objective for a in t.numbers()]
    out += [float(c.lower) for c in study.constraints if c.lower == c.upper]
    return out


def slot_labels(shape: Shape) -> list[str]:
    """Names of a study's numbers after the reference's, as :func:`_slots` orders them."""
    labels = [f"{c}.{n} offset" for c, n, _ in shape.couplings]
    for k, t in enumerate(shape.objective):
        value = {1: [], 2: [".value"], 3: [".value.real", ".value.imag"]}[len(t.numbers())]
        labels += [f"objective[{k}]{part}" for part in [".weight", *value]]
    labels += [f"{q.label} (equality)" for q in shape.equalities]
    return labels


def pattern(values: Sequence[float]) -> tuple[tuple[str, float], ...]:
    """For each number, ``("constant", v)`` for 0, 1 and -1, else ``("input", k)``.

    ``k`` numbers the distinct values in order of first appearance: equal
    numbers are one input, as CasADi makes equal constants one node.
    """
    index: dict[float, int] = {}
    out = []
    for v in values:
        if v in (0.0, 1.0, -1.0):
            out.append(("constant", v + 0.0))
        else:
            out.append(("input", float(index.setdefault(v, len(index)))))
    return tuple(out)


def number_labels(shape: Shape) -> list[str]:
    """Names of the functions' numbers after the reference's (equal numbers joined by =)."""
    groups: dict[float, list[str]] = {}
    for (kind, k), label in zip(shape.pattern, slot_labels(shape)):
        if kind == "input":
            groups.setdefault(k, []).append(label)
    return [" = ".join(labels) for labels in groups.values()]


def study_numbers(study: Study) -> NDArray:
    """A study's numbers after the reference's: one per input, as :func:`number_labels`."""
    values = _slots(study)
    return np.array(list(dict.fromkeys(v for v in values if v not in (0.0, 1.0, -1.0))),
                    dtype=float)
