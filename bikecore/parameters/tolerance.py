"""Telling measurement noise from impossibility in the rules on moments of inertia.

Measured moments of inertia carry errors, and a body that is close to one
of the limits of rigid bodies (a thin frame, a wheel) can come out just
beyond it: the published measurements of BicycleParameters' Browser,
Yellow and Yellowrev bicycles break the triangle inequality of the rear
frame's or front assembly's principal moments by 1.6 to 2.4 %. The rules of
:mod:`bikecore.parameters.rules` on moments (the wheels' ``Iyy <= 2 Ixx``,
the positive (semi-)definite tensors of the rear frame and front assembly,
and their triangle inequalities) carry a :class:`Tolerance`: how far a
bicycle breaks the rule (``excess``, in kg m**2) and the scale it is
measured against (``size``). A broken rule is only a warning, and the
analysis goes on, when

* the moment that alone can restore it does not enter the linearized
  equations (``IByy`` and ``IHyy``, found from the generated model by
  :data:`bikecore.parameters.facts.UNUSED`): no result depends on it; or
* the excess is within the measurement noise: at most :data:`NOISE_SIGMAS`
  standard deviations of the uncertainties the file states for every
  parameter the rule involves (propagated to first order, without
  correlations, which the files do not state), or, where some of them are
  not stated, at most :data:`NOISE_RTOL` of ``size``.

Anything larger is an error; ``strict=True`` (``--strict``) makes every
broken rule an error.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from bikecore.errors import ParameterError
from bikecore.parameters.facts import BODIES, UNUSED
from bikecore.parameters.inertia import Columns, in_plane, principal
from bikecore.parameters.kinds import either

#: How many standard deviations of the stated uncertainties count as
#: measurement noise.
NOISE_SIGMAS = 1.0

#: Where a rule's parameters have no stated uncertainties: the largest
#: excess, relative to the rule's ``size``, that counts as measurement noise.
NOISE_RTOL = 0.05


@dataclass(frozen=True)
class Tolerance:
    """How far a bicycle breaks one rule on moments of inertia."""

    involved: tuple[str, ...]  #: the parameters the rule depends on
    excess: Callable[[Columns], Any]  #: by how much it is broken (> 0), kg m**2
    size: Callable[[Columns], Any]  #: what the excess is relative to, kg m**2
    #: a parameter outside the linearized equations that alone restores it
    free: str | None = None
    #: the values of ``free`` that satisfy the rule, (low, high)
    free_range: Callable[[Columns], tuple[Any, Any]] | None = None


@dataclass(frozen=True)
class Verdict:
    """Whether a broken rule is tolerated, and the margin in words."""

    tolerated: bool  #: a warning (True) or an error (False)
    text: str  #: the margin and the reason, to follow the rule's message


def wheel(b: str) -> Tolerance:
    """The tolerance of wheel ``b``'s ``Iyy <= 2 Ixx``."""
    return Tolerance((f"I{b}xx", f"I{b}yy"),
                     lambda p: p[f"I{b}yy"] - 2 * p[f"I{b}xx"],
                     lambda p: 2 * p[f"I{b}xx"])


def definite(b: str) -> Tolerance:
    """The tolerance of body ``b``'s positive (semi-)definite tensor in its plane."""
    return Tolerance((f"I{b}xx", f"I{b}zz", f"I{b}xz"),
                     lambda p: -in_plane(p, b)[1],
                     lambda p: in_plane(p, b)[0])


def _triangle_free(b: str) -> tuple[str | None, Callable[[Columns], tuple[Any, Any]] | None]:
    name = f"I{b}yy"
    if name not in UNUSED:
        return None, None

    def free_range(p: Columns) -> tuple[Any, Any]:
        big, small = in_plane(p, b)
        return big - small, big + small
    return name, free_range


def triangle(b: str) -> Tolerance:
    """The tolerance of body ``b``'s triangle inequality of principal moments."""
    def excess(p: Columns) -> Any:
        m = principal(p, b)
        return m[0] - (m[1] + m[2])

    def size(p: Columns) -> Any:
        m = principal(p, b)
        return m[1] + m[2]

    free, free_range = _triangle_free(b)
    involved = (f"I{b}xx", f"I{b}yy", f"I{b}zz", f"I{b}xz")
    return Tolerance(involved, excess, size, free, free_range)


def tolerated_rows(tol: Tolerance, col: Columns) -> Any:
    """For columns of many bicycles (no uncertainties), whether each break is tolerated.

    Arrays, or CasADi expressions (:func:`bikecore.parameters.rules.expression`).
    """
    ok = tol.excess(col) <= NOISE_RTOL * tol.size(col)
    if tol.free_range is not None:
        low, high = tol.free_range(col)
        ok = either(ok, low <= high)
    return ok


def _sigma(tol: Tolerance, p: Mapping[str, float], unc: Mapping[str, float]) -> float:
    """The excess's standard deviation, to first order in the uncertainties.

    Central differences whose step is set by the values alone, relative to
    the largest moment the rule involves (the excess is a combination of
    moments whose derivatives are of order one); the terms are summed by
    :func:`math.hypot`, which squares nothing, so no uncertainty within
    the rule of scale (:func:`bikecore.parameters.scale.uncertainty_bound`)
    overflows.
    """
    size = max(abs(p[name]) for name in tol.involved)
    terms = []
    for name in tol.involved:
        h = 1e-6 * max(abs(p[name]), size, 1e-300)
        up = tol.excess({**p, name: p[name] + h})
        down = tol.excess({**p, name: p[name] - h})
        terms.append((up - down) / (2 * h) * unc[name])
    return math.hypot(*terms)


def _stated_sigma(tol: Tolerance, p: Mapping[str, float],
                  unc: Mapping[str, float]) -> float:
    """:func:`_sigma` where every parameter of the rule has a stated uncertainty, else 0.

    Raises ParameterError (``section="uncertainties"``) if it is not finite.
    """
    if not all(n in unc for n in tol.involved):
        return 0.0
    sigma = _sigma(tol, p, unc)
    if not math.isfinite(sigma):
        stated = ", ".join(f"{n} +/- {unc[n]!r}" for n in tol.involved)
        raise ParameterError(
            f"uncertainties {stated}: the standard deviation they give the rule's excess "
            f"is {sigma!r}, not a finite number: give standard deviations within the "
            f"rule of scale", parameter=tol.involved[0], section="uncertainties")
    return sigma


def _free_verdict(tol: Tolerance, p: Mapping[str, float]) -> Verdict | None:
    if tol.free is None or tol.free_range is None:
        return None
    low, high = tol.free_range(p)
    if not low <= high:
        return None
    body = BODIES[tol.free[1]]
    return Verdict(True, f"{tol.free} does not enter the linearized equations, so no "
                         f"result depends on it; {tol.free} from {max(low, 0.0):.6g} to "
                         f"{high:.6g} kg m**2 would make the {body} a rigid body")


def assess(tol: Tolerance, p: Mapping[str, float],
           uncertainties: Mapping[str, float] | None = None) -> Verdict:
    """Say whether one bicycle's break of a rule is tolerated, and by what margin."""
    excess, size = float(tol.excess(p)), float(tol.size(p))
    relative = f" ({100 * excess / size:.3g} % of {size:.6g})" if size > 0 else ""
    margin = f"it is broken by {excess:.4g} kg m**2{relative}"
    free = _free_verdict(tol, p)
    if free is not None:
        return Verdict(True, f"{margin}; {free.text}")
    unc = uncertainties or {}
    sigma = _stated_sigma(tol, p, unc)
    if sigma > 0:
        within = excess <= NOISE_SIGMAS * sigma
        what = f"{excess / sigma:.3g} standard deviations of the stated uncertainties"
    else:
        within = excess <= NOISE_RTOL * size
        what = (f"where uncertainties are not stated {100 * NOISE_RTOL:.3g} % is taken "
                f"as measurement noise")
    if within:
        return Verdict(True, f"{margin}, {what}: within measurement noise, so the values "
                             f"are used as given")
    return Verdict(False, f"{margin}, {what}: more than measurement noise")


__all__ = ["NOISE_RTOL", "NOISE_SIGMAS", "Tolerance", "Verdict", "assess", "definite",
           "tolerated_rows", "triangle", "wheel"]
