"""Writing a parameter set in bikecore's TOML format.

:func:`format_toml` gives the text (floats written as the shortest decimal
that reads back as the same double, so that
:func:`~bikecore.parameters.read_toml` reads the set back exactly);
:func:`write_toml` writes it atomically through
:func:`bikecore.output.write_atomic`.
"""

from __future__ import annotations

import re
from pathlib import Path

from bikecore.errors import ParameterError, ParameterTypeError
from bikecore.output import write_text_atomic
from bikecore.parameters.checks import show
from bikecore.parameters.facts import PARAMETERS
from bikecore.parameters.parameter_set import ParameterSet
from bikecore.parameters.source import PathLike, as_path


def toml_string(text: str) -> str:
    r"""Return ``text`` as a TOML basic string, safe on one line.

    Quotes and backslashes are escaped, and so is every character that could
    end or hide a line: control characters (U+0000-U+001F, U+007F-U+009F)
    and the line and paragraph separators U+2028, U+2029 (as ``\uXXXX``).
    A name, a source or a key written with it reads back as the same text,
    and cannot start another line, table or key of the file; it is also safe
    inside a comment.

    Raises
    ------
    ParameterError
        If ``text`` holds a lone surrogate (not writable as UTF-8).

    Examples
    --------
    >>> print(toml_string('a "b"\n[solver]'))
    "a \"b\"\u000A[solver]"
    """
    out = ['"']
    for ch in text:
        code = ord(ch)
        if ch in '"\\':
            out.append("\\" + ch)
        elif code < 0x20 or 0x7F <= code <= 0x9F or code in (0x2028, 0x2029):
            out.append(f"\\u{code:04X}")
        elif 0xD800 <= code <= 0xDFFF:
            raise ParameterError(
                f"text {show(text)} has a lone surrogate U+{code:04X}: it "
                f"cannot be written as UTF-8")
        else:
            out.append(ch)
    out.append('"')
    return "".join(out)


def toml_key(key: str) -> str:
    """Return ``key`` as a TOML key: bare if it is ``[A-Za-z0-9_-]+``, else quoted.

    Examples
    --------
    >>> toml_key("short"), toml_key("short.head_angle")
    ('short', '"short.head_angle"')
    """
    return key if re.fullmatch(r"[A-Za-z0-9_-]+", key) else toml_string(key)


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
            f"parameter set {show(pset)} is a {type(pset).__name__}: give a "
            f"bikecore.parameters.ParameterSet")
    lines = [
        "# bikecore parameter set: benchmark parameters of Meijaard et al.",
        "# (2007), doi:10.1098/rspa.2007.1857. SI units and radians; x forward,",
        "# y right, z down, origin at the rear wheel contact point.",
        f"name = {toml_string(pset.name)}",
        f"source = {toml_string(pset.source)}",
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
        lines += [f"{toml_key(n)} = {_toml_float(v)}"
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
        The file written, ``path``.

    Raises
    ------
    ParameterTypeError
        If ``pset`` is not a ParameterSet.
    OutputExistsError, OutputError
        As :func:`bikecore.output.write_atomic`: ``path`` exists and
        ``force`` is false (also a FileExistsError), or the file cannot be
        written (missing folder, permissions, ...).
    """
    return write_text_atomic(as_path(path), format_toml(pset), force)


__all__ = ["format_toml", "toml_key", "toml_string", "write_toml"]
