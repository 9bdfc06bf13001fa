"""Sweep memory and speed: a 10,000,000-point sweep, measured locally.

Runs :func:`bikecore.sweep.sweep` for the benchmark bicycle of Meijaard et
al. (2007) over a grid of steer axis tilt ``lam`` and trail ``c`` (by
default 4000 x 2500 = 10,000,000 points) on local threads, writing the
NetCDF file into a temporary folder, and prints a table of the wall time,
the CPU time, the points per second, the file size and the peak resident
memory (``resource.getrusage`` ``ru_maxrss``; the threads share this
process) against the targets: at most 5 s on this machine's cores, and a
peak below 1 GiB (memory grows with the chunk size and the number of
workers, not with the number of points).

With ``--scaling`` it instead measures the wall time of sweeps of 1000 to
10,000,000 points (``--points``) computed in one thread (``workers=1``)
and on two (``workers=2``), each the median of ``--repeat`` runs, and
prints every ratio; the default (``workers=None``) uses one thread below
:data:`bikecore.sweep.local.POOL_THRESHOLD` points.

Run: ``python -m benchmarks.sweep`` (under a minute; options:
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
    """Print one thread against two, and the default, by size."""
    from bikecore.sweep.local import POOL_THRESHOLD

    print(f"sweep wall time by size: {platform.python_implementation()} "
          f"{platform.python_version()}, {platform.machine()}, {_cores()} cores, "
          f"chunks of {chunk_size:,} points, medians of {repeat}")
    _sweep_seconds(1000, 1, chunk_size, 1)  # warm: imports and the compiled C
    print(f"  {'points':>12}{'1 thread':>12}{'2 threads':>12}{'1t / 2t':>9}"
          f"{'default':>12}  default uses")
    for n in points:
        one = _sweep_seconds(n, 1, chunk_size, repeat)
        two = _sweep_seconds(n, 2, chunk_size, repeat)
        auto = _sweep_seconds(n, None, chunk_size, repeat)
        uses = "1 thread" if n < POOL_THRESHOLD else "one per core"
        print(f"  {n:>12,}{one:10.2f} s{two:10.2f} s{one / two:8.2f}x{auto:10.2f} s  {uses}")
    print(f"  (1t / 2t above 1 means two threads are faster; the default uses one "
          f"thread below {POOL_THRESHOLD:,} points)")


def main(argv: list[str] | None = None) -> int:
    from bikecore.sweep import DEFAULT_CHUNK_SIZE, sweep
    from bikecore.sweep.local import local_workers

    parser = argparse.ArgumentParser(
        prog="python -m benchmarks.sweep", description=__doc__.splitlines()[0])
    parser.add_argument("--lam", type=int, default=4000, help="lam values (default 4000)")
    parser.add_argument("--c", type=int, default=2500, help="c values (default 2500)")
    parser.add_argument("--chunk-size", type=int, default=DEFAULT_CHUNK_SIZE,
                        help=f"points per chunk (default {DEFAULT_CHUNK_SIZE})")
    parser.add_argument("--workers", type=int, default=None,
                        help="local threads (default: by size, see --scaling)")
    parser.add_argument("--scaling", action="store_true",
                        help="time 1 thread against 2 by number of points")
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
        t0, c0 = time.perf_counter(), time.process_time()
        result = sweep("benchmark", {"lam": (0.0, 0.8, args.lam), "c": (-0.05, 0.25, args.c)},
                       out=out, chunk_size=args.chunk_size, workers=args.workers)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        size = out.stat().st_size
    peak = _maxrss_bytes(resource.RUSAGE_SELF)
    workers = local_workers(args.workers, result.chunks, result.points)
    target = 5.0 if result.points >= 10_000_000 else None
    rows = [
        ("points", f"{result.points:,} ({' x '.join(map(str, result.shape))})"),
        ("chunks", f"{result.chunks} of {args.chunk_size:,} points"),
        ("local threads", f"{workers}" + (" (this one)" if workers == 1 else "")),
        ("wall time", f"{wall:.2f} s" + (f" (target <= {target:g} s: "
                                         f"{'met' if wall <= target else 'NOT met'})"
                                         if target else "")),
        ("CPU time", f"{cpu:.2f} s ({cpu / wall:.2f} cores busy on average)"),
        ("points per second", f"{result.points / wall:,.0f}"),
        ("output file", f"{size / 2 ** 20:.0f} MiB NetCDF-3"),
        ("peak RSS", f"{peak / 2 ** 20:.0f} MiB ({before / 2 ** 20:.0f} MiB before the "
                     f"sweep; the threads share it)"),
        ("under 1 GiB", "yes" if peak < GIB else "NO"),
    ]
    print(f"bikecore sweep benchmark: {platform.python_implementation()} "
          f"{platform.python_version()}, {platform.machine()}, "
          f"{os.cpu_count()} cores")
    width = max(len(k) for k, _ in rows)
    for key, value in rows:
        print(f"  {key:<{width}}  {value}")
    return 0 if peak < GIB else 1


if __name__ == "__main__":
    sys.exit(main())
