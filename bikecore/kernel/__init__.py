"""The compiler kernel: C handed to it is compiled, cached and called.

It imports nothing from the rest of bikecore. :mod:`~bikecore.kernel.csource`
writes CasADi SX functions as straight-line C (it needs CasADi, so it is
not imported here); :mod:`~bikecore.kernel.build` finds the compiler and
compiles; :mod:`~bikecore.kernel.binding` is the way from Python into the
batch loops; :mod:`~bikecore.kernel.cache` is the private folder of
compiled libraries and the record of what this user compiled in it;
:func:`library` (:mod:`~bikecore.kernel.shared_library`) puts them together:
handed C sources and the names of their batch loops, it returns a
:class:`Library`, or None without a compiler.
"""

from bikecore.kernel.shared_library import Library, library

__all__ = ["Library", "library"]
