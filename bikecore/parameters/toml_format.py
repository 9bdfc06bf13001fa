"""bikecore's own parameter file format, TOML: reading it.

A file has a ``[parameters]`` table of the 26 benchmark parameters, optional
top-level strings ``name`` and ``source``, and optional ``[uncertainties]``
and ``[extras]`` tables (``bikecore/docs/file-formats.md``).
:func:`read_toml` reads it through :mod:`bikecore.parameters.source`;
:mod:`bikecore.parameters.toml_writer` writes it.
"""

from __future__ import annotations

from bikecore.errors import FileFormatError
from bikecore.parameters.checks import show, suggest
from bikecore.parameters.facts import PARAMETERS
from bikecore.parameters.parameter_set import ParameterSet, build
from bikecore.parameters.source import PathLike, as_path, read_toml_text

#: The top-level keys of a bikecore parameter file.
TOP_LEVEL = ("name", "source", "parameters", "uncertainties", "extras")


def read_toml(path: PathLike, strict: bool = False) -> ParameterSet:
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


__all__ = ["TOP_LEVEL", "read_toml"]
