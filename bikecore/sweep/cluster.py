"""Running a sweep's chunks on a Dask distributed cluster.

:func:`run_distributed` sends the same chunks that a local run computes to
a Dask scheduler, ``client.map(compute_chunk, ...)``, and stores each as it
comes back; the calling process writes the parts and the file, so the
workers need bikecore installed but no shared file system. The results are
those of a local run: the same function on the same chunks.
"""

from __future__ import annotations

import uuid
from typing import Any

from bikecore.errors import BikecoreError
from bikecore.sweep.chunk import compute_chunk
from bikecore.sweep.local import Hook, Store
from bikecore.sweep.plan import SweepPlan


def _connect(scheduler: Any) -> tuple[Any, bool]:
    """A client for ``scheduler`` (an address or a client); True if it is ours."""
    from distributed import Client

    if isinstance(scheduler, Client):
        return scheduler, False
    try:
        return Client(str(scheduler), set_as_default=False), True
    except (OSError, TimeoutError, ValueError) as err:
        raise BikecoreError(
            f"cannot connect to the Dask scheduler at {str(scheduler)!r}: "
            f"{type(err).__name__}: {' '.join(str(err).split())}") from None


def run_distributed(plan: SweepPlan, pending: list[int], scheduler: Any,
                    store: Store, hook: Hook) -> None:
    """Compute chunks ``pending`` of ``plan`` on the Dask cluster ``scheduler``.

    ``scheduler`` is an address (``tcp://host:8786``) or a
    ``distributed.Client``. Each finished chunk is passed to
    ``store(index, arrays)``, then ``hook(index)`` is called.
    """
    from distributed import as_completed

    client, own = _connect(scheduler)
    try:
        tag = uuid.uuid4().hex[:8]
        keys = [f"bikecore-sweep-{tag}-chunk-{k:06d}" for k in pending]
        index = dict(zip(keys, pending))
        futures = client.map(compute_chunk, [plan] * len(pending), pending,
                             key=keys, pure=False)
        try:
            for fut, result in as_completed(futures, loop=client.loop,
                                           with_results=True):
                k = index[fut.key]
                store(k, result)
                fut.release()
                hook(k)
        except BaseException:
            client.cancel(futures)
            raise
    finally:
        if own:
            client.close()


__all__ = ["run_distributed"]
