"""The nonlinear equations of motion of derive/whipple.py (before linearization).

Checked against the nonlinear benchmark of P. Basu-Mandal, A. Chatterjee and
J. M. Papadopoulos, "Hands-free circular motions of a benchmark bicycle",
Proc. R. Soc. A 463 (2007) 1983-2003, doi:10.1098/rspa.2007.1849, Table 1: at
a general state of the benchmark bicycle of Meijaard et al. (2007) (large
lean, steer and rates, no torques) it gives the state's dependent
coordinates and speeds and all the accelerations to 13 decimals, computed
with two independent derivations. The numbers here are those of Table 1 as
transcribed by J. K. Moore in DynamicistToolKit (``dtk/bicycle.py``,
``basu_table_one_input`` and ``basu_table_one_output``).

Basu-Mandal's coordinates differ from Moore's used here. Following Moore's
conversion (``basu_to_moore_input``, ``moore_to_basu`` in the same file),
with the pitch measured here from the benchmark's reference configuration
rather than from the steer axis (so without Moore's offset lam):

=============================  ===========================================
Basu-Mandal                    here
=============================  ===========================================
ground axes x, y, z (z up)     -N.x, N.y, -N.z (N: x forward, y right, z down)
x, y, z: rear wheel centre     position of the point Ro in those axes
theta: yaw (heading)           -q3
psi: lean, from the vertical   pi/2 - q4
phi: pitch of the rear frame   pi - q5
psi_f: steer                   -q7
beta_r, beta_f: wheel angles   -q6, -q8 (relative to the frames carrying them)
=============================  ===========================================

and the same for their first and second time derivatives. In the published
state the heading is zero, so the yaw frame A is the ground's N.

Independent in both formulations: lean, steer and rear wheel rate. Pitch,
yaw rate, pitch rate, front wheel rate and the rear wheel centre's velocity
are dependent, fixed by the constraints; matching them checks the
conversion before the accelerations are compared.

The second check is the linearization: near upright straight-ahead motion
the nonlinear accelerations agree with the published-benchmark linear model
M q'' + v C1 q' + (g K0 + v**2 K2) q = f of bikecore to second order in the
perturbation.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import bikecore

ROOT = Path(__file__).resolve().parents[2]

pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(not (ROOT / "derive").is_dir(),
                       reason="needs a source checkout"),
]

#: Basu-Mandal et al. (2007), Table 1: the state (their coordinates, rad,
#: m, rad/s, m/s). x, y, theta, beta_r and beta_f are zero.
BASU_STATE = {
    "z": 0.2440472102925,
    "psi": 0.9501292851472,
    "phi": 3.1257073014894,
    "psif": 0.2311385135743,
    "xd": -2.8069345714545,
    "yd": -0.1480982396001,
    "zd": 0.1058778746261,
    "thetad": 0.7830033527065,
    "psid": 0.6068425835418,
    "phid": -0.0119185528069,
    "psifd": 0.4859824687093,
    "betard": 8.9129896614890,
    "betafd": 8.0133620584155,
}

#: Basu-Mandal et al. (2007), Table 1: the accelerations (rad/s^2, m/s^2).
BASU_ACCELERATIONS = {
    "xdd": -0.5041626315047,
    "ydd": -0.3449706619454,
    "zdd": -1.4604528332980,
    "thetadd": 0.8353281706379,
    "psidd": -7.8555281128244,
    "phidd": 0.1205543897884,
    "psifdd": -4.6198904039403,
    "betardd": 1.8472554144217,
    "betafdd": 2.4548072904550,
}

# Tolerances. The table prints 13 decimals, so each input is rounded by up
# to 5e-14. Propagated through the equations (a first-order bound from the
# accelerations' sensitivities to lean, steer and the three rates) that
# rounding alone moves the accelerations by up to 2e-12 (steer), 1.4e-12
# (rear wheel), 0.9e-12 (lean); the largest difference seen is 5.4e-13
# (steer), so the accelerations agree to 12 of the 13 printed decimals.
# Coordinates and speeds agree to within 6e-14.
ATOL_ACCELERATION = 1e-12
ATOL_STATE = 1e-13


@pytest.fixture(scope="module")
def eom():
    if str(ROOT / "derive") not in sys.path:
        sys.path.insert(0, str(ROOT / "derive"))
    import nonlinear
    t0 = time.perf_counter()
    out = nonlinear.NonlinearWhipple()
    # Building the model and compiling its equations: about 10 s.
    assert time.perf_counter() - t0 < 120
    return out


@pytest.fixture(scope="module")
def p():
    return bikecore.benchmark_parameters()


@pytest.fixture(scope="module")
def published(eom, p):
    """Motion at the published state, converted to q1..q8, u1..u8."""
    b = BASU_STATE
    return eom.motion(p, lean=math.pi / 2 - b["psi"], steer=-b["psif"],
                      lean_rate=-b["psid"], rear_wheel_rate=-b["betard"],
                      steer_rate=-b["psifd"])


def test_published_configuration(eom, p, published):
    q = published.q
    # The pitch solved from the holonomic constraint is the published one.
    assert q[4] == pytest.approx(math.pi - BASU_STATE["phi"], abs=ATOL_STATE)
    assert abs(published.holonomic_residual) < 1e-15
    # Height of the rear wheel centre.
    assert p["rR"] * math.cos(q[3]) == pytest.approx(BASU_STATE["z"],
                                                     abs=ATOL_STATE)


def test_published_dependent_speeds(eom, p, published):
    u = published.u
    b = BASU_STATE
    assert -u[2] == pytest.approx(b["thetad"], abs=ATOL_STATE)  # yaw rate
    assert -u[4] == pytest.approx(b["phid"], abs=ATOL_STATE)  # pitch rate
    assert -u[7] == pytest.approx(b["betafd"], abs=ATOL_STATE)  # front wheel
    vel, _ = eom.point_kinematics(p, published, "Ro")
    np.testing.assert_allclose([-vel[0], vel[1], -vel[2]],
                               [b["xd"], b["yd"], b["zd"]],
                               rtol=0, atol=ATOL_STATE)


def test_published_accelerations(eom, p, published):
    ud = published.udot
    _, acc = eom.point_kinematics(p, published, "Ro")
    computed = {
        # Independent: lean, steer, rear wheel.
        "psidd": -ud[3], "psifdd": -ud[6], "betardd": -ud[5],
        # Dependent: yaw, pitch, front wheel, rear wheel centre.
        "thetadd": -ud[2], "phidd": -ud[4], "betafdd": -ud[7],
        "xdd": -acc[0], "ydd": acc[1], "zdd": -acc[2],
    }
    errors = {k: computed[k] - v for k, v in BASU_ACCELERATIONS.items()}
    assert all(abs(e) < ATOL_ACCELERATION for e in errors.values()), errors


def test_velocity_constraints_hold(eom, p, published):
    A, _, _ = eom.partial_velocities(p, *published.q[[3, 4, 6]])
    assert np.abs(A @ published.u).max() < 1e-14


def _linear_accelerations(p, v, q, qd, f):
    c = bikecore.canonical_matrices(p)
    g = p["g"]
    return np.linalg.solve(c.M, f - v * c.C1 @ qd - (g * c.K0 + v**2 * c.K2) @ q)


@pytest.mark.parametrize("v", [0.0, 1.0, 4.6, 8.0])
def test_linear_model_agrees_to_second_order(eom, p, v):
    """Near upright straight-ahead rolling at forward speed v the lean and
    steer accelerations are those of the linear model, with differences of
    third order in the perturbation (the second-order terms vanish: the
    bicycle is left-right symmetric, so these are odd functions of the
    lateral state), and the rear wheel's acceleration and the pitch are of
    second order."""
    rear = -v / p["rR"]
    upright = eom.motion(p, 0.0, 0.0, 0.0, rear, 0.0)
    assert np.abs(upright.udot).max() < 1e-12
    assert upright.u[0] == pytest.approx(v, abs=1e-14)

    # Direction of the perturbation: lean, steer, their rates, torques.
    direction = np.array([0.3, -0.5, 0.7, 0.2, 1.5, -0.4])
    residual = {}
    for eps in (1e-3, 1e-4):
        x = eps * direction
        m = eom.motion(p, x[0], x[1], x[2], rear, x[3], torques=(x[4], x[5]))
        linear = _linear_accelerations(p, v, x[:2], x[2:4], x[4:])
        residual[eps] = np.abs(m.udot[[3, 6]] - linear).max()
        assert residual[eps] <= 100 * eps**3, (eps, residual[eps])
        assert abs(m.udot[5]) <= 20 * eps**2  # rear wheel, 0 to first order
        assert abs(m.q[4]) <= eps**2  # pitch, 0 to first order
    # Third order: ten times smaller a perturbation, a thousand times
    # smaller a difference.
    ratio = residual[1e-3] / residual[1e-4]
    assert 900 < ratio < 1100, ratio
