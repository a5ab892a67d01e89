"""Amplitude spectra over whole forcing periods, with mesh-order labels.

A record of ``P`` whole forcing periods sampled ``L`` times has bins at multiples of
``1/(P T)``; a periodic response then puts its lines exactly on bins (no leakage) and the plain
one-sided amplitude spectrum ``A_0 = |X_0|/L``, ``A_k = 2|X_k|/L`` recovers amplitudes exactly.
For records that are not periodic a Hann window (amplitude-corrected: coherent gain 1/2) limits
leakage.  Frequencies are given in mesh orders (multiples of the mesh frequency) and, for the
gear models, in orders of the pinion's rotation (``z1`` times the mesh order: the mesh
frequency is ``f_m = z1 f_1``) and in Hz through the pinion speed: ``f_m = z1 n_rpm / 60``
(``Spectrum.frequency``).  Lines are labelled as mesh harmonics ``h f_m`` and sidebands at the
pinion's rotation frequency ``f_1 = f_m / z1``.  The amplitude is in the unit of the
observable (``cfdyn.quantities``: delta/b and the states dimensionless, ``dte`` in um,
accelerations in m/s^2 or g, ...).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from ..quantities import check_observable, series

FREQUENCY_AXES = ("mesh", "pinion", "hz")
FREQUENCY_LABELS = {"mesh": "frequency [mesh orders]", "pinion": "frequency [pinion orders]",
                    "hz": "frequency [Hz]"}


def check_frequency_axis(axis: str, gear: bool = True, name: str = "--orders") -> str:
    """``axis`` if it is one of ``FREQUENCY_AXES`` (``pinion`` and ``hz`` need a gear);
    ``name`` the option or argument named in the message."""
    allowed = FREQUENCY_AXES if gear else ("mesh",)
    if axis not in allowed:
        raise ParameterError(f"option '{name}' = {axis!r} is not allowed: allowed is "
                             + " or ".join(allowed)
                             + ("" if gear else " (a model without gear geometry has no "
                                "pinion speed)"))
    return axis


@dataclass
class Spectrum:
    orders: np.ndarray  # frequency in mesh orders
    amplitude: np.ndarray
    hz: np.ndarray | None  # frequency in Hz (gear models)
    window: str
    observable: str = "delta"  # what it is the spectrum of (``record_spectrum``)
    unit: str = "1"  # the unit of the amplitude (that of the observable)
    pinion_teeth: int | None = None  # z1 of a gear model (pinion orders)

    def frequency(self, axis: str = "mesh") -> np.ndarray:
        """The bins' frequencies in mesh orders, pinion orders (``z1`` times the mesh order)
        or Hz."""
        check_frequency_axis(axis, self.pinion_teeth is not None and self.hz is not None,
                             "axis")
        if axis == "mesh":
            return self.orders
        return self.orders * self.pinion_teeth if axis == "pinion" else self.hz

    def peaks(self, z1: int | None = None, n: int = 12, rel: float = 1e-3) -> list[dict]:
        """The ``n`` largest local maxima above ``rel`` times the largest non-DC line."""
        a = self.amplitude
        if a.size < 3:
            return []
        interior = np.where((a[1:-1] >= a[:-2]) & (a[1:-1] > a[2:]))[0] + 1
        if interior.size == 0:
            return []
        top = a[interior].max()
        keep = interior[a[interior] >= rel * top]
        keep = keep[np.argsort(a[keep])[::-1]][:n]
        step = self.orders[1] - self.orders[0]
        out = []
        for i in sorted(keep):
            o = float(self.orders[i])
            item = {"order": o, "amplitude": float(a[i]), "label": label_line(o, z1, step)}
            if self.hz is not None:
                item["hz"] = float(self.hz[i])
            if self.pinion_teeth is not None:
                item["pinion_order"] = o * self.pinion_teeth
            out.append(item)
        return out


def label_line(order: float, z1: int | None, resolution: float) -> str:
    """Name a line: ``h x f_m``, ``h x f_m +- s x f_1`` (pinion rotation sidebands), or the
    nearest such combination flagged as off the grid."""
    h = round(order)
    if z1 is None:
        return f"{order:.4g} x f_forcing"
    s = round((order - h) * z1)
    on_grid = abs(order - (h + s / z1)) <= 0.5 * resolution + 1e-12
    if s == 0:
        name = f"{h} x f_m" if h else "DC"
    elif h == 0:
        name = f"{s} x f_1"
    else:
        name = f"{h} x f_m {'+' if s > 0 else '-'} {abs(s)} x f_1"
    return name if on_grid else f"{order:.5g} orders (not a mesh/rotation combination)"


WINDOWS = ("rect", "hann")


def check_window(window: str) -> str:
    """``window`` if it is one of ``WINDOWS`` (checked before any integration)."""
    if window not in WINDOWS:
        raise ParameterError(f"option 'window' = {window!r} is not allowed: allowed is rect "
                             "or hann")
    return window


def amplitude_spectrum(x, samples_per_mesh: float, window: str = "rect",
                       mesh_hz: float | None = None) -> Spectrum:
    """One-sided amplitude spectrum of ``x`` sampled ``samples_per_mesh`` times a mesh period."""
    x = np.asarray(x, dtype=float)
    n = x.size
    if n < 4:
        raise ParameterError(f"spectrum needs at least 4 samples, got {n}")
    w = np.ones(n) if check_window(window) == "rect" else np.hanning(n + 1)[:-1]  # periodic
    gain = np.mean(w)
    X = np.fft.rfft(x * w) / (n * gain)
    amp = np.abs(X)
    amp[1:] *= 2.0
    if n % 2 == 0:
        amp[-1] /= 2.0  # the Nyquist bin appears once
    orders = np.fft.rfftfreq(n, d=1.0 / samples_per_mesh)
    hz = None if mesh_hz is None else orders * mesh_hz
    return Spectrum(orders, amp, hz, window)


def amplitude_lines(columns: np.ndarray) -> np.ndarray:
    """The one-sided amplitude spectra (rectangular window) of each column of ``columns``
    (samples, k), as ``amplitude_spectrum`` gives them one at a time: one transform for a
    sweep point's stored spectra."""
    x = np.asarray(columns, dtype=float)
    n = x.shape[0]
    if n < 4:
        raise ParameterError(f"spectrum needs at least 4 samples, got {n}")
    amp = np.abs(np.fft.rfft(x, axis=0)) / n
    amp[1:] *= 2.0
    if n % 2 == 0:
        amp[-1] /= 2.0  # the Nyquist bin appears once
    return amp


def record_spectrum(record, observable: str = "delta", window: str = "rect",
                    g: bool = False) -> Spectrum:
    """Spectrum of a recorded observable: ``delta``, ``ddelta``, ``force``, a state name, or
    a physical one of a gear model (``cfdyn.quantities``: ``dte``, ``mesh_force``, ``ax1``
    ...; accelerations in g when ``g``)."""
    sysm = record.system
    x, unit = series(record, observable, g)
    mesh_hz = None
    if sysm.scales is not None:
        mesh_hz = sysm.params.z1 * sysm.rpm / 60.0
    spec = amplitude_spectrum(x, sysm.steps_per_mesh / record.stride, window, mesh_hz)
    spec.observable, spec.unit = observable, unit
    spec.pinion_teeth = sysm.pinion_teeth
    return spec


__all__ = ["FREQUENCY_AXES", "Spectrum", "amplitude_lines", "amplitude_spectrum",
           "check_frequency_axis", "check_observable", "check_window", "label_line",
           "record_spectrum"]
