"""bikecore's own parameter file format, TOML: reading and writing it.

A file has a ``[parameters]`` table of the 26 benchmark parameters, optional
top-level strings ``name`` and ``source``, and optional ``[uncertainties]``
and ``[extras]`` tables (``docs/file-formats.md``). :func:`read`
reads it through :mod:`bikecore.parameters.source`; :func:`text` gives the
text of a set (floats written as the shortest decimal that reads back as the
same double, so that :func:`read` reads the set back exactly) and
:func:`write` writes it atomically through :func:`bikecore.output.write_atomic`.
"""

from __future__ import annotations

import re
from pathlib import Path

from bikecore.errors import FileFormatError
from bikecore.output import write_text_atomic
from bikecore.parameters.checks import show, suggest
from bikecore.parameters.facts import PARAMETERS
from bikecore.parameters.formats import check_set, check_text
from bikecore.parameters.parameter_set import ParameterSet, build
from bikecore.parameters.source import PathLike, as_path, read_toml_text

#: The top-level keys of a bikecore parameter file.
TOP_LEVEL = ("name", "source", "parameters", "uncertainties", "extras")


def read(path: PathLike, strict: bool = False) -> ParameterSet:
    """Read a parameter set from bikecore's TOML format.

    The file has a ``[parameters]`` table of all 26 benchmark parameters
    (SI units, radians), optional top-level strings ``name`` and ``source``,
    an optional ``[uncertainties]`` table of standard deviations (same
    names, same units) and an optional ``[extras]`` table of other numbers.

    Parameters
    ----------
    path : str or os.PathLike
        The file to read, UTF-8 TOML 1.0.
    strict : bool
        Every broken physical-sense rule an error (:func:`validate`).

    Returns
    -------
    ParameterSet
        ``name`` defaults to the file's stem and ``source`` to its path.

    Raises
    ------
    FileFormatError
        If the file is missing, unreadable, not UTF-8, empty, not valid TOML
        (the message names the line and column; a key given twice is a TOML
        error), or has an unknown top-level key or a table of the wrong type.
    ParameterError, ParameterTypeError
        If a value is invalid (see :func:`validate`); the message starts with
        the file and, where it can be found, the line.
    """
    path = as_path(path)
    doc, line_of = read_toml_text(path, "a [parameters] table of benchmark parameters")
    for key in doc:
        if key not in TOP_LEVEL:
            raise FileFormatError(
                f"{path}: unknown top-level key {key!r}"
                f"{suggest(key, TOP_LEVEL)}: a bikecore parameter file has "
                f"a [parameters] table and optional name, source, "
                f"[uncertainties] and [extras]")
    if "parameters" not in doc:
        raise FileFormatError(
            f"{path}: there is no [parameters] table: list the benchmark "
            f"parameters {', '.join(PARAMETERS)} under [parameters]")
    for key in ("parameters", "uncertainties", "extras"):
        if key in doc and not isinstance(doc[key], dict):
            raise FileFormatError(
                f"{path}: {key} = {show(doc[key])} is a "
                f"{type(doc[key]).__name__}: it must be a table, [{key}]")
    for key in ("name", "source"):
        if key in doc and not isinstance(doc[key], str):
            raise FileFormatError(
                f"{path}: {key} = {show(doc[key])} is a "
                f"{type(doc[key]).__name__}: it must be a string")
    return build(path, line_of, strict=strict,
                  values=doc["parameters"],
                  uncertainties=doc.get("uncertainties", {}),
                  name=doc.get("name", path.stem),
                  source=doc.get("source", str(path)),
                  extras=doc.get("extras", {}))


def toml_string(text: str) -> str:
    r"""Return ``text`` as a TOML basic string, safe on one line.

    Quotes and backslashes are escaped, and so is every character that could
    end or hide a line: control characters (U+0000-U+001F, U+007F-U+009F)
    and the line and paragraph separators U+2028, U+2029 (as ``\uXXXX``).
    A name, a source or a key written with it reads back as the same text,
    and cannot start another line, table or key of the file; it is also safe
    inside a comment.

    Raises
    ------
    ParameterError
        If ``text`` holds a lone surrogate (not writable as UTF-8).

    Examples
    --------
    >>> print(toml_string('a "b"\n[solver]'))
    "a \"b\"\u000A[solver]"
    """
    out = ['"']
    for ch in check_text(text):
        code = ord(ch)
        if ch in '"\\':
            out.append("\\" + ch)
        elif code < 0x20 or 0x7F <= code <= 0x9F or code in (0x2028, 0x2029):
            out.append(f"\\u{code:04X}")
        else:
            out.append(ch)
    out.append('"')
    return "".join(out)


def toml_key(key: str) -> str:
    """Return ``key`` as a TOML key: bare if it is ``[A-Za-z0-9_-]+``, else quoted.

    Examples
    --------
    >>> toml_key("short"), toml_key("short.head_angle")
    ('short', '"short.head_angle"')
    """
    return key if re.fullmatch(r"[A-Za-z0-9_-]+", key) else toml_string(key)


def _toml_float(x: float) -> str:
    # repr is the shortest text that reads back as exactly the same double
    # (at most 17 significant digits) and is valid TOML for finite floats.
    return repr(float(x))


def text(pset: ParameterSet) -> str:
    """Return the text of ``pset`` in bikecore's TOML format.

    Parameters
    ----------
    pset : ParameterSet

    Returns
    -------
    str
        TOML whose floats read back exactly (shortest round-trip
        representation, at most 17 significant digits).

    Raises
    ------
    ParameterTypeError
        If ``pset`` is not a ParameterSet.
    ParameterError
        If its name or source holds a lone surrogate (not writable as UTF-8).
    """
    check_set(pset)
    lines = [
        "# bikecore parameter set: benchmark parameters of Meijaard et al.",
        "# (2007), doi:10.1098/rspa.2007.1857. SI units and radians; x forward,",
        "# y right, z down, origin at the rear wheel contact point.",
        f"name = {toml_string(pset.name)}",
        f"source = {toml_string(pset.source)}",
        "",
        "[parameters]",
    ]
    lines += [f"{n} = {_toml_float(pset.values[n])}" for n in PARAMETERS]
    if pset.uncertainties:
        lines += ["", "# standard deviations, in each parameter's unit",
                  "[uncertainties]"]
        lines += [f"{n} = {_toml_float(v)}"
                  for n, v in pset.uncertainties.items()]
    if pset.extras:
        lines += ["", "# entries that are not benchmark parameters",
                  "[extras]"]
        lines += [f"{toml_key(n)} = {_toml_float(v)}"
                  for n, v in pset.extras.items()]
    return "\n".join(lines) + "\n"


def write(pset: ParameterSet, path: PathLike, force: bool = False
               ) -> Path:
    """Write ``pset`` to ``path`` in bikecore's TOML format, atomically.

    The text goes to a temporary file in the same folder, which then takes
    the place of ``path`` in one step: readers see either no file (or the
    old one) or the complete new one.

    Parameters
    ----------
    pset : ParameterSet
        The set to write; :func:`read` reads it back exactly.
    path : str or os.PathLike
        The file to write.
    force : bool, optional
        Overwrite ``path`` if it exists. Default False.

    Returns
    -------
    pathlib.Path
        The file written, ``path``.

    Raises
    ------
    ParameterTypeError
        If ``pset`` is not a ParameterSet.
    OutputExistsError, OutputError
        As :func:`bikecore.output.write_atomic`: ``path`` exists and
        ``force`` is false (also a FileExistsError), or the file cannot be
        written (missing folder, permissions, ...).
    """
    return write_text_atomic(as_path(path), text(pset), force)


__all__ = ["read", "text", "write"]
