"""Computed order tracking and time-synchronous averaging of a measured signal.

The pinion's angle ``theta(t)``, in turns, comes from the speed given (``theta = n t / 60``
at ``n`` rpm) or from a tachometer channel with one pulse a pinion turn: its rising crossings
of the level halfway between its extremes, each located by linear interpolation between
samples, are whole turns, and a cubic spline through them gives ``theta(t)`` in between
(a slowly drifting speed is followed).  The signal, interpolated by a cubic spline in time,
is resampled at ``per_turn`` equal steps of angle over the whole turns it covers (computed
order tracking); the average of the turns (time-synchronous average) keeps what repeats
every pinion turn and lowers what does not (noise, other shafts) by the square root of the
number of turns.  Its spectrum has lines at whole pinion orders: order ``h z1`` is the
``h``-th mesh harmonic.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from ..errors import ParameterError


def tach_turns(time: np.ndarray, tach: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(times, turn numbers) of the tachometer's pulses: the rising crossings of its mid
    level, located linearly between samples, numbered 0, 1, 2, ..."""
    level = 0.5 * (np.max(tach) + np.min(tach))
    above = tach >= level
    k = np.flatnonzero(~above[:-1] & above[1:])
    if k.size < 3:
        raise ParameterError(f"option '--tach': the channel has {k.size} pulses: at least 3 "
                             "(one a pinion turn) are needed")
    frac = (level - tach[k]) / (tach[k + 1] - tach[k])
    times = time[k] + frac * (time[k + 1] - time[k])
    return times, np.arange(times.size, dtype=float)


def pinion_turns(time: np.ndarray, rpm: float | None = None, tach: np.ndarray | None = None):
    """The pinion's angle in turns at each sample time: from the tachometer (a cubic spline
    through its pulses; NaN outside them) or from a constant speed ``rpm``."""
    if tach is not None:
        t_k, n_k = tach_turns(time, tach)
        theta = CubicSpline(t_k, n_k)(time)
        theta[(time < t_k[0]) | (time > t_k[-1])] = np.nan
        return theta
    if rpm is None or not rpm > 0:
        raise ParameterError("order tracking needs the speed: give --rpm R or --tach CHANNEL")
    return (time - time[0]) * rpm / 60.0


@dataclass
class TurnAverage:
    """A time-synchronous average: ``waveform`` over one pinion turn at ``per_turn`` equal
    angle steps, the ``turns`` averaged, the standard error of each sample, the mean speed."""

    waveform: np.ndarray
    standard_error: np.ndarray
    turns: int
    per_turn: int
    mean_rpm: float

    def order_spectrum(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(pinion orders 0, 1, 2, ..., amplitudes, their noise standard errors): the one-sided
        amplitude spectrum of the averaged turn; the error of each line from the spread of
        the turns, as the rms of the averaged noise per line (white noise spread evenly)."""
        amp = one_sided_amplitude(self.waveform)
        noise = np.sqrt(np.mean(self.standard_error ** 2)) * np.sqrt(2.0 / self.per_turn)
        return np.arange(amp.size, dtype=float), amp, np.full(amp.size, noise)


def one_sided_amplitude(x: np.ndarray) -> np.ndarray:
    """The one-sided amplitude spectrum of whole periods of ``x`` (``analysis.spectrum``,
    rectangular window): line ``k`` is the amplitude of ``k`` cycles over the record."""
    from ..analysis.spectrum import amplitude_spectrum

    return amplitude_spectrum(x, 1.0).amplitude


def mean_rpm(time: np.ndarray, turns_at: np.ndarray) -> float:
    """The mean pinion speed [rpm] over the samples where the angle is known."""
    ok = np.isfinite(turns_at)
    t, th = time[ok], turns_at[ok]
    return float(60.0 * (th[-1] - th[0]) / (t[-1] - t[0]))


def turn_average(time: np.ndarray, x: np.ndarray, turns_at: np.ndarray,
                 per_turn: int) -> TurnAverage:
    """Resample ``x`` to ``per_turn`` equal angle steps a turn over the whole pinion turns
    ``turns_at`` covers (module docstring) and average them."""
    ok = np.isfinite(turns_at)
    t, th = time[ok], turns_at[ok]
    if np.any(np.diff(th) <= 0):
        raise ParameterError("order tracking: the pinion angle does not rise steadily (a "
                             "speed of zero or a reversal in the record)")
    first, last = int(np.ceil(th[0])), int(np.floor(th[-1]))
    n = last - first
    if n < 1:
        raise ParameterError(f"order tracking: the record covers {th[-1] - th[0]:.2f} pinion "
                             "turns: at least one whole turn is needed")
    grid = first + np.arange(n * per_turn) / per_turn
    t_grid = np.interp(grid, th, t)
    samples = CubicSpline(time, x)(t_grid).reshape(n, per_turn)
    spread = samples.std(axis=0, ddof=1) / np.sqrt(n) if n > 1 else np.zeros(per_turn)
    seconds = np.interp(last, th, t) - np.interp(first, th, t)
    return TurnAverage(samples.mean(axis=0), spread, n, per_turn, 60.0 * n / seconds)
