"""The physical-sense rules: one table read by the scalar check and the mask.

Over many random bicycles, valid and broken in one to three parameters, the
vectorized mask (``bikecore.parameters.rules.physical_mask``) must accept
exactly the rows that ``validate`` accepts (the sweep uses this mask), and
must agree with
an independent statement of the rules: NumPy's eigenvalues of each inertia
tensor, positive and satisfying the triangle inequality.
"""

from __future__ import annotations

import math
import warnings

import closed_form
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from strategies import bicycles, random_bicycle

import bikecore
from bikecore.errors import ParameterError, ParameterTypeError, PhysicalSenseWarning
from bikecore.parameters import rules, scale, validate

NAMES = bikecore.PARAMETERS


def _broken_bicycles(seed: int, count: int) -> np.ndarray:
    """Random valid bicycles, most with one to three parameters changed."""
    rng = np.random.default_rng(seed)
    drawn = [random_bicycle(rng) for _ in range(count)]
    rows = np.array([[p[n] for n in NAMES] for p in drawn])
    for row in rows[count // 5:]:
        cols = rng.choice(len(NAMES), rng.integers(1, 4), replace=False)
        how = rng.integers(0, 4)
        if how == 0:
            row[cols] *= rng.normal(1, 0.8, len(cols))
        elif how == 1:
            row[cols] = -row[cols]
        elif how == 2:
            row[cols] = rng.choice([0.0, math.nan, math.inf, -math.inf], len(cols))
        else:
            row[cols] *= rng.uniform(0, 5, len(cols))
    # A tenth with one value of any magnitude, for the rule of scale.
    for row in rows[-count // 10:]:
        col = rng.integers(len(NAMES))
        row[col] = math.copysign(10.0 ** rng.uniform(-300, 300), row[col])
    i = {n: NAMES.index(n) for n in NAMES}
    rows[1, i["IRyy"]] = 2 * rows[1, i["IRxx"]]  # a thin ring: on the edge, allowed
    rows[2, i["IFyy"]] = 2 * rows[2, i["IFxx"]] * (1 + 1e-9)  # beyond the edge
    rows[3, i["lam"]] = math.pi / 2
    return rows


def _validates(row: np.ndarray, strict: bool = False) -> bool:
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", PhysicalSenseWarning)
            validate(dict(zip(NAMES, row.tolist())), strict=strict)
    except ParameterError:
        return False
    return True


def _signs_ok(p: dict) -> bool:
    """Finite values, signs, the tilt, mass centres above ground, skates spinless."""
    if not all(math.isfinite(x) for x in p.values()):
        return False
    if not all(p[n] > 0 for n in ("w", "g", "mB")) or not abs(p["lam"]) < math.pi / 2:
        return False
    if not all(p[n] >= 0 for n in ("rR", "rF", "mR", "mH", "mF")):
        return False
    if not all(p[n] >= 0 for n in NAMES if n.startswith("I") and n[-1] == n[-2]):
        return False
    if (p["rR"] == 0 and p["IRyy"] != 0) or (p["rF"] == 0 and p["IFyy"] != 0):
        return False
    return p["zB"] < 0 and p["zH"] < 0 and _scale_ok(p)


def _scale_ok(p: dict) -> bool:
    """The rule of scale stated again: scales in range, ratios bounded, M[0, 0] not tiny."""
    m = p["mR"] + p["mB"] + p["mH"] + p["mF"]
    w, r = p["w"], scale.RATIO
    if not (1e-3 <= w <= 1e3 and 1e-3 <= p["g"] <= 1e3 and 1e-6 <= p["mB"]):
        return False
    if max(p[n] for n in ("mR", "mB", "mH", "mF")) > 1e6:
        return False
    if any(abs(p[n]) > r * w for n in ("c", "rR", "xB", "zB", "xH", "zH", "rF")):
        return False
    if any(abs(x) > r * m * w * w for n, x in p.items() if n.startswith("I")):
        return False
    if any(p[f"I{b}yy"] > r * m * w * p[f"r{b}"] for b in "RF"):
        return False
    with np.errstate(all="ignore"):
        lean = closed_form.canonical(p)[0][0, 0]  # the paper's T_xx
    return bool(lean >= scale.LEAN * m * w * w)


def _by_eigenvalues(row: np.ndarray) -> bool:
    """The rules stated independently: signs, each body's eigenvalues, and M's."""
    p = dict(zip(NAMES, row.tolist()))
    if not _signs_ok(p):
        return False
    tensors = [np.diag([p[f"I{b}xx"], p[f"I{b}yy"], p[f"I{b}xx"]]) for b in "RF"]
    tensors += [np.array([[p[f"I{b}xx"], 0, p[f"I{b}xz"]], [0, p[f"I{b}yy"], 0],
                          [p[f"I{b}xz"], 0, p[f"I{b}zz"]]]) for b in "BH"]
    for t in tensors:
        e = np.linalg.eigvalsh(t)
        if not (e >= 0).all() or e[2] > e[0] + e[1] + 1e-9 * e.sum():
            return False
    return _mass_matrix_definite(p)


def _mass_matrix_definite(p: dict) -> bool:
    """M of the paper's closed form (Appendix A) has eigenvalues of one sign."""
    with np.errstate(all="ignore"):
        M = closed_form.canonical(p)[0]
    e = np.linalg.eigvalsh(M)  # finite: the rule of scale holds
    return bool(e[0] > 1e-9 * e[1])


def _tolerated_by_eigenvalues(row: np.ndarray, noise: float = 0.05) -> bool:
    """The tolerant rules stated independently (no uncertainties: ``noise`` relative).

    A wheel's ``Iyy <= 2 Ixx`` and a body's non-negative in-plane moments
    may be broken by ``noise``; a body's triangle inequality may be broken
    by ``noise`` or by any amount its ``Iyy`` alone could repair (which needs
    its in-plane moments non-negative).
    """
    p = dict(zip(NAMES, row.tolist()))
    if not _signs_ok(p):
        return False
    for b in "RF":
        if p[f"I{b}yy"] - 2 * p[f"I{b}xx"] > noise * 2 * p[f"I{b}xx"] + 1e-9 * p[f"I{b}yy"]:
            return False
    for b in "BH":
        small, big = np.linalg.eigvalsh([[p[f"I{b}xx"], p[f"I{b}xz"]],
                                         [p[f"I{b}xz"], p[f"I{b}zz"]]])
        if small < 0 and -small > noise * big:
            return False
        m = sorted([small, big, p[f"I{b}yy"]])
        if small < 0 and m[2] - m[1] - m[0] > noise * (m[1] + m[0]) + 1e-9 * sum(m):
            return False
    return _mass_matrix_definite(p)


def test_mask_agrees_with_validate():
    P = _broken_bicycles(seed=2024, count=4000)
    mask = rules.physical_mask(P)
    assert mask.dtype == np.bool_ and mask.shape == (len(P),)
    expected = np.array([_validates(row) for row in P])
    np.testing.assert_array_equal(mask, expected)
    # Both kinds of rows are there in numbers.
    assert 500 < mask.sum() < len(P) - 500


def test_mask_agrees_with_the_eigenvalues():
    P = _broken_bicycles(seed=99, count=3000)
    independent = np.array([_by_eigenvalues(row) for row in P])
    mask = rules.physical_mask(P, strict=True)
    # The tolerances differ (1e-12 here, 1e-9 there): only rows on an edge
    # may disagree, and the random rows are not on one.
    edge = np.zeros(len(P), bool)
    edge[1:3] = True
    np.testing.assert_array_equal(mask[~edge], independent[~edge])
    # With the tolerances of measured moments (no uncertainties stated).
    tolerant = rules.physical_mask(P)
    independent = np.array([_tolerated_by_eigenvalues(row) for row in P])
    np.testing.assert_array_equal(tolerant[~edge], independent[~edge])
    assert tolerant.sum() > mask.sum() + 100  # the tolerances matter
    # And strict masks agree with strict validation.
    strict = np.array([_validates(row, strict=True) for row in P])
    np.testing.assert_array_equal(mask, strict)


@settings(max_examples=200, deadline=None)
@given(p=bicycles(), name=st.sampled_from(NAMES),
       value=st.floats(allow_nan=True, allow_infinity=True, width=64))
def test_mask_and_validate_agree_on_one_changed_parameter(p, name, value):
    row = np.array([[dict(p, **{name: value})[n] for n in NAMES]])
    assert bool(rules.physical_mask(row)[0]) == _validates(row[0])


def test_every_rule_failure_names_its_parameter():
    p = bikecore.benchmark_parameters()
    for rule in rules.RULES:
        assert rule.parameter in NAMES
        assert rule.holds(p)
    with pytest.raises(ParameterError) as err:
        validate(dict(p, IBxz=6.0))
    assert err.value.parameter == "IBxz" and err.value.section == "parameters"


def test_mask_refuses_other_shapes():
    with pytest.raises(ParameterTypeError, match=r"parameters have shape \(26,\): give \(n, 26\)"):
        rules.physical_mask(np.ones(26))
    assert rules.physical_mask(np.empty((0, 26))).shape == (0,)
    rows = np.tile(bikecore.parameter_vector(bikecore.benchmark_parameters()), (2, 1))
    with pytest.raises(ParameterTypeError, match=r"^parameters has dtype complex128"):
        rules.physical_mask(rows + 0j)
    with pytest.raises(ParameterTypeError, match=r"^parameters is a masked array"):
        rules.physical_mask(np.ma.masked_array(rows, mask=rows < 0))


# --------------------------------------------------------------------------
# The rule of scale: its derivation, checked on the model itself.

_LENGTHS = ("c", "rR", "xB", "zB", "xH", "zH", "rF")


def _at_the_ratio_bound(rng: np.random.Generator, count: int) -> tuple[np.ndarray, np.ndarray]:
    """Rows with every ratio at +-RATIO or inside, any scales; and each row's m, w."""
    r = scale.RATIO
    rows = np.empty((count, len(NAMES)))
    col = {n: NAMES.index(n) for n in NAMES}
    m_parts = rng.uniform(0, 1, (count, 4))
    m_parts[:, 1] += 1e-3
    m = 10.0 ** rng.uniform(-6, 6, count)
    w = 10.0 ** rng.uniform(-3, 3, count)
    rows[:, col["w"]], rows[:, col["g"]] = w, 10.0 ** rng.uniform(-3, 3, count)
    rows[:, col["lam"]] = rng.uniform(-1.5, 1.5, count)
    total = m_parts.sum(axis=1)
    for i, n in enumerate(("mR", "mB", "mH", "mF")):
        rows[:, col[n]] = m * m_parts[:, i] / total
    edge = rng.choice([-1.0, 1.0], (count, len(NAMES))) * np.where(
        rng.uniform(size=(count, len(NAMES))) < 0.7, 1.0, rng.uniform(-1, 1, (count, len(NAMES))))
    for n in _LENGTHS:
        rows[:, col[n]] = r * w * edge[:, col[n]]
    for n in NAMES:
        if n.startswith("I"):
            rows[:, col[n]] = r * m * w * w * edge[:, col[n]]
    for b in "RF":  # the spin moment per unit radius at its bound too
        spin = np.abs(edge[:, col[f"I{b}yy"]])
        rows[:, col[f"I{b}yy"]] = r * m * w * rows[:, col[f"r{b}"]] * spin
    return rows, np.stack([m, w], axis=1)


def test_matrix_entries_stay_within_the_derived_bound():
    from bikecore.compiled import evaluate_canonical

    rows, mw = _at_the_ratio_bound(np.random.default_rng(5), 20000)
    mats = evaluate_canonical(rows)  # (n, 4, 2, 2): M, C1, K0, K2
    m, w = mw[:, 0], mw[:, 1]
    units = np.stack([m * w * w, m * w, m * w, m], axis=1)[:, :, None, None]
    ratio = np.abs(mats) / units
    bound = scale.ENTRY_COEFFICIENTS * scale.RATIO ** scale.ENTRY_DEGREE
    assert ratio.max() <= bound
    assert ratio.max() > bound / 100  # and the degree is reached: the bound is not loose


@pytest.mark.parametrize("w, g, mass", [
    (1e-3, 1e-3, 1e-6), (1e3, 1e3, 1e6), (1e-3, 1e3, 1e6), (1e3, 1e-3, 1e-6)])
def test_the_benchmark_at_the_bounds_of_scale_gives_the_same_speeds(w, g, mass):
    """The benchmark in other units: the speeds scale as sqrt(g w), nothing overflows."""
    from bikecore.speeds import critical_speeds, evaluate

    p = bikecore.benchmark_parameters()
    length, mass_unit = w / p["w"], mass / p["mB"]
    q = {}
    for n, x in p.items():
        kind = bikecore.parameters.facts.FACTS[n].kind
        q[n] = x * {"length": length, "radius": length, "mass": mass_unit,
                    "moment": mass_unit * length ** 2, "product": mass_unit * length ** 2,
                    "gravity": g / p["g"], "angle": 1.0}[kind]
    d = evaluate(np.array([[q[n] for n in NAMES]]), function="double_root_polynomial")
    assert np.isfinite(d).all() and (d != 0).any()
    factor = math.sqrt(g * w / (p["g"] * p["w"]))
    base, got = critical_speeds(p), critical_speeds(q)
    for name in ("weave", "capsize"):
        want = getattr(base, name) * factor
        if want <= 1000.0:  # speeds above MAX_SPEED are not reported
            assert getattr(got, name) == pytest.approx(want, rel=1e-9)
    eig = bikecore.eigenvalues(q, [0.0, 5.0 * factor])
    assert np.isfinite(eig).all()


def test_the_rule_of_scale_is_derived_with_a_margin():
    assert scale.largest_term() < np.finfo(np.float64).max / 1e20


def test_the_lean_inertia_of_the_rule_is_the_mass_matrix_entry():
    rows, _ = _at_the_ratio_bound(np.random.default_rng(8), 500)
    from bikecore.compiled import evaluate_canonical

    columns = {n: rows[:, i] for i, n in enumerate(NAMES)}
    np.testing.assert_allclose(scale.lean_inertia(columns),
                               evaluate_canonical(rows)[:, 0, 0, 0], rtol=1e-12)
