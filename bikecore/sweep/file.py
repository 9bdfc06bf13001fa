"""The sweep's NetCDF file: its variables and attributes, writing and opening it.

A sweep file is NetCDF-3 (64-bit offset), which ``xarray.open_dataset``
reads with scipy: the varied (or sampled) parameters as coordinates with
their long names and units from :mod:`bikecore.parameters.facts`, the
:data:`~bikecore.sweep.chunk.RESULTS` and ``valid`` per point, and global
attributes saying which bicycle, which model (Meijaard et al. 2007,
doi:10.1098/rspa.2007.1857) and which sweep. :func:`assemble` writes it
from the finished parts, chunk by chunk, into a temporary file moved into
place in one step; it carries no time stamp, so the same sweep gives the
same bytes. :func:`open_sweep` reads it back. See ``docs/sweeps.md``.
"""

from __future__ import annotations

import errno
import json
import os
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np

from bikecore.errors import FileFormatError
from bikecore.output import write_atomic
from bikecore.parameters import facts
from bikecore.parameters.facts import PARAMETERS
from bikecore.sweep.chunk import RESULTS
from bikecore.sweep.netcdf import NC_BYTE, NC_DOUBLE, NcVar, NetCDF3
from bikecore.sweep.plan import SAMPLE_BLOCK, SweepPlan, grid_values
from bikecore.sweep.resume import load_chunk, sweep_digest

PathLike = str | os.PathLike[str]

# Each result variable: "name [units]: long name", then its comment, indented.
_RESULT_TABLE = """
weave [m/s]: weave speed
    lowest speed at which the weave mode turns stable; NaN where there is none
    or the point is not physical
weave_frequency [rad/s]: weave frequency at the weave speed
    imaginary part of the weave eigenvalues at the weave speed; NaN where there
    is no weave speed
capsize [m/s]: capsize speed
    lowest speed above the weave speed at which the capsize mode turns unstable;
    NaN where there is none
stable_low [m/s]: lower end of the self-stable speed range
    the first speed interval in which every eigenvalue has a negative real part
    starts here; NaN where there is none
stable_high [m/s]: upper end of the self-stable speed range
    the first self-stable speed interval ends here; inf where it has no end, NaN
    where there is no interval
"""
_HEADING = re.compile(r"^(\w+) \[([^\]]*)\]: (.+)$")


def _result_attrs(table: str) -> dict[str, dict[str, str]]:
    """Parse :data:`_RESULT_TABLE`: name -> long_name, units, comment."""
    out: dict[str, dict[str, str]] = {}
    for line in table.strip().splitlines():
        heading = _HEADING.match(line)
        if heading:
            name, units, long_name = heading.groups()
            out[name] = {"long_name": long_name, "units": units, "comment": ""}
        else:
            attrs = out[next(reversed(out))]
            attrs["comment"] = f"{attrs['comment']} {line.strip()}".lstrip()
    return out


#: The attributes of each result variable: long_name, units, comment.
RESULT_ATTRS: Mapping[str, Mapping[str, str]] = _result_attrs(_RESULT_TABLE)

_VALID_ATTRS: dict[str, Any] = {
    "long_name": "the parameters are physical",
    "flag_values": np.array([0, 1], dtype=np.int8),
    "flag_meanings": "not_physical physical",
    "comment": "0 where the parameters break the rules of "
               "bikecore.parameters.validate; the speeds there are NaN"}

_MODEL = ("linearized Whipple bicycle of Meijaard, Papadopoulos, Ruina "
          "and Schwab (2007), doi:10.1098/rspa.2007.1857")


def _kind_attrs(plan: SweepPlan, bike: str) -> dict[str, Any]:
    """The attributes that say which kind of sweep it is: grid or samples."""
    varied = plan.varied
    if plan.samples is None:
        return {"title": f"critical speeds of {bike} over {', '.join(varied)}",
                "sweep": "grid", "varied_parameters": " ".join(varied)}
    return {
        "title": (f"critical speeds of {bike} at {plan.samples} "
                  f"random draws of {', '.join(varied)}"),
        "sweep": "samples",
        "sampled_parameters": " ".join(varied),
        "samples": np.int32(plan.samples),
        "seed": np.int32(plan.seed) if plan.seed < 2 ** 31 else str(plan.seed),
        "sampling": (
            f"normal, mean nominal_NAME, standard deviation uncertainty_NAME; "
            f"sample i from numpy.random.default_rng([seed, i // {SAMPLE_BLOCK}])"
            f".standard_normal(({SAMPLE_BLOCK}, {len(varied)}))[i % {SAMPLE_BLOCK}]"),
    }


def _global_attrs(plan: SweepPlan, definition: Mapping[str, Any]) -> dict[str, Any]:
    base = dict(zip(PARAMETERS, plan.base))
    kind = _kind_attrs(plan, definition["bike"])
    attrs: dict[str, Any] = {
        "title": kind.pop("title"),
        "Conventions": "CF-1.8",
        "bike": definition["bike"],
        "source": definition["source"],
        "model": _MODEL,
        "bikecore_version": definition["bikecore_version"],
        **kind,
    }
    varied = plan.varied
    for name in (n for n in PARAMETERS if n in varied):
        attrs[f"nominal_{name}"] = base[name]
        if plan.samples is not None:
            attrs[f"uncertainty_{name}"] = plan.sds[plan.sampled.index(name)]
    fixed = [n for n in PARAMETERS if n not in varied]
    for name in fixed:
        attrs[f"fixed_{name}"] = base[name]
    attrs["fixed_parameters"] = " ".join(fixed)
    attrs["sweep_definition"] = json.dumps(definition)
    return attrs


def _variables(plan: SweepPlan) -> list[NcVar]:
    variables = [
        NcVar(name, ("sample",) if plan.samples is not None else (name,), NC_DOUBLE,
              {"long_name": facts.LONG_NAMES[name], "units": facts.unit(name)})
        for name in plan.varied]
    variables += [NcVar(key, plan.dims, NC_DOUBLE, dict(RESULT_ATTRS[key]))
                  for key in RESULTS]
    variables.append(NcVar("valid", plan.dims, NC_BYTE, dict(_VALID_ATTRS)))
    return variables


def _write_axes(nc: NetCDF3, plan: SweepPlan) -> None:
    """Write the grid coordinates, a million values at a time."""
    step = 1 << 20
    for name, start, stop, count in plan.axes:
        for i in range(0, count, step):
            nc.write(name, i, grid_values(start, stop, count,
                                          np.arange(i, min(i + step, count))))


def assemble(out: Path, parts: Path, plan: SweepPlan, definition: Mapping[str, Any],
             force: bool) -> tuple[int, int]:
    """Write the output from the parts; return the physical and stable counts."""
    counts = [0, 0]
    digest = sweep_digest(definition)

    def write(handle: BinaryIO) -> None:
        nc = NetCDF3(handle, dict(zip(plan.dims, plan.shape)),
                     _global_attrs(plan, definition), _variables(plan))
        if plan.samples is None:
            _write_axes(nc, plan)
        for k in range(plan.chunks):
            first, _ = plan.bounds(k)
            arrays = load_chunk(parts, plan, k, digest)
            for key in (*plan.sampled, *RESULTS):
                nc.write(key, first, arrays[key])
            nc.write("valid", first, arrays["valid"].astype(np.int8))
            counts[0] += int(arrays["valid"].sum())
            counts[1] += int(np.isfinite(arrays["stable_low"]).sum())

    write_atomic(out, write, force=force)
    return counts[0], counts[1]


def open_sweep(path: PathLike) -> Any:
    """Open a sweep file as an ``xarray.Dataset`` (read lazily).

    Raises FileFormatError if the file is not a NetCDF file bikecore wrote.
    """
    import xarray as xr  # heavy (pandas): only to open a sweep's file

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


__all__ = ["open_sweep"]
