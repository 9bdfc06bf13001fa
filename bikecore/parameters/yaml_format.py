"""BicycleParameters' YAML parameter sets: reading them.

Two layouts are read (``bikecore/docs/file-formats.md``): BicycleParameters'
parameter set files, with ``parameterization``, ``parameters``, ``rider``,
``description`` and a ``values`` mapping, and older flat mappings of
parameter names to numbers. The parser is a ``yaml.SafeLoader`` subclass
that refuses duplicate keys and reads ``1e-3`` as a float.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml

from bikecore.errors import FileFormatError
from bikecore.parameters.bp_entries import NUMBER, check_derived, split_entries, split_plus_minus
from bikecore.parameters.checks import show, suggest
from bikecore.parameters.facts import PARAMETERS
from bikecore.parameters.parameter_set import ParameterSet, build
from bikecore.parameters.source import (
    MAX_DEPTH,
    MAX_ENTRIES,
    LineOf,
    PathLike,
    as_path,
    read_text,
)


class _YamlLoader(yaml.SafeLoader):
    """A SafeLoader that refuses duplicate keys and reads ``1e-3`` as a float.

    PyYAML follows YAML 1.1, where a float needs a decimal point; numbers
    like ``1e-3`` would otherwise be read as strings. While the document is
    composed, nesting deeper than :data:`~bikecore.parameters.source.MAX_DEPTH`
    and more than :data:`~bikecore.parameters.source.MAX_ENTRIES` nodes,
    counting each alias as the nodes it stands for, are refused, and so is
    an alias inside the node it names: a few lines of aliases may otherwise
    stand for billions of values.
    """

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self._depth = 0
        self._nodes = 0
        self._sizes: dict[int, int] = {}  # id(node) -> nodes, aliases expanded

    def _count(self, nodes: int, mark: Any) -> None:
        self._nodes += nodes
        if self._nodes > MAX_ENTRIES:
            raise yaml.composer.ComposerError(
                None, None, f"more than {MAX_ENTRIES} keys and values (an alias counts "
                f"as the values it names): bikecore reads at most {MAX_ENTRIES} (a "
                f"parameter file has tens)", mark)

    def compose_node(self, parent: Any, index: Any) -> Any:
        event = self.peek_event()
        if isinstance(event, yaml.AliasEvent):
            node = super().compose_node(parent, index)
            if id(node) not in self._sizes:
                raise yaml.composer.ComposerError(
                    None, None, f"alias *{event.anchor} is inside the node it names",
                    event.start_mark)
            self._count(self._sizes[id(node)], event.start_mark)
            return node
        self._depth += 1
        if self._depth > MAX_DEPTH:
            raise yaml.composer.ComposerError(
                None, None, f"nested too deeply (more than {MAX_DEPTH} levels of "
                f"mappings and sequences)", event.start_mark)
        before = self._nodes
        node = super().compose_node(parent, index)
        self._depth -= 1
        self._count(1, event.start_mark)
        self._sizes[id(node)] = self._nodes - before
        return node

    def construct_mapping(self, node: yaml.Node, deep: bool = False) -> dict:
        if isinstance(node, yaml.MappingNode):
            seen: dict[Any, int] = {}
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue
                key = self.construct_object(key_node, deep=deep)
                try:
                    first = seen.get(key)
                except TypeError:
                    raise yaml.constructor.ConstructorError(
                        "while constructing a mapping", node.start_mark,
                        "found an unhashable key", key_node.start_mark
                    ) from None
                if first is not None:
                    raise yaml.constructor.ConstructorError(
                        "while constructing a mapping", node.start_mark,
                        f"key {show(key)} is given twice, first on line "
                        f"{first}", key_node.start_mark)
                seen[key] = key_node.start_mark.line + 1
        return super().construct_mapping(node, deep=deep)


_YamlLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?[0-9][0-9_]*[eE][-+]?[0-9]+$"),
    list("-+0123456789"))

#: The top-level keys of BicycleParameters' parameter set layout (and, for
#: bikecore, ``uncertainties``).
TOP_LEVEL = ("parameterization", "parameters", "rider", "description",
             "values", "uncertainties")
_BENCHMARK = ("benchmark", "meijaard2007")


def _line_of(root: yaml.Node | None) -> LineOf:
    def pairs(node: Any) -> list:
        return node.value if isinstance(node, yaml.MappingNode) else []

    tables = {getattr(k, "value", None): v for k, v in pairs(root)
              if getattr(k, "value", None) in ("values", "uncertainties")}
    values_node = tables.get("values", root)

    def line_of(name: str | None, section: str) -> int | None:
        search = [values_node]
        if section == "uncertainties" and "uncertainties" in tables:
            search.insert(0, tables["uncertainties"])
        for table in search:
            for key_node, _ in pairs(table):
                if getattr(key_node, "value", None) == name:
                    return key_node.start_mark.line + 1
        return None
    return line_of


def _value(value: Any) -> tuple[Any, float | None]:
    """Return (nominal, sd) of a YAML value; strings may carry ``+/-``."""
    if isinstance(value, str):
        nominal, sd = split_plus_minus(value)
        if sd is not None and NUMBER.fullmatch(nominal.strip()) and NUMBER.fullmatch(sd.strip()):
            return float(nominal), float(sd)
    return value, None


def _parse(path: Path, text: str) -> tuple[Any, yaml.Node | None]:
    """The document and its root node, or FileFormatError with line and column."""
    loader = None
    try:
        loader = _YamlLoader(text)
        root = loader.get_single_node()
        doc = loader.construct_document(root) if root is not None else None
    except yaml.MarkedYAMLError as err:
        mark = err.problem_mark or err.context_mark
        where = (f"{path}, line {mark.line + 1}, column {mark.column + 1}"
                 if mark is not None else f"{path}")
        context = f" ({err.context})" if err.context else ""
        raise FileFormatError(f"{where}: invalid YAML{context}: {err.problem}") from None
    except yaml.YAMLError as err:
        raise FileFormatError(f"{path}: invalid YAML: {' '.join(str(err).split())}") from None
    except RecursionError:
        raise FileFormatError(f"{path}: invalid YAML: nested too deeply") from None
    except (ValueError, OverflowError) as err:  # e.g. a 5000-digit integer
        raise FileFormatError(f"{path}: invalid YAML: {err}") from None
    finally:
        if loader is not None:
            loader.dispose()
    return doc, root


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


def read_bicycleparameters_yaml(path: PathLike, strict: bool = False) -> ParameterSet:
    """Read a BicycleParameters YAML parameter set of the benchmark bicycle.

    Two layouts are read. BicycleParameters' parameter set files
    (``parameter_sets/benchmark-<bike>.yml``) have the top-level keys
    ``parameterization`` (``benchmark`` or ``Meijaard2007``), ``parameters``
    (the set's name), ``rider`` (bool), ``description`` (text) and
    ``values``, a mapping of parameter names to numbers. Older files are a
    flat mapping of parameter names to numbers. Both may include the forward
    speed ``v`` and the entries described in
    :func:`read_bicycleparameters_txt`, kept in :attr:`ParameterSet.extras`.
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
    doc, root = _parse(path, read_text(path, "a YAML mapping of benchmark parameters"))
    if not isinstance(doc, dict):
        raise FileFormatError(
            f"{path}: the YAML document is a {type(doc).__name__}: expected a "
            f"mapping with 'values' (BicycleParameters' parameter set "
            f"layout) or a mapping of parameter names to values")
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
    line_of = _line_of(root)
    pset = build(path, line_of, strict=strict, values=values, uncertainties=uncertainties,
                 name=name, source=source, extras=extras)
    check_derived(pset, path, line_of)
    return pset


__all__ = ["TOP_LEVEL", "read_bicycleparameters_yaml"]
