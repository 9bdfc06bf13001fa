"""The parts of bikecore.parameters on their own: values, text and TOML, the
measured-set class and the registry of shipped bicycles."""

from __future__ import annotations

import dataclasses
import math
import sys
from fractions import Fraction
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

import bikecore
from bikecore.errors import FileFormatError, ParameterError, ParameterTypeError
from bikecore.parameters import checks, files, measured, shipped, source
from bikecore.parameters.formats import measured as measured_format
from bikecore.parameters.measured import MeasuredSet

# --------------------------------------------------------------------------
# Is it a finite real number


@pytest.mark.parametrize("value, expected", [
    (1, 1.0), (-2.5, -2.5), (np.float32(0.5), 0.5), (np.int64(3), 3.0),
    (Fraction(1, 4), 0.25), (10 ** 400, math.inf), (-(10 ** 400), -math.inf),
    (True, None), (np.bool_(False), None), ("1", None), (None, None), (1j, None),
])
def test_real(value, expected):
    assert checks.real(value) == expected


def test_finite_real_messages_and_fields():
    assert checks.finite_real(3, "x") == 3.0
    with pytest.raises(ParameterTypeError, match=r"^w = None is a NoneType: it must be a "
                                                 r"real number \(m\)$") as err:
        checks.finite_real(None, "w", "m", parameter="w", section="parameters")
    assert (err.value.parameter, err.value.section) == ("w", "parameters")
    with pytest.raises(ParameterError, match=r"^w = nan: it must be a finite number$"):
        checks.finite_real(math.nan, "w", "m")
    with pytest.raises(ParameterError, match=r"^w = inf: it must be a finite number \(m\)$"):
        checks.finite_real(math.inf, "w", "m", unit_if_infinite=True)
    with pytest.raises(ParameterError, match=r"^w = <integer of 1329 bits> is beyond double "
                                             r"precision: it must be a finite number within "
                                             r"\+-1.798e\+308 \(m\)$"):
        checks.finite_real(10 ** 400, "w", "m")


# --------------------------------------------------------------------------
# Text and TOML


def test_read_toml_text_gives_data_and_lines(tmp_path):
    f = tmp_path / "x.toml"
    f.write_text('\ufeffname = "x"\n\n[parameters]\n# comment\nw = 1.0\n"c" = 2\n',
                 encoding="utf-8")
    data, line_of = source.read_toml_text(f, "something")
    assert data == {"name": "x", "parameters": {"w": 1.0, "c": 2}}
    assert [line_of("w", "parameters"), line_of("c", "parameters"),
            line_of("name", ""), line_of("w", "extras")] == [5, 6, 1, None]


@pytest.mark.parametrize("text, message", [
    ("a = 1\na = 2\n", r"^f\.toml: invalid TOML: key a is defined twice in the top level, "
                       r"on lines 1 and 2 \(Cannot overwrite a value"),
    ("a = [1,\n", r"^f\.toml: invalid TOML: .*\(at end of document, line 1\)$"),
    ("a = \n", r"^f\.toml: invalid TOML: Invalid value \(at line 1, column 5\)$"),
    ("a = " + "[" * 3000 + "\n", r"^f\.toml, line 1: invalid TOML: nested too deeply \(more "
                               r"than 32 levels of tables, dotted keys and arrays\)$"),
])
def test_parse_toml_errors(text, message):
    with pytest.raises(FileFormatError, match=message):
        source.parse_toml(text, "f.toml")


def test_parse_toml_errors_with_the_line_quoted():
    with pytest.raises(FileFormatError, match=r"^m: invalid TOML at line 2, column 5: Invalid "
                                              r"value: 'b = x'$"):
        source.parse_toml("a = 1\nb = x\n", "m", source.describe_toml_problem_with_line)


def test_read_text_errors(tmp_path):
    with pytest.raises(FileFormatError, match=r"^parameter file .*none\.toml does not exist$"):
        source.read_text(tmp_path / "none.toml", "x")
    with pytest.raises(FileFormatError, match=r"is a directory: give the path of a file$"):
        source.read_text(tmp_path, "x")
    (tmp_path / "e.toml").write_text("  \n", encoding="utf-8")
    with pytest.raises(FileFormatError, match=r"e\.toml: the file is empty: expected x$"):
        source.read_text(tmp_path / "e.toml", "x")
    (tmp_path / "b.toml").write_bytes(b"a = 1\n\xff\n")
    with pytest.raises(FileFormatError, match=r"b\.toml, line 2: the file is not UTF-8 text "
                                              r"\(byte 0xff"):
        source.read_text(tmp_path / "b.toml", "x")
    with pytest.raises(ParameterTypeError, match=r"file path b'x' is a bytes"):
        source.as_path(b"x")  # type: ignore[arg-type]


def test_relocate_keeps_class_and_fields():
    err = ParameterError("parameter w = 0.0: bad", parameter="w", section="parameters")
    moved = source.relocate(err, Path("f.toml"), lambda n, s: 7 if n == "w" else None)
    assert type(moved) is ParameterError and str(moved) == "f.toml, line 7: parameter w = 0.0: bad"
    assert (moved.parameter, moved.section) == ("w", "parameters")


# --------------------------------------------------------------------------
# The measured set as a class


def test_measured_set_is_frozen_and_converts_both_ways():
    m = MeasuredSet.from_mapping(shipped.shipped_measured("lowracer"))
    with pytest.raises(dataclasses.FrozenInstanceError):
        m.wheelbase = 2.0  # type: ignore[misc]
    with pytest.raises(TypeError):
        m.rider["mass"] = 1.0  # type: ignore[index]
    assert m.to_dict() == shipped.shipped_measured("lowracer")
    assert m.to_benchmark() == measured.measured_to_benchmark(m.to_dict())
    assert MeasuredSet.from_mapping(m) is m and hash(m) == hash(MeasuredSet.from_mapping(m))
    p = bikecore.benchmark_parameters()
    back = MeasuredSet.from_benchmark(p, name="benchmark")
    assert back.name == "benchmark" and back.rider is None and back.gravity == p["g"]
    assert back.to_dict() == measured.benchmark_to_measured(p, name="benchmark")
    for n, x in back.to_benchmark().items():
        assert x == pytest.approx(p[n], rel=1e-12, abs=1e-12)


def test_measured_set_checks_its_fields():
    fields = shipped.shipped_measured("lowracer")
    with pytest.raises(ParameterError, match=r"^wheelbase = -1\.0: it must be positive \(m\)$"):
        MeasuredSet(**dict(fields, wheelbase=-1.0))
    with pytest.raises(ParameterError, match=r"parameter mH = -4\.0: a mass must not be negative"):
        MeasuredSet.from_benchmark(dict(bikecore.benchmark_parameters(), mH=-4.0))


def test_read_measured_gives_the_class(tmp_path):
    text = resources.files("bikecore.data").joinpath("lowracer.toml").read_text("utf-8")
    assert measured_format.read(text) == MeasuredSet.from_mapping(
        shipped.shipped_measured("lowracer"))
    (tmp_path / "e.toml").write_text("", encoding="utf-8")
    with pytest.raises(FileFormatError, match=r"e\.toml: the file is empty"):
        measured_format.read(tmp_path / "e.toml")


@pytest.mark.parametrize("name", shipped.SHIPPED_MEASURED)
def test_measured_sets_written_read_back_exactly(tmp_path, name):
    m = MeasuredSet.from_mapping(shipped.shipped_measured(name))
    assert measured_format.read(measured_format.text(m)) == m
    path = measured_format.write(m, tmp_path / f"{name}.toml")
    assert measured_format.read(path) == m and measured_format.read(path).to_benchmark() == (
        m.to_benchmark())
    with pytest.raises(FileExistsError):
        measured_format.write(m, path)
    riderless = dataclasses.replace(m, rider=None, name='a "b"\n[c]', source=None)
    assert measured_format.read(measured_format.text(riderless)) == riderless
    with pytest.raises(ParameterTypeError, match=r"^measured set \{.*\} is a dict: give a "):
        measured_format.text(m.to_dict())


# --------------------------------------------------------------------------
# One table of file formats

ROOT = Path(__file__).resolve().parents[2]


def test_one_table_of_formats_each_a_module_with_read_text_and_write():
    assert list(files.FORMATS) == [".toml", ".txt", ".yml", ".yaml"]
    for suffix, fmt in files.FORMATS.items():
        module = sys.modules[fmt.read.__module__]
        assert module.__name__.startswith("bikecore.parameters.formats.")
        assert (fmt.read, fmt.text, fmt.write) == (module.read, module.text, module.write)
        assert files.format_for(f"bike{suffix.upper()}") is fmt
    assert files.FORMATS[".yml"] is files.FORMATS[".yaml"]
    assert files.suffixes_in_words() == ".toml, .txt, .yml or .yaml"


def test_the_docs_table_of_formats_is_the_table():
    doc = next(p for p in (ROOT / "docs" / "file-formats.md",
                           ROOT / "bikecore" / "docs" / "file-formats.md") if p.is_file())
    rows = [line.split("|")[1] for line in doc.read_text(encoding="utf-8").splitlines()
            if line.startswith("| `.")]
    listed = [s.strip(" `") for row in rows for s in row.split(",")]
    assert listed == list(files.FORMATS)


# --------------------------------------------------------------------------
# One registry of shipped bicycles


def test_one_registry_behind_every_list_of_shipped_bicycles():
    names = tuple(b.name for b in shipped.BICYCLES)
    assert tuple(bikecore.parameters.SHIPPED) == names
    assert shipped.SHIPPED_MEASURED == tuple(b.name for b in shipped.BICYCLES if b.measured)
    folder = Path(str(resources.files("bikecore.data")))
    for bike in shipped.BICYCLES:
        assert (folder / bike.file).is_file()
        ps = shipped.load_shipped(bike.name)
        assert ps.name == bike.name and ps == bikecore.parameters.load(bike.name)
    with pytest.raises(ParameterError, match="unknown shipped bicycle 'x'"):
        shipped.load_shipped("x")
