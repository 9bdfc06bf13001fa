"""Cold and warm times of a design study: what a first solve costs, and what a repeat costs.

Measured in fresh interpreters (``python -c``, one per repeat), each:

* ``import bikecore.design`` (with NumPy, SciPy and CasADi);
* cold: the first ``load_study`` and ``run_study`` in the process, which
  builds the study shape's CasADi functions;
* new study, same shape: ``load_study`` again (a new study object) and
  ``run_study`` on it; the functions built for the first are reused, only
  the study's numbers and bounds are new;
* other bicycles, same shape: the study with every configuration's rear
  frame 5 % heavier (``mB``; ``dataclasses.replace``, no file read) and
  ``run_study`` on it: the bicycles are inputs of the shape's functions,
  so nothing is built either;
* warm: ``run_study`` on the same study again (median of the repeats in the
  process).

Run as part of ``make bench-design`` (``python -m bikecore.benchmarks.design``).
"""

from __future__ import annotations

import json
import statistics
import subprocess
import sys

#: What one fresh interpreter runs; it prints one JSON object of seconds.
_SCRIPT = r"""
import dataclasses, json, sys, time
t0 = time.perf_counter()
from bikecore import design
t1 = time.perf_counter()
study = design.load_study(sys.argv[1])
t2 = time.perf_counter()
r = design.run_study(study)
t3 = time.perf_counter()
again = design.load_study(sys.argv[1])
t4 = time.perf_counter()
r2 = design.run_study(again)
t5 = time.perf_counter()
other = dataclasses.replace(again, configurations={
    c: {**p, "mB": 1.05 * p["mB"]} for c, p in again.configurations.items()})
r3 = design.run_study(other)
t6 = time.perf_counter()
warm = []
for _ in range(int(sys.argv[2])):
    t = time.perf_counter()
    design.run_study(study)
    warm.append(time.perf_counter() - t)
warm.sort()
print(json.dumps({"import": t1 - t0, "load": t2 - t1, "solve": t3 - t2,
                  "same_load": t4 - t3, "same_solve": t5 - t4, "other_solve": t6 - t5,
                  "other_status": str(r3.status),
                  "warm": warm[len(warm) // 2], "status": str(r.status),
                  "same_status": str(r2.status), "solver": r.solver,
                  "identical": r.variables == r2.variables}))
"""


def fresh_runs(study: str, processes: int = 5, warm: int = 21) -> list[dict]:
    """One JSON record per fresh interpreter (see the module docstring)."""
    out = []
    for _ in range(processes):
        done = subprocess.run([sys.executable, "-c", _SCRIPT, study, str(warm)],
                              capture_output=True, text=True, check=True)
        out.append(json.loads(done.stdout.strip().splitlines()[-1]))
    return out


def _ms(t: float) -> str:
    return f"{t * 1e3:.2f} ms"


def print_cold_warm(study: str, processes: int = 5) -> None:
    """Print the cold, same-shape and warm times (medians over fresh interpreters)."""
    runs = fresh_runs(study, processes)

    def med(key: str) -> float:
        return statistics.median(r[key] for r in runs)

    print(f"Cold and warm, study {study} (medians of {processes} fresh interpreters):")
    print(f"  import bikecore.design (NumPy, SciPy, CasADi)        {_ms(med('import')):>10}")
    print(f"  cold: first load_study + run_study (builds the shape) "
          f"{_ms(med('load') + med('solve')):>10}  (load {_ms(med('load'))}, "
          f"solve {_ms(med('solve'))}; {runs[0]['solver']}, {runs[0]['status']})")
    print(f"  new study of the same shape: load_study + run_study    "
          f"{_ms(med('same_load') + med('same_solve')):>10}  (load "
          f"{_ms(med('same_load'))}, solve {_ms(med('same_solve'))}; functions reused; "
          f"same result: {all(r['identical'] for r in runs)})")
    print(f"  other bicycles, same shape (mB 5 % up): run_study      "
          f"{_ms(med('other_solve')):>10}  (functions reused; {runs[0]['other_status']})")
    print(f"  warm: run_study again on the same study               {_ms(med('warm')):>10}")
    target = 10e-3
    same = med("same_load") + med("same_solve")
    print(f"  Target: the study from a cold start (load and solve) in <= {_ms(target)}: "
          f"first in the process {_ms(med('load') + med('solve'))} "
          f"({'met' if med('load') + med('solve') <= target else 'NOT met'}); "
          f"after the one-time build, a new study of the shape {_ms(same)} "
          f"({'met' if same <= target else 'NOT met'}).")
    print()
