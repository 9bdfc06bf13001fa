"""Computing one chunk of a sweep: the function every worker runs.

:func:`compute_chunk` builds the parameters of a chunk's points from their
flat indices (grid values or random draws, see :mod:`bikecore.sweep.plan`),
and evaluates the critical speeds of the linearized Whipple bicycle
(Meijaard et al. 2007, doi:10.1098/rspa.2007.1857) at all of them in one
call of the critical speeds' compiled path (:func:`bikecore.speeds.evaluate`),
which also says which points are physical (the rules of
:func:`~bikecore.parameters.rules.physical_mask`, and a finite model); the
speeds of the others are NaN. Each point's result depends
on that point alone, so where a chunk runs does not change it.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from bikecore.crossings import CHOSEN
from bikecore.parameters.facts import PARAMETERS
from bikecore.speeds import evaluate
from bikecore.sweep.plan import SweepPlan, draws, grid_values

#: The result variables of a sweep, each float64 with one value per point:
#: the chosen speeds of the critical speeds' expression.
RESULTS: tuple[str, ...] = CHOSEN


def _chunk_parameters(plan: SweepPlan, flat: NDArray[np.int64],
                      out: dict[str, NDArray]) -> NDArray[np.float64]:
    """The (n, 26) parameters of points ``flat``; drawn values go into ``out``."""
    P = np.tile(np.array(plan.base), (len(flat), 1))
    if plan.samples is not None:
        drawn = draws(plan, flat)
        for j, name in enumerate(plan.sampled):
            P[:, PARAMETERS.index(name)] = drawn[:, j]
            out[name] = drawn[:, j].copy()
    else:
        for (name, start, stop, count), idx in zip(
                plan.axes, np.unravel_index(flat, plan.shape)):
            P[:, PARAMETERS.index(name)] = grid_values(start, stop, count, idx)
    return P


def compute_chunk(plan: SweepPlan, index: int) -> dict[str, NDArray]:
    """Compute chunk ``index`` of a sweep: the function every worker runs.

    Returns the :data:`RESULTS` (float64), ``valid`` (bool) and, for a
    sampled sweep, the drawn value of each sampled parameter, one entry per
    point of the chunk.
    """
    first, last = plan.bounds(index)
    flat = np.arange(first, last, dtype=np.int64)
    out: dict[str, NDArray] = {}
    P = _chunk_parameters(plan, flat, out)
    # The chosen speeds, and whether each point is physical (the rules of
    # physical_mask, with their tolerances) with a finite model: points whose
    # model overflows are not physical either.
    evaluated = evaluate(P, function="critical_speeds_chosen")
    valid = evaluated[:, len(RESULTS)] != 0
    for i, key in enumerate(RESULTS):
        out[key] = np.where(valid, evaluated[:, i], np.nan)
    out["valid"] = valid
    return out


def chunk_keys(plan: SweepPlan) -> tuple[str, ...]:
    """The arrays :func:`compute_chunk` returns for ``plan``."""
    return (*RESULTS, "valid", *plan.sampled)


__all__ = ["RESULTS", "compute_chunk"]
