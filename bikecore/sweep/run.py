"""Running a sweep: the :func:`sweep` entry point and what it returns.

:func:`sweep` loads the bicycle, checks the plan (:mod:`bikecore.sweep.plan`)
and the output, reads and checks the parts folder of an earlier run
(:mod:`bikecore.sweep.resume`), connects to the Dask cluster if asked
(:mod:`bikecore.sweep.cluster`): all before anything is written or
computed. Then it creates the parts folder, computes the chunks not yet
finished on the local cores (:mod:`bikecore.sweep.local`) or on the
cluster, writes the NetCDF file (:mod:`bikecore.sweep.file`) and removes
the parts. Its keyword options are gathered in one frozen
:class:`SweepOptions`.
"""

from __future__ import annotations

import dataclasses
import os
import shutil
import sys
import time
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import Any

from numpy.typing import NDArray

from bikecore.errors import FileFormatError, OutputError, OutputExistsError, ParameterError
from bikecore.parameters import load
from bikecore.sweep.cluster import connected, run_distributed
from bikecore.sweep.file import assemble
from bikecore.sweep.local import local_workers, run_local
from bikecore.sweep.plan import DEFAULT_CHUNK_SIZE, SweepPlan, check_int, define
from bikecore.sweep.resume import (
    Resume,
    inspect_parts,
    parts_dir,
    prepare_parts,
    save_chunk,
    sweep_digest,
)

PathLike = str | os.PathLike[str]
#: What ``vary`` may be: name -> (start, stop, count), or such pairs.
Vary = Mapping[str, tuple[float, float, int]] | Iterable[tuple[str, tuple[float, float, int]]]


@dataclasses.dataclass(frozen=True)
class SweepOptions:
    """The keyword options of :func:`sweep`, with their defaults.

    Attributes
    ----------
    samples : int or None
        Instead of a grid, this many random draws: every parameter with a
        positive uncertainty is drawn from a normal distribution with the
        bicycle's value as mean and the uncertainty as standard deviation.
    seed : int
        Seed of the draws (default 0). Sample ``i`` depends only on the seed
        and ``i`` (see :data:`bikecore.sweep.SAMPLE_BLOCK`).
    chunk_size : int
        Points per chunk (default :data:`bikecore.sweep.DEFAULT_CHUNK_SIZE`).
        Memory grows with it; the results do not depend on it.
    scheduler : str or distributed.Client or None
        The address of a Dask distributed scheduler (or a client) to compute
        the chunks on. The cluster's workers need bikecore installed.
    workers : int or None
        Local threads (1 computes in this thread), at most one per chunk.
        By default one thread for fewer than
        :data:`bikecore.sweep.local.POOL_THRESHOLD` pending points, otherwise
        one per core. Not used with ``scheduler``.
    progress : bool
        Show a progress bar on standard error when it is a terminal.
    force : bool
        Replace an existing output file, and discard parts of a different
        sweep. Parts of the same sweep are used either way.
    on_chunk : callable or None
        Called with the index of each chunk once it has been saved.
    """

    samples: int | None = None
    seed: int = 0
    chunk_size: int = DEFAULT_CHUNK_SIZE
    scheduler: Any = None
    workers: int | None = None
    progress: bool = True
    force: bool = False
    on_chunk: Callable[[int], None] | None = None

    @classmethod
    def from_keywords(cls, options: Mapping[str, Any]) -> SweepOptions:
        """The options from keyword arguments; TypeError names an unknown one."""
        known = {f.name for f in dataclasses.fields(cls)}
        for key in options:
            if key not in known:
                raise TypeError(f"sweep() got an unexpected keyword argument {key!r}")
        return cls(**options)


@dataclasses.dataclass(frozen=True)
class SweepResult:
    """What :func:`sweep` did.

    Attributes: ``path`` (the file written), ``points``, ``shape`` and
    ``dims`` of the sweep, ``chunks`` (all), ``computed`` (this run) and
    ``resumed`` (found finished), ``physical`` (points whose parameters are
    physical), ``stable`` (points with a self-stable speed range) and
    ``seconds`` (wall time).
    """

    path: Path
    points: int
    shape: tuple[int, ...]
    dims: tuple[str, ...]
    chunks: int
    computed: int
    resumed: int
    physical: int
    stable: int
    seconds: float


def _check_output(out: Path, options: SweepOptions) -> SweepOptions:
    """Refuse an output that is not .nc, exists, or cannot be written.

    Returns the options with ``workers`` checked.
    """
    if out.suffix.lower() != ".nc":
        raise FileFormatError(
            f"sweep output {str(out)!r} has suffix {out.suffix!r}: a sweep is "
            f"written as NetCDF, give a file ending in .nc")
    if options.scheduler is not None and options.workers is not None:
        raise ParameterError("give local workers or a Dask scheduler, not both")
    if options.workers is not None:
        options = dataclasses.replace(
            options, workers=check_int("workers", options.workers, 1))
    if not options.force and (out.exists() or out.is_symlink()):
        raise OutputExistsError(
            f"output file {out} exists already: pass force=True (--force on the "
            f"command line) to overwrite it")
    folder = out.parent if str(out.parent) else Path(".")
    if not folder.is_dir():
        raise OutputError(f"output file {out} cannot be written: folder {folder} "
                          f"does not exist")
    return options


class _Parts:
    """Keeps finished chunks in the parts folder and counts them on a progress bar."""

    def __init__(self, resume: Resume, plan: SweepPlan, out: Path, progress: bool) -> None:
        from tqdm import tqdm  # the progress bar's package, only for a run that shows it

        self.parts, self.plan, self.computed = resume.folder, plan, 0
        self.digest = sweep_digest(resume.definition)
        done_points = sum(plan.bounds(k)[1] - plan.bounds(k)[0] for k in resume.finished)
        self.bar = tqdm(total=plan.points, initial=done_points, unit="pt",
                        unit_scale=True, desc=f"sweep {out.name}", file=sys.stderr,
                        leave=False, disable=None if progress else True,
                        dynamic_ncols=True)

    def store(self, k: int, arrays: dict[str, NDArray]) -> None:
        """Save chunk ``k`` and count it."""
        save_chunk(self.parts, k, arrays, self.digest)
        self.computed += 1
        first, last = self.plan.bounds(k)
        self.bar.update(last - first)


def _compute(plan: SweepPlan, pending: list[int], options: SweepOptions,
             client: Any, parts: _Parts) -> None:
    """Compute the ``pending`` chunks on ``client`` or locally, storing them in ``parts``."""
    hook = options.on_chunk if options.on_chunk is not None else (lambda k: None)
    try:
        if pending and client is not None:
            run_distributed(plan, pending, client, parts.store, hook)
        elif pending:
            points = sum(plan.bounds(k)[1] - plan.bounds(k)[0] for k in pending)
            workers = local_workers(options.workers, len(pending), points)
            run_local(plan, pending, workers, parts.store, hook)
    finally:
        parts.bar.close()


def sweep(bike: Any, vary: Vary | None = None, *, out: PathLike,
          **options: Any) -> SweepResult:
    """Critical speeds over a grid of parameters or random draws, to NetCDF.

    Parameters
    ----------
    bike : str, os.PathLike or ParameterSet
        The bicycle (:func:`bikecore.parameters.load`); others keep its values.
    vary : mapping or sequence of pairs, optional
        Parameter name -> ``(start, stop, count)``: ``count`` values from
        ``start`` to ``stop`` as ``numpy.linspace`` gives them, in the
        parameter's unit (:data:`bikecore.parameters.facts.UNITS`). The grid is
        every combination; its dimensions are in this order. Points whose
        parameters are not physical (other than the range ends, which are
        checked first) have ``valid = 0`` and NaN speeds.
    out : str or os.PathLike
        The NetCDF file (``.nc``); ``OUT.parts/`` holds finished chunks till then.
    **options
        ``samples``, ``seed``, ``chunk_size``, ``scheduler``, ``workers``,
        ``progress``, ``force``, ``on_chunk``: see :class:`SweepOptions`.

    Returns
    -------
    SweepResult

    Raises
    ------
    ParameterError, ParameterTypeError
        An unknown or repeated parameter, a range that is not finite or whose
        ends are not physical, a count or sample number below 1, samples of a
        bicycle without uncertainties, both ``vary`` and ``samples``.
    OutputExistsError
        ``out`` exists and ``force`` is false, or ``OUT.parts`` holds another sweep.
    FileFormatError
        ``out`` does not end in ``.nc``, or a part is damaged (found first).
    BikecoreError
        The Dask scheduler cannot be reached (nothing has been written then).
    TypeError
        An unknown keyword option.
    """
    opts = SweepOptions.from_keywords(options)
    t0 = time.perf_counter()
    pset = load(bike)
    plan, definition = define(pset, vary, opts.samples, opts.seed, opts.chunk_size)
    out = Path(out)
    opts = _check_output(out, opts)
    resume = inspect_parts(parts_dir(out), plan, definition, opts.force)
    pending = [k for k in range(plan.chunks) if k not in resume.finished]
    with connected(opts.scheduler if pending else None) as client:
        prepare_parts(resume)
        parts = _Parts(resume, plan, out, opts.progress)
        _compute(plan, pending, opts, client, parts)
    physical, stable = assemble(out, resume.folder, plan, definition, opts.force)
    shutil.rmtree(resume.folder, ignore_errors=True)
    return SweepResult(path=out, points=plan.points, shape=plan.shape, dims=plan.dims,
                       chunks=plan.chunks, computed=parts.computed,
                       resumed=plan.chunks - len(pending), physical=physical,
                       stable=stable, seconds=time.perf_counter() - t0)


__all__ = ["SweepOptions", "SweepResult", "sweep"]
