"""bikecore: the linearized Whipple bicycle, for designing for handling.

The model is that of Meijaard, Papadopoulos, Ruina and Schwab (2007),
doi:10.1098/rspa.2007.1857, derived with SymPy's Kane's method in
``derive/`` and evaluated through generated CasADi functions:

    M q'' + v C1 q' + (g K0 + v**2 K2) q = f,  q = [lean, steer].
"""

from bikecore.errors import (
    BikecoreError,
    FileFormatError,
    ParameterError,
    ParameterTypeError,
    PhysicalSenseWarning,
    SpeedError,
)
from bikecore.model import (
    Canonical,
    Linearized,
    benchmark_parameters,
    canonical_matrices,
    eigenvalues,
    linearize,
    parameter_vector,
    state_matrices,
    state_space,
)
from bikecore.parameters.facts import PARAMETERS

__version__ = "0.1.0"

__all__ = [
    "PARAMETERS", "Canonical", "Linearized", "benchmark_parameters", "canonical_matrices",
    "eigenvalues", "linearize", "parameter_vector", "state_matrices", "state_space",
    "BikecoreError", "FileFormatError", "ParameterError", "ParameterTypeError",
    "SpeedError", "PhysicalSenseWarning",
]
