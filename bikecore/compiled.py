"""The generated C, compiled with the system compiler and cached.

For many bicycles at once, the canonical matrices are evaluated by the C
that ``make derive`` emits (``generated/whipple.c``), compiled on first use
into a shared library together with a small batch loop, and called through
ctypes on NumPy arrays. The library is cached under ``$BIKECORE_CACHE``
(default ``~/.cache/bikecore``), keyed by a hash of the sources and the
compiler, and written through a temporary file and a rename, so concurrent
first uses are safe. Where no compiler is found, compilation fails, or
``BIKECORE_COMPILED=0`` is set, :func:`canonical_batch` returns ``None`` and
callers use the CasADi virtual machine instead; both give the same numbers
(to 1e-14, checked in the tests).
"""

from __future__ import annotations

import ctypes
import functools
import hashlib
import os
import shutil
import subprocess
import tempfile
from importlib import resources
from pathlib import Path

import casadi as ca
import numpy as np
from numpy.typing import NDArray

from bikecore import csource
from bikecore.generated import whipple as _generated

#: Length of the parameter vector, from the generated code.
N_PARAMETERS = len(_generated.PARAMETERS)

_BATCH_TEMPLATE = r"""
#include <stdlib.h>
#include "whipple.h"

/* Canonical matrices of n bicycles: p is n x WHIPPLE_N_PARAMETERS
   (row-major), out is n x WHIPPLE_N_CANONICAL: the outputs of
   canonical_matrices one after the other, each stored column by column. */
int bikecore_canonical_batch(const double* p, double* out, long long n) {
    for (long long k = 0; k < n; ++k) {
        const double* arg[1] = {p + WHIPPLE_N_PARAMETERS * k};
        double* row = out + WHIPPLE_N_CANONICAL * k;
        double* res[canonical_matrices_SZ_RES] = {OFFSETS};
        if (canonical_matrices(arg, res, 0, 0, 0)) return 1;
    }
    return 0;
}

"""


@functools.cache
def _output_sizes() -> tuple[int, ...]:
    """Number of entries of each output of the generated canonical function."""
    f = _generated.canonical_matrices()
    return tuple(f.nnz_out(i) for i in range(f.n_out()))


#: Functions compiled into ``speeds.c`` (from :mod:`bikecore.crossings`,
#: :mod:`bikecore.quartic_expr`, :mod:`bikecore.model` and
#: :mod:`bikecore.parameters.rules`), each with a batch loop
#: ``bikecore_<name>_batch``.
SPEEDS_FUNCTIONS = ("critical_speeds", "double_root_polynomial", "quartic_roots",
                    "canonical_checked", "physical")

def _batch_source() -> str:
    offsets = np.concatenate([[0], np.cumsum(_output_sizes())[:-1]])
    return _BATCH_TEMPLATE.replace("OFFSETS", ", ".join(f"row + {k}" for k in offsets))


def _cache_dir() -> Path:
    root = os.environ.get("BIKECORE_CACHE")
    return Path(root) if root else Path.home() / ".cache" / "bikecore"


def _compiler() -> str | None:
    for name in (os.environ.get("CC"), "cc", "gcc", "clang"):
        if name and shutil.which(name):
            return shutil.which(name)
    return None


def _speeds_source() -> str:
    """Straight-line C of :func:`functions` (:mod:`bikecore.csource`)."""
    return csource.source(functions())


def functions() -> dict[str, ca.Function]:
    """The CasADi functions compiled into ``speeds.c``, by name."""
    from bikecore import crossings, model, quartic_expr
    from bikecore.parameters import rules

    return dict(crossings.functions(), quartic_roots=quartic_expr.function(),
                canonical_checked=model.checked_canonical_function(),
                physical=rules.function())


def _key(sources: dict[str, str], cc: str) -> str:
    """Hash of what the library is built from.

    The critical speeds' C is keyed by the Python that writes it and the
    CasADi version.
    """
    here = Path(__file__).parent
    writers = "".join((here / name).read_text() for name in (
        "crossings.py", "polynomial.py", "quartic_expr.py", "csource.py", "model.py",
        "parameters/rules.py", "parameters/inertia.py"))
    # The expressions start from the generated canonical matrices.
    writers += resources.files("bikecore.generated").joinpath("whipple.py").read_text()
    text = "".join(sources.values()) + _batch_source() + cc + writers + ca.CasadiMeta.version()
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _build(target: Path, sources: dict[str, str], cc: str) -> None:
    """Compile the library into ``target`` through a temporary file and a rename."""
    target.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        files = dict(sources, **{"speeds.c": _speeds_source(), "batch.c": _batch_source()})
        for name, text in files.items():
            (folder / name).write_text(text)
        built = folder / "lib.so"
        subprocess.run(
            [cc, *csource.CFLAGS, "-fPIC", "-shared", "-std=c99", "-o", str(built)]
            + [str(folder / n) for n in ("whipple.c", "speeds.c", "batch.c")] + ["-lm"],
            check=True, capture_output=True, timeout=300)
        partial = target.with_name(f".{target.name}.{os.getpid()}.tmp")
        shutil.copyfile(built, partial)
        os.replace(partial, target)


@functools.cache
def _library() -> ctypes.CDLL | None:
    if os.environ.get("BIKECORE_COMPILED", "1") == "0":
        return None
    cc = _compiler()
    if cc is None:
        return None
    gen = resources.files("bikecore.generated")
    sources = {name: gen.joinpath(name).read_text() for name in ("whipple.c", "whipple.h")}
    target = _cache_dir() / f"whipple-{_key(sources, cc)}.so"
    try:
        if not target.exists():
            _build(target, sources, cc)
        lib = ctypes.CDLL(str(target))
    except (OSError, subprocess.SubprocessError):
        return None
    batches = [("bikecore_canonical_batch", 3)] + [
        (f"bikecore_{name}_batch", 5) for name in SPEEDS_FUNCTIONS]
    for name, args in batches:
        fn = getattr(lib, name)
        fn.argtypes = [ctypes.c_void_p, ctypes.c_void_p] + [ctypes.c_longlong] * (args - 2)
        fn.restype = ctypes.c_int
    return lib


def available() -> bool:
    """Whether the compiled path can be used on this machine."""
    return _library() is not None


def canonical_batch(vec: NDArray[np.float64]) -> NDArray[np.float64] | None:
    """Canonical matrices of the rows of ``vec`` (n x 26) via the compiled C.

    Returns an (n, 4, 2, 2) array (M, C1, K0, K2 of each bicycle), or
    ``None`` when the compiled path is not available.
    """
    lib = _library()
    if lib is None:
        return None
    p = np.ascontiguousarray(vec, dtype=np.float64)
    n = p.shape[0]
    sizes = _output_sizes()
    out = np.empty((n, sum(sizes)))
    if lib.bikecore_canonical_batch(p.ctypes.data, out.ctypes.data, n) != 0:
        return None
    # Stored column by column: transpose each 2x2 block.
    return out.reshape(n, len(sizes), 2, 2).swapaxes(-1, -2)


def batch(name: str, vec: NDArray[np.float64], n_out: int) -> NDArray[np.float64] | None:
    """Function ``name`` of :func:`functions` on the rows of ``vec`` (n x its input length).

    Returns an (n, n_out) array of its stacked outputs, or ``None`` when the
    compiled path is not available.
    """
    lib = _library()
    if lib is None:
        return None
    p = np.ascontiguousarray(vec, dtype=np.float64)
    out = np.empty((p.shape[0], n_out))
    call = getattr(lib, f"bikecore_{name}_batch")
    if call(p.ctypes.data, out.ctypes.data, p.shape[0], p.shape[1], n_out) != 0:
        return None
    return out
