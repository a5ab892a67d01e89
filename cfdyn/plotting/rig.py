"""The comparison of a measured signal with the model (``cfdyn.rig.compare``): the averaged
waveform over one mesh period and over one pinion turn, measured and model aligned, and
their order spectra side by side.  Draws a ``Comparison``; computes nothing."""

from __future__ import annotations

import numpy as np

from ..quantities import LONG_NAMES, display_unit
from .output import finish
from .response import plt, wrap_title


def plot_comparison(c, path=None, title: str = ""):
    """Three panels: one mesh period, one pinion turn (angle in turns), order spectra."""
    fig, axes = plt.subplots(3, 1, figsize=(9, 10), constrained_layout=True)
    unit = display_unit(c.unit)
    label = f"{c.observable} [{unit}]"
    per_mesh = c.angle.size // c.pinion_teeth
    deg = c.angle * 360.0
    for ax, n, what in ((axes[0], per_mesh + 1, "one mesh period"),
                        (axes[1], c.angle.size, "one pinion turn")):
        ax.plot(deg[:n], c.measured[:n], color="k", lw=1.2,
                label=f"measured, average of {c.turns} turns")
        ax.plot(deg[:n], c.model[:n], color="C0", lw=1.0, ls="-",
                label="model (aligned at the best shift)")
        ax.set_xlabel("pinion angle [deg]")
        ax.set_ylabel(label)
        ax.set_title(what, fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="best")
    ax = axes[2]
    w = 0.35
    ax.bar(c.orders - w / 2, np.maximum(c.measured_amplitude, 1e-30), width=w, color="k",
           label="measured")
    ax.bar(c.orders + w / 2, np.maximum(c.model_amplitude, 1e-30), width=w, color="C0",
           label="model")
    ax.set_yscale("log")
    top = max(c.measured_amplitude.max(), c.model_amplitude.max())
    ax.set_ylim(top * 1e-4, top * 3)
    for h in range(1, int(c.orders[-1] // c.pinion_teeth) + 1):
        ax.axvline(h * c.pinion_teeth, color="0.6", lw=0.6, ls=":")
    ax.set_xlabel(f"frequency [pinion orders]  (mesh harmonics at multiples of z1 = "
                  f"{c.pinion_teeth}, dotted)")
    ax.set_ylabel(f"amplitude of {label}")
    ax.legend(fontsize=8)
    verdict = "agree" if c.agrees else "differ"
    fig.suptitle(wrap_title(
        f"{LONG_NAMES.get(c.observable, c.observable)} at {c.rpm:,.1f} rpm: spectral "
        f"distance {c.distance:.3f} (noise alone {c.noise_distance:.3f}; tolerance "
        f"{c.tolerance:g}: {verdict}), waveform distance {c.waveform_distance:.3f}\n{title}",
        110), fontsize=8)
    return finish(fig, path)
