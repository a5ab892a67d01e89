"""Worker threads in this process: the executor of a sweep's points on one machine.

A sweep point spends most of its time in numba drivers compiled ``nogil=True``
(``cfdyn.models.contract``), so threads of one process run points side by side on every core
the way worker processes would, without what a process costs before its first point: its
start, the import of cfdyn, scipy and numba, and the load of the kernels from the cache (1.5 to
2 s a worker here, and with two workers on two cores they cannot hide behind each other).
The kernels are loaded once, by this process; the coefficient tables and gear scales it caches
are shared by every thread.

The threads are daemons: an interrupted campaign does not wait for the points in flight (their
results are dropped and computed again on resume), and the interpreter's exit does not join
them.  Points are pure functions of their inputs (``point.py``), so the results are those of
the serial executor bit for bit, whichever thread ran a point.

Implements the executor contract of ``runner.py``: ``submit``, ``shutdown``, ``terminate``.
"""

from __future__ import annotations

import concurrent.futures as cf
import queue
import threading

_STOP = None


class ThreadExecutor:
    """``workers`` daemon threads taking tasks in the order submitted."""

    points_per_task = 8  # as the pool: the runner journals (one fsync) a task at a time

    def __init__(self, workers: int):
        self._tasks: queue.SimpleQueue = queue.SimpleQueue()
        self._threads = [threading.Thread(target=self._work, name=f"cfdyn-worker-{k}",
                                          daemon=True) for k in range(workers)]
        for thread in self._threads:
            thread.start()

    def submit(self, fn, *args, key=None) -> cf.Future:
        future: cf.Future = cf.Future()
        self._tasks.put((future, fn, args))
        return future

    def _work(self) -> None:
        while True:
            task = self._tasks.get()
            if task is _STOP:
                return
            future, fn, args = task
            if not future.set_running_or_notify_cancel():
                continue
            try:
                future.set_result(fn(*args))
            except BaseException as exc:  # the runner surfaces it with the point
                future.set_exception(exc)

    def _stop_threads(self) -> None:
        for _ in self._threads:
            self._tasks.put(_STOP)

    def shutdown(self) -> None:
        """Finish the tasks submitted, then end the threads."""
        self._stop_threads()
        for thread in self._threads:
            thread.join()

    def terminate(self) -> None:
        """Stop at once (an interrupt): cancel every task not started; the points in flight
        finish on their own, unheard (their threads are daemons, so nothing waits for them)."""
        while True:
            try:
                task = self._tasks.get_nowait()
            except queue.Empty:
                break
            if task is not _STOP:
                task[0].cancel()
        self._stop_threads()
