"""Critical speeds against a dense eigenvalue scan of one bicycle.

The number of eigenvalues with a positive real part changes only where an
eigenvalue crosses the imaginary axis: by two at a Hopf crossing, by one
where a real eigenvalue passes through zero. Between every two neighbouring
speeds of a fine grid, the change seen in the eigenvalues (NumPy's, of the
state matrix) must equal the sum of the crossings reported there, and the
bicycle is stable at a grid speed exactly when that speed lies in a
reported stable range.
"""

from __future__ import annotations

import numpy as np

import bikecore
from bikecore.speeds import critical_speeds

GRID = np.linspace(0.001, 30.0, 1500)  # v = 0 is degenerate: eigenvalues come in +- pairs


def check_against_scan(vec, s=None) -> tuple[int, int]:
    """Check ``s`` (or the critical speeds of ``vec``) on :data:`GRID`; (Hopf, real) counts."""
    s = critical_speeds(vec) if s is None else s
    vals = bikecore.eigenvalues(vec, GRID)
    scale = np.maximum(1.0, np.abs(vals).max(axis=1))
    unstable = (vals.real > 0).sum(axis=1)
    # Grid speeds with a real part too close to zero to tell its sign.
    unclear = (np.abs(vals.real) < 1e-9 * scale[:, None]).any(axis=1)
    events = [(c.speed, -2 if c.stabilizing else 2) for c in s.hopf]
    events += [(c.speed, -1 if c.stabilizing else 1) for c in s.real]
    speeds = np.array([e[0] for e in events]) if events else np.zeros(0)
    # Skip grid intervals with a crossing too close to a grid speed to judge.
    near = unclear.copy()
    for v in speeds:
        near |= np.abs(GRID - v) < 1e-6
    for k in range(GRID.size - 1):
        if near[k] or near[k + 1]:
            continue
        lo, hi = GRID[k], GRID[k + 1]
        reported = sum(d for v, d in events if lo < v < hi)
        assert unstable[k + 1] - unstable[k] == reported, (lo, hi, events)
    inside = np.zeros(GRID.size, dtype=bool)
    for lo, hi in s.stable_ranges:
        inside |= (GRID > lo) & (GRID < hi)
    judged = ~near
    np.testing.assert_array_equal(inside[judged], (unstable == 0)[judged])
    return len(s.hopf), len(s.real)
