"""The 2016 paper's problem: the geometry that minimises the peak HQM at one speed.

Moore, Hubbard and Hess (2016) minimise the peak HQM at a design speed over
trail ``c``, wheelbase ``w``, steer axis tilt ``lam`` and front wheel radius
``rF``, the other 22 parameters fixed, with the bounds

    -inf < c < inf,   (mH xH + mB xB) / (mH + mB) <= w,   -pi/2 <= lam <= pi/2,   0 < rF,

(here ``rF >= 1 mm``). A design whose closed loop is unstable scores
``max(10, 100 max Re(pole))``, as in HumanControl's ``objective.m``; they
searched with CMA-ES from the benchmark bicycle.

:func:`minimize_peak` solves it two ways from the same start:

* ``"exact"``: SLSQP with the exact gradient of the peak
  (:mod:`bikecore.rider.derivatives`) and the closed loop's stability as
  a constraint, ``Re(least stable pole) <= -STABILITY_MARGIN``, also with
  its exact gradient;
* ``"nelder-mead"``: derivative-free, on the paper's penalised objective;
* ``"cma-es"``: the paper's own search, the covariance matrix adaptation
  evolution strategy (the ``cma`` package, Hansen's implementation, an
  optional dependency of the benchmarks), on the same penalised objective.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy import optimize

from bikecore.errors import ParameterError
from bikecore.model import ParameterInput, one_bicycle
from bikecore.parameters.facts import PARAMETERS
from bikecore.rider.analysis import at_speed
from bikecore.rider.derivatives import HandlingDerivatives, derivatives

#: The design variables of the 2016 paper.
VARIABLES: tuple[str, ...] = ("c", "w", "lam", "rF")

#: Closed-loop poles must lie left of -STABILITY_MARGIN (1/s) in the exact solve.
STABILITY_MARGIN = 1e-3

#: Smallest front wheel radius, m.
MIN_RADIUS = 1e-3

#: The positions of :data:`VARIABLES` in the benchmark parameter vector.
INDEX = [PARAMETERS.index(n) for n in VARIABLES]


def bounds(p: ParameterInput) -> list[tuple[float | None, float | None]]:
    """The paper's bounds on (c, w, lam, rF) for the bicycle ``p``."""
    vec = one_bicycle(p).vector
    mh, xh, mb, xb = (vec[PARAMETERS.index(n)] for n in ("mH", "xH", "mB", "xB"))
    return [(None, None), (float((mh * xh + mb * xb) / (mh + mb)), None),
            (-math.pi / 2, math.pi / 2), (MIN_RADIUS, None)]


@dataclass
class OptimalDesign:
    """One solve: the design, its peak HQM and what it cost."""

    method: str
    variables: dict[str, float]
    hqm_peak: float
    success: bool
    message: str
    evaluations: int
    gradient_evaluations: int
    seconds: float
    start: dict[str, float] = field(default_factory=dict)
    #: (evaluations, seconds, best peak so far) at each improvement (CMA-ES only).
    progress: list[tuple[int, float, float]] = field(default_factory=list)


def with_design(vec: NDArray[np.float64], x: NDArray[np.float64]) -> NDArray[np.float64]:
    """The parameter vector ``vec`` with the design ``x`` (c, w, lam, rF) in it."""
    out = vec.copy()
    out[INDEX] = x
    return out


def penalized_peak(vec: NDArray[np.float64], x: NDArray[np.float64], speed: float) -> float:
    """The paper's objective: the peak HQM, or the instability penalty."""
    try:
        h = at_speed(with_design(vec, x), speed)
    except ParameterError:
        return 1e3
    if h.poles is None or h.hqm_peak is None:
        return 1e3
    worst = float(np.max(h.poles.real))
    return float(h.hqm_peak) if worst < 0 else max(10.0, 100.0 * worst)


class EvaluationLimit(Exception):
    """Raised by :class:`ExactPeak` asked for a new point past its ``limit``."""


class Evaluations:
    """The designs a solver asks about at one speed: the last, how many, the best.

    Counts each new point (c, w, lam, rF) against ``limit`` (past it,
    :class:`EvaluationLimit`) and keeps the best one whose closed loop is
    stable with the margin (:attr:`best`, :attr:`best_peak`).
    """

    def __init__(self, vec: NDArray[np.float64], speed: float, limit: float = math.inf) -> None:
        self.vec, self.speed, self.limit = vec, speed, limit
        self.x: NDArray[np.float64] | None = None
        self.count = 0
        self.best: NDArray[np.float64] | None = None
        self.best_peak = math.inf

    def fresh(self, x: NDArray[np.float64]) -> bool:
        """Whether ``x`` is a new point; if so it is counted and becomes :attr:`x`."""
        if self.x is not None and np.array_equal(x, self.x):
            return False
        if self.count >= self.limit:
            raise EvaluationLimit(f"{self.count} evaluations")
        self.x = x.copy()
        self.count += 1
        return True

    def derivatives(self, frequencies: Sequence[float] = ()) -> HandlingDerivatives | None:
        """:func:`bikecore.rider.derivatives.derivatives` of the design at :attr:`x`."""
        assert self.x is not None
        try:
            return derivatives(with_design(self.vec, self.x), self.speed, frequencies)
        except ParameterError:
            return None

    def keep(self, peak: float, least_stable_real: float) -> bool:
        """Keep :attr:`x` if it is stable with the margin and below :attr:`best_peak`."""
        if least_stable_real <= -STABILITY_MARGIN and peak < self.best_peak:
            self.best, self.best_peak = self.x, peak
            return True
        return False


class ExactPeak(Evaluations):
    """Peak, stability and their gradients at the last point, computed once per point.

    Keeps the best stable point (:class:`Evaluations`), so that a solver
    stopping at a worse or infeasible point loses nothing. With ``log`` the
    objective is ``ln(peak)`` (the same minimiser, a gradient scaled by the
    peak), which keeps a quasi-Newton solver's first steps in proportion
    whatever the size of the peak.

    A design whose peak is at zero frequency scores as one without the
    rider's gains (the penalty, no gradient, infeasible): its gradient is
    exact, but from the benchmark such designs are the unstable ones of
    trails of metres, where SLSQP's steps would follow it. The polish of
    :mod:`bikecore.rider.peak_epigraph` keeps them, as constraints.
    """

    def __init__(self, vec: NDArray[np.float64], speed: float, log: bool = False,
                 limit: float = math.inf) -> None:
        super().__init__(vec, speed, limit)
        self.log = log
        self.values: Mapping[str, float] = {}
        self.grads: Mapping[str, Mapping[str, float]] = {}

    def _at(self, x: NDArray[np.float64]) -> None:
        if not self.fresh(x):
            return
        d = self.derivatives()
        if d is None or d.values["hqm_peak_frequency"] == 0.0:  # (see the class)
            self.values, self.grads = {"hqm_peak": 1e3, "least_stable_real": 1.0}, {}
        else:
            self.values, self.grads = d.values, d.gradients
        self.keep(float(self.values["hqm_peak"]), self.values["least_stable_real"])

    def _grad(self, q: str) -> NDArray[np.float64]:
        g = self.grads.get(q)
        return np.zeros(len(VARIABLES)) if g is None else np.array([g[n] for n in VARIABLES])

    def peak(self, x: NDArray[np.float64]) -> float:
        """The peak HQM (or its logarithm) at ``x``."""
        self._at(x)
        value = float(self.values["hqm_peak"])
        return math.log(value) if self.log else value

    def peak_grad(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """Its exact gradient with respect to (c, w, lam, rF)."""
        self._at(x)
        g = self._grad("hqm_peak")
        return g / float(self.values["hqm_peak"]) if self.log else g

    def stability(self, x: NDArray[np.float64]) -> float:
        """``-margin - Re(least stable pole)``: nonnegative where the loop is stable enough."""
        self._at(x)
        return -STABILITY_MARGIN - float(self.values["least_stable_real"])

    def stability_grad(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """Its exact gradient."""
        self._at(x)
        return -self._grad("least_stable_real")


def slsqp(ex: ExactPeak, x0: NDArray[np.float64], bnds: Any, max_iterations: int = 200,
          scale: float = 1.0) -> Any:
    """SLSQP on ``ex``'s peak from ``x0`` within ``bnds``, stability as a constraint.

    The solver works in ``y = (x - x0) / scale``: its first step, along the
    gradient with a unit Hessian, is then ``scale**2`` times the gradient in
    m and rad, so a small ``scale`` keeps it near the start.
    """
    def x_of(y: NDArray[np.float64]) -> NDArray[np.float64]:
        return x0 + scale * y

    lo = [None if a is None else (a - x) / scale for (a, _), x in zip(bnds, x0, strict=True)]
    hi = [None if b is None else (b - x) / scale for (_, b), x in zip(bnds, x0, strict=True)]
    res = optimize.minimize(
        lambda y: ex.peak(x_of(y)), np.zeros_like(x0),
        jac=lambda y: scale * ex.peak_grad(x_of(y)), method="SLSQP",
        bounds=list(zip(lo, hi, strict=True)),
        constraints=[{"type": "ineq", "fun": lambda y: ex.stability(x_of(y)),
                      "jac": lambda y: scale * ex.stability_grad(x_of(y))}],
        options={"maxiter": max_iterations, "ftol": 1e-12})
    res.x = x_of(res.x)
    return res


def _solve_exact(vec: NDArray[np.float64], x0: NDArray[np.float64], speed: float,
                 bnds: Any) -> tuple[Any, int, int]:
    ex = ExactPeak(vec, speed)
    res = slsqp(ex, x0, bnds)
    return res, ex.count, ex.count


def _solve_nelder_mead(vec: NDArray[np.float64], x0: NDArray[np.float64], speed: float,
                       bnds: Any) -> tuple[Any, int, int]:
    lo = [-np.inf if a is None else a for a, _ in bnds]
    hi = [np.inf if b is None else b for _, b in bnds]
    res = optimize.minimize(lambda x: penalized_peak(vec, x, speed), x0, method="Nelder-Mead",
                            bounds=list(zip(lo, hi, strict=True)),
                            options={"xatol": 1e-6, "fatol": 1e-9, "maxfev": 4000,
                                     "adaptive": True})
    return res, int(res.nfev), 0


#: CMA-ES's initial standard deviations of (c, w, lam, rF), in m and rad.
CMA_STDS = (0.05, 0.2, 0.2, 0.1)


def cma_search(objective: Callable[[NDArray[np.float64]], float], x0: NDArray[np.float64],
               bnds: Any, max_evaluations: int = 4000) -> Any:
    """CMA-ES (the ``cma`` package) on ``objective`` from ``x0`` within ``bnds``.

    The settings of the paper's search: initial standard deviations
    :data:`CMA_STDS`, seed 1, tolerances 1e-9 on the value and 1e-8 on the
    variables. Returns a ``scipy.optimize.OptimizeResult`` with ``nfev`` and
    ``progress``: (evaluations, seconds, best value so far) at each gain.
    """
    try:
        import cma  # an optional dependency, only for this search
    except ImportError as err:
        raise ParameterError("method 'cma-es' needs the cma package: pip install cma "
                             "(it is in bikecore's bench extra)") from err
    lo = [-np.inf if a is None else a for a, _ in bnds]
    hi = [np.inf if b is None else b for _, b in bnds]
    es = cma.CMAEvolutionStrategy(
        list(x0), 1.0, {"bounds": [lo, hi], "CMA_stds": list(CMA_STDS), "seed": 1,
                        "verbose": -9, "maxfevals": max_evaluations, "tolfun": 1e-9,
                        "tolx": 1e-8})
    progress: list[tuple[int, float, float]] = []
    calls = [0]
    tic = time.perf_counter()

    def counted(x: Any) -> float:
        value = objective(np.asarray(x, dtype=float))
        calls[0] += 1
        if not progress or value < progress[-1][2]:
            progress.append((calls[0], time.perf_counter() - tic, value))
        return value

    es.optimize(counted)
    best = es.result
    stop = ", ".join(f"{k} {v}" for k, v in es.stop().items())
    return optimize.OptimizeResult(x=np.asarray(best.xbest, dtype=float), message=stop,
                                   success="maxfevals" not in es.stop(), progress=progress,
                                   nfev=int(best.evaluations))


def _solve_cma(vec: NDArray[np.float64], x0: NDArray[np.float64], speed: float,
               bnds: Any) -> tuple[Any, int, int]:
    res = cma_search(lambda x: penalized_peak(vec, x, speed), x0, bnds)
    return res, int(res.nfev), 0


def minimize_peak(p: ParameterInput, speed: float = 5.0, method: str = "exact",
                  start: Mapping[str, float] | None = None) -> OptimalDesign:
    """Minimise the peak HQM at ``speed`` over (c, w, lam, rF), from ``p`` or ``start``.

    Parameters
    ----------
    p : mapping, array_like, ParameterSet or Linearized
        The bicycle whose other 22 parameters stay fixed, and the default start.
    speed : float
        Design speed, m/s.
    method : {"exact", "nelder-mead", "cma-es"}
        SLSQP with exact gradients, derivative-free Nelder-Mead, or CMA-ES
        (the paper's; needs the ``cma`` package).
    start : mapping, optional
        Start values of some of the variables.
    """
    solvers = {"exact": _solve_exact, "nelder-mead": _solve_nelder_mead, "cma-es": _solve_cma}
    if method not in solvers:
        raise ParameterError(f"method {method!r} is unknown: use 'exact', 'nelder-mead' or "
                             f"'cma-es'")
    vec = one_bicycle(p).vector
    x0 = vec[INDEX].copy()
    for k, name in enumerate(VARIABLES):
        if start and name in start:
            x0[k] = float(start[name])
    tic = time.perf_counter()
    res, nfev, ngev = solvers[method](vec, x0, speed, bounds(vec))
    seconds = time.perf_counter() - tic
    x = np.asarray(res.x, dtype=float)
    return OptimalDesign(method, dict(zip(VARIABLES, x.tolist(), strict=True)),
                         penalized_peak(vec, x, speed), bool(res.success), str(res.message),
                         nfev, ngev, seconds, dict(zip(VARIABLES, x0.tolist(), strict=True)),
                         list(res.get("progress", [])))


__all__ = ["INDEX", "EvaluationLimit", "Evaluations", "ExactPeak", "OptimalDesign", "cma_search",
           "minimize_peak", "slsqp", "with_design"]
