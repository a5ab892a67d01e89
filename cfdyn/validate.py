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
    try:
        ok = isinstance(value, numbers.Integral) or (
            isinstance(value, numbers.Real) and math.isfinite(value) and value == int(value))
    except (OverflowError, TypeError, ValueError):
        ok = False
    unit = f" ({unit})" if unit else ""
    if isinstance(value, bool) or not ok or not lo <= int(value) <= hi:
        raise ParameterError(f"option '{name}' = {shown(value)} is out of range: allowed is an "
                             f"integer from {lo:,} to {hi:,}{unit}")
    return int(value)


def shown(value, limit: int = 60) -> str:
    """``repr(value)`` for a message: at most ``limit`` characters, and an integer too long
    to print (more than 4300 digits) as its size."""
    if isinstance(value, numbers.Integral) and not isinstance(value, bool) and \
            abs(int(value)).bit_length() > 200:
        return f"an integer of about {int(abs(int(value)).bit_length() * 0.30103) + 1} digits"
    if isinstance(value, numbers.Number) and type(value).__module__ == "numpy":
        value = value.item()  # 0.5, not np.float64(0.5)
    try:
        text = repr(value)
    except Exception:  # a value whose repr fails is still refused, by its type
        text = f"<{type(value).__name__}>"
    text = " ".join(text.split())
    return text if len(text) <= limit else text[:limit - 3] + "..."


def number(name: str, value, lo: float | None = None, hi: float | None = None,
           lo_open: bool = False, hi_open: bool = False) -> float:
    """``value`` as a finite float within the bounds."""
    try:
        x = float(value)
    except (TypeError, ValueError, OverflowError):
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
        raise ParameterError(f"option '{name}' = {shown(value)} is out of range: allowed is "
                             f"{allowed}")
    return x


# The frequencies of a searched range or a continued branch in omega_h (the forcing frequency
# omega of the textbook models): below 0.01 a forcing period on the default grid (2 pi /
# (0.06 omega_h) steps a mesh period) no longer fits the step tables of a gear, and 1000 is
# far above every resonance of the models (0.05 to 1.5: the response there is quasi-static).
OMEGA_H_MIN, OMEGA_H_MAX = 0.01, 1000.0
OMEGA_H_WHY = (f"below {OMEGA_H_MIN:g} a forcing period on the default grid outgrows the step "
               f"tables; {OMEGA_H_MAX:g} is far above every resonance")


def frequency(name: str, value) -> float:
    """An omega_h (or omega) where a range or a branch starts or ends: within
    ``OMEGA_H_MIN`` and ``OMEGA_H_MAX``."""
    try:
        return number(name, value, OMEGA_H_MIN, OMEGA_H_MAX)
    except ParameterError as exc:
        raise ParameterError(f"{exc} ({OMEGA_H_WHY})") from None


def interval(name: str, value, lo: float | None = None, hi: float | None = None,
             why: str = "") -> tuple[float, float]:
    """``value`` as ``(a, b)``: two finite numbers with ``a < b``, ``lo <= a`` and ``b <= hi``
    (``why``: what the bounds are, for the message)."""
    bounds = [f"{lo:g} <= A" if lo is not None else "", f"B <= {hi:g}" if hi is not None
              else ""]
    bounds = " and ".join(b for b in bounds if b)
    allowed = "(A, B), two finite numbers with A < B" + (f" and {bounds}" if bounds else "") \
        + (f" ({why})" if why else "")
    pair = None
    if not isinstance(value, (str, bytes, dict)):
        try:
            items = list(value)
        except TypeError:
            items = []
        if len(items) == 2 and not any(isinstance(x, bool) for x in items):
            try:
                pair = tuple(float(x) for x in items)
            except (TypeError, ValueError, OverflowError):
                pair = None
    if pair is None:
        raise ParameterError(f"option '{name}' = {shown(value)} is not a range: allowed is "
                             f"{allowed}")
    a, b = pair
    if not (math.isfinite(a) and math.isfinite(b) and a < b and (lo is None or a >= lo)
            and (hi is None or b <= hi)):
        raise ParameterError(f"option '{name}' = ({a:g}, {b:g}) is out of range: allowed is "
                             f"{allowed}")
    return a, b


def state(name: str, value, n: int, names=()):
    """``value`` as a state vector: ``n`` finite numbers (a float64 array, a copy)."""
    import numpy as np

    y = None
    if not isinstance(value, (str, bytes, dict)):
        try:
            y = np.array(value, dtype=np.float64)
        except (TypeError, ValueError, OverflowError):
            y = None
    if y is None or y.shape != (n,) or not np.all(np.isfinite(y)):
        what = f" ({', '.join(names)})" if names else ""
        raise ParameterError(f"option '{name}' = {shown(value)} is not a state: allowed is a "
                             f"state of {n} values, all finite numbers{what}")
    return np.ascontiguousarray(y)


def workers(name: str, value) -> int | None:
    """A number of worker processes, or None (the default)."""
    return None if value is None else integer(name, value, 1, 1024, "worker processes")


def path_name(name: str, value) -> Path:
    """A file name (a str or a path, not empty); whether it exists is the caller's check."""
    if not isinstance(value, (str, os.PathLike)) or not str(os.fspath(value)).strip():
        raise ParameterError(f"option '{name}' = {shown(value)} is not a file name: allowed is "
                             "a path (a str or pathlib.Path)")
    return Path(value)


def flag(name: str, value) -> bool:
    """A switch: True or False (numpy's bool too), not a truthy string or number."""
    if type(value).__name__ not in ("bool", "bool_"):
        raise ParameterError(f"option '{name}' = {shown(value)} is not allowed: allowed is "
                             "True or False")
    return bool(value)


def work(steps: int, what: str) -> None:
    """Refuse a run of more than ``MAX_STEPS`` integration steps."""
    if steps > MAX_STEPS:
        raise ParameterError(f"{what} needs {steps:.3g} integration steps: allowed are at most "
                             f"{MAX_STEPS:.0e} (hours of computing at 50-650 ns a step); "
                             "shorten it or raise omega_h")


def forcing_run(transient, periods, steps_per_period: int, what: str) -> tuple[int, int]:
    """``transient`` (0 or more) and ``periods`` (1 or more) forcing periods as ints, refused
    when the run would exceed ``MAX_STEPS``; ``what`` names the run for the message."""
    transient = integer("transient", transient, 0, MAX_FORCING_PERIODS, "forcing periods")
    periods = integer("periods", periods, 1, MAX_FORCING_PERIODS, "forcing periods")
    work((transient + periods) * steps_per_period,
         f"{what} ({transient} + {periods} forcing periods)")
    return transient, periods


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
        raise ParameterError(f"option '{name}' = {p} exists: {NO_OVERWRITE}; remove it, "
                             f"choose another file, or continue it with {resume}")
    return p


NO_OVERWRITE = "cfdyn does not overwrite a file it did not make in this run"


def new_file(name: str, path, suffixes: tuple[str, ...],
             remedy: str = "remove it or give another name") -> Path:
    """``output_path``, and a file that does not exist yet: no command overwrites a file it
    did not make in this run (docs/campaigns.md, "Output files")."""
    p = output_path(name, path, suffixes)
    if p.exists():
        raise ParameterError(f"option '{name}' = {p} exists: {NO_OVERWRITE}; {remedy}")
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
