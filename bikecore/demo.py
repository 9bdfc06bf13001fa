"""The main job: the benchmark bicycle worked through, beside its published values.

``make demo`` (``bikecore demo``) prints the canonical matrices, the
eigenvalues labelled by mode and the critical speeds of the benchmark bicycle
of Meijaard et al. (2007), doi:10.1098/rspa.2007.1857, each beside the value
the paper publishes and the difference; then the critical speeds of the
Raptobike recumbents; then the Midracer design study ("On the design of a
recumbent bicycle with a perspective on handling qualities", eq. 3): the
Lowracer's speeds, the paper's design and the optimum, IPOPT beside
Nelder-Mead (the paper's ``fminsearch``), and the conditioning at the optimum.
The figures (the paper's Figures 4 and 5, side views, Figure 5 redrawn at the
optimum and at the paper's design, and the design map) go into ``--out``.

The design-study helpers here (:func:`design_table`,
:func:`solver_comparison`, :func:`conditioning`,
:func:`design_figure_paths`, :func:`write_design_figures`) are also those of
``bikecore design``.
"""

from __future__ import annotations

import argparse
import math
import re
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from bikecore.data import load_reference
from bikecore.eig import modes
from bikecore.errors import OutputExistsError
from bikecore.model import PARAMETERS, canonical_matrices
from bikecore.speeds import critical_speeds


def benchmark_report() -> str:
    """Return the benchmark bicycle's report as text."""
    ref = load_reference()
    p = ref["parameters"]
    lines = ["Benchmark bicycle (Meijaard et al. 2007, Table 1)", ""]
    lines.append("Canonical matrices, M q'' + v C1 q' + (g K0 + v^2 K2) q = f:")
    worst = 0.0
    for name, mat in zip(("M", "C1", "K0", "K2"), canonical_matrices(p)):
        pub = np.array(ref["matrices"][name])
        dev = float(np.abs(mat - pub).max())
        worst = max(worst, dev)
        for i in range(2):
            label = f"  {name:>2} " if i == 0 else "     "
            lines.append(label + "  ".join(f"{x:20.14f}" for x in mat[i])
                         + (f"    max |computed - published| = {dev:.1e}" if i == 0 else ""))
    table = ref["eigenvalues"]
    speeds = np.array(table["speeds"])
    m = modes(p, speeds)
    lines += ["", "Eigenvalues [1/s] by mode (Table 2):",
              f"  {'v':>5}  {'capsize':>17}  {'weave':>34}  {'caster':>17}  {'max dev':>8}"]
    for k, v in enumerate(speeds):
        pub = np.array([complex(a, b) for a, b in table[f"v{int(v)}"]])
        got = m.eigenvalues[k]
        dev = max(float(np.min(np.abs(got - z))) for z in pub)
        worst = max(worst, dev)
        cap = got[m.labels[k] == "capsize"]
        cas = got[m.labels[k] == "caster"]
        wv = got[m.labels[k] == "weave"]
        weave = ("  ".join(f"{z.real:16.12f}" for z in np.sort(wv.real))
                 if np.all(wv.imag == 0) else
                 f"{wv[0].real:16.12f} +/- {abs(wv[0].imag):14.12f}j")
        lines.append(f"  {v:5.1f}  {cap[0].real:17.12f}  {weave:>34}  "
                     f"{cas[0].real:17.12f}  {dev:8.1e}")
    s = critical_speeds(p)
    pub = ref["speeds"]
    lines += ["", "Critical speeds (Table 2):"]
    for label, got, key, unit in (
            ("weave pair born at", s.bifurcation, "bifurcation", "m/s"),
            ("  with eigenvalue", s.bifurcation_eigenvalue, "bifurcation_eigenvalue", "1/s"),
            ("weave speed", s.weave, "weave", "m/s"),
            ("weave frequency", s.weave_frequency, "weave_frequency", "rad/s"),
            ("capsize speed", s.capsize, "capsize", "m/s")):
        dev = abs(got - pub[key])
        worst = max(worst, dev)
        lines.append(f"  {label:<20}{got:18.14f} {unit:<6} published "
                     f"{pub[key]:.14f}  difference {dev:.1e}")
    assert s.stable_range is not None
    lo, hi = s.stable_range
    lines += [f"  {'self-stable range':<20}{lo:.6f} to {hi:.6f} m/s", "",
              f"Largest difference from the published values: {worst:.1e}"]
    return "\n".join(lines)


#: Speeds the paper reports (m/s): weave and capsize of each bicycle.
PAPER_SPEEDS = {"lowracer": (4.5, 9.6), "midracer-short": (4.5, 7.3),
                "midracer-long": (4.5, 7.5)}


def raptobike_report() -> str:
    """Return the critical speeds of the paper's three recumbents as text."""
    from bikecore.parameters import load

    lines = ["Raptobike recumbents (the paper's Tables 1-3, resolved as recorded "
             "in their data files):",
             f"  {'bicycle':<16}{'weave':>10}{'paper':>8}{'capsize':>10}{'paper':>8}"
             f"{'weave frequency':>17}"]
    for name, (w, c) in PAPER_SPEEDS.items():
        s = critical_speeds(load(name).vector())
        lines.append(f"  {name:<16}{s.weave:10.3f}{w:8.1f}{s.capsize:10.3f}{c:8.1f}"
                     f"{s.weave_frequency:13.3f} rad/s")
    return "\n".join(lines)


def write_figures(folder: str, force: bool = True) -> list[str]:
    """Write the paper's Figures 4 and 5 and side views into ``folder``."""
    from pathlib import Path

    from bikecore import plots
    from bikecore.parameters import load

    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    bikes = [(name, load(name).values) for name in PAPER_SPEEDS]
    written = []
    for fname, fig in (
            ("figure4-lowracer.png", plots.eigenvalue_figure(bikes[:1])),
            ("figure5-raptobikes.png", plots.eigenvalue_figure(bikes)),
            ("benchmark-eigenvalues.png", plots.eigenvalue_figure(
                [("benchmark", load("benchmark").values)])),
            *((f"side-{name}.png", plots.side_view_figure(p, name=name))
              for name, p in bikes)):
        written.append(str(plots.save(fig, out / fname, force=force)))
    return written


# --------------------------------------------------------------------------
# Design studies: the Raptobike Midracer matched to the Lowracer
# --------------------------------------------------------------------------

#: The study ``make demo`` works through (``bikecore/data/studies/midracer.toml``).
DEMO_STUDY = "midracer"

#: Grid size (per variable) of the design map's objective.
MAP_GRID = 81

#: Nelder-Mead runs beside IPOPT by default for studies with at most this many
#: free variables (and no constraints): up to 200 evaluations per variable.
MAX_COMPARE_VARIABLES = 3


def _unit(name: str) -> str:
    from bikecore.design import DESIGN_ALIASES, PARAMETER_UNITS

    return DESIGN_ALIASES[name][1] if name in DESIGN_ALIASES else PARAMETER_UNITS[name]


def _variable_value(name: str, params: Mapping[str, float]) -> float:
    """A design variable's value (head angle in degrees) from benchmark parameters."""
    if name == "head_angle":
        return 90.0 - math.degrees(params["lam"])
    if name == "trail":
        return float(params["c"])
    return float(params[name])


def _moved(study: Any, cfg: str | None = None) -> list[str]:
    """Names of the variables (free or coupled) the study moves, in order."""
    names = [v.name for v in study.variables if cfg in (None, v.configuration)]
    names += [c.name for c in study.couplings if cfg in (None, c.configuration)]
    return list(dict.fromkeys(names))


def _fmt_variable(name: str, value: float) -> str:
    """``75.83°``, ``59.3 mm`` or ``xH 0.91 m``."""
    if name == "head_angle":
        return f"{value:.2f}°"
    if name == "trail":
        return f"{1000 * value:.1f} mm"
    return f"{name} {value:.4g} {_unit(name)}"


def _column(name: str) -> tuple[str, str]:
    """Header and number format of a variable's column."""
    if name == "head_angle":
        return "head angle [deg]", ".3f"
    if name == "trail":
        return "trail [mm]", ".2f"
    return f"{name} [{_unit(name)}]", ".6g"


def _num(x: float | None, spec: str = ".4f") -> str:
    if x is None or not math.isfinite(x):
        return "none"
    return format(x, spec)


def _bike_label(study: Any, cfg: str) -> str:
    label = study.bicycles.get(cfg, cfg)
    return label if len(label) <= 24 and " " not in label else cfg


def named_designs(study: Any) -> dict[str, Any]:
    """The study's named designs (the paper's, for the Midracer) on its objective.

    Returns name -> :class:`bikecore.design.Evaluation` (no derivatives).
    """
    from bikecore.design import evaluate

    return {name: evaluate(study, values, derivatives=False)
            for name, values in study.designs.items()}


def design_table(study: Any, result: Any, designs: Mapping[str, Any] | None = None) -> str:
    """Speeds of the reference bicycle and of each configuration at each design.

    One row per bicycle: the reference (if the study has one), each
    configuration at each named design in ``designs`` (name ->
    :class:`~bikecore.design.Evaluation`, see :func:`named_designs`) and at
    the optimum ``result`` (a :class:`~bikecore.design.DesignResult`).
    Columns: the moved variables (head angle, trail, ...), weave and capsize
    speeds, and the objective on each design's first row.
    """
    names = _moved(study)
    cols = [_column(n) for n in names]
    rows: list[tuple[str, list[str], Any, Any, str]] = []

    def add(label: str, params: Mapping[str, float], weave: Any, capsize: Any,
            objective: str) -> None:
        values = [format(_variable_value(n, params) * (1000 if n == "trail" else 1), spec)
                  for n, (_, spec) in zip(names, cols)]
        rows.append((label, values, weave, capsize, objective))

    if study.reference is not None:
        s = critical_speeds(np.array([study.reference[n] for n in PARAMETERS]))
        add(f"{study.bicycles.get('reference', 'reference')} (reference)",
            study.reference, s.weave, s.capsize, "")
    steps = list((designs or {}).items()) + [(_result_name(result), result)]
    for label, ev in steps:
        for k, cfg in enumerate(study.configurations):
            add(f"{label}: {cfg}", ev.parameters[cfg], ev.weave_speeds.get(cfg),
                ev.capsize_speeds.get(cfg), _num(ev.objective, ".2e") if k == 0 else "")
    lw = max(len(r[0]) for r in rows) + 2
    widths = [max(len(h), 9) + 2 for h, _ in cols]
    lines = [f"  {'bicycle':<{lw}}"
             + "".join(f"{h:>{w}}" for (h, _), w in zip(cols, widths))
             + f"{'weave [m/s]':>13}{'capsize [m/s]':>15}{'objective J':>13}"]
    for label, values, weave, capsize, obj in rows:
        lines.append(f"  {label:<{lw}}" + "".join(f"{v:>{w}}" for v, w in zip(values, widths))
                     + f"{_num(weave):>13}{_num(capsize):>15}{obj:>13}")
    return "\n".join(lines)


def _counts(result: Any) -> str:
    ev = result.evaluations
    if result.method == "nelder-mead":
        return f"{ev.get('n_call_f', 0)} objective evaluations"
    short = {"n_call_nlp_f": "f", "n_call_nlp_g": "g", "n_call_nlp_grad_f": "grad f",
             "n_call_nlp_jac_g": "jac g", "n_call_nlp_hess_l": "hess L",
             "n_call_residuals_and_jacobian": "residuals and Jacobian"}
    parts = ", ".join(f"{short.get(k, k)} {v}" for k, v in ev.items())
    return f"{sum(ev.values())} calls ({parts})" if ev else "none"


def solver_comparison(result: Any, nm: Any | None = None, ipopt_call: float | None = None,
                      nm_call: float | None = None) -> str:
    """IPOPT's result beside Nelder-Mead's: status, objective, iterations, time, evaluations.

    ``ipopt_call`` and ``nm_call`` are wall times (s) of the whole calls of
    :func:`~bikecore.design.run_study` and :func:`~bikecore.design.nelder_mead`,
    if measured; the solver times are the results' own ``solve_time``.
    """
    rows = [(f"{_method(result)}, exact derivatives", result, ipopt_call)]
    if nm is not None:
        rows.append(("Nelder-Mead, fminsearch's tolerances", nm, nm_call))
    lines = [f"  {'solver':<38}{'status':>15}{'objective J':>13}{'iterations':>12}"
             f"{'solver time':>13}{'whole call':>12}  evaluations"]
    for label, r, call in rows:
        whole = "" if call is None else f"{call * 1e3:.1f} ms"
        lines.append(f"  {label:<38}{r.status:>15}{_num(r.objective, '.2e'):>13}"
                     f"{r.iterations:>12}{r.solve_time * 1e3:>10.1f} ms{whole:>12}  "
                     f"{_counts(r)}")
    notes = []
    if ipopt_call is not None:
        notes.append("The exact-derivative whole call includes building the study's "
                     "functions the first time.")
    if result.method == "square system (Newton)":
        notes.append("As many targets as free variables: Newton's method on the target "
                     "equations, IPOPT as the fallback.")
    if nm is not None:
        notes += ["An exact-derivative call evaluates every configuration at once; "
                  "a Nelder-Mead",
                  "evaluation solves every configuration's critical speeds. "
                  "`make bench-design` compares them repeatedly."]
    return "\n".join(lines + [f"  {n}" for n in notes])


def conditioning(result: Any) -> str:
    """The exact reduced Hessian at a result: eigenvalues and flattest direction."""
    if result.hessian_eigenvalues is None or result.flattest_direction is None:
        return "  reduced Hessian: not defined at this design"
    units = ", ".join(f"{k} in {_unit(k.rpartition('.')[2])}" for k in result.flattest_direction)
    vals = ", ".join(f"{x:.3e}" for x in result.hessian_eigenvalues)
    cond = result.condition_number
    cond_text = "infinite" if cond is None or not math.isfinite(cond) else f"{cond:.2e}"
    direction = ", ".join(f"{k} {v:+.6f} {_unit(k.rpartition('.')[2])}"
                          for k, v in result.flattest_direction.items())
    return "\n".join([
        f"  reduced Hessian eigenvalues {vals} (variables {units}); "
        f"condition number {cond_text}",
        f"  flattest direction (unit vector, the objective changes least along it): "
        f"{direction}"])


def _safe(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9._-]+", "-", name).strip("-") or "study"


def design_figure_paths(study: Any, folder: str | Path) -> dict[str, Path]:
    """Files :func:`write_design_figures` writes, by what they show.

    ``"optimum"`` and each named design: eigenvalues against speed of the
    reference and the configurations (the Midracer paper's Figure 5,
    redrawn); ``"map"`` (two free variables only): the design map of
    :func:`bikecore.design.design_figure`.

    Examples
    --------
    >>> from bikecore.design import load_study
    >>> for path in design_figure_paths(load_study("midracer"), "out").values():
    ...     print(path.name)
    midracer-eigenvalues-optimum.png
    midracer-eigenvalues-paper.png
    midracer-design-map.png
    """
    folder, stem = Path(folder), _safe(study.name)
    out = {"optimum": folder / f"{stem}-eigenvalues-optimum.png"}
    for name in study.designs:
        out[name] = folder / f"{stem}-eigenvalues-{_safe(name)}.png"
    if len(study.variables) == 2 and _has_weave_target(study):
        out["map"] = folder / f"{stem}-design-map.png"
    return out


def check_writable(paths: Mapping[str, Path] | list[Path], force: bool,
                   hint: str = "pass force=True") -> None:
    """Raise OutputExistsError if one of ``paths`` exists and ``force`` is false."""
    existing = [str(p) for p in (paths.values() if isinstance(paths, Mapping) else paths)
                if Path(p).exists()]
    if existing and not force:
        raise OutputExistsError(
            f"output file{'s' if len(existing) > 1 else ''} {', '.join(existing)} "
            f"exist{'' if len(existing) > 1 else 's'}: {hint} to replace "
            f"{'them' if len(existing) > 1 else 'it'}")


def design_eigenvalue_figure(study: Any, parameters: Mapping[str, Mapping[str, float]],
                             title: str) -> Any:
    """Eigenvalues against speed of the reference and each configuration at a design.

    The Midracer paper's Figure 5: the reference (the Lowracer) solid, then
    the configurations (short dashed, long dotted), each labelled with its
    moved variables' values at the design.
    """
    from bikecore import plots

    bikes = []
    if study.reference is not None:
        bikes.append((f"{study.bicycles.get('reference', 'reference')} (reference)",
                      study.reference))
    for cfg in study.configurations:
        p = parameters[cfg]
        moved = ", ".join(_fmt_variable(n, _variable_value(n, p)) for n in _moved(study, cfg))
        bikes.append((f"{_bike_label(study, cfg)}" + (f" ({moved})" if moved else ""), p))
    fig = plots.eigenvalue_figure(bikes)
    fig.axes[0].set_title(title, fontsize="medium")
    _weave_inset(fig.axes[0], bikes)
    return fig


def _weave_inset(ax: Any, bikes: list[tuple[str, Mapping[str, float]]]) -> None:
    """Zoom on the weave speeds: the weave pair's real part where it crosses zero.

    At the full plot's scale the weave speeds of the reference and the
    configurations (4.50, 4.55, 4.51 m/s for the paper's Midracer) are one
    point; the inset, in the empty lower left corner, tells them apart.
    """
    from matplotlib.ticker import MaxNLocator

    from bikecore import plots
    from bikecore.model import eigenvalues

    crit = [critical_speeds(np.array([p[n] for n in PARAMETERS])).weave for _, p in bikes]
    found = [v for v in crit if v is not None]
    if not found:
        return
    lo, hi = min(found), max(found)
    pad = max(0.08, 0.6 * (hi - lo))
    v = np.linspace(lo - pad, hi + pad, 121)
    inset = ax.inset_axes([0.2, 0.045, 0.38, 0.225])
    top = 0.0
    for k, ((_, p), vw) in enumerate(zip(bikes, crit)):
        eig = eigenvalues(p, v)
        pair = np.where(np.abs(eig.imag) > 1e-9, eig.real, -np.inf).max(axis=1)
        pair = np.where(np.isfinite(pair), pair, np.nan)
        style = plots.LINE_STYLES[k % len(plots.LINE_STYLES)]
        inset.plot(v, pair, color=plots.REAL_COLOR, linestyle=style, linewidth=1.1)
        top = max(top, float(np.nanmax(np.abs(pair))) if np.any(np.isfinite(pair)) else 0)
        if vw is not None:
            inset.plot([vw], [0.0], linestyle="none", marker="o", markersize=5,
                       markerfacecolor="white", markeredgecolor=plots.REAL_COLOR,
                       markeredgewidth=1.0, zorder=4)
    inset.axhline(0.0, color=plots.REAL_COLOR, linewidth=0.5)
    inset.set_xlim(v[0], v[-1])
    inset.set_ylim(-top, top)
    inset.tick_params(labelsize="x-small", length=2, pad=1)
    inset.xaxis.set_major_locator(MaxNLocator(4))
    inset.yaxis.set_major_locator(MaxNLocator(3, symmetric=True))
    inset.text(0.97, 0.94, "zoom on the weave speeds:\nreal part of the weave pair\n"
               "v in m/s, λ in 1/s", transform=inset.transAxes, ha="right", va="top",
               fontsize="x-small", linespacing=1.1)


def _method(result: Any) -> str:
    names = {"ipopt": "IPOPT", "least squares (IPOPT)": "IPOPT",
             "square system (Newton)": "Newton", "nelder-mead": "Nelder-Mead"}
    return names.get(result.method, result.method)


def _cap(text: str) -> str:
    return text[:1].upper() + text[1:]


def _result_name(result: Any) -> str:
    """``"optimum (IPOPT)"``, or ``"IPOPT result (target_not_met)"`` if it failed."""
    if result.success:
        return f"optimum ({_method(result)})"
    return f"{_method(result)} result ({result.status})"


def _design_name(name: str) -> str:
    return "the paper's design" if name == "paper" else f"design {name!r}"


def _design_text(study: Any, values: Mapping[str, float]) -> str:
    """``"short 75.83°, 59.3 mm"``: the free variables, by configuration."""
    groups: dict[str, list[str]] = {}
    for k, v in values.items():
        if k in study.keys:
            cfg, _, name = k.rpartition(".")
            groups.setdefault(cfg, []).append(_fmt_variable(name, v))
    return "; ".join(f"{cfg} {', '.join(items)}" for cfg, items in groups.items())


def write_design_figures(study: Any, result: Any, folder: str | Path, force: bool = False,
                         designs: Mapping[str, Any] | None = None, curves: Any = None,
                         objective: Any = None) -> list[tuple[str, str]]:
    """Write the figures of a solved study; return (path, what it shows) pairs.

    See :func:`design_figure_paths`. ``designs`` are the named designs'
    evaluations (default :func:`named_designs`); ``curves`` and ``objective``
    those of :func:`bikecore.design.weave_curves` and
    :func:`bikecore.design.objective_map` (computed if not given). Nothing is
    written if a file exists and ``force`` is false.
    """
    from bikecore import design, plots

    paths = design_figure_paths(study, folder)
    check_writable(paths, force)
    Path(folder).mkdir(parents=True, exist_ok=True)
    designs = named_designs(study) if designs is None else designs
    figures = [("optimum", design_eigenvalue_figure(
        study, result.parameters,
        f"{_cap(_result_name(result))}: {_design_text(study, result.variables)}; "
        f"J = {_num(result.objective, '.1e')} {_objective_unit(study)}"),
        f"eigenvalues against speed at the {_result_name(result)} (Figure 5 redrawn)")]
    for name, ev in designs.items():
        figures.append((name, design_eigenvalue_figure(
            study, ev.parameters,
            f"{_cap(_design_name(name))}: {_design_text(study, ev.variables)}; "
            f"J = {_num(ev.objective, '.1e')} {_objective_unit(study)}"),
            f"eigenvalues against speed at {_design_name(name)} (Figure 5 redrawn)"))
    written = []
    for key, fig, what in figures:
        written.append((str(plots.save(fig, paths[key], force=force)), what))
    if "map" in paths:
        if objective is None:
            objective = design.objective_map(study, n=MAP_GRID)
        fig = design.design_figure(study, curves=curves, objective=objective, result=result)
        _tidy_map(fig, study, result)
        written.append((str(plots.save(fig, paths["map"], force=force)),
                        "design map: objective, curves of matching designs, optimum"))
    return written


def _objective_unit(study: Any) -> str:
    """``" [(m/s)²]"`` if every objective term is a squared speed difference."""
    speeds = all(t.term == "weave_match" or (
        t.term == "target" and t.quantity is not None
        and t.quantity.kind in ("weave_speed", "capsize_speed", "stable_range_width"))
        for t in study.objective)
    return "(m/s)²" if speeds else ""


def _tidy_map(fig: Any, study: Any, result: Any) -> None:
    """Tidy the design map: decades on the colour bar, units, the result's name.

    The result is named as in the report (not an optimum if it failed).
    """
    from matplotlib.ticker import MaxNLocator

    legend = fig.axes[0].get_legend()
    for text in legend.get_texts() if legend is not None else ():
        if text.get_text().startswith(f"optimum ({result.method})"):
            text.set_text(text.get_text().replace(f"optimum ({result.method})",
                                                  _result_name(result), 1))

    for artist in fig.axes[0].collections:
        bar = getattr(artist, "colorbar", None)
        if bar is not None:
            bar.set_ticks(MaxNLocator(integer=True))
            unit = _objective_unit(study)
            bar.set_label("log10 objective J" + (f" [{unit}]" if unit else ""))
            break


def cheap_to_compare(study: Any) -> bool:
    """Whether Nelder-Mead is worth running beside IPOPT: bounds only, few variables."""
    return not study.constraints and len(study.variables) <= MAX_COMPARE_VARIABLES


def _has_weave_target(study: Any) -> bool:
    return any(t.term == "weave_match" or (
        t.term == "target" and t.quantity is not None and t.quantity.kind == "weave_speed")
        for t in study.objective)


def design_study_report(study: Any, folder: str | Path | None = None, force: bool = False,
                        compare: bool | None = None) -> tuple[Any, str, list[tuple[str, str]]]:
    """Solve a study with IPOPT (and Nelder-Mead), describe it, write its figures.

    Parameters
    ----------
    study : bikecore.design.Study
    folder : str or Path, optional
        Where to write the figures (:func:`write_design_figures`); none if None.
    force : bool, optional
        Replace existing figure files.
    compare : bool, optional
        Run :func:`bikecore.design.nelder_mead` from the same start; default
        :func:`cheap_to_compare`.

    Returns
    -------
    (DesignResult, str, list)
        IPOPT's result, the report, and the (path, what) pairs written.
    """
    from bikecore import design

    if folder is not None:
        check_writable(design_figure_paths(study, folder), force)
    t0 = time.perf_counter()
    result = design.run_study(study)
    ipopt_call = time.perf_counter() - t0
    compare = cheap_to_compare(study) if compare is None else compare
    nm = nm_call = None
    if compare and not study.constraints and result.status != "undefined_at_start":
        import scipy.optimize  # noqa: F401  (imported outside the timing)

        t0 = time.perf_counter()
        nm = design.nelder_mead(study)
        nm_call = time.perf_counter() - t0
    designs = named_designs(study)
    bikes = ", ".join(f"{c} = {study.bicycles.get(c, c)}" for c in study.configurations)
    ref = (f"reference {study.bicycles.get('reference', 'given')}; "
           if study.reference is not None else "")
    lines = [study.title, f"  study {study.name}: {ref}configurations {bikes}",
             f"  {_method(result)}: {result.status} ({result.message})", "",
             design_table(study, result, designs), "",
             "Solved from the start " + ", ".join(
                 f"{v.key} = {v.start:g} {v.unit}" for v in study.variables) + ":",
             solver_comparison(result, nm, ipopt_call, nm_call)]
    if compare and nm is None:
        lines.append("  (no Nelder-Mead comparison: "
                     + ("the study has constraints)" if study.constraints
                        else "the objective is undefined at the start)"))
    lines += ["", f"Conditioning at the {_result_name(result)}:", conditioning(result)]
    curves = None
    if len(study.variables) == 2 and _has_weave_target(study) \
            and result.status != "undefined_at_start":
        curves = design.weave_curves(study)
        if curves.crossings:
            lines += ["", "Designs meeting every weave target exactly (where the "
                      "curves of matching designs cross):"]
            lines += [f"  {_design_text(study, c.variables)}, J = {c.objective:.1e}"
                      for c in curves.crossings]
    written: list[tuple[str, str]] = []
    if folder is not None:
        written = write_design_figures(study, result, folder, force=force,
                                       designs=designs, curves=curves)
    return result, "\n".join(lines), written


def run(args: argparse.Namespace) -> int:
    """Print the reports and write the figures; return the exit status."""
    from bikecore.design import load_study

    print(benchmark_report())
    print()
    print(raptobike_report())
    print()
    written = [(path, "") for path in write_figures(args.out)]
    print(f"Design study (bikecore design {DEMO_STUDY}):")
    _, report, more = design_study_report(load_study(DEMO_STUDY), args.out, force=True,
                                          compare=True)
    print(report)
    print()
    for path, what in written + more:
        print(f"wrote {path}" + (f": {what}" if what else ""))
    return 0
