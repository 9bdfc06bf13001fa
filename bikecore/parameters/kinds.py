"""The three kinds of values the rules and the expressions read, through one set of operations.

The physical-sense rules, the principal moments and the polynomials of the
model are written once and read three kinds of values: one bicycle's
Python floats, columns of NumPy arrays (many bicycles at once) and CasADi
SX symbols (the expressions compiled to C). The operations here are the
few they need, each right for all three: a selection (:func:`where`),
logical and and or (:func:`both`, :func:`either`), :func:`hypot`,
:func:`fmax` and :func:`fmin`, :func:`divide` and :func:`divide_or_zero`.

A value is symbolic only if CasADi is imported already (its symbols cannot
exist otherwise), so that floats and arrays never import it.
"""

from __future__ import annotations

import math
import sys
from typing import Any

import numpy as np


def symbolic(*values: Any) -> bool:
    """Whether any of ``values`` is a CasADi symbol or expression (SX or MX)."""
    casadi = sys.modules.get("casadi")
    return casadi is not None and any(isinstance(x, (casadi.SX, casadi.MX)) for x in values)


def _casadi() -> Any:
    """CasADi, already imported wherever a value is symbolic."""
    return sys.modules["casadi"]


def where(cond: Any, a: Any, b: Any) -> Any:
    """``a`` where ``cond`` holds, else ``b``: NumPy elementwise, or CasADi's if_else."""
    if symbolic(cond, a, b):
        return _casadi().if_else(cond, a, b)
    return np.where(cond, a, b)


def both(a: Any, b: Any) -> Any:
    """Logical and: of bools, elementwise of arrays, or symbolic."""
    return _casadi().logic_and(a, b) if symbolic(a, b) else a & b


def either(a: Any, b: Any) -> Any:
    """Logical or: of bools, elementwise of arrays, or symbolic."""
    return _casadi().logic_or(a, b) if symbolic(a, b) else a | b


def hypot(a: Any, b: Any) -> Any:
    """``sqrt(a**2 + b**2)`` without overflow."""
    if symbolic(a, b):
        return _casadi().hypot(a, b)
    return np.hypot(a, b) if isinstance(a, np.ndarray) else math.hypot(a, b)


def fmax(a: Any, b: Any) -> Any:
    """The larger of ``a`` and ``b`` (elementwise; NaN only where both are)."""
    if symbolic(a, b):
        return _casadi().fmax(a, b)
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return np.fmax(a, b)
    return b if a != a else (a if b != b else max(a, b))


def fmin(a: Any, b: Any) -> Any:
    """The smaller of ``a`` and ``b`` (elementwise; NaN only where both are)."""
    if symbolic(a, b):
        return _casadi().fmin(a, b)
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return np.fmin(a, b)
    return b if a != a else (a if b != b else min(a, b))


def divide(a: Any, b: Any) -> Any:
    """``a / b`` as IEEE arithmetic gives it, also for floats (inf or NaN where ``b`` is 0)."""
    if isinstance(b, (int, float)) and isinstance(a, (int, float)) and b == 0:
        with np.errstate(all="ignore"):
            return float(np.float64(a) / np.float64(b))
    return a / b


def divide_or_zero(a: Any, b: Any) -> Any:
    """``a / b``, and 0 where ``b`` is 0."""
    if symbolic(a, b):
        ca = _casadi()
        return ca.if_else(b != 0, a / ca.if_else(b != 0, b, 1), 0)
    if isinstance(b, np.ndarray):
        return np.divide(a, b, out=np.zeros(np.shape(b)), where=b != 0)
    return a / b if b != 0 else 0.0


__all__ = ["both", "divide", "divide_or_zero", "either", "fmax", "fmin", "hypot", "symbolic",
           "where"]
