"""Writing a parameter set as BicycleParameters' benchmark text, ``<Bike>Benchmark.txt``.

:func:`format_bicycleparameters_txt` gives the text, one ``name = value``
or ``name = value+/-sigma`` line per parameter (floats written with
``repr``, the shortest decimal that reads back as the same double), then
the extras; :func:`write_bicycleparameters_txt` writes it atomically. Both
:func:`~bikecore.parameters.read_bicycleparameters_txt` and
BicycleParameters' own ``io.load_parameter_text_file`` read it.
"""

from __future__ import annotations

from pathlib import Path

from bikecore.output import write_text_atomic
from bikecore.parameters.facts import PARAMETERS
from bikecore.parameters.parameter_set import ParameterSet
from bikecore.parameters.source import PathLike, as_path
from bikecore.parameters.writer_checks import check_set


def _comment(text: str) -> str:
    """``text`` on one line, any character UTF-8 cannot hold escaped."""
    line = " ".join(text.split())
    return line.encode("utf-8", "backslashreplace").decode("utf-8")


def format_bicycleparameters_txt(pset: ParameterSet) -> str:
    """Return ``pset`` as BicycleParameters' benchmark text.

    The name and source go into comment lines at the top (the reader takes
    the name from the file's stem); every other line is ``name = value``, or
    ``name = value+/-sigma`` for a parameter with an uncertainty, the 26
    parameters in :data:`bikecore.PARAMETERS` order, then the extras. There
    are no blank lines: BicycleParameters' reader does not skip them.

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
    """
    check_set(pset)
    lines = [f"# {_comment(pset.name) or 'bicycle'}: benchmark parameters of Meijaard "
             f"et al. (2007), doi:10.1098/rspa.2007.1857, SI units and radians",
             f"# source: {_comment(pset.source)}"]
    for n in PARAMETERS:
        sd = pset.uncertainties.get(n)
        value = repr(float(pset.values[n]))
        lines.append(f"{n} = {value}" if sd is None else f"{n} = {value}+/-{float(sd)!r}")
    lines += [f"{n} = {float(v)!r}" for n, v in pset.extras.items()]
    return "\n".join(lines) + "\n"


def write_bicycleparameters_txt(pset: ParameterSet, path: PathLike, force: bool = False
                                ) -> Path:
    """Write ``pset`` to ``path`` as BicycleParameters' benchmark text, atomically.

    Parameters
    ----------
    pset : ParameterSet
    path : str or os.PathLike
        The file to write; name it ``<Bike>Benchmark.txt`` for BicycleParameters.
    force : bool, optional
        Overwrite ``path`` if it exists. Default False.

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    ParameterTypeError
        If ``pset`` is not a ParameterSet.
    OutputExistsError, OutputError
        As :func:`bikecore.output.write_atomic`.
    """
    return write_text_atomic(as_path(path), format_bicycleparameters_txt(pset), force)


__all__ = ["format_bicycleparameters_txt", "write_bicycleparameters_txt"]
