"""The figure of a tolerance study: the histogram of each limit speed over the samples with
its 5, 50 and 95 % quantiles (and the user's speed), and the first-order sensitivity of each
sampled parameter.  Draws ``campaign.tolerance.tolerance_summary`` and the samples' limits;
computes nothing."""

from __future__ import annotations

import numpy as np

from .output import finish
from .response import plt, wrap_title


def plot_tolerance(summary: dict, limits: dict, path=None, title: str = ""):
    """``limits``: name -> the samples' values (rpm, NaN where none)."""
    keys = [k for k in summary["limits"] if np.isfinite(limits[k]).any()]
    fig, axes = plt.subplots(2, max(1, len(keys)), figsize=(4.8 * max(1, len(keys)), 7.5),
                             constrained_layout=True, squeeze=False)
    for j, key in enumerate(keys):
        row = summary["limits"][key]
        y = limits[key][np.isfinite(limits[key])]
        ax = axes[0, j]
        ax.hist(y, bins=max(5, int(np.sqrt(y.size))), color="C0", alpha=0.8)
        for q, ls in (("q05", ":"), ("q50", "-"), ("q95", ":")):
            ax.axvline(row[q], color="k", ls=ls, lw=1.0,
                       label=f"{int(q[1:])} % quantile {row[q]:,.0f} rpm")
        if "below_rpm" in summary:
            ax.axvline(summary["below_rpm"], color="r", lw=1.2,
                       label=f"{summary['below_rpm']:,.0f} rpm: {100 * row['fraction_below']:.1f}"
                             " % of the samples below")
        ax.set_xlabel(f"{row['what']} [rpm]")
        ax.set_ylabel("samples")
        ax.set_title(f"{row['found']} of {summary['done']} samples have one in the range",
                     fontsize=9)
        ax.legend(fontsize=7)
        ax = axes[1, j]
        names = list(row["sensitivity"])
        ax.bar(names, [row["sensitivity"][n] for n in names], color="C1")
        ax.set_ylim(0, 1)
        ax.set_ylabel("first-order sensitivity index [-]")
        ax.set_title(row["what"], fontsize=9)
    spread = ", ".join(f"{k} ~ {v}" for k, v in summary["sampling"].items())
    fig.suptitle(wrap_title(f"tolerance study: {summary['samples']} quasi-random samples "
                            f"(Sobol, seed {summary['seed']}) of {spread}\n{title}", 110),
                 fontsize=8)
    return finish(fig, path)
