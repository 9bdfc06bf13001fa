"""The derivation's tools in derive/: normal form, jets and the canonical split.

Each is checked against SymPy's general routines on small expressions
written here: ``together``/``rem`` and numbers for the normal form,
``diff`` for the jets' derivatives and the constraint Jacobian, and
matrices chosen here for the split into M, C1, K0, K2 (including rows that
break each of its checks).
"""

from __future__ import annotations

import random
import sys
from pathlib import Path

import pytest
import sympy as sm

ROOT = Path(__file__).resolve().parents[2]

pytestmark = pytest.mark.skipif(not (ROOT / "derive").is_dir(),
                                reason="needs a source checkout")

w, c, lam, rR, rF, mB, g, v = sm.symbols("w c lam rR rF mB g v", real=True)
S, C = sm.sin(lam), sm.cos(lam)


@pytest.fixture(scope="module")
def derive_modules():
    if str(ROOT / "derive") not in sys.path:
        sys.path.insert(0, str(ROOT / "derive"))
    import normal_form
    import whipple
    return normal_form, whipple


def _differences(a, b, seed=1):
    """``a - b`` at a few random rational parameter values, to 30 digits."""
    rng = random.Random(seed)
    symbols = sorted((a - b).free_symbols, key=str)
    for _ in range(3):
        point = {s: sm.Rational(rng.randint(3, 17), 10) for s in symbols}
        yield abs((a - b).xreplace(point).evalf(30))


LAURENT = [
    (w + c * S)**2 / w**2 + C**3 * rR / rF - mB * S**2 * C**2 / (w * rR),
    (S**2 + C**2) * mB / w - mB / w,
    sm.Rational(3, 2) * C**4 * S / rR**2 + (w - c * C) * (w + c * C) / (w * rF),
]


@pytest.mark.parametrize("expr", LAURENT)
def test_laurent_route_matches_the_rational_route_and_the_numbers(derive_modules, expr):
    normal_form, _ = derive_modules
    fast = normal_form.reduce(expr, lam)
    rational = sm.expand(normal_form._reduce_rational(expr, lam))
    assert fast == rational
    assert sm.Poly(fast.xreplace({C: sm.Symbol("C")}), sm.Symbol("C")).degree() <= 1
    assert all(d < 1e-25 for d in _differences(fast, expr))


def test_normal_form_is_unique(derive_modules):
    normal_form, _ = derive_modules
    first = normal_form.reduce(mB * S**2 * C**3 / w, lam)
    second = normal_form.reduce(mB * (C**3 - C**5) / w, lam)
    assert first == second
    assert normal_form.is_zero((S**2 + C**2 - 1) * rR / w, lam)
    assert not normal_form.is_zero(S**2 + C**2, lam)


def test_inverses_cancel_in_the_ring(derive_modules):
    normal_form, _ = derive_modules
    laurent = normal_form.Laurent([w, c], lam)
    assert laurent.to_ring(w * c / w - c) == laurent.ring.zero
    assert laurent.to_ring(w**3 / w**2) == laurent.gen[w]


def test_other_denominators_take_the_rational_route(derive_modules):
    normal_form, _ = derive_modules
    expr = (S**2 + C**2) * mB / (w + c * C) + sm.sqrt(S**2 + C**2) * rR
    with pytest.raises(normal_form.NotLaurent):
        normal_form.Laurent([w, c, mB, rR], lam).to_ring(expr)
    out = normal_form.reduce(expr, lam)
    assert sm.simplify(out - (mB / (w + c * C) + rR)) == 0


def test_jet_time_derivative_matches_diff(derive_modules):
    _, whipple = derive_modules
    t = sm.Symbol("t")
    q4, q5, q7 = (sm.Function(n)(t) for n in ("q4", "q5", "q7"))
    u = [sm.Function(f"u{i}")(t) for i in range(1, 9)]
    expr = (sm.sin(q4) * u[0] + sm.cos(q7)**2 * u[3] / w
            + sm.sqrt(1 + sm.sin(q5)**2) * u[5] * rR)
    seeds = {q4: (q4, u[3]), q5: (q5, u[4]), q7: (q7, u[6])}
    seeds |= {ui: (ui, ui.diff(t)) for ui in u}
    _, dt = whipple._Jet(seeds, lam, radicals=False)(expr)
    qdot = {q4.diff(t): u[3], q5.diff(t): u[4], q7.diff(t): u[6]}
    expected = expr.diff(t).xreplace(qdot)
    assert sm.simplify(dt - expected) == 0


def test_constraint_jacobian_matches_diff(derive_modules):
    _, whipple = derive_modules
    t, eps, x4, x7 = sm.symbols("t eps x4 x7")
    q4, q5, q7 = (sm.Function(n)(t) for n in ("q4", "q5", "q7"))
    u = [sm.Function(f"u{i}")(t) for i in range(1, 4)]
    constraints = sm.Matrix([
        u[0] * sm.cos(q4) + u[1] * sm.sin(q7) * w,
        u[2] * sm.sin(q4) * sm.cos(q5) - u[0] * rR * sm.cos(lam + q7),
    ])
    seeds = {q4: (0, x4), q5: (0, 0), q7: (0, x7)}
    A0, A1 = whipple._constraint_jacobian(constraints, seeds, u, lam)
    jac = constraints.jacobian(u).xreplace({q4: eps * x4, q5: 0, q7: eps * x7})
    assert sm.simplify(A0 - jac.xreplace({eps: 0})) == sm.zeros(2, 3)
    assert sm.simplify(A1 - jac.diff(eps).xreplace({eps: 0})) == sm.zeros(2, 3)


def _rows(M, C1, K0, K2, torque=-1, forward=0):
    acc, rate, coord, T = (sm.symbols(f"{n}1 {n}2") for n in ("a", "r", "x", "T"))
    du, da = sm.symbols("du6 da6")
    rows = []
    for i in range(2):
        rows.append(sum(M[i, j] * acc[j] + v * C1[i, j] * rate[j]
                        + (g * K0[i, j] + v**2 * K2[i, j]) * coord[j]
                        for j in range(2)) + torque * T[i] + forward * du)
    perturbations = {"accelerations": list(acc), "rates": list(rate),
                     "coordinates": list(coord), "torques": list(T),
                     "forward": [du, da]}
    return sm.Matrix(rows), perturbations


MATS = (sm.Matrix([[mB * w**2, mB * c * C], [mB * c * C, rR**2]]),
        sm.Matrix([[0, mB * w * C / rF], [-rR * S / w, c]]),
        sm.Matrix([[mB, -mB * c * S], [-mB * c * S, -c * S * C]]),
        sm.Matrix([[0, mB * C / w], [0, rR * S / w**2]]))


def test_canonical_split_returns_the_matrices(derive_modules):
    _, whipple = derive_modules
    rows, perturbations = _rows(*MATS)
    # Written the long way round: sin**2 for 1 - cos**2, products unexpanded.
    rows = rows.xreplace({rR**2: rR**2 * (S**2 + C**2)})
    p = {"lam": lam, "g": g}
    out = whipple._canonical(rows, p, v, perturbations)
    for got, want in zip(out, MATS):
        assert got == want.applyfunc(sm.expand)


@pytest.mark.parametrize(("change", "message"), [
    ({"torque": 1}, "torques do not enter as -f"),
    ({"forward": mB}, "forward speed enters"),
    ({"C1": MATS[1] / v}, "damping not v C1"),
    ({"K2": MATS[3] * v}, "stiffness not"),
    ({"M": MATS[0] * g}, "depends on the speed or gravity"),
    ({"K0": MATS[2] / v}, "depends on the speed or gravity"),
])
def test_canonical_split_checks_can_fail(derive_modules, change, message):
    _, whipple = derive_modules
    mats = dict(zip(("M", "C1", "K0", "K2"), MATS))
    mats |= {k: val for k, val in change.items() if k in mats}
    rows, perturbations = _rows(**mats, **{k: val for k, val in change.items()
                                           if k not in mats})
    with pytest.raises(AssertionError, match=message):
        whipple._canonical(rows, {"lam": lam, "g": g}, v, perturbations)
