"""Orbit (bifurcation) diagrams: parameter against section points, with a regime strip.

Up and down sweeps in two colours (hysteresis shows where they differ); beneath, a strip per
branch coloured by motion type and one by contact regime; the delta/b = +-1 lines; a secondary
axis in pinion rpm when the parameter is omega_h.
"""

from __future__ import annotations

import numpy as np
from matplotlib.colors import ListedColormap
from matplotlib.patches import Patch

from ..analysis.motion import motion_class
from .branches import axis_label
from .output import finish
from .response import plt, wrap_title

BRANCH_COLORS = {"up": "C0", "down": "C3", "ic": "0.35"}
REGIME_COLORS = ["#4daf4a", "#ffbf00", "#e41a1c"]  # no impact, single-, double-sided
REGIME_LABELS = ["no impact", "single-sided impact", "double-sided impact"]
MOTION_COLORS = {"fixed point": "#c7e9c0", "period-1": "#9ecae1", "period-2": "#3182bd",
                 "period-n": "#08519c",
                 "quasi-periodic": "#fd8d3c", "chaotic": "#a50f15", "other": "#bdbdbd",
                 "failed": "#000000"}


def _edges(x):
    x = np.asarray(x, dtype=float)
    if x.size == 1:
        return np.array([x[0] - 0.5, x[0] + 0.5])
    mid = 0.5 * (x[1:] + x[:-1])
    return np.concatenate([[x[0] - (mid[0] - x[0])], mid, [x[-1] + (x[-1] - mid[-1])]])


def plot_orbit_diagram(camp, path=None, title: str | None = None, rpm_per_unit: float | None =
                       None, ylabel: str | None = None, branch_filter=None):
    """The figure of ``cfdyn bifurcation`` for a one-axis campaign (or one axis-2 value)."""
    spec = camp.spec
    x = camp.axis
    branches = [b for b, br in enumerate(camp.branches)
                if branch_filter is None or branch_filter(br)]
    n_strips = len(branches)
    backlash = bool(np.any(camp["regime"][branches] >= 0)) or spec.model in (
        "bending-torsion", "torsional", "sdof")
    per = 2 if backlash else 1
    fig = plt.figure(figsize=(11, 6.5 + 0.35 * n_strips), constrained_layout=True)
    gs = fig.add_gridspec(1 + per * n_strips, 1, height_ratios=[10] + [0.7] * (per * n_strips))
    ax = fig.add_subplot(gs[0])
    if backlash:
        ax.axhspan(-1, 1, color="0.92", zorder=0)
        for level in (1, -1):
            ax.axhline(level, color="0.45", lw=0.8, ls="--", zorder=1)
    handles = []
    seen = set()
    for b in branches:
        br = camp.branches[b]
        xs, ys = camp.section_points(b)
        d = br["direction"]
        ax.plot(xs, ys, color=BRANCH_COLORS[d], alpha=0.9, zorder=3 if d == "up" else 2,
                marker="." if xs.size < 20000 else ",", ms=2.5 if d == "up" else 4.5,
                mfc=BRANCH_COLORS[d] if d == "up" else "none", ls="none")
        if br["ic"] == 0:
            ls = "-" if d == "up" else ":"
            ax.plot(x, camp["max_delta"][b], ls, color=BRANCH_COLORS[d], lw=0.8, zorder=2)
            ax.plot(x, camp["min_delta"][b], ls, color=BRANCH_COLORS[d], lw=0.8, zorder=2)
        if d not in seen:
            seen.add(d)
            name = {"up": "sweep up (continued)", "down": "sweep down (continued)",
                    "ic": "random initial conditions"}[d]
            handles.append(plt.Line2D([], [], color=BRANCH_COLORS[d], marker="o", ls="none",
                                      ms=4, label=name))
    sec_name = {"forcing": "section at the forcing period", "mesh": "section at the mesh period",
                "max": "maxima of delta/b"}[spec.section]
    obs = r"$\delta/b$" if backlash else "$x$"
    ax.set_ylabel(ylabel or f"{obs} ({sec_name})".replace("delta/b", "x" if not backlash
                                                           else "delta/b"))
    handles.append(plt.Line2D([], [], color="0.3", lw=0.8,
                              label=f"min and max of {obs} over the orbit"))
    if backlash:
        handles.append(Patch(color="0.92", label=r"backlash $|\delta/b| \leq 1$"))
    ax.legend(handles=handles, loc="best", fontsize=8, framealpha=0.9)
    ax.set_xlim(_edges(x)[0], _edges(x)[-1])
    ax.tick_params(labelbottom=False)
    if spec.axes[0].name == "omega_h" and rpm_per_unit:
        sec = ax.secondary_xaxis("top", functions=(lambda w: w * rpm_per_unit,
                                                   lambda r: r / rpm_per_unit))
        sec.set_xlabel("pinion speed [rpm]")
    elif spec.axes[0].name == "rpm" and rpm_per_unit:
        sec = ax.secondary_xaxis("top", functions=(lambda r: r / rpm_per_unit,
                                                   lambda w: w * rpm_per_unit))
        sec.set_xlabel(r"dimensionless mesh frequency $\omega_h$")
    ax.set_title(wrap_title(title or "", 130), fontsize=9)
    # strips
    mclasses = list(MOTION_COLORS)
    mcmap = ListedColormap([MOTION_COLORS[k] for k in mclasses])
    rcmap = ListedColormap([*REGIME_COLORS, "#000000"])
    edges = _edges(x)
    last = None
    for k, b in enumerate(branches):
        d = camp.branches[b]["direction"]
        mcode = np.array([[mclasses.index(motion_class(lbl)) for lbl in camp["label"][b]]])
        rcode = camp["regime"][b].astype(int).copy()
        rcode[rcode < 0] = 3
        strips = [(mcode, mcmap, len(mclasses) - 1, "motion")]
        if backlash:
            strips.append((rcode[None, :], rcmap, 3, "contact"))
        for j, (codes, cmap, vmax, what) in enumerate(strips):
            sax = fig.add_subplot(gs[1 + per * k + j], sharex=ax)
            sax.pcolormesh(edges, [0, 1], codes, cmap=cmap, vmin=0, vmax=vmax)
            sax.set_yticks([0.5])
            sax.set_yticklabels([f"{what} ({d})"], fontsize=7)
            sax.tick_params(labelbottom=False, length=0)
            last = sax
    if last is not None:
        last.tick_params(labelbottom=True)
        name = spec.axes[0].name
        last.set_xlabel(axis_label(spec.model, name))
    present = {motion_class(lbl) for lbl in np.ravel(camp["label"][branches])}
    leg = [Patch(color=MOTION_COLORS[k], label=k) for k in mclasses if k in present]
    regimes = set(np.ravel(camp["regime"][branches]).astype(int))
    leg += [Patch(color=REGIME_COLORS[i], label=REGIME_LABELS[i]) for i in range(3)
            if i in regimes]
    # "outside": the constrained layout makes room for it, so the figure is drawn once
    fig.legend(handles=leg, loc="outside lower center", ncol=min(6, len(leg)), fontsize=8,
               frameon=False)
    return finish(fig, path)
