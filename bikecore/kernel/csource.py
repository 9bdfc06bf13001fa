"""CasADi SX functions as straight-line C, one bicycle per call, in batch loops.

CasADi's own code generator writes a general function (work arrays,
optional arguments, sparsity patterns, a branch-free ``if_else`` as two
multiplications by zero and a sum). For the critical speeds of many
bicycles that generality costs more than the arithmetic. :func:`source`
writes each function of one dense input and one dense output as a plain C
function of local constants, one per instruction of the CasADi algorithm,
in its order and with CasADi's semantics for each operation (a comparison
is 0 or 1; ``if_else_zero(c, x)`` is ``x`` unless ``c == 0``, NaN counting
as true), so that it computes bit for bit what CasADi's virtual machine
computes. The sum ``if_else_zero(c, a) + if_else_zero(!c, b)`` that
CasADi makes of ``if_else(c, a, b)`` is written as the selection
``c ? a : b``, the same value without the arithmetic, and identical
subexpressions are computed once (CasADi's ``cse``). Each function comes
with a batch loop over the rows of an array, the interface of
:mod:`bikecore.kernel.binding`:

    int bikecore_<name>_batch(const double* p, double* out, long long n,
                              long long n_in, long long n_out);

The C is compiled without ``-ffast-math`` and without contracting
multiplications and additions into fused ones (``-ffp-contract=off``,
:data:`bikecore.kernel.build.CFLAGS`), so that rounding is the virtual
machine's.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import casadi as ca

#: CasADi's operation codes by name, ``"ADD"`` for ``casadi.OP_ADD``.
_CODES = {getattr(ca, n): n[3:] for n in dir(ca) if n.startswith("OP_")}

#: C of each unary operation on ``{0}``, as CasADi defines it.
_UNARY = {
    "ASSIGN": "{0}", "NEG": "-{0}", "SQ": "{0} * {0}", "TWICE": "{0} + {0}",
    "INV": "1.0 / {0}", "SQRT": "sqrt({0})", "FABS": "fabs({0})", "EXP": "exp({0})",
    "LOG": "log({0})", "SIN": "sin({0})", "COS": "cos({0})", "TAN": "tan({0})",
    "ASIN": "asin({0})", "ACOS": "acos({0})", "ATAN": "atan({0})",
    "FLOOR": "floor({0})", "CEIL": "ceil({0})", "NOT": "(double)({0} == 0)",
    "SIGN": "bikecore_sign({0})",
}

#: C of each binary operation on ``{0}`` and ``{1}``, as CasADi defines it.
_BINARY = {
    "ADD": "{0} + {1}", "SUB": "{0} - {1}", "MUL": "{0} * {1}", "DIV": "{0} / {1}",
    "POW": "pow({0}, {1})", "CONSTPOW": "pow({0}, {1})", "ATAN2": "atan2({0}, {1})",
    "FMIN": "fmin({0}, {1})", "FMAX": "fmax({0}, {1})", "HYPOT": "hypot({0}, {1})",
    "COPYSIGN": "copysign({0}, {1})", "FMOD": "fmod({0}, {1})",
    "LT": "(double)({0} < {1})", "LE": "(double)({0} <= {1})",
    "EQ": "(double)({0} == {1})", "NE": "(double)({0} != {1})",
    "AND": "(double)(({0} != 0) & ({1} != 0))", "OR": "(double)(({0} != 0) | ({1} != 0))",
    "IF_ELSE_ZERO": "({0} == 0 ? 0.0 : {1})",
}

_HEADER = r"""/* Straight-line C of CasADi SX functions (bikecore.kernel.csource). */
#include <math.h>

static inline double bikecore_sign(double x) {
    double s = x > 0 ? 1.0 : x;
    return x < 0 ? -1.0 : s;
}
"""

_BATCH = r"""
int bikecore_NAME_batch(const double* p, double* out, long long n, long long n_in,
                        long long n_out) {
    if (n_in != N_IN || n_out != N_OUT) return 1;
    for (long long k = 0; k < n; ++k) NAME_one(p + N_IN * k, out + N_OUT * k);
    return 0;
}
"""


class _Def(NamedTuple):
    """What a local constant was computed by: its operation and operands."""

    op: str
    args: tuple[str, ...]


def _constant(value: float) -> str:
    if math.isnan(value):
        return "NAN"
    if math.isinf(value):
        return "INFINITY" if value > 0 else "-INFINITY"
    return repr(float(value))


def _selection(defs: dict[str, _Def], a: str, b: str) -> str | None:
    """``c ? x : y`` if ``a + b`` is ``if_else_zero(c, x) + if_else_zero(!c, y)``."""
    da, db = defs.get(a), defs.get(b)
    if da is None or db is None or da.op != db.op or da.op != "IF_ELSE_ZERO":
        return None
    for (c, x), (nc, y) in ((da.args, db.args), (db.args, da.args)):
        negation = defs.get(nc)
        if negation is not None and negation.op == "NOT" and negation.args[0] == c:
            return f"({c} != 0 ? {x} : {y})"
    return None


def _statements(f: ca.Function) -> list[str]:
    """One C statement per instruction of ``f``'s algorithm."""
    names: dict[int, str] = {}  # work index -> the local constant it holds now
    defs: dict[str, _Def] = {}
    lines = []
    for k in range(f.n_instructions()):
        op = _CODES[f.instruction_id(k)]
        ins, outs = f.instruction_input(k), f.instruction_output(k)
        if op == "OUTPUT":
            lines.append(f"y[{outs[1]}] = {names[ins[0]]};")
            continue
        args = tuple(names[i] for i in ins) if op != "INPUT" else ()
        if op == "INPUT":
            expr = f"x[{ins[1]}]"
        elif op == "CONST":
            expr = _constant(f.instruction_constant(k))
        elif op == "ADD" and (chosen := _selection(defs, *args)) is not None:
            expr = chosen
        elif op in _BINARY:
            expr = _BINARY[op].format(*args)
        elif op in _UNARY:
            expr = _UNARY[op].format(*args)
        else:
            raise ValueError(f"CasADi operation {op} of function {f.name()} has no C here")
        lines.append(f"const double t{k} = {expr};")
        names[outs[0]] = f"t{k}"
        defs[f"t{k}"] = _Def(op, args)
    return lines


def _function(name: str, f: ca.Function) -> str:
    if f.n_in() != 1 or f.n_out() != 1 or not (f.sparsity_in(0).is_dense()
                                               and f.sparsity_out(0).is_dense()):
        raise ValueError(f"function {name} must have one dense input and one dense output")
    n_in, n_out = f.nnz_in(0), f.nnz_out(0)
    # Identical subexpressions once (the same operations on the same operands,
    # so the same values): expressions built apart, such as the rules' and
    # the crossings' canonical matrices, share their work.
    x = ca.SX.sym("x", n_in)
    f = ca.Function(f.name(), [x], [ca.cse(f(x))])
    body = "\n".join("    " + line for line in _statements(f))
    one = (f"\nstatic void {name}_one(const double* restrict x, double* restrict y) {{\n"
           f"{body}\n}}\n")
    batch = (_BATCH.replace("NAME", name).replace("N_IN", str(n_in))
             .replace("N_OUT", str(n_out)))
    return one + batch


def source(functions: dict[str, ca.Function]) -> str:
    """C of each SX function (one dense input, one dense output), by name, with batch loops."""
    return _HEADER + "".join(_function(name, f) for name, f in functions.items())


__all__ = ["source"]
