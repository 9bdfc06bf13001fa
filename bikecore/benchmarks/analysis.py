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

Prints medians over repeated runs and the ratios. Needs the
``bicycleparameters`` package (``pip install bicycleparameters``).

Run: ``make bench-analysis`` or ``python -m bikecore.benchmarks.analysis``.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

import bikecore
from bikecore.eig import modes
from bikecore.speeds import critical_speeds


def _median_time(func, repeat: int, number: int) -> tuple[float, list[float]]:
    runs = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            func()
        runs.append((time.perf_counter() - t0) / number)
    return statistics.median(runs), runs


def _bp_bicycle(folder: Path, p: dict[str, float]):
    import bicycleparameters as bp

    pars = folder / "bicycles" / "Benchmark" / "Parameters"
    pars.mkdir(parents=True)
    text = "\n".join(f"{k} = {v!r}" for k, v in p.items()) + "\n"
    (pars / "BenchmarkBenchmark.txt").write_text(text)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return bp.Bicycle("Benchmark", pathToData=str(folder))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--batch", type=int, default=100_000,
                        help="bicycles per batched call (default 100000)")
    args = parser.parse_args(argv)
    try:
        import bicycleparameters as bp
        from bicycleparameters.bicycle import benchmark_par_to_canonical, sort_modes
    except ImportError:
        print("bicycleparameters is not installed: pip install bicycleparameters")
        return 1

    p = bikecore.benchmark_parameters()
    vec = bikecore.parameter_vector(p)
    speeds = np.linspace(0.0, 10.0, 1000)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        bike = _bp_bicycle(Path(tmp), p)

        def bp_modes():
            evals, evecs = bike.eig(speeds)
            return sort_modes(evals, evecs)

        ours, ours_runs = _median_time(lambda: modes(vec, speeds), args.repeat, 3)
        theirs, theirs_runs = _median_time(bp_modes, args.repeat, 1)
        rows.append(("eigenvalues + mode labels, 1000 speeds", ours, theirs))

        def weave_re(v: float) -> float:
            ev, _ = bike.eig(np.array([v]))
            ev = ev[0]
            return float(ev[np.abs(ev.imag) > 0].real.max())

        def capsize_re(v: float) -> float:
            ev, _ = bike.eig(np.array([v]))
            ev = ev[0]
            real = ev[np.abs(ev.imag) == 0].real
            return float(real[np.argmin(np.abs(real))])

        def bp_speeds():
            # Brackets chosen by hand from a plot, as a user would.
            return brentq(weave_re, 1.0, 5.0, xtol=1e-12), brentq(capsize_re, 5.0, 8.0, xtol=1e-12)

        w_bp, c_bp = bp_speeds()
        s = critical_speeds(vec)
        ours, _ = _median_time(lambda: critical_speeds(vec), args.repeat, 20)
        theirs, _ = _median_time(bp_speeds, args.repeat, 3)
        rows.append(("critical speeds (weave, capsize)", ours, theirs))

        par = {k: float(v) for k, v in p.items()}
        ours, _ = _median_time(lambda: bikecore.canonical_matrices(vec), args.repeat, 200)
        theirs, _ = _median_time(lambda: benchmark_par_to_canonical(dict(par)), args.repeat, 200)
        rows.append(("canonical matrices, one bicycle", ours, theirs))
        # Batched: N bicycles per call, as time per bicycle, against the
        # per-bicycle loop a BicycleParameters user writes.
        rng = np.random.default_rng(0)
        n = args.batch
        batch = vec * rng.uniform(0.9, 1.1, (n, vec.size))
        bikecore.canonical_matrices(batch[:8])  # compile and load on first use
        for backend in ("c", "casadi"):
            t, _ = _median_time(lambda b=backend: bikecore.canonical_matrices(batch, backend=b),
                                args.repeat, 1)
            rows.append((f"canonical matrices, batch of {n} ({backend}), per bicycle",
                         t / n, theirs))

    print(f"machine: {platform.platform()}, {os.cpu_count()} cores, Python "
          f"{platform.python_version()}, numpy {np.__version__}, "
          f"bicycleparameters {bp.__version__}")
    print(f"{'task':<58}{'bikecore':>14}{'BicycleParameters':>20}{'ratio':>9}")
    for name, a, b in rows:
        print(f"{name:<58}{a * 1e3:11.5f} ms{b * 1e3:17.5f} ms{b / a:8.1f}x")
    from bikecore.speeds import critical_speeds_batch

    t, _ = _median_time(lambda: critical_speeds_batch(batch), args.repeat, 1)
    print(f"critical speeds of {n} bicycles (critical_speeds_batch): {t:.3f} s")
    per = [a for name, a, _ in rows if "(c)" in name]
    if per:
        print(f"batched canonical matrices (c): {1 / per[0]:,.0f} bicycles per second")
    print(f"agreement: weave {abs(w_bp - s.weave):.1e} m/s, "
          f"capsize {abs(c_bp - s.capsize):.1e} m/s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
