"""What BicycleParameters' two formats share: entries beyond the 26 parameters, checks.

BicycleParameters (github.com/moorepants/BicycleParameters) writes entries
that follow from the benchmark parameters (``IRzz = IRxx``, zero lateral
offsets and products of inertia, wheel centres; :data:`DERIVED`) and
entries the benchmark model does not use (the speed ``v``, a separately
measured handlebar and fork, a flywheel; :data:`IGNORED`). Both its text
and its YAML readers (:mod:`~bikecore.parameters.formats.txt`,
:mod:`~bikecore.parameters.formats.yaml`) keep them as extras
(:func:`split_entries`) and check the derived ones (:func:`check_derived`);
both read numbers with an optional ``+/-`` uncertainty
(:func:`split_plus_minus`, :data:`NUMBER`). Both writers check first that
they are given a set and, for YAML, writable text
(:func:`~bikecore.parameters.formats.check_set`,
:func:`~bikecore.parameters.formats.check_text`).
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from bikecore.errors import ParameterError
from bikecore.parameters.facts import PARAMETERS
from bikecore.parameters.parameter_set import ParameterSet
from bikecore.parameters.source import LineOf, relocate

#: A number as BicycleParameters' files write it (also nan and inf).
NUMBER = re.compile(
    r"[+-]?(?:(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?|nan|inf|infinity)",
    re.ASCII | re.IGNORECASE)

#: What separates a nominal value from its standard deviation.
PLUS_MINUS = ("+/-", "\u00b1")


def split_plus_minus(item: str) -> tuple[str, str | None]:
    """Split ``"0.08+/-0.01"`` into ``("0.08", "0.01")``; no ``+/-``: ``(item, None)``."""
    for sep in PLUS_MINUS:
        if sep in item:
            nominal, _, sd = item.partition(sep)
            return nominal, sd
    return item, None


#: Entries BicycleParameters may hold that follow from the benchmark
# parameters: name -> (expected value, its description, why).
DERIVED: dict[str, tuple[Callable[[Mapping[str, float]], float], str, str]] = {
    "IRzz": (lambda p: p["IRxx"], "IRxx", "the rear wheel is axisymmetric"),
    "IFzz": (lambda p: p["IFxx"], "IFxx", "the front wheel is axisymmetric"),
    "xR": (lambda p: 0.0, "0", "the rear wheel centre is above the origin"),
    "zR": (lambda p: -p["rR"], "-rR", "the rear wheel centre is at z = -rR"),
    "xF": (lambda p: p["w"], "w", "the front wheel centre is at x = w"),
    "zF": (lambda p: -p["rF"], "-rF", "the front wheel centre is at z = -rF"),
}
for _name in ("yB", "yH", "yR", "yF"):
    DERIVED[_name] = (lambda p: 0.0, "0",
                       "the bicycle is symmetric about its xz plane")
for _body in "BHRF":
    for _product in ("xy", "yz"):
        DERIVED[f"I{_body}{_product}"] = (
            lambda p: 0.0, "0", "the bicycle is symmetric about its xz plane")
for _body in "RF":
    DERIVED[f"I{_body}xz"] = (lambda p: 0.0, "0",
                               "the wheels are axisymmetric")
del _name, _body, _product

# Entries BicycleParameters may hold that the benchmark model does not use:
# the forward speed v, the handlebar G and fork S when measured separately
# (H is their combination) and a flywheel D (which BicycleParameters' own
# Whipple model ignores, as this one does).
IGNORED = re.compile(r"^(?:v|[mxyz][GSD]|I[GSD](?:xx|yy|zz|xy|xz|yz))$")


def split_entries(entries: Mapping[str, Any]
                   ) -> tuple[dict[str, Any], dict[str, Any]]:
    """Split file entries into benchmark parameters (or unknown) and extras."""
    values: dict[str, Any] = {}
    extras: dict[str, Any] = {}
    for key, value in entries.items():
        if isinstance(key, str) and key not in PARAMETERS and (
                key in DERIVED or IGNORED.match(key)):
            extras[key] = value
        else:
            values[key] = value
    return values, extras


def check_derived(pset: ParameterSet, path: Path,
                   line_of: LineOf) -> None:
    """Raise ParameterError if an entry that follows from others disagrees."""
    for key, value in pset.extras.items():
        if key not in DERIVED:
            continue
        expected_of, expected_text, why = DERIVED[key]
        expected = expected_of(pset.values)
        if not math.isclose(value, expected, rel_tol=1e-9, abs_tol=1e-12):
            err = ParameterError(
                f"entry {key} = {value!r} differs from {expected_text} = "
                f"{expected!r}: {why}, so the benchmark model requires "
                f"{key} = {expected_text}", parameter=key, section="extras")
            raise relocate(err, path, line_of)


