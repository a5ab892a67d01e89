"""A periodic orbit: its time history and phase diagram over one period (the paper's two
charts) and its Floquet multipliers against the unit circle.  Draws; computes nothing."""

from __future__ import annotations

import numpy as np

from .response import axis_names, parameter_caption, plot_phase_diagram, plot_time_history, plt


def plot_periodic_orbit(orbit, record, path=None):
    """The orbit (``cfdyn.orbits.shooting.Orbit``) with ``record``, one period of it from its
    state; stable orbits solid, unstable dashed.  Returns the Figure."""
    names = axis_names(record.system)
    style = "-" if orbit.stable else "--"
    verdict = "stable" if orbit.stable else "unstable"
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6), constrained_layout=True,
                             gridspec_kw={"width_ratios": [1.3, 1.0, 0.8]})
    label = f"period-{orbit.period} orbit ({verdict})"
    plot_time_history(record.tau, record.delta, ax=axes[0], color="C0", ls=style, label=label,
                      names=names)
    axes[0].legend(loc="lower right", fontsize=8)
    plot_phase_diagram(record.delta, record.ddelta, ax=axes[1], color="C0", ls=style,
                       label=label, names=names)
    ax = axes[2]
    t = np.linspace(0.0, 2.0 * np.pi, 400)
    ax.plot(np.cos(t), np.sin(t), color="0.5", lw=0.8, label="unit circle")
    mu = orbit.multipliers
    ax.plot(mu.real, mu.imag, "o", color="C3", ms=5, label="Floquet multipliers")
    ax.axhline(0.0, color="0.8", lw=0.6)
    ax.axvline(0.0, color="0.8", lw=0.6)
    ax.set_aspect("equal")
    ax.set_xlim(-1.3, 1.3)
    ax.set_ylim(-1.3, 1.3)
    ax.set_xlabel("Re $\\mu$")
    ax.set_ylabel("Im $\\mu$")
    ax.set_title(f"multipliers: largest |$\\mu$| = {orbit.spectral_radius:.3g}", fontsize=10)
    ax.legend(loc="upper right", fontsize=7)
    fig.suptitle(parameter_caption(record.system) + f"\nperiod-{orbit.period} orbit by "
                 f"shooting, {verdict}, closes to {orbit.residual:.1e}", fontsize=9)
    if path is not None:
        fig.savefig(path, dpi=150)
        plt.close(fig)
    return fig
