"""Measured (paper-style) parameter sets: conversion, round trip, shipped bicycles.

The shipped sets are Tables 1-3 of the Raptobike recumbent design study ("On
the design of a recumbent bicycle with a perspective on handling qualities"),
whose reported weave and capsize speeds are the oracle here.
"""

from __future__ import annotations

import copy
import math
import re
from importlib import resources
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from strategies import bicycles

import bikecore
from bikecore import FileFormatError, ParameterError, ParameterTypeError
from bikecore.parameters.formats import measured as measured_format
from bikecore.parameters.measured import (
    benchmark_to_measured,
    measured_to_benchmark,
    validate_measured,
)
from bikecore.parameters.shipped import SHIPPED_MEASURED, shipped_measured
from bikecore.speeds import critical_speeds


def simple() -> dict:
    """A small measured set whose benchmark parameters are worked out by hand."""
    return {
        "wheelbase": 1.0, "trail": 0.1, "head_angle": 60.0,
        "rear_wheel": {"diameter": 0.6, "mass": 2.0, "Ixx": 0.05, "Izz": 0.09},
        "front_wheel": {"diameter": 0.5, "mass": 1.5, "Ixx": 0.03, "Izz": 0.05},
        "rear_frame": {"x": 0.5, "y": 0.6, "mass": 10.0, "I11": 1.0, "I22": 3.0,
                       "Izz": 4.0, "alpha_1": 30.0},
        "rider": {"x": 0.3, "y": 1.0, "mass": 50.0, "I11": 2.0, "I22": 2.0,
                  "Izz": 4.0, "alpha_1": 0.0},
        "front_frame": {"x": 0.9, "y": 0.7, "mass": 4.0, "I11": 0.1, "I22": 0.3,
                        "Izz": 0.4, "alpha_1": 45.0},
    }


def test_conversion_against_hand_computed_values():
    # Rear frame at alpha = 30 deg (cos^2 = 3/4, sin^2 = 1/4, sin cos = sqrt3/4):
    #   Ixx = 1(3/4) + 3(1/4) = 3/2, Izz = 1/4 + 9/4 = 5/2, Ixz = (3 - 1) sqrt3/4.
    # Rider: isotropic in the plane, Ixx = Izz = 2, Ixz = 0.
    # B: mB = 60, xB = (5 + 15)/60 = 1/3, zB = -(6 + 50)/60 = -14/15; offsets
    #   rear frame (dx, dz) = (1/6, 1/3), rider (-1/30, -1/15).
    # Front frame at 45 deg: Ixx = Izz = 0.2, Ixz = (0.3 - 0.1)/2 = 0.1.
    expected = {
        "w": 1.0, "c": 0.1, "lam": math.pi / 6, "g": 9.81,
        "rR": 0.3, "mR": 2.0, "IRxx": 0.05, "IRyy": 0.09,
        "xB": 1 / 3, "zB": -14 / 15, "mB": 60.0,
        "IBxx": 3 / 2 + 10 / 9 + 2 + 50 / 225,             # = 29/6
        "IByy": 4 + 4 + 10 * (1 / 36 + 1 / 9) + 50 * (1 / 900 + 1 / 225),  # = 29/3
        "IBzz": 5 / 2 + 10 / 36 + 2 + 50 / 900,            # = 29/6
        "IBxz": math.sqrt(3) / 2 - 10 * (1 / 6) * (1 / 3) - 50 * (1 / 30) * (1 / 15),
        "xH": 0.9, "zH": -0.7, "mH": 4.0,
        "IHxx": 0.2, "IHyy": 0.4, "IHzz": 0.2, "IHxz": 0.1,
        "rF": 0.25, "mF": 1.5, "IFxx": 0.03, "IFyy": 0.05,
    }
    got = measured_to_benchmark(simple())
    assert list(got) == list(bikecore.PARAMETERS)
    for name, value in expected.items():
        assert got[name] == pytest.approx(value, rel=1e-14, abs=1e-14), name
    assert got["IBxx"] == pytest.approx(29 / 6) and got["IByy"] == pytest.approx(29 / 3)


def test_without_rider_body_b_is_the_rear_frame():
    m = simple()
    del m["rider"]
    p = measured_to_benchmark(m)
    assert (p["xB"], p["zB"], p["mB"], p["IByy"]) == (0.5, -0.6, 10.0, 4.0)
    assert p["IBxz"] == pytest.approx(math.sqrt(3) / 2, rel=1e-15)


def test_slender_fork_along_steer_axis_has_its_small_axis_there():
    # The 2-axis (alpha_1 + 90 deg, anticlockwise from x towards y up) along
    # the steer axis, which leans back at head_angle from the horizontal.
    m = simple()
    m["front_frame"].update(I11=0.05, I22=0.0, Izz=0.05, alpha_1=90.0 - m["head_angle"])
    p = measured_to_benchmark(m)
    IH = np.array([[p["IHxx"], p["IHxz"]], [p["IHxz"], p["IHzz"]]])
    up_the_steer_axis = np.array([-math.sin(p["lam"]), -math.cos(p["lam"])])  # (x, z down)
    np.testing.assert_allclose(IH @ up_the_steer_axis, 0.0, atol=1e-15)
    # Leaning back, x and z grow together along the rod: the tensor entry
    # -sum(m x z) is negative, as the benchmark's fork's IHxz = -0.00756.
    assert p["IHxz"] < 0


def test_input_is_not_changed():
    m = shipped_measured("lowracer")
    before = copy.deepcopy(m)
    p = measured_to_benchmark(m)
    pb = dict(p)
    benchmark_to_measured(p, rider=m["rider"])
    assert p == pb and m == before


def _assert_same(got, expected):
    for name in bikecore.PARAMETERS:
        assert got[name] == pytest.approx(expected[name], rel=1e-12, abs=1e-12), name


def test_round_trip_benchmark_bicycle():
    p = bikecore.benchmark_parameters()
    m = benchmark_to_measured(p, name="benchmark")
    assert "rider" not in m and m["name"] == "benchmark"
    # The benchmark's rider leans forward: small-moment axis 71.6 deg up from x.
    assert m["rear_frame"]["I11"] == pytest.approx(2.0)
    assert m["rear_frame"]["alpha_1"] == pytest.approx(math.degrees(math.atan(3.0)))
    _assert_same(measured_to_benchmark(m), p)


@settings(max_examples=300, deadline=None)
@given(bicycles())
def test_round_trip_random_bicycles(p):
    _assert_same(measured_to_benchmark(benchmark_to_measured(p)), p)


@pytest.mark.parametrize("name", SHIPPED_MEASURED)
def test_round_trip_splitting_off_the_rider(name):
    m = shipped_measured(name)
    p = measured_to_benchmark(m)
    back = benchmark_to_measured(p, rider=m["rider"])
    for field, value in m["rear_frame"].items():
        assert back["rear_frame"][field] == pytest.approx(value, rel=1e-12, abs=1e-12), field
    _assert_same(measured_to_benchmark(back), p)


# The paper gives each speed to 0.1 m/s with "about" (text, Figs. 4-5). Half a
# unit of that last digit is 0.05; the tables it comes from are rounded too
# (trail to 1 mm moves the weave speed by up to 0.02 and the capsize speed by
# up to 0.05 m/s, see the data files), so 0.1 m/s is the tolerance the
# rounding honestly supports for both speeds.
PAPER = {  # name: (weave speed, capsize speed), m/s
    "lowracer": (4.5, 9.6),
    "midracer-short": (4.5, 7.3),
    "midracer-long": (4.5, 7.5),
}
TOLERANCE = 0.1


@pytest.mark.parametrize("name", SHIPPED_MEASURED)
def test_shipped_speeds_match_the_paper(name):
    s = critical_speeds(measured_to_benchmark(shipped_measured(name)))
    weave, capsize = PAPER[name]
    assert abs(s.weave - weave) <= TOLERANCE, s.weave
    assert abs(s.capsize - capsize) <= TOLERANCE, s.capsize
    assert s.stable_range == pytest.approx((s.weave, s.capsize))


def test_midracer_weaves_slower_than_the_lowracer():
    # "compared to the Lowracer, the Midracer the weave frequency is somewhat lower"
    f = {n: critical_speeds(measured_to_benchmark(shipped_measured(n))).weave_frequency
         for n in SHIPPED_MEASURED}
    assert f["midracer-short"] < f["lowracer"] and f["midracer-long"] < f["lowracer"]


@pytest.mark.parametrize("name", SHIPPED_MEASURED)
def test_speeds_recorded_in_the_file_are_current(name):
    text = resources.files("bikecore.data").joinpath(f"{name}.toml").read_text("utf-8")
    found = re.search(r"bikecore computes with this file: weave ([\d.]+) m/s.*?"
                      r"capsize ([\d.]+) m/s", text, re.S)
    assert found, "the header must record the computed speeds"
    s = critical_speeds(measured_to_benchmark(shipped_measured(name)))
    assert float(found.group(1)) == pytest.approx(s.weave, abs=5e-4)
    assert float(found.group(2)) == pytest.approx(s.capsize, abs=5e-4)


def test_table_3_as_printed_misses_the_paper():
    # Resolution G2: the Lowracer's wheel diameters copied into Table 3.
    m = shipped_measured("midracer-long")
    m["rear_wheel"]["diameter"], m["front_wheel"]["diameter"] = 0.6858, 0.4860
    s = critical_speeds(measured_to_benchmark(m))
    assert abs(s.weave - 4.5) > 0.5 and abs(s.capsize - 7.5) > 1.0


def _with(path: str, value):
    m = simple()
    table, _, field = path.rpartition(".")
    (m[table] if table else m)[field] = value
    return m


@pytest.mark.parametrize("path, value, message", [
    ("rear_wheel.mass", -2.0, r"rear_wheel\.mass = -2\.0: it must be positive \(kg\)"),
    ("rider.mass", 0, r"rider\.mass = 0\.0: it must be positive \(kg\)"),
    ("front_wheel.diameter", 0.0, r"front_wheel\.diameter = 0\.0: it must be positive \(m\)"),
    ("wheelbase", -1.0, r"wheelbase = -1\.0: it must be positive \(m\)"),
    ("gravity", 0.0, r"gravity = 0\.0: it must be positive"),
    ("trail", math.nan, r"trail = nan: it must be a finite number \(m\)"),
    ("rear_frame.x", math.inf, r"rear_frame\.x = inf: it must be a finite number"),
    ("rider.I22", -1.0, r"rider\.I22 = -1\.0: it must be zero or positive \(kg m\^2\)"),
    ("head_angle", 180.0, r"head_angle = 180\.0: it must lie strictly between 0 and 180"),
    ("head_angle", 0.314, None),  # radians by mistake are still a valid angle
    ("front_frame.alpha_1", 400.0, r"front_frame\.alpha_1 = 400\.0: it must lie between -180"),
])
def test_bad_values_are_named(path, value, message):
    m = _with(path, value)
    if message is None:
        measured_to_benchmark(m)
        return
    with pytest.raises(ParameterError, match=message):
        measured_to_benchmark(m)


def test_missing_and_unknown_fields():
    m = simple()
    del m["front_wheel"]["Izz"]
    with pytest.raises(ParameterError, match=r"lacks front_wheel\.Izz: front_wheel needs "
                                             r"all of diameter, mass, Ixx, Izz"):
        measured_to_benchmark(m)
    m = simple()
    del m["front_frame"]
    with pytest.raises(ParameterError, match="lacks front_frame"):
        measured_to_benchmark(m)
    with pytest.raises(ParameterError, match=r"unknown field rear_wheel\.radius: the fields "
                                             r"of rear_wheel are diameter, mass, Ixx, Izz"):
        measured_to_benchmark(_with("rear_wheel.radius", 0.3))
    with pytest.raises(ParameterError, match=r"unknown field steer_axis_tilt: allowed fields"):
        measured_to_benchmark(_with("steer_axis_tilt", 18.0))


def test_wrong_types():
    with pytest.raises(ParameterTypeError, match=r"rider\.mass = '60' is a str: it must be "
                                                 r"a real number \(kg\)"):
        measured_to_benchmark(_with("rider.mass", "60"))
    with pytest.raises(ParameterTypeError, match=r"trail = True is a bool"):
        measured_to_benchmark(_with("trail", True))
    with pytest.raises(ParameterTypeError, match=r"rider = 60\.0 is a float: it must be a "
                                                 r"table of x, y, mass"):
        measured_to_benchmark(_with("rider", 60.0))
    with pytest.raises(ParameterTypeError, match=r"name = 3 is a int: it must be a string"):
        measured_to_benchmark(_with("name", 3))
    with pytest.raises(ParameterTypeError, match=r"measured set \[1, 2\] is a list"):
        measured_to_benchmark([1, 2])


def test_inertias_must_be_those_of_a_rigid_body():
    # Table 1's front frame as printed: Izz = 0.05879 > I11 + I22 = 0.0586378.
    m = shipped_measured("lowracer")
    m["front_frame"]["I22"] = 0.0000588
    with pytest.raises(ParameterError, match=r"front_frame\.Izz = 0\.05879 exceeds I11 \+ "
                                             r"I22 = 0\.0586378: the principal moments"):
        measured_to_benchmark(m)
    with pytest.raises(ParameterError, match=r"rear_wheel\.Izz = 0\.2 exceeds 2 "
                                             r"rear_wheel\.Ixx = 0\.1"):
        measured_to_benchmark(_with("rear_wheel.Izz", 0.2))
    # Flat bodies and thin rims (equalities, as printed in the tables) pass.
    validate_measured(shipped_measured("lowracer"))


def test_gravity_defaults_and_is_kept():
    assert validate_measured(simple())["gravity"] == 9.81
    assert measured_to_benchmark(_with("gravity", 1.62))["g"] == 1.62


def test_benchmark_without_measured_equivalent():
    p = dict(bikecore.benchmark_parameters(), mH=-4.0)
    # The benchmark set is checked first, as every input of the library is.
    with pytest.raises(ParameterError, match=r"parameter mH = -4\.0: a mass must not be negative"):
        benchmark_to_measured(p)
    with pytest.raises(ParameterError, match="lacks IBxz"):
        benchmark_to_measured({k: v for k, v in p.items() if k != "IBxz"})
    heavy = dict(simple()["rider"], mass=90.0)
    with pytest.raises(ParameterError, match=r"rider\.mass = 90\.0: it must be less than "
                                             r"mB = 85\.0"):
        benchmark_to_measured(bikecore.benchmark_parameters(), rider=heavy)


LOWRACER_TEXT = resources.files("bikecore.data").joinpath("lowracer.toml").read_text("utf-8")


def test_load_from_text_path_and_string_path(tmp_path):
    f = tmp_path / "bike.toml"
    f.write_text(LOWRACER_TEXT, encoding="utf-8")
    expected = shipped_measured("lowracer")
    assert measured_format.read(LOWRACER_TEXT).to_dict() == expected
    assert measured_format.read(f).to_dict() == expected
    assert measured_format.read(str(f)).to_dict() == expected
    assert expected["name"] == "lowracer" and "Table 1" in expected["source"]


def test_syntax_error_gives_the_line(tmp_path):
    text = LOWRACER_TEXT.replace("trail = 0.065", "trail = 0.065 m")
    line = text.splitlines().index("trail = 0.065 m         # m") + 1
    with pytest.raises(FileFormatError, match=rf"invalid TOML at line {line}, column \d+: "
                                              r".*'trail = 0\.065 m "):
        measured_format.read(text)
    with pytest.raises(FileFormatError, match=r"invalid TOML at the end, line 2: Unclosed array"):
        measured_format.read("name = 'x'\nwheelbase = [1.0\n")
    f = tmp_path / "bad.toml"
    f.write_text(text, encoding="utf-8")
    with pytest.raises(FileFormatError, match=rf"bad\.toml: invalid TOML at line {line}"):
        measured_format.read(f)


def test_unreadable_file_and_bad_content(tmp_path):
    with pytest.raises(FileFormatError, match="cannot read measured set"):
        measured_format.read(tmp_path / "missing.toml")
    f = tmp_path / "neg.toml"
    f.write_text(LOWRACER_TEXT.replace("mass = 85.0", "mass = -85.0"), encoding="utf-8")
    with pytest.raises(ParameterError, match=r"neg\.toml: rider\.mass = -85\.0: it must be "
                                             r"positive"):
        measured_format.read(f)
    with pytest.raises(ParameterTypeError, match="give a path or TOML text"):
        measured_format.read(42)


def test_unknown_shipped_name():
    with pytest.raises(ParameterError, match=r"unknown shipped measured set 'midracer': "
                                             r"choose one of lowracer, midracer-short, "
                                             r"midracer-long"):
        shipped_measured("midracer")


def test_shipped_files_exist_for_every_name():
    folder = Path(resources.files("bikecore.data"))
    assert {p.stem for p in folder.glob("*racer*.toml")} == set(SHIPPED_MEASURED)


@pytest.mark.parametrize("body", ["rear_frame", "rider", "front_frame"])
def test_each_body_of_a_measured_set_checks_the_triangle_inequality(body):
    m = shipped_measured("lowracer")
    data = {k: (dict(v) if isinstance(v, dict) else v) for k, v in m.items()}
    data[body]["Izz"] = 10 * (data[body]["I11"] + data[body]["I22"])
    with pytest.raises(ParameterError, match=rf"{body}\.Izz = .* exceeds I11 \+ I22 = .*: the "
                       "principal moments of a rigid body must each be at most the sum"):
        measured_to_benchmark(data)


def test_combined_rear_body_is_validated_as_a_benchmark_set():
    # The combined rear frame and rider become body B; the result passes the
    # benchmark validation (positive definite, triangle inequality).
    from bikecore.parameters import validate

    p = measured_to_benchmark(shipped_measured("lowracer"))
    validate(p)
