"""The output state of one command (bikecore.cli.run.Run): warnings said once."""

from __future__ import annotations

import warnings

from bikecore.cli import main
from bikecore.cli.run import Run
from bikecore.errors import PhysicalSenseWarning


def test_each_bicycle_given_says_its_notes_and_the_analysis_repeats_none(capsys):
    assert main(["speeds", "browser", "browser", "--json"]) == 0
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 2 and err[0] == err[1]
    assert err[0].startswith("bikecore speeds: warning: browser: parameters IBxx = ")
    assert main(["eig", "browser", "--speeds", "1,2"]) == 0
    assert len(capsys.readouterr().err.splitlines()) == 1


def test_a_warning_is_printed_once_and_a_held_one_not_at_all(capsys):
    run = Run("speeds")
    with warnings.catch_warnings():
        warnings.showwarning = run.show_warning
        run.loaded("bike.toml", ["IBxx is small"])
        warnings.warn("some set: IBxx is small", PhysicalSenseWarning, stacklevel=1)
        for _ in range(2):
            warnings.warn("the cache folder is shared", UserWarning, stacklevel=1)
        with run.holding() as held:
            warnings.warn("listing", PhysicalSenseWarning, stacklevel=1)
    assert held == ["listing"]
    assert capsys.readouterr().err.splitlines() == [
        "bikecore speeds: warning: bike.toml: IBxx is small",
        "bikecore speeds: warning: the cache folder is shared"]


def test_the_csv_header_is_printed_before_the_first_row_only(capsys):
    assert main(["speeds", "benchmark", "lowracer", "--format", "csv"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 3 and lines[0].startswith("bike,name,file,")
