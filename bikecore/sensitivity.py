"""Exact sensitivities of critical speeds and eigenvalues to every parameter.

Derivatives come from CasADi's automatic differentiation of the generated
model (:mod:`bikecore.sensitivity_expr`, compiled to C with the other
analyses), never from finite differences. A critical speed ``v*`` is a root of a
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

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bikecore import compiled, model
from bikecore.errors import ParameterError
from bikecore.model import ParameterInput, one_bicycle
from bikecore.parameters.facts import PARAMETERS
from bikecore.parameters.inputs import speed_vector
from bikecore.speeds import CriticalSpeeds, critical_speeds

#: The number of parameters.
_N = len(PARAMETERS)


def _evaluate(name: str, rows: NDArray[np.float64]) -> NDArray[np.float64]:
    """Function ``name`` of :mod:`bikecore.sensitivity_expr` on each row: (n, its outputs).

    The compiled C where it is available, else CasADi's virtual machine.
    """
    out = compiled.batch(name, rows, compiled.output_length(name))
    if out is None:
        # The derivatives are built, with CasADi, only where there is no compiled path.
        from bikecore import registry

        f = registry.BUILDERS[name]()
        out = np.asarray(f.map(rows.shape[0])(rows.T)).T.reshape(rows.shape[0], -1)
    return out


def _one(name: str, vec: NDArray[np.float64], *values: float) -> NDArray[np.float64]:
    """:func:`_evaluate` of one bicycle's vector followed by ``values``."""
    return _evaluate(name, np.concatenate([vec, values])[None, :])[0]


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

    def named(row: NDArray) -> dict[str, float]:
        return {n: float(x) for n, x in zip(PARAMETERS, np.ravel(row))}

    weave = freq = capsize = bif = None
    if crit.weave is not None:
        out = _one("sensitivity_weave", vec, crit.weave)
        dF_dp, dF_dv, dw_dp, dw_dv = out[:_N], out[_N], out[_N + 1:2 * _N + 1], out[2 * _N + 1]
        dv = -dF_dp / dF_dv
        weave = named(dv)
        freq = named(dw_dp + dw_dv * dv)
    if crit.capsize is not None:
        out = _one("sensitivity_capsize", vec, crit.capsize)
        capsize = named(-out[:_N] / out[_N])
    if crit.bifurcation is not None and crit.bifurcation_eigenvalue is not None:
        out = _one("sensitivity_double", vec, crit.bifurcation_eigenvalue, crit.bifurcation)
        # Each matrix stacked column by column.
        dG_dp, dG_dsv = out[:2 * _N].reshape(_N, 2).T, out[2 * _N:].reshape(2, 2).T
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
    rows = np.concatenate([np.tile(lin.vector, (v.size, 1)), v[:, None]], axis=1)
    coefficients = _evaluate("sensitivity_coefficients", rows)
    out = np.empty((v.size, 4, len(PARAMETERS)), dtype=complex)
    k = np.arange(5)
    for i in range(v.size):
        # a, then da/dp (5, 26) stacked column by column.
        a, da = coefficients[i, :5], coefficients[i, 5:].reshape(_N, 5).T
        for j, s in enumerate(lam[i]):
            powers = s ** k
            P_s = np.sum(k[1:] * a[1:] * s ** (k[1:] - 1))
            out[i, j] = -(powers @ da) / P_s
    return out
