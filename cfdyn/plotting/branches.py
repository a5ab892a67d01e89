"""Continuation curves: max and min of delta/b over the orbit against the parameter, stable
solid and unstable dashed, special points marked and labelled.  Draws; computes nothing."""

from __future__ import annotations

import numpy as np

from .response import plt, wrap_title

MARKERS = {"fold": ("o", "C3"), "period-doubling": ("s", "C2"), "neimark-sacker": ("D", "C4")}


def _runs(stable):
    """(start, stop) index pairs of constant stability (each run shares its end point with the
    next, so the curve has no gap where stability changes)."""
    out, start = [], 0
    for i in range(1, len(stable) + 1):
        if i == len(stable) or stable[i] != stable[start]:
            out.append((start, min(i + 1, len(stable)), bool(stable[start])))
            start = i
    return out


def plot_branch(branch, ax=None, title: str = "", label: str | None = None, color="C0",
                path=None, over=None):
    """One branch on ``ax`` (a new figure when None), drawn over the brute-force points of
    the campaign ``over`` when given; returns the Figure."""
    fig = None
    if ax is None:
        fig, ax = plt.subplots(figsize=(8.5, 5), constrained_layout=True)
    if over is not None:
        plot_sweep_over(over, ax)
    p = np.asarray(branch.parameter)
    lo, hi = np.asarray(branch.min_delta), np.asarray(branch.max_delta)
    stable = branch.stable
    name = label or f"period-{branch.period} branch"
    for k, (a, b, st) in enumerate(_runs(stable)):
        ls = "-" if st else "--"
        lab = None
        if k < 2:
            lab = f"{name}, {'stable' if st else 'unstable'} (max and min of $\\delta/b$)"
        ax.plot(p[a:b], hi[a:b], ls, color=color, lw=1.4, label=lab)
        ax.plot(p[a:b], lo[a:b], ls, color=color, lw=1.0)
    for sp in branch.special:
        marker, c = MARKERS.get(sp.kind, ("x", "k"))
        i = int(np.argmin(np.abs(p - sp.parameter)))
        ax.plot([sp.parameter], [hi[i]], marker, color=c, ms=7, zorder=5)
        ax.annotate(f"{sp.kind}\n{branch.parameter_name} = {sp.parameter:.6g}",
                    (sp.parameter, hi[i]), xytext=(6, 6), textcoords="offset points",
                    fontsize=7)
    for level in (1.0, -1.0):
        ax.axhline(level, color="0.5", lw=0.8, ls=":")
    ax.set_xlabel(r"dimensionless mesh frequency $\omega_h$" if branch.parameter_name ==
                  "omega_h" else branch.parameter_name)
    ax.set_ylabel(r"max and min of $\delta/b$ over the orbit")
    ax.legend(loc="best", fontsize=7)
    if title:
        ax.set_title(wrap_title(title, 110), fontsize=8)
    fig = fig or ax.figure
    if path is not None:
        fig.savefig(path, dpi=150)
        plt.close(fig)
    return fig
def plot_sweep_over(camp, ax, markers=("^", "v")):
    """Brute-force orbit-diagram points of a campaign (max and min of delta/b of every point,
    by sweep direction) on ``ax``, beneath a continued branch."""
    colors = {"up": "C1", "down": "C2", "ic": "0.5"}
    for b, br in enumerate(camp.branches):
        d = br["direction"]
        mk = markers[0] if d == "up" else markers[1]
        ax.plot(camp.axis, camp["max_delta"][b], mk, ms=3.5, color=colors.get(d, "0.5"),
                alpha=0.8, label=f"brute-force sweep {d} (max and min of $\\delta/b$)")
        ax.plot(camp.axis, camp["min_delta"][b], mk, ms=3.5, color=colors.get(d, "0.5"),
                alpha=0.8)
    return ax
