"""The ``cfdyn`` command line: thin typer wrappers over the library, one module per command group.

Errors in the input print one line naming the parameter, the value and what is allowed, and exit
with status 2; a run that fails (diverged) exits with status 1 after saving what was computed; an
interrupt exits with 130 and says how to resume.  Heavy modules (numba, matplotlib, h5py) are
imported inside the commands so that ``cfdyn --help`` starts quickly.
"""

from __future__ import annotations

import sys

from ..interrupts import install as _install_interrupts

if sys.argv and sys.argv[0].rsplit("/", 1)[-1] == "cfdyn":
    _install_interrupts()  # the console script: handlers before anything slow is imported

try:
    from . import (  # noqa: F401  (the modules register the commands)
        attractors,
        campaigns,
        continuation,
        info,
        orbits,
        rig,
        single,
        sweeps,
        tools,
        waterfall,
    )
    from .common import app
except KeyboardInterrupt:  # Ctrl-C while the command line loads: no traceback here either
    print("Error: interrupted while starting: nothing was done", file=sys.stderr)
    raise SystemExit(130) from None


def main() -> None:
    """Console-script entry point: an interrupt at any moment, typer building the command
    included, ends in one line and exit status 130."""
    _install_interrupts()
    code = 0
    try:
        app(prog_name="cfdyn")
    except SystemExit as exc:
        code = exc.code
        raise
    except KeyboardInterrupt:
        code = 130
        print("Error: interrupted while starting: nothing was done", file=sys.stderr)
        raise SystemExit(130) from None
    finally:
        # the command is over (its result printed, its files closed): a signal while the
        # interpreter shuts down must not turn that into a kill (exit -2 or -15)
        import signal

        for s in (signal.SIGINT, signal.SIGTERM):
            signal.signal(s, signal.SIG_IGN)
        if code == 130:
            _forget_swallowed_interrupt()


def _forget_swallowed_interrupt() -> None:
    """An interrupt that landed inside C code running Python source (``PyRun_String``, as
    some extensions do) leaves the interpreter's "unhandled KeyboardInterrupt" mark set, and
    the interpreter then ends by killing itself with SIGINT (exit -2) instead of exiting
    with the 130 we report; running an empty string the same way clears the mark."""
    import ctypes

    try:
        ctypes.pythonapi.PyRun_SimpleString(b"")
    except (AttributeError, OSError):  # another interpreter: nothing to clear
        pass


__all__ = ["app", "main"]
