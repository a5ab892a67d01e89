"""Amplitude spectra over whole forcing periods, with mesh-order labels.

A record of ``P`` whole forcing periods sampled ``L`` times has bins at multiples of
``1/(P T)``; a periodic response then puts its lines exactly on bins (no leakage) and the plain
one-sided amplitude spectrum ``A_0 = |X_0|/L``, ``A_k = 2|X_k|/L`` recovers amplitudes exactly.
For records that are not periodic a Hann window (amplitude-corrected: coherent gain 1/2) limits
leakage.  Frequencies are given in mesh orders (multiples of the mesh frequency) and, for the
gear models, in Hz through the pinion speed: ``f_mesh = z1 n_rpm / 60``.  Lines are labelled as
mesh harmonics ``h f_m`` and sidebands at the pinion's rotation frequency ``f_1 = f_m / z1``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError


@dataclass
class Spectrum:
    orders: np.ndarray  # frequency in mesh orders
    amplitude: np.ndarray
    hz: np.ndarray | None  # frequency in Hz (gear models)
    window: str
    observable: str = "delta"  # what it is the spectrum of (``record_spectrum``)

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


def check_observable(system, observable: str) -> str:
    """``observable`` if the system records it (checked before any integration)."""
    if observable not in ("delta", "ddelta", "force", *system.state_names):
        raise ParameterError(f"option 'observable' = {observable!r} is not allowed: allowed is "
                             "delta, ddelta, force or one of " + ", ".join(system.state_names))
    return observable


def record_spectrum(record, observable: str = "delta", window: str = "rect") -> Spectrum:
    """Spectrum of a recorded observable (``delta``, ``ddelta``, ``force`` or a state name)."""
    sysm = record.system
    check_observable(sysm, observable)
    if observable in ("delta", "ddelta", "force"):
        x = getattr(record, observable)
    else:
        x = record.states[:, sysm.state_names.index(observable)]
    mesh_hz = None
    if sysm.scales is not None:
        mesh_hz = sysm.params.z1 * sysm.rpm / 60.0
    spec = amplitude_spectrum(x, sysm.steps_per_mesh / record.stride, window, mesh_hz)
    spec.observable = observable
    return spec
