"""Many bicycles in one command: evaluated in one batch, printed as one at a time."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from bikecore.cli import main
from bikecore.cli.batch import run_batched
from bikecore.cli.run import Run
from bikecore.errors import BikecoreError, ParameterError
from bikecore.parameters import ParameterSet

SHIPPED = ["benchmark", "lowracer", "midracer-short", "midracer-long"]


@pytest.fixture
def bikes(tmp_path, benchmark):
    """Shipped bicycles and files, among them one without a weave speed."""
    from bikecore.parameters import ParameterSet, write_parameter_file

    files = []
    for k, c in enumerate((-0.05, 0.05, 0.11)):
        path = tmp_path / f"trail-{k}.toml"
        write_parameter_file(ParameterSet(dict(benchmark, c=c), name=f"trail {c}"), path)
        files.append(str(path))
    return SHIPPED + files + ["tests/data/ExampleBenchmark.txt"]


def out_of(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    assert code == 0 and err == ""
    return out


@pytest.mark.parametrize("command", [
    ["speeds", "--json"], ["speeds"], ["matrices", "--json"], ["matrices"],
    ["eig", "--speeds", "0,3,6", "--json"], ["eig", "--speeds", "0:8:5"],
])
def test_many_bicycles_print_what_each_prints_alone(capsys, bikes, command):
    name, options = command[0], command[1:]
    together = out_of(capsys, name, *bikes, *options)
    alone = "".join(out_of(capsys, name, bike, *options) for bike in bikes)
    assert together == alone


def test_speeds_are_computed_in_one_call(capsys, monkeypatch, bikes):
    from bikecore.cli import bikes as cli_bikes

    shapes = []
    real = cli_bikes.critical_speeds

    def counting(p):
        shapes.append(np.shape(p))
        return real(p)

    monkeypatch.setattr(cli_bikes, "critical_speeds", counting)
    out = out_of(capsys, "speeds", *bikes, "--json")
    assert shapes == [(len(bikes), 26)]
    assert [json.loads(line)["bike"] for line in out.splitlines()] == bikes


@pytest.mark.parametrize("bad, message", [
    ("no-such-bike", "no-such-bike"),
    ("tests/data/golden/cases.json", "suffix '.json'"),
])
def test_a_bad_bicycle_stops_after_the_ones_before(capsys, bad, message):
    code = main(["speeds", "benchmark", "lowracer", bad, "midracer-long", "--json"])
    out, err = capsys.readouterr()
    assert code == 2
    assert [json.loads(line)["bike"] for line in out.splitlines()] == ["benchmark",
                                                                       "lowracer"]
    assert len(err.strip().splitlines()) == 1 and message in err


def test_outputs_and_error_come_in_order():
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    run = subprocess.run(
        [sys.executable, "-m", "bikecore", "speeds", "benchmark", "no-such-bike", "lowracer",
         "--json"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
    lines = run.stdout.splitlines()
    assert run.returncode == 2 and len(lines) == 2
    assert json.loads(lines[0])["bike"] == "benchmark"
    assert lines[1].startswith("bikecore speeds: error: bicycle 'no-such-bike'")


def test_a_failing_batch_is_repeated_one_bicycle_at_a_time():
    def many(vectors):
        raise ParameterError("the batch fails")

    calls = []

    def one(pset):  # the set, checked with its uncertainties, which a vector lacks
        assert isinstance(pset, ParameterSet)
        calls.append(pset.vector().shape)
        if len(calls) == 2:
            raise ParameterError("the second bicycle fails")
        return pset.values["w"]

    reported = []
    with pytest.raises(BikecoreError, match="the second bicycle fails"):
        run_batched(["benchmark", "lowracer", "midracer-long"], many, one,
                    lambda bike, pset, r: reported.append((bike, r)), Run("speeds"))
    assert reported == [("benchmark", 1.02)]
    assert calls == [(26,), (26,)]
