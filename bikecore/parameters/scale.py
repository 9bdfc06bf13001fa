"""The rule of scale: parameters whose terms in the model stay within double precision.

The model is dimensionally homogeneous. In the bicycle's own units, its
total mass ``m = mR + mB + mH + mF``, its wheelbase ``w`` and the time
``sqrt(w / g)``, the canonical matrices are ``M / (m w**2)``, ``C1 / (m w)``,
``K0 / (m w)`` and ``K2 / m``: functions of the ratios of the parameters
alone. Expanded (the generated expressions, in SymPy), every entry is a sum
of at most 44 monomials whose coefficients sum to at most
:data:`ENTRY_COEFFICIENTS` (= 62, in ``M[1, 1]``) in absolute value, each a
product of ``sin(lam)``, ``cos(lam)``, mass fractions (at most 1) and at
most :data:`ENTRY_DEGREE` (= 4) of the ratios ``x / w`` of lengths,
``I / (m w**2)`` of moments and products of inertia and ``Iyy / (m w r)``
of the wheels' spin moments per unit radius (``Iyy / r``). The rule bounds
each of those ratios by :data:`RATIO` = R, so every entry is at most
``E = 62 R**4`` in the bicycle's units.

The largest terms any analysis forms are the coefficients ``d_k`` of the
discriminant of the characteristic polynomial in ``V = v**2``
(:func:`bikecore.polynomial.discriminant_in_V`): 16 products of six of the
polynomial's coefficients, whose absolute coefficients sum to 1069, each
coefficient ``P[k, j]`` a sum of at most six products of two entries and
each ``a_k(v)`` of at most three of them. So ``|d_k| <= 1069 (18 E**2)**6``
in the bicycle's units, ``m**12 w**(18 - k) g**(6 - k)`` (the Hurwitz
determinant's quadratic in V, the other product of twelve entries, is
bounded by ``61 (6 E**2)**6``, less). With the absolute bounds on the
scales, the wheelbase within :data:`WHEELBASE`, gravity within
:data:`GRAVITY`, each mass at most ``MASS[1]`` (so ``m <= 4 MASS[1]``) and
the rear frame's at least ``MASS[0]``, :func:`largest_term` is about
``10**279``, below the largest double, ``1.8e308``.

Underflow: a term lost beside the others is round-off, but the whole
polynomial must not vanish. Its leading coefficient is ``det M``, which
the mass-matrix rule keeps above ``1e-12 M[0, 0]**2``; ``M[0, 0]`` is the
bicycle's moment of inertia about the ground line,
``T_xx = IRxx + IBxx + IHxx + IFxx + mR rR**2 + mB zB**2 + mH zH**2 +
mF rF**2``, which the rule keeps above :data:`LEAN` ``m w**2``. With the
smallest scales ``det M`` is then at least ``1e-48`` kg**2 m**4, far from the
smallest double, ``2.2e-308``.

An uncertainty is a measured quantity of the same kind as its value, so
the rule bounds it as it bounds the value (:func:`uncertainty_bound`): the
standard deviation of a moment within ``R m w**2``, of a length within
``R w``, of a mass within ``MASS[1]``, of ``w`` and ``g`` within their
largest values and of ``lam`` within pi/2. Every standard deviation
propagated from them to first order (the tolerances of
:mod:`bikecore.parameters.tolerance`, those of the critical speeds) then
stays as far inside double precision as the terms of the model.

Real bicycles lie far inside these bounds: their lengths are below 3
wheelbases, their moments below ``m w**2``, ``T_xx`` above ``0.1 m w**2``.
:func:`rules` gives the rule as ``(parameter, holds, message)`` triples,
each condition written with products only (no division) so that it holds for
floats, arrays and CasADi expressions alike.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any

from bikecore.errors import ParameterError
from bikecore.parameters.facts import BODIES, FACTS, UNITS, names_of_kind
from bikecore.parameters.kinds import both

#: The wheelbase's range (m).
WHEELBASE = (1e-3, 1e3)

#: Gravity's range (m/s**2).
GRAVITY = (1e-3, 1e3)

#: The rear frame's smallest mass and every body's largest (kg).
MASS = (1e-6, 1e6)

#: The largest ratio of a length to the wheelbase, of a moment or product
#: of inertia to ``m w**2``, and of a wheel's ``Iyy / r`` to ``m w``.
RATIO = 100.0

#: The smallest moment of inertia about the ground line, over ``m w**2``.
LEAN = 1e-6

#: The derivation's constants: the largest sum of absolute coefficients and
#: degree in the ratios of an entry of the matrices in the bicycle's units.
ENTRY_COEFFICIENTS, ENTRY_DEGREE = 62, 4

#: What fails beyond the bounds.
_WHY = "or the model's terms overflow or underflow in double precision"

Triple = tuple[str, Callable[[Any], Any], Callable[[Mapping[str, float]], str]]


def largest_term() -> float:
    """The bound on the discriminant's coefficients derived above (a float).

    Examples
    --------
    >>> f"{largest_term():.1e}"
    '2.0e+279'
    """
    entry = ENTRY_COEFFICIENTS * RATIO ** ENTRY_DEGREE
    units = (4 * MASS[1]) ** 12 * WHEELBASE[1] ** 18 * GRAVITY[1] ** 6
    return 1069 * (18 * entry ** 2) ** 6 * units


def total_mass(p: Any) -> Any:
    """The bicycle's mass ``mR + mB + mH + mF`` (kg)."""
    return p["mR"] + p["mB"] + p["mH"] + p["mF"]


def lean_inertia(p: Any) -> Any:
    """``T_xx``, the moment of inertia about the ground line (kg m**2), which is ``M[0, 0]``."""
    return (p["IRxx"] + p["IBxx"] + p["IHxx"] + p["IFxx"] + p["mR"] * p["rR"] ** 2
            + p["mB"] * p["zB"] ** 2 + p["mH"] * p["zH"] ** 2 + p["mF"] * p["rF"] ** 2)


def _range(name: str, bounds: tuple[float, float], what: str, unit: str) -> Triple:
    lo, hi = bounds
    return (name, lambda p: both(p[name] >= lo, p[name] <= hi),
            lambda p: f"parameter {name} = {p[name]!r}: {what} must lie between {lo:g} "
                      f"and {hi:g} {unit}, {_WHY}")


def _mass(name: str) -> Triple:
    return (name, lambda p: p[name] <= MASS[1],
            lambda p: f"parameter {name} = {p[name]!r}: a mass must be at most "
                      f"{MASS[1]:g} kg, {_WHY}")


def _length(name: str) -> Triple:
    def message(p: Mapping[str, float]) -> str:
        return (f"parameter {name} = {p[name]!r}: a length must lie within {RATIO:g} "
                f"wheelbases of zero, |{name}| <= {RATIO * p['w']:.6g} m, {_WHY}")
    return name, lambda p: abs(p[name]) <= RATIO * p["w"], message


def _moment(name: str) -> Triple:
    def message(p: Mapping[str, float]) -> str:
        m = total_mass(p)
        return (f"parameter {name} = {p[name]!r}: a moment or product of inertia must lie "
                f"within {RATIO:g} m w**2 = {RATIO * m * p['w'] ** 2:.6g} kg m**2 of zero "
                f"(the bicycle's mass m = {m:.6g} kg, its wheelbase w = {p['w']!r} m), "
                f"{_WHY}")
    return name, lambda p: abs(p[name]) <= RATIO * total_mass(p) * p["w"] * p["w"], message


def _spin(b: str) -> Triple:
    def message(p: Mapping[str, float]) -> str:
        m = total_mass(p)
        return (f"parameters r{b} = {p[f'r{b}']!r}, I{b}yy = {p[f'I{b}yy']!r}: the "
                f"{BODIES[b]}'s spin moment per unit radius I{b}yy/r{b} = "
                f"{p[f'I{b}yy'] / p[f'r{b}']:.6g} kg m must be at most "
                f"{RATIO:g} m w = {RATIO * m * p['w']:.6g} kg m (the bicycle's mass m = "
                f"{m:.6g} kg, its wheelbase w = {p['w']!r} m), {_WHY}")
    return (f"I{b}yy", lambda p: p[f"I{b}yy"] <= RATIO * total_mass(p) * p["w"] * p[f"r{b}"],
            message)


def _lean() -> Triple:
    def message(p: Mapping[str, float]) -> str:
        m = total_mass(p)
        return (f"the bicycle's moment of inertia about the ground line (M[0, 0]), "
                f"{lean_inertia(p):.6g} kg m**2, is less than {LEAN:g} m w**2 = "
                f"{LEAN * m * p['w'] ** 2:.6g} kg m**2 (the bicycle's mass m = {m:.6g} kg, "
                f"its wheelbase w = {p['w']!r} m): its mass lies too close to the ground "
                f"line, {_WHY}; give mass centre heights or moments about the x axis")
    return "zB", lambda p: lean_inertia(p) >= LEAN * total_mass(p) * p["w"] * p["w"], message


def rules() -> list[Triple]:
    """The rule of scale: the scales first, then the ratios, then ``T_xx``.

    In that order each condition reads only bounded scales. Every one
    assumes the signs that the rules before it check (positive ``w``,
    ``g`` and ``mB``, masses, radii and moments not negative).
    """
    out = [_range("w", WHEELBASE, "the wheelbase", "m"),
           _range("g", GRAVITY, "gravity", "m/s**2"),
           _range("mB", MASS, "the rear frame's mass", "kg")]
    out += [_mass(n) for n in names_of_kind("mass") if n != "mB"]
    out += [_length(n) for n in names_of_kind("length", "radius") if n != "w"]
    out += [_moment(n) for n in names_of_kind("moment", "product")]
    out += [_spin("R"), _spin("F"), _lean()]
    return out


def uncertainty_bound(name: str, p: Mapping[str, float]) -> tuple[float, str]:
    """The largest standard deviation of parameter ``name``, and the bound in words.

    The bound of the rule on the value itself, for a bicycle ``p`` whose
    values pass the rule.

    Examples
    --------
    >>> import bikecore
    >>> uncertainty_bound("c", bikecore.benchmark_parameters())
    (102.0, '100 wheelbases = 102 m for a length')
    """
    kind = FACTS[name].kind
    if name in ("w", "g"):
        bound = (WHEELBASE if name == "w" else GRAVITY)[1]
        return bound, f"{bound:g} {UNITS[name]}, the largest {FACTS[name].long_name}"
    if kind == "angle":
        return math.pi / 2, "pi/2 rad for the steer axis tilt"
    if kind == "mass":
        return MASS[1], f"{MASS[1]:g} kg for a mass"
    if kind in ("length", "radius"):
        bound = RATIO * p["w"]
        return bound, f"{RATIO:g} wheelbases = {bound:.6g} m for a length"
    m = total_mass(p)
    bound = RATIO * m * p["w"] * p["w"]
    return bound, (f"{RATIO:g} m w**2 = {bound:.6g} kg m**2 for a moment or product of "
                   f"inertia (the bicycle's mass m = {m:.6g} kg, its wheelbase w = "
                   f"{p['w']!r} m)")


def check_uncertainties(p: Mapping[str, float], uncertainties: Mapping[str, float]) -> None:
    """Raise ParameterError for the first standard deviation beyond :func:`uncertainty_bound`.

    ``p`` must pass the rule of scale (:func:`rules`), ``uncertainties`` be
    finite and not negative (:func:`~bikecore.parameters.validate_uncertainties`).
    The error names the parameter, with ``section="uncertainties"``.
    """
    for name, sd in uncertainties.items():
        bound, words = uncertainty_bound(name, p)
        if sd > bound:
            raise ParameterError(
                f"uncertainty of {name} = {sd!r}: a standard deviation must lie within the "
                f"bound of its value, {words}, or the standard deviations propagated from "
                f"it overflow in double precision", parameter=name, section="uncertainties")


__all__ = ["ENTRY_COEFFICIENTS", "ENTRY_DEGREE", "GRAVITY", "LEAN", "MASS", "RATIO",
           "WHEELBASE", "check_uncertainties", "largest_term", "lean_inertia", "rules",
           "total_mass", "uncertainty_bound"]
