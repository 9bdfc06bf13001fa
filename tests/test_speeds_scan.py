"""Critical speeds against dense eigenvalue scans of random bicycles.

The number of eigenvalues with a positive real part changes only where an
eigenvalue crosses the imaginary axis: by two at a Hopf crossing, by one
where a real eigenvalue passes through zero. Between every two neighbouring
speeds of a fine grid, the change seen in the eigenvalues must equal the
sum of the crossings reported there, and the bicycle is stable at a grid
speed exactly when that speed lies in a reported stable range.
"""

from __future__ import annotations

import numpy as np
import pytest
from strategies import random_bicycle

import bikecore
from bikecore.speeds import critical_speeds

GRID = np.linspace(0.001, 30.0, 1500)  # v = 0 is degenerate: eigenvalues come in +- pairs


def _check(vec, s=None) -> tuple[int, int]:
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


@pytest.mark.slow
def test_crossings_match_dense_scans_of_random_bicycles():
    rng = np.random.default_rng(2024)
    kinds = {"no weave speed": 0, "two or more crossings": 0, "self-stable": 0}
    vecs = np.array([bikecore.parameter_vector(random_bicycle(rng)) for _ in range(2000)])
    # Half are judged as one bicycle at a time, half as rows of one batch.
    batch = critical_speeds(vecs[1::2])
    for i, vec in enumerate(vecs):
        s = critical_speeds(vec) if i % 2 == 0 else batch[i // 2]
        n_hopf, n_real = _check(vec, s)
        kinds["no weave speed"] += n_hopf == 0
        kinds["two or more crossings"] += n_hopf + n_real >= 2
        kinds["self-stable"] += s.stable_range is not None
    # The sample exercises every kind of answer.
    assert all(n > 0 for n in kinds.values()), kinds


def test_benchmark_scan(benchmark):
    assert _check(bikecore.parameter_vector(benchmark)) == (1, 1)
