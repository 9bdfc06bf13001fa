"""Parameter sets of the benchmark bicycle: checking, reading, writing, naming.

A :class:`ParameterSet` holds the 26 benchmark parameters of Meijaard et al.
(2007), doi:10.1098/rspa.2007.1857 (SI units and radians; x forward, y right,
z down, origin at the rear contact point), their standard deviations where
known, a name and a source. :func:`validate` checks a mapping of parameters
for completeness, type, finiteness and physical sense and names the
offending input in every error. The file readers take bikecore's own TOML
format (:func:`read_toml`) and the two formats of the BicycleParameters
package: its ``<Bike>Benchmark.txt`` text files
(:func:`read_bicycleparameters_txt`) and its YAML parameter sets
(:func:`read_bicycleparameters_yaml`); :func:`read_parameter_file` picks one
by the file's suffix. The writers (:func:`write_toml`,
:func:`write_bicycleparameters_txt`, :func:`write_bicycleparameters_yaml`)
write a set back atomically, and :func:`write_parameter_file` picks one by
the output's suffix.
:func:`load` resolves the name of a shipped bicycle (:data:`SHIPPED`) or a
file path. Every reader uses a safe parser (``tomllib``, a ``yaml.SafeLoader``
subclass) and raises only :class:`~bikecore.errors.BikecoreError` subclasses;
no function changes its inputs. See ``docs/file-formats.md`` for the
formats.

One idea per module:

========================  =====================================================
``facts``                 per-parameter facts: unit, long name, kind, body
``checks``                is it a finite real number; showing values in messages
``rules``                 the physical-sense rules as data; scalar and vectorized
``scale``                 the rule of scale: terms within double precision
``validation``            checking mappings of parameters, uncertainties, extras
``parameter_set``         :class:`ParameterSet`
``source``                reading text, TOML and its errors, file lines
``toml_format``           bikecore's TOML, reading
``toml_writer``           bikecore's TOML, writing
``writer_checks``         what the BicycleParameters writers check first
``txt_writer``            BicycleParameters' ``<Bike>Benchmark.txt``, writing
``yaml_writer``           BicycleParameters' YAML parameter sets, writing
``writers``               choosing a writer by the output's suffix
``bp_entries``            BicycleParameters' entries beyond the 26 parameters
``txt_format``            BicycleParameters' ``<Bike>Benchmark.txt``
``yaml_format``           BicycleParameters' YAML parameter sets
``measured``              measured (paper-style) sets, :class:`MeasuredSet`
``measured_format``       measured sets in TOML
``shipped``               the registry of shipped bicycles
``files``                 choosing a reader; loading by name or path
========================  =====================================================
"""

from __future__ import annotations

from bikecore.parameters.facts import UNITS
from bikecore.parameters.files import load, read_parameter_file
from bikecore.parameters.parameter_set import ParameterSet
from bikecore.parameters.rules import TRIANGLE_RTOL
from bikecore.parameters.shipped import SHIPPED
from bikecore.parameters.toml_format import read_toml
from bikecore.parameters.toml_writer import format_toml, write_toml
from bikecore.parameters.txt_format import read_bicycleparameters_txt
from bikecore.parameters.txt_writer import (
    format_bicycleparameters_txt,
    write_bicycleparameters_txt,
)
from bikecore.parameters.validation import validate
from bikecore.parameters.writers import WRITERS, write_parameter_file, writer_for
from bikecore.parameters.yaml_format import read_bicycleparameters_yaml
from bikecore.parameters.yaml_writer import (
    format_bicycleparameters_yaml,
    write_bicycleparameters_yaml,
)

__all__ = [
    "ParameterSet", "validate", "read_toml", "read_bicycleparameters_txt",
    "read_bicycleparameters_yaml", "read_parameter_file", "write_toml",
    "format_toml", "load", "SHIPPED", "UNITS", "TRIANGLE_RTOL",
    "format_bicycleparameters_txt", "write_bicycleparameters_txt",
    "format_bicycleparameters_yaml", "write_bicycleparameters_yaml",
    "write_parameter_file", "writer_for", "WRITERS",
]
