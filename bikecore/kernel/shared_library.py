"""A shared library of batch loops, built from the C it is handed and cached.

:func:`library` is handed C sources (file name -> text) and the names of
the batch loops in them (each ``bikecore_<name>_batch``, the interface of
:mod:`bikecore.kernel.binding`). It compiles them with the system compiler
(:mod:`bikecore.kernel.build`) on first use and keeps the library in the
cache folder (:mod:`bikecore.kernel.cache`: ``$BIKECORE_CACHE``, default
``~/.cache/bikecore``), named by a hash of everything it is built from:
the C text handed, the binding's C, the compiler, its flags and the
interpreter (:func:`key`). A library is loaded only if its SHA-256 is the
one recorded when this user compiled it, in a folder only this user can
write; else it is compiled anew.

Where the interpreter's headers are installed the library is also a Python
extension module (the binding's ``call`` and ``fill``); without them, or
with ``BIKECORE_BINDING=ctypes`` set, the same loops are called through
ctypes. Where no compiler is found, compilation fails, or
``BIKECORE_COMPILED=0`` is set, :func:`library` returns ``None`` and the
caller computes the same numbers another way.
"""

from __future__ import annotations

import hashlib
import importlib.machinery
import os
import subprocess
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from bikecore.kernel import binding, build, cache


class Library:
    """The batch loops of one compiled library, called by name."""

    def __init__(self, ways: binding.Binding, batches: Sequence[str]) -> None:
        #: ``call(k, p, out, n_in, n_out)``: batch loop ``k`` (:meth:`index`) on buffers.
        self.call = ways.call
        #: ``fill(values, out)``: a tuple of floats into a buffer; None through ctypes.
        self.fill = ways.fill
        self._index = {name: k for k, name in enumerate(batches)}
        #: The library's file in the cache folder.
        self.path = ways.path

    def index(self, name: str) -> int:
        """Where batch loop ``name`` is in the binding's table."""
        return self._index[name]

    def batch(self, name: str, vec: NDArray[np.float64],
              n_out: int) -> NDArray[np.float64] | None:
        """Batch loop ``name`` on the rows of ``vec`` (n x its input length; a vector is one row).

        Returns an (n, n_out) array of its stacked outputs, or None if the
        loop reports a failure (a size it was not built for).
        """
        p = np.ascontiguousarray(vec, dtype=np.float64)
        if p.ndim == 1:  # one row
            p = p.reshape(1, -1)
        out = np.empty((p.shape[0], n_out))
        if self.call(self._index[name], p, out, p.shape[1], n_out) != 0:
            return None
        return out

    def one(self, name: str, vec: NDArray[np.float64],
            shape: int | tuple[int, ...]) -> NDArray[np.float64] | None:
        """Batch loop ``name`` on one row, a C-contiguous float64 vector.

        :meth:`batch` without its conversions: the outputs in an array of
        ``shape`` (its size the number of outputs), or None on a failure.
        """
        out = np.empty(shape)
        if self.call(self._index[name], vec, out, vec.size, out.size) != 0:  # one row
            return None
        return out

    def floats(self, values: tuple) -> NDArray[np.float64] | None:
        """``values`` as a new float64 array if every one is a Python float, else None.

        The binding's check and copy, one C loop; None also where the
        library is called through ctypes (the caller converts in Python).
        """
        if self.fill is None:
            return None
        out = np.empty(len(values))
        return out if self.fill(values, out) else None


def key(sources: Mapping[str, str], cc: str, include: str | None) -> str:
    """Hash of what a library is built from: its C, the binding, the compiler and the interpreter.

    The C handed (each file's name and text), the binding's C where the
    library is an extension module (its headers' folder ``include``), the
    compiler ``cc``, :data:`~bikecore.kernel.build.CFLAGS`, and the
    interpreter's version and extension suffix.
    """
    digest = hashlib.sha256()
    for name in sorted(sources):
        digest.update(f"{name}\0{len(sources[name])}\0".encode())
        digest.update(sources[name].encode())
    python = f"{include} {sys.version} {importlib.machinery.EXTENSION_SUFFIXES[0]}"
    digest.update(f"\0{cc}\0{' '.join(build.CFLAGS)}\0{python}".encode())
    return digest.hexdigest()[:16]


class Where(NamedTuple):
    """A library's file in the cache folder, and what it is compiled from and by."""

    target: Path
    files: dict[str, str]
    cc: str
    include: str | None


def where(name: str, sources: Mapping[str, str], batches: Sequence[str]) -> Where | None:
    """Where library ``name`` of ``sources`` is (its file named by :func:`key`), or None.

    ``files`` are the sources with the binding's C added where the
    interpreter's headers are found (unless ``BIKECORE_BINDING=ctypes``).
    None where ``BIKECORE_COMPILED=0`` is set, no compiler is found or no
    cache folder can be had (:func:`bikecore.kernel.cache.folder`).
    """
    if os.environ.get("BIKECORE_COMPILED", "1") == "0":
        return None
    cc = build.compiler()
    folder = cache.folder() if cc is not None else None
    if cc is None or folder is None:
        return None
    include = None if os.environ.get("BIKECORE_BINDING") == "ctypes" else build.python_include()
    files = dict(sources)
    if include is not None:
        files["binding.c"] = binding.source(batches)
    return Where(folder / f"{name}-{key(files, cc, include)}.so", files, cc, include)


def library(name: str, sources: Mapping[str, str], batches: Sequence[str]) -> Library | None:
    """The library of the C ``sources`` (file name -> text) with the batch loops ``batches``.

    Loaded from the cache folder if this user compiled it there, whole and
    unchanged (:func:`bikecore.kernel.cache.trusted`), else compiled and
    installed there first. None where there is no compiler, no cache
    folder, ``BIKECORE_COMPILED=0`` is set or it cannot be built or loaded.
    Each call looks again; callers keep what it returns.
    """
    found = where(name, sources, batches)
    if found is None:
        return None
    target, files, cc, include = found
    try:
        if not cache.trusted(target):
            extra = ["-I", include] if include is not None else []
            cache.install(target, build.compile_library(cc, files, [*build.CFLAGS, *extra]))
            if not cache.trusted(target):
                return None
        ways = binding.extension(target) if include is not None else None
        if ways is None:
            ways = binding.ctypes_binding(target, batches)
    except (OSError, subprocess.SubprocessError, AttributeError):  # (a loop missing)
        return None
    return Library(ways, batches)


__all__ = ["Library", "Where", "key", "library", "where"]
