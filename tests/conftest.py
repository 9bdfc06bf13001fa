"""Shared fixtures: the published benchmark of Meijaard et al. (2007).

The published numbers come from ``tests/data/meijaard2007-published.toml``,
a copy kept apart from the package, so that the verification does not read
them from the package it verifies; ``tests/test_reference_copy.py`` checks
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
