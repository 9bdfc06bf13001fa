"""Measured, paper-style parameter sets: the public names, kept where they were.

The code is :mod:`bikecore.parameters.measured` (the format and
:class:`~bikecore.parameters.measured.MeasuredSet`, which converts itself to
and from benchmark parameters), :mod:`bikecore.parameters.measured_format`
(reading TOML) and :mod:`bikecore.parameters.shipped` (the shipped sets).
"""

from __future__ import annotations

from bikecore.parameters.measured import (
    DEFAULT_GRAVITY,
    SCHEMA,
    TRIANGLE_SLACK,
    Field,
    Measured,
    MeasuredSet,
    benchmark_to_measured,
    measured_to_benchmark,
    validate_measured,
)
from bikecore.parameters.measured_format import load_measured, read_measured
from bikecore.parameters.shipped import SHIPPED_MEASURED as SHIPPED
from bikecore.parameters.shipped import shipped_measured

__all__ = [
    "SCHEMA", "SHIPPED", "DEFAULT_GRAVITY", "Field", "validate_measured",
    "measured_to_benchmark", "benchmark_to_measured", "load_measured",
    "shipped_measured", "MeasuredSet", "read_measured", "Measured", "TRIANGLE_SLACK",
]
