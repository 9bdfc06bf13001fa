"""Measurement noise against impossibility: the tolerances of the rules on moments.

The margins are computed here independently (NumPy's eigenvalues of each
inertia tensor; the uncertainty of ``Iyy - 2 Ixx`` in closed form), and
which parameters the linearized equations do not depend on is found by
changing each one and comparing the canonical matrices.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import bikecore
from bikecore.errors import ParameterError, PhysicalSenseWarning
from bikecore.parameters import ParameterSet, rules, tolerance, validate
from bikecore.parameters.facts import UNUSED
from bikecore.speeds import critical_speeds, critical_speeds_batch

NAMES = bikecore.PARAMETERS
MASS_MESSAGE = r"parameter mB = 0\.0: the rear frame's mass must be positive"


def test_the_unused_moments_are_those_the_matrices_do_not_change_with():
    p = bikecore.benchmark_parameters()
    base = np.concatenate([m.ravel() for m in bikecore.canonical_matrices(p)])
    unchanged = []
    for name in NAMES:
        moved = dict(p, **{name: p[name] * 1.01 + 0.001})
        try:
            mats = bikecore.canonical_matrices(moved)
        except ParameterError:  # a rule broken by the change: it is used
            continue
        if np.array_equal(np.concatenate([m.ravel() for m in mats]), base):
            unchanged.append(name)
    # Gravity multiplies K0 outside the matrices.
    assert tuple(n for n in unchanged if n != "g") == UNUSED == ("IByy", "IHyy")


def _body_excess(p: dict, b: str) -> tuple[float, float]:
    """Body b's triangle excess and the sum of the two smaller moments (NumPy)."""
    t = np.array([[p[f"I{b}xx"], 0, p[f"I{b}xz"]], [0, p[f"I{b}yy"], 0],
                  [p[f"I{b}xz"], 0, p[f"I{b}zz"]]])
    e = np.linalg.eigvalsh(t)
    return e[2] - e[1] - e[0], e[1] + e[0]


def test_a_break_repairable_by_IHyy_warns_with_its_margin():
    p = dict(bikecore.benchmark_parameters(), IHyy=0.2)  # far beyond the others' sum
    excess, rest = _body_excess(p, "H")
    with pytest.warns(PhysicalSenseWarning) as record:
        assert validate(p)["IHyy"] == 0.2
    (message,) = [str(w.message) for w in record]
    assert "front assembly" in message
    assert f"broken by {excess:.4g} kg m**2 ({100 * excess / rest:.3g} % of {rest:.6g})" in message
    # The range of IHyy that would repair it: from the difference of the
    # in-plane moments to their sum.
    small, big = np.linalg.eigvalsh([[p["IHxx"], p["IHxz"]], [p["IHxz"], p["IHzz"]]])
    assert f"IHyy from {big - small:.6g} to {big + small:.6g} kg m**2" in message
    with pytest.raises(ParameterError, match="break the triangle inequality"):
        validate(p, strict=True)


def test_stated_uncertainties_decide_what_is_noise():
    p = bikecore.benchmark_parameters()
    # The front wheel's IFyy beyond 2 IFxx by 0.004 kg m**2.
    broken = dict(p, IFyy=2 * p["IFxx"] + 0.004)
    excess = broken["IFyy"] - 2 * broken["IFxx"]
    for s_xx, s_yy, noise in [(0.002, 0.003, True), (0.001, 0.001, False)]:
        sigma = math.hypot(s_yy, 2 * s_xx)  # of IFyy - 2 IFxx, independent errors
        assert (excess <= sigma) is noise
        unc = {"IFxx": s_xx, "IFyy": s_yy}
        if noise:
            with pytest.warns(PhysicalSenseWarning, match=f"{excess / sigma:.3g} standard "
                                                          f"deviations of the stated"):
                ps = ParameterSet(broken, unc, name="wheel")
            assert len(ps.warnings) == 1 and "within measurement noise" in ps.warnings[0]
        else:
            with pytest.raises(ParameterError, match=f"{excess / sigma:.3g} standard "
                                                     f"deviations of the stated uncertainties: "
                                                     f"more than measurement noise"):
                ParameterSet(broken, unc)
    # Without uncertainties, 5 % of 2 IFxx is the noise: 0.004 is 1.4 %.
    with pytest.warns(PhysicalSenseWarning, match="within measurement noise"):
        ParameterSet(broken)
    with pytest.raises(ParameterError, match="more than measurement noise"):
        ParameterSet(dict(p, IFyy=2 * p["IFxx"] * (1 + tolerance.NOISE_RTOL) * 1.001))
    with pytest.raises(ParameterError, match="triangle inequality"):
        ParameterSet(broken, strict=True)


def test_large_stated_uncertainties_give_a_finite_standard_deviation():
    """The excess's standard deviation for uncertainties up to and beyond the rule of scale.

    ``IFyy - 2 IFxx`` is linear, so its standard deviation is known in
    closed form. ``assess`` is called directly for uncertainties beyond the
    rule of scale, which a ParameterSet refuses.
    """
    p = bikecore.benchmark_parameters()
    broken = dict(p, IFyy=2 * p["IFxx"] + 0.004)
    excess = broken["IFyy"] - 2 * broken["IFxx"]
    bound = 100 * (p["mR"] + p["mB"] + p["mH"] + p["mF"]) * p["w"] ** 2  # 100 m w**2
    for s_xx, s_yy in [(bound, bound), (0.0, 1e200), (1e300, 1e300), (3e307, 1e307)]:
        sigma = math.hypot(s_yy, 2 * s_xx)
        assert math.isfinite(sigma)
        verdict = tolerance.assess(tolerance.wheel("F"), broken, {"IFxx": s_xx, "IFyy": s_yy})
        assert verdict.tolerated
        assert (f"{excess / sigma:.3g} standard deviations of the stated uncertainties: "
                f"within measurement noise") in verdict.text
    with pytest.warns(PhysicalSenseWarning, match="standard deviations of the stated"):
        ParameterSet(broken, {"IFxx": bound, "IFyy": bound})
    # The rear frame's indefinite tensor, as in a file with IBxz = 20+/-12000,
    # and with the largest doubles (the derivatives are at most one).
    indefinite = dict(p, IBxz=20.0)
    for sd in (9000.0, 1e308):
        unc = {"IBxx": 0.1, "IBzz": 0.05, "IBxz": sd}
        verdict = tolerance.assess(tolerance.definite("B"), indefinite, unc)
        assert verdict.tolerated and "standard deviations of the stated" in verdict.text
    # A standard deviation beyond the largest double is refused, never "not stated".
    with pytest.raises(ParameterError) as err:
        tolerance.assess(tolerance.wheel("F"), broken, {"IFxx": 1e308, "IFyy": 0.001})
    assert str(err.value) == (
        "uncertainties IFxx +/- 1e+308, IFyy +/- 0.001: the standard deviation they give the "
        "rule's excess is inf, not a finite number: give standard deviations within the "
        "rule of scale")
    assert (err.value.parameter, err.value.section) == ("IFxx", "uncertainties")


def test_an_indefinite_tensor_beyond_noise_is_an_error():
    p = dict(bikecore.benchmark_parameters(), IBxz=6.0)
    small, big = np.linalg.eigvalsh([[p["IBxx"], p["IBxz"]], [p["IBxz"], p["IBzz"]]])
    assert -small > tolerance.NOISE_RTOL * big
    with pytest.raises(ParameterError, match=f"broken by {-small:.4g} kg m"):
        validate(p)


def test_the_library_checks_dicts_and_arrays_as_files_are_checked():
    p = bikecore.benchmark_parameters()
    bad = dict(p, mB=0.0)
    for call in (bikecore.canonical_matrices, critical_speeds, bikecore.linearize,
                 lambda q: bikecore.eigenvalues(q, [1.0])):
        with pytest.raises(ParameterError, match=MASS_MESSAGE):
            call(bad)
        with pytest.raises(ParameterError, match=MASS_MESSAGE):
            call(np.array([bad[n] for n in NAMES]))
    rows = np.array([[q[n] for n in NAMES] for q in (p, p, bad)])
    with pytest.raises(ParameterError, match=r"^bicycle 2: parameter mB = 0\.0"):
        bikecore.canonical_matrices(rows)
    with pytest.raises(ParameterError, match=r"^bicycle 2: parameter mB = 0\.0"):
        critical_speeds_batch(rows)
    # A tolerated break warns for one bicycle and passes in a batch.
    noisy = dict(p, IHyy=0.2)
    with pytest.warns(PhysicalSenseWarning, match="IHyy does not enter"):
        one = bikecore.canonical_matrices(noisy)
    rows = np.array([[q[n] for n in NAMES] for q in (p, noisy)])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        many = bikecore.canonical_matrices(rows)
    for a, b in zip(one, many):
        np.testing.assert_array_equal(a, b[1])
    # A ParameterSet is accepted as it is: it was checked when it was made.
    ps = ParameterSet(p)
    for a, b in zip(bikecore.canonical_matrices(ps), bikecore.canonical_matrices(p)):
        np.testing.assert_array_equal(a, b)


def test_the_mask_tolerates_what_validate_tolerates():
    p = bikecore.benchmark_parameters()
    rows = np.array([[q[n] for n in NAMES] for q in (
        p, dict(p, IHyy=0.2), dict(p, IFyy=2 * p["IFxx"] * 1.02), dict(p, IFyy=0.4))])
    assert rules.physical_mask(rows).tolist() == [True, True, True, False]
    assert rules.physical_mask(rows, strict=True).tolist() == [True, False, False, False]
