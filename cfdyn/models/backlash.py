"""The backlash nonlinearity shared by every model with a gap (MODEL.md Eq. 12, unit half gap).

Jitted with ``inline="always"``: each model's cached driver inlines them, so there is one
definition and no cached twin to go stale.
"""

from __future__ import annotations

from numba import njit


@njit(inline="always")
def backlash(delta):
    """``f(delta)`` of Eq. 12 with unit half gap: ``delta - 1`` in drive contact, ``delta + 1``
    in back contact, 0 in separation."""
    if delta > 1.0:
        return delta - 1.0
    if delta < -1.0:
        return delta + 1.0
    return 0.0


@njit(inline="always")
def backlash_slope(delta):
    """``f'(delta)``: 1 in contact, 0 in separation (Eq. 12)."""
    return 1.0 if (delta > 1.0 or delta < -1.0) else 0.0


def static_delta(force: float, kbar: float) -> float:
    """Inverse of ``kbar f(delta) = force`` on the contact side (0 for zero force)."""
    if force > 0.0:
        return 1.0 + force / kbar
    if force < 0.0:
        return -1.0 + force / kbar
    return 0.0
