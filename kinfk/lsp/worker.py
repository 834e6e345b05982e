"""The process that checks buffers (:func:`.buffer_check.check_buffer`), and the server's handle on it.

One process, started with ``spawn`` (no copy of the server's threads or state) and kept warm
between checks, so a check pays no start-up. A check that runs past its time is stopped by
killing the process (xacro runs under a process-wide lock and cannot be interrupted from
inside), and the next check starts a new one; so is a check that a newer edit of the same buffer
makes pointless (:meth:`Worker.cancel`).
"""

from __future__ import annotations

import contextlib
import multiprocessing
import threading
import time
from multiprocessing.connection import Connection
from multiprocessing.process import BaseProcess

from ..catalogue import finding
from ..errors import Finding, Location
from .buffer_check import Outcome, check_buffer, over_budget

GRACE_S = 0.5  # past the check's own deadline, before the process is killed (an expansion stops itself at it)
START_S = 60.0  # at most, for a new process to be ready (past it, the check's own time runs)
POLL_S = 0.01  # how often a waiting check looks whether it was cancelled


class Worker:
    """Runs one check at a time in a child process; thread-safe (checks queue on a lock)."""

    def __init__(self) -> None:
        self._context = multiprocessing.get_context("spawn")
        self._process: BaseProcess | None = None
        self._connection: Connection | None = None
        self._lock = threading.Lock()
        self._cancelled = threading.Event()

    def check(self, path: str, data: bytes, seconds: float) -> Outcome | None:
        """The outcome of checking ``data`` as the file ``path`` within ``seconds`` (a
        ``check-budget`` finding when it took longer); None when :meth:`cancel` stopped it."""
        with self._lock:
            self._cancelled.clear()
            connection = self._ready()
            connection.send((path, data, seconds))
            end = time.monotonic() + seconds + GRACE_S
            while not connection.poll(POLL_S):
                process = self._process
                if self._cancelled.is_set():
                    self.stop()
                    return None
                if time.monotonic() > end:
                    self.stop()
                    return Outcome((over_budget(path, seconds),))
                if process is None or not process.is_alive():
                    self.stop()
                    return Outcome((_crashed(path),))
            try:
                outcome: Outcome = connection.recv()
            except (EOFError, OSError):
                self.stop()
                return Outcome((_crashed(path),))
            return outcome

    def cancel(self) -> None:
        """Stop the check under way, if any (its :meth:`check` returns None)."""
        self._cancelled.set()

    def stop(self) -> None:
        """Kill the process (a new one starts at the next check)."""
        process, connection = self._process, self._connection
        self._process = self._connection = None
        if connection is not None:
            connection.close()
        if process is not None:
            process.kill()
            process.join(5)

    def _ready(self) -> Connection:
        if self._process is not None and self._connection is not None and self._process.is_alive():
            return self._connection
        self.stop()
        mine, theirs = self._context.Pipe()
        process = self._context.Process(target=serve, args=(theirs,), name="kinfk-lsp-worker", daemon=True)
        process.start()
        theirs.close()
        self._process, self._connection = process, mine
        # Its start (an interpreter, numpy, lxml, xacro) is not the buffer's time: the check's
        # clock starts once it says it is ready.
        with contextlib.suppress(EOFError, OSError):  # one that died starting is found by check's loop
            if mine.poll(START_S):
                mine.recv()
        return mine


def serve(connection: Connection) -> None:
    """The worker's loop: ``(path, data, seconds)`` in, :class:`Outcome` out, until the pipe closes."""
    try:
        import xacro  # noqa: F401  # loaded once here, not at the first xacro buffer
    except ImportError:  # pragma: no cover - a dependency of kinfk
        pass
    connection.send("ready")
    while True:
        try:
            path, data, seconds = connection.recv()
        except (EOFError, OSError):
            return
        try:
            outcome = check_buffer(path, data, seconds)
        except MemoryError:
            outcome = Outcome((over_budget(path, seconds),))
        try:
            connection.send(outcome)
        except OSError:  # the server is gone
            return


def _crashed(path: str) -> Finding:
    """The finding of a buffer whose check ended the worker (say, the system's memory limit)."""
    return finding("check-budget", Location(path, 0, ""), "not checked: the language server's checker stopped while checking it")
