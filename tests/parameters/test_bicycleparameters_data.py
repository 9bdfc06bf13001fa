"""Every bicycle of BicycleParameters' data reads, and agrees with BicycleParameters.

BicycleParameters 1.5.2 (a test dependency) ships measured bicycles as
``<Bike>Benchmark.txt`` files (printed rounded to their uncertainty) and
YAML parameter sets among its tests. For each, bikecore's canonical
matrices must agree with BicycleParameters' own reading and
``benchmark_par_to_canonical`` to 1e-12, and its critical speeds with a
dense eigenvalue scan. None is refused; the three that break a triangle
inequality through IByy or IHyy (which do not enter the linearized
equations) warn and say so. bikecore's shipped copies of the
full-precision files agree with the printed ones.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
import yaml
from scans import check_against_scan

import bikecore
from bikecore.errors import ParameterError, PhysicalSenseWarning
from bikecore.parameters import load, read_parameter_file

bicycleparameters = pytest.importorskip("bicycleparameters")
from bicycleparameters import io as bp_io  # noqa: E402
from bicycleparameters.bicycle import benchmark_par_to_canonical  # noqa: E402

PACKAGE = Path(bicycleparameters.__file__).parent
TEXT_FILES = sorted((PACKAGE / "app-data" / "bicycles").glob("*/Parameters/*Benchmark.txt"))
YAML_FILES = sorted((PACKAGE / "tests" / "parameter_sets").glob("benchmark-*.yml"))

#: The published sets that break a rule of rigid bodies, and the moment that
#: alone would repair it.
WARNS = {"Browser": "IByy", "Yellow": "IHyy", "Yellowrev": "IHyy", "benchmark-browser": "IByy"}

#: Designed (not measured) sets among BicycleParameters' test fixtures, the
#: results of optimizations, whose rear wheels no rigid body has:
#: IRyy = 0.078 > 2 IRxx = 0.0314, and IRyy = 13.125 > 2 IRxx = 6.5624.
NOT_RIGID = {"benchmark-realizedopttwo": "the rear wheel's principal moments",
             "benchmark-extendedoptc": "the rear wheel's principal moments"}

#: Shipped in bikecore: name -> BicycleParameters' bicycle.
SHIPPED = {"browser": "Browser", "browserins": "Browserins", "crescendo": "Crescendo",
           "fisher": "Fisher", "pista": "Pista", "rigid": "Rigid", "silver": "Silver",
           "yellow": "Yellow", "yellowrev": "Yellowrev"}


def _nominal(values: dict) -> dict[str, float]:
    return {k: float(getattr(v, "nominal_value", v)) for k, v in values.items()}


def _read(path: Path):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        pset = read_parameter_file(path)
    notes = [str(w.message) for w in caught if issubclass(w.category, PhysicalSenseWarning)]
    return pset, notes


def _agree(pset, par: dict[str, float]) -> None:
    theirs = benchmark_par_to_canonical(par)
    ours = bikecore.canonical_matrices(pset)
    for a, b in zip(ours, theirs):
        np.testing.assert_allclose(a, np.asarray(b, dtype=float), rtol=1e-12, atol=1e-12)
    hopf, real = check_against_scan(pset.vector())
    assert hopf + real >= 1  # every one of them weaves or capsizes somewhere


def _expect_warnings(stem: str, pset, notes: list[str]) -> None:
    key = stem.removesuffix("Benchmark")
    if key in WARNS:
        assert len(notes) == len(pset.warnings) == 1, notes
        assert f"{WARNS[key]} does not enter the linearized equations" in notes[0]
        assert "break the triangle inequality" in notes[0]
    else:
        assert notes == [] and pset.warnings == ()


def test_the_data_is_there():
    names = {p.parent.parent.name for p in TEXT_FILES}
    assert {"Benchmark", "Browser", "Browserins", "Crescendo", "Fisher", "Pista", "Rigid",
            "Silver", "Yellow", "Yellowrev"} <= names
    assert len(YAML_FILES) >= 5


@pytest.mark.parametrize("path", TEXT_FILES, ids=[p.parent.parent.name for p in TEXT_FILES])
def test_every_text_file_reads_and_agrees(path):
    pset, notes = _read(path)
    _expect_warnings(path.stem, pset, notes)
    _agree(pset, _nominal(bp_io.load_parameter_text_file(str(path))))
    # The uncertainties are BicycleParameters' too.
    for name, value in bp_io.load_parameter_text_file(str(path)).items():
        if name in pset.uncertainties:
            assert pset.uncertainties[name] == pytest.approx(float(value.std_dev), abs=1e-15)


@pytest.mark.parametrize("path", YAML_FILES, ids=[p.stem for p in YAML_FILES])
def test_every_benchmark_yaml_set_reads_and_agrees(path):
    if path.stem in NOT_RIGID:
        with pytest.raises(ParameterError, match=NOT_RIGID[path.stem]):
            read_parameter_file(path)
        return
    pset, notes = _read(path)
    _expect_warnings(path.stem, pset, notes)
    doc = yaml.safe_load(path.read_text())
    theirs = doc.get("values", doc)  # flat, or BicycleParameters' parameter-set layout
    _agree(pset, _nominal({k: v for k, v in theirs.items() if k in bikecore.PARAMETERS}))


def _decimals(text: str) -> int:
    return len(text.split(".")[1]) if "." in text else 0


@pytest.mark.parametrize("name", sorted(SHIPPED))
def test_shipped_copies_round_to_the_printed_files(name):
    bike = SHIPPED[name]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PhysicalSenseWarning)
        pset = load(name)
    assert pset.name == name and "BicycleParameters 1.5.2" in pset.source
    printed = PACKAGE / "app-data" / "bicycles" / bike / "Parameters" / f"{bike}Benchmark.txt"
    for line in printed.read_text().splitlines():
        key, value = (part.strip() for part in line.split("="))
        if key not in bikecore.PARAMETERS:  # extras such as IRzz
            continue
        nominal = value.partition("+/-")[0]
        # The printed files are rounded to their uncertainty, and in a few
        # places were estimated again (Crescendo's mB: 9.18 here, 9.1
        # printed): each printed number lies within its rounding and two
        # standard deviations of the shipped one.
        half_step = 0.5 * 10.0 ** -_decimals(nominal)
        allowed = half_step * (1 + 1e-9) + 2 * pset.uncertainties.get(key, 0.0) + 1e-12
        assert abs(pset.values[key] - float(nominal)) <= allowed, key
    check_against_scan(pset.vector())
    assert bool(pset.warnings) == (bike in WARNS)


@pytest.mark.parametrize("name", ["browser", "yellow", "yellowrev"])
def test_strict_refuses_the_published_breaks(name):
    with pytest.raises(ParameterError, match=rf"shipped bicycle '{name}': .*triangle inequality"
                                             r".*\(refused: strict checking\)"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", PhysicalSenseWarning)
            load(name, strict=True)
