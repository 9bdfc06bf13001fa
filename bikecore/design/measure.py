"""Quantities of a design computed directly: critical speeds and eigenvalues.

The numbers a study's objective and constraints use, from
:func:`bikecore.speeds.critical_speeds` and :func:`bikecore.eig.modes`, for
each configuration at a design (:class:`State`) and for the reference
bicycle (:func:`reference_values`), with :func:`needs`, which quantities a
study uses.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, cast

from numpy.typing import NDArray

from bikecore.design.cache import per_study
from bikecore.design.designs import config_vector
from bikecore.design.study import Quantity, Study
from bikecore.model import PARAMETERS, parameter_vector

if TYPE_CHECKING:
    from bikecore.design.terms.base import Term


@dataclass(frozen=True)
class Needs:
    """Which quantities a study uses: per configuration, and of the reference."""

    weave: tuple[str, ...]
    capsize: tuple[str, ...]
    eigen: tuple[tuple[str, float, str], ...]  # (configuration, speed, mode)
    reference: tuple[Quantity, ...]


def used_quantities(study: Study) -> list[Quantity]:
    """The configurations' quantities the objective and constraints use."""
    qs = [q for t in study.objective for q in t.quantities()]
    return qs + [c.quantity for c in study.constraints]


@per_study
def needs(study: Study) -> Needs:
    """The quantities a study uses (cached per study)."""
    return needs_of(study.objective, [c.quantity for c in study.constraints])


def needs_of(objective: Sequence[Term], constrained: Sequence[Quantity]) -> Needs:
    """The quantities objective terms and constraints (their quantities) use."""
    weave: dict[Any, None] = {}
    capsize: dict[Any, None] = {}
    eigen: dict[Any, None] = {}
    for q in [q for t in objective for q in t.quantities()] + list(constrained):
        if q.kind in ("weave_speed", "weave_frequency", "stable_range_width"):
            weave[q.configuration] = None
        if q.kind in ("capsize_speed", "stable_range_width"):
            capsize[q.configuration] = None
        if q.kind.startswith("eigenvalue"):
            eigen[(q.configuration, q.speed, q.mode)] = None
    ref = tuple(dict.fromkeys(q for t in objective for q in t.reference_quantities()))
    return Needs(tuple(weave), tuple(capsize), tuple(eigen), ref)


def pick_eigenvalue(values: NDArray, labels: NDArray, mode: str) -> complex | None:
    """A mode's eigenvalue: its member with the largest imaginary, then real, part."""
    chosen = values[labels == mode]
    if chosen.size == 0:
        return None
    return complex(max(chosen, key=lambda s: (round(s.imag, 12), s.real)))


def measure(vec: NDArray, weave: bool, capsize: bool,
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
            out[("eigenvalue", s, mode)] = pick_eigenvalue(m.eigenvalues[k], m.labels[k], mode)
    return out


def lookup(values: Mapping[tuple, Any], q: Quantity) -> Any:
    """Quantity ``q`` from the output of :func:`measure`."""
    if q.kind.startswith("eigenvalue"):
        s = values.get(("eigenvalue", q.speed, q.mode))
        if s is None:
            return None
        return {"eigenvalue": s, "eigenvalue_real": s.real, "eigenvalue_imag": s.imag}[q.kind]
    return values.get((q.kind,))


@per_study
def reference_values(study: Study) -> dict[Quantity, Any]:
    """The reference bicycle's quantities the objective uses (cached per study)."""
    need = needs(study)
    if not need.reference:
        return {}
    assert study.reference is not None
    vec = parameter_vector(study.reference)
    eig = [(q.speed, q.mode) for q in need.reference if q.kind == "eigenvalue"]
    values = measure(vec, True, False, eig)
    return {q: lookup(values, q) for q in need.reference}


def reference_vector(study: Study, ref: Mapping[Quantity, Any]) -> list[float]:
    """The reference's values as the NLP's parameters (eigenvalues as re, im)."""
    out: list[float] = []
    for q in needs(study).reference:
        v = ref[q]
        out += [v.real, v.imag] if q.kind == "eigenvalue" else [v]
    return out


def missing_reference(ref: Mapping[Quantity, Any]) -> list[str]:
    """Labels of the reference's quantities that do not exist."""
    return [q.label for q, v in ref.items() if v is None]


@dataclass
class State:
    """Quantities of a design computed directly (not by the NLP)."""

    x: NDArray
    parameters: dict[str, dict[str, float]]
    values: dict[str, dict[tuple, Any]]  # configuration -> measure output

    def q(self, quantity: Quantity) -> Any:
        """The value of a configuration's quantity (None where it does not exist)."""
        return lookup(self.values[cast(str, quantity.configuration)], quantity)

    def q_or_nan(self, missing: list[str]) -> Any:
        """A quantity function that gives NaN for, and records, missing quantities."""
        def q(quantity: Quantity) -> Any:
            v = self.q(quantity)
            if v is None:
                missing.append(quantity.label)
                return math.nan
            return v
        return q


def state(study: Study, x: NDArray) -> State:
    """Every quantity the study uses, at design ``x``."""
    need = needs(study)
    params, values = {}, {}
    for cfg in study.configurations:
        vec = config_vector(study, cfg, x)
        params[cfg] = dict(zip(PARAMETERS, (float(a) for a in vec)))
        eig = [(s, m) for c, s, m in need.eigen if c == cfg]
        values[cfg] = measure(vec, cfg in need.weave, cfg in need.capsize, eig)
    return State(x, params, values)
