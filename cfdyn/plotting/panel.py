"""The full response panel: time history, phase diagram, Poincare section and spectrum."""

from __future__ import annotations

import numpy as np

from ..analysis.spectrum import FREQUENCY_LABELS
from .output import finish
from .response import (
    GEAR_NAMES,
    AxisNames,
    axis_names,
    parameter_caption,
    plot_phase_diagram,
    plot_time_history,
    plt,
)


def plot_section(section, ax=None, color="C3", label=None, orbit=None,
                 names: AxisNames = GEAR_NAMES):
    """Poincare points in the phase plane (d(delta/b)/dtau against delta/b); ``orbit`` =
    (delta, ddelta) of the recorded response is drawn faintly behind them for scale."""
    ax = ax or plt.gca()
    if names.band:
        ax.axvspan(-1.0, 1.0, color="0.88", zorder=0)
    if orbit is not None:
        ax.plot(orbit[0], orbit[1], lw=0.4, color="0.6", zorder=1, label="orbit")
    ax.plot(section.delta, section.ddelta, ".", ms=4, color=color, zorder=2,
            label=label or f"{len(section)} section points")
    ax.set_xlabel(names.value)
    ax.set_ylabel(names.rate)
    ax.set_title(f"Poincare section: {section.kind}", fontsize=10)
    ax.legend(loc="best", fontsize=8)
    return ax


def observable_label(observable: str, names: AxisNames, unit: str = "1") -> str:
    """The axis name of a recorded observable: delta/b (or the model's first state), its
    rate, the dimensionless mesh force, a state by its name, or a physical one with its unit
    (``cfdyn.quantities``)."""
    from ..quantities import LONG_NAMES, display_unit

    named = {"delta": names.value, "ddelta": names.rate,
             "force": "dimensionless mesh force"}
    if observable in LONG_NAMES:
        return f"{observable} [{display_unit(unit)}]"
    return named.get(observable, f"state ${observable}$")


def plot_spectrum(spec, ax=None, max_order: float = 6.0, peaks=None,
                  names: AxisNames = GEAR_NAMES, axis: str = "mesh",
                  limits: tuple[float, float] | None = None):
    """Amplitude of the spectrum's observable (delta/b, its rate, the mesh force, a state or
    a physical observable in its unit) against frequency (log scale), peaks labelled.

    ``axis``: mesh orders, pinion orders or Hz (``Spectrum.frequency``); ``limits`` the
    range drawn on it (default 0 to ``max_order`` mesh orders)."""
    ax = ax or plt.gca()
    f = spec.frequency(axis)
    per_mesh = 1.0 if spec.orders.size < 2 else f[1] / spec.orders[1]  # axis units a mesh order
    lo, hi = limits if limits is not None else (0.0, max_order * per_mesh)
    sel = (f >= lo) & (f <= hi)
    amp = np.maximum(spec.amplitude[sel], 1e-12)
    ax.semilogy(f[sel], amp, lw=0.8, color="C0")
    ax.set_xlabel(names.frequency if axis == "mesh" else FREQUENCY_LABELS[axis])
    ax.set_ylabel(f"amplitude of {observable_label(spec.observable, names, spec.unit)}")
    ax.set_title(f"spectrum ({spec.window} window, whole forcing periods)", fontsize=10)
    ax.set_xlim(lo, hi)
    top = amp.max() if amp.size else 1.0
    ax.set_ylim(max(top * 1e-6, 1e-12), top * 5)
    labelled = []
    for pk in sorted(peaks or [], key=lambda p: -p["amplitude"]):
        x = pk["order"] * per_mesh
        if not (lo < x <= hi) or any(abs(x - v) < 0.06 * (hi - lo) for v in labelled):
            continue
        labelled.append(x)
        ax.annotate(pk["label"], (x, pk["amplitude"]), fontsize=7, xytext=(3, 3),
                    textcoords="offset points")
        if len(labelled) == 4:
            break
    if spec.hz is not None and spec.orders.size > 1 and axis != "hz":
        hz_per_unit = spec.hz[1] / f[1]
        sec = ax.secondary_xaxis("top", functions=(lambda o: o * hz_per_unit,
                                                   lambda v: v / hz_per_unit))
        sec.set_xlabel("frequency [Hz]", fontsize=8)
        sec.tick_params(labelsize=7)
    return ax


def plot_panel(record, section, spec, path=None, classification=None, peaks=None):
    """2 x 2 figure: the paper's two charts, the section and the spectrum."""
    fig, axes = plt.subplots(2, 2, figsize=(12, 8.5), constrained_layout=True)
    names = axis_names(record.system)
    plot_time_history(record.tau, record.delta, ax=axes[0, 0], color="C0", names=names)
    if names.band:
        axes[0, 0].legend(loc="lower right", fontsize=8)
    plot_phase_diagram(record.delta, record.ddelta, ax=axes[0, 1], color="C0", label="orbit",
                       names=names)
    axes[0, 1].plot(section.delta, section.ddelta, ".", ms=5, color="C3",
                    label="Poincare points")
    axes[0, 1].legend(loc="best", fontsize=8)
    plot_section(section, ax=axes[1, 0], orbit=(record.delta, record.ddelta), names=names)
    plot_spectrum(spec, ax=axes[1, 1], peaks=peaks, names=names)
    title = parameter_caption(record.system)
    if classification is not None:
        c = classification
        lam = ("" if c.lyapunov_per_period is None
               else rf", $\lambda_1 T$ = {c.lyapunov_per_period:.3g}")
        K = "" if c.zero_one_K is None else f", K = {c.zero_one_K:.2f}"
        regime = c.contact.get("regime", "")
        title += f"\nmotion: {c.label} ({c.confidence} confidence){lam}{K}; {regime}"
    fig.suptitle(title, fontsize=9)
    return finish(fig, path)
