"""The ``cfdyn`` command line: thin typer wrappers over the library, one module per command group.

Errors in the input print one line naming the parameter, the value and what is allowed, and exit
with status 2; a run that fails (diverged) exits with status 1 after saving what was computed; an
interrupt exits with 130 and says how to resume.  Heavy modules (numba, matplotlib, h5py) are
imported inside the commands so that ``cfdyn --help`` starts quickly.
"""

from __future__ import annotations

try:
    from . import (  # noqa: F401  (the modules register the commands)
        campaigns,
        continuation,
        info,
        orbits,
        single,
        sweeps,
        tools,
    )
    from .common import app
except KeyboardInterrupt:  # Ctrl-C while the command line loads: no traceback here either
    import sys

    print("Error: interrupted while starting: nothing was done", file=sys.stderr)
    raise SystemExit(130) from None


def main() -> None:
    """Console-script entry point."""
    app(prog_name="cfdyn")


__all__ = ["app", "main"]
