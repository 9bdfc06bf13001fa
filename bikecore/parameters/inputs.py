"""What a user gives, as arrays: parameter vectors and speeds, by names, types and shapes.

:func:`from_mapping` and :func:`from_array` turn a mapping of the 26
benchmark parameters or an array of them (26, or n x 26) into a new float
array, refusing a missing or unknown name, a value that is not a real
number, a number beyond double precision (such as the integer ``10**400``)
and a wrong shape with a message that names them. An array must hold real
numbers: a float or integer dtype (or a sequence that NumPy makes one);
complex, boolean, string and object arrays and masked arrays (``numpy.ma``)
are refused, never cut to their real part or stripped of their mask.
Whether the values make physical sense is the rules' check
(:func:`bikecore.parameters.rules.check_vectors`, which
:func:`bikecore.model.parameter_vector` runs). :func:`speed_vector` checks
forward speeds, with the same rules for arrays.
"""

from __future__ import annotations

import operator
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bikecore import compiled
from bikecore.errors import ParameterError, ParameterTypeError, SpeedError
from bikecore.parameters import checks
from bikecore.parameters.checks import real_array
from bikecore.parameters.facts import PARAMETERS

#: The parameter names as a set, and a getter of their values in vector order.
_NAMES = frozenset(PARAMETERS)
_VALUES = operator.itemgetter(*PARAMETERS)


def from_mapping(p: Mapping[str, float]) -> NDArray[np.float64]:
    """The vector of a mapping of the 26 parameters (a new array)."""
    # The common case, exactly the 26 names with Python floats, without a
    # Python step per value; anything else is checked name by name below.
    # A plain dict of 26 entries has all the names if none is missing (other
    # mappings, such as a defaultdict, may add a name on looking it up).
    if len(p) == len(PARAMETERS) and (type(p) is dict or p.keys() == _NAMES):
        try:
            values = _VALUES(p)
        except KeyError:  # a name missing, so another is unknown
            return _checked_mapping(p)
        vec = compiled.floats(values)
        if vec is not None:
            return vec
        if set(map(type, values)) == {float}:
            return np.array(values)
    return _checked_mapping(p)


def _checked_mapping(p: Mapping[str, float]) -> NDArray[np.float64]:
    missing = [n for n in PARAMETERS if n not in p]
    unknown = sorted(str(k) for k in p if k not in PARAMETERS)
    if missing:
        raise ParameterError(
            f"parameter set lacks {', '.join(missing)}: all of "
            f"{', '.join(PARAMETERS)} are required", parameter=missing[0])
    if unknown:
        raise ParameterError(
            f"unknown parameter name {', '.join(unknown)}: allowed names "
            f"are {', '.join(PARAMETERS)}", parameter=unknown[0])
    values = []
    for name in PARAMETERS:
        value = p[name]
        if isinstance(value, bool) or not isinstance(
                value, (int, float, np.integer, np.floating)):
            raise ParameterTypeError(
                f"parameter {name} = {value!r} is a "
                f"{type(value).__name__}: it must be a real number", parameter=name)
        values.append(_float(name, value))
    return np.array(values)


def _float(name: str, value: Any) -> float:
    """A real ``value`` of parameter ``name`` as a float, refused beyond double precision."""
    if checks.beyond_double(value):
        raise checks.overflow(f"parameter {name}", value, parameter=name)
    return float(value)


def from_array(p: ArrayLike) -> NDArray[np.float64]:
    """A new float array of shape (26,) or (n, 26) of ``p``."""
    vec = real_array(p, "parameter vector",
                     f"{len(PARAMETERS)} real numbers in the order {', '.join(PARAMETERS)}")
    if vec.ndim not in (1, 2) or vec.shape[-1] != len(PARAMETERS):
        raise ParameterTypeError(
            f"parameter vector has shape {vec.shape}: expected "
            f"({len(PARAMETERS)},) or (n, {len(PARAMETERS)}), in the "
            f"order {', '.join(PARAMETERS)}")
    return vec


def speed_vector(speeds: ArrayLike) -> NDArray[np.float64]:
    """Return ``speeds`` as a 1-D float array, checked finite and non-empty."""
    try:
        arr = np.atleast_1d(real_array(speeds, "speed grid", "forward speeds in m/s"))
    except (ParameterTypeError, ParameterError) as err:
        raise SpeedError(str(err)) from None
    if arr.ndim != 1:
        raise SpeedError(
            f"speeds have shape {arr.shape}: give a single speed or a 1-D "
            f"sequence of speeds in m/s")
    if arr.size == 0:
        raise SpeedError("speed grid is empty: give at least one speed in m/s")
    if not np.isfinite(arr).all():
        raise SpeedError(
            f"speed {arr[~np.isfinite(arr)][0]} is not finite: speeds must "
            f"be finite numbers in m/s")
    too_fast = np.abs(arr) > SPEED_LIMIT
    if too_fast.any():
        raise SpeedError(
            f"speed {arr[too_fast][0]:g} m/s is beyond what bikecore evaluates: "
            f"forward speeds must lie within +-{SPEED_LIMIT:g} m/s")
    return arr


#: The largest forward speed (m/s) the analyses evaluate, far beyond any
#: bicycle; beyond it ``v**2 K2`` would be lost to round-off and, much
#: further, overflow.
SPEED_LIMIT = 1e4


__all__ = ["SPEED_LIMIT", "from_array", "from_mapping", "speed_vector"]
