"""Handling qualities of one bicycle at each speed: gains, HQM peak, level, stability.

:func:`handling` closes the rider's loops (:mod:`bikecore.rider.gains`)
at each speed, and :func:`handling_many` those of many bicycles at many
speeds in one call (both in C, :mod:`bikecore.rider.kernel`). They report
the five gains, the exact HQM peak and its frequency
(:mod:`bikecore.rider.hqm`), the level, and the closed loop's poles.
Stability is judged on the closed loop with all five loops closed,
the eight roots of ``P5`` (:func:`bikecore.rider.loops.closed`): the
inner loops alone are allowed to be unstable (a steer-stiffened bicycle
falls over like an inverted pendulum; the roll loop stabilizes it), as in
HumanControl, which checks the closed lateral loop. Where the gains do not
exist (no positive steer root, or the roll-rate continuation fails) every
quantity at that speed is None.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.polynomial import polynomial as npoly
from numpy.typing import ArrayLike, NDArray

from bikecore.model import Linearized, ParameterInput, linearize, one_bicycle
from bikecore.parameters.facts import PARAMETERS
from bikecore.parameters.inputs import speed_vector
from bikecore.rider import hqm as metric
from bikecore.rider import kernel, loops
from bikecore.rider import neuromuscular as nm
from bikecore.rider.crossover import FREQUENCIES
from bikecore.rider.gains import ROLL_RATE_DAMPING, STEER_DAMPING, InnerGains, PolePlacement
from bikecore.rider.plant import Plant, plant

_G, _W, _C, _LAM = (PARAMETERS.index(n) for n in ("g", "w", "c", "lam"))

#: The constants of each row of the compiled loops (:data:`bikecore.rider.kernel.ROW_CONSTANTS`).
_CONSTANTS = np.array([
    STEER_DAMPING, ROLL_RATE_DAMPING, nm.NUMERATOR[0], *nm.DENOMINATOR,
    FREQUENCIES["roll"], FREQUENCIES["heading"], FREQUENCIES["lateral"],
    metric.FILTER_NUMERATOR[0], *metric.FILTER_DENOMINATOR, metric.OMEGA_SCALE])


@dataclass(frozen=True)
class SpeedHandling:
    """The rider-in-the-loop results at one speed (None where undefined)."""

    speed: float
    gains: loops.Gains | None
    inner: InnerGains | None
    hqm_peak: float | None
    hqm_peak_frequency: float | None
    poles: NDArray[np.complex128] | None

    @property
    def level(self) -> int | None:
        """Handling level 1, 2 or 3 of the peak HQM; None if unstable or undefined."""
        return metric.level(self.hqm_peak) if self.closed_loop_stable else None

    @property
    def closed_loop_stable(self) -> bool | None:
        """True if every closed-loop pole has a negative real part."""
        return None if self.poles is None else bool(np.all(self.poles.real < 0))

    @property
    def least_stable_pole(self) -> complex | None:
        """The closed-loop pole with the largest real part, 1/s."""
        if self.poles is None:
            return None
        top = max(self.poles, key=lambda s: (round(float(s.real), 12), float(s.imag)))
        return complex(top)


def closed_loop_poles(pl: Plant, gains: loops.Gains) -> NDArray[np.complex128]:
    """The eight poles of the closed loop, 1/s."""
    coeffs = np.array([float(x) for x in loops.closed(pl, gains)])
    return np.asarray(npoly.polyroots(coeffs), dtype=complex)


def _placements(block: list[float]) -> tuple[PolePlacement, ...]:
    """The ray roots of one output block ``[n, k1, w1, k2, w2, ...]``."""
    return tuple(PolePlacement(block[1 + 2 * i], block[2 + 2 * i])
                 for i in range(int(block[0])))


def _result(speed: float, out: NDArray[np.float64]) -> SpeedHandling:
    """A :class:`SpeedHandling` from one output row of :mod:`bikecore.rider.kernel`."""
    if out[0] != 0:
        return SpeedHandling(speed, None, None, None, None, None)
    row = out.tolist()
    inner = InnerGains(PolePlacement(row[6], row[7]), PolePlacement(row[8], row[9]),
                       _placements(row[28:45]), _placements(row[45:62]))
    poles = np.sort_complex(out[12:28:2] + 1j * out[13:28:2])
    return SpeedHandling(speed, loops.Gains(*row[1:6]), inner, row[10], row[11], poles)


def handling_many(bicycles: ParameterInput, speeds: ArrayLike) -> list[list[SpeedHandling]]:
    """Close the rider's loops of each of many bicycles at each speed, in one call.

    Parameters
    ----------
    bicycles : array_like, mapping, ParameterSet or Linearized
        Benchmark parameters of n bicycles (an (n, 26) array) or of one.
    speeds : float or array_like
        Forward speeds, m/s.

    Returns
    -------
    list of list of SpeedHandling
        ``out[i][j]`` for bicycle ``i`` at speed ``j``.

    Examples
    --------
    >>> import bikecore
    >>> b = bikecore.parameter_vector(bikecore.benchmark_parameters())
    >>> out = handling_many([b, b], [4.0, 5.0])
    >>> print(f"{out[1][1].gains.steer:.3f} {out[0][0].hqm_peak > 0}")
    46.552 True
    """
    lin = linearize(bicycles)
    v = speed_vector(speeds)
    rows = input_rows(lin, v)
    out = kernel.run("rider_handling", rows.reshape(-1, rows.shape[-1]), kernel.OUTPUTS)
    out = out.reshape(rows.shape[0], v.size, -1)
    return [[_result(float(s), out[i, j]) for j, s in enumerate(v)]
            for i in range(rows.shape[0])]


def input_rows(lin: Linearized, speeds: NDArray[np.float64]) -> NDArray[np.float64]:
    """The input rows of :mod:`bikecore.rider.kernel`: (bicycles, speeds, entries)."""
    vec = np.atleast_2d(lin.vector)
    mats = np.stack([np.reshape(m, (-1, 4)) for m in lin.matrices], axis=1).reshape(-1, 16)
    rows = np.empty((vec.shape[0], speeds.size, kernel.PLANT_ENTRIES + len(_CONSTANTS)))
    rows[:, :, :16] = mats[:, None, :]
    rows[:, :, 16] = vec[:, None, _G]
    rows[:, :, 17] = speeds[None, :]
    rows[:, :, 18] = vec[:, None, _W]
    rows[:, :, 19] = vec[:, None, _C]
    rows[:, :, 20] = np.cos(vec[:, None, _LAM])
    rows[:, :, 21:] = _CONSTANTS
    return rows


def at_speed(p: ParameterInput, speed: float) -> SpeedHandling:
    """Close the loops of the bicycle ``p`` at one speed (m/s)."""
    return handling(p, [speed])[0]


def handling(p: ParameterInput, speeds: ArrayLike) -> list[SpeedHandling]:
    """Close the rider's loops of the bicycle ``p`` at each speed.

    Parameters
    ----------
    p : mapping, array_like, ParameterSet or Linearized
        Benchmark parameters of one bicycle.
    speeds : float or array_like
        Forward speeds, m/s (positive: the loops are set for forward travel).

    Returns
    -------
    list of SpeedHandling
        One per speed.

    Examples
    --------
    >>> import bikecore
    >>> h = handling(bikecore.benchmark_parameters(), [5.0])[0]
    >>> print(f"{h.gains.steer:.3f} {h.gains.roll_rate:.4f} {h.hqm_peak:.3f}")
    46.552 -0.0522 4.686
    """
    return handling_many(one_bicycle(p), speeds)[0]


def hqm_curve(p: ParameterInput, speed: float, omega: ArrayLike
              ) -> NDArray[np.float64] | None:
    """The HQM of ``p`` at ``speed`` m/s at each frequency ``omega`` rad/s (None if no gains)."""
    result = at_speed(p, speed)
    if result.gains is None:
        return None
    return metric.hqm(plant(p, speed), result.gains, omega)


def hqm_maxima(p: ParameterInput, speed: float) -> list[float] | None:
    """The frequencies of the local maxima of the HQM of ``p`` at ``speed`` m/s, rad/s.

    Those above zero frequency, ascending (the peak is the largest of them
    and of the value at zero frequency); None if the rider's gains do not
    exist.
    """
    result = at_speed(p, speed)
    if result.gains is None:
        return None
    return metric.local_maxima(plant(p, speed), result.gains)


__all__ = ["SpeedHandling", "handling", "handling_many", "hqm_curve", "hqm_maxima"]
