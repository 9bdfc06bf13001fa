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

from bikecore.rider import loops
from bikecore.rider import neuromuscular as nm
from bikecore.rider.plant import Plant
from bikecore.rider.polynomials import (
    Poly,
    add,
    array,
    mul,
    scale,
    squared_magnitude_in_x,
    times_s,
)

#: The command filter of the metric, 400 / (s**2 + 40 s + 400) (ascending powers).
FILTER_NUMERATOR: Poly = [400.0]
FILTER_DENOMINATOR: Poly = [400.0, 40.0, 1.0]

#: Peak HQM bounding Levels 1 | 2 and 2 | 3.
LEVEL_BOUNDARIES: tuple[float, float] = (5.0, 8.0)

#: Frequency scale of the stationary-point polynomial, rad/s (conditioning only).
_OMEGA_SCALE = 10.0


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


def _stationary_frequencies(num: NDArray[np.float64], den: NDArray[np.float64]
                            ) -> NDArray[np.float64]:
    """Every omega >= 0 where d|num/den|**2/d omega = 0, from one polynomial in x."""
    n2 = npoly.polytrim(_mag2(num), 0.0)
    d2 = npoly.polytrim(_mag2(den), 0.0)
    cross = npoly.polysub(npoly.polymul(npoly.polyder(n2), d2),
                          npoly.polymul(n2, npoly.polyder(d2)))
    cross = cross / np.max(np.abs(cross))
    trimmed = np.trim_zeros(cross, "b")
    roots: list[complex] = list(npoly.polyroots(trimmed)) if trimmed.size > 1 else []
    xs = [r.real for r in roots if r.real > 0 and abs(r.imag) <= 1e-7 * abs(r)]
    return _OMEGA_SCALE * np.sqrt(np.array([0.0, *xs]))


def _mag2(a: NDArray[np.float64]) -> NDArray[np.float64]:
    return squared_magnitude_in_x(a, _OMEGA_SCALE)


def _log_slope(num: NDArray[np.float64], den: NDArray[np.float64], omega: float
               ) -> tuple[float, float]:
    """``g = d ln|H|**2 / d omega`` and ``dg/d omega`` at ``omega``, H = num / den."""
    def g(w: float) -> float:
        s = 1j * w
        dn = npoly.polyval(s, npoly.polyder(num)) / npoly.polyval(s, num)
        dd = npoly.polyval(s, npoly.polyder(den)) / npoly.polyval(s, den)
        return float(2 * np.real(1j * (dn - dd)))
    h = 1e-6 * max(omega, 1.0)
    return g(omega), (g(omega + h) - g(omega - h)) / (2 * h)


def _polish(num: NDArray[np.float64], den: NDArray[np.float64], omega: float) -> float:
    for _ in range(20):
        g, dg = _log_slope(num, den, omega)
        if dg == 0:
            break
        step = g / dg
        omega -= step
        if abs(step) <= 1e-13 * max(omega, 1.0):
            break
    return omega


def peak(plant: Plant, gains: loops.Gains) -> Peak:
    """The HQM's maximum over all frequencies, at a stationary point (see the module)."""
    t = metric_transfer(plant, gains)
    num, den = array(t.numerator), array(t.denominator)
    candidates = _stationary_frequencies(num, den)
    values = hqm(plant, gains, candidates)
    best = float(candidates[int(np.argmax(values))])
    if best > 0:
        best = _polish(num, den, best)
    return Peak(float(hqm(plant, gains, [best])[0]), best)


def level(peak_value: float | None) -> int | None:
    """The handling level 1, 2 or 3 of a peak HQM (None for None)."""
    if peak_value is None or not np.isfinite(peak_value):
        return None
    return 1 + sum(peak_value > b for b in LEVEL_BOUNDARIES)


__all__ = ["LEVEL_BOUNDARIES"]


