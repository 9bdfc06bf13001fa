"""The look of every bikecore figure: one table of colours, line styles and sizes.

Every figure reads its colours, line styles and default sizes from here, as
python-control's figures read theirs from one table of defaults: the
eigenvalue plots (real parts black, imaginary parts gray, bicycles told
apart by line style, as in Meijaard et al. 2007, doi:10.1098/rspa.2007.1857,
and the recumbent design study), the self-stable fill shared by the
eigenvalue and sweep figures, and the weave and capsize speed lines.
"""

from __future__ import annotations

import types
from collections.abc import Mapping
from typing import Any

#: Colour of the real parts of the eigenvalues.
REAL_COLOR = "black"
#: Colour of the imaginary parts of the eigenvalues.
IMAG_COLOR = "0.55"
#: Line styles of the first, second, third, ... bicycle.
LINE_STYLES: tuple[Any, ...] = ("solid", "dashed", "dotted", "dashdot",
                                (0, (5, 2, 1, 2, 1, 2)), (0, (1, 4)))

#: Fill of a self-stable speed range: every eigenvalue has a negative real part.
STABLE_COLOR = "#d9ecd9"
#: Its edges, the weave and capsize speeds, in the eigenvalue figure.
STABLE_EDGE_COLOR = "#4f8f4f"
#: Colour map of the width of the self-stable range in a two-parameter sweep.
STABLE_WIDTH_CMAP = "YlGn"
#: Where the self-stable range has no upper end: stable at every higher speed.
UNBOUNDED_COLOR = "#00441b"
#: Hatching and its edge where there are no self-stable speeds.
NO_STABLE_HATCH = "////"
NO_STABLE_EDGE = "0.5"
#: Points whose parameters are not physical.
NOT_PHYSICAL_COLOR = "0.55"

#: Lines of the weave and capsize speeds against a swept parameter.
SPEED_COLORS: Mapping[str, str] = types.MappingProxyType(
    {"weave": "black", "capsize": "#7f2704"})
SPEED_STYLES: Mapping[str, str] = types.MappingProxyType(
    {"weave": "solid", "capsize": "dashed"})
#: Histograms of the weave and capsize speeds of random draws.
HISTOGRAM_COLORS: Mapping[str, str] = types.MappingProxyType(
    {"weave": "#1f77b4", "capsize": "#d62728"})

#: The bicycle's own values in a sweep: a star, and a dotted line with its name.
NOMINAL_COLOR = "#d62728"
NOMINAL_LINE_COLOR = "0.3"
#: Thin construction lines (radii of gyration) and notes in a side view.
GYRATION_COLOR = "0.45"
NOTE_COLOR = "0.35"

#: Curves of designs meeting each configuration's weave target on a design map.
DESIGN_CURVE_COLORS: tuple[str, ...] = ("tab:red", "tab:orange", "white", "tab:pink",
                                        "tab:cyan")
#: Where a design map's objective is undefined (no weave speed).
UNDEFINED_COLOR = "0.8"

#: Default size of each figure, inches.
FIGSIZES: Mapping[str, tuple[float, float]] = types.MappingProxyType({
    "eigenvalues": (6.4, 5.4),
    "design_map": (6.4, 4.8),
    "side_view": (6.4, 4.4),
    "sweep_1d": (7.0, 4.4),
    "sweep_2d": (7.6, 5.6),
    "sweep_samples": (7.0, 4.4),
})

__all__ = [
    "REAL_COLOR", "IMAG_COLOR", "LINE_STYLES", "STABLE_COLOR", "STABLE_EDGE_COLOR",
    "STABLE_WIDTH_CMAP", "UNBOUNDED_COLOR", "NO_STABLE_HATCH", "NO_STABLE_EDGE",
    "NOT_PHYSICAL_COLOR", "SPEED_COLORS", "SPEED_STYLES", "HISTOGRAM_COLORS",
    "NOMINAL_COLOR", "NOMINAL_LINE_COLOR", "GYRATION_COLOR", "NOTE_COLOR", "FIGSIZES",
    "DESIGN_CURVE_COLORS", "UNDEFINED_COLOR",
]
