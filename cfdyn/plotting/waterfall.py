"""Waterfall and Campbell diagrams of a sweep campaign's stored spectra (issue 25, item 5).

Drawn from the per-point spectra a campaign stores (``cfdyn.campaign.physical``), without
integrating again.  Waterfall: frequency in mesh or pinion orders across, speed up, the
amplitude in colour on a log scale; the mesh harmonics ``h f_m`` as solid order lines and the
first pinion-rotation sidebands ``h f_m +- f_1`` dashed.  Campbell: speed across, frequency in
Hz up (each point's bins are its orders times ``z1 rpm / 60``), the mesh orders as rays from
the origin and the natural frequency ``omega_n / (2 pi)`` of the gear as a horizontal line.
"""

from __future__ import annotations

import numpy as np
from matplotlib.colors import LogNorm

from ..quantities import display_unit
from .output import finish
from .response import plt, wrap_title
from .sweeps import _edges


def plot_waterfall(data: dict, path=None, title: str = ""):
    """Draw ``data`` (``cfdyn.campaign.waterfall.waterfall_data``) to ``path``; returns the
    figure.  ``data["axis"]``: ``mesh`` or ``pinion`` (waterfall) or ``hz`` (Campbell)."""
    amp = np.asarray(data["amplitude"], dtype=float)  # (speeds, orders)
    speed, orders, z1 = data["speed"], data["orders"], data["pinion_teeth"]
    positive = amp[np.isfinite(amp) & (amp > 0)]
    top = positive.max() if positive.size else 1.0
    norm = LogNorm(vmin=top * 10 ** -data["decades"], vmax=top)
    shown = np.where(np.isfinite(amp), np.clip(amp, norm.vmin, None), np.nan)
    fig, ax = plt.subplots(figsize=(9, 6.5), constrained_layout=True)
    s_edges, o_edges = _edges(speed), _edges(orders)
    o_edges[0] = max(o_edges[0], 0.0)
    per_order = {"mesh": 1.0, "pinion": float(z1 or 1)}
    if data["axis"] == "hz":
        S, O = np.meshgrid(s_edges, o_edges, indexing="ij")
        mesh = ax.pcolormesh(S, O * z1 * S / 60.0, shown, norm=norm, cmap="viridis",
                             shading="flat")
        top_hz = orders[-1] * z1 * speed.max() / 60.0
        for h in range(1, int(orders[-1]) + 1):
            ax.plot([0, s_edges[-1]], [0, h * z1 * s_edges[-1] / 60.0], color="w", lw=0.6,
                    alpha=0.45)
            ax.annotate(f"{h} x f_m", (s_edges[-1], min(h * z1 * s_edges[-1] / 60, top_hz)),
                        color="w", fontsize=7, ha="right", va="bottom")
        fn = data.get("natural_frequency_hz")
        if fn is not None and fn < top_hz:
            ax.axhline(fn, color="orange", lw=1.0, ls="--",
                       label=f"natural frequency omega_n / 2 pi = {fn:,.0f} Hz")
            ax.legend(loc="upper left", fontsize=8)
        ax.set_xlim(s_edges[0], s_edges[-1])
        ax.set_ylim(0, top_hz)
        ax.set_xlabel(data["speed_label"])
        ax.set_ylabel("frequency [Hz]")
    else:
        k = per_order[data["axis"]]
        mesh = ax.pcolormesh(o_edges * k, s_edges, shown, norm=norm, cmap="viridis",
                             shading="flat")
        for h in range(1, int(orders[-1]) + 1):
            ax.axvline(h * k, color="w", lw=0.6, alpha=0.45)
            ax.annotate(f"{h} x f_m", (h * k, s_edges[-1]), color="w", fontsize=7,
                        ha="right", va="top", rotation=90)
            if z1:
                for side in (-1, 1):
                    ax.axvline((h + side / z1) * k, color="w", lw=0.5, ls="--", alpha=0.35)
        ax.set_xlim(0, orders[-1] * k)
        ax.set_ylim(s_edges[0], s_edges[-1])
        ax.set_xlabel(f"frequency [{data['axis']} orders]  (mesh harmonics solid, "
                      "+-1 pinion-order sidebands dashed)")
        ax.set_ylabel(data["speed_label"])
    for where in data.get("limits", []):
        line = ax.axvline if data["axis"] == "hz" else ax.axhline
        line(where["speed"], color="r", lw=1.0, ls=":")
    if data.get("limits"):
        from ..campaign.speed_quantities import limit_words

        for where in data["limits"]:
            ax.plot([], [], color="r", lw=1.0, ls=":", label=limit_words(where["direction"]))
        ax.legend(loc="upper left", fontsize=8)
    bar = fig.colorbar(mesh, ax=ax)
    bar.set_label(f"amplitude of {data['observable']} [{display_unit(data['unit'])}]")
    kind = "Campbell diagram" if data["axis"] == "hz" else "waterfall"
    ax.set_title(wrap_title(f"{kind} of {data['observable']} ({data['long_name']}), branch "
                            f"{data['branch']}; {title}", 110), fontsize=8)
    return finish(fig, path)
