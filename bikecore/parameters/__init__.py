"""Parameter sets of the benchmark bicycle: checking, reading, writing, naming.

A :class:`ParameterSet` holds the 26 benchmark parameters of Meijaard et al.
(2007), doi:10.1098/rspa.2007.1857 (SI units and radians; x forward, y right,
z down, origin at the rear contact point), their standard deviations where
known, a name and a source. :func:`validate` checks a mapping of parameters
for completeness, type, finiteness and physical sense (positive masses, radii
and wheelbase, a steer axis tilt within +-90 degrees, mass centres above the
ground, positive definite inertia tensors whose principal moments satisfy the
triangle inequality) and names the offending input in every error. The file
readers take bikecore's own TOML format (:func:`read_toml`) and the two
formats of the BicycleParameters package: its ``<Bike>Benchmark.txt`` text
files (:func:`read_bicycleparameters_txt`) and its YAML parameter sets
(:func:`read_bicycleparameters_yaml`); :func:`read_parameter_file` picks one
by the file's suffix and :func:`write_toml` writes a set back atomically.
:func:`load` resolves the name of a shipped bicycle (:data:`SHIPPED`) or a
file path. Every reader uses a safe parser (``tomllib``, a ``yaml.SafeLoader``
subclass) and raises only :class:`~bikecore.errors.BikecoreError` subclasses;
no function changes its inputs. See ``bikecore/docs/file-formats.md`` for the formats.
"""

from __future__ import annotations

import dataclasses
import difflib
import importlib
import math
import numbers
import os
import re
import reprlib
import tomllib
import types
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any, Union

import numpy as np
import yaml
from numpy.typing import NDArray

from bikecore.errors import (
    BikecoreError,
    FileFormatError,
    ParameterError,
    ParameterTypeError,
)
from bikecore.model import PARAMETERS
from bikecore.output import write_atomic
from bikecore.parameters.facts import UNITS

__all__ = [
    "ParameterSet", "validate", "read_toml", "read_bicycleparameters_txt",
    "read_bicycleparameters_yaml", "read_parameter_file", "write_toml",
    "format_toml", "load", "SHIPPED", "UNITS", "TRIANGLE_RTOL",
]

PathLike = Union[str, "os.PathLike[str]"]


#: Relative tolerance of the triangle inequality of principal moments.
TRIANGLE_RTOL = 1e-12

_MASSES = ("mR", "mB", "mH", "mF")
_RADII = ("rR", "rF")
_MOMENTS = ("IRxx", "IRyy", "IBxx", "IByy", "IBzz", "IHxx", "IHyy", "IHzz",
            "IFxx", "IFyy")
_BODY_NAMES = {"R": "rear wheel", "F": "front wheel", "B": "rear frame",
               "H": "front assembly"}
_MAX_FILE_BYTES = 16 * 2 ** 20

_repr = reprlib.Repr()
_repr.maxstring = 60
_repr.maxother = 60
_repr.maxlist = _repr.maxtuple = _repr.maxdict = _repr.maxset = 4
_repr.maxlevel = 2


# --------------------------------------------------------------------------
# Errors and display


def _error(cls: type[BikecoreError], message: str, name: str | None = None,
           section: str = "parameters") -> BikecoreError:
    """Return an error; ``name`` and ``section`` let file readers add a line."""
    return cls(message, parameter=name, section=section)


def _show(value: Any) -> str:
    """Return a short, safe representation of any value for a message."""
    if isinstance(value, int) and not isinstance(value, bool):
        if value.bit_length() > 128:
            return f"<integer of {value.bit_length()} bits>"
        return repr(value)
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, np.generic):  # the same on every numpy version
        return _show(value.item())
    try:
        return _repr.repr(value)
    except Exception:  # noqa: BLE001 - a repr that fails must not hide the error
        return f"<{type(value).__name__}>"


def _suggest(name: str, candidates: tuple[str, ...]) -> str:
    """Return `` (did you mean 'x'?)`` for the closest candidate, or ``""``."""
    lowered = {c.lower(): c for c in candidates}
    if name.lower() in lowered:
        return f" (did you mean {lowered[name.lower()]!r}?)"
    close = difflib.get_close_matches(name, candidates, n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


def _is_real(value: Any) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(
        value, (bool, np.bool_))


def _as_float(value: Any) -> float:
    """Return ``float(value)``, or infinity for integers too large for it."""
    try:
        return float(value)
    except OverflowError:
        return math.inf if value > 0 else -math.inf


# --------------------------------------------------------------------------
# Validation


def validate(values: Mapping[str, Any]) -> dict[str, float]:
    """Check a benchmark parameter set and return it as floats.

    Parameters
    ----------
    values : Mapping[str, float]
        The 26 parameters of :data:`bikecore.PARAMETERS`, in SI units and
        radians: lengths in m, masses in kg, moments and products of inertia
        in kg m**2, gravity in m/s**2, the steer axis tilt ``lam`` in rad.

    Returns
    -------
    dict[str, float]
        A new dict in :data:`bikecore.PARAMETERS` order; ``values`` is not
        changed.

    Raises
    ------
    ParameterTypeError
        If ``values`` is not a mapping, a name is not a string, or a value is
        not a real number (``bool``, ``str``, ``None``, ... are refused).
    ParameterError
        If a name is missing or unknown (the closest known name is
        suggested), a value is NaN or infinite, or a value is not physical:
        masses ``mR mB mH mF``, radii ``rR rF``, the wheelbase ``w`` and
        gravity ``g`` must be positive; ``lam`` must lie strictly between
        -pi/2 and pi/2; the mass centres must be above the ground
        (``zB < 0``, ``zH < 0``); the wheels' moments ``IRxx IRyy IFxx IFyy``
        must be positive with ``IRyy <= 2 IRxx`` and ``IFyy <= 2 IFxx``; the
        rear frame's and front assembly's tensors
        ``[[Ixx, 0, Ixz], [0, Iyy, 0], [Ixz, 0, Izz]]`` must be positive
        definite with principal moments satisfying the triangle inequality
        (to a relative tolerance of :data:`TRIANGLE_RTOL`).

    Examples
    --------
    >>> import bikecore
    >>> from bikecore.parameters import validate
    >>> p = validate(bikecore.benchmark_parameters())
    >>> p["mB"]
    85.0
    >>> validate(dict(p, mB=-3))
    Traceback (most recent call last):
    ...
    bikecore.errors.ParameterError: parameter mB = -3.0: a mass must be positive (kg)
    """
    if not isinstance(values, Mapping):
        raise _error(
            ParameterTypeError,
            f"parameter set {_show(values)} is a {type(values).__name__}: "
            f"give a mapping from the names {', '.join(PARAMETERS)} to values")
    for key in values:
        if not isinstance(key, str):
            raise _error(
                ParameterTypeError,
                f"parameter name {_show(key)} is a {type(key).__name__}: "
                f"names are strings, one of {', '.join(PARAMETERS)}")
    unknown = [k for k in values if k not in PARAMETERS]
    if unknown:
        listed = ", ".join(f"{k!r}{_suggest(k, PARAMETERS)}" for k in unknown)
        plural = "s" if len(unknown) > 1 else ""
        raise _error(
            ParameterError,
            f"unknown parameter name{plural} {listed}: allowed names are "
            f"{', '.join(PARAMETERS)}", unknown[0])
    missing = [n for n in PARAMETERS if n not in values]
    if missing:
        raise _error(
            ParameterError,
            f"parameter set lacks {', '.join(missing)}: all of "
            f"{', '.join(PARAMETERS)} are required")
    p: dict[str, float] = {}
    for name in PARAMETERS:
        value = values[name]
        if not _is_real(value):
            raise _error(
                ParameterTypeError,
                f"parameter {name} = {_show(value)} is a "
                f"{type(value).__name__}: it must be a real number "
                f"({UNITS[name]})", name)
        x = _as_float(value)
        if not math.isfinite(x):
            raise _error(
                ParameterError,
                f"parameter {name} = {x!r}: it must be a finite number", name)
        p[name] = x
    _check_physical(p)
    return p


def _check_physical(p: Mapping[str, float]) -> None:
    """Raise ParameterError for the first non-physical value of ``p``."""
    for name in PARAMETERS:
        x = p[name]
        if name in _MASSES and not x > 0:
            raise _error(ParameterError,
                         f"parameter {name} = {x!r}: a mass must be positive "
                         f"(kg)", name)
        if name in _RADII and not x > 0:
            raise _error(ParameterError,
                         f"parameter {name} = {x!r}: a wheel radius must be "
                         f"positive (m)", name)
        if name == "w" and not x > 0:
            raise _error(ParameterError,
                         f"parameter w = {x!r}: the wheelbase must be "
                         f"positive (m)", name)
        if name == "g" and not x > 0:
            raise _error(ParameterError,
                         f"parameter g = {x!r}: gravity must be positive "
                         f"(m/s**2; z points down)", name)
        if name == "lam" and not -math.pi / 2 < x < math.pi / 2:
            raise _error(ParameterError,
                         f"parameter lam = {x!r} rad ({math.degrees(x):.6g} "
                         f"deg): the steer axis tilt must lie strictly "
                         f"between -pi/2 and pi/2 rad (-90 and 90 deg)", name)
        if name in ("zB", "zH") and not x < 0:
            body = _BODY_NAMES[name[1]]
            raise _error(ParameterError,
                         f"parameter {name} = {x!r}: the {body}'s mass centre "
                         f"must be above the ground, {name} < 0 (m; z points "
                         f"down)", name)
        if name in _MOMENTS and not x > 0:
            raise _error(ParameterError,
                         f"parameter {name} = {x!r}: a moment of inertia must "
                         f"be positive (kg m**2)", name)
    for b in ("R", "F"):
        ixx, iyy = p[f"I{b}xx"], p[f"I{b}yy"]
        if not _triangle_ok(iyy, ixx, ixx):
            raise _error(
                ParameterError,
                f"parameters I{b}xx = {ixx!r}, I{b}yy = {iyy!r}: the "
                f"{_BODY_NAMES[b]}'s principal moments I{b}xx, I{b}yy and "
                f"I{b}zz = I{b}xx must satisfy the triangle inequality, "
                f"which requires I{b}yy <= 2 I{b}xx (kg m**2)", f"I{b}yy")
    for b in ("B", "H"):
        ixx, iyy, izz, ixz = (p[f"I{b}{s}"] for s in ("xx", "yy", "zz", "xz"))
        det = ixx * izz - ixz * ixz
        body = _BODY_NAMES[b]
        if not det > 0:
            raise _error(
                ParameterError,
                f"parameters I{b}xx = {ixx!r}, I{b}zz = {izz!r}, I{b}xz = "
                f"{ixz!r}: the {body}'s inertia tensor is not positive "
                f"definite, I{b}xx I{b}zz - I{b}xz**2 = {det:.6g} must be "
                f"positive (kg**2 m**4)", f"I{b}xz")
        big = 0.5 * (ixx + izz) + math.hypot(0.5 * (ixx - izz), ixz)
        small = det / big
        moments = sorted((big, iyy, small), reverse=True)
        if not _triangle_ok(*moments):
            raise _error(
                ParameterError,
                f"parameters I{b}xx = {ixx!r}, I{b}yy = {iyy!r}, I{b}zz = "
                f"{izz!r}, I{b}xz = {ixz!r}: the {body}'s principal moments "
                f"of inertia {moments[0]:.6g}, {moments[1]:.6g} and "
                f"{moments[2]:.6g} break the triangle inequality: "
                f"{moments[0]:.6g} exceeds the sum of the other two, "
                f"{moments[1] + moments[2]:.6g} (kg m**2)", f"I{b}yy")


def _triangle_ok(a: float, b: float, c: float) -> bool:
    """Return whether ``a <= b + c`` to the relative tolerance."""
    return a - (b + c) <= TRIANGLE_RTOL * (a + b + c)


def _validate_uncertainties(unc: Mapping[str, Any]) -> dict[str, float]:
    """Check standard deviations: known names, finite, non-negative."""
    if not isinstance(unc, Mapping):
        raise _error(
            ParameterTypeError,
            f"uncertainties {_show(unc)} are a {type(unc).__name__}: give a "
            f"mapping from parameter names to standard deviations",
            section="uncertainties")
    out: dict[str, float] = {}
    for key in unc:
        if not isinstance(key, str):
            raise _error(
                ParameterTypeError,
                f"uncertainty name {_show(key)} is a {type(key).__name__}: "
                f"names are strings, one of {', '.join(PARAMETERS)}",
                section="uncertainties")
        if key not in PARAMETERS:
            raise _error(
                ParameterError,
                f"uncertainty of unknown parameter {key!r}"
                f"{_suggest(key, PARAMETERS)}: allowed names are "
                f"{', '.join(PARAMETERS)}", key, "uncertainties")
    for name in PARAMETERS:
        if name not in unc:
            continue
        value = unc[name]
        if not _is_real(value):
            raise _error(
                ParameterTypeError,
                f"uncertainty of {name} = {_show(value)} is a "
                f"{type(value).__name__}: it must be a real number "
                f"({UNITS[name]})", name, "uncertainties")
        x = _as_float(value)
        if not (math.isfinite(x) and x >= 0):
            raise _error(
                ParameterError,
                f"uncertainty of {name} = {x!r}: a standard deviation must be "
                f"finite and non-negative ({UNITS[name]})", name,
                "uncertainties")
        out[name] = x
    return out


def _validate_extras(extras: Mapping[str, Any]) -> dict[str, float]:
    """Check extra entries: string names and finite real values."""
    if not isinstance(extras, Mapping):
        raise _error(
            ParameterTypeError,
            f"extras {_show(extras)} are a {type(extras).__name__}: give a "
            f"mapping from names to numbers", section="extras")
    out: dict[str, float] = {}
    for key, value in extras.items():
        if not isinstance(key, str):
            raise _error(
                ParameterTypeError,
                f"extra entry name {_show(key)} is a {type(key).__name__}: "
                f"it must be a string", section="extras")
        if key in PARAMETERS:
            raise _error(
                ParameterError,
                f"extra entry {key} is a benchmark parameter: give it with "
                f"the parameters, not as an extra", key, "extras")
        if not _is_real(value):
            raise _error(
                ParameterTypeError,
                f"extra entry {key} = {_show(value)} is a "
                f"{type(value).__name__}: it must be a real number", key,
                "extras")
        x = _as_float(value)
        if not math.isfinite(x):
            raise _error(ParameterError,
                         f"extra entry {key} = {x!r}: it must be a finite "
                         f"number", key, "extras")
        out[key] = x
    return out


# --------------------------------------------------------------------------
# The container


@dataclasses.dataclass(frozen=True)
class ParameterSet:
    """An immutable, validated set of benchmark bicycle parameters.

    Parameters
    ----------
    values : Mapping[str, float]
        All 26 parameters of :data:`bikecore.PARAMETERS`, SI units and
        radians (see :data:`UNITS`); checked by :func:`validate`. Stored as
        a read-only mapping in :data:`bikecore.PARAMETERS` order.
    uncertainties : Mapping[str, float], optional
        Standard deviations, in each parameter's own unit, of some or all of
        the parameters; absent names have no known uncertainty.
    name : str, optional
        A short name of the bicycle, e.g. ``"benchmark"``.
    source : str, optional
        Where the values come from: a publication, a file, a program.
    extras : Mapping[str, float], optional
        Entries of a source file that are not benchmark parameters but were
        accepted, e.g. BicycleParameters' forward speed ``v`` (m/s) or its
        redundant ``IRzz``; kept for reference, not used by the model.

    Raises
    ------
    ParameterError, ParameterTypeError
        If any field is invalid (see :func:`validate`); the inputs are
        copied, never changed.

    Examples
    --------
    >>> import bikecore
    >>> from bikecore.parameters import ParameterSet
    >>> ps = ParameterSet(bikecore.benchmark_parameters(), name="benchmark")
    >>> ps.vector()[:2]
    array([1.02, 0.08])
    >>> ps.with_values(c=0.1).values["c"]
    0.1
    """

    values: Mapping[str, float]
    uncertainties: Mapping[str, float] = dataclasses.field(
        default_factory=dict)
    name: str = ""
    source: str = ""
    extras: Mapping[str, float] = dataclasses.field(default_factory=dict)

    def __post_init__(self) -> None:
        for field in ("name", "source"):
            text = getattr(self, field)
            if not isinstance(text, str):
                raise _error(
                    ParameterTypeError,
                    f"parameter set {field} {_show(text)} is a "
                    f"{type(text).__name__}: it must be a string",
                    section=field)
        object.__setattr__(self, "values",
                           types.MappingProxyType(validate(self.values)))
        object.__setattr__(
            self, "uncertainties",
            types.MappingProxyType(_validate_uncertainties(self.uncertainties)))
        object.__setattr__(self, "extras",
                           types.MappingProxyType(_validate_extras(self.extras)))

    def __hash__(self) -> int:
        return hash((tuple(self.values.items()),
                     tuple(self.uncertainties.items()), self.name, self.source,
                     tuple(sorted(self.extras.items()))))

    def vector(self) -> NDArray[np.float64]:
        """Return the parameters as a new float array.

        Returns
        -------
        numpy.ndarray
            Shape (26,), in :data:`bikecore.PARAMETERS` order, SI units and
            radians, as taken by :func:`bikecore.canonical_matrices`.
        """
        return np.array([self.values[n] for n in PARAMETERS], dtype=float)

    def uncertainty_vector(self) -> NDArray[np.float64]:
        """Return the standard deviations as a new array, NaN where unknown.

        Returns
        -------
        numpy.ndarray
            Shape (26,), in :data:`bikecore.PARAMETERS` order and each
            parameter's unit.
        """
        return np.array([self.uncertainties.get(n, math.nan)
                         for n in PARAMETERS], dtype=float)

    def with_values(self, **changes: float) -> ParameterSet:
        """Return a new, validated set with some parameters changed.

        Parameters
        ----------
        **changes : float
            New values by parameter name, in SI units and radians.

        Returns
        -------
        ParameterSet
            The same name, source and extras; the uncertainties of changed
            parameters are dropped, the others kept. ``self`` is unchanged.

        Raises
        ------
        ParameterError, ParameterTypeError
            If a name is unknown or the new set is not valid.
        """
        values = dict(self.values)
        values.update(changes)
        unc = {k: v for k, v in self.uncertainties.items()
               if k not in changes}
        return ParameterSet(values, unc, self.name, self.source,
                            dict(self.extras))


# --------------------------------------------------------------------------
# Reading files: common parts


def _as_path(path: PathLike) -> Path:
    if isinstance(path, bytes) or not isinstance(path, (str, os.PathLike)):
        raise ParameterTypeError(
            f"file path {_show(path)} is a {type(path).__name__}: give a str "
            f"or pathlib.Path")
    return Path(path)


def _read_text(path: Path, expected: str) -> str:
    """Return the file's text, decoded as UTF-8, or raise FileFormatError."""
    try:
        size = path.stat().st_size
        if size > _MAX_FILE_BYTES:
            raise FileFormatError(
                f"parameter file {path} has {size} bytes: a parameter file "
                f"has at most {_MAX_FILE_BYTES} bytes")
        data = path.read_bytes()
    except FileNotFoundError:
        raise FileFormatError(
            f"parameter file {path} does not exist") from None
    except IsADirectoryError:
        raise FileFormatError(
            f"parameter file {path} is a directory: give the path of a "
            f"file") from None
    except PermissionError:
        raise FileFormatError(
            f"parameter file {path} cannot be read: permission "
            f"denied") from None
    except OSError as err:
        raise FileFormatError(
            f"parameter file {path} cannot be read: "
            f"{err.strerror or err}") from None
    except ValueError as err:  # e.g. an embedded NUL character
        raise FileFormatError(
            f"parameter file path {str(path)!r} is not valid: {err}") from None
    if path.is_dir():  # some systems read directories as empty files
        raise FileFormatError(
            f"parameter file {path} is a directory: give the path of a file")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as err:
        line = data.count(b"\n", 0, err.start) + 1
        raise FileFormatError(
            f"{path}, line {line}: the file is not UTF-8 text (byte "
            f"0x{data[err.start]:02x} cannot be decoded): save it as "
            f"UTF-8") from None
    text = text.removeprefix("\ufeff")
    if not text.strip():
        raise FileFormatError(f"{path}: the file is empty: expected {expected}")
    return text


def _relocate(err: BikecoreError, path: Path,
              line_of: Callable[[str | None, str], int | None]) -> BikecoreError:
    """Return a copy of ``err`` whose message starts with the file and line."""
    name, section = err.parameter, err.section or "parameters"
    line = line_of(name, section) if name is not None else None
    where = f"{path}, line {line}" if line else f"{path}"
    return type(err)(f"{where}: {err}", parameter=name, section=section)


def _build(path: Path, line_of: Callable[[str | None, str], int | None],
           **fields: Any) -> ParameterSet:
    """Make a ParameterSet, naming the file and line in any error."""
    try:
        return ParameterSet(**fields)
    except BikecoreError as err:
        raise _relocate(err, path, line_of) from None


# --------------------------------------------------------------------------
# bikecore's TOML


_TOML_TOP = ("name", "source", "parameters", "uncertainties", "extras")
_TOML_HEADER = re.compile(r"^\s*\[\s*([^\[\]]*?)\s*\]\s*(?:#.*)?$")
_TOML_KEY = re.compile(r"""^\s*("[^"]*"|'[^']*'|[A-Za-z0-9_-]+)\s*=""")


def _toml_keys(text: str):
    """Yield (table, key, line) of simple ``key = value`` lines (heuristic)."""
    table = ""
    in_multiline = None
    for number, line in enumerate(text.split("\n"), 1):
        if in_multiline:
            if line.count(in_multiline) % 2 == 1:
                in_multiline = None
            continue
        header = _TOML_HEADER.match(line)
        if header:
            table = header.group(1).strip().strip("\"'")
            continue
        key = _TOML_KEY.match(line)
        if key:
            yield table, key.group(1).strip("\"'"), number
            rest = line[key.end():]
            for quote in ('"""', "'''"):
                if rest.count(quote) % 2 == 1:
                    in_multiline = quote


def _toml_line_of(text: str) -> Callable[[str | None, str], int | None]:
    def line_of(name: str | None, section: str) -> int | None:
        for table, key, number in _toml_keys(text):
            if key == name and table == section:
                return number
        return None
    return line_of


def _toml_duplicate(text: str) -> str | None:
    """Describe the first key defined twice in one table, if one is found."""
    seen: dict[tuple[str, str], int] = {}
    for table, key, number in _toml_keys(text):
        if (table, key) in seen:
            where = f"table [{table}]" if table else "the top level"
            return (f"key {key} is defined twice in {where}, on lines "
                    f"{seen[table, key]} and {number}")
        seen[table, key] = number
    return None


def read_toml(path: PathLike) -> ParameterSet:
    """Read a parameter set from bikecore's TOML format.

    The file has a ``[parameters]`` table of all 26 benchmark parameters
    (SI units, radians), optional top-level strings ``name`` and ``source``,
    an optional ``[uncertainties]`` table of standard deviations (same
    names, same units) and an optional ``[extras]`` table of other numbers.

    Parameters
    ----------
    path : str or os.PathLike
        The file to read, UTF-8 TOML 1.0.

    Returns
    -------
    ParameterSet
        ``name`` defaults to the file's stem and ``source`` to its path.

    Raises
    ------
    FileFormatError
        If the file is missing, unreadable, not UTF-8, empty, not valid TOML
        (the message names the line and column; a key given twice is a TOML
        error), or has an unknown top-level key or a table of the wrong type.
    ParameterError, ParameterTypeError
        If a value is invalid (see :func:`validate`); the message starts with
        the file and, where it can be found, the line.
    """
    path = _as_path(path)
    text = _read_text(path, "a [parameters] table of benchmark parameters")
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        message = str(err).replace(
            "(at end of document)",
            f"(at end of document, line {len(text.splitlines())})")
        if message.startswith(("Cannot overwrite", "Cannot declare")):
            duplicate = _toml_duplicate(text)
            message = (f"{duplicate} ({message})" if duplicate else
                       f"{message}: a key or table is defined twice")
        raise FileFormatError(f"{path}: invalid TOML: {message}") from None
    except RecursionError:
        raise FileFormatError(
            f"{path}: invalid TOML: nested too deeply") from None
    except ValueError as err:  # e.g. a 5000-digit integer
        raise FileFormatError(f"{path}: invalid TOML: {err}") from None
    for key in doc:
        if key not in _TOML_TOP:
            raise FileFormatError(
                f"{path}: unknown top-level key {key!r}"
                f"{_suggest(key, _TOML_TOP)}: a bikecore parameter file has "
                f"a [parameters] table and optional name, source, "
                f"[uncertainties] and [extras]")
    if "parameters" not in doc:
        raise FileFormatError(
            f"{path}: there is no [parameters] table: list the benchmark "
            f"parameters {', '.join(PARAMETERS)} under [parameters]")
    for key in ("parameters", "uncertainties", "extras"):
        if key in doc and not isinstance(doc[key], dict):
            raise FileFormatError(
                f"{path}: {key} = {_show(doc[key])} is a "
                f"{type(doc[key]).__name__}: it must be a table, [{key}]")
    for key in ("name", "source"):
        if key in doc and not isinstance(doc[key], str):
            raise FileFormatError(
                f"{path}: {key} = {_show(doc[key])} is a "
                f"{type(doc[key]).__name__}: it must be a string")
    return _build(path, _toml_line_of(text),
                  values=doc["parameters"],
                  uncertainties=doc.get("uncertainties", {}),
                  name=doc.get("name", path.stem),
                  source=doc.get("source", str(path)),
                  extras=doc.get("extras", {}))


# --------------------------------------------------------------------------
# BicycleParameters' extra entries


# Entries BicycleParameters may hold that follow from the benchmark
# parameters: name -> (expected value, its description, why).
_DERIVED: dict[str, tuple[Callable[[Mapping[str, float]], float], str, str]] = {
    "IRzz": (lambda p: p["IRxx"], "IRxx", "the rear wheel is axisymmetric"),
    "IFzz": (lambda p: p["IFxx"], "IFxx", "the front wheel is axisymmetric"),
    "xR": (lambda p: 0.0, "0", "the rear wheel centre is above the origin"),
    "zR": (lambda p: -p["rR"], "-rR", "the rear wheel centre is at z = -rR"),
    "xF": (lambda p: p["w"], "w", "the front wheel centre is at x = w"),
    "zF": (lambda p: -p["rF"], "-rF", "the front wheel centre is at z = -rF"),
}
for _name in ("yB", "yH", "yR", "yF"):
    _DERIVED[_name] = (lambda p: 0.0, "0",
                       "the bicycle is symmetric about its xz plane")
for _body in "BHRF":
    for _product in ("xy", "yz"):
        _DERIVED[f"I{_body}{_product}"] = (
            lambda p: 0.0, "0", "the bicycle is symmetric about its xz plane")
for _body in "RF":
    _DERIVED[f"I{_body}xz"] = (lambda p: 0.0, "0",
                               "the wheels are axisymmetric")
del _name, _body, _product

# Entries BicycleParameters may hold that the benchmark model does not use:
# the forward speed v, the handlebar G and fork S when measured separately
# (H is their combination) and a flywheel D (which BicycleParameters' own
# Whipple model ignores, as this one does).
_IGNORED = re.compile(r"^(?:v|[mxyz][GSD]|I[GSD](?:xx|yy|zz|xy|xz|yz))$")


def _split_entries(entries: Mapping[str, Any]
                   ) -> tuple[dict[str, Any], dict[str, Any]]:
    """Split file entries into benchmark parameters (or unknown) and extras."""
    values: dict[str, Any] = {}
    extras: dict[str, Any] = {}
    for key, value in entries.items():
        if isinstance(key, str) and key not in PARAMETERS and (
                key in _DERIVED or _IGNORED.match(key)):
            extras[key] = value
        else:
            values[key] = value
    return values, extras


def _check_derived(pset: ParameterSet, path: Path,
                   line_of: Callable[[str | None, str], int | None]) -> None:
    """Raise ParameterError if an entry that follows from others disagrees."""
    for key, value in pset.extras.items():
        if key not in _DERIVED:
            continue
        expected_of, expected_text, why = _DERIVED[key]
        expected = expected_of(pset.values)
        if not math.isclose(value, expected, rel_tol=1e-9, abs_tol=1e-12):
            err = _error(
                ParameterError,
                f"entry {key} = {value!r} differs from {expected_text} = "
                f"{expected!r}: {why}, so the benchmark model requires "
                f"{key} = {expected_text}", key, "extras")
            raise _relocate(err, path, line_of)


# --------------------------------------------------------------------------
# BicycleParameters' text files


_NUMBER = re.compile(
    r"[+-]?(?:(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?|nan|inf|infinity)",
    re.ASCII | re.IGNORECASE)
_TXT_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*", re.ASCII)
_TXT_FORM = "expected 'name = value' or 'name = value+/-uncertainty'"


def _parse_txt_value(text: str, key: str, where: str
                     ) -> tuple[float, float | None]:
    """Parse ``value``, ``value+/-sd`` or a comma list of them (averaged)."""
    nominals: list[float] = []
    sds: list[float | None] = []
    for item in text.split(","):
        item = item.strip()
        for sep in ("+/-", "\u00b1"):
            if sep in item:
                nominal, _, sd = item.partition(sep)
                break
        else:
            nominal, sd = item, None
        numbers_ = [nominal.strip()] + ([] if sd is None else [sd.strip()])
        for number in numbers_:
            if not _NUMBER.fullmatch(number):
                shown = _show(item) if item else "''"
                raise FileFormatError(
                    f"{where}: value {shown} of {key} is not a number: "
                    f"{_TXT_FORM}, e.g. '{key} = 0.08+/-0.01'")
        # Convert the stripped text: float() does not strip every character
        # that str.strip() does (for example U+001C).
        nominals.append(float(numbers_[0]))
        sds.append(None if sd is None else float(numbers_[1]))
    if len(nominals) == 1:
        return nominals[0], sds[0]
    if any(s is None for s in sds) and not all(s is None for s in sds):
        raise FileFormatError(
            f"{where}: {key} lists values with and without +/- "
            f"uncertainties: give an uncertainty for each or for none")
    mean = math.fsum(nominals) / len(nominals)
    if sds[0] is None:
        return mean, None
    # Standard deviation of the mean of independent values.
    return mean, math.sqrt(math.fsum(s * s for s in sds if s is not None)) / len(sds)


def read_bicycleparameters_txt(path: PathLike) -> ParameterSet:
    """Read a BicycleParameters ``<Bike>Benchmark.txt`` parameter file.

    Each line is ``name = value`` or ``name = value+/-uncertainty``, e.g.
    ``c = 0.08+/-0.01`` (spaces optional, ``±`` accepted for ``+/-``); a
    comma-separated list of values is averaged as BicycleParameters does
    (the uncertainty of the mean of independent values). ``#`` starts a
    comment; blank lines are skipped.

    Entries that BicycleParameters writes besides the 26 parameters are
    accepted and kept in :attr:`ParameterSet.extras`: the forward speed
    ``v``; entries that follow from the benchmark parameters (``IRzz`` and
    ``IFzz``, which must equal ``IRxx`` and ``IFxx``; ``yB``, ``yH``, the
    products ``I*xy``, ``I*yz`` and the wheels' ``I*xz``, which must be 0;
    ``xR``, ``zR``, ``xF``, ``zF``); and those of the separately measured
    handlebar ``G`` and fork ``S`` and of a flywheel ``D``, which the
    benchmark model does not use (``H`` is the combined front assembly).

    Parameters
    ----------
    path : str or os.PathLike
        The file to read, UTF-8 text.

    Returns
    -------
    ParameterSet
        Values and uncertainties (``+/-0.0`` is kept as 0.0), ``name`` the
        file's stem without a trailing ``Benchmark`` (``"Crescendo"`` for
        ``CrescendoBenchmark.txt``), ``source`` naming the file.

    Raises
    ------
    FileFormatError
        If the file is missing, unreadable, not UTF-8 or empty, a line is
        malformed, or a name is given twice; the message names the line.
    ParameterError, ParameterTypeError
        If a name is unknown or missing, a value is invalid (see
        :func:`validate`), or a derived entry disagrees.
    """
    path = _as_path(path)
    text = _read_text(path, "lines of the form 'name = value+/-uncertainty'")
    entries: dict[str, float] = {}
    sds: dict[str, float] = {}
    lines: dict[str, int] = {}
    for number, raw in enumerate(text.split("\n"), 1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        where = f"{path}, line {number}"
        if "=" not in line:
            raise FileFormatError(
                f"{where}: {_show(raw.strip())} has no '=': {_TXT_FORM}")
        key, _, rhs = line.partition("=")
        key = key.strip()
        if not _TXT_NAME.fullmatch(key):
            raise FileFormatError(
                f"{where}: {_show(key)} is not a parameter name: {_TXT_FORM}")
        if key in lines:
            raise FileFormatError(
                f"{where}: parameter {key} is given twice, first on line "
                f"{lines[key]}")
        lines[key] = number
        entries[key], sd = _parse_txt_value(rhs, key, where)
        if sd is not None:
            sds[key] = sd
    values, extras = _split_entries(entries)

    def line_of(name: str | None, section: str) -> int | None:
        return lines.get(name) if name is not None else None

    stem = path.stem
    name = stem[:-len("Benchmark")] if (
        stem.endswith("Benchmark") and stem != "Benchmark") else stem
    pset = _build(path, line_of, values=values,
                  uncertainties={k: v for k, v in sds.items() if k in values},
                  name=name,
                  source=f"BicycleParameters benchmark file {path.name}",
                  extras=extras)
    _check_derived(pset, path, line_of)
    return pset


# --------------------------------------------------------------------------
# BicycleParameters' YAML parameter sets


class _YamlLoader(yaml.SafeLoader):
    """A SafeLoader that refuses duplicate keys and reads ``1e-3`` as a float.

    PyYAML follows YAML 1.1, where a float needs a decimal point; numbers
    like ``1e-3`` would otherwise be read as strings.
    """

    def construct_mapping(self, node: yaml.Node, deep: bool = False) -> dict:
        if isinstance(node, yaml.MappingNode):
            seen: dict[Any, int] = {}
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue
                key = self.construct_object(key_node, deep=deep)
                try:
                    first = seen.get(key)
                except TypeError:
                    raise yaml.constructor.ConstructorError(
                        "while constructing a mapping", node.start_mark,
                        "found an unhashable key", key_node.start_mark
                    ) from None
                if first is not None:
                    raise yaml.constructor.ConstructorError(
                        "while constructing a mapping", node.start_mark,
                        f"key {_show(key)} is given twice, first on line "
                        f"{first}", key_node.start_mark)
                seen[key] = key_node.start_mark.line + 1
        return super().construct_mapping(node, deep=deep)


_YamlLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?[0-9][0-9_]*[eE][-+]?[0-9]+$"),
    list("-+0123456789"))

_YAML_TOP = ("parameterization", "parameters", "rider", "description",
             "values", "uncertainties")
_YAML_BENCHMARK = ("benchmark", "meijaard2007")


def _yaml_line_of(root: yaml.Node | None
                  ) -> Callable[[str | None, str], int | None]:
    def pairs(node: Any) -> list:
        return node.value if isinstance(node, yaml.MappingNode) else []

    tables = {getattr(k, "value", None): v for k, v in pairs(root)
              if getattr(k, "value", None) in ("values", "uncertainties")}
    values_node = tables.get("values", root)

    def line_of(name: str | None, section: str) -> int | None:
        search = [values_node]
        if section == "uncertainties" and "uncertainties" in tables:
            search.insert(0, tables["uncertainties"])
        for table in search:
            for key_node, _ in pairs(table):
                if getattr(key_node, "value", None) == name:
                    return key_node.start_mark.line + 1
        return None
    return line_of


def _yaml_value(value: Any) -> tuple[Any, float | None]:
    """Return (nominal, sd) of a YAML value; strings may carry ``+/-``."""
    if isinstance(value, str):
        for sep in ("+/-", "\u00b1"):
            if sep in value:
                nominal, _, sd = value.partition(sep)
                if (_NUMBER.fullmatch(nominal.strip())
                        and _NUMBER.fullmatch(sd.strip())):
                    return float(nominal), float(sd)
    return value, None


def read_bicycleparameters_yaml(path: PathLike) -> ParameterSet:
    """Read a BicycleParameters YAML parameter set of the benchmark bicycle.

    Two layouts are read. BicycleParameters' parameter set files
    (``parameter_sets/benchmark-<bike>.yml``) have the top-level keys
    ``parameterization`` (``benchmark`` or ``Meijaard2007``), ``parameters``
    (the set's name), ``rider`` (bool), ``description`` (text) and
    ``values``, a mapping of parameter names to numbers. Older files are a
    flat mapping of parameter names to numbers. Both may include the forward
    speed ``v`` and the entries described in
    :func:`read_bicycleparameters_txt`, kept in :attr:`ParameterSet.extras`.
    As extensions, a value may be the string ``"0.08+/-0.01"`` and the first
    layout may have an ``uncertainties`` mapping of standard deviations.

    Parameters
    ----------
    path : str or os.PathLike
        The file to read, UTF-8 YAML (one document).

    Returns
    -------
    ParameterSet
        ``name`` is ``parameters`` if given, else the file's stem; ``source``
        is the description if given, else names the file.

    Raises
    ------
    FileFormatError
        If the file is missing, unreadable, not UTF-8, empty, not valid YAML
        (with line and column), has a key twice, is not a mapping, has an
        unknown top-level key, or uses another parameterization (e.g.
        BicycleParameters' ``principal``).
    ParameterError, ParameterTypeError
        If a name is unknown or missing, a value is invalid (see
        :func:`validate`), or a derived entry disagrees.
    """
    path = _as_path(path)
    text = _read_text(path, "a YAML mapping of benchmark parameters")
    loader = None
    try:
        loader = _YamlLoader(text)
        root = loader.get_single_node()
        doc = loader.construct_document(root) if root is not None else None
    except yaml.MarkedYAMLError as err:
        mark = err.problem_mark or err.context_mark
        where = (f"{path}, line {mark.line + 1}, column {mark.column + 1}"
                 if mark is not None else f"{path}")
        context = f" ({err.context})" if err.context else ""
        raise FileFormatError(
            f"{where}: invalid YAML{context}: {err.problem}") from None
    except yaml.YAMLError as err:
        raise FileFormatError(
            f"{path}: invalid YAML: {' '.join(str(err).split())}") from None
    except RecursionError:
        raise FileFormatError(
            f"{path}: invalid YAML: nested too deeply") from None
    except (ValueError, OverflowError) as err:  # e.g. a 5000-digit integer
        raise FileFormatError(f"{path}: invalid YAML: {err}") from None
    finally:
        if loader is not None:
            loader.dispose()
    if not isinstance(doc, dict):
        raise FileFormatError(
            f"{path}: the YAML document is a {type(doc).__name__}: expected a "
            f"mapping with 'values' (BicycleParameters' parameter set "
            f"layout) or a mapping of parameter names to values")
    line_of = _yaml_line_of(root)
    unc_in: Any = {}
    if "values" in doc:
        for key in doc:
            if not (isinstance(key, str) and key in _YAML_TOP):
                hint = _suggest(key, _YAML_TOP) if isinstance(key, str) else ""
                raise FileFormatError(
                    f"{path}: unknown top-level key {_show(key)}{hint}: a "
                    f"BicycleParameters parameter set has "
                    f"{', '.join(_YAML_TOP[:-1])} (and, for bikecore, "
                    f"uncertainties)")
        kind = doc.get("parameterization", "benchmark")
        if not (isinstance(kind, str) and kind.lower() in _YAML_BENCHMARK):
            raise FileFormatError(
                f"{path}: parameterization {_show(kind)} is not the "
                f"benchmark's: only the benchmark parameterization "
                f"(Meijaard2007) can be read, with the parameters "
                f"{', '.join(PARAMETERS)}")
        entries = doc["values"]
        for key in ("values", "uncertainties"):
            if key in doc and not isinstance(doc[key], dict):
                raise FileFormatError(
                    f"{path}: {key} is a {type(doc[key]).__name__}: it must "
                    f"be a mapping of parameter names to numbers")
        unc_in = doc.get("uncertainties", {})
        set_name = doc.get("parameters")
        description = doc.get("description")
        name = set_name if isinstance(set_name, str) and set_name else path.stem
        source = (" ".join(description.split())
                  if isinstance(description, str) and description.strip()
                  else f"BicycleParameters parameter set file {path.name}")
    else:
        entries = doc
        name = path.stem
        source = f"BicycleParameters parameter set file {path.name}"
    parsed: dict[Any, Any] = {}
    sds: dict[Any, float] = {}
    for key, value in entries.items():
        parsed[key], sd = _yaml_value(value)
        if sd is not None:
            sds[key] = sd
    values, extras = _split_entries(parsed)
    uncertainties = dict(unc_in)
    uncertainties.update({k: v for k, v in sds.items() if k in values})
    pset = _build(path, line_of, values=values, uncertainties=uncertainties,
                  name=name, source=source, extras=extras)
    _check_derived(pset, path, line_of)
    return pset


# --------------------------------------------------------------------------
# Dispatch, writing


_READERS: dict[str, Callable[[PathLike], ParameterSet]] = {
    ".toml": read_toml,
    ".txt": read_bicycleparameters_txt,
    ".yml": read_bicycleparameters_yaml,
    ".yaml": read_bicycleparameters_yaml,
}


def read_parameter_file(path: PathLike) -> ParameterSet:
    """Read a parameter set, choosing the format by the file's suffix.

    Parameters
    ----------
    path : str or os.PathLike
        ``.toml``: bikecore's format (:func:`read_toml`); ``.txt``:
        BicycleParameters' benchmark text file
        (:func:`read_bicycleparameters_txt`); ``.yml`` or ``.yaml``:
        BicycleParameters' YAML parameter set
        (:func:`read_bicycleparameters_yaml`). The suffix is matched
        case-insensitively.

    Returns
    -------
    ParameterSet

    Raises
    ------
    FileFormatError
        If the file does not exist, has another suffix, or cannot be read.
    ParameterError, ParameterTypeError
        If its parameters are invalid.
    """
    path = _as_path(path)
    if not path.exists():
        raise FileFormatError(f"parameter file {path} does not exist")
    reader = _READERS.get(path.suffix.lower())
    if reader is None:
        suffix = f"suffix {path.suffix!r}" if path.suffix else "no suffix"
        raise FileFormatError(
            f"parameter file {path} has {suffix}: bikecore reads .toml "
            f"(bikecore), .txt (BicycleParameters benchmark text) and "
            f".yml or .yaml (BicycleParameters parameter set)")
    return reader(path)


def _toml_string(text: str) -> str:
    """Return ``text`` as a TOML basic string."""
    out = ['"']
    for ch in text:
        code = ord(ch)
        if ch in '"\\':
            out.append("\\" + ch)
        elif code < 0x20 or code == 0x7F:
            out.append(f"\\u{code:04X}")
        elif 0xD800 <= code <= 0xDFFF:
            raise ParameterError(
                f"text {_show(text)} has a lone surrogate U+{code:04X}: it "
                f"cannot be written as UTF-8")
        else:
            out.append(ch)
    out.append('"')
    return "".join(out)


def _toml_key(key: str) -> str:
    return key if re.fullmatch(r"[A-Za-z0-9_-]+", key) else _toml_string(key)


def _toml_float(x: float) -> str:
    # repr is the shortest text that reads back as exactly the same double
    # (at most 17 significant digits) and is valid TOML for finite floats.
    return repr(float(x))


def format_toml(pset: ParameterSet) -> str:
    """Return the text of ``pset`` in bikecore's TOML format.

    Parameters
    ----------
    pset : ParameterSet

    Returns
    -------
    str
        TOML whose floats read back exactly (shortest round-trip
        representation, at most 17 significant digits).

    Raises
    ------
    ParameterTypeError
        If ``pset`` is not a ParameterSet.
    ParameterError
        If its name or source holds a lone surrogate (not writable as UTF-8).
    """
    if not isinstance(pset, ParameterSet):
        raise ParameterTypeError(
            f"parameter set {_show(pset)} is a {type(pset).__name__}: give a "
            f"bikecore.parameters.ParameterSet")
    lines = [
        "# bikecore parameter set: benchmark parameters of Meijaard et al.",
        "# (2007), doi:10.1098/rspa.2007.1857. SI units and radians; x forward,",
        "# y right, z down, origin at the rear wheel contact point.",
        f"name = {_toml_string(pset.name)}",
        f"source = {_toml_string(pset.source)}",
        "",
        "[parameters]",
    ]
    lines += [f"{n} = {_toml_float(pset.values[n])}" for n in PARAMETERS]
    if pset.uncertainties:
        lines += ["", "# standard deviations, in each parameter's unit",
                  "[uncertainties]"]
        lines += [f"{n} = {_toml_float(v)}"
                  for n, v in pset.uncertainties.items()]
    if pset.extras:
        lines += ["", "# entries that are not benchmark parameters",
                  "[extras]"]
        lines += [f"{_toml_key(n)} = {_toml_float(v)}"
                  for n, v in pset.extras.items()]
    return "\n".join(lines) + "\n"


def write_toml(pset: ParameterSet, path: PathLike, force: bool = False
               ) -> Path:
    """Write ``pset`` to ``path`` in bikecore's TOML format, atomically.

    The text goes to a temporary file in the same folder, which then takes
    the place of ``path`` in one step: readers see either no file (or the
    old one) or the complete new one.

    Parameters
    ----------
    pset : ParameterSet
        The set to write; :func:`read_toml` reads it back exactly.
    path : str or os.PathLike
        The file to write.
    force : bool, optional
        Overwrite ``path`` if it exists. Default False.

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    OutputExistsError
        If ``path`` exists and ``force`` is false (also a FileExistsError).
    OutputError
        If the file cannot be written (missing folder, permissions, ...).
    ParameterTypeError
        If ``pset`` is not a ParameterSet.
    """
    text = format_toml(pset).encode("utf-8")
    return write_atomic(_as_path(path), lambda handle: handle.write(text), force)


# --------------------------------------------------------------------------
# Shipped bicycles


def _load_benchmark() -> ParameterSet:
    from bikecore.data import load_reference

    ref = load_reference()
    return ParameterSet(
        ref["parameters"], name="benchmark",
        source=ref.get("source", "Meijaard et al. (2007), Table 1"))


def _load_measured(name: str) -> ParameterSet:
    try:
        measured = importlib.import_module("bikecore.measured")
        shipped_measured = measured.shipped_measured
    except (ImportError, AttributeError) as err:
        raise ParameterError(
            f"shipped bicycle {name!r} is not available in this "
            f"installation: it needs bikecore.measured.shipped_measured "
            f"({type(err).__name__}: {err})") from err
    try:
        data = shipped_measured(name)
    except OSError as err:  # its data file is missing or unreadable
        raise ParameterError(
            f"shipped bicycle {name!r} is not available in this "
            f"installation: its data cannot be read ({err})") from err
    source = f"bikecore.measured.shipped_measured({name!r})"
    if isinstance(data, Mapping) and isinstance(data.get("source"), str):
        source = data["source"]
    if isinstance(data, Mapping) and all(n in data for n in PARAMETERS):
        values = {n: data[n] for n in PARAMETERS}
    else:  # a measured, paper-style set: convert it
        try:
            to_benchmark = measured.measured_to_benchmark
        except AttributeError as err:
            raise ParameterError(
                f"shipped bicycle {name!r} is not available in this "
                f"installation: bikecore.measured.shipped_measured gave no "
                f"benchmark parameters and there is no "
                f"measured_to_benchmark to convert them") from err
        values = to_benchmark(data)
    return ParameterSet(values, name=name, source=source)


#: Shipped bicycles: name -> function returning its :class:`ParameterSet`.
SHIPPED: dict[str, Callable[[], ParameterSet]] = {
    "benchmark": _load_benchmark,
}
for _name in ("lowracer", "midracer-short", "midracer-long"):
    SHIPPED[_name] = (lambda n: lambda: _load_measured(n))(_name)
del _name


def load(bike: PathLike | ParameterSet) -> ParameterSet:
    """Return the parameter set of a shipped bicycle or a parameter file.

    Parameters
    ----------
    bike : str, os.PathLike or ParameterSet
        A name in :data:`SHIPPED` (matched case-insensitively; a shipped
        name wins over a file of the same name, so write ``./benchmark`` for
        the file), or the path of a parameter file read by
        :func:`read_parameter_file`. A ParameterSet is returned as is.

    Returns
    -------
    ParameterSet

    Raises
    ------
    ParameterError
        If ``bike`` is neither a shipped name nor an existing path (the
        message lists the shipped names), or a shipped bicycle cannot be
        loaded in this installation.
    FileFormatError, ParameterTypeError
        If the file cannot be read or holds invalid parameters.

    Examples
    --------
    >>> from bikecore.parameters import load
    >>> load("benchmark").values["w"]
    1.02
    """
    if isinstance(bike, ParameterSet):
        return bike
    path = _as_path(bike)
    if isinstance(bike, str):
        loader = SHIPPED.get(bike) or SHIPPED.get(bike.lower())
        if loader is not None:
            return loader()
    if path.exists():
        return read_parameter_file(path)
    shown = str(bike)
    hint = _suggest(shown, tuple(SHIPPED)) if isinstance(bike, str) else ""
    raise ParameterError(
        f"bicycle {shown!r}{hint} is neither a shipped bicycle nor an "
        f"existing file: shipped bicycles are {', '.join(SHIPPED)}; or give "
        f"the path of a .toml, .txt or .yml parameter file")
