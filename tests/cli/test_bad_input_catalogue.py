"""Every class of bad input, through the command line, with its exact message.

Each case is a parameter file (the benchmark written by ``bikecore convert``,
then changed in one place) or a command line, and the one line the program
must print on standard error before exiting with status 2.
"""

from __future__ import annotations

import re

import pytest
from commands import one_line_error
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bikecore.cli import main

NAMES = ("w, c, lam, g, rR, mR, IRxx, IRyy, xB, zB, mB, IBxx, IByy, IBzz, IBxz, "
         "xH, zH, mH, IHxx, IHyy, IHzz, IHxz, rF, mF, IFxx, IFyy")

# (name, change to the benchmark file as (old line, new line), expected message)
FILE_CASES = [
    ("wheelbase", ("w = 1.02", "w = -1.02"),
     "line 8: parameter w = -1.02: the wheelbase must be positive (m)"),
    ("mass", ("mB = 85.0", "mB = 0.0"),
     "line 18: parameter mB = 0.0: the rear frame's mass must be positive (kg)"),
    ("radius", ("rF = 0.35", "rF = -0.35"),
     "line 30: parameter rF = -0.35: a wheel radius must not be negative (m)"),
    ("skate with a spin moment", ("rF = 0.35", "rF = 0.0"),
     "line 30: parameters rF = 0.0, IFyy = 0.28: the front wheel has zero radius and a "
     "spin moment; a wheel of zero radius (a skate) must have IFyy = 0, its spin angular "
     "momentum IFyy/rF per unit speed being undefined otherwise"),
    ("nan", ("rF = 0.35", "rF = nan"), "line 30: parameter rF = nan: it must be a finite number"),
    ("inf", ("rF = 0.35", "rF = inf"), "line 30: parameter rF = inf: it must be a finite number"),
    ("not positive definite", ("IBxz = 2.4", "IBxz = 20.0"),
     "line 22: parameters IBxx = 9.2, IBzz = 2.8, IBxz = 20.0: the rear frame's inertia "
     "tensor is not positive semi-definite, IBxx IBzz - IBxz**2 = -374.24 must not be "
     "negative (kg**2 m**4); it is broken by 14.25 kg m**2 (54.3 % of 26.2544), where "
     "uncertainties are not stated 5 % is taken as measurement noise: more than measurement "
     "noise"),
    ("wheel triangle inequality", ("IRyy = 0.12", "IRyy = 0.2"),
     "line 15: parameters IRxx = 0.0603, IRyy = 0.2: the rear wheel's principal moments IRxx, "
     "IRyy and IRzz = IRxx must satisfy the triangle inequality, which requires IRyy <= 2 "
     "IRxx (kg m**2); it is broken by 0.0794 kg m**2 (65.8 % of 0.1206), where uncertainties "
     "are not stated 5 % is taken as measurement noise: more than measurement noise"),
    ("tilt", ("lam = 0.3141592653589793", "lam = 1.7"),
     "line 10: parameter lam = 1.7 rad (97.4028 deg): the steer axis tilt must lie strictly "
     "between -pi/2 and pi/2 rad (-90 and 90 deg)"),
    ("string", ("c = 0.08", 'c = "0.08"'),
     "line 9: parameter c = '0.08' is a str: it must be a real number (m)"),
    ("bool", ("c = 0.08", "c = true"),
     "line 9: parameter c = True is a bool: it must be a real number (m)"),
    ("unknown name", ("c = 0.08", "trail = 0.08"),
     f"line 9: unknown parameter name 'trail': allowed names are {NAMES}"),
    ("missing name", ("c = 0.08", ""), f"parameter set lacks c: all of {NAMES} are required"),
    ("duplicated name", ("c = 0.08", "c = 0.08\nc = 0.09"),
     "invalid TOML: key c is defined twice in table [parameters], on lines 9 and 10"),
    ("syntax", ("c = 0.08", "c = = 0.08"), "invalid TOML: Invalid value (at line 9, column 5)"),
    # Values whose terms would overflow the model in double precision: the rule of scale.
    ("huge trail", ("c = 0.08", "c = 1e308"),
     "line 9: parameter c = 1e+308: a length must lie within 100 wheelbases of zero, "
     "|c| <= 102 m, or the model's terms overflow or underflow in double precision"),
    ("huge mass", ("mB = 85.0", "mB = 1e308"),
     "line 18: parameter mB = 1e+308: the rear frame's mass must lie between 1e-06 and "
     "1e+06 kg, or the model's terms overflow or underflow in double precision"),
    ("tiny wheelbase", ("w = 1.02", "w = 1e-300"),
     "line 8: parameter w = 1e-300: the wheelbase must lie between 0.001 and 1000 m, or "
     "the model's terms overflow or underflow in double precision"),
]


# Breaks of the rules on moments that measured data can make: a warning (one
# line on standard error, the analysis goes on) without --strict, the rule's
# own message as an error with it. (name, change, warning, strict error)
TOLERATED_CASES = [
    ("triangle inequality through IByy", ("IBzz = 2.8", "IBzz = 30.0"),
     "parameters IBxx = 9.2, IByy = 11.0, IBzz = 30.0, IBxz = 2.4: the rear frame's principal "
     "moments of inertia 30.2733, 11 and 8.92667 break the triangle inequality: 30.2733 "
     "exceeds the sum of the other two, 19.9267 (kg m**2); it is broken by 10.35 kg m**2 "
     "(51.9 % of 19.9267); IByy does not enter the linearized equations, so no result "
     "depends on it; IByy from 21.3467 to 39.2 kg m**2 would make the rear frame a rigid body",
     "line 20: parameters IBxx = 9.2, IByy = 11.0, IBzz = 30.0, IBxz = 2.4: the rear frame's "
     "principal moments of inertia 30.2733, 11 and 8.92667 break the triangle inequality: "
     "30.2733 exceeds the sum of the other two, 19.9267 (kg m**2)"),
    ("wheel triangle inequality within noise", ("IFyy = 0.28", "IFyy = 0.2866"),
     "parameters IFxx = 0.1405, IFyy = 0.2866: the front wheel's principal moments IFxx, IFyy "
     "and IFzz = IFxx must satisfy the triangle inequality, which requires IFyy <= 2 IFxx "
     "(kg m**2); it is broken by 0.0056 kg m**2 (1.99 % of 0.281), where uncertainties are "
     "not stated 5 % is taken as measurement noise: within measurement noise, so the values "
     "are used as given",
     "line 33: parameters IFxx = 0.1405, IFyy = 0.2866: the front wheel's principal moments "
     "IFxx, IFyy and IFzz = IFxx must satisfy the triangle inequality, which requires IFyy "
     "<= 2 IFxx (kg m**2)"),
]




@pytest.mark.parametrize("name, change, message", FILE_CASES, ids=[c[0] for c in FILE_CASES])
def test_bad_parameter_file(clean, tmp_path, capsys, name, change, message):
    old, new = change
    assert old in clean
    path = tmp_path / "bike.toml"
    path.write_text(clean.replace(old, new, 1))
    line = one_line_error(capsys, ["speeds", str(path)])
    assert line.startswith(f"bikecore speeds: error: {path}")
    assert message in line


@pytest.mark.parametrize("name, change, warning, error", TOLERATED_CASES,
                         ids=[c[0] for c in TOLERATED_CASES])
def test_tolerated_breaks_warn_and_strict_refuses(clean, tmp_path, capsys, name, change,
                                                  warning, error):
    old, new = change
    assert old in clean
    path = tmp_path / "bike.toml"
    path.write_text(clean.replace(old, new, 1))
    assert main(["speeds", str(path)]) == 0
    out, err = capsys.readouterr()
    assert "weave speed" in out
    assert err.splitlines() == [f"bikecore speeds: warning: {path}: {warning}"]
    line = one_line_error(capsys, ["speeds", str(path), "--strict"])
    assert line == f"bikecore speeds: error: {path}, {error}"


@pytest.mark.parametrize("content, suffix, message", [
    (b"", ".toml", "the file is empty: expected a [parameters] table"),
    (b"\xff\xfe[parameters]\n", ".toml", "line 1: the file is not UTF-8 text (byte 0xff"),
    (b"values:\n  w: [1.02\n  c: 0.08\n", ".yml",
     "line 3, column 4: invalid YAML (while parsing a flow sequence)"),
    (b"w = 1.02\nc 0.08\n", ".txt", "line 2"),
    (b"w,c\n1,2\n", ".csv", "neither a shipped bicycle nor an existing file"),
], ids=["empty", "not utf-8", "yaml syntax", "txt syntax", "unknown suffix"])
def test_unreadable_files(tmp_path, capsys, content, suffix, message):
    path = tmp_path / f"bike{suffix}"
    path.write_bytes(content)
    if suffix == ".csv":
        path.unlink()
    assert message in one_line_error(capsys, ["speeds", str(path)])


@pytest.mark.parametrize("argv, message", [
    (["speeds", "nosuch"], "bicycle 'nosuch' is neither a shipped bicycle nor an existing "
     "file: shipped bicycles are benchmark, lowracer, midracer-short, midracer-long, tms"),
    (["frobnicate"], "invalid choice: 'frobnicate'"),
    (["speeds", "benchmark", "--colour"], "unrecognized arguments: --colour"),
    ([], "the following arguments are required: COMMAND"),
    (["eig", "benchmark", "--speeds", ""], "--speeds '' is empty"),
    (["eig", "benchmark", "--speeds", "1,nan"], "--speeds '1,nan' has a value that is not finite"),
    (["eig", "benchmark", "--speeds", "0:1:0"], "COUNT 0 must be >= 1"),
    (["eig", "benchmark", "--speeds", "0:10:100000000"], "--speeds '0:10:100000000': COUNT "
     "100000000 is more than 100000 speeds, the most a command evaluates at once"),
    (["eig", "benchmark", "--speeds", "1e308"], "speed 1e+308 m/s is beyond what bikecore "
     "evaluates: forward speeds must lie within +-10000 m/s"),
    (["convert", "benchmark", "--out", "/nonexistent-folder/x.toml"],
     "output file /nonexistent-folder/x.toml cannot be written"),
    (["plot", "benchmark", "--out", "/nonexistent-folder/x.png"],
     "output file /nonexistent-folder/x.png cannot be written"),
    (["plot", "benchmark", "--out", "x.gif"], "has suffix '.gif'"),
])
def test_bad_command_lines(capsys, argv, message):
    assert message in one_line_error(capsys, argv)


def test_existing_output_is_kept(tmp_path, capsys):
    path = tmp_path / "keep.toml"
    path.write_text("mine\n")
    line = one_line_error(capsys, ["convert", "benchmark", "--out", str(path)])
    assert "exists already: pass force=True (--force on the command line)" in line
    assert path.read_text() == "mine\n"


TOKENS = st.sampled_from([
    "speeds", "eig", "matrices", "sensitivity", "convert", "plot", "list", "--json",
    "--speeds", "0:10:3", "1,2", "nan", "-1", "::", "benchmark", "lowracer", "nosuch",
    "--out", "--force", "--kind", "side", "eig", "", "-", "--", "\x00", "é", "1e400",
    "sweep", "sweep-plot", "--vary", "lam=0.1:0.5:2", "c=x", "--samples", "3", "design", "zz",
])


@settings(max_examples=150, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(TOKENS, max_size=6), st.text(max_size=12))
def test_fuzzed_command_lines_never_crash(tmp_path_factory, capsys, argv, extra):
    # Outputs, if any, go to a scratch folder; status is 0 or 2, never a traceback.
    folder = tmp_path_factory.mktemp("fuzz")
    argv = [str(folder / "out.png") if a == "--out-target" else a for a in argv + [extra]]
    argv = [a for a in argv if not re.fullmatch(r"/.*", a)]
    if "--out" in argv:
        i = argv.index("--out")
        argv[i + 1:i + 2] = [str(folder / "f.png")]
    try:
        code = main(argv)
    except SystemExit as exc:
        code = exc.code
    assert code in (0, 2)
    err = capsys.readouterr().err
    assert "Traceback" not in err


# --------------------------------------------------------------------------
# Writes and resumes: a damaged part of an interrupted sweep, a scheduler that
# cannot be reached, the demo's existing figures. Each ends before anything is
# computed or written, and leaves what was there as it was.

SWEEP = ["sweep", "benchmark", "--vary", "lam=0.1:0.6:9", "--chunk-size", "3",
         "--workers", "1", "--quiet"]




def _npz(path):
    import numpy as np

    with np.load(path, allow_pickle=False) as npz:
        return {k: npz[k] for k in npz.files}


def _resave(path, drop=(), **change):
    import numpy as np

    arrays = {k: v for k, v in _npz(path).items() if k not in drop}
    for key, how in change.items():
        arrays[key] = how(arrays[key])
    np.savez(path, **arrays)


def _at(i, value):
    def change(arr):
        arr = arr.copy()
        arr[i] = value
        return arr
    return change


def _restamp(stamp):
    import json

    import numpy as np

    meta = json.loads(str(stamp))
    return np.array(json.dumps({**meta, "sweep": "0123456789abcdef"}))


DELETE = "; delete it and run the sweep again to compute chunk 0 anew"

# (name, damage done to the parts folder, expected message after "sweep part PARTS/")
PART_CASES = [
    ("empty", lambda p: (p / "chunk-000000.npz").write_bytes(b""),
     "chunk-000000.npz is damaged: it is empty (0 bytes)" + DELETE),
    ("garbage", lambda p: (p / "chunk-000000.npz").write_bytes(b"\x00\x01garbage" * 40),
     "chunk-000000.npz is damaged: it is not a NumPy .npz archive (it begins "
     "b'\\x00\\x01ga')" + DELETE),
    ("truncated", lambda p: (p / "chunk-000000.npz").write_bytes(
        (p / "chunk-000000.npz").read_bytes()[:300]),
     "chunk-000000.npz is damaged: it is truncated or corrupt (File is not a zip file)"
     + DELETE),
    ("not a file", lambda p: ((p / "chunk-000000.npz").unlink(),
                              (p / "chunk-000000.npz").mkdir()),
     "chunk-000000.npz is damaged: it is not a file" + DELETE),
    ("no stamp", lambda p: _resave(p / "chunk-000000.npz", drop=("bikecore_part",)),
     "chunk-000000.npz is not a part bikecore wrote: it has no bikecore_part entry"
     + DELETE),
    ("other sweep", lambda p: _resave(p / "chunk-000000.npz", bikecore_part=_restamp),
     "chunk-000000.npz is not a part of this sweep: it was written for sweep "
     "'0123456789abcdef', this sweep is 'SWEEP'" + DELETE),
    ("renamed", lambda p: (p / "chunk-000001.npz").replace(p / "chunk-000000.npz"),
     "chunk-000000.npz is not chunk 0: its stamp says chunk 1" + DELETE),
    ("beyond the plan", lambda p: (p / "chunk-000001.npz").replace(p / "chunk-000007.npz"),
     "chunk-000007.npz is not a part of this sweep: it is chunk 7 and the sweep has "
     "chunks 0 to 2; delete it and run the sweep again"),
    ("missing array", lambda p: _resave(p / "chunk-000000.npz", drop=("capsize",)),
     "chunk-000000.npz is damaged: it lacks capsize" + DELETE),
    ("wrong shape", lambda p: _resave(p / "chunk-000000.npz", weave=lambda a: a[:2]),
     "chunk-000000.npz is damaged: weave has shape (2,), not (3,)" + DELETE),
    ("wrong type", lambda p: _resave(p / "chunk-000000.npz",
                                     valid=lambda a: a.astype(float)),
     "chunk-000000.npz is damaged: valid is float64, not bool" + DELETE),
    ("infinite speed", lambda p: _resave(p / "chunk-000000.npz",
                                         weave=_at(2, float("inf"))),
     "chunk-000000.npz is damaged: weave is inf at point 2 (speeds are finite or NaN; "
     "only stable_high may be inf)" + DELETE),
    ("speed where not physical", lambda p: _resave(
        p / "chunk-000000.npz", valid=_at(1, False), weave=_at(1, 2.5)),
     "chunk-000000.npz is damaged: weave is 2.5 at point 1 where valid is 0 (speeds are "
     "NaN where the parameters are not physical)" + DELETE),
]


@pytest.mark.parametrize("name, damage, message", PART_CASES,
                         ids=[c[0] for c in PART_CASES])
def test_damaged_sweep_parts(interrupted_parts, tmp_path, capsys, monkeypatch, name, damage,
                             message):
    import json
    import shutil

    from bikecore.sweep import local
    from bikecore.sweep.resume import sweep_digest

    parts = tmp_path / "s.nc.parts"
    shutil.copytree(interrupted_parts, parts)
    damage(parts)
    before = sorted(p.name for p in parts.iterdir())
    monkeypatch.setattr(local, "compute_chunk", None)  # computing would raise TypeError
    line = one_line_error(capsys, [*SWEEP, "--out", str(tmp_path / "s.nc")])
    digest = sweep_digest(json.loads((parts / "manifest.json").read_text()))
    assert line == (f"bikecore sweep: error: sweep part {parts}/"
                    + message.replace("SWEEP", digest))
    assert sorted(p.name for p in parts.iterdir()) == before
    assert not (tmp_path / "s.nc").exists()


def test_sweep_parts_without_manifest(interrupted_parts, tmp_path, capsys):
    import shutil

    parts = tmp_path / "s.nc.parts"
    shutil.copytree(interrupted_parts, parts)
    (parts / "manifest.json").unlink()
    line = one_line_error(capsys, [*SWEEP, "--out", str(tmp_path / "s.nc")])
    assert line == (
        f"bikecore sweep: error: sweep parts folder {parts} has no readable manifest.json "
        f"(the file does not exist): remove the folder, or pass force=True (--force) to "
        f"start the sweep over")
    assert sorted(p.name for p in parts.iterdir()) == ["chunk-000000.npz",
                                                       "chunk-000001.npz"]


@pytest.mark.parametrize("address, message", [
    ("nonsense", "Dask scheduler address 'nonsense' is not valid (missing port number in "
     "address 'nonsense'): give an address such as tcp://HOST:8786"),
    ("tcp://127.0.0.1:99999", "Dask scheduler address 'tcp://127.0.0.1:99999' is not "
     "valid (port 99999 is not between 1 and 65535): give an address such as "
     "tcp://HOST:8786"),
    ("tcp://127.0.0.1:CLOSED", "cannot connect to the Dask scheduler at "
     "'tcp://127.0.0.1:CLOSED': Timed out trying to connect to tcp://127.0.0.1:CLOSED "
     "after 1 s (is it running? the wait is Dask's distributed.comm.timeouts.connect)"),
], ids=["no port", "port out of range", "closed port"])
def test_unreachable_scheduler(tmp_path, capsys, address, message):
    import socket

    dask = pytest.importorskip("dask")
    pytest.importorskip("distributed")
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        closed = str(s.getsockname()[1])
    address, message = address.replace("CLOSED", closed), message.replace("CLOSED", closed)
    with dask.config.set({"distributed.comm.timeouts.connect": "1s"}):
        line = one_line_error(capsys, [*SWEEP[:-3], "--quiet", "--out",
                                        str(tmp_path / "s.nc"), "--scheduler", address])
    assert line == f"bikecore sweep: error: {message}"
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("existing, message", [
    ("figure4-lowracer.png", "output file OUT/figure4-lowracer.png exists: pass --force "
     "to replace it"),
    ("midracer-design-map.png", "output file OUT/midracer-design-map.png exists: pass "
     "--force to replace it"),
    ("", "output folder OUT is a file, not a folder: give a folder for the figures"),
], ids=["first figure", "design map", "folder is a file"])
def test_demo_keeps_existing_output(tmp_path, capsys, existing, message):
    out = tmp_path / "figures"
    if existing:
        out.mkdir()
        (out / existing).write_text("mine")
    else:
        out.write_text("mine")
    line = one_line_error(capsys, ["demo", "--out", str(out)])
    assert line == "bikecore demo: error: " + message.replace("OUT", str(out))
    assert (out / existing if existing else out).read_text() == "mine"
    assert len(list(tmp_path.rglob("*"))) == (2 if existing else 1)
