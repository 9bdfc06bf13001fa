"""Measured (paper-style) sets in TOML: reading them.

A file holds the fields of :data:`bikecore.parameters.measured.SCHEMA`:
``name``, ``source``, the top-level numbers, then the tables
``[rear_wheel]`` and so on (``docs/parameter-sets.md``).
:func:`read_measured` reads one into a
:class:`~bikecore.parameters.measured.MeasuredSet`; :func:`load_measured`
returns it as a plain dictionary. Text, size and TOML errors are handled by
:mod:`bikecore.parameters.source`.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Union

from bikecore.errors import ParameterError, ParameterTypeError
from bikecore.parameters.measured import Measured, MeasuredSet
from bikecore.parameters.source import (
    describe_toml_problem_with_line,
    no_lines,
    parse_toml,
    read_text,
    relocate,
)

PathOrText = Union[str, "os.PathLike[str]"]


def measured_from_text(text: str, where: str) -> MeasuredSet:
    """Parse and check measured-set TOML ``text``; errors start with ``where``."""
    data = parse_toml(text, where, describe_toml_problem_with_line)
    try:
        return MeasuredSet.from_mapping(data)
    except (ParameterError, ParameterTypeError) as err:
        raise relocate(err, where, no_lines) from err


def read_measured(path_or_text: PathOrText) -> MeasuredSet:
    """Read and check a measured set in TOML: a file, or the text itself.

    See :func:`load_measured`, which returns the set as a dictionary.
    """
    if isinstance(path_or_text, os.PathLike) or (
            isinstance(path_or_text, str) and "\n" not in path_or_text
            and "=" not in path_or_text):
        path = Path(path_or_text)
        text = read_text(path, "a measured set", noun="measured set file",
                         subject=f"cannot read measured set {str(path)!r}: the file")
        return measured_from_text(text, str(path))
    if isinstance(path_or_text, str):
        return measured_from_text(path_or_text, "measured set")
    raise ParameterTypeError(
        f"path_or_text = {path_or_text!r} is a {type(path_or_text).__name__}: "
        f"give a path or TOML text")


def load_measured(path_or_text: PathOrText) -> Measured:
    """Read and validate a measured set in TOML.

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
    dict
        The validated measured set (see
        :func:`~bikecore.parameters.measured.validate_measured`); pass it to
        :func:`~bikecore.parameters.measured.measured_to_benchmark`.

    Raises
    ------
    FileFormatError
        If the file cannot be read or is not valid TOML (the message gives
        the line).
    ParameterError, ParameterTypeError
        If the content breaks the schema; the message starts with the file
        name.
    """
    return read_measured(path_or_text).to_dict()


__all__ = ["load_measured", "measured_from_text", "read_measured"]
