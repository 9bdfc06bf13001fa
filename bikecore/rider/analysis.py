"""Handling qualities of one bicycle at each speed: gains, HQM peak, level, stability.

:func:`handling` closes the rider's loops (:mod:`bikecore.rider.gains`)
at each speed and reports the five gains, the exact HQM peak and its
frequency (:mod:`bikecore.rider.hqm`), the level, and the closed loop's
poles. Stability is judged on the closed loop with all five loops closed,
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

from bikecore.model import ParameterInput, one_bicycle
from bikecore.parameters.inputs import speed_vector
from bikecore.rider import hqm as metric
from bikecore.rider import loops
from bikecore.rider.gains import InnerGains, inner_gains, outer_gains
from bikecore.rider.plant import Plant, plant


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


def at_speed(p: ParameterInput, speed: float) -> SpeedHandling:
    """Close the loops of the bicycle ``p`` at one speed (m/s)."""
    pl = plant(p, speed)
    inner = inner_gains(pl)
    if inner is None:
        return SpeedHandling(float(speed), None, None, None, None, None)
    gains = outer_gains(pl, inner.steer.gain, inner.roll_rate.gain)
    top = metric.peak(pl, gains)
    return SpeedHandling(float(speed), gains, inner, top.value, top.frequency,
                         closed_loop_poles(pl, gains))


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
    lin = one_bicycle(p)
    return [at_speed(lin, float(v)) for v in speed_vector(speeds)]


def hqm_curve(p: ParameterInput, speed: float, omega: ArrayLike
              ) -> NDArray[np.float64] | None:
    """The HQM of ``p`` at ``speed`` m/s at each frequency ``omega`` rad/s (None if no gains)."""
    result = at_speed(p, speed)
    if result.gains is None:
        return None
    return metric.hqm(plant(p, speed), result.gains, omega)


__all__ = ["SpeedHandling", "handling", "hqm_curve"]
