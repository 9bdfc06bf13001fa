"""Sweeps: values, the NetCDF file, resuming, samples, Dask, the command line."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import bikecore
from bikecore import sweep as S
from bikecore.cli import main
from bikecore.cli import sweep as cli_sweep
from bikecore.errors import (
    FileFormatError,
    OutputExistsError,
    ParameterError,
    ParameterTypeError,
)
from bikecore.parameters import load, validate
from bikecore.parameters.rules import physical_mask
from bikecore.speeds import critical_speeds_batch
from bikecore.sweep import local as sweep_local

DATA = Path(__file__).parents[1] / "data"
GRID = {"lam": (0.1, 0.6, 13), "c": (0.0, 0.2, 11)}  # 143 points


def run_sweep(tmp_path, name="out.nc", vary=GRID, **kw):
    kw.setdefault("chunk_size", 20)
    kw.setdefault("workers", 1)
    kw.setdefault("progress", False)
    return S.sweep(kw.pop("bike", "benchmark"), vary, out=tmp_path / name, **kw)


def points_of(ds, names):
    """The (n, 26) parameter matrix of every grid point, in C order."""
    base = load("benchmark").vector()
    grids = np.meshgrid(*(ds[n].values for n in names), indexing="ij")
    P = np.tile(base, (grids[0].size, 1))
    for n, g in zip(names, grids):
        P[:, bikecore.PARAMETERS.index(n)] = g.ravel()
    return P


# --------------------------------------------------------------------------
# Building blocks


@pytest.mark.parametrize("start, stop, count", [
    (0.1, 0.6, 13), (0.0, 1.0, 1), (2.5, 2.5, 4), (1.0, -3.0, 7),
    (-0.05, 0.25, 2500), (1e-300, 3e-300, 5)])
def test_grid_values_equal_linspace(start, stop, count):
    idx = np.arange(count)
    np.testing.assert_array_equal(S.grid_values(start, stop, count, idx),
                                  np.linspace(start, stop, count))


def test_physical_mask_agrees_with_validate():
    rng = np.random.default_rng(7)
    base = load("benchmark").vector()
    P = np.tile(base, (3000, 1))
    for row in P:  # change one to three parameters by up to about 200 %
        cols = rng.choice(26, rng.integers(1, 4), replace=False)
        row[cols] *= rng.normal(1, 0.8, len(cols))
    P[::7, bikecore.PARAMETERS.index("lam")] = rng.uniform(-2, 2, len(P[::7]))
    P[5, 0] = np.nan
    ix, iy = bikecore.PARAMETERS.index("IRxx"), bikecore.PARAMETERS.index("IRyy")
    P[10, iy] = 2 * P[10, ix]  # on the edge of the triangle inequality: allowed
    P[11, iy] = 2 * P[11, ix] * (1 + 1e-9)  # beyond it
    mask = physical_mask(P)
    expected = []
    for row in P:
        try:
            validate(dict(zip(bikecore.PARAMETERS, row)))
            expected.append(True)
        except ParameterError:
            expected.append(False)
    assert mask.tolist() == expected
    assert 100 < mask.sum() < len(P) - 100  # both kinds are exercised


def test_parse_vary():
    assert S.parse_vary("lam=0.1:0.5:5") == ("lam", (0.1, 0.5, 5))
    for bad in ("lam", "lam=1:2", "=1:2:3", "lam=a:2:3", "lam=1:2:x", "lam=1:2:3.5"):
        with pytest.raises(ParameterError, match="--vary"):
            S.parse_vary(bad)


# --------------------------------------------------------------------------
# Values and the file


def test_values_equal_critical_speeds_batch(tmp_path):
    r = run_sweep(tmp_path)
    assert (r.points, r.shape, r.dims, r.chunks) == (143, (13, 11), ("lam", "c"), 8)
    with xr.open_dataset(r.path) as ds:
        expected = critical_speeds_batch(points_of(ds, ["lam", "c"]))
        for key in S.RESULTS:
            np.testing.assert_array_equal(ds[key].values.ravel(), expected[key])
        assert ds["valid"].values.all()
        assert r.stable == int(np.isfinite(ds["stable_low"]).sum()) > 0
    assert not (tmp_path / "out.nc.parts").exists()


def test_file_has_coordinates_units_and_attributes(tmp_path):
    r = run_sweep(tmp_path, vary={"lam": (0.1, 0.6, 5), "mB": (60, 100, 3),
                                  "IFyy": (0.2, 0.28, 2)})
    with xr.open_dataset(r.path) as ds:  # the default engine finds it
        assert dict(ds.sizes) == {"lam": 5, "mB": 3, "IFyy": 2}
        assert list(ds.coords) == ["lam", "mB", "IFyy"]
        np.testing.assert_array_equal(ds["mB"], np.linspace(60, 100, 3))
        assert ds["lam"].attrs == {"long_name": "steer axis tilt", "units": "rad"}
        assert ds["mB"].attrs["units"] == "kg"
        assert ds["IFyy"].attrs["units"] == "kg m^2"
        for key in S.RESULTS:
            assert ds[key].dims == ("lam", "mB", "IFyy")
            assert ds[key].dtype == np.float64
            assert ds[key].attrs["units"] in ("m/s", "rad/s")
            assert ds[key].attrs["long_name"]
        assert ds["weave"].attrs["long_name"] == "weave speed"
        a = ds.attrs
        assert a["bike"] == "benchmark" and "Meijaard" in a["source"]
        assert a["bikecore_version"] == bikecore.__version__
        assert a["sweep"] == "grid" and a["varied_parameters"] == "lam mB IFyy"
        assert a["fixed_w"] == 1.02 and a["fixed_g"] == 9.81 and "fixed_lam" not in a
        assert a["nominal_mB"] == 85.0
        assert json.loads(a["sweep_definition"])["vary"][1] == ["mB", 60.0, 100.0, 3]
        assert ds["stable_low"].sel(lam=0.35, mB=80.0, IFyy=0.28).item() > 0


def test_file_reads_the_same_with_scipy_and_through_xarray_writer(tmp_path):
    from scipy.io import netcdf_file

    r = run_sweep(tmp_path)
    with xr.open_dataset(r.path) as ds:
        ds.load()
    f = netcdf_file(r.path, "r", mmap=False)
    try:
        assert f.version_byte == 2
        np.testing.assert_array_equal(f.variables["capsize"].data, ds["capsize"].values)
        assert f.variables["capsize"].units == b"m/s"
    finally:
        f.close()
    again = tmp_path / "again.nc"
    ds.to_netcdf(again, engine="scipy", format="NETCDF3_64BIT")
    with xr.open_dataset(again) as back:
        xr.testing.assert_identical(back, ds)


def test_unphysical_points_are_flagged(tmp_path):
    # Each range's ends are physical with the others at the benchmark's
    # values, but the corners IBzz = 1.5, |IBxz| = 5 make the rear frame's
    # tensor indefinite, far beyond measurement noise. (Breaks of its
    # triangle inequality are tolerated: IByy can always restore it.)
    r = run_sweep(tmp_path, vary={"IBxz": (-5.0, 5.0, 15), "IBzz": (1.5, 4.0, 14)})
    with xr.open_dataset(r.path) as ds:
        valid = ds["valid"].values.astype(bool)
        assert 0 < (~valid).sum() == r.points - r.physical
        for key in S.RESULTS:
            assert np.isnan(ds[key].values[~valid]).all()
        P = points_of(ds, ["IBxz", "IBzz"])
        for row, ok in zip(P, valid.ravel()):
            if not ok:
                with pytest.raises(ParameterError):
                    validate(dict(zip(bikecore.PARAMETERS, row)))
        expected = critical_speeds_batch(P[valid.ravel()])
        np.testing.assert_array_equal(ds["weave"].values[valid], expected["weave"])


# --------------------------------------------------------------------------
# Resuming


class Stop(Exception):
    pass


def test_resume_computes_only_missing_chunks_and_gives_the_same_file(tmp_path):
    whole = run_sweep(tmp_path, "whole.nc")

    seen: list[int] = []

    def stop_after_3(k):
        seen.append(k)
        if len(seen) == 3:
            raise Stop

    with pytest.raises(Stop):
        run_sweep(tmp_path, "part.nc", on_chunk=stop_after_3)
    parts = tmp_path / "part.nc.parts"
    assert not (tmp_path / "part.nc").exists()
    assert sorted(p.name for p in parts.glob("chunk-*.npz")) == [
        f"chunk-{k:06d}.npz" for k in seen]
    assert (parts / "manifest.json").is_file()

    again: list[int] = []
    r = run_sweep(tmp_path, "part.nc", on_chunk=again.append)
    assert sorted(again) == sorted(set(range(whole.chunks)) - set(seen))
    assert (r.computed, r.resumed) == (whole.chunks - 3, 3)
    assert (tmp_path / "part.nc").read_bytes() == (tmp_path / "whole.nc").read_bytes()
    assert not parts.exists()


def test_changed_definition_refuses_to_resume(tmp_path):
    def stop(k):
        raise Stop

    with pytest.raises(Stop):
        run_sweep(tmp_path, on_chunk=stop)
    changed = {"lam": (0.1, 0.6, 14), "c": (0.0, 0.2, 11)}
    with pytest.raises(OutputExistsError, match=r"different sweep.*vary") as err:
        run_sweep(tmp_path, vary=changed)
    assert "out.nc.parts" in str(err.value) and "\n" not in str(err.value)
    with pytest.raises(OutputExistsError, match="chunk_size"):
        run_sweep(tmp_path, chunk_size=21)
    with pytest.raises(OutputExistsError, match="parameters mB"):
        run_sweep(tmp_path, bike=load("benchmark").with_values(mB=86.0))
    assert (tmp_path / "out.nc.parts" / "chunk-000000.npz").exists()
    r = run_sweep(tmp_path, vary=changed, force=True)  # starts over
    assert (r.computed, r.resumed) == (r.chunks, 0)


def test_damaged_part_is_reported(tmp_path):
    def stop(k):
        raise Stop

    with pytest.raises(Stop):
        run_sweep(tmp_path, on_chunk=stop)
    (tmp_path / "out.nc.parts" / "chunk-000000.npz").write_bytes(b"not a zip")
    with pytest.raises(FileFormatError, match="chunk-000000.npz is damaged"):
        run_sweep(tmp_path)


def test_existing_output_is_kept_without_force(tmp_path):
    out = tmp_path / "out.nc"
    out.write_bytes(b"keep me")
    with pytest.raises(OutputExistsError, match="force"):
        run_sweep(tmp_path)
    assert out.read_bytes() == b"keep me"
    assert not (tmp_path / "out.nc.parts").exists()
    run_sweep(tmp_path, force=True)
    with xr.open_dataset(out) as ds:
        assert "weave" in ds


# --------------------------------------------------------------------------
# Samples


def test_samples_are_reproducible_and_independent_of_chunk_size(tmp_path):
    bike = DATA / "example.toml"
    a = run_sweep(tmp_path, "a.nc", vary=None, bike=bike, samples=3000, seed=5,
                  chunk_size=700)
    b = run_sweep(tmp_path, "b.nc", vary=None, bike=bike, samples=3000, seed=5,
                  chunk_size=700)
    assert a.path.read_bytes() == b.path.read_bytes()
    c = run_sweep(tmp_path, "c.nc", vary=None, bike=bike, samples=2000, seed=5,
                  chunk_size=3000)
    d = run_sweep(tmp_path, "d.nc", vary=None, bike=bike, samples=3000, seed=6)
    pset = load(bike)
    with xr.open_dataset(a.path) as A, xr.open_dataset(c.path) as C, \
            xr.open_dataset(d.path) as D:
        assert dict(A.sizes) == {"sample": 3000}
        assert A.attrs["sweep"] == "samples"
        assert A.attrs["sampled_parameters"] == "c lam mB"
        assert A.attrs["seed"] == 5 and A.attrs["samples"] == 3000
        assert A.attrs["uncertainty_mB"] == 0.5 and A.attrs["nominal_mB"] == 90.0
        assert A["mB"].attrs["units"] == "kg"
        # The first 2000 draws do not depend on the count or the chunk size.
        xr.testing.assert_identical(A.isel(sample=slice(0, 2000)).drop_attrs(),
                                    C.drop_attrs())
        assert not np.array_equal(A["c"].values, D["c"].values)
        for name in ("c", "lam", "mB"):
            x = A[name].values
            sd = pset.uncertainties[name]
            assert abs(x.mean() - pset.values[name]) < 4 * sd / math.sqrt(3000)
            assert abs(x.std() / pset.uncertainties[name] - 1) < 0.1
        # The speeds are those of the drawn parameters.
        P = np.tile(pset.vector(), (3000, 1))
        for name in ("c", "lam", "mB"):
            P[:, bikecore.PARAMETERS.index(name)] = A[name].values
        expected = critical_speeds_batch(P)
        for key in S.RESULTS:
            np.testing.assert_array_equal(A[key].values, expected[key])


def test_samples_need_uncertainties(tmp_path):
    with pytest.raises(ParameterError, match="no parameter uncertainties"):
        run_sweep(tmp_path, vary=None, samples=10)
    with pytest.raises(ParameterError, match="not both"):
        run_sweep(tmp_path, bike=DATA / "example.toml", samples=10)


# --------------------------------------------------------------------------
# Where the chunks run


def test_local_processes_give_the_same_file(tmp_path):
    one = run_sweep(tmp_path, "one.nc")
    two = run_sweep(tmp_path, "two.nc", workers=2)
    assert two.path.read_bytes() == one.path.read_bytes()


def test_dask_cluster_gives_the_same_file(tmp_path):
    distributed = pytest.importorskip("distributed")

    local = run_sweep(tmp_path, "local.nc")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        remote = run_sweep(tmp_path, "dask.nc", workers=None,
                           scheduler=cluster.scheduler_address)
        assert remote.computed == remote.chunks
        with distributed.Client(cluster) as client:  # a client works too
            again = run_sweep(tmp_path, "client.nc", workers=None, scheduler=client)
    assert remote.path.read_bytes() == local.path.read_bytes()
    assert again.path.read_bytes() == local.path.read_bytes()


# --------------------------------------------------------------------------
# Input errors


@pytest.mark.parametrize("vary, error, match", [
    ({"lamda": (0.1, 0.5, 3)}, ParameterError,
     r"unknown parameter 'lamda' \(did you mean 'lam'\?\): allowed names are w, c, lam"),
    ({"lam": (0.1, 0.5, 0)}, ParameterError, "count must be >= 1"),
    ({"lam": (0.1, 0.5, 2.0)}, ParameterTypeError, "whole number"),
    ({"lam": (0.1, math.inf, 3)}, ParameterError, "stop must be finite"),
    ({"lam": (0.1, 1.6, 3)}, ParameterError, "stop is not physical.*steer axis tilt"),
    ({"mB": (-1.0, 5.0, 3)}, ParameterError, "start is not physical.*mass must be positive"),
    ({}, ParameterError, "nothing to sweep"),
    ({"lam": (0.1, 0.5, 50_000), "c": (0, 0.1, 50_000)}, ParameterError, "at most"),
])
def test_bad_definitions(tmp_path, vary, error, match):
    with pytest.raises(error, match=match):
        run_sweep(tmp_path, vary=vary)
    assert list(tmp_path.iterdir()) == []


def test_unknown_keyword_option_is_a_type_error(tmp_path):
    with pytest.raises(TypeError, match="unexpected keyword argument 'chunksize'"):
        run_sweep(tmp_path, chunksize=10)
    assert list(tmp_path.iterdir()) == []


def test_options_are_one_frozen_object():
    opts = S.SweepOptions.from_keywords({"samples": 10, "workers": 1})
    assert (opts.samples, opts.seed, opts.workers) == (10, 0, 1)
    assert opts.chunk_size == S.DEFAULT_CHUNK_SIZE
    with pytest.raises(AttributeError):
        opts.seed = 3


def test_long_names_and_units_are_the_parameter_facts(tmp_path):
    from bikecore.parameters import facts

    r = run_sweep(tmp_path, vary={"IBxz": (0.0, 1.0, 3)})
    with xr.open_dataset(r.path, engine="scipy") as ds:
        assert ds["IBxz"].attrs == {"long_name": facts.LONG_NAMES["IBxz"],
                                    "units": facts.unit("IBxz")}


def test_bad_output_suffix(tmp_path):
    with pytest.raises(FileFormatError, match=r"\.nc"):
        run_sweep(tmp_path, "out.png")


# --------------------------------------------------------------------------
# Figures


def test_figures(tmp_path):
    from matplotlib.figure import Figure

    from bikecore.plots import sweep_figure

    two = run_sweep(tmp_path, "two.nc")
    one = run_sweep(tmp_path, "one.nc", vary={"c": (0.0, 0.2, 30)})
    three = run_sweep(tmp_path, "three.nc", vary={"lam": (0.2, 0.4, 4), "c": (0.05, 0.1, 3),
                                                  "mB": (80, 90, 2)})
    samples = run_sweep(tmp_path, "s.nc", vary=None, bike=DATA / "example.toml",
                        samples=200)
    for path, at in ((two.path, None), (one.path, None), (samples.path, None),
                     (three.path, {"mB": 88.0})):
        fig = sweep_figure(path, at=at)
        assert isinstance(fig, Figure)
    assert "mB = 90 kg" in fig.axes[0].get_title()
    with pytest.raises(ParameterError, match="--at"):
        sweep_figure(three.path)


def test_figures_draw_into_given_axes(tmp_path):
    from bikecore.plots import new_axes, sweep_figure

    one = run_sweep(tmp_path, "one.nc", vary={"c": (0.0, 0.2, 30)})
    fig, ax = new_axes(None, (4.0, 3.0))
    assert sweep_figure(one.path, ax=ax) is fig
    assert len(fig.axes) == 1 and ax.get_xlabel() == "trail c [m]"


def cli(argv, capsys):
    """Run the ``bikecore`` command line; return its exit status and output."""
    try:
        code = main(argv)
    except SystemExit as exit_:  # argparse's errors
        code = exit_.code
    out, err = capsys.readouterr()
    return code, out, err


def test_cli_sweep_and_plot(tmp_path, capsys):
    out = tmp_path / "s.nc"
    code, stdout, _ = cli(["sweep", "benchmark", "--vary", "lam=0.1:0.6:9", "--vary",
                           "c=0:0.2:7", "--out", str(out), "--chunk-size", "10",
                           "--workers", "1", "--quiet", "--json"], capsys)
    assert code == 0
    obj = json.loads(stdout)
    assert obj["points"] == 63 and obj["dims"] == {"lam": 9, "c": 7}
    assert obj["chunks"] == 7 and obj["computed"] == 7
    png = tmp_path / "s.png"
    code, stdout, _ = cli(["sweep-plot", str(out), "--out", str(png)], capsys)
    assert (code, stdout) == (0, f"wrote {png}\n")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    code, _, err = cli(["sweep-plot", str(out), "--out", str(png)], capsys)
    assert code == 2 and err.count("\n") == 1 and "--force" in err
    assert cli(["sweep-plot", str(out), "--out", str(png), "--force"], capsys)[0] == 0


@pytest.mark.parametrize("args, match", [
    (["--vary", "lamda=0.1:0.5:3"], "unknown parameter 'lamda'"),
    (["--vary", "lam=0.1:0.5"], "NAME=START:STOP:COUNT"),
    (["--vary", "lam=0.1:0.5:0"], "count must be >= 1"),
    (["--vary", "lam=0.5:x:3"], "must be numbers"),
    (["--vary", "lam=0.1:0.5:3", "--vary", "lam=0.1:0.2:3"], "varied twice"),
    (["--samples", "5"], "no parameter uncertainties"),
    (["--vary", "lam=0.1:0.5:3", "--samples", "abc"], "invalid int value"),
    (["--vary", "lam=0.1:0.5:3", "--chunk-size", "0"], "chunk size 0 must be >= 1"),
])
def test_cli_errors_are_one_line_with_status_2(tmp_path, capsys, args, match):
    code, stdout, err = cli(["sweep", "benchmark", "--out", str(tmp_path / "x.nc"),
                             "--quiet", *args], capsys)
    assert code == 2 and stdout == ""
    assert err.count("\n") == 1 and match in err, err
    assert list(tmp_path.iterdir()) == []


def test_cli_existing_output(tmp_path, capsys):
    out = tmp_path / "x.nc"
    out.write_text("old")
    argv = ["sweep", "benchmark", "--vary", "lam=0.1:0.5:3", "--out", str(out),
            "--quiet", "--workers", "1"]
    code, _, err = cli(argv, capsys)
    assert code == 2 and err.count("\n") == 1 and "exists" in err and "--force" in err
    assert out.read_text() == "old"
    assert cli([*argv, "--force"], capsys)[0] == 0


def test_cli_sweep_plot_of_a_file_that_is_not_a_sweep(tmp_path, capsys):
    bad = tmp_path / "bad.nc"
    bad.write_text("hello")
    code, _, err = cli(["sweep-plot", str(bad), "--out", str(tmp_path / "x.png")], capsys)
    assert code == 2 and err.count("\n") == 1 and "bad.nc" in err
    code, _, err = cli(["sweep-plot", str(tmp_path / "none.nc"), "--out",
                        str(tmp_path / "x.png")], capsys)
    assert code == 2 and err.count("\n") == 1


def test_cli_interrupt_keeps_chunks_and_rerun_resumes(tmp_path, capsys, monkeypatch):
    real = S.compute_chunk
    calls = []

    def interrupted(plan, k):
        calls.append(k)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(plan, k)

    # The local runner computes in this process with --workers 1.
    monkeypatch.setattr(sweep_local, "compute_chunk", interrupted)
    out = tmp_path / "s.nc"
    argv = ["sweep", "benchmark", "--vary", "lam=0.1:0.6:9", "--out", str(out),
            "--chunk-size", "2", "--workers", "1", "--quiet"]
    code, _, err = cli(argv, capsys)
    assert code == 130 and "s.nc.parts" in err and "resume" in err
    assert len(list((tmp_path / "s.nc.parts").glob("chunk-*.npz"))) == 2
    monkeypatch.setattr(sweep_local, "compute_chunk", real)
    code, stdout, _ = cli(argv, capsys)
    assert code == 0 and "3 computed, 2 resumed" in stdout


def test_add_parsers_uses_the_subparsers_parser_class(capsys):
    from bikecore.cli import Parser

    parser = Parser(prog="bikecore")
    sub = parser.add_subparsers(dest="command", parser_class=Parser)
    cli_sweep.add_parsers(sub)
    args = parser.parse_args(["sweep-plot", "s.nc", "--out", "s.png"])
    assert args.func is not None and args.at is None
    with pytest.raises(SystemExit) as exit_:
        parser.parse_args(["sweep", "benchmark"])
    assert exit_.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--out" in err


def test_points_that_overflow_are_not_physical(tmp_path):
    """A trail of 1e308 m breaks the rule of scale: a range ending there is refused."""
    out = tmp_path / "huge.nc"
    with pytest.raises(ParameterError, match=r"the stop is not physical: parameter c = "
                                             r"1e\+308: a length must lie within 100"):
        S.sweep("benchmark", vary={"c": (0.0, 1e308, 3)}, out=out, workers=1)
    assert not out.exists()
