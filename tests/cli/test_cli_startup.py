"""Start-up: what the one-bicycle commands and ``import bikecore`` import.

``python -X importtime`` lists every module a process imports, on standard
error. The one-bicycle commands must import none of the heavy packages (the
design's, the sweep's, the figures' and the app's); building the parser of
every command imports none of the sweep, design, handling or app machinery.
"""

from __future__ import annotations

import subprocess
import sys

import pytest

import bikecore

#: The packages a one-bicycle command does without.
HEAVY = ("casadi", "scipy", "dask", "matplotlib", "xarray", "dash")
#: bikecore's machinery that only other commands need.
MACHINERY = ("bikecore.sweep", "bikecore.design", "bikecore.rider", "bikecore.app",
             "bikecore.plots", "bikecore.reports")


def _imported(argv: list[str], cwd: str) -> set[str]:
    """The modules ``python -X importtime ARGV`` imports."""
    proc = subprocess.run([sys.executable, "-X", "importtime", *argv], cwd=cwd,
                          capture_output=True, text=True, check=False)
    assert proc.returncode == 0, proc.stderr[-2000:]
    names = set()
    for line in proc.stderr.splitlines():
        if line.startswith("import time:") and line.count("|") == 2:
            names.add(line.rsplit("|", 1)[1].strip())
    return names


def _top(names: set[str]) -> set[str]:
    return {n.split(".")[0] for n in names}


@pytest.mark.parametrize("command", [["matrices", "benchmark"], ["eig", "benchmark"],
                                     ["speeds", "benchmark"], ["sensitivity", "benchmark"],
                                     ["convert", "benchmark", "--out", "b.toml"]],
                         ids=lambda c: c[0])
def test_one_bicycle_commands_import_no_heavy_package(command, tmp_path):
    names = _imported(["-m", "bikecore", *command], str(tmp_path))
    assert "bikecore.cli" in names
    assert sorted(_top(names) & set(HEAVY)) == []
    assert sorted(n for n in names if n.startswith(MACHINERY)) == []


def test_import_bikecore_imports_no_design_nor_heavy_package(tmp_path):
    names = _imported(["-c", "import bikecore"], str(tmp_path))
    assert sorted(_top(names) & set(HEAVY)) == []
    assert sorted(n for n in names if n.startswith(MACHINERY)) == []


def test_the_top_level_names_are_there_and_the_study_calls_are_the_designs():
    from bikecore import design

    for name in bikecore.__all__:
        assert getattr(bikecore, name) is not None
    assert bikecore.solve is design.solve and bikecore.load_study is design.load_study
    with pytest.raises(AttributeError, match="no_such_name"):
        bikecore.no_such_name  # noqa: B018


def test_the_top_level_calls_of_one_bicycle():
    bike = bikecore.load("benchmark")
    assert isinstance(bike, bikecore.ParameterSet)
    M, C1, K0, K2 = bikecore.canonical_matrices(bike)
    assert M.shape == (2, 2)
    speeds = bikecore.critical_speeds(bike)
    assert 4.29 < speeds.weave < 4.30
    assert bikecore.modes(bike, [0.0, 5.0]).eigenvalues.shape == (2, 4)
