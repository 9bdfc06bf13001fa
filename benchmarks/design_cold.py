"""Cold and warm times of a design study: what a first solve costs, and what a repeat costs.

Measured in fresh interpreters (``python -c``, one per repeat), each:

* ``import bikecore.design`` (with NumPy, SciPy and CasADi);
* cold: the first ``load_study`` and ``solve`` in the process. The
  study shape's compiled functions are on disk (:mod:`bikecore.design.store`,
  written by an earlier process), so nothing is built;
* new study, same shape: ``load_study`` again (a new study object) and
  ``solve`` on it; its problem's functions are loaded from the store again,
  only the study's numbers and bounds are new;
* other bicycles, same shape: the study with every configuration's rear
  frame 5 % heavier (``mB``; ``dataclasses.replace``, no file read) and
  ``solve`` on it: the bicycles are inputs of the shape's functions,
  so nothing is built either;
* warm: ``solve`` on the same study again (median of the repeats in the
  process).

Apart from these, in fresh interpreters too:

* first ever: the cold run with no stored functions (an empty cache folder
  holding only the compiled critical speeds, ``BIKECORE_CACHE``): the
  shape's functions are built and compiled into the cache;
* where the cold time goes: the first load of the compiled critical speeds
  (``bikecore.compiled``, its library and cache key) timed on its own
  before ``load_study``, then the loading of the shape's stored functions
  (``load_functions``) apart from the rest of ``solve``.

Run as part of ``make bench-design`` (``python -m benchmarks.design``).
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from bikecore.kernel import cache as kernel_cache

#: What one fresh interpreter runs; it prints one JSON object of seconds.
_SCRIPT = r"""
import dataclasses, json, sys, time
t0 = time.perf_counter()
from bikecore import design
t1 = time.perf_counter()
study = design.load_study(sys.argv[1])
t2 = time.perf_counter()
r = design.solve(study)
t3 = time.perf_counter()
again = design.load_study(sys.argv[1])
t4 = time.perf_counter()
r2 = design.solve(again)
t5 = time.perf_counter()
other = dataclasses.replace(again, configurations={
    c: {**p, "mB": 1.05 * p["mB"]} for c, p in again.configurations.items()})
r3 = design.solve(other)
t6 = time.perf_counter()
warm = []
for _ in range(int(sys.argv[2])):
    t = time.perf_counter()
    design.solve(study)
    warm.append(time.perf_counter() - t)
warm.sort()
print(json.dumps({"import": t1 - t0, "load": t2 - t1, "solve": t3 - t2,
                  "same_load": t4 - t3, "same_solve": t5 - t4, "other_solve": t6 - t5,
                  "other_status": str(r3.status),
                  "warm": warm[len(warm) // 2], "status": str(r.status),
                  "same_status": str(r2.status), "solver": r.solver,
                  "kind": design.Problem(study).reduced.class_name(),
                  "identical": r.variables == r2.variables}))
"""

#: The cold run taken apart: the compiled critical speeds' first load, the
#: study's load, the stored functions' load, and the rest of the solve.
_PARTS = r"""
import json, sys, time
from bikecore import compiled, design
from bikecore.design import problem
from bikecore.design.study import shape_of
t0 = time.perf_counter()
compiled.available()
t1 = time.perf_counter()
study = design.load_study(sys.argv[1])
t2 = time.perf_counter()
problem.load_functions(shape_of(study))
t3 = time.perf_counter()
r = design.solve(study)
t4 = time.perf_counter()
print(json.dumps({"compiled": t1 - t0, "load": t2 - t1, "functions": t3 - t2,
                  "solve": t4 - t3, "status": str(r.status)}))
"""


def _run(script: str, args: list[str], env: dict[str, str] | None = None) -> dict:
    done = subprocess.run([sys.executable, "-c", script, *args], capture_output=True,
                          text=True, check=True, env=env)
    return json.loads(done.stdout.strip().splitlines()[-1])


def fresh_runs(study: str, processes: int = 5, warm: int = 21) -> list[dict]:
    """One JSON record of :data:`_SCRIPT` per fresh interpreter (see the module docstring)."""
    return [_run(_SCRIPT, [study, str(warm)]) for _ in range(processes)]


def first_ever_runs(study: str, processes: int = 3) -> list[dict]:
    """Cold runs with no stored design functions, each in its own empty cache folder.

    The folder holds links to every other file of the cache (the compiled
    critical speeds), so that only the design functions are built.
    """
    out = []
    for _ in range(processes):
        with tempfile.TemporaryDirectory() as tmp:
            cache = kernel_cache.folder()
            for p in cache.iterdir() if cache is not None else []:
                if p.is_file() and not p.name.startswith(("design-", ".")):
                    (Path(tmp) / p.name).symlink_to(p)
            first = _run(_SCRIPT, [study, "1"], {**os.environ, "BIKECORE_CACHE": tmp})
            stored = sorted(Path(tmp).glob("design-*"))
            first["stored"] = len(stored)
            out.append(first)
    return out


def _ms(t: float) -> str:
    return f"{t * 1e3:.2f} ms"


def _median(runs: list[dict], key: str) -> float:
    return statistics.median(r[key] for r in runs)


def print_cold_warm(study: str, processes: int = 5) -> None:
    """Print the first-ever, cold, same-shape and warm times (medians of fresh interpreters)."""
    _run(_SCRIPT, [study, "1"])  # stores the shape's functions if they were not
    runs = fresh_runs(study, processes)
    firsts = first_ever_runs(study, max(1, min(3, processes)))
    parts = [_run(_PARTS, [study]) for _ in range(processes)]

    def med(key: str) -> float:
        return _median(runs, key)

    cold = med("load") + med("solve")
    first = _median(firsts, "load") + _median(firsts, "solve")
    print(f"Cold and warm, study {study} (medians of {processes} fresh interpreters; the "
          f"first-ever of {len(firsts)}):")
    print(f"  import bikecore.design (NumPy, SciPy, CasADi)             {_ms(med('import')):>10}")
    print(f"  first ever: load_study + solve, nothing stored         {_ms(first):>10}  "
          f"(load {_ms(_median(firsts, 'load'))}, solve {_ms(_median(firsts, 'solve'))}: "
          f"builds the shape's functions and compiles them into the cache; "
          f"{firsts[0]['stored']} entry written)")
    print(f"  cold: first load_study + solve, functions on disk      {_ms(cold):>10}  "
          f"(load {_ms(med('load'))}, solve {_ms(med('solve'))}; {runs[0]['solver']}, "
          f"{runs[0]['status']}; functions: {runs[0]['kind']})")
    print(f"  new study of the same shape: load_study + solve        "
          f"{_ms(med('same_load') + med('same_solve')):>10}  (load "
          f"{_ms(med('same_load'))}, solve {_ms(med('same_solve'))}; functions reused; "
          f"same result: {all(r['identical'] for r in runs)})")
    print(f"  other bicycles, same shape (mB 5 % up): solve          "
          f"{_ms(med('other_solve')):>10}  (functions reused; {runs[0]['other_status']})")
    print(f"  warm: solve again on the same study                   {_ms(med('warm')):>10}")
    lib, load, fns, rest = (_median(parts, k) for k in ("compiled", "load", "functions",
                                                        "solve"))
    print(f"  Where the cold time goes (fresh interpreters, each part timed on its own): "
          f"first load of the compiled critical speeds (bikecore.compiled: its library and "
          f"cache key) {_ms(lib)}; load_study after it {_ms(load)}; the shape's stored "
          f"functions {_ms(fns)}; the rest of solve {_ms(rest)}.")
    target = 10e-3
    after = load + fns + rest
    print(f"  Target: the study from a cold start (load and solve) in <= {_ms(target)}: "
          f"{_ms(cold)} ({'met' if cold <= target else 'NOT met'}); after the compiled "
          f"critical speeds' first load (the parts above) {_ms(after)} "
          f"({'met' if after <= target else 'NOT met'}).")
    print()
