"""Where each critical-speed output lies: the layout of the compiled crossings.

The critical speeds are one expression of the parameters
(:mod:`bikecore.crossings_expr`), compiled to C: its outputs
(:data:`OUTPUTS`) are stacked in one row per bicycle, the flags together.
:func:`output_slices` says where each lies and :data:`OUTPUT_LENGTHS` how
long each compiled function's output is, so that :mod:`bikecore.speeds`
reads the compiled rows without building the expression (nor importing
CasADi).
"""

from __future__ import annotations

import functools

from bikecore import polynomial
from bikecore.parameters.facts import PARAMETERS

#: Speeds above this (m/s) are not reported; no bicycle is ridden there.
MAX_SPEED = 1000.0

#: Newton steps that polish each root after the closed form.
NEWTON_STEPS = 2

#: The speeds a user asks for first: the weave speed (the lowest at which a
#: complex pair becomes stable) and its frequency, the capsize speed (the
#: lowest above it, or above zero, at which a real eigenvalue becomes
#: unstable), and the first stable range's ends.
CHOSEN: tuple[str, ...] = ("weave", "weave_frequency", "capsize", "stable_low",
                           "stable_high")

#: Outputs of :func:`bikecore.crossings_expr.function`, in order, with their sizes.
#: The flags (0 or 1) are together, so that they are read as booleans at once.
OUTPUTS: tuple[tuple[str, int], ...] = (
    ("real_speeds", 2), ("hopf_speeds", 2), ("hopf_frequencies", 2),
    ("ranges", 6),  # the first three stable ranges, each (low, high)
    ("chosen", len(CHOSEN)),
    ("terms", len(polynomial.TERMS)),
    ("real_stabilizing", 2), ("hopf_stabilizing", 2), ("checked", 1),
    ("parameters", len(PARAMETERS)),  # the input, as the results' own copy
)

#: The outputs that are flags, in order and together in :data:`OUTPUTS`.
FLAGS = ("real_stabilizing", "hopf_stabilizing", "checked")


@functools.cache
def output_slices() -> dict[str, slice]:
    """Where each output of :data:`OUTPUTS` lies in the stacked output."""
    out, start = {}, 0
    for name, size in OUTPUTS:
        out[name] = slice(start, start + size)
        start += size
    return out


#: Length of the stacked output.
N_OUTPUTS = sum(size for _, size in OUTPUTS)

#: The output length of each compiled function of the crossings (the discriminant
#: has degree 6 in ``V``).
OUTPUT_LENGTHS: dict[str, int] = {"critical_speeds": N_OUTPUTS, "critical_speeds_one": N_OUTPUTS,
                                  "critical_speeds_chosen": len(CHOSEN) + 1,
                                  "double_root_polynomial": 7}


__all__ = ["CHOSEN", "MAX_SPEED", "OUTPUTS", "output_slices"]
