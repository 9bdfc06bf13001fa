"""The compile step: the system compiler, its flags, and C text made a shared library.

:func:`compiler` finds the compiler (``$CC``, else ``cc``, ``gcc`` or
``clang`` on the path); :func:`compile_library` compiles the C files it is
handed in a temporary folder and returns the library's bytes. The C is
compiled with :data:`CFLAGS`: optimized, without ``-ffast-math`` and
without contracting multiplications and additions into fused ones
(``-ffp-contract=off``), so that rounding is that of CasADi's virtual
machine.
"""

from __future__ import annotations

import functools
import os
import shutil
import subprocess
import sys
import sysconfig
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path

#: Flags the C is compiled with: optimized, IEEE rounding kept (no fused
#: multiply-add, no fast math); ``-fno-math-errno`` lets ``sqrt`` be one
#: instruction, which changes no value.
CFLAGS = ("-O2", "-fno-math-errno", "-ffp-contract=off")


def compiler() -> str | None:
    """The path of the C compiler: ``$CC`` if set and found, else ``cc``, ``gcc`` or ``clang``."""
    return _found(os.environ.get("CC"), os.environ.get("PATH"))


@functools.lru_cache(maxsize=8)
def _found(cc: str | None, path: str | None) -> str | None:
    """The first of ``cc``, ``cc``, ``gcc``, ``clang`` on ``path``: looked up once per pair."""
    for name in (cc, "cc", "gcc", "clang"):
        found = shutil.which(name, path=path) if name else None
        if found:
            return found
    return None


def python_include() -> str | None:
    """The folder of ``Python.h``, where the interpreter's headers are installed.

    Where a POSIX installation keeps them, else where ``sysconfig`` says
    (which is slower to load).
    """
    version = f"python{sys.version_info.major}.{sys.version_info.minor}"
    usual = Path(sys.base_prefix) / "include" / (version + getattr(sys, "abiflags", ""))
    if (usual / "Python.h").exists():
        return str(usual)
    folder = sysconfig.get_paths().get("include")
    return folder if folder and (Path(folder) / "Python.h").exists() else None


def compile_library(cc: str, files: Mapping[str, str], flags: Sequence[str]) -> bytes:
    """The shared library compiled from the C ``files`` (name -> text) with ``flags``.

    Compiled by ``cc`` in a temporary folder, which is removed; returns the
    library's bytes. Raises OSError or subprocess.SubprocessError if it
    cannot be compiled.
    """
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        for name, text in files.items():
            (folder / name).write_text(text)
        built = folder / "lib.so"
        subprocess.run(
            [cc, *flags, "-fPIC", "-shared", "-o", str(built)]
            + [str(folder / n) for n in files if n.endswith(".c")] + ["-lm"],
            check=True, capture_output=True, timeout=300)
        return built.read_bytes()


__all__ = ["CFLAGS", "compile_library", "compiler", "python_include"]
