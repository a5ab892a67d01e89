"""The paper's panel figures: one column per compared value, four rows (time history chart,
phase diagram, Poincare section at the forcing period, spectrum), each column titled with its
classification.  Draws computed cases (``cfdyn.campaign.panels.compute_panels``); computes
nothing."""

from __future__ import annotations

import textwrap

from .output import finish
from .panel import plot_section, plot_spectrum
from .response import plot_phase_diagram, plot_time_history, plt


def draw_panels(cases: list[dict], axis_name: str, caption: str = "", path=None):
    """The figure of ``cases`` (those with a record are drawn, the skipped ones are named in
    the title); saved to ``path`` when given.  Returns the Figure."""
    shown = [c for c in cases if "record" in c]
    n = max(1, len(shown))
    fig, axes = plt.subplots(4, n, figsize=(4.6 * n, 14), constrained_layout=True,
                             squeeze=False)
    for j, c in enumerate(shown):
        rec, cl = c["record"], c["classification"]
        plot_time_history(rec.tau, rec.delta, ax=axes[0, j], color="C0")
        rpm = "" if c["rpm"] is None else f" ({c['rpm']:,.0f} rpm)"
        lam = cl["lyapunov_per_period"]
        head = "" if axis_name == "omega_h" else f"{axis_name} = {c[axis_name]:g}, "
        axes[0, j].set_title(
            f"{head}$\\omega_h$ = {c['omega_h']:g}{rpm}\n"
            f"{cl['label']}, {cl['contact'].get('regime', '')}"
            + ("" if lam is None else f", $\\lambda_1 T$ = {lam:.2g}"), fontsize=9)
        plot_phase_diagram(rec.delta, rec.ddelta, ax=axes[1, j], color="C0")
        plot_section(c["section"], ax=axes[2, j], orbit=(rec.delta, rec.ddelta))
        axes[2, j].set_title("section at the forcing period", fontsize=9)
        plot_spectrum(c["spectrum"], ax=axes[3, j], peaks=c["peaks"], max_order=4.0)
        axes[3, j].set_title("spectrum of delta/b", fontsize=9)
    skipped = [f"{axis_name} = {c[axis_name]:g}: {c['skipped']}" for c in cases
               if "skipped" in c]
    width = max(60, 45 * n)
    lines = [w for part in caption.split("\n") for w in textwrap.wrap(part, width)]
    lines += textwrap.wrap("not shown: " + "; ".join(s[:140] for s in skipped), width) \
        if skipped else []
    fig.suptitle("\n".join(lines), fontsize=9)
    return finish(fig, path, dpi=110)
