"""The 2016 paper's optimal designs at many speeds, searched globally from one bicycle.

The peak HQM over (c, w, lam, rF) (:mod:`bikecore.rider.optimal`) has many
local minima: from the benchmark bicycle a local solve with exact gradients
stops in one of them at most speeds. :func:`optimal_designs` searches the
speeds in the order given, each in three phases:

1. **screen**: the penalised peak (value only) at ``starts`` points of a
   scrambled Sobol sequence (the same points at every speed) in
   :func:`search_box`;
2. **probe**: a short exact-gradient solve (SLSQP on ``ln(peak)``, the
   closed loop's stability a constraint, ``probe_iterations`` iterations)
   from each of the ``probes`` best stable screened points, from the bicycle
   itself and from the optimum of the previous speed (continuation in speed);
3. **polish**: from the best probe, the peak as an epigraph over its local
   maxima in frequency (:mod:`bikecore.rider.peak_epigraph`: at the least
   peaks two maxima are equal, a kink of the peak that is smooth in the
   epigraph), solved again with each maximum it meets until a solve gains
   nothing;

then sweeps back, last speed to first, probing and polishing each from its
neighbours' optima (continuation in both directions). The result at each
speed is the best stable design any phase evaluated. Every phase stays in
the search box, the paper's bounds with finite limits that keep the designs
bicycles (a trail within 1 m, a wheelbase under 2.5 m, a front wheel radius
from 5 mm to 1 m): without them a quasi-Newton step from the benchmark leaves
for metre-sized wheels where the rider's gains do not exist.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterable, Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.stats import qmc

from bikecore.errors import ParameterError
from bikecore.model import ParameterInput, one_bicycle
from bikecore.rider import peak_epigraph
from bikecore.rider.optimal import (
    INDEX,
    VARIABLES,
    EvaluationLimit,
    ExactPeak,
    OptimalDesign,
    bounds,
    penalized_peak,
    slsqp,
)

#: Upper limits of the search box on (c, w, lam, rF), m and rad.
BOX_UPPER = (1.0, 2.5, math.pi / 2, 1.0)
#: Lower limits of the search box on c, lam and rF (w's is the paper's bound).
BOX_LOWER = {"c": -1.0, "lam": -math.pi / 2, "rF": 5e-3}



def search_box(p: ParameterInput) -> list[tuple[float, float]]:
    """The box of (c, w, lam, rF) searched: the paper's bounds, made finite."""
    w_min = bounds(p)[1][0]
    assert w_min is not None
    lower = (BOX_LOWER["c"], w_min, BOX_LOWER["lam"], BOX_LOWER["rF"])
    return list(zip(lower, BOX_UPPER, strict=True))


@dataclass(frozen=True)
class Search:
    """How :func:`optimal_designs` searches each speed (see the module)."""

    starts: int = 32
    probes: int = 2
    probe_iterations: int = 15
    polish_iterations: int = 60
    rounds: int = 6
    scale: float = 0.03
    #: Exact evaluations allowed at one speed in each pass (probes and polish).
    budget: int = 150
    continuation: bool = True
    seed: int = 0


def _screen(vec: NDArray[np.float64], points: NDArray[np.float64], speed: float,
            count: int) -> list[NDArray[np.float64]]:
    values = np.array([penalized_peak(vec, x, speed) for x in points])
    order = [int(i) for i in np.argsort(values) if values[i] < 10.0]
    return [points[i] for i in order[:count]]


class _Speed:
    """The best stable design found at one speed and the exact evaluations spent."""

    def __init__(self, vec: NDArray[np.float64], speed: float, search: Search,
                 box: list[tuple[float, float]]) -> None:
        self.vec, self.speed, self.search, self.box = vec, speed, search, box
        self.best: NDArray[np.float64] | None = None
        self.peak = math.inf
        self.exact = 0
        self.stop = 0

    def solve(self, x0: NDArray[np.float64], iterations: int) -> tuple[NDArray | None, float]:
        """One exact-gradient solve from ``x0``: its best stable point and peak."""
        ex = ExactPeak(self.vec, self.speed, log=True, limit=self.stop - self.exact)
        try:
            slsqp(ex, x0, self.box, iterations, self.search.scale)
        except EvaluationLimit:
            pass  # the best point so far stands
        self.exact += ex.count
        return ex.best, ex.best_peak

    def probe_and_polish(self, starts: list[NDArray[np.float64]]) -> None:
        """Short solves from every start, then the epigraph polish from the best."""
        best, value = None, math.inf
        self.stop = self.exact + self.search.budget
        for x0 in starts:
            if self.exact >= self.stop:
                break
            x, peak = self.solve(x0, self.search.probe_iterations)
            if x is not None and peak < value:
                best, value = x, peak
        if best is not None and self.exact < self.stop:
            how = peak_epigraph.Rounds(self.search.polish_iterations, self.search.rounds,
                                       self.search.scale)
            x, peak, spent = peak_epigraph.polish(self.vec, self.speed, best, self.box, how,
                                                  self.stop - self.exact)
            self.exact += spent
            if x is not None and peak < value:
                best, value = x, peak
        if best is not None and value < self.peak:
            self.best, self.peak = best, value


def optimal_designs(p: ParameterInput, speeds: Iterable[float],
                    search: Search | None = None,
                    start: Mapping[str, float] | None = None) -> list[OptimalDesign]:
    """The design of least peak HQM at each speed, over (c, w, lam, rF), from ``p``.

    Parameters
    ----------
    p : mapping, array_like, ParameterSet or Linearized
        The bicycle whose other 22 parameters stay fixed; its own (c, w, lam,
        rF), or ``start``, is one start of every speed.
    speeds : iterable of float
        Design speeds, m/s, solved in this order (each continues from the one
        before).
    search : Search, optional
        The phases' sizes (:class:`Search`'s defaults otherwise).

    Returns
    -------
    list of OptimalDesign
        One per speed, ``method`` "global"; ``evaluations`` counts the
        screened values and the exact evaluations (value, pole and gradients)
        together, ``gradient_evaluations`` the exact ones.
    """
    search = search or Search()
    vec = one_bicycle(p).vector
    box = search_box(vec)
    x0 = vec[INDEX].copy()
    for k, name in enumerate(VARIABLES):
        if start and name in start:
            x0[k] = float(start[name])
    x0 = np.clip(x0, *np.array(box).T)
    points = qmc.scale(qmc.Sobol(len(VARIABLES), seed=search.seed).random(search.starts),
                       *np.array(box).T) if search.starts else np.zeros((0, len(VARIABLES)))
    solved: list[_Speed] = []
    seconds: list[float] = []
    for speed in speeds:
        tic = time.perf_counter()
        at = _Speed(vec, float(speed), search, box)
        starts = [x0] + ([solved[-1].best] if solved and search.continuation else [])
        at.probe_and_polish([x for x in starts if x is not None]
                            + _screen(vec, points, at.speed, search.probes))
        solved.append(at)
        seconds.append(time.perf_counter() - tic)
    if search.continuation:
        _sweep_back(solved, seconds)
    out = []
    for at, s in zip(solved, seconds, strict=True):
        if at.best is None:
            raise ParameterError(f"speed {at.speed!r} m/s: no start in the search box has a "
                                 f"stable closed loop with the rider's gains")
        out.append(OptimalDesign(
            "global", dict(zip(VARIABLES, at.best.tolist(), strict=True)),
            penalized_peak(vec, at.best, at.speed), True,
            f"best of {len(points)} screened starts, continuation and the epigraph polish",
            len(points) + at.exact, at.exact, s,
            dict(zip(VARIABLES, x0.tolist(), strict=True))))
    return out


def _sweep_back(solved: list[_Speed], seconds: list[float]) -> None:
    """Each speed, last to first, probed again from its neighbours' optima."""
    for k in range(len(solved) - 1, -1, -1):
        tic = time.perf_counter()
        at = solved[k]
        around = [solved[j].best for j in (k - 1, k + 1) if 0 <= j < len(solved)]
        at.probe_and_polish([x for x in around if x is not None])
        seconds[k] += time.perf_counter() - tic


__all__ = ["Search", "optimal_designs", "search_box"]
