"""The last step of every figure function: save and close, or hand the figure back open."""

from __future__ import annotations

import matplotlib.pyplot as plt


def finish(fig, path, dpi: int = 150):
    """Save ``fig`` to ``path`` (PNG or PDF, by its suffix) at ``dpi`` and close it (a
    command's figure is not kept open); with ``path`` None, return it open for the caller to
    draw on or show.  Returns ``fig`` either way."""
    if path is not None:
        fig.savefig(path, dpi=dpi)
        plt.close(fig)
    return fig
