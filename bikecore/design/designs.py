"""Designs to bicycles: a design's free variables set in each configuration.

A design is a value for each free variable of a study; with the couplings it
sets some benchmark parameters of each configuration, and every other
parameter keeps the configuration's own value. The same assignments build
numbers (NumPy) and CasADi expressions.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bikecore.design.cache import per_study
from bikecore.design.study import Study
from bikecore.design.variables import parameter_of, to_parameter
from bikecore.errors import ParameterError
from bikecore.parameters.facts import PARAMETERS


def design_vector(study: Study, variables: Mapping[str, float] | None) -> NDArray:
    """The free variables as a vector; the start value for those not given."""
    x = np.array([v.start for v in study.variables])
    if variables is None:
        return x
    keys = study.keys
    for key, value in variables.items():
        if key not in keys:
            raise ParameterError(
                f"unknown design variable {key!r}: the free variables of study "
                f"{study.name} are {', '.join(keys)}")
        if isinstance(value, bool) or not isinstance(
                value, (int, float, np.integer, np.floating)) or not math.isfinite(value):
            raise ParameterError(f"design variable {key} = {value!r}: it must be a "
                                 f"finite number ({study.variables[keys.index(key)].unit})")
        x[keys.index(key)] = float(value)
    return x


def assignments(study: Study, cfg: str, x: Sequence[Any] | NDArray) -> list[tuple[int, Any]]:
    """(parameter index, value) pairs a design ``x`` sets in configuration ``cfg``."""
    return assign([(v.configuration, v.name) for v in study.variables],
                  [(c.configuration, c.name, c.source, c.offset) for c in study.couplings],
                  cfg, x)


def assign(variables: Sequence[tuple[str, str]],
           couplings: Sequence[tuple[str, str, str, Any]], cfg: str,
           x: Sequence[Any] | NDArray) -> list[tuple[int, Any]]:
    """(parameter index, value) pairs a design ``x`` sets in configuration ``cfg``.

    ``variables`` are the free variables' ``(configuration, name)``,
    ``couplings`` the couplings' ``(configuration, name, source key,
    offset)``; offsets and ``x`` may be numbers or CasADi expressions.
    """
    index = {f"{c}.{n}": k for k, (c, n) in enumerate(variables)}
    out = []
    for k, (c, name) in enumerate(variables):
        if c == cfg:
            out.append((PARAMETERS.index(parameter_of(name)), to_parameter(name, x[k])))
    for c, name, source, offset in couplings:
        if c == cfg:
            value = x[index[source]] + offset
            out.append((PARAMETERS.index(parameter_of(name)), to_parameter(name, value)))
    return out


@per_study
def own_vectors(study: Study) -> NDArray:
    """The configurations' own benchmark parameters, one row each (cached per study)."""
    out = np.array([[p[n] for n in PARAMETERS] for p in study.configurations.values()],
                   dtype=float)
    out.setflags(write=False)
    return out


def config_vectors(study: Study, x: Sequence[float] | NDArray) -> NDArray:
    """The benchmark parameters of every configuration at design ``x``, one row each."""
    vecs = own_vectors(study).copy()
    for row, cfg in enumerate(study.configurations):
        for i, value in assignments(study, cfg, x):
            vecs[row, i] = value
    return vecs


def config_vector(study: Study, cfg: str, x: Sequence[float] | NDArray) -> NDArray:
    """The benchmark parameter vector of configuration ``cfg`` at design ``x``."""
    vec = own_vectors(study)[list(study.configurations).index(cfg)].copy()
    for i, value in assignments(study, cfg, x):
        vec[i] = value
    return vec


def design_parameters(study: Study, variables: Mapping[str, float] | None = None
                      ) -> dict[str, dict[str, float]]:
    """Return each configuration's benchmark parameters for a design.

    Parameters
    ----------
    study : Study
    variables : mapping, optional
        Free-variable key -> value; the start value for those not given.

    Returns
    -------
    dict
        Configuration name -> its 26 benchmark parameters (SI units, ``lam``
        in radians). Free and coupled variables are set; every other
        parameter is the configuration's own.
    """
    x = design_vector(study, variables)
    return {cfg: dict(zip(PARAMETERS, (float(a) for a in config_vector(study, cfg, x))))
            for cfg in study.configurations}


def all_variables(study: Study, x: NDArray) -> dict[str, float]:
    """Free variables (key -> value) then coupled ones, at design ``x``."""
    out = dict(zip(study.keys, (float(a) for a in x)))
    for c in study.couplings:
        out[c.key] = out[c.source] + c.offset
    return out
