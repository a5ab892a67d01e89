"""The per-speed physical quantities of a sweep campaign (issue 25, item 3): the dynamic
factor, the DTE, the peak accelerations and bearing forces against the pinion speed, omega_h
on the second axis, the reverse-contact speed of each branch marked."""

from __future__ import annotations

import numpy as np

from .output import finish
from .response import plt, wrap_title
from .sweeps import BRANCH_COLORS

PANELS = (
    ("dynamic factor K_v [-]", ("dynamic_factor",), False),
    ("DTE [µm]", ("dte_peak_to_peak_um", "dte_rms_um"), False),
    ("peak acceleration [m/s²]", ("ax1_peak_m_s2", "ay1_peak_m_s2", "ax2_peak_m_s2",
                                  "ay2_peak_m_s2"), True),
    ("peak bearing force [N]", ("Fx1_peak_N", "Fy1_peak_N", "Fx2_peak_N", "Fy2_peak_N"), True),
)
LABELS = {"dynamic_factor": "K_v", "dte_peak_to_peak_um": "peak to peak",
          "dte_rms_um": "rms (dynamic part)"}
STYLES = ("-", "--", "-.", ":")


def plot_quantities(data: dict, path=None, title: str = ""):
    """Draw ``data`` (``cfdyn.campaign.speed_quantities.speed_quantities``): one panel per
    quantity group against the pinion speed; up and down branches in their colours (up wide
    and faint beneath, down thin on top: where they agree both show), the quantities of a
    group by line style; each branch's reverse-contact speed dotted."""
    fig, axes = plt.subplots(len(PANELS), 1, figsize=(9, 10), sharex=True,
                             constrained_layout=True)
    speed = data["speed"]
    for ax, (ylabel, names, log) in zip(axes, PANELS, strict=True):
        for br in data["branches"]:
            color = BRANCH_COLORS.get(br["direction"], "0.35")
            for name, ls in zip(names, STYLES, strict=False):
                y = br["values"][name]
                if not np.isfinite(y).any():
                    continue
                label = LABELS.get(name, name.split("_")[0])
                up = br["direction"] != "down"  # wide beneath, so that an equal down shows
                ax.plot(speed, y, ls=ls, color=color, marker="." if up else "x",
                        ms=3, lw=2.2 if up else 0.9, alpha=0.55 if up else 1.0,
                        zorder=2 if up else 3, label=f"{label} ({br['direction']})")
            if br["limit"] is not None:
                ax.axvline(br["limit"], color=color, ls=":", lw=1.0)
        if log:
            ax.set_yscale("log")
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, ncol=2, loc="upper left")
    axes[0].axhline(1.0, color="0.5", lw=0.6)
    axes[-1].set_xlabel(data["speed_label"])
    per = data.get("rpm_per_omega_h")
    if per:
        top = axes[0].secondary_xaxis("top", functions=(lambda r: r / per, lambda w: w * per))
        top.set_xlabel("omega_h = Omega_h / omega_n [-]")
    limits = "; ".join(
        (f"reverse contact down to {br['limit']:,.0f} rpm (down" if br["direction"] == "down"
         else f"reverse contact from {br['limit']:,.0f} rpm ({br['direction']}") + ", dotted)"
        for br in data["branches"] if br["limit"] is not None)
    fig.suptitle(wrap_title(f"per-speed quantities over the recorded periods; "
                            f"{limits or 'no reverse contact in the range'}\n{title}", 110),
                 fontsize=8)
    return finish(fig, path)
