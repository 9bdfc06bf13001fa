"""Sweeps: critical speeds over a grid of parameters or over random draws.

:func:`sweep` evaluates the weave and capsize speeds and the self-stable
speed range of the linearized Whipple bicycle (Meijaard et al. 2007,
doi:10.1098/rspa.2007.1857) at every point of a grid over any of the 26
benchmark parameters, or at random draws from a bicycle's parameter
uncertainties, and writes a NetCDF file that xarray opens directly::

    from bikecore.sweep import sweep
    sweep("benchmark", {"lam": (0.1, 0.6, 51), "c": (0.0, 0.2, 41)},
          out="lam-c.nc")
    import xarray as xr
    ds = xr.open_dataset("lam-c.nc")      # dims lam, c; units in attrs

The points are cut into chunks of ``chunk_size`` that are computed on local
processes or, given ``scheduler``, on a Dask distributed cluster; both run
the same function on the same chunks, so the files are identical. Each
finished chunk is kept in ``OUT.parts/`` beside the output until the whole
file has been written, so an interrupted sweep is resumed by running it
again. Parameters are generated per chunk and the output is written chunk by
chunk, so the memory a sweep needs is set by its chunk size, not by its
number of points. :func:`sweep_figure` draws the self-stable speed range
over one or two varied parameters. See ``bikecore/docs/sweeps.md``.
"""

from __future__ import annotations

import argparse
import dataclasses
import errno
import json
import math
import numbers
import os
import re
import shutil
import signal
import struct
import sys
import tempfile
import time
import uuid
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any, BinaryIO, Union

import numpy as np
from numpy.typing import NDArray

from bikecore.errors import (
    BikecoreError,
    FileFormatError,
    OutputError,
    OutputExistsError,
    ParameterError,
    ParameterTypeError,
)
from bikecore.model import PARAMETERS

__all__ = [
    "sweep", "SweepResult", "parse_vary", "grid_values", "physical_mask",
    "compute_chunk", "open_sweep", "sweep_figure", "add_parsers",
    "RESULTS", "DEFAULT_CHUNK_SIZE", "SAMPLE_BLOCK", "MAX_POINTS",
    "PARAMETER_LONG_NAMES",
]

PathLike = Union[str, "os.PathLike[str]"]

#: The result variables of a sweep, each float64 with one value per point.
RESULTS: tuple[str, ...] = ("weave", "weave_frequency", "capsize",
                            "stable_low", "stable_high")
#: Points per chunk unless told otherwise (about 70 MB of work memory each).
DEFAULT_CHUNK_SIZE = 50_000
#: Random draws come in blocks of this many samples, block ``b`` from
#: ``numpy.random.default_rng([seed, b])``: sample ``i`` depends only on the
#: seed and ``i``, not on the chunk size or the number of samples.
SAMPLE_BLOCK = 1024
#: The most points a sweep may have: one float64 variable of a NetCDF-3
#: (64-bit offset) file holds at most 4 GiB.
MAX_POINTS = (2 ** 32 - 4) // 8

#: What each benchmark parameter is, for axis labels and ``long_name``.
PARAMETER_LONG_NAMES: dict[str, str] = {
    "w": "wheelbase", "c": "trail", "lam": "steer axis tilt",
    "g": "acceleration due to gravity",
    "rR": "rear wheel radius", "mR": "rear wheel mass",
    "IRxx": "rear wheel moment of inertia Ixx",
    "IRyy": "rear wheel moment of inertia Iyy",
    "xB": "rear frame mass centre x", "zB": "rear frame mass centre z",
    "mB": "rear frame mass",
    "IBxx": "rear frame moment of inertia Ixx",
    "IByy": "rear frame moment of inertia Iyy",
    "IBzz": "rear frame moment of inertia Izz",
    "IBxz": "rear frame product of inertia Ixz",
    "xH": "front assembly mass centre x", "zH": "front assembly mass centre z",
    "mH": "front assembly mass",
    "IHxx": "front assembly moment of inertia Ixx",
    "IHyy": "front assembly moment of inertia Iyy",
    "IHzz": "front assembly moment of inertia Izz",
    "IHxz": "front assembly product of inertia Ixz",
    "rF": "front wheel radius", "mF": "front wheel mass",
    "IFxx": "front wheel moment of inertia Ixx",
    "IFyy": "front wheel moment of inertia Iyy",
}

_RESULT_ATTRS: dict[str, dict[str, str]] = {
    "weave": {
        "long_name": "weave speed", "units": "m/s",
        "comment": "lowest speed at which the weave mode turns stable; NaN "
                   "where there is none or the point is not physical"},
    "weave_frequency": {
        "long_name": "weave frequency at the weave speed", "units": "rad/s",
        "comment": "imaginary part of the weave eigenvalues at the weave "
                   "speed; NaN where there is no weave speed"},
    "capsize": {
        "long_name": "capsize speed", "units": "m/s",
        "comment": "lowest speed above the weave speed at which the capsize "
                   "mode turns unstable; NaN where there is none"},
    "stable_low": {
        "long_name": "lower end of the self-stable speed range", "units": "m/s",
        "comment": "the first speed interval in which every eigenvalue has a "
                   "negative real part starts here; NaN where there is none"},
    "stable_high": {
        "long_name": "upper end of the self-stable speed range", "units": "m/s",
        "comment": "the first self-stable speed interval ends here; inf where "
                   "it has no end, NaN where there is no interval"},
}

_FORMAT = "bikecore-sweep/1"
_MANIFEST = "manifest.json"
_CHUNK_RE = re.compile(r"^chunk-(\d+)\.npz$")


def _units(name: str) -> str:
    """The unit of a parameter as written in files: ``kg m^2``, ``m/s^2``."""
    from bikecore.parameters import UNITS

    return UNITS[name].replace("**", "^")


# --------------------------------------------------------------------------
# Parsing and checking the definition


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


def _check_axis(name: Any, spec: Any) -> tuple[str, float, float, int]:
    from bikecore.parameters import _is_real, _show, _suggest

    if not isinstance(name, str):
        raise ParameterTypeError(
            f"varied parameter name {_show(name)} is a {type(name).__name__}: "
            f"names are strings, one of {', '.join(PARAMETERS)}")
    if name not in PARAMETERS:
        raise ParameterError(
            f"cannot vary unknown parameter {name!r}{_suggest(name, PARAMETERS)}: "
            f"allowed names are {', '.join(PARAMETERS)}")
    if (isinstance(spec, (str, bytes)) or not isinstance(spec, Sequence)
            or len(spec) != 3):
        raise ParameterTypeError(
            f"vary {name}: {_show(spec)} is not (start, stop, count)")
    start, stop, count = spec
    shown = f"vary {name}={_show(start)}:{_show(stop)}:{_show(count)}"
    for what, x in (("start", start), ("stop", stop)):
        if not _is_real(x):
            raise ParameterTypeError(
                f"{shown}: the {what} is a {type(x).__name__}: it must be a "
                f"real number ({_units(name)})")
        if not math.isfinite(float(x)):
            raise ParameterError(f"{shown}: the {what} must be finite")
    if not isinstance(count, numbers.Integral) or isinstance(count, (bool, np.bool_)):
        raise ParameterTypeError(
            f"{shown}: the count is a {type(count).__name__}: it must be a "
            f"whole number >= 1")
    count = int(count)
    if count < 1:
        raise ParameterError(f"{shown}: the count must be >= 1")
    if count > 2 ** 31 - 1:
        raise ParameterError(f"{shown}: the count must be below 2**31")
    return name, float(start), float(stop), int(count)


def _check_int(what: str, value: Any, low: int) -> int:
    if not isinstance(value, numbers.Integral) or isinstance(value, (bool, np.bool_)):
        raise ParameterTypeError(
            f"{what} {value!r} is a {type(value).__name__}: it must be a "
            f"whole number >= {low}")
    if value < low:
        raise ParameterError(f"{what} {value} must be >= {low}")
    return int(value)


@dataclasses.dataclass(frozen=True)
class _Plan:
    """What a chunk needs to be computed: small, picklable, exact."""

    base: tuple[float, ...]  # the bicycle's 26 values, PARAMETERS order
    axes: tuple[tuple[str, float, float, int], ...]  # grid: name, start, stop, count
    samples: int | None
    seed: int
    sampled: tuple[str, ...]  # samples: the parameters drawn
    sds: tuple[float, ...]  # and their standard deviations
    chunk_size: int

    @property
    def shape(self) -> tuple[int, ...]:
        if self.samples is not None:
            return (self.samples,)
        return tuple(a[3] for a in self.axes)

    @property
    def dims(self) -> tuple[str, ...]:
        if self.samples is not None:
            return ("sample",)
        return tuple(a[0] for a in self.axes)

    @property
    def points(self) -> int:
        return math.prod(self.shape)

    @property
    def chunks(self) -> int:
        return -(-self.points // self.chunk_size)

    def bounds(self, index: int) -> tuple[int, int]:
        """The flat point indices ``[first, last)`` of chunk ``index``."""
        first = index * self.chunk_size
        return first, min(first + self.chunk_size, self.points)


def _define(pset: Any, vary: Any, samples: Any, seed: Any, chunk_size: Any
            ) -> tuple[_Plan, dict[str, Any]]:
    """Check the inputs; return the plan and the definition (the manifest)."""
    from bikecore.parameters import validate

    chunk_size = _check_int("chunk size", chunk_size, 1)
    if vary is None:
        items: list[tuple[Any, Any]] = []
    elif isinstance(vary, Mapping):
        items = list(vary.items())
    elif isinstance(vary, Iterable) and not isinstance(vary, (str, bytes)):
        items = [tuple(x) for x in vary]
        if any(len(x) != 2 for x in items):
            raise ParameterTypeError(
                "vary must map parameter names to (start, stop, count)")
    else:
        raise ParameterTypeError(
            f"vary is a {type(vary).__name__}: give a mapping from parameter "
            f"names to (start, stop, count)")
    axes = tuple(_check_axis(n, s) for n, s in items)
    names = [a[0] for a in axes]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise ParameterError(f"parameter {', '.join(twice)} is varied twice: vary "
                             f"each parameter once")
    if samples is not None:
        samples = _check_int("samples", samples, 1)
        seed = _check_int("seed", seed, 0)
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
        sds = tuple(float(pset.uncertainties[n]) for n in sampled)
        points = samples
    else:
        if not axes:
            raise ParameterError(
                "nothing to sweep: vary at least one parameter "
                "(--vary NAME=START:STOP:COUNT) or draw --samples N")
        sampled, sds, seed = (), (), 0
        points = math.prod(a[3] for a in axes)
        # Each range's ends, with the other parameters at the bicycle's values,
        # must be physical; other points that are not are flagged (valid = 0).
        for name, start, stop, count in axes:
            for what, x in (("start", start), ("stop", stop)):
                try:
                    validate(dict(pset.values, **{name: x}))
                except ParameterError as err:
                    raise ParameterError(
                        f"vary {name}={start!r}:{stop!r}:{count}: the {what} is "
                        f"not physical: {err}") from None
    if points > MAX_POINTS:
        raise ParameterError(
            f"the sweep has {points} points: at most {MAX_POINTS} fit in a "
            f"NetCDF-3 file; sweep fewer points or split the sweep")
    from bikecore import __version__

    plan = _Plan(base=tuple(float(x) for x in pset.vector()), axes=axes,
                 samples=samples, seed=int(seed), sampled=sampled, sds=sds,
                 chunk_size=chunk_size)
    definition = {
        "format": _FORMAT,
        "bikecore_version": __version__,
        "bike": pset.name,
        "source": pset.source,
        "parameters": dict(zip(PARAMETERS, plan.base)),
        "vary": [list(a) for a in axes],
        "samples": samples,
        "seed": plan.seed if samples is not None else None,
        "uncertainties": dict(zip(sampled, sds)),
        "chunk_size": chunk_size,
    }
    return plan, definition


# --------------------------------------------------------------------------
# Computing a chunk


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


def physical_mask(p: Any) -> NDArray[np.bool_]:
    """For each row of an (n, 26) array, whether it passes the rules of ``validate``.

    The same rules as ``validate`` (finite values, positive masses, radii,
    wheelbase, gravity and moments, ``-pi/2 < lam < pi/2``, ``zB, zH < 0``,
    the triangle inequality of the principal moments, positive definite
    frame tensors), vectorized.

    Examples
    --------
    >>> import bikecore
    >>> v = bikecore.parameter_vector(bikecore.benchmark_parameters())
    >>> bad = v.copy(); bad[PARAMETERS.index("mB")] = -1.0
    >>> physical_mask([v, bad]).tolist()
    [True, False]
    """
    from bikecore.parameters import _MASSES, _MOMENTS, _RADII, TRIANGLE_RTOL

    P = np.asarray(p, dtype=np.float64)
    if P.ndim != 2 or P.shape[1] != len(PARAMETERS):
        raise ParameterTypeError(f"parameters have shape {P.shape}: give (n, 26)")
    col = {n: P[:, i] for i, n in enumerate(PARAMETERS)}

    def triangle(a, b, c):
        return a - (b + c) <= TRIANGLE_RTOL * (a + b + c)

    with np.errstate(all="ignore"):
        ok = np.isfinite(P).all(axis=1)
        for n in (*_MASSES, *_RADII, "w", "g", *_MOMENTS):
            ok &= col[n] > 0
        ok &= (col["lam"] > -math.pi / 2) & (col["lam"] < math.pi / 2)
        ok &= (col["zB"] < 0) & (col["zH"] < 0)
        for b in ("R", "F"):
            ixx, iyy = col[f"I{b}xx"], col[f"I{b}yy"]
            ok &= triangle(iyy, ixx, ixx)
        for b in ("B", "H"):
            ixx, iyy, izz, ixz = (col[f"I{b}{s}"] for s in ("xx", "yy", "zz", "xz"))
            det = ixx * izz - ixz * ixz
            ok &= det > 0
            big = 0.5 * (ixx + izz) + np.hypot(0.5 * (ixx - izz), ixz)
            m = np.sort(np.stack([big, iyy, det / big]), axis=0)
            ok &= triangle(m[2], m[1], m[0])
    return ok


def _draws(plan: _Plan, index: NDArray[np.int64]) -> NDArray[np.float64]:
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


def compute_chunk(plan: _Plan, index: int) -> dict[str, NDArray]:
    """Compute chunk ``index`` of a sweep: the function every worker runs.

    Returns the :data:`RESULTS` (float64), ``valid`` (bool) and, for a
    sampled sweep, the drawn value of each sampled parameter, one entry per
    point of the chunk.
    """
    from bikecore.speeds import critical_speeds_batch

    first, last = plan.bounds(index)
    flat = np.arange(first, last, dtype=np.int64)
    P = np.tile(np.array(plan.base), (len(flat), 1))
    out: dict[str, NDArray] = {}
    if plan.samples is not None:
        drawn = _draws(plan, flat)
        for j, name in enumerate(plan.sampled):
            P[:, PARAMETERS.index(name)] = drawn[:, j]
            out[name] = drawn[:, j].copy()
    else:
        for (name, start, stop, count), idx in zip(
                plan.axes, np.unravel_index(flat, plan.shape)):
            P[:, PARAMETERS.index(name)] = grid_values(start, stop, count, idx)
    valid = physical_mask(P)
    for key in RESULTS:
        out[key] = np.full(len(flat), np.nan)
    if valid.any():
        speeds = critical_speeds_batch(P[valid])
        for key in RESULTS:
            out[key][valid] = speeds[key]
    out["valid"] = valid
    return out


def _expected_keys(plan: _Plan) -> tuple[str, ...]:
    return (*RESULTS, "valid", *plan.sampled)


# --------------------------------------------------------------------------
# The parts folder


def _parts_dir(out: Path) -> Path:
    return out.with_name(out.name + ".parts")


def _chunk_path(parts: Path, index: int) -> Path:
    return parts / f"chunk-{index:06d}.npz"


def _differences(old: Mapping[str, Any], new: Mapping[str, Any]) -> list[str]:
    keys = [k for k in new if old.get(k) != new[k]]
    keys += [k for k in old if k not in new]
    shown = []
    for k in keys:
        if k == "parameters" and isinstance(old.get(k), Mapping):
            names = [n for n in new[k] if old[k].get(n) != new[k][n]]
            shown.append(f"parameters {', '.join(names)}" if names else k)
        else:
            shown.append(f"{k} ({_short(old.get(k))} before, {_short(new.get(k))} now)")
    return shown


def _short(x: Any) -> str:
    text = json.dumps(x)
    return text if len(text) <= 60 else text[:57] + "..."


def _open_parts(parts: Path, definition: dict[str, Any], force: bool) -> set[int]:
    """Return the finished chunks in ``parts``, creating it for a new sweep."""
    if parts.exists():
        manifest = parts / _MANIFEST
        try:
            old = json.loads(manifest.read_text(encoding="utf-8"))
            if not isinstance(old, dict):
                raise ValueError("not a JSON object")
        except (OSError, ValueError) as err:
            if not force:
                raise FileFormatError(
                    f"sweep parts folder {parts} has no readable {_MANIFEST} "
                    f"({err}): remove the folder, or pass force=True (--force) "
                    f"to start the sweep over") from None
            old = None
        if old == definition:
            for stale in parts.glob(".*.tmp"):
                stale.unlink(missing_ok=True)
            return {int(m.group(1)) for f in os.listdir(parts)
                    if (m := _CHUNK_RE.match(f))}
        if not force:
            raise OutputExistsError(
                f"sweep parts folder {parts} holds the finished chunks of a "
                f"different sweep (it differs in "
                f"{'; '.join(_differences(old, definition))}): it cannot be "
                f"resumed with this definition; rerun that sweep, remove the "
                f"folder, or pass force=True (--force) to start over")
        shutil.rmtree(parts)
    tmp = Path(tempfile.mkdtemp(prefix=f".{parts.name}.", dir=parts.parent))
    try:
        (tmp / _MANIFEST).write_text(json.dumps(definition, indent=1) + "\n",
                                     encoding="utf-8")
        os.rename(tmp, parts)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return set()


def _save_chunk(parts: Path, index: int, arrays: Mapping[str, NDArray]) -> None:
    from bikecore.output import write_atomic

    write_atomic(_chunk_path(parts, index),
                 lambda handle: np.savez(handle, **arrays),  # type: ignore[arg-type]
                 force=True)


def _load_chunk(parts: Path, plan: _Plan, index: int) -> dict[str, NDArray]:
    path = _chunk_path(parts, index)
    first, last = plan.bounds(index)
    try:
        with np.load(path, allow_pickle=False) as npz:
            arrays = {k: npz[k] for k in _expected_keys(plan)}
        for key, arr in arrays.items():
            if arr.shape != (last - first,):
                raise ValueError(f"{key} has shape {arr.shape}, not ({last - first},)")
    except (OSError, ValueError, KeyError, EOFError) as err:
        raise FileFormatError(
            f"sweep part {path} is damaged ({err}): delete it and rerun the "
            f"sweep to compute that chunk again") from None
    return arrays


# --------------------------------------------------------------------------
# NetCDF-3 (64-bit offset), written chunk by chunk

_NC_BYTE, _NC_CHAR, _NC_INT, _NC_DOUBLE = 1, 2, 4, 6
_NC_DTYPES: dict[int, np.dtype[Any]] = {_NC_BYTE: np.dtype(">i1"), _NC_INT: np.dtype(">i4"),
              _NC_DOUBLE: np.dtype(">f8")}


def _pad4(raw: bytes) -> bytes:
    return raw + b"\0" * (-len(raw) % 4)


def _nc_name(name: str) -> bytes:
    raw = name.encode("utf-8")
    return struct.pack(">i", len(raw)) + _pad4(raw)


def _nc_attr(name: str, value: Any) -> bytes:
    if isinstance(value, str):
        raw = value.encode("utf-8")
        return _nc_name(name) + struct.pack(">ii", _NC_CHAR, len(raw)) + _pad4(raw)
    arr = np.atleast_1d(np.asarray(value))
    if arr.dtype == np.int8:
        kind = _NC_BYTE
    elif arr.dtype.kind in "iu":
        kind = _NC_INT
    elif arr.dtype.kind == "f":
        kind = _NC_DOUBLE
    else:
        raise TypeError(f"attribute {name}: cannot write {value!r}")
    raw = arr.astype(_NC_DTYPES[kind]).tobytes()
    return _nc_name(name) + struct.pack(">ii", kind, arr.size) + _pad4(raw)


def _nc_attrs(attrs: Mapping[str, Any]) -> bytes:
    if not attrs:
        return b"\0" * 8
    return (struct.pack(">ii", 0x0C, len(attrs))
            + b"".join(_nc_attr(k, v) for k, v in attrs.items()))


@dataclasses.dataclass
class _NcVar:
    name: str
    dims: tuple[str, ...]
    kind: int
    attrs: dict[str, Any]
    begin: int = 0


class _NetCDF3:
    """A NetCDF-3 64-bit offset file with fixed-size variables, filled piecewise.

    The header is written first; each variable's data is a contiguous block
    in C order, so a run of flat indices is one seek and one write.
    """

    def __init__(self, handle: BinaryIO, dims: Mapping[str, int],
                 attrs: Mapping[str, Any], variables: Sequence[_NcVar]) -> None:
        self.handle, self.dims = handle, dict(dims)
        self.vars = {v.name: v for v in variables}
        dim_ids = {d: i for i, d in enumerate(self.dims)}

        def header() -> bytes:
            dim_list = (struct.pack(">ii", 0x0A, len(self.dims))
                        + b"".join(_nc_name(d) + struct.pack(">i", n)
                                   for d, n in self.dims.items()))
            var_list = struct.pack(">ii", 0x0B, len(variables)) + b"".join(
                _nc_name(v.name) + struct.pack(">i", len(v.dims))
                + b"".join(struct.pack(">i", dim_ids[d]) for d in v.dims)
                + _nc_attrs(v.attrs)
                + struct.pack(">iIq", v.kind, self._vsize(v), v.begin)
                for v in variables)
            return (b"CDF\x02" + struct.pack(">i", 0) + dim_list
                    + _nc_attrs(attrs) + var_list)

        offset = len(header())
        for v in variables:
            v.begin = offset
            offset += self._vsize(v)
        handle.write(header())
        handle.truncate(offset)

    def _vsize(self, v: _NcVar) -> int:
        n = math.prod(self.dims[d] for d in v.dims) * _NC_DTYPES[v.kind].itemsize
        return n + (-n % 4)

    def write(self, name: str, first: int, values: Any) -> None:
        """Write ``values`` at flat index ``first`` of variable ``name``."""
        v = self.vars[name]
        dtype = _NC_DTYPES[v.kind]
        self.handle.seek(v.begin + first * dtype.itemsize)
        self.handle.write(np.ascontiguousarray(values, dtype=dtype).tobytes())


def _file_layout(plan: _Plan, definition: Mapping[str, Any]
                 ) -> tuple[dict[str, int], dict[str, Any], list[_NcVar]]:
    base = dict(zip(PARAMETERS, plan.base))
    attrs: dict[str, Any] = {
        "title": "",
        "Conventions": "CF-1.8",
        "bike": definition["bike"],
        "source": definition["source"],
        "model": "linearized Whipple bicycle of Meijaard, Papadopoulos, Ruina "
                 "and Schwab (2007), doi:10.1098/rspa.2007.1857",
        "bikecore_version": definition["bikecore_version"],
    }
    varied = plan.sampled if plan.samples is not None else tuple(a[0] for a in plan.axes)
    if plan.samples is not None:
        attrs["title"] = (f"critical speeds of {definition['bike']} at {plan.samples} "
                          f"random draws of {', '.join(varied)}")
        attrs["sweep"] = "samples"
        attrs["sampled_parameters"] = " ".join(varied)
        attrs["samples"] = np.int32(plan.samples)
        attrs["seed"] = np.int32(plan.seed) if plan.seed < 2 ** 31 else str(plan.seed)
        attrs["sampling"] = (
            f"normal, mean nominal_NAME, standard deviation uncertainty_NAME; "
            f"sample i from numpy.random.default_rng([seed, i // {SAMPLE_BLOCK}])"
            f".standard_normal(({SAMPLE_BLOCK}, {len(varied)}))[i % {SAMPLE_BLOCK}]")
    else:
        attrs["title"] = (f"critical speeds of {definition['bike']} over "
                          f"{', '.join(varied)}")
        attrs["sweep"] = "grid"
        attrs["varied_parameters"] = " ".join(varied)
    for name in PARAMETERS:
        if name in varied:
            attrs[f"nominal_{name}"] = base[name]
            if plan.samples is not None:
                attrs[f"uncertainty_{name}"] = plan.sds[plan.sampled.index(name)]
    for name in PARAMETERS:
        if name not in varied:
            attrs[f"fixed_{name}"] = base[name]
    attrs["fixed_parameters"] = " ".join(n for n in PARAMETERS if n not in varied)
    attrs["sweep_definition"] = json.dumps(definition)

    dims = dict(zip(plan.dims, plan.shape))
    variables: list[_NcVar] = []
    for name in varied:
        variables.append(_NcVar(
            name, ("sample",) if plan.samples is not None else (name,), _NC_DOUBLE,
            {"long_name": PARAMETER_LONG_NAMES[name], "units": _units(name)}))
    for key in RESULTS:
        variables.append(_NcVar(key, plan.dims, _NC_DOUBLE, dict(_RESULT_ATTRS[key])))
    variables.append(_NcVar("valid", plan.dims, _NC_BYTE, {
        "long_name": "the parameters are physical",
        "flag_values": np.array([0, 1], dtype=np.int8),
        "flag_meanings": "not_physical physical",
        "comment": "0 where the parameters break the rules of "
                   "bikecore.parameters.validate; the speeds there are NaN"}))
    return dims, attrs, variables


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


def _assemble(out: Path, parts: Path, plan: _Plan, definition: Mapping[str, Any],
              force: bool) -> tuple[int, int]:
    """Write the output from the parts; return the physical and stable counts."""
    from bikecore.output import write_atomic

    counts = [0, 0]

    def write(handle: BinaryIO) -> None:
        dims, attrs, variables = _file_layout(plan, definition)
        nc = _NetCDF3(handle, dims, attrs, variables)
        if plan.samples is None:
            step = 1 << 20
            for name, start, stop, count in plan.axes:
                for i in range(0, count, step):
                    nc.write(name, i, grid_values(start, stop, count,
                                                  np.arange(i, min(i + step, count))))
        for k in range(plan.chunks):
            first, _ = plan.bounds(k)
            arrays = _load_chunk(parts, plan, k)
            for key in (*plan.sampled, *RESULTS):
                nc.write(key, first, arrays[key])
            nc.write("valid", first, arrays["valid"].astype(np.int8))
            counts[0] += int(arrays["valid"].sum())
            counts[1] += int(np.isfinite(arrays["stable_low"]).sum())

    write_atomic(out, write, force=force)
    return counts[0], counts[1]


# --------------------------------------------------------------------------
# Running the chunks


def _ignore_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _local_workers(workers: int | None, pending: int) -> int:
    if workers is None:
        try:
            cores = len(os.sched_getaffinity(0))
        except AttributeError:  # not on Linux
            cores = os.cpu_count() or 1
        workers = cores
    return max(1, min(workers, pending))


def _run_local(plan: _Plan, pending: list[int], workers: int,
               store: Callable[[int, dict], None], hook: Callable[[int], None]) -> None:
    if workers <= 1:
        for k in pending:
            store(k, compute_chunk(plan, k))
            hook(k)
        return
    import multiprocessing
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
    from concurrent.futures.process import BrokenProcessPool

    todo = iter(pending)
    running: dict[Any, int] = {}
    with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn"),
                             initializer=_ignore_sigint) as pool:
        try:
            for k in todo:
                running[pool.submit(compute_chunk, plan, k)] = k
                if len(running) >= 2 * workers:
                    break
            while running:
                done, _ = wait(running, return_when=FIRST_COMPLETED)
                for fut in sorted(done, key=lambda f: running[f]):
                    k = running.pop(fut)
                    store(k, fut.result())
                    hook(k)
                    nxt = next(todo, None)
                    if nxt is not None:
                        running[pool.submit(compute_chunk, plan, nxt)] = nxt
        except BaseException as err:
            # Keep what has been computed already, then stop.
            for fut, k in running.items():
                if fut.done() and not fut.cancelled() and fut.exception() is None:
                    store(k, fut.result())
            pool.shutdown(wait=False, cancel_futures=True)
            if isinstance(err, BrokenProcessPool):
                raise BikecoreError(
                    "a local worker process stopped before finishing its chunk "
                    "(the finished chunks are kept): workers are started with "
                    "'spawn', which imports the main script again, so a script "
                    "that calls sweep() must do so under "
                    "'if __name__ == \"__main__\":'; or compute in one process "
                    "with workers=1 (--workers 1)") from None
            raise


def _run_distributed(plan: _Plan, pending: list[int], scheduler: Any,
                     store: Callable[[int, dict], None],
                     hook: Callable[[int], None]) -> None:
    from distributed import Client, as_completed

    own = not isinstance(scheduler, Client)
    if own:
        try:
            client = Client(str(scheduler), set_as_default=False)
        except (OSError, TimeoutError, ValueError) as err:
            raise BikecoreError(
                f"cannot connect to the Dask scheduler at {str(scheduler)!r}: "
                f"{type(err).__name__}: {' '.join(str(err).split())}") from None
    else:
        client = scheduler
    try:
        tag = uuid.uuid4().hex[:8]
        keys = [f"bikecore-sweep-{tag}-chunk-{k:06d}" for k in pending]
        index = dict(zip(keys, pending))
        futures = client.map(compute_chunk, [plan] * len(pending), pending,
                             key=keys, pure=False)
        try:
            for fut, result in as_completed(futures, loop=client.loop,
                                           with_results=True):
                k = index[fut.key]
                store(k, result)
                fut.release()
                hook(k)
        except BaseException:
            client.cancel(futures)
            raise
    finally:
        if own:
            client.close()


def sweep(bike: Any, vary: Mapping[str, tuple[float, float, int]]
          | Iterable[tuple[str, tuple[float, float, int]]] | None = None, *,
          samples: int | None = None, seed: int = 0, out: PathLike,
          chunk_size: int = DEFAULT_CHUNK_SIZE, scheduler: Any = None,
          workers: int | None = None, progress: bool = True, force: bool = False,
          on_chunk: Callable[[int], None] | None = None) -> SweepResult:
    """Critical speeds over a grid of parameters or random draws, to NetCDF.

    Parameters
    ----------
    bike : str, os.PathLike or ParameterSet
        The bicycle (see :func:`bikecore.parameters.load`); the parameters not
        varied keep its values.
    vary : mapping or sequence of pairs, optional
        Parameter name -> ``(start, stop, count)``: ``count`` values from
        ``start`` to ``stop`` as ``numpy.linspace`` gives them, in the
        parameter's unit (:data:`bikecore.parameters.UNITS`). The grid is
        every combination; its dimensions are in this order.
    samples : int, optional
        Instead of a grid, this many random draws: every parameter with a
        positive uncertainty is drawn from a normal distribution with the
        bicycle's value as mean and the uncertainty as standard deviation.
    seed : int, optional
        Seed of the draws (default 0). Sample ``i`` depends only on the seed
        and ``i`` (see :data:`SAMPLE_BLOCK`).
    out : str or os.PathLike
        The NetCDF file to write (suffix ``.nc``). ``OUT.parts/`` beside it
        holds the finished chunks until the file is complete.
    chunk_size : int, optional
        Points per chunk (default :data:`DEFAULT_CHUNK_SIZE`). Memory grows
        with it; the results do not depend on it.
    scheduler : str or distributed.Client, optional
        The address of a Dask distributed scheduler (or a client) to compute
        the chunks on. The cluster's workers need bikecore installed.
    workers : int, optional
        Local processes (default: one per core, at most one per chunk; 1
        computes in this process). Not used with ``scheduler``.
    progress : bool, optional
        Show a progress bar on standard error when it is a terminal.
    force : bool, optional
        Replace an existing output file, and discard parts of a different
        sweep. Parts of the same sweep are used either way.
    on_chunk : callable, optional
        Called with the index of each chunk once it has been saved.

    Returns
    -------
    SweepResult

    Raises
    ------
    ParameterError, ParameterTypeError
        An unknown or repeated parameter, a range that is not finite, a count
        or sample number below 1, a range whose ends are not physical with
        the other parameters at the bicycle's values, samples of a bicycle
        without uncertainties, both ``vary`` and ``samples``.
    OutputExistsError
        ``out`` exists and ``force`` is false; or ``OUT.parts`` holds a
        different sweep (the message says how it differs).
    FileFormatError
        ``out`` does not end in ``.nc``, or a part is damaged.

    Notes
    -----
    Points where the parameters are not physical (other than at the range
    ends, which are checked first) have ``valid = 0`` and NaN speeds.
    """
    from bikecore.parameters import load

    t0 = time.perf_counter()
    pset = load(bike)
    plan, definition = _define(pset, vary, samples, seed, chunk_size)
    out = Path(out)
    if out.suffix.lower() != ".nc":
        raise FileFormatError(
            f"sweep output {str(out)!r} has suffix {out.suffix!r}: a sweep is "
            f"written as NetCDF, give a file ending in .nc")
    if scheduler is not None and workers is not None:
        raise ParameterError("give local workers or a Dask scheduler, not both")
    if workers is not None:
        workers = _check_int("workers", workers, 1)
    if not force and (out.exists() or out.is_symlink()):
        raise OutputExistsError(
            f"output file {out} exists already: pass force=True (--force on the "
            f"command line) to overwrite it")
    folder = out.parent if str(out.parent) else Path(".")
    if not folder.is_dir():
        raise OutputError(f"output file {out} cannot be written: folder {folder} "
                          f"does not exist")
    parts = _parts_dir(out)
    finished = _open_parts(parts, definition, force)
    pending = [k for k in range(plan.chunks) if k not in finished]

    from tqdm import tqdm

    done_points = sum(plan.bounds(k)[1] - plan.bounds(k)[0] for k in finished
                      if k < plan.chunks)
    bar = tqdm(total=plan.points, initial=done_points, unit="pt", unit_scale=True,
               desc=f"sweep {out.name}", file=sys.stderr, leave=False,
               disable=None if progress else True, dynamic_ncols=True)
    computed = [0]

    def store(k: int, arrays: dict) -> None:
        _save_chunk(parts, k, arrays)
        computed[0] += 1
        first, last = plan.bounds(k)
        bar.update(last - first)

    hook = on_chunk if on_chunk is not None else (lambda k: None)
    try:
        if pending and scheduler is not None:
            _run_distributed(plan, pending, scheduler, store, hook)
        elif pending:
            _run_local(plan, pending, _local_workers(workers, len(pending)), store, hook)
    finally:
        bar.close()
    physical, stable = _assemble(out, parts, plan, definition, force)
    shutil.rmtree(parts, ignore_errors=True)
    return SweepResult(path=out, points=plan.points, shape=plan.shape, dims=plan.dims,
                       chunks=plan.chunks, computed=computed[0],
                       resumed=plan.chunks - len(pending), physical=physical,
                       stable=stable, seconds=time.perf_counter() - t0)


# --------------------------------------------------------------------------
# Reading and plotting


def open_sweep(path: PathLike):
    """Open a sweep file as an ``xarray.Dataset`` (read lazily).

    Raises FileFormatError if the file is not a NetCDF file bikecore wrote.
    """
    import xarray as xr

    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(errno.ENOENT, os.strerror(errno.ENOENT), str(path))
    if not path.is_file():
        raise FileFormatError(f"sweep file {str(path)!r} is not a file")
    try:
        ds = xr.open_dataset(path, engine="scipy")
    except (ValueError, TypeError, OSError) as err:
        raise FileFormatError(
            f"sweep file {str(path)!r} cannot be read as NetCDF: "
            f"{' '.join(str(err).split())}") from None
    missing = [k for k in (*RESULTS, "valid") if k not in ds]
    if missing or ds.attrs.get("sweep") not in ("grid", "samples"):
        ds.close()
        raise FileFormatError(
            f"sweep file {str(path)!r} is not a bikecore sweep (it lacks "
            f"{', '.join(missing) or 'the sweep attribute'})")
    return ds


def _axis_label(ds, name: str) -> str:
    var = ds[name]
    return f"{var.attrs.get('long_name', name)} {name} [{var.attrs.get('units', '')}]"


_STABLE_FILL = "#d9ecd9"
_STABLE_EDGE = "#4f8f4f"
_NOT_PHYSICAL = "0.55"
_LINE_COLORS = {"weave": "black", "capsize": "#7f2704"}
_LINE_STYLES = {"weave": "solid", "capsize": "dashed"}


def _figure_1d(ds, name: str, title: str):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch

    fig = Figure(figsize=(7.0, 4.4), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    x = ds[name].values
    low, high = ds["stable_low"].values, ds["stable_high"].values
    weave, capsize = ds["weave"].values, ds["capsize"].values
    valid = ds["valid"].values.astype(bool)
    # Room for the self-stable band (curves far above it are cut off).
    has = np.isfinite(low)
    band = np.concatenate([low[has], high[has & np.isfinite(high)]])
    finite = np.concatenate([a[np.isfinite(a)] for a in (weave, capsize)])
    top = (1.25 * band.max() if band.size
           else 1.15 * np.percentile(finite, 95) if finite.size else 10.0)
    ax.fill_between(x, np.where(has, low, np.nan),
                    np.where(has, np.minimum(high, top), np.nan),
                    color=_STABLE_FILL, edgecolor="none", step=None)
    for key, values in (("weave", weave), ("capsize", capsize)):
        ax.plot(x, values, color=_LINE_COLORS[key], ls=_LINE_STYLES[key], lw=1.6,
                label=f"{key} speed")
    if (~valid).any():
        ax.fill_between(x, 0, 1, where=~valid, transform=ax.get_xaxis_transform(),
                        color=_NOT_PHYSICAL, alpha=0.5, lw=0)
    nominal = ds.attrs.get(f"nominal_{name}")
    if nominal is not None:
        ax.axvline(float(nominal), color="0.3", lw=0.8, ls=":")
        ax.annotate(str(ds.attrs.get("bike", "")), (float(nominal), 1.0),
                    xycoords=("data", "axes fraction"), xytext=(3, -12),
                    textcoords="offset points", fontsize=8, color="0.3")
    if x.size > 1:
        ax.set_xlim(x.min(), x.max())
    ax.set_ylim(0, top)
    ax.set_xlabel(_axis_label(ds, name))
    ax.set_ylabel("forward speed v [m/s]")
    handles, _ = ax.get_legend_handles_labels()
    handles.append(Patch(facecolor=_STABLE_FILL, label="self-stable"))
    if (~valid).any():
        handles.append(Patch(facecolor=_NOT_PHYSICAL, alpha=0.5, label="not physical"))
    ax.legend(handles=handles, loc="best", fontsize=9, framealpha=0.9)
    ax.set_title(title, fontsize=11)
    return fig


def _figure_2d(ds, xname: str, yname: str, title: str):
    from matplotlib import colormaps
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    from matplotlib.ticker import MaxNLocator

    fig = Figure(figsize=(7.6, 5.6), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    x, y = ds[xname].values, ds[yname].values

    def grid(key: str) -> NDArray:
        return ds[key].transpose(yname, xname).values

    low, high = grid("stable_low"), grid("stable_high")
    valid = grid("valid").astype(bool)
    width = high - low
    finite = width[np.isfinite(width)]
    unbounded = np.isfinite(low) & np.isinf(high)
    cmap = colormaps["YlGn"].with_extremes(over="#00441b")
    # No self-stable speeds: hatched; not physical: gray.
    none = valid & ~np.isfinite(low)
    if none.any():
        ax.contourf(x, y, none.astype(float), levels=[0.5, 1.5], colors="none",
                    hatches=["////"])
        ax.contour(x, y, none.astype(float), levels=[0.5], colors="0.5",
                   linewidths=0.6)
    if (~valid).any():
        ax.contourf(x, y, (~valid).astype(float), levels=[0.5, 1.5],
                    colors=[_NOT_PHYSICAL], alpha=0.8)
    if finite.size:
        wmax = float(finite.max())
        levels = np.asarray(MaxNLocator(10).tick_values(0.0, wmax if wmax > 0 else 1.0))
        levels = levels[levels >= 0]
        if levels[-1] < wmax:
            levels = np.append(levels, 2 * levels[-1] - levels[-2])
        z = np.where(unbounded, 2 * levels[-1] + 1, width)
        cf = ax.contourf(x, y, np.ma.masked_invalid(z), levels=levels, cmap=cmap,
                         extend="max" if unbounded.any() else "neither")
        cbar = fig.colorbar(cf, ax=ax, pad=0.02)
        cbar.set_label("width of the self-stable speed range [m/s]")
    # The weave and capsize speeds where they bound the self-stable range, at
    # the same round values, spanning most of it (a few extreme points near
    # its edge would otherwise take all the levels).
    stable = np.isfinite(low)
    lines = {key: np.ma.masked_invalid(np.where(stable, grid(key), np.nan))
             for key in ("weave", "capsize")}
    values = np.concatenate([z.compressed() for z in lines.values()])
    if values.size >= 4:
        lo, hi = np.percentile(values, [1, 99])
        lv = MaxNLocator(12).tick_values(lo, hi) if hi > lo else np.array([])
        lv = lv[(lv >= lo) & (lv <= hi)]
        for key, z in lines.items():
            if lv.size and z.count() >= 4:
                cs = ax.contour(x, y, z, levels=lv, colors=_LINE_COLORS[key],
                                linewidths=1.0, linestyles=_LINE_STYLES[key])
                ax.clabel(cs, fmt="%g", fontsize=8, inline=True)
    handles: list[Any] = [Line2D([], [], color=_LINE_COLORS[k], lw=1.0, ls=_LINE_STYLES[k],
                      label=f"{k} speed [m/s]") for k in ("weave", "capsize")]
    if unbounded.any():
        handles.append(Patch(facecolor="#00441b", label="stable at every higher speed"))
    if none.any():
        handles.append(Patch(facecolor="white", edgecolor="0.5", hatch="////",
                             label="no self-stable speeds"))
    if (~valid).any():
        handles.append(Patch(facecolor=_NOT_PHYSICAL, alpha=0.8, label="not physical"))
    nx, ny = ds.attrs.get(f"nominal_{xname}"), ds.attrs.get(f"nominal_{yname}")
    if nx is not None and ny is not None:
        ax.plot([float(nx)], [float(ny)], marker="*", ms=13, color="#d62728",
                markeredgecolor="white", markeredgewidth=0.8, ls="none", zorder=5)
        handles.append(Line2D([], [], marker="*", ms=11, color="#d62728", ls="none",
                              markeredgecolor="white",
                              label=str(ds.attrs.get("bike", "nominal"))))
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.12),
              ncol=min(len(handles), 3), fontsize=8.5, frameon=False)
    ax.set_xlabel(_axis_label(ds, xname))
    ax.set_ylabel(_axis_label(ds, yname))
    ax.set_title(title, fontsize=11)
    return fig


def _figure_samples(ds, title: str):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.0, 4.4), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    n = ds.sizes["sample"]
    weave = ds["weave"].values
    capsize = ds["capsize"].values
    stable = np.isfinite(ds["stable_low"].values)
    data = [a[np.isfinite(a)] for a in (weave, capsize)]
    allv = np.concatenate(data)
    bins: Any = np.histogram_bin_edges(allv, bins=60) if allv.size else 10
    for d, label, color in ((data[0], "weave speed", "#1f77b4"),
                            (data[1], "capsize speed", "#d62728")):
        if d.size:
            ax.hist(d, bins=bins, histtype="stepfilled", alpha=0.35, color=color)
            ax.hist(d, bins=bins, histtype="step", color=color, lw=1.2,
                    label=f"{label}: median {np.median(d):.3g} m/s, "
                          f"sd {np.std(d):.2g} m/s")
    ax.set_xlabel("forward speed v [m/s]")
    ax.set_ylabel("samples")
    ax.legend(fontsize=9, loc="upper right", title=f"self-stable range in "
              f"{stable.sum()} of {n} samples", title_fontsize=9)
    ax.set_title(title, fontsize=11)
    return fig


def sweep_figure(sweep_file: Any, at: Mapping[str, float] | None = None):
    """A figure of the self-stable speed range of a sweep.

    Parameters
    ----------
    sweep_file : str, os.PathLike or xarray.Dataset
        A file :func:`sweep` wrote, or the dataset read from it.
    at : mapping, optional
        For sweeps of more than two parameters: values of the others (the
        nearest grid values are taken).

    Returns
    -------
    matplotlib.figure.Figure
        Over two parameters: the width of the self-stable range (filled) with
        labelled contour lines of the weave (solid) and capsize (dashed)
        speeds; over one: the weave and capsize speeds with the self-stable
        band shaded; for samples: histograms of both speeds.
    """
    import xarray as xr

    ds = sweep_file if isinstance(sweep_file, xr.Dataset) else open_sweep(sweep_file)
    bike = ds.attrs.get("bike", "")
    if ds.attrs.get("sweep") == "samples":
        drawn = ", ".join(str(ds.attrs.get("sampled_parameters", "")).split())
        return _figure_samples(ds, f"{bike}: critical speeds of "
                               f"{ds.sizes['sample']} draws of {drawn}")
    dims = list(ds["stable_low"].dims)
    at = dict(at or {})
    unknown = [k for k in at if k not in dims]
    if unknown:
        raise ParameterError(
            f"--at {', '.join(unknown)}: the sweep varies {', '.join(dims)}")
    notes = []
    if at:
        ds = ds.sel(at, method="nearest")
        notes = [f"{k} = {float(ds[k]):.4g} {ds[k].attrs.get('units', '')}" for k in at]
    for d in list(ds["stable_low"].dims):
        if ds.sizes[d] == 1:
            notes.append(f"{d} = {float(ds[d][0]):.4g} {ds[d].attrs.get('units', '')}")
            ds = ds.isel({d: 0})
    dims = list(ds["stable_low"].dims)
    title = f"{bike}: self-stable speed range"
    if notes:
        title += " at " + ", ".join(notes)
    if len(dims) == 1:
        return _figure_1d(ds, dims[0], title)
    if len(dims) == 2:
        return _figure_2d(ds, dims[0], dims[1], title)
    if not dims:
        raise ParameterError("the sweep has a single point: there is nothing to plot")
    raise ParameterError(
        f"the sweep varies {len(dims)} parameters ({', '.join(dims)}): a figure "
        f"shows one or two; fix the others with --at NAME=VALUE")


# --------------------------------------------------------------------------
# Command line


def _cmd_sweep(args: argparse.Namespace) -> int:
    vary = [parse_vary(t) for t in args.vary or ()]
    try:
        result = sweep(args.bike, vary, samples=args.samples, seed=args.seed,
                       out=args.out, chunk_size=args.chunk_size,
                       scheduler=args.scheduler, workers=args.workers,
                       progress=not args.quiet, force=args.force)
    except KeyboardInterrupt:
        parts = _parts_dir(Path(args.out))
        print(f"bikecore sweep: interrupted: finished chunks are kept in {parts}; "
              f"run the same command again to resume", file=sys.stderr)
        return 130
    if args.json:
        print(json.dumps({
            "out": str(result.path), "points": result.points,
            "dims": dict(zip(result.dims, result.shape)), "chunks": result.chunks,
            "computed": result.computed, "resumed": result.resumed,
            "physical": result.physical, "stable": result.stable,
            "seconds": round(result.seconds, 3)}))
    else:
        grid = " x ".join(f"{d} {n}" for d, n in zip(result.dims, result.shape))
        resumed = f", {result.resumed} resumed" if result.resumed else ""
        unphysical = result.points - result.physical
        print(f"wrote {result.path}: {result.points} points ({grid}) in "
              f"{result.chunks} chunks ({result.computed} computed{resumed}) in "
              f"{result.seconds:.1f} s; self-stable at {result.stable}"
              + (f", not physical at {unphysical}" if unphysical else ""))
    return 0


def _parse_at(text: str) -> tuple[str, float]:
    name, eq, value = text.partition("=")
    try:
        if not eq:
            raise ValueError
        return name.strip(), float(value)
    except ValueError:
        raise ParameterError(f"--at {text!r}: give NAME=VALUE, e.g. mB=85") from None


def _cmd_sweep_plot(args: argparse.Namespace) -> int:
    from bikecore.plots import save

    at = dict(_parse_at(t) for t in args.at or ())
    if Path(args.out).exists() and not args.force:
        raise OutputExistsError(
            f"output file {args.out} exists already: pass --force to overwrite it")
    ds = open_sweep(args.file)
    try:
        fig = sweep_figure(ds, at=at)
    finally:
        ds.close()
    save(fig, args.out, force=args.force)
    print(f"wrote {args.out}")
    return 0


def add_parsers(subparsers: Any, parser_class: type[argparse.ArgumentParser] | None = None
                ) -> None:
    """Add the ``sweep`` and ``sweep-plot`` subcommands to ``subparsers``.

    ``subparsers`` is what ``ArgumentParser.add_subparsers`` returned;
    ``parser_class`` the class of the subcommand parsers (bikecore's
    one-line-error parser). Each sets ``func`` to a function of the parsed
    arguments that returns the exit status.
    """
    # add_parser takes no parser class: argparse keeps it on the subparsers
    # action, so set it there for these two and restore it afterwards.
    saved = getattr(subparsers, "_parser_class", None)
    if parser_class is not None:
        subparsers._parser_class = parser_class
    try:
        _add_parsers(subparsers)
    finally:
        if parser_class is not None:
            subparsers._parser_class = saved


def _add_parsers(subparsers: Any) -> None:
    text = ("critical speeds and self-stable range over a grid of parameters "
            "or random draws, to NetCDF")
    p = subparsers.add_parser(
        "sweep", help=text,
        description=text[0].upper() + text[1:] + ". Chunks are computed on local "
        "cores or a Dask cluster; finished chunks are kept in OUT.parts, so "
        "rerunning an interrupted sweep resumes it.")
    p.add_argument("bike", metavar="BIKE", help="shipped name or parameter file")
    p.add_argument("--vary", action="append", metavar="NAME=START:STOP:COUNT",
                   help="vary a parameter over COUNT values from START to STOP "
                   "(its unit, lam in rad); repeat for a grid")
    p.add_argument("--samples", type=int, metavar="N",
                   help="instead, N random draws from the parameter uncertainties")
    p.add_argument("--seed", type=int, default=0, help="seed of the draws (default 0)")
    p.add_argument("--out", required=True, metavar="FILE", help="NetCDF file to write (.nc)")
    p.add_argument("--chunk-size", type=int, default=DEFAULT_CHUNK_SIZE, metavar="N",
                   help=f"points per chunk (default {DEFAULT_CHUNK_SIZE})")
    p.add_argument("--workers", type=int, metavar="N",
                   help="local processes (default: one per core)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run the chunks on this Dask distributed scheduler, "
                   "e.g. tcp://host:8786")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--force", action="store_true",
                   help="overwrite FILE; discard parts of a different sweep")
    p.add_argument("--json", action="store_true", help="print a JSON summary")
    p.set_defaults(func=_cmd_sweep)

    text = "figure of the self-stable speed range of a sweep"
    p = subparsers.add_parser(
        "sweep-plot", help=text,
        description="Figure of a sweep file: over two parameters, the width of "
        "the self-stable speed range with weave and capsize speed contours; over "
        "one, the speeds with the self-stable band; for samples, histograms.")
    p.add_argument("file", metavar="FILE", help="a file bikecore sweep wrote")
    p.add_argument("--out", required=True, metavar="FIGURE",
                   help="figure to write (.png, .pdf or .svg)")
    p.add_argument("--at", action="append", metavar="NAME=VALUE",
                   help="for sweeps of more than two parameters: fix one at the "
                   "nearest grid value; repeat as needed")
    p.add_argument("--force", action="store_true", help="overwrite the figure")
    p.set_defaults(func=_cmd_sweep_plot)
