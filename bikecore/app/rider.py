"""The rider in the paper's terms: mass and position, split out of body B by the library.

Measured, paper-style sets (:class:`bikecore.parameters.measured.MeasuredSet`,
Tables 1-3 of the Raptobike recumbent design study) give the rider as a body
of its own, combined with the rear frame into the benchmark body B of
Meijaard et al. (2007), doi:10.1098/rspa.2007.1857
(:meth:`~bikecore.parameters.measured.MeasuredSet.to_benchmark`). The page
shows the rider's mass and mass centre ``(x, y)``, ``x`` forward of the
rear contact point and ``y`` up, as those tables do. Changing one takes the
session's rider off body B (:meth:`MeasuredSet.from_benchmark` with
``rider=``, which leaves the rear frame), changes it, and combines rear frame
and new rider again (:meth:`MeasuredSet.to_benchmark`); only B's seven
parameters change. The rider's own moments and ``alpha_1`` are kept.

A set with no separate rider (the benchmark parameters' body B is rear
frame and rider together, which cannot be told apart) has a rider of 0 kg
at B's mass centre: giving it a mass adds a point mass (no moments of its
own) there, and its position then moves that mass. A rider of 0 kg is no
rider. Every value goes through the library's conversions, and its errors
(a rider heavier than B, a negative mass) are the library's messages.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from bikecore.app.session import RIDER_FIELDS
from bikecore.errors import ParameterError
from bikecore.parameters.measured import MeasuredSet
from bikecore.parameters.shipped import SHIPPED_MEASURED, shipped_measured

#: The rider's fields the page edits: name -> (label, unit, field of the rider table).
RIDER_TERMS: Mapping[str, tuple[str, str, str]] = {
    "rider_mass": ("rider mass", "kg", "mass"),
    "rider_x": ("rider x", "m", "x"),
    "rider_y": ("rider height y", "m", "y"),
}
#: Body B's benchmark parameters: what a change of the rider changes.
BODY_B = ("xB", "zB", "mB", "IBxx", "IByy", "IBzz", "IBxz")

Rider = dict[str, float]


def no_rider(values: Mapping[str, float]) -> Rider:
    """A rider of 0 kg (none) at body B's mass centre, a point mass."""
    return {"x": float(values["xB"]), "y": -float(values["zB"]), "mass": 0.0,
            "I11": 0.0, "I22": 0.0, "Izz": 0.0, "alpha_1": 0.0}


def shipped_rider(name: str, values: Mapping[str, float]) -> Rider:
    """The rider of shipped bicycle ``name``, if ``values`` has its body B; else none.

    The rider is the shipped measured set's (:data:`SHIPPED_MEASURED`); a set
    whose body B differs from that set's (or that has no rider) gets
    :func:`no_rider`.
    """
    if name in SHIPPED_MEASURED:
        measured = shipped_measured(name)
        rider = measured.get("rider")
        own = MeasuredSet.from_mapping(measured).to_benchmark()
        if rider is not None and all(own[n] == values[n] for n in BODY_B):
            return {k: float(v) for k, v in rider.items()}
    return no_rider(values)


def of_state(state: Mapping[str, Any]) -> Rider:
    """The session's rider, :func:`no_rider` where it keeps none (or a broken one)."""
    rider = state.get("rider")
    if isinstance(rider, Mapping) and all(isinstance(rider.get(k), int | float)
                                          for k in RIDER_FIELDS):
        return {k: float(rider[k]) for k in RIDER_FIELDS}
    return no_rider(state["values"])


def _measured(values: Mapping[str, float], rider: Rider) -> dict[str, Any]:
    """The measured set of ``values`` with ``rider`` split off (none if 0 kg)."""
    given = rider if rider["mass"] != 0 else None
    return MeasuredSet.from_benchmark(values, rider=given).to_dict()


def with_rider(values: Mapping[str, float], rider: Rider, term: str, value: float
               ) -> tuple[dict[str, float], Rider]:
    """The benchmark parameters and rider after rider field ``term`` is set to ``value``.

    Raises
    ------
    ParameterError
        The library's, if the rider does not fit (heavier than B, a negative
        mass, ...), or ``term`` is not one of :data:`RIDER_TERMS`.
    """
    if term not in RIDER_TERMS:
        raise ParameterError(f"unknown rider quantity {term!r}: choose one of "
                             f"{', '.join(RIDER_TERMS)}")
    new = {**rider, RIDER_TERMS[term][2]: float(value)}
    if rider["mass"] == 0 and new["mass"] == 0:
        return dict(values), new  # no rider before or after: B as it is, to the last bit
    measured = _measured(values, rider)
    measured.pop("rider", None)
    if new["mass"] != 0:
        measured["rider"] = new
    combined = MeasuredSet(**measured).to_benchmark()
    return {**values, **{n: combined[n] for n in BODY_B}}, new

