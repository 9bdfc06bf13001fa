"""Exact derivatives of the gains, the HQM peak and the least stable pole.

Every quantity of :mod:`bikecore.rider.analysis` is defined by equations
``R(p, z) = 0`` in unknowns ``z`` and then an explicit ``y(p, z)``:

* ``(k_steer, w1)``: the steer loop's characteristic polynomial vanishes at
  ``w1 u(0.1289)`` (real and imaginary parts);
* ``(k_rollrate, w2)``: likewise the roll-rate loop's at ``w2 u(0.0855)``;
* ``w*``: ``d ln HQM**2 / d omega = 0`` at the peak;
* ``(sigma, w)``: the closed loop's polynomial ``P5`` vanishes at the least
  stable pole ``sigma + j w`` (only ``sigma`` if that pole is real);

and ``y`` holds the five gains (the outer three explicit, by crossover),
the peak HQM at ``w*`` and ``w*``, and ``sigma``. All of it is one CasADi
expression of the benchmark parameter vector through the generated
canonical matrices, so by implicit differentiation

    dy/dp = y_p - y_z R_z^-1 R_p

exactly, with no finite difference; it holds where the peak and the pole
are simple (the peak is then differentiable, the envelope theorem's case).
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np
from numpy.typing import NDArray

from bikecore.model import ParameterInput, one_bicycle
from bikecore.parameters.facts import PARAMETERS
from bikecore.rider import hqm as metric
from bikecore.rider import loops
from bikecore.rider.analysis import SpeedHandling, at_speed
from bikecore.rider.crossover import FREQUENCIES, crossover_gain
from bikecore.rider.gains import ROLL_RATE_DAMPING, STEER_DAMPING, ray
from bikecore.rider.plant import plant, symbolic_plant
from bikecore.rider.polynomials import add, evaluate, on_axis, scale

#: The differentiated quantities, in the order of :attr:`HandlingDerivatives.values`.
QUANTITIES: tuple[str, ...] = ("steer", "roll_rate", "roll", "heading", "lateral",
                               "hqm_peak", "hqm_peak_frequency", "least_stable_real")


def _on_ray(poly: list[ca.SX], omega: ca.SX, zeta: float) -> list[ca.SX]:
    u = ray(zeta)
    return list(evaluate(poly, omega * u.real, omega * u.imag))


def _log_magnitude2(t: loops.Loop, omega: ca.SX) -> ca.SX:
    nr, ni = on_axis(t.numerator, omega)
    dr, di = on_axis(t.denominator, omega)
    return ca.log(nr * nr + ni * ni) - ca.log(dr * dr + di * di)


#: Unknowns of :func:`implicit_equations`: the two placements, the peak, the pole.
UNKNOWNS: tuple[str, ...] = ("k_steer", "steer_frequency", "k_rollrate", "rollrate_frequency",
                             "hqm_peak_frequency", "pole_real", "pole_imag")


def implicit_equations(p: ca.SX, v: Any, z: ca.SX) -> tuple[ca.SX, ca.SX, ca.SX]:
    """``(R, y, curvature)``: the defining equations and :data:`QUANTITIES`.

    ``p`` is the parameter vector (symbols or expressions of a design), ``v``
    the speed and ``z`` the :data:`UNKNOWNS`, 7 of them, or 6 when the least
    stable pole is real, or the first 5 without the pole (``y`` then lacks
    its last entry). A third output is ``d**2 ln HQM**2 / d omega**2`` at the
    peak, negative at a maximum. The expressions are built once per length
    of ``z`` as a function of symbols (:func:`_equations_function`) and
    called on ``(p, v, z)``: a design with many configurations and speeds
    builds them once.
    """
    res, y, curvature = _equations_function(int(z.shape[0]))(p, v, z)
    return res, y, curvature


@functools.cache
def _equations_function(n_unknowns: int) -> ca.Function:
    """:func:`_equations` as one function of ``(p, v, z)``, ``z`` of ``n_unknowns``."""
    p = ca.SX.sym("p", len(PARAMETERS))
    v = ca.SX.sym("v")
    z = ca.SX.sym("z", n_unknowns)
    return ca.Function("handling_equations", [p, v, z], list(_equations(p, v, z)))


def _equations(p: ca.SX, v: Any, z: ca.SX) -> tuple[ca.SX, ca.SX, ca.SX]:
    """The expressions of :func:`implicit_equations`."""
    complex_pole = z.shape[0] == 7
    with_pole = z.shape[0] > 5
    plant = symbolic_plant(p, v)
    k_steer, w1, k_rate, w2, w_peak = (z[i] for i in range(5))
    a, b = loops.steer_parts(plant)
    r = _on_ray(add(a, scale(b, k_steer)), w1, STEER_DAMPING)
    r += _on_ray(loops.roll_rate_closed(plant, k_steer, k_rate), w2, ROLL_RATE_DAMPING)
    k_roll = crossover_gain(loops.roll_loop(plant, k_steer, k_rate), FREQUENCIES["roll"],
                            sqrt=ca.sqrt)
    k_head = crossover_gain(loops.heading_loop(plant, k_steer, k_rate, k_roll),
                            FREQUENCIES["heading"], sqrt=ca.sqrt)
    partial = loops.Gains(k_steer, k_rate, k_roll, k_head, 0)
    k_lat = crossover_gain(loops.lateral_loop(plant, partial), FREQUENCIES["lateral"],
                           sqrt=ca.sqrt)
    gains = partial._replace(lateral=k_lat)
    log_h2 = _log_magnitude2(metric.metric_transfer(plant, gains), w_peak)
    slope = ca.jacobian(log_h2, w_peak)
    r.append(slope)
    y = [k_steer, k_rate, k_roll, k_head, k_lat, ca.exp(log_h2 / 2), w_peak]
    if with_pole:
        pole = evaluate(loops.closed(plant, gains), z[5], z[6] if complex_pole else 0)
        r += list(pole) if complex_pole else [pole[0]]
        y.append(z[5])
    return ca.vertcat(*r), ca.vertcat(*y), ca.jacobian(slope, w_peak)


@functools.cache
def _system(n_unknowns: int) -> ca.Function:
    """``(p, v, z) -> [R; y; R_z; R_p; y_z; y_p]``, the matrices by columns, in one vector.

    ``z`` has 7 entries, 6 if the pole is real, 5 without the pole. One
    dense output costs one conversion to NumPy (:func:`_parts` splits it).
    """
    p = ca.SX.sym("p", len(PARAMETERS))
    v = ca.SX.sym("v")
    z = ca.SX.sym("z", n_unknowns)
    res, y, _ = _equations(p, v, z)
    parts = [res, y, ca.jacobian(res, z), ca.jacobian(res, p), ca.jacobian(y, z),
             ca.jacobian(y, p)]
    return ca.Function("handling_implicit", [p, v, z], [ca.vertcat(*(ca.vec(m) for m in parts))])


def _parts(out: NDArray[np.float64], n_z: int) -> list[NDArray[np.float64]]:
    """``R, y, R_z, R_p, y_z, y_p`` of :func:`_system`'s output."""
    n_y, n_p = len(QUANTITIES) - (n_z == 5), len(PARAMETERS)
    shapes = [(n_z, 1), (n_y, 1), (n_z, n_z), (n_z, n_p), (n_y, n_z), (n_y, n_p)]
    ends = np.cumsum([a * b for a, b in shapes])
    return [out[end - a * b:end].reshape((a, b), order="F")
            for (a, b), end in zip(shapes, ends, strict=True)]


def _jacobian(vector: NDArray[np.float64], speed: float, z: NDArray[np.float64]
              ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(y, dy/dp)`` at the unknowns ``z``, polished first where they are not at round-off."""
    f = _system(z.size)
    parts = _parts(np.asarray(f(vector, speed, z)).ravel(), z.size)
    for _ in range(3):  # polish on the differentiated equations where they are not met
        step = np.linalg.solve(parts[2], parts[0].ravel())
        if np.all(np.abs(step) <= POLISHED * (1 + np.abs(z))):
            break
        z = z - step
        parts = _parts(np.asarray(f(vector, speed, z)).ravel(), z.size)
    _res, y, rz, rp, yz, yp = parts
    return y.ravel(), yp - yz @ np.linalg.solve(rz, rp)


#: The Newton step on the differentiated equations below which the unknowns
#: (Newton-polished by the compiled rider model) are taken as they are,
#: relative to ``1 + |z|``.
POLISHED = 1e-12


@dataclass(frozen=True)
class HandlingDerivatives:
    """Values of :data:`QUANTITIES` at one speed and their derivatives.

    ``gradients[q][name]`` is the derivative of quantity ``q`` with respect
    to parameter ``name`` (units of ``q`` per unit of the parameter).
    """

    speed: float
    values: dict[str, float]
    gradients: dict[str, dict[str, float]]
    #: The local maxima asked for, in order; None where none was found.
    local_peaks: tuple[LocalPeak | None, ...] = ()


@dataclass(frozen=True)
class LocalPeak:
    """A local maximum of the HQM over frequency and its value's gradient.

    ``gradient`` is over the parameter vector (in the order of
    :data:`bikecore.parameters.facts.PARAMETERS`); by the envelope theorem
    it is the HQM's derivative at the fixed frequency, the rider's gains
    moving with the parameters.
    """

    frequency: float
    value: float
    gradient: NDArray[np.float64]


def unknowns(h: SpeedHandling) -> NDArray[np.float64]:
    """The :data:`UNKNOWNS` at a computed speed (6 if the least stable pole is real)."""
    assert h.inner is not None and h.least_stable_pole is not None
    s = h.least_stable_pole
    z = [h.inner.steer.gain, h.inner.steer.frequency, h.inner.roll_rate.gain,
         h.inner.roll_rate.frequency, h.hqm_peak_frequency, s.real]
    if s.imag > 0:
        z.append(s.imag)
    return np.array(z, dtype=float)


#: A frequency asked for within this relative distance of the peak's is the peak.
SAME_PEAK = 0.02
#: A local maximum farther than this factor from the frequency asked for is not its.
NEAREST_FACTOR = 1.5


def _local_peaks(vector: NDArray[np.float64], speed: float, h: SpeedHandling,
                 top: LocalPeak, frequencies: Sequence[float]) -> tuple[LocalPeak | None, ...]:
    """The local maximum of the HQM nearest each of ``frequencies`` rad/s, with its gradient.

    The maxima are those of :func:`bikecore.rider.hqm.local_maxima`; ``top``
    is the peak's;
    zero frequency is the HQM's value there, maximum or not. None where no
    maximum is within :data:`NEAREST_FACTOR` of the frequency.
    """
    assert h.gains is not None and h.inner is not None
    inner = [h.inner.steer.gain, h.inner.steer.frequency, h.inner.roll_rate.gain,
             h.inner.roll_rate.frequency]

    def at(w: float) -> LocalPeak:
        y, jac = _jacobian(vector, speed, np.array([*inner, w], dtype=float))
        return LocalPeak(float(y[6]), float(y[5]), jac[5])

    def same(w: float) -> bool:
        return abs(w - top.frequency) <= SAME_PEAK * top.frequency

    maxima: list[float] | None = None
    out: list[LocalPeak | None] = []
    for w in frequencies:
        if same(w) or w == 0:
            out.append(top if same(w) else at(0.0))
            continue
        if maxima is None:
            maxima = metric.local_maxima(plant(vector, speed), h.gains)
        near = min(maxima, key=lambda m: abs(np.log(m / w)), default=None)
        if near is None or max(near / w, w / near) > NEAREST_FACTOR:
            out.append(None)
        else:
            out.append(top if same(near) else at(near))
    return tuple(out)


def derivatives(p: ParameterInput, speed: float, frequencies: Sequence[float] = ()
                ) -> HandlingDerivatives | None:
    """Exact derivatives of the handling quantities of ``p`` at ``speed`` m/s.

    None where the gains do not exist. At a peak at zero frequency (the HQM
    falling as the frequency rises; the HQM is even in frequency) the
    frequency stays zero and its gradient is zero. With
    ``frequencies`` (rad/s), also the local maximum of the HQM over
    frequency nearest each (:attr:`HandlingDerivatives.local_peaks`).
    """
    lin = one_bicycle(p)
    h = at_speed(lin, speed)
    if h.gains is None or h.hqm_peak_frequency is None:
        return None
    try:
        y, jac = _jacobian(lin.vector, speed, unknowns(h))
    except np.linalg.LinAlgError:  # a peak at zero frequency where the HQM is flat
        return None
    top = LocalPeak(float(y[6]), float(y[5]), jac[5])
    local = _local_peaks(lin.vector, speed, h, top, frequencies) if frequencies else ()
    values = dict(zip(QUANTITIES, y.ravel().tolist(), strict=True))
    grads = {q: dict(zip(PARAMETERS, row.tolist(), strict=True))
             for q, row in zip(QUANTITIES, jac, strict=True)}
    return HandlingDerivatives(float(speed), values, grads, local)


__all__ = ["HandlingDerivatives", "LocalPeak", "derivatives"]
