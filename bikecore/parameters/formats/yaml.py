"""BicycleParameters' YAML parameter sets: reading and writing them.

Two layouts are read (``docs/file-formats.md``): BicycleParameters'
parameter set files, with ``parameterization``, ``parameters``, ``rider``,
``description`` and a ``values`` mapping, and older flat mappings of
parameter names to numbers. The parser is a ``yaml.SafeLoader`` subclass
that refuses duplicate keys and reads ``1e-3`` as a float.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from bikecore.errors import FileFormatError
from bikecore.output import write_text_atomic
from bikecore.parameters.checks import show, suggest
from bikecore.parameters.facts import PARAMETERS
from bikecore.parameters.formats import check_set, check_text
from bikecore.parameters.formats.bicycleparameters import (
    NUMBER,
    check_derived,
    split_entries,
    split_plus_minus,
)
from bikecore.parameters.parameter_set import ParameterSet, build
from bikecore.parameters.source import (
    LineOf,
    PathLike,
    as_path,
    read_text,
)

#: The top-level keys of BicycleParameters' parameter set layout (and, for
#: bikecore, ``uncertainties``).
TOP_LEVEL = ("parameterization", "parameters", "rider", "description",
             "values", "uncertainties")
_BENCHMARK = ("benchmark", "meijaard2007")


def _value(value: Any) -> tuple[Any, float | None]:
    """Return (nominal, sd) of a YAML value; strings may carry ``+/-``."""
    if isinstance(value, str):
        nominal, sd = split_plus_minus(value)
        if sd is not None and NUMBER.fullmatch(nominal.strip()) and NUMBER.fullmatch(sd.strip()):
            return float(nominal), float(sd)
    return value, None


def _check_parameter_set_layout(path: Path, doc: Mapping[Any, Any]) -> None:
    """Raise FileFormatError for an unknown key, another parameterization, a bad table."""
    for key in doc:
        if not (isinstance(key, str) and key in TOP_LEVEL):
            hint = suggest(key, TOP_LEVEL) if isinstance(key, str) else ""
            raise FileFormatError(
                f"{path}: unknown top-level key {show(key)}{hint}: a "
                f"BicycleParameters parameter set has "
                f"{', '.join(TOP_LEVEL[:-1])} (and, for bikecore, uncertainties)")
    kind = doc.get("parameterization", "benchmark")
    if not (isinstance(kind, str) and kind.lower() in _BENCHMARK):
        raise FileFormatError(
            f"{path}: parameterization {show(kind)} is not the benchmark's: only "
            f"the benchmark parameterization (Meijaard2007) can be read, with the "
            f"parameters {', '.join(PARAMETERS)}")
    not_mappings = [k for k in ("values", "uncertainties")
                    if k in doc and not isinstance(doc[k], dict)]
    if not_mappings:
        key = not_mappings[0]
        raise FileFormatError(f"{path}: {key} is a {type(doc[key]).__name__}: it must "
                              f"be a mapping of parameter names to numbers")


def _layout(path: Path, doc: Mapping[Any, Any]) -> tuple[Mapping[Any, Any], Any, str, str]:
    """The entries, the uncertainties, the name and the source of either layout."""
    source = f"BicycleParameters parameter set file {path.name}"
    if "values" not in doc:
        return doc, {}, path.stem, source
    _check_parameter_set_layout(path, doc)
    set_name = doc.get("parameters")
    description = doc.get("description")
    name = set_name if isinstance(set_name, str) and set_name else path.stem
    if isinstance(description, str) and description.strip():
        source = " ".join(description.split())
    return doc["values"], doc.get("uncertainties", {}), name, source


def _mapping(path: Path) -> tuple[dict[Any, Any], LineOf]:
    """The file's YAML mapping and the line of each parameter in it."""
    from bikecore.parameters.formats import yaml_loader  # PyYAML: only to read YAML

    doc, root = yaml_loader.parse(path, read_text(path, "a YAML mapping of benchmark parameters"))
    if not isinstance(doc, dict):
        raise FileFormatError(
            f"{path}: the YAML document is a {type(doc).__name__}: expected a "
            f"mapping with 'values' (BicycleParameters' parameter set "
            f"layout) or a mapping of parameter names to values")
    return doc, yaml_loader.line_of(root)


def read(path: PathLike, strict: bool = False) -> ParameterSet:
    """Read a BicycleParameters YAML parameter set of the benchmark bicycle.

    Two layouts are read. BicycleParameters' parameter set files
    (``parameter_sets/benchmark-<bike>.yml``) have the top-level keys
    ``parameterization`` (``benchmark`` or ``Meijaard2007``), ``parameters``
    (the set's name), ``rider`` (bool), ``description`` (text) and
    ``values``, a mapping of parameter names to numbers. Older files are a
    flat mapping of parameter names to numbers. Both may include the forward
    speed ``v`` and the entries described in
    :func:`bikecore.parameters.formats.txt.read`, kept in :attr:`ParameterSet.extras`.
    As extensions, a value may be the string ``"0.08+/-0.01"`` and the first
    layout may have an ``uncertainties`` mapping of standard deviations.

    Parameters
    ----------
    path : str or os.PathLike
        The file to read, UTF-8 YAML (one document).
    strict : bool
        Every broken physical-sense rule an error (:func:`validate`).

    Returns
    -------
    ParameterSet
        ``name`` is ``parameters`` if given, else the file's stem; ``source``
        is the description if given, else names the file.

    Raises
    ------
    FileFormatError
        If the file is missing, unreadable, not UTF-8, empty, not valid YAML
        (with line and column), has a key twice, is not a mapping, has an
        unknown top-level key, or uses another parameterization (e.g.
        BicycleParameters' ``principal``).
    ParameterError, ParameterTypeError
        If a name is unknown or missing, a value is invalid (see
        :func:`validate`), or a derived entry disagrees.
    """
    path = as_path(path)
    doc, line_of = _mapping(path)
    entries, unc_in, name, source = _layout(path, doc)
    parsed: dict[Any, Any] = {}
    sds: dict[Any, float] = {}
    for key, value in entries.items():
        parsed[key], sd = _value(value)
        if sd is not None:
            sds[key] = sd
    values, extras = split_entries(parsed)
    uncertainties = dict(unc_in)
    uncertainties.update({k: v for k, v in sds.items() if k in values})
    pset = build(path, line_of, strict=strict, values=values, uncertainties=uncertainties,
                 name=name, source=source, extras=extras)
    check_derived(pset, path, line_of)
    return pset


_HEADER = ("# BicycleParameters parameter set: benchmark parameters of Meijaard et al.\n"
           "# (2007), doi:10.1098/rspa.2007.1857, SI units and radians.\n")


def _document(pset: ParameterSet) -> dict[str, Any]:
    values = {n: float(pset.values[n]) for n in PARAMETERS}
    values.update({n: float(v) for n, v in pset.extras.items()})
    doc: dict[str, Any] = {
        "parameterization": "Meijaard2007",
        "parameters": check_text(pset.name),
        "rider": None,  # not recorded in a bikecore parameter set
        "description": check_text(pset.source),
        "values": values,
    }
    if pset.uncertainties:
        doc["uncertainties"] = {n: float(v) for n, v in pset.uncertainties.items()}
    return doc


def text(pset: ParameterSet) -> str:
    """Return ``pset`` as a BicycleParameters YAML parameter set.

    ``parameters`` is the set's name, ``description`` its source, ``rider``
    null (a bikecore set does not record it), ``values`` the 26 parameters
    in :data:`bikecore.PARAMETERS` order and then the extras, and
    ``uncertainties`` the standard deviations if there are any.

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
    ParameterError
        If its name or source holds a lone surrogate (not writable as UTF-8).
    """
    from bikecore.parameters.formats import yaml_loader  # PyYAML: only to write YAML

    check_set(pset)
    body = yaml_loader.dump(_document(pset))
    return _HEADER + body


def write(pset: ParameterSet, path: PathLike, force: bool = False
                                 ) -> Path:
    """Write ``pset`` to ``path`` as a BicycleParameters YAML parameter set, atomically.

    Parameters
    ----------
    pset : ParameterSet
    path : str or os.PathLike
        The file to write, ``.yml`` or ``.yaml``.
    force : bool, optional
        Overwrite ``path`` if it exists. Default False.

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    ParameterTypeError, ParameterError
        As :func:`text`.
    OutputExistsError, OutputError
        As :func:`bikecore.output.write_atomic`.
    """
    return write_text_atomic(as_path(path), text(pset), force)


__all__ = ["read", "text", "write"]
