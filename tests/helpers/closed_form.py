"""Closed-form coefficient matrices of the linearized Whipple bicycle.

An independent, test-only implementation of the explicit expressions in
the appendix of

    J. P. Meijaard, J. M. Papadopoulos, A. Ruina and A. L. Schwab (2007),
    "Linearized dynamics equations for the balance and steer of a bicycle:
    a benchmark and review", Proc. R. Soc. A 463:1955-1982,
    doi:10.1098/rspa.2007.1857, Appendix A (the auxiliary quantities
    mT, xT, zT, IT.., mA, xA, zA, IA.., uA, IAll, IAlx, IAlz, mu, SR, SF, ST,
    SA, and then the entries of M, C1, K0 and K2).

The equations of motion are

    M q'' + v C1 q' + (g K0 + v**2 K2) q = f,    q = [phi, delta],

with phi the rear-frame lean and delta the steer angle.  The parameter names
are those of the paper's Table 1 (axes x forward, y right, z down, origin at
the rear contact point, so zB and zH are negative).  As in the paper the
wheels are axisymmetric: IRzz = IRxx and IFzz = IFxx.

Everything here is elementwise numpy arithmetic, so parameter values may be
floats or equally shaped (or broadcastable) arrays; the matrices then carry
the broadcast shape in front of the trailing (2, 2).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

__all__ = ["canonical"]


def _matrix(a, b, c, d) -> np.ndarray:
    """Stack four broadcastable entries into an array of shape (..., 2, 2)."""
    a, b, c, d = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (a, b, c, d)))
    return np.stack([a, b, c, d], axis=-1).reshape(a.shape + (2, 2))


def canonical(
    p: Mapping[str, float],
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Benchmark matrices from the closed-form expressions of Appendix A.

    Parameters
    ----------
    p : Mapping[str, float]
        Benchmark parameters keyed by the names of Meijaard et al. (2007),
        Table 1: ``w c lam g rR mR IRxx IRyy xB zB mB IBxx IByy IBzz IBxz
        xH zH mH IHxx IHyy IHzz IHxz rF mF IFxx IFyy``.  Values may be floats
        or numpy arrays of a common (broadcastable) shape, e.g. ``(n,)``.
        ``g`` is not needed (it multiplies K0 outside) and ``IByy``/``IHyy``
        do not enter the linearized equations.

    Returns
    -------
    M, C1, K0, K2 : numpy.ndarray
        Mass, velocity-damping, gravity-stiffness and velocity-squared
        stiffness matrices, each of shape ``(2, 2)`` for scalar inputs or
        ``shape + (2, 2)`` for array inputs of shape ``shape``.
    """
    f = {k: np.asarray(v, dtype=float) for k, v in p.items()}
    w, c, lam = f["w"], f["c"], f["lam"]
    rR, mR, IRxx, IRyy = f["rR"], f["mR"], f["IRxx"], f["IRyy"]
    xB, zB, mB = f["xB"], f["zB"], f["mB"]
    IBxx, IBzz, IBxz = f["IBxx"], f["IBzz"], f["IBxz"]
    xH, zH, mH = f["xH"], f["zH"], f["mH"]
    IHxx, IHzz, IHxz = f["IHxx"], f["IHzz"], f["IHxz"]
    rF, mF, IFxx, IFyy = f["rF"], f["mF"], f["IFxx"], f["IFyy"]
    IRzz = IRxx  # axisymmetric wheels
    IFzz = IFxx
    sl, cl = np.sin(lam), np.cos(lam)

    # Whole bicycle: mass, mass centre and inertia about the rear contact.
    mT = mR + mB + mH + mF
    xT = (xB * mB + xH * mH + w * mF) / mT
    zT = (-rR * mR + zB * mB + zH * mH - rF * mF) / mT
    ITxx = IRxx + IBxx + IHxx + IFxx + mR * rR**2 + mB * zB**2 + mH * zH**2 + mF * rF**2
    ITxz = IBxz + IHxz - mB * xB * zB - mH * xH * zH + mF * w * rF
    ITzz = IRzz + IBzz + IHzz + IFzz + mB * xB**2 + mH * xH**2 + mF * w**2

    # Front assembly A = H + F: mass, mass centre, inertia about its centre.
    mA = mH + mF
    xA = (xH * mH + w * mF) / mA
    zA = (zH * mH - rF * mF) / mA
    IAxx = IHxx + IFxx + mH * (zH - zA) ** 2 + mF * (rF + zA) ** 2
    IAxz = IHxz - mH * (xH - xA) * (zH - zA) + mF * (w - xA) * (rF + zA)
    IAzz = IHzz + IFzz + mH * (xH - xA) ** 2 + mF * (w - xA) ** 2

    # Perpendicular distance of the front mass centre ahead of the steer axis,
    # and front-assembly inertias about / coupled to the steer axis.
    uA = (xA - w - c) * cl - zA * sl
    IAll = mA * uA**2 + IAxx * sl**2 + 2.0 * IAxz * sl * cl + IAzz * cl**2
    IAlx = -mA * uA * zA + IAxx * sl + IAxz * cl
    IAlz = mA * uA * xA + IAxz * sl + IAzz * cl

    # Trail ratio, gyrostatic coefficients and static moment.
    mu = c * cl / w
    SR = IRyy / rR
    SF = IFyy / rF
    ST = SR + SF
    SA = mA * uA + mu * mT * xT

    zero = np.zeros_like(mT)

    M = _matrix(ITxx, IAlx + mu * ITxz, IAlx + mu * ITxz, IAll + 2.0 * mu * IAlz + mu**2 * ITzz)
    K0 = _matrix(mT * zT, -SA, -SA, -SA * sl)
    K2 = _matrix(zero, (ST - mT * zT) * cl / w, zero, (SA + SF * sl) * cl / w)
    C1 = _matrix(
        zero,
        mu * ST + SF * cl + ITxz * cl / w - mu * mT * zT,
        -(mu * ST + SF * cl),
        IAlz * cl / w + mu * (SA + ITzz * cl / w),
    )
    return M, C1, K0, K2
