"""Hypothesis strategies and a numpy sampler for benchmark-parameter bicycles.

Bicycles are dicts keyed by the parameter names of Meijaard et al. (2007),
Table 1 (x forward, y right, z down, origin at the rear contact point; see
``tests/helpers/closed_form.py`` for the full citation).

Both ``bicycles()`` and ``random_bicycle()`` work the same way: a fixed set of
independent "raw" numbers, each drawn from its own closed interval, is mapped
by one shared function to the physical parameters.  The mapping guarantees:

* wheelbase 0.5-2 m, trail -0.2..0.3 m, steer axis tilt strictly inside
  (-0.4 pi, 0.4 pi), gravity 1-20 m/s**2;
* wheel radii 0.1-0.6 m with rR + rF <= w (the wheels do not overlap);
* rear-frame mass 2-150 kg, every other body 0.5 kg to min(20 kg, mB);
* both mass centres above the ground (zB, zH < 0), xB within -0.1..0.9 w,
  xH within 0.4..1.2 w;
* wheels: IRyy = k m r**2 with k in 0.3..1 and IRxx = IRzz in
  [IRyy/2, 0.75 IRyy], i.e. the triangle inequality Iyy <= 2 Ixx holds;
* frame and front assembly: the tensor [[Ixx, 0, Ixz], [0, Iyy, 0],
  [Ixz, 0, Izz]] is built from positive second moments of mass s1, s2, s3
  (radii of gyration at least 1-2 cm) along principal axes rotated by an
  angle about y, so its principal moments m(s2+s3), m(s1+s3), m(s1+s2) are
  positive and satisfy the triangle inequality strictly.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import strategies as st

__all__ = ["bicycles", "random_bicycle", "LAM_MAX"]

#: Bound on the steer axis tilt magnitude (exclusive).
LAM_MAX = 0.4 * math.pi

# Raw inputs: name -> (low, high).  Parameters that depend on others are
# expressed through fractions in [0, 1] so that every raw draw is independent.
_RAW: dict[str, tuple[float, float]] = {
    "w": (0.5, 2.0),
    "c": (-0.2, 0.3),
    "lam": (-LAM_MAX, LAM_MAX),  # open interval; see _lam_ok
    "g": (1.0, 20.0),
    # wheel radii, as fractions of their admissible ranges
    "rR_f": (0.0, 1.0),
    "rF_f": (0.0, 1.0),
    # masses
    "mB": (2.0, 150.0),
    "mR_f": (0.0, 1.0),
    "mH_f": (0.0, 1.0),
    "mF_f": (0.0, 1.0),
    # wheel inertia: Iyy = k m r^2, Ixx = q Iyy
    "kR": (0.3, 1.0),
    "kF": (0.3, 1.0),
    "qR": (0.5, 0.75),
    "qF": (0.5, 0.75),
    # mass centres: x as a fraction of w, height above ground
    "xB_f": (-0.1, 0.9),
    "hB": (0.15, 2.0),
    "xH_f": (0.4, 1.2),
    "hH": (0.1, 1.5),
    # radii of gyration along principal axes (1: in xz plane, 2: y, 3: in xz plane)
    "aB1": (0.02, 0.6),
    "aB2": (0.02, 0.6),
    "aB3": (0.02, 0.6),
    "aH1": (0.01, 0.4),
    "aH2": (0.01, 0.4),
    "aH3": (0.01, 0.4),
    # principal-axis rotation about y
    "thB": (-0.5 * math.pi, 0.5 * math.pi),
    "thH": (-0.5 * math.pi, 0.5 * math.pi),
}

_R_MIN, _R_MAX = 0.1, 0.6
_M_MIN, _M_MAX = 0.5, 20.0


def _planar_tensor(m: float, a1: float, a2: float, a3: float, th: float):
    """Return (Ixx, Iyy, Izz, Ixz) of a body symmetric about the xz plane.

    Parameters
    ----------
    m : float
        Mass.
    a1, a2, a3 : float
        Radii of gyration (square roots of the second moments of mass) along
        the principal axes e1 (in the xz plane), y, and e3 (in the xz plane).
    th : float
        Angle of e1 from the x axis, positive rotating x towards z.

    Returns
    -------
    tuple of float
        Tensor components; Ixz is the tensor entry (not a product of inertia
        with flipped sign), as in the benchmark's Table 1.
    """
    s1, s2, s3 = a1 * a1, a2 * a2, a3 * a3
    i1 = m * (s2 + s3)  # about e1
    iy = m * (s1 + s3)  # about y
    i3 = m * (s1 + s2)  # about e3
    ct, st_ = math.cos(th), math.sin(th)
    ixx = i1 * ct * ct + i3 * st_ * st_
    izz = i1 * st_ * st_ + i3 * ct * ct
    ixz = (i1 - i3) * ct * st_
    return ixx, iy, izz, ixz


def _assemble(r: dict[str, float]) -> dict[str, float]:
    """Map raw draws (keys of ``_RAW``) to benchmark parameters.

    Parameters
    ----------
    r : dict[str, float]
        One value per key of ``_RAW``, each within its interval.

    Returns
    -------
    dict[str, float]
        Benchmark parameters (names of Meijaard et al. 2007, Table 1).
    """
    w = r["w"]
    # Radii: rR in [0.1, min(0.6, w - 0.2)], rF in [0.1, min(0.6, w - rR)],
    # so rR + rF <= w and both stay >= 0.1 (w >= 0.5).
    rR = _R_MIN + r["rR_f"] * (min(_R_MAX, w - 0.2) - _R_MIN)
    rF = _R_MIN + r["rF_f"] * (min(_R_MAX, w - rR) - _R_MIN)

    mB = r["mB"]
    m_hi = min(_M_MAX, mB)
    mR = _M_MIN + r["mR_f"] * (m_hi - _M_MIN)
    mH = _M_MIN + r["mH_f"] * (m_hi - _M_MIN)
    mF = _M_MIN + r["mF_f"] * (m_hi - _M_MIN)

    IRyy = r["kR"] * mR * rR * rR
    IFyy = r["kF"] * mF * rF * rF
    IRxx = r["qR"] * IRyy
    IFxx = r["qF"] * IFyy

    IBxx, IByy, IBzz, IBxz = _planar_tensor(mB, r["aB1"], r["aB2"], r["aB3"], r["thB"])
    IHxx, IHyy, IHzz, IHxz = _planar_tensor(mH, r["aH1"], r["aH2"], r["aH3"], r["thH"])

    return {
        "w": w, "c": r["c"], "lam": r["lam"], "g": r["g"],
        "rR": rR, "mR": mR, "IRxx": IRxx, "IRyy": IRyy,
        "xB": r["xB_f"] * w, "zB": -r["hB"], "mB": mB,
        "IBxx": IBxx, "IByy": IByy, "IBzz": IBzz, "IBxz": IBxz,
        "xH": r["xH_f"] * w, "zH": -r["hH"], "mH": mH,
        "IHxx": IHxx, "IHyy": IHyy, "IHzz": IHzz, "IHxz": IHxz,
        "rF": rF, "mF": mF, "IFxx": IFxx, "IFyy": IFyy,
    }


def bicycles() -> st.SearchStrategy[dict[str, float]]:
    """Strategy for physically valid, plausible Whipple bicycles.

    Returns
    -------
    hypothesis.strategies.SearchStrategy[dict[str, float]]
        Dicts mapping the benchmark parameter names (``w c lam g rR mR IRxx
        IRyy xB zB mB IBxx IByy IBzz IBxz xH zH mH IHxx IHyy IHzz IHxz rF mF
        IFxx IFyy``) to floats, spanning a wide range around the benchmark
        bicycle; see the module docstring for the ranges and constraints.

    Examples
    --------
    >>> from hypothesis import given
    >>> @given(bicycles())
    ... def test_something(p): ...
    """
    raw = {}
    for name, (lo, hi) in _RAW.items():
        open_ = name == "lam"
        raw[name] = st.floats(
            lo, hi, allow_nan=False, allow_infinity=False,
            exclude_min=open_, exclude_max=open_,
        )
    return st.fixed_dictionaries(raw).map(_assemble)


def random_bicycle(rng: np.random.Generator) -> dict[str, float]:
    """Draw one bicycle from the distribution behind :func:`bicycles`.

    Each raw input is uniform on its interval (hypothesis, by contrast, also
    favours interval ends and shrinks), so this is the sampler to use for
    scans over thousands of bicycles outside hypothesis.

    Parameters
    ----------
    rng : numpy.random.Generator
        Source of randomness, e.g. ``np.random.default_rng(seed)``.

    Returns
    -------
    dict[str, float]
        Benchmark parameters as plain Python floats.
    """
    raw = {}
    for name, (lo, hi) in _RAW.items():
        x = float(rng.uniform(lo, hi))
        if name == "lam":
            while x <= lo:  # keep the open interval (probability ~0 anyway)
                x = float(rng.uniform(lo, hi))
        raw[name] = x
    return _assemble(raw)
