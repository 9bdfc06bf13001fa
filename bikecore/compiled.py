"""The compiled path: the generated C and the analyses' C, compiled once and cached.

One shared library holds the C that ``make derive`` emits for the
canonical matrices (``generated/whipple.c``), the straight-line C of the
functions of :func:`functions` (the critical speeds, the double-root
polynomial, the quartic's roots, the checked canonical matrices and the
physical-sense rules; :mod:`bikecore.csource`) and a batch loop for each
(:data:`BATCHES`), all with one interface: ``n`` rows of a C-contiguous
float64 array in, ``n`` rows out. It is compiled with the system compiler
on first use and cached in the folder of :mod:`bikecore.library_cache`
(``$BIKECORE_CACHE``, default ``~/.cache/bikecore``), named by a hash of
everything it is built from (the sources, the Python that writes them, the
compiler, CasADi's version and the interpreter). It is loaded only if its
SHA-256 is the one recorded when this user compiled it, in a folder only
this user can write; else it is compiled anew.

Where the interpreter's headers are installed the library is also a Python
extension module, the one thin binding: :func:`batch` and :func:`one` call
a batch loop on NumPy buffers in one C call (about 0.3 us, the GIL
released for large batches), and :func:`floats` checks and copies a
dict's values. Without the headers, or with ``BIKECORE_BINDING=ctypes``
set, the same loops are called through ctypes (with the binding's checks
of the buffers' sizes). Where no compiler is found, compilation fails, or
``BIKECORE_COMPILED=0`` is set, the functions here return ``None`` and
callers use CasADi's virtual machine instead; both give the same numbers
(to 1e-13, checked in the tests).
"""
from __future__ import annotations

import ctypes
import functools
import hashlib
import importlib.machinery
import importlib.util
import os
import shutil
import subprocess
import sys
import sysconfig
import tempfile
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import NamedTuple, cast

import casadi as ca
import numpy as np
from numpy.typing import NDArray

from bikecore import csource, library_cache
from bikecore.generated import whipple as _generated

#: The folder of the generated code (``make derive``'s output, shipped in the package).
_GENERATED = Path(_generated.__file__).parent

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

/* The same with the interface of the other batch loops. */
int bikecore_canonical_rows_batch(const double* p, double* out, long long n, long long n_in,
                                  long long n_out) {
    if (n_in != WHIPPLE_N_PARAMETERS || n_out != WHIPPLE_N_CANONICAL) return 1;
    return bikecore_canonical_batch(p, out, n);
}
"""


#: Functions compiled into ``speeds.c`` (from :mod:`bikecore.crossings`,
#: :mod:`bikecore.quartic_expr`, :mod:`bikecore.model` and
#: :mod:`bikecore.parameters.rules`), each with a batch loop
#: ``bikecore_<name>_batch``.
SPEEDS_FUNCTIONS = ("critical_speeds", "critical_speeds_one", "critical_speeds_chosen",
                    "double_root_polynomial", "quartic_roots", "canonical_checked",
                    "physical")

#: Every batch loop, by name, in the order of the binding's table.
BATCHES = ("canonical_rows", *SPEEDS_FUNCTIONS)

_BINDING = r"""
/* The Python binding: one call for every batch loop, on buffers (NumPy arrays). */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <string.h>

typedef int (*batch_fn)(const double*, double*, long long, long long, long long);
@DECLARATIONS@
static const batch_fn FUNCTIONS[] = {@TABLE@};
static const long N_FUNCTIONS = (long)(sizeof FUNCTIONS / sizeof FUNCTIONS[0]);

static int is_double(const Py_buffer* b) {
    const char* f = b->format;
    return b->itemsize == 8 && f != NULL
        && (strcmp(f, "d") == 0 || strcmp(f, "<d") == 0 || strcmp(f, "=d") == 0);
}

/* call(k, p, out, n_in, n_out): batch loop k on the rows of p (n x n_in) into
   out (n x n_out), both C-contiguous float64; returns the loop's status. */
static PyObject* call(PyObject* self, PyObject* const* args, Py_ssize_t nargs) {
    (void)self;
    if (nargs != 5) {
        PyErr_SetString(PyExc_TypeError, "call(k, p, out, n_in, n_out) takes 5 arguments");
        return NULL;
    }
    long k = PyLong_AsLong(args[0]);
    long long n_in = PyLong_AsLongLong(args[3]), n_out = PyLong_AsLongLong(args[4]);
    if (PyErr_Occurred()) return NULL;
    if (k < 0 || k >= N_FUNCTIONS || n_in <= 0 || n_out <= 0) {
        PyErr_SetString(PyExc_ValueError, "no such batch loop, or sizes not positive");
        return NULL;
    }
    Py_buffer in, out;
    if (PyObject_GetBuffer(args[1], &in, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) < 0) return NULL;
    if (PyObject_GetBuffer(args[2], &out,
                           PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | PyBUF_WRITABLE) < 0) {
        PyBuffer_Release(&in);
        return NULL;
    }
    long long n = (long long)in.len / (8 * n_in);
    int status = -1;
    if (is_double(&in) && is_double(&out) && (long long)in.len == 8 * n * n_in
            && (long long)out.len == 8 * n * n_out) {
        if (n > 64) {
            Py_BEGIN_ALLOW_THREADS
            status = FUNCTIONS[k](in.buf, out.buf, n, n_in, n_out);
            Py_END_ALLOW_THREADS
        } else {
            status = FUNCTIONS[k](in.buf, out.buf, n, n_in, n_out);
        }
    }
    PyBuffer_Release(&in);
    PyBuffer_Release(&out);
    if (status < 0) {
        PyErr_SetString(PyExc_ValueError, "buffers are not float64 of the given sizes");
        return NULL;
    }
    return PyLong_FromLong(status);
}

/* fill(values, out): True, with the values written into out (float64, as many),
   if values is a tuple of Python floats (not their subclasses); False otherwise. */
static PyObject* fill(PyObject* self, PyObject* const* args, Py_ssize_t nargs) {
    (void)self;
    if (nargs != 2) {
        PyErr_SetString(PyExc_TypeError, "fill(values, out) takes 2 arguments");
        return NULL;
    }
    if (!PyTuple_CheckExact(args[0])) Py_RETURN_FALSE;
    Py_ssize_t n = PyTuple_GET_SIZE(args[0]);
    Py_buffer out;
    if (PyObject_GetBuffer(args[1], &out,
                           PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | PyBUF_WRITABLE) < 0) return NULL;
    int ok = is_double(&out) && (Py_ssize_t)out.len == 8 * n;
    double* o = (double*)out.buf;
    for (Py_ssize_t i = 0; ok && i < n; ++i) {
        PyObject* v = PyTuple_GET_ITEM(args[0], i);
        ok = PyFloat_CheckExact(v);
        if (ok) o[i] = PyFloat_AS_DOUBLE(v);
    }
    PyBuffer_Release(&out);
    return PyBool_FromLong(ok);
}

static PyMethodDef METHODS[] = {
    {"call", (PyCFunction)(void (*)(void))call, METH_FASTCALL, "Run a batch loop."},
    {"fill", (PyCFunction)(void (*)(void))fill, METH_FASTCALL, "Floats into a buffer."},
    {NULL, NULL, 0, NULL}};

static struct PyModuleDef MODULE = {PyModuleDef_HEAD_INIT, "_bikecore_compiled", NULL, -1,
                                    METHODS, NULL, NULL, NULL, NULL};

PyMODINIT_FUNC PyInit__bikecore_compiled(void) { return PyModule_Create(&MODULE); }
"""


def _binding_source() -> str:
    names = [f"bikecore_{name}_batch" for name in BATCHES]
    declarations = "".join(
        f"int {n}(const double*, double*, long long, long long, long long);\n" for n in names)
    return _BINDING.replace("@DECLARATIONS@", declarations).replace("@TABLE@", ", ".join(names))


def _python_include() -> str | None:
    """The folder of ``Python.h``, where the interpreter's headers are installed.

    Where a POSIX installation keeps them, else where ``sysconfig`` says
    (which takes a millisecond or two to load).
    """
    version = f"python{sys.version_info.major}.{sys.version_info.minor}"
    usual = Path(sys.base_prefix) / "include" / (version + getattr(sys, "abiflags", ""))
    if (usual / "Python.h").exists():
        return str(usual)
    folder = sysconfig.get_paths().get("include")
    return folder if folder and (Path(folder) / "Python.h").exists() else None


#: Entries of each output of the generated canonical function (M, C1, K0,
#: K2, each 2x2), as ``whipple.h`` says (``WHIPPLE_N_CANONICAL``; checked
#: against the generated function in the tests).
OUTPUT_SIZES = (4, 4, 4, 4)


def _batch_source() -> str:
    offsets = np.concatenate([[0], np.cumsum(OUTPUT_SIZES)[:-1]])
    return _BATCH_TEMPLATE.replace("OFFSETS", ", ".join(f"row + {k}" for k in offsets))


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


def _key(sources: dict[str, str], cc: str, include: str | None) -> str:
    """Hash of what the library is built from.

    The critical speeds' C is keyed by the Python that writes it and the
    CasADi version; the binding by the interpreter it is built for.
    """
    here = Path(__file__).parent
    writers = "".join((here / name).read_text() for name in (
        "compiled.py", "crossings.py", "polynomial.py", "quartic_expr.py", "csource.py",
        "model.py", "parameters/rules.py", "parameters/inertia.py",
        "parameters/tolerance.py", "parameters/facts.py", "parameters/scale.py"))
    # The expressions start from the generated canonical matrices.
    writers += (_GENERATED / "whipple.py").read_text()
    python = f"{include} {sys.version} {importlib.machinery.EXTENSION_SUFFIXES[0]}"
    text = "".join(sources.values()) + cc + python + writers + ca.CasadiMeta.version()
    return hashlib.sha256(text.encode()).hexdigest()[:16]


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


def _build(target: Path, sources: dict[str, str], cc: str, include: str | None) -> None:
    """Compile the library and install it as ``target`` (:func:`bikecore.library_cache.install`).

    With the interpreter's headers (``include``) the library is also a
    Python extension module, the binding; without them, ctypes calls it.
    """
    files = dict(sources, **{"speeds.c": _speeds_source(), "batch.c": _batch_source()})
    if include is not None:
        files["binding.c"] = _binding_source()
    extra = ["-I", include] if include is not None else []
    library_cache.install(target, compile_library(cc, files, [*csource.CFLAGS, *extra]))


Call = Callable[[int, NDArray[np.float64], NDArray[np.float64], int, int], int]
Fill = Callable[[tuple, NDArray[np.float64]], bool]


class _Binding(NamedTuple):
    """The ways into the library: every batch loop, floats into a buffer (or None); its file."""

    call: Call
    fill: Fill | None
    path: Path


def _extension(target: Path) -> _Binding | None:
    """The binding, the library loaded as a Python extension module."""
    loader = importlib.machinery.ExtensionFileLoader("_bikecore_compiled", str(target))
    spec = importlib.util.spec_from_file_location("_bikecore_compiled", target, loader=loader)
    if spec is None:
        return None
    try:
        module = importlib.util.module_from_spec(spec)
        loader.exec_module(module)
    except ImportError:
        return None
    return _Binding(cast(Call, module.call), cast(Fill, module.fill), target)


def _rows(p: NDArray[np.float64], out: NDArray[np.float64], n_in: int, n_out: int) -> int:
    """The number of rows of ``p`` (n x n_in) and ``out`` (n x n_out), as the binding checks it.

    Both C-contiguous float64 (``out`` writable) with ``n * n_in`` and
    ``n * n_out`` entries, whatever their shapes; raises ValueError otherwise.
    """
    if n_in <= 0 or n_out <= 0:
        raise ValueError("no such batch loop, or sizes not positive")
    n = p.size // n_in
    for a, size in ((p, n * n_in), (out, n * n_out)):
        if not (isinstance(a, np.ndarray) and a.dtype == np.float64
                and a.flags.c_contiguous and a.size == size):
            raise ValueError("buffers are not float64 of the given sizes")
    if not out.flags.writeable:
        raise ValueError("buffers are not float64 of the given sizes")
    return n


def _ctypes_call(target: Path) -> _Binding:
    """``call`` through ctypes, where the library has no binding."""
    lib = ctypes.CDLL(str(target))
    loops = []
    for name in BATCHES:
        fn = getattr(lib, f"bikecore_{name}_batch")
        fn.argtypes = [ctypes.c_void_p, ctypes.c_void_p] + [ctypes.c_longlong] * 3
        fn.restype = ctypes.c_int
        loops.append(fn)

    def call(k: int, p: NDArray[np.float64], out: NDArray[np.float64], n_in: int,
             n_out: int) -> int:
        if not 0 <= k < len(loops):
            raise ValueError("no such batch loop, or sizes not positive")
        n = _rows(p, out, n_in, n_out)
        return int(loops[k](p.ctypes.data, out.ctypes.data, n, n_in, n_out))
    return _Binding(call, None, target)


class _Where(NamedTuple):
    """The library's file in the cache folder, and what it is compiled from and by."""

    target: Path
    sources: dict[str, str]
    cc: str
    include: str | None


def _where() -> _Where | None:
    """Where the library is (its name the hash of what it is built from), or None without one.

    None where ``BIKECORE_COMPILED=0`` is set, no compiler is found or no
    cache folder can be had (:func:`bikecore.library_cache.folder`).
    """
    if os.environ.get("BIKECORE_COMPILED", "1") == "0":
        return None
    cc = _compiler()
    folder = library_cache.folder() if cc is not None else None
    if cc is None or folder is None:
        return None
    sources = {name: (_GENERATED / name).read_text() for name in ("whipple.c", "whipple.h")}
    include = None if os.environ.get("BIKECORE_BINDING") == "ctypes" else _python_include()
    return _Where(folder / f"whipple-{_key(sources, cc, include)}.so", sources, cc, include)


@functools.cache
def _library() -> _Binding | None:
    """The one call into the compiled batch loops, or None without a compiler.

    The library in the cache folder is loaded only if it is one this user
    compiled there, whole and unchanged (:func:`bikecore.library_cache.trusted`);
    else it is compiled anew.
    """
    found = _where()
    if found is None:
        return None
    target, sources, cc, include = found
    try:
        if not library_cache.trusted(target):
            _build(target, sources, cc, include)
            if not library_cache.trusted(target):
                return None
        binding = _extension(target) if include is not None else None
        return binding if binding is not None else _ctypes_call(target)
    except (OSError, subprocess.SubprocessError, AttributeError):  # (a loop missing)
        return None


#: Where each batch loop is in the binding's table.
_INDEX = {name: k for k, name in enumerate(BATCHES)}


def available() -> bool:
    """Whether the compiled path can be used on this machine."""
    return _library() is not None


def canonical_batch(vec: NDArray[np.float64]) -> NDArray[np.float64] | None:
    """Canonical matrices of the rows of ``vec`` (n x 26) via the compiled C.

    Returns an (n, 4, 2, 2) array (M, C1, K0, K2 of each bicycle), or
    ``None`` when the compiled path is not available.
    """
    out = batch("canonical_rows", vec, sum(OUTPUT_SIZES))
    if out is None:
        return None
    # Stored column by column: transpose each 2x2 block.
    return out.reshape(out.shape[0], len(OUTPUT_SIZES), 2, 2).swapaxes(-1, -2)


def batch(name: str, vec: NDArray[np.float64], n_out: int) -> NDArray[np.float64] | None:
    """Batch loop ``name`` (:data:`BATCHES`) on the rows of ``vec`` (n x its input length).

    A vector is one row. Returns an (n, n_out) array of its stacked outputs, or ``None`` when the
    compiled path is not available.
    """
    lib = _library()
    if lib is None:
        return None
    p = np.ascontiguousarray(vec, dtype=np.float64)
    if p.ndim == 1:  # one row
        p = p.reshape(1, -1)
    out = np.empty((p.shape[0], n_out))
    if lib.call(_INDEX[name], p, out, p.shape[1], n_out) != 0:
        return None
    return out


def one(name: str, vec: NDArray[np.float64],
        shape: int | tuple[int, ...]) -> NDArray[np.float64] | None:
    """Batch loop ``name`` on one row, a C-contiguous float64 vector.

    :func:`batch` without its conversions, for one bicycle: the outputs in
    an array of ``shape`` (its size the number of outputs); None when the
    compiled path is not available.
    """
    lib = _library()
    if lib is None:
        return None
    out = np.empty(shape)
    if lib.call(_INDEX[name], vec, out, vec.size, out.size) != 0:  # one row
        return None
    return out


def floats(values: tuple) -> NDArray[np.float64] | None:
    """``values`` as a new float64 array if every one is a Python float, else None.

    The binding's check and copy, one C loop; None also where there is no
    binding (the caller converts and checks in Python).
    """
    lib = _library()
    if lib is None or lib.fill is None:
        return None
    out = np.empty(len(values))
    return out if lib.fill(values, out) else None
