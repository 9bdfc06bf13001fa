"""The canonical matrices with their checks, as one CasADi expression compiled to C.

:func:`checked_canonical_function` is what :func:`bikecore.model.canonical_matrices`
runs for one bicycle or many in one call of the compiled C
(``canonical_checked`` in :mod:`bikecore.registry`): the four matrices and
whether there is nothing to check, so that a bicycle that breaks no rule
is never looked at in Python.
"""

from __future__ import annotations

import functools

import casadi as ca

from bikecore.generated import whipple as _generated
from bikecore.parameters import rules
from bikecore.parameters.facts import PARAMETERS

#: Where the flags of :func:`checked_canonical_function` are (strict, with tolerances).
STRICT, TOLERANT = 16, 17


@functools.cache
def checked_canonical_function() -> ca.Function:
    """CasADi Function ``p -> [M, C1, K0, K2, ok, 0, 0]``, each matrix row by row.

    ``ok`` is two flags, 1 where the parameters are finite, give finite
    matrices and pass the physical-sense rules
    (:func:`bikecore.parameters.rules.expression`): strictly (so that one
    bicycle has nothing to warn of), and with the tolerances of
    :func:`~bikecore.parameters.rules.physical_mask` (for an array, whose
    rows are not warned about one by one). Two zeros make five 2x2 blocks,
    so that one bicycle's output is read as a (5, 2, 2) array without a
    reshape.
    """
    p = ca.SX.sym("p", len(PARAMETERS))
    entries = [m[i, j] for m in _generated.canonical_expressions(p)
               for i in range(2) for j in range(2)]
    finite = ca.SX(1)
    for e in entries:
        finite = ca.logic_and(finite, ca.fabs(e) < ca.inf)
    ok = [ca.logic_and(finite, rules.expression(p, strict)) for strict in (True, False)]
    out = ca.vertcat(*entries, *ok, ca.SX(0), ca.SX(0))
    return ca.Function("canonical_checked", [p], [out], ["p"], ["out"])


__all__ = ["checked_canonical_function"]
