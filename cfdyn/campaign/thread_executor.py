"""Worker threads in this process: the executor of a sweep's points on one machine.

A sweep point spends most of its time in numba drivers compiled ``nogil=True``
(``cfdyn.models.contract``), so threads of one process run points side by side on every core
the way worker processes would, without what a process costs before its first point: its
start, the import of cfdyn, scipy and numba, and the load of the kernels from the cache (1.5 to
2 s a worker here, and with two workers on two cores they cannot hide behind each other).
The kernels are loaded once, by this process; the coefficient tables and gear scales it caches
are shared by every thread (read only: the kernels write into scratch arrays of their own).

Stopping.  ``terminate`` (an interrupt) and ``shutdown`` cancel every task not started and
ask the running ones to stop after the point they are computing (``stop_requested``, read by
``point.compute_points`` between the points of a task); neither waits for that point (the
threads are daemons, so the interpreter's exit does not join them either), and its result is
dropped, to be computed again on resume.  A stopped executor refuses new tasks, and its
``check`` raises ``ExecutorLost`` (the runner asks it every few seconds while it waits).  The
threads start with SIGINT and SIGTERM blocked, so the system hands both to the main thread,
whose handlers turn them into the runner's interrupt.

Unlike worker processes, the threads share the runner's process: a crash inside a kernel (a
segmentation fault, an abort, the system's out-of-memory kill) ends the command without its
final checkpoint; the journal keeps every point finished before it (``cfdyn campaign resume``).

Points are pure functions of their inputs (``point.py``), so the results are those of the
serial executor bit for bit, whichever thread ran a point.  Implements the executor contract
of ``runner.py``: ``submit``, ``shutdown``, ``terminate``, ``check``, ``points_per_task``.
"""

from __future__ import annotations

import concurrent.futures as cf
import queue
import signal
import threading

from ..errors import ExecutorLost, ParameterError
from ..interrupts import sigint_blocked

_STOP = None
_CURRENT = threading.local()  # the stop event of the executor whose thread this is


def stop_requested() -> bool:
    """Whether the executor running this thread's task has been stopped (False outside one)."""
    event = getattr(_CURRENT, "stop", None)
    return event is not None and event.is_set()


class ThreadExecutor:
    """``workers`` daemon threads taking tasks in the order submitted."""

    points_per_task = 8  # as the pool: the runner journals (one fsync) a task at a time

    def __init__(self, workers: int):
        if not isinstance(workers, int) or workers < 1:
            raise ParameterError(f"parameter 'workers' = {workers!r} is not allowed: allowed "
                                 "is a whole number of threads, at least 1")
        self._tasks: queue.SimpleQueue = queue.SimpleQueue()
        self._stop = threading.Event()
        self._threads = [threading.Thread(target=self._work, name=f"cfdyn-worker-{k}",
                                          daemon=True) for k in range(workers)]
        with sigint_blocked(frozenset({signal.SIGINT, signal.SIGTERM})):
            for thread in self._threads:
                thread.start()

    def submit(self, fn, *args, key=None) -> cf.Future:
        future: cf.Future = cf.Future()
        if self._stop.is_set():
            future.set_exception(self._stopped())
        else:
            self._tasks.put((future, fn, args))
        return future

    def check(self) -> None:
        """Raise ``ExecutorLost`` once the executor is stopped or a thread has ended."""
        if self._stop.is_set():
            raise self._stopped()
        if not all(t.is_alive() for t in self._threads):
            raise ExecutorLost("a worker thread of this process ended unexpectedly")

    @staticmethod
    def _stopped() -> ExecutorLost:
        return ExecutorLost("the worker threads were stopped (an interrupt or a shutdown); "
                            "give the run a new executor")

    def _work(self) -> None:
        _CURRENT.stop = self._stop
        while True:
            task = self._tasks.get()
            if task is _STOP:
                return
            future, fn, args = task
            if self._stop.is_set():
                future.cancel()
            if not future.set_running_or_notify_cancel():
                continue
            try:
                future.set_result(fn(*args))
            except BaseException as exc:  # the runner surfaces it with the point
                future.set_exception(exc)

    def terminate(self) -> None:
        """Stop at once: cancel every task not started, ask the running ones to stop after
        their point, and return without waiting for them."""
        self._stop.set()
        while True:
            try:
                task = self._tasks.get_nowait()
            except queue.Empty:
                break
            if task is not _STOP:
                task[0].cancel()
        for _ in self._threads:
            self._tasks.put(_STOP)

    def shutdown(self) -> None:
        """The end of a run: as ``terminate`` (a run that ends normally leaves nothing
        queued; one that ends with an error should not wait for the rest)."""
        self.terminate()
