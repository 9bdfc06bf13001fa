"""The safe YAML parser of parameter files (PyYAML, imported only to read or write YAML).

:class:`Loader` is a ``yaml.SafeLoader`` that refuses duplicate keys, caps
nesting and the nodes aliases stand for, and reads ``1e-3`` as a float;
:func:`parse` gives a file's document and its root node, :func:`line_of`
the line of each parameter, :func:`dump` writes a document.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import yaml

from bikecore.errors import FileFormatError
from bikecore.parameters.checks import show
from bikecore.parameters.source import MAX_DEPTH, MAX_ENTRIES, LineOf


class Loader(yaml.SafeLoader):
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
        """The next node, its depth and its nodes counted, an alias as what it names."""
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
        """A mapping, refusing a key given twice and merge keys."""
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


Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?[0-9][0-9_]*[eE][-+]?[0-9]+$"),
    list("-+0123456789"))


def line_of(root: yaml.Node | None) -> LineOf:
    """The line of each parameter's key under ``values`` (or ``uncertainties``) of ``root``."""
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


def parse(path: Path, text: str) -> tuple[Any, yaml.Node | None]:
    """The document and its root node, or FileFormatError with line and column."""
    loader = None
    try:
        loader = Loader(text)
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




def dump(doc: Any) -> str:
    """``doc`` as YAML, in block style, keys in their order, no line folded."""
    return yaml.safe_dump(doc, sort_keys=False, allow_unicode=True, default_flow_style=False,
                          width=1 << 16)
