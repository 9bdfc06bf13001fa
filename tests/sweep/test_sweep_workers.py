"""How many local processes a sweep uses: by work size by default, as given otherwise."""

from __future__ import annotations

import pytest

from bikecore import sweep as S
from bikecore.sweep import local as sweep_local
from bikecore.sweep.local import POOL_THRESHOLD, local_workers

GRID = {"lam": (0.1, 0.6, 13), "c": (0.0, 0.2, 11)}  # 143 points


@pytest.fixture
def cores(monkeypatch):
    monkeypatch.setattr(sweep_local.os, "sched_getaffinity", lambda pid: {0, 1, 2, 3},
                        raising=False)
    return 4


def test_small_sweeps_default_to_one_process(cores):
    assert local_workers(None, 40, POOL_THRESHOLD - 1) == 1
    assert local_workers(None, 40, 1000) == 1


def test_large_sweeps_default_to_one_process_per_core(cores):
    assert local_workers(None, 40, POOL_THRESHOLD) == cores
    assert local_workers(None, 3, 10 * POOL_THRESHOLD) == 3  # at most one per chunk
    assert local_workers(None, 40) == cores  # size unknown: as before


@pytest.mark.parametrize("workers", [1, 2, 3])
def test_workers_given_are_used_as_given(cores, workers):
    assert local_workers(workers, 40, 10) == workers
    assert local_workers(workers, 40, 10 * POOL_THRESHOLD) == workers


@pytest.fixture
def pools(monkeypatch):
    """Record the pools a sweep starts, computing their chunks in this process."""
    started = []

    def fake_pool(plan, pending, workers, store, hook):
        started.append(workers)
        sweep_local.run_local(plan, pending, 1, store, hook)

    monkeypatch.setattr(sweep_local, "_run_pool", fake_pool)
    return started


def test_a_small_sweep_starts_no_pool(tmp_path, cores, pools):
    result = S.sweep("benchmark", GRID, out=tmp_path / "s.nc", chunk_size=20,
                     progress=False)
    assert result.chunks == 8 and pools == []


def test_a_small_sweep_with_workers_given_starts_them(tmp_path, cores, pools):
    S.sweep("benchmark", GRID, out=tmp_path / "s.nc", chunk_size=20, progress=False,
            workers=2)
    assert pools == [2]


def test_the_threshold_counts_pending_points(tmp_path, cores, pools, monkeypatch):
    monkeypatch.setattr(sweep_local, "POOL_THRESHOLD", 100)
    S.sweep("benchmark", GRID, out=tmp_path / "s.nc", chunk_size=20, progress=False)
    assert pools == [cores]
