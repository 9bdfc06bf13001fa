"""From a solver's answer to a checked result.

Every solver ends here: its solution is evaluated directly (critical speeds
and eigenvalues by :mod:`bikecore.speeds` and :mod:`bikecore.eig`), checked
against the solver's own auxiliary variables (the same branch?) and the
targets (met within their tolerances?), and filled into a
:class:`~bikecore.design.results.DesignResult` with the exact reduced
Hessian and its conditioning.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bikecore.design.designs import all_variables
from bikecore.design.evaluation import numeric_objective, quantity_table, reduced_or_none, speeds_of
from bikecore.design.exploration import conditioning
from bikecore.design.measure import State, reference_values, state
from bikecore.design.problem import problem_of, y_vector
from bikecore.design.results import DesignResult, Status
from bikecore.design.study import Quantity, Study


@dataclass(frozen=True)
class Call:
    """One call of a solver: the study, the method asked for, the start design."""

    study: Study
    method: str
    x0: NDArray


@dataclass(frozen=True)
class Outcome:
    """What a solver found, before it is checked."""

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


def check(study: Study, at: State, ref: Mapping[Quantity, Any], status: str,
          message: str, y_nlp: NDArray | None) -> Checked:
    """Check a solution evaluated directly: branch, missing quantities, targets."""
    value, _, missing = numeric_objective(study, at, ref)
    y, _ = y_vector(study, at)
    if status == Status.SUCCESS and missing:
        status, message = Status.BRANCH_CHANGED, f"missing at the solution: {', '.join(missing)}"
    if status == Status.SUCCESS and y_nlp is not None and y is not None:
        bad = [f"{label} is {a:.6g} in the NLP but {b:.6g} at the solution"
               for label, a, b in zip(problem_of(study).y_labels, y_nlp, y)
               if abs(a - b) > 1e-6 * max(1.0, abs(b))]
        if bad:
            status, message = Status.BRANCH_CHANGED, "; ".join(bad)
    if status == Status.SUCCESS:
        miss = [m for t in study.objective for m in t.misses(at.q, ref)]
        if miss:
            status = Status.TARGET_NOT_MET
            message = f"minimum found (objective {value:.3g}), but " + "; ".join(miss)
    return Checked(Status(status), message, value, y, at)


def check_outcome(call: Call, outcome: Outcome) -> Checked:
    """:func:`check` of a solver's outcome."""
    at = state(call.study, outcome.x)
    return check(call.study, at, reference_values(call.study), outcome.status,
                 outcome.message, outcome.y)


def finish(call: Call, outcome: Outcome, checked: Checked | None = None) -> DesignResult:
    """Check a solution (unless ``checked`` is given), evaluate it and fill in a result."""
    study, x = call.study, outcome.x
    checked = check_outcome(call, outcome) if checked is None else checked
    ref = reference_values(study)
    weave, capsize = speeds_of(checked.state)
    gradient = hessian = None
    if checked.y is not None:
        gradient, hessian = reduced_or_none(study, x, checked.y, ref)
    vals, flat, cond = conditioning(study, hessian)
    return DesignResult(
        study=study.name, method=call.method, solver=outcome.solver, status=checked.status,
        message=checked.message + outcome.note, variables=all_variables(study, x),
        start=dict(zip(study.keys, (float(a) for a in call.x0))),
        objective=checked.objective, iterations=outcome.iterations,
        evaluations=outcome.evaluations, solve_time=outcome.solve_time,
        constraint_violation=outcome.violation, weave_speeds=weave, capsize_speeds=capsize,
        quantities=quantity_table(study, checked.state, ref),
        parameters=checked.state.parameters, gradient=gradient, hessian=hessian,
        hessian_eigenvalues=vals, flattest_direction=flat, condition_number=cond)


def failed(call: Call, status: Status, message: str, solver: str) -> DesignResult:
    """A result at the start design for a solve that could not start or run."""
    study = call.study
    at = state(study, call.x0)
    weave, capsize = speeds_of(at)
    ref = reference_values(study)
    value, _, _ = numeric_objective(study, at, ref)
    return DesignResult(
        study=study.name, method=call.method, solver=solver, status=status, message=message,
        variables=all_variables(study, call.x0),
        start=dict(zip(study.keys, (float(a) for a in call.x0))), objective=value,
        iterations=0, evaluations={}, solve_time=0.0, constraint_violation=math.nan,
        weave_speeds=weave, capsize_speeds=capsize,
        quantities=quantity_table(study, at, ref), parameters=at.parameters)


def finite_or(status: Status, fallback: Status, x: NDArray) -> Status | None:
    """None if ``x`` is finite, else ``status`` (``fallback`` if that is success)."""
    if np.all(np.isfinite(x)):
        return None
    return status if status != Status.SUCCESS else fallback
