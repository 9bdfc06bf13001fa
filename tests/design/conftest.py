"""The design tests' shared study: the shipped Midracer study as its TOML data."""

from __future__ import annotations

import tomllib
from importlib import resources

import pytest


@pytest.fixture(scope="module")
def midracer_data() -> dict:
    """The shipped ``midracer`` study, read as a dict (a test changes a copy of it)."""
    path = resources.files("bikecore.data.studies").joinpath("midracer.toml")
    return tomllib.loads(path.read_text(encoding="utf-8"))
