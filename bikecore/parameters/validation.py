"""Checking mappings of benchmark parameters, standard deviations and extras.

:func:`validate` checks that a mapping holds exactly the 26 benchmark
parameters of Meijaard et al. (2007), doi:10.1098/rspa.2007.1857, as finite
real numbers that pass the physical-sense rules of
:mod:`bikecore.parameters.rules`, and returns them as floats. The standard
deviations and extra entries of a :class:`~bikecore.parameters.ParameterSet`
are checked by :func:`validate_uncertainties` and :func:`validate_extras`.
Every error names the offending input and carries it (``parameter``) and
the part of a file it belongs in (``section``).

The rules of physical sense (:data:`bikecore.parameters.rules.RULES`): the
rear frame's mass ``mB``, the wheelbase ``w`` and gravity ``g`` must be
positive; the other masses ``mR mH mF``, the radii ``rR rF`` and every
moment of inertia must not be negative; a wheel of zero radius (a skate)
must have no spin moment (its gyroscopic terms are then zero); ``lam`` must
lie strictly between -pi/2 and pi/2; the mass centres must be above the
ground (``zB < 0``, ``zH < 0``); the rule of scale
(:mod:`bikecore.parameters.scale`) bounds the wheelbase, gravity and the
masses and, relative to them, every length, moment and spin moment, so that
no term of the model overflows or underflows in double precision; the
wheels need ``IRyy <= 2 IRxx`` and ``IFyy <= 2 IFxx``; the rear frame's and
front assembly's tensors ``[[Ixx, 0, Ixz], [0, Iyy, 0], [Ixz, 0, Izz]]``
must be positive
semi-definite with principal moments satisfying the triangle inequality (to
a relative tolerance of :data:`TRIANGLE_RTOL`); and the whole bicycle's
mass matrix of lean and steer must be positive definite (above
:data:`MASS_MATRIX_RTOL`), else the equations of motion are singular. A
rule on moments broken by measurement noise, or only through ``IByy`` or
``IHyy`` (which do not enter the linearized equations), is a
:class:`~bikecore.errors.PhysicalSenseWarning` naming the body, the numbers
and the margin, not an error, unless ``strict``
(:mod:`bikecore.parameters.tolerance`).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping
from typing import Any

from bikecore.errors import ParameterError, ParameterTypeError, PhysicalSenseWarning
from bikecore.parameters.checks import finite_real, real, show, suggest
from bikecore.parameters.facts import PARAMETERS, UNITS
from bikecore.parameters.rules import check_physical

_ALL = ", ".join(PARAMETERS)


# What a mapping of each section is called in messages: (the mapping, its
# verb, what to give instead, what one of its names is).
_MAPPING_WORDS = {
    "parameters": ("parameter set", "is",
                   f"give a mapping from the names {_ALL} to values", "parameter"),
    "uncertainties": ("uncertainties", "are", "give a mapping from parameter names "
                      "to standard deviations", "uncertainty"),
}


def _check_names(values: Any, section: str) -> None:
    """Raise ParameterTypeError if ``values`` is not a mapping with string keys."""
    what, verb, hint, key_word = _MAPPING_WORDS[section]
    if not isinstance(values, Mapping):
        raise ParameterTypeError(
            f"{what} {show(values)} {verb} a {type(values).__name__}: {hint}",
            section=section)
    for key in values:
        if not isinstance(key, str):
            raise ParameterTypeError(
                f"{key_word} name {show(key)} is a {type(key).__name__}: names are "
                f"strings, one of {_ALL}", section=section)


def _check_complete(values: Any) -> None:
    """Raise unless ``values`` maps exactly the 26 names (strings) to something."""
    _check_names(values, "parameters")
    unknown = [k for k in values if k not in PARAMETERS]
    if unknown:  # one suggestion, for the first: a file may hold thousands
        listed = ", ".join([f"{unknown[0]!r}{suggest(unknown[0], PARAMETERS)}",
                            *map(repr, unknown[1:5])])
        if len(unknown) > 5:
            listed += f" and {len(unknown) - 5} more"
        plural = "s" if len(unknown) > 1 else ""
        raise ParameterError(
            f"unknown parameter name{plural} {listed}: allowed names are {_ALL}",
            parameter=unknown[0], section="parameters")
    missing = [n for n in PARAMETERS if n not in values]
    if missing:
        raise ParameterError(
            f"parameter set lacks {', '.join(missing)}: all of {_ALL} are required",
            section="parameters")


def validate(values: Mapping[str, Any], uncertainties: Mapping[str, float] | None = None,
             strict: bool = False) -> dict[str, float]:
    """Check a benchmark parameter set and return it as floats.

    Parameters
    ----------
    values : Mapping[str, float]
        The 26 parameters of :data:`bikecore.PARAMETERS`, in SI units and
        radians: lengths in m, masses in kg, moments and products of inertia
        in kg m**2, gravity in m/s**2, the steer axis tilt ``lam`` in rad.
    uncertainties : Mapping[str, float], optional
        Standard deviations of some of them (checked by
        :func:`validate_uncertainties`), which set how large a break of a
        rule on moments of inertia counts as measurement noise.
    strict : bool
        Make every broken rule an error (see below).

    Returns
    -------
    dict[str, float]
        A new dict in :data:`bikecore.PARAMETERS` order; ``values`` is not
        changed.

    Raises
    ------
    ParameterTypeError
        If ``values`` is not a mapping, a name is not a string, or a value is
        not a real number (``bool``, ``str``, ``None``, ... are refused).
    ParameterError
        If a name is missing or unknown (the closest known name is
        suggested), a value is NaN or infinite, or the values break a rule of
        physical sense (see the module's documentation) beyond its tolerance,
        or at all if ``strict``.

    Warns
    -----
    PhysicalSenseWarning
        For each rule broken within its tolerance.

    Examples
    --------
    >>> import bikecore
    >>> from bikecore.parameters import validate
    >>> p = validate(bikecore.benchmark_parameters())
    >>> p["mB"]
    85.0
    >>> validate(dict(p, mB=-3))
    Traceback (most recent call last):
    ...
    bikecore.errors.ParameterError: parameter mB = -3.0: the rear frame's mass must be positive (kg)
    """
    p, _, notes = checked(values, uncertainties, strict)
    for note in notes:
        warnings.warn(note, PhysicalSenseWarning, stacklevel=2)
    return p


def checked(values: Mapping[str, Any], uncertainties: Mapping[str, Any] | None = None,
            strict: bool = False
            ) -> tuple[dict[str, float], dict[str, float], tuple[str, ...]]:
    """:func:`validate`, returning the checked uncertainties and the warnings.

    The values are checked first (names, then numbers), then the
    uncertainties (names, finite, not negative), then the physical-sense
    rules, which need both and bound each uncertainty by the rule of scale
    on its value (:func:`bikecore.parameters.scale.check_uncertainties`).
    """
    _check_complete(values)
    p = {name: finite_real(values[name], f"parameter {name}", UNITS[name],
                           parameter=name, section="parameters")
         for name in PARAMETERS}
    unc = validate_uncertainties(uncertainties if uncertainties is not None else {})
    return p, unc, check_physical(p, unc, strict)


def validate_uncertainties(unc: Mapping[str, Any]) -> dict[str, float]:
    """Check standard deviations: known names, finite, non-negative.

    Returns a new dict in :data:`bikecore.PARAMETERS` order; errors carry
    ``section="uncertainties"``.
    """
    _check_names(unc, "uncertainties")
    for key in unc:
        if key not in PARAMETERS:
            raise ParameterError(
                f"uncertainty of unknown parameter {key!r}{suggest(key, PARAMETERS)}: "
                f"allowed names are {_ALL}", parameter=key, section="uncertainties")
    out: dict[str, float] = {}
    for name in (n for n in PARAMETERS if n in unc):
        value = unc[name]
        x = real(value)
        if x is None:
            raise ParameterTypeError(
                f"uncertainty of {name} = {show(value)} is a {type(value).__name__}: "
                f"it must be a real number ({UNITS[name]})",
                parameter=name, section="uncertainties")
        if not (math.isfinite(x) and x >= 0):
            raise ParameterError(
                f"uncertainty of {name} = {x!r}: a standard deviation must be finite "
                f"and non-negative ({UNITS[name]})", parameter=name,
                section="uncertainties")
        out[name] = x
    return out


def validate_extras(extras: Mapping[str, Any]) -> dict[str, float]:
    """Check extra entries: string names that are no parameter, finite real values."""
    if not isinstance(extras, Mapping):
        raise ParameterTypeError(
            f"extras {show(extras)} are a {type(extras).__name__}: give a mapping "
            f"from names to numbers", section="extras")
    out: dict[str, float] = {}
    for key, value in extras.items():
        if not isinstance(key, str):
            raise ParameterTypeError(
                f"extra entry name {show(key)} is a {type(key).__name__}: it must be "
                f"a string", section="extras")
        if key in PARAMETERS:
            raise ParameterError(
                f"extra entry {key} is a benchmark parameter: give it with the "
                f"parameters, not as an extra", parameter=key, section="extras")
        out[key] = finite_real(value, f"extra entry {key}", parameter=key,
                               section="extras")
    return out


__all__ = ["checked", "validate", "validate_extras", "validate_uncertainties"]
