"""Exploring a study's designs: weave curves and objective maps.

For two free variables, :func:`weave_curves` traces each configuration's
curve of designs meeting its weave target (Newton's method with the exact
derivative ``dv/dx = -H_x / H_v``, continued along the curve) and refines
where two curves cross; :func:`objective_map` evaluates the objective on a
grid.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bikecore.design.evaluation import evaluate_at
from bikecore.design.problem import Problem
from bikecore.design.study import Study, Variable, config_vector
from bikecore.errors import ParameterError
from bikecore.speeds import critical_speeds


@dataclass(frozen=True)
class Crossing:
    """A design at which two configurations both meet their weave targets."""

    configurations: tuple[str, str]
    variables: dict[str, float]
    objective: float


@dataclass(frozen=True)
class WeaveCurves:
    """For a two-variable study, the designs meeting each weave target.

    Attributes
    ----------
    keys : (str, str)
        The free variables: ``keys[0]`` on the grid, ``keys[1]`` solved for.
    grid : numpy.ndarray
        Values of the first variable.
    curves : dict
        Configuration -> values of the second variable at which its weave
        speed equals its target (NaN where there is none), shape of ``grid``.
    targets : dict
        Configuration -> its weave-speed target, m/s.
    crossings : tuple of Crossing
        Where two curves cross: designs meeting both targets exactly.
    """

    keys: tuple[str, str]
    grid: NDArray[np.float64]
    curves: dict[str, NDArray[np.float64]]
    targets: dict[str, float]
    crossings: tuple[Crossing, ...]


@dataclass(frozen=True)
class ObjectiveMap:
    """The objective on a grid of two free variables; ``objective[j, i]`` at ``(x[i], y[j])``."""

    keys: tuple[str, str]
    x: NDArray[np.float64]
    y: NDArray[np.float64]
    objective: NDArray[np.float64]


def two_variables(study: Study, what: str) -> tuple[Variable, Variable]:
    """The study's two free variables; refuse a study with another number."""
    if len(study.variables) != 2:
        raise ParameterError(
            f"{what} needs a study with two free variables; study {study.name} "
            f"has {len(study.variables)}: {', '.join(study.keys)}")
    return study.variables[0], study.variables[1]


def weave_targets(problem: Problem) -> dict[str, float]:
    """Configuration -> weave-speed target, from the terms that set one."""
    out: dict[str, float] = {}
    for t in problem.study.objective:
        for cfg, value in t.weave_targets(problem.reference).items():
            out.setdefault(cfg, value)
    return {c: v for c, v in out.items() if v is not None}


def has_weave_target(study: Study) -> bool:
    """Whether a term of the study sets a weave-speed target."""
    ref = Problem(study).reference
    return any(t.weave_targets(ref) for t in study.objective)


def _default_grid(v: Variable, n: int) -> NDArray:
    lo = v.lower if math.isfinite(v.lower) else v.start - 0.2 * v.scale
    hi = v.upper if math.isfinite(v.upper) else v.start + 0.2 * v.scale
    return np.linspace(lo, hi, n)


def _weave_and_slope(problem: Problem, cfg: str, x: NDArray) -> tuple[float | None, NDArray]:
    """Weave speed of ``cfg`` at design x and its exact gradient dv/dx."""
    v = critical_speeds(config_vector(problem.study, cfg, x)).weave
    if v is None:
        return None, np.full(len(x), np.nan)
    _, hx, hv = (np.asarray(a) for a in problem.weave_jac[cfg](x, v, problem.numbers))
    return v, -hx.ravel() / hv.item()


@dataclass(frozen=True)
class _Curve:
    """One configuration's weave target over the grid, for :func:`_trace`."""

    cfg: str
    target: float
    span: float


def _solve_second(problem: Problem, c: _Curve, x1: float, guess: float) -> float | None:
    """Newton on weave(x1, x2) - target = 0 for x2, from ``guess``."""
    x2 = guess
    for _ in range(40):
        v, slope = _weave_and_slope(problem, c.cfg, np.array([x1, x2]))
        if v is None or not math.isfinite(slope[1]) or slope[1] == 0:
            return None
        step = (v - c.target) / slope[1]
        step = max(-0.1 * c.span, min(0.1 * c.span, step))
        x2 -= step
        if abs(v - c.target) < 1e-11 and abs(step) < 1e-10 * c.span:
            return x2
    return None


def _trace(problem: Problem, c: _Curve, xs: NDArray, first: int, seed: float) -> NDArray:
    """Continue a curve from ``xs[first]`` outward, along its tangent."""
    ys = np.full(xs.shape, np.nan)
    ys[first] = seed
    for order in (range(first + 1, xs.size), range(first - 1, -1, -1)):
        last_x, last_y = xs[first], seed
        for i in order:
            _, slope = _weave_and_slope(problem, c.cfg, np.array([last_x, last_y]))
            tangent = -slope[0] / slope[1] if slope[1] else 0.0
            guess = last_y + tangent * (xs[i] - last_x)
            found = _solve_second(problem, c, xs[i], guess)
            if found is None:
                found = _solve_second(problem, c, xs[i], last_y)
            if found is not None:
                ys[i] = found
                last_x, last_y = xs[i], found
    return ys


def weave_curves(study: Study, grid: ArrayLike | None = None, n: int = 41) -> WeaveCurves:
    """Trace, for a two-variable study, the designs meeting each weave target.

    For each configuration with a weave-speed target (from a
    ``weave_match`` term, or a ``target`` on its ``weave_speed``) and each
    value of the first free variable on ``grid``, the second is found by
    Newton's method on ``weave(x1, x2) - target = 0`` with the exact
    derivative ``dv/dx2 = -H_x2 / H_v``, starting from the neighbouring
    solution extrapolated along the curve's tangent (continuation), outward
    from the study's start. Where two curves cross, the crossing is refined
    by Newton's method on both targets at once: there both targets are met.

    Parameters
    ----------
    study : Study
        With exactly two free variables (e.g. head angle and trail).
    grid : array_like, optional
        Values of the first variable; default ``n`` values across its bounds.
    n : int, optional
        Grid size when ``grid`` is not given.

    Returns
    -------
    WeaveCurves

    Raises
    ------
    ParameterError
        If the study does not have two free variables or no weave target.
    """
    v1, v2 = two_variables(study, "weave_curves")
    problem = Problem(study)
    targets = weave_targets(problem)
    if not targets:
        raise ParameterError(
            f"study {study.name} has no weave-speed target: weave_curves needs a "
            f"weave_match term or a target on a weave_speed")
    xs = np.asarray(_default_grid(v1, n) if grid is None else grid, dtype=float)
    span = (v2.upper - v2.lower) if math.isfinite(v2.upper - v2.lower) else v2.scale
    curves: dict[str, NDArray] = {}
    for cfg, target in targets.items():
        c = _Curve(cfg, target, span)
        first = int(np.argmin(np.abs(xs - v1.start)))
        seed = _solve_second(problem, c, xs[first], v2.start)
        curves[cfg] = (np.full(xs.shape, np.nan) if seed is None
                       else _trace(problem, c, xs, first, seed))
    crossings = _crossings(problem, xs, curves, targets)
    return WeaveCurves((v1.key, v2.key), xs, curves, targets, tuple(crossings))


def _crossing_guesses(xs: NDArray, ya: NDArray, yb: NDArray) -> list[NDArray]:
    """Where the curves ``ya`` and ``yb`` cross between grid points, interpolated."""
    d = ya - yb
    out = []
    for i in range(xs.size - 1):
        if not (np.isfinite(d[i]) and np.isfinite(d[i + 1])) or d[i] * d[i + 1] > 0:
            continue
        t = d[i] / (d[i] - d[i + 1]) if d[i] != d[i + 1] else 0.0
        out.append(np.array([xs[i] + t * (xs[i + 1] - xs[i]),
                             ya[i] + t * (ya[i + 1] - ya[i])]))
    return out


def _crossings(problem: Problem, xs: NDArray, curves: Mapping[str, NDArray],
               targets: Mapping[str, float]) -> list[Crossing]:
    out: list[Crossing] = []
    names = list(curves)
    for a_i, a in enumerate(names):
        for b in names[a_i + 1:]:
            for x in _crossing_guesses(xs, curves[a], curves[b]):
                found = _newton_two(problem, (a, b), targets, x)
                if found is None or any(
                        np.allclose(found, list(c.variables.values()), rtol=1e-9, atol=1e-12)
                        and set(c.configurations) == {a, b} for c in out):
                    continue
                keys = problem.study.keys
                value = evaluate_at(problem, np.asarray(found, dtype=float),
                                    derivatives=False).objective
                out.append(Crossing((a, b), dict(zip(keys, (float(v) for v in found))), value))
    return out


def _newton_two(problem: Problem, cfgs: tuple[str, str], targets: Mapping[str, float],
                x: NDArray) -> NDArray | None:
    for _ in range(40):
        rows, res = [], []
        for c in cfgs:
            v, slope = _weave_and_slope(problem, c, x)
            if v is None:
                return None
            rows.append(slope)
            res.append(v - targets[c])
        try:
            step = np.linalg.solve(np.array(rows), np.array(res))
        except np.linalg.LinAlgError:
            return None
        x = x - step
        small = np.all(np.abs(step) < 1e-10 * np.maximum(1, np.abs(x)))
        if max(abs(r) for r in res) < 1e-12 and small:
            return x
    return None


def objective_map(study: Study, x: ArrayLike | None = None, y: ArrayLike | None = None,
                  n: int = 31) -> ObjectiveMap:
    """The objective of a two-variable study on a grid, computed directly.

    Parameters
    ----------
    study : Study
        With exactly two free variables.
    x, y : array_like, optional
        Values of the first and second variable; default ``n`` values across
        each one's bounds.
    n : int, optional
        Grid size where ``x`` or ``y`` is not given.

    Returns
    -------
    ObjectiveMap
        NaN where the objective is undefined (for example no weave speed).
    """
    v1, v2 = two_variables(study, "objective_map")
    xs = np.asarray(_default_grid(v1, n) if x is None else x, dtype=float)
    ys = np.asarray(_default_grid(v2, n) if y is None else y, dtype=float)
    problem = Problem(study)
    J = np.full((ys.size, xs.size), np.nan)
    for j, b in enumerate(ys):
        for i, a in enumerate(xs):
            J[j, i] = problem.objective(problem.state(np.array([a, b])))[0]
    return ObjectiveMap((v1.key, v2.key), xs, ys, J)
