"""Data files shipped with bikecore: parameter sets and published results.

:func:`data_text` reads one file of this folder; which bicycles are shipped,
and in which file, is the registry :mod:`bikecore.parameters.shipped`.
"""

from __future__ import annotations

import functools
import tomllib
from pathlib import Path
from typing import Any

#: This folder (the package is installed as files; read directly, which
#: costs less than ``importlib.resources`` on first use).
FOLDER = Path(__file__).parent

#: The benchmark's file: Table 1 parameters and the published results.
REFERENCE_FILE = "meijaard2007.toml"


def data_text(filename: str) -> str:
    """Return the UTF-8 text of ``filename`` in ``bikecore/data``."""
    return (FOLDER / filename).read_text(encoding="utf-8")


@functools.cache
def _reference_text() -> str:
    return data_text(REFERENCE_FILE)


def load_reference() -> dict[str, Any]:
    """Return the benchmark of Meijaard et al. (2007): parameters and results.

    Keys: ``parameters`` (Table 1), ``matrices`` (M, C1, K0, K2 of Section 3),
    ``speeds`` and ``eigenvalues`` (Table 2). A new dictionary on each call.
    """
    return tomllib.loads(_reference_text())
