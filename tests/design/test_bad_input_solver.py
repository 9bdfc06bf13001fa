"""Bad solver options and bad names, with their exact messages.

Part of the bad-input catalogue (``tests/cli/test_bad_input_catalogue.py`` is
the original): a study's ``[solver]`` table passes only the IPOPT options of
:data:`bikecore.design.tables.OPTIONS`, each of its type and in its
range, checked before IPOPT runs (exit status 2, one line); names that go
into files hold no control characters, and text written as TOML reads back
as itself.
"""

from __future__ import annotations

import math
import re
import shutil
import subprocess
import tomllib
from pathlib import Path

import casadi as ca
import pytest
from commands import one_line_error

import bikecore
from bikecore import design
from bikecore.app import bicycle, study
from bikecore.cli import main
from bikecore.data import data_text
from bikecore.design.tables import FILE_OPTIONS, OPTIONS, check_options, markdown_table
from bikecore.errors import FileFormatError, ParameterError
from bikecore.parameters import ParameterSet, read_parameter_file, write_parameter_file
from bikecore.parameters.formats.toml import toml_key, toml_string

ALLOWED = ", ".join(OPTIONS)
NAME_RULE = ("a name is one line, without control characters (U+0000-U+001F, "
             "U+007F-U+009F), line and paragraph separators (U+2028, U+2029) or controls "
             "of bidirectional text (U+061C, U+200E, U+200F, U+202A-U+202E, U+2066-U+2069)")
MIDRACER = data_text("studies/midracer.toml")
#: The Midracer with one target: not a square system, so IPOPT solves it.
LEAST_SQUARES = MIDRACER.replace('configurations = ["short", "long"]',
                                 'configurations = ["short"]')


def _study(tmp_path: Path, solver: str, text: str = LEAST_SQUARES) -> Path:
    path = tmp_path / "study.toml"
    path.write_text(text + "\n[solver]\n" + solver + "\n")
    return path


def _unknown(key: str, value: str, why: str = "is not allowed") -> str:
    return f"[solver]: {key} = {value} {why}: allowed are {ALLOWED}"


REFUSED = "writes, reads or loads files and is refused"

# (name, [solver] lines, the message after "<file>: ")
CASES = [
    ("unknown option", "print_level = 5", _unknown("print_level", "5")),
    ("misspelt option", "tolerance = 1e-6", _unknown("tolerance", "1e-06")),
    ("output_file", 'output_file = "/tmp/x.txt"', _unknown("output_file", "'/tmp/x.txt'", REFUSED)),
    ("option_file_name", 'option_file_name = "/etc/passwd"',
     _unknown("option_file_name", "'/etc/passwd'", REFUSED)),
    ("hsllib", 'hsllib = "/tmp/lib.so"', _unknown("hsllib", "'/tmp/lib.so'", REFUSED)),
    ("pardisolib", 'pardisolib = "/tmp/lib.so"', _unknown("pardisolib", "'/tmp/lib.so'", REFUSED)),
    ("CasADi's jit", "jit = true", _unknown("jit", "True")),
    ("CasADi's prefix", '"ipopt.tol" = 1e-3', _unknown("ipopt.tol", "0.001")),
    ("a key with a newline", '"a\\nb" = 1', _unknown("'a\\nb'", "1")),
    ("string for a number", 'tol = "small"',
     "[solver]: tol = 'small': give a finite number > 0, IPOPT's desired convergence "
     "tolerance (relative)"),
    ("bool for a number", "tol = true",
     "[solver]: tol = True: give a finite number > 0, IPOPT's desired convergence "
     "tolerance (relative)"),
    ("float for an integer", "max_iter = 2.5",
     "[solver]: max_iter = 2.5: give an integer >= 0 and <= 2147483647, IPOPT's maximum "
     "number of iterations (also bounds Newton's method on the square system)"),
    ("number for a choice", "linear_solver = 1",
     "[solver]: linear_solver = 1: give one of 'mumps', 'spral', IPOPT's linear solver used "
     "for step computations (the two built into CasADi's IPOPT; the others load a library)"),
    ("negative tolerance", "tol = -1",
     "[solver]: tol = -1: give a finite number > 0, IPOPT's desired convergence tolerance "
     "(relative)"),
    ("infinite tolerance", "tol = inf",
     "[solver]: tol = inf: give a finite number > 0, IPOPT's desired convergence tolerance "
     "(relative)"),
    ("nan", "mu_init = nan",
     "[solver]: mu_init = nan: give a finite number > 0, IPOPT's initial value for the "
     "barrier parameter"),
    ("above the range", "bound_frac = 0.75",
     "[solver]: bound_frac = 0.75: give a finite number > 0 and <= 0.5, IPOPT's desired "
     "minimum relative distance from the initial point to bound"),
    ("integer out of range", "max_iter = 3000000000",
     "[solver]: max_iter = 3000000000: give an integer >= 0 and <= 2147483647, IPOPT's "
     "maximum number of iterations (also bounds Newton's method on the square system)"),
    ("a solver loaded from a library", 'linear_solver = "ma27"',
     "[solver]: linear_solver = 'ma27': give one of 'mumps', 'spral', IPOPT's linear solver "
     "used for step computations (the two built into CasADi's IPOPT; the others load a "
     "library)"),
    ("a scaling loaded from a library", 'nlp_scaling_method = "equilibration-based"',
     "[solver]: nlp_scaling_method = 'equilibration-based': give one of 'gradient-based', "
     "'none', IPOPT's the technique used for scaling the NLP (equilibration-based loads a "
     "library: not offered)"),
]


@pytest.mark.parametrize("name, solver, message", CASES, ids=[c[0] for c in CASES])
def test_bad_solver_options(tmp_path, capsys, name, solver, message):
    path = _study(tmp_path, solver)
    assert one_line_error(capsys, ["design", str(path)]) == \
        f"bikecore design: error: {path}: {message}"


def test_a_solver_that_is_not_a_table(tmp_path, capsys):
    path = tmp_path / "study.toml"
    path.write_text(LEAST_SQUARES.replace('name = "midracer"', 'name = "midracer"\nsolver = 3'))
    assert one_line_error(capsys, ["design", str(path)]) == (
        f"bikecore design: error: {path}: solver = 3 is a int: it must be a table of IPOPT "
        f"options, of {ALLOWED}")


def test_the_file_options_touch_no_file(tmp_path, capsys):
    """IPOPT would write the log, print the option file and load the library: nothing runs."""
    log, secret = tmp_path / "ipopt.log", tmp_path / "secret.txt"
    secret.write_text("hunter2 1\n")
    for solver in (f'output_file = "{log}"\nfile_print_level = 5',
                   f'option_file_name = "{secret}"'):
        assert main(["design", str(_study(tmp_path, solver))]) == 2
        out = capsys.readouterr()
        assert "hunter2" not in out.out + out.err
    assert not log.exists()


@pytest.mark.skipif(shutil.which("cc") is None, reason="needs a C compiler")
def test_hsllib_loads_no_library(tmp_path):
    ran = tmp_path / "constructor-ran"
    source = tmp_path / "lib.c"
    source.write_text('#include <stdio.h>\n__attribute__((constructor)) static void f(void) '
                      f'{{ FILE *h = fopen("{ran}", "w"); if (h) fclose(h); }}\n')
    lib = tmp_path / "lib.so"
    subprocess.run(["cc", "-shared", "-fPIC", "-o", str(lib), str(source)], check=True)
    path = _study(tmp_path, f'hsllib = "{lib}"\nlinear_solver = "ma27"')
    assert main(["design", str(path)]) == 2
    assert not ran.exists()


def test_good_options_are_passed_to_ipopt(tmp_path):
    s = design.load_study(_study(tmp_path, 'tol = 1e-9\nmax_iter = 50\nlinear_solver = "spral"'))
    assert s.solver == {"tol": 1e-9, "max_iter": 50, "linear_solver": "spral"}
    r = design.solve(s, "ipopt")
    assert r.status == "success" and r.solver == design.METHOD_LEAST_SQUARES


def test_the_libraries_options_are_checked_alike():
    s = design.load_study("midracer")
    with pytest.raises(ParameterError, match=re.escape(
            f"IPOPT options: hsllib = '/tmp/lib.so' {REFUSED}: allowed are {ALLOWED}")):
        design.solve(s, hsllib="/tmp/lib.so")
    with pytest.raises(ParameterError, match=re.escape(
            "IPOPT options: max_iter = -1: give an integer >= 0 and <= 2147483647")):
        design.solve(s, max_iter=-1)
    # A study made by hand, not read from a file, is checked when it is solved
    # (keyword options are strings; a table made by hand may have other keys).
    import dataclasses
    with pytest.raises(ParameterError, match=re.escape(
            f"study midracer: [solver]: 3 = 1 is not allowed: allowed are {ALLOWED}")):
        design.solve(dataclasses.replace(s, solver={3: 1}))
    forged = dataclasses.replace(s, solver={"output_file": "/tmp/x"})
    with pytest.raises(ParameterError, match=re.escape(
            f"study midracer: [solver]: output_file = '/tmp/x' {REFUSED}")):
        design.solve(forged)


def test_the_allowed_options_are_only_numbers():
    assert not set(FILE_OPTIONS) & set(OPTIONS)
    assert OPTIONS["linear_solver"].choices == ("mumps", "spral")
    assert "equilibration-based" not in OPTIONS["nlp_scaling_method"].choices
    # The defaults that are not the study's to change: IPOPT prints nothing.
    fixed = {"print_level", "sb"}
    defaults = {k: v for k, v in design.IPOPT_DEFAULTS.items() if k not in fixed}
    assert check_options(defaults, "defaults", ParameterError) == defaults
    assert fixed.isdisjoint(OPTIONS)


def _edges(option):
    if option.kind is str:
        return list(option.choices)
    low = option.low if not math.isinf(option.low) else -1e300
    values = [low + (1 if option.kind is int else 1e-300 if low == 0 else 0)
              if option.low_open else low]
    values.append(option.high if not math.isinf(option.high) else 1e300)
    return [option.kind(v) for v in values if option.value(option.kind(v)) is not None]


def test_ipopt_takes_every_allowed_value_at_the_ends_of_its_range():
    x = ca.SX.sym("x", 2)
    nlp = {"x": x, "f": (x[0] - 1) ** 2 + (x[1] - 2) ** 2, "g": x[0] + x[1]}
    for key, option in OPTIONS.items():
        values = _edges(option)
        assert values, key
        for value in values:
            opts = {"print_level": 0, "sb": "yes", "max_iter": 5, key: value}
            solver = ca.nlpsol("s", "ipopt", nlp, {"print_time": False,
                                                   "error_on_fail": False, "ipopt": opts})
            solver(x0=[0.5, 0.5], lbx=[-5, -5], ubx=[5, 5], lbg=-10, ubg=10)
            assert solver.stats()["return_status"] != "Invalid_Option", (key, value)


def test_the_documented_options_are_the_table():
    doc = (Path(__file__).resolve().parents[2] / "docs" / "design.md").read_text()
    assert markdown_table() in doc


# Names: a control character or a line separator is refused where a name enters.
NAME_CASES = [
    ("study name", ('name = "midracer"', 'name = "mid\\nracer"'),
     f"study name 'mid\\nracer' holds the control character U+000A: {NAME_RULE}"),
    ("title", ('title = "Midracer short', 'title = "Mid\\u2029racer short'),
     "title \"Mid\\u2029racer short and lo...wracer's weave speed (eq. 3)\" "
     f"holds the paragraph separator U+2029: {NAME_RULE}"),
    ("configuration name", ('short = "midracer-short"', '"short\\u0085" = "midracer-short"'),
     f"configuration name 'short\\x85' holds the control character U+0085: {NAME_RULE}"),
    ("design name", ("[designs.paper]", '[designs."paper\\u007f"]'),
     f"design name 'paper\\x7f' holds the control character U+007F: {NAME_RULE}"),
    ("right-to-left override", ('short = "midracer-short"', '"\\u202egnp.exe" = "midracer-short"'),
     f"configuration name '\\u202egnp.exe' holds the control of bidirectional text U+202E: "
     f"{NAME_RULE}"),
    ("too long", ('name = "midracer"', 'name = "' + "m" * 1001 + '"'),
     f"study name 'mmmmmmmmmmmmmmmmmmmmmmmmmmm...mmmmmmmmmmmmmmmmmmmmmmmmmmmm' is 1001 characters "
     f"long (a name has at most 1000): {NAME_RULE}"),
]


@pytest.mark.parametrize("name, change, message", NAME_CASES, ids=[c[0] for c in NAME_CASES])
def test_control_characters_in_study_names(tmp_path, capsys, name, change, message):
    path = tmp_path / "study.toml"
    assert change[0] in MIDRACER
    path.write_text(MIDRACER.replace(change[0], change[1], 1))
    assert one_line_error(capsys, ["design", str(path)]) == \
        f"bikecore design: error: {path}: {message}"


@pytest.mark.parametrize("text, problem", [
    ("evil\n[solver]", "the control character U+000A"), ("a\tb", "the control character U+0009"),
    ("a\u2028b", "the line separator U+2028"), ("a\x00", "the control character U+0000")])
def test_control_characters_in_a_parameter_set_name(tmp_path, capsys, text, problem):
    with pytest.raises(ParameterError, match=re.escape(
            f"parameter set name {text!r} holds {problem}: {NAME_RULE}")):
        ParameterSet(bikecore.benchmark_parameters(), name=text)
    path = tmp_path / "bike.toml"
    write_parameter_file(ParameterSet(bikecore.benchmark_parameters(), name="x"), path)
    path.write_text(path.read_text().replace('name = "x"', f"name = {toml_string(text)}"))
    assert one_line_error(capsys, ["speeds", str(path)]) == (
        f"bikecore speeds: error: {path}: parameter set name {text!r} holds {problem}: "
        f"{NAME_RULE}")


def test_text_written_as_toml_reads_back_on_one_line(tmp_path):
    every = "".join(chr(c) for c in range(0xA0)) + '\u2028\u2029"\\ é [solver]'
    quoted = toml_string(every)
    assert len(quoted.splitlines()) == 1
    assert tomllib.loads(f"a = {quoted}\n{toml_key(every)} = 1") == {"a": every, every: 1}
    assert toml_key("short-1_b") == "short-1_b" and toml_key("a b") == '"a b"'
    # A source that tries to start a table stays in its string.
    injected = 'x"\nhsllib = "/tmp/lib.so"\n[solver]\nhsllib = "/tmp/lib.so"'
    pset = ParameterSet(bikecore.benchmark_parameters(), name='a "quoted" \\ name',
                        source=injected)
    path = write_parameter_file(pset, tmp_path / "bike.toml")
    assert read_parameter_file(path) == pset
    assert "solver" not in tomllib.loads(path.read_text())
    assert not any(line.startswith(("[solver]", "hsllib")) for line in
                   path.read_text().splitlines())


def test_the_pages_bicycle_name_stays_in_its_comment():
    state = dict(bicycle.load_shipped("benchmark").state)
    state["name"] = 'a "quoted" \\ name'
    text = study.with_current(MIDRACER, state)
    assert "# The page's bicycle, \"a \\\"quoted\\\" \\\\ name\".\n" in text
    s = study.read_text(text)
    assert s.solver == {} and list(s.configurations) == ["short", "long", "current"]
    state["name"] = 'evil\n[solver]\nhsllib = "/tmp/lib.so"\n#'
    with pytest.raises(ParameterError, match=re.escape("holds the control character U+000A")):
        study.with_current(MIDRACER, state)
    assert study.text_update("add-current", "midracer", MIDRACER, state)[1].className == "error"


def test_a_study_file_reader_error_is_a_file_format_error(tmp_path):
    with pytest.raises(FileFormatError, match=re.escape(_unknown("sb", "'no'"))):
        design.load_study(_study(tmp_path, 'sb = "no"'))


@pytest.mark.parametrize("options, message", [
    ({"xatol": "small"}, "Nelder-Mead option xatol = 'small': give a finite number >= 0 "
                         "(absolute tolerance on the simplex's size)"),
    ({"fatol": math.nan}, "Nelder-Mead option fatol = nan: give a finite number >= 0 "
                          "(absolute tolerance on the objective's spread)"),
    ({"maxfev": 0}, "Nelder-Mead option maxfev = 0: give an integer >= 1 and <= 2147483647 "
                    "(largest number of evaluations)"),
    ({"maxfev": 10.5}, "Nelder-Mead option maxfev = 10.5: give an integer >= 1 and <= "
                       "2147483647 (largest number of evaluations)"),
])
def test_bad_nelder_mead_options(options, message):
    with pytest.raises(ParameterError, match=re.escape(message)):
        design.solve(design.load_study("midracer"), "nelder-mead", **options)
