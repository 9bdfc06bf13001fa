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
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bikecore import polynomial
from bikecore.errors import ParameterTypeError
from bikecore.model import ParameterInput, linearize

#: Speeds above this (m/s) are not reported; no bicycle is ridden there.
MAX_SPEED = 1000.0

#: Newton steps that polish each root at most, and the relative step at
#: which a root counts as polished.
NEWTON_STEPS = 30
NEWTON_RTOL = 1e-15

_Residual = Callable[[NDArray], tuple[NDArray, NDArray]]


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


@dataclass(frozen=True)
class DoubleRoot:
    """Two real eigenvalues meeting at ``eigenvalue`` at ``speed``."""

    speed: float  #: m/s
    eigenvalue: float  #: the double eigenvalue, 1/s
    birth: bool  #: a complex pair exists just above this speed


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

    #: Coefficients of P(s, v), (..., 5, 5), see :func:`bikecore.polynomial.coefficients`.
    coefficients: NDArray[np.float64]
    real_speeds: NDArray[np.float64]  #: (..., 2), m/s
    real_stabilizing: NDArray[np.bool_]  #: (..., 2)
    hopf_speeds: NDArray[np.float64]  #: (..., 2), m/s
    hopf_frequencies: NDArray[np.float64]  #: (..., 2), rad/s
    hopf_stabilizing: NDArray[np.bool_]  #: (..., 2)
    ranges: NDArray[np.float64]  #: (..., 3, 2), m/s: low and high ends

    @property
    def shape(self) -> tuple[int, ...]:
        """``()`` for one bicycle, ``(n,)`` for n."""
        return self.coefficients.shape[:-2]

    def __len__(self) -> int:
        if not self.shape:
            raise TypeError("critical speeds of one bicycle have no length")
        return self.shape[0]

    def __getitem__(self, i: int) -> CriticalSpeeds:
        """The critical speeds of bicycle ``i`` of many."""
        if not self.shape:
            raise TypeError("critical speeds of one bicycle cannot be indexed")
        return CriticalSpeeds(*(getattr(self, f)[i] for f in self.__dataclass_fields__))

    @functools.cached_property
    def _chosen(self) -> dict[str, NDArray[np.float64]]:
        """Weave, its frequency, capsize and the first stable interval, as arrays."""
        hopf = np.where(self.hopf_stabilizing, self.hopf_speeds, np.nan)
        first = ~np.isnan(hopf[..., 0])
        weave = np.where(first, hopf[..., 0], hopf[..., 1])
        freq = np.where(first, self.hopf_frequencies[..., 0], self.hopf_frequencies[..., 1])
        floor = np.where(np.isnan(weave), 0.0, weave)[..., None]
        with np.errstate(invalid="ignore"):
            up = ~self.real_stabilizing & (self.real_speeds > floor)
        capsize = np.where(up, self.real_speeds, np.inf).min(axis=-1)
        return {"weave": weave, "weave_frequency": np.where(np.isnan(weave), np.nan, freq),
                "capsize": np.where(np.isfinite(capsize), capsize, np.nan),
                "stable_low": self.ranges[..., 0, 0], "stable_high": self.ranges[..., 0, 1]}

    def _get(self, name: str) -> Any:
        value = self._chosen[name]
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
        from bikecore.double_roots import double_roots

        return double_roots(self.coefficients)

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


def characteristic_coefficients(M: NDArray, C1: NDArray, K0: NDArray,
                                K2: NDArray, g: float | NDArray) -> NDArray:
    """Return the coefficients ``P[k, j]`` of ``s**k v**j`` in P(s, v).

    The same as :func:`bikecore.polynomial.coefficients`.
    """
    return polynomial.coefficients(M, C1, K0, K2, g)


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

    Examples
    --------
    >>> import bikecore
    >>> s = critical_speeds(bikecore.benchmark_parameters())
    >>> print(f"{s.weave:.12f} {s.capsize:.12f}")
    4.292382536341 6.024262015388
    """
    return from_coefficients(linearize(p).coefficients)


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
    lin = linearize(p)
    if lin.vector.ndim == 1:
        lin = linearize(lin.vector[None, :])
    return critical_speeds(lin).as_arrays()


def from_coefficients(P: NDArray[np.float64]) -> CriticalSpeeds:
    """Critical speeds from the coefficients of P(s, v), (5, 5) or (n, 5, 5)."""
    t = polynomial.terms_of(P)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        real_v, hopf_v = _roots_in_V(t)
        real_stab = _real_directions(t, real_v)
        hopf_v, hopf_w, hopf_stab = _hopf_crossings(t, hopf_v)
        ranges = _stable_ranges(t, np.concatenate([real_v, hopf_v], axis=-1))
    return CriticalSpeeds(P, real_v, real_stab, hopf_v, hopf_w, hopf_stab, ranges)


def _roots_in_V(t: polynomial.Terms) -> tuple[NDArray, NDArray]:
    """The speeds of both kinds of crossing: roots in V = v**2 of two quadratics.

    A real eigenvalue passes through zero where ``a0(v) = 0``, and a complex
    pair may cross the imaginary axis where the Hurwitz determinant over
    ``v**2`` vanishes (:func:`bikecore.polynomial.hurwitz_in_V`). Both are
    quadratics in V, solved and polished together; each gives at most two
    positive speeds, shape (..., 2).
    """
    q = polynomial.hurwitz_in_V(t)
    c = [np.stack([a, b], axis=-1) for a, b in zip((t[0, 0], t[0, 2], t[0, 4]), q)]
    v = _positive_speeds(c, _in_V(*c))
    return v[..., 0, :], v[..., 1, :]


def _quadratic_V(c0: NDArray, c1: NDArray, c2: NDArray) -> NDArray[np.float64]:
    """Real roots of c0 + c1 V + c2 V**2 without cancellation, (..., 2), NaN-padded."""
    disc = c1 * c1 - 4 * c2 * c0
    q = -0.5 * (c1 + np.copysign(np.sqrt(np.where(disc >= 0, disc, np.nan)), c1))
    quadratic = c2 != 0
    r1 = np.where(quadratic, np.where(q == 0, 0.0, q / c2),
                  np.where(c1 != 0, -c0 / c1, np.nan))
    r2 = np.where(quadratic & (q != 0), c0 / q, np.nan)
    return np.stack([r1, r2], axis=-1)


def _newton(f: _Residual, v: NDArray) -> NDArray[np.float64]:
    """Polish roots of ``f`` (value and derivative) elementwise by Newton's method."""
    active = np.isfinite(v)
    for _ in range(NEWTON_STEPS):
        if not active.any():
            break
        val, der = f(v)
        active &= (der != 0) & np.isfinite(val)
        step = np.where(active, val / np.where(der != 0, der, 1.0), 0.0)
        v = v - step
        active &= ~(np.abs(step) <= NEWTON_RTOL * np.maximum(1.0, np.abs(v)))
    return v


def _positive_speeds(q: list[NDArray], f: _Residual) -> NDArray[np.float64]:
    """Speeds v > 0 with V = v**2 a root of the quadratic ``q`` in V, polished on f.

    Shape (..., 2), increasing, distinct, NaN-padded, at most :data:`MAX_SPEED`.
    """
    V = _quadratic_V(*(np.asarray(c, dtype=float) for c in q))
    v = _newton(f, np.sqrt(np.where(V > 0, V, np.nan)))
    v = np.sort(np.where((v > 0) & (v <= MAX_SPEED), v, np.nan), axis=-1)
    v[..., 1] = np.where(v[..., 1] == v[..., 0], np.nan, v[..., 1])
    return v


def _in_V(c0: NDArray, c1: NDArray, c2: NDArray) -> _Residual:
    """``v -> (c0 + c1 V + c2 V**2, its v-derivative)`` with V = v**2, per row."""
    c0, c1, c2 = (np.asarray(c)[..., None] for c in (c0, c1, c2))

    def f(v: NDArray) -> tuple[NDArray, NDArray]:
        V = v * v
        return c0 + c1 * V + c2 * V * V, (c1 + 2 * c2 * V) * 2 * v

    return f


def _real_directions(t: polynomial.Terms, v: NDArray) -> NDArray[np.bool_]:
    """Whether each real crossing stabilizes: a0'(v) / a1(v) > 0."""
    d2, d4 = t[0, 2][..., None], t[0, 4][..., None]
    a1 = t[1, 1][..., None] * v + t[1, 3][..., None] * v**3
    return (d2 + 2 * d4 * (v * v)) * 2 * v / a1 > 0


def _hopf_crossings(t: polynomial.Terms, v: NDArray) -> tuple[NDArray, NDArray, NDArray]:
    """Complex pairs through the imaginary axis, where a1 / a3 > 0, and their directions."""
    w2 = (t[1, 1][..., None] + t[1, 3][..., None] * v * v) / t[3, 1][..., None]
    pair = w2 > 0  # otherwise a real pair +-sigma, not a crossing
    v = np.where(pair, v, np.nan)
    omega = np.sqrt(np.where(pair, w2, np.nan))
    # Direction from ds/dv = -P_v / P_s at s = i omega.
    tt = {k: x[..., None] for k, x in t.items()}
    d = polynomial.derivatives(tt, 1j * omega, v)
    stabilizing = (-d["Pv"] / d["Ps"]).real < 0
    # Keep increasing order where the first was a real pair and dropped.
    swap = (np.isnan(v[..., 0]) & ~np.isnan(v[..., 1]))[..., None]
    return tuple(np.where(swap, x[..., ::-1], x)  # type: ignore[return-value]
                 for x in (v, omega, stabilizing))


def _stable_ranges(t: polynomial.Terms, crossings: NDArray) -> NDArray[np.float64]:
    """Speed intervals in which every eigenvalue has a negative real part, (..., 3, 2).

    Stability is constant between crossings: one speed in each interval is
    tested (Routh-Hurwitz), and stable neighbours are merged.
    """
    c = np.sort(np.where(np.isfinite(crossings), crossings, np.inf), axis=-1)
    c[..., 1:] = np.where(c[..., 1:] == c[..., :-1], np.inf, c[..., 1:])
    c = np.sort(c, axis=-1)
    zero = np.zeros(c.shape[:-1] + (1,))
    edges = np.concatenate([zero, c, zero + np.inf], axis=-1)
    lo, hi = edges[..., :-1], edges[..., 1:]
    mid = np.where(np.isfinite(hi), 0.5 * (lo + hi), 2.0 * lo + 1.0)
    stable = np.isfinite(lo) & (hi > lo) & polynomial.is_stable(
        polynomial.at_speed({k: x[..., None] for k, x in t.items()}, mid))
    # A range starts at a stable interval after an unstable one and ends at
    # a stable interval before one; lo and hi increase, so sorting pairs them.
    before = np.concatenate([zero.astype(bool), stable[..., :-1]], axis=-1)
    after = np.concatenate([stable[..., 1:], zero.astype(bool)], axis=-1)
    starts = np.sort(np.where(stable & ~before, lo, np.nan), axis=-1)[..., :3]
    ends = np.sort(np.where(stable & ~after, hi, np.nan), axis=-1)[..., :3]
    return np.stack([starts, ends], axis=-1)


__all__ = [
    "MAX_SPEED", "CriticalSpeeds", "DoubleRoot", "HopfCrossing", "RealCrossing",
    "characteristic_coefficients", "critical_speeds", "critical_speeds_batch",
    "from_coefficients",
]
