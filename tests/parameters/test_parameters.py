"""Parameter sets: validation messages, file formats, writing, shipped names.

Fixtures under ``tests/data/`` are small made-up bicycles written in the real
formats: bikecore's TOML (``example.toml``), BicycleParameters'
``<Bike>Benchmark.txt`` text files (``ExampleBenchmark.txt``,
``SplitforkBenchmark.txt``) and its YAML parameter sets
(``benchmark-example.yml`` in the current layout, ``benchmark-flat.yml`` in
the older flat one, ``principal-example.yml`` in another parameterization).
"""

from __future__ import annotations

import dataclasses
import math
import os
import re
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from strategies import bicycles

import bikecore
from bikecore import parameters as bp
from bikecore.errors import (
    BikecoreError,
    FileFormatError,
    OutputError,
    OutputExistsError,
    ParameterError,
    ParameterTypeError,
    PhysicalSenseWarning,
)
from bikecore.parameters.formats import toml, txt, yaml

DATA = Path(__file__).parents[1] / "data"
NAMES = ", ".join(bikecore.PARAMETERS)
FUZZ = settings(max_examples=150, deadline=None, suppress_health_check=[
    HealthCheck.function_scoped_fixture, HealthCheck.too_slow])


def exact(message: str) -> str:
    """A ``match`` pattern for exactly ``message``."""
    return "^" + re.escape(message) + "$"


EXAMPLE = {
    "w": 1.12, "c": 0.07, "lam": 0.35, "g": 9.81, "rR": 0.34, "mR": 3.2,
    "IRxx": 0.09, "IRyy": 0.15, "xB": 0.32, "zB": -1.0, "mB": 90.0,
    "IBxx": 10.0, "IByy": 12.0, "IBzz": 3.0, "IBxz": -1.5, "xH": 0.87,
    "zH": -0.75, "mH": 3.5, "IHxx": 0.25, "IHyy": 0.24, "IHzz": 0.09,
    "IHxz": -0.07, "rF": 0.345, "mF": 2.1, "IFxx": 0.085, "IFyy": 0.15,
}


# --------------------------------------------------------------------------
# validate: a catalogue of bad inputs and their exact messages

def _without(name):
    def change(p):
        p = dict(p)
        del p[name]
        return p
    return change


CATALOGUE = [
    # masses, radii, wheelbase, gravity
    ({"mB": -3.0}, ParameterError,
     "parameter mB = -3.0: the rear frame's mass must be positive (kg)"),
    ({"mB": 0}, ParameterError,
     "parameter mB = 0.0: the rear frame's mass must be positive (kg)"),
    ({"mR": -2}, ParameterError,
     "parameter mR = -2.0: a mass must not be negative (kg)"),
    ({"mH": -4.0}, ParameterError,
     "parameter mH = -4.0: a mass must not be negative (kg)"),
    ({"mF": -1e-300}, ParameterError,
     "parameter mF = -1e-300: a mass must not be negative (kg)"),
    ({"rR": 0.0}, ParameterError,
     "parameters rR = 0.0, IRyy = 0.12: the rear wheel has zero radius and a spin "
     "moment; a wheel of zero radius (a skate) must have IRyy = 0, its spin angular "
     "momentum IRyy/rR per unit speed being undefined otherwise"),
    ({"rF": -0.35}, ParameterError,
     "parameter rF = -0.35: a wheel radius must not be negative (m)"),
    ({"w": 0.0}, ParameterError,
     "parameter w = 0.0: the wheelbase must be positive (m)"),
    ({"g": -9.81}, ParameterError,
     "parameter g = -9.81: gravity must be positive (m/s**2; z points down)"),
    # steer axis tilt
    ({"lam": math.pi / 2}, ParameterError,
     "parameter lam = 1.5707963267948966 rad (90 deg): the steer axis tilt "
     "must lie strictly between -pi/2 and pi/2 rad (-90 and 90 deg)"),
    ({"lam": -2.0}, ParameterError,
     "parameter lam = -2.0 rad (-114.592 deg): the steer axis tilt must lie "
     "strictly between -pi/2 and pi/2 rad (-90 and 90 deg)"),
    # mass centres
    ({"zB": 0.0}, ParameterError,
     "parameter zB = 0.0: the rear frame's mass centre must be above the "
     "ground, zB < 0 (m; z points down)"),
    ({"zH": 0.2}, ParameterError,
     "parameter zH = 0.2: the front assembly's mass centre must be above the "
     "ground, zH < 0 (m; z points down)"),
    # wheels
    ({"IRxx": -0.0603}, ParameterError,
     "parameter IRxx = -0.0603: a moment of inertia must not be negative (kg m**2)"),
    ({"IFyy": -0.28}, ParameterError,
     "parameter IFyy = -0.28: a moment of inertia must not be negative (kg m**2)"),
    ({"IRyy": 0.2}, ParameterError,
     "parameters IRxx = 0.0603, IRyy = 0.2: the rear wheel's principal "
     "moments IRxx, IRyy and IRzz = IRxx must satisfy the triangle "
     "inequality, which requires IRyy <= 2 IRxx (kg m**2)"),
    ({"IFyy": 0.3}, ParameterError,
     "parameters IFxx = 0.1405, IFyy = 0.3: the front wheel's principal "
     "moments IFxx, IFyy and IFzz = IFxx must satisfy the triangle "
     "inequality, which requires IFyy <= 2 IFxx (kg m**2)"),
    # rear frame and front assembly
    ({"IBzz": -2.8}, ParameterError,
     "parameter IBzz = -2.8: a moment of inertia must not be negative (kg m**2)"),
    ({"IBxz": 6.0}, ParameterError,
     "parameters IBxx = 9.2, IBzz = 2.8, IBxz = 6.0: the rear frame's "
     "inertia tensor is not positive semi-definite, IBxx IBzz - IBxz**2 = "
     "-10.24 must not be negative (kg**2 m**4)"),
    ({"IHxz": 0.02592}, ParameterError,
     "parameters IHxx = 0.05892, IHzz = 0.00708, IHxz = 0.02592: the front "
     "assembly's inertia tensor is not positive semi-definite, IHxx IHzz - "
     "IHxz**2 = -0.000254693 must not be negative (kg**2 m**4)"),
    ({"IByy": 20.0}, ParameterError,
     "parameters IBxx = 9.2, IByy = 20.0, IBzz = 2.8, IBxz = 2.4: the rear "
     "frame's principal moments of inertia 20, 10 and 2 break the triangle "
     "inequality: 20 exceeds the sum of the other two, 12 (kg m**2)"),
    ({"IHyy": 0.01}, ParameterError,
     "parameters IHxx = 0.05892, IHyy = 0.01, IHzz = 0.00708, IHxz = "
     "-0.00756: the front assembly's principal moments of inertia 0.06, "
     "0.01 and 0.006 break the triangle inequality: 0.06 exceeds the sum of "
     "the other two, 0.016 (kg m**2)"),
    # non-finite values
    ({"c": math.nan}, ParameterError,
     "parameter c = nan: it must be a finite number"),
    ({"xB": -math.inf}, ParameterError,
     "parameter xB = -inf: it must be a finite number"),
    ({"w": 10 ** 400}, ParameterError,
     "parameter w = <integer of 1329 bits> is beyond double precision: it must be a "
     "finite number within +-1.798e+308 (m)"),
    # wrong types
    ({"c": "0.08"}, ParameterTypeError,
     "parameter c = '0.08' is a str: it must be a real number (m)"),
    ({"c": True}, ParameterTypeError,
     "parameter c = True is a bool: it must be a real number (m)"),
    ({"IBxx": None}, ParameterTypeError,
     "parameter IBxx = None is a NoneType: it must be a real number (kg m**2)"),
    ({"c": 1 + 0j}, ParameterTypeError,
     "parameter c = (1+0j) is a complex: it must be a real number (m)"),
    ({"lam": [0.3]}, ParameterTypeError,
     "parameter lam = [0.3] is a list: it must be a real number (rad)"),
    # names
    ({"trail": 0.08}, ParameterError,
     f"unknown parameter name 'trail': allowed names are {NAMES}"),
    ({"Ibxx": 9.2}, ParameterError,
     f"unknown parameter name 'Ibxx' (did you mean 'IBxx'?): allowed names "
     f"are {NAMES}"),
    ({"lamda": 0.3, "mass": 1.0}, ParameterError,
     f"unknown parameter names 'lamda' (did you mean 'lam'?), 'mass': "
     f"allowed names are {NAMES}"),
    ({3: 1.0}, ParameterTypeError,
     f"parameter name 3 is a int: names are strings, one of {NAMES}"),
    (_without("rF"), ParameterError,
     f"parameter set lacks rF: all of {NAMES} are required"),
]


@pytest.mark.parametrize("change, error, message", CATALOGUE,
                         ids=[m[:40] for _, _, m in CATALOGUE])
def test_validate_catalogue(benchmark, change, error, message):
    bad = change(benchmark) if callable(change) else {**benchmark, **change}
    before = dict(bad)
    # Strict: every broken rule is an error with the rule's own message (the
    # tolerances of measured moments are tested in test_tolerance.py).
    with pytest.raises(error, match=exact(message)):
        bp.validate(bad, strict=True)
    assert bad.keys() == before.keys()  # the input is not changed
    # A ParameterSet says the same.
    with pytest.raises(error, match=exact(message)):
        bp.ParameterSet(bad, strict=True)


def test_numpy_bool_is_not_a_number(benchmark):
    # numpy 1 calls the type bool_, numpy 2 bool.
    with pytest.raises(ParameterTypeError, match=r"^parameter mB = True is a "
                       r"bool_?: it must be a real number \(kg\)$"):
        bp.validate(dict(benchmark, mB=np.bool_(True)))


def test_validate_not_a_mapping():
    with pytest.raises(ParameterTypeError, match=exact(
            f"parameter set [1, 2] is a list: give a mapping from the names "
            f"{NAMES} to values")):
        bp.validate([1, 2])


def test_validate_returns_floats_in_order(benchmark):
    shuffled = dict(reversed(list(benchmark.items())))
    shuffled["mB"] = 85  # an int
    shuffled["c"] = np.float32(0.5)
    out = bp.validate(shuffled)
    assert tuple(out) == bikecore.PARAMETERS
    assert all(type(v) is float for v in out.values())
    assert out["mB"] == 85.0 and shuffled["mB"] == 85


def test_errors_are_value_and_type_errors(benchmark):
    with pytest.raises(ValueError):
        bp.validate(dict(benchmark, mB=-1.0))
    with pytest.raises(TypeError):
        bp.validate(dict(benchmark, mB="1"))


def test_triangle_inequality_boundary_and_tolerance(benchmark):
    # A flat plate: Iyy = Ixx + Izz exactly is allowed ...
    plate = dict(benchmark, IBxx=3.0, IBzz=5.0, IBxz=0.0, IByy=8.0)
    assert bp.validate(plate)["IByy"] == 8.0
    # ... within a relative 1e-12 ...
    bp.validate(dict(plate, IByy=8.0 * (1 + 1e-13)))
    # ... and no further (strictly; otherwise it is a warning, since IByy
    # does not enter the linearized equations).
    with pytest.raises(ParameterError, match="break the triangle inequality"):
        bp.validate(dict(plate, IByy=8.0 * (1 + 1e-9)), strict=True)
    with pytest.warns(PhysicalSenseWarning, match="IByy does not enter"):
        bp.validate(dict(plate, IByy=8.0 * (1 + 1e-9)))
    # A wheel as a thin ring: IRyy = 2 IRxx is allowed.
    bp.validate(dict(benchmark, IRyy=2 * benchmark["IRxx"]))


@settings(max_examples=100, deadline=None)
@given(bicycles())
def test_plausible_bicycles_are_valid(p):
    assert bp.validate(p) == p


@FUZZ
@given(st.dictionaries(
    st.one_of(st.sampled_from(bikecore.PARAMETERS), st.text(max_size=5),
              st.integers()),
    st.one_of(st.floats(), st.integers(), st.text(max_size=5), st.none(),
              st.booleans(), st.lists(st.floats(), max_size=2)),
    max_size=30))
def test_validate_fuzz_raises_only_bikecore_errors(changes):
    p = {**bikecore.benchmark_parameters(), **changes}
    try:
        bp.validate(p)
    except BikecoreError as err:
        assert str(err)


# --------------------------------------------------------------------------
# ParameterSet


def test_parameter_set_basics(benchmark):
    values = dict(benchmark)
    ps = bp.ParameterSet(values, {"c": 0.01}, "benchmark", "Table 1")
    np.testing.assert_array_equal(ps.vector(),
                                  bikecore.parameter_vector(benchmark))
    assert ps.vector() is not ps.vector()
    unc = ps.uncertainty_vector()
    assert unc[bikecore.PARAMETERS.index("c")] == 0.01
    assert np.isnan(unc[0])
    assert tuple(ps.values) == bikecore.PARAMETERS
    values["w"] = 5.0  # the set holds its own copy
    assert ps.values["w"] == 1.02
    with pytest.raises(TypeError):
        ps.values["w"] = 2.0  # type: ignore[index]
    with pytest.raises(dataclasses.FrozenInstanceError):
        ps.name = "other"  # type: ignore[misc]
    same = bp.ParameterSet(benchmark, {"c": 0.01}, "benchmark", "Table 1")
    assert same == ps and hash(same) == hash(ps)
    assert bp.ParameterSet(benchmark) != ps
    np.testing.assert_array_equal(
        bikecore.canonical_matrices(ps.vector()).M,
        bikecore.canonical_matrices(benchmark).M)


def test_with_values(benchmark):
    ps = bp.ParameterSet(benchmark, {"c": 0.01, "w": 0.002}, "b", "s")
    changed = ps.with_values(c=0.1, mB=80)
    assert changed.values["c"] == 0.1 and changed.values["mB"] == 80.0
    assert dict(changed.uncertainties) == {"w": 0.002}  # c's is dropped
    assert (changed.name, changed.source) == ("b", "s")
    assert ps.values["c"] == 0.08 and ps.uncertainties["c"] == 0.01
    with pytest.raises(ParameterError, match=exact(
            "parameter mB = -1.0: the rear frame's mass must be positive (kg)")):
        ps.with_values(mB=-1.0)
    with pytest.raises(ParameterError, match=r"unknown parameter name 'trail'"):
        ps.with_values(trail=0.1)


@pytest.mark.parametrize("kwargs, error, message", [
    ({"uncertainties": {"c": -0.01}}, ParameterError,
     "uncertainty of c = -0.01: a standard deviation must be finite and "
     "non-negative (m)"),
    ({"uncertainties": {"mB": math.inf}}, ParameterError,
     "uncertainty of mB = inf: a standard deviation must be finite and "
     "non-negative (kg)"),
    ({"uncertainties": {"c": "0.01"}}, ParameterTypeError,
     "uncertainty of c = '0.01' is a str: it must be a real number (m)"),
    ({"uncertainties": {"trial": 0.01}}, ParameterError,
     f"uncertainty of unknown parameter 'trial': allowed names are {NAMES}"),
    ({"uncertainties": [0.01]}, ParameterTypeError,
     "uncertainties [0.01] are a list: give a mapping from parameter names "
     "to standard deviations"),
    ({"name": 3}, ParameterTypeError,
     "parameter set name 3 is a int: it must be a string"),
    ({"source": None}, ParameterTypeError,
     "parameter set source None is a NoneType: it must be a string"),
    ({"extras": {"v": "fast"}}, ParameterTypeError,
     "extra entry v = 'fast' is a str: it must be a real number"),
    ({"extras": {"c": 0.1}}, ParameterError,
     "extra entry c is a benchmark parameter: give it with the parameters, "
     "not as an extra"),
])
def test_parameter_set_field_errors(benchmark, kwargs, error, message):
    with pytest.raises(error, match=exact(message)):
        bp.ParameterSet(benchmark, **kwargs)


# --------------------------------------------------------------------------
# Reading the formats


def test_read_toml_fixture():
    ps = toml.read(DATA / "example.toml")
    assert dict(ps.values) == EXAMPLE
    assert dict(ps.uncertainties) == {"c": 0.002, "lam": 0.003, "mB": 0.5}
    assert (ps.name, ps.source) == ("example", "bikecore test fixture")
    assert bp.read_parameter_file(str(DATA / "example.toml")) == ps


def test_read_bicycleparameters_txt():
    ps = txt.read(DATA / "ExampleBenchmark.txt")
    assert dict(ps.values) == EXAMPLE
    assert ps.uncertainties["IBxx"] == 0.1
    assert ps.uncertainties["zH"] == 0.003
    assert len(ps.uncertainties) == 26
    assert ps.name == "Example"
    assert ps.source == "BicycleParameters benchmark file ExampleBenchmark.txt"
    assert not ps.extras


def test_read_bicycleparameters_txt_extras_and_averages():
    ps = bp.read_parameter_file(DATA / "SplitforkBenchmark.txt")
    assert ps.values["c"] == pytest.approx(0.07)  # mean of 0.065, 0.075
    assert dict(ps.uncertainties) == {"w": 0.002, "rR": 0.0001}
    assert ps.values["mB"] == 20.0  # a trailing comment is ignored
    assert ps.extras["IRzz"] == 0.07 and ps.extras["yB"] == 0.0
    assert ps.extras["mG"] == 3.0 and ps.extras["ISxz"] == -0.037
    assert ps.name == "Splitfork"


def test_txt_average_of_uncertain_values(tmp_path):
    text = (DATA / "ExampleBenchmark.txt").read_text().replace(
        "c = 0.07+/-0.002", "c = 0.06+/-0.003, 0.08 +/- 0.004")
    path = tmp_path / "AvgBenchmark.txt"
    path.write_text(text)
    ps = txt.read(path)
    assert ps.values["c"] == pytest.approx(0.07)
    assert ps.uncertainties["c"] == pytest.approx(0.0025)  # sqrt(9+16)/2 e-3


def test_read_bicycleparameters_yaml_layouts():
    new = bp.read_parameter_file(DATA / "benchmark-example.yml")
    assert dict(new.values) == EXAMPLE
    assert new.name == "example"
    assert new.source.startswith("A made-up city bicycle with a rider, for")
    assert dict(new.extras) == {"v": 4.5}
    flat = yaml.read(DATA / "benchmark-flat.yml")
    assert dict(flat.values) == EXAMPLE
    assert flat.name == "benchmark-flat"
    assert dict(flat.extras) == {"IFzz": 0.085, "IRzz": 0.09, "v": 3.0,
                                 "yB": 0.0, "yH": 0.0}


def test_yaml_suffix_yaml_and_uncertainty_strings(tmp_path):
    text = (DATA / "benchmark-example.yml").read_text()
    text = text.replace("c: 0.07", "c: 0.07+/-0.002").replace(
        "g: 9.81", "g: 981e-2")
    text += "uncertainties:\n  mB: 0.5\n"
    path = tmp_path / "set.YAML"
    path.write_text(text)
    ps = bp.read_parameter_file(path)
    assert ps.values["c"] == 0.07 and ps.values["g"] == 9.81
    assert dict(ps.uncertainties) == {"mB": 0.5, "c": 0.002}


def test_three_formats_agree():
    sets = [bp.read_parameter_file(DATA / name) for name in (
        "example.toml", "ExampleBenchmark.txt", "benchmark-example.yml",
        "benchmark-flat.yml")]
    for ps in sets[1:]:
        np.testing.assert_array_equal(ps.vector(), sets[0].vector())


# Each case: file name, content, error class, message (``{path}`` is the
# file's path).
FILE_CASES = [
    # TOML
    ("a.toml", b"name = \"x\"\n[parameters]\nw = [1.0,\n", FileFormatError,
     "{path}: invalid TOML: Invalid value (at end of document, line 3)"),
    ("a.toml", b"[parameters]\nw = 1.0\nc = tru\n", FileFormatError,
     "{path}: invalid TOML: Invalid value (at line 3, column 5)"),
    ("a.toml", b"[parameters]\nw = 1.0\nc = 2\nw = 3.0\n", FileFormatError,
     "{path}: invalid TOML: key w is defined twice in table [parameters], "
     "on lines 2 and 4 (Cannot overwrite a value (at line 4, column 8))"),
    ("a.toml", b"[parameters]\nw = 1.0\n[parameters]\nc = 1.0\n",
     FileFormatError,
     "{path}: invalid TOML: Cannot declare ('parameters',) twice (at line 3, "
     "column 12): a key or table is defined twice"),
    ("a.toml", b"", FileFormatError,
     "{path}: the file is empty: expected a [parameters] table of benchmark "
     "parameters"),
    ("a.toml", b"  \n\n", FileFormatError,
     "{path}: the file is empty: expected a [parameters] table of benchmark "
     "parameters"),
    ("a.toml", b"name = \"caf\xe9\"\n", FileFormatError,
     "{path}, line 1: the file is not UTF-8 text (byte 0xe9 cannot be "
     "decoded): save it as UTF-8"),
    ("a.toml", b"[paramters]\nw = 1.0\n", FileFormatError,
     "{path}: unknown top-level key 'paramters' (did you mean "
     "'parameters'?): a bikecore parameter file has a [parameters] table and "
     "optional name, source, [uncertainties] and [extras]"),
    ("a.toml", b"name = \"x\"\n", FileFormatError,
     f"{{path}}: there is no [parameters] table: list the benchmark "
     f"parameters {NAMES} under [parameters]"),
    ("a.toml", b"parameters = 3\n", FileFormatError,
     "{path}: parameters = 3 is a int: it must be a table, [parameters]"),
    ("a.toml", b"name = 3\n[parameters]\n", FileFormatError,
     "{path}: name = 3 is a int: it must be a string"),
    # BicycleParameters text
    ("ABenchmark.txt", b"c = 0.08\nc 0.08\n", FileFormatError,
     "{path}, line 2: 'c 0.08' has no '=': expected 'name = value' or "
     "'name = value+/-uncertainty'"),
    ("ABenchmark.txt", b"# comment\n\n2c = 0.08\n", FileFormatError,
     "{path}, line 3: '2c' is not a parameter name: expected 'name = value' "
     "or 'name = value+/-uncertainty'"),
    ("ABenchmark.txt", b"c = 0.08+/-x\n", FileFormatError,
     "{path}, line 1: value '0.08+/-x' of c is not a number: expected 'name = "
     "value' or 'name = value+/-uncertainty', e.g. 'c = 0.08+/-0.01'"),
    ("ABenchmark.txt", b"c =\n", FileFormatError,
     "{path}, line 1: value '' of c is not a number: expected 'name = value' "
     "or 'name = value+/-uncertainty', e.g. 'c = 0.08+/-0.01'"),
    ("ABenchmark.txt", b"w = 1.0\nc = 0.08\nc = 0.09\n", FileFormatError,
     "{path}, line 3: parameter c is given twice, first on line 2"),
    ("ABenchmark.txt", b"c = 0.08+/-0.01, 0.09\n", FileFormatError,
     "{path}, line 1: c lists values with and without +/- uncertainties: "
     "give an uncertainty for each or for none"),
    ("ABenchmark.txt", b"\xff\n", FileFormatError,
     "{path}, line 1: the file is not UTF-8 text (byte 0xff cannot be "
     "decoded): save it as UTF-8"),
    # BicycleParameters YAML
    ("a.yml", b"values:\n  c: 0.08\n  c: 0.09\n", FileFormatError,
     "{path}, line 3, column 3: invalid YAML (while constructing a mapping): "
     "key 'c' is given twice, first on line 2"),
    ("a.yml", b"c: [0.08\n", FileFormatError,
     "{path}, line 2, column 1: invalid YAML (while parsing a flow sequence): "
     "expected ',' or ']', but got '<stream end>'"),
    ("a.yml", b"- 1\n- 2\n", FileFormatError,
     "{path}: the YAML document is a list: expected a mapping with 'values' "
     "(BicycleParameters' parameter set layout) or a mapping of parameter "
     "names to values"),
    ("a.yml", b"# only a comment\n", FileFormatError,
     "{path}: the YAML document is a NoneType: expected a mapping with "
     "'values' (BicycleParameters' parameter set layout) or a mapping of "
     "parameter names to values"),
    ("a.yml", b"values: {}\nrdier: true\n", FileFormatError,
     "{path}: unknown top-level key 'rdier' (did you mean 'rider'?): a "
     "BicycleParameters parameter set has parameterization, parameters, "
     "rider, description, values (and, for bikecore, uncertainties)"),
    ("a.yml", b"values: [1, 2]\n", FileFormatError,
     "{path}: values is a list: it must be a mapping of parameter names to "
     "numbers"),
    ("a.yml", b"parameterization: principal\nvalues: {}\n", FileFormatError,
     f"{{path}}: parameterization 'principal' is not the benchmark's: only "
     f"the benchmark parameterization (Meijaard2007) can be read, with the "
     f"parameters {NAMES}"),
]


@pytest.mark.parametrize("name, content, error, message", FILE_CASES,
                         ids=[f"{n}-{m[7:40]}" for n, _, _, m in FILE_CASES])
def test_file_errors(tmp_path, name, content, error, message):
    path = tmp_path / name
    path.write_bytes(content)
    with pytest.raises(error, match=exact(message.format(path=path))):
        bp.read_parameter_file(path)


def _edit(name: str, old: str, new: str, tmp_path: Path) -> Path:
    text = (DATA / name).read_text()
    assert old in text
    path = tmp_path / name
    path.write_text(text.replace(old, new, 1))
    return path


# Bad values in otherwise good fixture files: the message names the line.
VALUE_CASES = [
    ("example.toml", "mB = 90.0", "mB = -3.0", ParameterError,
     "{path}, line 16: parameter mB = -3.0: the rear frame's mass must be positive (kg)"),
    ("example.toml", "c = 0.07", "c = true", ParameterTypeError,
     "{path}, line 7: parameter c = True is a bool: it must be a real number "
     "(m)"),
    ("example.toml", "c = 0.07", "c = \"0.07\"", ParameterTypeError,
     "{path}, line 7: parameter c = '0.07' is a str: it must be a real "
     "number (m)"),
    ("example.toml", "c = 0.07", "c = nan", ParameterError,
     "{path}, line 7: parameter c = nan: it must be a finite number"),
    ("example.toml", "c = 0.07", "trail = 0.07", ParameterError,
     f"{{path}}, line 7: unknown parameter name 'trail': allowed names are "
     f"{NAMES}"),
    ("example.toml", "IFyy = 0.15\n", "", ParameterError,
     f"{{path}}: parameter set lacks IFyy: all of {NAMES} are required"),
    ("example.toml", "lam = 0.003", "lam = -0.003", ParameterError,
     "{path}, line 35: uncertainty of lam = -0.003: a standard deviation "
     "must be finite and non-negative (rad)"),
    ("ExampleBenchmark.txt", "zB = -1.0+/-0.003", "zB = 1.0+/-0.003",
     ParameterError,
     "{path}, line 25: parameter zB = 1.0: the rear frame's mass centre must "
     "be above the ground, zB < 0 (m; z points down)"),
    ("ExampleBenchmark.txt", "lam = 0.35+/-0.003", "lam = 0.35+/--0.003",
     ParameterError,
     "{path}, line 15: uncertainty of lam = -0.003: a standard deviation "
     "must be finite and non-negative (rad)"),
    ("ExampleBenchmark.txt", "IBxx = 10.0", "Ibxx = 10.0", ParameterError,
     f"{{path}}, line 1: unknown parameter name 'Ibxx' (did you mean "
     f"'IBxx'?): allowed names are {NAMES}"),
    ("ExampleBenchmark.txt", "c = 0.07+/-0.002", "c = inf", ParameterError,
     "{path}, line 13: parameter c = inf: it must be a finite number"),
    ("SplitforkBenchmark.txt", "IRzz = 0.07", "IRzz = 0.08", ParameterError,
     "{path}, line 11: entry IRzz = 0.08 differs from IRxx = 0.07: the rear "
     "wheel is axisymmetric, so the benchmark model requires IRzz = IRxx"),
    ("SplitforkBenchmark.txt", "yB = 0.0", "yB = 0.01", ParameterError,
     "{path}, line 13: entry yB = 0.01 differs from 0 = 0.0: the bicycle is "
     "symmetric about its xz plane, so the benchmark model requires yB = 0"),
    ("benchmark-example.yml", "mF: 2.1", "mF: -2.1", ParameterError,
     "{path}, line 24: parameter mF = -2.1: a mass must not be negative (kg)"),
    ("benchmark-example.yml", "mF: 2.1", "mF: ", ParameterTypeError,
     "{path}, line 24: parameter mF = None is a NoneType: it must be a real "
     "number (kg)"),
    ("benchmark-flat.yml", "IFzz: 0.085", "IFzz: 0.1", ParameterError,
     "{path}, line 9: entry IFzz = 0.1 differs from IFxx = 0.085: the front "
     "wheel is axisymmetric, so the benchmark model requires IFzz = IFxx"),
    ("benchmark-flat.yml", "zH: -0.75", "zH: 0.75", ParameterError,
     "{path}, line 33: parameter zH = 0.75: the front assembly's mass centre "
     "must be above the ground, zH < 0 (m; z points down)"),
]


@pytest.mark.parametrize("name, old, new, error, message", VALUE_CASES,
                         ids=[f"{n}-{m[7:40]}" for n, _, _, _, m in VALUE_CASES])
def test_bad_values_in_files_name_the_line(tmp_path, name, old, new, error,
                                           message):
    path = _edit(name, old, new, tmp_path)
    with pytest.raises(error, match=exact(message.format(path=path))):
        bp.read_parameter_file(path)


def test_principal_parameterization_refused():
    path = DATA / "principal-example.yml"
    with pytest.raises(FileFormatError, match="parameterization 'principal'"):
        bp.read_parameter_file(path)


def test_missing_file_directory_and_suffix(tmp_path):
    missing = tmp_path / "nope.toml"
    for reader in (bp.read_parameter_file, toml.read,
                   txt.read,
                   yaml.read):
        with pytest.raises(FileFormatError, match=exact(
                f"parameter file {missing} does not exist")):
            reader(missing)
    folder = tmp_path / "folder.toml"
    folder.mkdir()
    with pytest.raises(FileFormatError, match=exact(
            f"parameter file {folder} is a directory: give the path of a "
            f"file")):
        bp.read_parameter_file(folder)
    odd = tmp_path / "bike.json"
    odd.write_text("{}")
    with pytest.raises(FileFormatError, match=exact(
            f"parameter file {odd} has suffix '.json': bikecore reads .toml "
            f"(bikecore), .txt (BicycleParameters benchmark text) and .yml or "
            f".yaml (BicycleParameters parameter set)")):
        bp.read_parameter_file(odd)
    with pytest.raises(ParameterTypeError, match="is a int"):
        bp.read_parameter_file(3)  # type: ignore[arg-type]


@pytest.mark.parametrize("name, content, message", [
    ("deep.toml", "[parameters]\nw = " + "[" * 100000,
     "invalid TOML: nested too deeply"),
    ("deep.yml", "values: " + "[" * 100000, "invalid YAML: nested too deeply"),
    ("big.toml", "[parameters]\nw = " + "9" * 5000,
     "invalid TOML: Exceeds the limit (4300 digits)"),
    ("big.yml", "w: " + "9" * 5000,
     "invalid YAML: Exceeds the limit (4300 digits)"),
])
def test_pathological_files(tmp_path, name, content, message):
    path = tmp_path / name
    path.write_text(content)
    with pytest.raises(FileFormatError, match=re.escape(message)):
        bp.read_parameter_file(path)


def test_yaml_loader_is_safe(tmp_path):
    path = tmp_path / "evil.yml"
    path.write_text("values: !!python/object/apply:os.system ['true']\n")
    with pytest.raises(FileFormatError, match="could not determine a "
                       "constructor for the tag"):
        bp.read_parameter_file(path)


# --------------------------------------------------------------------------
# Writing


def test_round_trip(tmp_path):
    ps = bp.ParameterSet(
        dict(EXAMPLE, c=0.1 + 0.2, lam=math.pi / 10, xB=1 / 3, IBxz=-1e-17 + 1),
        {"c": 1e-5, "w": 0.002}, "round \"trip\" \\ \u00e9",
        "a source\n\t\x7f\u2028[solver]", {"v": 5.0, "IRzz": 0.09})
    path = toml.write(ps, tmp_path / "bike.toml")
    assert path == tmp_path / "bike.toml"
    back = toml.read(path)
    assert back == ps
    np.testing.assert_array_equal(back.vector(), ps.vector())
    assert bp.load(path) == ps and bp.load(str(path)) == ps


@settings(max_examples=50, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(p=bicycles(), sd=st.floats(0, 1e3, allow_subnormal=True))
def test_round_trip_is_exact(tmp_path, p, sd):
    ps = bp.ParameterSet(p, {"w": sd}, "random", "hypothesis")
    path = toml.write(ps, tmp_path / "r.toml", force=True)
    assert toml.read(path) == ps


def test_shipped_benchmark_round_trip(tmp_path):
    ps = bp.load("benchmark")
    assert bp.read_parameter_file(
        toml.write(ps, tmp_path / "b.toml")) == ps


def test_no_overwrite(tmp_path):
    ps = bp.load("benchmark")
    path = tmp_path / "bike.toml"
    path.write_text("keep me\n")
    with pytest.raises(OutputExistsError, match=exact(
            f"output file {path} exists already: pass force=True (--force on the command line) to "
            f"overwrite it")) as info:
        toml.write(ps, path)
    assert isinstance(info.value, FileExistsError)
    assert isinstance(info.value, BikecoreError)
    assert path.read_text() == "keep me\n"
    toml.write(ps, path, force=True)
    assert toml.read(path) == ps
    assert sorted(os.listdir(tmp_path)) == ["bike.toml"]  # no temporary left


def test_write_errors(tmp_path):
    ps = bp.load("benchmark")
    with pytest.raises(OutputError, match=r"cannot be written: No such file"):
        toml.write(ps, tmp_path / "no" / "such" / "folder.toml")
    with pytest.raises(ParameterTypeError, match="give a bikecore.parameters"):
        toml.write(dict(ps.values), tmp_path / "x.toml")  # type: ignore
    assert not (tmp_path / "x.toml").exists()


# --------------------------------------------------------------------------
# Shipped bicycles


def test_shipped_names():
    assert list(bp.SHIPPED) == ["benchmark", "lowracer", "midracer-short",
                                "midracer-long", "tms", "balanceassistv1", "browser",
                                "browserins", "crescendo", "fisher", "pista", "rigid",
                                "silver", "yellow", "yellowrev"]


def test_load_benchmark(benchmark):
    ps = bp.load("benchmark")
    assert dict(ps.values) == benchmark
    assert ps.name == "benchmark"
    assert "doi:10.1098/rspa.2007.1857" in ps.source
    assert bp.load("Benchmark") == ps
    assert bp.load(ps) is ps


def test_load_unknown_name():
    with pytest.raises(ParameterError, match=exact(
            "bicycle 'benchmrak' (did you mean 'benchmark'?) is neither a "
            "shipped bicycle nor an existing file: shipped bicycles are "
            "benchmark, lowracer, midracer-short, midracer-long, tms, balanceassistv1, "
            "browser, browserins, crescendo, fisher, pista, rigid, silver, yellow, "
            "yellowrev; or give the path of a .toml, .txt or .yml parameter file")):
        bp.load("benchmrak")
    with pytest.raises(ParameterError, match=r"^bicycle 'no/such\.toml' is "
                       r"neither a shipped bicycle nor an existing file"):
        bp.load("no/such.toml")


@pytest.mark.parametrize("name", ["lowracer", "midracer-short",
                                  "midracer-long"])
def test_load_measured_or_clear_error(name):
    try:
        ps = bp.load(name)
    except ParameterError as err:
        assert str(err).startswith(
            f"shipped bicycle {name!r} is not available in this installation")
    else:
        assert ps.name == name and len(ps.vector()) == 26


# --------------------------------------------------------------------------
# Fuzzing the readers: only bikecore's errors may come out


FIXTURES = {name: (DATA / name).read_bytes() for name in (
    "example.toml", "ExampleBenchmark.txt", "SplitforkBenchmark.txt",
    "benchmark-example.yml", "benchmark-flat.yml", "principal-example.yml")}
READERS = {".toml": toml.read, ".txt": txt.read,
           ".yml": yaml.read}
TOKENS = [b"nan", b"inf", b"-1", b"0", b"1e999", b"1e-3", b"true", b"\"x\"",
          b"[1, 2]", b"{a = 1}", b"+/-", b"1+/-nan", b"1+/--1", b"\x00",
          b"1,2,3", b"'", b"null", b"~", b"*a", b"&a [*a, *a]", b"0x10",
          b"1_0", b"9" * 5000, b": " + b"9" * 5000, b"=", b":", b"#", b"[parameters]", b"\t",
          b"\r", b"\xef\xbb\xbf", b"\xff", b"!!python/name:os.system",
          b"[" * 3000, b"<<: *a", b"? [1]\n: 2", b"\"\"\"", b"\\u0000",
          b"IBxx", b"Ibxx", b"values:", b"parameterization: x", b"- 1"]


def _only_bikecore_errors(reader, path: Path) -> None:
    try:
        result = reader(path)
    except BikecoreError as err:
        assert str(err)
    else:
        assert isinstance(result, bp.ParameterSet)


@st.composite
def mutated_files(draw):
    name = draw(st.sampled_from(sorted(FIXTURES)))
    data = bytearray(FIXTURES[name])
    for _ in range(draw(st.integers(1, 5))):
        op = draw(st.sampled_from(["flip", "insert", "delete", "token",
                                   "dupline", "dropline"]))
        at = draw(st.integers(0, max(len(data) - 1, 0)))
        if op == "flip" and data:
            data[at] = draw(st.integers(0, 255))
        elif op == "insert":
            data[at:at] = draw(st.binary(min_size=1, max_size=8))
        elif op == "delete":
            del data[at:at + draw(st.integers(1, 20))]
        elif op == "token":
            data[at:at + draw(st.integers(0, 6))] = draw(st.sampled_from(TOKENS))
        else:
            lines = bytes(data).split(b"\n")
            i = draw(st.integers(0, len(lines) - 1))
            if op == "dupline":
                lines.insert(i, lines[i])
            else:
                del lines[i]
            data = bytearray(b"\n".join(lines))
    return name, bytes(data)


@FUZZ
@given(data=st.binary(max_size=600), suffix=st.sampled_from(sorted(READERS)))
def test_fuzz_random_bytes(tmp_path, data, suffix):
    path = tmp_path / f"random{suffix}"
    path.write_bytes(data)
    _only_bikecore_errors(READERS[suffix], path)


@FUZZ
@given(case=mutated_files())
def test_fuzz_mutated_files(tmp_path, case):
    name, data = case
    path = tmp_path / name
    path.write_bytes(data)
    _only_bikecore_errors(bp.read_parameter_file, path)
    # Every reader, whatever the suffix says.
    for suffix, reader in READERS.items():
        other = tmp_path / f"as{suffix}"
        other.write_bytes(data)
        _only_bikecore_errors(reader, other)
