"""Sweep memory and speed: a 10,000,000-point sweep, measured locally.

Runs :func:`bikecore.sweep.sweep` for the benchmark bicycle of Meijaard et
al. (2007) over a grid of steer axis tilt ``lam`` and trail ``c`` (by
default 4000 x 2500 = 10,000,000 points) on local processes, writing the
NetCDF file into a temporary folder, and prints a table of the wall time,
the points per second, the file size and the peak resident memory
(``resource.getrusage`` ``ru_maxrss``) of this process and of the largest
worker process, and their sum as a bound on the whole sweep. The target is
a peak below 1 GiB: memory grows with the chunk size and the number of
workers, not with the number of points.

With ``--scaling`` it instead measures the wall time of sweeps of 1000 to
10,000,000 points (``--points``) computed in one process (``workers=1``)
and on two local worker processes (``workers=2``), each the median of
``--repeat`` runs, and prints every ratio: below some number of points
starting the workers (each imports NumPy, CasADi and bikecore) costs more
than the second core saves, and the default (``workers=None``) uses one
process there (:data:`bikecore.sweep.local.POOL_THRESHOLD`).

Run: ``python -m bikecore.benchmarks.sweep`` (a minute or two; options:
``--lam N --c N --chunk-size N --workers N``), or with ``--scaling``
(a few minutes).
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import statistics
import sys
import tempfile
import time
from pathlib import Path

GIB = 2 ** 30


def _maxrss_bytes(who: int) -> int:
    # Linux reports kilobytes, macOS bytes.
    scale = 1 if sys.platform == "darwin" else 1024
    return resource.getrusage(who).ru_maxrss * scale


def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def _sweep_seconds(points: int, workers: int | None, chunk_size: int, repeat: int) -> float:
    """Median wall time of a sweep of ``points`` points over lam and c."""
    from bikecore.sweep import sweep

    lam = max(1, round(points ** 0.5))
    c = max(1, points // lam)
    runs = []
    for _ in range(repeat):
        with tempfile.TemporaryDirectory(prefix="bikecore-sweep-bench-") as tmp:
            t0 = time.perf_counter()
            sweep("benchmark", {"lam": (0.0, 0.8, lam), "c": (-0.05, 0.25, c)},
                  out=Path(tmp) / "s.nc", chunk_size=chunk_size, workers=workers)
            runs.append(time.perf_counter() - t0)
    return statistics.median(runs)


def scaling(points: list[int], chunk_size: int, repeat: int) -> None:
    """Print one process against two local worker processes, and the default, by size."""
    from bikecore.sweep.local import POOL_THRESHOLD

    print(f"sweep wall time by size: {platform.python_implementation()} "
          f"{platform.python_version()}, {platform.machine()}, {_cores()} cores, "
          f"chunks of {chunk_size:,} points, medians of {repeat}")
    _sweep_seconds(1000, 1, chunk_size, 1)  # warm: imports and the compiled C
    print(f"  {'points':>12}{'1 process':>12}{'2 workers':>12}{'1p / 2w':>9}"
          f"{'default':>12}  default uses")
    for n in points:
        one = _sweep_seconds(n, 1, chunk_size, repeat)
        two = _sweep_seconds(n, 2, chunk_size, repeat)
        auto = _sweep_seconds(n, None, chunk_size, repeat)
        uses = "1 process" if n < POOL_THRESHOLD else "one per core"
        print(f"  {n:>12,}{one:10.2f} s{two:10.2f} s{one / two:8.2f}x{auto:10.2f} s  {uses}")
    print(f"  (1p / 2w above 1 means two workers are faster; the default uses one "
          f"process below {POOL_THRESHOLD:,} points)")


def main(argv: list[str] | None = None) -> int:
    from bikecore.sweep import DEFAULT_CHUNK_SIZE, sweep
    from bikecore.sweep.local import local_workers

    parser = argparse.ArgumentParser(
        prog="python -m bikecore.benchmarks.sweep", description=__doc__.splitlines()[0])
    parser.add_argument("--lam", type=int, default=4000, help="lam values (default 4000)")
    parser.add_argument("--c", type=int, default=2500, help="c values (default 2500)")
    parser.add_argument("--chunk-size", type=int, default=DEFAULT_CHUNK_SIZE,
                        help=f"points per chunk (default {DEFAULT_CHUNK_SIZE})")
    parser.add_argument("--workers", type=int, default=None,
                        help="local processes (default: by size, see --scaling)")
    parser.add_argument("--scaling", action="store_true",
                        help="time 1 process against 2 workers by number of points")
    parser.add_argument("--points", type=int, nargs="+",
                        default=[1000, 10_000, 100_000, 300_000, 1_000_000, 3_000_000,
                                 10_000_000], help="sizes for --scaling")
    parser.add_argument("--repeat", type=int, default=1, help="runs per size (--scaling)")
    args = parser.parse_args(argv)
    if args.scaling:
        scaling(args.points, args.chunk_size, args.repeat)
        return 0

    before = _maxrss_bytes(resource.RUSAGE_SELF)
    with tempfile.TemporaryDirectory(prefix="bikecore-sweep-bench-") as tmp:
        out = Path(tmp) / "lam-c.nc"
        t0 = time.perf_counter()
        result = sweep("benchmark", {"lam": (0.0, 0.8, args.lam), "c": (-0.05, 0.25, args.c)},
                       out=out, chunk_size=args.chunk_size, workers=args.workers)
        wall = time.perf_counter() - t0
        size = out.stat().st_size
    parent = _maxrss_bytes(resource.RUSAGE_SELF)
    children = _maxrss_bytes(resource.RUSAGE_CHILDREN)
    workers = local_workers(args.workers, result.chunks, result.points)
    bound = parent + (children * workers if workers > 1 else 0)

    rows = [
        ("points", f"{result.points:,} ({' x '.join(map(str, result.shape))})"),
        ("chunks", f"{result.chunks} of {args.chunk_size:,} points"),
        ("local worker processes", f"{workers}" + (" (in this process)" if workers == 1 else "")),
        ("wall time", f"{wall:.1f} s"),
        ("points per second", f"{result.points / wall:,.0f}"),
        ("output file", f"{size / 2 ** 20:.0f} MiB NetCDF-3"),
        ("peak RSS, this process", f"{parent / 2 ** 20:.0f} MiB "
                                   f"({before / 2 ** 20:.0f} MiB before the sweep)"),
        ("peak RSS, largest worker", f"{children / 2 ** 20:.0f} MiB" if workers > 1 else "-"),
        ("peak RSS, bound on all", f"{bound / 2 ** 20:.0f} MiB "
                                   f"(this process + {workers if workers > 1 else 0} "
                                   f"x largest worker)"),
        ("under 1 GiB", "yes" if bound < GIB else "NO"),
    ]
    print(f"bikecore sweep benchmark: {platform.python_implementation()} "
          f"{platform.python_version()}, {platform.machine()}, "
          f"{os.cpu_count()} cores")
    width = max(len(k) for k, _ in rows)
    for key, value in rows:
        print(f"  {key:<{width}}  {value}")
    return 0 if bound < GIB else 1


if __name__ == "__main__":
    sys.exit(main())
