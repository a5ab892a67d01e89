"""A periodic orbit: its time history and phase diagram over one period (the paper's two
charts) and its Floquet multipliers against the unit circle.  Draws; computes nothing."""

from __future__ import annotations

import numpy as np

from .output import finish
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
    plot_multipliers(orbit.multipliers, axes[2])
    fig.suptitle(parameter_caption(record.system) + f"\nperiod-{orbit.period} orbit by "
                 f"shooting, {verdict}, closes to {orbit.residual:.1e}", fontsize=9)
    return finish(fig, path)


LOG_RADIUS_BELOW = 0.05  # largest |mu| under which the plain plane would show a dot at 0


def plot_multipliers(mu, ax):
    """Floquet multipliers against the unit circle.  Where every |mu| is below
    ``LOG_RADIUS_BELOW`` (strongly damped gears: 1e-19 and less) they are drawn on a
    log-radius plane instead, the angle kept and ``|mu| = 10^-D`` ... ``1`` mapped to radius
    0 ... 1, with a circle per decade step, so that they do not all sit on the origin."""
    mu = np.asarray(mu, dtype=complex)
    r = np.abs(mu)
    t = np.linspace(0.0, 2.0 * np.pi, 400)
    largest = float(r.max()) if r.size else 0.0
    ax.plot(np.cos(t), np.sin(t), color="0.5", lw=0.8, label="unit circle, |$\\mu$| = 1")
    if r.size and largest < LOG_RADIUS_BELOW:
        decades = int(min(np.ceil(-np.log10(max(float(r[r > 0].min(initial=largest)),
                                                   1e-300))), 300))
        decades = max(decades, 2)
        step = max(1, int(np.ceil(decades / 4)))
        for k in range(step, decades, step):
            rho = 1.0 - k / decades
            ax.plot(rho * np.cos(t), rho * np.sin(t), color="0.8", lw=0.6)
            ax.annotate(f"$10^{{-{k}}}$", (rho * np.cos(0.8), rho * np.sin(0.8)), fontsize=7,
                        color="0.4")
        rho = np.clip(1.0 + np.log10(np.maximum(r, 1e-300)) / decades, 0.0, None)
        ang = np.angle(mu)
        ax.plot(rho * np.cos(ang), rho * np.sin(ang), "o", color="C3", ms=5,
                label="Floquet multipliers (log radius)")
        ax.set_xlabel(f"log radius 1 + log$_{{10}}$|$\\mu$|/{decades}, angle arg $\\mu$")
        ax.set_ylabel("")
    else:
        ax.plot(mu.real, mu.imag, "o", color="C3", ms=5, label="Floquet multipliers")
        ax.set_xlabel("Re $\\mu$")
        ax.set_ylabel("Im $\\mu$")
    ax.axhline(0.0, color="0.8", lw=0.6)
    ax.axvline(0.0, color="0.8", lw=0.6)
    ax.set_aspect("equal")
    ax.set_xlim(-1.3, 1.3)
    ax.set_ylim(-1.3, 1.3)
    ax.set_title(f"multipliers: largest |$\\mu$| = {largest:.3g}", fontsize=10)
    ax.legend(loc="upper right", fontsize=7)
    return ax
