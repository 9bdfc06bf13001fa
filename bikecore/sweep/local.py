"""Running a sweep's chunks on the local cores.

:func:`local_workers` chooses how many threads: as many as asked, or by
default one for a sweep of fewer than :data:`POOL_THRESHOLD` points and one
per core for a larger one. :func:`run_local` computes the pending chunks in
this thread (one worker) or in a pool of threads, at most two chunks in
flight per worker, and hands each finished chunk to ``store`` as it comes.
Threads share the loaded library and start at once; the compiled critical
speeds run with the GIL released (:mod:`bikecore.compiled`), and so do
NumPy's loops over the chunk's arrays, so the threads compute on all cores.
On an interruption or an error the chunks already finished are stored
before it is raised, so a rerun resumes from them.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator
from concurrent.futures import FIRST_COMPLETED, Executor, Future, ThreadPoolExecutor, wait
from typing import Any

from numpy.typing import NDArray

from bikecore.sweep.chunk import compute_chunk
from bikecore.sweep.plan import SweepPlan

#: ``store(index, arrays)``: keep a finished chunk.
Store = Callable[[int, dict[str, NDArray]], None]
#: ``hook(index)``: called once a chunk has been stored.
Hook = Callable[[int], None]

#: Points below which the default (``workers=None``) computes in this thread:
#: there a second thread saves less than it costs. Measured on 2 cores with
#: ``python -m benchmarks.sweep --scaling`` (see docs/sweeps.md).
POOL_THRESHOLD = 100_000


def local_workers(workers: int | None, pending: int, points: int | None = None) -> int:
    """The number of local threads to compute ``pending`` chunks on.

    ``workers`` as given, at most ``pending``. None chooses by work size:
    one thread if the pending chunks hold fewer than :data:`POOL_THRESHOLD`
    ``points`` (when given), otherwise one per core, at most ``pending``.
    """
    if workers is None:
        if points is not None and points < POOL_THRESHOLD:
            return 1
        try:
            cores = len(os.sched_getaffinity(0))
        except AttributeError:  # not on Linux
            cores = os.cpu_count() or 1
        workers = cores
    return max(1, min(workers, pending))


def _submit(pool: Executor, plan: SweepPlan, todo: Iterator[int],
            running: dict[Future[Any], int], most: int) -> None:
    """Submit chunks from ``todo`` until ``most`` are running."""
    while len(running) < most:
        k = next(todo, None)
        if k is None:
            return
        running[pool.submit(compute_chunk, plan, k)] = k


def _drain(pool: Executor, plan: SweepPlan, todo: Iterator[int],
           running: dict[Future[Any], int], store: Store, hook: Hook) -> None:
    """Store chunks as they finish, submitting one from ``todo`` for each."""
    while running:
        done, _ = wait(running, return_when=FIRST_COMPLETED)
        for fut in sorted(done, key=lambda f: running[f]):
            k = running.pop(fut)
            store(k, fut.result())
            hook(k)
            _submit(pool, plan, todo, running, len(running) + 1)


def _run_pool(plan: SweepPlan, pending: list[int], workers: int, store: Store,
              hook: Hook) -> None:
    running: dict[Future[Any], int] = {}
    with ThreadPoolExecutor(workers, thread_name_prefix="bikecore-sweep") as pool:
        try:
            todo = iter(pending)
            _submit(pool, plan, todo, running, 2 * workers)
            _drain(pool, plan, todo, running, store, hook)
        except BaseException:
            # Keep what has been computed already, then stop.
            for fut, k in running.items():
                if fut.done() and not fut.cancelled() and fut.exception() is None:
                    store(k, fut.result())
            pool.shutdown(wait=False, cancel_futures=True)
            raise


def run_local(plan: SweepPlan, pending: list[int], workers: int, store: Store,
              hook: Hook) -> None:
    """Compute chunks ``pending`` of ``plan`` on ``workers`` local threads.

    ``workers`` 1 computes in this thread. Each finished chunk is passed to
    ``store(index, arrays)``, then ``hook(index)`` is called.
    """
    if workers <= 1:
        for k in pending:
            store(k, compute_chunk(plan, k))
            hook(k)
        return
    _run_pool(plan, pending, workers, store, hook)

