"""The housing vibration figure (the paper's Fig. 12): displacement, velocity and
acceleration of the pinion support in X over one mesh period, one column per pinion speed,
the curve-face gear beside the face gear.  Draws computed cases
(``cfdyn.campaign.vibration.compute_vibration``); computes nothing."""

from __future__ import annotations

from .output import finish
from .response import plt, wrap_title

ROWS = (("disp_x1", "displacement x1 [µm]"), ("vel_x1", "velocity x1 [mm/s]"),
        ("ax1", "acceleration x1 [m/s²]"))
STYLES = {"curve-face gear": dict(color="C0", lw=1.4), "face gear (k = 0)":
          dict(color="C1", lw=1.0)}


def draw_vibration(cases: list[dict], axis_name: str, caption: str = "", path=None):
    """The figure of ``cases``: rows displacement, velocity, acceleration; columns the
    speeds; each gear over the first mesh period of its recorded forcing period."""
    n = max(1, len(cases))
    fig, axes = plt.subplots(3, n, figsize=(4.4 * n, 9), constrained_layout=True,
                             squeeze=False)
    for j, c in enumerate(cases):
        for g in c["gears"]:
            if "skipped" in g:
                continue
            m = g["samples_per_mesh"] + 1
            for i, (name, ylabel) in enumerate(ROWS):
                ax = axes[i, j]
                ax.plot(g["time_ms"][:m], g["signals"][name][:m], label=f"{g['gear']}, "
                        f"omega_h = {g['omega_h']:.4g}", **STYLES.get(g["gear"], {}))
                ax.set_ylabel(ylabel)
                ax.grid(alpha=0.3)
        axes[0, j].set_title(f"{c[axis_name]:g} rpm", fontsize=10)
        axes[-1, j].set_xlabel("time in the mesh period [ms]")
        axes[0, j].legend(fontsize=7, loc="best")
    fig.suptitle(wrap_title("pinion bearing (housing) vibration in X over one mesh period, "
                            f"as the paper's Fig. 12\n{caption}", 120), fontsize=8)
    return finish(fig, path)
