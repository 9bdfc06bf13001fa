"""Analysis speed: bikecore against BicycleParameters, measured in one run.

Measures, for the benchmark bicycle of Meijaard et al. (2007):

1. eigenvalues labelled by mode over 1000 speeds: ``bikecore.eig.modes``
   against BicycleParameters' ``Bicycle.eig`` followed by ``sort_modes``;
2. critical speeds (weave and capsize, the weave frequency and the stable
   range; and once more with the bifurcation, the double roots):
   ``bikecore.speeds.critical_speeds``
   against a plain scan-then-``brentq`` with no hand-picked brackets: the
   speeds 0 to 20 m/s in 0.5 m/s steps, the sign changes of the weave pair's
   largest real part and of the capsize eigenvalue, then ``brentq`` in each
   bracket; once on BicycleParameters' ``Bicycle.eig``, once with
   ``np.linalg.eigvals`` on bikecore's own state matrices;
3. canonical matrices of one bicycle: bikecore from a dict (the input the
   peer gets) and from a parameter vector, against
   ``benchmark_par_to_canonical`` (given a dict).

The labelled eigenvalues are also measured against the simplest thing a
NumPy user writes, ``np.linalg.eigvals`` of the stacked state matrices
(which gives no labels).

Prints medians over repeated runs, the ratios and the ratio each
performance target asks for, and the time per bicycle of 100,000 bicycles'
critical speeds in one call (as arrays, and as one ``CriticalSpeeds``). Needs the
``bicycleparameters`` package (``pip install bicycleparameters``).

Run: ``make bench-analysis`` or ``python -m benchmarks.analysis``.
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
from bikecore.parameters import ParameterSet
from bikecore.parameters.rules import physical_mask
from bikecore.speeds import critical_speeds, critical_speeds_batch

#: A measured task: its name, bikecore's time, the peer's time, the peer, and
#: the ratio the performance targets ask for (None: no target).
Row = tuple[str, float, float, str, float | None]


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
    return [("eigenvalues + mode labels, 1000 speeds", ours, bp_t, "Bicycle.eig + sort_modes",
             50.0),
            ("eigenvalues + mode labels, 1000 speeds", ours, np_t,
             "np.linalg.eigvals, no labels", 2.0)]


def _weave_re(ev: np.ndarray) -> float:
    """Largest real part of the complex eigenvalues (the weave pair); -inf if none."""
    pair = ev[np.abs(ev.imag) > 1e-12]
    return float(pair.real.max()) if pair.size else -np.inf


def _capsize_re(ev: np.ndarray) -> float:
    """The real eigenvalue nearest 0 (the capsize eigenvalue); nan if none."""
    real = ev[np.abs(ev.imag) <= 1e-12].real
    return float(real[np.argmin(np.abs(real))]) if real.size else np.nan


def scan_brentq(eig_at: Callable[[float], np.ndarray]) -> tuple[list[float], list[float]]:
    """Every sign change of the weave pair's and the capsize eigenvalue's real part.

    Scans 0 to 20 m/s in 0.5 m/s steps, then ``brentq`` in each bracket: the
    simplest thing a user writes, no brackets picked by hand.
    """
    grid = np.arange(0.0, 20.0 + 1e-9, 0.5)
    found: tuple[list[float], list[float]] = ([], [])
    for out, part in zip(found, (_weave_re, _capsize_re)):
        def f(v: float, part: Callable[[np.ndarray], float] = part) -> float:
            return part(eig_at(v))
        values = [f(v) for v in grid]
        for k in range(grid.size - 1):
            a, b = values[k], values[k + 1]
            if np.isfinite(a) and np.isfinite(b) and a * b < 0:
                out.append(brentq(f, grid[k], grid[k + 1], xtol=1e-12))
    return found


def _speeds_rows(bike: Any, vec: np.ndarray, repeat: int) -> tuple[list[Row], str]:
    """Critical speeds against a plain scan-then-brentq, on BicycleParameters and NumPy."""

    def bp_eig(v: float) -> np.ndarray:
        return bike.eig(np.array([v]))[0][0]

    def np_eig(v: float) -> np.ndarray:
        return np.linalg.eigvals(bikecore.state_matrices(vec, np.array([v]))[0])

    s = critical_speeds(vec)
    (w_bp, c_bp), (w_np, c_np) = scan_brentq(bp_eig), scan_brentq(np_eig)
    ours, _ = _median_time(lambda: critical_speeds(vec), repeat, 20)
    bp_t, _ = _median_time(lambda: scan_brentq(bp_eig), repeat, 1)
    np_t, _ = _median_time(lambda: scan_brentq(np_eig), repeat, 1)
    agreement = (f"critical speeds: bikecore weave {s.weave:.6f}, capsize {s.capsize:.6f} m/s; "
                 f"scan + brentq found weave {w_bp}, capsize {c_bp} (BicycleParameters), "
                 f"weave {w_np}, capsize {c_np} (NumPy)")
    # With the bifurcation: a new result each time, so that its double roots
    # are computed in every call.
    bif, _ = _median_time(lambda: critical_speeds(vec).bifurcation, repeat, 20)
    return [("critical speeds (weave, capsize, frequency, range)", ours, bp_t,
             "scan 0..20 m/s + brentq, Bicycle.eig", 100.0),
            ("critical speeds (weave, capsize, frequency, range)", ours, np_t,
             "scan 0..20 m/s + brentq, np.linalg.eigvals", 100.0),
            ("the same and the bifurcation (double roots)", bif, np_t,
             "scan 0..20 m/s + brentq, np.linalg.eigvals", 30.0)], agreement


def _canonical_rows(p: dict[str, float], batch: np.ndarray,
                    repeat: int) -> list[Row]:
    """Canonical matrices, one bicycle and batched, against BicycleParameters."""
    from bicycleparameters.bicycle import benchmark_par_to_canonical

    vec = bikecore.parameter_vector(p)
    par = {k: float(v) for k, v in p.items()}
    # Both sides get a dict (a copy for the peer, which changes the one it is given).
    from_dict, _ = _median_time(lambda: bikecore.canonical_matrices(par), repeat, 200)
    from_vector, _ = _median_time(lambda: bikecore.canonical_matrices(vec), repeat, 200)
    pset = ParameterSet(par)
    from_set, _ = _median_time(lambda: bikecore.canonical_matrices(pset), repeat, 200)
    theirs, _ = _median_time(lambda: benchmark_par_to_canonical(dict(par)), repeat, 200)
    peer = "benchmark_par_to_canonical (dict)"
    # A dict or a vector is checked for physical sense on every call (the
    # peer checks nothing); a ParameterSet was checked once, when it was made.
    rows: list[Row] = [
        ("canonical matrices, one bicycle, from a dict (checked)", from_dict, theirs, peer, 4.0),
        ("canonical matrices, one bicycle, from a vector (checked)", from_vector, theirs, peer,
         10.0),
        ("canonical matrices, one bicycle, from a ParameterSet", from_set, theirs, peer, None)]
    # Batched: n bicycles per call, as time per bicycle, against the
    # per-bicycle loop a BicycleParameters user writes.
    n = batch.shape[0]
    bikecore.canonical_matrices(batch[:8])  # compile and load on first use
    for backend in ("c", "casadi"):
        t, _ = _median_time(functools.partial(bikecore.canonical_matrices, batch,
                                              backend=backend), repeat, 1)
        rows.append((f"canonical matrices, batch of {n} ({backend}), per bicycle",
                     t / n, theirs, peer + " per bicycle", None))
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
    drawn = vec * np.random.default_rng(0).uniform(0.9, 1.1, (2 * args.batch, vec.size))
    # The benchmark's wheels are nearly rings (IRyy = 0.995 * 2 IRxx): keep the
    # draws that the library accepts (every input is checked).
    batch = drawn[physical_mask(drawn)][:args.batch]
    with tempfile.TemporaryDirectory() as tmp:
        bike = _bp_bicycle(Path(tmp), p)
        rows = _modes_rows(bike, vec, args.repeat)
        speed_rows, agreement = _speeds_rows(bike, vec, args.repeat)
        rows += speed_rows + _canonical_rows(p, batch, args.repeat)

    print(f"machine: {platform.platform()}, {os.cpu_count()} cores, Python "
          f"{platform.python_version()}, numpy {np.__version__}, "
          f"bicycleparameters {bp.__version__}")
    print(f"{'task':<58}{'bikecore':>14}{'peer':>14}{'ratio':>9}  {'goal':<13}peer")
    for name, a, b, peer, target in rows:
        note = "" if b / a >= 1 else "  (under 1x: bikecore is the slower)"
        goal = "" if target is None else f">= {target:g}x " + (
            "met" if b / a >= target else "NOT")
        print(f"{name:<58}{a * 1e3:11.5f} ms{b * 1e3:11.5f} ms{b / a:8.2f}x  {goal:<13}"
              f"{peer}{note}")
    n = batch.shape[0]
    t, _ = _median_time(lambda: critical_speeds_batch(batch), args.repeat, 1)
    print(f"critical speeds of {n} bicycles in one call, as arrays (critical_speeds_batch: "
          f"weave, frequency, capsize, stable range; each bicycle checked for physical "
          f"sense): {t * 1e3:.1f} ms, {t / n * 1e6:.3f} us a bicycle on one core (target <= "
          f"0.3 us: {'met' if t / n <= 0.3e-6 else 'NOT met'})")
    t, _ = _median_time(lambda: critical_speeds(batch), args.repeat, 1)
    print(f"the same as one CriticalSpeeds (critical_speeds: also every crossing, its "
          f"direction, the polynomial and a copy of the parameters): {t * 1e3:.1f} ms, "
          f"{t / n * 1e6:.3f} us a bicycle")
    per = [a for name, a, _, _, _ in rows if "(c)" in name]
    if per:
        print(f"batched canonical matrices (c): {1 / per[0]:,.0f} bicycles per second")
    print(agreement)
    print("What each side gets: the canonical matrices' peer and bikecore's first row a "
          "dict of the 26 parameters; the critical-speed peers scan 0 to 20 m/s in 0.5 m/s "
          "steps and run brentq in every bracket found (none picked by hand); the eigenvalue "
          "peers are BicycleParameters (with labels) and plain np.linalg.eigvals on matrices "
          "computed once (no labels).")
    return 0


if __name__ == "__main__":
    sys.exit(main())
