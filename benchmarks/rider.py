"""The rider model's gains and exact HQM peak, compiled, against a plain NumPy/SciPy version.

The peer is :func:`benchmarks.plain_rider.peer`: what a user would write from
Moore, Hubbard and Hess (2016) with NumPy and SciPy and no polynomial algebra
(grids of gains, ``brentq``, exact crossover, a dense frequency grid).

Measured in the same run (medians of ``--repeat`` runs, wall time):

1. one bicycle at one speed, the benchmark at 5 m/s:
   :func:`bikecore.rider.analysis.at_speed` against the peer;
2. a batch, ``--bicycles`` random bicycles near the benchmark at 1..12 m/s
   in one :func:`bikecore.rider.analysis.handling_many` call, against the
   peer on each (bicycle, speed), both per point.

It prints the largest difference of the gains and peaks between the two
(the peer's grids and tolerances bound its agreement) and every ratio,
those under 1x as well. The target is 100x in both.

Run: ``make bench-rider`` or ``python -m benchmarks.rider``.
"""

from __future__ import annotations

import argparse
import statistics
import time
import warnings
from collections.abc import Callable
from typing import Any

import numpy as np

import bikecore
from benchmarks.plain_rider import peer
from bikecore.rider.analysis import at_speed, handling_many


def median_time(f: Callable[[], Any], repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        f()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def _bicycles(n: int, seed: int) -> list[dict[str, float]]:
    base = bikecore.benchmark_parameters()
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        bike = dict(base)
        for name in ("c", "w", "lam", "mB", "xB", "zB"):
            bike[name] = base[name] * (1 + 0.05 * rng.uniform(-1, 1))
        out.append(bike)
    return out


def _difference(h: Any, ref: dict[str, Any] | None) -> float:
    if ref is None or h.gains is None:
        return 0.0 if ref is None and h.gains is None else float("inf")
    values = [*h.gains, h.hqm_peak]
    theirs = [*ref["gains"], ref["peak"]]
    return max(abs(x - y) / abs(y) for x, y in zip(values, theirs))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5, help="runs of each measurement")
    parser.add_argument("--bicycles", type=int, default=4, help="bicycles of the batch")
    args = parser.parse_args(argv)
    warnings.simplefilter("ignore")  # perturbed bicycles may bend rigid-body rules
    p = bikecore.benchmark_parameters()
    lin = bikecore.linearize(p)
    at_speed(lin, 5.0)  # compiled once, outside the timing
    one = median_time(lambda: at_speed(lin, 5.0), 10 * args.repeat)
    theirs = median_time(lambda: peer(p, 5.0), args.repeat)
    diff = _difference(at_speed(lin, 5.0), peer(p, 5.0))
    print("the benchmark bicycle at 5 m/s: five gains and the peak HQM")
    print(f"  bikecore at_speed (compiled)   {one * 1e3:10.3f} ms")
    print(f"  NumPy/SciPy (grid + brentq)    {theirs * 1e3:10.3f} ms")
    print(f"  ratio {theirs / one:.0f}x (target 100x); largest relative difference {diff:.1e}")
    bikes = _bicycles(args.bicycles, seed=1)
    speeds = np.arange(1.0, 12.5, 1.0)
    vecs = np.array([bikecore.parameter_vector(b) for b in bikes])
    points = len(bikes) * speeds.size
    batch = median_time(lambda: handling_many(vecs, speeds), 10 * args.repeat) / points
    start = time.perf_counter()
    refs = [[peer(b, v) for v in speeds] for b in bikes]
    loop = (time.perf_counter() - start) / points
    ours = handling_many(vecs, speeds)
    diff = max(_difference(h, r) for row, rrow in zip(ours, refs) for h, r in zip(row, rrow))
    print(f"{len(bikes)} bicycles x {speeds.size} speeds (1..12 m/s), per (bicycle, speed)")
    print(f"  bikecore handling_many (one call) {batch * 1e6:10.1f} us")
    print(f"  NumPy/SciPy, point by point       {loop * 1e6:10.1f} us")
    print(f"  ratio {loop / batch:.0f}x (target 100x); largest relative difference {diff:.1e}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
