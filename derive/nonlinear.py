"""Numerical evaluation of the nonlinear Whipple bicycle's equations of motion.

The model is the one :func:`whipple.build_model` builds and
:func:`whipple.derive` linearizes: benchmark axes (x forward, y right, z
down), Moore's coordinates q1..q8 and speeds u1..u8 (see
``whipple.COORDINATES`` and ``whipple.SPEEDS``), the benchmark parameters of
Meijaard et al. (2007). No linearization here: at any state the constraints
and the equations of motion are solved as they stand.

At a state given by lean q4, steer q7, lean rate u4, rear wheel rate u6 and
steer rate u7 (and the lean and steer torques T4, T7):

1. The holonomic constraint (front contact on the ground) is solved for the
   pitch q5 by Newton's method, starting from the reference configuration's
   pitch 0.
2. The velocity constraints A(q) u = 0, partitioned into dependent speeds
   u_d = (u1, u2, u3, u5, u8) and independent ones u_i = (u4, u6, u7), give
   u_d = Ars u_i with Ars = -A_d^-1 A_i (Kane's nonholonomic partial
   velocities).
3. Their time derivative A u' + A' u = 0 gives the dependent accelerations,
   u_d' = Ars u_i' - A_d^-1 A' u.
4. The unconstrained Kane's equations F(q, u, u') = fr + frstar = 0 (eight
   rows, one per speed) hold only together with the contact forces; the
   combination F_i + Ars^T F_d, in which those do no work, is the three
   dynamic equations of the constrained system. They are linear in u', so
   with step 3 they are a 3x3 linear system for u_i' = (u4', u6', u7').

The symbolic pieces (the holonomic constraint, A, A' u, the coefficients of
u' in F and the rest of F) are compiled once with :func:`sympy.lambdify`
(with common subexpression elimination) into NumPy functions, so that each
state evaluated afterwards costs only NumPy arithmetic.

Usage::

    eom = NonlinearWhipple()
    m = eom.motion(p, lean=0.1, steer=0.05, lean_rate=0.0,
                   rear_wheel_rate=-5.0 / p["rR"], steer_rate=0.0)
    m.udot[[3, 5, 6]]  # lean, rear wheel and steer accelerations
"""

from __future__ import annotations

import sys
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import sympy as sm
import sympy.physics.mechanics as me

sys.path.insert(0, str(Path(__file__).resolve().parent))
import whipple  # noqa: E402

DEPENDENT = list(whipple.DEPENDENT_SPEEDS)
INDEPENDENT = list(whipple.INDEPENDENT_SPEEDS)


@dataclass(frozen=True)
class Motion:
    """A state of the constrained bicycle and its accelerations.

    ``q`` are q1..q8 (only lean q4, pitch q5 and steer q7 enter the
    equations; the others are returned as given, zero by default), ``u``
    the speeds u1..u8 satisfying the velocity constraints, ``udot`` their
    time derivatives. Index i holds q(i+1), u(i+1).
    """

    q: np.ndarray
    u: np.ndarray
    udot: np.ndarray
    #: Residual of the holonomic constraint at ``q`` (m).
    holonomic_residual: float


def parameter_values(p: Mapping[str, float] | Sequence[float]) -> np.ndarray:
    """The benchmark parameters in the order of ``whipple.PARAMETERS``."""
    if isinstance(p, Mapping):
        return np.array([float(p[name]) for name in whipple.PARAMETERS])
    arr = np.asarray(p, dtype=float)
    if arr.shape != (len(whipple.PARAMETERS),):
        raise ValueError(f"expected {len(whipple.PARAMETERS)} parameters, "
                         f"got shape {arr.shape}")
    return arr


class NonlinearWhipple:
    """Compiled nonlinear equations of motion of :func:`whipple.build_model`.

    Parameters
    ----------
    model : whipple.Model, optional
        The symbolic model; built with :func:`whipple.build_model` if not
        given.
    """

    def __init__(self, model: whipple.Model | None = None) -> None:
        t0 = time.perf_counter()
        self.model = model if model is not None else whipple.build_model()
        m = self.model
        t = m.t
        self.build_seconds = time.perf_counter() - t0

        t0 = time.perf_counter()
        # Plain symbols in place of the functions of time.
        qs = sm.symbols("q1:9")
        us = sm.symbols("u1:9")
        uds = sm.symbols("ud1:9")
        Ts = sm.symbols("T4 T7")
        ps = [m.parameters[name] for name in whipple.PARAMETERS]
        q_lean, q_pitch, q_steer = qs[3], qs[4], qs[6]
        udot = [ui.diff(t) for ui in m.u]
        # q1', q2' never occur (position on the ground does not enter); the
        # other coordinates' rates are the speeds u3..u8.
        qdot = {qi.diff(t): ui for qi, ui in zip(m.q[2:], m.u[2:])}
        plain = (dict(zip(udot, uds)) | dict(zip(m.q, qs)) | dict(zip(m.u, us))
                 | dict(zip(m.torques, Ts)))

        def to_plain(expr):
            # Derivatives first: they contain the functions themselves.
            out = expr.xreplace({k: v for k, v in plain.items()
                                 if isinstance(k, sm.Derivative)})
            out = out.xreplace({k: v for k, v in plain.items()
                                if not isinstance(k, sm.Derivative)})
            left = me.find_dynamicsymbols(out)
            assert not left, left
            return out

        self._to_plain = to_plain
        geometry = [q_lean, q_pitch, q_steer]
        self._args = (geometry, us, Ts, ps)

        # 1. Holonomic constraint and its slope in the pitch.
        h = to_plain(m.holonomic)
        self._h = sm.lambdify([geometry, ps], h, "numpy")
        self._dh = sm.lambdify([geometry, ps], h.diff(q_pitch), "numpy")

        # 2., 3. Velocity constraints A(q) u = 0 and their time derivative
        # A u' + A' u = 0; its part free of u' is A' u.
        vc = m.velocity_constraints
        A = to_plain(vc.jacobian(m.u))
        vc_dot = vc.diff(t).xreplace(qdot)
        Adot_u = to_plain(vc_dot.xreplace({x: 0 for x in udot}))
        assert to_plain(vc_dot.jacobian(udot)) == A
        self._A = sm.lambdify([geometry, ps], A, "numpy", cse=True)
        self._Adot_u = sm.lambdify([geometry, us, ps], Adot_u, "numpy",
                                   cse=True)

        # 4. Unconstrained Kane's equations F = fr + frstar, linear in u':
        # F = F_udot u' + F_rest.
        F = m.F_all
        F_udot = to_plain(F.jacobian(udot))
        F_rest = to_plain(F.xreplace({x: 0 for x in udot}))
        self._F_udot = sm.lambdify([geometry, ps], F_udot, "numpy", cse=True)
        self._F_rest = sm.lambdify([geometry, us, Ts, ps], F_rest, "numpy",
                                   cse=True)
        self._point_functions: dict[str, tuple[Any, Any]] = {}
        self.compile_seconds = time.perf_counter() - t0

    # --- Configuration --------------------------------------------------------
    def pitch(self, p, lean: float, steer: float, guess: float = 0.0,
              tol: float = 1e-15, max_iter: int = 50) -> float:
        """Pitch q5 (rad) at which both wheels touch the ground.

        Newton's method on the holonomic constraint, from ``guess`` (the
        reference configuration's pitch, 0, by default). Pitch is the rear
        frame's rotation about the lean frame's y axis, positive nose up,
        zero in the benchmark's reference configuration.
        """
        pv = parameter_values(p)
        q5 = float(guess)
        for _ in range(max_iter):
            g = [lean, q5, steer]
            step = float(self._h(g, pv)) / float(self._dh(g, pv))
            q5 -= step
            if abs(step) <= tol * max(1.0, abs(q5)):
                return q5
        raise RuntimeError(f"pitch did not converge from {guess} for lean "
                           f"{lean}, steer {steer} (last step {step})")

    def holonomic(self, p, lean: float, pitch: float, steer: float) -> float:
        """Residual of the holonomic constraint (m).

        The front contact point's distance below the rear one along the yaw
        frame's z axis (down): zero when both wheels touch the ground.
        """
        return float(self._h([lean, pitch, steer], parameter_values(p)))

    # --- Speeds and accelerations ---------------------------------------------
    def partial_velocities(self, p, lean: float, pitch: float, steer: float
                           ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Velocity constraint matrix and nonholonomic partial velocities.

        Returns (A, A_d, Ars): A(q) of A u = 0 (5x8), its columns of the
        dependent speeds (5x5) and Ars = -A_d^-1 A_i (5x3), u_d = Ars u_i.
        """
        pv = parameter_values(p)
        A = np.asarray(self._A([lean, pitch, steer], pv), dtype=float)
        A_d, A_i = A[:, DEPENDENT], A[:, INDEPENDENT]
        return A, A_d, -np.linalg.solve(A_d, A_i)

    def motion(self, p, lean: float, steer: float, lean_rate: float,
               rear_wheel_rate: float, steer_rate: float,
               torques: tuple[float, float] = (0.0, 0.0),
               pitch: float | None = None,
               q_other: Mapping[int, float] | None = None) -> Motion:
        """Solve the constraints and the equations of motion at a state.

        Parameters
        ----------
        p : mapping or sequence
            Benchmark parameters (names or the order of
            ``whipple.PARAMETERS``).
        lean, steer : float
            q4 and q7 (rad).
        lean_rate, rear_wheel_rate, steer_rate : float
            The independent speeds u4, u6, u7 (rad/s); u6 is relative to the
            rear frame, negative rolling forward.
        torques : (float, float)
            Lean torque T4 and steer torque T7 (N m).
        pitch : float, optional
            q5; solved from the holonomic constraint if not given.
        q_other : mapping, optional
            Values of q1, q2, q3, q6, q8 (by 0-based index) to report in
            ``Motion.q``; they do not enter the equations.

        Returns
        -------
        Motion
            Coordinates, all eight speeds and all eight accelerations.
        """
        pv = parameter_values(p)
        if pitch is None:
            pitch = self.pitch(pv, lean, steer)
        geometry = [lean, pitch, steer]
        q = np.zeros(8)
        for i, value in (q_other or {}).items():
            q[i] = value
        q[3], q[4], q[6] = lean, pitch, steer

        _, A_d, Ars = self.partial_velocities(pv, *geometry)
        u = np.zeros(8)
        u_ind = np.array([lean_rate, rear_wheel_rate, steer_rate], dtype=float)
        u[INDEPENDENT] = u_ind
        u[DEPENDENT] = Ars @ u_ind

        # u' = P u_i' + c: dependent accelerations from the differentiated
        # velocity constraints.
        Adot_u = np.asarray(self._Adot_u(geometry, u, pv), dtype=float).ravel()
        P = np.zeros((8, 3))
        P[INDEPENDENT, :] = np.eye(3)
        P[DEPENDENT, :] = Ars
        c = np.zeros(8)
        c[DEPENDENT] = -np.linalg.solve(A_d, Adot_u)

        # F_i + Ars^T F_d = P^T F = 0 with F = F_udot u' + F_rest.
        F_udot = np.asarray(self._F_udot(geometry, pv), dtype=float)
        F_rest = np.asarray(self._F_rest(geometry, u, list(torques), pv),
                            dtype=float).ravel()
        lhs = P.T @ F_udot @ P
        rhs = -P.T @ (F_udot @ c + F_rest)
        udot = P @ np.linalg.solve(lhs, rhs) + c
        return Motion(q, u, udot, self.holonomic(pv, *geometry))

    def point_kinematics(self, p, motion: Motion, name: str
                         ) -> tuple[np.ndarray, np.ndarray]:
        """Velocity and acceleration in the ground frame of a model point.

        Components along the yaw frame's axes A.x, A.y, A.z (these are the
        ground's axes when the heading q3 is zero). ``name`` is a key of
        ``Model.points``, e.g. ``"Ro"`` for the rear wheel centre.
        """
        if name not in self._point_functions:
            m = self.model
            N, A = m.frames["N"], m.frames["A"]
            point = m.points[name]
            qdot = {qi.diff(m.t): ui for qi, ui in zip(m.q[2:], m.u[2:])}
            vel = point.vel(N).to_matrix(A)
            acc = point.vel(N).dt(N).to_matrix(A).xreplace(qdot)
            geometry, us, _, ps = self._args
            uds = sm.symbols("ud1:9")
            self._point_functions[name] = (
                sm.lambdify([geometry, us, ps], self._to_plain(vel), "numpy",
                            cse=True),
                sm.lambdify([geometry, us, uds, ps], self._to_plain(acc),
                            "numpy", cse=True))
        vel_f, acc_f = self._point_functions[name]
        pv = parameter_values(p)
        geometry = [motion.q[3], motion.q[4], motion.q[6]]
        return (np.asarray(vel_f(geometry, motion.u, pv), dtype=float).ravel(),
                np.asarray(acc_f(geometry, motion.u, motion.udot, pv),
                           dtype=float).ravel())


if __name__ == "__main__":
    eom = NonlinearWhipple()
    print(f"model built in {eom.build_seconds:.2f} s, "
          f"compiled in {eom.compile_seconds:.2f} s")
