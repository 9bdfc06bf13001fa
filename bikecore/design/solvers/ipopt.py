"""IPOPT on a study's least-squares problem, with exact first and second derivatives.

IPOPT through CasADi's ``nlpsol`` minimizes the objective over the NLP
variables (the free variables divided by their scales, and the auxiliary
variables), subject to the defining equations (each divided by its
derivative with respect to its variable at the start), ``a1/a3 >=
OMEGA2_MIN`` at each weave speed and the study's constraints, with exact
gradients, Jacobians and Hessians of the Lagrangian.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bikecore.design.checks import Outcome, failed, finish, finite_or
from bikecore.design.results import (
    IPOPT_STATUS,
    METHOD_LEAST_SQUARES,
    SQUARE_CALLS,
    DesignResult,
    Status,
)
from bikecore.design.solvers.exact import SINGULAR, Start
from bikecore.design.solvers.newton import NewtonRun

_COUNTS = ("n_call_nlp_f", "n_call_nlp_g", "n_call_nlp_grad_f", "n_call_nlp_jac_g",
           "n_call_nlp_hess_l")


def _g_scale(start: Start) -> NDArray | None:
    """1 / the largest derivative of each defining equation at the start; None if 0."""
    prob = start.prob
    Gy = np.asarray(prob.jac_G_y(start.call.x0, start.y0, start.r))
    row = np.abs(Gy).max(axis=1) if prob.n_y else np.zeros(0)
    if np.any(~np.isfinite(row)) or np.any(row == 0):
        return None
    return 1.0 / row


def _violation(prob: Any, z: NDArray, g: NDArray) -> float:
    return float(max(0.0, np.max(prob.lbg - g, initial=0.0), np.max(g - prob.ubg, initial=0.0),
                     np.max(prob.lbx - z, initial=0.0), np.max(z - prob.ubx, initial=0.0)))


def solve_least_squares(start: Start, newton: NewtonRun | None = None,
                        note: str = "") -> DesignResult:
    """Solve the least-squares problem from the prepared start.

    ``newton`` is the square-system attempt that came first, if any (its
    scaling is reused, its calls and time are counted); ``note``, why it was
    not the answer, is added to the message.
    """
    call, prob = start.call, start.prob
    g_scale = newton.g_scale if newton is not None else _g_scale(start)
    if g_scale is None:
        return failed(call, Status.UNDEFINED_AT_START, SINGULAR, METHOD_LEAST_SQUARES)
    p = np.concatenate([prob.x_scale, g_scale, start.r])
    z0 = np.concatenate([call.x0 / prob.x_scale, start.y0])
    earlier = newton.seconds if newton is not None else 0.0
    try:
        solver = prob.solver(start.options)
        t0 = time.perf_counter()
        sol = solver(x0=z0, p=p, lbx=prob.lbx, ubx=prob.ubx, lbg=prob.lbg, ubg=prob.ubg)
        elapsed = time.perf_counter() - t0 + earlier
    except RuntimeError as err:
        return failed(call, Status.SOLVER_ERROR, f"IPOPT failed: {err}{note}",
                      METHOD_LEAST_SQUARES)
    stats = solver.stats()
    z = np.asarray(sol["x"]).ravel()
    raw = stats.get("return_status", "unknown")
    status = IPOPT_STATUS.get(raw, Status.SOLVER_ERROR)
    message = f"IPOPT: {raw}"
    counts = {k: int(stats.get(k, 0)) for k in _COUNTS}
    if newton is not None:
        counts[SQUARE_CALLS] = newton.calls
    x = z[:prob.n_x] * prob.x_scale
    bad = finite_or(status, Status.INVALID_NUMBER, x)
    if bad is not None:
        return failed(call, bad, message + note, METHOD_LEAST_SQUARES)
    return finish(call, Outcome(METHOD_LEAST_SQUARES, status, message, x,
                                int(stats.get("iter_count", 0)), counts, elapsed,
                                _violation(prob, z, np.asarray(sol["g"]).ravel()),
                                z[prob.n_x:], note))
