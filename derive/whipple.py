"""Kane's-method derivation of the linearized Whipple bicycle.

Reference: J. P. Meijaard, J. M. Papadopoulos, A. Ruina and A. L. Schwab,
"Linearized dynamics equations for the balance and steer of a bicycle: a
benchmark and review", Proc. R. Soc. A 463 (2007) 1955-1982,
doi:10.1098/rspa.2007.1857.

The bicycle is four rigid bodies: rear wheel R, rear frame B (rider rigidly
attached), front handlebar-and-fork assembly H and front wheel F, joined by
the rear hub, the steer axis and the front hub. Knife-edge wheels roll without
slip on flat level ground. Parameters are the benchmark's, with its axes:
x forward, y to the right, z down, origin at the rear contact point, all
bodies described in the upright straight-ahead reference configuration.

Coordinates follow J. K. Moore's numbering (q1..q8, u1..u8, see
``COORDINATES``). The equations of motion are formed with
:class:`sympy.physics.mechanics.KanesMethod` for the unconstrained system
(all eight speeds independent). The constraints are then imposed and the
equations linearized at the operating point, upright and straight ahead at
forward speed ``v``: every quantity is expanded to first order along a
perturbed trajectory, and the dependent speeds and accelerations are
eliminated with the constraint Jacobians evaluated there (Kane's
nonholonomic partial velocities). The result is

    M q'' + v C1 q' + (g K0 + v**2 K2) q = f,  q = [phi, delta],
    f = [T_phi, T_delta].
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import sympy as sm
import sympy.physics.mechanics as me

#: Benchmark parameter names in the order of Meijaard et al. (2007), Table 1.
PARAMETERS = (
    "w", "c", "lam", "g",
    "rR", "mR", "IRxx", "IRyy",
    "xB", "zB", "mB", "IBxx", "IByy", "IBzz", "IBxz",
    "xH", "zH", "mH", "IHxx", "IHyy", "IHzz", "IHxz",
    "rF", "mF", "IFxx", "IFyy",
)

#: What each generalized coordinate is (Moore's numbering).
COORDINATES = {
    "q1": "rear contact point, distance along N.x",
    "q2": "rear contact point, distance along N.y",
    "q3": "yaw of the rear frame about N.z (heading)",
    "q4": "lean (roll) of the rear frame about the yaw frame's x axis: phi",
    "q5": "pitch of the rear frame about the lean frame's y axis (dependent)",
    "q6": "rear wheel rotation relative to the rear frame",
    "q7": "steer of the front assembly about the steer axis: delta",
    "q8": "front wheel rotation relative to the front assembly",
}

#: What each generalized speed is.
SPEEDS = {
    "u1": "rear contact point velocity along the yaw frame's x axis",
    "u2": "rear contact point velocity along the yaw frame's y axis",
    "u3": "yaw rate, q3'",
    "u4": "lean rate, q4'",
    "u5": "pitch rate, q5'",
    "u6": "rear wheel rate, q6'",
    "u7": "steer rate, q7'",
    "u8": "front wheel rate, q8'",
}


@dataclass
class Derivation:
    """The symbolic results of :func:`derive`."""

    parameters: dict[str, sm.Symbol]
    v: sm.Symbol
    M: sm.Matrix
    C1: sm.Matrix
    K0: sm.Matrix
    K2: sm.Matrix
    report: list[tuple[str, float, str]] = field(default_factory=list)


class _Phases:
    """Collect wall time per phase of the derivation."""

    def __init__(self) -> None:
        self.rows: list[tuple[str, float, str]] = []
        self._t = time.perf_counter()

    def done(self, name: str, detail: str = "") -> None:
        now = time.perf_counter()
        self.rows.append((name, now - self._t, detail))
        self._t = now


def _first_order(expr: sm.Expr, eps: sm.Symbol) -> sm.Expr:
    """Return the coefficient of ``eps`` in the Taylor series of ``expr``."""
    return sm.diff(expr, eps).subs(eps, 0)


def derive() -> Derivation:
    """Derive M, C1, K0 and K2 of the Whipple bicycle symbolically."""
    phases = _Phases()

    # --- Coordinates and speeds -------------------------------------------
    q1, q2, q3, q4, q5, q6, q7, q8 = me.dynamicsymbols("q1:9")
    u1, u2, u3, u4, u5, u6, u7, u8 = me.dynamicsymbols("u1:9")
    q = [q1, q2, q3, q4, q5, q6, q7, q8]
    u = [u1, u2, u3, u4, u5, u6, u7, u8]
    t = me.dynamicsymbols._t
    T4, T7 = me.dynamicsymbols("T4 T7")  # lean and steer torques

    # --- Parameters ---------------------------------------------------------
    p = {name: sm.Symbol(name, real=True) for name in PARAMETERS}
    w, c, lam, g = p["w"], p["c"], p["lam"], p["g"]
    rR, mR, IRxx, IRyy = p["rR"], p["mR"], p["IRxx"], p["IRyy"]
    xB, zB, mB = p["xB"], p["zB"], p["mB"]
    xH, zH, mH = p["xH"], p["zH"], p["mH"]
    rF, mF, IFxx, IFyy = p["rF"], p["mF"], p["IFxx"], p["IFyy"]
    v = sm.Symbol("v", real=True)  # forward speed of the operating point

    # --- Reference frames ---------------------------------------------------
    N = me.ReferenceFrame("N")  # ground: x forward, y right, z down
    A = N.orientnew("A", "Axis", (q3, N.z))  # yaw frame
    E = A.orientnew("E", "Axis", (q4, A.x))  # lean frame: the rear wheel plane
    B = E.orientnew("B", "Axis", (q5, E.y))  # rear frame, fixed to the rider
    R = B.orientnew("R", "Axis", (q6, B.y))  # rear wheel
    # C is fixed in B with C.z along the steer axis, pointing down: the
    # axis is tilted back from vertical by lam.
    C = B.orientnew("C", "Axis", (lam, B.y))
    H = C.orientnew("H", "Axis", (q7, C.z))  # handlebar and fork
    F = H.orientnew("F", "Axis", (q8, H.y))  # front wheel

    # Angular velocities in terms of the generalized speeds.
    A.set_ang_vel(N, u3 * N.z)
    E.set_ang_vel(A, u4 * A.x)
    B.set_ang_vel(E, u5 * E.y)
    R.set_ang_vel(B, u6 * B.y)
    C.set_ang_vel(B, 0)
    H.set_ang_vel(C, u7 * C.z)
    F.set_ang_vel(H, u8 * H.y)

    # Components in C of a vector given in B's axes (x, z) in the reference
    # configuration, where C.x = cos(lam) B.x - sin(lam) B.z and
    # C.z = sin(lam) B.x + cos(lam) B.z. Fixed in H, these are H components.
    def in_steer_axes(bx: sm.Expr, bz: sm.Expr) -> tuple[sm.Expr, sm.Expr]:
        return (bx * sm.cos(lam) - bz * sm.sin(lam),
                bx * sm.sin(lam) + bz * sm.cos(lam))

    # --- Points -------------------------------------------------------------
    O = me.Point("O")  # fixed point on the ground
    O.set_vel(N, 0)
    P = O.locatenew("P", q1 * N.x + q2 * N.y)  # rear contact point
    # In the rear wheel's plane (E.x, E.z) the wheel centre is straight above
    # the contact point.
    Ro = P.locatenew("Ro", -rR * E.z)
    Bo = Ro.locatenew("Bo", xB * B.x + (zB + rR) * B.z)
    # The steer axis meets the ground at x = w + c in the reference
    # configuration; S is that point, fixed in B and in H.
    S = Ro.locatenew("S", (w + c) * B.x + rR * B.z)
    hx, hz = in_steer_axes(xH - w - c, zH)
    Ho = S.locatenew("Ho", hx * H.x + hz * H.z)
    fx, fz = in_steer_axes(-c, -rF)
    Fo = S.locatenew("Fo", fx * H.x + fz * H.z)
    # The front contact point is the lowest point of the front wheel's rim:
    # from the centre, along the wheel plane's steepest downward direction.
    down = H.y.cross(A.z).cross(H.y)
    Q = Fo.locatenew("Q", rF * down / down.magnitude())

    # --- Velocities -----------------------------------------------------------
    # u1, u2: velocity of the rear contact point in the yaw frame.
    P.set_vel(N, u1 * A.x + u2 * A.y)
    Ro.v2pt_theory(P, N, E)  # Ro follows P, both in the wheel plane E
    Bo.v2pt_theory(Ro, N, B)
    S.v2pt_theory(Ro, N, B)
    Ho.v2pt_theory(S, N, H)
    Fo.v2pt_theory(S, N, H)
    # Material points of the wheels at the contact points.
    R_contact = Ro.locatenew("R_contact", rR * E.z)
    R_contact.v2pt_theory(Ro, N, R)
    Q.v2pt_theory(Fo, N, F)

    # --- Inertia --------------------------------------------------------------
    # Wheels are axisymmetric about their axles, so their inertia dyadics are
    # written in the carrier frames (E and H), free of the wheel angles.
    # The rear frame's and front assembly's tensors are given in the
    # benchmark axes; the front assembly's is rotated into the steer axes.
    I_R = me.inertia(E, IRxx, IRyy, IRxx)
    I_B = me.inertia(B, p["IBxx"], p["IByy"], p["IBzz"], 0, 0, p["IBxz"])
    IH_B = sm.Matrix([[p["IHxx"], 0, p["IHxz"]],
                      [0, p["IHyy"], 0],
                      [p["IHxz"], 0, p["IHzz"]]])
    C_in_B = sm.Matrix([[sm.cos(lam), 0, -sm.sin(lam)],
                        [0, 1, 0],
                        [sm.sin(lam), 0, sm.cos(lam)]])  # rows: C.x, C.y, C.z
    IH_C = C_in_B * IH_B * C_in_B.T
    I_H = me.inertia(H, IH_C[0, 0], IH_C[1, 1], IH_C[2, 2],
                     IH_C[0, 1], IH_C[1, 2], IH_C[2, 0])
    I_F = me.inertia(H, IFxx, IFyy, IFxx)

    rear_wheel = me.RigidBody("R", Ro, R, mR, (I_R, Ro))
    rear_frame = me.RigidBody("B", Bo, B, mB, (I_B, Bo))
    front_frame = me.RigidBody("H", Ho, H, mH, (I_H, Ho))
    front_wheel = me.RigidBody("F", Fo, F, mF, (I_F, Fo))
    bodies = [rear_wheel, rear_frame, front_frame, front_wheel]

    # --- Loads ----------------------------------------------------------------
    # Gravity along +z (down); the lean torque acts between ground and rear
    # frame about the roll axis; the steer torque between B and H.
    loads = [
        (Ro, mR * g * A.z),
        (Bo, mB * g * A.z),
        (Ho, mH * g * A.z),
        (Fo, mF * g * A.z),
        (B, T4 * A.x - T7 * C.z),
        (H, T7 * C.z),
    ]

    # --- Kinematic differential equations -------------------------------------
    kd = [
        q1.diff(t) - (u1 * sm.cos(q3) - u2 * sm.sin(q3)),
        q2.diff(t) - (u1 * sm.sin(q3) + u2 * sm.cos(q3)),
    ] + [qi.diff(t) - ui for qi, ui in zip(q[2:], u[2:])]

    # --- Constraints ----------------------------------------------------------
    # Holonomic: the front wheel touches the ground; this fixes the pitch q5.
    holonomic = Q.pos_from(P).dot(A.z)
    # Nonholonomic: the wheels' material contact points have zero velocity
    # (no slip). Rear: two components (the vertical one vanishes
    # identically). Front: three, the vertical one being the time derivative
    # of the holonomic constraint.
    v_rear = R_contact.vel(N)
    v_front = Q.vel(N)
    rear_vertical = sm.simplify(v_rear.dot(A.z))
    assert rear_vertical == 0, rear_vertical
    velocity_constraints = sm.Matrix([
        v_rear.dot(A.x), v_rear.dot(A.y),
        v_front.dot(A.x), v_front.dot(A.y), v_front.dot(A.z),
    ])
    phases.done("kinematics")

    # --- Kane's equations (unconstrained) --------------------------------------
    kane = me.KanesMethod(N, q_ind=q, u_ind=u, kd_eqs=kd)
    fr, frstar = kane.kanes_equations(bodies, loads)
    F_all = fr + frstar  # = 0 along any motion, one row per speed
    phases.done("Kane's equations", f"{sm.count_ops(F_all)} operations")

    # --- Linearization about upright straight-ahead motion --------------------
    # Every quantity is perturbed about the operating point:
    #   q4 = eps x4, q7 = eps x7, u_i = u_i0 + eps du_i, u_i' = eps da_i,
    # and the first-order terms in eps are collected. The operating point:
    # rear contact moving forward at v, the rear wheel rolling (u6 = -v/rR),
    # the front wheel rolling (u8 = -v/rF), all else at rest. q5 stays at its nominal 0 to first order (checked).
    eps = sm.Symbol("eps")
    x4, x7 = sm.symbols("x4 x7")  # lean and steer perturbations
    du = sm.symbols("du1:9")
    da = sm.symbols("da1:9")
    T = sm.symbols("T4 T7")
    u0 = {u1: v, u2: 0, u3: 0, u4: 0, u5: 0, u6: -v / rR, u7: 0, u8: -v / rF}

    ud = [ui.diff(t) for ui in u]
    point = {}
    point.update({ai: eps * dai for ai, dai in zip(ud, da)})
    point.update({ui: u0[ui] + eps * dui for ui, dui in zip(u, du)})
    point.update({q4: eps * x4, q7: eps * x7, q5: 0, T4: eps * T[0],
                  T7: eps * T[1]})
    # Coordinates that must not appear: position and heading on the ground
    # and the wheel angles (the wheels are axisymmetric).
    ignorable = {q1, q2, q3, q6, q8}

    def at_point(expr: sm.Expr) -> sm.Expr:
        found = me.find_dynamicsymbols(expr) & ignorable
        assert not found, f"ignorable coordinates remain: {found}"
        return expr.xreplace(point)

    # The operating point satisfies the constraints: the front wheel touches
    # the ground at zero pitch for any parameters, and the nominal speeds
    # satisfy the velocity constraints.
    h0 = sm.simplify(holonomic.xreplace({q4: 0, q5: 0, q7: 0}))
    assert h0 == 0, h0
    vc = velocity_constraints.applyfunc(at_point)
    vc0 = vc.subs(eps, 0).applyfunc(sm.simplify)
    assert vc0 == sm.zeros(5, 1), vc0
    # The pitch perturbation is second order: the holonomic constraint has
    # no first-order dependence on lean or steer at the operating point.
    hq = [sm.simplify(holonomic.diff(qi).xreplace({q4: 0, q5: 0, q7: 0}))
          for qi in (q4, q5, q7)]
    assert hq[0] == 0 and hq[2] == 0 and hq[1] != 0, hq
    phases.done("operating point checked")

    # Dependent speeds u1, u2, u3, u5, u8 and their rates, to first order,
    # from the velocity constraints and their time derivatives.
    dependent = [0, 1, 2, 4, 7]
    independent = [3, 5, 6]
    vc1 = vc.applyfunc(lambda e: _first_order(e, eps))
    # Time derivative of the constraints A(q) u = 0 along the motion.
    qdot = {qi.diff(t): ui for qi, ui in zip(q[2:], u[2:])}
    vc_dot = velocity_constraints.diff(t).xreplace(qdot)
    acc = vc_dot.applyfunc(at_point)
    acc0 = acc.subs(eps, 0).applyfunc(sm.simplify)
    assert acc0 == sm.zeros(5, 1), acc0  # steady motion stays steady
    acc1 = acc.applyfunc(lambda e: _first_order(e, eps))
    unknowns = [du[i] for i in dependent] + [da[i] for i in dependent]
    sol = sm.solve(list(vc1) + list(acc1), unknowns, dict=True)
    assert len(sol) == 1, sol
    sol = {k: sm.simplify(val) for k, val in sol[0].items()}
    phases.done("dependent speeds eliminated")

    # Nonholonomic partial velocities: u_dep = Ars(q) u_ind, so the
    # constrained generalized forces are F_ind + Ars^T F_dep. Ars is needed
    # to first order: its coordinate dependence multiplies the static
    # generalized forces of the dependent speeds (the pitch torque of
    # gravity among them).
    Amat = velocity_constraints.jacobian(u)
    A_d = Amat[:, dependent]
    A_i = Amat[:, independent]
    A_d_pt = A_d.applyfunc(at_point)
    A_i_pt = A_i.applyfunc(at_point)
    A_d0 = A_d_pt.subs(eps, 0).applyfunc(sm.simplify)
    A_i0 = A_i_pt.subs(eps, 0).applyfunc(sm.simplify)
    A_d1 = A_d_pt.applyfunc(lambda e: _first_order(e, eps))
    A_i1 = A_i_pt.applyfunc(lambda e: _first_order(e, eps))
    A_d0_inv = A_d0.inv()
    Ars0 = (-A_d0_inv * A_i0).applyfunc(sm.simplify)
    Ars1 = (-A_d0_inv * (A_i1 + A_d1 * Ars0)).applyfunc(sm.simplify)

    F_pt = F_all.applyfunc(at_point)
    F0 = F_pt.subs(eps, 0)
    F1 = F_pt.applyfunc(lambda e: _first_order(e, eps))
    F0_i = F0.extract(independent, [0])
    F0_d = F0.extract(dependent, [0])
    F1_i = F1.extract(independent, [0])
    F1_d = F1.extract(dependent, [0])
    # The operating point is an equilibrium.
    eq0 = (F0_i + Ars0.T * F0_d).applyfunc(sm.simplify)
    assert eq0 == sm.zeros(3, 1), eq0
    lin = F1_i + Ars0.T * F1_d + Ars1.T * F0_d
    lin = lin.xreplace(sol).xreplace({du[5]: 0, da[5]: 0})
    lin = lin.applyfunc(sm.expand)
    phases.done("linearized", f"{sm.count_ops(lin)} operations")

    # --- Canonical form --------------------------------------------------------
    # Rows for lean (u4) and steer (u7): -(Fr + Fr*) = M q'' + ... - f.
    rows = -sm.Matrix([lin[0], lin[2]])
    accel = [da[3], da[6]]
    rates = [du[3], du[6]]
    coords = [x4, x7]
    torque = rows.jacobian(T)
    assert torque == -sm.eye(2), torque
    M = rows.jacobian(accel)
    C = rows.jacobian(rates)
    K = rows.jacobian(coords)
    rest = (rows - M * sm.Matrix(accel) - C * sm.Matrix(rates)
            - K * sm.Matrix(coords) - torque * sm.Matrix(T))
    assert rest.applyfunc(sm.expand) == sm.zeros(2, 1), rest
    # Speed and gravity enter exactly as M, v C1, g K0 + v**2 K2.
    C1 = (C / v).applyfunc(sm.expand)
    K0 = K.applyfunc(lambda e: sm.expand(e).coeff(g, 1))
    K2 = K.applyfunc(lambda e: sm.expand(e).coeff(v, 2))
    for name, mat in (("M", M), ("C1", C1), ("K0", K0), ("K2", K2)):
        assert not mat.has(v) and not mat.has(g), name
    assert (K - g * K0 - v**2 * K2).applyfunc(sm.expand) == sm.zeros(2, 2)
    phases.done("canonical form")

    return Derivation(p, v, M, C1, K0, K2, phases.rows)


if __name__ == "__main__":
    d = derive()
    for row in d.report:
        print(f"{row[0]:32s} {row[1]:7.2f} s  {row[2]}")
    print(d.M, d.C1, d.K0, d.K2, sep="\n")
