"""Interrupts: one mechanism for every command and every API call.

An interrupt is never an answer.  Ctrl-C raises ``KeyboardInterrupt`` in the main thread, and
the command line turns SIGTERM into the same (``terminate_as_interrupt``).  Nothing in cfdyn
catches ``KeyboardInterrupt`` to carry on: a loop that holds work it can keep (a campaign's
journal and checkpoint, a branch being continued) catches it only to raise ``Interrupted``,
which carries that partial work (``partial``) and one line saying where it stopped and how to
go on.  ``Interrupted`` is itself a ``KeyboardInterrupt``, so no ``except Exception`` on the
way out swallows it and turns a cut computation into a result; the CLI reports it with exit
status 130, the Python API lets it propagate.

Worker processes start with SIGINT blocked (``sigint_blocked`` around the pool's spawns; Dask's
nannies with it ignored, ``sigint_ignored``): a Ctrl-C that the terminal sends to the whole
process group reaches the runner alone, which stops the workers and reports once, and a worker
still importing when it arrives prints no traceback.  The command line's handlers
(``install``) also remember the request, so that an interrupt which a C callback swallowed
("Exception ignored in ...") is raised again between points (``check``).
Writes that must not be cut in half (a checkpoint) run under ``deferred``: an interrupt that
arrives meanwhile is raised when the write is complete.
"""

from __future__ import annotations

import contextlib
import signal
import threading

_REQUESTED = {"signal": None}  # the interrupt asked for, once raised or not


def terminate_as_interrupt(signum, frame):
    """SIGINT and SIGTERM handler of the command line (``install``): remember the request,
    then stop as Ctrl-C does.  A ``KeyboardInterrupt`` raised inside a C callback is printed
    and dropped by Python ("Exception ignored in ..."); the request stays, and ``check``
    raises it again at the next point of a long run."""
    _REQUESTED["signal"] = signum
    raise KeyboardInterrupt


def install() -> None:
    """The command line's handlers (main thread): SIGINT and SIGTERM both interrupt, for the
    whole life of the command; an interrupt that a C callback swallows is not reported as
    "Exception ignored" (``check`` raises it again)."""
    import sys

    if _main_thread():
        for s in (signal.SIGINT, signal.SIGTERM):
            signal.signal(s, terminate_as_interrupt)
    default_hook = sys.unraisablehook

    def hook(unraisable):
        if isinstance(unraisable.exc_value, KeyboardInterrupt):
            return
        default_hook(unraisable)

    sys.unraisablehook = hook


def reset() -> None:
    """Forget an interrupt asked for (a command starts, or has ended in this process)."""
    _REQUESTED["signal"] = None


def check() -> None:
    """Raise ``KeyboardInterrupt`` if an interrupt was asked for (``terminate_as_interrupt``),
    also one that a C callback swallowed: called by the loops of long runs between points."""
    if _REQUESTED["signal"] is not None:
        raise KeyboardInterrupt


def _main_thread() -> bool:
    return threading.current_thread() is threading.main_thread()


@contextlib.contextmanager
def sigint_blocked(signals: frozenset = frozenset({signal.SIGINT})):
    """SIGINT (or ``signals``) blocked in this thread while the block runs (in the main
    thread; elsewhere a no-op).  Processes started inside inherit the blocked mask and so never
    see a Ctrl-C (nor do threads started inside, such as Dask's event loop or a campaign's
    worker threads, and the processes they start); one that arrives meanwhile for this process
    is not lost: it is delivered when the block ends."""
    if not _main_thread():
        yield
        return
    signal.pthread_sigmask(signal.SIG_BLOCK, signals)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_UNBLOCK, signals)


@contextlib.contextmanager
def sigint_ignored():
    """SIGINT ignored while the block runs (main thread; elsewhere a no-op): for processes
    that others start from threads of their own (Dask's LocalCluster starts its nannies from
    its event loop), which a blocked mask does not reach.  The ignored disposition is
    inherited by every process started meanwhile, whichever thread starts it; a Ctrl-C in
    this window itself is lost (the cluster's start, one or two seconds)."""
    if not _main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def _deliver(signum: int, handler) -> None:
    """What ``handler`` (a signal's disposition) would have done with ``signum``."""
    if handler is signal.SIG_IGN:
        return
    if handler in (signal.SIG_DFL, None):
        signal.raise_signal(signum)  # the default action (SIGTERM: end the process)
    else:
        handler(signum, None)  # Python's Ctrl-C handler, or the CLI's SIGTERM: an interrupt


@contextlib.contextmanager
def deferred(signals=(signal.SIGINT, signal.SIGTERM)):
    """``signals`` (SIGINT and SIGTERM) held back while the block runs, then delivered as
    they would have been (an interrupt, or whatever their disposition was: ignored, the
    default) once it is complete; main thread only, elsewhere the block runs as it is."""
    if not _main_thread():
        yield
        return
    received: list[int] = []

    def hold(signum, frame):
        received.append(signum)

    previous = {s: signal.signal(s, hold) for s in signals}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
    for s in dict.fromkeys(received):
        _deliver(s, previous[s])


__all__ = ["check", "deferred", "install", "reset", "sigint_blocked", "sigint_ignored",
           "terminate_as_interrupt"]
