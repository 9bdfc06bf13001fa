"""A study's shape: what its CasADi functions depend on, apart from its numbers.

Two studies have the same shape when they have the same configurations (by
name, in order), free variables, couplings (which variable follows which),
objective terms (kinds, configurations, quantities, whether a target is the
reference's) and constraints (quantities, and which are equalities),
whatever their bicycles, bounds, starts, targets and weights. The problem
builder (:mod:`bikecore.design.problem`) builds the functions once per
shape; every number of the study that enters them is an input, passed at
call time in the order of :func:`number_labels`: the reference bicycle's
quantities, then each configuration's 26 benchmark parameters, the
couplings' offsets, the terms' weights and given target values and the
equality constraints' values. Bounds, starts and scales do not enter the
functions at all (the NLP's bounds; its scaling is a parameter).

No number is a constant of the functions, not even a 0 or a 1, so that
their structure is that of the shape alone. CasADi simplifies expressions
by the values of their constants (``x * 0``, ``(a + b) - b`` where two
folded constants are equal); with the numbers as inputs it does not, and
the functions compute the same quantities with other rounding than
functions built with the study's numbers as constants (1e-15 relative).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from bikecore.design.measure import Needs, needs_of
from bikecore.design.study import Quantity, Study
from bikecore.parameters.facts import PARAMETERS

if TYPE_CHECKING:
    from bikecore.design.terms.base import Term


@dataclass(frozen=True)
class Shape:
    """The structure of a study, without its numbers (hashable: a cache key)."""

    configurations: tuple[str, ...]
    variables: tuple[tuple[str, str], ...]  #: (configuration, name)
    couplings: tuple[tuple[str, str, str], ...]  #: (configuration, name, source key)
    objective: tuple[Term, ...]  #: each term's :meth:`~Term.shape`
    constraints: tuple[tuple[Quantity, bool], ...]  #: (quantity, is an equality)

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
                 tuple((v.configuration, v.name) for v in study.variables),
                 tuple((c.configuration, c.name, c.source) for c in study.couplings),
                 tuple(t.shape() for t in study.objective),
                 tuple((c.quantity, c.lower == c.upper) for c in study.constraints))


def number_labels(shape: Shape) -> list[str]:
    """Names of the functions' numbers after the reference's, in :func:`study_numbers`'s order."""
    labels = [f"{cfg}.{name}" for cfg in shape.configurations for name in PARAMETERS]
    labels += [f"{c}.{n} offset" for c, n, _ in shape.couplings]
    for k, t in enumerate(shape.objective):
        value = {1: [], 2: [".value"], 3: [".value.real", ".value.imag"]}[len(t.numbers())]
        labels += [f"objective[{k}]{part}" for part in [".weight", *value]]
    labels += [f"{q.label} (equality)" for q in shape.equalities]
    return labels


def study_numbers(study: Study) -> NDArray:
    """A study's numbers after the reference's: one per input, as :func:`number_labels`."""
    out = [float(p[name]) for p in study.configurations.values() for name in PARAMETERS]
    out += [float(c.offset) for c in study.couplings]
    out += [float(a) for t in study.objective for a in t.numbers()]
    out += [float(c.lower) for c in study.constraints if c.lower == c.upper]
    return np.array(out, dtype=float)
