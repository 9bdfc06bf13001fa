"""The plan of a sweep: what is swept, checked before anything is computed.

A sweep is either a grid (``--vary NAME=START:STOP:COUNT`` for one or more
benchmark parameters of Meijaard et al. 2007, doi:10.1098/rspa.2007.1857,
each axis exactly ``numpy.linspace(START, STOP, COUNT)``) or random draws
from a bicycle's parameter uncertainties. :func:`define` checks the inputs
and returns a :class:`SweepPlan` (small, picklable, exact: all a worker
needs to compute a chunk) and the definition written to the manifest.
:func:`grid_values` and :func:`draws` give the parameter values of any
points from their flat indices alone, so no chunk needs the whole grid.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
import warnings
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bikecore.errors import ParameterError, ParameterTypeError, PhysicalSenseWarning
from bikecore.parameters import facts
from bikecore.parameters.checks import real, show, suggest
from bikecore.parameters.facts import PARAMETERS
from bikecore.parameters.validation import checked
from bikecore.version import __version__

#: Points per chunk unless told otherwise (about 70 MB of work memory each).
DEFAULT_CHUNK_SIZE = 50_000
#: Random draws come in blocks of this many samples, block ``b`` from
#: ``numpy.random.default_rng([seed, b])``: sample ``i`` depends only on the
#: seed and ``i``, not on the chunk size or the number of samples.
SAMPLE_BLOCK = 1024
#: The most points a sweep may have: one float64 variable of a NetCDF-3
#: (64-bit offset) file holds at most 4 GiB.
MAX_POINTS = (2 ** 32 - 4) // 8
#: The ``format`` of a sweep definition (the manifest of a parts folder).
FORMAT = "bikecore-sweep/1"

#: One grid axis: parameter name, start, stop, count.
Axis = tuple[str, float, float, int]


def parse_vary(text: str) -> tuple[str, tuple[float, float, int]]:
    """Parse ``"NAME=START:STOP:COUNT"`` (the ``--vary`` option).

    Examples
    --------
    >>> parse_vary("lam=0.1:0.5:5")
    ('lam', (0.1, 0.5, 5))
    >>> parse_vary("c=0.08")
    Traceback (most recent call last):
    ...
    bikecore.errors.ParameterError: --vary 'c=0.08': give NAME=START:STOP:COUNT, e.g. lam=0.1:0.5:41
    """
    allowed = "give NAME=START:STOP:COUNT, e.g. lam=0.1:0.5:41"
    name, eq, rng = text.partition("=")
    parts = rng.split(":")
    if not eq or not name.strip() or len(parts) != 3:
        raise ParameterError(f"--vary {text!r}: {allowed}")
    name = name.strip()
    try:
        start, stop = float(parts[0]), float(parts[1])
    except ValueError:
        raise ParameterError(
            f"--vary {text!r}: START and STOP must be numbers: {allowed}") from None
    try:
        count = int(parts[2])
    except ValueError:
        raise ParameterError(
            f"--vary {text!r}: COUNT {parts[2].strip()!r} must be a whole "
            f"number >= 1") from None
    return name, (start, stop, count)


def _is_whole(value: Any) -> bool:
    return isinstance(value, numbers.Integral) and not isinstance(value, (bool, np.bool_))


def _check_name(name: Any) -> str:
    if not isinstance(name, str):
        raise ParameterTypeError(
            f"varied parameter name {show(name)} is a {type(name).__name__}: "
            f"names are strings, one of {', '.join(PARAMETERS)}")
    if name not in PARAMETERS:
        raise ParameterError(
            f"cannot vary unknown parameter {name!r}{suggest(name, PARAMETERS)}: "
            f"allowed names are {', '.join(PARAMETERS)}")
    return name


def _check_axis(name: Any, spec: Any) -> Axis:
    name = _check_name(name)
    if (isinstance(spec, (str, bytes)) or not isinstance(spec, Sequence)
            or len(spec) != 3):
        raise ParameterTypeError(
            f"vary {name}: {show(spec)} is not (start, stop, count)")
    start, stop, count = spec
    shown = f"vary {name}={show(start)}:{show(stop)}:{show(count)}"
    for what, x in (("start", start), ("stop", stop)):
        if real(x) is None:
            raise ParameterTypeError(
                f"{shown}: the {what} is a {type(x).__name__}: it must be a "
                f"real number ({facts.unit(name)})")
        if not math.isfinite(float(x)):
            raise ParameterError(f"{shown}: the {what} must be finite")
    if not _is_whole(count):
        raise ParameterTypeError(
            f"{shown}: the count is a {type(count).__name__}: it must be a "
            f"whole number >= 1")
    count = int(count)
    if count < 1:
        raise ParameterError(f"{shown}: the count must be >= 1")
    if count > 2 ** 31 - 1:
        raise ParameterError(f"{shown}: the count must be below 2**31")
    return name, float(start), float(stop), int(count)


def check_int(what: str, value: Any, low: int) -> int:
    """Return ``value`` as an int if it is a whole number ``>= low``, else raise."""
    if not _is_whole(value):
        raise ParameterTypeError(
            f"{what} {value!r} is a {type(value).__name__}: it must be a "
            f"whole number >= {low}")
    if value < low:
        raise ParameterError(f"{what} {value} must be >= {low}")
    return int(value)


@dataclasses.dataclass(frozen=True)
class SweepPlan:
    """What a chunk needs to be computed: small, picklable, exact."""

    base: tuple[float, ...]  #: the bicycle's 26 values, PARAMETERS order
    axes: tuple[Axis, ...]  #: grid: name, start, stop, count
    samples: int | None  #: the number of draws, None for a grid
    seed: int  #: the seed of the draws
    sampled: tuple[str, ...]  #: samples: the parameters drawn
    sds: tuple[float, ...]  #: and their standard deviations
    chunk_size: int  #: points per chunk

    @property
    def shape(self) -> tuple[int, ...]:
        """The shape of the grid, or ``(samples,)``."""
        if self.samples is not None:
            return (self.samples,)
        return tuple(a[3] for a in self.axes)

    @property
    def dims(self) -> tuple[str, ...]:
        """The dimension names: the varied parameters, or ``("sample",)``."""
        if self.samples is not None:
            return ("sample",)
        return tuple(a[0] for a in self.axes)

    @property
    def varied(self) -> tuple[str, ...]:
        """The parameters that are not the bicycle's: varied or sampled."""
        return self.sampled if self.samples is not None else tuple(a[0] for a in self.axes)

    @property
    def points(self) -> int:
        """The number of points."""
        return math.prod(self.shape)

    @property
    def chunks(self) -> int:
        """The number of chunks."""
        return -(-self.points // self.chunk_size)

    def bounds(self, index: int) -> tuple[int, int]:
        """The flat point indices ``[first, last)`` of chunk ``index``."""
        first = index * self.chunk_size
        return first, min(first + self.chunk_size, self.points)


def _vary_items(vary: Any) -> list[tuple[Any, Any]]:
    """``vary`` (a mapping, pairs or None) as a list of (name, spec) pairs."""
    if vary is None:
        return []
    if isinstance(vary, Mapping):
        return list(vary.items())
    if isinstance(vary, Iterable) and not isinstance(vary, (str, bytes)):
        items = [tuple(x) for x in vary]
        if any(len(x) != 2 for x in items):
            raise ParameterTypeError(
                "vary must map parameter names to (start, stop, count)")
        return items  # type: ignore[return-value]
    raise ParameterTypeError(
        f"vary is a {type(vary).__name__}: give a mapping from parameter "
        f"names to (start, stop, count)")


def _check_axes(vary: Any) -> tuple[Axis, ...]:
    axes = tuple(_check_axis(n, s) for n, s in _vary_items(vary))
    names = [a[0] for a in axes]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise ParameterError(f"parameter {', '.join(twice)} is varied twice: vary "
                             f"each parameter once")
    return axes


def _check_samples(pset: Any, axes: tuple[Axis, ...], samples: Any, seed: Any
                   ) -> tuple[int, int, tuple[str, ...], tuple[float, ...]]:
    """Samples, seed, the sampled parameters and their standard deviations."""
    samples = check_int("samples", samples, 1)
    seed = check_int("seed", seed, 0)
    if axes:
        raise ParameterError(
            "a sweep varies parameters over a grid (vary, --vary) or draws "
            "samples from the uncertainties (samples, --samples), not both")
    sampled = tuple(n for n in PARAMETERS if pset.uncertainties.get(n, 0.0) > 0)
    if not sampled:
        raise ParameterError(
            f"bicycle {pset.name!r} has no parameter uncertainties to draw "
            f"samples from: give standard deviations in the [uncertainties] "
            f"table of a parameter file, or vary parameters over a grid")
    return samples, seed, sampled, tuple(float(pset.uncertainties[n]) for n in sampled)


def _check_grid(pset: Any, axes: tuple[Axis, ...]) -> None:
    """Refuse a range whose ends are not physical.

    Each range's ends, with the other parameters at the bicycle's values,
    must be physical; other points that are not are flagged (valid = 0).
    """
    if not axes:
        raise ParameterError(
            "nothing to sweep: vary at least one parameter "
            "(--vary NAME=START:STOP:COUNT) or draw --samples N")
    for name, start, stop, count in axes:
        for what, x in (("start", start), ("stop", stop)):
            try:
                _, _, notes = checked(dict(pset.values, **{name: x}))
            except ParameterError as err:
                raise ParameterError(
                    f"vary {name}={start!r}:{stop!r}:{count}: the {what} is "
                    f"not physical: {err}") from None
            for note in set(notes) - set(pset.warnings):  # the bicycle's own were given
                warnings.warn(f"vary {name}={start!r}:{stop!r}:{count}: at the {what}, "
                              f"{note}", PhysicalSenseWarning, stacklevel=2)


def _definition(pset: Any, plan: SweepPlan) -> dict[str, Any]:
    """The sweep's definition: what the manifest holds and the file records."""
    return {
        "format": FORMAT,
        "bikecore_version": __version__,
        "bike": pset.name,
        "source": pset.source,
        "parameters": dict(zip(PARAMETERS, plan.base)),
        "vary": [list(a) for a in plan.axes],
        "samples": plan.samples,
        "seed": plan.seed if plan.samples is not None else None,
        "uncertainties": dict(zip(plan.sampled, plan.sds)),
        "chunk_size": plan.chunk_size,
    }


def define(pset: Any, vary: Any, samples: Any, seed: Any, chunk_size: Any
           ) -> tuple[SweepPlan, dict[str, Any]]:
    """Check the inputs; return the plan and the definition (the manifest).

    ``pset`` is a :class:`bikecore.parameters.ParameterSet`; ``vary``,
    ``samples``, ``seed`` and ``chunk_size`` as :func:`bikecore.sweep.sweep`
    takes them. Raises ParameterError or ParameterTypeError naming the
    problem.
    """
    chunk_size = check_int("chunk size", chunk_size, 1)
    axes = _check_axes(vary)
    if samples is not None:
        samples, seed, sampled, sds = _check_samples(pset, axes, samples, seed)
        points = samples
    else:
        _check_grid(pset, axes)
        sampled, sds, seed = (), (), 0
        points = math.prod(a[3] for a in axes)
    if points > MAX_POINTS:
        raise ParameterError(
            f"the sweep has {points} points: at most {MAX_POINTS} fit in a "
            f"NetCDF-3 file; sweep fewer points or split the sweep")
    plan = SweepPlan(base=tuple(float(x) for x in pset.vector()), axes=axes,
                     samples=samples, seed=int(seed), sampled=sampled, sds=sds,
                     chunk_size=chunk_size)
    return plan, _definition(pset, plan)


def grid_values(start: float, stop: float, count: int, index: Any) -> NDArray[np.float64]:
    """The values ``numpy.linspace(start, stop, count)[index]``, computed directly.

    Exactly equal to ``linspace``'s, without building the whole axis.

    Examples
    --------
    >>> grid_values(0.0, 1.0, 5, [0, 3, 4]).tolist()
    [0.0, 0.75, 1.0]
    """
    i = np.asarray(index, dtype=np.float64)
    div = count - 1
    if div <= 0:
        return i * (stop - start) + start
    delta = stop - start
    step = delta / div
    y = i / div * delta if step == 0 else i * step
    y = y + start
    return np.where(i == div, stop, y)


def draws(plan: SweepPlan, index: NDArray[np.int64]) -> NDArray[np.float64]:
    """The sampled parameters of samples ``index`` (sorted), (n, len(sampled))."""
    mean = np.array([plan.base[PARAMETERS.index(n)] for n in plan.sampled])
    sd = np.array(plan.sds)
    out = np.empty((len(index), len(plan.sampled)))
    blocks = index // SAMPLE_BLOCK
    for b in np.unique(blocks):
        rng = np.random.default_rng([plan.seed, int(b)])
        z = rng.standard_normal((SAMPLE_BLOCK, len(plan.sampled)))
        rows = blocks == b
        out[rows] = mean + sd * z[index[rows] % SAMPLE_BLOCK]
    return out


__all__ = ["DEFAULT_CHUNK_SIZE", "MAX_POINTS", "SweepPlan", "parse_vary", "grid_values"]
