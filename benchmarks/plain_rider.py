"""The rider model of Moore, Hubbard and Hess (2016) in plain NumPy/SciPy, a peer.

What a user would write from the paper with NumPy and SciPy and no
polynomial algebra: the closed loop as a state space (the bicycle's four
states from :func:`bikecore.state_space`, heading, the rear contact's
lateral position and the neuromuscular model's two), each inner gain found
on a grid of gains (eigenvalues of the closed steer, then roll-rate, loop at
each) and :func:`scipy.optimize.brentq` on the least damping ratio of its
pole pairs in the chosen bracket (the steer gain: the largest positive one
with damping 0.1289; the roll-rate gain: the one of smallest magnitude with
0.0855), each outer gain by exact crossover (one frequency response), the
peak HQM on a dense frequency grid (4000 points from 0.01 to 100 rad/s, the
largest value refined by a parabola) and the closed loop's poles as the
eigenvalues of its state matrix. :func:`penalized_peak` is the paper's
objective on it (HumanControl's ``objective.m``: the peak, or
``max(10, 100 max Re(pole))`` where the closed loop is unstable).

Used by ``benchmarks.rider`` (the rider model) and ``benchmarks.handling``
(CMA-ES on it, the paper's search on a rider model in an interpreted
language).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from scipy import optimize

import bikecore

WN, ZN = 30.0, 0.707  # the neuromuscular model, Moore, Hubbard and Hess (2016) eq. 1
STEER_ZETA, ROLL_RATE_ZETA = 0.1289, 0.0855
CROSSOVERS = (2.0, 1.0, 0.5)  # roll, heading, lateral, rad/s
PHI, DELTA, PHID, PSI = (np.eye(8)[i] for i in (0, 1, 2, 4))
FREQUENCIES = np.linspace(0.01, 100.0, 4000)


def augmented(p: dict[str, float], v: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The open loop ``x' = A x + b u`` (u the rider's command) and the row of yQ."""
    a4, b4 = bikecore.state_space(p, v)
    a = np.zeros((8, 8))
    a[:4, :4] = a4
    a[:4, 6] = b4[:, 1]
    cl = np.cos(p["lam"])
    a[4, 1], a[4, 3] = v * cl / p["w"], p["c"] * cl / p["w"]
    a[5, 4] = v
    a[6, 7] = 1.0
    a[7, 6], a[7, 7] = -WN ** 2, -2 * ZN * WN
    b = np.zeros(8)
    b[7] = WN ** 2
    yq = np.zeros(8)
    yq[5], yq[4], yq[1] = 1.0, p["w"], -p["c"] * cl
    return a, b, yq


def least_damping(a: np.ndarray) -> float:
    """The least damping ratio of the pole pairs of ``a`` (of its first six states)."""
    ev = np.linalg.eigvals(a[np.ix_([0, 1, 2, 3, 6, 7], [0, 1, 2, 3, 6, 7])])
    pairs = ev[ev.imag > 1e-9]
    return float(np.min(-pairs.real / np.abs(pairs))) if pairs.size else 1.0


def solve_gain(f: Callable[[float], float], grid: np.ndarray, last: bool) -> float | None:
    """A root of ``f`` by brentq in the last (or first) bracket of the grid."""
    values = np.array([f(k) for k in grid])
    brackets = np.flatnonzero(np.sign(values[:-1]) != np.sign(values[1:]))
    if brackets.size == 0:
        return None
    i = int(brackets[-1] if last else brackets[0])
    return float(optimize.brentq(f, grid[i], grid[i + 1], xtol=1e-12, rtol=1e-12))


def response(a: np.ndarray, b: np.ndarray, c: np.ndarray, omega: float) -> complex:
    """``c (j omega I - a)^-1 b``."""
    return complex(c @ np.linalg.solve(1j * omega * np.eye(a.shape[0]) - a, b))


def peer(p: dict[str, float], v: float) -> dict[str, Any] | None:
    """The five gains and the peak HQM by the plain method of the module."""
    a, b, yq = augmented(p, v)
    k_d = solve_gain(lambda k: least_damping(a - k * np.outer(b, DELTA)) - STEER_ZETA,
                     np.geomspace(1e-2, 1e4, 200), last=True)
    if k_d is None:
        return None
    a1, b1 = a - k_d * np.outer(b, DELTA), k_d * b
    tried = [solve_gain(lambda k: least_damping(a1 - k * np.outer(b1, PHID)) - ROLL_RATE_ZETA,
                        sign * np.geomspace(1e-4, 1e2, 120), last=False) for sign in (-1, 1)]
    found = [k for k in tried if k is not None]
    if not found:
        return None
    k_r = min(found, key=abs)
    a2, b2 = a1 - k_r * np.outer(b1, PHID), k_r * b1
    k_phi = 1 / abs(response(a2, b2, PHI, CROSSOVERS[0]))
    a3, b3 = a2 - k_phi * np.outer(b2, PHI), k_phi * b2
    k_psi = 1 / abs(response(a3, b3, PSI, CROSSOVERS[1]))
    a4, b4 = a3 - k_psi * np.outer(b3, PSI), k_psi * b3
    k_y = 1 / abs(response(a4, b4, yq, CROSSOVERS[2]))
    s = 1j * FREQUENCIES
    x = np.linalg.solve(s[:, None, None] * np.eye(8) - a3,
                        np.broadcast_to(b3, (s.size, 8))[..., None])[..., 0]
    rate = x @ (PHID + DELTA / k_r)
    hqm = np.abs(400.0 / (s ** 2 + 40 * s + 400.0) * rate) / k_phi
    i = int(np.argmax(hqm))
    if 0 < i < hqm.size - 1:  # a parabola through the top three points
        y0, y1, y2 = hqm[i - 1:i + 2]
        top = y1 - 0.125 * (y2 - y0) ** 2 / (y2 - 2 * y1 + y0)
    else:
        top = hqm[i]
    closed = a4 - k_y * np.outer(b4, yq)
    return {"gains": (k_d, k_r, k_phi, k_psi, k_y), "peak": float(top),
            "poles": np.linalg.eigvals(closed)}


def penalized_peak(p: dict[str, float], v: float) -> float:
    """The paper's objective by :func:`peer`: the peak HQM, or the instability penalty."""
    try:
        found = peer(p, v)
    except (ValueError, np.linalg.LinAlgError, bikecore.ParameterError):
        return 1e3
    if found is None or not np.isfinite(found["peak"]):
        return 1e3
    worst = float(np.max(found["poles"].real))
    return found["peak"] if worst < 0 else max(10.0, 100.0 * worst)


__all__ = ["peer", "penalized_peak"]
