"""Where a bicycle comes from and goes to: a file in one of the formats, or a shipped name.

:data:`FORMATS` is the one table of the parameter file formats, by suffix:
``.toml`` bikecore's own (:mod:`~bikecore.parameters.formats.toml`), ``.txt``
and ``.yml``/``.yaml`` BicycleParameters' benchmark text and parameter set
(:mod:`~bikecore.parameters.formats.txt`,
:mod:`~bikecore.parameters.formats.yaml`), each with its reader, its writer
and the words that name it. :func:`read_parameter_file` and
:func:`write_parameter_file` choose a format by the file's suffix
(:func:`format_for`); :func:`load` resolves the name of a shipped bicycle
(:data:`~bikecore.parameters.shipped.SHIPPED`) or a file path.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from bikecore.errors import FileFormatError, ParameterError
from bikecore.parameters.checks import suggest
from bikecore.parameters.formats import toml, txt, yaml
from bikecore.parameters.parameter_set import ParameterSet
from bikecore.parameters.shipped import SHIPPED
from bikecore.parameters.source import PathLike, as_path


@dataclass(frozen=True)
class Format:
    """One parameter file format: how it is read and written, and what it is called."""

    #: ``read(path, strict=False) -> ParameterSet``
    read: Callable[[PathLike, bool], ParameterSet]
    #: ``write(pset, path, force=False) -> Path``, atomically
    write: Callable[[ParameterSet, PathLike, bool], Path]
    #: ``text(pset) -> str``, what ``write`` writes
    text: Callable[[ParameterSet], str]
    #: what it is, in a few words: ``"bikecore"``
    words: str


_TOML = Format(toml.read, toml.write, toml.text, "bikecore")
_TXT = Format(txt.read, txt.write, txt.text, "BicycleParameters benchmark text")
_YAML = Format(yaml.read, yaml.write, yaml.text, "BicycleParameters parameter set")

#: The parameter file formats by suffix (lower case): the one list of the
#: suffixes bikecore reads and writes. Suffixes of one format follow each other.
FORMATS: dict[str, Format] = {".toml": _TOML, ".txt": _TXT, ".yml": _YAML, ".yaml": _YAML}


def _groups() -> list[tuple[list[str], Format]]:
    """The suffixes of each format, in the order of :data:`FORMATS`."""
    groups: list[tuple[list[str], Format]] = []
    for suffix, fmt in FORMATS.items():
        if groups and groups[-1][1] is fmt:
            groups[-1][0].append(suffix)
        else:
            groups.append(([suffix], fmt))
    return groups


def _listed(items: list[str], last: str) -> str:
    """``a, b and c`` (with ``last`` for ``and``)."""
    return items[0] if len(items) == 1 else f"{', '.join(items[:-1])} {last} {items[-1]}"


def formats_in_words(same: str = " or ", last: str = "and") -> str:
    """The formats with their words, as messages and help name them, from :data:`FORMATS`.

    ``same`` joins the suffixes of one format, ``last`` the last two formats.

    Examples
    --------
    >>> print(formats_in_words(same="/", last="or"))  # doctest: +NORMALIZE_WHITESPACE
    .toml (bikecore), .txt (BicycleParameters benchmark text) or .yml/.yaml
    (BicycleParameters parameter set)
    """
    return _listed([f"{same.join(suffixes)} ({fmt.words})" for suffixes, fmt in _groups()],
                   last)


def suffixes_in_words(first_only: bool = False) -> str:
    """The suffixes of :data:`FORMATS`, ``.toml, .txt, .yml or .yaml``.

    With ``first_only``, the first suffix of each format: ``.toml, .txt or .yml``.
    """
    return _listed([suffix for suffixes, _ in _groups()
                    for suffix in (suffixes[:1] if first_only else suffixes)], "or")


def suffix_words(path: Path) -> str:
    """``suffix '.csv'`` or ``no suffix``, for a message about ``path``."""
    return f"suffix {path.suffix!r}" if path.suffix else "no suffix"


def read_parameter_file(path: PathLike, strict: bool = False) -> ParameterSet:
    """Read a parameter set, choosing the format by the file's suffix.

    Parameters
    ----------
    path : str or os.PathLike
        ``.toml``: bikecore's format
        (:func:`bikecore.parameters.formats.toml.read`); ``.txt``:
        BicycleParameters' benchmark text file
        (:func:`bikecore.parameters.formats.txt.read`); ``.yml`` or
        ``.yaml``: BicycleParameters' YAML parameter set
        (:func:`bikecore.parameters.formats.yaml.read`); :data:`FORMATS`.
        The suffix is matched case-insensitively.
    strict : bool
        Every broken physical-sense rule an error (:func:`validate`).

    Returns
    -------
    ParameterSet

    Raises
    ------
    FileFormatError
        If the file does not exist, has another suffix, or cannot be read.
    ParameterError, ParameterTypeError
        If its parameters are invalid.
    """
    path = as_path(path)
    if not path.exists():
        raise FileFormatError(f"parameter file {path} does not exist")
    return format_for(path, "parameter file", "reads").read(path, strict)


def format_for(path: PathLike, noun: str = "output file", verb: str = "writes") -> Format:
    """The format of ``path``'s suffix in :data:`FORMATS` (matched case-insensitively).

    Raises
    ------
    FileFormatError
        If the suffix is not one of :data:`FORMATS`; the message names the
        file (``noun``), its suffix and the allowed ones.
    """
    path = as_path(path)
    fmt = FORMATS.get(path.suffix.lower())
    if fmt is None:
        raise FileFormatError(f"{noun} {path} has {suffix_words(path)}: bikecore "
                              f"{verb} {formats_in_words()}")
    return fmt


def write_parameter_file(pset: ParameterSet, path: PathLike, force: bool = False
                         ) -> Path:
    """Write ``pset`` to ``path`` in the format of its suffix, atomically.

    Parameters
    ----------
    pset : ParameterSet
    path : str or os.PathLike
        ``.toml``, ``.txt``, ``.yml`` or ``.yaml`` (:data:`FORMATS`).
    force : bool, optional
        Overwrite ``path`` if it exists. Default False.

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    FileFormatError
        If the suffix is not one of :data:`FORMATS`.
    ParameterTypeError, ParameterError
        If ``pset`` is not a ParameterSet, or its name or source cannot be
        written.
    OutputExistsError, OutputError
        As :func:`bikecore.output.write_atomic`.
    """
    return format_for(path).write(pset, path, force)


def _strictly(pset: ParameterSet, what: str) -> ParameterSet:
    """``pset`` checked again with every broken rule an error."""
    if not pset.warnings:
        return pset
    try:
        return dataclasses.replace(pset, strict=True)
    except ParameterError as err:
        raise ParameterError(f"{what}: {err} (refused: strict checking)",
                             parameter=err.parameter, section=err.section) from None


def load(bike: PathLike | ParameterSet, strict: bool = False) -> ParameterSet:
    """Return the parameter set of a shipped bicycle or a parameter file.

    Parameters
    ----------
    bike : str, os.PathLike or ParameterSet
        A name in :data:`SHIPPED` (matched case-insensitively; a shipped
        name wins over a file of the same name, so write ``./benchmark`` for
        the file), or the path of a parameter file read by
        :func:`read_parameter_file`. A ParameterSet is returned as is.

    Returns
    -------
    ParameterSet

    Raises
    ------
    ParameterError
        If ``bike`` is neither a shipped name nor an existing path (the
        message lists the shipped names), or a shipped bicycle cannot be
        loaded in this installation.
    FileFormatError, ParameterTypeError
        If the file cannot be read or holds invalid parameters.

    Examples
    --------
    >>> from bikecore.parameters import load
    >>> load("benchmark").values["w"]
    1.02
    """
    if isinstance(bike, ParameterSet):
        return _strictly(bike, f"parameter set {bike.name!r}") if strict else bike
    path = as_path(bike)
    if isinstance(bike, str):
        loader = SHIPPED.get(bike) or SHIPPED.get(bike.lower())
        if loader is not None:
            pset = loader()
            return _strictly(pset, f"shipped bicycle {bike!r}") if strict else pset
    if path.exists():
        return read_parameter_file(path, strict)
    shown = str(bike)
    hint = suggest(shown, tuple(SHIPPED)) if isinstance(bike, str) else ""
    raise ParameterError(
        f"bicycle {shown!r}{hint} is neither a shipped bicycle nor an "
        f"existing file: shipped bicycles are {', '.join(SHIPPED)}; or give "
        f"the path of a {suffixes_in_words(first_only=True)} parameter file")


__all__ = ["FORMATS", "Format", "load", "read_parameter_file", "write_parameter_file"]
