"""Newton's method on a study's square system: an exact match of its targets.

When every objective term is a sum of squared residuals, the study has no
inequality constraints, and the residuals and equality constraints are as
many as the free variables, an exact match (objective 0) solves the square
system ``R(w) = [G(x, y); residuals(x, y); equalities(x, y)] = 0`` in all
unknowns ``w = [x; y]``. It is solved by Newton's method with the exact
Jacobian (one CasADi call per point for the residuals and the Jacobian) and
a backtracking line search on the squared residuals (Armijo's condition)
that keeps every iterate within the bounds.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from bikecore.design.checks import Checked, Outcome, check, failed, finish
from bikecore.design.measure import state
from bikecore.design.problem import OMEGA2_MIN, Problem
from bikecore.design.results import METHOD_SQUARE, SQUARE_CALLS, DesignResult, Status
from bikecore.design.solvers.exact import SINGULAR, Start

#: Newton's method on a square system gives up after this many iterations
#: (or IPOPT's ``max_iter`` if smaller) ...
SQUARE_MAX_ITER = 30
#: ... or when a step has been halved this many times without the squared
#: residuals decreasing enough (Armijo's condition, 1e-4 of the decrease the
#: linearization predicts) or leaving the bounds.
SQUARE_MAX_HALVINGS = 12


@dataclass
class NewtonRun:
    """The outcome of Newton's method on a study's square system."""

    converged: bool
    message: str
    w: NDArray  #: the last iterate, [x; y] in the variables' own units
    iterations: int
    calls: int  #: evaluations of the residuals with their Jacobian
    seconds: float
    violation: float  #: largest defining-equation or branch-condition violation
    g_scale: NDArray | None  #: None if G_y is singular at the start


@dataclass
class _Point:
    """An iterate with its residuals R, Jacobian J, branch values B and merit."""

    w: NDArray
    R: NDArray
    J: NDArray
    B: NDArray
    sR: NDArray  #: scaled residuals
    merit: float  #: |sR|**2


class _System:
    """The square system's function, counting its calls."""

    def __init__(self, prob: Problem, numbers: Sequence[float] | NDArray):
        assert prob.square is not None
        self.fn = prob.square
        self.numbers = np.asarray(numbers, dtype=float)
        self.m = prob.n_x + prob.n_y
        self.calls = 0
        self.scale = np.ones(self.m)

    def point(self, w: NDArray) -> _Point:
        m = self.m
        out = self.fn(np.concatenate([w, self.numbers])).full().ravel()
        self.calls += 1
        R, J, B = out[:m], out[m:m + m * m].reshape(m, m, order="F"), out[m + m * m:]
        sR = R * self.scale
        return _Point(w, R, J, B, sR, float(sR @ sR))


def _line_search(system: _System, p: _Point, step: NDArray, lo: NDArray,
                 hi: NDArray) -> _Point | None:
    alpha = 1.0
    for _ in range(SQUARE_MAX_HALVINGS + 1):
        trial = p.w + alpha * step
        if np.all(trial >= lo) and np.all(trial <= hi):
            t = system.point(trial)
            if t.merit <= (1.0 - 2e-4 * alpha) * p.merit:  # Armijo on |R|**2 / 2
                return t
        alpha *= 0.5
    return None


def _step(p: _Point) -> NDArray | str:
    """Newton's step, or why there is none."""
    try:
        step = np.linalg.solve(p.J, -p.R)
    except np.linalg.LinAlgError:
        return "the Jacobian is singular"
    if not np.all(np.isfinite(step)):
        return "the Jacobian is singular or not finite"
    return step


def _violation(p: _Point, n_y: int, n_eq: int) -> float:
    m = p.sR.size
    return float(max(np.max(np.abs(p.sR[:n_y]), initial=0.0),
                     np.max(np.abs(p.sR[m - n_eq:]), initial=0.0) if n_eq else 0.0))


def newton_square(prob: Problem, w0: NDArray, r: Sequence[float] | NDArray, tol: float,
                  max_iter: int) -> NewtonRun:
    """Newton's method with backtracking on ``R(w) = [G; residuals; equalities] = 0``.

    A trial step is evaluated only if it stays within the bounds. The
    defining equations ``G`` are scaled by their derivative with respect to
    their variable at the start (as for IPOPT), so that every residual is in
    the units of a quantity; Newton's steps do not depend on this scaling,
    the merit ``|R|**2`` and the test ``max |R| <= tol`` do.
    """
    t0 = time.perf_counter()
    system = _System(prob, r)
    n_y = prob.n_y
    p = system.point(w0)
    row = np.abs(p.J[:n_y, prob.n_x:]).max(axis=1) if n_y else np.zeros(0)
    if not np.all(np.isfinite(row)) or np.any(row == 0):
        return NewtonRun(False, "singular at the start", w0, 0, system.calls,
                         time.perf_counter() - t0, math.inf, None)
    system.scale[:n_y] = 1.0 / row
    p = _Point(p.w, p.R, p.J, p.B, p.R * system.scale, 0.0)
    p.merit = float(p.sR @ p.sR)
    iterations = 0
    while True:
        if not math.isfinite(p.merit):  # (a Jacobian that is not finite: the step is not)
            message = "a residual is not finite"
            break
        if np.max(np.abs(p.sR)) <= tol:
            if p.B.size and np.min(p.B) < OMEGA2_MIN:
                message = (f"converged where a weave frequency is not real "
                           f"(a1/a3 = {np.min(p.B):.3g})")
                break
            return NewtonRun(True, f"converged in {iterations} iterations", p.w, iterations,
                             system.calls, time.perf_counter() - t0,
                             _violation(p, n_y, prob.n_equalities), system.scale[:n_y])
        if iterations >= max_iter:
            message = f"no convergence in {iterations} iterations"
            break
        step = _step(p)
        if isinstance(step, str):
            message = step
            break
        trial = _line_search(system, p, step, prob.w_lower, prob.w_upper)
        if trial is None:
            message = (f"no step along Newton's direction decreases the residuals "
                       f"within the bounds (iteration {iterations + 1})")
            break
        p, iterations = trial, iterations + 1
    return NewtonRun(False, message, p.w, iterations, system.calls,
                     time.perf_counter() - t0, math.inf, system.scale[:n_y])


def attempt(start: Start) -> NewtonRun:
    """Newton's method on the square system from the prepared start."""
    opts = start.options
    w0 = np.concatenate([start.call.x0, start.y0])
    return newton_square(start.prob, w0, start.r, float(opts["tol"]),
                         min(int(opts["max_iter"]), SQUARE_MAX_ITER))


def checked_solution(start: Start, run: NewtonRun) -> Checked:
    """Newton's converged solution, evaluated directly and checked."""
    study, n_x = start.call.study, start.prob.n_x
    at = state(study, run.w[:n_x])
    return check(study, at, start.ref, Status.SUCCESS, f"Newton: {run.message}",
                 run.w[n_x:])


def outcome(start: Start, run: NewtonRun, status: Status) -> Outcome:
    """The result of a Newton run, to be checked and filled in."""
    return Outcome(METHOD_SQUARE, status, f"Newton: {run.message}", run.w[:start.prob.n_x],
                   run.iterations, {SQUARE_CALLS: run.calls}, run.seconds, run.violation,
                   run.w[start.prob.n_x:])


def solve_newton(start: Start) -> DesignResult:
    """Solve the square system only (method ``"newton"``).

    A run that gives up is a result at its last iterate with status
    ``no_convergence``.
    """
    run = attempt(start)
    if run.g_scale is None:
        return failed(start.call, Status.UNDEFINED_AT_START, SINGULAR, METHOD_SQUARE)
    if run.converged:
        return finish(start.call, outcome(start, run, Status.SUCCESS),
                      checked_solution(start, run))
    return finish(start.call, outcome(start, run, Status.NO_CONVERGENCE))
