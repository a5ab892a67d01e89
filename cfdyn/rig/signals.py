"""Reading a measured signal: CSV (pandas.read_csv) or WAV (scipy.io.wavfile).

A CSV holds a time column [s] and one column per channel, each header ``name`` or ``name
[unit]`` (``ax1 [m/s^2]``, ``ax1 [g]``, ``tach [V]``); a WAV holds its channels at its sample
rate (named ``ch0``, ``ch1``, ...; integer samples are scaled to -1..1), with the units given by
the caller.  Accelerations are kept in m/s^2: a channel in g is converted (9.80665 m/s^2 per
g) when read, so that every comparison is in one unit.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import ParameterError
from ..quantities import STANDARD_GRAVITY

UNIT_ALIASES = {"m/s^2": "m s-2", "m/s2": "m s-2", "m s-2": "m s-2", "g": "g", "um": "um",
                "µm": "um", "mm/s": "mm s-1", "mm s-1": "mm s-1", "n": "N", "v": "V",
                "1": "1", "-": "1", "rpm": "rpm", "s": "s"}
_HEADER = re.compile(r"^\s*([^\[\]]+?)\s*(?:\[([^\]]*)\])?\s*$")


@dataclass
class MeasuredSignal:
    """A measured record: ``time`` [s] uniformly sampled, ``channels[name]`` arrays over it,
    ``units[name]`` in UDUNITS spelling (accelerations in m s-2), ``source`` the file."""

    time: np.ndarray
    channels: dict
    units: dict
    source: str = ""
    attrs: dict = field(default_factory=dict)

    @property
    def sample_rate(self) -> float:
        """Samples per second."""
        return float((self.time.size - 1) / (self.time[-1] - self.time[0]))

    def channel(self, name: str) -> np.ndarray:
        """The samples of channel ``name`` (a one-line error naming the ones there are)."""
        if name not in self.channels:
            raise ParameterError(f"option '--channel' = {name!r} is not allowed: the file "
                                 f"'{self.source}' has the channels {', '.join(self.channels)}")
        return self.channels[name]


def _unit(text: str | None, where: str) -> str:
    if text is None or not text.strip():
        return "1"
    key = text.strip().lower() if text.strip().lower() in UNIT_ALIASES else text.strip()
    if key not in UNIT_ALIASES:
        raise ParameterError(f"{where}: unit [{text}] is not allowed: allowed are m/s^2, g, "
                             "um, mm/s, N, V, rpm, s or 1")
    return UNIT_ALIASES[key]


def _in_si(values: np.ndarray, unit: str) -> tuple[np.ndarray, str]:
    """Accelerations in m/s^2 (a channel in g is converted)."""
    return (values * STANDARD_GRAVITY, "m s-2") if unit == "g" else (values, unit)


def read_signal(path, units: dict | None = None, time_column: str = "time") -> MeasuredSignal:
    """Read a measured signal from a ``.csv`` or ``.wav`` file (module docstring).

    Args:
        path: the file: a ``.csv`` (a time column in s, channels headed ``name [unit]``) or a
            ``.wav``.
        units: a channel's unit where the file does not say it or says it wrong
            (``{"ax1": "g"}``: m/s^2, g, um, mm/s, N, V, rpm, s or 1).
        time_column: the name of the CSV's time column (its values in s).

    Returns:
        MeasuredSignal: ``time`` in s, ``channels`` by name, ``units`` (accelerations in
            m/s^2, a channel in g converted), ``sample_rate`` in samples per second.
    """
    path = Path(path)
    if not path.is_file():
        raise ParameterError(f"option '--measured' = {str(path)!r}: no such file")
    suffix = path.suffix.lower()
    if suffix == ".csv":
        sig = _read_csv(path, time_column)
    elif suffix == ".wav":
        sig = _read_wav(path)
    else:
        raise ParameterError(f"option '--measured' = {str(path)!r} is not allowed: allowed are "
                             ".csv (a time column and channels) and .wav files")
    for name, text in (units or {}).items():
        if name not in sig.channels:
            raise ParameterError(f"option '--unit' names the channel {name!r}: the file has "
                                 + ", ".join(sig.channels))
        sig.units[name] = _unit(text, f"option '--unit' {name}")
        sig.channels[name], sig.units[name] = _in_si(sig.channels[name], sig.units[name])
    _check_time(sig)
    return sig


def _read_csv(path: Path, time_column: str) -> MeasuredSignal:
    import pandas as pd

    try:
        frame = pd.read_csv(path, comment="#")
    except (ValueError, pd.errors.ParserError, UnicodeDecodeError) as exc:
        raise ParameterError(f"measured file '{path}' is not a readable CSV: "
                             f"{' '.join(str(exc).split())[:200]}") from None
    names, units = {}, {}
    for col in frame.columns:
        m = _HEADER.match(str(col))
        name = m.group(1) if m else str(col)
        names[col] = name
        units[name] = _unit(m.group(2) if m else None, f"measured file '{path}', column {col!r}")
    by_name = {names[c]: c for c in frame.columns}
    if time_column not in by_name:
        raise ParameterError(f"measured file '{path}' has no time column {time_column!r}: its "
                             f"columns are {', '.join(map(str, frame.columns))}")
    data = {}
    for name, col in by_name.items():
        values = pd.to_numeric(frame[col], errors="coerce").to_numpy(dtype=float)
        if not np.all(np.isfinite(values)):
            bad = int(np.flatnonzero(~np.isfinite(values))[0])
            raise ParameterError(f"measured file '{path}', column {col!r}, row {bad + 1}: not a "
                                 "finite number")
        data[name] = values
    time = data.pop(time_column)
    unit_t = units.pop(time_column)
    if unit_t not in ("1", "s"):
        raise ParameterError(f"measured file '{path}': the time column is in [{unit_t}]: "
                             "allowed is seconds")
    channels, chan_units = {}, {}
    for name, values in data.items():
        channels[name], chan_units[name] = _in_si(values, units[name])
    return MeasuredSignal(time, channels, chan_units, str(path))


def _read_wav(path: Path) -> MeasuredSignal:
    from scipy.io import wavfile

    try:
        rate, samples = wavfile.read(path)
    except ValueError as exc:
        raise ParameterError(f"measured file '{path}' is not a readable WAV: {exc}") from None
    samples = np.asarray(samples)
    if samples.dtype.kind in "iu":
        info = np.iinfo(samples.dtype)
        samples = samples.astype(float) / max(abs(info.min), info.max)
    samples = samples.reshape(samples.shape[0], -1).astype(float)
    time = np.arange(samples.shape[0]) / float(rate)
    channels = {f"ch{k}": samples[:, k].copy() for k in range(samples.shape[1])}
    return MeasuredSignal(time, channels, {k: "1" for k in channels}, str(path))


def _check_time(sig: MeasuredSignal) -> None:
    """A time column that rises uniformly (to 1e-4 of its step: CSV rounding)."""
    dt = np.diff(sig.time)
    if sig.time.size < 16 or np.any(dt <= 0) or np.ptp(dt) > 1e-4 * np.mean(dt):
        raise ParameterError(f"measured file '{sig.source}': the time column must rise in "
                             "equal steps over at least 16 samples (resample the record first)")
