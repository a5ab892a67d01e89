"""The figures of an attractor search: where the starts went (the basins) beside the
attractors' phase diagrams, and the attractors tracked over omega_h with their stacked basin
fractions and P(double-sided impact) (docs/attractors.md)."""

from __future__ import annotations

import numpy as np
from matplotlib.colors import ListedColormap
from matplotlib.patches import Patch

from .output import finish
from .response import plt, wrap_title

COLORS = ("C0", "C1", "C2", "C4", "C5", "C6", "C8", "C9")
DIVERGED_COLOR, UNSETTLED_COLOR = "k", "0.75"


def _name(a, k) -> str:
    return (f"A{k + 1}: {a.label}, {a.regime or 'no backlash'}, basin {a.fraction:.3f} "
            f"+- {a.stderr:.3f}")


def plot_attractors(res, path=None, title=""):
    """Left: the starts in the plane of two states, coloured by the attractor each reached
    (an image for a grid of starts: the basins), black where the response diverged, grey
    where it did not settle.  Right: each attractor's phase diagram, d(delta/b)/dtau against
    delta/b (the paper's convention), with its stroboscopic points."""
    fig, (ax, ph) = plt.subplots(1, 2, figsize=(12, 5.2), constrained_layout=True)
    colors = [COLORS[k % len(COLORS)] for k in range(len(res.attractors))]
    names = res.state_names
    if res.grid is not None:
        axes, x1, x2 = res.grid
        img = res.assignment.reshape(len(x2), len(x1)).astype(float)
        code = img + 2  # not settled (-2) -> 0, diverged (-1) -> 1, attractor k -> k + 2
        cmap = ListedColormap([UNSETTLED_COLOR, DIVERGED_COLOR, *colors])
        dx1, dx2 = (x1[1] - x1[0]) / 2, (x2[1] - x2[0]) / 2
        ax.imshow(code, origin="lower", cmap=cmap, vmin=-0.5, vmax=len(colors) + 1.5,
                  extent=(x1[0] - dx1, x1[-1] + dx1, x2[0] - dx2, x2[-1] + dx2),
                  aspect="auto", interpolation="nearest")
        i1, i2 = names.index(axes[0]), names.index(axes[1])
    else:
        i1, i2 = 0, 1
        for k, c in enumerate(colors):
            sel = res.assignment == k
            ax.plot(res.starts[sel, i1], res.starts[sel, i2], ".", ms=3, color=c)
        for code, c in ((-1, DIVERGED_COLOR), (-2, UNSETTLED_COLOR)):
            sel = res.assignment == code
            ax.plot(res.starts[sel, i1], res.starts[sel, i2], ".", ms=3, color=c)
    for a, c in zip(res.attractors, colors, strict=True):
        ax.plot(a.sections[:, i1], a.sections[:, i2], "*", ms=12, mec="k", color=c)
    ax.set_xlabel(f"{names[i1]} at tau = 0 (start, dimensionless)")
    ax.set_ylabel(f"{names[i2]} at tau = 0 (start, dimensionless)")
    ax.set_title("where each start ends (stars: the attractors' sections)", fontsize=9)
    for a, c in zip(res.attractors, colors, strict=True):
        if a.curve is not None:
            ph.plot(a.curve[0], a.curve[1], "-", lw=1.2, color=c)
    for level in (1.0, -1.0):
        ph.axvline(level, color="0.5", lw=0.8, ls=":")
    ph.set_xlabel(r"$\delta/b$")
    ph.set_ylabel(r"$d(\delta/b)/d\tau$")
    ph.set_title("the attractors (phase diagrams)", fontsize=9)
    handles = [Patch(color=c, label=_name(a, k))
               for k, (a, c) in enumerate(zip(res.attractors, colors, strict=True))]
    if res.diverged:
        handles.append(Patch(color=DIVERGED_COLOR, label=f"diverged: {res.diverged}"))
    if res.unsettled:
        handles.append(Patch(color=UNSETTLED_COLOR, label=f"not settled: {res.unsettled}"))
    ph.legend(handles=handles, fontsize=7, loc="best")
    fig.suptitle(wrap_title(title or f"{res.model}: attractors at omega_h = {res.omega_h:g} "
                            f"from {len(res.starts)} starts", 120), fontsize=9)
    return finish(fig, path)


def plot_tracked_attractors(res, path=None, title=""):
    """Global continuation in three panels over omega_h.  Top: the continued branch tree
    (max and min of delta/b, stable solid, unstable dashed, special points) with the smallest
    delta/b of each attractor found (a marker per attractor, coloured by its contact regime,
    filled where a start reached it, hollow where only a seed or probe did).  Middle: the
    basin fractions stacked, one bar a value, each attractor's share coloured by its regime
    there (shades of it per attractor), grey for starts that did not settle, black for
    diverged.  Bottom: the
    probability of double-sided impact (reverse contact) after a random start with two
    standard errors, and the up and down sweep limits of reverse contact where known."""
    from .branches import plot_branch, separate_labels
    from .sweeps import REGIME_COLORS, REGIME_LABELS

    fig, (top, mid, low) = plt.subplots(3, 1, figsize=(9, 10.5), sharex=True,
                                        constrained_layout=True,
                                        gridspec_kw={"height_ratios": [1.3, 1.0, 0.7]})
    w = np.asarray(res.values, float)
    for b in res.branches:
        plot_branch(b, ax=top, separate=False)  # the labels moved apart once, at the end
    regime_color = dict(zip(REGIME_LABELS, REGIME_COLORS, strict=True))
    for i, (r, ts) in enumerate(zip(res.results, res.tracks, strict=True)):
        for a, _ in zip(r.attractors, ts, strict=True):
            c = regime_color.get(a.regime, "0.4")
            top.plot([w[i]], [a.min_delta], "o", ms=4.5, mec="k", mew=0.5,
                     color=c if a.count else "none", zorder=6)
    for reg in REGIME_LABELS:
        top.plot([], [], "o", ms=4.5, mec="k", mew=0.5, color=regime_color[reg],
                 label=f"an attractor's min delta/b: {reg}")
    top.plot([], [], "o", ms=4.5, mec="k", mew=0.5, color="none",
             label="an attractor no start reached (seed or probe)")
    handles, labels = top.get_legend_handles_labels()
    unique = dict(zip(labels, handles, strict=True))  # one entry a line style (two branches)
    top.legend(unique.values(), unique.keys(), loc="best", fontsize=6.5)
    top.set_xlabel("")
    top.set_title("continued orbits and the attractors found", fontsize=9)

    f = res.fractions()
    regimes = res.track_attribute("regime")
    width = np.diff(w).min() if w.size > 1 else 1.0
    n = np.array([len(r.starts) for r in res.results], float)
    shade = set()
    for i in range(w.size):  # one stacked bar a value, each attractor coloured by its regime
        bottom = 0.0
        drawn: dict[str, int] = {}  # a second attractor of a regime in the bar is lighter
        for t in sorted(range(res.n_tracks), key=lambda t: (_rank(regimes[t, i]), t)):
            if f[t, i] <= 0:
                continue
            reg = regimes[t, i]
            shade.add(reg)
            k = drawn.get(reg, 0)
            drawn[reg] = k + 1
            mid.bar(w[i], f[t, i], width=0.9 * width, bottom=bottom,
                    color=regime_color.get(reg, "0.4"), alpha=max(0.4, 1.0 - 0.2 * k),
                    edgecolor="k", lw=0.3)
            bottom += f[t, i]
        for share, color in ((res.results[i].unsettled / n[i], UNSETTLED_COLOR),
                             (res.results[i].diverged / n[i], DIVERGED_COLOR)):
            if share:
                mid.bar(w[i], share, width=0.9 * width, bottom=bottom, color=color, lw=0)
                bottom += share
    handles = [Patch(color=regime_color[r], label=f"attractors with {r}")
               for r in REGIME_LABELS if r in shade]
    handles += [Patch(color=UNSETTLED_COLOR, label="not settled"),
                Patch(color=DIVERGED_COLOR, label="diverged")]
    mid.legend(handles=handles, fontsize=7, loc="lower left")
    mid.set_ylim(0, 1)
    mid.set_ylabel("basin fraction (stacked)")
    mid.set_title(f"basin fractions of {int(n[0])} Sobol starts at each speed (a segment an "
                  "attractor)", fontsize=9)

    p, e = res.probability()
    low.errorbar(w, p, yerr=2 * e, fmt="o-", color=REGIME_COLORS[2], ms=3.5, lw=1.2,
                 capsize=2, label="P(double-sided impact), +- 2 standard errors")
    lim = res.limits
    if lim is not None:
        for value, ls, name in ((lim.limit_up, "-", "up"), (lim.limit_down, "--", "down")):
            if value is not None:
                for ax in (top, mid, low):
                    ax.axvline(value, color="k", lw=1.0, ls=ls)
                low.plot([], [], ls, color="k", lw=1.0,
                         label=f"{name} sweep: reverse contact from omega_h = {value:.5g}")
        if lim.limit_up is None and lim.limit_down is None:
            low.plot([], [], " ", label="up and down sweeps: no reverse contact in the range")
    low.set_ylim(-0.05, 1.05)
    low.set_ylabel("P(double-sided impact)")
    low.set_xlabel(r"$\Omega_h/\omega_n$ (omega_h)")
    low.legend(fontsize=7, loc="best")
    fig.suptitle(wrap_title(title or f"{res.model}: attractors over omega_h", 120), fontsize=9)
    separate_labels(top)
    return finish(fig, path)


def _rank(regime) -> int:
    from .sweeps import REGIME_LABELS

    return REGIME_LABELS.index(regime) if regime in REGIME_LABELS else 3


__all__ = ["plot_attractors", "plot_tracked_attractors"]
