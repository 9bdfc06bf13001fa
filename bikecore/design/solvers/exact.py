"""What the exact-derivative solvers share: IPOPT's options and the prepared start.

The start of Newton's method and of IPOPT is the study's start design with
the auxiliary variables (weave and capsize speeds, eigenvalues) computed
there directly, so that it satisfies the defining equations.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from numpy.typing import NDArray

from bikecore.design.checks import Call, failed
from bikecore.design.measure import missing_reference, reference_values, reference_vector, state
from bikecore.design.problem import Problem, problem_of, y_vector
from bikecore.design.results import DesignResult, Status
from bikecore.design.solver_options import check_options
from bikecore.design.study import Quantity
from bikecore.errors import ParameterError

#: Default IPOPT options (a study's ``[solver]`` table adds to them, with
#: the options of :data:`~bikecore.design.solver_options.OPTIONS`; IPOPT
#: prints nothing and shows no banner, ``print_level`` and ``sb``).
#: The solvers start IPOPT at a point inside the bounds that satisfies the
#: equations defining the auxiliary variables (they are computed there), so
#: the start is not moved away from the bounds (``bound_push``,
#: ``bound_frac``; IPOPT's defaults 1e-2) and the barrier parameter starts
#: small (``mu_init``; default 0.1), rather than first drawing the iterates
#: towards the middle of the bounds: the settings used for a start that is
#: already good, as in IPOPT's warm starts (its options documentation
#: describes all three). For the Midracer this takes 8 iterations instead of
#: 12, to the same optimum. ``tol`` and ``max_iter`` also apply to the
#: square-system solve.
IPOPT_DEFAULTS: dict[str, Any] = {"print_level": 0, "sb": "yes", "tol": 1e-10,
                                  "max_iter": 200,
                                  "hessian_approximation": "exact",
                                  "mu_init": 1e-8, "bound_push": 1e-8,
                                  "bound_frac": 1e-8}

SINGULAR = ("a critical speed or eigenvalue is singular at the start design "
            "(a double eigenvalue?)")


@dataclass(frozen=True)
class Start:
    """A prepared exact-derivative solve: problem, start, reference, options."""

    call: Call
    prob: Problem
    y0: NDArray
    ref: dict[Quantity, Any]
    r: NDArray  #: the study's numbers, the problem's functions' input (reference's first)
    options: dict[str, Any]  #: IPOPT's, with the defaults and the study's


def check_bounds(call: Call) -> None:
    """Refuse a start outside the variables' bounds."""
    for k, v in enumerate(call.study.variables):
        if not v.lower <= call.x0[k] <= v.upper:
            raise ParameterError(
                f"start {v.key} = {call.x0[k]:g} {v.unit} is outside its bounds "
                f"[{v.lower:g}, {v.upper:g}]")


def prepare(call: Call, options: Mapping[str, Any], solver: str) -> Start | DesignResult:
    """The prepared start, or a failed result if a quantity is missing there.

    ``solver`` names the solver that would have run, for the failed result.
    """
    check_bounds(call)
    study = call.study
    opts = {**IPOPT_DEFAULTS,
            **check_options(study.solver, f"study {study.name}: [solver]", ParameterError),
            **check_options(options, "IPOPT options", ParameterError)}
    prob = problem_of(study)
    ref = reference_values(study)
    y0, missing = y_vector(study, state(study, call.x0))
    missing = missing_reference(ref) + missing
    if missing:
        return failed(call, Status.UNDEFINED_AT_START,
                      f"missing at the start design: {', '.join(missing)}", solver)
    assert y0 is not None
    return Start(call, prob, y0, ref, prob.numbers(reference_vector(study, ref)), opts)
