"""The binding: the ways from Python into a library's batch loops.

Every batch loop has one interface, ``n`` rows of a C-contiguous float64
array in, ``n`` rows out::

    int bikecore_<name>_batch(const double* p, double* out, long long n,
                              long long n_in, long long n_out);

Where the interpreter's headers are installed, the library is also a
Python extension module (:func:`source`, compiled into it): ``call`` runs
batch loop ``k`` of its table on NumPy buffers in one C call (the GIL
released for large batches) and ``fill`` checks and copies a tuple of
floats into a buffer. Without the headers the same loops are called through
ctypes (:func:`ctypes_binding`), with the same checks of the buffers' sizes.
"""

from __future__ import annotations

import ctypes
import importlib.machinery
import importlib.util
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import NamedTuple, cast

import numpy as np
from numpy.typing import NDArray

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


def source(batches: Sequence[str]) -> str:
    """C of the extension module whose table holds the batch loops ``batches``, in order."""
    names = [f"bikecore_{name}_batch" for name in batches]
    declarations = "".join(
        f"int {n}(const double*, double*, long long, long long, long long);\n" for n in names)
    return _BINDING.replace("@DECLARATIONS@", declarations).replace("@TABLE@", ", ".join(names))


Call = Callable[[int, NDArray[np.float64], NDArray[np.float64], int, int], int]
Fill = Callable[[tuple, NDArray[np.float64]], bool]


class Binding(NamedTuple):
    """The ways into a library: every batch loop, floats into a buffer (or None); its file."""

    call: Call
    fill: Fill | None
    path: Path


def extension(target: Path) -> Binding | None:
    """The library ``target`` loaded as a Python extension module, or None if it is not one."""
    loader = importlib.machinery.ExtensionFileLoader("_bikecore_compiled", str(target))
    spec = importlib.util.spec_from_file_location("_bikecore_compiled", target, loader=loader)
    if spec is None:
        return None
    try:
        module = importlib.util.module_from_spec(spec)
        loader.exec_module(module)
    except ImportError:
        return None
    return Binding(cast(Call, module.call), cast(Fill, module.fill), target)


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


def ctypes_binding(target: Path, batches: Sequence[str]) -> Binding:
    """``call`` of the batch loops ``batches`` of ``target`` through ctypes.

    Raises AttributeError if a loop is missing and OSError if the library
    cannot be loaded.
    """
    lib = ctypes.CDLL(str(target))
    loops = []
    for name in batches:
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
    return Binding(call, None, target)


__all__ = ["Binding", "ctypes_binding", "extension", "source"]
