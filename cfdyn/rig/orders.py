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
    angle steps, the ``turns`` averaged, the mean speed, and ``lines``, the averaged turn's
    complex one-sided spectrum (line ``k`` = pinion order ``k``: amplitude ``|lines[k]|``)
    with ``line_noise[k]``, the standard error of each of its real and imaginary parts from
    the spread of that line over the turns."""

    waveform: np.ndarray
    lines: np.ndarray
    line_noise: np.ndarray
    turns: int
    per_turn: int
    mean_rpm: float

    def order_spectrum(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(pinion orders 0, 1, 2, ..., amplitudes, the standard error of each line)."""
        amp = np.abs(self.lines)
        return np.arange(amp.size, dtype=float), amp, self.line_noise


def one_sided_lines(x: np.ndarray, axis: int = -1) -> np.ndarray:
    """The complex one-sided spectrum of whole periods of ``x``: line ``k`` has the amplitude
    and phase of ``k`` cycles over the record (``2 X_k / n``; ``X_0 / n`` and the Nyquist
    line once), so that ``|lines|`` is ``analysis.spectrum``'s rectangular amplitude."""
    n = x.shape[axis]
    lines = np.fft.rfft(x, axis=axis) / n
    idx = [slice(None)] * lines.ndim
    idx[axis] = slice(1, None if n % 2 else -1)
    lines[tuple(idx)] *= 2.0
    return lines


def one_sided_amplitude(x: np.ndarray) -> np.ndarray:
    """The one-sided amplitude spectrum of whole periods of ``x`` (``one_sided_lines``)."""
    return np.abs(one_sided_lines(x))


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
    each = one_sided_lines(samples, axis=1)
    if n > 1:  # per part (real, imaginary): the spread over the turns over sqrt(turns)
        noise = np.sqrt(0.5 * (each.real.var(axis=0, ddof=1) + each.imag.var(axis=0, ddof=1))
                        / n)
    else:
        noise = np.full(each.shape[1], np.nan)
    seconds = np.interp(last, th, t) - np.interp(first, th, t)
    mean = samples.mean(axis=0)
    return TurnAverage(mean, one_sided_lines(mean), noise, n, per_turn, 60.0 * n / seconds)
