"""What each benchmark parameter is: its unit, its long name, its kind.

One table (:data:`FACTS`) holds, for each of the 26 parameters of Meijaard
et al. (2007), doi:10.1098/rspa.2007.1857, Table 1, in the order of every
parameter vector (:data:`PARAMETERS`), its SI unit (angles in
radians), what it is in words (for axis labels and file attributes), its
kind (length, angle, mass, moment, product of inertia, gravity) and the body
it belongs to. :data:`PARAMETERS` is their order, that of the generated
code's parameter vector (``generated/whipple.py``; the tests check that the
two agree), and :data:`GRAVITY` the position of gravity in it. Units are
written with ``**`` for powers; :func:`unit` writes them with ``^`` as
figures and data files do.
"""

from __future__ import annotations

import types
from collections.abc import Mapping
from dataclasses import dataclass

#: The benchmark parameter names, in the order of every parameter vector.
PARAMETERS: tuple[str, ...] = (
    "w", "c", "lam", "g", "rR", "mR",
    "IRxx", "IRyy", "xB", "zB", "mB", "IBxx",
    "IByy", "IBzz", "IBxz", "xH", "zH", "mH",
    "IHxx", "IHyy", "IHzz", "IHxz", "rF", "mF",
    "IFxx", "IFyy",
)

#: Position of gravity in the parameter vector (it multiplies K0).
GRAVITY = PARAMETERS.index("g")

#: The parameters that do not enter the linearized equations at all: the
#: rear frame's and front assembly's moments about the lateral axis, which a
#: lean-and-steer motion about the upright straight-ahead state does not
#: excite (the tests find them from the structural sparsity of the
#: generated canonical matrices' Jacobian; gravity multiplies K0 outside).
UNUSED: tuple[str, ...] = ("IByy", "IHyy")

#: The four rigid bodies of the Whipple bicycle, by the letter in their
#: parameter names.
BODIES: Mapping[str, str] = types.MappingProxyType({
    "R": "rear wheel", "B": "rear frame", "H": "front assembly", "F": "front wheel"})


@dataclass(frozen=True)
class Fact:
    """What one benchmark parameter is."""

    unit: str  #: SI unit, powers written ``**``
    long_name: str  #: what it is, in words
    kind: str  #: "length", "angle", "gravity", "mass", "radius", "moment", "product"
    body: str | None  #: the body letter (R, B, H, F), None for w, c, lam, g


def _body_facts(letter: str) -> dict[str, Fact]:
    body = BODIES[letter]
    out: dict[str, Fact] = {}
    if letter in "RF":
        out[f"r{letter}"] = Fact("m", f"{body} radius", "radius", letter)
    else:
        out[f"x{letter}"] = Fact("m", f"{body} mass centre x", "length", letter)
        out[f"z{letter}"] = Fact("m", f"{body} mass centre z", "length", letter)
    out[f"m{letter}"] = Fact("kg", f"{body} mass", "mass", letter)
    axes = ("xx", "yy") if letter in "RF" else ("xx", "yy", "zz")
    for ax in axes:
        out[f"I{letter}{ax}"] = Fact("kg m**2", f"{body} moment of inertia I{ax}",
                                     "moment", letter)
    if letter in "BH":
        out[f"I{letter}xz"] = Fact("kg m**2", f"{body} product of inertia Ixz",
                                   "product", letter)
    return out


def _facts() -> dict[str, Fact]:
    table = {
        "w": Fact("m", "wheelbase", "length", None),
        "c": Fact("m", "trail", "length", None),
        "lam": Fact("rad", "steer axis tilt", "angle", None),
        "g": Fact("m/s**2", "acceleration due to gravity", "gravity", None),
    }
    for letter in BODIES:
        table.update(_body_facts(letter))
    return {name: table[name] for name in PARAMETERS}


#: Parameter name -> :class:`Fact`, in the order of :data:`PARAMETERS`.
FACTS: Mapping[str, Fact] = types.MappingProxyType(_facts())

#: The unit of each benchmark parameter (SI; angles in radians).
UNITS: Mapping[str, str] = types.MappingProxyType({n: f.unit for n, f in FACTS.items()})

#: What each benchmark parameter is, in words.
LONG_NAMES: Mapping[str, str] = types.MappingProxyType(
    {n: f.long_name for n, f in FACTS.items()})


def unit(name: str) -> str:
    """The unit of parameter ``name`` as figures and files write it (``kg m^2``).

    Examples
    --------
    >>> unit("IBxx"), unit("g")
    ('kg m^2', 'm/s^2')
    """
    return FACTS[name].unit.replace("**", "^")


def names_of_kind(*kinds: str) -> tuple[str, ...]:
    """The parameters of the given kinds, in parameter-vector order.

    Examples
    --------
    >>> names_of_kind("mass")
    ('mR', 'mB', 'mH', 'mF')
    """
    return tuple(n for n, f in FACTS.items() if f.kind in kinds)


__all__ = ["BODIES", "FACTS", "Fact", "GRAVITY", "LONG_NAMES", "PARAMETERS", "UNITS",
           "UNUSED", "names_of_kind", "unit"]
