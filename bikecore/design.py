"""Design of bicycles for handling qualities by nonlinear optimization.

A design study (:class:`Study`, read from TOML by :func:`load_study`) has
configurations (named bicycles, each a set of the 26 benchmark parameters of
Meijaard et al. 2007, doi:10.1098/rspa.2007.1857), free design variables
(any benchmark parameter of a configuration, or its ``head_angle`` in degrees
from the horizontal, ``90 - degrees(lam)``, or its ``trail``, ``c``),
couplings (one configuration's variable equals another's plus an offset),
bounds, objective terms and constraints. When a variable moves, every other
benchmark parameter of its configuration is held fixed: changing the head
angle turns the steer axis about its intersection with the ground a trail
behind the front contact point, with the wheelbase, wheel radii and every
mass centre (given in the benchmark's ground-fixed axes) unchanged.

Objective terms and constraints are built from critical speeds and
eigenvalues of ``M q'' + v C1 q' + (g K0 + v**2 K2) q = f``: the weave-speed
match of the Raptobike Midracer design (eq. 3 of "On the design of a
recumbent bicycle with a perspective on handling qualities"),
``J = sum_i (v_w,i - v_w,ref)**2`` over the configurations with ``v_w,ref``
the reference bicycle's computed weave speed; targets for the weave and
capsize speeds, the weave frequency and eigenvalues at chosen speeds; a
least-squares match of eigenvalues to the reference bicycle's over a speed
range; and the width of the self-stable speed range.

:func:`run_study` solves the study with exact derivatives: where the
objective is a sum of squared target residuals as many as the free variables
(eq. 3 over two configurations and two variables) it first solves the square
system "defining equations and residuals = 0" by Newton's method with the
exact Jacobian, and otherwise, or if that finds no exact match, minimizes the
objective with IPOPT through CasADi's ``nlpsol`` with exact first and second
derivatives. Each configuration's weave speed is an unknown ``v`` tied to
the design by the equality
``H(p(x), v) = (a3 a2 a1 - a4 a1**2 - a0 a3**2) / v**2 = 0`` (the Hurwitz
condition on the coefficients ``a_k`` of ``P(s, v)``) and kept on the branch
of a real weave frequency by ``a1 / a3 >= OMEGA2_MIN``; a capsize speed is
tied by ``a0(p(x), v) = 0``; an eigenvalue ``s = re + i im`` at a fixed
speed by ``Re P(s, v) = Im P(s, v) = 0``. These variables start at the
values :func:`bikecore.speeds.critical_speeds` and :func:`bikecore.eig.modes`
give at the start design, and the solution is checked against them again.
:func:`evaluate` gives the objective of any design with its exact gradient
and Hessian (implicit differentiation of the same equations);
:func:`nelder_mead` solves the same problem derivative-free, as the paper
did with ``fminsearch``; :func:`weave_curves`, :func:`objective_map` and
:func:`design_figure` show the families of designs of a two-variable study.
"""

from __future__ import annotations

import math
import os
import time
import tomllib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Union, cast

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike, NDArray

from bikecore.errors import FileFormatError, ParameterError
from bikecore.model import PARAMETERS, benchmark_parameters, parameter_vector
from bikecore.sensitivity import characteristic_expressions

#: Design variables besides the benchmark parameters: name -> (parameter, unit).
DESIGN_ALIASES: dict[str, tuple[str, str]] = {
    "head_angle": ("lam", "deg"),  # 90 deg - lam, from the horizontal
    "trail": ("c", "m"),
}

#: Units of the benchmark parameters.
PARAMETER_UNITS: dict[str, str] = {
    **{n: "m" for n in ("w", "c", "rR", "xB", "zB", "xH", "zH", "rF")},
    "lam": "rad", "g": "m/s^2",
    **{n: "kg" for n in ("mR", "mB", "mH", "mF")},
    **{n: "kg m^2" for n in PARAMETERS if n.startswith("I")},
}

#: Quantities of a configuration that objective terms and constraints use,
#: with their units.
QUANTITIES: dict[str, str] = {
    "weave_speed": "m/s",
    "capsize_speed": "m/s",
    "weave_frequency": "rad/s",
    "stable_range_width": "m/s",
    "eigenvalue": "1/s",
    "eigenvalue_real": "1/s",
    "eigenvalue_imag": "1/s",
}

#: Objective terms (the ``term`` key of an ``[[objective]]`` table).
TERMS: tuple[str, ...] = ("weave_match", "target", "minimize", "maximize",
                          "eigenvalue_match")

#: Modes whose eigenvalues can be chosen (labels of :func:`bikecore.eig.modes`).
EIGENVALUE_MODES: tuple[str, ...] = ("weave", "capsize", "caster")

#: Lower bound on ``a1 / a3`` (the squared weave frequency, (rad/s)**2) that
#: keeps a weave-speed variable on a Hopf crossing rather than a real pair.
OMEGA2_MIN = 1e-6

#: Default tolerance of a target (in the target's units): a solution further
#: from a target than this has status ``"target_not_met"``.
TARGET_TOLERANCE = 1e-6

#: Default IPOPT options (a study's ``[solver]`` table adds to them).
#: ``run_study`` starts IPOPT at a point inside the bounds that satisfies the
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

#: :attr:`DesignResult.method` of the two ways :func:`run_study` solves a study
#: (and of :func:`nelder_mead`).
METHOD_SQUARE = "square system (Newton)"
METHOD_LEAST_SQUARES = "least squares (IPOPT)"
METHOD_NELDER_MEAD = "nelder-mead"

#: Newton's method on a square system gives up after this many iterations
#: (or IPOPT's ``max_iter`` if smaller) ...
SQUARE_MAX_ITER = 30
#: ... or when a step has been halved this many times without the squared
#: residuals decreasing enough (Armijo's condition, 1e-4 of the decrease the
#: linearization predicts) or leaving the bounds.
SQUARE_MAX_HALVINGS = 12
#: Key of :attr:`DesignResult.evaluations` for the square-system solve: its
#: calls, each evaluating the residuals and their exact Jacobian at one point.
SQUARE_CALLS = "n_call_residuals_and_jacobian"

#: The short words of :attr:`DesignResult.status` for IPOPT's return codes.
IPOPT_STATUS: dict[str, str] = {
    "Solve_Succeeded": "success",
    "Solved_To_Acceptable_Level": "acceptable",
    "Infeasible_Problem_Detected": "infeasible",
    "Maximum_Iterations_Exceeded": "max_iterations",
    "Maximum_CpuTime_Exceeded": "max_time",
    "Maximum_WallTime_Exceeded": "max_time",
    "Restoration_Failed": "restoration_failed",
    "Search_Direction_Becomes_Too_Small": "step_too_small",
    "Diverging_Iterates": "diverging",
    "Error_In_Step_Computation": "step_failed",
    "Invalid_Number_Detected": "invalid_number",
    "Invalid_Option": "invalid_option",
    "Not_Enough_Degrees_Of_Freedom": "too_few_degrees_of_freedom",
    "User_Requested_Stop": "stopped",
}

#: Objective value Nelder-Mead sees where the objective is undefined (for
#: example where a configuration has no weave speed).
UNDEFINED_PENALTY = 1e10

_STUDY_DIR = "studies"
_CURVE_COLORS = ("tab:red", "tab:orange", "white", "tab:pink", "tab:cyan")
_UNDEFINED_COLOR = "0.8"
PathLike = Union[str, "os.PathLike[str]"]


# --------------------------------------------------------------------------
# The study
# --------------------------------------------------------------------------

@dataclass(frozen=True)
class Variable:
    """A free design variable of one configuration.

    ``name`` is a benchmark parameter (SI units, ``lam`` in radians) or
    ``head_angle`` (degrees from the horizontal) or ``trail`` (m).
    """

    configuration: str
    name: str
    start: float
    lower: float
    upper: float
    scale: float  #: the NLP works with value / scale

    @property
    def key(self) -> str:
        """``"<configuration>.<name>"``."""
        return f"{self.configuration}.{self.name}"

    @property
    def unit(self) -> str:
        """Unit of the variable."""
        return _unit(self.name)


@dataclass(frozen=True)
class Coupling:
    """``configuration.name = source + offset`` (``source`` a free variable key)."""

    configuration: str
    name: str
    source: str
    offset: float

    @property
    def key(self) -> str:
        """``"<configuration>.<name>"``."""
        return f"{self.configuration}.{self.name}"


@dataclass(frozen=True)
class Quantity:
    """A critical speed, frequency or eigenvalue of one configuration.

    ``configuration`` is ``None`` for the reference bicycle. ``speed`` (m/s)
    and ``mode`` (one of :data:`EIGENVALUE_MODES`) are given for the
    eigenvalue kinds only. An eigenvalue of a mode is its member with the
    largest imaginary part (the weave pair's upper member), ties broken by the
    largest real part.
    """

    kind: str
    configuration: str | None
    speed: float | None = None
    mode: str | None = None

    @property
    def label(self) -> str:
        """A readable name, e.g. ``short.weave_speed``."""
        who = self.configuration if self.configuration is not None else "reference"
        if self.speed is None:
            return f"{who}.{self.kind}"
        return f"{who}.{self.kind}[{self.mode} at {self.speed:g} m/s]"

    def of(self, configuration: str | None) -> Quantity:
        """The same quantity of another configuration (``None``: reference)."""
        return Quantity(self.kind, configuration, self.speed, self.mode)


@dataclass(frozen=True)
class Term:
    """One objective term; the objective is the sum of the terms.

    * ``weave_match``: ``weight * sum_i (weave_speed_i - value)**2`` over
      ``configurations`` (eq. 3 of the Midracer design study), ``value`` the
      reference bicycle's weave speed unless given;
    * ``target``: ``weight * |quantity - value|**2``, ``value`` a number,
      ``(re, im)`` for ``eigenvalue``, or the reference bicycle's value;
    * ``minimize`` / ``maximize``: ``+- weight * quantity``;
    * ``eigenvalue_match``: ``weight`` times the mean over ``speeds`` of
      ``sum |s - s_ref|**2`` over ``configurations`` and ``modes``, ``s_ref``
      the reference bicycle's eigenvalue of the same mode and speed.
    """

    term: str
    weight: float = 1.0
    quantity: Quantity | None = None
    configurations: tuple[str, ...] = ()
    value: Any = None  #: float, (re, im), or None for the reference's value
    speeds: tuple[float, ...] = ()
    modes: tuple[str, ...] = ()
    tolerance: float | None = None


@dataclass(frozen=True)
class Constraint:
    """``lower <= quantity <= upper`` (equal bounds for an equality)."""

    quantity: Quantity
    lower: float
    upper: float


@dataclass(frozen=True, eq=False)
class Study:
    """A design problem; build it with :func:`load_study` or :func:`study_from_dict`.

    Attributes
    ----------
    name, title, source : str
        Short name, one-line title and citation of the study.
    reference : dict or None
        Benchmark parameters of the reference bicycle (for example the
        Lowracer), whose computed quantities are the targets.
    configurations : dict
        Configuration name -> its benchmark parameters before any variable
        or coupling is applied.
    variables : tuple of Variable
        The free design variables, in the order of the NLP's design vector.
    couplings : tuple of Coupling
    objective : tuple of Term
    constraints : tuple of Constraint
    designs : dict
        Named designs (e.g. ``"paper"``): free-variable key -> value.
    solver : dict
        IPOPT options (added to :data:`IPOPT_DEFAULTS`).
    bicycles : dict
        Configuration name (and ``"reference"``) -> the bicycle it was
        built from, for reports.
    path : str or None
        The file it was read from.

    Treat a study as read-only: the NLP built from it is kept with it. For a
    changed study, build a new one (``dataclasses.replace`` is fine).
    """

    name: str
    title: str
    source: str
    reference: dict[str, float] | None
    configurations: dict[str, dict[str, float]]
    variables: tuple[Variable, ...]
    couplings: tuple[Coupling, ...]
    objective: tuple[Term, ...]
    constraints: tuple[Constraint, ...]
    designs: dict[str, dict[str, float]]
    solver: dict[str, Any]
    bicycles: dict[str, str]
    path: str | None = None
    _cache: dict[str, Any] = field(default_factory=dict, init=False, repr=False)

    @property
    def keys(self) -> tuple[str, ...]:
        """Keys of the free variables, ``"<configuration>.<name>"``."""
        return tuple(v.key for v in self.variables)

    @property
    def start(self) -> dict[str, float]:
        """The start design: free-variable key -> value."""
        return {v.key: v.start for v in self.variables}


def _unit(name: str) -> str:
    return DESIGN_ALIASES[name][1] if name in DESIGN_ALIASES else PARAMETER_UNITS[name]


def _parameter_of(name: str) -> str:
    return DESIGN_ALIASES[name][0] if name in DESIGN_ALIASES else name


def _to_parameter(name: str, value: Any) -> Any:
    """The benchmark parameter value of variable ``name`` (floats or SX)."""
    if name == "head_angle":
        return math.pi / 2 - value * (math.pi / 180)
    return value


def _from_parameter(name: str, value: float) -> float:
    if name == "head_angle":
        return 90.0 - math.degrees(value)
    return float(value)


# --------------------------------------------------------------------------
# Reading studies
# --------------------------------------------------------------------------

_TOP_KEYS = ("name", "title", "source", "reference", "configurations",
             "variables", "couplings", "objective", "constraints", "designs",
             "solver")
_BICYCLE_KEYS = ("bicycle", "set", "parameters")
_VARIABLE_KEYS = ("start", "lower", "upper", "scale")
_COUPLING_KEYS = ("from", "offset")
_QUANTITY_KEYS = ("quantity", "configuration", "speed", "mode")
_TERM_KEYS = {
    "weave_match": ("term", "weight", "configurations", "value", "tolerance"),
    "target": ("term", "weight", "value", "tolerance") + _QUANTITY_KEYS,
    "minimize": ("term", "weight") + _QUANTITY_KEYS,
    "maximize": ("term", "weight") + _QUANTITY_KEYS,
    "eigenvalue_match": ("term", "weight", "configurations", "speeds", "modes"),
}
_CONSTRAINT_KEYS = _QUANTITY_KEYS + ("lower", "upper", "equal")


def list_studies() -> list[str]:
    """Names of the studies shipped in ``bikecore/data/studies``.

    Examples
    --------
    >>> "midracer" in list_studies()
    True
    """
    folder = resources.files("bikecore.data").joinpath(_STUDY_DIR)
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml"))


def load_study(name_or_path: PathLike,
               bicycles: Mapping[str, Mapping[str, float]] | None = None) -> Study:
    """Read and check a design study from TOML.

    The format is described in ``bikecore/docs/design.md``; ``midracer`` and
    ``midracer-text-sensitivities`` are shipped (:func:`list_studies`).

    Parameters
    ----------
    name_or_path : str or os.PathLike
        A shipped study's name, or the path of a TOML file.
    bicycles : mapping, optional
        Bicycle name -> benchmark parameters, used before the shipped
        bicycles when the study names a bicycle (for stand-ins and tests).

    Returns
    -------
    Study

    Raises
    ------
    FileFormatError
        If the file cannot be read, is not TOML, or breaks the format:
        unknown keys or configurations, a coupling or design naming an
        unknown variable, bounds that exclude the start, and so on; the
        message names the file, the entry, its value and what is allowed.
    ParameterError
        If a parameter name is unknown or a value is not finite.

    Examples
    --------
    >>> study = load_study("midracer")
    >>> study.keys
    ('short.head_angle', 'short.trail')
    """
    text, where = _read_study(name_or_path)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise FileFormatError(f"{where}: invalid TOML: {err}") from err
    return study_from_dict(data, bicycles=bicycles, where=where)


def _read_study(name_or_path: PathLike) -> tuple[str, str]:
    if isinstance(name_or_path, str) and not name_or_path.endswith(".toml") \
            and os.sep not in name_or_path and "/" not in name_or_path:
        names = list_studies()
        if name_or_path not in names:
            raise FileFormatError(
                f"unknown study {name_or_path!r}: shipped studies are "
                f"{', '.join(names)}; or give the path of a .toml file")
        res = resources.files("bikecore.data").joinpath(_STUDY_DIR, f"{name_or_path}.toml")
        return res.read_text(encoding="utf-8"), f"study {name_or_path}"
    path = Path(name_or_path)
    try:
        return path.read_text(encoding="utf-8"), str(path)
    except (OSError, UnicodeDecodeError) as err:
        raise FileFormatError(f"cannot read study {str(path)!r}: {err}") from err


def _fail(where: str, message: str) -> FileFormatError:
    return FileFormatError(f"{where}: {message}")


def _check_keys(where: str, entry: str, table: Any, allowed: Sequence[str]) -> None:
    if not isinstance(table, Mapping):
        raise _fail(where, f"{entry} = {table!r} is a {type(table).__name__}: it "
                    f"must be a table of {', '.join(allowed)}")
    unknown = sorted(str(k) for k in table if k not in allowed)
    if unknown:
        raise _fail(where, f"unknown key {', '.join(unknown)} in {entry}: allowed "
                    f"keys are {', '.join(allowed)}")


def _number(where: str, entry: str, value: Any, unit: str = "") -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise _fail(where, f"{entry} = {value!r} is a {type(value).__name__}: it "
                    f"must be a number{f' ({unit})' if unit else ''}")
    return float(value)


def _finite(where: str, entry: str, value: Any, unit: str = "") -> float:
    x = _number(where, entry, value, unit)
    if not math.isfinite(x):
        raise _fail(where, f"{entry} = {x}: it must be a finite number"
                    f"{f' ({unit})' if unit else ''}")
    return x


def _string(where: str, entry: str, value: Any) -> str:
    if not isinstance(value, str):
        raise _fail(where, f"{entry} = {value!r} is a {type(value).__name__}: it "
                    f"must be a string")
    return value


def _named_bicycle(name: str, bicycles: Mapping[str, Mapping[str, float]] | None,
                   where: str, entry: str) -> dict[str, float]:
    if bicycles is not None and name in bicycles:
        return dict(bicycles[name])
    if name == "benchmark":
        return benchmark_parameters()
    try:
        from bikecore import measured
    except ImportError as err:  # pragma: no cover - depends on the installation
        raise _fail(where, f"{entry} = {name!r}: only 'benchmark' is shipped with "
                    f"this installation (bikecore.measured is missing)") from err
    shipped = tuple(getattr(measured, "SHIPPED", ()))
    if name not in shipped:
        raise _fail(where, f"{entry} = {name!r} is not a known bicycle: choose "
                    f"one of {', '.join(('benchmark',) + shipped)}")
    data = measured.shipped_measured(name)
    if all(n in data for n in PARAMETERS):
        return {n: float(data[n]) for n in PARAMETERS}
    return dict(measured.measured_to_benchmark(data))


def _bicycle(spec: Any, bicycles: Mapping[str, Mapping[str, float]] | None,
             where: str, entry: str) -> tuple[dict[str, float], str]:
    """Benchmark parameters of a bicycle entry and a description of it."""
    if isinstance(spec, str):
        spec = {"bicycle": spec}
    _check_keys(where, entry, spec, _BICYCLE_KEYS)
    if "parameters" in spec:
        if "bicycle" in spec:
            raise _fail(where, f"{entry} has both bicycle and parameters: give "
                        f"one (parameters lists all 26)")
        params = spec["parameters"]
        if not isinstance(params, Mapping):
            raise _fail(where, f"{entry}.parameters must be a table of the 26 "
                        f"benchmark parameters")
        base, label = dict(params), "parameters"
    elif "bicycle" in spec:
        name = _string(where, f"{entry}.bicycle", spec["bicycle"])
        base, label = _named_bicycle(name, bicycles, where, f"{entry}.bicycle"), name
    else:
        raise _fail(where, f"{entry} names no bicycle: give bicycle = \"<name>\" "
                    f"or a parameters table")
    changes = spec.get("set", {})
    if not isinstance(changes, Mapping):
        raise _fail(where, f"{entry}.set must be a table of parameter changes")
    for key, value in changes.items():
        if key not in PARAMETERS and key not in DESIGN_ALIASES:
            raise ParameterError(
                f"{where}: unknown parameter name {key!r} in {entry}.set: allowed "
                f"are {', '.join(PARAMETERS + tuple(DESIGN_ALIASES))}")
        x = _finite(where, f"{entry}.set.{key}", value, _unit(key))
        base[_parameter_of(key)] = _to_parameter(key, x)
    if changes:
        label += " with " + ", ".join(f"{k} = {v:g}" for k, v in changes.items())
    try:
        vec = parameter_vector(base)
    except ParameterError as err:
        raise type(err)(f"{where}: {entry}: {err}") from err
    return dict(zip(PARAMETERS, (float(x) for x in vec))), label


def _split_key(where: str, entry: str, key: Any,
               configurations: Mapping[str, Any]) -> tuple[str, str]:
    key = _string(where, entry, key)
    cfg, dot, name = key.rpartition(".")
    if not dot:
        raise _fail(where, f"{entry} {key!r} must be \"<configuration>.<variable>\"")
    if cfg not in configurations:
        raise _fail(where, f"{entry} {key!r} names an unknown configuration "
                    f"{cfg!r}: configurations are {', '.join(configurations)}")
    if name not in PARAMETERS and name not in DESIGN_ALIASES:
        raise ParameterError(
            f"{where}: {entry} {key!r} names an unknown parameter {name!r}: "
            f"allowed are {', '.join(tuple(DESIGN_ALIASES) + PARAMETERS)}")
    return cfg, name


def _quantity(where: str, entry: str, table: Mapping[str, Any],
              configurations: Mapping[str, Any]) -> Quantity:
    if "quantity" not in table:
        raise _fail(where, f"{entry} has no quantity: choose one of {', '.join(QUANTITIES)}")
    kind = table["quantity"]
    if kind not in QUANTITIES:
        raise _fail(where, f"{entry}.quantity = {kind!r}: choose one of "
                    f"{', '.join(QUANTITIES)}")
    if "configuration" not in table:
        raise _fail(where, f"{entry} has no configuration: choose one of "
                    f"{', '.join(configurations)}")
    cfg = table["configuration"]
    if cfg not in configurations:
        raise _fail(where, f"{entry}.configuration = {cfg!r} is unknown: "
                    f"configurations are {', '.join(configurations)}")
    if kind.startswith("eigenvalue"):
        if "speed" not in table:
            raise _fail(where, f"{entry}: an eigenvalue needs a speed (m/s)")
        speed = _finite(where, f"{entry}.speed", table["speed"], "m/s")
        mode = table.get("mode", "weave")
        if mode not in EIGENVALUE_MODES:
            raise _fail(where, f"{entry}.mode = {mode!r}: choose one of "
                        f"{', '.join(EIGENVALUE_MODES)}")
        return Quantity(kind, cfg, speed, mode)
    for key in ("speed", "mode"):
        if key in table:
            raise _fail(where, f"{entry}.{key}: only eigenvalue quantities take "
                        f"a {key}, not {kind}")
    return Quantity(kind, cfg)


def _configuration_list(where: str, entry: str, value: Any,
                        configurations: Mapping[str, Any]) -> tuple[str, ...]:
    if value is None:
        return tuple(configurations)
    if isinstance(value, str) or not isinstance(value, Sequence) or not value:
        raise _fail(where, f"{entry} = {value!r}: give a list of configuration names")
    for c in value:
        if c not in configurations:
            raise _fail(where, f"{entry} names an unknown configuration {c!r}: "
                        f"configurations are {', '.join(configurations)}")
    return tuple(value)


def _speeds(where: str, entry: str, value: Any) -> tuple[float, ...]:
    if isinstance(value, Mapping):
        _check_keys(where, entry, value, ("start", "stop", "count"))
        try:
            lo = _finite(where, f"{entry}.start", value["start"], "m/s")
            hi = _finite(where, f"{entry}.stop", value["stop"], "m/s")
            n = value["count"]
        except KeyError as err:
            raise _fail(where, f"{entry} needs start, stop and count") from err
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            raise _fail(where, f"{entry}.count = {n!r}: it must be a positive integer")
        speeds = tuple(float(s) for s in np.linspace(lo, hi, n))
    elif isinstance(value, Sequence) and not isinstance(value, str) and value:
        speeds = tuple(_finite(where, f"{entry}[{k}]", s, "m/s")
                       for k, s in enumerate(value))
    else:
        raise _fail(where, f"{entry} = {value!r}: give a list of speeds (m/s) "
                    f"or {{start, stop, count}}")
    if min(speeds) <= 0:
        raise _fail(where, f"{entry} has speed {min(speeds):g}: speeds must be "
                    f"positive (m/s)")
    return speeds


def _term(where: str, k: int, table: Any, configurations: Mapping[str, Any],
          has_reference: bool) -> Term:
    entry = f"objective[{k}]"
    if not isinstance(table, Mapping) or "term" not in table:
        raise _fail(where, f"{entry} needs a term: one of {', '.join(TERMS)}")
    kind = table["term"]
    if kind not in TERMS:
        raise _fail(where, f"{entry}.term = {kind!r}: choose one of {', '.join(TERMS)}")
    _check_keys(where, entry, table, _TERM_KEYS[kind])
    weight = _finite(where, f"{entry}.weight", table.get("weight", 1.0))
    if weight <= 0:
        raise _fail(where, f"{entry}.weight = {weight:g}: it must be positive")
    tolerance = None
    if "tolerance" in table or kind in ("weave_match", "target"):
        tolerance = _number(where, f"{entry}.tolerance",
                            table.get("tolerance", TARGET_TOLERANCE))
        if not tolerance > 0:
            raise _fail(where, f"{entry}.tolerance = {tolerance:g}: it must be positive")
    needs_reference = False
    if kind == "weave_match":
        cfgs = _configuration_list(where, f"{entry}.configurations",
                                   table.get("configurations"), configurations)
        value = table.get("value", "reference")
        if value == "reference":
            value, needs_reference = None, True
        else:
            value = _finite(where, f"{entry}.value", value, "m/s")
        out = Term(kind, weight, configurations=cfgs, value=value, tolerance=tolerance)
    elif kind == "eigenvalue_match":
        cfgs = _configuration_list(where, f"{entry}.configurations",
                                   table.get("configurations"), configurations)
        if "speeds" not in table:
            raise _fail(where, f"{entry} needs speeds: a list (m/s) or "
                        f"{{start, stop, count}}")
        speeds = _speeds(where, f"{entry}.speeds", table["speeds"])
        modes = table.get("modes", ["weave", "capsize"])
        if isinstance(modes, str) or not isinstance(modes, Sequence) or not modes \
                or any(m not in EIGENVALUE_MODES for m in modes):
            raise _fail(where, f"{entry}.modes = {modes!r}: give a list of "
                        f"{', '.join(EIGENVALUE_MODES)}")
        needs_reference = True
        out = Term(kind, weight, configurations=cfgs, speeds=speeds,
                   modes=tuple(dict.fromkeys(modes)))
    else:
        q = _quantity(where, entry, table, configurations)
        value = None
        if kind == "target":
            if "value" not in table:
                raise _fail(where, f"{entry} needs a value: a number, "
                            f"[re, im] for an eigenvalue, or \"reference\"")
            raw = table["value"]
            if raw == "reference":
                needs_reference = True
            elif q.kind == "eigenvalue":
                if isinstance(raw, (int, float)) and not isinstance(raw, bool):
                    raw = [raw, 0.0]
                if not isinstance(raw, Sequence) or isinstance(raw, str) or len(raw) != 2:
                    raise _fail(where, f"{entry}.value = {raw!r}: an eigenvalue "
                                f"target is [real, imaginary] (1/s) or \"reference\"")
                value = tuple(_finite(where, f"{entry}.value", r, "1/s") for r in raw)
            else:
                value = _finite(where, f"{entry}.value", raw, QUANTITIES[q.kind])
        elif q.kind == "eigenvalue":
            raise _fail(where, f"{entry}: {kind} needs a real quantity; use "
                        f"eigenvalue_real or eigenvalue_imag")
        out = Term(kind, weight, quantity=q, value=value, tolerance=tolerance)
    if needs_reference and not has_reference:
        raise _fail(where, f"{entry} ({kind}) compares with the reference bicycle, "
                    f"but the study has none: add reference = \"<bicycle>\"")
    return out


def _constraint(where: str, k: int, table: Any,
                configurations: Mapping[str, Any]) -> Constraint:
    entry = f"constraints[{k}]"
    _check_keys(where, entry, table, _CONSTRAINT_KEYS)
    q = _quantity(where, entry, table, configurations)
    if q.kind == "eigenvalue":
        raise _fail(where, f"{entry}: constrain eigenvalue_real or "
                    f"eigenvalue_imag, not the complex eigenvalue")
    unit = QUANTITIES[q.kind]
    if "equal" in table:
        if "lower" in table or "upper" in table:
            raise _fail(where, f"{entry}: give equal, or lower and/or upper, not both")
        lo = hi = _finite(where, f"{entry}.equal", table["equal"], unit)
    else:
        if "lower" not in table and "upper" not in table:
            raise _fail(where, f"{entry} needs lower, upper or equal ({unit})")
        lo = _number(where, f"{entry}.lower", table.get("lower", -math.inf), unit)
        hi = _number(where, f"{entry}.upper", table.get("upper", math.inf), unit)
        if not lo <= hi:
            raise _fail(where, f"{entry}: lower = {lo:g} exceeds upper = {hi:g}")
    return Constraint(q, lo, hi)


def study_from_dict(data: Mapping[str, Any],
                    bicycles: Mapping[str, Mapping[str, float]] | None = None,
                    where: str = "study") -> Study:
    """Build and check a study from the contents of a study file.

    Parameters
    ----------
    data : mapping
        What ``tomllib`` reads from a study file (see ``bikecore/docs/design.md``);
        not changed.
    bicycles : mapping, optional
        Bicycle name -> benchmark parameters, as for :func:`load_study`.
    where : str, optional
        How error messages name the study.

    Returns
    -------
    Study

    Raises
    ------
    FileFormatError, ParameterError
        As :func:`load_study`.
    """
    _check_keys(where, "the study", data, _TOP_KEYS)
    name = _string(where, "name", data.get("name", Path(where).stem))
    title = _string(where, "title", data.get("title", name))
    source = _string(where, "source", data.get("source", ""))
    labels: dict[str, str] = {}
    reference = None
    if "reference" in data:
        reference, labels["reference"] = _bicycle(data["reference"], bicycles,
                                                  where, "reference")
    raw_cfgs = data.get("configurations")
    if not isinstance(raw_cfgs, Mapping) or not raw_cfgs:
        raise _fail(where, "the study needs a [configurations] table: name -> "
                    "bicycle = \"<name>\"")
    configurations: dict[str, dict[str, float]] = {}
    for cfg, spec in raw_cfgs.items():
        if "." in cfg:
            raise _fail(where, f"configuration name {cfg!r} contains a dot: "
                        f"variables are named <configuration>.<variable>")
        configurations[cfg], labels[cfg] = _bicycle(spec, bicycles, where,
                                                    f"configurations.{cfg}")

    # Free variables.
    raw_vars = data.get("variables")
    if not isinstance(raw_vars, Mapping) or not raw_vars:
        raise _fail(where, "the study needs a [variables] table: "
                    "\"<configuration>.<variable>\" = {start, lower, upper}")
    variables: list[Variable] = []
    taken: dict[tuple[str, str], str] = {}
    for key, spec in raw_vars.items():
        entry = f"variables.{key!r}"
        cfg, vname = _split_key(where, "variable", key, configurations)
        param = _parameter_of(vname)
        if (cfg, param) in taken:
            raise _fail(where, f"variable {key!r} moves {cfg}.{param}, as "
                        f"{taken[(cfg, param)]!r} does: free only one of them")
        taken[(cfg, param)] = key
        _check_keys(where, entry, spec, _VARIABLE_KEYS)
        unit = _unit(vname)
        own = _from_parameter(vname, configurations[cfg][param])
        start = _finite(where, f"{entry}.start", spec.get("start", own), unit)
        lower = _number(where, f"{entry}.lower", spec.get("lower", -math.inf), unit)
        upper = _number(where, f"{entry}.upper", spec.get("upper", math.inf), unit)
        if not lower < upper:
            raise _fail(where, f"variable {key}: lower = {lower:g} must be below "
                        f"upper = {upper:g} ({unit})")
        if not lower <= start <= upper:
            raise _fail(where, f"variable {key}: start = {start:g} {unit} is "
                        f"outside its bounds [{lower:g}, {upper:g}]: give a start "
                        f"within the bounds or widen them")
        scale = _finite(where, f"{entry}.scale",
                        spec.get("scale", abs(start) if start != 0 else 1.0), unit)
        if scale <= 0:
            raise _fail(where, f"{entry}.scale = {scale:g}: it must be positive")
        variables.append(Variable(cfg, vname, start, lower, upper, scale))
    free = {v.key: v for v in variables}

    # Couplings.
    raw_couplings = data.get("couplings", {})
    if not isinstance(raw_couplings, Mapping):
        raise _fail(where, "couplings must be a table: \"<configuration>.<variable>\""
                    " = {from = \"<configuration>.<variable>\", offset = <number>}")
    couplings: list[Coupling] = []
    for key, spec in raw_couplings.items():
        entry = f"couplings.{key!r}"
        cfg, vname = _split_key(where, "coupling", key, configurations)
        _check_keys(where, entry, spec, _COUPLING_KEYS)
        if "from" not in spec:
            raise _fail(where, f"{entry} needs from = \"<configuration>.<variable>\""
                        f", one of the free variables {', '.join(free)}")
        src = spec["from"]
        if src not in free:
            raise _fail(where, f"{entry}.from = {src!r} is not a free variable: "
                        f"free variables are {', '.join(free)}")
        param = _parameter_of(vname)
        if (cfg, param) in taken:
            raise _fail(where, f"coupling {key!r} moves {cfg}.{param}, which "
                        f"{taken[(cfg, param)]!r} moves already")
        taken[(cfg, param)] = key
        if _unit(vname) != free[src].unit:
            raise _fail(where, f"coupling {key!r} ({_unit(vname)}) = {src!r} "
                        f"({free[src].unit}) + offset mixes units: couple "
                        f"variables of the same unit")
        offset = _finite(where, f"{entry}.offset", spec.get("offset", 0.0), _unit(vname))
        couplings.append(Coupling(cfg, vname, src, offset))

    # Objective and constraints.
    raw_terms = data.get("objective")
    if not isinstance(raw_terms, list) or not raw_terms:
        raise _fail(where, f"the study needs at least one [[objective]] table with "
                    f"term = one of {', '.join(TERMS)}")
    terms = tuple(_term(where, k, t, configurations, reference is not None)
                  for k, t in enumerate(raw_terms))
    raw_cons = data.get("constraints", [])
    if not isinstance(raw_cons, list):
        raise _fail(where, "constraints must be an array of tables ([[constraints]])")
    constraints = tuple(_constraint(where, k, c, configurations)
                        for k, c in enumerate(raw_cons))

    # Named designs.
    raw_designs = data.get("designs", {})
    if not isinstance(raw_designs, Mapping):
        raise _fail(where, "designs must be a table of named designs")
    designs: dict[str, dict[str, float]] = {}
    for dname, values in raw_designs.items():
        _check_keys(where, f"designs.{dname}", values, tuple(free))
        designs[dname] = {k: _finite(where, f"designs.{dname}.{k}", v, free[k].unit)
                          for k, v in values.items()}

    solver = data.get("solver", {})
    if not isinstance(solver, Mapping) or any(
            isinstance(v, bool) or not isinstance(v, (int, float, str))
            for v in solver.values()):
        raise _fail(where, "solver must be a table of IPOPT options with number "
                    "or string values")
    return Study(name, title, source, reference, configurations, tuple(variables),
                 tuple(couplings), terms, tuple(constraints), designs, dict(solver),
                 labels, where if Path(where).suffix == ".toml" else None)


# --------------------------------------------------------------------------
# Designs to bicycles, and quantities computed directly
# --------------------------------------------------------------------------

def _design_vector(study: Study, variables: Mapping[str, float] | None) -> NDArray:
    x = np.array([v.start for v in study.variables])
    if variables is None:
        return x
    keys = study.keys
    for key, value in variables.items():
        if key not in keys:
            raise ParameterError(
                f"unknown design variable {key!r}: the free variables of study "
                f"{study.name} are {', '.join(keys)}")
        if isinstance(value, bool) or not isinstance(
                value, (int, float, np.integer, np.floating)) or not math.isfinite(value):
            raise ParameterError(f"design variable {key} = {value!r}: it must be a "
                                 f"finite number ({study.variables[keys.index(key)].unit})")
        x[keys.index(key)] = float(value)
    return x


def _assignments(study: Study, cfg: str, x: Sequence[Any] | NDArray) -> list[tuple[int, Any]]:
    """(parameter index, value) pairs a design ``x`` sets in configuration ``cfg``."""
    index = {v.key: k for k, v in enumerate(study.variables)}
    out = []
    for k, v in enumerate(study.variables):
        if v.configuration == cfg:
            out.append((PARAMETERS.index(_parameter_of(v.name)), _to_parameter(v.name, x[k])))
    for c in study.couplings:
        if c.configuration == cfg:
            value = x[index[c.source]] + c.offset
            out.append((PARAMETERS.index(_parameter_of(c.name)), _to_parameter(c.name, value)))
    return out


def design_parameters(study: Study, variables: Mapping[str, float] | None = None
                      ) -> dict[str, dict[str, float]]:
    """Return each configuration's benchmark parameters for a design.

    Parameters
    ----------
    study : Study
    variables : mapping, optional
        Free-variable key -> value; the start value for those not given.

    Returns
    -------
    dict
        Configuration name -> its 26 benchmark parameters (SI units, ``lam``
        in radians). Free and coupled variables are set; every other
        parameter is the configuration's own.
    """
    x = _design_vector(study, variables)
    return {cfg: dict(zip(PARAMETERS, (float(a) for a in _config_vector(study, cfg, x))))
            for cfg in study.configurations}


def _config_vector(study: Study, cfg: str, x: Sequence[float] | NDArray) -> NDArray:
    vec = np.array([study.configurations[cfg][n] for n in PARAMETERS])
    for i, value in _assignments(study, cfg, x):
        vec[i] = value
    return vec


@dataclass(frozen=True)
class _Needs:
    """Which quantities the study uses: per configuration, and of the reference."""

    weave: tuple[str, ...]
    capsize: tuple[str, ...]
    eigen: tuple[tuple[str, float, str], ...]  # (configuration, speed, mode)
    reference: tuple[Quantity, ...]


def _quantities_of(term: Term) -> list[Quantity]:
    if term.term == "weave_match":
        return [Quantity("weave_speed", c) for c in term.configurations]
    if term.term == "eigenvalue_match":
        return [Quantity("eigenvalue", c, s, m) for c in term.configurations
                for s in term.speeds for m in term.modes]
    assert term.quantity is not None
    return [term.quantity]


def _reference_quantities(term: Term) -> list[Quantity]:
    if term.term == "weave_match" and term.value is None:
        return [Quantity("weave_speed", None)]
    if term.term == "eigenvalue_match":
        return [Quantity("eigenvalue", None, s, m) for s in term.speeds for m in term.modes]
    if term.term == "target" and term.value is None:
        assert term.quantity is not None
        return [term.quantity.of(None)]
    return []


def _needs(study: Study) -> _Needs:
    if "needs" in study._cache:
        return study._cache["needs"]
    qs = [q for t in study.objective for q in _quantities_of(t)]
    qs += [c.quantity for c in study.constraints]
    weave: dict[Any, Any] = {}
    capsize: dict[Any, Any] = {}
    eigen: dict[Any, Any] = {}
    for q in qs:
        if q.kind in ("weave_speed", "weave_frequency", "stable_range_width"):
            weave[q.configuration] = None
        if q.kind in ("capsize_speed", "stable_range_width"):
            capsize[q.configuration] = None
        if q.kind.startswith("eigenvalue"):
            eigen[(q.configuration, q.speed, q.mode)] = None
    ref = tuple(dict.fromkeys(q for t in study.objective for q in _reference_quantities(t)))
    out = _Needs(tuple(weave), tuple(capsize), tuple(eigen), ref)  # type: ignore[arg-type]
    study._cache["needs"] = out
    return out


def _pick_eigenvalue(values: NDArray, labels: NDArray, mode: str) -> complex | None:
    chosen = values[labels == mode]
    if chosen.size == 0:
        return None
    return complex(max(chosen, key=lambda s: (round(s.imag, 12), s.real)))


def _measure(vec: NDArray, weave: bool, capsize: bool,
             eigen: Sequence[tuple[Any, Any]]) -> dict[tuple, Any]:
    """Quantities of one bicycle from critical_speeds and modes.

    Keys ``("weave_speed",)``, ``("capsize_speed",)``,
    ``("weave_frequency",)``, ``("stable_range_width",)`` and
    ``("eigenvalue", speed, mode)``; ``None`` where a quantity does not exist.
    """
    from bikecore.eig import modes
    from bikecore.speeds import critical_speeds

    out: dict[tuple, Any] = {}
    if weave or capsize:
        crit = critical_speeds(vec)
        out[("weave_speed",)] = crit.weave
        out[("weave_frequency",)] = crit.weave_frequency
        out[("capsize_speed",)] = crit.capsize
        out[("stable_range_width",)] = (None if crit.weave is None or crit.capsize is None
                                        else crit.capsize - crit.weave)
    if eigen:
        speeds = sorted({s for s, _ in eigen})
        m = modes(vec, speeds)
        for s, mode in eigen:
            k = speeds.index(s)
            out[("eigenvalue", s, mode)] = _pick_eigenvalue(m.eigenvalues[k], m.labels[k], mode)
    return out


def _lookup(values: Mapping[tuple, Any], q: Quantity) -> Any:
    if q.kind.startswith("eigenvalue"):
        s = values.get(("eigenvalue", q.speed, q.mode))
        if s is None:
            return None
        return {"eigenvalue": s, "eigenvalue_real": s.real, "eigenvalue_imag": s.imag}[q.kind]
    return values.get((q.kind,))


# --------------------------------------------------------------------------
# Objective terms, on numbers or on CasADi expressions
# --------------------------------------------------------------------------

def _square_distance(a: Any, b: Any) -> Any:
    """|a - b|**2 for numbers, complex numbers or (re, im) pairs."""
    if isinstance(a, tuple) or isinstance(b, tuple) or isinstance(a, complex) \
            or isinstance(b, complex):
        ar, ai = (a.real, a.imag) if not isinstance(a, tuple) else a
        br, bi = (b.real, b.imag) if not isinstance(b, tuple) else b
        return (ar - br) ** 2 + (ai - bi) ** 2
    return (a - b) ** 2


def _term_value(term: Term, q: Callable[[Quantity], Any],
                ref: Mapping[Quantity, Any]) -> Any:
    w = term.weight
    if term.term == "weave_match":
        target = term.value if term.value is not None else ref[Quantity("weave_speed", None)]
        return w * sum(_square_distance(q(Quantity("weave_speed", c)), target)
                       for c in term.configurations)
    if term.term == "eigenvalue_match":
        total = 0
        for c in term.configurations:
            for s in term.speeds:
                for m in term.modes:
                    total = total + _square_distance(q(Quantity("eigenvalue", c, s, m)),
                                                     ref[Quantity("eigenvalue", None, s, m)])
        return w * total / len(term.speeds)
    assert term.quantity is not None
    value = q(term.quantity)
    if term.term == "target":
        target = term.value if term.value is not None else ref[term.quantity.of(None)]
        return w * _square_distance(value, target)
    return w * value if term.term == "minimize" else -w * value


def _differences(a: Any, b: Any) -> list[Any]:
    """``a - b`` as a list of real numbers whose squares sum to ``|a - b|**2``."""
    if isinstance(a, tuple) or isinstance(b, tuple) or isinstance(a, complex) \
            or isinstance(b, complex):
        ar, ai = (a.real, a.imag) if not isinstance(a, tuple) else a
        br, bi = (b.real, b.imag) if not isinstance(b, tuple) else b
        return [ar - br, ai - bi]
    return [a - b]


def _term_residuals(term: Term, q: Callable[[Quantity], Any],
                    ref: Mapping[Quantity, Any]) -> list[Any] | None:
    """Residuals whose squares sum to the term's value; None for minimize/maximize."""
    if term.term in ("minimize", "maximize"):
        return None
    pairs: list[tuple[Any, Any]] = []
    w = math.sqrt(term.weight)
    if term.term == "weave_match":
        target = term.value if term.value is not None else ref[Quantity("weave_speed", None)]
        pairs = [(q(Quantity("weave_speed", c)), target) for c in term.configurations]
    elif term.term == "eigenvalue_match":
        w = math.sqrt(term.weight / len(term.speeds))
        pairs = [(q(Quantity("eigenvalue", c, s, m)), ref[Quantity("eigenvalue", None, s, m)])
                 for c in term.configurations for s in term.speeds for m in term.modes]
    else:
        assert term.quantity is not None
        target = term.value if term.value is not None else ref[term.quantity.of(None)]
        pairs = [(q(term.quantity), target)]
    return [w * d for a, b in pairs for d in _differences(a, b)]


def _misses(study: Study, q: Callable[[Quantity], Any],
            ref: Mapping[Quantity, Any]) -> list[str]:
    """Targets further from their values than their tolerances."""
    out = []
    for term in study.objective:
        if term.tolerance is None:
            continue
        if term.term == "weave_match":
            target = term.value if term.value is not None else ref[Quantity("weave_speed", None)]
            pairs = [(Quantity("weave_speed", c), target) for c in term.configurations]
        else:
            assert term.quantity is not None
            target = term.value if term.value is not None else ref[term.quantity.of(None)]
            pairs = [(term.quantity, target)]
        for quantity, target in pairs:
            miss = math.sqrt(float(_square_distance(q(quantity), target)))
            if not miss <= term.tolerance:
                out.append(f"{quantity.label} is {miss:.3g} from its target "
                           f"{_fmt_value(target)} (tolerance {term.tolerance:g})")
    return out


def _fmt_value(v: Any) -> str:
    if isinstance(v, tuple):
        v = complex(*v)
    if isinstance(v, complex):
        return f"{v.real:.6g}{v.imag:+.6g}i"
    return f"{v:.6g}"


# --------------------------------------------------------------------------
# The nonlinear program
# --------------------------------------------------------------------------

class _Problem:
    """CasADi expressions of a study: design x, auxiliary y, equations G.

    ``y`` holds the weave speeds, capsize speeds and eigenvalues (real and
    imaginary parts) the study uses; ``G(x, y) = 0`` defines them, one
    equation per entry of ``y``, so ``dG/dy`` is square. Everything is in the
    variables' own units; the NLP scales x and G by parameters.
    """

    def __init__(self, study: Study):
        self.study = study
        needs = _needs(study)
        n = len(study.variables)
        x = ca.SX.sym("x", n)
        xs = [x[k] for k in range(n)]
        pvec = {}
        for cfg in study.configurations:
            entries: list[Any] = [ca.SX(v) for v in _config_vector(study, cfg, np.zeros(n))]
            for i, value in _assignments(study, cfg, xs):
                entries[i] = value
            pvec[cfg] = ca.vertcat(*entries)
        ys: list[ca.SX] = []
        eqs: list[ca.SX] = []
        self.y_labels: list[str] = []
        self.y_keys: list[tuple] = []
        branch: list[ca.SX] = []
        sx: dict[tuple, Any] = {}
        self.weave_jac: dict[str, ca.Function] = {}
        for cfg in needs.weave:
            v = ca.SX.sym(f"weave_{cfg}")
            a0, a1, a2, a3, a4 = characteristic_expressions(pvec[cfg], v)
            h = (a3 * a2 * a1 - a4 * a1 ** 2 - a0 * a3 ** 2) / v ** 2
            ys.append(v)
            eqs.append(h)
            branch.append(a1 / a3)
            self.y_labels.append(f"{cfg}.weave_speed")
            self.y_keys.append((cfg, ("weave_speed",)))
            sx[(cfg, "weave_speed")] = v
            sx[(cfg, "weave_frequency")] = ca.sqrt(a1 / a3)
            self.weave_jac[cfg] = ca.Function(
                "hurwitz_condition_jac_design", [x, v],
                [h, ca.jacobian(h, x), ca.jacobian(h, v)],
                ["x", "v"], ["H", "dH_dx", "dH_dv"])
        for cfg in needs.capsize:
            v = ca.SX.sym(f"capsize_{cfg}")
            a0 = characteristic_expressions(pvec[cfg], v)[0]
            ys.append(v)
            eqs.append(a0)
            self.y_labels.append(f"{cfg}.capsize_speed")
            self.y_keys.append((cfg, ("capsize_speed",)))
            sx[(cfg, "capsize_speed")] = v
        for cfg in needs.capsize:
            if cfg in needs.weave:
                sx[(cfg, "stable_range_width")] = (sx[(cfg, "capsize_speed")]
                                                   - sx[(cfg, "weave_speed")])
        for cfg, speed, mode in needs.eigen:
            re = ca.SX.sym(f"re_{cfg}_{mode}_{speed:g}")
            im = ca.SX.sym(f"im_{cfg}_{mode}_{speed:g}")
            a = characteristic_expressions(pvec[cfg], ca.SX(speed))
            # P(re + i im) by powers of s, real and imaginary parts.
            pr, pi = ca.SX(1), ca.SX(0)
            P_re, P_im = a[0], ca.SX(0)
            for k in range(1, 5):
                pr, pi = pr * re - pi * im, pr * im + pi * re
                P_re = P_re + a[k] * pr
                P_im = P_im + a[k] * pi
            ys += [re, im]
            eqs += [P_re, P_im]
            label = f"{cfg}.eigenvalue[{mode} at {speed:g} m/s]"
            self.y_labels += [label + ".real", label + ".imag"]
            self.y_keys += [(cfg, ("eigenvalue", speed, mode, "real")),
                            (cfg, ("eigenvalue", speed, mode, "imag"))]
            sx[(cfg, "eigenvalue", speed, mode)] = (re, im)
        y = ca.vertcat(*ys) if ys else ca.SX(0, 1)
        G = ca.vertcat(*eqs) if eqs else ca.SX(0, 1)
        self.sx = sx
        self.n_x, self.n_y = n, y.shape[0]
        self.n_branch = len(branch)

        def q_sx(q: Quantity) -> Any:
            if q.kind.startswith("eigenvalue"):
                re, im = sx[(q.configuration, "eigenvalue", q.speed, q.mode)]
                return {"eigenvalue": (re, im), "eigenvalue_real": re,
                        "eigenvalue_imag": im}[q.kind]
            return sx[(q.configuration, q.kind)]

        # Reference values enter as NLP parameters, so that the expressions
        # are built once per study.
        self.ref_quantities = needs.reference
        r_syms: dict[Quantity, Any] = {}
        r_list: list[ca.SX] = []
        for q in needs.reference:
            if q.kind == "eigenvalue":
                pair = (ca.SX.sym("ref_re"), ca.SX.sym("ref_im"))
                r_syms[q] = pair
                r_list += list(pair)
            else:
                r_syms[q] = ca.SX.sym("ref")
                r_list.append(r_syms[q])
        r = ca.vertcat(*r_list) if r_list else ca.SX(0, 1)
        f = sum((_term_value(t, q_sx, r_syms) for t in study.objective), ca.SX(0))
        cons = [q_sx(c.quantity) for c in study.constraints]
        C = ca.vertcat(*cons) if cons else ca.SX(0, 1)
        self.q_sx = q_sx

        w = ca.vertcat(x, y)
        lam = ca.SX.sym("lam_G", self.n_y)
        L = f + ca.dot(lam, G) if self.n_y else f
        hess, grad = ca.hessian(L, w)
        self.derivatives = ca.Function(
            "design_objective_derivatives", [x, y, r, lam],
            [f, ca.jacobian(f, w).T, G, ca.jacobian(G, w), hess],
            ["x", "y", "ref", "lam_G"], ["f", "grad_f", "G", "jac_G", "hess_L"])
        self.objective_fn = ca.Function("design_objective", [x, y, r], [f],
                                        ["x", "y", "ref"], ["f"])
        # The same, reduced to x alone in one call (see _reduced): lam and
        # Z from the symbolic solution of the (small, block-diagonal) G_y.
        jac_G = ca.jacobian(G, w)
        grad_f = ca.jacobian(f, w).T
        if self.n_y:
            Gx, Gy = jac_G[:, :n], jac_G[:, n:]
            lam_red = -ca.solve(Gy.T, grad_f[n:])
            Z = ca.vertcat(ca.SX.eye(n), -ca.solve(Gy, Gx))
            g_red = grad_f[:n] + Gx.T @ lam_red
            h_red = Z.T @ ca.substitute(hess, lam, ca.densify(lam_red)) @ Z
        else:
            g_red, h_red = grad_f, hess
        self.reduced = ca.Function(
            "design_reduced_derivatives", [ca.vertcat(x, y, r)],
            [ca.vertcat(f, g_red, ca.vec(h_red))], ["x_y_ref"], ["f_grad_hess"])

        # The NLP: variables z = [x / x_scale; y], parameters
        # [x_scale; G_scale; ref]; constraints [G * G_scale; a1/a3; C].
        x_scale = ca.SX.sym("x_scale", n)
        g_scale = ca.SX.sym("G_scale", self.n_y)
        z_x = ca.SX.sym("z_x", n)
        z = ca.vertcat(z_x, y)
        sub = lambda e: ca.substitute(e, x, x_scale * z_x)  # noqa: E731
        B = ca.vertcat(*branch) if branch else ca.SX(0, 1)
        g_all = ca.vertcat(G * g_scale, B, C)
        self.nlp = {"x": z, "p": ca.vertcat(x_scale, g_scale, r),
                    "f": sub(f), "g": sub(g_all)}
        self.solvers: dict[tuple, ca.Function] = {}
        self.jac_G_y = ca.Function("defining_equations_jac_y", [x, y], [ca.jacobian(G, y)],
                                   ["x", "y"], ["jac_G_y"])

        # Bounds, in the variables' own units and scaled for the NLP.
        self.x_scale = np.array([v.scale for v in study.variables])
        self.w_lower = np.concatenate([[v.lower for v in study.variables],
                                       [_y_lower(key) for _, key in self.y_keys]])
        self.w_upper = np.concatenate([[v.upper for v in study.variables],
                                       [_y_upper(key) for _, key in self.y_keys]])
        self.lbx = self.w_lower.copy()
        self.ubx = self.w_upper.copy()
        self.lbx[:n] /= self.x_scale
        self.ubx[:n] /= self.x_scale
        self.lbg = np.concatenate([np.zeros(self.n_y), np.full(self.n_branch, OMEGA2_MIN),
                                   [c.lower for c in study.constraints]])
        self.ubg = np.concatenate([np.zeros(self.n_y), np.full(self.n_branch, np.inf),
                                   [c.upper for c in study.constraints]])

        # The square system: when the objective is a sum of squared residuals
        # (targets) and these, with any equality constraints, are as many as
        # the free variables, the optimum of an exact match solves
        # [G; residuals; equalities] = 0, square in w = [x; y].
        self.n_residuals = 0
        self.square: Callable[[Any], Any] | None = None
        per_term = [_term_residuals(t, q_sx, r_syms) for t in study.objective]
        if all(t is not None for t in per_term) \
                and all(c.lower == c.upper for c in study.constraints):
            residuals = [e for t in per_term if t is not None for e in t]
            residuals += [q_sx(c.quantity) - c.lower for c in study.constraints]
            if n and len(residuals) == n:
                self.n_residuals = len(residuals)
                R = ca.vertcat(G, *residuals)
                # One input and one output: the call from Python is the
                # solver's overhead, so its arguments are packed,
                # [w; ref] -> [R; vec(dR/dw) (by columns); a1/a3].
                self.square = ca.Function(
                    "design_square_system", [ca.vertcat(w, r)],
                    [ca.vertcat(R, ca.vec(ca.jacobian(R, w)), B)],
                    ["w_ref"], ["R_jac_branch"])

    def solver(self, options: Mapping[str, Any]) -> ca.Function:
        key = tuple(sorted(options.items()))
        if key not in self.solvers:
            opts: dict[str, Any] = {"print_time": False, "error_on_fail": False,
                    "ipopt": dict(options)}
            self.solvers[key] = ca.nlpsol("design", "ipopt", self.nlp, opts)
        return self.solvers[key]


def _problem(study: Study) -> _Problem:
    if "problem" not in study._cache:
        study._cache["problem"] = _Problem(study)
    return study._cache["problem"]


def _reference_values(study: Study) -> dict[Quantity, Any]:
    """The reference bicycle's quantities the objective uses (cached)."""
    if "reference" in study._cache:
        return study._cache["reference"]
    needs = _needs(study)
    out: dict[Quantity, Any] = {}
    if needs.reference:
        assert study.reference is not None
        vec = parameter_vector(study.reference)
        eig = [(q.speed, q.mode) for q in needs.reference if q.kind == "eigenvalue"]
        values = _measure(vec, True, False, eig)
        out = {q: _lookup(values, q) for q in needs.reference}
    study._cache["reference"] = out
    return out


def _ref_vector(study: Study, ref: Mapping[Quantity, Any]) -> list[float]:
    out: list[float] = []
    for q in _needs(study).reference:
        v = ref[q]
        out += [v.real, v.imag] if q.kind == "eigenvalue" else [v]
    return out


@dataclass
class _State:
    """Quantities of a design computed directly (not by the NLP)."""

    x: NDArray
    parameters: dict[str, dict[str, float]]
    values: dict[str, dict[tuple, Any]]  # configuration -> _measure output

    def q(self, quantity: Quantity) -> Any:
        return _lookup(self.values[cast(str, quantity.configuration)], quantity)


def _state(study: Study, x: NDArray) -> _State:
    needs = _needs(study)
    params, values = {}, {}
    for cfg in study.configurations:
        vec = _config_vector(study, cfg, x)
        params[cfg] = dict(zip(PARAMETERS, (float(a) for a in vec)))
        eig = [(s, m) for c, s, m in needs.eigen if c == cfg]
        values[cfg] = _measure(vec, cfg in needs.weave, cfg in needs.capsize, eig)
    return _State(x, params, values)


def _y_vector(study: Study, state: _State) -> tuple[NDArray | None, list[str]]:
    """The auxiliary NLP variables at a design, or the quantities that are missing."""
    prob = _problem(study)
    y, missing = [], []
    for (cfg, key), label in zip(prob.y_keys, prob.y_labels):
        if key[0] == "eigenvalue":
            s = state.values[cfg].get(key[:3])
            if s is None:
                missing.append(label.rsplit(".", 1)[0])
                y.append(math.nan)
            else:
                y.append(s.real if key[3] == "real" else s.imag)
        else:
            v = state.values[cfg].get(key)
            if v is None:
                missing.append(label)
            y.append(math.nan if v is None else v)
    return (None if missing else np.array(y)), list(dict.fromkeys(missing))


def _missing_reference(study: Study, ref: Mapping[Quantity, Any]) -> list[str]:
    return [q.label for q, v in ref.items() if v is None]


def _reduced(study: Study, x: NDArray, y: NDArray, ref: Mapping[Quantity, Any]
             ) -> tuple[float, NDArray, NDArray]:
    """Objective, gradient and Hessian of the objective as a function of x alone.

    ``y(x)`` is defined by ``G(x, y) = 0``; with ``lam = -G_y^-T f_y``,
    ``dJ/dx = f_x + G_x^T lam`` and ``d2J/dx2 = Z^T (d2L/dw2) Z`` with
    ``Z = [I; -G_y^-1 G_x]`` and ``L = f + lam^T G``, all in one call of
    ``_Problem.reduced``. Raises ``numpy.linalg.LinAlgError`` where they are
    not finite (``G_y`` singular).
    """
    prob = _problem(study)
    n = prob.n_x
    out = prob.reduced(np.concatenate([x, y, _ref_vector(study, ref)])).full().ravel()
    if not np.all(np.isfinite(out)):
        raise np.linalg.LinAlgError("the equations defining y(x) are singular")
    return float(out[0]), out[1:n + 1], out[n + 1:].reshape(n, n, order="F")


def _reduced_or_none(study: Study, x: NDArray, y: NDArray, ref: Mapping[Quantity, Any]
                     ) -> tuple[dict[str, float] | None, NDArray | None]:
    """Reduced gradient (by key) and Hessian, or None where y(x) is singular."""
    try:
        _, g, h = _reduced(study, x, y, ref)
    except np.linalg.LinAlgError:  # e.g. at a double eigenvalue
        return None, None
    return dict(zip(study.keys, (float(a) for a in g))), h


# --------------------------------------------------------------------------
# Evaluation of a design
# --------------------------------------------------------------------------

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


def _numeric_objective(study: Study, state: _State, ref: Mapping[Quantity, Any]
                       ) -> tuple[float, tuple[float, ...], list[str]]:
    missing: list[str] = []

    def q(quantity: Quantity) -> Any:
        v = state.q(quantity)
        if v is None:
            missing.append(quantity.label)
            return math.nan
        return v

    terms = tuple(float(_term_value(t, q, ref)) for t in study.objective)
    missing += _missing_reference(study, ref)
    value = math.nan if missing else float(sum(terms))
    return value, terms, list(dict.fromkeys(missing))


def _speeds_of(state: _State) -> tuple[dict[str, Any], dict[str, Any]]:
    from bikecore.speeds import critical_speeds

    weave, capsize = {}, {}
    for cfg, p in state.parameters.items():
        values = state.values[cfg]
        if ("weave_speed",) not in values:
            crit = critical_speeds(p)
            values = {("weave_speed",): crit.weave, ("capsize_speed",): crit.capsize}
        weave[cfg], capsize[cfg] = values[("weave_speed",)], values[("capsize_speed",)]
    return weave, capsize


def _quantity_table(study: Study, state: _State, ref: Mapping[Quantity, Any]) -> dict[str, Any]:
    qs = [q for t in study.objective for q in _quantities_of(t)]
    qs += [c.quantity for c in study.constraints]
    out = {q.label: state.q(q) for q in dict.fromkeys(qs)}
    out.update({q.label: v for q, v in ref.items()})
    return out


def evaluate(study: Study, variables: Mapping[str, float] | None = None,
             derivatives: bool = True) -> Evaluation:
    """Evaluate the study's objective at a design.

    Quantities come from :func:`bikecore.speeds.critical_speeds` and
    :func:`bikecore.eig.modes`; the gradient and Hessian are exact (CasADi
    derivatives of the defining equations, see :func:`run_study`).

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
    >>> study = load_study("midracer")
    >>> e = evaluate(study, study.designs["paper"])
    >>> print(f"{e.weave_speeds['short']:.3f} {e.weave_speeds['long']:.3f}")
    4.550 4.514
    """
    x = _design_vector(study, variables)
    state = _state(study, x)
    ref = _reference_values(study)
    value, terms, missing = _numeric_objective(study, state, ref)
    weave, capsize = _speeds_of(state)
    gradient = hessian = None
    if derivatives and not missing:
        y, _ = _y_vector(study, state)
        assert y is not None
        gradient, hessian = _reduced_or_none(study, x, y, ref)
    return Evaluation(dict(zip(study.keys, (float(a) for a in x))), value, terms,
                      _quantity_table(study, state, ref), weave, capsize,
                      state.parameters, gradient, hessian, tuple(missing))


# --------------------------------------------------------------------------
# Solving
# --------------------------------------------------------------------------

@dataclass(frozen=True)
class DesignResult:
    """The outcome of :func:`run_study` or :func:`nelder_mead`, like scipy's ``OptimizeResult``.

    Attributes
    ----------
    study : str
        The study's name.
    method : str
        How it was found: :data:`METHOD_SQUARE` (``"square system (Newton)"``),
        :data:`METHOD_LEAST_SQUARES` (``"least squares (IPOPT)"``), see
        :func:`run_study`, or :data:`METHOD_NELDER_MEAD` (``"nelder-mead"``).
    status : str
        ``"success"``, or a short word naming the failure: one of the values
        of :data:`IPOPT_STATUS`, ``"undefined_at_start"`` (a quantity does
        not exist at the start design), ``"branch_changed"`` (the solution's
        weave or capsize speed or eigenvalue is not the one
        :mod:`bikecore.speeds` or :mod:`bikecore.eig` gives there),
        ``"target_not_met"`` (a target is further than its tolerance),
        ``"solver_error"``, or for Nelder-Mead ``"max_evaluations"`` and
        ``"max_iterations"``.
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
        square-system solve, IPOPT's).
    evaluations : dict
        Counts of evaluations, as the solvers report them: the square
        system's ``n_call_residuals_and_jacobian`` (each call evaluates the
        residuals and their exact Jacobian at one point); IPOPT's
        ``n_call_nlp_f``, ``n_call_nlp_g``, ``n_call_nlp_grad_f``,
        ``n_call_nlp_jac_g``, ``n_call_nlp_hess_l`` (with the square system's
        count if it was tried first); Nelder-Mead's ``n_call_f``.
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
    status: str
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
        return self.status == "success"

    def summary(self) -> str:
        """A few lines for a terminal."""
        lines = [f"{self.study} ({self.method}): {self.status}: {self.message}"]
        for k, v in self.variables.items():
            lines.append(f"  {k:28s} {v:.9g}")
        lines.append(f"  objective {self.objective:.3e}, {self.iterations} iterations, "
                     f"evaluations {self.evaluations}, {self.solve_time * 1e3:.1f} ms")
        for cfg, weave in self.weave_speeds.items():
            cap = self.capsize_speeds.get(cfg)
            lines.append(f"  {cfg}: weave {_fmt_speed(weave)} m/s, capsize {_fmt_speed(cap)} m/s")
        if self.hessian_eigenvalues is not None:
            eigs = np.array2string(self.hessian_eigenvalues, precision=4)
            lines.append(f"  reduced Hessian eigenvalues {eigs}; "
                         f"flattest direction {self.flattest_direction}")
        return "\n".join(lines)


def _fmt_speed(v: float | None) -> str:
    return "none" if v is None else f"{v:.6f}"


def _all_variables(study: Study, x: NDArray) -> dict[str, float]:
    out = dict(zip(study.keys, (float(a) for a in x)))
    for c in study.couplings:
        out[c.key] = out[c.source] + c.offset
    return out


def _conditioning(study: Study, hessian: NDArray | None
                  ) -> tuple[NDArray | None, dict[str, float] | None, float | None]:
    if hessian is None or not np.all(np.isfinite(hessian)):
        return None, None, None
    vals, vecs = np.linalg.eigh(0.5 * (hessian + hessian.T))
    k = int(np.argmin(np.abs(vals)))
    d = vecs[:, k] * (1.0 if vecs[np.argmax(np.abs(vecs[:, k])), k] >= 0 else -1.0)
    small = float(np.min(np.abs(vals)))
    cond = float(np.max(np.abs(vals)) / small) if small > 0 else math.inf
    return vals, dict(zip(study.keys, (float(a) for a in d))), cond


def _verdict(study: Study, state: _State, ref: Mapping[Quantity, Any], status: str,
             message: str, y_nlp: NDArray | None) -> tuple[str, str, float, NDArray | None]:
    """Check a solution evaluated directly: status, message, objective and y there."""
    value, _, missing = _numeric_objective(study, state, ref)
    y, _ = _y_vector(study, state)
    if status == "success" and missing:
        status, message = "branch_changed", f"missing at the solution: {', '.join(missing)}"
    if status == "success" and y_nlp is not None and y is not None:
        prob = _problem(study)
        bad = [f"{label} is {a:.6g} in the NLP but {b:.6g} at the solution"
               for label, a, b in zip(prob.y_labels, y_nlp, y)
               if abs(a - b) > 1e-6 * max(1.0, abs(b))]
        if bad:
            status, message = "branch_changed", "; ".join(bad)
    if status == "success":
        miss = _misses(study, state.q, ref)
        if miss:
            status = "target_not_met"
            message = f"minimum found (objective {value:.3g}), but " + "; ".join(miss)
    return status, message, value, y


def _finish(study: Study, method: str, status: str, message: str, x: NDArray,
            x0: NDArray, iterations: int, evaluations: dict[str, int], solve_time: float,
            violation: float, y_nlp: NDArray | None = None, state: _State | None = None,
            checked: tuple[str, str, float, NDArray | None] | None = None,
            note: str = "") -> DesignResult:
    """Check a solution, evaluate it directly and fill in a result.

    ``state`` and ``checked`` (the output of :func:`_verdict`) are given when
    the solution has been evaluated and checked already; ``note`` is added to
    the message.
    """
    state = _state(study, x) if state is None else state
    ref = _reference_values(study)
    if checked is None:
        checked = _verdict(study, state, ref, status, message, y_nlp)
    status, message, value, y = checked
    weave, capsize = _speeds_of(state)
    gradient = hessian = None
    if y is not None:
        gradient, hessian = _reduced_or_none(study, x, y, ref)
    vals, flat, cond = _conditioning(study, hessian)
    return DesignResult(study.name, method, status, message + note,
                        _all_variables(study, x),
                        dict(zip(study.keys, (float(a) for a in x0))), value, iterations,
                        evaluations, solve_time, violation, weave, capsize,
                        _quantity_table(study, state, ref), state.parameters, gradient,
                        hessian, vals, flat, cond)


@dataclass
class _Newton:
    """The outcome of Newton's method on a study's square system."""

    converged: bool
    message: str
    w: NDArray  #: the last iterate, [x; y] in the variables' own units
    iterations: int
    calls: int  #: evaluations of the residuals with their Jacobian
    seconds: float
    violation: float  #: largest defining-equation or branch-condition violation
    g_scale: NDArray | None  #: None if G_y is singular at the start


def _solve_square(prob: _Problem, w0: NDArray, r: Sequence[float], tol: float,
                  max_iter: int) -> _Newton:
    """Newton's method with backtracking on ``R(w) = [G; residuals; equalities] = 0``.

    Every call of ``prob.square`` evaluates the residuals and their exact
    Jacobian at one point; a trial step is evaluated only if it stays within
    the bounds. The defining equations ``G`` are scaled by their derivative
    with respect to their variable at the start (as for IPOPT), so that every
    residual is in the units of a quantity; Newton's steps do not depend on
    this scaling, the merit ``|R|**2`` and the test ``max |R| <= tol`` do.
    """
    fn = prob.square
    assert fn is not None
    lo, hi = prob.w_lower, prob.w_upper
    n_x, n_y = prob.n_x, prob.n_y
    m = w0.size
    ref = np.asarray(r, dtype=float)
    n_eq = len(prob.study.constraints)

    def call(w: NDArray) -> tuple[NDArray, NDArray, NDArray]:
        out = fn(np.concatenate([w, ref])).full().ravel()
        return out[:m], out[m:m + m * m].reshape(m, m, order="F"), out[m + m * m:]

    t0 = time.perf_counter()
    R, J, B = call(w0)
    calls, iterations = 1, 0
    row = np.abs(J[:n_y, n_x:]).max(axis=1) if n_y else np.zeros(0)
    if not np.all(np.isfinite(row)) or np.any(row == 0):
        return _Newton(False, "singular at the start", w0, 0, calls,
                       time.perf_counter() - t0, math.inf, None)
    scale = np.ones(m)
    scale[:n_y] = 1.0 / row
    w = w0
    sR = R * scale
    merit = float(sR @ sR)
    message = ""
    while True:
        if not math.isfinite(merit):  # (a Jacobian that is not finite: the step is not)
            message = "a residual is not finite"
            break
        if np.max(np.abs(sR)) <= tol:
            if B.size and np.min(B) < OMEGA2_MIN:
                message = (f"converged where a weave frequency is not real "
                           f"(a1/a3 = {np.min(B):.3g})")
                break
            violation = float(max(np.max(np.abs(sR[:n_y]), initial=0.0),
                                  np.max(np.abs(sR[m - n_eq:]), initial=0.0) if n_eq else 0.0))
            return _Newton(True, f"converged in {iterations} iterations", w, iterations,
                           calls, time.perf_counter() - t0, violation, scale[:n_y])
        if iterations >= max_iter:
            message = f"no convergence in {iterations} iterations"
            break
        try:
            step = np.linalg.solve(J, -R)
        except np.linalg.LinAlgError:
            message = "the Jacobian is singular"
            break
        if not np.all(np.isfinite(step)):
            message = "the Jacobian is singular or not finite"
            break
        alpha = 1.0
        for _ in range(SQUARE_MAX_HALVINGS + 1):
            trial = w + alpha * step
            if np.all(trial >= lo) and np.all(trial <= hi):
                Rt, Jt, Bt = call(trial)
                calls += 1
                sRt = Rt * scale
                mt = float(sRt @ sRt)
                if mt <= (1.0 - 2e-4 * alpha) * merit:  # Armijo on |R|**2 / 2
                    break
            alpha *= 0.5
        else:
            message = (f"no step along Newton's direction decreases the residuals "
                       f"within the bounds (iteration {iterations + 1})")
            break
        w, R, J, B, sR, merit = trial, Rt, Jt, Bt, sRt, mt
        iterations += 1
    return _Newton(False, message, w, iterations, calls, time.perf_counter() - t0,
                   math.inf, scale[:n_y])


def run_study(study: Study, start: Mapping[str, float] | None = None,
              options: Mapping[str, Any] | None = None, *,
              method: str = "auto") -> DesignResult:
    """Solve a design study with exact first and second derivatives.

    The unknowns are the free design variables and, for each configuration,
    the weave and capsize speeds and eigenvalues the study uses, tied to the
    design by the equations that define them (``H(p(x), v) = 0`` for a weave
    speed, ``a0(p(x), v) = 0`` for a capsize speed, ``P(s, v) = 0`` for an
    eigenvalue, each divided by its derivative with respect to its variable
    at the start), with ``a1 / a3 >=`` :data:`OMEGA2_MIN` at each weave
    speed. The auxiliary variables start at the values computed at the start
    design.

    *Square system* (:data:`METHOD_SQUARE`): when the objective is a sum of
    squared residuals (``weave_match``, ``target``, ``eigenvalue_match``
    terms; no ``minimize`` or ``maximize``), the study has no inequality
    constraints, and the residuals and equality constraints are as many as
    the free variables, an exact match solves the square system
    ``[G; residuals; equalities] = 0`` in all unknowns. It is solved first,
    by Newton's method with the exact Jacobian and a backtracking line search
    within the bounds, to ``max |residual| <=`` the IPOPT option ``tol``
    within ``min(max_iter,`` :data:`SQUARE_MAX_ITER` ``)`` iterations. Its
    solution is checked as IPOPT's is (branch, targets); if Newton's method
    fails or the check does (no exact match, e.g. a bound in the way, or
    another root), the study is solved as below, from the same start.

    *Least squares* (:data:`METHOD_LEAST_SQUARES`): IPOPT through CasADi's
    ``nlpsol``, minimizing the objective subject to the defining equations,
    the branch conditions and the study's constraints, with exact gradients,
    Jacobians and Hessians of the Lagrangian.

    The solvers are built once per study and kept with it.

    Parameters
    ----------
    study : Study
    start : mapping, optional
        Free-variable key -> start value, replacing the study's.
    options : mapping, optional
        IPOPT options, added to :data:`IPOPT_DEFAULTS` and the study's
        ``[solver]`` table; ``tol`` and ``max_iter`` apply to the square
        system too.
    method : {"auto", "least_squares"}, optional
        ``"auto"`` (default): the square system where the study is one,
        else (and after it fails) least squares; ``"least_squares"``: IPOPT
        on the least-squares problem only.

    Returns
    -------
    DesignResult
        ``method`` says which solve gave it; after a failed square-system
        solve the message says why and ``evaluations`` and ``solve_time``
        include that solve. Failures (no weave speed at the start, an
        unreachable target, an infeasible constraint, IPOPT giving up) are a
        status and a message.

    Raises
    ------
    ParameterError
        If ``start`` is outside the bounds or names an unknown variable, or
        ``method`` is unknown.

    Examples
    --------
    >>> r = run_study(load_study("midracer"))
    >>> r.method, r.status, r.objective < 1e-12
    ('square system (Newton)', 'success', True)
    >>> r.evaluations
    {'n_call_residuals_and_jacobian': 5}
    >>> ls = run_study(load_study("midracer"), method="least_squares")
    >>> ls.method, ls.status
    ('least squares (IPOPT)', 'success')
    >>> all(abs(ls.variables[k] - v) < 1e-8 * abs(v) for k, v in r.variables.items())
    True
    """
    if method not in ("auto", "least_squares"):
        raise ParameterError(f"method = {method!r}: choose 'auto' (square system where "
                             f"possible, else least squares) or 'least_squares'")
    x0 = _design_vector(study, start)
    for k, v in enumerate(study.variables):
        if not v.lower <= x0[k] <= v.upper:
            raise ParameterError(
                f"start {v.key} = {x0[k]:g} {v.unit} is outside its bounds "
                f"[{v.lower:g}, {v.upper:g}]")
    opts = {**IPOPT_DEFAULTS, **study.solver, **(options or {})}
    prob = _problem(study)
    square = prob.square is not None and method == "auto"
    tried = METHOD_SQUARE if square else METHOD_LEAST_SQUARES
    state = _state(study, x0)
    ref = _reference_values(study)
    y0, missing = _y_vector(study, state)
    missing = _missing_reference(study, ref) + missing
    if missing:
        return _failed(study, x0, "undefined_at_start",
                       f"missing at the start design: {', '.join(missing)}", tried)
    assert y0 is not None
    r = _ref_vector(study, ref)
    singular = ("a critical speed or eigenvalue is singular at the start design "
                "(a double eigenvalue?)")

    newton: _Newton | None = None
    note = ""
    g_scale: NDArray | None = None
    if square:
        newton = _solve_square(prob, np.concatenate([x0, y0]), r, float(opts["tol"]),
                               min(int(opts["max_iter"]), SQUARE_MAX_ITER))
        if newton.g_scale is None:
            return _failed(study, x0, "undefined_at_start", singular, tried)
        g_scale = newton.g_scale
        counts = {SQUARE_CALLS: newton.calls}
        if newton.converged:
            x = newton.w[:prob.n_x]
            sol_state = _state(study, x)
            checked = _verdict(study, sol_state, ref, "success", f"Newton: {newton.message}",
                               newton.w[prob.n_x:])
            if checked[0] == "success":
                return _finish(study, METHOD_SQUARE, "success", "", x, x0,
                               newton.iterations, counts, newton.seconds, newton.violation,
                               state=sol_state, checked=checked)
            note = (f"; the square system was tried first: Newton's method converged "
                    f"in {newton.iterations} iterations ({newton.calls} calls), but "
                    f"{checked[0]}: {checked[1]}")
        else:
            note = (f"; the square system was tried first: Newton's method gave up, "
                    f"{newton.message} ({newton.calls} calls)")

    if g_scale is None:
        Gy = np.asarray(prob.jac_G_y(x0, y0))
        row = np.abs(Gy).max(axis=1) if prob.n_y else np.zeros(0)
        if np.any(~np.isfinite(row)) or np.any(row == 0):
            return _failed(study, x0, "undefined_at_start", singular, tried)
        g_scale = 1.0 / row
    x_scale = prob.x_scale
    lbx, ubx, lbg, ubg = prob.lbx, prob.ubx, prob.lbg, prob.ubg
    p = np.concatenate([x_scale, g_scale, r])
    z0 = np.concatenate([x0 / x_scale, y0])
    earlier = newton.seconds if newton is not None else 0.0
    try:
        solver = prob.solver(opts)
        t0 = time.perf_counter()
        sol = solver(x0=z0, p=p, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
        elapsed = time.perf_counter() - t0 + earlier
    except RuntimeError as err:
        return _failed(study, x0, "solver_error", f"IPOPT failed: {err}{note}",
                       METHOD_LEAST_SQUARES)
    stats = solver.stats()
    z = np.asarray(sol["x"]).ravel()
    g = np.asarray(sol["g"]).ravel()
    violation = float(max(0.0, np.max(lbg - g, initial=0.0), np.max(g - ubg, initial=0.0),
                          np.max(lbx - z, initial=0.0), np.max(z - ubx, initial=0.0)))
    raw = stats.get("return_status", "unknown")
    status = IPOPT_STATUS.get(raw, raw.lower())
    message = f"IPOPT: {raw}"
    counts = {k: int(stats.get(k, 0)) for k in (
        "n_call_nlp_f", "n_call_nlp_g", "n_call_nlp_grad_f", "n_call_nlp_jac_g",
        "n_call_nlp_hess_l")}
    if newton is not None:
        counts[SQUARE_CALLS] = newton.calls
    x = z[:prob.n_x] * x_scale
    if not np.all(np.isfinite(x)):
        return _failed(study, x0, status if status != "success" else "invalid_number",
                       message + note, METHOD_LEAST_SQUARES)
    return _finish(study, METHOD_LEAST_SQUARES, status, message, x, x0,
                   int(stats.get("iter_count", 0)), counts, elapsed, violation,
                   z[prob.n_x:], note=note)


def _y_lower(key: tuple) -> float:
    return 1e-2 if key[0] in ("weave_speed", "capsize_speed") else -np.inf


def _y_upper(key: tuple) -> float:
    from bikecore.speeds import MAX_SPEED

    return MAX_SPEED if key[0] in ("weave_speed", "capsize_speed") else np.inf


def _failed(study: Study, x0: NDArray, status: str, message: str,
            method: str = METHOD_LEAST_SQUARES) -> DesignResult:
    state = _state(study, x0)
    weave, capsize = _speeds_of(state)
    ref = _reference_values(study)
    value, _, _ = _numeric_objective(study, state, ref)
    start = dict(zip(study.keys, (float(a) for a in x0)))
    return DesignResult(study.name, method, status, message, _all_variables(study, x0),
                        start, value, 0, {}, 0.0, math.nan, weave, capsize,
                        _quantity_table(study, state, ref), state.parameters)


def nelder_mead(study: Study, start: Mapping[str, float] | None = None, *,
                xatol: float = 1e-4, fatol: float = 1e-4,
                maxfev: int | None = None) -> DesignResult:
    """Solve a study with Nelder-Mead, as the paper did with ``fminsearch``.

    ``scipy.optimize.minimize(method="Nelder-Mead")`` on the objective
    computed directly (critical speeds by :func:`bikecore.speeds.critical_speeds`),
    within the variables' bounds, from the same start as :func:`run_study`.
    Where a quantity does not exist the objective is :data:`UNDEFINED_PENALTY`.
    The study's constraints are not imposed (a study with constraints is
    refused).

    Parameters
    ----------
    study : Study
    start : mapping, optional
        Free-variable key -> start value, replacing the study's.
    xatol, fatol : float, optional
        Absolute tolerances on the simplex's size (variable units) and
        objective spread; the defaults are ``fminsearch``'s ``TolX`` and
        ``TolFun``, 1e-4.
    maxfev : int, optional
        Largest number of evaluations; default 200 per variable, as
        ``fminsearch``.

    Returns
    -------
    DesignResult
        With ``evaluations = {"n_call_f": ...}``; the conditioning fields are
        computed at the solution from the exact reduced Hessian.

    Raises
    ------
    ParameterError
        If ``start`` is wrong, or the study has constraints.
    """
    from scipy.optimize import minimize

    if study.constraints:
        raise ParameterError(
            f"study {study.name} has {len(study.constraints)} constraints: "
            f"nelder_mead solves unconstrained studies (bounds only)")
    x0 = _design_vector(study, start)
    ref = _reference_values(study)
    calls = 0

    def f(x: NDArray) -> float:
        nonlocal calls
        calls += 1
        value = _numeric_objective(study, _state(study, x), ref)[0]
        return value if math.isfinite(value) else UNDEFINED_PENALTY

    n = len(study.variables)
    bounds = [(v.lower, v.upper) for v in study.variables]
    t0 = time.perf_counter()
    res = minimize(f, x0, method="Nelder-Mead", bounds=bounds,
                   options={"xatol": xatol, "fatol": fatol,
                            "maxfev": maxfev or 200 * n, "maxiter": 10 ** 6})
    elapsed = time.perf_counter() - t0
    if res.success:
        status = "success"
    elif "function evaluations" in res.message:
        status = "max_evaluations"
    elif "iterations" in res.message:
        status = "max_iterations"
    else:
        status = "solver_error"
    return _finish(study, METHOD_NELDER_MEAD, status, f"Nelder-Mead: {res.message}",
                   np.asarray(res.x, dtype=float), x0, int(res.nit), {"n_call_f": calls},
                   elapsed, 0.0)


# --------------------------------------------------------------------------
# Families of designs
# --------------------------------------------------------------------------

@dataclass(frozen=True)
class Crossing:
    """A design at which two configurations both meet their weave targets."""

    configurations: tuple[str, str]
    variables: dict[str, float]
    objective: float


@dataclass(frozen=True)
class WeaveCurves:
    """For a two-variable study, the designs meeting each weave target.

    Attributes
    ----------
    keys : (str, str)
        The free variables: ``keys[0]`` on the grid, ``keys[1]`` solved for.
    grid : numpy.ndarray
        Values of the first variable.
    curves : dict
        Configuration -> values of the second variable at which its weave
        speed equals its target (NaN where there is none), shape of ``grid``.
    targets : dict
        Configuration -> its weave-speed target, m/s.
    crossings : tuple of Crossing
        Where two curves cross: designs meeting both targets exactly.
    """

    keys: tuple[str, str]
    grid: NDArray[np.float64]
    curves: dict[str, NDArray[np.float64]]
    targets: dict[str, float]
    crossings: tuple[Crossing, ...]


@dataclass(frozen=True)
class ObjectiveMap:
    """The objective on a grid of two free variables; ``objective[j, i]`` at ``(x[i], y[j])``."""

    keys: tuple[str, str]
    x: NDArray[np.float64]
    y: NDArray[np.float64]
    objective: NDArray[np.float64]


def _two_variables(study: Study, what: str) -> tuple[Variable, Variable]:
    if len(study.variables) != 2:
        raise ParameterError(
            f"{what} needs a study with two free variables; study {study.name} "
            f"has {len(study.variables)}: {', '.join(study.keys)}")
    return study.variables[0], study.variables[1]


def _weave_targets(study: Study) -> dict[str, float]:
    ref = _reference_values(study)
    out: dict[str, float] = {}
    for t in study.objective:
        if t.term == "weave_match":
            value = t.value if t.value is not None else ref[Quantity("weave_speed", None)]
            for c in t.configurations:
                out.setdefault(c, value)
        elif t.term == "target" and t.quantity is not None \
                and t.quantity.kind == "weave_speed":
            value = t.value if t.value is not None else ref[t.quantity.of(None)]
            out.setdefault(cast(str, t.quantity.configuration), value)
    return {c: v for c, v in out.items() if v is not None}


def _default_grid(v: Variable, n: int) -> NDArray:
    lo = v.lower if math.isfinite(v.lower) else v.start - 0.2 * v.scale
    hi = v.upper if math.isfinite(v.upper) else v.start + 0.2 * v.scale
    return np.linspace(lo, hi, n)


def _weave_and_slope(study: Study, cfg: str, x: NDArray) -> tuple[float | None, NDArray]:
    """Weave speed of ``cfg`` at design x and its exact gradient dv/dx."""
    from bikecore.speeds import critical_speeds

    v = critical_speeds(_config_vector(study, cfg, x)).weave
    if v is None:
        return None, np.full(len(x), np.nan)
    _, hx, hv = (np.asarray(a) for a in _problem(study).weave_jac[cfg](x, v))
    return v, -hx.ravel() / hv.item()


def _solve_second(study: Study, cfg: str, target: float, x1: float, guess: float,
                  span: float) -> float | None:
    """Newton on weave(x1, x2) - target = 0 for x2, from ``guess``."""
    x2 = guess
    for _ in range(40):
        v, slope = _weave_and_slope(study, cfg, np.array([x1, x2]))
        if v is None or not math.isfinite(slope[1]) or slope[1] == 0:
            return None
        step = (v - target) / slope[1]
        step = max(-0.1 * span, min(0.1 * span, step))
        x2 -= step
        if abs(v - target) < 1e-11 and abs(step) < 1e-10 * span:
            return x2
    return None


def weave_curves(study: Study, grid: ArrayLike | None = None, n: int = 41) -> WeaveCurves:
    """Trace, for a two-variable study, the designs meeting each weave target.

    For each configuration with a weave-speed target (from a
    ``weave_match`` term, or a ``target`` on its ``weave_speed``) and each
    value of the first free variable on ``grid``, the second is found by
    Newton's method on ``weave(x1, x2) - target = 0`` with the exact
    derivative ``dv/dx2 = -H_x2 / H_v``, starting from the neighbouring
    solution extrapolated along the curve's tangent (continuation), outward
    from the study's start. Where two curves cross, the crossing is refined
    by Newton's method on both targets at once: there both targets are met.

    Parameters
    ----------
    study : Study
        With exactly two free variables (e.g. head angle and trail).
    grid : array_like, optional
        Values of the first variable; default ``n`` values across its bounds.
    n : int, optional
        Grid size when ``grid`` is not given.

    Returns
    -------
    WeaveCurves

    Raises
    ------
    ParameterError
        If the study does not have two free variables or no weave target.
    """
    v1, v2 = _two_variables(study, "weave_curves")
    targets = _weave_targets(study)
    if not targets:
        raise ParameterError(
            f"study {study.name} has no weave-speed target: weave_curves needs a "
            f"weave_match term or a target on a weave_speed")
    xs = np.asarray(_default_grid(v1, n) if grid is None else grid, dtype=float)
    span = (v2.upper - v2.lower) if math.isfinite(v2.upper - v2.lower) else v2.scale
    curves: dict[str, NDArray] = {}
    for cfg, target in targets.items():
        ys = np.full(xs.shape, np.nan)
        first = int(np.argmin(np.abs(xs - v1.start)))
        seed = _solve_second(study, cfg, target, xs[first], v2.start, span)
        if seed is None:
            curves[cfg] = ys
            continue
        ys[first] = seed
        for order in (range(first + 1, xs.size), range(first - 1, -1, -1)):
            last_x, last_y = xs[first], seed
            for i in order:
                _, slope = _weave_and_slope(study, cfg, np.array([last_x, last_y]))
                tangent = -slope[0] / slope[1] if slope[1] else 0.0
                guess = last_y + tangent * (xs[i] - last_x)
                found = _solve_second(study, cfg, target, xs[i], guess, span)
                if found is None:
                    found = _solve_second(study, cfg, target, xs[i], last_y, span)
                if found is not None:
                    ys[i] = found
                    last_x, last_y = xs[i], found
        curves[cfg] = ys
    crossings = _crossings(study, xs, curves, targets)
    return WeaveCurves((v1.key, v2.key), xs, curves, targets, tuple(crossings))


def _crossings(study: Study, xs: NDArray, curves: Mapping[str, NDArray],
               targets: Mapping[str, float]) -> list[Crossing]:
    out: list[Crossing] = []
    names = list(curves)
    for a_i, a in enumerate(names):
        for b in names[a_i + 1:]:
            d = curves[a] - curves[b]
            for i in range(xs.size - 1):
                if not (np.isfinite(d[i]) and np.isfinite(d[i + 1])) or d[i] * d[i + 1] > 0:
                    continue
                t = d[i] / (d[i] - d[i + 1]) if d[i] != d[i + 1] else 0.0
                x = np.array([xs[i] + t * (xs[i + 1] - xs[i]),
                              curves[a][i] + t * (curves[a][i + 1] - curves[a][i])])
                found = _newton_two(study, (a, b), targets, x)
                if found is not None and not any(
                        np.allclose(found, list(c.variables.values()), rtol=1e-9, atol=1e-12)
                        and set(c.configurations) == {a, b} for c in out):
                    value = evaluate(study, dict(zip(study.keys, found)),
                                     derivatives=False).objective
                    out.append(Crossing((a, b), dict(zip(study.keys, (float(v) for v in found))),
                                        value))
    return out


def _newton_two(study: Study, cfgs: tuple[str, str], targets: Mapping[str, float],
                x: NDArray) -> NDArray | None:
    for _ in range(40):
        rows, res = [], []
        for c in cfgs:
            v, slope = _weave_and_slope(study, c, x)
            if v is None:
                return None
            rows.append(slope)
            res.append(v - targets[c])
        try:
            step = np.linalg.solve(np.array(rows), np.array(res))
        except np.linalg.LinAlgError:
            return None
        x = x - step
        small = np.all(np.abs(step) < 1e-10 * np.maximum(1, np.abs(x)))
        if max(abs(r) for r in res) < 1e-12 and small:
            return x
    return None


def objective_map(study: Study, x: ArrayLike | None = None, y: ArrayLike | None = None,
                  n: int = 31) -> ObjectiveMap:
    """The objective of a two-variable study on a grid, computed directly.

    Parameters
    ----------
    study : Study
        With exactly two free variables.
    x, y : array_like, optional
        Values of the first and second variable; default ``n`` values across
        each one's bounds.
    n : int, optional
        Grid size where ``x`` or ``y`` is not given.

    Returns
    -------
    ObjectiveMap
        NaN where the objective is undefined (for example no weave speed).
    """
    v1, v2 = _two_variables(study, "objective_map")
    xs = np.asarray(_default_grid(v1, n) if x is None else x, dtype=float)
    ys = np.asarray(_default_grid(v2, n) if y is None else y, dtype=float)
    ref = _reference_values(study)
    J = np.full((ys.size, xs.size), np.nan)
    for j, b in enumerate(ys):
        for i, a in enumerate(xs):
            J[j, i] = _numeric_objective(study, _state(study, np.array([a, b])), ref)[0]
    return ObjectiveMap((v1.key, v2.key), xs, ys, J)


def design_figure(study: Study, curves: WeaveCurves | None = None,
                  objective: ObjectiveMap | None = None,
                  result: DesignResult | None = None, ax: Any = None) -> Any:
    """Draw a two-variable study: objective map, weave curves, optimum, designs.

    The objective is shown as filled contours of ``log10(J)``; each
    configuration's curve of designs meeting its weave target is drawn on
    top, crossings marked with circles, the optimum ``result`` (if given)
    with a star, and each of the study's named designs (the paper's,
    72 deg and 0.049 m for the Midracer) with a cross.

    Parameters
    ----------
    study : Study
        With exactly two free variables.
    curves : WeaveCurves, optional
        Default :func:`weave_curves` of the study.
    objective : ObjectiveMap, optional
        Default :func:`objective_map` of the study.
    result : DesignResult, optional
        An optimum to mark.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into; default a new figure (Agg canvas, no pyplot).

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.patches import Rectangle

    from bikecore.plots import _new_axes

    v1, v2 = _two_variables(study, "design_figure")
    curves = weave_curves(study) if curves is None else curves
    objective = objective_map(study) if objective is None else objective
    fig, ax = _new_axes(ax, (6.4, 4.8))
    J = np.asarray(objective.objective, dtype=float)
    finite = J[np.isfinite(J)]
    if finite.size:
        floor = max(float(finite.min()), 1e-12 * max(float(finite.max()), 1e-300))
        logJ = np.log10(np.clip(J, floor, None))
        levels = np.linspace(np.nanmin(logJ), np.nanmax(logJ), 21)
        if levels[-1] > levels[0]:
            filled = ax.contourf(objective.x, objective.y, logJ, levels=levels,
                                 cmap="viridis")
            ax.contour(objective.x, objective.y, logJ, levels=levels[::2],
                       colors="white", linewidths=0.4, alpha=0.6)
            bar = fig.colorbar(filled, ax=ax)
            bar.set_label("log10 objective")
    if not np.all(np.isfinite(J)):
        ax.set_facecolor(_UNDEFINED_COLOR)
        ax.add_patch(Rectangle((0, 0), 0, 0, color=_UNDEFINED_COLOR,
                               label="objective undefined (no weave speed)"))
    for k, (cfg, ys) in enumerate(curves.curves.items()):
        ax.plot(curves.grid, ys, color=_CURVE_COLORS[k % len(_CURVE_COLORS)],
                ls=("solid", "dashed", "dotted")[k % 3], lw=1.8,
                label=f"{cfg}: weave speed {curves.targets[cfg]:.3f} m/s")
    for k, c in enumerate(curves.crossings):
        a, b = (c.variables[key] for key in curves.keys)
        ax.plot(a, b, "o", mfc="none", mec="black", ms=10, mew=1.5,
                label="curves cross: weave targets met" if k == 0 else None)
    if result is not None:
        ax.plot(result.variables[v1.key], result.variables[v2.key], "*", color="gold",
                mec="black", ms=16, label=f"optimum ({result.method}), J = {result.objective:.1e}")
    for name, design in study.designs.items():
        a = design.get(v1.key, v1.start)
        b = design.get(v2.key, v2.start)
        ax.plot(a, b, "X", color="black", mec="white", ms=11,
                label=f"{name}: {a:g} {v1.unit}, {b:g} {v2.unit}")
    ax.set_xlim(objective.x[0], objective.x[-1])
    ax.set_ylim(objective.y[0], objective.y[-1])
    ax.set_xlabel(f"{v1.key} ({v1.unit})")
    ax.set_ylabel(f"{v2.key} ({v2.unit})")
    ax.set_title(study.title, fontsize="medium")
    ax.legend(loc="best", fontsize="small", framealpha=0.8)
    return fig


__all__ = [
    "DESIGN_ALIASES", "QUANTITIES", "TERMS", "EIGENVALUE_MODES", "OMEGA2_MIN",
    "TARGET_TOLERANCE", "IPOPT_DEFAULTS", "IPOPT_STATUS", "UNDEFINED_PENALTY",
    "METHOD_SQUARE", "METHOD_LEAST_SQUARES", "METHOD_NELDER_MEAD", "SQUARE_MAX_ITER",
    "SQUARE_MAX_HALVINGS", "SQUARE_CALLS",
    "Variable", "Coupling", "Quantity", "Term", "Constraint", "Study",
    "Evaluation", "DesignResult", "Crossing", "WeaveCurves", "ObjectiveMap",
    "list_studies", "load_study", "study_from_dict", "design_parameters",
    "evaluate", "run_study", "nelder_mead", "weave_curves", "objective_map",
    "design_figure",
]
