"""The principal moments of inertia of the benchmark's bodies.

The rear frame (B) and the front assembly (H) have inertia tensors
``[[Ixx, 0, Ixz], [0, Iyy, 0], [Ixz, 0, Izz]]`` about their mass centres
(Meijaard et al. 2007, Table 1): ``Iyy`` is one principal moment, the other
two lie in the plane of symmetry. The functions work on floats (one bicycle),
on arrays (many) and on CasADi expressions (the rules compiled to C) alike
(:mod:`bikecore.parameters.kinds`), as the rules of
:mod:`bikecore.parameters.rules` need.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from bikecore.parameters import kinds

#: Parameter name -> a float (one bicycle) or an array of them (many).
Columns = Mapping[str, Any]


def tensor(p: Columns, b: str) -> tuple[Any, Any, Any, Any]:
    """Body ``b``'s ``Ixx, Iyy, Izz, Ixz``."""
    return p[f"I{b}xx"], p[f"I{b}yy"], p[f"I{b}zz"], p[f"I{b}xz"]


def in_plane(p: Columns, b: str) -> tuple[Any, Any]:
    """Body ``b``'s principal moments in the plane of symmetry, larger first."""
    ixx, _, izz, ixz = tensor(p, b)
    det = ixx * izz - ixz * ixz
    big = 0.5 * (ixx + izz) + kinds.hypot(0.5 * (ixx - izz), ixz)
    return big, kinds.divide_or_zero(det, big)  # a point mass (all zero) has both zero


def principal(p: Columns, b: str) -> tuple[Any, Any, Any]:
    """Body ``b``'s three principal moments, largest first."""
    big, small = in_plane(p, b)
    iyy = p[f"I{b}yy"]
    # big >= small: iyy sorted into place.
    return kinds.fmax(big, iyy), kinds.fmax(kinds.fmin(big, iyy), small), kinds.fmin(iyy, small)


__all__ = ["Columns", "in_plane", "principal", "tensor"]
