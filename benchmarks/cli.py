"""Command-line speed: ``bikecore speeds F1 ... F2000 --json`` against parsing the files.

Writes 2000 (``--files``) TOML files into a temporary folder, each the
benchmark bicycle of Meijaard et al. (2007) with trail ``c``, rear-frame
mass ``mB`` and its mass centre ``xB``, ``zB`` perturbed by up to 5 %, and
measures CPU time (``time.process_time``, medians of ``--repeat`` runs):

1. parsing alone: :func:`bikecore.parameters.load` of every file in a loop,
   the floor of any command that reads them;
2. ``bikecore speeds ... --json`` as it runs now, through
   :func:`bikecore.cli.main` (all bicycles loaded, critical speeds in one
   batch, the bifurcation found for each bicycle, since it is printed), with
   its standard output captured;
3. the loop the command ran before batches: for each file, load it, its
   critical speeds, its bifurcation, one JSON line.

It checks that 2 and 3 print the same text, and prints every ratio, those
under 1x as well. It then measures whole programs, whose CPU time also
counts starting Python and its imports, taking turns in one run: a bare
Python process that parses the same files (:mod:`tomllib`, the 26 numbers
of each as floats), one that loads them with bikecore, ``python -m bikecore
speeds ... --json`` and ``python -m bikecore --version`` (the start-up
alone). The target is ``speeds`` at most 2x the bare parsing.

Run: ``make bench-cli`` or ``python -m benchmarks.cli``.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

#: Parameters perturbed, each by a uniform factor in [0.95, 1.05].
PERTURBED = ("c", "mB", "xB", "zB")


def write_files(folder: Path, count: int, seed: int = 0) -> list[str]:
    """Write ``count`` perturbed benchmark bicycles as TOML files into ``folder``."""
    from bikecore.parameters import load, write_parameter_file

    base = load("benchmark")
    rng = np.random.default_rng(seed)
    paths = []
    for k in range(count):
        changes = {n: base.values[n] * (1 + 0.05 * rng.uniform(-1, 1)) for n in PERTURBED}
        path = folder / f"bike-{k:05d}.toml"
        write_parameter_file(base.with_values(**changes), path)
        paths.append(str(path))
    return paths


def _parse(paths: list[str]) -> str:
    from bikecore.parameters import load

    for path in paths:
        load(path)
    return ""


def _command(paths: list[str]) -> str:
    from bikecore.cli import main

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = main(["speeds", *paths, "--json"])
    if code != 0:
        raise SystemExit(f"bikecore speeds exited with {code}")
    return out.getvalue()


def _one_at_a_time(paths: list[str]) -> str:
    """The command's loop before batches: one bicycle's speeds per call."""
    from bikecore.cli.options import num
    from bikecore.parameters import load
    from bikecore.speeds import critical_speeds

    lines = []
    for path in paths:
        s = critical_speeds(load(path).vector())
        rng = s.stable_range
        lines.append(json.dumps({
            "bike": path, "weave": num(s.weave), "capsize": num(s.capsize),
            "bifurcation": num(s.bifurcation), "weave_frequency": num(s.weave_frequency),
            "stable_range": None if rng is None else [num(rng[0]), num(rng[1])]},
            allow_nan=False))
    return "".join(line + "\n" for line in lines)


def _cpu(func: Callable[[list[str]], str], paths: list[str], repeat: int
         ) -> tuple[float, str]:
    runs, out = [], ""
    for _ in range(repeat):
        t0 = time.process_time()
        out = func(paths)
        runs.append(time.process_time() - t0)
    return statistics.median(runs), out


def _child_cpus(programs: list[list[str]], repeat: int) -> list[float]:
    """Median CPU time (user + system) of running each of ``programs``.

    The programs take turns, one run of each per round, so that a machine
    busy with something else slows them alike.
    """
    runs: list[list[float]] = [[] for _ in programs]
    for _ in range(repeat):
        for argv, times in zip(programs, runs):
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            subprocess.run(argv, check=True, stdout=subprocess.DEVNULL)
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            times.append(after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime)
    return [statistics.median(times) for times in runs]


#: A bare Python process parsing the files: each file's TOML, its 26 numbers as floats.
BARE_PARSE = """\
import sys, tomllib
for path in sys.argv[1:]:
    with open(path, "rb") as f:
        values = [float(x) for x in tomllib.load(f)["parameters"].values()]
"""


def _parts(paths: list[str]) -> list[tuple[str, float]]:
    """Where the command's time goes: loading, the batch, the bifurcations."""
    from bikecore.parameters import load
    from bikecore.speeds import critical_speeds

    t0 = time.process_time()
    sets = [load(p) for p in paths]
    t1 = time.process_time()
    result = critical_speeds(np.stack([s.vector() for s in sets]))
    t2 = time.process_time()
    for i in range(len(sets)):
        result[i].bifurcation  # noqa: B018 - computed on first access
    t3 = time.process_time()
    return [("loading the files", t1 - t0), ("critical speeds, one batch", t2 - t1),
            ("bifurcations, one bicycle at a time", t3 - t2)]


def _speeds(out: str) -> list[dict[str, object]]:
    """The speed fields of each JSON line (the command's records also name the file)."""
    keys = ("bike", "weave", "capsize", "bifurcation", "weave_frequency", "stable_range")
    return [{k: json.loads(line)[k] for k in keys} for line in out.splitlines()]


def _in_process(paths: list[str], repeat: int) -> float:
    parse, _ = _cpu(_parse, paths, repeat)
    now, out_now = _cpu(_command, paths, repeat)
    before, out_before = _cpu(_one_at_a_time, paths, repeat)
    n = len(paths)
    print(f"in this process, CPU time, medians of {repeat}:")
    for label, t in [("parse the files (bikecore.parameters.load)", parse),
                     ("bikecore speeds --json (batched)", now),
                     ("one bicycle at a time (before)", before)]:
        print(f"  {label:<46}{t:8.3f} s {t / n * 1e6:8.0f} us per file")
    for label, t in _parts(paths):
        print(f"    of which {label:<36}{t:8.3f} s")
    same = _speeds(out_now) == _speeds(out_before)
    print(f"  same speeds as one at a time: {'yes' if same else 'NO'}")
    print(f"  batched / parsing:          {now / parse:6.2f}x  (target <= 2x)")
    print(f"  one at a time / parsing:    {before / parse:6.2f}x")
    print(f"  one at a time / batched:    {before / now:6.2f}x")
    return now / parse


def _programs(paths: list[str], repeat: int) -> None:
    bare, load, speeds, version = _child_cpus([
        [sys.executable, "-c", BARE_PARSE, *paths],
        [sys.executable, "-c", "import sys\nfrom bikecore.parameters import load\n"
         "for p in sys.argv[1:]:\n    load(p)", *paths],
        [sys.executable, "-m", "bikecore", "speeds", *paths, "--json"],
        [sys.executable, "-m", "bikecore", "--version"]], repeat)
    print(f"whole programs (start, imports and all), CPU time, medians of {repeat}, "
          f"taking turns:")
    for label, t in [("python -c 'tomllib, each file' (bare)", bare),
                     ("python -c 'bikecore load, each file'", load),
                     ("python -m bikecore speeds ... --json", speeds),
                     ("python -m bikecore --version (start-up)", version)]:
        print(f"  {label:<46}{t:8.3f} s")
    print(f"  speeds / bare parsing:        {speeds / bare:6.2f}x  (target <= 2x)")
    print(f"  speeds / bikecore load:       {speeds / load:6.2f}x")
    print(f"  bikecore load / bare parsing: {load / bare:6.2f}x")
    print(f"  start-up / bare parsing:      {version / bare:6.2f}x")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.cli",
                                     description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--files", type=int, default=2000, help="TOML files (default 2000)")
    parser.add_argument("--repeat", type=int, default=3, help="runs per measurement (3)")
    args = parser.parse_args(argv)
    print(f"bikecore command-line benchmark: {platform.python_implementation()} "
          f"{platform.python_version()}, {platform.machine()}, {os.cpu_count()} cores")
    with tempfile.TemporaryDirectory(prefix="bikecore-cli-bench-") as tmp:
        paths = write_files(Path(tmp), args.files)
        print(f"{len(paths)} TOML files, perturbed benchmark bicycles ({', '.join(PERTURBED)})")
        _in_process(paths, args.repeat)
        _programs(paths, args.repeat)
    return 0


if __name__ == "__main__":
    sys.exit(main())
