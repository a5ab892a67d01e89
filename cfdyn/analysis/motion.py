"""The motion vocabulary: the labels of ``classify`` grouped into the classes that summaries and
figures show.

Labels (``cfdyn.analysis.classify``): ``fixed point``, ``period-n``, ``period>N``,
``quasi-periodic``, ``chaotic``, ``aperiodic``, ``diverged``; an empty label is a point that
failed or is pending.
"""

from __future__ import annotations

MOTION_CLASSES = ("fixed point", "period-1", "period-2", "period-n", "quasi-periodic",
                  "chaotic", "other", "failed")


def motion_class(label: str) -> str:
    """The class of a motion label: period-1 and period-2 by name, any other period-n as
    ``period-n``, the other labels as they are or ``other``, no label as ``failed``."""
    if label in ("fixed point", "period-1", "period-2", "quasi-periodic", "chaotic"):
        return label
    if label.startswith("period-"):
        return "period-n"
    return "other" if label else "failed"
