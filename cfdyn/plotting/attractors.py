"""The figure of an attractor search: where the starts went (the basins) beside the
attractors' phase diagrams (docs/attractors.md)."""

from __future__ import annotations

from matplotlib.colors import ListedColormap
from matplotlib.patches import Patch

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
    if path is not None:
        fig.savefig(path, dpi=150)
        plt.close(fig)
    return fig


__all__ = ["plot_attractors"]
