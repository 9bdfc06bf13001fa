"""The description of a design study: frozen dataclasses, nothing computed.

A study (:class:`Study`) has configurations (named bicycles, each a set of
the 26 benchmark parameters), free design variables (:class:`Variable`),
couplings (:class:`Coupling`), objective terms (:mod:`bikecore.design.terms`)
and constraints (:class:`Constraint`) on quantities (:class:`Quantity`) such
as a configuration's weave speed. Everything built from a study (its CasADi
problem, the reference bicycle's values) is kept outside it, in
:mod:`bikecore.design.cache`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from bikecore.design.variables import unit

if TYPE_CHECKING:
    from bikecore.design.terms.base import Term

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
    "hqm_peak": "1",
    "hqm_peak_frequency": "rad/s",
    "closed_loop_real": "1/s",
    "steer_gain": "N m/rad",
    "roll_rate_gain": "s",
    "roll_gain": "1/s",
    "heading_gain": "1",
    "lateral_gain": "rad/m",
}

#: Quantities of a configuration with a rider in the loop at a speed
#: (:mod:`bikecore.handling`): the peak handling quality metric, its
#: frequency, the real part of the closed loop's least stable pole and the
#: rider's five gains.
HANDLING_QUANTITIES: tuple[str, ...] = (
    "hqm_peak", "hqm_peak_frequency", "closed_loop_real", "steer_gain", "roll_rate_gain",
    "roll_gain", "heading_gain", "lateral_gain")

#: Modes whose eigenvalues can be chosen (labels of :func:`bikecore.eig.modes`).
EIGENVALUE_MODES: tuple[str, ...] = ("weave", "capsize", "caster")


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
        return unit(self.name)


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
    is given for the eigenvalue and handling kinds, ``mode`` (one of
    :data:`EIGENVALUE_MODES`) for the eigenvalue kinds only. An eigenvalue of
    a mode is its member with the largest imaginary part (the weave pair's
    upper member), ties broken by the largest real part.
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
        if self.mode is None:
            return f"{who}.{self.kind}[at {self.speed:g} m/s]"
        return f"{who}.{self.kind}[{self.mode} at {self.speed:g} m/s]"

    def of(self, configuration: str | None) -> Quantity:
        """The same quantity of another configuration (``None``: reference)."""
        return Quantity(self.kind, configuration, self.speed, self.mode)


@dataclass(frozen=True)
class Constraint:
    """``lower <= quantity <= upper`` (equal bounds for an equality)."""

    quantity: Quantity
    lower: float
    upper: float


@dataclass(frozen=True, eq=False)
class Study:
    """A design problem; build it with :func:`~bikecore.design.load_study`.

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
        The objective terms (:mod:`bikecore.design.terms`); the objective is
        their sum.
    constraints : tuple of Constraint
    designs : dict
        Named designs (e.g. ``"paper"``): free-variable key -> value.
    solver : dict
        IPOPT options (added to :data:`~bikecore.design.IPOPT_DEFAULTS`),
        checked against :data:`bikecore.design.solver_options.OPTIONS`.
    bicycles : dict
        Configuration name (and ``"reference"``) -> the bicycle it was
        built from, for reports.
    path : str or None
        The file it was read from.

    A study is a plain description: what is built from it (its CasADi
    problem and solvers) is cached apart, keyed by the study object
    (:mod:`bikecore.design.cache`). Treat it as read-only; for a changed
    study build a new one (``dataclasses.replace`` is fine).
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

    @property
    def keys(self) -> tuple[str, ...]:
        """Keys of the free variables, ``"<configuration>.<name>"``."""
        return tuple(v.key for v in self.variables)

    @property
    def start(self) -> dict[str, float]:
        """The start design: free-variable key -> value."""
        return {v.key: v.start for v in self.variables}
