"""Long work run from the page: each run in a process of its own, limited in time, cancellable.

A design study has no bound on how long it runs, so the page never solves
one while a request waits. :class:`Jobs` starts the work in a child process (forked from
a server that has bikecore imported), gives the page a key to ask about it,
and answers at once: still running (for how long), done (with its result),
failed (the library's message), cancelled, or stopped at its time limit; what
became of a run is told again when asked again (the page may ask twice). A
run past :data:`MAX_SECONDS` is ended; at most :data:`MAX_RUNNING` run at
once on the whole server. A key from the browser is only looked up, never
trusted: an unknown one is answered as such.
"""

from __future__ import annotations

import multiprocessing
import secrets
import threading
import time
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from bikecore.errors import BikecoreError, ParameterError

#: The longest a run from the page may take, seconds.
MAX_SECONDS = 60.0
#: How many runs the server runs at once.
MAX_RUNNING = 2
#: How many finished runs are remembered.
KEPT = 16


@dataclass(frozen=True)
class Outcome:
    """What became of a run.

    ``state`` is one of running, done, failed, cancelled, timed out, unknown;
    ``value`` its result where done; ``message`` what the page says.
    """

    state: str
    value: Any = None
    message: str = ""
    seconds: float = 0.0


def _child(work: Callable[[Any], Any], arg: Any, conn: Any) -> None:
    """Run ``work(arg)`` and send back ("done", result) or ("failed", message)."""
    try:
        conn.send(("done", work(arg)))
    except BikecoreError as err:
        conn.send(("failed", str(err)))
    except Exception as err:  # noqa: BLE001 - the child's last word to the page
        conn.send(("failed", f"the run stopped: {type(err).__name__}: {err}"))
    finally:
        conn.close()


@dataclass
class _Run:
    process: Any
    conn: Any
    started: float


class Jobs:
    """Runs of ``work`` (a module-level function, so that a child can import it).

    ``seconds`` is the time limit of a run, ``running`` how many may run at once.
    """

    def __init__(self, work: Callable[[Any], Any], seconds: float = MAX_SECONDS,
                 running: int = MAX_RUNNING) -> None:
        self.work, self.seconds, self.running = work, seconds, running
        self._runs: dict[str, _Run] = {}
        self._told: OrderedDict[str, Outcome] = OrderedDict()
        self._lock = threading.Lock()
        self._context = multiprocessing.get_context("forkserver")
        self._context.set_forkserver_preload([work.__module__])

    def start(self, arg: Any) -> str:
        """Start ``work(arg)``; return the run's key.

        Raises
        ------
        ParameterError
            If :attr:`running` runs are running already.
        """
        with self._lock:
            now = time.monotonic()  # a run past its time is ended here too: its page may be gone
            for late in [k for k, r in self._runs.items() if now - r.started > self.seconds]:
                self._time_out(late, now - self._runs[late].started)
            busy = sum(r.process.is_alive() for r in self._runs.values())
            if busy >= self.running:
                raise ParameterError(f"the server is running {busy} studies already, the "
                                     f"most it runs at once: try again when one is done")
            ours, theirs = self._context.Pipe(duplex=False)
            process = self._context.Process(target=_child, args=(self.work, arg, theirs),
                                            daemon=True)
            process.start()
            theirs.close()
            key = secrets.token_urlsafe(16)
            self._runs[key] = _Run(process, ours, time.monotonic())
            return key

    def poll(self, key: Any) -> Outcome:
        """What became of run ``key``."""
        with self._lock:
            return self._known(key) or self._poll(key)

    def _known(self, key: Any) -> Outcome | None:
        if not isinstance(key, str):
            return _UNKNOWN
        return None if key in self._runs else self._told.get(key, _UNKNOWN)

    def _poll(self, key: str) -> Outcome:
        run = self._runs[key]
        elapsed = time.monotonic() - run.started
        if run.conn.poll():
            state, value = self._finish(key)
            return self._tell(key, Outcome(state, value if state == "done" else None,
                                           "" if state == "done" else str(value), elapsed))
        if not run.process.is_alive():
            self._end(key)
            return self._tell(key, Outcome("failed", message=f"the run ended without a "
                                           f"result (exit status {run.process.exitcode})",
                                           seconds=elapsed))
        if elapsed > self.seconds:
            return self._time_out(key, elapsed)
        return Outcome("running", seconds=elapsed)

    def _time_out(self, key: str, elapsed: float) -> Outcome:
        self._end(key)
        return self._tell(key, Outcome("timed out", message=f"stopped after "
                                       f"{self.seconds:g} s, the longest a study runs "
                                       f"from the page", seconds=elapsed))

    def _tell(self, key: str, outcome: Outcome) -> Outcome:
        self._told[key] = outcome
        while len(self._told) > KEPT:
            self._told.popitem(last=False)
        return outcome

    def cancel(self, key: Any) -> Outcome:
        """End run ``key`` (if it is running)."""
        with self._lock:
            known = self._known(key)
            if known is not None:
                return known
            started = self._runs[key].started
            self._end(key)
            return self._tell(key, Outcome("cancelled", message="cancelled",
                                           seconds=time.monotonic() - started))

    def close(self) -> None:
        """End every run."""
        with self._lock:
            for key in list(self._runs):
                self._end(key)

    def _finish(self, key: str) -> tuple[str, Any]:
        run = self._runs.pop(key)
        try:
            state, value = run.conn.recv()
        except (EOFError, OSError):
            state, value = "failed", "the run ended without a result"
        run.conn.close()
        run.process.join(timeout=5)
        return state, value

    def _end(self, key: str) -> None:
        run = self._runs.pop(key)
        if run.process.is_alive():
            run.process.kill()
        run.process.join(timeout=5)
        run.conn.close()


_UNKNOWN = Outcome("unknown", message="no study is running for this page")

