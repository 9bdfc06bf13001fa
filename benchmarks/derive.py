r"""Benchmark: regenerating the bikecore Whipple model vs. SymPy's own bicycle test.

This is a benchmark script, not a test. In one run on the current machine it
measures the wall-clock time of two things, each in a fresh subprocess started
with the same interpreter that runs this script (``sys.executable``):

(a) derive -- regenerating the model::

        python derive/generate.py OUTDIR

    run from the project root (two levels above this file), with
    ``PYTHONHASHSEED=0``, into a fresh temporary OUTDIR for every run.

(b) sympy -- SymPy's own linearized Whipple bicycle test, located in the
    installed sympy package::

        python -m pytest -q -p no:cacheprovider \\
            -c SCRATCH/pytest.ini --rootdir SITE --confcutdir SITE \\
            SITE/sympy/physics/mechanics/tests/test_kane3.py

    run from a scratch directory, also with ``PYTHONHASHSEED=0`` (and without
    PYTEST_ADDOPTS).  SITE is the directory holding the installed ``sympy``
    package.  The explicit ``-c`` matters: when the virtualenv lives inside
    this project, pytest would otherwise walk up from the test file, pick up
    this project's pyproject.toml (``--strict-markers``) and fail on SymPy's
    unregistered ``tooslow`` marker.  The scratch pytest.ini only registers
    SymPy's markers, as SymPy's own repository pytest.ini does, and
    ``--confcutdir SITE`` keeps ``sympy/conftest.py`` loaded.

Each measurement is the wall time of the whole subprocess, interpreter start-up
and imports included; for (a) also its CPU time (user and system, from
``getrusage`` of the children), which varies less with the other load of a
shared machine.  The script prints what each side computes, for each the
median and the individual runs, then the ratio sympy/derive (of the medians),
whether the median of (a) meets the target of at most 5 s, and the machine:
platform, CPU count, Python, and the sympy and casadi versions.

With ``--baseline DIR``, DIR's ``derive/generate.py`` (another checkout, e.g.
an older commit's ``derive/`` folder extracted with ``git archive``) is timed
the same way, each of its runs right after one of (a), so that both see the
same load on a shared machine; the script then prints its median and the
ratio baseline/derive.

How to run (from the project root)::

    make bench-derive
    # or directly:
    .venv/bin/python -m benchmarks.derive [--repeat N] [--sympy-repeat M] \
        [--skip-sympy] [--baseline DIR]

Options:
    --repeat N        runs of derive/generate.py (default 5; 0 skips it)
    --sympy-repeat M  runs of SymPy's test_kane3.py (default 1, because one run
                      takes on the order of a minute; 0 skips it)
    --skip-sympy      do not run SymPy's test at all
    --baseline DIR    also time DIR/derive/generate.py, interleaved with (a)

If derive/generate.py does not exist, that half is skipped with a message.
If SymPy's test file is missing from the installed sympy, the script says so
and exits 1.  If any subprocess fails, the script prints the tail of its
stderr (and stdout) and exits 1.
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from importlib import metadata
from pathlib import Path

PROJECT_ROOT = Path(__file__).resolve().parents[1]
GENERATE = Path("derive") / "generate.py"  # relative to PROJECT_ROOT
SYMPY_TEST = Path("physics") / "mechanics" / "tests" / "test_kane3.py"
TAIL_LINES = 40
#: The target for (a): the median wall time of regenerating the model.
TARGET_SECONDS = 5.0


class SubprocessFailed(Exception):
    """A benchmarked subprocess exited non-zero."""

    def __init__(self, label: str, cmd: list[str], proc: subprocess.CompletedProcess):
        super().__init__(f"{label} failed with exit code {proc.returncode}")
        self.label = label
        self.cmd = cmd
        self.proc = proc


# Registers the markers SymPy's test helpers use (sympy/testing/pytest.py),
# like the pytest.ini in SymPy's source repository; nothing else.
SYMPY_PYTEST_INI = """\
[pytest]
markers =
    slow: SymPy slow test
    tooslow: SymPy too-slow test
    nocache_fail: SymPy test that fails without the cache
"""


def _env(drop: tuple[str, ...] = ()) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in drop}
    env["PYTHONHASHSEED"] = "0"
    return env


def _tail(text: str, n: int = TAIL_LINES) -> str:
    lines = text.rstrip().splitlines()
    return "\n".join(lines[-n:])


def _timed_run(
    label: str, cmd: list[str], cwd: Path, env: dict[str, str]
) -> tuple[float, subprocess.CompletedProcess]:
    """Run cmd in cwd; return (wall seconds, completed process). Raise on failure."""
    start = time.perf_counter()
    proc = subprocess.run(
        cmd,
        cwd=str(cwd),
        env=env,
        stdin=subprocess.DEVNULL,
        capture_output=True,
        text=True,
        errors="replace",
    )
    elapsed = time.perf_counter() - start
    if proc.returncode != 0:
        raise SubprocessFailed(label, cmd, proc)
    return elapsed, proc


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _derive_once(root: Path) -> tuple[float, float, str]:
    """Time ``root``'s derive/generate.py into a fresh folder: wall, CPU, note."""
    with tempfile.TemporaryDirectory(prefix="bikecore-derive-") as outdir:
        cmd = [sys.executable, str(GENERATE), outdir]
        cpu = _children_cpu()
        elapsed, _ = _timed_run(f"{root / GENERATE}", cmd, root, _env())
        cpu = _children_cpu() - cpu
        produced = sum(1 for p in Path(outdir).rglob("*") if p.is_file())
    return elapsed, cpu, (f"{produced} file(s) written" if produced
                          else "WARNING: OUTDIR left empty")


def bench_derive(repeat: int, baseline: Path | None = None) -> dict[str, list[float]]:
    """Runs of this checkout's generator and, after each, of ``baseline``'s.

    Wall times under "derive" and "baseline", the subprocesses' CPU times
    (user and system) under "derive CPU" and "baseline CPU": on a shared
    machine the CPU time varies less with the other load.
    """
    out: dict[str, list[float]] = {}
    roots = [("derive", PROJECT_ROOT)] + ([("baseline", baseline)] if baseline else [])
    for i in range(repeat):
        for name, root in roots:
            elapsed, cpu, note = _derive_once(root)
            print(f"  {name} run {i + 1}/{repeat}: {elapsed:8.2f} s, CPU {cpu:6.2f} s  "
                  f"({note})", flush=True)
            out.setdefault(name, []).append(elapsed)
            out.setdefault(f"{name} CPU", []).append(cpu)
    return out


def _pytest_summary(stdout: str) -> str:
    lines = [ln.strip() for ln in stdout.strip().splitlines() if ln.strip()]
    return lines[-1] if lines else "no output"


def bench_sympy(test_file: Path, site: Path, repeat: int) -> list[float]:
    times: list[float] = []
    env = _env(drop=("PYTEST_ADDOPTS",))
    for i in range(repeat):
        with tempfile.TemporaryDirectory(prefix="bikecore-sympy-") as scratch:
            ini = Path(scratch) / "pytest.ini"
            ini.write_text(SYMPY_PYTEST_INI)
            cmd = [
                sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                "-c", str(ini), "--rootdir", str(site), "--confcutdir", str(site),
                str(test_file),
            ]
            elapsed, proc = _timed_run("sympy test_kane3.py", cmd, Path(scratch), env)
        print(
            f"  sympy  run {i + 1}/{repeat}: {elapsed:8.2f} s  ({_pytest_summary(proc.stdout)})",
            flush=True,
        )
        times.append(elapsed)
    return times


def _version(dist: str) -> str:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return "not installed"


def machine_info() -> list[tuple[str, str]]:
    cpus = str(os.cpu_count())
    if hasattr(os, "sched_getaffinity"):
        usable = len(os.sched_getaffinity(0))
        if str(usable) != cpus:
            cpus += f" ({usable} usable)"
    proc_name = platform.processor() or platform.machine()
    return [
        ("platform", platform.platform()),
        ("processor", proc_name),
        ("cpu count", cpus),
        ("python", f"{platform.python_implementation()} "
                   f"{platform.python_version()} ({sys.executable})"),
        ("sympy", _version("sympy")),
        ("casadi", _version("casadi")),
    ]


def _fmt_runs(times: list[float]) -> str:
    return ", ".join(f"{t:.2f}" for t in times)


#: What each side computes: they are not the same work (printed with the times).
WHAT_EACH_COMPUTES = {
    "derive": "bikecore's derive/generate.py: Kane's equations of the Whipple bicycle, "
              "linearized to the four 2x2 canonical matrices M, C1, K0, K2 symbolically, "
              "checked (operating point, equilibrium, speed and gravity dependence), and "
              "the code of these outputs generated and written: CasADi functions of M, "
              "C1, K0, K2 and of the state-space A(p, v), B(p) in Python (whipple.py), "
              "C source and header (whipple.c, whipple.h), __init__.py",
    "sympy": "SymPy's test_kane3.py: the full nonlinear Whipple model by Kane's method, "
             "linearized numerically at the benchmark's parameters to the 4x4 state "
             "matrix A at one speed, compared with the published values; no code generated",
}


def print_report(results: dict[str, list[float] | str]) -> None:
    print()
    print("What each side computes:")
    for name, what in WHAT_EACH_COMPUTES.items():
        print(f"  {name}: {what}")
    if "baseline" in results:
        print("  baseline: the same derive/generate.py run of the --baseline checkout")
    print()
    print(f"{'benchmark':<12} {'median [s]':>11}  runs [s]")
    print(f"{'-' * 12} {'-' * 11}  {'-' * 30}")
    for name, value in results.items():
        if isinstance(value, str):
            print(f"{name:<12} {'-':>11}  {value}")
        else:
            print(f"{name:<12} {statistics.median(value):>11.2f}  {_fmt_runs(value)}")

    derive, sympy_ = results.get("derive"), results.get("sympy")
    if isinstance(derive, list) and isinstance(sympy_, list):
        ratio = statistics.median(sympy_) / statistics.median(derive)
        print(f"\nratio sympy/derive (medians): {ratio:.2f}x"
              + (" (under 1x: derive is the slower)" if ratio < 1 else ""))
    else:
        print("\nratio sympy/derive (medians): n/a (one side not measured)")
    baseline = results.get("baseline")
    if isinstance(derive, list) and isinstance(baseline, list):
        ratio = statistics.median(baseline) / statistics.median(derive)
        cpu_base, cpu = results["baseline CPU"], results["derive CPU"]
        assert isinstance(cpu_base, list) and isinstance(cpu, list)
        cpu_ratio = statistics.median(cpu_base) / statistics.median(cpu)
        print(f"ratio baseline/derive (medians): {ratio:.2f}x wall, {cpu_ratio:.2f}x CPU")
    if isinstance(derive, list):
        median = statistics.median(derive)
        verdict = "met" if median <= TARGET_SECONDS else "NOT met"
        print(f"target (derive median at most {TARGET_SECONDS:g} s): {verdict}, "
              f"{median:.2f} s")

    print("\nmachine:")
    for key, value in machine_info():
        print(f"  {key:<10} {value}")


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    def nonneg(text: str) -> int:
        value = int(text)
        if value < 0:
            raise argparse.ArgumentTypeError("must be >= 0")
        return value

    parser = argparse.ArgumentParser(
        description="Time derive/generate.py against SymPy's test_kane3.py (see module docstring)."
    )
    parser.add_argument("--repeat", type=nonneg, default=5, metavar="N",
                        help="runs of derive/generate.py (default: 5; 0 skips it)")
    parser.add_argument("--sympy-repeat", type=nonneg, default=1, metavar="M",
                        help="runs of SymPy's test_kane3.py (default: 1; 0 skips it)")
    parser.add_argument("--skip-sympy", action="store_true",
                        help="do not run SymPy's test_kane3.py")
    parser.add_argument("--baseline", type=Path, metavar="DIR",
                        help="another checkout whose derive/generate.py is timed too, "
                             "each run right after one of this checkout's")
    return parser.parse_args(argv)


def _derive_results(repeat: int, baseline: Path | None) -> dict[str, list[float] | str]:
    """Run half (a) (and the baseline): the entries of the results table."""
    if repeat == 0:
        return {"derive": "skipped (--repeat 0)"}
    if not (PROJECT_ROOT / GENERATE).is_file():
        msg = f"skipped: {PROJECT_ROOT / GENERATE} does not exist"
        print(f"derive: {msg}", flush=True)
        return {"derive": msg}
    print(f"derive: {GENERATE} OUTDIR  x{repeat}", flush=True)
    if baseline is not None:
        print(f"baseline: {baseline / GENERATE} OUTDIR  x{repeat}", flush=True)
    return dict(bench_derive(repeat, baseline))


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    results: dict[str, list[float] | str] = {}

    if args.baseline is not None and not (args.baseline / GENERATE).is_file():
        print(f"error: --baseline {args.baseline}: {args.baseline / GENERATE} "
              "does not exist", file=sys.stderr)
        return 1
    run_sympy = not args.skip_sympy and args.sympy_repeat > 0
    test_file: Path | None = None
    site: Path | None = None
    if run_sympy:
        import sympy  # only needed to locate the installed test file

        sympy_pkg = Path(sympy.__file__).resolve().parent
        site = sympy_pkg.parent
        test_file = sympy_pkg / SYMPY_TEST
        if not test_file.is_file():
            print(f"error: SymPy's bicycle test not found at {test_file} "
                  f"(sympy {sympy.__version__}; tests not installed?)", file=sys.stderr)
            return 1

    print(f"project root: {PROJECT_ROOT}")
    try:
        results |= _derive_results(args.repeat, args.baseline)
        if run_sympy:
            assert test_file is not None and site is not None
            print(f"sympy: pytest {test_file}  x{args.sympy_repeat}", flush=True)
            results["sympy"] = bench_sympy(test_file, site, args.sympy_repeat)
        else:
            results["sympy"] = ("skipped (--skip-sympy)" if args.skip_sympy
                                else "skipped (--sympy-repeat 0)")
    except SubprocessFailed as exc:
        print(f"\nerror: {exc}", file=sys.stderr)
        print(f"command: {' '.join(exc.cmd)}", file=sys.stderr)
        for stream, text in (("stderr", exc.proc.stderr), ("stdout", exc.proc.stdout)):
            if text and text.strip():
                print(f"--- {stream} (last {TAIL_LINES} lines) ---", file=sys.stderr)
                print(_tail(text), file=sys.stderr)
        return 1

    print_report(results)
    return 0


if __name__ == "__main__":
    sys.exit(main())
