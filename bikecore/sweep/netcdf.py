"""A NetCDF-3 (64-bit offset) writer for fixed-size variables, filled piecewise.

The format is Unidata's "NetCDF Classic and 64-bit Offset Format" (version
2 of the classic format, whose file starts with the bytes ``CDF`` and 2): a header of dimensions,
global attributes and variables, each variable's data one contiguous
big-endian block in C order. :class:`NetCDF3` writes the header first and
then any run of flat indices of a variable with one seek and one write, so
a file larger than memory is written chunk by chunk. Only what a sweep
needs is supported: byte, int and double variables and attributes, text
attributes, no record dimension. The bytes depend only on what is written.
"""

from __future__ import annotations

import dataclasses
import math
import struct
from collections.abc import Mapping, Sequence
from typing import Any, BinaryIO

import numpy as np

#: NetCDF type codes.
NC_BYTE, NC_CHAR, NC_INT, NC_DOUBLE = 1, 2, 4, 6
_NC_DTYPES: dict[int, np.dtype[Any]] = {
    NC_BYTE: np.dtype(">i1"), NC_INT: np.dtype(">i4"), NC_DOUBLE: np.dtype(">f8")}


def _pad4(raw: bytes) -> bytes:
    return raw + b"\0" * (-len(raw) % 4)


def _nc_name(name: str) -> bytes:
    raw = name.encode("utf-8")
    return struct.pack(">i", len(raw)) + _pad4(raw)


def _nc_attr(name: str, value: Any) -> bytes:
    if isinstance(value, str):
        raw = value.encode("utf-8")
        return _nc_name(name) + struct.pack(">ii", NC_CHAR, len(raw)) + _pad4(raw)
    arr = np.atleast_1d(np.asarray(value))
    if arr.dtype == np.int8:
        kind = NC_BYTE
    elif arr.dtype.kind in "iu":
        kind = NC_INT
    elif arr.dtype.kind == "f":
        kind = NC_DOUBLE
    else:
        raise TypeError(f"attribute {name}: cannot write {value!r}")
    raw = arr.astype(_NC_DTYPES[kind]).tobytes()
    return _nc_name(name) + struct.pack(">ii", kind, arr.size) + _pad4(raw)


def _nc_attrs(attrs: Mapping[str, Any]) -> bytes:
    if not attrs:
        return b"\0" * 8
    return (struct.pack(">ii", 0x0C, len(attrs))
            + b"".join(_nc_attr(k, v) for k, v in attrs.items()))


@dataclasses.dataclass
class NcVar:
    """One variable: its name, dimensions, type code and attributes."""

    name: str
    dims: tuple[str, ...]
    kind: int  #: NC_BYTE, NC_INT or NC_DOUBLE
    attrs: dict[str, Any]
    begin: int = 0  #: offset of its data in the file, set by :class:`NetCDF3`


class NetCDF3:
    """A NetCDF-3 64-bit offset file with fixed-size variables, filled piecewise.

    The header is written first; each variable's data is a contiguous block
    in C order, so a run of flat indices is one seek and one write.
    """

    def __init__(self, handle: BinaryIO, dims: Mapping[str, int],
                 attrs: Mapping[str, Any], variables: Sequence[NcVar]) -> None:
        self.handle, self.dims = handle, dict(dims)
        self.attrs = dict(attrs)
        self.vars = {v.name: v for v in variables}
        offset = len(self._header())
        for v in variables:
            v.begin = offset
            offset += self._vsize(v)
        handle.write(self._header())
        handle.truncate(offset)

    def _header(self) -> bytes:
        dim_ids = {d: i for i, d in enumerate(self.dims)}
        dim_list = (struct.pack(">ii", 0x0A, len(self.dims))
                    + b"".join(_nc_name(d) + struct.pack(">i", n)
                               for d, n in self.dims.items()))
        var_list = struct.pack(">ii", 0x0B, len(self.vars)) + b"".join(
            _nc_name(v.name) + struct.pack(">i", len(v.dims))
            + b"".join(struct.pack(">i", dim_ids[d]) for d in v.dims)
            + _nc_attrs(v.attrs)
            + struct.pack(">iIq", v.kind, self._vsize(v), v.begin)
            for v in self.vars.values())
        return (b"CDF\x02" + struct.pack(">i", 0) + dim_list
                + _nc_attrs(self.attrs) + var_list)

    def _vsize(self, v: NcVar) -> int:
        n = math.prod(self.dims[d] for d in v.dims) * _NC_DTYPES[v.kind].itemsize
        return n + (-n % 4)

    def write(self, name: str, first: int, values: Any) -> None:
        """Write ``values`` at flat index ``first`` of variable ``name``."""
        v = self.vars[name]
        dtype = _NC_DTYPES[v.kind]
        self.handle.seek(v.begin + first * dtype.itemsize)
        self.handle.write(np.ascontiguousarray(values, dtype=dtype).tobytes())

