"""Interrupts: one mechanism for every command and every API call.

An interrupt is never an answer.  Ctrl-C raises ``KeyboardInterrupt`` in the main thread, and
the command line turns SIGTERM into the same (``terminate_as_interrupt``).  Nothing in cfdyn
catches ``KeyboardInterrupt`` to carry on: a loop that holds work it can keep (a campaign's
journal and checkpoint, a branch being continued) catches it only to raise ``Interrupted``,
which carries that partial work (``partial``) and one line saying where it stopped and how to
go on.  ``Interrupted`` is itself a ``KeyboardInterrupt``, so no ``except Exception`` on the
way out swallows it and turns a cut computation into a result; the CLI reports it with exit
status 130, the Python API lets it propagate.

Worker processes start with SIGINT ignored (``sigint_ignored`` around their start): a Ctrl-C
that the terminal sends to the whole process group reaches the runner alone, which stops the
workers and reports once, and a worker still importing when it arrives prints no traceback.
Writes that must not be cut in half (a checkpoint) run under ``deferred``: an interrupt that
arrives meanwhile is raised when the write is complete.
"""

from __future__ import annotations

import contextlib
import signal
import threading


def terminate_as_interrupt(signum, frame):
    """SIGTERM handler of the command line: stop as Ctrl-C does."""
    raise KeyboardInterrupt


def _main_thread() -> bool:
    return threading.current_thread() is threading.main_thread()


@contextlib.contextmanager
def sigint_ignored():
    """SIGINT ignored while the block runs (in the main thread; elsewhere a no-op).  Processes
    started inside inherit the ignored disposition, and Python keeps it at their start-up."""
    if not _main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


@contextlib.contextmanager
def deferred():
    """SIGINT and SIGTERM held back while the block runs, then raised as ``KeyboardInterrupt``
    once it is complete (main thread only; elsewhere the block runs as it is)."""
    if not _main_thread():
        yield
        return
    received: list[int] = []

    def hold(signum, frame):
        received.append(signum)

    previous = {s: signal.signal(s, hold) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
    if received:
        raise KeyboardInterrupt


__all__ = ["deferred", "sigint_ignored", "terminate_as_interrupt"]
