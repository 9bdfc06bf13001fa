"""Exact sensitivities of critical speeds and eigenvalues to every parameter.

Derivatives come from CasADi's automatic differentiation of the generated
model, never from finite differences. A critical speed ``v*`` is a root of a
defining function ``F(p, v)`` (see :mod:`bikecore.speeds`), so by implicit
differentiation ``dv*/dp = -F_p / F_v``:

* weave: ``F`` is the Hurwitz determinant ``a3 a2 a1 - a4 a1**2 - a0 a3**2``
  divided by ``v**2``; the weave frequency ``sqrt(a1 / a3)`` then changes
  with ``p`` directly and through ``v*``;
* capsize: ``F = a0``, the constant coefficient of P(s, v);
* bifurcation: ``(s*, v*)`` solves ``P = dP/ds = 0``.

A simple eigenvalue ``s`` at fixed speed moves as ``ds/dp = -P_p / P_s``.
With standard deviations of the parameters, the first-order standard
deviation of a critical speed is ``sqrt(sum((dv*/dp_i * sigma_i)**2))``,
parameters taken as independent.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike, NDArray

from bikecore import model, polynomial
from bikecore.errors import ParameterError
from bikecore.model import PARAMETERS, ParameterInput, one_bicycle, speed_vector
from bikecore.polynomial import characteristic_expressions
from bikecore.speeds import CriticalSpeeds, critical_speeds


@functools.cache
def _functions() -> dict[str, ca.Function]:
    p = ca.SX.sym("p", len(PARAMETERS))
    v = ca.SX.sym("v")
    s = ca.SX.sym("s")
    a0, a1, a2, a3, a4 = characteristic_expressions(p, v)
    coeffs = ca.vertcat(a0, a1, a2, a3, a4)
    # Defining functions of the critical speeds (see the module docstring).
    hurwitz = polynomial.hurwitz_determinant([a0, a1, a2, a3, a4]) / v**2
    poly = polynomial.value([a0, a1, a2, a3, a4], s)
    dpoly = ca.jacobian(poly, s)
    omega = ca.sqrt(a1 / a3)
    double = ca.vertcat(poly, dpoly)
    out = {
        "coefficients_jac": ca.Function(
            "characteristic_coefficients_jac_params", [p, v],
            [coeffs, ca.jacobian(coeffs, p)], ["p", "v"], ["a", "da_dp"]),
        "weave": ca.Function(
            "weave_condition_jac", [p, v],
            [ca.jacobian(hurwitz, p), ca.jacobian(hurwitz, v),
             ca.jacobian(omega, p), ca.jacobian(omega, v)],
            ["p", "v"], ["dF_dp", "dF_dv", "domega_dp", "domega_dv"]),
        "capsize": ca.Function(
            "capsize_condition_jac", [p, v],
            [ca.jacobian(a0, p), ca.jacobian(a0, v)],
            ["p", "v"], ["dF_dp", "dF_dv"]),
        "double": ca.Function(
            "double_root_condition_jac", [p, s, v],
            [ca.jacobian(double, p), ca.jacobian(double, ca.vertcat(s, v))],
            ["p", "s", "v"], ["dG_dp", "dG_dsv"]),
    }
    return out


@dataclass(frozen=True)
class SpeedSensitivities:
    """Derivatives of the critical speeds with respect to each parameter.

    Each field maps every name in :data:`bikecore.PARAMETERS` to the
    derivative (units of the speed per unit of the parameter), or is
    ``None`` where the speed does not exist.
    """

    speeds: CriticalSpeeds
    weave: dict[str, float] | None
    weave_frequency: dict[str, float] | None
    capsize: dict[str, float] | None
    bifurcation: dict[str, float] | None

    def standard_deviations(self, sigma: Mapping[str, float]) -> dict[str, float | None]:
        """First-order standard deviations of each critical speed.

        Parameters
        ----------
        sigma : mapping
            Standard deviation of some or all parameters (others are exact).

        Returns
        -------
        dict
            ``{"weave": ..., "weave_frequency": ..., "capsize": ...,
            "bifurcation": ...}``, ``None`` where the speed does not exist.
        """
        unknown = sorted(set(sigma) - set(PARAMETERS))
        if unknown:
            raise ParameterError(
                f"unknown parameter name {', '.join(unknown)} in uncertainties: "
                f"allowed names are {', '.join(PARAMETERS)}")
        for name, value in sigma.items():
            if not (math.isfinite(value) and value >= 0):
                raise ParameterError(
                    f"uncertainty of {name} = {value}: a standard deviation "
                    f"must be a finite number >= 0")
        out: dict[str, float | None] = {}
        for field in ("weave", "weave_frequency", "capsize", "bifurcation"):
            grad = getattr(self, field)
            if grad is None:
                out[field] = None
                continue
            # hypot squares nothing: only a result beyond the largest double overflows
            sd = math.hypot(*(grad[n] * sigma.get(n, 0.0) for n in PARAMETERS))
            if not math.isfinite(sd):
                raise ParameterError(
                    f"uncertainties {', '.join(f'{n} = {v!r}' for n, v in sigma.items())}: "
                    f"the standard deviation they give the {_SPEED_WORDS[field]} is "
                    f"{sd!r}, not a finite number: give standard deviations within the rule "
                    f"of scale (bikecore.parameters.scale.uncertainty_bound)",
                    section="uncertainties")
            out[field] = sd
        return out


#: The critical speeds in words, by field of :class:`SpeedSensitivities`.
_SPEED_WORDS = {"weave": "weave speed", "weave_frequency": "weave frequency",
                "capsize": "capsize speed", "bifurcation": "bifurcation speed"}


def speed_sensitivities(p: ParameterInput) -> SpeedSensitivities:
    """Return exact derivatives of the critical speeds of the bicycle ``p``.

    Parameters
    ----------
    p : mapping or array_like
        Benchmark parameters of one bicycle.

    Returns
    -------
    SpeedSensitivities

    Examples
    --------
    >>> import bikecore
    >>> s = speed_sensitivities(bikecore.benchmark_parameters())
    >>> print(f"{s.weave['c']:.4f}")  # (m/s) per metre of trail
    11.4800
    """
    lin = one_bicycle(p)
    vec = lin.vector
    crit = critical_speeds(lin)
    f = _functions()

    def named(row: NDArray) -> dict[str, float]:
        return {n: float(x) for n, x in zip(PARAMETERS, np.ravel(row))}

    weave = freq = capsize = bif = None
    if crit.weave is not None:
        dF_dp, dF_dv, dw_dp, dw_dv = (np.asarray(x) for x in f["weave"](vec, crit.weave))
        dv = -dF_dp / dF_dv
        weave = named(dv)
        freq = named(dw_dp + dw_dv * dv)
    if crit.capsize is not None:
        dF_dp, dF_dv = (np.asarray(x) for x in f["capsize"](vec, crit.capsize))
        capsize = named(-dF_dp / dF_dv)
    if crit.bifurcation is not None and crit.bifurcation_eigenvalue is not None:
        dG_dp, dG_dsv = (np.asarray(x) for x in f["double"](
            vec, crit.bifurcation_eigenvalue, crit.bifurcation))
        dsv = -np.linalg.solve(dG_dsv, dG_dp)
        bif = named(dsv[1])
    return SpeedSensitivities(crit, weave, freq, capsize, bif)


def eigenvalue_sensitivities(p: ParameterInput, speeds: ArrayLike,
                             eigenvalues: ArrayLike | None = None
                             ) -> NDArray[np.complex128]:
    """Return d(eigenvalue)/d(parameter) at each speed.

    Parameters
    ----------
    p : mapping or array_like
        Benchmark parameters of one bicycle.
    speeds : float or array_like
        Forward speeds, m/s, shape (n,).
    eigenvalues : array_like, optional
        Eigenvalues at those speeds, shape (n, 4) (for example the labelled
        ones of :func:`bikecore.eig.modes`); computed if not given.

    Returns
    -------
    numpy.ndarray
        Complex, shape (n, 4, 26): the derivative of each eigenvalue with
        respect to each parameter, in :data:`bikecore.PARAMETERS` order.
        Undefined (inf or NaN) at a double eigenvalue.
    """
    lin = one_bicycle(p)
    v = speed_vector(speeds)
    if eigenvalues is None:
        lam = model.eigenvalues(lin, v)
    else:
        lam = np.asarray(eigenvalues, dtype=complex).reshape(v.size, 4)
    f = _functions()["coefficients_jac"]
    out = np.empty((v.size, 4, len(PARAMETERS)), dtype=complex)
    k = np.arange(5)
    for i, speed in enumerate(v):
        a, da = (np.asarray(x) for x in f(lin.vector, speed))
        a = a.ravel()
        for j, s in enumerate(lam[i]):
            powers = s ** k
            P_s = np.sum(k[1:] * a[1:] * s ** (k[1:] - 1))
            out[i, j] = -(powers @ da) / P_s
    return out
