"""Design variables: which benchmark parameter each moves, in which unit.

A design variable is one of the 26 benchmark parameters of Meijaard et al.
(2007), doi:10.1098/rspa.2007.1857 (SI units, ``lam`` in radians), or one of
two aliases: ``head_angle``, the steer axis angle from the horizontal in
degrees (``lam = 90 deg - head_angle``), and ``trail`` (``c``, m). The units
of the benchmark parameters are those of :mod:`bikecore.parameters.facts`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from bikecore.parameters import facts
from bikecore.parameters.facts import PARAMETERS

#: Design variables besides the benchmark parameters: name -> (parameter, unit).
DESIGN_ALIASES: dict[str, tuple[str, str]] = {
    "head_angle": ("lam", "deg"),  # 90 deg - lam, from the horizontal
    "trail": ("c", "m"),
}

#: Units of the benchmark parameters (from :func:`bikecore.parameters.facts.unit`).
PARAMETER_UNITS: dict[str, str] = {n: facts.unit(n) for n in PARAMETERS}


def unit(name: str) -> str:
    """Unit of design variable ``name`` (``"deg"`` for ``head_angle``)."""
    return DESIGN_ALIASES[name][1] if name in DESIGN_ALIASES else facts.unit(name)


def parameter_of(name: str) -> str:
    """The benchmark parameter design variable ``name`` moves."""
    return DESIGN_ALIASES[name][0] if name in DESIGN_ALIASES else name


def to_parameter(name: str, value: Any) -> Any:
    """The benchmark parameter value of variable ``name`` (floats or CasADi SX)."""
    if name == "head_angle":
        return math.pi / 2 - value * (math.pi / 180)
    return value


def from_parameter(name: str, value: float) -> float:
    """The value of variable ``name`` from its benchmark parameter's value."""
    if name == "head_angle":
        return 90.0 - math.degrees(value)
    return float(value)


def variable_value(name: str, params: Mapping[str, float]) -> float:
    """A design variable's value (head angle in degrees) from benchmark parameters."""
    return from_parameter(name, params[parameter_of(name)])
