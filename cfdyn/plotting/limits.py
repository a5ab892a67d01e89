"""Figures of the reverse-contact limit: the search sweep, limit charts and regime maps."""

from __future__ import annotations

import numpy as np
from matplotlib.colors import ListedColormap
from matplotlib.patches import Patch

from ..analysis.motion import motion_class
from .branches import axis_label
from .output import finish
from .response import plt, wrap_title
from .sweeps import REGIME_COLORS, REGIME_LABELS

BAND_COLORS = {"separation": REGIME_COLORS[1], "double-sided impact": REGIME_COLORS[2]}
DIRECTION_COLORS = {"up": "C0", "down": "C3"}


def plot_limit_bands(res, path=None, title=""):
    """The bands of ``cfdyn limit`` per sweep direction (a strip below) over what they were
    found on (above): the continued branch tree for the grazing method (max and min of
    delta/b, stable solid, unstable dashed, special points marked; the sweeps' jumps as arrows
    from the orbit left to the orbit landed on), the up and down sweeps' smallest delta/b for
    the sweep method; each band end marked where it lies (a grazing at delta/b = +-1)."""
    from .branches import plot_branch, separate_labels

    fig, (ax, strip) = plt.subplots(2, 1, figsize=(11, 6.6), sharex=True,
                                    gridspec_kw={"height_ratios": [4, 1.2]},
                                    constrained_layout=True)
    if res.method == "grazing":
        plot_branch(res.branch, ax=ax, located=_located_ends(res), separate=False)
        ax.set_xlabel("")
        for d, p in res.paths.items():
            jumps = [c for c in p.changes if c.cause != "grazing"]
            for c in jumps:
                ax.annotate("", xy=(c.omega_h, c.after), xytext=(c.omega_h, c.before),
                            arrowprops={"arrowstyle": "-|>", "color": DIRECTION_COLORS[d],
                                        "lw": 1.3})
            if jumps:
                kinds = ", ".join(sorted({c.cause for c in jumps}))
                ax.plot([], [], color=DIRECTION_COLORS[d], marker=r"$\uparrow$", ls="none",
                        label=f"sweep {d}: jump of min $\\delta/b$ ({kinds})")
            for k, sw in enumerate(p.swept):
                lo, hi = sorted((sw.omega_h, sw.end))
                ax.axvspan(lo, hi, color=DIRECTION_COLORS[d], alpha=0.07, lw=0,
                           label=(f"sweep {d}: on no continued orbit (swept)" if k == 0
                                  else None))
    else:
        w = np.asarray(res.sweep_omega_h)
        ax.plot(w, res.sweep_min_delta_up, "o-", ms=3, color=DIRECTION_COLORS["up"],
                label=r"sweep up: smallest $\delta/b$")
        ax.plot(w, res.sweep_min_delta_down, "s--", ms=4, mfc="none",
                color=DIRECTION_COLORS["down"], label=r"sweep down: smallest $\delta/b$")
        for level in (1.0, -1.0):
            ax.axhline(level, color="0.5", lw=0.8, ls=":")
        ax.set_ylabel(r"smallest $\delta/b$ of the steady response")
        for bnd in res.bands:
            for end in (bnd.enter, bnd.leave):
                if end.min_delta_before is None:
                    continue
                ax.annotate("", xy=(end.omega_h, end.min_delta_after),
                            xytext=(end.omega_h, end.min_delta_before),
                            arrowprops={"arrowstyle": "-|>", "lw": 1.3,
                                        "color": DIRECTION_COLORS[bnd.direction]})
    rows = {"up": 1.0, "down": 0.0}
    for bnd in res.bands:
        y = rows[bnd.direction] + (0.2 if bnd.kind == "separation" else -0.2)
        lo, hi = bnd.low.omega_h, bnd.high.omega_h
        strip.plot([lo, hi], [y, y], lw=7, solid_capstyle="butt", color=BAND_COLORS[bnd.kind])
        for end in (bnd.enter, bnd.leave):
            if end.cause in ("range end", "not followed further"):
                continue
            if end.cause == "grazing":
                strip.plot(end.omega_h, y, "|", ms=14, mew=2, color="k")
            else:
                dx = 0.012 * (res.range[1] - res.range[0]) * (1 if bnd.direction == "up" else -1)
                strip.annotate("", xy=(end.omega_h + dx, y), xytext=(end.omega_h, y),
                               arrowprops={"arrowstyle": "-|>", "color": "k", "lw": 1.5})
    strip.set_yticks([0.0, 1.0], ["sweep down", "sweep up"])
    strip.set_ylim(-0.55, 1.55)
    strip.set_xlim(*res.range)
    strip.set_xlabel(r"dimensionless mesh frequency $\omega_h$")
    handles = [Patch(color=BAND_COLORS[k], label=f"band of {k}") for k in BAND_COLORS
               if any(b.kind == k for b in res.bands)]
    causes = {e.cause for b in res.bands for e in (b.enter, b.leave)}
    if "grazing" in causes:
        handles.append(plt.Line2D([], [], color="k", marker="|", ls="none", ms=10, mew=2,
                                  label="band end at a grazing"))
    if causes - {"grazing", "range end", "not followed further"}:
        handles.append(plt.Line2D([], [], color="k", marker=r"$\rightarrow$", ls="none",
                                  ms=10, label="band end at a jump (the sweep's way)"))
    strip.legend(handles=handles, fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    if res.rpm_per_omega_h:
        k = res.rpm_per_omega_h
        sec = ax.secondary_xaxis("top", functions=(lambda x: x * k, lambda r: r / k))
        sec.set_xlabel("pinion speed [rpm]")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    ax.set_title(wrap_title(title, 100), fontsize=8)
    separate_labels(ax)  # in the figure's final layout
    return finish(fig, path)


BAND_OF_GRAZING = {"separation grazing": "separation",
                   "reverse-contact grazing": "double-sided impact"}
NEAR_END = 1e-4  # a walk's grazing and the band end solved from it: this close in omega_h
# (farther, the command redoes the walk on the default grid: grazing_limits.POLISH_MOVE)


def _located_ends(res):
    """The labels of the walk's grazings: each band end the command located at a grazing
    (solved again on the default grid, as it prints it), to the digits its uncertainty
    supports, instead of the walk grid's own value (which differs by the walk grid's error,
    some 1e-6)."""
    ends = [(b.kind, e) for b in res.bands for e in (b.enter, b.leave) if e.cause == "grazing"]

    def located(sp):
        kind = BAND_OF_GRAZING.get(sp.kind)
        near = [e for k, e in ends if k == kind and abs(e.omega_h - sp.parameter) <= NEAR_END]
        if not near:
            return None
        end = min(near, key=lambda e: abs(e.omega_h - sp.parameter))
        return end.omega_h, end.decimals()

    return located


def plot_limit_chart(camp, path=None, title=""):
    """Limit speed against axis 1 (e.g. k) for each value of axis 2 (e.g. n1), with the
    stored uncertainty of each point as an error bar (visible for the sweep method's 1e-3)."""
    fig, ax = plt.subplots(figsize=(8.5, 5.2), constrained_layout=True)
    x = camp.axis
    name2 = camp.spec.axes[1].name if camp.axis2 is not None else None
    use_rpm = not np.all(np.isnan(camp["limit_rpm_up"]))
    failed = []
    for b, br in enumerate(camp.branches):
        lab = "" if name2 is None else f"{name2} = {camp.axis2[br['index2']]:g}"
        color = f"C{b % 10}"
        up = camp["limit_rpm_up"][b] if use_rpm else camp["limit_up"][b]
        down = camp["limit_rpm_down"][b] if use_rpm else camp["limit_down"][b]
        sep = camp["separation_rpm_up"][b] if use_rpm else camp["separation_up"][b]
        ax.errorbar(x, up, yerr=_error_bars(camp, "limit", "up", b, use_rpm), fmt="o-",
                    capsize=2, color=color, label=f"reverse contact, up {lab}")
        ax.errorbar(x, down, yerr=_error_bars(camp, "limit", "down", b, use_rpm), fmt="s--",
                    mfc="none", capsize=2, color=color, label=f"reverse contact, down {lab}")
        ax.plot(x, sep, "^:", ms=4, color=color, alpha=0.7, label=f"separation onset {lab}")
        skipped = np.where(camp["status"][b] == 2)[0]
        if skipped.size:
            failed.append((f"{lab}: " if lab else "") + f"{camp.axis_name} = " +
                          ", ".join(f"{x[i]:g}" for i in skipped))
        none = (camp["status"][b] == 1) & np.isnan(camp["limit_up"][b])
        if none.any():
            top = camp.spec.limit_range[1]
            if use_rpm:
                per = np.nanmax(camp["limit_rpm_up"] / camp["limit_up"])
                top = top * per if np.isfinite(per) else top
            ax.plot(x[none], np.full(none.sum(), top), "^", ms=9, color=color, mfc="none",
                    label=f"no reverse contact up to the range end {lab}")
    from ..models import get_model
    from ..params import specs
    from .branches import parameter_label

    spec = specs(get_model(camp.spec.model).params_class).get(camp.axis_name)
    ax.set_xlabel(parameter_label(camp.axis_name, None if spec is None else spec.unit))
    ax.set_ylabel("pinion speed [rpm]" if use_rpm
                  else r"limit: dimensionless mesh frequency $\omega_h$")
    note = ""
    if failed:
        note = "\n" + wrap_title("not computed (invalid geometry): " + "; ".join(failed), 110)
    ax.set_title(wrap_title(title, 110) + note, fontsize=8)
    ax.legend(fontsize=7, ncol=2)
    ax.grid(alpha=0.3)
    return finish(fig, path)


def _error_bars(camp, name, direction, b, use_rpm):
    """The stored uncertainty of ``name`` (limit, separation) ``direction`` of branch ``b``
    as error bars, in rpm where the chart is (NaN where none was stored: an older file)."""
    unc = np.asarray(camp[f"{name}_uncertainty_{direction}"][b], float)
    if use_rpm:
        unc = unc * camp[f"{name}_rpm_{direction}"][b] / camp[f"{name}_{direction}"][b]
    return np.where(np.isfinite(unc), unc, 0.0)


def plot_regime_map(camp, path=None, title="", direction="up", curves=None):
    """Two-axis campaign (axis 1 omega_h, axis 2 e.g. k) coloured by contact regime, with the
    non-period-1 motion types hatched and the reverse-contact limit curve overlaid; ``curves``
    (``LimitCurve``s followed in axis 2) are drawn over it as the exact boundaries."""
    x, y = camp.axis, camp.axis2
    nb = len(y)
    regime = np.full((nb, x.size), -1.0)
    motion = np.full((nb, x.size), "", dtype=object)
    for b, br in enumerate(camp.branches):
        if br["direction"] != direction or br["ic"] != 0:
            continue
        regime[br["index2"]] = camp["regime"][b]
        motion[br["index2"]] = camp["label"][b]
    fig, ax = plt.subplots(figsize=(10, 5.5), constrained_layout=True)

    def edges(v):
        v = np.asarray(v, float)
        if v.size == 1:
            return np.array([v[0] - 0.5, v[0] + 0.5])
        m = 0.5 * (v[1:] + v[:-1])
        return np.concatenate([[2 * v[0] - m[0]], m, [2 * v[-1] - m[-1]]])

    cmap = ListedColormap(["#000000", *REGIME_COLORS])
    ax.pcolormesh(edges(x), edges(y), regime + 1, cmap=cmap, vmin=0, vmax=3)
    other = np.vectorize(lambda s: motion_class(s) not in ("period-1", "failed"))(motion)
    if other.any():
        xx, yy = np.meshgrid(x, y)
        ax.plot(xx[other], yy[other], "x", color="k", ms=4, label="not period-1")
    limit = [x[np.argmax(r == 2)] if np.any(r == 2) else np.nan for r in regime]
    ax.plot(limit, y, "w-o", ms=3, lw=1.5, label="reverse-contact limit (first double-sided)")
    styles = {"separation grazing": ("C1", "exact separation onset (grazing of +1)"),
              "reverse-contact grazing": ("k", "exact reverse-contact limit (grazing of -1)")}
    for c in curves or ():
        color, lab = styles.get(c.kind, ("m", c.kind))
        seg = np.asarray(c.segment)
        for k in sorted(set(seg)):
            on = seg == k
            ax.plot(np.asarray(c.omega_h)[on], np.asarray(c.values)[on], "-", color=color,
                    lw=2.2, label=lab if k == min(seg) else None)
    ax.set_xlabel(r"dimensionless mesh frequency $\omega_h$")
    ax.set_ylabel(axis_label(camp.spec.model, camp.spec.axes[1].name))
    handles = [Patch(color=REGIME_COLORS[i], label=REGIME_LABELS[i]) for i in range(3)]
    h, _ = ax.get_legend_handles_labels()
    ax.legend(handles=handles + h, fontsize=7, loc="upper right", framealpha=0.9)
    ax.set_title(wrap_title(title + f" (sweep {direction})", 130), fontsize=8)
    return finish(fig, path)


def plot_limit_curves(curves, labels, path=None, title="", unit: str | None = None,
                      what: str = "limit"):
    """Curves of ``cfdyn.orbits.limit_curve.LimitCurve`` (``what``: "limit" for grazing
    curves, stable solid and unstable dashed; "fold" for fold curves, all solid): omega_h, in
    rpm where the model has a gear geometry, against the followed parameter, one curve per
    label.  Values without a point are drawn where they are, in the curve's colour, at the
    edge of the axes: a triangle at the top where the range holds no such point (no reverse
    contact), a cross at the bottom where the geometry is invalid or the search failed; a
    bar marks the last valid geometry."""
    stability = what == "limit"
    fig, ax = plt.subplots(figsize=(8.5, 5.2), constrained_layout=True)
    use_rpm = any(r is not None for c in curves for r in c.rpm_per_omega_h)
    at_edge = ax.get_xaxis_transform()  # x in data, y in axes fractions
    drawn = {"dashed": False, "none": False, "invalid": False, "failed": False, "edge": False}
    placed: dict[tuple[bool, float], int] = {}
    for k, (c, lab) in enumerate(zip(curves, labels, strict=True)):
        color = f"C{k % 10}"
        name = f"{c.kind} {lab}".strip()
        if len(c):
            q = np.asarray(c.values)
            y = np.asarray(c.omega_h) * (np.asarray(c.rpm_per_omega_h, dtype=float)
                                         if use_rpm else 1.0)
            stable, seg = c.stable, np.asarray(c.segment)
            first = True
            for i in range(len(q) - 1):
                if seg[i] != seg[i + 1]:
                    continue
                dashed = stability and not (stable[i] and stable[i + 1])
                drawn["dashed"] |= dashed
                ax.plot(q[i:i + 2], y[i:i + 2], "--" if dashed else "-", color=color,
                        label=name if first else None)
                first = False
            ax.plot(q, y, "o", ms=3, color=color, label=name if first else None)
        for v, why in c.gaps:
            kind = ("invalid" if "geometry" in why or "allowed" in why else
                    "none" if why.startswith("no ") else "failed")
            drawn[kind] = True
            stacked = placed.get((kind == "none", v), 0)  # markers at one value: stacked
            placed[(kind == "none", v)] = stacked + 1
            lift = 0.045 * stacked
            ax.plot([v], [0.96 - lift if kind == "none" else 0.04 + lift],
                    "^" if kind == "none" else "x",
                    ms=7, mew=2, color=color, transform=at_edge, clip_on=False)
        for e in c.edges:
            i = c.values.index(e)
            drawn["edge"] = True
            ax.plot([e], [np.asarray(c.omega_h)[i] * (c.rpm_per_omega_h[i] if use_rpm else 1)],
                    "|", ms=14, mew=2, color=color)
    grey = {"color": "0.3", "ls": "none"}
    if drawn["dashed"]:
        ax.plot([], [], "-", color="k", label="stable orbit")
        ax.plot([], [], "--", color="k", label="unstable orbit")
    if drawn["none"]:
        ax.plot([], [], "^", **grey, label=f"no {curves[0].kind} in the searched range")
    if drawn["invalid"]:
        ax.plot([], [], "x", mew=2, **grey, label="invalid geometry or value (not computed)")
    if drawn["failed"]:
        ax.plot([], [], "x", mew=2, **grey, label="search failed")
    if drawn["edge"]:
        ax.plot([], [], "|", ms=10, mew=2, **grey, label="last valid geometry")
    from .branches import parameter_label

    ax.set_xlabel(parameter_label(curves[0].name, unit) if curves else "")
    ax.set_ylabel(f"{what} pinion speed [rpm]" if use_rpm else f"{what} " + r"$\omega_h$")
    ax.set_title(wrap_title(title, 120), fontsize=8)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    return finish(fig, path)
