"""The parameter file formats, one module each, each with ``read`` and ``write``.

========================  =====================================================
``toml``                  bikecore's own TOML (``.toml``)
``txt``                   BicycleParameters' ``<Bike>Benchmark.txt`` (``.txt``)
``yaml``                  BicycleParameters' YAML parameter sets (``.yml``, ``.yaml``)
``bicycleparameters``     what BicycleParameters' two formats share
``measured``              measured, paper-style sets in TOML
========================  =====================================================

Each of ``toml``, ``txt`` and ``yaml`` has ``read(path, strict=False)``,
``text(pset)`` and ``write(pset, path, force=False)``, and ``measured`` the
same for a :class:`~bikecore.parameters.MeasuredSet`; which suffix is which
format is the one table :data:`bikecore.parameters.files.FORMATS`, through
which :func:`~bikecore.parameters.read_parameter_file`,
:func:`~bikecore.parameters.write_parameter_file` and
:func:`~bikecore.parameters.load` choose.
Every writer checks what it is given with :func:`check_set` and
:func:`check_text`.
"""

from __future__ import annotations

from typing import Any

from bikecore.errors import ParameterError, ParameterTypeError
from bikecore.parameters.checks import show
from bikecore.parameters.parameter_set import ParameterSet


def check_set(pset: Any) -> ParameterSet:
    """Return ``pset``; ParameterTypeError if it is not a ParameterSet."""
    if not isinstance(pset, ParameterSet):
        raise ParameterTypeError(
            f"parameter set {show(pset)} is a {type(pset).__name__}: give a "
            f"bikecore.parameters.ParameterSet")
    return pset


def check_text(text: str) -> str:
    """Return ``text``; ParameterError if it holds a lone surrogate (not UTF-8)."""
    for ch in text:
        if 0xD800 <= ord(ch) <= 0xDFFF:
            raise ParameterError(
                f"text {show(text)} has a lone surrogate U+{ord(ch):04X}: it "
                f"cannot be written as UTF-8")
    return text
