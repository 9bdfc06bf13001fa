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
threads or, given ``scheduler``, on a Dask distributed cluster; both run
the same function on the same chunks, so the files are identical. Each
finished chunk is kept in ``OUT.parts/`` beside the output until the whole
file has been written, so an interrupted sweep is resumed by running it
again. Parameters are generated per chunk and the output is written chunk by
chunk, so the memory a sweep needs is set by its chunk size, not by its
number of points. :func:`bikecore.plots.sweep_figure`
draws the self-stable speed range over one or two varied parameters. See
``docs/sweeps.md``.

The package, one idea per module: :mod:`~bikecore.sweep.plan` (what is
swept, checked), :func:`~bikecore.parameters.rules.physical_mask` (which points are physical),
:mod:`~bikecore.sweep.chunk` (computing one chunk),
:mod:`~bikecore.sweep.local` and :mod:`~bikecore.sweep.cluster` (running the
chunks locally or on Dask), :mod:`~bikecore.sweep.resume` (the parts
folder), :mod:`~bikecore.sweep.netcdf` (the NetCDF-3 writer),
:mod:`~bikecore.sweep.file` (the sweep's file) and
:mod:`~bikecore.sweep.run` (:func:`sweep` itself). The command line is in
:mod:`bikecore.cli.sweep`.
"""

from __future__ import annotations

from bikecore.sweep.chunk import RESULTS, compute_chunk
from bikecore.sweep.file import open_sweep
from bikecore.sweep.plan import (
    DEFAULT_CHUNK_SIZE,
    MAX_POINTS,
    SweepPlan,
    grid_values,
    parse_vary,
)
from bikecore.sweep.run import SweepOptions, SweepResult, sweep

__all__ = [
    "sweep", "SweepResult", "SweepOptions", "SweepPlan", "parse_vary", "grid_values",
    "compute_chunk", "open_sweep", "RESULTS", "DEFAULT_CHUNK_SIZE", "MAX_POINTS",
]
