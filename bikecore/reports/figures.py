"""The figure files of a solved design study: which, where, and writing them.

:func:`write_design_figures` writes, for a solved study, Figure 5 of the
Midracer paper redrawn at the optimum and at each named design, and the
design map of a two-variable study (:mod:`bikecore.plots.design` draws
them), into a folder, under the names :func:`design_figure_paths` gives;
nothing is written over an existing file unless asked (:func:`check_writable`).
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bikecore.design.evaluation import Evaluation, named_designs
from bikecore.design.exploration import (
    ObjectiveMap,
    WeaveCurves,
    has_weave_target,
    objective_map,
)
from bikecore.design.results import DesignResult
from bikecore.design.study import Study
from bikecore.errors import OutputExistsError
from bikecore.plots.canvas import save
from bikecore.plots.design import design_eigenvalue_figure, design_figure, tidy_design_map
from bikecore.reports.names import (
    cap,
    design_name,
    design_text,
    objective_phrase,
    objective_unit,
    result_name,
)

#: Grid size (per variable) of the design map's objective.
MAP_GRID = 81


def _safe(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9._-]+", "-", name).strip("-") or "study"


def design_figure_paths(study: Study, folder: str | Path) -> dict[str, Path]:
    """Files :func:`write_design_figures` writes, by what they show.

    ``"optimum"`` and each named design: eigenvalues against speed of the
    reference and the configurations (the Midracer paper's Figure 5,
    redrawn); ``"map"`` (two free variables only): the design map of
    :func:`design_figure`.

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
    if len(study.variables) == 2 and has_weave_target(study):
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


@dataclass(frozen=True)
class FigureInputs:
    """What :func:`write_design_figures` would otherwise compute.

    ``designs``: the named designs' evaluations (:func:`named_designs`);
    ``curves`` and ``objective``: those of :func:`~bikecore.design.weave_curves`
    and :func:`~bikecore.design.objective_map` (at :data:`MAP_GRID`).
    """

    designs: Mapping[str, Evaluation] | None = None
    curves: WeaveCurves | None = None
    objective: ObjectiveMap | None = None


def _eigenvalue_figures(study: Study, result: DesignResult,
                        designs: Mapping[str, Evaluation]) -> list[tuple[str, Any, str]]:
    unit = objective_unit(study)
    figures = [("optimum", design_eigenvalue_figure(
        study, result.parameters,
        f"{cap(result_name(result))}: {design_text(study, result.variables)}; "
        f"{objective_phrase(result.objective, unit)}"),
        f"eigenvalues against speed at the {result_name(result)} (Figure 5 redrawn)")]
    for name, ev in designs.items():
        figures.append((name, design_eigenvalue_figure(
            study, ev.parameters,
            f"{cap(design_name(name))}: {design_text(study, ev.variables)}; "
            f"{objective_phrase(ev.objective, unit)}"),
            f"eigenvalues against speed at {design_name(name)} (Figure 5 redrawn)"))
    return figures


def write_design_figures(study: Study, result: DesignResult, folder: str | Path,
                         force: bool = False, inputs: FigureInputs | None = None
                         ) -> list[tuple[str, str]]:
    """Write the figures of a solved study; return (path, what it shows) pairs.

    See :func:`design_figure_paths`; ``inputs`` gives what has been computed
    already (:class:`FigureInputs`). Nothing is written if a file exists and
    ``force`` is false.
    """
    inputs = FigureInputs() if inputs is None else inputs
    paths = design_figure_paths(study, folder)
    check_writable(paths, force)
    Path(folder).mkdir(parents=True, exist_ok=True)
    designs = named_designs(study) if inputs.designs is None else inputs.designs
    written = []
    for key, fig, what in _eigenvalue_figures(study, result, designs):
        written.append((str(save(fig, paths[key], force=force)), what))
    if "map" in paths:
        objective = inputs.objective
        if objective is None:
            objective = objective_map(study, n=MAP_GRID)
        fig = design_figure(study, curves=inputs.curves, objective=objective, result=result)
        tidy_design_map(fig, study, result)
        written.append((str(save(fig, paths["map"], force=force)),
                        "design map: objective, curves of matching designs, optimum"))
    return written


__all__ = ["write_design_figures"]
