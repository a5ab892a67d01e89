"""Checks of options at the boundary: each failure is one ParameterError line that names the
option, the value and what is allowed.  Used by the Python API, the campaign specs and the CLI.
"""

from __future__ import annotations

import math
import numbers
import os
import tempfile
from pathlib import Path

from .errors import ParameterError

# Sizes that cannot finish are refused up front, before anything is allocated.  At 50-650 ns a
# step, 2e10 steps are 17 minutes to 3.6 hours of one core; a record of more than 2 GiB of
# samples, or a campaign of more than 1e7 points (the largest study of docs/campaigns.md is 1e6),
# does not fit the memory of a workstation.
MAX_STEPS = 20_000_000_000
MAX_RECORD_BYTES = 2 * 1024**3
MAX_CAMPAIGN_POINTS = 10_000_000
MAX_FORCING_PERIODS = 10_000_000


def integer(name: str, value, lo: int, hi: int, unit: str = "") -> int:
    """``value`` as an int with ``lo <= value <= hi`` (a float with an integer value is taken;
    a bool, NaN, inf or a fraction is not)."""
    ok = isinstance(value, numbers.Integral) or (
        isinstance(value, numbers.Real) and math.isfinite(value) and value == int(value))
    unit = f" ({unit})" if unit else ""
    if isinstance(value, bool) or not ok or not lo <= int(value) <= hi:
        raise ParameterError(f"option '{name}' = {value!r} is out of range: allowed is an "
                             f"integer from {lo:,} to {hi:,}{unit}")
    return int(value)


def number(name: str, value, lo: float | None = None, hi: float | None = None,
           lo_open: bool = False, hi_open: bool = False) -> float:
    """``value`` as a finite float within the bounds."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        x = math.nan
    if isinstance(value, bool):
        x = math.nan
    bad = not math.isfinite(x)
    if lo is not None and (x < lo or (lo_open and x == lo)):
        bad = True
    if hi is not None and (x > hi or (hi_open and x == hi)):
        bad = True
    if bad:
        parts = []
        if lo is not None:
            parts.append(f"{lo:g} {'<' if lo_open else '<='} x")
        if hi is not None:
            parts.append(f"x {'<' if hi_open else '<='} {hi:g}")
        allowed = "a finite number" + (" with " + " and ".join(parts) if parts else "")
        raise ParameterError(f"option '{name}' = {value!r} is out of range: allowed is {allowed}")
    return x


def work(steps: int, what: str) -> None:
    """Refuse a run of more than ``MAX_STEPS`` integration steps."""
    if steps > MAX_STEPS:
        raise ParameterError(f"{what} needs {steps:.3g} integration steps: allowed are at most "
                             f"{MAX_STEPS:.0e} (hours of computing at 50-650 ns a step); "
                             "shorten it or raise omega_h")


def record_bytes(n_bytes: int, what: str) -> None:
    if n_bytes > MAX_RECORD_BYTES:
        raise ParameterError(f"{what} would hold {n_bytes / 1024**3:.3g} GiB of samples: allowed "
                             f"is at most {MAX_RECORD_BYTES / 1024**3:g} GiB (record fewer "
                             "periods or fewer samples per mesh period)")


def output_folder(name: str, path) -> Path:
    """A folder that exists or can be made, where files can be created (checked first)."""
    text = "" if path is None else str(path)
    if not text.strip():
        raise ParameterError(f"option '{name}' = {text!r} is not a folder name")
    p = Path(text)
    _writable_folder(name, text, p)
    return p


def _writable_folder(name: str, text: str, folder: Path) -> None:
    """Make ``folder`` if needed and create (and remove) a file in it, or refuse ``name``."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".cfdyn-probe-", dir=folder)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise ParameterError(f"option '{name}' = {text} cannot be written: "
                             f"{exc.strerror or exc}") from None


def not_existing(name: str, path, resume: str = "`cfdyn campaign resume`") -> Path:
    """A campaign file that does not exist yet (an existing one is continued, not
    overwritten)."""
    p = Path(path)
    if p.exists():
        raise ParameterError(f"option '{name}' = {p} exists: remove it, choose another file, "
                             f"or continue it with {resume}")
    return p


PLOT_SUFFIXES = (".png", ".pdf", ".svg")
DATA_SUFFIXES = (".h5", ".hdf5")


def output_path(name: str, path, suffixes: tuple[str, ...]) -> Path:
    """An output file that can be written: a non-empty name with one of ``suffixes``, in a
    folder that exists or can be made, where a file can be created.  Checked before any work
    starts, so that a run never fails after computing."""
    text = "" if path is None else str(path)
    if text.strip() in ("", "."):
        raise ParameterError(f"option '{name}' = {text!r} is not a file name: give a path "
                             f"ending in {' or '.join(suffixes)}")
    p = Path(text)
    if p.suffix.lower() not in suffixes:
        raise ParameterError(f"option '{name}' = {text} has an unsupported format "
                             f"'{p.suffix}': allowed are {', '.join(suffixes)}")
    if p.exists() and p.is_dir():
        raise ParameterError(f"option '{name}' = {text} is a folder: give a file name")
    _writable_folder(name, text, p.parent if str(p.parent) else Path("."))
    return p
