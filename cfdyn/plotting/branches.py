"""Continuation curves: max and min of delta/b (or of the first state for a model without
backlash) over the orbit against the parameter, stable solid and unstable dashed, special
points marked and labelled at their own orbit.  Branches switched at period doublings are drawn
with the branch they come from, one colour per period.  Draws; computes nothing."""

from __future__ import annotations

import numpy as np

from ..orbits.grazing import LEVELS
from .output import finish
from .response import plt, wrap_title

MARKERS = {"fold": ("o", "C3"), "period-doubling": ("s", "k"), "neimark-sacker": ("D", "C4"),
           "separation grazing": ("^", "C1"), "reverse-contact grazing": ("v", "C3")}
SHORT = {"fold": "F", "period-doubling": "PD", "neimark-sacker": "NS",
         "separation grazing": "G+1", "reverse-contact grazing": "G-1"}
AT_MINIMUM = tuple(LEVELS)  # the grazings, marked at min delta/b
BRANCH_COLORS = ("C0", "C1", "C2", "C9", "C6", "C5", "C8")


def _runs(stable):
    """(start, stop) index pairs of constant stability (each run shares its end point with the
    next, so the curve has no gap where stability changes)."""
    out, start = [], 0
    for i in range(1, len(stable) + 1):
        if i == len(stable) or stable[i] != stable[start]:
            out.append((start, min(i + 1, len(stable)), bool(stable[start])))
            start = i
    return out


def parameter_label(name: str, unit: str | None = None) -> str:
    """The x label of a parameter axis."""
    if name == "omega_h":
        return r"dimensionless mesh frequency $\omega_h$"
    if name == "rpm":
        return "pinion speed [rpm]"
    return f"{name} [{unit}]" if unit and unit != "1" else f"{name} (dimensionless)"


def axis_label(model: str, name: str) -> str:
    """The label of a campaign axis: ``name [unit]`` with the parameter's unit
    (``cfdyn.params.parameter_label``)."""
    from ..params import parameter_label as units_of

    return parameter_label(name, units_of(model, name)[1])


def plot_branch(branch, ax=None, title: str = "", label: str | None = None, path=None,
                over=None, value: str = r"$\delta/b$", backlash: bool = True,
                unit: str | None = None, located=None, separate: bool = True):
    """A branch and every branch switched from it on ``ax`` (a new figure when None), drawn
    over the brute-force points of the campaign ``over`` when given; returns the Figure.
    ``value`` names the plotted state (delta/b for the gear models).  ``located``: None, or
    a function of a special point giving the parameter its label prints instead of the
    branch's own (``(value, digits)``, or None to keep it): a value solved again on a finer
    grid than the branch was walked on, as the command prints it.  ``separate``: move the
    special points' labels apart (``separate_labels``) here, last; a caller that draws more
    on the figure afterwards passes False and calls it itself when done.  A special point
    labelled already on ``ax`` (by an earlier call: branches of one tree) is not labelled
    again."""
    fig = None
    if ax is None:
        fig, ax = plt.subplots(figsize=(8.5, 5), constrained_layout=True)
    if over is not None:
        plot_sweep_over(over, ax)
    periods = sorted({b.period for _, b in branch.tree()})
    kinds, styles = set(), {p: set() for p in periods}
    span = np.ptp([p for _, b in branch.tree() for p in b.parameter] or [0.0]) or 1.0
    labelled = [t.xy[0] for t in _point_labels(ax)]  # the special points labelled so far
    for _, b in branch.tree():
        color = BRANCH_COLORS[periods.index(b.period) % len(BRANCH_COLORS)]
        styles[b.period] |= _draw_one(ax, b, color, 0.03 * span, labelled, located)
        kinds |= {sp.kind for sp in b.special}
    # one legend entry per line drawn: the period's colour, solid stable and dashed unstable
    for period in periods:
        name = label if (label and period == branch.period) else f"period-{period} branch"
        for st in sorted(styles[period], reverse=True):
            ax.plot([], [], "-" if st else "--", lw=1.4,
                    label=f"{name}, {'stable' if st else 'unstable'} "
                          f"(max and min of {value})",
                    color=BRANCH_COLORS[periods.index(period) % len(BRANCH_COLORS)])
    for kind in sorted(kinds):
        marker, c = MARKERS.get(kind, ("x", "k"))
        ax.plot([], [], marker, color=c, mfc="none", mew=1.4, ls="none",
                label=f"{kind} ({SHORT.get(kind, kind)}), located")
    if backlash:
        for level in (1.0, -1.0):
            ax.axhline(level, color="0.5", lw=0.8, ls=":")
    ax.margins(y=0.12)  # room for the labels of the special points
    ax.set_xlabel(parameter_label(branch.parameter_name, unit))
    ax.set_ylabel(f"max and min of {value} over the orbit")
    entries = len(ax.get_legend_handles_labels()[1])
    if entries > LEGEND_INSIDE:  # a long legend beside the axes, where it covers no curve
        ax.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=7)
    else:
        ax.legend(loc="best", fontsize=7)
    if title:
        ax.set_title(wrap_title(title, 110), fontsize=8)
    if separate:
        separate_labels(ax)  # last: in the layout of everything else on the figure
    fig = fig or ax.figure
    return finish(fig, path)


LEGEND_INSIDE = 8  # legend entries that still fit inside the axes ("best" place)
# where a special point's label may go, in turn: up right (the default), down right, up left,
# down left of its marker (offset in points, rotation, alignment)
LABEL_PLACES = (((4, 5), 30, "left", "bottom"), ((4, -5), -30, "left", "top"),
                ((-4, 5), -30, "right", "bottom"), ((-4, -5), 30, "right", "top"))


def separate_labels(ax) -> None:
    """Move each special point's label that would overlap a label placed before it, a
    special point's marker or the legend, or leave the axes, to the first of
    ``LABEL_PLACES`` where it does none of these (the least overlap where every place does):
    two special points close in the parameter but not in delta/b (a fold next to a grazing)
    keep both labels legible and their markers free.  Measured at the axes' limits as they
    are now, in the figure's layout (run here once more than at drawing)."""
    from matplotlib.transforms import Bbox

    labels = _point_labels(ax)
    if not labels:
        return
    ax.autoscale_view()  # the limits the labels are drawn at (else a stale view: no extents)
    layout = ax.figure.get_layout_engine()
    if layout is not None:  # the axes where the layout puts them, not where they start
        layout.execute(ax.figure)
    renderer = None  # the figure's own, whatever the backend

    def overlap(a, b):
        common = Bbox.intersection(a, b)
        return 0.0 if common is None else common.width * common.height

    frame = ax.get_window_extent(renderer)
    r = 4.0 * ax.figure.dpi / 72.0  # a marker's half width (6 points wide, and its edge)
    placed = [Bbox.from_extents(x - r, y - r, x + r, y + r)
              for x, y in ax.transData.transform([t.xy for t in labels])]
    if ax.get_legend() is not None:  # a legend inside the axes is in the way too
        placed.append(ax.get_legend().get_window_extent(renderer))
    for t in labels:
        best = None
        for place in LABEL_PLACES:
            _put(t, place)
            box = t.get_window_extent(renderer)
            cost = sum(overlap(box, other) for other in placed) + \
                box.width * box.height - overlap(box, frame)  # and what leaves the axes
            if best is None or cost < best[0]:
                best = (cost, place, box)
            if cost == 0.0:
                break
        _put(t, best[1])
        placed.append(best[2])


def _put(label, place) -> None:
    """Put a special point's label at one of ``LABEL_PLACES``."""
    offset, rotation, ha, va = place
    label.set_position(offset)
    label.set_rotation(rotation)
    label.set_ha(ha)
    label.set_va(va)


POINT_LABEL = "special-point label"  # the gid of the labels ``separate_labels`` may move


def _point_labels(ax) -> list:
    """The special points' labels on ``ax`` (not a caller's own annotations)."""
    return [t for t in ax.texts if t.get_gid() == POINT_LABEL]


def _with_special_points(b):
    """The branch's parameter, min, max and stability with each located special point put in
    between the two points it was found between, so that stability changes at the located
    point, not at the next computed one."""
    p, lo, hi = list(b.parameter), list(b.min_delta), list(b.max_delta)
    st = [bool(x) for x in b.stable]
    for sp in sorted((s for s in b.special if 0 <= s.after < len(p) - 1 and
                      np.isfinite(s.max_delta)), key=lambda s: -s.after):
        k = sp.after + 1
        p.insert(k, sp.parameter)
        lo.insert(k, sp.min_delta)
        hi.insert(k, sp.max_delta)
        st.insert(k, st[k])  # the located point starts the run after it
    return np.array(p), np.array(lo), np.array(hi), np.array(st, dtype=bool)


def _draw_one(ax, b, color, label_gap, labelled, located=None):
    """One branch's curves and special points; returns the stabilities drawn."""
    if not len(b):
        return set()
    p, lo, hi, stable = _with_special_points(b)
    for a, c, st in _runs(stable):
        ls = "-" if st else "--"
        ax.plot(p[a:c], hi[a:c], ls, color=color, lw=1.4)
        ax.plot(p[a:c], lo[a:c], ls, color=color, lw=1.0)
    for sp in sorted(b.special, key=lambda s: s.parameter):
        marker, c = MARKERS.get(sp.kind, ("x", "k"))
        y = sp.min_delta if sp.kind in AT_MINIMUM else sp.max_delta
        if not np.isfinite(y):
            y = hi[int(np.argmin(np.abs(p - sp.parameter)))]
        ax.plot([sp.parameter], [y], marker, color=c, ms=6, zorder=5, mfc="none", mew=1.4)
        if all(abs(sp.parameter - x) >= label_gap for x in labelled):  # not over another
            shown = None if located is None else located(sp)
            text = f"{sp.parameter:.6g}" if shown is None else f"{shown[0]:.{shown[1]}f}"
            offset, rotation, ha, va = LABEL_PLACES[0]
            ax.annotate(f"{SHORT.get(sp.kind, sp.kind)} {text}", (sp.parameter, y),
                        xytext=offset, textcoords="offset points", fontsize=7,
                        rotation=rotation, ha=ha, va=va, gid=POINT_LABEL)
            labelled.append(sp.parameter)
    return set(bool(x) for x in stable)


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
