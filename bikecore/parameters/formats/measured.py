"""Measured (paper-style) sets in TOML: reading and writing them.

A file holds the fields of :data:`bikecore.parameters.measured.SCHEMA`:
``name``, ``source``, the top-level numbers, then the tables
``[rear_wheel]`` and so on (``docs/parameter-sets.md``). :func:`read`
reads a file or the text itself into a
:class:`~bikecore.parameters.measured.MeasuredSet` (its ``to_dict()`` is the
plain dictionary). Text, size and TOML errors are handled by
:mod:`bikecore.parameters.source`. :func:`text` gives a set's TOML (floats
written as the shortest decimal that reads back as the same double, so that
:func:`read` reads the set back exactly) and :func:`write` writes it
atomically. A measured file has the suffix ``.toml`` of bikecore's own
format, and is told from it by its content, so it is not in the table of
benchmark formats :data:`bikecore.parameters.files.FORMATS`.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Union

from bikecore.errors import ParameterError, ParameterTypeError
from bikecore.output import write_text_atomic
from bikecore.parameters.checks import show
from bikecore.parameters.formats.toml import toml_string
from bikecore.parameters.measured import MeasuredSet
from bikecore.parameters.source import (
    PathLike,
    as_path,
    describe_toml_problem_with_line,
    no_lines,
    parse_toml,
    read_text,
    relocate,
)

PathOrText = Union[str, "os.PathLike[str]"]


def from_text(text: str, where: str) -> MeasuredSet:
    """Parse and check measured-set TOML ``text``; errors start with ``where``."""
    data = parse_toml(text, where, describe_toml_problem_with_line)
    try:
        return MeasuredSet.from_mapping(data)
    except (ParameterError, ParameterTypeError) as err:
        raise relocate(err, where, no_lines) from err


def read(path_or_text: PathOrText) -> MeasuredSet:
    """Read and check a measured set in TOML: a file, or the text itself.

    Parameters
    ----------
    path_or_text : str or os.PathLike
        A path (a :class:`pathlib.Path` or any ``os.PathLike``, or a string
        with neither a newline nor ``=``) or the TOML text itself. The file
        holds the fields of :data:`~bikecore.parameters.measured.SCHEMA`:
        ``name``, ``source``, the top-level numbers, then the tables
        ``[rear_wheel]`` and so on.

    Returns
    -------
    MeasuredSet
        The checked set; ``to_dict()`` gives it as a dictionary (see
        :func:`~bikecore.parameters.measured.validate_measured`) and
        ``to_benchmark()`` its benchmark parameters.

    Raises
    ------
    FileFormatError
        If the file cannot be read or is not valid TOML (the message gives
        the line).
    ParameterError, ParameterTypeError
        If the content breaks the schema; the message starts with the file
        name.
    """
    if isinstance(path_or_text, os.PathLike) or (
            isinstance(path_or_text, str) and "\n" not in path_or_text
            and "=" not in path_or_text):
        path = Path(path_or_text)
        text = read_text(path, "a measured set", noun="measured set file",
                         subject=f"cannot read measured set {str(path)!r}: the file")
        return from_text(text, str(path))
    if isinstance(path_or_text, str):
        return from_text(path_or_text, "measured set")
    raise ParameterTypeError(
        f"path_or_text = {path_or_text!r} is a {type(path_or_text).__name__}: "
        f"give a path or TOML text")


def text(measured: MeasuredSet) -> str:
    """Return ``measured`` as TOML of the measured format, which :func:`read` reads back.

    ``name`` and ``source`` if given, the top-level numbers, then one table
    per wheel and body in the order of
    :data:`~bikecore.parameters.measured.SCHEMA`.

    Raises
    ------
    ParameterTypeError
        If ``measured`` is not a MeasuredSet.
    ParameterError
        If its name or source holds a lone surrogate (not writable as UTF-8).
    """
    if not isinstance(measured, MeasuredSet):
        raise ParameterTypeError(
            f"measured set {show(measured)} is a {type(measured).__name__}: give a "
            f"bikecore.parameters.MeasuredSet")
    fields = measured.to_dict()
    lines = ["# bikecore measured set (bikecore.parameters.measured): x forward, y up,",
             "# origin at the rear contact point; SI units, angles in degrees."]
    tables: list[str] = []
    for key, value in fields.items():
        if isinstance(value, str):
            lines.append(f"{key} = {toml_string(value)}")
        elif isinstance(value, dict):
            tables += ["", f"[{key}]", *(f"{k} = {float(v)!r}" for k, v in value.items())]
        else:
            lines.append(f"{key} = {float(value)!r}")
    return "\n".join(lines + tables) + "\n"


def write(measured: MeasuredSet, path: PathLike, force: bool = False) -> Path:
    """Write ``measured`` to ``path`` as TOML (:func:`text`), atomically.

    Raises
    ------
    ParameterTypeError, ParameterError
        As :func:`text`.
    OutputExistsError, OutputError
        As :func:`bikecore.output.write_atomic`: ``path`` exists and
        ``force`` is false, or the file cannot be written.
    """
    return write_text_atomic(as_path(path), text(measured), force)


__all__ = ["read", "text", "write"]
