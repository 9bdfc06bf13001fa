"""The ``design`` command: solve a design study and report it.

A study (``docs/design.md``) is a shipped name or a TOML file. It
is solved with exact derivatives: by Newton's method on the square system
when it has as many targets as free variables, otherwise (or if Newton
fails) by IPOPT on least squares. ``--json`` prints one object
(:func:`design_json`); otherwise a report beside the study's named designs,
with ``--plot DIR`` its figures. Exit status 0 if it succeeds, 1 if the
solver fails or a target is not met, 2 for bad input.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from typing import Any

import numpy as np

from bikecore.cli.options import add_force, num
from bikecore.cli.run import Run
from bikecore.errors import BikecoreError

_SOLVED_BY = ("Newton's method on the square system when the study has as many "
              "targets as free variables, otherwise (or if Newton fails) by IPOPT "
              "on least squares")


def design_json(study: Any, result: Any, figures: Sequence[str] | None = None
                ) -> dict[str, Any]:
    """The JSON object of ``bikecore design --json`` for a solved study.

    Keys: ``study``, ``status`` (``"success"`` or a short word naming the
    failure, see :class:`bikecore.design.DesignResult`), ``message``,
    ``method`` (the solver that gave the result), ``objective``,
    ``variables`` (``"<configuration>.<name>"`` -> value, free then
    coupled), ``weave_speeds`` and ``capsize_speeds`` (configuration ->
    m/s), ``iterations``, ``evaluations`` (the solver's call counts by
    function), ``solve_seconds`` (the solver's wall time) and, with
    ``--plot``, ``figures``. Numbers that do not exist are null.
    """
    obj: dict[str, Any] = {
        "study": study.name, "status": result.status, "message": result.message,
        "method": result.solver,
        "objective": num(result.objective),
        "variables": {k: num(v) for k, v in result.variables.items()},
        "weave_speeds": {c: num(v) for c, v in result.weave_speeds.items()},
        "capsize_speeds": {c: num(v) for c, v in result.capsize_speeds.items()},
        "iterations": int(result.iterations),
        "evaluations": {k: int(v) for k, v in result.evaluations.items()},
        "solve_seconds": num(result.solve_time),
    }
    if figures is not None:
        obj["figures"] = list(figures)
    return obj


def _solve_and_print(args: argparse.Namespace, study: Any) -> Any:
    """Solve ``study``, print the JSON object or the report; return the result."""
    if args.json:
        from bikecore.design import solve  # CasADi: deferred to the command that solves

        result = solve(study)
        written = None
        if args.plot is not None:
            from bikecore.reports.figures import write_design_figures  # matplotlib: deferred

            written = [p for p, _ in write_design_figures(
                study, result, args.plot, force=args.force)]
        print(json.dumps(design_json(study, result, written), allow_nan=False))
        return result
    from bikecore.reports.design import design_study_report  # CasADi, SciPy: deferred

    result, report, pairs = design_study_report(
        study, args.plot, force=args.force,
        compare=False if args.no_compare else None)
    print(report)
    for path, what in pairs:
        print(f"wrote {path}: {what}")
    return result


def _cmd_design(args: argparse.Namespace, run: Run) -> int:
    from bikecore.design import load_study  # CasADi and the design's machinery

    study = load_study(args.study)  # before the figures' imports: a bad study is told at once
    if args.plot is not None:
        from bikecore.reports.figures import check_writable, design_figure_paths  # matplotlib

        check_writable(design_figure_paths(study, args.plot), args.force, hint="pass --force")
    try:
        result = _solve_and_print(args, study)
    except (ArithmeticError, RuntimeError, np.linalg.LinAlgError) as err:
        message = " ".join(str(err).split())
        raise BikecoreError(f"study {study.name} could not be solved: "
                            f"{type(err).__name__}: {message}") from err
    if not result.success:
        message = " ".join(result.message.split())
        print(f"bikecore design: {study.name}: {result.status}: {message}", file=sys.stderr)
        return 1
    return 0


def add_parsers(sub: Any) -> None:
    """Add the ``design`` subcommand to ``sub``."""
    p = sub.add_parser(
        "design", help="solve a design study (Newton or IPOPT, exact derivatives)",
        description=f"Solve a design study with exact derivatives, by {_SOLVED_BY}: "
        "the objective, the design, each configuration's weave and capsize speeds. "
        "Exit status 0 if it succeeds, 1 if the solver fails or a target is not "
        "met, 2 for bad input.")
    p.add_argument("study", metavar="STUDY",
                   help="shipped study name (e.g. midracer) or a TOML study file")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--plot", metavar="DIR",
                   help="write the figures into DIR: eigenvalues against speed at the "
                   "optimum and at each named design, and the design map")
    add_force(p, "overwrite existing figures")
    p.add_argument("--no-compare", action="store_true",
                   help="do not run Nelder-Mead beside the solver in the report")
    p.set_defaults(func=_cmd_design)

