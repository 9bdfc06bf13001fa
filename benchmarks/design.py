"""Design-study speed: the exact-gradient solves against Nelder-Mead, in one run.

Solves the Midracer study (``bikecore/data/studies/midracer.toml``: the
short version's head angle and trail such that both Midracer versions weave
at the Lowracer's speed, eq. 3 of "On the design of a recumbent bicycle with
a perspective on handling qualities") from the study's start with

1. :func:`bikecore.design.solve` as it runs by default: where an exact
   match can exist (the objective is a sum of as many squared target
   residuals as there are free variables) it solves the square system
   ``[defining equations; residuals] = 0`` by Newton's method with the
   exact Jacobian (falling back to 2 if that fails);
2. ``solve(study, "ipopt")``: IPOPT through CasADi on the
   least-squares problem, exact gradients, Jacobians and Hessians;
3. ``solve(study, "nelder-mead")``: scipy's Nelder-Mead, the algorithm of
   the paper's ``fminsearch``, with ``fminsearch``'s tolerances
   (``TolX = TolFun = 1e-4``);
4. the same with tight tolerances (``xatol = 1e-10, fatol = 1e-16``);
5. the same stopped at the fewest evaluations after which its best design
   has ``J <= 1e-12`` (found by bisection on ``maxfev``; the runs share one
   trajectory, so this is the evaluation at which Nelder-Mead first reaches
   the threshold, a count it can only know in hindsight).

All start from the same point, the study's start. Each is repeated
(``--repeat``, default 7, interleaved) and the medians are printed with the
ratios Nelder-Mead / exact-gradient solve.

Model evaluations are counted three ways.

* Solver calls, as the solvers report them: the square system's calls
  (each evaluates the residuals of both configurations and their exact
  Jacobian at one point); IPOPT's calls of the NLP's functions (objective,
  constraints, objective gradient, constraint Jacobian, Lagrangian Hessian,
  from its statistics); Nelder-Mead's objective evaluations (each computes
  the critical speeds of both configurations in one call of bikecore's
  compiled critical-speed path, :func:`bikecore.speeds.evaluate`, what
  :func:`bikecore.speeds.critical_speeds` runs for an (n, 26) array).
* Distinct design points the solver evaluated: for the square system, the
  points of its calls, recorded in one extra, untimed solve; for IPOPT, read
  from one extra, untimed solve with CasADi's ``monitor`` option; for
  Nelder-Mead, its evaluations. The whole call evaluates no other design
  (it evaluates the start and the solution again, see below).
* Every evaluation of the model in the whole call, counted in one extra,
  untimed call: the solver's calls, plus the direct evaluations of the
  critical speeds of all configurations (the exact solvers at the start, for the
  auxiliary variables' start values, and at the solution, to check it; for
  Nelder-Mead at the solution again), plus the CasADi calls of the study's
  expressions outside the solver (the scaling at the start for
  IPOPT; the call of the exact reduced gradient and Hessian at the solution,
  for every method).

Wall time is that of the whole call of the solver on the study's
:class:`~bikecore.design.Problem`, built once and passed to each call as
``solve_<name>(problem, x0)`` (for the exact solvers the evaluation and
checks of the start; the solve; and, the same for every method, the direct
evaluation and exact reduced Hessian of the solution); the solver time is
the ``solve_time`` of each result (Newton's iterations or IPOPT's solve,
without building them; Nelder-Mead's ``minimize``). The problem's functions
are loaded from disk or built, and IPOPT's NLP and solver built when first
needed, in the first calls of :func:`bikecore.design.solve` (which builds
a problem each time), timed separately; the cold times (fresh interpreters,
first ever and with the functions on disk) are
:mod:`benchmarks.design_cold`'s.

Run: ``make bench-design`` or ``python -m benchmarks.design``.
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
from dataclasses import dataclass
from importlib.metadata import version
from typing import Any

import casadi as ca
import numpy as np

from benchmarks.design_cold import print_cold_warm
from bikecore import design
from bikecore import speeds as bikecore_speeds
from bikecore.design import problem as design_problem
from bikecore.design.results import SQUARE_CALLS
from bikecore.design.study import design_vector

#: The target the comparison checks.
TARGET_OBJECTIVE = 1e-12
TARGET_RATIO = 20.0

#: Tight tolerances for Nelder-Mead.
TIGHT = {"xatol": 1e-10, "fatol": 1e-16}

_FUNCTIONS = ("nlp_f", "nlp_g", "nlp_grad_f", "nlp_jac_g", "nlp_hess_l")


def ipopt_design_points(study_name: str, method: str = "ipopt"
                        ) -> tuple[int, int, design.DesignResult]:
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
    # solve builds the study's problem, and its NLP and solver, anew: monitored.
    setattr(design_problem.ca, "nlpsol", monitored)  # noqa: B010  (.ca is casadi)
    try:
        with contextlib.redirect_stdout(log):
            result = design.solve(study, method)
    finally:
        setattr(design_problem.ca, "nlpsol", original)  # noqa: B010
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


def square_design_points(study_name: str) -> tuple[int, int, design.DesignResult]:
    """Distinct design points and calls of one square-system solve, recorded.

    Solves a freshly loaded study with the square system's function (an
    internal of :mod:`bikecore.design`) wrapped so that every call records
    its design point (all digits).

    Returns
    -------
    (points, calls, result); ``(0, 0, result)`` if the study has no square
    system.
    """
    study = design.load_study(study_name)
    prob = design.Problem(study)
    x0 = design_vector(study, None)
    if prob.square is None:
        return 0, 0, design.solve_auto(prob, x0)
    inner = prob.square
    seen: list[tuple[float, ...]] = []

    def recording(w_ref: Any) -> Any:
        seen.append(tuple(float(a) for a in np.asarray(w_ref).ravel()[:prob.n_x]))
        return inner(w_ref)

    prob.functions["square"] = recording
    result = design.solve_auto(prob, x0)
    return len(set(seen)), len(seen), result


@dataclass
class WholeCall:
    """Every evaluation of the model in one whole call (see the module docstring)."""

    solver: int  #: the solver's own calls (its reported counts)
    direct: int  #: direct evaluations of all configurations' critical speeds
    casadi: int  #: CasADi calls of the study's expressions outside the solver
    result: design.DesignResult

    @property
    def total(self) -> int:
        """Every evaluation."""
        return self.solver + self.direct + self.casadi


def whole_call_evaluations(prob: design.Problem,
                           func: Callable[[], design.DesignResult]) -> WholeCall:
    """Count every evaluation of the model in one call of ``func`` (untimed).

    Wraps (for this call only) the compiled critical speeds
    (:func:`bikecore.speeds.evaluate`, counting the bicycles of each call)
    and the CasADi functions of the problem ``func`` solves that are called
    outside a solver, internals of :mod:`bikecore.design`.
    """
    n_cfg = len(prob.study.configurations)
    counts = {"bicycles": 0, "casadi": 0, "square": 0}
    evaluate = bikecore_speeds.evaluate

    def counted_evaluate(vec: Any, *args: Any, **kwargs: Any) -> Any:
        counts["bicycles"] += len(vec)
        return evaluate(vec, *args, **kwargs)

    def counter(fn: Any, key: str) -> Callable[..., Any]:
        def wrapped(*args: Any, **kwargs: Any) -> Any:
            counts[key] += 1
            return fn(*args, **kwargs)
        return wrapped

    # The functions built from the expressions (made here if they were not)
    # and the stored ones, each replaced by a counting one for this call.
    built = {name: getattr(prob, name) for name in ("derivatives", "jac_G_y")}
    stored = dict(prob.functions)
    setattr(bikecore_speeds, "evaluate", counted_evaluate)  # noqa: B010
    for name, fn in built.items():
        setattr(prob, name, counter(fn, "casadi"))
    prob.functions["reduced"] = counter(stored["reduced"], "casadi")
    if stored["square"] is not None:
        prob.functions["square"] = counter(stored["square"], "square")
    try:
        result = func()
    finally:
        setattr(bikecore_speeds, "evaluate", evaluate)  # noqa: B010
        for name, fn in built.items():
            setattr(prob, name, fn)
        prob.functions.update(stored)
    reported = _calls(result)
    # The square system's calls are the solver's, reported in its counts.
    assert counts["square"] == result.evaluations.get(SQUARE_CALLS, 0)
    direct, rest = divmod(counts["bicycles"], n_cfg)
    assert rest == 0
    if result.solver == design.METHOD_NELDER_MEAD:
        direct -= reported  # its evaluations are direct evaluations, counted once
    return WholeCall(reported, direct, counts["casadi"], result)


def nelder_mead_first_reaching(study: design.Study, threshold: float,
                               upper: int) -> design.DesignResult | None:
    """Nelder-Mead stopped as soon as its best design has ``J <= threshold``.

    Bisection on ``maxfev`` between ``len(variables) + 1`` and ``upper``;
    ``None`` if even ``upper`` evaluations do not reach it.
    """
    lo, hi = len(study.variables) + 1, upper
    best = design.solve(study, "nelder-mead", maxfev=hi, xatol=0.0, fatol=0.0)
    if not best.objective <= threshold:
        return None
    while lo < hi:
        mid = (lo + hi) // 2
        r = design.solve(study, "nelder-mead", maxfev=mid, xatol=0.0, fatol=0.0)
        if r.objective <= threshold:
            hi, best = mid, r
        else:
            lo = mid + 1
    return best


def _nlp_function_time(prob: design.Problem) -> float | None:
    """Wall time IPOPT's last solve of ``prob`` spent in the NLP's functions.

    Read from the statistics of the CasADi solver the problem keeps; None if
    they are not there.
    """
    try:
        solvers = list(prob.solvers.values())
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


def _met(ok: bool) -> str:
    return "met" if ok else "NOT met"


@dataclass
class Row:
    """One method's line of the table."""

    label: str
    result: design.DesignResult
    calls: int
    points: int
    whole: int  #: every model evaluation of the whole call
    wall: float
    solve: float


@dataclass
class Bench:
    """Everything one benchmark run measured."""

    study: design.Study
    repeat: int
    prob: design.Problem  #: the problem every timed call solves
    first: tuple[float, design.DesignResult]  #: first solve call, fresh study
    first_ls: tuple[float, design.DesignResult]  #: first IPOPT call
    results: dict[str, design.DesignResult]
    walls: dict[str, list[float]]
    solves: dict[str, list[float]]
    rows: dict[str, Row] | None = None
    whole: dict[str, WholeCall] | None = None
    counted: dict[str, Any] | None = None


def _methods(prob: design.Problem) -> dict[str, Callable[[], design.DesignResult]]:
    study, x0 = prob.study, design_vector(prob.study, None)
    methods: dict[str, Callable[[], design.DesignResult]] = {
        "auto": lambda: design.solve_auto(prob, x0),
        "ls": lambda: design.solve_ipopt(prob, x0),
        "nm": lambda: design.solve_nelder_mead(prob, x0),
        "nm_tight": lambda: design.solve_nelder_mead(prob, x0, **TIGHT),
    }
    # Nelder-Mead's first evaluation count reaching the target (untimed search).
    upper = max(_calls(methods["nm"]()), _calls(methods["nm_tight"]()))
    first_reach = nelder_mead_first_reaching(study, TARGET_OBJECTIVE, upper)
    if first_reach is not None:
        fev = _calls(first_reach)
        methods["nm_reach"] = lambda: design.solve_nelder_mead(prob, x0, maxfev=fev,
                                                               xatol=0.0, fatol=0.0)
    return methods


def _measure(name: str, repeat: int) -> tuple[Bench, dict[str, Callable[[], Any]]]:
    """The timed runs, interleaved, so that every method sees the same load."""
    study = design.load_study(name)
    # First calls: solve builds the study's problem, its functions and solvers.
    first = _timed(lambda: design.solve(study))
    first_ls = _timed(lambda: design.solve(study, "ipopt"))
    prob = design.Problem(study)
    x0 = design_vector(study, None)
    design.solve_ipopt(prob, x0)  # builds IPOPT for the timed calls' problem
    design.solve_nelder_mead(prob, x0)  # warm-up
    methods = _methods(prob)
    bench = Bench(study, repeat, prob, first, first_ls, {}, {k: [] for k in methods},
                  {k: [] for k in methods})
    for _ in range(repeat):
        for key, func in methods.items():
            wall, r = _timed(func)
            bench.walls[key].append(wall)
            bench.solves[key].append(r.solve_time)
            bench.results[key] = r
    return bench, methods


def _count(bench: Bench, name: str, methods: dict[str, Callable[[], Any]]) -> None:
    """Untimed runs that count points and whole-call evaluations; the table's rows."""
    results, auto = bench.results, bench.results["auto"]
    if auto.solver == design.METHOD_SQUARE:
        auto_points, auto_calls, recorded = square_design_points(name)
        assert auto_calls == _calls(auto), (auto_calls, auto.evaluations)
    else:  # the square system is not used or failed: IPOPT gave the result
        auto_points, _, recorded = ipopt_design_points(name, method="auto")
        auto_points += auto.evaluations.get(SQUARE_CALLS, 0)
    ls_points, ls_monitored, monitored = ipopt_design_points(name)
    whole = {k: whole_call_evaluations(bench.prob, f) for k, f in methods.items()}
    med = {k: statistics.median(v) for k, v in bench.walls.items()}
    med_solve = {k: statistics.median(v) for k, v in bench.solves.items()}
    labels = {"auto": f"solve: {auto.solver}",
              "ls": "solve(method='ipopt'): IPOPT",
              "nm": "Nelder-Mead, TolX = TolFun = 1e-4",
              "nm_tight": "Nelder-Mead, xatol 1e-10, fatol 1e-16",
              "nm_reach": f"Nelder-Mead, stopped at first J <= {TARGET_OBJECTIVE:g}"}
    points = {"auto": auto_points, "ls": ls_points}
    bench.rows = {k: Row(labels[k], r, _calls(r), points.get(k, _calls(r)), whole[k].total,
                         med[k], med_solve[k]) for k, r in results.items()}
    bench.whole = whole
    bench.counted = {"recorded": recorded, "ls_monitored": ls_monitored,
                     "monitored": monitored}


def _print_table(bench: Bench) -> None:
    study = bench.study
    print(f"machine: {platform.platform()}, {os.cpu_count()} cores, Python "
          f"{platform.python_version()}, numpy {np.__version__}, scipy {version('scipy')}, "
          f"casadi {version('casadi')}")
    print(f"study {study.name}: {study.title}; every method from the start "
          + ", ".join(f"{v.key} = {v.start:g} {v.unit}" for v in study.variables)
          + f"; medians of {bench.repeat} runs")
    print()
    print(f"{'method':<46}{'status':>16}{'objective':>11}{'iter':>6}{'solver calls':>14}"
          f"{'points':>8}{'whole-call evals':>18}{'whole call':>12}{'solver':>11}")
    assert bench.rows is not None
    for row in bench.rows.values():
        r = row.result
        print(f"{row.label:<46}{r.status:>16}{r.objective:>11.2e}{r.iterations:>6}"
              f"{row.calls:>14}{row.points:>8}{row.whole:>18}{_ms(row.wall):>12}"
              f"{_ms(row.solve):>11}")
    print()


def _print_notes(bench: Bench) -> None:
    assert bench.rows is not None and bench.whole is not None and bench.counted is not None
    study, rows, auto, ls = bench.study, bench.rows, bench.results["auto"], bench.results["ls"]
    n_cfg = len(study.configurations)
    (first_wall, first), (first_ls_wall, first_ls) = bench.first, bench.first_ls
    print(f"First calls in this process: solve {_ms(first_wall)} (loads the study "
          f"shape's stored functions, or builds and stores them; {first.solver}, "
          f"{first.status}); "
          f"solve(method='ipopt') "
          f"{_ms(first_ls_wall)} (builds the NLP from the expressions and IPOPT's solver; "
          f"{first_ls.status}).")
    print("Warm, Newton against Nelder-Mead: Newton's calls evaluate the square system "
          "(CasADi: the residuals of every configuration and their exact Jacobian, one "
          "call per point); each Nelder-Mead evaluation computes every configuration's "
          "critical speeds in one call of bikecore's fastest path, the compiled C of "
          "bikecore.speeds.evaluate (what critical_speeds runs for an (n, 26) array; no "
          "CasADi, no derivatives), and both start from the study's start.")
    if auto.solver == design.METHOD_SQUARE:
        print(f"solve solved the square system: {_calls(auto)} calls, each evaluating "
              f"the residuals of all {n_cfg} configurations and their exact Jacobian, at "
              f"{rows['auto'].points} distinct design points (one recorded solve, status "
              f"{bench.counted['recorded'].status}); {auto.iterations} Newton iterations.")
    else:
        print(f"solve did not solve a square system ({auto.message}); its calls: "
              + ", ".join(f"{k} {v}" for k, v in auto.evaluations.items()) + ".")
    print("IPOPT's NLP calls (least squares): "
          + ", ".join(f"{k} {v}" for k, v in ls.evaluations.items())
          + f"; each evaluates the expressions of all {n_cfg} configurations. Distinct "
          f"design points: {rows['ls'].points} (one monitored solve, "
          f"{bench.counted['ls_monitored']} calls, status "
          f"{bench.counted['monitored'].status}).")
    inside = _nlp_function_time(bench.prob)
    if inside is not None:
        print(f"Of IPOPT's solver time in the last solve ({_ms(ls.solve_time)}), "
              f"{_ms(inside)} is spent in the NLP's functions, the rest in IPOPT itself.")
    print("Whole-call evaluations: " + "; ".join(
        f"{rows[k].label.split(':')[0] if k != 'ls' else 'least squares'}: "
        f"{w.solver} solver + {w.direct} direct (critical speeds of all {n_cfg} "
        f"configurations) + {w.casadi} CasADi outside the solver"
        for k, w in bench.whole.items() if k in ("auto", "ls", "nm")) + ".")
    print(f"A Nelder-Mead evaluation computes the critical speeds of all {n_cfg} "
          f"configurations; its points are its evaluations.")
    print()


def _nm_rows(rows: dict[str, Row]) -> list[str]:
    return [k for k in ("nm", "nm_tight", "nm_reach") if k in rows]


def _print_ratios(bench: Bench) -> None:
    assert bench.rows is not None
    rows = bench.rows
    for key, name in (("auto", f"solve ({bench.results['auto'].solver})"),
                      ("ls", "least squares (IPOPT)")):
        base = rows[key]
        print(f"{'Ratios Nelder-Mead / ' + name:<62}{'solver calls':>13}{'points':>8}"
              f"{'whole-call evals':>18}{'whole call':>12}{'solver':>8}")
        for k in _nm_rows(rows):
            row = rows[k]
            print(f"  {row.label:<60}{row.calls / base.calls:>12.1f}x"
                  f"{row.points / base.points:>7.1f}x{row.whole / base.whole:>17.1f}x"
                  f"{row.wall / base.wall:>11.1f}x{row.solve / base.solve:>7.1f}x")
        print()


def _ratios(row: Row, base: Row) -> dict[str, float]:
    return {"solver calls": row.calls / base.calls,
            "distinct points": row.points / base.points,
            "whole-call evaluations": row.whole / base.whole,
            "whole-call time": row.wall / base.wall,
            "solver time": row.solve / base.solve}


def _print_against(row: Row, base: Row, ratios: dict[str, float]) -> None:
    print(f"  against {row.label} (J = {row.result.objective:.1e}):")
    print(f"    evaluations: {row.calls} / {base.calls} solver calls = "
          f"{ratios['solver calls']:.1f}x ({_met(ratios['solver calls'] >= TARGET_RATIO)});"
          f" {row.points} / {base.points} distinct points = "
          f"{ratios['distinct points']:.1f}x "
          f"({_met(ratios['distinct points'] >= TARGET_RATIO)}); {row.whole} / "
          f"{base.whole} whole-call evaluations = "
          f"{ratios['whole-call evaluations']:.1f}x "
          f"({_met(ratios['whole-call evaluations'] >= TARGET_RATIO)})")
    print(f"    wall time: whole call {_ms(row.wall)} / {_ms(base.wall)} = "
          f"{ratios['whole-call time']:.1f}x "
          f"({_met(ratios['whole-call time'] >= TARGET_RATIO)}); solver only "
          f"{_ms(row.solve)} / {_ms(base.solve)} = {ratios['solver time']:.1f}x "
          f"({_met(ratios['solver time'] >= TARGET_RATIO)})")


def _print_target(bench: Bench) -> None:
    assert bench.rows is not None
    rows, auto = bench.rows, bench.results["auto"]
    base = rows["auto"]
    print(f"Target: the exact-gradient solve (solve, as it runs by default) reaches "
          f"J <= {TARGET_OBJECTIVE:g} with >= {TARGET_RATIO:g}x fewer model evaluations "
          f"and >= {TARGET_RATIO:g}x less wall time than Nelder-Mead from the same start.")
    print("  Fairness: Nelder-Mead evaluates its objective with bikecore's compiled critical "
          "speeds (bikecore.speeds.evaluate, all configurations in one call), its fastest "
          "path; both start from the study's start, warm (the study's functions and "
          "solvers made before the timed runs).")
    reached = auto.objective <= TARGET_OBJECTIVE
    print(f"  objective: J = {auto.objective:.2e} ({auto.solver}, {auto.status}): "
          f"{_met(reached)}.")
    verdict: dict[str, list[bool]] = {"solver calls": [], "distinct points": [],
                                      "whole-call evaluations": [], "whole-call time": [],
                                      "solver time": []}
    for k in _nm_rows(rows):
        row = rows[k]
        if not row.result.objective <= TARGET_OBJECTIVE:
            print(f"  against {row.label}: it reaches only J = {row.result.objective:.2e}; "
                  f"not a reference for the target.")
            continue
        ratios = _ratios(row, base)
        for name, value in ratios.items():
            verdict[name].append(value >= TARGET_RATIO)
        _print_against(row, base, ratios)
    print("  Summary, against every Nelder-Mead run that reaches the objective:")
    print(f"    objective <= {TARGET_OBJECTIVE:g}: {_met(reached)}")
    for name, oks in verdict.items():
        what = "evaluations" if name in ("solver calls", "distinct points",
                                         "whole-call evaluations") else "wall time"
        if not oks:
            state = "no reference"
        elif all(oks):
            state = f"met (against all {len(oks)})"
        else:
            state = f"NOT met (met against {sum(oks)} of {len(oks)})"
        print(f"    >= {TARGET_RATIO:g}x {what}, by {name}: {state}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7,
                        help="repetitions; medians are reported (default 7, at least 5)")
    parser.add_argument("--study", default="midracer",
                        help="study name or TOML file (default midracer)")
    parser.add_argument("--processes", type=int, default=5,
                        help="fresh interpreters for the cold times (default 5)")
    args = parser.parse_args(argv)

    import scipy.optimize  # noqa: F401  (imported before any timing)

    bench, methods = _measure(args.study, max(5, args.repeat))
    _count(bench, args.study, methods)
    _print_table(bench)
    _print_notes(bench)
    _print_ratios(bench)
    _print_target(bench)
    print()
    print_cold_warm(args.study, max(1, args.processes))
    return 0


if __name__ == "__main__":
    sys.exit(main())
