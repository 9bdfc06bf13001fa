"""Design of bicycles for handling qualities by nonlinear optimization.

A design study (:class:`Study`, read from TOML by :func:`load_study`) has
configurations (named bicycles, each a set of the 26 benchmark parameters of
Meijaard et al. 2007, doi:10.1098/rspa.2007.1857), free design variables
(any benchmark parameter of a configuration, or its ``head_angle`` in degrees
from the horizontal, ``90 - degrees(lam)``, or its ``trail``, ``c``),
couplings (one configuration's variable equals another's plus an offset),
bounds, objective terms and constraints. When a variable moves, every other
benchmark parameter of its configuration is held fixed.

Objective terms (:mod:`bikecore.design.terms`, one class per kind) and
constraints are built from critical speeds and eigenvalues of
``M q'' + v C1 q' + (g K0 + v**2 K2) q = f``: the weave-speed match of the
Raptobike Midracer design (eq. 3 of "On the design of a recumbent bicycle
with a perspective on handling qualities"), targets, weave-frequency and
eigenvalue matches to a reference bicycle, and quantities to minimize or
maximize. :func:`solve` (and the older :func:`run_study`) solves a study
with exact derivatives: Newton's method on the square system where the
study is one, else IPOPT on the least-squares problem; or with Nelder-Mead
(:func:`nelder_mead`), as the paper did with ``fminsearch``.
:func:`evaluate` gives the objective of any design with its exact gradient
and Hessian; :func:`weave_curves`, :func:`objective_map` and
:func:`design_figure` show the families of designs of a two-variable study.

The package, one idea per module: :mod:`~bikecore.design.variables`,
:mod:`~bikecore.design.study`, :mod:`~bikecore.design.files`,
:mod:`~bikecore.design.tables`, :mod:`~bikecore.design.terms`,
:mod:`~bikecore.design.designs`, :mod:`~bikecore.design.measure`,
:mod:`~bikecore.design.cache`, :mod:`~bikecore.design.expressions`,
:mod:`~bikecore.design.problem`, :mod:`~bikecore.design.store`,
:mod:`~bikecore.design.evaluation`, :mod:`~bikecore.design.checks`,
:mod:`~bikecore.design.results`, :mod:`~bikecore.design.solvers`,
:mod:`~bikecore.design.solve`, :mod:`~bikecore.design.exploration`. Its
figures are in :mod:`bikecore.plots.design` (:func:`design_figure` is
re-exported here).
"""

from __future__ import annotations

from typing import Any

from bikecore.design.designs import design_parameters
from bikecore.design.evaluation import Evaluation, evaluate, named_designs
from bikecore.design.exploration import (
    Crossing,
    ObjectiveMap,
    WeaveCurves,
    conditioning,
    has_weave_target,
    objective_map,
    weave_curves,
)
from bikecore.design.files import list_studies, load_study, study_from_dict, study_from_text
from bikecore.design.problem import OMEGA2_MIN, problem_of
from bikecore.design.results import (
    COUNTERS,
    IPOPT_STATUS,
    METHOD_LEAST_SQUARES,
    METHOD_NELDER_MEAD,
    METHOD_SQUARE,
    SQUARE_CALLS,
    STATUS_MESSAGES,
    DesignResult,
    Status,
)
from bikecore.design.solve import METHODS, nelder_mead, run_study, solve
from bikecore.design.solvers.exact import IPOPT_DEFAULTS
from bikecore.design.solvers.nelder_mead import UNDEFINED_PENALTY, NelderMeadOptions
from bikecore.design.solvers.newton import SQUARE_MAX_HALVINGS, SQUARE_MAX_ITER
from bikecore.design.study import (
    EIGENVALUE_MODES,
    QUANTITIES,
    Constraint,
    Coupling,
    Quantity,
    Study,
    Variable,
)
from bikecore.design.terms import TARGET_TOLERANCE, TERM_KINDS, TERMS, Term
from bikecore.design.variables import DESIGN_ALIASES, PARAMETER_UNITS

__all__ = [
    "COUNTERS",
    "Constraint",
    "Coupling",
    "Crossing",
    "DESIGN_ALIASES",
    "DesignResult",
    "EIGENVALUE_MODES",
    "Evaluation",
    "IPOPT_DEFAULTS",
    "IPOPT_STATUS",
    "METHODS",
    "METHOD_LEAST_SQUARES",
    "METHOD_NELDER_MEAD",
    "METHOD_SQUARE",
    "NelderMeadOptions",
    "OMEGA2_MIN",
    "ObjectiveMap",
    "PARAMETER_UNITS",
    "QUANTITIES",
    "Quantity",
    "SQUARE_CALLS",
    "SQUARE_MAX_HALVINGS",
    "SQUARE_MAX_ITER",
    "STATUS_MESSAGES",
    "Status",
    "Study",
    "TARGET_TOLERANCE",
    "TERMS",
    "TERM_KINDS",
    "Term",
    "UNDEFINED_PENALTY",
    "Variable",
    "WeaveCurves",
    "conditioning",
    "design_figure",
    "design_parameters",
    "evaluate",
    "has_weave_target",
    "list_studies",
    "load_study",
    "named_designs",
    "nelder_mead",
    "objective_map",
    "problem_of",
    "run_study",
    "solve",
    "study_from_dict",
    "study_from_text",
    "weave_curves",
]


def __getattr__(name: str) -> Any:
    # The design map is drawn by bikecore.plots.design; importing it only when
    # asked keeps matplotlib out of the optimization's import.
    if name == "design_figure":
        from bikecore.plots.design import design_figure

        return design_figure
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
