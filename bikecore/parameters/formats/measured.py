"""Measured (paper-style) sets in TOML: reading them.

A file holds the fields of :data:`bikecore.parameters.measured.SCHEMA`:
``name``, ``source``, the top-level numbers, then the tables
``[rear_wheel]`` and so on (``bikecore/docs/parameter-sets.md``). :func:`read`
reads a file or the text itself into a
:class:`~bikecore.parameters.measured.MeasuredSet` (its ``to_dict()`` is the
plain dictionary). Text, size and TOML errors are handled by
:mod:`bikecore.parameters.source`. A measured set is converted to benchmark
parameters to be written (``MeasuredSet.to_benchmark``); the benchmark
formats are those of :data:`bikecore.parameters.files.FORMATS`.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Union

from bikecore.errors import ParameterError, ParameterTypeError
from bikecore.parameters.measured import MeasuredSet
from bikecore.parameters.source import (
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


__all__ = ["read"]
