"""How the tests run the command line in this process.

:func:`run` gives the exit status and what was printed; :func:`one_line_error`
is how the bad-input catalogue runs it: one line on standard error, exit 2.
"""

from __future__ import annotations

from bikecore.cli import main


def run(capsys, *argv) -> tuple[int, str, str]:
    """``bikecore ARGV`` (each argument as a string): its exit status, standard output and error."""
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def one_line_error(capsys, argv) -> str:
    """The one line ``bikecore ARGV`` prints on standard error; it must exit with status 2."""
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse's own errors
        code = exc.code
    err = capsys.readouterr().err
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]
