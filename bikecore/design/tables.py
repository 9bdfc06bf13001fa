"""Reading the tables of a study file: keys, numbers, strings, lists, quantities.

Every check raises :class:`~bikecore.errors.FileFormatError` naming the
file (``where``), the entry, its value and what is allowed. The study file
reader (:mod:`bikecore.design.files`) and each objective term
(:mod:`bikecore.design.terms`) read their tables with these.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from bikecore.design.study import (
    EIGENVALUE_MODES,
    HANDLING_QUANTITIES,
    QUANTITIES,
    Quantity,
)
from bikecore.errors import FileFormatError
from bikecore.parameters.checks import show


def fail(where: str, message: str) -> FileFormatError:
    """The error for ``message`` about the study ``where``."""
    return FileFormatError(f"{where}: {message}")


def member(where: str, value: Any, allowed: Any, message: str) -> None:
    """Refuse ``value`` with ``message`` unless it is in ``allowed``."""
    if value not in allowed:
        raise fail(where, message)


def check_keys(where: str, entry: str, table: Any, allowed: Sequence[str]) -> None:
    """Refuse a ``table`` that is not a table or has keys outside ``allowed``."""
    if not isinstance(table, Mapping):
        raise fail(where, f"{entry} = {table!r} is a {type(table).__name__}: it "
                   f"must be a table of {', '.join(allowed)}")
    unknown = sorted(show(str(k))[1:-1] for k in table if k not in allowed)
    if unknown:  # a file may hold thousands: the first five are named
        listed = ", ".join(unknown[:5])
        if len(unknown) > 5:
            listed += f" and {len(unknown) - 5} more"
        raise fail(where, f"unknown key {listed} in {entry}: allowed "
                   f"keys are {', '.join(allowed)}")


def number(where: str, entry: str, value: Any, unit: str = "") -> float:
    """``value`` as a float (infinite allowed); refuse anything but a number."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise fail(where, f"{entry} = {value!r} is a {type(value).__name__}: it "
                   f"must be a number{f' ({unit})' if unit else ''}")
    return float(value)


def finite(where: str, entry: str, value: Any, unit: str = "") -> float:
    """``value`` as a finite float."""
    x = number(where, entry, value, unit)
    if not math.isfinite(x):
        raise fail(where, f"{entry} = {x}: it must be a finite number"
                   f"{f' ({unit})' if unit else ''}")
    return x


def string(where: str, entry: str, value: Any) -> str:
    """``value``, which must be a string."""
    if not isinstance(value, str):
        raise fail(where, f"{entry} = {value!r} is a {type(value).__name__}: it "
                   f"must be a string")
    return value


def configuration_list(where: str, entry: str, value: Any,
                       configurations: Mapping[str, Any]) -> tuple[str, ...]:
    """A list of configuration names; every configuration if ``value`` is None."""
    if value is None:
        return tuple(configurations)
    if isinstance(value, str) or not isinstance(value, Sequence) or not value:
        raise fail(where, f"{entry} = {value!r}: give a list of configuration names")
    for c in value:
        if c not in configurations:
            raise fail(where, f"{entry} names an unknown configuration {c!r}: "
                       f"configurations are {', '.join(configurations)}")
    return tuple(value)


def speeds(where: str, entry: str, value: Any) -> tuple[float, ...]:
    """Positive speeds (m/s): a list, or ``{start, stop, count}``."""
    if isinstance(value, Mapping):
        check_keys(where, entry, value, ("start", "stop", "count"))
        try:
            lo = finite(where, f"{entry}.start", value["start"], "m/s")
            hi = finite(where, f"{entry}.stop", value["stop"], "m/s")
            n = value["count"]
        except KeyError as err:
            raise fail(where, f"{entry} needs start, stop and count") from err
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            raise fail(where, f"{entry}.count = {n!r}: it must be a positive integer")
        out = tuple(float(s) for s in np.linspace(lo, hi, n))
    elif isinstance(value, Sequence) and not isinstance(value, str) and value:
        out = tuple(finite(where, f"{entry}[{k}]", s, "m/s") for k, s in enumerate(value))
    else:
        raise fail(where, f"{entry} = {value!r}: give a list of speeds (m/s) "
                   f"or {{start, stop, count}}")
    if min(out) <= 0:
        raise fail(where, f"{entry} has speed {min(out):g}: speeds must be "
                   f"positive (m/s)")
    return out


def _handling_quantity(where: str, entry: str, table: Mapping[str, Any], kind: str,
                       cfg: str) -> Quantity:
    if "speed" not in table:
        raise fail(where, f"{entry}: {kind} needs a speed (m/s), the rider's loops are "
                   f"closed at one speed")
    if "mode" in table:
        raise fail(where, f"{entry}.mode: only eigenvalue quantities take a mode, "
                   f"not {kind}")
    speed = finite(where, f"{entry}.speed", table["speed"], "m/s")
    if not speed > 0:
        raise fail(where, f"{entry}.speed = {speed:g}: {kind} needs a forward speed > 0 m/s")
    return Quantity(kind, cfg, speed)


def quantity(where: str, entry: str, table: Mapping[str, Any],
             configurations: Mapping[str, Any]) -> Quantity:
    """The quantity a table names: ``quantity``, ``configuration`` (``speed``, ``mode``).

    Eigenvalues take a speed and a mode, the handling quantities
    (:data:`~bikecore.design.study.HANDLING_QUANTITIES`) a speed.
    """
    kinds, cfgs = ", ".join(QUANTITIES), ", ".join(configurations)
    member(where, "quantity", table, f"{entry} has no quantity: choose one of {kinds}")
    kind = table["quantity"]
    member(where, kind, QUANTITIES, f"{entry}.quantity = {kind!r}: choose one of {kinds}")
    member(where, "configuration", table,
           f"{entry} has no configuration: choose one of {cfgs}")
    cfg = table["configuration"]
    member(where, cfg, configurations,
           f"{entry}.configuration = {cfg!r} is unknown: configurations are {cfgs}")
    if kind.startswith("eigenvalue"):
        if "speed" not in table:
            raise fail(where, f"{entry}: an eigenvalue needs a speed (m/s)")
        speed = finite(where, f"{entry}.speed", table["speed"], "m/s")
        mode = table.get("mode", "weave")
        if mode not in EIGENVALUE_MODES:
            raise fail(where, f"{entry}.mode = {mode!r}: choose one of "
                       f"{', '.join(EIGENVALUE_MODES)}")
        return Quantity(kind, cfg, speed, mode)
    if kind in HANDLING_QUANTITIES:
        return _handling_quantity(where, entry, table, kind, cfg)
    for key in ("speed", "mode"):
        if key in table:
            raise fail(where, f"{entry}.{key}: only eigenvalue quantities take "
                       f"a {key}, not {kind}")
    return Quantity(kind, cfg)
