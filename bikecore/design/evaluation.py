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

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from numpy.typing import NDArray

from bikecore.design.measure import quantity_table, speeds_of
from bikecore.design.problem import Problem
from bikecore.design.results import reduced_or_none
from bikecore.design.study import Study, design_vector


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
    return evaluate_at(Problem(study), x, derivatives)


def evaluate_at(problem: Problem, x: NDArray, derivatives: bool = True) -> Evaluation:
    """:func:`evaluate` of the design ``x`` (a vector of the free variables) of a problem."""
    at = problem.state(x)
    value, terms, missing = problem.objective(at)
    weave, capsize = speeds_of(at)
    gradient = hessian = None
    if derivatives and not missing:
        y, _ = problem.y_vector(at)
        assert y is not None
        gradient, hessian = reduced_or_none(problem, x, y)
    study = problem.study
    return Evaluation(dict(zip(study.keys, (float(a) for a in x))), value, terms,
                      quantity_table(study, at, problem.reference), weave, capsize,
                      at.parameters, gradient, hessian, tuple(missing))


def named_designs(study: Study) -> dict[str, Evaluation]:
    """The study's named designs (the paper's, for the Midracer) on its objective.

    Returns name -> :class:`~bikecore.design.Evaluation` (no derivatives).
    """
    problem = Problem(study)
    return {name: evaluate_at(problem, design_vector(study, values), derivatives=False)
            for name, values in study.designs.items()}
