"""Reads that must stay bounded: part of the bad-input catalogue.

Each case is a file that is not a regular file (a device, a FIFO), one too
large, one nested too deeply or holding too many entries, given where a
user gives a file: a parameter file of each format, a measured set, a study
file, an upload to the app, and the manifest and parts of a sweep being
resumed. Each is refused at once with exit status 2 and the one line shown
(the limits are those of :mod:`bikecore.parameters.source`). Cases that
would block or read forever if the check were missing run in a subprocess
with a timeout, so that a regression fails instead of hanging.
"""

from __future__ import annotations

import base64
import json
import os
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from commands import one_line_error

from bikecore.app.uploads import UploadFolder
from bikecore.cli import main
from bikecore.errors import FileFormatError
from bikecore.parameters.formats import measured as measured_format
from bikecore.parameters.source import MAX_DEPTH, MAX_ENTRIES, MAX_FILE_BYTES

NAMES = ("w, c, lam, g, rR, mR, IRxx, IRyy, xB, zB, mB, IBxx, IByy, IBzz, IBxz, "
         "xH, zH, mH, IHxx, IHyy, IHzz, IHxz, rF, mF, IFxx, IFyy")
TIMEOUT = 20  # seconds: each case answers in well under one
DEEP_TOML = (f"invalid TOML: nested too deeply (more than {MAX_DEPTH} levels of tables, "
             f"dotted keys and arrays)")
MANY = (f"more than {MAX_ENTRIES} keys, tables and array values: bikecore reads at most "
        f"{MAX_ENTRIES} (a parameter or study file has tens)")
MANY_YAML = (f"invalid YAML: more than {MAX_ENTRIES} keys and values (an alias counts as "
             f"the values it names): bikecore reads at most {MAX_ENTRIES} (a parameter "
             f"file has tens)")
NOT_REGULAR = "not a regular file: give the path of a file"


def _run(argv, cwd) -> str:
    """The one line of ``bikecore ARGV`` run in a subprocess, which must exit with 2."""
    done = subprocess.run([sys.executable, "-m", "bikecore", *argv], cwd=cwd,
                          capture_output=True, text=True, timeout=TIMEOUT)
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1, done.stderr
    return lines[0]


def _fifo(path: Path) -> Path:
    os.mkfifo(path)
    return path


# --------------------------------------------------------------------------
# Files that are not regular files: refused without reading (or blocking)

needs_fifo = pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs here")
needs_dev = pytest.mark.skipif(not Path("/dev/zero").exists(), reason="no /dev/zero here")


@needs_dev
@pytest.mark.parametrize("command, name, device, noun", [
    ("speeds", "zero.toml", "/dev/zero", "parameter file"),
    ("speeds", "random.txt", "/dev/urandom", "parameter file"),
    ("speeds", "zero.yml", "/dev/zero", "parameter file"),
    ("design", "zero.toml", "/dev/zero", "cannot read study 'zero.toml': the file"),
])
def test_devices_are_refused(tmp_path, command, name, device, noun):
    (tmp_path / name).symlink_to(device)
    line = _run([command, name], tmp_path)
    assert line == (f"bikecore {command}: error: {noun}{'' if 'study' in noun else ' ' + name}"
                    f" is a character device, {NOT_REGULAR}")


@pytest.mark.skipif(not os.access("/proc/kmsg", os.R_OK), reason="/proc/kmsg not readable")
def test_a_kernel_file_that_reads_as_regular_is_one_line(tmp_path):
    # /proc/kmsg stats as a regular file of size 0; read without blocking it
    # gives nothing at all when the kernel has no new message.
    (tmp_path / "k.toml").symlink_to("/proc/kmsg")
    line = _run(["speeds", "k.toml"], tmp_path)
    assert line.startswith("bikecore speeds: error: ")


@needs_fifo
@pytest.mark.parametrize("command, name, subject", [
    ("speeds", "fifo.toml", "parameter file fifo.toml"),
    ("speeds", "fifo.yaml", "parameter file fifo.yaml"),
    ("design", "fifo.toml", "cannot read study 'fifo.toml': the file"),
])
def test_fifos_are_refused_without_blocking(tmp_path, command, name, subject):
    _fifo(tmp_path / name)
    line = _run([command, name], tmp_path)
    assert line == f"bikecore {command}: error: {subject} is a FIFO (named pipe), {NOT_REGULAR}"


@needs_fifo
def test_a_measured_set_that_is_a_fifo_is_refused(tmp_path):
    _fifo(tmp_path / "m.toml")
    code = ("from bikecore.parameters.formats import measured\n"
            "try:\n    measured.read('m.toml')\n"
            "except ValueError as err:\n    print(err)\n")
    done = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True,
                          text=True, timeout=TIMEOUT)
    assert done.stdout.strip() == (f"cannot read measured set 'm.toml': the file is a FIFO "
                                   f"(named pipe), {NOT_REGULAR}")


# --------------------------------------------------------------------------
# Too large, too deep, too many entries: refused before parsing


def _big(path: Path) -> Path:
    path.write_text("# " + "x" * MAX_FILE_BYTES + "\n")
    return path


@pytest.mark.parametrize("command, name, noun", [
    ("speeds", "big.toml", "parameter file big.toml"),
    ("speeds", "big.txt", "parameter file big.txt"),
    ("speeds", "big.yml", "parameter file big.yml"),
    ("design", "big.toml", "cannot read study 'big.toml': the file"),
])
def test_files_over_the_cap_are_refused(tmp_path, capsys, monkeypatch, command, name, noun):
    monkeypatch.chdir(tmp_path)
    _big(tmp_path / name)
    kind = "study file" if command == "design" else "parameter file"
    assert one_line_error(capsys, [command, name]) == (
        f"bikecore {command}: error: {noun} has {MAX_FILE_BYTES + 3} bytes: a {kind} has "
        f"at most {MAX_FILE_BYTES} bytes")


def _deep_header(levels: int) -> str:
    return "[" + ".".join(["a"] * levels) + "]\n"


@pytest.mark.parametrize("command, text, line, message", [
    ("speeds", _deep_header(100_000), 1, DEEP_TOML),
    ("speeds", "[parameters]\n" + "a." * 100_000 + "a = 1\n", 2, DEEP_TOML),
    ("speeds", "[parameters]\nw = " + "{a = " * 1000 + "1" + "}" * 1000 + "\n", 2,
     DEEP_TOML),
    ("speeds", "[parameters]\n" + "".join(f"k{i} = 1\n" for i in range(MAX_ENTRIES + 5)),
     MAX_ENTRIES + 1, MANY),
    ("speeds", "[parameters]\nw = [" + "1.0, " * (MAX_ENTRIES + 5) + "]\n", 2, MANY),
    ("design", _deep_header(100_000), 1, DEEP_TOML),
    ("design", "".join(f"[t{i}]\n" for i in range(MAX_ENTRIES + 5)), MAX_ENTRIES + 1, MANY),
], ids=["header", "dotted key", "inline tables", "keys", "array values", "study header",
        "study tables"])
def test_toml_beyond_the_limits_is_refused(tmp_path, capsys, monkeypatch, command, text,
                                           line, message):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "f.toml").write_text(text)
    assert one_line_error(capsys, [command, "f.toml"]) == (
        f"bikecore {command}: error: f.toml, line {line}: {message}")


def test_a_txt_file_of_too_many_entries_is_refused(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "f.txt").write_text("".join(f"k{i} = 1\n" for i in range(MAX_ENTRIES + 5)))
    assert one_line_error(capsys, ["speeds", "f.txt"]) == (
        f"bikecore speeds: error: f.txt, line {MAX_ENTRIES + 1}: {MANY}")


_LAUGHS = "a: &a [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n" + "".join(
    f"{b}: &{b} [{', '.join([f'*{a}'] * 10)}]\n" for a, b in zip("abcdefg", "bcdefgh")
) + "w: *h\n"


@pytest.mark.parametrize("text, where, message", [
    (_LAUGHS, "line 4, column 36", MANY_YAML),
    ("a: &a [1, *a]\n", "line 1, column 11", "invalid YAML: alias *a is inside the node it "
     "names"),
    ("values: " + "[" * 100_000, f"line 1, column {8 + MAX_DEPTH}",
     f"invalid YAML: nested too deeply (more than {MAX_DEPTH} levels of mappings and "
     f"sequences)"),
    ("".join(f"k{i}: 1\n" for i in range(MAX_ENTRIES)), f"line {MAX_ENTRIES // 2 + 1}, "
     "column 1", MANY_YAML),
], ids=["billion laughs", "recursive alias", "deep", "many keys"])
def test_yaml_beyond_the_limits_is_refused(tmp_path, capsys, monkeypatch, text, where,
                                           message):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "f.yml").write_text(text)
    assert one_line_error(capsys, ["speeds", "f.yml"]) == (
        f"bikecore speeds: error: f.yml, {where}: {message}")


@pytest.mark.parametrize("suffix, form", [(".toml", "[parameters]\n{} = 1\n"),
                                          (".txt", "{} = 1\n"), (".yml", "{}: 1\n")])
def test_thousands_of_unknown_names_get_one_suggestion(tmp_path, capsys, monkeypatch,
                                                       suffix, form):
    monkeypatch.chdir(tmp_path)
    names = ["lamda", *(f"Ibxx{i}" for i in range(1, 4000))]
    (tmp_path / f"f{suffix}").write_text("".join(form.format(n) if k == 0 or suffix != ".toml"
                                                 else f"{n} = 1\n"
                                                 for k, n in enumerate(names)))
    line = 2 if suffix == ".toml" else 1
    assert one_line_error(capsys, ["speeds", f"f{suffix}"]) == (
        f"bikecore speeds: error: f{suffix}, line {line}: unknown parameter names 'lamda' "
        f"(did you mean 'lam'?), 'Ibxx1', 'Ibxx2', 'Ibxx3', 'Ibxx4' and 3995 more: allowed "
        f"names are {NAMES}")


def test_a_measured_set_beyond_the_limits_is_refused(tmp_path):
    (tmp_path / "m.toml").write_text(_deep_header(100_000))
    with pytest.raises(FileFormatError) as err:
        measured_format.read(tmp_path / "m.toml")
    assert str(err.value) == f"{tmp_path / 'm.toml'}, line 1: {DEEP_TOML}"


def test_study_text_from_the_page_is_limited(capsys):
    from bikecore.design import study_from_text

    with pytest.raises(FileFormatError) as err:
        study_from_text(_deep_header(100_000), "study text")
    assert str(err.value) == f"study text, line 1: {DEEP_TOML}"
    with pytest.raises(FileFormatError) as err:
        study_from_text("#" * (MAX_FILE_BYTES + 1), "study text")
    assert str(err.value) == (f"study text: the text has {MAX_FILE_BYTES + 1} characters: "
                              f"bikecore reads at most {MAX_FILE_BYTES}")


# --------------------------------------------------------------------------
# Uploads to the app


def _url(data: bytes) -> str:
    return "data:application/octet-stream;base64," + base64.b64encode(data).decode()


@pytest.fixture
def uploads():
    folder = UploadFolder()
    yield folder
    folder.remove()


@pytest.mark.parametrize("text, message", [
    (_deep_header(100_000), f"deep.toml, line 1: {DEEP_TOML}"),
    ("wheelbase = 1.0\n" + "".join(f"k{i} = 1\n" for i in range(MAX_ENTRIES + 5)),
     f"deep.toml, line {MAX_ENTRIES + 1}: {MANY}"),
])
def test_uploads_beyond_the_limits_are_refused(uploads, text, message):
    with pytest.raises(FileFormatError) as err:
        uploads.read(_url(text.encode()), "deep.toml")
    assert str(err.value) == message


def test_an_upload_over_the_cap_is_refused_before_decoding(uploads):
    with pytest.raises(FileFormatError) as err:
        uploads.read(_url(b"#" * (MAX_FILE_BYTES + 1024)), "big.toml")
    assert str(err.value) == (f"upload 'big.toml' is larger than {MAX_FILE_BYTES // 1024} "
                              f"KiB: parameter files are a few KiB")


# --------------------------------------------------------------------------
# Resuming a sweep: its manifest and parts

SWEEP = ["sweep", "benchmark", "--vary", "lam=0.1:0.6:9", "--chunk-size", "3",
         "--workers", "1", "--quiet"]
DELETE = "; delete it and run the sweep again to compute chunk 0 anew"




@pytest.fixture
def parts(interrupted_parts, tmp_path):
    copy = tmp_path / "s.nc.parts"
    shutil.copytree(interrupted_parts, copy)
    return copy


def _no_manifest(parts: Path, why: str) -> str:
    return (f"bikecore sweep: error: sweep parts folder {parts} has no readable manifest.json "
            f"({why}): remove the folder, or pass force=True (--force) to start the sweep over")


@needs_fifo
def test_a_manifest_that_is_a_fifo_is_refused(parts, tmp_path):
    (parts / "manifest.json").unlink()
    _fifo(parts / "manifest.json")
    assert _run([*SWEEP, "--out", "s.nc"], tmp_path) == _no_manifest(
        Path(parts.name), f"the file is a FIFO (named pipe), {NOT_REGULAR}")


def test_a_deeply_nested_manifest_is_refused(parts, tmp_path, capsys):
    (parts / "manifest.json").write_text("[" * 100_000)
    assert one_line_error(capsys, [*SWEEP, "--out", str(tmp_path / "s.nc")]) == _no_manifest(
        parts, f"{parts / 'manifest.json'}, line 1: invalid JSON: nested too deeply (more "
        f"than {MAX_DEPTH} levels of objects and arrays)")


def test_a_manifest_over_its_cap_is_refused(parts, tmp_path, capsys):
    from bikecore.sweep.resume import MANIFEST_BYTES

    (parts / "manifest.json").write_text(" " * (MANIFEST_BYTES + 1))
    assert one_line_error(capsys, [*SWEEP, "--out", str(tmp_path / "s.nc")]) == _no_manifest(
        parts, f"the file has {MANIFEST_BYTES + 1} bytes: a sweep manifest has at most "
        f"{MANIFEST_BYTES} bytes")


def _rewrite(part: Path, **entries: bytes) -> None:
    """Replace entries of the archive ``part`` by raw bytes (deflated)."""
    with zipfile.ZipFile(part) as archive:
        kept = {name: archive.read(name) for name in archive.namelist()}
    kept.update({f"{k}.npy": v for k, v in entries.items()})
    with zipfile.ZipFile(part, "w", zipfile.ZIP_DEFLATED) as archive:
        for name, data in kept.items():
            archive.writestr(name, data)


def _npy_header(shape: tuple[int, ...]) -> bytes:
    import io

    buffer = io.BytesIO()
    np.lib.format.write_array_header_1_0(
        buffer, {"descr": "<f8", "fortran_order": False, "shape": shape})
    return buffer.getvalue()


def test_a_part_too_large_for_its_sweep_is_refused(parts, tmp_path, capsys):
    part = parts / "chunk-000000.npz"
    with part.open("ab") as f:
        f.write(b"\0" * (1 << 20))
    line = one_line_error(capsys, [*SWEEP, "--out", str(tmp_path / "s.nc")])
    assert re.fullmatch(
        rf"bikecore sweep: error: sweep part {re.escape(str(part))} is not a part of this "
        rf"sweep: it has {part.stat().st_size} bytes, and a part of this sweep at most "
        rf"\d+{re.escape(DELETE)}", line), line


def test_an_entry_that_inflates_beyond_the_part_is_refused(parts, tmp_path, capsys):
    part = parts / "chunk-000000.npz"
    _rewrite(part, weave=_npy_header((1 << 21,)) + b"\0" * (8 << 21))  # 16 MiB of zeros
    line = one_line_error(capsys, [*SWEEP, "--out", str(tmp_path / "s.nc")])
    assert re.fullmatch(
        rf"bikecore sweep: error: sweep part {re.escape(str(part))} is damaged: its entry "
        rf"weave\.npy has {len(_npy_header((1 << 21,))) + (8 << 21)} bytes, more than a part "
        rf"of this sweep holds \(\d+\){re.escape(DELETE)}", line), line


def test_an_entry_whose_header_asks_for_terabytes_is_refused(parts, tmp_path, capsys):
    part = parts / "chunk-000000.npz"
    _rewrite(part, weave=_npy_header((10 ** 12,)) + b"\0" * 24)
    assert one_line_error(capsys, [*SWEEP, "--out", str(tmp_path / "s.nc")]) == (
        f"bikecore sweep: error: sweep part {part} is damaged: its entry weave.npy is "
        f"shorter than its shape ({10 ** 12},) says{DELETE}")


def test_the_manifest_is_still_read(parts, tmp_path, capsys):
    """A whole parts folder resumes: the limits leave real manifests and parts alone."""
    definition = json.loads((parts / "manifest.json").read_text())
    assert isinstance(definition, dict)
    assert main([*SWEEP, "--out", str(tmp_path / "s.nc")]) == 0
    assert (tmp_path / "s.nc").exists()


def test_thousands_of_unknown_study_keys_are_named_five_at_a_time(tmp_path, capsys):
    from bikecore.data import data_text

    text = data_text("studies/midracer.toml")
    extra = "".join(f"zz{i:05d} = 1\n" for i in range(3000))
    (tmp_path / "s.toml").write_text(extra + text)
    assert main(["design", str(tmp_path / "s.toml")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and len(err) < 1000
    assert "unknown key zz00000, zz00001, zz00002, zz00003, zz00004 and 2995 more" in err


def test_a_message_quoting_a_huge_value_is_cut(tmp_path, capsys):
    from bikecore.data import data_text

    text = data_text("studies/midracer.toml").replace(
        'short = "midracer-short"', 'short = "' + "m" * 200_000 + '"', 1)
    (tmp_path / "s.toml").write_text(text)
    assert main(["design", str(tmp_path / "s.toml")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and len(err) < 2200
    shown = f"'{'m' * 27}...{'m' * 28}'"
    assert f"bicycle = {shown} is not a known" in err


@needs_dev
@pytest.mark.parametrize("command", ["design", "handling", "speeds"])
def test_bad_input_is_told_before_the_heavy_imports(tmp_path, command):
    # Bad input is answered at once: the plotting library is not even imported.
    (tmp_path / "zero.toml").symlink_to("/dev/zero")
    done = subprocess.run([sys.executable, "-X", "importtime", "-m", "bikecore", command,
                           "zero.toml"], cwd=tmp_path, capture_output=True, text=True,
                          timeout=TIMEOUT)
    assert done.returncode == 2
    imported = {line.split("|")[-1].strip() for line in done.stderr.splitlines()
                if line.startswith("import time:")}
    assert "bikecore.parameters" in imported and "matplotlib" not in imported
