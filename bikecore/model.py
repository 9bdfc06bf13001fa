"""The linearized Whipple bicycle: canonical and state-space matrices.

This module evaluates the functions that ``make derive`` emits into
``generated/`` (shipped as :mod:`bikecore.generated`), compiled to C
(:mod:`bikecore.compiled`), or with CasADi's virtual machine where there
is no compiler. The canonical form is
that of Meijaard et al. (2007), doi:10.1098/rspa.2007.1857:

    M q'' + v C1 q' + (g K0 + v**2 K2) q = f,

with ``q = [lean phi, steer delta]`` and ``f = [lean torque, steer torque]``,
and the state-space form ``x' = A x + B f`` with
``x = [phi, delta, phi', delta']``. Parameters are the benchmark's 26
(:data:`bikecore.parameters.facts.PARAMETERS`), in SI units and radians, with the benchmark's axes
(x forward, y right, z down).
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, NamedTuple, Union, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bikecore import compiled, polynomial
from bikecore.compiled import evaluate_canonical
from bikecore.data import load_reference
from bikecore.errors import ParameterError, ParameterTypeError
from bikecore.parameters import rules
from bikecore.parameters.facts import GRAVITY, PARAMETERS
from bikecore.parameters.inputs import from_array, from_mapping, speed_vector
from bikecore.parameters.parameter_set import ParameterSet

ParameterInput = Union[Mapping[str, float], ArrayLike, "Linearized", "ParameterSet"]


class Canonical(NamedTuple):
    """The canonical matrices; each 2x2, or (n, 2, 2) for n bicycles."""

    M: NDArray[np.float64]
    C1: NDArray[np.float64]
    K0: NDArray[np.float64]
    K2: NDArray[np.float64]


@functools.cache
def _state_space_function() -> Any:
    # The generated Python imports CasADi, for the state space only.
    from bikecore.generated import whipple

    return whipple.state_space()


def parameter_vector(p: ParameterInput) -> NDArray[np.float64]:
    """Return the parameter vector (or an n x 26 array) of ``p``.

    Every input is checked as :func:`bikecore.parameters.validate` checks
    it (the rules of :mod:`bikecore.parameters.rules` with their
    tolerances), except a :class:`~bikecore.parameters.ParameterSet` or a
    :class:`Linearized`, which were checked when they were made (instances
    of those classes only: another object with a ``vector`` method is an
    array like any other, converted and checked).

    Parameters
    ----------
    p : mapping, array_like, ParameterSet or Linearized
        A mapping from every name in :data:`~bikecore.parameters.facts.PARAMETERS`
        to its value, or a vector of 26 values in that order, or an array of
        shape (n, 26).

    Returns
    -------
    numpy.ndarray
        A new float array of shape (26,) or (n, 26); ``p`` is not changed.

    Raises
    ------
    ParameterError
        If a name is missing or unknown, a value is NaN or infinite, or a
        bicycle breaks a physical-sense rule beyond its tolerance (the first
        such row of an (n, 26) array is named).
    ParameterTypeError
        If ``p`` has the wrong shape or a value is not a real number.

    Warns
    -----
    PhysicalSenseWarning
        If one bicycle breaks a rule on moments within its tolerance.

    Examples
    --------
    >>> from bikecore.model import parameter_vector
    >>> parameter_vector(benchmark_parameters()).shape
    (26,)
    >>> parameter_vector(dict(benchmark_parameters(), mB=0.0))
    Traceback (most recent call last):
    ...
    bikecore.errors.ParameterError: parameter mB = 0.0: the rear frame's mass must be positive (kg)
    """
    vec, checked = converted(p)
    if not checked:
        rules.check_vectors(vec)
    return vec


def converted(p: ParameterInput, copy: bool = True) -> tuple[NDArray[np.float64], bool]:
    """The parameter vector (or array) of ``p``, and whether it was checked already.

    :func:`parameter_vector` without the checks of finiteness and of the
    rules (names, types and shapes are checked): a
    :class:`~bikecore.parameters.ParameterSet` or a :class:`Linearized`
    was checked when it was made. The array is new unless ``copy`` is
    false and ``p`` is a C-contiguous float64 array of the right shape
    (which the caller then must not change).
    """
    if isinstance(p, np.ndarray) and not isinstance(p, np.ma.MaskedArray):
        if (not copy and p.dtype == np.float64 and p.flags.c_contiguous
                and p.ndim in (1, 2) and p.shape[-1] == len(PARAMETERS)):
            return p, False
        return from_array(p), False
    if isinstance(p, Linearized):
        return p.vector.copy(), True
    if isinstance(p, ParameterSet):  # checked when it was made; nothing else is trusted
        return p.vector(), True
    vec = from_mapping(p) if isinstance(p, Mapping) else from_array(cast(ArrayLike, p))
    return vec, False


def overflow_error(vec: NDArray[np.float64], index: int | None = None) -> ParameterError:
    """The error for parameters whose matrices are not finite in double precision.

    Names the largest and the smallest nonzero values, the usual cause
    (a unit slip, a value like 1e308 or 1e-300). A checked set cannot get
    here: the rule of scale (:mod:`bikecore.parameters.scale`) refuses such
    values first, by name; this is the last line behind it.
    """
    where = f" of bicycle {index}" if index is not None else ""
    sizes = [(abs(float(x)), n, float(x)) for n, x in zip(PARAMETERS, vec) if x != 0]
    _, big, big_value = max(sizes)
    _, small, small_value = min(sizes)
    return ParameterError(
        f"parameters{where} overflow the model in double precision (its matrices are "
        f"not finite): the largest value is {big} = {big_value!r}, the smallest "
        f"nonzero one {small} = {small_value!r}; give SI units (m, kg, kg m**2) and "
        f"physical magnitudes", parameter=big)


def _check_finite(out: NDArray[np.float64], vec: NDArray[np.float64]) -> Canonical:
    """The matrices of ``out`` (n, 4, 2, 2), or the overflow error of the first bad bicycle."""
    if not np.isfinite(out).all():
        if vec.ndim == 1:
            raise overflow_error(vec)
        i = int(np.flatnonzero(~np.isfinite(out).all(axis=(1, 2, 3)))[0])
        raise overflow_error(vec[i], i)
    return Canonical(*(np.moveaxis(out, 1, 0) if vec.ndim == 2 else out[0]))


def canonical_matrices(p: ParameterInput, backend: str = "auto") -> Canonical:
    """Return the canonical matrices M, C1, K0, K2 of the bicycle ``p``.

    ``M q'' + v C1 q' + (g K0 + v**2 K2) q = f``, ``q = [phi, delta]``.

    Parameters
    ----------
    p : mapping or array_like
        Benchmark parameters (see :func:`parameter_vector`); an (n, 26)
        array evaluates n bicycles at once.
    backend : {"auto", "casadi", "c"}
        The generated C compiled on first use (:mod:`bikecore.compiled`), the
        CasADi virtual machine, or ``"auto"``: the C where it is available.

    Returns
    -------
    Canonical
        ``M`` (kg m^2), ``C1`` (kg m s), ``K0`` (kg m) and ``K2`` (kg), each
        2x2, or each (n, 2, 2) for n bicycles.

    Raises
    ------
    ParameterError
        If a parameter is missing, unknown or not finite, or breaks a
        physical-sense rule; values such as 1e308 or 1e-300, whose terms
        would overflow the model in double precision, break the rule of
        scale (:mod:`bikecore.parameters.scale`).

    Examples
    --------
    >>> import bikecore
    >>> m = bikecore.canonical_matrices(bikecore.benchmark_parameters())
    >>> print(f"{m.M[0, 0]:.5f}")
    80.81722
    """
    if backend not in ("auto", "casadi", "c"):
        raise ParameterTypeError(
            f"backend {backend!r} is unknown: use 'auto', 'casadi' or 'c'")
    if isinstance(p, Linearized) and backend == "auto":
        return p.matrices
    vec, checked = converted(p, copy=False)
    return _matrices(vec, checked, backend)


def _matrices(vec: NDArray[np.float64], checked: bool, backend: str = "auto") -> Canonical:
    """:func:`canonical_matrices` of a vector or array from :func:`converted`.

    Its rules are checked unless ``checked`` (a set checked when it was made).
    """
    if backend != "casadi":
        fast = _compiled_canonical(vec, checked)
        if fast is not None:
            return fast
        if backend == "c":
            raise ParameterTypeError(
                "backend 'c' is not available: no working C compiler was found "
                "(set CC, or use backend='casadi')")
    if not checked:
        rules.check_vectors(vec)
    out = evaluate_canonical(vec if vec.ndim == 2 else vec[None, :], "casadi")
    return _check_finite(out, vec)


#: Where the flags of the checked canonical matrices are, strict and with tolerances
#: (:func:`bikecore.canonical_expr.checked_canonical_function`, compiled as
#: ``canonical_checked``).
_STRICT, _TOLERANT = 16, 17


def _compiled_canonical(vec: NDArray[np.float64], checked: bool) -> Canonical | None:
    """:func:`_matrices` in one call of the compiled C, or None without it."""
    if vec.ndim == 1:
        blocks = compiled.one("canonical_checked", vec, (5, 2, 2))
        if blocks is None:
            return None
        if blocks[4, 0, 0] != 0:  # nothing to check
            return Canonical(blocks[0], blocks[1], blocks[2], blocks[3])
    out = compiled.batch("canonical_checked", vec.reshape(-1, len(PARAMETERS)), 20)
    if out is None:
        return None
    mats = out[:, :16].reshape(-1, 4, 2, 2)
    ok = out[:, _STRICT if vec.ndim == 1 else _TOLERANT] != 0
    if not ok.all():  # a rule broken (an error, or a warning) or an overflow
        if not checked:
            rules.check_vectors(vec, ok)
        return _check_finite(mats, vec)
    return Canonical(*np.moveaxis(mats, 1, 0))


def state_space(p: ParameterInput, speeds: ArrayLike
                ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return the state-space matrices A and B at each forward speed.

    ``x' = A x + B f`` with ``x = [phi, delta, phi', delta']``.

    Parameters
    ----------
    p : mapping or array_like
        Benchmark parameters of one bicycle.
    speeds : float or array_like
        Forward speeds in m/s.

    Returns
    -------
    A : numpy.ndarray
        Shape (len(speeds), 4, 4), or (4, 4) for a scalar speed.
    B : numpy.ndarray
        Shape (4, 2).
    """
    vec = one_bicycle(p).vector
    scalar = np.ndim(speeds) == 0
    v = speed_vector(speeds)
    f = _state_space_function()
    a, b = f.map(v.size)(vec, v.reshape(1, -1))
    A = np.asarray(a).reshape(4, -1, 4).transpose(1, 0, 2)
    B = np.asarray(b)[:, :2]
    return (A[0] if scalar else A), B


def eigenvalues(p: ParameterInput, speeds: ArrayLike) -> NDArray[np.complex128]:
    """Return the four eigenvalues of the bicycle at each forward speed.

    The eigenvalues are the roots ``s`` of
    ``det(M s**2 + v C1 s + g K0 + v**2 K2) = 0``, in 1/s.

    Parameters
    ----------
    p : mapping or array_like
        Benchmark parameters of one bicycle.
    speeds : float or array_like
        Forward speeds in m/s.

    Returns
    -------
    numpy.ndarray
        Complex array of shape (len(speeds), 4), unordered within a row
        (see :mod:`bikecore.eig` for eigenvalues labelled by mode).
    """
    v = speed_vector(speeds)
    return np.asarray(np.linalg.eigvals(state_matrices(p, v)), dtype=complex)


def state_matrices(p: ParameterInput, speeds: ArrayLike) -> NDArray[np.float64]:
    """Return A at each speed, assembled from one evaluation of M, C1, K0, K2.

    Equal to the first output of :func:`state_space`, and faster for many
    speeds: the canonical matrices are evaluated once.
    """
    return one_bicycle(p).state_matrices(speeds)


@dataclass(frozen=True, eq=False)
class Linearized:
    """A bicycle's parameter vector and canonical matrices, computed once.

    Made by :func:`linearize` where a bicycle enters the library, and passed
    down to the analyses (every function that takes parameters takes one),
    so that the parameters are checked and the matrices evaluated once.
    ``vector`` has shape (26,) for one bicycle or (n, 26) for n, and each
    matrix (2, 2) or (n, 2, 2).
    """

    vector: NDArray[np.float64]
    matrices: Canonical

    @property
    def gravity(self) -> NDArray[np.float64]:
        """Gravity, m/s**2: a scalar array, or shape (n,)."""
        return self.vector[..., GRAVITY]

    @functools.cached_property
    def coefficients(self) -> NDArray[np.float64]:
        """Coefficients of the characteristic polynomial, (5, 5) or (n, 5, 5).

        See :func:`bikecore.polynomial.coefficients`.
        """
        return polynomial.coefficients(*self.matrices, self.gravity)

    def state_matrices(self, speeds: ArrayLike) -> NDArray[np.float64]:
        """The state matrix A of one bicycle at each speed, (len(speeds), 4, 4)."""
        v = speed_vector(speeds)
        M, C1, K0, K2 = self.matrices
        M_inv = np.linalg.inv(M)
        A = np.zeros((v.size, 4, 4))
        A[:, 0, 2] = A[:, 1, 3] = 1.0
        A[:, 2:, :2] = -(M_inv @ (self.gravity * K0 + v[:, None, None] ** 2 * K2))
        A[:, 2:, 2:] = -v[:, None, None] * (M_inv @ C1)
        return A


def linearize(p: ParameterInput) -> Linearized:
    """Check and convert the parameters ``p`` once, and evaluate the matrices.

    Parameters
    ----------
    p : mapping or array_like or Linearized
        Benchmark parameters of one bicycle or an (n, 26) array (see
        :func:`parameter_vector`); a :class:`Linearized` is returned as it is.

    Examples
    --------
    >>> import bikecore
    >>> lin = linearize(bikecore.benchmark_parameters())
    >>> print(f"{lin.matrices.M[0, 0]:.5f} {float(lin.gravity)}")
    80.81722 9.81
    """
    if isinstance(p, Linearized):
        return p
    vec, checked = converted(p)
    return Linearized(vec, _matrices(vec, checked))


def one_bicycle(p: ParameterInput) -> Linearized:
    """:func:`linearize` for functions that take a single bicycle.

    Raises
    ------
    ParameterTypeError
        If ``p`` holds more than one bicycle.
    """
    lin = linearize(p)
    if lin.vector.ndim != 1:
        raise ParameterTypeError(
            f"parameter array has shape {lin.vector.shape}: this function takes one "
            f"bicycle, a vector of {len(PARAMETERS)} values")
    return lin


def benchmark_parameters() -> dict[str, float]:
    """Return the benchmark bicycle of Meijaard et al. (2007), Table 1.

    Examples
    --------
    >>> p = benchmark_parameters()
    >>> p["w"], p["c"]
    (1.02, 0.08)
    """
    return dict(load_reference()["parameters"])


__all__ = [
    "Canonical", "Linearized", "linearize", "one_bicycle", "parameter_vector",
    "canonical_matrices", "state_space", "state_matrices", "eigenvalues",
    "benchmark_parameters",
]
