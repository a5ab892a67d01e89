"""Provenance attached to every stored result: versions, commit, command line, time."""

from __future__ import annotations

import datetime as _dt
import platform
import subprocess
import sys
from pathlib import Path


def git_commit() -> str:
    """The commit of the cfdyn source tree, or 'unknown' outside a git checkout."""
    here = Path(__file__).resolve().parent
    try:
        out = subprocess.run(
            ["git", "-C", str(here), "rev-parse", "HEAD"], capture_output=True, text=True,
            timeout=5, check=False,
        )
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    commit = out.stdout.strip()
    if out.returncode != 0 or not commit:
        return "unknown"
    dirty = subprocess.run(
        ["git", "-C", str(here), "status", "--porcelain", "--untracked-files=no"],
        capture_output=True, text=True, timeout=5, check=False,
    ).stdout.strip()
    return commit + ("-dirty" if dirty else "")


def provenance(command_line: list[str] | None = None) -> dict[str, str]:
    """A dict of strings: cfdyn, numpy, numba, h5py, scipy versions, commit, argv, UTC time."""
    import h5py
    import numba
    import numpy
    import scipy

    from . import __version__

    argv = sys.argv if command_line is None else command_line
    return {
        "cfdyn_version": __version__,
        "git_commit": git_commit(),
        "numpy_version": numpy.__version__,
        "numba_version": numba.__version__,
        "h5py_version": h5py.__version__,
        "scipy_version": scipy.__version__,
        "python_version": platform.python_version(),
        "command_line": " ".join(argv),
        "created_utc": _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
    }
