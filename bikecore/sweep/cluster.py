"""Running a sweep's chunks on a Dask distributed cluster.

:func:`connected` opens the client (before the sweep writes anything, so
that a scheduler it cannot reach leaves no trace); :func:`run_distributed`
sends it the same chunks that a local run computes,
``client.map(compute_chunk, ...)``, and stores each as it comes back; the
calling process writes the parts and the file, so the workers need bikecore
installed but no shared file system. The results are those of a local run:
the same function on the same chunks.
"""

from __future__ import annotations

import contextlib
import uuid
from collections.abc import Iterator
from typing import Any

from bikecore.errors import BikecoreError, ParameterError
from bikecore.sweep.chunk import compute_chunk
from bikecore.sweep.local import Hook, Store
from bikecore.sweep.plan import SweepPlan

#: What a scheduler address looks like, for the messages.
_ADDRESS = "give an address such as tcp://HOST:8786"


def _check_address(address: str) -> None:
    """Refuse an address Dask cannot parse, before a client is made for it.

    (A client made for such an address fails inside Dask and prints a
    traceback as the program exits.)
    """
    from distributed.comm.addressing import (  # Dask: only for a cluster's sweep
        get_address_host_port,
        parse_address,
    )

    try:
        scheme, _ = parse_address(address)
        if scheme in ("tcp", "tls"):
            _, port = get_address_host_port(address)
            if not 0 < port < 65536:
                raise ValueError(f"port {port} is not between 1 and 65535")
    except ValueError as err:
        raise ParameterError(
            f"Dask scheduler address {address!r} is not valid "
            f"({' '.join(str(err).split())}): {_ADDRESS}",
            parameter="scheduler") from None


def _connect(scheduler: Any) -> tuple[Any, bool]:
    """A client for ``scheduler`` (an address or a client); True if it is ours."""
    from distributed import Client  # Dask: only for a cluster's sweep

    if isinstance(scheduler, Client):
        return scheduler, False
    address = str(scheduler)
    _check_address(address)
    try:
        return Client(address, set_as_default=False), True
    except (OSError, TimeoutError, ValueError) as err:
        raise BikecoreError(
            f"cannot connect to the Dask scheduler at {address!r}: "
            f"{' '.join(str(err).split()) or type(err).__name__} (is it running? the "
            f"wait is Dask's distributed.comm.timeouts.connect)") from None


@contextlib.contextmanager
def connected(scheduler: Any) -> Iterator[Any]:
    """A client of ``scheduler`` for the block; None if ``scheduler`` is None.

    ``scheduler`` is an address (``tcp://host:8786``) or a
    ``distributed.Client``; a client opened here is closed at the end.
    Raises ParameterError for an address that is not one, BikecoreError if
    the scheduler cannot be reached.
    """
    if scheduler is None:
        yield None
        return
    client, own = _connect(scheduler)
    try:
        yield client
    finally:
        if own:
            client.close()


def run_distributed(plan: SweepPlan, pending: list[int], client: Any,
                    store: Store, hook: Hook) -> None:
    """Compute chunks ``pending`` of ``plan`` on the Dask cluster of ``client``.

    ``client`` is a ``distributed.Client`` (see :func:`connected`). Each
    finished chunk is passed to ``store(index, arrays)``, then
    ``hook(index)`` is called.
    """
    from distributed import as_completed  # Dask: only for a cluster's sweep

    tag = uuid.uuid4().hex[:8]
    keys = [f"bikecore-sweep-{tag}-chunk-{k:06d}" for k in pending]
    index = dict(zip(keys, pending))
    futures = client.map(compute_chunk, [plan] * len(pending), pending,
                         key=keys, pure=False)
    try:
        for fut, result in as_completed(futures, loop=client.loop, with_results=True):
            k = index[fut.key]
            store(k, result)
            fut.release()
            hook(k)
    except BaseException:
        client.cancel(futures)
        raise

