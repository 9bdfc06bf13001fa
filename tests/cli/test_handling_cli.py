"""``bikecore handling``: the JSON shape, errors as one line, figures, no overwrite."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from bikecore.cli import main


def test_json_shape_and_values(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["handling", "benchmark", "--speeds", "1,5", "--json"]) == 0
    obj = json.loads(capsys.readouterr().out)
    assert set(obj) == {"bike", "name", "file", "speeds", "gains", "hqm_peak",
                        "hqm_peak_frequency", "level", "closed_loop_stable", "warnings"}
    assert obj["bike"] == "benchmark" and obj["speeds"] == [1.0, 5.0]
    assert set(obj["gains"][1]) == {"steer", "roll_rate", "roll", "heading", "lateral"}
    # HumanControl's published gains at 5 m/s, to its digits (tests/rider/test_handling.py).
    assert round(obj["gains"][1]["heading"], 4) == 0.1849
    assert obj["closed_loop_stable"] == [False, True]
    assert obj["level"] == [None, 1]
    assert 4.68 < obj["hqm_peak"][1] < 4.69


def test_table(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["handling", "benchmark", "--speeds", "5"]) == 0
    out = capsys.readouterr().out
    assert "46.552" in out and "stable" in out


def test_nonpositive_speed_is_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["handling", "benchmark", "--speeds", "0,5"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("bikecore handling: error:")
    assert "speed 0 m/s is not positive" in err


def test_more_speeds_than_the_loops_are_closed_at_is_one_line(
        capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["handling", "benchmark", "--speeds", "1:10:1001"]) == 2
    assert capsys.readouterr().err == (
        "bikecore handling: error: --speeds '1:10:1001': 1001 speeds is more than 1000, the "
        "most the rider's loops are closed at in one command (each speed takes tens of "
        "milliseconds)\n")


def test_figures_written_and_kept(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["handling", "benchmark", "--speeds", "4,6", "--plot", str(tmp_path)]) == 0
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["handling-benchmark-hqm.png", "handling-peak.png"]
    capsys.readouterr()
    assert main(["handling", "benchmark", "--speeds", "4,6", "--plot", str(tmp_path)]) == 2
    assert "pass --force" in capsys.readouterr().err
    assert main(["handling", "benchmark", "--speeds", "4,6", "--plot", str(tmp_path),
                 "--force"]) == 0


def _validator() -> Any:
    from importlib import resources

    import jsonschema

    text = resources.files("bikecore.data").joinpath("schemas", "handling.schema.json")
    cls = jsonschema.Draft202012Validator
    schema = json.loads(text.read_text(encoding="utf-8"))
    cls.check_schema(schema)
    assert schema["additionalProperties"] is False
    return cls(schema, format_checker=cls.FORMAT_CHECKER)


def test_json_matches_its_schema(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["handling", "benchmark", "--speeds", "0.5,1,5", "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    v = _validator()
    v.validate(record)
    assert record["name"] == "benchmark" and record["file"] is None
    for change in (lambda r: r.update(extra=1), lambda r: r.pop("level"),
                   lambda r: r["gains"].__setitem__(1, {"steer": 1.0}),
                   lambda r: r["level"].__setitem__(1, 4)):
        bad = json.loads(json.dumps(record))
        change(bad)
        assert not v.is_valid(bad)


def test_csv_reads_back(capsys: pytest.CaptureFixture[str]) -> None:
    import csv
    import io

    assert main(["handling", "benchmark", "--speeds", "1,5", "--format", "csv"]) == 0
    rows = list(csv.DictReader(io.StringIO(capsys.readouterr().out)))
    assert [r["speed"] for r in rows] == ["1.0", "5.0"]
    assert rows[1]["level"] == "1" and rows[0]["level"] == ""
    assert rows[1]["closed_loop_stable"] == "1" and rows[0]["closed_loop_stable"] == "0"
    assert round(float(rows[1]["heading"]), 4) == 0.1849
