"""Analysis speed: bikecore against BicycleParameters, measured in one run.

Measures, for the benchmark bicycle of Meijaard et al. (2007):

1. eigenvalues labelled by mode over 1000 speeds: ``bikecore.eig.modes``
   against BicycleParameters' ``Bicycle.eig`` followed by ``sort_modes``;
2. critical speeds (weave and capsize): ``bikecore.speeds.critical_speeds``
   against the best a BicycleParameters user can do, a ``brentq`` on the
   largest real part of the weave pair and on the capsize eigenvalue, each
   with a bracket given by hand;
3. canonical matrices of one bicycle: bikecore against
   ``benchmark_par_to_canonical``.

The labelled eigenvalues are also measured against the simplest thing a
NumPy user writes, ``np.linalg.eigvals`` of the stacked state matrices
(which gives no labels).

Prints medians over repeated runs and the ratios. Needs the
``bicycleparameters`` package (``pip install bicycleparameters``).

Run: ``make bench-analysis`` or ``python -m bikecore.benchmarks.analysis``.
"""

from __future__ import annotations

import argparse
import functools
import os
import platform
import statistics
import sys
import tempfile
import time
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from scipy.optimize import brentq

import bikecore
from bikecore.eig import modes
from bikecore.speeds import critical_speeds

#: A measured task: its name, bikecore's time, the peer's time, the peer.
Row = tuple[str, float, float, str]


def _median_time(func: Callable[[], object], repeat: int,
                 number: int) -> tuple[float, list[float]]:
    runs = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            func()
        runs.append((time.perf_counter() - t0) / number)
    return statistics.median(runs), runs


def _bp_bicycle(folder: Path, p: dict[str, float]) -> Any:
    import bicycleparameters as bp

    pars = folder / "bicycles" / "Benchmark" / "Parameters"
    pars.mkdir(parents=True)
    text = "\n".join(f"{k} = {v!r}" for k, v in p.items()) + "\n"
    (pars / "BenchmarkBenchmark.txt").write_text(text)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return bp.Bicycle("Benchmark", pathToData=str(folder))


def _modes_rows(bike: Any, vec: np.ndarray, repeat: int) -> list[Row]:
    """Labelled eigenvalues against BicycleParameters and plain NumPy."""
    from bicycleparameters.bicycle import sort_modes

    speeds = np.linspace(0.0, 10.0, 1000)

    def bp_modes() -> Any:
        evals, evecs = bike.eig(speeds)
        return sort_modes(evals, evecs)

    def numpy_eigvals() -> np.ndarray:
        # The simplest thing a user writes: eigenvalues of the stacked state
        # matrices (unlabelled), from matrices computed once.
        return np.linalg.eigvals(bikecore.state_matrices(vec, speeds))

    ours, _ = _median_time(lambda: modes(vec, speeds), repeat, 3)
    bp_t, _ = _median_time(bp_modes, repeat, 1)
    np_t, _ = _median_time(numpy_eigvals, repeat, 3)
    return [("eigenvalues + mode labels, 1000 speeds", ours, bp_t, "Bicycle.eig + sort_modes"),
            ("eigenvalues + mode labels, 1000 speeds", ours, np_t,
             "np.linalg.eigvals, no labels")]


def _speeds_rows(bike: Any, vec: np.ndarray, repeat: int) -> tuple[list[Row], str]:
    """Critical speeds against bracketed ``brentq`` on BicycleParameters' eig."""

    def weave_re(v: float) -> float:
        ev, _ = bike.eig(np.array([v]))
        ev = ev[0]
        return float(ev[np.abs(ev.imag) > 0].real.max())

    def capsize_re(v: float) -> float:
        ev, _ = bike.eig(np.array([v]))
        ev = ev[0]
        real = ev[np.abs(ev.imag) == 0].real
        return float(real[np.argmin(np.abs(real))])

    def bp_speeds() -> tuple[float, float]:
        # Brackets chosen by hand from a plot, as a user would.
        return brentq(weave_re, 1.0, 5.0, xtol=1e-12), brentq(capsize_re, 5.0, 8.0, xtol=1e-12)

    w_bp, c_bp = bp_speeds()
    s = critical_speeds(vec)
    ours, _ = _median_time(lambda: critical_speeds(vec), repeat, 20)
    theirs, _ = _median_time(bp_speeds, repeat, 3)
    agreement = (f"agreement: weave {abs(w_bp - s.weave):.1e} m/s, "
                 f"capsize {abs(c_bp - s.capsize):.1e} m/s")
    return [("critical speeds (weave, capsize)", ours, theirs, "brentq on Bicycle.eig")], agreement


def _canonical_rows(p: dict[str, float], batch: np.ndarray,
                    repeat: int) -> list[Row]:
    """Canonical matrices, one bicycle and batched, against BicycleParameters."""
    from bicycleparameters.bicycle import benchmark_par_to_canonical

    vec = bikecore.parameter_vector(p)
    par = {k: float(v) for k, v in p.items()}
    ours, _ = _median_time(lambda: bikecore.canonical_matrices(vec), repeat, 200)
    theirs, _ = _median_time(lambda: benchmark_par_to_canonical(dict(par)), repeat, 200)
    peer = "benchmark_par_to_canonical"
    rows: list[Row] = [("canonical matrices, one bicycle", ours, theirs, peer)]
    # Batched: n bicycles per call, as time per bicycle, against the
    # per-bicycle loop a BicycleParameters user writes.
    n = batch.shape[0]
    bikecore.canonical_matrices(batch[:8])  # compile and load on first use
    for backend in ("c", "casadi"):
        t, _ = _median_time(functools.partial(bikecore.canonical_matrices, batch,
                                              backend=backend), repeat, 1)
        rows.append((f"canonical matrices, batch of {n} ({backend}), per bicycle",
                     t / n, theirs, peer + " per bicycle"))
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--batch", type=int, default=100_000,
                        help="bicycles per batched call (default 100000)")
    args = parser.parse_args(argv)
    try:
        import bicycleparameters as bp
    except ImportError:
        print("bicycleparameters is not installed: pip install bicycleparameters")
        return 1

    p = bikecore.benchmark_parameters()
    vec = bikecore.parameter_vector(p)
    batch = vec * np.random.default_rng(0).uniform(0.9, 1.1, (args.batch, vec.size))
    with tempfile.TemporaryDirectory() as tmp:
        bike = _bp_bicycle(Path(tmp), p)
        rows = _modes_rows(bike, vec, args.repeat)
        speed_rows, agreement = _speeds_rows(bike, vec, args.repeat)
        rows += speed_rows + _canonical_rows(p, batch, args.repeat)

    print(f"machine: {platform.platform()}, {os.cpu_count()} cores, Python "
          f"{platform.python_version()}, numpy {np.__version__}, "
          f"bicycleparameters {bp.__version__}")
    print(f"{'task':<58}{'bikecore':>14}{'peer':>14}{'ratio':>9}  peer")
    for name, a, b, peer in rows:
        print(f"{name:<58}{a * 1e3:11.5f} ms{b * 1e3:11.5f} ms{b / a:8.2f}x  {peer}")
    t, _ = _median_time(lambda: critical_speeds(batch), args.repeat, 1)
    print(f"critical speeds of {args.batch} bicycles in one call: {t:.3f} s")
    per = [a for name, a, _, _ in rows if "(c)" in name]
    if per:
        print(f"batched canonical matrices (c): {1 / per[0]:,.0f} bicycles per second")
    print(agreement)
    return 0


if __name__ == "__main__":
    sys.exit(main())
