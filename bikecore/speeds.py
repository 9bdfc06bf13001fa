"""Critical speeds, exactly, from the characteristic polynomial.

The eigenvalues ``s`` at forward speed ``v`` are the roots of

    P(s, v) = det(M s**2 + v C1 s + g K0 + v**2 K2)
            = a4 s**4 + a3(v) s**3 + a2(v) s**2 + a1(v) s + a0(v),

where ``a4`` is constant, ``a3`` and ``a1`` are odd and ``a2`` and ``a0``
even polynomials in ``v``. Every critical speed is a root of a polynomial in
``V = v**2``, found without scanning a speed grid and then polished by
Newton's method:

* a real eigenvalue crosses zero where ``a0 = 0`` (quadratic in V);
* a complex pair crosses the imaginary axis (a Hopf bifurcation, such as the
  weave speed) where the Hurwitz determinant
  ``a3 a2 a1 - a4 a1**2 - a0 a3**2`` vanishes (``v**2`` times a quadratic
  in V) and ``a1 / a3 > 0``; the pair is then ``+-i sqrt(a1 / a3)``;
* two real eigenvalues meet (and a complex pair is born or dies) where the
  discriminant of P in ``s`` vanishes (degree 6 in V) at a real double root.

Which way an eigenvalue crosses follows from implicit differentiation,
``ds/dv = -P_v / P_s``, and the speed ranges in which every eigenvalue has a
negative real part follow from the crossings. Definitions follow Meijaard et
al. (2007), doi:10.1098/rspa.2007.1857, Section 3 and Table 2.

The crossings and stable ranges are one CasADi expression of the parameters
(:mod:`bikecore.crossings_expr`; :mod:`bikecore.crossings` says where each
output lies), evaluated by its C (:mod:`bikecore.compiled`) for one bicycle
and for many, or by CasADi's virtual machine where no C compiler is found;
the double roots follow on first use (:mod:`bikecore.double_roots`).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bikecore import compiled, crossings, polynomial
from bikecore.double_roots import DoubleRoot, double_roots
from bikecore.errors import ParameterTypeError
from bikecore.model import ParameterInput, converted, overflow_error
from bikecore.parameters import rules


@dataclass(frozen=True)
class HopfCrossing:
    """A complex pair crossing the imaginary axis at ``speed``."""

    speed: float  #: m/s
    frequency: float  #: |imaginary part| at the crossing, rad/s
    stabilizing: bool  #: real part goes from positive to negative with speed


@dataclass(frozen=True)
class RealCrossing:
    """A real eigenvalue crossing zero at ``speed``."""

    speed: float  #: m/s
    stabilizing: bool  #: the eigenvalue goes from positive to negative


class _Chosen:
    """A speed read from :attr:`CriticalSpeeds._chosen` by its attribute name."""

    def __init__(self, doc: str) -> None:
        self.__doc__ = doc

    def __set_name__(self, owner: type, name: str) -> None:
        self.name = name

    def __get__(self, obj: Any, objtype: type | None = None) -> Any:
        return self if obj is None else obj._get(self.name)


@dataclass(frozen=True, eq=False)
class CriticalSpeeds:
    """Critical speeds of one bicycle, or of many, in m/s.

    ``weave`` is the lowest speed at which a complex pair becomes stable,
    ``weave_frequency`` its frequency there (rad/s). ``capsize`` is the
    lowest speed above the weave speed (above zero if there is no weave
    speed) at which a real eigenvalue becomes unstable. ``stable_range`` is
    the first speed interval in which every eigenvalue has a negative real
    part (its upper end may be ``inf``). For one bicycle these are floats
    (``None`` where there is none), every crossing and stable interval is
    kept in increasing speed (:attr:`hopf`, :attr:`real`,
    :attr:`stable_ranges`), and :attr:`bifurcation`, the last speed at or
    below the weave speed at which two real eigenvalues meet and a complex
    pair is born (the first such speed if there is no weave speed), is found
    on first use. For n bicycles the speeds are arrays of shape (n,) with
    NaN where there is none (:attr:`stable_low` and :attr:`stable_high`
    bound the first stable interval), and ``result[i]`` is bicycle ``i``.

    The fields are the arrays all of this is read from: per bicycle, the
    coefficients of P(s, v), the (at most two) speeds of each kind of
    crossing in increasing order, NaN-padded, with their directions, and the
    (at most three) stable intervals.
    """

    #: The nonzero coefficients of P(s, v), (..., 9), in the order of
    #: :data:`bikecore.polynomial.TERMS`.
    terms: NDArray[np.float64]
    real_speeds: NDArray[np.float64]  #: (..., 2), m/s
    real_stabilizing: NDArray[np.bool_]  #: (..., 2)
    hopf_speeds: NDArray[np.float64]  #: (..., 2), m/s
    hopf_frequencies: NDArray[np.float64]  #: (..., 2), rad/s
    hopf_stabilizing: NDArray[np.bool_]  #: (..., 2)
    ranges: NDArray[np.float64]  #: (..., 3, 2), m/s: low and high ends
    #: (..., 5): the values of :data:`bikecore.crossings.CHOSEN`, NaN where none.
    chosen: NDArray[np.float64]
    #: (..., 26): the parameters these are the critical speeds of.
    parameters: NDArray[np.float64]

    @functools.cached_property
    def coefficients(self) -> NDArray[np.float64]:
        """Coefficients of P(s, v), (..., 5, 5); see :func:`bikecore.polynomial.coefficients`."""
        P = np.zeros(self.terms.shape[:-1] + (5, 5))
        for i, (k, j) in enumerate(polynomial.TERMS):
            P[..., k, j] = self.terms[..., i]
        return P

    @property
    def shape(self) -> tuple[int, ...]:
        """``()`` for one bicycle, ``(n,)`` for n."""
        return self.terms.shape[:-1]

    def __len__(self) -> int:
        if not self.shape:
            raise TypeError("critical speeds of one bicycle have no length")
        return self.shape[0]

    def __getitem__(self, i: int) -> CriticalSpeeds:
        """The critical speeds of bicycle ``i`` of many."""
        if not self.shape:
            raise TypeError("critical speeds of one bicycle cannot be indexed")
        return CriticalSpeeds(*(getattr(self, f)[i] for f in self.__dataclass_fields__))

    @property
    def _chosen(self) -> dict[str, NDArray[np.float64]]:
        """Weave, its frequency, capsize and the first stable interval, as arrays."""
        return {name: self.chosen[..., i] for i, name in enumerate(crossings.CHOSEN)}

    def _get(self, name: str) -> Any:
        value = self.chosen[..., crossings.CHOSEN.index(name)]
        if self.shape:
            return value
        return None if math.isnan(value) else float(value)

    weave = _Chosen("Weave speed, m/s: float or None for one bicycle, (n,) array for many.")
    weave_frequency = _Chosen("Frequency of the weave pair at the weave speed, rad/s.")
    capsize = _Chosen("Capsize speed, m/s.")
    stable_low = _Chosen("Lower end of the first stable interval, m/s.")
    stable_high = _Chosen("Upper end of the first stable interval, m/s (may be inf).")

    def _one(self, what: str) -> None:
        if self.shape:
            raise ParameterTypeError(
                f"{what} is given for one bicycle: these are the critical speeds of "
                f"{self.shape[0]} bicycles, take one with result[i]")

    @property
    def stable_range(self) -> tuple[float, float] | None:
        """The first speed interval in which the bicycle is stable (one bicycle)."""
        self._one("stable_range")
        ranges = self.stable_ranges
        return ranges[0] if ranges else None

    @property
    def stable_ranges(self) -> tuple[tuple[float, float], ...]:
        """Every stable speed interval, in increasing speed (one bicycle)."""
        self._one("stable_ranges")
        return tuple((float(lo), float(hi)) for lo, hi in self.ranges if not math.isnan(lo))

    @property
    def hopf(self) -> tuple[HopfCrossing, ...]:
        """Every complex pair crossing the imaginary axis (one bicycle)."""
        self._one("hopf")
        return tuple(HopfCrossing(float(v), float(w), bool(s)) for v, w, s in zip(
            self.hopf_speeds, self.hopf_frequencies, self.hopf_stabilizing) if not math.isnan(v))

    @property
    def real(self) -> tuple[RealCrossing, ...]:
        """Every real eigenvalue crossing zero (one bicycle)."""
        self._one("real")
        return tuple(RealCrossing(float(v), bool(s))
                     for v, s in zip(self.real_speeds, self.real_stabilizing)
                     if not math.isnan(v))

    @functools.cached_property
    def double_roots(self) -> tuple[DoubleRoot, ...]:
        """Speeds where two real eigenvalues meet, in increasing order (one bicycle)."""
        self._one("double_roots")
        disc = evaluate(self.parameters[None, :], function="double_root_polynomial")[0]
        return double_roots(self.coefficients, disc)

    @functools.cached_property
    def _bifurcation(self) -> DoubleRoot | None:
        births = [d for d in self.double_roots if d.birth]
        if self.weave is not None:
            below = [d for d in births if d.speed <= self.weave]
            return below[-1] if below else None
        return births[0] if births else None

    @property
    def bifurcation(self) -> float | None:
        """Speed at which the weave pair is born (m/s; one bicycle)."""
        return None if self._bifurcation is None else self._bifurcation.speed

    @property
    def bifurcation_eigenvalue(self) -> float | None:
        """The double eigenvalue at :attr:`bifurcation` (1/s; one bicycle)."""
        return None if self._bifurcation is None else self._bifurcation.eigenvalue

    def as_arrays(self) -> dict[str, NDArray[np.float64]]:
        """``weave``, ``weave_frequency``, ``capsize``, ``stable_low``, ``stable_high``.

        Arrays of the batch shape, NaN where the speed does not exist.
        """
        return {k: np.asarray(v, dtype=float) for k, v in self._chosen.items()}


def critical_speeds(p: ParameterInput) -> CriticalSpeeds:
    """Return the critical speeds of the bicycle ``p``, or of many.

    Parameters
    ----------
    p : mapping or array_like or Linearized
        Benchmark parameters of one bicycle, or an (n, 26) array of n.

    Returns
    -------
    CriticalSpeeds
        Weave and capsize speeds, the weave frequency, the speed where the
        weave pair is born, the self-stable speed range and every crossing.

    Raises
    ------
    ParameterError
        If a parameter is missing, unknown or not finite, or a bicycle's
        characteristic polynomial is not finite in double precision.

    Examples
    --------
    >>> import bikecore
    >>> s = critical_speeds(bikecore.benchmark_parameters())
    >>> print(f"{s.weave:.12f} {s.capsize:.12f}")
    4.292382536341 6.024262015388
    """
    vec, checked = converted(p, copy=False)  # the results keep their own copy
    # One bicycle: whether it breaks no rule (nothing to warn of); many:
    # whether each passes the rules with their tolerances.
    one = "critical_speeds_one" if vec.ndim == 1 else "critical_speeds"
    out = evaluate(vec.reshape(-1, vec.shape[-1]), function=one)
    flags = _flags(out)
    ok = flags["checked"][:, 0]
    if not ok.all():  # a rule broken (an error, or a warning) or an overflow
        if not checked:
            rules.check_vectors(vec, ok)
        finite = np.isfinite(out[:, crossings.output_slices()["terms"]]).all(axis=1)
        if not finite.all():
            i = int(np.flatnonzero(~finite)[0])
            raise overflow_error(vec[i], i) if vec.ndim == 2 else overflow_error(vec)
    return from_outputs(out if vec.ndim == 2 else out[0], flags)


def _flags(out: NDArray[np.float64]) -> dict[str, NDArray[np.bool_]]:
    """The flags of :data:`bikecore.crossings.FLAGS` of the outputs ``out``, as booleans.

    Read in one pass over the outputs (they are stored together).
    """
    sl = crossings.output_slices()
    first, last = sl[crossings.FLAGS[0]].start, sl[crossings.FLAGS[-1]].stop
    flags = out[..., first:last] != 0
    return {name: flags[..., sl[name].start - first:sl[name].stop - first]
            for name in crossings.FLAGS}


def evaluate(vec: NDArray[np.float64], backend: str = "auto",
             function: str = "critical_speeds") -> NDArray[np.float64]:
    """The stacked outputs of a function of :mod:`bikecore.crossings_expr` for each row of ``vec``.

    ``function`` is ``"critical_speeds"`` (:func:`bikecore.crossings_expr.function`),
    ``"critical_speeds_one"`` (the same, its ``checked`` strict, for one
    bicycle), ``"critical_speeds_chosen"`` (:func:`bikecore.crossings_expr.chosen_function`)
    or ``"double_root_polynomial"``. ``backend`` ``"c"`` runs the compiled C,
    ``"casadi"`` CasADi's virtual machine, ``"auto"`` the C where it is
    available; they agree to 1e-13.
    """
    if backend != "casadi":
        # The C needs only the output's length: the expression is not built.
        out = compiled.batch(function, vec, crossings.OUTPUT_LENGTHS[function])
        if out is not None:
            return out
        if backend == "c":
            raise ParameterTypeError(
                "backend 'c' is not available: no working C compiler was found "
                "(set CC, or use backend='casadi')")
    # The expressions are built, with CasADi, only where there is no compiled path.
    from bikecore import registry

    f = registry.BUILDERS[function]()
    return np.asarray(f.map(vec.shape[0])(vec.T)).T.reshape(vec.shape[0], -1)


def from_outputs(out: NDArray[np.float64],
                 flags: dict[str, NDArray[np.bool_]] | None = None) -> CriticalSpeeds:
    """:class:`CriticalSpeeds` from the stacked outputs of :func:`evaluate`.

    One bicycle (``out`` of shape (n_out,)) or many (rows, in any memory
    layout); the results are views of ``out`` and of ``flags``, the outputs'
    flags as booleans where they have been read already.
    """
    part = {name: out[..., sl] for name, sl in crossings.output_slices().items()}
    if flags is None:
        flags = _flags(out)
    elif out.ndim == 1:  # one bicycle, its flags read as a row
        flags = {name: f[0] for name, f in flags.items()}
    ranges = part["ranges"]  # (..., 6): low, high of each of three, as (..., 3, 2)
    step = ranges.strides[-1]
    pairs = np.lib.stride_tricks.as_strided(
        ranges, ranges.shape[:-1] + (3, 2), ranges.strides[:-1] + (2 * step, step),
        writeable=False)
    return CriticalSpeeds(
        part["terms"], part["real_speeds"], flags["real_stabilizing"],
        part["hopf_speeds"], part["hopf_frequencies"], flags["hopf_stabilizing"],
        pairs, part["chosen"], part["parameters"])


def critical_speeds_batch(p: ParameterInput) -> dict[str, NDArray[np.float64]]:
    """Critical speeds of many bicycles as arrays.

    :func:`critical_speeds` of the rows of ``p`` (shape (n, 26), or one
    bicycle), returned as :meth:`CriticalSpeeds.as_arrays`: ``weave``,
    ``weave_frequency``, ``capsize`` (m/s, rad/s), ``stable_low`` and
    ``stable_high`` (the first stable interval; ``stable_high`` may be inf),
    each of shape (n,), NaN where the speed does not exist.

    Examples
    --------
    >>> import numpy as np, bikecore
    >>> vec = bikecore.parameter_vector(bikecore.benchmark_parameters())
    >>> out = critical_speeds_batch(np.tile(vec, (3, 1)))
    >>> print(f"{out['weave'][2]:.10f} {out['capsize'][2]:.10f}")
    4.2923825363 6.0242620154
    """
    vec, checked = converted(p, copy=False)
    rows = vec.reshape(-1, vec.shape[-1])
    # The chosen speeds alone, and whether each bicycle passes the rules
    # (with their tolerances) with a finite polynomial.
    out = evaluate(rows, function="critical_speeds_chosen")
    if not (out[:, -1] != 0).all():
        # The full path says why; a set checked when it was made is not checked again.
        full = critical_speeds(p if checked else rows).as_arrays()
        return {name: np.atleast_1d(value) for name, value in full.items()}
    return {name: out[:, i].copy() for i, name in enumerate(crossings.CHOSEN)}


__all__ = [
    "CriticalSpeeds", "HopfCrossing", "RealCrossing", "critical_speeds",
    "critical_speeds_batch", "evaluate", "from_outputs",
]
