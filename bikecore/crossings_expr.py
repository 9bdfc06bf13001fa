"""Critical speeds as one CasADi expression of the parameters.

Every critical speed of the bicycle is a root of a polynomial in
``V = v**2`` (Meijaard et al. 2007, doi:10.1098/rspa.2007.1857, Section 3;
:mod:`bikecore.polynomial`):

* a real eigenvalue passes through zero where ``a0(v) = d0 + d2 V + d4 V**2``
  vanishes, and becomes unstable there if ``a0'(v) / a1(v) < 0``;
* a complex pair crosses the imaginary axis (a Hopf bifurcation, such as the
  weave speed) where the Hurwitz determinant over ``v**2``,
  ``q0 + q1 V + q2 V**2``, vanishes and ``a1 / a3 > 0``; the pair is then
  ``+-i omega`` with ``omega**2 = a1 / a3``, and it becomes stable if the
  real part of ``ds/dv = -P_v / P_s`` is negative there.

:func:`expressions` writes all of it, for one bicycle, as CasADi SX
expressions of the 26 parameters: the canonical matrices of the generated
derivation, the polynomial's nine coefficients, each quadratic's roots in
closed form (without cancellation), :data:`NEWTON_STEPS` Newton steps on
each root in ``v``, the existence tests, the directions, and the speed
ranges in which the Routh-Hurwitz conditions hold (tested once between
neighbouring crossings, and merged), the weave and capsize speeds chosen
from them, and whether there is nothing left to check: the parameters break
no physical-sense rule (:func:`bikecore.parameters.rules.expression`) and
the polynomial is finite. Branches are ``if_else``; a speed that does not
exist is NaN. :func:`function` is that expression as a CasADi Function with
the outputs of :data:`bikecore.crossings.OUTPUTS` (:mod:`bikecore.crossings`
says where each lies); ``make derive`` writes it as C
(:mod:`bikecore.registry`, :mod:`bikecore.kernel.csource`), and CasADi's
virtual machine is the fallback. Both are read by :mod:`bikecore.speeds`.
"""

from __future__ import annotations

import functools
import math
from typing import Any

import casadi as ca

from bikecore import polynomial
from bikecore.crossings import MAX_SPEED, NEWTON_STEPS, OUTPUTS
from bikecore.generated import whipple as _generated
from bikecore.parameters import rules
from bikecore.parameters.facts import GRAVITY, PARAMETERS
from bikecore.parameters.kinds import where

# Where no crossing is, sorting puts this finite stand-in.
_ABSENT = 2.0 * MAX_SPEED

Root = tuple[Any, Any]  # (value, found)


def _quadratic_roots(c0: Any, c1: Any, c2: Any) -> list[Root]:
    """Real roots V of ``c0 + c1 V + c2 V**2``, without cancellation."""
    disc = c1 * c1 - 4 * c2 * c0
    sq = ca.sqrt(ca.fmax(disc, 0))
    q = -0.5 * (c1 + where(c1 >= 0, sq, -sq))
    quadratic = c2 != 0
    safe_q = where(q != 0, q, 1)
    r1 = where(quadratic, where(q == 0, 0, q / where(quadratic, c2, 1)),
               -c0 / where(c1 != 0, c1, 1))
    f1 = where(quadratic, disc >= 0, c1 != 0)
    r2 = c0 / safe_q
    f2 = ca.logic_and(ca.logic_and(quadratic, disc >= 0), q != 0)
    return [(r1, f1), (r2, f2)]


def _finite(x: Any) -> Any:
    return ca.fabs(x) < ca.inf


def _polish(c: tuple[Any, Any, Any], v: Any) -> Any:
    """Newton steps on ``c0 + c1 V + c2 V**2 = 0`` in ``v``, ``V = v**2``."""
    c0, c1, c2 = c
    for _ in range(NEWTON_STEPS):
        V = v * v
        val = c0 + c1 * V + c2 * V * V
        der = (c1 + 2 * c2 * V) * 2 * v
        ok = ca.logic_and(der != 0, _finite(val))
        v = v - where(ok, val / where(ok, der, 1), 0)
    return v


def _sorted_pair(a: Root, b: Root) -> list[Root]:
    """Two roots in increasing order, found ones first, a repeated one once."""
    (va, fa), (vb, fb) = a, b
    swap = ca.logic_and(fb, ca.logic_or(ca.logic_not(fa), vb < va))
    first = (where(swap, vb, va), where(swap, fb, fa))
    second = (where(swap, va, vb), where(swap, fa, fb))
    repeated = ca.logic_and(first[1], second[0] == first[0])
    return [first, (second[0], ca.logic_and(second[1], ca.logic_not(repeated)))]


def _positive_speeds(c: tuple[Any, Any, Any]) -> list[Root]:
    """Speeds ``0 < v <= MAX_SPEED`` with ``V = v**2`` a root of the quadratic ``c``."""
    out = []
    for V, found in _quadratic_roots(*c):
        found = ca.logic_and(found, V > 0)
        v = _polish(c, ca.sqrt(where(found, V, 1)))
        found = ca.logic_and(ca.logic_and(found, _finite(v)),
                             ca.logic_and(v > 0, v <= MAX_SPEED))
        out.append((where(found, v, 0), found))
    return _sorted_pair(*out)


def _real_crossings(t: polynomial.Terms) -> list[tuple[Any, Any, Any]]:
    """(speed, found, stabilizing) where a real eigenvalue passes through zero."""
    out = []
    for v, found in _positive_speeds((t[0, 0], t[0, 2], t[0, 4])):
        da0 = (t[0, 2] + 2 * t[0, 4] * v * v) * 2 * v
        a1 = t[1, 1] * v + t[1, 3] * v * v * v
        out.append((v, found, da0 * a1 > 0))
    return out


def _hopf_crossings(t: polynomial.Terms) -> list[tuple[Any, Any, Any, Any]]:
    """(speed, found, frequency, stabilizing) where a complex pair crosses."""
    out = []
    for v, found in _positive_speeds(polynomial.hurwitz_in_V(t)):
        w2 = (t[1, 1] + t[1, 3] * v * v) / t[3, 1]
        found = ca.logic_and(found, w2 > 0)  # otherwise a real pair +-sigma
        omega = ca.sqrt(ca.fmax(w2, 0))
        out.append((v, found, omega, polynomial.hopf_stabilizing(t, omega, v)))
    # Keep the found one first where the first was a real pair and dropped.
    swap = ca.logic_and(ca.logic_not(out[0][1]), out[1][1])
    return [tuple(where(swap, b, a) for a, b in zip(out[i], out[1 - i]))
            for i in range(2)]


def _sort(keys: list[Any]) -> list[Any]:
    """Four values in increasing order (a sorting network)."""
    k = list(keys)
    for i, j in ((0, 1), (2, 3), (0, 2), (1, 3), (1, 2)):
        k[i], k[j] = ca.fmin(k[i], k[j]), ca.fmax(k[i], k[j])
    return k


def _intervals(crossings: list[Root]) -> list[tuple[Any, Any]]:
    """The speed intervals between 0, the distinct crossings and infinity."""
    keys = _sort([where(f, v, _ABSENT) for v, f in crossings])
    for i in range(3, 0, -1):
        keys[i] = where(keys[i] == keys[i - 1], _ABSENT, keys[i])
    edges = [ca.SX(0.0)] + _sort(keys) + [ca.SX(_ABSENT)]
    return [(edges[k], edges[k + 1]) for k in range(5)]


def _slots(flags: list[Any], values: list[Any]) -> list[Any]:
    """The first three ``values`` whose flag is set, in order (0 where fewer)."""
    slots = [ca.SX(0.0)] * 3
    count: Any = ca.SX(0.0)
    for flag, value in zip(flags, values):
        for j in range(3):
            slots[j] = where(ca.logic_and(flag, count == j), value, slots[j])
        count = count + where(flag, 1, 0)
    return slots


def _stable_ranges(t: polynomial.Terms, crossings: list[Root]) -> dict[str, list[Any]]:
    """Speed ranges in which every eigenvalue has a negative real part.

    Stability is constant between crossings: one speed in each interval is
    tested (Routh-Hurwitz), and stable neighbours are merged.
    """
    stable = []
    intervals = _intervals(crossings)
    for lo, hi in intervals:
        open_ended = hi >= _ABSENT
        mid = where(open_ended, 2.0 * lo + 1.0, 0.5 * (lo + hi))
        stable.append(ca.logic_and(lo < _ABSENT, polynomial.is_stable(
            polynomial.at_speed(t, mid))))
    off = ca.SX(0.0)
    starts = [ca.logic_and(s, ca.logic_not(b)) for s, b in zip(stable, [off] + stable[:-1])]
    ends = [ca.logic_and(s, ca.logic_not(a)) for s, a in zip(stable, stable[1:] + [off])]
    highs = [where(hi >= _ABSENT, ca.inf, hi) for _, hi in intervals]
    found = _slots(starts, [ca.SX(1.0)] * 5)
    return {"range_low": _slots(starts, [lo for lo, _ in intervals]),
            "range_high": _slots(ends, highs), "range_found": found}


def _chosen(real: list[tuple[Any, Any, Any]], hopf: list[tuple[Any, Any, Any, Any]],
            ranges: dict[str, list[Any]]) -> list[Any]:
    """The values of :data:`CHOSEN`, each with whether it exists."""
    first = ca.logic_and(hopf[0][1], hopf[0][3])
    second = ca.logic_and(hopf[1][1], hopf[1][3])
    weave_found = ca.logic_or(first, second)
    weave = where(first, hopf[0][0], hopf[1][0])
    frequency = where(first, hopf[0][2], hopf[1][2])
    floor = where(weave_found, weave, 0)
    up = [ca.logic_and(ca.logic_and(f, ca.logic_not(s)), v > floor) for v, f, s in real]
    capsize = where(up[0], real[0][0], real[1][0])
    low_found = ranges["range_found"][0]
    return [(weave, weave_found), (frequency, weave_found),
            (capsize, ca.logic_or(up[0], up[1])),
            (ranges["range_low"][0], low_found), (ranges["range_high"][0], low_found)]


def _or_nan(value: Any, found: Any) -> Any:
    return where(found, value, math.nan)


def expressions(p: ca.SX, strict: bool = False) -> dict[str, list[ca.SX]]:
    """The critical-speed outputs (:data:`OUTPUTS`) of parameter vector ``p``.

    ``strict`` says how ``checked`` reads the physical-sense rules (see
    :func:`_checked`).
    """
    M, C1, K0, K2 = _generated.canonical_expressions(p)
    t = polynomial.terms(M, C1, K0, K2, p[GRAVITY])
    real = _real_crossings(t)
    hopf = _hopf_crossings(t)
    ranges = _stable_ranges(t, [(r[0], r[1]) for r in real] + [(h[0], h[1]) for h in hopf])
    return {
        "real_speeds": [_or_nan(r[0], r[1]) for r in real],
        "real_stabilizing": [ca.logic_and(r[1], r[2]) for r in real],
        "hopf_speeds": [_or_nan(h[0], h[1]) for h in hopf],
        "hopf_frequencies": [_or_nan(h[2], h[1]) for h in hopf],
        "hopf_stabilizing": [ca.logic_and(h[1], h[3]) for h in hopf],
        "ranges": [_or_nan(v, f) for lo, hi, f in zip(ranges["range_low"], ranges["range_high"],
                                                      ranges["range_found"]) for v in (lo, hi)],
        "chosen": [_or_nan(v, f) for v, f in _chosen(real, hopf, ranges)],
        "terms": [t[k] for k in polynomial.TERMS],
        "checked": [_checked(p, [t[k] for k in polynomial.TERMS], strict)],
        "parameters": [p[i] for i in range(len(PARAMETERS))],
    }


def _checked(p: ca.SX, terms: list[Any], strict: bool) -> Any:
    """Where ``p`` passes the physical-sense rules and the polynomial is finite.

    ``strict``: breaks no rule at all (one bicycle: nothing to warn of);
    otherwise with the tolerances of :func:`bikecore.parameters.rules.physical_mask`
    (many bicycles, whose tolerated breaks are not warned about one by one).
    """
    ok = rules.expression(p, strict)
    for term in terms:
        ok = ca.logic_and(ok, _finite(term))
    return ok


@functools.cache
def function(strict: bool = False) -> ca.Function:
    """CasADi Function ``p -> out``: every output of :data:`OUTPUTS`, stacked.

    ``critical_speeds`` for many bicycles, ``critical_speeds_one`` (``strict``)
    for one, which differ in how ``checked`` reads the rules.
    """
    p = ca.SX.sym("p", len(PARAMETERS))
    out = expressions(p, strict)
    stacked = ca.vertcat(*(e for name, _ in OUTPUTS for e in out[name]))
    name = "critical_speeds_one" if strict else "critical_speeds"
    return ca.Function(name, [p], [stacked], ["p"], ["out"])


def function_one() -> ca.Function:
    """:func:`function` for one bicycle (``strict``)."""
    return function(True)


@functools.cache
def chosen_function() -> ca.Function:
    """CasADi Function ``p -> [chosen, checked]``: the speeds of :data:`CHOSEN` only.

    What a batch of bicycles read as arrays needs (sweeps, designs,
    :func:`bikecore.speeds.critical_speeds_batch`): the same computation as
    :func:`function`, with ``checked`` read with the tolerances, and six
    numbers out per bicycle instead of every crossing.
    """
    p = ca.SX.sym("p", len(PARAMETERS))
    out = expressions(p)
    return ca.Function("critical_speeds_chosen", [p], [ca.vertcat(*out["chosen"],
                                                                  *out["checked"])],
                       ["p"], ["out"])


@functools.cache
def double_root_polynomial() -> ca.Function:
    """CasADi Function ``p -> d``: the discriminant's 7 coefficients in ``V = v**2``.

    Two real eigenvalues meet at its positive roots
    (:func:`bikecore.polynomial.discriminant_in_V`; the double roots
    themselves are polished by :mod:`bikecore.double_roots`).
    """
    p = ca.SX.sym("p", len(PARAMETERS))
    M, C1, K0, K2 = _generated.canonical_expressions(p)
    t = polynomial.terms(M, C1, K0, K2, p[GRAVITY])
    d = ca.vertcat(*(ca.SX(x) for x in polynomial.discriminant_in_V(t)))
    return ca.Function("double_root_polynomial", [p], [d], ["p"], ["d"])


__all__ = ["chosen_function", "double_root_polynomial", "expressions", "function",
           "function_one"]
