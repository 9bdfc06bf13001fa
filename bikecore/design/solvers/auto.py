"""The default solve: the square system where the study is one, else least squares.

Newton's method on the square system is tried first when the study is one
(:mod:`~bikecore.design.solvers.newton`); if it gives up, or its solution
fails the check (no exact match within reach, a bound in the way, another
root), IPOPT solves the least-squares problem from the same start
(:mod:`~bikecore.design.solvers.ipopt`), and the message says why.
"""

from __future__ import annotations

from bikecore.design.checks import failed, finish
from bikecore.design.results import METHOD_SQUARE, DesignResult, Status
from bikecore.design.solvers import newton
from bikecore.design.solvers.exact import SINGULAR, Start
from bikecore.design.solvers.ipopt import solve_least_squares


def solve_auto(start: Start) -> DesignResult:
    """Solve the square system if the study is one, falling back to least squares."""
    if start.prob.square is None:
        return solve_least_squares(start)
    run = newton.attempt(start)
    if run.g_scale is None:
        return failed(start.call, Status.UNDEFINED_AT_START, SINGULAR, METHOD_SQUARE)
    if run.converged:
        checked = newton.checked_solution(start, run)
        if checked.status == Status.SUCCESS:
            return finish(start.call, newton.outcome(start, run, Status.SUCCESS), checked)
        note = (f"; the square system was tried first: Newton's method converged "
                f"in {run.iterations} iterations ({run.calls} calls), but "
                f"{checked.status}: {checked.message}")
    else:
        note = (f"; the square system was tried first: Newton's method gave up, "
                f"{run.message} ({run.calls} calls)")
    return solve_least_squares(start, run, note)
