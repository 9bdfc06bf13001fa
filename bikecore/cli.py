"""The ``bikecore`` command line.

Subcommands work on one or several bicycles, each a shipped name (see
``bikecore list``) or a parameter file. With ``--json`` each prints one JSON
object per bicycle per line; without it, a readable table. Bad input ends
the program with exit status 2 and one line naming the problem.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Callable, Sequence
from typing import Any, NoReturn

import numpy as np

from bikecore.errors import BikecoreError, SpeedError

SUBCOMMANDS = ("list", "matrices", "eig", "speeds", "sensitivity", "plot",
               "convert", "demo", "design", "sweep", "sweep-plot")


class _Parser(argparse.ArgumentParser):
    """Argument parser whose errors are one line and exit status 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message}\n")


def parse_speeds(text: str) -> np.ndarray:
    """Parse ``"0,1,2.5"`` or ``"START:STOP:COUNT"`` into speeds (m/s).

    Examples
    --------
    >>> parse_speeds("0:10:3").tolist()
    [0.0, 5.0, 10.0]
    >>> parse_speeds("1, 2.5").tolist()
    [1.0, 2.5]
    """
    allowed = "give speeds as v1,v2,... or START:STOP:COUNT in m/s"
    text = text.strip()
    if not text:
        raise SpeedError(f"--speeds '{text}' is empty: {allowed}")
    if ":" in text:
        parts = text.split(":")
        if len(parts) != 3:
            raise SpeedError(f"--speeds '{text}' is not START:STOP:COUNT: {allowed}")
        try:
            start, stop = float(parts[0]), float(parts[1])
        except ValueError as err:
            raise SpeedError(f"--speeds '{text}' has a non-number: {allowed}") from err
        try:
            count = int(parts[2])
        except ValueError as err:
            raise SpeedError(
                f"--speeds '{text}': COUNT '{parts[2]}' must be a whole number "
                f">= 1") from err
        if count < 1:
            raise SpeedError(f"--speeds '{text}': COUNT {count} must be >= 1")
        if not (math.isfinite(start) and math.isfinite(stop)):
            raise SpeedError(f"--speeds '{text}': START and STOP must be finite")
        return np.linspace(start, stop, count)
    values = []
    for part in text.split(","):
        try:
            values.append(float(part))
        except ValueError as err:
            raise SpeedError(
                f"--speeds '{text}': '{part.strip()}' is not a number: {allowed}") from err
    arr = np.array(values)
    if not np.isfinite(arr).all():
        raise SpeedError(f"--speeds '{text}' has a value that is not finite: {allowed}")
    return arr


def _load(bike: str):
    from bikecore.parameters import load

    return load(bike)


def _num(x: Any) -> Any:
    """JSON-ready number: NaN and infinity become null."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def _num_dict(values: dict[str, float] | None) -> dict[str, Any] | None:
    """JSON-ready mapping of numbers, or None."""
    return None if values is None else {k: _num(v) for k, v in values.items()}


def _emit(args: argparse.Namespace, obj: dict[str, Any], table: Callable[[], str]) -> None:
    if args.json:
        print(json.dumps(obj, allow_nan=False))
    else:
        print(table())


def _cmd_list(args: argparse.Namespace) -> int:
    from bikecore.parameters import SHIPPED

    for name in SHIPPED:
        print(name)
    return 0


def _cmd_matrices(args: argparse.Namespace) -> int:
    from bikecore.model import canonical_matrices

    for bike in args.bikes:
        pset = _load(bike)
        mats = canonical_matrices(pset.vector())
        obj = {"bike": bike}
        obj.update({n: [[_num(x) for x in row] for row in m]
                    for n, m in zip(("M", "C1", "K0", "K2"), mats)})

        def table(mats=mats, bike=bike) -> str:
            lines = [f"{bike}: M q'' + v C1 q' + (g K0 + v^2 K2) q = f, q = [lean, steer]"]
            for n, m in zip(("M", "C1", "K0", "K2"), mats):
                for i, row in enumerate(m):
                    label = f"  {n:>2} " if i == 0 else "     "
                    lines.append(label + "  ".join(f"{x:22.14f}" for x in row))
            return "\n".join(lines)

        _emit(args, obj, table)
    return 0


def _cmd_eig(args: argparse.Namespace) -> int:
    from bikecore.eig import modes

    speeds = parse_speeds(args.speeds)
    for bike in args.bikes:
        pset = _load(bike)
        m = modes(pset.vector(), speeds)
        obj = {"bike": bike, "speeds": [float(v) for v in m.speeds],
               "eigenvalues": [[[float(z.real), float(z.imag)] for z in row]
                               for row in m.eigenvalues],
               "modes": [[str(x) for x in row] for row in m.labels]}

        def table(m=m, bike=bike) -> str:
            lines = [f"{bike}: eigenvalues [1/s]",
                     f"  {'v [m/s]':>8}  " + "  ".join(f"{'mode':>28}" for _ in range(4))]
            for k, v in enumerate(m.speeds):
                cells = [f"{lab:>8} {z.real:10.5f}{z.imag:+10.5f}j"
                         for lab, z in zip(m.labels[k], m.eigenvalues[k])]
                lines.append(f"  {v:8.3f}  " + "  ".join(f"{c:>28}" for c in cells))
            return "\n".join(lines)

        _emit(args, obj, table)
    return 0


def _speeds_obj(bike: str, s) -> dict[str, Any]:
    return {"bike": bike, "weave": _num(s.weave), "capsize": _num(s.capsize),
            "bifurcation": _num(s.bifurcation),
            "weave_frequency": _num(s.weave_frequency),
            "stable_range": None if s.stable_range is None else
            [_num(s.stable_range[0]), _num(s.stable_range[1])]}


def _fmt(x: float | None, unit: str = "m/s") -> str:
    return "none" if x is None else f"{x:.10f} {unit}"


def _cmd_speeds(args: argparse.Namespace) -> int:
    from bikecore.speeds import critical_speeds

    for bike in args.bikes:
        pset = _load(bike)
        s = critical_speeds(pset.vector())
        sd: dict[str, float | None] = {}
        if pset.uncertainties:
            from bikecore.sensitivity import speed_sensitivities

            sd = speed_sensitivities(pset.vector()).standard_deviations(
                pset.uncertainties)
        obj = _speeds_obj(bike, s)
        if sd:
            obj["standard_deviations"] = {k: _num(v) for k, v in sd.items()}

        def table(s=s, bike=bike, sd=sd) -> str:
            def row(label: str, key: str, value: float | None, unit: str = "m/s") -> str:
                text = f"  {label:<28}{_fmt(value, unit)}"
                if sd.get(key) is not None and value is not None:
                    text += f"  +/- {sd[key]:.2g}"
                return text

            rng = s.stable_range
            stable = "none" if rng is None else f"{rng[0]:.10f} to {rng[1]:.10f} m/s"
            return "\n".join([
                f"{bike}: critical speeds",
                row("weave speed", "weave", s.weave),
                row("weave frequency", "weave_frequency", s.weave_frequency, "rad/s"),
                row("capsize speed", "capsize", s.capsize),
                row("weave pair born at", "bifurcation", s.bifurcation),
                f"  {'self-stable range':<28}{stable}",
            ])

        _emit(args, obj, table)
    return 0


def _cmd_sensitivity(args: argparse.Namespace) -> int:
    from bikecore.sensitivity import speed_sensitivities

    for bike in args.bikes:
        pset = _load(bike)
        sens = speed_sensitivities(pset.vector())
        obj = {"bike": bike,
               "weave": _num_dict(sens.weave), "capsize": _num_dict(sens.capsize)}

        def table(sens=sens, bike=bike) -> str:
            from bikecore.model import PARAMETERS

            lines = [f"{bike}: d(speed)/d(parameter)",
                     f"  {'parameter':<10}{'weave':>18}{'capsize':>18}"]
            for n in PARAMETERS:
                w = "none" if sens.weave is None else f"{sens.weave[n]:.6g}"
                c = "none" if sens.capsize is None else f"{sens.capsize[n]:.6g}"
                lines.append(f"  {n:<10}{w:>18}{c:>18}")
            return "\n".join(lines)

        _emit(args, obj, table)
    return 0


def _cmd_plot(args: argparse.Namespace) -> int:
    from bikecore import plots

    sets = [(bike, _load(bike)) for bike in args.bikes]
    if args.kind == "eig":
        fig = plots.eigenvalue_figure([(b, s.values) for b, s in sets])
    else:
        if len(sets) != 1:
            raise BikecoreError("plot --kind side draws one bicycle: give one BIKE")
        fig = plots.side_view_figure(sets[0][1].values, name=sets[0][0])
    plots.save(fig, args.out, force=args.force)
    print(f"wrote {args.out}")
    return 0


def _cmd_convert(args: argparse.Namespace) -> int:
    from bikecore.parameters import write_toml

    pset = _load(args.bike)
    write_toml(pset, args.out, force=args.force)
    print(f"wrote {args.out}")
    return 0


def _cmd_demo(args: argparse.Namespace) -> int:
    from bikecore.demo import run

    return run(args)


def design_json(study: Any, result: Any, figures: Sequence[str] | None = None
                ) -> dict[str, Any]:
    """The JSON object of ``bikecore design --json`` for a solved study.

    Keys: ``study``, ``status`` (``"success"`` or a short word naming the
    failure, see :class:`bikecore.design.DesignResult`), ``message``,
    ``objective``, ``variables`` (``"<configuration>.<name>"`` -> value,
    free then coupled), ``weave_speeds`` and ``capsize_speeds``
    (configuration -> m/s), ``iterations``, ``evaluations`` (IPOPT's call
    counts by function), ``solve_seconds`` (the solver's wall time) and, with
    ``--plot``, ``figures``. Numbers that do not exist are null.
    """
    obj: dict[str, Any] = {
        "study": study.name, "status": result.status, "message": result.message,
        "method": result.method,
        "objective": _num(result.objective),
        "variables": {k: _num(v) for k, v in result.variables.items()},
        "weave_speeds": {c: _num(v) for c, v in result.weave_speeds.items()},
        "capsize_speeds": {c: _num(v) for c, v in result.capsize_speeds.items()},
        "iterations": int(result.iterations),
        "evaluations": {k: int(v) for k, v in result.evaluations.items()},
        "solve_seconds": _num(result.solve_time),
    }
    if figures is not None:
        obj["figures"] = list(figures)
    return obj


def _cmd_design(args: argparse.Namespace) -> int:
    from bikecore import demo, design

    study = design.load_study(args.study)
    if args.plot is not None:
        demo.check_writable(demo.design_figure_paths(study, args.plot), args.force,
                            hint="pass --force")
    try:
        if args.json:
            result = design.run_study(study)
            written = None
            if args.plot is not None:
                written = [p for p, _ in demo.write_design_figures(
                    study, result, args.plot, force=args.force)]
            print(json.dumps(design_json(study, result, written), allow_nan=False))
        else:
            result, report, pairs = demo.design_study_report(
                study, args.plot, force=args.force,
                compare=False if args.no_compare else None)
            print(report)
            for path, what in pairs:
                print(f"wrote {path}: {what}")
    except (ArithmeticError, RuntimeError, np.linalg.LinAlgError) as err:
        message = " ".join(str(err).split())
        raise BikecoreError(f"study {study.name} could not be solved: "
                            f"{type(err).__name__}: {message}") from err
    if not result.success:
        message = " ".join(result.message.split())
        print(f"bikecore design: {study.name}: {result.status}: {message}", file=sys.stderr)
        return 1
    return 0


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser of the ``bikecore`` command."""
    parser = _Parser(prog="bikecore", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", metavar="COMMAND",
                                parser_class=_Parser)
    sub.required = True

    def add(name: str, helptext: str, func, bikes: bool = True, json_: bool = True):
        p = sub.add_parser(name, help=helptext, description=helptext)
        if bikes:
            p.add_argument("bikes", nargs="+", metavar="BIKE",
                           help="shipped name or parameter file")
        if json_:
            p.add_argument("--json", action="store_true",
                           help="one JSON object per bicycle per line")
        p.set_defaults(func=func)
        return p

    add("list", "list the shipped bicycles", _cmd_list, bikes=False, json_=False)
    add("matrices", "canonical matrices M, C1, K0, K2", _cmd_matrices)
    p = add("eig", "eigenvalues labelled by mode", _cmd_eig)
    p.add_argument("--speeds", default="0:10:11",
                   help="v1,v2,... or START:STOP:COUNT in m/s (default 0:10:11)")
    add("speeds", "weave and capsize speeds, self-stable range", _cmd_speeds)
    add("sensitivity", "exact derivatives of the critical speeds", _cmd_sensitivity)
    p = add("plot", "eigenvalues against speed, or a side view", _cmd_plot, json_=False)
    p.add_argument("--out", required=True, help="PNG, PDF or SVG file to write")
    p.add_argument("--kind", choices=("eig", "side"), default="eig")
    p.add_argument("--force", action="store_true", help="overwrite an existing file")
    p = sub.add_parser("convert", help="write a bicycle as a native TOML file",
                       description="write a bicycle as a native TOML file")
    p.add_argument("bike", metavar="BIKE")
    p.add_argument("--out", required=True, help="TOML file to write")
    p.add_argument("--force", action="store_true", help="overwrite an existing file")
    p.set_defaults(func=_cmd_convert)
    p = add("demo", "the benchmark bicycle's matrices, eigenvalues and speeds",
            _cmd_demo, bikes=False, json_=False)
    p.add_argument("--out", default="out", help="folder for the figures (default out)")
    p = sub.add_parser(
        "design", help="solve a design study (IPOPT, exact derivatives)",
        description="Solve a design study with IPOPT and exact derivatives: the "
        "objective, the design, each configuration's weave and capsize speeds. "
        "Exit status 0 if it succeeds, 1 if the solver fails or a target is not "
        "met, 2 for bad input.")
    p.add_argument("study", metavar="STUDY",
                   help="shipped study name (e.g. midracer) or a TOML study file")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--plot", metavar="DIR",
                   help="write the figures into DIR: eigenvalues against speed at the "
                   "optimum and at each named design, and the design map")
    p.add_argument("--force", action="store_true", help="overwrite existing figures")
    p.add_argument("--no-compare", action="store_true",
                   help="do not run Nelder-Mead beside IPOPT in the report")
    p.set_defaults(func=_cmd_design)
    from bikecore.sweep import add_parsers

    add_parsers(sub, _Parser)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except BikecoreError as err:
        print(f"bikecore {args.command}: error: {err}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        return 0
    except OSError as err:
        where = f"{err.filename}: " if err.filename else ""
        print(f"bikecore {args.command}: error: {where}{err.strerror or err}",
              file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
