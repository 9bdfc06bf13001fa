"""The defining functions of the critical speeds and their exact derivatives, as CasADi.

A critical speed ``v*`` is a root of a defining function ``F(p, v)`` (see
:mod:`bikecore.sensitivity`): each function here is ``F``'s derivatives
with respect to the parameters and the speed, by CasADi's automatic
differentiation of the generated model. Each has one input, the parameter
vector followed by the speed (and, for the double root, the eigenvalue
before it), and one output, its derivatives stacked (each matrix column by
column), so that it is compiled to C with the other analyses
(:mod:`bikecore.registry`).
"""

from __future__ import annotations

import functools

import casadi as ca

from bikecore import polynomial
from bikecore.parameters.facts import PARAMETERS

#: The output length of each function here, by its compiled name.
N = len(PARAMETERS)
OUTPUT_LENGTHS = {"sensitivity_coefficients": 5 + 5 * N, "sensitivity_weave": 2 * N + 2,
                  "sensitivity_capsize": N + 1, "sensitivity_double": 2 * N + 4}


def _stacked(name: str, inputs: list[ca.SX], outputs: list[ca.SX]) -> ca.Function:
    """The function of the inputs stacked into one vector, its outputs dense and stacked.

    Written on a symbol of its own, with identical subexpressions once
    (CasADi's ``cse``), as the C is written (:mod:`bikecore.kernel.csource`),
    so that the virtual machine and the C compute the same operations.
    """
    x = ca.vertcat(*inputs)
    out = ca.vertcat(*(ca.vec(ca.densify(o)) for o in outputs))
    f = ca.Function(name, [x], [out])
    y = ca.SX.sym("x", x.numel())
    return ca.Function(name, [y], [ca.cse(f(y))], ["x"], ["out"])


@functools.cache
def _symbols() -> tuple[ca.SX, ca.SX, list[ca.SX]]:
    p = ca.SX.sym("p", len(PARAMETERS))
    v = ca.SX.sym("v")
    return p, v, polynomial.characteristic_expressions(p, v)


def coefficients() -> ca.Function:
    """``[p, v] -> [a, da/dp]``: the characteristic coefficients and their (5, 26) Jacobian."""
    p, v, a = _symbols()
    coeffs = ca.vertcat(*a)
    return _stacked("sensitivity_coefficients", [p, v], [coeffs, ca.jacobian(coeffs, p)])


def weave() -> ca.Function:
    """``[p, v] -> [dF/dp, dF/dv, domega/dp, domega/dv]`` of the Hurwitz determinant over v**2."""
    p, v, a = _symbols()
    hurwitz = polynomial.hurwitz_determinant(a) / v**2
    omega = ca.sqrt(a[1] / a[3])
    return _stacked("sensitivity_weave", [p, v],
                    [ca.jacobian(hurwitz, p), ca.jacobian(hurwitz, v),
                     ca.jacobian(omega, p), ca.jacobian(omega, v)])


def capsize() -> ca.Function:
    """``[p, v] -> [dF/dp, dF/dv]`` of ``F = a0``."""
    p, v, a = _symbols()
    return _stacked("sensitivity_capsize", [p, v], [ca.jacobian(a[0], p), ca.jacobian(a[0], v)])


def double() -> ca.Function:
    """``[p, s, v] -> [dG/dp, dG/d(s, v)]`` of ``G = (P, dP/ds)``, each (2, .) column by column."""
    p, v, a = _symbols()
    s = ca.SX.sym("s")
    poly = polynomial.value(a, s)
    g = ca.vertcat(poly, ca.jacobian(poly, s))
    return _stacked("sensitivity_double", [p, s, v],
                    [ca.jacobian(g, p), ca.jacobian(g, ca.vertcat(s, v))])


__all__ = ["capsize", "coefficients", "double", "weave"]
