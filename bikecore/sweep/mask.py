"""Which parameter vectors are physical: the rules of ``validate``, vectorized.

:func:`physical_mask` applies the rules of
:func:`bikecore.parameters.validate` (positive masses, radii and moments,
``-pi/2 < lam < pi/2``, mass centres above the ground, the triangle
inequality of the principal moments, positive definite frame tensors) to
every row of an (n, 26) array of benchmark parameters (Meijaard et al.
2007, doi:10.1098/rspa.2007.1857) at once; a sweep marks the points that
fail as not physical (``valid = 0``) instead of refusing them.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bikecore.errors import ParameterTypeError
from bikecore.model import PARAMETERS


def physical_mask(p: Any) -> NDArray[np.bool_]:
    """For each row of an (n, 26) array, whether it passes the rules of ``validate``.

    The same rules as ``validate`` (finite values, positive masses, radii,
    wheelbase, gravity and moments, ``-pi/2 < lam < pi/2``, ``zB, zH < 0``,
    the triangle inequality of the principal moments, positive definite
    frame tensors), vectorized.

    Examples
    --------
    >>> import bikecore
    >>> v = bikecore.parameter_vector(bikecore.benchmark_parameters())
    >>> bad = v.copy(); bad[PARAMETERS.index("mB")] = -1.0
    >>> physical_mask([v, bad]).tolist()
    [True, False]
    """
    from bikecore.parameters import _MASSES, _MOMENTS, _RADII, TRIANGLE_RTOL

    P = np.asarray(p, dtype=np.float64)
    if P.ndim != 2 or P.shape[1] != len(PARAMETERS):
        raise ParameterTypeError(f"parameters have shape {P.shape}: give (n, 26)")
    col = {n: P[:, i] for i, n in enumerate(PARAMETERS)}

    def triangle(a: NDArray, b: NDArray, c: NDArray) -> NDArray[np.bool_]:
        return a - (b + c) <= TRIANGLE_RTOL * (a + b + c)

    with np.errstate(all="ignore"):
        ok = np.isfinite(P).all(axis=1)
        for n in (*_MASSES, *_RADII, "w", "g", *_MOMENTS):
            ok &= col[n] > 0
        ok &= (col["lam"] > -math.pi / 2) & (col["lam"] < math.pi / 2)
        ok &= (col["zB"] < 0) & (col["zH"] < 0)
        for b in ("R", "F"):
            ixx, iyy = col[f"I{b}xx"], col[f"I{b}yy"]
            ok &= triangle(iyy, ixx, ixx)
        for b in ("B", "H"):
            ixx, iyy, izz, ixz = (col[f"I{b}{s}"] for s in ("xx", "yy", "zz", "xz"))
            det = ixx * izz - ixz * ixz
            ok &= det > 0
            big = 0.5 * (ixx + izz) + np.hypot(0.5 * (ixx - izz), ixz)
            m = np.sort(np.stack([big, iyy, det / big]), axis=0)
            ok &= triangle(m[2], m[1], m[0])
    return ok


__all__ = ["physical_mask"]
