"""The sweep figure: its colour scale, the --at warning, and its legend.

The colour scale's limits are checked against numpy's percentiles of the
widths; the legend against the artists drawn on the map (each entry carries
the gid of what it explains, and that artist must have drawn something).
"""

from __future__ import annotations

import numpy as np
import pytest

from bikecore import plots
from bikecore.cli import main
from bikecore.plots import sweep as S
from bikecore.sweep import open_sweep, sweep


def _sweep(tmp_path, vary, name="s.nc"):
    return sweep("benchmark", vary, out=tmp_path / name, chunk_size=400, workers=1,
                 progress=False).path


@pytest.fixture(scope="module")
def huge(tmp_path_factory):
    """A sweep whose widths reach hundreds of m/s at small IFyy (and are unbounded)."""
    path = _sweep(tmp_path_factory.mktemp("huge"), {"IFyy": (0.002, 0.28, 30),
                                                   "c": (0.01, 0.2, 25)})
    ds = open_sweep(path)
    ds.load()
    ds.close()
    return ds


@pytest.fixture(scope="module")
def three(tmp_path_factory):
    return _sweep(tmp_path_factory.mktemp("three"), {
        "c": (0.0, 0.2, 5), "lam": (0.2, 0.5, 4), "mB": (40.0, 120.0, 3)})


# --------------------------------------------------------------------------
# The colour scale


def test_scale_of_widths_with_outliers_shows_the_typical_ones():
    rng = np.random.default_rng(1)
    typical = rng.uniform(0.5, 5.0, 990)
    widths = np.concatenate([typical, [300.0, 800.0, 95.0] + [60.0] * 7, [np.inf, np.nan]])
    scale = S.width_scale(widths)
    finite = widths[np.isfinite(widths)]
    p95 = np.percentile(finite, 95)
    assert p95 <= scale.top < 1.5 * p95  # not stretched by the ten outliers
    assert scale.levels[0] == 0.0 and np.all(np.diff(scale.levels) > 0)
    assert scale.clipped == np.count_nonzero(finite > scale.top) >= 10
    assert scale.widest == 800.0


def test_scale_without_outliers_covers_every_width():
    widths = np.linspace(0.2, 4.7, 500)
    scale = S.width_scale(np.append(widths, np.inf))
    assert scale.clipped == 0 and 4.7 <= scale.top < 5.5
    assert S.width_scale([np.nan, np.inf]) is None


def _colorbar(fig):
    (cbar,) = [a for a in fig.axes[0].collections if getattr(a, "colorbar", None)]
    return cbar.colorbar


def test_map_with_huge_widths_is_clipped_and_says_so(huge):
    fig = S.figure_2d(huge, ("IFyy", "c"), "t")
    width = (huge["stable_high"] - huge["stable_low"]).values
    finite = width[np.isfinite(width)]
    assert finite.max() > 10 * np.percentile(finite, 95)  # the data have outliers
    cbar = _colorbar(fig)
    top = cbar.boundaries[-2] if cbar.extend == "max" else cbar.boundaries[-1]
    assert cbar.extend == "max"
    assert np.percentile(finite, 95) <= top < 1.5 * np.percentile(finite, 95)
    clipped = np.count_nonzero(finite > top)
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert (f"wider than {top:g} m/s: {clipped} points, up to {finite.max():.3g} m/s"
            in labels)
    assert "stable at every higher speed" in labels


# --------------------------------------------------------------------------
# --at


def _cli(argv, capsys):
    try:
        code = main(argv)
    except SystemExit as exit_:
        code = exit_.code
    out, err = capsys.readouterr()
    return code, out, err


def test_at_warns_when_it_snaps_to_a_grid_value(tmp_path, capsys, three):
    png = tmp_path / "f.png"
    code, out, err = _cli(["sweep-plot", str(three), "--at", "mB=85", "--out", str(png)],
                          capsys)
    assert code == 0 and out == f"wrote {png}\n"
    assert err == ("bikecore sweep-plot: warning: --at mB=85: the sweep has no mB = 85 kg; "
                   "using the nearest grid value mB = 80 kg\n")
    code, out, err = _cli(["sweep-plot", str(three), "--at", "mB=120", "--at", "lam=0.3",
                           "--out", str(png), "--force"], capsys)
    assert code == 0 and err == ""  # grid values: no warning
    code, _, err = _cli(["sweep-plot", str(three), "--at", "mB=1e3", "--at", "c=0.04",
                         "--out", str(png), "--force"], capsys)
    assert code == 0
    assert err.splitlines() == [
        "bikecore sweep-plot: warning: --at mB=1000: the sweep has no mB = 1000 kg; "
        "using the nearest grid value mB = 120 kg",
        "bikecore sweep-plot: warning: --at c=0.04: the sweep has no c = 0.04 m; "
        "using the nearest grid value c = 0.05 m"]


def test_at_of_an_unknown_parameter_is_one_error_line(tmp_path, capsys, three):
    code, _, err = _cli(["sweep-plot", str(three), "--at", "mH=3", "--out",
                         str(tmp_path / "f.png")], capsys)
    assert code == 2 and err.count("\n") == 1 and "--at mH" in err


# --------------------------------------------------------------------------
# The legend draws only what is on the map


def _gid(label):
    """The gid of the artist a legend label explains (legends copy their handles)."""
    if label.endswith(" speed [m/s]"):
        return label.removesuffix(" [m/s]")
    if label.startswith("wider than "):
        return "wider"
    if label in ("no self-stable speeds", "not physical", "stable at every higher speed"):
        return label
    assert label == "benchmark", label
    return "nominal"


def _entries(fig):
    legend = fig.axes[0].get_legend()
    if legend is None:
        return {}
    return {_gid(t.get_text()): t.get_text() for t in legend.get_texts()}


def _drawn_gids(ax):
    """Gids of the map's artists that drew something."""
    out = set()
    for artist in [*ax.collections, *ax.get_lines()]:
        gid = artist.get_gid()
        paths = artist.get_paths() if hasattr(artist, "get_paths") else [artist.get_path()]
        if gid and any(len(p.vertices) for p in paths):
            out.add(gid)
    return out


def _categories(ds, dims):
    """What the data hold, found with numpy: the categories a map must show."""
    low, high = ds["stable_low"].values, ds["stable_high"].values
    valid = ds["valid"].values.astype(bool)
    out = {"weave speed", "capsize speed"} if np.isfinite(low).sum() >= 4 else set()
    if (valid & ~np.isfinite(low)).any():
        out.add("no self-stable speeds")
    if (~valid).any():
        out.add("not physical")
    if (np.isfinite(low) & np.isinf(high)).any():
        out.add("stable at every higher speed")
    scale = S.width_scale(high - low)
    if scale is not None and scale.clipped:
        out.add("wider")
    if all(float(ds[n].min()) <= ds.attrs[f"nominal_{n}"] <= float(ds[n].max())
           for n in dims):
        out.add("nominal")
    return out


@pytest.mark.parametrize("vary", [
    {"c": (-0.02, 0.2, 12), "mB": (20.0, 150.0, 11)},   # no self-stable corner
    {"c": (0.1, 0.2, 8), "lam": (0.3, 0.5, 7)},          # stable everywhere, no star
    {"lam": (-0.2, 0.1, 6), "c": (-0.1, -0.05, 5)},      # nothing stable at all
])
def test_legend_entries_are_the_categories_drawn(tmp_path, vary):
    ds = open_sweep(_sweep(tmp_path, vary))
    dims = tuple(vary)
    fig = S.figure_2d(ds, dims, "t")
    entries = _entries(fig)
    assert set(entries) <= _drawn_gids(fig.axes[0])  # nothing the map does not draw
    assert set(entries) == _categories(ds, dims)
    ds.close()


def test_legend_of_huge_widths(huge):
    fig = S.figure_2d(huge, ("IFyy", "c"), "t")
    entries = _entries(fig)
    assert set(entries) - {"wider"} <= _drawn_gids(fig.axes[0])
    assert set(entries) == _categories(huge, ("IFyy", "c"))


@pytest.mark.parametrize("trail", [(-0.1, -0.05, 6), (-0.1, 0.1, 9), (0.05, 0.1, 4)])
def test_one_parameter_legend_lists_what_is_drawn(tmp_path, trail):
    ds = open_sweep(_sweep(tmp_path, {"c": trail}))
    fig = plots.sweep_figure(ds)
    legend = fig.axes[0].get_legend()
    texts = set() if legend is None else {t.get_text() for t in legend.get_texts()}
    expected = {f"{key} speed" for key in ("weave", "capsize")
                if np.isfinite(ds[key].values).any()}
    if np.isfinite(ds["stable_low"].values).any():
        expected.add("self-stable")
    assert texts == expected
    drawn = {line.get_label() for line in fig.axes[0].get_lines()}
    assert texts - {"self-stable"} <= drawn
    ds.close()
