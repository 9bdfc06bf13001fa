"""The command line: JSON outputs, tables, and one-line errors with status 2."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from commands import run

import bikecore
from bikecore.cli import main


def objects(out):
    return [json.loads(line) for line in out.splitlines() if line.strip()]


def test_matrices_json(capsys, reference):
    code, out, _ = run(capsys, "matrices", "benchmark", "--json")
    assert code == 0
    (obj,) = objects(out)
    assert obj["bike"] == "benchmark"
    for name in ("M", "C1", "K0", "K2"):
        np.testing.assert_allclose(obj[name], reference["matrices"][name], atol=1e-12)


def test_eig_json_with_speed_list_and_range(capsys, reference):
    code, out, _ = run(capsys, "eig", "benchmark", "benchmark", "--speeds", "0,1,2.5", "--json")
    assert code == 0
    objs = objects(out)
    assert len(objs) == 2
    obj = objs[0]
    assert obj["speeds"] == [0.0, 1.0, 2.5]
    assert len(obj["eigenvalues"]) == 3 and all(len(r) == 4 for r in obj["eigenvalues"])
    assert all(len(pair) == 2 for r in obj["eigenvalues"] for pair in r)
    assert obj["modes"][1].count("weave") == 2
    v1 = np.sort_complex([complex(*z) for z in obj["eigenvalues"][1]])
    published = np.sort_complex([complex(*z) for z in reference["eigenvalues"]["v1"]])
    np.testing.assert_allclose(v1, published, atol=1e-11)
    code, out, _ = run(capsys, "eig", "benchmark", "--speeds", "0:10:11", "--json")
    assert objects(out)[0]["speeds"] == pytest.approx(list(range(11)))


def test_speeds_json(capsys, reference):
    code, out, _ = run(capsys, "speeds", "benchmark", "--json")
    assert code == 0
    (obj,) = objects(out)
    ref = reference["speeds"]
    assert set(obj) >= {"bike", "weave", "capsize", "bifurcation", "weave_frequency",
                        "stable_range"}
    assert obj["weave"] == pytest.approx(ref["weave"], abs=1e-10)
    assert obj["capsize"] == pytest.approx(ref["capsize"], abs=1e-10)
    assert obj["bifurcation"] == pytest.approx(ref["bifurcation"], abs=1e-10)
    assert obj["weave_frequency"] == pytest.approx(ref["weave_frequency"], abs=1e-10)
    assert obj["stable_range"] == pytest.approx([ref["weave"], ref["capsize"]], abs=1e-10)


def test_speeds_null_where_none(capsys, tmp_path, benchmark):
    # Zero trail and a vertical steer axis: no self-stability at all.
    from bikecore.parameters import ParameterSet, write_parameter_file

    p = dict(benchmark, c=-0.05)
    path = tmp_path / "negative-trail.toml"
    write_parameter_file(ParameterSet(values=p, uncertainties={}, name="x", source="test"), path)
    code, out, _ = run(capsys, "speeds", str(path), "--json")
    assert code == 0
    (obj,) = objects(out)
    assert obj["weave"] is None and obj["stable_range"] is None


def test_sensitivity_json(capsys):
    import bikecore

    code, out, _ = run(capsys, "sensitivity", "benchmark", "--json")
    assert code == 0
    (obj,) = objects(out)
    assert set(obj["weave"]) == set(bikecore.PARAMETERS)
    assert set(obj["capsize"]) == set(bikecore.PARAMETERS)


def test_tables_are_readable(capsys):
    code, out, _ = run(capsys, "speeds", "benchmark")
    assert code == 0 and "weave speed" in out and "4.2923825363" in out
    code, out, _ = run(capsys, "eig", "benchmark", "--speeds", "5")
    assert "capsize" in out and "caster" in out


@pytest.mark.parametrize("argv, message", [
    (["speeds", "no-such-bike"], "no-such-bike"),
    (["eig", "benchmark", "--speeds", "1:2"], "START:STOP:COUNT"),
    (["eig", "benchmark", "--speeds", "nan"], "not finite"),
    (["eig", "benchmark", "--speeds", "0:1:0"], "COUNT 0 must be >= 1"),
    (["frobnicate"], "invalid choice: 'frobnicate'"),
    (["speeds", "benchmark", "--colour"], "unrecognized arguments: --colour"),
])
def test_bad_input_exits_2_with_one_line(capsys, argv, message):
    with pytest.raises(SystemExit) as exc:
        code = main(argv)
        raise SystemExit(code)
    assert exc.value.code == 2
    _, err = capsys.readouterr()
    assert len(err.strip().splitlines()) == 1, err
    assert message in err
    assert "Traceback" not in err


def test_unwritable_output_exits_2(capsys, tmp_path):
    code, _, err = run(capsys, "convert", "benchmark", "--out",
                       str(tmp_path / "missing-folder" / "x.toml"))
    assert code == 2 and len(err.strip().splitlines()) == 1


def test_module_entry_point():
    run = subprocess.run([sys.executable, "-m", "bikecore", "matrices", "benchmark", "--json"],
                         capture_output=True, text=True, check=True)
    assert json.loads(run.stdout)["bike"] == "benchmark"


def test_design_help_names_newton_and_ipopt(capsys):
    with pytest.raises(SystemExit):
        main(["design", "--help"])
    out = " ".join(capsys.readouterr().out.split())
    assert "Newton's method on the square system" in out
    assert "otherwise (or if Newton fails) by IPOPT on least squares" in out


def test_cli_package_entry_point():
    run = subprocess.run([sys.executable, "-m", "bikecore.cli", "list"],
                         capture_output=True, text=True, check=True)
    assert "benchmark" in run.stdout.split()


def test_negative_speeds_as_separate_argument(capsys, benchmark):
    """``--speeds -5:5:3`` reads as ``--speeds=-5:5:3``; the eigenvalues are right."""
    code, out, err = run(capsys, "eig", "benchmark", "--speeds", "-5:5:3", "--json")
    assert code == 0, err
    (obj,) = objects(out)
    assert obj["speeds"] == [-5.0, 0.0, 5.0]
    want = np.linalg.eigvals(bikecore.state_matrices(benchmark, obj["speeds"]))
    for row, expected in zip(obj["eigenvalues"], want):
        got = np.sort_complex([complex(*z) for z in row])
        np.testing.assert_allclose(got, np.sort_complex(expected), atol=1e-9)
    code, out, _ = run(capsys, "eig", "benchmark", "--speeds", "-5,-1", "--json")
    assert code == 0 and objects(out)[0]["speeds"] == [-5.0, -1.0]


def test_ctrl_c_is_one_line_and_exit_status_130(capsys):
    import argparse

    from bikecore.cli import _run

    def interrupted(args, run):
        raise KeyboardInterrupt

    args = argparse.Namespace(command="design", func=interrupted)
    assert _run(args) == 130
    assert capsys.readouterr().err == "bikecore design: interrupted\n"


@pytest.mark.slow
def test_ctrl_c_during_a_long_command_leaves_no_traceback(tmp_path):
    import signal
    import time

    proc = subprocess.Popen([sys.executable, "-m", "bikecore", "handling", "benchmark",
                             "--speeds", "1:10:1000"], cwd=tmp_path,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(6)  # well past start-up: the command is computing
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130 and err == "bikecore handling: interrupted\n"


def test_a_long_error_message_is_cut_saying_so(capsys):
    import argparse

    from bikecore.cli import MAX_MESSAGE, _run
    from bikecore.errors import ParameterError

    def long_error(args, run):
        raise ParameterError("x" * (MAX_MESSAGE + 50))

    assert _run(argparse.Namespace(command="speeds", func=long_error)) == 2
    err = capsys.readouterr().err
    assert err == f"bikecore speeds: error: {'x' * MAX_MESSAGE}... (and 50 more characters)\n"
