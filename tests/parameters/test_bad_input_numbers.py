"""Numbers that cannot be computed with: part of the bad-input catalogue.

Like ``tests/cli/test_bad_input_catalogue.py``, each class of bad input is shown
with its exact one-line message: through the command line (exit status 2,
one line on standard error, no traceback) and through the library (the
exception type and message). The classes: values whose terms would
overflow or underflow the model in double precision (the rule of scale,
``bikecore/parameters/scale.py``), numbers beyond double precision, and
arrays that do not hold real numbers (complex, masked, object, strings,
booleans), and objects that only look like a checked parameter set.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pytest
from commands import one_line_error
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import bikecore
from bikecore.cli import main
from bikecore.eig import modes
from bikecore.errors import (
    BikecoreError,
    ParameterError,
    ParameterTypeError,
    PhysicalSenseWarning,
    SpeedError,
)
from bikecore.parameters import ParameterSet, validate
from bikecore.speeds import critical_speeds

NAMES = bikecore.PARAMETERS
ORDER = ", ".join(NAMES)
WHY = "or the model's terms overflow or underflow in double precision"
MOMENT = ("a moment or product of inertia must lie within 100 m w**2 = 9779.76 kg m**2 of "
          "zero (the bicycle's mass m = 94 kg, its wheelbase w = 1.02 m), " + WHY)

# (name, change to the benchmark's TOML file, the message after "FILE, ")
TOML_CASES = [
    ("huge inertia", ("IBxx = 9.2", "IBxx = 1e300"),
     "line 19: parameter IBxx = 1e+300: " + MOMENT),
    ("wheelbase in the gap that slipped through", ("w = 1.02", "w = 1e-100"),
     "line 8: parameter w = 1e-100: the wheelbase must lie between 0.001 and 1000 m, " + WHY),
    ("wheelbase too large", ("w = 1.02", "w = 1e200"),
     "line 8: parameter w = 1e+200: the wheelbase must lie between 0.001 and 1000 m, " + WHY),
    ("gravity", ("g = 9.81", "g = 1e6"),
     "line 11: parameter g = 1000000.0: gravity must lie between 0.001 and 1000 m/s**2, "
     + WHY),
    ("tiny rear frame", ("mB = 85.0", "mB = 1e-200"),
     "line 18: parameter mB = 1e-200: the rear frame's mass must lie between 1e-06 and "
     "1e+06 kg, " + WHY),
    ("huge mass", ("mH = 4.0", "mH = 1e30"),
     "line 25: parameter mH = 1e+30: a mass must be at most 1e+06 kg, " + WHY),
    ("huge length", ("xH = 0.9", "xH = 1e150"),
     "line 23: parameter xH = 1e+150: a length must lie within 100 wheelbases of zero, "
     "|xH| <= 102 m, " + WHY),
    ("tiny wheel with a spin moment", ("rR = 0.3", "rR = 1e-9"),
     "line 15: parameters rR = 1e-09, IRyy = 0.12: the rear wheel's spin moment per unit "
     "radius IRyy/rR = 1.2e+08 kg m must be at most 100 m w = 9588 kg m (the bicycle's "
     "mass m = 94 kg, its wheelbase w = 1.02 m), " + WHY),
    ("integer beyond double precision", ("c = 0.08", "c = " + "1" + "0" * 400),
     "line 9: parameter c = <integer of 1329 bits> is beyond double precision: it must be "
     "a finite number within +-1.798e+308 (m)"),
]




@pytest.mark.parametrize("name, change, message", TOML_CASES, ids=[c[0] for c in TOML_CASES])
def test_bad_numbers_in_a_parameter_file(clean, tmp_path, capsys, name, change, message):
    old, new = change
    assert old in clean
    path = tmp_path / "bike.toml"
    path.write_text(clean.replace(old, new, 1))
    assert one_line_error(capsys, ["speeds", str(path)]) == (
        f"bikecore speeds: error: {path}, {message}")


@pytest.mark.parametrize("command", ["speeds", "eig", "matrices", "sensitivity"])
def test_every_command_names_the_huge_inertia(clean, tmp_path, capsys, command):
    path = tmp_path / "bike.toml"
    path.write_text(clean.replace("IBxx = 9.2", "IBxx = 1e300", 1))
    assert one_line_error(capsys, [command, str(path)]) == (
        f"bikecore {command}: error: {path}, line 19: parameter IBxx = 1e+300: {MOMENT}")


@pytest.mark.parametrize("line, message", [
    ("c = 1e308+/-1e308, 1e308+/-1e308",
     "line 13: parameter c = 1e+308: a length must lie within 100 wheelbases of zero, "
     "|c| <= 112 m, " + WHY),
    ("c = 1e308, 1e308",
     "line 13: parameter c = 1e+308: a length must lie within 100 wheelbases of zero, "
     "|c| <= 112 m, " + WHY),
    ("IBxx = 1e300+/-0.1",
     "line 1: parameter IBxx = 1e+300: a moment or product of inertia must lie within 100 m "
     "w**2 = 12393.5 kg m**2 of zero (the bicycle's mass m = 98.8 kg, its wheelbase w = "
     "1.12 m), " + WHY),
], ids=["values and uncertainties", "values", "inertia"])
def test_bad_numbers_in_a_bicycleparameters_file(tmp_path, capsys, line, message):
    text = (Path(__file__).parents[1] / "data" / "ExampleBenchmark.txt").read_text()
    name = line.split(" ", 1)[0]
    old = next(x for x in text.splitlines() if x.startswith(f"{name} = "))
    path = tmp_path / "ExampleBenchmark.txt"
    path.write_text(text.replace(old, line, 1))
    assert one_line_error(capsys, ["speeds", str(path)]) == (
        f"bikecore speeds: error: {path}, {message}")


UNCERTAINTY = ("a standard deviation must lie within the bound of its value, {}, or the "
               "standard deviations propagated from it overflow in double precision")
EXAMPLE_MOMENT = ("100 m w**2 = 12393.5 kg m**2 for a moment or product of inertia (the "
                  "bicycle's mass m = 98.8 kg, its wheelbase w = 1.12 m)")
BENCHMARK_MOMENT = ("100 m w**2 = 9779.76 kg m**2 for a moment or product of inertia (the "
                    "bicycle's mass m = 94 kg, its wheelbase w = 1.02 m)")


@pytest.mark.parametrize("line, message", [
    ("IBxz = 20.0+/-1e308", "line 2: uncertainty of IBxz = 1e+308: "
     + UNCERTAINTY.format(EXAMPLE_MOMENT)),
    ("IBxz = -1.5+/-1e308", "line 2: uncertainty of IBxz = 1e+308: "
     + UNCERTAINTY.format(EXAMPLE_MOMENT)),
    ("IRyy = 0.15+/-1e200", "line 12: uncertainty of IRyy = 1e+200: "
     + UNCERTAINTY.format(EXAMPLE_MOMENT)),
    ("c = 0.07+/-200", "line 13: uncertainty of c = 200.0: "
     + UNCERTAINTY.format("100 wheelbases = 112 m for a length")),
    ("rF = 0.345+/-1e300, 0.345+/-1e300", "line 20: uncertainty of rF = 7.071067811865476e+299: "
     + UNCERTAINTY.format("100 wheelbases = 112 m for a length")),
    ("lam = 0.35+/-2", "line 15: uncertainty of lam = 2.0: "
     + UNCERTAINTY.format("pi/2 rad for the steer axis tilt")),
    ("mB = 90.0+/-2e6", "line 16: uncertainty of mB = 2000000.0: "
     + UNCERTAINTY.format("1e+06 kg for a mass")),
    ("w = 1.12+/-2000", "line 22: uncertainty of w = 2000.0: "
     + UNCERTAINTY.format("1000 m, the largest wheelbase")),
    ("g = 9.81+/-1e4", "line 14: uncertainty of g = 10000.0: "
     + UNCERTAINTY.format("1000 m/s**2, the largest acceleration due to gravity")),
], ids=["inertia broken", "inertia", "wheel", "length", "averaged", "tilt", "mass",
        "wheelbase", "gravity"])
def test_uncertainties_beyond_the_rule_of_scale(tmp_path, capsys, line, message):
    """An uncertainty is bounded as its value is; the file's line is named."""
    text = (Path(__file__).parents[1] / "data" / "ExampleBenchmark.txt").read_text()
    name = line.split(" ", 1)[0]
    old = next(x for x in text.splitlines() if x.startswith(f"{name} = "))
    path = tmp_path / "ExampleBenchmark.txt"
    path.write_text(text.replace(old, line, 1))
    for command in ("speeds", "sensitivity"):
        assert one_line_error(capsys, [command, str(path)]) == (
            f"bikecore {command}: error: {path}, {message}")


def test_an_uncertainty_beyond_the_rule_of_scale_in_a_toml_file(clean, tmp_path, capsys):
    path = tmp_path / "bike.toml"
    path.write_text(clean + "\n[uncertainties]\nc = 0.001\nIBxx = 1e308\n")
    line = len(clean.split("\n")) + 3  # clean ends with a newline; a blank line, the header, c
    assert one_line_error(capsys, ["speeds", str(path)]) == (
        f"bikecore speeds: error: {path}, line {line}: uncertainty of IBxx = 1e+308: "
        + UNCERTAINTY.format(BENCHMARK_MOMENT))


def test_an_uncertainty_beyond_the_rule_of_scale_through_the_library():
    with pytest.raises(ParameterError) as err:
        ParameterSet(_benchmark(), {"IBxz": 1e308})
    assert str(err.value) == ("uncertainty of IBxz = 1e+308: "
                              + UNCERTAINTY.format(BENCHMARK_MOMENT))
    assert (err.value.parameter, err.value.section) == ("IBxz", "uncertainties")
    # A value beyond the rule is named first: the bound on its uncertainty depends on it.
    with pytest.raises(ParameterError, match=r"^parameter c = 1e\+308: a length"):
        ParameterSet(dict(_benchmark(), c=1e308), {"c": 1e308})


def test_a_large_uncertainty_within_the_rule_of_scale_is_used(tmp_path, capsys):
    """Within noise by its stated uncertainty (12000 kg m**2), beyond 5 %: every command runs."""
    text = (Path(__file__).parents[1] / "data" / "ExampleBenchmark.txt").read_text()
    path = tmp_path / "ExampleBenchmark.txt"
    path.write_text(text.replace("IBxz = -1.5+/-0.05", "IBxz = 20.0+/-12000", 1))
    for command in ("speeds", "eig", "matrices", "sensitivity"):
        assert main([command, str(path)]) == 0
        out, err = capsys.readouterr()
        assert "Traceback" not in err and "error" not in err, err
        warned = err.strip().splitlines()
        assert len(warned) == 2, err
        for line in warned:
            assert line.startswith(f"bikecore {command}: warning: {path}: parameters IBxx = ")
            assert ("standard deviations of the stated uncertainties: within measurement "
                    "noise, so the values are used as given") in line
        if command == "speeds":
            assert "capsize speed               7.5235131595 m/s  +/- 0.12" in out


# --------------------------------------------------------------------------
# The library: (what is passed, the exception, its message)

def _benchmark() -> dict[str, float]:
    return bikecore.benchmark_parameters()


def _vector() -> np.ndarray:
    return bikecore.parameter_vector(_benchmark())


class LooksChecked:
    """An object with a vector method: not a ParameterSet, so not trusted."""

    def vector(self) -> np.ndarray:
        return np.full(26, math.nan)


ARRAY = f"26 real numbers in the order {ORDER}"

LIBRARY_CASES = [
    ("integer beyond double precision in a mapping", lambda: dict(_benchmark(), c=10 ** 400),
     ParameterError, "parameter c = <integer of 1329 bits> is beyond double precision: it "
     "must be a finite number within +-1.798e+308"),
    ("longdouble beyond double precision in a mapping",
     lambda: dict(_benchmark(), c=np.longdouble("1e400")), ParameterError,
     "parameter c = 1e+400 is beyond double precision: it must be a finite number within "
     "+-1.798e+308"),
    ("longdouble beyond double precision in an array",
     lambda: np.where(np.arange(26) == 1, np.longdouble("1e400"), _vector().astype(
         np.longdouble)), ParameterError,
     "parameter vector entry 1 = 1e+400 is beyond double precision: it must be a finite "
     "number within +-1.798e+308"),
    ("complex array", lambda: _vector() + 0j, ParameterTypeError,
     f"parameter vector has dtype complex128 (complex numbers), not real numbers: give "
     f"{ARRAY} as a float or integer array"),
    ("masked array", lambda: np.ma.masked_array(_vector(), mask=np.arange(26) == 1),
     ParameterTypeError, "parameter vector is a masked array (numpy.ma.MaskedArray): masks "
     f"are not kept; give a plain array of {ARRAY} (fill or drop the masked values first)"),
    ("object array", lambda: _vector().astype(object), ParameterTypeError,
     f"parameter vector has dtype object (Python objects), not real numbers: give {ARRAY} "
     f"as a float or integer array"),
    ("boolean array", lambda: np.ones(26, dtype=bool), ParameterTypeError,
     f"parameter vector has dtype bool (booleans), not real numbers: give {ARRAY} as a "
     f"float or integer array"),
    ("list with a string", lambda: [*_vector()[:-1].tolist(), "0.28"], ParameterTypeError,
     f"parameter vector (a list) has dtype <U32 (strings), not real numbers: give {ARRAY} "
     f"as a float or integer array"),
    ("object with a vector method", LooksChecked, ParameterTypeError,
     f"parameter vector (a LooksChecked) has dtype object (Python objects), not real "
     f"numbers: give {ARRAY} as a float or integer array"),
    ("huge inertia", lambda: dict(_benchmark(), IBxx=1e300), ParameterError,
     "parameter IBxx = 1e+300: " + MOMENT),
    ("mass too close to the ground line", lambda: dict(
        _benchmark(), zB=-1e-5, zH=-1e-5, **{n: 0.0 for n in NAMES if n[0] == "I"}, rR=1e-5,
        rF=1e-5), ParameterError,
     "the bicycle's moment of inertia about the ground line (M[0, 0]), 9.4e-09 kg m**2, is "
     "less than 1e-06 m w**2 = 9.77976e-05 kg m**2 (the bicycle's mass m = 94 kg, its "
     "wheelbase w = 1.02 m): its mass lies too close to the ground line, " + WHY
     + "; give mass centre heights or moments about the x axis"),
]


@pytest.mark.parametrize("make, error, message", [c[1:] for c in LIBRARY_CASES],
                         ids=[c[0] for c in LIBRARY_CASES])
def test_bad_numbers_through_the_library(make, error, message):
    for call in (bikecore.parameter_vector, bikecore.canonical_matrices, critical_speeds,
                 bikecore.linearize):
        with pytest.raises(error) as err:
            call(make())
        assert str(err.value) == message


def test_a_parameter_set_is_checked_as_any_mapping():
    with pytest.raises(ParameterError) as err:
        ParameterSet(dict(_benchmark(), c=10 ** 400))
    assert str(err.value) == (
        "parameter c = <integer of 1329 bits> is beyond double precision: it must be a "
        "finite number within +-1.798e+308 (m)")
    assert (err.value.parameter, err.value.section) == ("c", "parameters")
    with pytest.raises(ParameterError, match=r"^parameter IBxx = 1e\+300: a moment"):
        ParameterSet(dict(_benchmark(), IBxx=1e300))


def test_only_a_parameter_set_is_trusted():
    pset = ParameterSet(_benchmark())
    assert critical_speeds(pset).weave == pytest.approx(4.29238253634, rel=1e-10)
    with pytest.raises(ParameterTypeError, match="LooksChecked"):
        bikecore.canonical_matrices(LooksChecked())


@pytest.mark.parametrize("speeds, message", [
    (np.array([1.0, 2.0]) + 1j, "speed grid has dtype complex128 (complex numbers), not real "
     "numbers: give forward speeds in m/s as a float or integer array"),
    (np.ma.masked_array([1.0, 2.0], mask=[0, 1]), "speed grid is a masked array "
     "(numpy.ma.MaskedArray): masks are not kept; give a plain array of forward speeds in "
     "m/s (fill or drop the masked values first)"),
    (np.array([1.0, None]), "speed grid has dtype object (Python objects), not real "
     "numbers: give forward speeds in m/s as a float or integer array"),
], ids=["complex", "masked", "object"])
def test_bad_speed_arrays(speeds, message):
    with pytest.raises(SpeedError) as err:
        modes(_benchmark(), speeds)
    assert str(err.value) == message


def test_measured_data_still_passes_with_its_warnings():
    from bikecore.parameters import load

    with pytest.warns(PhysicalSenseWarning, match="within measurement noise|IByy does not"):
        pset = load("browser")
    assert critical_speeds(pset).weave > 0


# --------------------------------------------------------------------------
# Extreme floats anywhere: a finite result, or an error that names a parameter.

EXTREME = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=64),
    st.builds(lambda sign, e: sign * 10.0 ** e, st.sampled_from([-1.0, 1.0]),
              st.floats(-320, 308)),
    st.sampled_from([0.0, 5e-324, 2.2e-308, 1e-154, 1e-77, 1e154, 1e300, 1.7976931348623157e308]),
)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(changes=st.dictionaries(st.sampled_from(NAMES), EXTREME, min_size=1, max_size=3))
def test_extreme_floats_give_finite_results_or_name_a_parameter(changes):
    p = dict(_benchmark(), **changes)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PhysicalSenseWarning)
        try:
            lin = bikecore.linearize(p)
        except BikecoreError as err:
            assert isinstance(err, (ParameterError, ParameterTypeError))
            assert err.parameter in NAMES, str(err)
            with pytest.raises(BikecoreError):
                validate(p)
            return
        s = critical_speeds(lin)
        m = modes(lin, [0.0, 1.0, 5.0, 10.0, 100.0])
    assert np.isfinite(lin.coefficients).all()
    assert np.isfinite(m.eigenvalues).all()
    for speed in (s.weave, s.capsize, s.weave_frequency):
        assert speed is None or math.isfinite(speed)


def test_a_leading_coefficient_lost_to_round_off_gives_finite_results():
    """A trail of 1e-245 m and a spinless front wheel: the discriminant's lead underflows."""
    p = dict(_benchmark(), c=2e-245, IFyy=4e-165)
    result = modes(p, [0.0, 1.0, 5.0])
    assert np.isfinite(result.eigenvalues).all()
    assert all(math.isfinite(d.speed) for d in critical_speeds(p).double_roots)
