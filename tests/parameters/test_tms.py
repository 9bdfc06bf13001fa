"""The two-mass-skate (TMS) bicycle: skates, point masses, no gyroscopic terms.

Kooijman, Meijaard, Papadopoulos, Ruina and Schwab (2011), "A bicycle can be
self-stable without gyroscopic or caster effects", Science 332:339-342,
doi:10.1126/science.1201959; shipped as ``tms`` with the parameters of
BicycleParameters 1.5.2 (data/bicycles/Tms/Parameters/TmsBenchmark.txt).

Checked against independent computations: BicycleParameters' closed form of
the canonical matrices (``benchmark_par_to_canonical``, Meijaard et al. 2007,
Appendix A) with radii of 1e-300 and no spin moments; NumPy's eigenvalues of
the state matrix; and the critical speeds from a dense scan of the largest
real part plus bisection, written here.
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from bicycleparameters.bicycle import benchmark_par_to_canonical

import bikecore
from bikecore.errors import ParameterError
from bikecore.parameters import load, rules, validate
from bikecore.speeds import critical_speeds

NAMES = bikecore.PARAMETERS

#: BicycleParameters 1.5.2's TmsBenchmark.txt, as printed there.
BP_TMS = dict(w=1.0, c=0.0, lam=0.0872664626, g=9.81, rR=0.0, mR=0.0, IRxx=0.0,
              IRyy=0.0, xB=1.2, zB=-0.4, mB=10.0, IBxx=0.0, IByy=0.0, IBzz=0.0,
              IBxz=0.0, xH=1.02, zH=-0.2, mH=1.0, IHxx=0.0, IHyy=0.0, IHzz=0.0,
              IHxz=0.0, rF=0.0, mF=0.0, IFxx=0.0, IFyy=0.0)


@pytest.fixture(scope="module")
def tms() -> dict[str, float]:
    return dict(load("tms").values)


def _bp_matrices(p):
    """BicycleParameters' closed form, its radii 1e-300 (it divides by them)."""
    q = dict(p, rR=1e-300, rF=1e-300)
    return [np.array(m, dtype=float) for m in benchmark_par_to_canonical(q)]


def test_shipped_values_are_bicycleparameters_tms(tms):
    assert load("tms").name == "tms"
    assert "doi:10.1126/science.1201959" in load("tms").source
    for name in NAMES:
        if name == "lam":  # the file rounds 5 deg to ten digits
            assert tms[name] == np.radians(5.0)
            assert abs(tms[name] - BP_TMS[name]) < 1e-10
        else:
            assert tms[name] == BP_TMS[name], name


def test_canonical_matrices_against_bicycleparameters(tms):
    ours = bikecore.canonical_matrices(tms)
    for name, a, b in zip(("M", "C1", "K0", "K2"), ours, _bp_matrices(tms)):
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12, err_msg=name)
    # No gyroscopic terms: C1[1, 0] is -(mu ST + SF cos lam) = 0 with c = 0.
    assert ours.C1[1, 0] == 0


@pytest.mark.parametrize("backend", ["c", "casadi"])
def test_both_backends_are_finite_and_equal(tms, backend):
    ours = bikecore.canonical_matrices(tms, backend=backend)
    other = bikecore.canonical_matrices(tms, backend="casadi" if backend == "c" else "c")
    for a, b in zip(ours, other):
        assert np.isfinite(a).all()
        np.testing.assert_allclose(a, b, rtol=1e-14, atol=1e-15)


def test_virtual_machine_fallback_equals_compiled_path(tms):
    """BIKECORE_COMPILED=0 in a fresh process: the CasADi VM for everything."""
    code = ("import json, bikecore; from bikecore.speeds import critical_speeds;"
            "from bikecore.parameters import load; p = dict(load('tms').values);"
            "m = bikecore.canonical_matrices(p); s = critical_speeds(p);"
            "print(json.dumps([[x.tolist() for x in m], s.weave, s.capsize]))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, env={"BIKECORE_COMPILED": "0", "PYTHONHASHSEED": "0",
                                          "PATH": ""}).stdout
    import json

    mats, weave, capsize = json.loads(out)
    for a, b in zip(bikecore.canonical_matrices(tms, backend="c"), mats):
        np.testing.assert_allclose(a, np.array(b), rtol=1e-14, atol=1e-15)
    s = critical_speeds(tms)
    assert weave == pytest.approx(s.weave, rel=1e-12)
    assert (capsize is None) == (s.capsize is None or np.isnan(s.capsize))


def _state_matrix(M, C1, K0, K2, g, v):
    """A of the state [phi, delta, phi', delta'] at speed v, with NumPy."""
    Mi = np.linalg.inv(M)
    top = np.hstack([np.zeros((2, 2)), np.eye(2)])
    bottom = np.hstack([-Mi @ (g * K0 + v**2 * K2), -v * Mi @ C1])
    return np.vstack([top, bottom])


def test_eigenvalues_against_numpy_on_bicycleparameters_matrices(tms):
    speeds = np.linspace(0.0, 10.0, 41)
    ours = bikecore.eigenvalues(tms, speeds)
    mats = _bp_matrices(tms)
    for v, row in zip(speeds, ours):
        ref = np.linalg.eigvals(_state_matrix(*mats, tms["g"], v))
        np.testing.assert_allclose(np.sort_complex(row), np.sort_complex(ref),
                                   rtol=1e-9, atol=1e-9)


def _max_real(mats, g, v):
    return np.linalg.eigvals(_state_matrix(*mats, g, v)).real.max()


def _bisect(f, a, b, steps=80):
    fa = f(a)
    for _ in range(steps):
        m = 0.5 * (a + b)
        if (f(m) > 0) == (fa > 0):
            a, fa = m, f(m)
        else:
            b = m
    return 0.5 * (a + b)


def test_critical_speeds_against_a_dense_scan(tms):
    mats, g = _bp_matrices(tms), tms["g"]
    speeds = np.linspace(0.01, 30.0, 3000)
    unstable = np.array([_max_real(mats, g, v) > 0 for v in speeds])
    changes = np.flatnonzero(unstable[1:] != unstable[:-1])
    # Unstable at low speed, stable from one speed on (no capsize speed).
    assert unstable[0] and not unstable[-1] and len(changes) == 1
    i = changes[0]
    onset = _bisect(lambda v: _max_real(mats, g, v), speeds[i], speeds[i + 1])
    # The eigenvalues crossing there are a complex pair: the weave speed.
    at = np.linalg.eigvals(_state_matrix(*mats, g, onset))
    crossing = at[np.argmax(at.real)]
    s = critical_speeds(tms)
    assert s.weave == pytest.approx(onset, rel=1e-9)
    assert s.weave_frequency == pytest.approx(abs(crossing.imag), rel=1e-6)
    assert s.capsize is None or np.isnan(s.capsize)
    assert s.stable_range[0] == pytest.approx(onset, rel=1e-9)
    assert s.stable_range[1] == np.inf


def test_commands_run(tmp_path):
    from bikecore.cli import main

    assert main(["list"]) == 0
    for cmd in ("speeds", "eig", "matrices"):
        assert main([cmd, "tms"]) == 0
    for kind in ("eig", "side"):
        out = tmp_path / f"{kind}.png"
        assert main(["plot", "tms", "--kind", kind, "--out", str(out)]) == 0
        assert out.stat().st_size > 0


# --- the rules -------------------------------------------------------------------


def test_skate_with_a_spin_moment_is_refused(tms):
    with pytest.raises(ParameterError) as err:
        validate(dict(tms, IRxx=0.1, IRyy=0.12))
    assert str(err.value) == (
        "parameters rR = 0.0, IRyy = 0.12: the rear wheel has zero radius and a spin "
        "moment; a wheel of zero radius (a skate) must have IRyy = 0, its spin angular "
        "momentum IRyy/rR per unit speed being undefined otherwise")
    assert err.value.parameter == "rR"
    with pytest.raises(ParameterError, match=r"^parameters rF = 0.0, IFyy = 0.05: the "
                                             r"front wheel has zero radius"):
        validate(dict(tms, IFxx=0.05, IFyy=0.05))
    with pytest.raises(ParameterError, match=r"^parameter rR = -0.1: a wheel radius "
                                             r"must not be negative \(m\)$"):
        validate(dict(tms, rR=-0.1))


def _steer_on_axis(p, height):
    """(xH, zH) on the steer axis at ``height`` above the ground."""
    return dict(p, xH=p["w"] + p["c"] - height * np.tan(p["lam"]), zH=-height)


def _rod_on_axis(p, height, moment):
    """A thin rod along the steer axis, its mass centre on the axis."""
    s, c = np.sin(p["lam"]), np.cos(p["lam"])
    return dict(_steer_on_axis(p, height), IHxx=moment * c * c, IHyy=moment,
                IHzz=moment * s * s, IHxz=-moment * s * c)


@pytest.mark.parametrize("case", ["nothing at the front", "a point mass on the axis",
                                  "a rod along the axis"])
def test_mass_matrix_rule_refuses_a_steer_without_inertia(tms, case):
    p = {"nothing at the front": dict(tms, mH=0.0),
         "a point mass on the axis": _steer_on_axis(tms, 0.3),
         "a rod along the axis": _rod_on_axis(tms, 0.3, 0.05)}[case]
    # Independently: the closed form's M has a zero (or round-off) eigenvalue
    # (it divides by the front's mass: 1e-300 kg stands for none).
    M = _bp_matrices(dict(p, mH=max(p["mH"], 1e-300)))[0]
    e = np.linalg.eigvalsh(M)
    assert e[0] <= 1e-14 * e[1]
    with pytest.raises(ParameterError, match=r"^the mass matrix of lean and steer M = "
                                             r".* is not positive definite, det M = .*"
                                             r"the steer has no inertia") as err:
        validate(p)
    assert err.value.parameter == "mH"
    row = np.array([[p[n] for n in NAMES]])
    assert not rules.physical_mask(row)[0]


def test_point_masses_off_the_axis_are_valid(tms):
    # The same front point mass just off the steer axis has (small) steer inertia.
    p = _steer_on_axis(tms, 0.3)
    p["xH"] += 0.01
    validate(p)
    # A front assembly without mass but with moments of inertia is a bicycle.
    validate(dict(tms, mH=0.0, IHxx=0.05, IHyy=0.06, IHzz=0.01))
    # A skate's mass sits at its contact point, which does not move: a front
    # skate with mass is no inertia for the steer, on the steer axis (c = 0)
    # or not, where only the rear frame's point mass is left (M of rank one).
    for trail, what in ((0.0, "the steer has no inertia"),
                        (0.05, "a combined lean and steer motion moves no mass")):
        p = dict(tms, mH=0.0, mF=1.0, c=trail)
        e = np.linalg.eigvalsh(_bp_matrices(dict(p, mH=1e-300))[0])
        assert e[0] <= 1e-14 * e[1]
        with pytest.raises(ParameterError, match=what):
            validate(p)


def test_random_valid_bicycles_pass_the_mass_matrix_rule():
    from strategies import random_bicycle

    rng = np.random.default_rng(7)
    rule = rules.RULES[-1]
    drawn = [random_bicycle(rng) for _ in range(500)]
    assert all(rule.holds(p) for p in drawn)
    assert rules.physical_mask(np.array([[p[n] for n in NAMES] for p in drawn])).all()
