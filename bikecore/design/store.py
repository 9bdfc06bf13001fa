"""A study shape's functions on disk: CasADi's C, compiled once, loaded thereafter.

Building a shape's functions symbolically
(:func:`bikecore.design.problem.build_functions`) takes longer than loading
them; a fresh process that finds them here loads them instead. An entry is one shared library, the C
that CasADi's code generator writes for the functions (compiled with the
system compiler, :func:`bikecore.kernel.build.compiler`, at ``-O0``: the C
evaluates the same operations in the same order as CasADi's virtual
machine, and its call costs the same at any optimization level) with
a description of the functions' inputs and outputs as JSON text in it
(``bikecore_design_layout``). It lives in the folder of the compiled
critical speeds (:func:`bikecore.kernel.cache.folder`: ``$BIKECORE_CACHE``,
default ``~/.cache/bikecore``, if only this user can write it), named by a
hash of the shape and of everything the functions are built from: the
bikecore sources that write them (:data:`SOURCES`, each by its path, size
and modification time), CasADi's version, the compiler and its flags. It
is loaded only if its SHA-256 is the one recorded when this user compiled
it (:func:`bikecore.kernel.cache.trusted`: the dynamic loader runs a
library's code, and may crash on one that is not whole), and written
through a temporary file and a rename (:func:`bikecore.kernel.cache.install`),
so concurrent first uses are safe. Nothing is stored or read where no
compiler is found or ``BIKECORE_COMPILED=0`` is set; an entry that is not
trusted, cannot be loaded, or whose description does not match, is ignored
(and written anew by the caller).
"""

from __future__ import annotations

import ctypes
import functools
import hashlib
import json
import os
import subprocess
import sys
from collections.abc import Mapping, Sequence
from importlib.util import find_spec
from pathlib import Path
from typing import Any

import casadi as ca

from bikecore.kernel import build, cache

#: The compiler's flags (``-O0``: the quickest to compile),
#: beside those of every shared library (:func:`bikecore.kernel.build.compile_library`).
FLAGS = ("-O0", "-std=c99")

#: What an entry's C is written from: these modules and packages (all their
#: Python files) of bikecore.
SOURCES = ("bikecore.design", "bikecore.rider", "bikecore.polynomial", "bikecore.model",
           "bikecore.generated.whipple")

#: The version of an entry's layout; a change makes new entries.
FORMAT = 2

_LAYOUT_SYMBOL = "bikecore_design_layout"

_LAYOUT_C = """
const char* bikecore_design_layout(void) {
    return "TEXT";
}
"""


def _python_files(folder: str) -> list[str]:
    out = []
    with os.scandir(folder) as found:
        for e in found:
            if e.is_dir() and e.name != "__pycache__":
                out += _python_files(e.path)
            elif e.name.endswith(".py"):
                out.append(e.path)
    return out


def _files(module: str) -> list[str]:
    """The Python files of a module, or of a package and its subpackages."""
    loaded = sys.modules.get(module)
    spec = loaded.__spec__ if loaded is not None else find_spec(module)
    if spec is None or spec.origin is None:
        return []
    if spec.submodule_search_locations:
        return sorted(p for folder in spec.submodule_search_locations
                      for p in _python_files(folder))
    return [spec.origin]


@functools.cache
def _sources_digest() -> str:
    """Hash of the sources that write the functions, CasADi's version and the flags.

    Each source file counts by its path, size and modification time, as
    Python's own bytecode cache tells a changed source: reading them all
    would take longer than loading the functions.
    """
    h = hashlib.sha256(f"{FORMAT} {ca.CasadiMeta.version()} {' '.join(FLAGS)}".encode())
    for module in SOURCES:
        for path in _files(module):
            st = os.stat(path)
            h.update(f"\n{path} {st.st_size} {st.st_mtime_ns}".encode())
    return h.hexdigest()


def entry(shape_text: str) -> Path | None:
    """Where the entry of a shape (``repr`` of it) is, or None if nothing is stored."""
    if os.environ.get("BIKECORE_COMPILED", "1") == "0":
        return None
    cc = build.compiler()
    folder = cache.folder() if cc is not None else None
    if folder is None:
        return None
    h = hashlib.sha256(f"{_sources_digest()} {cc}\n{shape_text}".encode())
    return folder / f"design-{h.hexdigest()[:24]}.so"


def _c_string(text: str) -> str:
    return text.replace("\\", "\\\\").replace('"', '\\"')


def write(path: Path, functions: Sequence[ca.Function], layout: Mapping[str, Any]) -> bool:
    """Compile ``functions`` and their ``layout`` (JSON-able) into the entry ``path``.

    The functions' names and the entry's own name are stored with the
    layout (an entry copied to another name is not read). Returns whether the
    entry was written (not if the compiler fails or the folder cannot be
    written).
    """
    cc = build.compiler()
    if cc is None:
        return False
    text = json.dumps({**layout, "functions": [f.name() for f in functions],
                       "entry": path.name})
    gen = ca.CodeGenerator("design.c", {"casadi_int": "long long", "with_header": False})
    for f in functions:
        gen.add(f)
    source = gen.dump() + _LAYOUT_C.replace("TEXT", _c_string(text))
    if not os.access(path.parent, os.W_OK):  # (found before compiling)
        return False
    try:
        cache.install(path, build.compile_library(cc, {"design.c": source}, FLAGS))
    except (OSError, subprocess.SubprocessError):
        return False
    return True


#: Entries read in this process, by path: the file's size and modification
#: time when it was read, its functions and its layout. An entry's name is
#: the hash of what its functions are built from; a file changed since
#: (rewritten, replaced) is read, and checked, anew.
_READ: dict[Path, tuple[tuple[int, int], dict[str, ca.Function], dict[str, Any]]] = {}


def read(path: Path) -> tuple[dict[str, ca.Function], dict[str, Any]] | None:
    """The functions (by name) and the layout of the entry ``path``; None if unusable.

    None where there is no entry this user compiled there, whole and
    unchanged (:func:`bikecore.kernel.cache.trusted`), it cannot be loaded,
    or its layout is not a JSON object naming the functions it holds and the
    entry itself. An entry already read in this process, and not changed
    since, is not read again.
    """
    try:
        st = os.stat(path)
    except OSError:
        return None
    stamp = (st.st_size, st.st_mtime_ns)
    known = _READ.get(path)
    if known is not None and known[0] == stamp:
        return dict(known[1]), dict(known[2])
    found = _load(path)
    if found is not None:
        _READ[path] = (stamp, *found)
        return dict(found[0]), dict(found[1])
    return None


def _load(path: Path) -> tuple[dict[str, ca.Function], dict[str, Any]] | None:
    """:func:`read` of an entry not read before."""
    if not cache.trusted(path):
        return None
    try:
        lib = ctypes.CDLL(str(path))
        layout_of = getattr(lib, _LAYOUT_SYMBOL)
        layout_of.restype = ctypes.c_char_p
        layout = json.loads(layout_of().decode())
        names = layout.pop("functions")
        if layout.pop("entry") != path.name or not isinstance(names, list) or not all(
                isinstance(n, str) for n in names):
            return None
        return {name: ca.external(name, str(path)) for name in names}, layout
    except (OSError, AttributeError, RuntimeError, ValueError, KeyError, TypeError):
        return None
