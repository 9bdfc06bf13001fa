"""Normal form of the derivation's coefficients in the parameters and lam.

The linearized equations of ``whipple.py`` have coefficients that are
rational functions of the benchmark parameters, ``sin(lam)`` and
``cos(lam)``. Their normal form here is unique: write ``S = sin(lam)`` and
``C = cos(lam)``, reduce modulo ``S**2 + C**2 - 1`` to degree at most one in
``C``, and expand.

Most coefficients are Laurent polynomials: their only denominators are
powers of single parameters (the wheelbase, the wheel radii). Those are
reduced in SymPy's sparse polynomial ring, with a generator for each
parameter and one for each inverse, converted once per distinct
subexpression: :func:`to_ring` and :func:`from_ring`. Anything else (a
radical, a denominator that is a sum) takes the rational route of
:func:`reduce`, with ``together``.
"""

from __future__ import annotations

import sympy as sm
from sympy.polys.domains import QQ
from sympy.polys.orderings import lex
from sympy.polys.rings import PolyElement, PolyRing

__all__ = ["Laurent", "NotLaurent", "PolyElement", "is_zero", "reduce"]

_S, _C = sm.symbols("S_lam C_lam")


class NotLaurent(ValueError):
    """An expression has a denominator other than powers of single symbols."""


class Laurent:
    """Laurent polynomials in given symbols, ``sin(lam)`` and ``cos(lam)``.

    The ring has the generators ``C, S`` (``cos(lam)``, ``sin(lam)``),
    then one per symbol and one per symbol's inverse; lexicographic order
    with ``C`` first makes the remainder modulo ``S**2 + C**2 - 1`` the
    normal form (degree at most one in ``C``).
    """

    def __init__(self, symbols: list[sm.Symbol], lam: sm.Symbol):
        symbols = sorted(set(symbols) - {lam}, key=str)
        self.lam = lam
        inverse = [sm.Dummy(f"inv_{s}") for s in symbols]
        self.ring = PolyRing([_C, _S, *symbols, *inverse], QQ, lex)
        gens = self.ring.gens
        self.gen = {s: gens[2 + i] for i, s in enumerate(symbols)}
        self.inverse = {s: gens[2 + len(symbols) + i] for i, s in enumerate(symbols)}
        self.gen[sm.cos(lam)] = gens[0]
        self.gen[sm.sin(lam)] = gens[1]
        self.ideal = gens[0]**2 + gens[1]**2 - 1
        self._as = ([sm.cos(lam), sm.sin(lam)] + symbols
                    + [1 / s for s in symbols])
        self._cache: dict[sm.Basic, PolyElement] = {}

    def to_ring(self, expr: sm.Expr) -> PolyElement:
        """``expr`` in normal form, as a ring element (raise NotLaurent)."""
        return self._cancel(self._convert(sm.sympify(expr)).rem(self.ideal))

    def from_ring(self, poly: PolyElement) -> sm.Expr:
        """The expanded expression of a ring element."""
        return poly.as_expr(*self._as)

    def _cancel(self, poly: PolyElement) -> PolyElement:
        """``poly`` with each symbol's and its inverse's powers cancelled."""
        n = len(self.gen) - 2
        terms: dict[tuple[int, ...], object] = {}
        for monom, coeff in poly.terms():
            m = list(monom)
            for i in range(2, 2 + n):
                k = min(m[i], m[i + n])
                m[i] -= k
                m[i + n] -= k
            key = tuple(m)
            terms[key] = terms.get(key, 0) + coeff
        return self.ring.from_dict({m: c for m, c in terms.items() if c})

    def _convert(self, expr: sm.Basic) -> PolyElement:
        cache = self._cache
        hit = cache.get(expr)
        if hit is not None:
            return hit
        if expr.is_Rational:
            out = self.ring.ground_new(QQ(int(expr.p), int(expr.q)))
        elif expr in self.gen:
            out = self.gen[expr]
        elif expr.is_Add:
            out = self.ring.zero
            for a in expr.args:
                out += self._convert(a)
        elif expr.is_Mul:
            out = self.ring.one
            for a in expr.args:
                out *= self._convert(a)
        elif expr.is_Pow and expr.exp.is_Integer:
            n = int(expr.exp)
            if n >= 0:
                out = self._convert(expr.base)**n
            elif expr.base in self.inverse:
                out = self.inverse[expr.base]**(-n)
            else:
                raise NotLaurent(expr)
        else:
            raise NotLaurent(expr)
        cache[expr] = out
        return out


def reduce(expr: sm.Expr, lam: sm.Symbol) -> sm.Expr:
    """Expand and reduce ``expr`` modulo ``sin(lam)**2 + cos(lam)**2 = 1``.

    A Laurent polynomial comes back in the normal form of the module
    docstring. Otherwise the result is a rational function whose numerator
    and denominator are expanded polynomials of degree at most one in
    ``cos(lam)``, radicals' bases reduced the same way.
    """
    expr = sm.sympify(expr)
    symbols = [s for s in expr.free_symbols if isinstance(s, sm.Symbol)]
    try:
        laurent = Laurent(symbols, lam)
        poly = laurent.to_ring(expr)
    except NotLaurent:
        return _reduce_rational(expr, lam)
    return laurent.from_ring(poly)


def _reduce_rational(expr: sm.Expr, lam: sm.Symbol) -> sm.Expr:
    """:func:`reduce` for a rational function, through ``together``."""
    e = expr.xreplace({sm.sin(lam): _S, sm.cos(lam): _C})
    radicals = sorted(e.atoms(sm.Pow), key=sm.count_ops)
    for r in radicals:
        if not r.exp.is_Integer and r.base.has(_S, _C):
            base = reduce(r.base.xreplace({_S: sm.sin(lam), _C: sm.cos(lam)}),
                          lam).xreplace({sm.sin(lam): _S, sm.cos(lam): _C})
            e = e.xreplace({r: base**r.exp})
    num, den = sm.fraction(sm.together(e))
    ideal = _S**2 + _C**2 - 1
    num = sm.rem(sm.expand(num), ideal, _C)
    den = sm.rem(sm.expand(den), ideal, _C)
    out = sm.expand(num) / sm.expand(den)
    return out.xreplace({_S: sm.sin(lam), _C: sm.cos(lam)})


def is_zero(expr: sm.Expr, lam: sm.Symbol) -> bool:
    """Whether ``expr`` vanishes identically in the parameters."""
    return reduce(expr, lam) == 0
