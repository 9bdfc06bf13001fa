"""Many bicycles in one batch: load them all, evaluate them at once, report each.

The commands on bicycles take any number of them (``bikecore speeds F1 ...
F2000 --json``). :func:`run_batched` loads the bicycles in the order given,
stops at the first that cannot be loaded, evaluates the loaded ones in one
call on their stacked parameter vectors (shape (n, 26)), and reports them one
by one in order. The error of a bicycle that could not be loaded is raised
after the bicycles before it have been reported, and an evaluation that
fails for the batch is repeated one bicycle at a time, as it was before
there were batches, so the outputs and the one error line come in the same
order and words as when every bicycle was loaded and evaluated on its own.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bikecore.cli.options import load_bike
from bikecore.cli.run import Run
from bikecore.errors import BikecoreError
from bikecore.model import Canonical, Linearized, linearize

#: ``many(vectors)``: results of the (n, 26) parameter array; item ``i`` is bicycle ``i``.
#: ``one(vector)``: the result of one bicycle's (26,) vector.
Evaluate = Callable[[NDArray[np.float64]], Any]
#: ``report(bike, parameter_set, result)``: print one bicycle's result.
Report = Callable[[str, Any, Any], None]


def load_all(bikes: Sequence[str], run: Run) -> tuple[list[Any], Exception | None]:
    """The parameter sets of ``bikes`` up to the first that fails, and its error."""
    sets = []
    for bike in bikes:
        try:
            sets.append(load_bike(bike, run))
        except Exception as err:  # raised again once the ones before are reported
            return sets, err
    return sets, None


def _results(many: Evaluate, vectors: NDArray[np.float64]) -> Any:
    """``many`` of the whole batch, or None if it fails for some bicycle."""
    try:
        return many(vectors)
    except BikecoreError:
        return None


def _one(one: Callable[[Any], Any], bike: str, pset: Any) -> Any:
    """``one(pset)``; an error names the bicycle it is about."""
    try:
        return one(pset)
    except BikecoreError as err:
        raise type(err)(f"{bike}: {err}", parameter=err.parameter,
                        section=err.section) from err


def run_batched(bikes: Sequence[str], many: Evaluate, one: Callable[[Any], Any],
                report: Report, run: Run) -> None:
    """Load ``bikes``, evaluate them in one batch, and ``report`` each in order.

    Parameters
    ----------
    bikes : sequence of str
        Shipped names or parameter files.
    many : callable
        Takes the stacked parameter vectors, shape (n, 26), and returns
        results whose item ``i`` is bicycle ``i``'s.
    one : callable
        Takes one bicycle's :class:`~bikecore.parameters.ParameterSet` (checked
        with its stated uncertainties, which the vectors do not carry) and
        returns its result, the same as item ``i`` of ``many``'s; used only
        if ``many`` fails.
    report : callable
        ``report(bike, parameter_set, result)`` prints one bicycle.
    run : Run
        The command's output state (``--strict``; its name for warnings).

    Raises
    ------
    Exception
        The error of the first bicycle that cannot be loaded, after the
        bicycles before it have been reported; or the error of the first
        bicycle whose evaluation fails on its own.
    """
    sets, error = load_all(bikes, run)
    if sets:
        vectors = np.stack([s.vector() for s in sets])
        batch = _results(many, vectors)
        for i, (bike, pset) in enumerate(zip(bikes, sets)):
            result = batch[i] if batch is not None else _one(one, bike, pset)
            report(bike, pset, result)
    if error is not None:
        raise error


def linearized_each(vectors: NDArray[np.float64]) -> list[Linearized]:
    """Linearize the (n, 26) ``vectors`` at once; one :class:`Linearized` per bicycle."""
    lin = linearize(vectors)
    return [Linearized(lin.vector[i], Canonical(*(m[i] for m in lin.matrices)))
            for i in range(lin.vector.shape[0])]

