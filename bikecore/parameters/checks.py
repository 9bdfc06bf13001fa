"""Single input values: is it a finite real number, and how to name it in a message.

Every reader and check of :mod:`bikecore.parameters` asks one question of a
value before it uses it: is it a real number (not a ``bool``, a string or
``None``), and is it finite? :func:`real` and :func:`finite_real` answer it,
the latter raising the package's errors with the value shown safely
(:func:`show`: short, and the same on every numpy version). :func:`suggest`
finds the closest known name for a misspelt one.
"""

from __future__ import annotations

import difflib
import math
import numbers
import reprlib
from typing import Any, cast

import numpy as np
from numpy.typing import NDArray

from bikecore.errors import ParameterError, ParameterTypeError

_repr = reprlib.Repr()
_repr.maxstring = 60
_repr.maxother = 60
_repr.maxlist = _repr.maxtuple = _repr.maxdict = _repr.maxset = 4
_repr.maxlevel = 2


def show(value: Any) -> str:
    """Return a short, safe representation of any value for a message.

    Examples
    --------
    >>> show(2 ** 200), show("x" * 100)[:12]
    ('<integer of 201 bits>', "'xxxxxxxxxxx")
    """
    if isinstance(value, int) and not isinstance(value, bool):
        if value.bit_length() > 128:
            return f"<integer of {value.bit_length()} bits>"
        return repr(value)
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, np.generic):  # the same on every numpy version
        item = value.item()  # a longdouble stays one: shown by its str
        return str(value) if type(item) is type(value) else show(item)
    try:
        return _repr.repr(value)
    except Exception:  # noqa: BLE001 - a repr that fails must not hide the error
        return f"<{type(value).__name__}>"


def suggest(name: str, candidates: tuple[str, ...]) -> str:
    """Return `` (did you mean 'x'?)`` for the closest candidate, or ``""``.

    Examples
    --------
    >>> suggest("ibxx", ("IBxx", "IByy")), suggest("q", ("IBxx",))
    (" (did you mean 'IBxx'?)", '')
    """
    lowered = {c.lower(): c for c in candidates}
    if name.lower() in lowered:
        return f" (did you mean {lowered[name.lower()]!r}?)"
    close = difflib.get_close_matches(name, candidates, n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


def real(value: Any) -> float | None:
    """Return ``value`` as a float if it is a real number, else None.

    Booleans are not numbers here. An integer too large for a float becomes
    plus or minus infinity, so that the caller's finiteness check names it.

    Examples
    --------
    >>> real(3), real(True), real("1"), real(10 ** 400)
    (3.0, None, None, inf)
    """
    if not isinstance(value, numbers.Real) or isinstance(value, (bool, np.bool_)):
        return None
    try:
        return float(value)
    except OverflowError:
        return math.inf if cast(Any, value) > 0 else -math.inf


def beyond_double(value: Any) -> bool:
    """Whether the real number ``value`` is finite but too large for a float.

    Examples
    --------
    >>> beyond_double(10 ** 400), beyond_double(1e308), beyond_double(math.inf)
    (True, False, False)
    """
    try:
        x = float(value)
    except OverflowError:  # an integer or fraction beyond 2**1024
        return True
    try:
        return math.isinf(x) and bool(np.isfinite(value))  # a longdouble such as 1e400
    except TypeError:
        return False


_DOUBLE_MAX = float(np.finfo(np.float64).max)


def overflow(what: str, value: Any, unit: str = "", *, parameter: str | None = None,
             section: str | None = None) -> ParameterError:
    """The error for a number beyond double precision (:func:`beyond_double`).

    Examples
    --------
    >>> str(overflow("parameter c", 10 ** 400, "m"))[:55]
    'parameter c = <integer of 1329 bits> is beyond double p'
    """
    suffix = f" ({unit})" if unit else ""
    return ParameterError(
        f"{what} = {show(value)} is beyond double precision: it must be a finite number "
        f"within +-{_DOUBLE_MAX:.4g}{suffix}", parameter=parameter, section=section)


def finite_real(value: Any, what: str, unit: str = "", *, unit_if_infinite: bool = False,
                parameter: str | None = None, section: str | None = None) -> float:
    """Return ``value`` as a float, or raise if it is not a finite real number.

    Parameters
    ----------
    value : object
        The value to check.
    what : str
        How messages name it, e.g. ``"parameter mB"``.
    unit : str, optional
        Its unit, added in parentheses to the message for a non-number (and,
        with ``unit_if_infinite``, for a non-finite number).
    unit_if_infinite : bool, optional
        Name the unit in the message for NaN and infinity too.
    parameter, section : str, optional
        Carried by the error (see :class:`~bikecore.errors.BikecoreError`).

    Raises
    ------
    ParameterTypeError
        If ``value`` is not a real number (``bool``, ``str``, ``None``, ...).
    ParameterError
        If it is NaN or infinite.

    Examples
    --------
    >>> finite_real(2, "parameter mB", "kg")
    2.0
    >>> finite_real("2", "parameter mB", "kg")
    Traceback (most recent call last):
    ...
    bikecore.errors.ParameterTypeError: parameter mB = '2' is a str: it must be a real number (kg)
    """
    suffix = f" ({unit})" if unit else ""
    x = real(value)
    if x is None:
        raise ParameterTypeError(
            f"{what} = {show(value)} is a {type(value).__name__}: it must be a "
            f"real number{suffix}", parameter=parameter, section=section)
    if not math.isfinite(x):
        if beyond_double(value):
            raise overflow(what, value, unit, parameter=parameter, section=section)
        raise ParameterError(
            f"{what} = {x!r}: it must be a finite number"
            f"{suffix if unit_if_infinite else ''}", parameter=parameter, section=section)
    return x


def real_array(x: Any, what: str, allowed: str) -> NDArray[np.float64]:
    """``x`` as a new float64 array, refused unless it holds real numbers.

    A float or integer dtype, or a sequence NumPy makes one; complex,
    boolean, string, object and masked arrays raise ParameterTypeError
    naming ``what``, the dtype or type, and ``allowed``; a longdouble
    value beyond double precision raises ParameterError.
    """
    if isinstance(x, np.ma.MaskedArray):
        raise ParameterTypeError(
            f"{what} is a masked array (numpy.ma.MaskedArray): masks are not kept; "
            f"give a plain array of {allowed} (fill or drop the masked values first)")
    try:
        arr = np.asarray(x)
    except (TypeError, ValueError) as err:  # ragged nested sequences
        raise ParameterTypeError(f"{what} is not an array of real numbers ({err}): "
                                 f"give {allowed}") from err
    if arr.dtype.kind not in "fiu":
        kind = "" if isinstance(x, np.ndarray) else f" (a {type(x).__name__})"
        raise ParameterTypeError(
            f"{what}{kind} has dtype {arr.dtype} ({_KINDS.get(arr.dtype.kind, 'other values')}), "
            f"not real numbers: give {allowed} as a float or integer array")
    with np.errstate(over="ignore"):
        vec = np.array(arr, dtype=np.float64)
    if arr.dtype.itemsize > 8 and arr.dtype.kind == "f":  # longdouble
        lost = np.isinf(vec) & np.isfinite(arr)
        if lost.any():
            index = tuple(int(i) for i in np.argwhere(lost)[0])
            raise overflow(f"{what} entry {index if len(index) > 1 else index[0]}",
                                  arr[index])
    return vec


# What the refused dtypes' kinds are, in messages.
_KINDS = {"c": "complex numbers", "b": "booleans", "O": "Python objects",
          "U": "strings", "S": "bytes", "M": "dates", "m": "time spans", "V": "records"}


__all__ = ["beyond_double", "finite_real", "overflow", "real", "show", "suggest"]
