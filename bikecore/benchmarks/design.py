"""Design-study speed: IPOPT with exact derivatives against Nelder-Mead, in one run.

Solves the Midracer study (``bikecore/data/studies/midracer.toml``: the
short version's head angle and trail such that both Midracer versions weave
at the Lowracer's speed, eq. 3 of "On the design of a recumbent bicycle with
a perspective on handling qualities") from the study's start with

1. :func:`bikecore.design.run_study`: IPOPT through CasADi, exact gradients,
   Jacobians and Hessians;
2. :func:`bikecore.design.nelder_mead`: scipy's Nelder-Mead, the algorithm of
   the paper's ``fminsearch``, with ``fminsearch``'s tolerances
   (``TolX = TolFun = 1e-4``);
3. the same with tight tolerances (``xatol = 1e-10, fatol = 1e-16``);
4. the same stopped at the fewest evaluations after which its best design
   has ``J <= 1e-12`` (found by bisection on ``maxfev``; the runs share one
   trajectory, so this is the evaluation at which Nelder-Mead first reaches
   the threshold, a count it can only know in hindsight).

Each is repeated (``--repeat``, default 7, interleaved) and the medians are
printed with the ratios Nelder-Mead / IPOPT.

Model evaluations are counted as follows. IPOPT: every call of the NLP's
functions (objective, constraints, objective gradient, constraint Jacobian,
Lagrangian Hessian) as reported by the solver's statistics; each evaluates
the study's expressions for both configurations. Also shown is the number of
distinct design points IPOPT evaluated, read from one extra, untimed solve
with CasADi's ``monitor`` option (the NLP inputs of every call). Nelder-Mead:
its objective evaluations, each of which computes the critical speeds of
both configurations with :func:`bikecore.speeds.critical_speeds`.

Wall time is that of the whole call (checks of the start, the solve, and the
direct evaluation and exact reduced Hessian of the solution, the same for
both methods); the solver time is the ``solve_time`` of each result (IPOPT's
solve without building the NLP; Nelder-Mead's ``minimize``). The NLP is
built once per study, in the first call, which is timed separately.

Run: ``make bench-design`` or ``python -m bikecore.benchmarks.design``.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import platform
import re
import statistics
import sys
import time
from collections.abc import Callable
from importlib.metadata import version
from typing import Any

import casadi as ca
import numpy as np

from bikecore import design

#: The target the comparison checks.
TARGET_OBJECTIVE = 1e-12
TARGET_RATIO = 20.0

#: Tight tolerances for Nelder-Mead.
TIGHT = {"xatol": 1e-10, "fatol": 1e-16}

_FUNCTIONS = ("nlp_f", "nlp_g", "nlp_grad_f", "nlp_jac_g", "nlp_hess_l")


def ipopt_design_points(study_name: str) -> tuple[int, int, design.DesignResult]:
    """Distinct design points and NLP calls of one IPOPT solve, from CasADi's monitor.

    Solves a freshly loaded study (so that its NLP is built here) with
    ``monitor`` on for every NLP function; each call prints its inputs and
    outputs to six digits. The design points are the distinct pairs (``x``,
    objective value) of the objective's calls (the last iterates agree to six
    digits, their objectives do not), and any ``x`` of another call at which
    the objective was not evaluated.

    Returns
    -------
    (points, calls, result)
    """
    original = ca.nlpsol

    def monitored(name: str, plugin: str, nlp: Any, opts: dict) -> Any:
        return original(name, plugin, nlp, {**opts, "monitor": list(_FUNCTIONS)})

    study = design.load_study(study_name)
    log = io.StringIO()
    setattr(design.ca, "nlpsol", monitored)  # noqa: B010  (design.ca is casadi)
    try:
        with contextlib.redirect_stdout(log):
            result = design.run_study(study)
    finally:
        setattr(design.ca, "nlpsol", original)  # noqa: B010
    text = log.getvalue()
    calls = re.findall(r'(nlp_\w+) input nonzeros:\s*0 \(x\): \[([^\]]*)\]', text)
    f_values = re.findall(r'nlp_f output nonzeros:\s*0 \(f\): \[([^\]]*)\]', text)
    # Points: the objective evaluations at distinct (x, f), and the x of any
    # other call at which the objective was never evaluated.
    f_points = {(x, f) for (func, x), f in zip(
        ((c, x) for c, x in calls if c == "nlp_f"), f_values)}
    f_xs = {x for x, _ in f_points}
    points = f_points | {(x, "") for func, x in calls
                         if func != "nlp_f" and x not in f_xs}
    return len(points), len(calls), result


def nelder_mead_first_reaching(study: design.Study, threshold: float,
                               upper: int) -> design.DesignResult | None:
    """Nelder-Mead stopped as soon as its best design has ``J <= threshold``.

    Bisection on ``maxfev`` between ``len(variables) + 1`` and ``upper``;
    ``None`` if even ``upper`` evaluations do not reach it.
    """
    lo, hi = len(study.variables) + 1, upper
    best = design.nelder_mead(study, maxfev=hi, xatol=0.0, fatol=0.0)
    if not best.objective <= threshold:
        return None
    while lo < hi:
        mid = (lo + hi) // 2
        r = design.nelder_mead(study, maxfev=mid, xatol=0.0, fatol=0.0)
        if r.objective <= threshold:
            hi, best = mid, r
        else:
            lo = mid + 1
    return best


def _nlp_function_time(study: design.Study) -> float | None:
    """Wall time IPOPT's last solve of ``study`` spent in the NLP's functions.

    Read from the statistics of the CasADi solver the study keeps (an
    internal of :mod:`bikecore.design`); None if they are not there.
    """
    try:
        solvers = list(design._problem(study).solvers.values())
        stats = solvers[-1].stats()
        return float(sum(stats[f"t_wall_{f}"] for f in _FUNCTIONS))
    except (AttributeError, IndexError, KeyError):
        return None


def _timed(func: Callable[[], design.DesignResult]) -> tuple[float, design.DesignResult]:
    t0 = time.perf_counter()
    r = func()
    return time.perf_counter() - t0, r


def _calls(r: design.DesignResult) -> int:
    return int(sum(r.evaluations.values()))


def _ms(t: float) -> str:
    return f"{t * 1e3:.2f} ms"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7,
                        help="repetitions; medians are reported (default 7, at least 5)")
    parser.add_argument("--study", default="midracer",
                        help="study name or TOML file (default midracer)")
    args = parser.parse_args(argv)
    repeat = max(5, args.repeat)

    import scipy.optimize  # noqa: F401  (imported before any timing)

    study = design.load_study(args.study)
    n_cfg = len(study.configurations)
    first_wall, first = _timed(lambda: design.run_study(study))  # builds the NLP
    design.nelder_mead(study)  # warm-up
    methods: dict[str, Callable[[], design.DesignResult]] = {
        "ipopt": lambda: design.run_study(study),
        "nm": lambda: design.nelder_mead(study),
        "nm_tight": lambda: design.nelder_mead(study, xatol=TIGHT["xatol"],
                                               fatol=TIGHT["fatol"]),
    }
    walls: dict[str, list[float]] = {k: [] for k in methods}
    solves: dict[str, list[float]] = {k: [] for k in methods}
    results: dict[str, design.DesignResult] = {}
    for _ in range(repeat):
        for key, func in methods.items():
            wall, r = _timed(func)
            walls[key].append(wall)
            solves[key].append(r.solve_time)
            results[key] = r
    points, monitored_calls, monitored = ipopt_design_points(args.study)
    upper = max(_calls(results["nm"]), _calls(results["nm_tight"]))
    first_reach = nelder_mead_first_reaching(study, TARGET_OBJECTIVE, upper)
    reach_walls: list[float] = []
    if first_reach is not None:
        fev = _calls(first_reach)
        for _ in range(repeat):
            wall, r = _timed(lambda: design.nelder_mead(study, maxfev=fev, xatol=0.0,
                                                        fatol=0.0))
            reach_walls.append(wall)
            first_reach = r

    med = {k: statistics.median(v) for k, v in walls.items()}
    med_solve = {k: statistics.median(v) for k, v in solves.items()}
    ip = results["ipopt"]
    ip_calls = _calls(ip)

    print(f"machine: {platform.platform()}, {os.cpu_count()} cores, Python "
          f"{platform.python_version()}, numpy {np.__version__}, scipy {version('scipy')}, "
          f"casadi {version('casadi')}")
    print(f"study {study.name}: {study.title}; from the start "
          + ", ".join(f"{v.key} = {v.start:g} {v.unit}" for v in study.variables)
          + f"; medians of {repeat} runs")
    print()
    rows: list[tuple[str, design.DesignResult, str, str, float, float]] = [
        ("IPOPT, exact derivatives", ip, f"{ip_calls} NLP calls", str(points),
         med["ipopt"], med_solve["ipopt"]),
        ("Nelder-Mead, TolX = TolFun = 1e-4", results["nm"],
         f"{_calls(results['nm'])} objective", str(_calls(results["nm"])),
         med["nm"], med_solve["nm"]),
        ("Nelder-Mead, xatol 1e-10, fatol 1e-16", results["nm_tight"],
         f"{_calls(results['nm_tight'])} objective", str(_calls(results["nm_tight"])),
         med["nm_tight"], med_solve["nm_tight"]),
    ]
    if first_reach is not None:
        rows.append((f"Nelder-Mead, stopped at first J <= {TARGET_OBJECTIVE:g}", first_reach,
                     f"{_calls(first_reach)} objective", str(_calls(first_reach)),
                     statistics.median(reach_walls), first_reach.solve_time))
    print(f"{'method':<44}{'status':>16}{'objective':>11}{'iter':>6}"
          f"{'model evaluations':>20}{'points':>8}{'whole call':>13}{'solver':>12}")
    for label, r, evals, pts, wall, solve in rows:
        print(f"{label:<44}{r.status:>16}{r.objective:>11.2e}{r.iterations:>6}"
              f"{evals:>20}{pts:>8}{_ms(wall):>13}{_ms(solve):>12}")
    print(f"IPOPT's first call, which builds the study's NLP: {_ms(first_wall)} "
          f"(status {first.status}).")
    ev = ip.evaluations
    print("IPOPT's NLP calls: " + ", ".join(f"{k} {v}" for k, v in ev.items())
          + f"; each evaluates the expressions of all {n_cfg} configurations. "
          f"Distinct design points: {points} (one monitored solve, {monitored_calls} "
          f"calls, status {monitored.status}).")
    inside = _nlp_function_time(study)
    if inside is not None:
        print(f"Of IPOPT's solver time in the last solve ({_ms(ip.solve_time)}), "
              f"{_ms(inside)} is spent in the NLP's functions, the rest in IPOPT itself "
              f"(its linear algebra, line search and bookkeeping).")
    print(f"A Nelder-Mead evaluation computes the critical speeds of all {n_cfg} "
          f"configurations ({n_cfg} critical_speeds solves); its points are its "
          f"evaluations.")
    print()

    print(f"{'Ratios Nelder-Mead / IPOPT':<46}{'evaluations/calls':>19}"
          f"{'evaluations/points':>20}{'whole call':>12}{'solver':>9}")
    verdicts = []
    for label, r, _, _, wall, solve in rows[1:]:
        nm_evals = _calls(r)
        a, b = nm_evals / ip_calls, nm_evals / points
        c, d = wall / med["ipopt"], solve / med_solve["ipopt"]
        print(f"  {label:<44}{a:>18.1f}x{b:>19.1f}x{c:>11.1f}x{d:>8.1f}x")
        verdicts.append((label, r, a, b, c, d))
    print()

    print(f"Target: objective <= {TARGET_OBJECTIVE:g} with >= {TARGET_RATIO:g}x fewer model "
          f"evaluations and >= {TARGET_RATIO:g}x less wall time than Nelder-Mead.")
    reached = ip.objective <= TARGET_OBJECTIVE
    print(f"  IPOPT's objective {ip.objective:.2e}: "
          f"{'meets' if reached else 'does not meet'} J <= {TARGET_OBJECTIVE:g}.")
    overall = reached
    for label, r, a, b, c, d in verdicts:
        if not r.objective <= TARGET_OBJECTIVE:
            print(f"  {label}: reaches only J = {r.objective:.2e}; not a reference "
                  f"for the target.")
            continue
        ok_evals, ok_wall = a >= TARGET_RATIO, c >= TARGET_RATIO
        overall = overall and ok_evals and ok_wall
        print(f"  against {label} (J = {r.objective:.1e}): evaluations {a:.1f}x "
              f"counting every IPOPT call ({'met' if ok_evals else 'NOT met'}; "
              f"{b:.1f}x counting distinct points, {'met' if b >= TARGET_RATIO else 'not met'}), "
              f"wall time {c:.1f}x ({'met' if ok_wall else 'NOT met'}; solver time only "
              f"{d:.1f}x)")
    print(f"  Overall: the target is {'MET' if overall else 'NOT MET'}.")
    return 0


if __name__ == "__main__":
    sys.exit(main())
