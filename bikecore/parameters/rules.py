"""The physical-sense rules of a benchmark bicycle, as data.

Each :class:`Rule` names the parameter it is about, the condition it
requires and the message that explains a failure. :data:`RULES` lists them
in the order :func:`check_physical` tries them: a positive rear-frame mass,
wheelbase and gravity, non-negative other masses, radii and moments (skates
and point masses are allowed); a steer axis tilt strictly inside +-90
degrees; mass centres above the ground (each in parameter-vector order);
no spin moment on a wheel of zero radius; the rule of scale, which keeps
every term of the model within double precision
(:mod:`bikecore.parameters.scale`); then, per body, the triangle
inequality of the wheels' principal moments and the rear frame's and front
assembly's positive semi-definite tensors with their triangle inequality
(to the relative tolerance :data:`TRIANGLE_RTOL`); last, the whole
bicycle's positive definite mass matrix (:data:`MASS_MATRIX_RTOL`). The
conditions are written so that they hold for floats, arrays and CasADi
expressions alike: :func:`check_physical` applies them to one bicycle and
raises the first failure, :func:`physical_mask` to the rows of an (n, 26)
array at once, and :func:`expression` writes them as one CasADi expression,
which ``make derive`` writes as C (:mod:`bikecore.registry`): the library checks its inputs
there first and goes through the rules here only for a bicycle that breaks
one (for its tolerance and its message).
The rules on moments of inertia carry a tolerance
(:mod:`bikecore.parameters.tolerance`): measured data that breaks them by
measurement noise, or only through a moment that does not enter the
linearized equations, passes with a warning unless ``strict``.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from bikecore import compiled
from bikecore.compiled import evaluate_canonical
from bikecore.errors import ParameterError, ParameterTypeError, PhysicalSenseWarning
from bikecore.parameters import kinds, scale, tolerance
from bikecore.parameters.checks import real_array
from bikecore.parameters.facts import BODIES, PARAMETERS, names_of_kind
from bikecore.parameters.inertia import principal, tensor
from bikecore.parameters.kinds import both, either

if TYPE_CHECKING:
    import casadi as ca

#: Relative tolerance of the triangle inequality of principal moments.
TRIANGLE_RTOL = 1e-12

#: Parameter name -> a float (one bicycle) or an array of them (many).
Columns = Mapping[str, Any]


class ColumnsOfRows(dict[str, Any]):
    """Each parameter's values over many bicycles, and the (n, 26) rows they came from."""

    rows: NDArray[np.float64]


class Symbols(dict[str, Any]):
    """Each parameter as a CasADi symbol, and the symbolic vector they are the entries of."""

    vector: ca.SX


@dataclass(frozen=True)
class Rule:
    """One physical-sense rule of a benchmark parameter set."""

    parameter: str  #: the parameter a failure is reported against
    holds: Callable[[Columns], Any]  #: the condition (a bool, or an array of them)
    message: Callable[[Mapping[str, float]], str]  #: why one bicycle fails it
    #: for a rule measured data can break by noise: how far it is broken
    tolerance: tolerance.Tolerance | None = None


def triangle_ok(a: Any, b: Any, c: Any) -> Any:
    """Return whether ``a <= b + c`` to the relative tolerance :data:`TRIANGLE_RTOL`."""
    return a - (b + c) <= TRIANGLE_RTOL * (a + b + c)


def _sign_rule(name: str, holds: Callable[[Any], Any], text: str) -> Rule:
    return Rule(name, lambda p: holds(p[name]),
                lambda p: f"parameter {name} = {p[name]!r}: {text}")


def _lam_rule() -> Rule:
    def message(p: Mapping[str, float]) -> str:
        x = p["lam"]
        return (f"parameter lam = {x!r} rad ({math.degrees(x):.6g} deg): the steer "
                f"axis tilt must lie strictly between -pi/2 and pi/2 rad (-90 and "
                f"90 deg)")
    return Rule("lam", lambda p: both(-math.pi / 2 < p["lam"], p["lam"] < math.pi / 2),
                message)


def _height_rule(name: str) -> Rule:
    return _sign_rule(name, lambda x: x < 0,
                      f"the {BODIES[name[1]]}'s mass centre must be above the ground, "
                      f"{name} < 0 (m; z points down)")


def _one_parameter_rules() -> list[Rule]:
    """The rules on one parameter each, in parameter-vector order.

    The rear frame's mass ``mB`` must be positive; the other masses, the
    radii and the moments may be zero (skates for wheels, point masses),
    the whole bicycle's inertia being checked by :func:`_mass_matrix_rule`.
    """
    def positive(x: Any) -> Any:
        return x > 0

    def non_negative(x: Any) -> Any:
        return x >= 0

    rules = [_sign_rule("mB", positive, "the rear frame's mass must be positive (kg)")]
    rules += [_sign_rule(n, non_negative, "a mass must not be negative (kg)")
              for n in names_of_kind("mass") if n != "mB"]
    rules += [_sign_rule(n, non_negative, "a wheel radius must not be negative (m)")
              for n in names_of_kind("radius")]
    rules += [_sign_rule("w", positive, "the wheelbase must be positive (m)"),
              _sign_rule("g", positive, "gravity must be positive (m/s**2; z points down)"),
              _lam_rule(), _height_rule("zB"), _height_rule("zH")]
    rules += [_sign_rule(n, non_negative, "a moment of inertia must not be negative (kg m**2)")
              for n in names_of_kind("moment")]
    return sorted(rules, key=lambda r: PARAMETERS.index(r.parameter))


def _skate_rule(b: str) -> Rule:
    """A wheel of zero radius (a skate) has no spin moment."""
    def message(p: Mapping[str, float]) -> str:
        return (f"parameters r{b} = {p[f'r{b}']!r}, I{b}yy = {p[f'I{b}yy']!r}: the "
                f"{BODIES[b]} has zero radius and a spin moment; a wheel of zero "
                f"radius (a skate) must have I{b}yy = 0, its spin angular momentum "
                f"I{b}yy/r{b} per unit speed being undefined otherwise")
    return Rule(f"r{b}", lambda p: either(p[f"r{b}"] > 0, p[f"I{b}yy"] == 0), message)


def _wheel_rule(b: str) -> Rule:
    def message(p: Mapping[str, float]) -> str:
        return (f"parameters I{b}xx = {p[f'I{b}xx']!r}, I{b}yy = {p[f'I{b}yy']!r}: the "
                f"{BODIES[b]}'s principal moments I{b}xx, I{b}yy and I{b}zz = I{b}xx "
                f"must satisfy the triangle inequality, which requires I{b}yy <= 2 "
                f"I{b}xx (kg m**2)")
    return Rule(f"I{b}yy", lambda p: triangle_ok(p[f"I{b}yy"], p[f"I{b}xx"], p[f"I{b}xx"]),
                message)


def _definite_rule(b: str) -> Rule:
    """Body ``b``'s tensor is positive semi-definite (its moments are checked >= 0)."""
    def det(p: Columns) -> Any:
        ixx, _, izz, ixz = tensor(p, b)
        return ixx * izz - ixz * ixz

    def message(p: Mapping[str, float]) -> str:
        ixx, _, izz, ixz = tensor(p, b)
        return (f"parameters I{b}xx = {ixx!r}, I{b}zz = {izz!r}, I{b}xz = {ixz!r}: the "
                f"{BODIES[b]}'s inertia tensor is not positive semi-definite, I{b}xx "
                f"I{b}zz - I{b}xz**2 = {det(p):.6g} must not be negative (kg**2 m**4)")
    return Rule(f"I{b}xz", lambda p: det(p) >= 0, message)


def _body_triangle_rule(b: str) -> Rule:
    def message(p: Mapping[str, float]) -> str:
        ixx, iyy, izz, ixz = tensor(p, b)
        m = principal(p, b)
        return (f"parameters I{b}xx = {ixx!r}, I{b}yy = {iyy!r}, I{b}zz = {izz!r}, "
                f"I{b}xz = {ixz!r}: the {BODIES[b]}'s principal moments of inertia "
                f"{m[0]:.6g}, {m[1]:.6g} and {m[2]:.6g} break the triangle "
                f"inequality: {m[0]:.6g} exceeds the sum of the other two, "
                f"{m[1] + m[2]:.6g} (kg m**2)")
    return Rule(f"I{b}yy", lambda p: triangle_ok(*principal(p, b)), message)


def _tolerant(rule: Rule, tol: tolerance.Tolerance) -> Rule:
    """``rule``, which measured data may break by noise, with its tolerance."""
    return dataclasses.replace(rule, tolerance=tol)


#: Relative tolerance of the mass matrix's definiteness: ``det M`` must exceed
#: this times ``(M[0, 0] + M[1, 1])**2``, i.e. M's smaller eigenvalue must not
#: be lost to round-off beside the larger one.
MASS_MATRIX_RTOL = 1e-12


def _mass_matrix(p: Columns) -> Any:
    """M[0, 0], M[0, 1], M[1, 1].

    Floats for one bicycle, arrays for many, CasADi expressions for
    :class:`Symbols`. From the compiled generated C where it is available
    (as the model evaluates it), else from the CasADi virtual machine.
    """
    if isinstance(p, Symbols):  # as for many rows
        # The generated expressions import CasADi, already imported to make the symbols.
        from bikecore.generated import whipple

        m = whipple.canonical_expressions(p.vector)[0]
        return m[0, 0], m[0, 1], m[1, 1]
    if not isinstance(p["w"], np.ndarray):  # one bicycle: Python floats throughout
        row = np.fromiter((p[n] for n in PARAMETERS), np.float64, len(PARAMETERS))
        flat = evaluate_canonical(row.reshape(1, -1))[0].ravel().tolist()  # M first
        return flat[0], flat[1], flat[3]
    rows = p.rows if isinstance(p, ColumnsOfRows) else np.ascontiguousarray(
        np.stack([p[n] for n in PARAMETERS], axis=1), dtype=np.float64)
    m = evaluate_canonical(rows)[:, 0]  # M of each row
    return m[:, 0, 0], m[:, 0, 1], m[:, 1, 1]


def _mass_matrix_rule() -> Rule:
    """The whole bicycle's mass matrix M (lean, steer) is positive definite.

    Without it the equations of motion are singular. It follows the rule of
    scale (:mod:`bikecore.parameters.scale`), which keeps M finite; a
    bicycle that breaks that rule breaks this one too where M is not finite
    (a comparison with NaN is false), so the masks need no exception.
    """
    def scaled_det(m00: Any, m01: Any, m11: Any) -> Any:
        scale = m00 + m11
        a, b, c = (kinds.divide(m, scale) for m in (m00, m11, m01))
        return a * b - c * c

    def holds(p: Columns) -> Any:
        m00, m01, m11 = _mass_matrix(p)
        with np.errstate(all="ignore"):
            return both(both(m00 > 0, m11 > 0), scaled_det(m00, m01, m11) > MASS_MATRIX_RTOL)

    def message(p: Mapping[str, float]) -> str:
        m00, m01, m11 = _mass_matrix(p)
        small = MASS_MATRIX_RTOL * max(abs(m00), abs(m11))
        if m11 <= small:
            what = ("the steer has no inertia: give the front assembly or the front "
                    "wheel mass away from the steer axis, or moments about it")
        elif m00 <= small:
            what = "the lean has no inertia"
        else:
            what = "a combined lean and steer motion moves no mass"
        det = m00 * m11 - m01 * m01
        return (f"the mass matrix of lean and steer M = [[{m00:.6g}, {m01:.6g}], "
                f"[{m01:.6g}, {m11:.6g}]] (kg m**2) is not positive definite, det M = "
                f"{det:.6g} (kg**2 m**4), so the equations of motion are singular; "
                f"{what}")
    return Rule("mH", holds, message)


#: The rules, in the order :func:`check_physical` tries them.
RULES: tuple[Rule, ...] = (
    *_one_parameter_rules(),
    _skate_rule("R"), _skate_rule("F"),
    *(Rule(*triple) for triple in scale.rules()),
    _tolerant(_wheel_rule("R"), tolerance.wheel("R")),
    _tolerant(_wheel_rule("F"), tolerance.wheel("F")),
    _tolerant(_definite_rule("B"), tolerance.definite("B")),
    _tolerant(_body_triangle_rule("B"), tolerance.triangle("B")),
    _tolerant(_definite_rule("H"), tolerance.definite("H")),
    _tolerant(_body_triangle_rule("H"), tolerance.triangle("H")),
    _mass_matrix_rule(),
)


#: Where the rules on moments, which read the uncertainties, begin in :data:`RULES`.
_TOLERANT = next(i for i, rule in enumerate(RULES) if rule.tolerance is not None)


def check_physical(p: Mapping[str, float], uncertainties: Mapping[str, float] | None = None,
                   strict: bool = False) -> tuple[str, ...]:
    """Check ``p`` against :data:`RULES`; return the warnings, raise the first error.

    Parameters
    ----------
    p : Mapping[str, float]
        All 26 parameters as finite floats (see
        :func:`bikecore.parameters.validate`, which calls this).
    uncertainties : Mapping[str, float], optional
        Standard deviations of some parameters, finite and not negative,
        which set how large a break of a rule on moments counts as
        measurement noise (:mod:`bikecore.parameters.tolerance`). They are
        checked against the rule of scale
        (:func:`bikecore.parameters.scale.check_uncertainties`) once the
        values pass it, before any rule reads them.
    strict : bool
        Make every broken rule an error, noise or not.

    Returns
    -------
    tuple of str
        One message per tolerated break: the rule, the numbers, the margin
        and why the analysis goes on.

    Raises
    ------
    ParameterError
        For the first rule broken beyond its tolerance (or at all, if
        ``strict``), or an uncertainty beyond the rule of scale
        (``section="uncertainties"``).
    """
    notes: list[str] = []
    _apply(RULES[:_TOLERANT], p, None, strict, notes)
    if uncertainties:
        scale.check_uncertainties(p, uncertainties)
    _apply(RULES[_TOLERANT:], p, uncertainties, strict, notes)
    return tuple(notes)


def _apply(rules: tuple[Rule, ...], p: Mapping[str, float],
           uncertainties: Mapping[str, float] | None, strict: bool, notes: list[str]) -> None:
    """Check ``p`` against ``rules``: note each tolerated break, raise the first error."""
    for rule in rules:
        if rule.holds(p):
            continue
        message = rule.message(p)
        if rule.tolerance is not None and not strict:
            verdict = tolerance.assess(rule.tolerance, p, uncertainties)
            message = f"{message}; {verdict.text}"
            if verdict.tolerated:
                notes.append(message)
                continue
        raise ParameterError(message, parameter=rule.parameter, section="parameters")


def expression(p: ca.SX, strict: bool = True) -> ca.SX:
    """1 where the parameter vector ``p`` (CasADi SX, 26) is finite and passes every rule.

    Every rule of :data:`RULES` as it is written: ``strict``, a bicycle
    that breaks a rule within its tolerance gives 0 (its warning comes from
    :func:`check_physical`); otherwise the tolerances of measured moments
    for data without stated uncertainties apply, as in :func:`physical_mask`.
    """
    # CasADi only to build the expression (make derive, the fallback without a compiler).
    import casadi as ca

    symbols = Symbols({n: p[i] for i, n in enumerate(PARAMETERS)})
    symbols.vector = p
    holds = [ca.fabs(p[i]) < math.inf for i in range(len(PARAMETERS))]
    for rule in RULES:
        h = rule.holds(symbols)
        if rule.tolerance is not None and not strict:
            h = either(h, tolerance.tolerated_rows(rule.tolerance, symbols))
        holds.append(h)
    out = holds[0]
    for h in holds[1:]:
        out = ca.logic_and(out, h)
    return out


@functools.cache
def function() -> ca.Function:
    """CasADi Function ``p -> [strict, tolerant]``: :func:`expression` both ways.

    Compiled to C as ``physical``.
    """
    # CasADi only to build the expression (make derive, the fallback without a compiler).
    import casadi as ca

    p = ca.SX.sym("p", len(PARAMETERS))
    out = ca.vertcat(expression(p), expression(p, strict=False))
    return ca.Function("physical", [p], [out], ["p"], ["ok"])


def compiled_mask(rows: NDArray[np.float64], strict: bool = False) -> NDArray[np.bool_] | None:
    """:func:`physical_mask` of an (n, 26) array from the compiled C of :func:`function`.

    ``None`` where the compiled path is not available.
    """
    out = compiled.batch("physical", rows, 2)
    return None if out is None else out[:, 0 if strict else 1] != 0


def check_vectors(vec: NDArray[np.float64], passed: NDArray[np.bool_] | None = None) -> None:
    """Check a (26,) vector or the rows of an (n, 26) array as ``parameter_vector`` does.

    Raises the first error as :func:`check_physical` would (naming the row
    of an array; a value that is not finite first), and issues each
    tolerated break of one bicycle as a
    :class:`~bikecore.errors.PhysicalSenseWarning`; the rows of an array
    are checked at once by :func:`physical_mask`, so their tolerated breaks
    are not warned about one by one. ``passed`` (shape (n,), or (1,) for one
    bicycle) marks the rows known to pass: for an array, with the
    tolerances; for one bicycle, by breaking no rule at all (so that there
    is nothing to warn of), as the compiled outputs of the checked
    canonical matrices and of the critical speeds say. Without it the
    compiled rules (:func:`compiled_mask`) find them.
    """
    if passed is None:
        passed = compiled_mask(vec.reshape(-1, len(PARAMETERS)), vec.ndim == 1)
    if passed is not None and passed.all():
        return
    if not np.isfinite(vec).all():
        index = np.argwhere(~np.isfinite(vec))[0]
        name = PARAMETERS[index[-1]]
        where = f" of bicycle {index[0]}" if vec.ndim == 2 else ""
        raise ParameterError(
            f"parameter {name}{where} = {vec[tuple(index)]}: it must be a "
            f"finite number", parameter=name)
    if vec.ndim == 1:
        for note in check_physical(dict(zip(PARAMETERS, vec.tolist()))):
            warnings.warn(note, PhysicalSenseWarning, stacklevel=3)
        return
    ok = physical_mask(vec) if passed is None else passed
    if ok.all():
        return
    i = int(np.flatnonzero(~ok)[0])
    try:
        check_physical(dict(zip(PARAMETERS, vec[i].tolist())))
    except ParameterError as err:
        raise ParameterError(f"bicycle {i}: {err}", parameter=err.parameter,
                             section=err.section) from None


def physical_mask(p: Any, strict: bool = False) -> NDArray[np.bool_]:
    """For each row of an (n, 26) array, whether it passes the rules of ``validate``.

    The same rules as ``validate`` (finite values, then every rule of
    :data:`RULES`, with the tolerances of measured moments for data without
    stated uncertainties), vectorized: by the compiled C of :func:`function`
    where it is available, else by :func:`rule_mask` in NumPy.

    Parameters
    ----------
    p : array_like
        Shape (n, 26), columns in :data:`bikecore.PARAMETERS` order.
    strict : bool
        Refuse every broken rule, tolerated or not.

    Returns
    -------
    numpy.ndarray
        Shape (n,), bool.

    Raises
    ------
    ParameterTypeError
        If ``p`` is not of shape (n, 26), or does not hold real numbers
        (complex, masked and object arrays are refused).

    Examples
    --------
    >>> import bikecore
    >>> good = bikecore.parameter_vector(bikecore.benchmark_parameters())
    >>> tilted = good.copy()
    >>> tilted[PARAMETERS.index("lam")] = 2.0  # beyond 90 degrees
    >>> physical_mask(np.stack([good, tilted])).tolist()
    [True, False]
    """
    P = real_array(p, "parameters", "an (n, 26) array of real numbers")
    if P.ndim != 2 or P.shape[1] != len(PARAMETERS):
        raise ParameterTypeError(f"parameters have shape {P.shape}: give (n, 26)")
    ok = compiled_mask(P, strict)
    return rule_mask(P, strict) if ok is None else ok


def rule_mask(P: NDArray[np.float64], strict: bool = False) -> NDArray[np.bool_]:
    """:func:`physical_mask` of an (n, 26) array through the rules here, in NumPy."""
    columns = np.ascontiguousarray(P.T)  # each parameter's values contiguous
    col = ColumnsOfRows({n: columns[i] for i, n in enumerate(PARAMETERS)})
    col.rows = np.ascontiguousarray(P)
    with np.errstate(all="ignore"):
        ok = np.isfinite(columns).all(axis=0)
        for rule in RULES:
            holds = np.asarray(rule.holds(col), dtype=np.bool_)
            if rule.tolerance is not None and not strict and not holds.all():
                broken = np.flatnonzero(~holds)  # tolerances only where it is broken
                rows = {n: values[broken] for n, values in col.items()}
                holds = holds.copy()
                holds[broken] = tolerance.tolerated_rows(rule.tolerance, rows)
            ok &= holds
    return np.asarray(ok, dtype=np.bool_)


__all__ = ["MASS_MATRIX_RTOL", "RULES", "Rule", "TRIANGLE_RTOL", "check_physical",
           "check_vectors", "compiled_mask", "expression", "physical_mask", "rule_mask",
           "triangle_ok"]
