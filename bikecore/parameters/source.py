"""Reading a text file for a parser: size, decoding, TOML, and where an error is.

Every file reader of :mod:`bikecore.parameters` (and any other bikecore
reader of TOML) goes through this module. :func:`read_text` reads a file of
at most :data:`MAX_FILE_BYTES` bytes as UTF-8 (a byte order mark is
dropped), refusing missing, unreadable, undecodable and empty files with a
:class:`~bikecore.errors.FileFormatError` that names the file and, for
decoding, the line. :func:`parse_toml` parses TOML text and turns every
parse failure into a ``FileFormatError`` ("file: invalid TOML: ...", with
the line and column, and for a key given twice both of its lines);
:func:`read_toml_text` does both and also returns a :data:`LineOf`
function, which :func:`relocate` uses to move an error about a named entry
to "file, line N: ...".
"""

from __future__ import annotations

import os
import re
import tomllib
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Union

from bikecore.errors import BikecoreError, FileFormatError, ParameterTypeError
from bikecore.parameters.checks import show

PathLike = Union[str, "os.PathLike[str]"]

#: (name, section) -> the line of that entry in the file, or None.
LineOf = Callable[[Union[str, None], str], Union[int, None]]

#: The largest file a reader reads, in bytes.
MAX_FILE_BYTES = 16 * 2 ** 20


def as_path(path: PathLike) -> Path:
    """Return ``path`` as a Path, or raise ParameterTypeError for a non-path."""
    if isinstance(path, bytes) or not isinstance(path, (str, os.PathLike)):
        raise ParameterTypeError(
            f"file path {show(path)} is a {type(path).__name__}: give a str or "
            f"pathlib.Path")
    return Path(path)


def _read_bytes(path: Path, subject: str, noun: str) -> bytes:
    try:
        size = path.stat().st_size
        if size > MAX_FILE_BYTES:
            raise FileFormatError(
                f"{subject} has {size} bytes: a {noun} has at most {MAX_FILE_BYTES} bytes")
        data = path.read_bytes()
    except FileNotFoundError:
        raise FileFormatError(f"{subject} does not exist") from None
    except IsADirectoryError:
        raise FileFormatError(f"{subject} is a directory: give the path of a file") from None
    except PermissionError:
        raise FileFormatError(f"{subject} cannot be read: permission denied") from None
    except OSError as err:
        raise FileFormatError(f"{subject} cannot be read: {err.strerror or err}") from None
    except ValueError as err:  # e.g. an embedded NUL character
        raise FileFormatError(f"{noun} path {str(path)!r} is not valid: {err}") from None
    if path.is_dir():  # some systems read directories as empty files
        raise FileFormatError(f"{subject} is a directory: give the path of a file")
    return data


def read_text(path: Path, expected: str, *, noun: str = "parameter file",
              subject: str | None = None) -> str:
    """Return the text of file ``path``, decoded as UTF-8.

    Parameters
    ----------
    path : pathlib.Path
        The file.
    expected : str
        What the file should hold, for the message about an empty file.
    noun : str, optional
        What the file is, for messages ("parameter file").
    subject : str, optional
        How messages about a missing or unreadable file start; default
        ``f"{noun} {path}"``.

    Raises
    ------
    FileFormatError
        If the file is missing, a directory, unreadable, larger than
        :data:`MAX_FILE_BYTES`, not UTF-8 (naming the line) or empty.
    """
    data = _read_bytes(path, subject or f"{noun} {path}", noun)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as err:
        line = data.count(b"\n", 0, err.start) + 1
        raise FileFormatError(
            f"{path}, line {line}: the file is not UTF-8 text (byte "
            f"0x{data[err.start]:02x} cannot be decoded): save it as UTF-8") from None
    text = text.removeprefix("\ufeff")
    if not text.strip():
        raise FileFormatError(f"{path}: the file is empty: expected {expected}")
    return text


def relocate(err: BikecoreError, where: Path | str, line_of: LineOf) -> BikecoreError:
    """Return a copy of ``err`` whose message starts with the file and, if known, line."""
    name, section = err.parameter, err.section or "parameters"
    line = line_of(name, section) if name is not None else None
    at = f"{where}, line {line}" if line else f"{where}"
    return type(err)(f"{at}: {err}", parameter=name, section=section)


def no_lines(name: str | None, section: str) -> int | None:
    """A :data:`LineOf` that knows no lines: errors are placed in the file only."""
    return None


# --------------------------------------------------------------------------
# TOML: where keys are, and what a parse error means


_TOML_HEADER = re.compile(r"^\s*\[\s*([^\[\]]*?)\s*\]\s*(?:#.*)?$")
_TOML_KEY = re.compile(r"""^\s*("[^"]*"|'[^']*'|[A-Za-z0-9_-]+)\s*=""")
_AT_LINE = re.compile(r"\(at line (\d+), column (\d+)\)")


def toml_keys(text: str) -> Iterator[tuple[str, str, int]]:
    """Yield (table, key, line) of simple ``key = value`` lines (a heuristic)."""
    table = ""
    in_multiline = None
    for number, line in enumerate(text.split("\n"), 1):
        if in_multiline:
            if line.count(in_multiline) % 2 == 1:
                in_multiline = None
            continue
        header = _TOML_HEADER.match(line)
        if header:
            table = header.group(1).strip().strip("\"'")
            continue
        key = _TOML_KEY.match(line)
        if key:
            yield table, key.group(1).strip("\"'"), number
            rest = line[key.end():]
            for quote in ('"""', "'''"):
                if rest.count(quote) % 2 == 1:
                    in_multiline = quote


def toml_line_of(text: str) -> LineOf:
    """Return a :data:`LineOf` for TOML ``text``: key ``name`` in table ``section``."""
    def line_of(name: str | None, section: str) -> int | None:
        for table, key, number in toml_keys(text):
            if key == name and table == section:
                return number
        return None
    return line_of


def _toml_duplicate(text: str) -> str | None:
    """Describe the first key defined twice in one table, if one is found."""
    seen: dict[tuple[str, str], int] = {}
    for table, key, number in toml_keys(text):
        if (table, key) in seen:
            where = f"table [{table}]" if table else "the top level"
            return (f"key {key} is defined twice in {where}, on lines "
                    f"{seen[table, key]} and {number}")
        seen[table, key] = number
    return None


@dataclass(frozen=True)
class TomlProblem:
    """A TOML parse failure: tomllib's message and the text it was about."""

    message: str  #: tomllib's message, with its "(at line L, column C)"
    text: str  #: the document

    @property
    def line(self) -> int | None:
        """The line tomllib names, or the last line for "at end of document"."""
        found = _AT_LINE.search(self.message)
        if found:
            return int(found.group(1))
        if "(at end of document)" in self.message:
            return max(1, len(self.text.splitlines()))
        return None


def describe_toml_problem(problem: TomlProblem) -> str:
    """``invalid TOML: <tomllib's message>``, naming both lines of a key given twice."""
    message = problem.message.replace(
        "(at end of document)", f"(at end of document, line {len(problem.text.splitlines())})")
    if message.startswith(("Cannot overwrite", "Cannot declare")):
        duplicate = _toml_duplicate(problem.text)
        message = (f"{duplicate} ({message})" if duplicate else
                   f"{message}: a key or table is defined twice")
    return f"invalid TOML: {message}"


def describe_toml_problem_with_line(problem: TomlProblem) -> str:
    """``invalid TOML at line L, column C: <problem>: '<the line>'`` (or "at the end")."""
    msg, lines = problem.message, problem.text.splitlines()
    found = _AT_LINE.search(msg)
    if found:
        n = int(found.group(1))
        line = lines[n - 1] if 0 < n <= len(lines) else ""
        return (f"invalid TOML at line {n}, column {found.group(2)}: "
                f"{_AT_LINE.sub('', msg).strip()}: {line!r}")
    if "(at end of document)" in msg:
        return (f"invalid TOML at the end, line {problem.line}: "
                f"{msg.replace('(at end of document)', '').strip()}")
    return f"invalid TOML: {msg}"


def parse_toml(text: str, where: Path | str,
               describe: Callable[[TomlProblem], str] = describe_toml_problem
               ) -> dict[str, Any]:
    """Parse TOML ``text``; raise FileFormatError ``"<where>: <describe(problem)>"``.

    Parameters
    ----------
    text : str
        The document.
    where : pathlib.Path or str
        The file (or other name of the text) that messages start with.
    describe : callable, optional
        Turns a :class:`TomlProblem` into the message after ``where``:
        :func:`describe_toml_problem` (the default) or
        :func:`describe_toml_problem_with_line`.

    Raises
    ------
    FileFormatError
        If the text is not TOML 1.0, is nested too deeply, or holds a number
        Python refuses (e.g. a 5000-digit integer).
    """
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise FileFormatError(f"{where}: {describe(TomlProblem(str(err), text))}") from None
    except RecursionError:
        raise FileFormatError(f"{where}: invalid TOML: nested too deeply") from None
    except ValueError as err:  # e.g. a 5000-digit integer
        raise FileFormatError(f"{where}: invalid TOML: {err}") from None


def read_toml_text(path: PathLike, expected: str,
                   describe: Callable[[TomlProblem], str] = describe_toml_problem
                   ) -> tuple[dict[str, Any], LineOf]:
    """Read and parse a TOML file: its data and where each key is.

    Parameters
    ----------
    path : str or os.PathLike
        The file, UTF-8 TOML 1.0.
    expected : str
        What the file should hold (for the message about an empty file).
    describe : callable, optional
        As for :func:`parse_toml`.

    Returns
    -------
    data : dict
        What ``tomllib`` reads.
    line_of : LineOf
        ``line_of(key, table)`` is the line of ``key = ...`` in ``[table]``
        (``""`` for the top level), or None; for :func:`relocate`.

    Raises
    ------
    FileFormatError
        See :func:`read_text` and :func:`parse_toml`.
    ParameterTypeError
        If ``path`` is not a str or os.PathLike.
    """
    path = as_path(path)
    text = read_text(path, expected)
    return parse_toml(text, path, describe), toml_line_of(text)


__all__ = [
    "LineOf", "MAX_FILE_BYTES", "PathLike", "TomlProblem", "as_path",
    "describe_toml_problem", "describe_toml_problem_with_line", "no_lines",
    "parse_toml", "read_text", "read_toml_text", "relocate", "toml_keys", "toml_line_of",
]
