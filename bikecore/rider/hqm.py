"""The handling quality metric (HQM), its exact peak over frequency, and its levels.

Hess, Moore and Hubbard (2012), after Hess (2006): the HQM is the magnitude
of the transfer from the roll command to the rate signal the rider feeds
back in the roll-rate loop, divided by the roll gain, with the steer,
roll-rate and roll loops closed (Moore, Hubbard and Hess 2016, eq. 2,
``HQM = |U_M / C (j omega)| / |K_p|``). The rate signal, as HumanControl's
``WhippleModel.mdl`` wires it for the metric, is what enters the roll-rate
summing junction, ``U = phi' + delta / k_rollrate`` (the roll rate and the
steer loop's feedback referred to the same point), and the command is first
passed through the filter ``400 / (s**2 + 40 s + 400)`` (``handlingFilterNum``
and ``handlingFilterDen`` of ``generate_data.m``). With the loop
polynomials of :mod:`bikecore.rider.loops`::

    HQM(omega) = |F(j omega)| |k_steer n (k_rollrate s N_phi + N_delta)(j omega)|
                 / |P3(j omega)|.

The peak is the true maximum over frequency: ``HQM**2`` is a ratio of
polynomials in ``x = omega**2``, so its stationary points are the
nonnegative real roots of ``N' D - N D'``, all of them, and the largest
value among them (``x = 0`` included) is the peak, polished by Newton's
method on ``d HQM**2 / d omega = 0``. Levels (Moore, Hubbard and Hess 2016,
after Hess 2006: Level 1 little, Level 2 moderate, Level 3 significant rider
compensation) are bounded by peak HQM 5 and 8, the lines HumanControl's
``bmd2016.m`` draws; they hold for a roll loop crossing over at 2 rad/s.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.polynomial import polynomial as npoly
from numpy.typing import ArrayLike, NDArray

from bikecore.rider import kernel, loops, numeric
from bikecore.rider import neuromuscular as nm
from bikecore.rider.plant import Plant
from bikecore.rider.polynomials import (
    Poly,
    add,
    array,
    mul,
    scale,
    times_s,
)

#: The command filter of the metric, 400 / (s**2 + 40 s + 400) (ascending powers).
FILTER_NUMERATOR: Poly = [400.0]
FILTER_DENOMINATOR: Poly = [400.0, 40.0, 1.0]

#: Peak HQM bounding Levels 1 | 2 and 2 | 3.
LEVEL_BOUNDARIES: tuple[float, float] = (5.0, 8.0)

#: Frequency scale of the stationary-point polynomial, rad/s (conditioning only).
OMEGA_SCALE = 10.0


def metric_transfer(plant: Plant, gains: loops.Gains) -> loops.Loop:
    """Numerator and denominator of the HQM transfer, filter included."""
    rate = add(scale(times_s(plant.lean), gains.roll_rate), plant.steer)
    num = scale(mul(rate, FILTER_NUMERATOR), gains.steer * nm.NUMERATOR[0])
    den = mul(loops.roll_closed(plant, gains.steer, gains.roll_rate, gains.roll),
              FILTER_DENOMINATOR)
    return loops.Loop(num, den)


def hqm(plant: Plant, gains: loops.Gains, omega: ArrayLike) -> NDArray[np.float64]:
    """The HQM at each frequency ``omega`` (rad/s)."""
    t = metric_transfer(plant, gains)
    s = 1j * np.asarray(omega, dtype=float)
    return np.asarray(np.abs(npoly.polyval(s, array(t.numerator))
                             / npoly.polyval(s, array(t.denominator))))


class Peak(NamedTuple):
    """The HQM's maximum over frequency and where it is."""

    value: float
    frequency: float


def peak(plant: Plant, gains: loops.Gains) -> Peak:
    """The HQM's maximum over all frequencies, at a stationary point (see the module).

    Computed in C (:mod:`bikecore.rider.kernel`): the stationary points'
    polynomial's roots by the Aberth-Ehrlich iteration, the largest value's
    frequency polished by Newton's method.
    """
    t = metric_transfer(plant, gains)
    row = np.concatenate([array(t.numerator), array(t.denominator), [OMEGA_SCALE]])
    value, frequency = kernel.run("rider_peak", row, 2)[0]
    return Peak(float(value), float(frequency))


def local_maxima(plant: Plant, gains: loops.Gains) -> list[float]:
    """The frequencies of the HQM's local maxima over frequency > 0, rad/s, ascending.

    The stationary points of the HQM's transfer function where it is largest
    about them (:func:`bikecore.rider.numeric.local_maxima`); the peak is the
    largest of these and of the value at zero frequency.
    """
    t = metric_transfer(plant, gains)
    return sorted(numeric.local_maxima(array(t.numerator), array(t.denominator), OMEGA_SCALE))


def level(peak_value: float | None) -> int | None:
    """The handling level 1, 2 or 3 of a peak HQM (None for None)."""
    if peak_value is None or not np.isfinite(peak_value):
        return None
    return 1 + sum(peak_value > b for b in LEVEL_BOUNDARIES)


__all__ = ["LEVEL_BOUNDARIES"]


