"""Reading a user's file for a parser: size, decoding, limits, TOML, and where an error is.

Every reader of a user's file goes through this module.
:func:`read_bytes` reads a regular file only (a FIFO, device or directory
is refused without being read), at most its cap (:data:`MAX_FILE_BYTES`);
:func:`read_text` decodes it as UTF-8 (a byte order mark is dropped),
refusing missing, unreadable, undecodable and empty files with a
:class:`~bikecore.errors.FileFormatError` that names the file and, for
decoding, the line. :func:`check_limits` refuses TOML or JSON text nested
deeper than :data:`MAX_DEPTH` or holding more than :data:`MAX_ENTRIES`
entries before a parser sees it. :func:`parse_toml` checks the limits,
parses TOML text and turns every parse failure into a ``FileFormatError``
("file: invalid TOML: ...", with the line and column, and for a key given
twice both of its lines);
:func:`read_toml_text` does both and also returns a :data:`LineOf`
function, which :func:`relocate` uses to move an error about a named entry
to "file, line N: ...".
"""

from __future__ import annotations

import os
import re
import stat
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

#: The largest file a reader reads, in bytes: parameter files, measured sets,
#: study files and a sweep's manifest (real ones have a few KiB).
MAX_FILE_BYTES = 256 * 1024
#: The most levels of nesting in a TOML, YAML or JSON text: the parts of a
#: dotted key or table header, and arrays and tables inside one another (real
#: files have two or three).
MAX_DEPTH = 32
#: The most keys, tables and values in a TOML or YAML text (real parameter
#: files have about 30, study files tens to a few hundred).
MAX_ENTRIES = 10_000

def as_path(path: PathLike) -> Path:
    """Return ``path`` as a Path, or raise ParameterTypeError for a non-path."""
    if isinstance(path, bytes) or not isinstance(path, (str, os.PathLike)):
        raise ParameterTypeError(
            f"file path {show(path)} is a {type(path).__name__}: give a str or "
            f"pathlib.Path")
    return Path(path)


_KINDS = ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a FIFO (named pipe)"),
          (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
          (stat.S_ISSOCK, "a socket"))


def _kind(mode: int) -> str:
    """What a file of ``mode`` is, in words: ``"a FIFO (named pipe)"``."""
    return next((words for test, words in _KINDS if test(mode)), "not a regular file")


def _not_regular(subject: str, mode: int) -> FileFormatError:
    if stat.S_ISDIR(mode):
        return FileFormatError(f"{subject} is a directory: give the path of a file")
    return FileFormatError(f"{subject} is {_kind(mode)}, not a regular file: give the "
                           f"path of a file")


def _open_regular(path: Path, subject: str) -> int:
    """A descriptor of the regular file ``path``; nothing else is opened."""
    if not stat.S_ISREG(mode := os.stat(path).st_mode):
        raise _not_regular(subject, mode)
    # O_NONBLOCK: a FIFO put in its place after the stat must not block the open.
    fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    mode = os.fstat(fd).st_mode
    if not stat.S_ISREG(mode):
        os.close(fd)
        raise _not_regular(subject, mode)
    return fd


def _read_at_most(fd: int, subject: str, noun: str, cap: int) -> bytes:
    """At most ``cap`` bytes of ``fd``; FileFormatError if there are more."""
    with os.fdopen(fd, "rb") as handle:
        size = os.fstat(fd).st_size  # 0 for some files that are not empty, as in /proc
        data = b"" if size > cap else handle.read(cap + 1)
    if data is None:  # a file of the kernel's that has nothing to read yet (/proc/kmsg)
        raise FileFormatError(f"{subject} cannot be read: it has no data now (it is not a "
                              f"file of stored text)")
    if size > cap or len(data) > cap:
        has = f"{size}" if size > cap else f"more than {cap}"
        raise FileFormatError(f"{subject} has {has} bytes: a {noun} has at most {cap} bytes")
    return data


def read_bytes(path: PathLike, *, noun: str = "parameter file", subject: str | None = None,
               cap: int = MAX_FILE_BYTES) -> bytes:
    """The bytes of the regular file ``path``, at most ``cap`` of them.

    Every reader of a user's file reads it with this function. A symbolic
    link is followed; a directory, FIFO, device or socket is refused without
    being read (and a FIFO is opened without blocking), and so is a file of
    more than ``cap`` bytes, after reading at most ``cap + 1``.

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    noun : str, optional
        What the file is, for messages ("parameter file").
    subject : str, optional
        How messages start; default ``f"{noun} {path}"``.
    cap : int, optional
        The most bytes accepted; default :data:`MAX_FILE_BYTES`.

    Raises
    ------
    FileFormatError
        If the file is missing, not a regular file, unreadable or too large;
        the message names it and, for a file that is not regular, what it is.
    """
    path = as_path(path)
    subject = subject or f"{noun} {path}"
    try:
        return _read_at_most(_open_regular(path, subject), subject, noun, cap)
    except FileFormatError:
        raise
    except FileNotFoundError:
        raise FileFormatError(f"{subject} does not exist") from None
    except PermissionError:
        raise FileFormatError(f"{subject} cannot be read: permission denied") from None
    except OSError as err:
        raise FileFormatError(f"{subject} cannot be read: {err.strerror or err}") from None
    except ValueError as err:  # e.g. an embedded NUL character
        raise FileFormatError(f"{noun} path {str(path)!r} is not valid: {err}") from None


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
    data = read_bytes(path, noun=noun, subject=subject)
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


# --------------------------------------------------------------------------
# Limits checked on the text before a parser sees it


# Strings and comments, which may hold any character: blanked before counting.
_TOML_QUOTED = re.compile(r'"""(?:[^\\]|\\.)*?"""|\'\'\'.*?\'\'\'|"(?:[^"\\\n]|\\.)*"'
                          r"|'[^'\n]*'|#[^\n]*", re.S)
_JSON_QUOTED = re.compile(r'"(?:[^"\\]|\\.)*"', re.S)
_BRACKET = re.compile(r"[\[\]{}]")
_TOML_ENTRY = re.compile(r"[=,]|^[ \t]*\[", re.M)
_JSON_ENTRY = re.compile(r"[:,]")
_PART = r'(?:[A-Za-z0-9_-]++|"")'
_DOTTED = re.compile(rf'(?<![A-Za-z0-9_".-]){_PART}(?:[ \t]*+\.[ \t]*+{_PART}){{{MAX_DEPTH}}}')


def _blank(quoted: re.Pattern[str], text: str) -> str:
    """``text`` with each string ``""`` and each comment removed, lines kept."""
    def blank(match: re.Match[str]) -> str:
        found = match.group()
        return ("" if found.startswith("#") else '""') + "\n" * found.count("\n")
    return quoted.sub(blank, text)


def _line(text: str, at: int) -> int:
    return text.count("\n", 0, at) + 1


def _too_deep(text: str) -> int | None:
    """The first offset in ``text`` nested more than :data:`MAX_DEPTH` levels, or None."""
    depth = 0
    for match in _BRACKET.finditer(text):
        depth = depth + 1 if match.group() in "[{" else max(depth - 1, 0)
        if depth > MAX_DEPTH:
            return match.start()
    dotted = _DOTTED.search(text) if text.count(".") > MAX_DEPTH else None
    return dotted.start() if dotted else None


def check_limits(text: str, where: Path | str, language: str = "TOML",
                 cap: int = MAX_FILE_BYTES) -> None:
    """Refuse ``text`` that a parser would take long to read, before it reads it.

    A ``language`` (``"TOML"`` or ``"JSON"``) text of more than ``cap``
    characters (default :data:`MAX_FILE_BYTES`), nested more than :data:`MAX_DEPTH`
    levels (arrays and tables; for TOML also the parts of a dotted key or
    table header), or with more than :data:`MAX_ENTRIES` keys, tables and
    array values is refused with a FileFormatError naming ``where``, the
    line and the limit. Strings and comments are not counted.
    """
    if len(text) > cap:
        raise FileFormatError(f"{where}: the text has {len(text)} characters: bikecore reads "
                              f"at most {cap}")
    toml = language == "TOML"
    bare = _blank(_TOML_QUOTED if toml else _JSON_QUOTED, text)
    deep = _too_deep(bare)
    if deep is not None:
        raise FileFormatError(
            f"{where}, line {_line(bare, deep)}: invalid {language}: nested too deeply (more "
            f"than {MAX_DEPTH} levels of {'tables, dotted keys' if toml else 'objects'} "
            f"and arrays)")
    check_entries(bare, where, _TOML_ENTRY if toml else _JSON_ENTRY)


def check_entries(text: str, where: Path | str, entry: re.Pattern[str]) -> None:
    """Refuse ``text`` with more than :data:`MAX_ENTRIES` matches of ``entry``, naming the line."""
    for count, match in enumerate(entry.finditer(text), 1):
        if count > MAX_ENTRIES:
            raise FileFormatError(
                f"{where}, line {_line(text, match.start())}: more than {MAX_ENTRIES} keys, "
                f"tables and array values: bikecore reads at most {MAX_ENTRIES} (a "
                f"parameter or study file has tens)")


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
        If the text is not TOML 1.0, is beyond the limits of :func:`check_limits`
        (too large, nested too deeply, too many entries), or holds a number
        Python refuses (e.g. a 5000-digit integer).
    """
    check_limits(text, where)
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


__all__ = ["MAX_DEPTH", "MAX_ENTRIES", "MAX_FILE_BYTES"]
