"""Results of a solve: one result type, one status enumeration, one table of messages.

Every solver returns a :class:`DesignResult` (like scipy's
``OptimizeResult``): the solution, its objective computed directly, a
:class:`Status` and a message, the solver's evaluation counts by function
(``evaluations``) and the same counters for every solver (``nit``,
``nfev``, ``njev``, ``nhev``), and the conditioning at the solution.

Every solver ends here (:func:`finish`): its solution is evaluated directly
(critical speeds and eigenvalues by :mod:`bikecore.speeds` and
:mod:`bikecore.eig`), checked against the solver's own auxiliary variables
(the same branch?) and the targets (met within their tolerances?), and
filled into a :class:`DesignResult` with the exact reduced Hessian and its
conditioning (:func:`conditioning`). A solve that cannot start or run is a
result at the start design with its status (:func:`failed`).
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bikecore.design.measure import State, quantity_table, speeds_of
from bikecore.design.problem import Problem
from bikecore.design.study import Study, all_variables

#: :attr:`DesignResult.solver` of the three solvers.
METHOD_SQUARE = "square system (Newton)"
METHOD_LEAST_SQUARES = "least squares (IPOPT)"
METHOD_NELDER_MEAD = "nelder-mead"

#: Key of :attr:`DesignResult.evaluations` for the square-system solve: its
#: calls, each evaluating the residuals and their exact Jacobian at one point.
SQUARE_CALLS = "n_call_residuals_and_jacobian"


class Status(enum.StrEnum):
    """:attr:`DesignResult.status`: ``success`` or a short word naming the failure."""

    SUCCESS = "success"
    ACCEPTABLE = "acceptable"
    INFEASIBLE = "infeasible"
    MAX_ITERATIONS = "max_iterations"
    MAX_EVALUATIONS = "max_evaluations"
    MAX_TIME = "max_time"
    RESTORATION_FAILED = "restoration_failed"
    STEP_TOO_SMALL = "step_too_small"
    DIVERGING = "diverging"
    STEP_FAILED = "step_failed"
    INVALID_NUMBER = "invalid_number"
    INVALID_OPTION = "invalid_option"
    TOO_FEW_DEGREES_OF_FREEDOM = "too_few_degrees_of_freedom"
    STOPPED = "stopped"
    FEASIBLE_POINT_FOUND = "feasible_point_found"
    INVALID_PROBLEM_DEFINITION = "invalid_problem_definition"
    UNRECOVERABLE_EXCEPTION = "unrecoverable_exception"
    NONIPOPT_EXCEPTION_THROWN = "nonipopt_exception_thrown"
    INSUFFICIENT_MEMORY = "insufficient_memory"
    INTERNAL_ERROR = "internal_error"
    NO_CONVERGENCE = "no_convergence"
    UNDEFINED_AT_START = "undefined_at_start"
    BRANCH_CHANGED = "branch_changed"
    TARGET_NOT_MET = "target_not_met"
    SOLVER_ERROR = "solver_error"

    def __repr__(self) -> str:
        # A drop-in for the plain strings statuses were: shown as "'success'".
        return repr(self.value)

    @property
    def description(self) -> str:
        """What the status means, in words (:data:`STATUS_MESSAGES`)."""
        return STATUS_MESSAGES[self]


#: What each status means.
STATUS_MESSAGES: dict[Status, str] = {
    Status.SUCCESS: "solved: converged, on the branches the direct computation gives, "
                    "every target met",
    Status.ACCEPTABLE: "IPOPT stopped at its acceptable (looser) tolerance",
    Status.INFEASIBLE: "IPOPT found the constraints infeasible",
    Status.MAX_ITERATIONS: "the iteration limit was reached",
    Status.MAX_EVALUATIONS: "the evaluation limit was reached",
    Status.MAX_TIME: "the time limit was reached",
    Status.RESTORATION_FAILED: "IPOPT's feasibility restoration failed",
    Status.STEP_TOO_SMALL: "IPOPT's search direction became too small",
    Status.DIVERGING: "the iterates diverged",
    Status.STEP_FAILED: "IPOPT could not compute a step",
    Status.INVALID_NUMBER: "a function gave a number that is not finite",
    Status.INVALID_OPTION: "an IPOPT option is invalid",
    Status.TOO_FEW_DEGREES_OF_FREEDOM: "more equality constraints than unknowns",
    Status.STOPPED: "stopped on request",
    Status.FEASIBLE_POINT_FOUND: "IPOPT found a feasible point (square problem)",
    Status.INVALID_PROBLEM_DEFINITION: "IPOPT found the problem ill-defined",
    Status.UNRECOVERABLE_EXCEPTION: "IPOPT met an unrecoverable exception",
    Status.NONIPOPT_EXCEPTION_THROWN: "a function raised an exception inside IPOPT",
    Status.INSUFFICIENT_MEMORY: "IPOPT ran out of memory",
    Status.INTERNAL_ERROR: "IPOPT had an internal error",
    Status.NO_CONVERGENCE: "Newton's method on the square system gave up",
    Status.UNDEFINED_AT_START: "a quantity does not exist (or is singular) at the start",
    Status.BRANCH_CHANGED: "the solver followed another root than the direct computation's",
    Status.TARGET_NOT_MET: "a minimum was found, but a target is further than its tolerance",
    Status.SOLVER_ERROR: "the solver failed",
}

#: The short words of :attr:`DesignResult.status` for IPOPT's return codes.
IPOPT_STATUS: dict[str, Status] = {
    "Solve_Succeeded": Status.SUCCESS,
    "Solved_To_Acceptable_Level": Status.ACCEPTABLE,
    "Infeasible_Problem_Detected": Status.INFEASIBLE,
    "Maximum_Iterations_Exceeded": Status.MAX_ITERATIONS,
    "Maximum_CpuTime_Exceeded": Status.MAX_TIME,
    "Maximum_WallTime_Exceeded": Status.MAX_TIME,
    "Restoration_Failed": Status.RESTORATION_FAILED,
    "Search_Direction_Becomes_Too_Small": Status.STEP_TOO_SMALL,
    "Diverging_Iterates": Status.DIVERGING,
    "Error_In_Step_Computation": Status.STEP_FAILED,
    "Invalid_Number_Detected": Status.INVALID_NUMBER,
    "Invalid_Option": Status.INVALID_OPTION,
    "Not_Enough_Degrees_Of_Freedom": Status.TOO_FEW_DEGREES_OF_FREEDOM,
    "User_Requested_Stop": Status.STOPPED,
    "Feasible_Point_Found": Status.FEASIBLE_POINT_FOUND,
    "Invalid_Problem_Definition": Status.INVALID_PROBLEM_DEFINITION,
    "Unrecoverable_Exception": Status.UNRECOVERABLE_EXCEPTION,
    "NonIpopt_Exception_Thrown": Status.NONIPOPT_EXCEPTION_THROWN,
    "Insufficient_Memory": Status.INSUFFICIENT_MEMORY,
    "Internal_Error": Status.INTERNAL_ERROR,
}

#: Which counters each evaluation count adds to: ``nfev`` (objective,
#: constraints or residuals), ``njev`` (their first derivatives), ``nhev``
#: (second derivatives).
COUNTERS: dict[str, tuple[str, ...]] = {
    SQUARE_CALLS: ("nfev", "njev"),
    "n_call_nlp_f": ("nfev",),
    "n_call_nlp_g": ("nfev",),
    "n_call_nlp_grad_f": ("njev",),
    "n_call_nlp_jac_g": ("njev",),
    "n_call_nlp_hess_l": ("nhev",),
    "n_call_f": ("nfev",),
}


def fmt_speed(v: float | None) -> str:
    """A speed in m/s for a summary, ``none`` if there is none."""
    return "none" if v is None else f"{v:.6f}"


@dataclass(frozen=True)
class DesignResult:
    """The outcome of a solve (:func:`~bikecore.design.solve`), like scipy's ``OptimizeResult``.

    Attributes
    ----------
    study : str
        The study's name.
    method : str
        The method asked for: the key of :func:`~bikecore.design.solve`
        (``"auto"``, ``"newton"``, ``"ipopt"``, ``"nelder-mead"``).
    solver : str
        The solver that gave the result: :data:`METHOD_SQUARE`
        (``"square system (Newton)"``), :data:`METHOD_LEAST_SQUARES`
        (``"least squares (IPOPT)"``) or :data:`METHOD_NELDER_MEAD`.
    status : Status
        ``"success"``, or a short word naming the failure (see
        :class:`Status` and :data:`STATUS_MESSAGES`).
    success : bool
        ``status == "success"``.
    message : str
        What happened, in words.
    variables : dict
        ``"<configuration>.<name>"`` -> value, free variables first, then
        coupled ones.
    start : dict
        The start design (free variables).
    objective : float
        Objective at the solution, computed directly (for the Midracer, the
        eq. 3 value from the critical speeds).
    iterations : int
        Newton's, IPOPT's or Nelder-Mead's iterations (after a failed
        square-system solve, IPOPT's); also ``nit``.
    evaluations : dict
        Counts of evaluations, as the solvers report them: the square
        system's ``n_call_residuals_and_jacobian`` (each call evaluates the
        residuals and their exact Jacobian at one point); IPOPT's
        ``n_call_nlp_f``, ``n_call_nlp_g``, ``n_call_nlp_grad_f``,
        ``n_call_nlp_jac_g``, ``n_call_nlp_hess_l`` (with the square system's
        count if it was tried first); Nelder-Mead's ``n_call_f``. The
        counters ``nfev``, ``njev`` and ``nhev`` sum them (:data:`COUNTERS`).
    solve_time : float
        Wall time of the solve, s, without building the solvers (for a
        least-squares result after a failed square-system solve, both).
    constraint_violation : float
        Largest violation of the constraints and bounds at the solution
        (defining equations scaled to the units of their variable, m/s or
        1/s; constraints in their quantities' units); 0 for Nelder-Mead
        apart from its bounds.
    weave_speeds, capsize_speeds : dict
        Configuration -> weave and capsize speed (m/s, ``None`` if none) at
        the solution, from :func:`bikecore.speeds.critical_speeds`.
    quantities : dict
        Label -> value of every quantity used, at the solution.
    parameters : dict
        Configuration -> benchmark parameters at the solution.
    gradient : dict or None
        Exact reduced gradient of the objective at the solution.
    hessian : numpy.ndarray or None
        Exact reduced Hessian of the objective with respect to the free
        variables (constraints other than the defining equations ignored),
        in their units.
    hessian_eigenvalues : numpy.ndarray or None
        Its eigenvalues, ascending.
    flattest_direction : dict or None
        The unit eigenvector of the eigenvalue of least magnitude, per
        free variable in its own units: the direction in which the objective
        changes least.
    condition_number : float or None
        Ratio of the largest to the smallest eigenvalue magnitude.
    """

    study: str
    method: str
    solver: str
    status: Status
    message: str
    variables: dict[str, float]
    start: dict[str, float]
    objective: float
    iterations: int
    evaluations: dict[str, int]
    solve_time: float
    constraint_violation: float
    weave_speeds: dict[str, float | None]
    capsize_speeds: dict[str, float | None]
    quantities: dict[str, Any]
    parameters: dict[str, dict[str, float]]
    gradient: dict[str, float] | None = None
    hessian: NDArray | None = None
    hessian_eigenvalues: NDArray | None = None
    flattest_direction: dict[str, float] | None = None
    condition_number: float | None = None

    @property
    def success(self) -> bool:
        """True if the status is ``"success"``."""
        return self.status == Status.SUCCESS

    def _counter(self, name: str) -> int:
        return sum(n for key, n in self.evaluations.items() if name in COUNTERS.get(key, ()))

    @property
    def nit(self) -> int:
        """Iterations (``iterations``)."""
        return self.iterations

    @property
    def nfev(self) -> int:
        """Evaluations of the objective, constraints or residuals."""
        return self._counter("nfev")

    @property
    def njev(self) -> int:
        """Evaluations of their first derivatives (gradient, Jacobians)."""
        return self._counter("njev")

    @property
    def nhev(self) -> int:
        """Evaluations of the Hessian of the Lagrangian."""
        return self._counter("nhev")

    def summary(self) -> str:
        """A few lines for a terminal."""
        lines = [f"{self.study} ({self.solver}): {self.status}: {self.message}"]
        for k, v in self.variables.items():
            lines.append(f"  {k:28s} {v:.9g}")
        lines.append(f"  objective {self.objective:.3e}, {self.iterations} iterations, "
                     f"evaluations {self.evaluations}, {self.solve_time * 1e3:.1f} ms")
        for cfg, weave in self.weave_speeds.items():
            cap = self.capsize_speeds.get(cfg)
            lines.append(f"  {cfg}: weave {fmt_speed(weave)} m/s, capsize {fmt_speed(cap)} m/s")
        if self.hessian_eigenvalues is not None:
            eigs = np.array2string(self.hessian_eigenvalues, precision=4)
            lines.append(f"  reduced Hessian eigenvalues {eigs}; "
                         f"flattest direction {self.flattest_direction}")
        return "\n".join(lines)


@dataclass(frozen=True)
class Outcome:
    """What a solver found, before it is checked."""

    method: str  #: the solver's key of :func:`~bikecore.design.solve` ("newton", ...)
    solver: str  #: the solver (METHOD_SQUARE, ...)
    status: str
    message: str
    x: NDArray
    iterations: int
    evaluations: dict[str, int]
    solve_time: float
    violation: float
    y: NDArray | None = None  #: the solver's auxiliary variables, if it has them
    note: str = ""  #: added to the message


@dataclass(frozen=True)
class Checked:
    """A solution evaluated directly and checked."""

    status: Status
    message: str
    objective: float
    y: NDArray | None
    state: State


def check(problem: Problem, at: State, status: str, message: str,
          y_nlp: NDArray | None) -> Checked:
    """Check a solution evaluated directly: branch, missing quantities, targets."""
    value, _, missing = problem.objective(at)
    y, _ = problem.y_vector(at)
    if status == Status.SUCCESS and missing:
        status, message = Status.BRANCH_CHANGED, f"missing at the solution: {', '.join(missing)}"
    if status == Status.SUCCESS and y_nlp is not None and y is not None:
        bad = [f"{label} is {a:.6g} in the NLP but {b:.6g} at the solution"
               for label, a, b in zip(problem.y_labels, y_nlp, y)
               if abs(a - b) > 1e-6 * max(1.0, abs(b))]
        if bad:
            status, message = Status.BRANCH_CHANGED, "; ".join(bad)
    if status == Status.SUCCESS:
        miss = [m for t in problem.study.objective for m in t.misses(at.q, problem.reference)]
        if miss:
            status = Status.TARGET_NOT_MET
            message = f"minimum found (objective {value:.3g}), but " + "; ".join(miss)
    return Checked(Status(status), message, value, y, at)


def reduced_or_none(problem: Problem, x: NDArray, y: NDArray
                    ) -> tuple[dict[str, float] | None, NDArray | None]:
    """Reduced gradient (by key) and Hessian, or None where y(x) is singular."""
    try:
        _, g, h = problem.reduced_at(x, y)
    except np.linalg.LinAlgError:  # e.g. at a double eigenvalue
        return None, None
    return dict(zip(problem.study.keys, (float(a) for a in g))), h


def conditioning(study: Study, hessian: NDArray | None
                 ) -> tuple[NDArray | None, dict[str, float] | None, float | None]:
    """Eigenvalues, flattest direction (by key) and condition number of a Hessian."""
    if hessian is None or not np.all(np.isfinite(hessian)):
        return None, None, None
    vals, vecs = np.linalg.eigh(0.5 * (hessian + hessian.T))
    k = int(np.argmin(np.abs(vals)))
    d = vecs[:, k] * (1.0 if vecs[np.argmax(np.abs(vecs[:, k])), k] >= 0 else -1.0)
    small = float(np.min(np.abs(vals)))
    cond = float(np.max(np.abs(vals)) / small) if small > 0 else math.inf
    return vals, dict(zip(study.keys, (float(a) for a in d))), cond


def finish(problem: Problem, x0: NDArray, outcome: Outcome,
           checked: Checked | None = None) -> DesignResult:
    """Check a solution (unless ``checked`` is given), evaluate it and fill in a result."""
    study, x = problem.study, outcome.x
    if checked is None:
        checked = check(problem, problem.state(x), outcome.status, outcome.message, outcome.y)
    weave, capsize = speeds_of(checked.state)
    gradient = hessian = None
    if checked.y is not None:
        gradient, hessian = reduced_or_none(problem, x, checked.y)
    vals, flat, cond = conditioning(study, hessian)
    return DesignResult(
        study=study.name, method=outcome.method, solver=outcome.solver, status=checked.status,
        message=checked.message + outcome.note, variables=all_variables(study, x),
        start=dict(zip(study.keys, (float(a) for a in x0))),
        objective=checked.objective, iterations=outcome.iterations,
        evaluations=outcome.evaluations, solve_time=outcome.solve_time,
        constraint_violation=outcome.violation, weave_speeds=weave, capsize_speeds=capsize,
        quantities=quantity_table(study, checked.state, problem.reference),
        parameters=checked.state.parameters, gradient=gradient, hessian=hessian,
        hessian_eigenvalues=vals, flattest_direction=flat, condition_number=cond)


def failed(problem: Problem, x0: NDArray, status: Status, message: str, method: str,
           solver: str) -> DesignResult:
    """A result at the start design for a solve that could not start or run."""
    study = problem.study
    at = problem.state(x0)
    weave, capsize = speeds_of(at)
    value, _, _ = problem.objective(at)
    return DesignResult(
        study=study.name, method=method, solver=solver, status=status, message=message,
        variables=all_variables(study, x0),
        start=dict(zip(study.keys, (float(a) for a in x0))), objective=value,
        iterations=0, evaluations={}, solve_time=0.0, constraint_violation=math.nan,
        weave_speeds=weave, capsize_speeds=capsize,
        quantities=quantity_table(study, at, problem.reference), parameters=at.parameters)


def finite_or(status: Status, fallback: Status, x: NDArray) -> Status | None:
    """None if ``x`` is finite, else ``status`` (``fallback`` if that is success)."""
    if np.all(np.isfinite(x)):
        return None
    return status if status != Status.SUCCESS else fallback
