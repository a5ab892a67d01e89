"""A measured signal against the model at the same speed, in the same units (issue 26).

Both are brought to one pinion turn: the measurement by order tracking and time-synchronous
averaging (``orders.py``), the model by its steady response over whole pinion turns at the
speed (its samples are equal steps of angle already: the model's speed is constant), both at the
model's ``z1 x samples_per_mesh`` points a turn.  The distance is the relative rms difference of the
two order spectra over pinion orders 1 to ``max_order z1`` (mesh orders up to ``max_order``):
``d = sqrt(sum (A_meas - A_model)^2) / sqrt(sum A_meas^2)``.  It ignores phase, so where on the
turn the measurement started does not matter; the waveforms are drawn aligned at the shift
that best matches them (the circular cross-correlation's peak), and their relative rms
difference there is reported too.  ``noise_distance`` is the distance the averaged noise alone
would give (from the spread of the turns); the two agree when ``d <= tolerance`` (0.05 by
default: the model's lines within 5 % rms of the measured ones).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from ..quantities import UNITS, physical_names, series
from .orders import TurnAverage, mean_rpm, one_sided_amplitude, pinion_turns, turn_average

SAMPLES_PER_MESH = 64  # asked of the model's record (the stride divides the mesh period)


@dataclass
class Comparison:
    """The measured and the model's turn, their order spectra and the distances (module
    docstring).  Amplitudes and waveforms in the observable's unit (``unit``)."""

    observable: str
    unit: str
    rpm: float
    turns: int
    angle: np.ndarray  # pinion angle over one turn [turns]
    measured: np.ndarray
    model: np.ndarray  # aligned to the measured turn
    orders: np.ndarray  # pinion orders compared
    measured_amplitude: np.ndarray
    model_amplitude: np.ndarray
    distance: float
    waveform_distance: float
    noise_distance: float
    tolerance: float
    pinion_teeth: int

    @property
    def agrees(self) -> bool:
        return self.distance <= self.tolerance

    def as_dict(self) -> dict:
        top = np.argsort(self.measured_amplitude)[::-1][:8]
        return {"observable": self.observable, "unit": self.unit, "rpm": self.rpm,
                "turns_averaged": self.turns, "distance": self.distance,
                "waveform_distance": self.waveform_distance,
                "noise_distance": self.noise_distance, "tolerance": self.tolerance,
                "agrees": self.agrees,
                "lines": [{"pinion_order": float(self.orders[i]),
                           "mesh_order": float(self.orders[i] / self.pinion_teeth),
                           "measured": float(self.measured_amplitude[i]),
                           "model": float(self.model_amplitude[i])} for i in sorted(top)]}


def model_turn(instance, rpm: float, observable: str, transient: int = 40,
               turns: int = 2, steps_per_mesh: int | None = None):
    """The model's steady ``observable`` over one pinion turn at ``rpm``: the average of
    ``turns`` whole turns after ``transient`` forcing periods, at ``SAMPLES_PER_MESH`` samples
    a mesh period; returns ``(waveform, unit, z1)``."""
    from ..response import simulate

    system = instance.at(rpm=rpm, steps_per_mesh=steps_per_mesh)
    if observable not in physical_names(system):
        raise ParameterError(f"option '--observable' = {observable!r} is not allowed: allowed "
                             f"are the physical observables of model '{system.name}', "
                             + ", ".join(n for n in physical_names(system) if n != "time"))
    z1, P = system.params.z1, system.mesh_per_period
    periods = -(-turns * z1 // P)  # whole forcing periods covering the turns
    rec = simulate(system, transient=transient, periods=max(periods, 1),
                   samples_per_mesh=SAMPLES_PER_MESH)
    x, unit = series(rec, observable)
    per_turn = rec.samples_per_mesh * z1
    n = x.size // per_turn
    return x[: n * per_turn].reshape(n, per_turn).mean(axis=0), unit, z1


def compare(measured, instance, rpm: float | None = None, observable: str = "ax1",
            channel: str | None = None, tach: str | None = None, max_order: float = 4.0,
            tolerance: float = 0.05, transient: int = 40) -> Comparison:
    """Compare ``measured`` (a ``MeasuredSignal``) with the model ``instance`` (module
    docstring): the channel ``channel`` (default: the one named as ``observable``), tracked
    with the tachometer channel ``tach`` or at the constant ``rpm``; the model runs at ``rpm``
    (default: the tachometer's mean speed)."""
    from .. import validate

    channel = channel or observable
    x = measured.channel(channel)
    unit = measured.units.get(channel, "1")
    want = UNITS.get(observable, "1")
    if unit != want:
        raise ParameterError(f"channel {channel!r} is in [{unit}]: the model's {observable} is in "
                             f"[{want}] (declare the channel's unit in its header, name "
                             "[unit], or with --unit)")
    max_order = validate.number("--max-order", max_order, lo=0.0, lo_open=True, hi=64.0)
    tolerance = validate.number("--tolerance", tolerance, lo=0.0, lo_open=True)
    turns_at = pinion_turns(measured.time, rpm=rpm if tach is None else None,
                            tach=None if tach is None else measured.channel(tach))
    speed = float(rpm) if rpm is not None else mean_rpm(measured.time, turns_at)
    model, unit, z1 = model_turn(instance, speed, observable, transient=transient)
    avg: TurnAverage = turn_average(measured.time, x, turns_at, model.size)
    o, a_meas, noise = avg.order_spectrum()
    a_model = one_sided_amplitude(model)
    top = int(np.floor(max_order * z1 + 1e-9))
    sel = slice(1, top + 1)
    norm = np.sqrt(np.sum(a_meas[sel] ** 2))
    d = float(np.sqrt(np.sum((a_meas[sel] - a_model[sel]) ** 2)) / norm)
    d_noise = float(np.sqrt(np.sum(noise[sel] ** 2)) / norm)
    shift, d_wave = best_shift(avg.waveform, model)
    return Comparison(observable, unit, speed, avg.turns,
                      np.arange(avg.per_turn) / avg.per_turn, avg.waveform,
                      np.roll(model, shift), o[sel], a_meas[sel], a_model[sel], d, d_wave,
                      d_noise, tolerance, z1)


def best_shift(measured: np.ndarray, model: np.ndarray) -> tuple[int, float]:
    """The circular shift of ``model`` that best matches ``measured`` (means removed) and the
    relative rms difference there."""
    m, s = measured - measured.mean(), model - model.mean()
    corr = np.fft.irfft(np.fft.rfft(m) * np.conj(np.fft.rfft(s)), n=m.size)
    shift = int(np.argmax(corr))
    diff = m - np.roll(s, shift)
    return shift, float(np.sqrt(np.mean(diff ** 2)) / np.sqrt(np.mean(m ** 2)))
