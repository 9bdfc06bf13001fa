"""Shared fixtures: the published benchmark of Meijaard et al. (2007)."""

from __future__ import annotations

from typing import Any

import pytest

from bikecore.data import load_reference


@pytest.fixture(scope="session")
def reference() -> dict[str, Any]:
    """The benchmark's parameters, matrices, eigenvalues and speeds."""
    return load_reference()


@pytest.fixture(scope="session")
def benchmark(reference: dict[str, Any]) -> dict[str, float]:
    """The benchmark bicycle's parameters (Meijaard et al. 2007, Table 1)."""
    return dict(reference["parameters"])
