"""Nelder-Mead on the objective computed directly, as the paper did with ``fminsearch``.

``scipy.optimize.minimize(method="Nelder-Mead")`` within the variables'
bounds, each evaluation solving every configuration's critical speeds with
:func:`bikecore.speeds.critical_speeds`; where a quantity does not exist the
objective is :data:`UNDEFINED_PENALTY`. The study's constraints are not
imposed (a study with constraints is refused).
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bikecore.design.checks import Call, Outcome, finish
from bikecore.design.evaluation import numeric_objective
from bikecore.design.measure import reference_values, state
from bikecore.design.results import METHOD_NELDER_MEAD, DesignResult, Status
from bikecore.design.solver_options import INT_MAX, Option
from bikecore.design.study import Study
from bikecore.errors import ParameterError
from bikecore.parameters.checks import show

#: Objective value Nelder-Mead sees where the objective is undefined (for
#: example where a configuration has no weave speed).
UNDEFINED_PENALTY = 1e10

#: Nelder-Mead's options: type and range.
_OPTIONS = {"xatol": Option(float, "absolute tolerance on the simplex's size"),
            "fatol": Option(float, "absolute tolerance on the objective's spread"),
            "maxfev": Option(int, "largest number of evaluations", low=1, high=INT_MAX,
                             high_open=False)}


@dataclass(frozen=True)
class NelderMeadOptions:
    """Nelder-Mead's options; the defaults are ``fminsearch``'s.

    ``xatol`` and ``fatol`` are absolute tolerances on the simplex's size
    (variable units) and objective spread (``TolX``, ``TolFun``); ``maxfev``
    the largest number of evaluations, default 200 per variable.
    """

    xatol: float = 1e-4
    fatol: float = 1e-4
    maxfev: int | None = None

    @classmethod
    def of(cls, options: Mapping[str, Any]) -> NelderMeadOptions:
        """From a mapping of option names (``xatol``, ``fatol``, ``maxfev``).

        ParameterError for an unknown name, a wrong type or a value out of
        range (tolerances ``>= 0``, ``maxfev >= 1`` or None).
        """
        unknown = sorted(str(k) for k in options if k not in _OPTIONS)
        if unknown:
            raise ParameterError(f"unknown Nelder-Mead option {', '.join(unknown)}: "
                                 f"allowed are xatol, fatol, maxfev")
        for key, value in options.items():
            if _OPTIONS[key].value(value) is None and not (key == "maxfev" and value is None):
                raise ParameterError(f"Nelder-Mead option {key} = {show(value)}: give "
                                     f"{_OPTIONS[key].allowed} ({_OPTIONS[key].doc})")
        values: dict[str, Any] = {k: _OPTIONS[k].value(v) if v is not None else None
                                  for k, v in options.items()}
        return cls(**values)



def refuse_constraints(study: Study) -> None:
    """Nelder-Mead handles bounds only: refuse a study with constraints."""
    if study.constraints:
        raise ParameterError(
            f"study {study.name} has {len(study.constraints)} constraints: "
            f"nelder_mead solves unconstrained studies (bounds only)")


def _status(res: Any) -> Status:
    if res.success:
        return Status.SUCCESS
    if "function evaluations" in res.message:
        return Status.MAX_EVALUATIONS
    if "iterations" in res.message:
        return Status.MAX_ITERATIONS
    return Status.SOLVER_ERROR


def solve_nelder_mead(call: Call, options: NelderMeadOptions) -> DesignResult:
    """Solve with Nelder-Mead from the call's start (constraints refused before)."""
    from scipy.optimize import minimize

    study = call.study
    ref = reference_values(study)
    calls = 0

    def f(x: NDArray) -> float:
        nonlocal calls
        calls += 1
        value = numeric_objective(study, state(study, x), ref)[0]
        return value if math.isfinite(value) else UNDEFINED_PENALTY

    n = len(study.variables)
    bounds = [(v.lower, v.upper) for v in study.variables]
    t0 = time.perf_counter()
    res = minimize(f, call.x0, method="Nelder-Mead", bounds=bounds,
                   options={"xatol": options.xatol, "fatol": options.fatol,
                            "maxfev": options.maxfev or 200 * n, "maxiter": 10 ** 6})
    elapsed = time.perf_counter() - t0
    return finish(call, Outcome(METHOD_NELDER_MEAD, _status(res), f"Nelder-Mead: {res.message}",
                                np.asarray(res.x, dtype=float), int(res.nit),
                                {"n_call_f": calls}, elapsed, 0.0))
