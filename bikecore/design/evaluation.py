"""Evaluation of a design: its objective computed directly, with exact derivatives.

:func:`evaluate` computes a design's quantities with
:func:`bikecore.speeds.critical_speeds` and :func:`bikecore.eig.modes` and
its objective from them; the gradient and Hessian with respect to the free
variables are exact, by implicit differentiation of the equations that
define the auxiliary variables (:mod:`bikecore.design.problem`): with
``G(x, y) = 0`` defining ``y``, ``lam = -G_y^-T f_y``,
``dJ/dx = f_x + G_x^T lam`` and ``d2J/dx2 = Z^T (d2L/dw2) Z``,
``Z = [I; -G_y^-1 G_x]``, ``L = f + lam^T G``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bikecore.design.designs import design_vector
from bikecore.design.measure import (
    State,
    critical_values,
    missing_reference,
    reference_values,
    reference_vector,
    state,
    used_quantities,
)
from bikecore.design.problem import problem_of, y_vector
from bikecore.design.study import Quantity, Study
from bikecore.parameters.facts import PARAMETERS


@dataclass(frozen=True)
class Evaluation:
    """The objective of one design, with its exact derivatives.

    Attributes
    ----------
    variables : dict
        Free-variable key -> value.
    objective : float
        The objective (NaN where a quantity it uses does not exist).
    terms : tuple of float
        Each objective term's value.
    quantities : dict
        Label -> value of every quantity the objective and constraints use
        (``None`` where it does not exist), and of the reference's.
    weave_speeds, capsize_speeds : dict
        Configuration -> its weave and capsize speed (m/s) or ``None``.
    parameters : dict
        Configuration -> its benchmark parameters at this design.
    gradient : dict or None
        Free-variable key -> dJ/dx (objective units per variable unit),
        exact, by implicit differentiation of the equations that define the
        critical speeds and eigenvalues; ``None`` if not asked for or not
        defined.
    hessian : numpy.ndarray or None
        d2J/dx2, exact, in the order of ``variables``.
    missing : tuple of str
        The quantities that do not exist at this design.
    """

    variables: dict[str, float]
    objective: float
    terms: tuple[float, ...]
    quantities: dict[str, Any]
    weave_speeds: dict[str, float | None]
    capsize_speeds: dict[str, float | None]
    parameters: dict[str, dict[str, float]]
    gradient: dict[str, float] | None = None
    hessian: NDArray | None = None
    missing: tuple[str, ...] = ()


def numeric_objective(study: Study, at: State, ref: Mapping[Quantity, Any]
                      ) -> tuple[float, tuple[float, ...], list[str]]:
    """Objective, each term's value and the missing quantities, at a design."""
    missing: list[str] = []
    q = at.q_or_nan(missing)
    terms = tuple(float(t.objective(q, ref)) for t in study.objective)
    missing += missing_reference(ref)
    value = math.nan if missing else float(sum(terms))
    return value, terms, list(dict.fromkeys(missing))


def speeds_of(at: State) -> tuple[dict[str, Any], dict[str, Any]]:
    """Each configuration's weave and capsize speeds at a design.

    Those the design's state does not hold are computed, for all those
    configurations in one call.
    """
    values = dict(at.values)
    missing = [cfg for cfg in at.parameters if ("weave_speed",) not in values[cfg]]
    if missing:
        vecs = np.array([[at.parameters[cfg][n] for n in PARAMETERS] for cfg in missing])
        values.update(zip(missing, critical_values(vecs)))
    return ({cfg: values[cfg][("weave_speed",)] for cfg in at.parameters},
            {cfg: values[cfg][("capsize_speed",)] for cfg in at.parameters})


def quantity_table(study: Study, at: State, ref: Mapping[Quantity, Any]) -> dict[str, Any]:
    """Label -> value of every quantity used, and of the reference's."""
    out = {q.label: at.q(q) for q in dict.fromkeys(used_quantities(study))}
    out.update({q.label: v for q, v in ref.items()})
    return out


def reduced(study: Study, x: NDArray, y: NDArray, ref: Mapping[Quantity, Any]
            ) -> tuple[float, NDArray, NDArray]:
    """Objective, gradient and Hessian of the objective as a function of x alone.

    ``y(x)`` is defined by ``G(x, y) = 0`` (see the module docstring), all in
    one call of the problem's ``reduced`` function. Raises
    ``numpy.linalg.LinAlgError`` where they are not finite (``G_y`` singular).
    """
    prob = problem_of(study)
    n = prob.n_x
    numbers = prob.numbers(reference_vector(study, ref))
    out = prob.reduced(np.concatenate([x, y, numbers])).full().ravel()
    if not np.all(np.isfinite(out)):
        raise np.linalg.LinAlgError("the equations defining y(x) are singular")
    return float(out[0]), out[1:n + 1], out[n + 1:].reshape(n, n, order="F")


def reduced_or_none(study: Study, x: NDArray, y: NDArray, ref: Mapping[Quantity, Any]
                    ) -> tuple[dict[str, float] | None, NDArray | None]:
    """Reduced gradient (by key) and Hessian, or None where y(x) is singular."""
    try:
        _, g, h = reduced(study, x, y, ref)
    except np.linalg.LinAlgError:  # e.g. at a double eigenvalue
        return None, None
    return dict(zip(study.keys, (float(a) for a in g))), h


def evaluate(study: Study, variables: Mapping[str, float] | None = None,
             derivatives: bool = True) -> Evaluation:
    """Evaluate the study's objective at a design.

    Quantities come from :func:`bikecore.speeds.critical_speeds` and
    :func:`bikecore.eig.modes`; the gradient and Hessian are exact (CasADi
    derivatives of the defining equations, see :func:`~bikecore.design.solve`).

    Parameters
    ----------
    study : Study
    variables : mapping, optional
        Free-variable key -> value (for example ``study.designs["paper"]``);
        the start value for those not given.
    derivatives : bool, optional
        Compute the gradient and Hessian (default True).

    Returns
    -------
    Evaluation

    Raises
    ------
    ParameterError
        If ``variables`` names an unknown variable or a value is not finite.

    Examples
    --------
    >>> from bikecore.design import load_study
    >>> study = load_study("midracer")
    >>> e = evaluate(study, study.designs["paper"])
    >>> print(f"{e.weave_speeds['short']:.3f} {e.weave_speeds['long']:.3f}")
    4.550 4.514
    """
    x = design_vector(study, variables)
    at = state(study, x)
    ref = reference_values(study)
    value, terms, missing = numeric_objective(study, at, ref)
    weave, capsize = speeds_of(at)
    gradient = hessian = None
    if derivatives and not missing:
        y, _ = y_vector(study, at)
        assert y is not None
        gradient, hessian = reduced_or_none(study, x, y, ref)
    return Evaluation(dict(zip(study.keys, (float(a) for a in x))), value, terms,
                      quantity_table(study, at, ref), weave, capsize,
                      at.parameters, gradient, hessian, tuple(missing))


def named_designs(study: Study) -> dict[str, Evaluation]:
    """The study's named designs (the paper's, for the Midracer) on its objective.

    Returns name -> :class:`~bikecore.design.Evaluation` (no derivatives).
    """
    return {name: evaluate(study, values, derivatives=False)
            for name, values in study.designs.items()}
