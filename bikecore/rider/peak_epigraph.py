"""The peak HQM minimised as a smooth problem: an epigraph over its local maxima.

The peak HQM of a design is the largest of the HQM's local maxima over
frequency. At the designs of least peak two of them are often equal (a
low-frequency one and one near the neuromuscular model's 30 rad/s): the
peak has a kink there, its gradient jumps, and a quasi-Newton solver on the
peak crawls towards the kink and stops short of it. Written as

    minimise t  over (x, t)  subject to  ln HQM(omega_i(x); x) <= t  for each tracked i,
                                         Re(least stable pole) <= -margin,

every function is smooth where each tracked maximum ``omega_i`` stays a
simple maximum; each constraint's gradient is that maximum's, exact
(:func:`bikecore.rider.derivatives.derivatives` with ``frequencies``).
:func:`polish` tracks the maxima: it starts with the peak's frequency and,
whenever the peak of an evaluated design is at a maximum it does not track,
stops, adds it and solves again, so that SLSQP's model never changes size
within a solve.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray
from scipy import optimize

from bikecore.rider.analysis import at_speed
from bikecore.rider.optimal import (
    INDEX,
    STABILITY_MARGIN,
    VARIABLES,
    EvaluationLimit,
    Evaluations,
    with_design,
)

#: Two frequencies within this relative distance are the same maximum.
SAME_MAXIMUM = 1e-3


def _distinct(frequencies: Sequence[float]) -> list[float]:
    """``frequencies`` without repeats of one maximum (within :data:`SAME_MAXIMUM`)."""
    out: list[float] = []
    for w in frequencies:
        if not any(abs(w - u) <= SAME_MAXIMUM * u for u in out):
            out.append(w)
    return out


class NewMaximum(Exception):
    """Raised when an evaluated design's peak is at a maximum not tracked."""

    def __init__(self, frequency: float) -> None:
        super().__init__(f"a new local maximum at {frequency:g} rad/s")
        self.frequency = frequency


class PeakEpigraph(Evaluations):
    """Constraints ``t - ln HQM_i(x) >= 0`` for tracked maxima, and stability, at ``x``.

    Counts its evaluations against ``limit`` and keeps the best stable design
    by its true peak (:class:`bikecore.rider.optimal.Evaluations`).
    """

    def __init__(self, vec: NDArray[np.float64], speed: float, frequencies: Sequence[float],
                 limit: float = math.inf) -> None:
        super().__init__(vec, speed, limit)
        self.frequencies = list(frequencies)
        #: The frequencies of the tracked maxima at :attr:`best`, and of its peak.
        self.best_frequencies: list[float] = []
        n = len(self.frequencies)
        self.logs, self.grads = np.zeros(n), np.zeros((n, len(VARIABLES)))
        self.stable, self.stable_grad = -1.0, np.zeros(len(VARIABLES))

    def _at(self, x: NDArray[np.float64]) -> None:
        if not self.fresh(x):
            return
        d = self.derivatives(self.frequencies)
        if d is None:  # no gains: every constraint violated, flat
            self.logs[:], self.grads[:] = math.log(1e3), 0.0
            self.stable, self.stable_grad = -1.0, np.zeros(len(VARIABLES))
            return
        peak, top = d.values["hqm_peak"], d.values["hqm_peak_frequency"]
        grad = np.array([d.gradients["hqm_peak"][n] for n in VARIABLES])
        for i, lp in enumerate(d.local_peaks):  # a maximum gone: the peak in its place
            value, g = (peak, grad) if lp is None else (lp.value, lp.gradient[INDEX])
            self.logs[i], self.grads[i] = math.log(value), g / value
        self.stable = -STABILITY_MARGIN - d.values["least_stable_real"]
        self.stable_grad = -np.array([d.gradients["least_stable_real"][n] for n in VARIABLES])
        tracked = _distinct([lp.frequency for lp in d.local_peaks if lp is not None])
        known = any(abs(top - w) <= SAME_MAXIMUM * w for w in tracked)
        if self.keep(peak, d.values["least_stable_real"]):
            self.best_frequencies = tracked if known else [*tracked, top]
        if not known:
            raise NewMaximum(top)

    def constraints(self, x: NDArray[np.float64], t: float) -> NDArray[np.float64]:
        """``[t - ln HQM_i(x) ..., stability]``, each nonnegative where met."""
        self._at(x)
        return np.append(t - self.logs, self.stable)

    def jacobian(self, x: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The constraints' gradients with respect to ``x`` and to ``t``."""
        self._at(x)
        dx = np.vstack([-self.grads, self.stable_grad])
        dt = np.append(np.ones(len(self.frequencies)), 0.0)
        return dx, dt


def solve(ep: PeakEpigraph, x0: NDArray[np.float64], bnds: Any, iterations: int,
          scale: float) -> None:
    """SLSQP on the epigraph from ``x0`` (variables ``(x - x0) / scale`` and ``t``)."""
    ep.constraints(x0, 0.0)
    t0 = float(np.max(ep.logs))

    def x_of(y: NDArray[np.float64]) -> NDArray[np.float64]:
        return x0 + scale * y[:-1]

    def jac(y: NDArray[np.float64]) -> NDArray[np.float64]:
        dx, dt = ep.jacobian(x_of(y))
        return np.column_stack([scale * dx, dt])

    lo = [(a - x) / scale for (a, _), x in zip(bnds, x0, strict=True)]
    hi = [(b - x) / scale for (_, b), x in zip(bnds, x0, strict=True)]
    optimize.minimize(
        lambda y: y[-1], np.append(np.zeros_like(x0), t0),
        jac=lambda y: np.append(np.zeros_like(x0), 1.0), method="SLSQP",
        bounds=[*zip(lo, hi, strict=True), (None, None)],
        constraints=[{"type": "ineq", "fun": lambda y: ep.constraints(x_of(y), y[-1]),
                      "jac": jac}],
        options={"maxiter": iterations, "ftol": 1e-12})


class Rounds(NamedTuple):
    """How :func:`polish` solves: SLSQP's iterations a round, the rounds, the variables' scale."""

    iterations: int = 60
    rounds: int = 6
    scale: float = 0.03


def polish(vec: NDArray[np.float64], speed: float, x0: NDArray[np.float64], bnds: Any,
           how: Rounds, limit: float = math.inf
           ) -> tuple[NDArray[np.float64] | None, float, int]:
    """The epigraph solved from the design ``x0`` (c, w, lam, rF) at ``speed`` m/s.

    Each round is one SLSQP solve from the best design so far, tracking the
    maxima found so far (at first the peak of ``x0``); a round that meets an
    untracked maximum ends and the next tracks it too. Stops after a round
    that neither gains nor finds a maximum, after ``how.rounds``, or at
    ``limit`` evaluations. Returns the best stable design, its peak and the
    evaluations spent.
    """
    frequency = float(at_speed(with_design(vec, x0), speed).hqm_peak_frequency or 0.0)
    tracked, best, value, spent = [frequency], None, math.inf, 0
    start = x0
    for _ in range(how.rounds):
        ep = PeakEpigraph(vec, speed, tracked, limit - spent)
        found: float | None = None
        try:
            solve(ep, start, bnds, how.iterations, how.scale)
        except NewMaximum as new:
            found = new.frequency
        except EvaluationLimit:
            pass
        spent += ep.count
        gained = ep.best is not None and ep.best_peak < value * (1 - 1e-9)
        if ep.best is not None and ep.best_peak < value:
            best, value, start = ep.best, ep.best_peak, ep.best
            tracked = ep.best_frequencies
        if spent >= limit or (found is None and not gained):
            break
        if found is not None:
            tracked = _distinct([*tracked, found])
    return best, value, spent


__all__ = ["NewMaximum", "PeakEpigraph", "Rounds", "polish", "solve"]
