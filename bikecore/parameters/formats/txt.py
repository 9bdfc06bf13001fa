"""BicycleParameters' benchmark text files, ``<Bike>Benchmark.txt``: reading and writing them.

Each line is ``name = value`` or ``name = value+/-uncertainty``
(``docs/file-formats.md``); :func:`read` reads one into a
:class:`~bikecore.parameters.ParameterSet`, keeping the entries
BicycleParameters writes besides the benchmark parameters
(:mod:`bikecore.parameters.formats.bicycleparameters`) as extras.
:func:`text` gives the text of a set, one ``name = value`` or
``name = value+/-sigma`` line per parameter (floats written with ``repr``,
the shortest decimal that reads back as the same double), then the extras;
:func:`write` writes it atomically. Both :func:`read` and BicycleParameters'
own ``io.load_parameter_text_file`` read it.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

from bikecore.errors import FileFormatError
from bikecore.output import write_text_atomic
from bikecore.parameters.checks import show
from bikecore.parameters.facts import PARAMETERS
from bikecore.parameters.formats import check_set
from bikecore.parameters.formats.bicycleparameters import (
    NUMBER,
    check_derived,
    split_entries,
    split_plus_minus,
)
from bikecore.parameters.parameter_set import ParameterSet, build
from bikecore.parameters.source import PathLike, as_path, check_entries, read_text

_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*", re.ASCII)
_ENTRY = re.compile(r"[=,]")
_FORM = "expected 'name = value' or 'name = value+/-uncertainty'"


def _parse_item(item: str, key: str, where: str) -> tuple[float, float | None]:
    """Parse one ``value`` or ``value+/-sd``."""
    nominal, sd = split_plus_minus(item)
    texts = [nominal.strip()] + ([] if sd is None else [sd.strip()])
    for number in texts:
        if not NUMBER.fullmatch(number):
            shown = show(item) if item else "''"
            raise FileFormatError(
                f"{where}: value {shown} of {key} is not a number: "
                f"{_FORM}, e.g. '{key} = 0.08+/-0.01'")
    # Convert the stripped text: float() does not strip every character
    # that str.strip() does (for example U+001C).
    return float(texts[0]), None if sd is None else float(texts[1])


def _parse_value(text: str, key: str, where: str) -> tuple[float, float | None]:
    """Parse ``value``, ``value+/-sd`` or a comma list of them (averaged)."""
    parsed = [_parse_item(item.strip(), key, where) for item in text.split(",")]
    nominals = [n for n, _ in parsed]
    sds = [s for _, s in parsed]
    if len(nominals) == 1:
        return nominals[0], sds[0]
    if any(s is None for s in sds) and not all(s is None for s in sds):
        raise FileFormatError(
            f"{where}: {key} lists values with and without +/- "
            f"uncertainties: give an uncertainty for each or for none")
    try:
        mean = math.fsum(nominals) / len(nominals)
    except OverflowError:  # values near the largest double: each divided first
        mean = math.fsum(n / len(nominals) for n in nominals)
    if sds[0] is None:
        return mean, None
    # Standard deviation of the mean of independent values.
    given = [s for s in sds if s is not None]
    squares = math.fsum(s * s for s in given)
    root = math.sqrt(squares) if math.isfinite(squares) else math.hypot(*given)
    return mean, root / len(sds)


def _entries(text: str, path: Path
             ) -> tuple[dict[str, float], dict[str, float], dict[str, int]]:
    """The file's values, standard deviations and lines, by name."""
    entries: dict[str, float] = {}
    sds: dict[str, float] = {}
    lines: dict[str, int] = {}
    check_entries(text, path, _ENTRY)
    for number, raw in enumerate(text.split("\n"), 1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        where = f"{path}, line {number}"
        if "=" not in line:
            raise FileFormatError(f"{where}: {show(raw.strip())} has no '=': {_FORM}")
        key, _, rhs = line.partition("=")
        key = key.strip()
        if not _NAME.fullmatch(key):
            raise FileFormatError(f"{where}: {show(key)} is not a parameter name: {_FORM}")
        if key in lines:
            raise FileFormatError(
                f"{where}: parameter {key} is given twice, first on line {lines[key]}")
        lines[key] = number
        entries[key], sd = _parse_value(rhs, key, where)
        if sd is not None:
            sds[key] = sd
    return entries, sds, lines


def read(path: PathLike, strict: bool = False) -> ParameterSet:
    """Read a BicycleParameters ``<Bike>Benchmark.txt`` parameter file.

    Each line is ``name = value`` or ``name = value+/-uncertainty``, e.g.
    ``c = 0.08+/-0.01`` (spaces optional, ``±`` accepted for ``+/-``); a
    comma-separated list of values is averaged as BicycleParameters does
    (the uncertainty of the mean of independent values). ``#`` starts a
    comment; blank lines are skipped.

    Entries that BicycleParameters writes besides the 26 parameters are
    accepted and kept in :attr:`ParameterSet.extras`: the forward speed
    ``v``; entries that follow from the benchmark parameters (``IRzz`` and
    ``IFzz``, which must equal ``IRxx`` and ``IFxx``; ``yB``, ``yH``, the
    products ``I*xy``, ``I*yz`` and the wheels' ``I*xz``, which must be 0;
    ``xR``, ``zR``, ``xF``, ``zF``); and those of the separately measured
    handlebar ``G`` and fork ``S`` and of a flywheel ``D``, which the
    benchmark model does not use (``H`` is the combined front assembly).

    Parameters
    ----------
    path : str or os.PathLike
        The file to read, UTF-8 text.
    strict : bool
        Every broken physical-sense rule an error (:func:`validate`).

    Returns
    -------
    ParameterSet
        Values and uncertainties (``+/-0.0`` is kept as 0.0), ``name`` the
        file's stem without a trailing ``Benchmark`` (``"Crescendo"`` for
        ``CrescendoBenchmark.txt``), ``source`` naming the file.

    Raises
    ------
    FileFormatError
        If the file is missing, unreadable, not UTF-8 or empty, a line is
        malformed, or a name is given twice; the message names the line.
    ParameterError, ParameterTypeError
        If a name is unknown or missing, a value is invalid (see
        :func:`validate`), or a derived entry disagrees.
    """
    path = as_path(path)
    text = read_text(path, "lines of the form 'name = value+/-uncertainty'")
    entries, sds, lines = _entries(text, path)
    values, extras = split_entries(entries)

    def line_of(name: str | None, section: str) -> int | None:
        return lines.get(name) if name is not None else None

    stem = path.stem
    name = stem[:-len("Benchmark")] if (
        stem.endswith("Benchmark") and stem != "Benchmark") else stem
    pset = build(path, line_of, strict=strict, values=values,
                 uncertainties={k: v for k, v in sds.items() if k in values},
                 name=name, source=f"BicycleParameters benchmark file {path.name}",
                 extras=extras)
    check_derived(pset, path, line_of)
    return pset


def _comment(text: str) -> str:
    """``text`` on one line, any character UTF-8 cannot hold escaped."""
    line = " ".join(text.split())
    return line.encode("utf-8", "backslashreplace").decode("utf-8")


def text(pset: ParameterSet) -> str:
    """Return ``pset`` as BicycleParameters' benchmark text.

    The name and source go into comment lines at the top (the reader takes
    the name from the file's stem); every other line is ``name = value``, or
    ``name = value+/-sigma`` for a parameter with an uncertainty, the 26
    parameters in :data:`bikecore.PARAMETERS` order, then the extras. There
    are no blank lines: BicycleParameters' reader does not skip them.

    Parameters
    ----------
    pset : ParameterSet

    Returns
    -------
    str

    Raises
    ------
    ParameterTypeError
        If ``pset`` is not a ParameterSet.
    """
    check_set(pset)
    lines = [f"# {_comment(pset.name) or 'bicycle'}: benchmark parameters of Meijaard "
             f"et al. (2007), doi:10.1098/rspa.2007.1857, SI units and radians",
             f"# source: {_comment(pset.source)}"]
    for n in PARAMETERS:
        sd = pset.uncertainties.get(n)
        value = repr(float(pset.values[n]))
        lines.append(f"{n} = {value}" if sd is None else f"{n} = {value}+/-{float(sd)!r}")
    lines += [f"{n} = {float(v)!r}" for n, v in pset.extras.items()]
    return "\n".join(lines) + "\n"


def write(pset: ParameterSet, path: PathLike, force: bool = False
                                ) -> Path:
    """Write ``pset`` to ``path`` as BicycleParameters' benchmark text, atomically.

    Parameters
    ----------
    pset : ParameterSet
    path : str or os.PathLike
        The file to write; name it ``<Bike>Benchmark.txt`` for BicycleParameters.
    force : bool, optional
        Overwrite ``path`` if it exists. Default False.

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    ParameterTypeError
        If ``pset`` is not a ParameterSet.
    OutputExistsError, OutputError
        As :func:`bikecore.output.write_atomic`.
    """
    return write_text_atomic(as_path(path), text(pset), force)


__all__ = ["read", "text", "write"]
