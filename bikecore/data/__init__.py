"""Data files shipped with bikecore: parameter sets and published results."""

from __future__ import annotations

import functools
import tomllib
from importlib import resources
from typing import Any


@functools.cache
def _reference_text() -> str:
    return resources.files(__name__).joinpath("meijaard2007.toml").read_text(
        encoding="utf-8")


def load_reference() -> dict[str, Any]:
    """Return the benchmark of Meijaard et al. (2007): parameters and results.

    Keys: ``parameters`` (Table 1), ``matrices`` (M, C1, K0, K2 of Section 3),
    ``speeds`` and ``eigenvalues`` (Table 2). A new dictionary on each call.
    """
    return tomllib.loads(_reference_text())
