"""Writing a parameter set as a BicycleParameters YAML parameter set.

:func:`format_bicycleparameters_yaml` gives the text in the layout of
BicycleParameters' ``parameter_sets/benchmark-<bike>.yml`` files
(``parameterization``, ``parameters``, ``rider``, ``description``,
``values``, and bikecore's ``uncertainties`` where there are any), written
by PyYAML's safe dumper, whose floats read back as the same double;
:func:`write_bicycleparameters_yaml` writes it atomically.
:func:`~bikecore.parameters.read_bicycleparameters_yaml` reads it back, and
so does BicycleParameters' ``Meijaard2007ParameterSet`` when the set has
the forward speed ``v`` among its extras.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from bikecore.output import write_text_atomic
from bikecore.parameters.facts import PARAMETERS
from bikecore.parameters.parameter_set import ParameterSet
from bikecore.parameters.source import PathLike, as_path
from bikecore.parameters.writer_checks import check_set, check_text

_HEADER = ("# BicycleParameters parameter set: benchmark parameters of Meijaard et al.\n"
           "# (2007), doi:10.1098/rspa.2007.1857, SI units and radians.\n")


def _document(pset: ParameterSet) -> dict[str, Any]:
    values = {n: float(pset.values[n]) for n in PARAMETERS}
    values.update({n: float(v) for n, v in pset.extras.items()})
    doc: dict[str, Any] = {
        "parameterization": "Meijaard2007",
        "parameters": check_text(pset.name),
        "rider": None,  # not recorded in a bikecore parameter set
        "description": check_text(pset.source),
        "values": values,
    }
    if pset.uncertainties:
        doc["uncertainties"] = {n: float(v) for n, v in pset.uncertainties.items()}
    return doc


def format_bicycleparameters_yaml(pset: ParameterSet) -> str:
    """Return ``pset`` as a BicycleParameters YAML parameter set.

    ``parameters`` is the set's name, ``description`` its source, ``rider``
    null (a bikecore set does not record it), ``values`` the 26 parameters
    in :data:`bikecore.PARAMETERS` order and then the extras, and
    ``uncertainties`` the standard deviations if there are any.

    Parameters
    ----------
    pset : ParameterSet

    Returns
    -------
    str

    Raises
    ------
    ParameterTypeError
        If ``pset`` is not a ParameterSet.
    ParameterError
        If its name or source holds a lone surrogate (not writable as UTF-8).
    """
    check_set(pset)
    body = yaml.safe_dump(_document(pset), sort_keys=False, allow_unicode=True,
                          default_flow_style=False, width=1 << 16)
    return _HEADER + body


def write_bicycleparameters_yaml(pset: ParameterSet, path: PathLike, force: bool = False
                                 ) -> Path:
    """Write ``pset`` to ``path`` as a BicycleParameters YAML parameter set, atomically.

    Parameters
    ----------
    pset : ParameterSet
    path : str or os.PathLike
        The file to write, ``.yml`` or ``.yaml``.
    force : bool, optional
        Overwrite ``path`` if it exists. Default False.

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    ParameterTypeError, ParameterError
        As :func:`format_bicycleparameters_yaml`.
    OutputExistsError, OutputError
        As :func:`bikecore.output.write_atomic`.
    """
    return write_text_atomic(as_path(path), format_bicycleparameters_yaml(pset), force)


__all__ = ["format_bicycleparameters_yaml", "write_bicycleparameters_yaml"]
