"""One entry point for solving a study: :func:`solve`, dispatching on ``method``.

As ``scipy.optimize.minimize``: :func:`solve` lower-cases ``method`` and
picks the solver from one table (:data:`METHODS`); every solver returns a
:class:`~bikecore.design.results.DesignResult` with the same counters, a
:class:`~bikecore.design.results.Status` and ``result.method`` equal to the
key asked for (``result.solver`` names the solver that gave it).
:func:`run_study` and :func:`nelder_mead` are the older entry points, kept.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from bikecore.design.checks import Call
from bikecore.design.designs import design_vector
from bikecore.design.problem import problem_of
from bikecore.design.results import METHOD_LEAST_SQUARES, METHOD_SQUARE, DesignResult
from bikecore.design.solvers.auto import solve_auto
from bikecore.design.solvers.exact import Start, prepare
from bikecore.design.solvers.ipopt import solve_least_squares
from bikecore.design.solvers.nelder_mead import (
    NelderMeadOptions,
    refuse_constraints,
    solve_nelder_mead,
)
from bikecore.design.solvers.newton import solve_newton
from bikecore.design.study import Study
from bikecore.errors import ParameterError


@dataclass(frozen=True)
class Request:
    """One call of :func:`solve`: the study, the method key, the start and options."""

    study: Study
    method: str
    start: Mapping[str, float] | None
    options: Mapping[str, Any]

    def call(self) -> Call:
        """The call, with the start design checked."""
        return Call(self.study, self.method, design_vector(self.study, self.start))


def _exact(request: Request, solver: str, run: Callable[[Start], DesignResult]
           ) -> DesignResult:
    start = prepare(request.call(), request.options, solver)
    return start if isinstance(start, DesignResult) else run(start)


def _auto(request: Request) -> DesignResult:
    call = request.call()
    square = problem_of(request.study).square is not None
    start = prepare(call, request.options, METHOD_SQUARE if square else METHOD_LEAST_SQUARES)
    return start if isinstance(start, DesignResult) else solve_auto(start)


def _newton(request: Request) -> DesignResult:
    if problem_of(request.study).square is None:
        raise ParameterError(
            f"method = 'newton': study {request.study.name} is not a square system (its "
            f"objective is not as many squared residuals as free variables): choose "
            f"'auto' or 'least_squares'")
    return _exact(request, METHOD_SQUARE, solve_newton)


def _least_squares(request: Request) -> DesignResult:
    return _exact(request, METHOD_LEAST_SQUARES, solve_least_squares)


def _nelder_mead(request: Request) -> DesignResult:
    refuse_constraints(request.study)
    return solve_nelder_mead(request.call(), NelderMeadOptions.of(request.options))


#: Method key (lower case) -> solver.
METHODS: dict[str, Callable[[Request], DesignResult]] = {
    "auto": _auto,
    "newton": _newton,
    "least_squares": _least_squares,
    "nelder-mead": _nelder_mead,
}


def solve(study: Study, method: str = "auto", *, start: Mapping[str, float] | None = None,
          options: Mapping[str, Any] | None = None) -> DesignResult:
    """Solve a design study.

    Parameters
    ----------
    study : Study
    method : str, optional
        One of :data:`METHODS`, case-insensitive:

        * ``"auto"`` (default): Newton's method on the square system where
          the study is one (as many squared target residuals and equality
          constraints as free variables, no inequality constraints), and
          IPOPT on the least-squares problem otherwise or if Newton's method
          finds no exact match;
        * ``"newton"``: the square system only;
        * ``"least_squares"``: IPOPT on the least-squares problem only;
        * ``"nelder-mead"``: scipy's Nelder-Mead on the objective computed
          directly (bounds only; a study with constraints is refused).
    start : mapping, optional
        Free-variable key -> start value, replacing the study's.
    options : mapping, optional
        IPOPT options for the exact-derivative methods, of
        :data:`bikecore.design.solver_options.OPTIONS` (added to
        :data:`~bikecore.design.IPOPT_DEFAULTS` and the study's ``[solver]``
        table; ``tol`` and ``max_iter`` apply to Newton's method too);
        ``xatol``, ``fatol``, ``maxfev`` for Nelder-Mead
        (:class:`~bikecore.design.solvers.nelder_mead.NelderMeadOptions`).

    Returns
    -------
    DesignResult
        ``method`` is the key asked for, ``solver`` the solver that gave the
        result. Failures are a status and a message.

    Raises
    ------
    ParameterError
        If ``method`` is unknown, ``start`` names an unknown variable or (for
        the exact-derivative methods) is outside the bounds, or an option is
        not allowed or its value is of the wrong type or out of range.

    Examples
    --------
    >>> from bikecore.design import load_study
    >>> r = solve(load_study("midracer"))
    >>> r.method, r.solver, r.status, r.nit, r.nfev
    ('auto', 'square system (Newton)', 'success', 4, 5)
    """
    key = method.lower()
    if key not in METHODS:
        raise ParameterError(f"method = {method!r}: choose one of {', '.join(METHODS)}")
    return METHODS[key](Request(study, key, start, options or {}))


def run_study(study: Study, start: Mapping[str, float] | None = None,
              options: Mapping[str, Any] | None = None, *,
              method: str = "auto") -> DesignResult:
    """Solve a design study with exact first and second derivatives.

    :func:`solve` with ``method`` ``"auto"`` (default: the square system by
    Newton's method where the study is one, else, and after it fails, least
    squares by IPOPT) or ``"least_squares"`` (IPOPT only). As with every
    solver, ``result.method`` is the method asked for and ``result.solver``
    the solver that gave the result, :data:`~bikecore.design.METHOD_SQUARE`
    or :data:`~bikecore.design.METHOD_LEAST_SQUARES`; after a failed
    square-system solve the message says why and ``evaluations`` and
    ``solve_time`` include that solve. The problem is built once per study
    and kept apart from it (:mod:`bikecore.design.cache`).

    Raises
    ------
    ParameterError
        If ``start`` is outside the bounds or names an unknown variable, or
        ``method`` is unknown.

    Examples
    --------
    >>> from bikecore.design import load_study
    >>> r = run_study(load_study("midracer"))
    >>> r.method, r.solver, r.status, r.objective < 1e-12
    ('auto', 'square system (Newton)', 'success', True)
    >>> r.evaluations
    {'n_call_residuals_and_jacobian': 5}
    >>> ls = run_study(load_study("midracer"), method="least_squares")
    >>> ls.method, ls.solver, ls.status
    ('least_squares', 'least squares (IPOPT)', 'success')
    >>> all(abs(ls.variables[k] - v) < 1e-8 * abs(v) for k, v in r.variables.items())
    True
    """
    if method not in ("auto", "least_squares"):
        raise ParameterError(f"method = {method!r}: choose 'auto' (square system where "
                             f"possible, else least squares) or 'least_squares'")
    return solve(study, method, start=start, options=options)


def nelder_mead(study: Study, start: Mapping[str, float] | None = None, *,
                xatol: float = 1e-4, fatol: float = 1e-4,
                maxfev: int | None = None) -> DesignResult:
    """Solve a study with Nelder-Mead, as the paper did with ``fminsearch``.

    ``solve(study, "nelder-mead", ...)``: scipy's Nelder-Mead on the
    objective computed directly, within the variables' bounds, from the same
    start as :func:`run_study`.

    Parameters
    ----------
    study : Study
    start : mapping, optional
        Free-variable key -> start value, replacing the study's.
    xatol, fatol : float, optional
        Absolute tolerances on the simplex's size (variable units) and
        objective spread; the defaults are ``fminsearch``'s ``TolX`` and
        ``TolFun``, 1e-4.
    maxfev : int, optional
        Largest number of evaluations; default 200 per variable, as
        ``fminsearch``.

    Returns
    -------
    DesignResult
        With ``evaluations = {"n_call_f": ...}``; the conditioning fields are
        computed at the solution from the exact reduced Hessian.

    Raises
    ------
    ParameterError
        If ``start`` is wrong, or the study has constraints.
    """
    return solve(study, "nelder-mead", start=start,
                 options={"xatol": xatol, "fatol": fatol, "maxfev": maxfev})
