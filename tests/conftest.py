"""Shared fixtures: the published benchmark of Meijaard et al. (2007).

The published numbers come from ``tests/data/meijaard2007-published.toml``,
a copy kept apart from the package, so that the verification does not read
them from the package it verifies; ``tests/parameters/test_reference_copy.py`` checks
that the package ships the same numbers.
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

import pytest

PUBLISHED = Path(__file__).parent / "data" / "meijaard2007-published.toml"


def published() -> dict[str, Any]:
    """The benchmark's published parameters, matrices, eigenvalues and speeds."""
    with PUBLISHED.open("rb") as f:
        return tomllib.load(f)


@pytest.fixture(scope="session")
def reference() -> dict[str, Any]:
    """The benchmark's parameters, matrices, eigenvalues and speeds."""
    return published()


@pytest.fixture(scope="session")
def benchmark(reference: dict[str, Any]) -> dict[str, float]:
    """The benchmark bicycle's parameters (Meijaard et al. 2007, Table 1)."""
    return dict(reference["parameters"])


@pytest.fixture(scope="module")
def clean(tmp_path_factory) -> str:
    """The benchmark as ``bikecore convert`` writes it: the text bad-input cases change."""
    from bikecore.cli import main

    path = tmp_path_factory.mktemp("bikes") / "bench.toml"
    assert main(["convert", "benchmark", "--out", str(path)]) == 0
    return path.read_text()


@pytest.fixture(scope="module")
def interrupted_parts(tmp_path_factory) -> Path:
    """The parts folder of a 9-point sweep of ``lam`` stopped after chunks 0 and 1 of 3."""
    from bikecore.sweep import sweep

    class Stop(Exception):
        pass

    def stop(k: int) -> None:
        if k == 1:
            raise Stop

    out = tmp_path_factory.mktemp("interrupted") / "s.nc"
    with pytest.raises(Stop):
        sweep("benchmark", {"lam": (0.1, 0.6, 9)}, out=out, chunk_size=3, workers=1,
              progress=False, on_chunk=stop)
    return out.with_name("s.nc.parts")
