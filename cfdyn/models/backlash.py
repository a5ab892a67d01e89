"""The backlash nonlinearity shared by every model with a gap (docs/model.md Eq. 12, unit half gap).

Jitted with ``inline="always"``: each model's cached driver inlines them, so there is one
definition.  numba invalidates a cached driver only when its own file changes, so an edit here
leaves the drivers that inline it stale: run ``cfdyn clear-cache`` after editing this file (CI
uses a fresh ``NUMBA_CACHE_DIR``; ``cfdyn.kernel_cache`` says where the entries are).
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


@njit(inline="always")
def tangent_slope(delta, side_hint):
    """``f'(delta)`` for the variational equations.  ``side_hint`` is the last column of the
    table of every model with backlash: 0 on the table (decide from the state), and inside a
    step split at a kink (``cfdyn.integrate.rk4.rk4_run``) the side of the sub-step, 1 back
    contact, 2 separated, 3 drive contact.  The ends of the two sub-steps lie on the kink
    itself, where the state alone cannot say which slope applies; taking the wrong one there
    is an O(h) error of the monodromy matrix at every contact change (measured: 3.5e-3 in the
    multipliers of the sdof gear pair), while the state, whose right-hand side is continuous,
    does not notice."""
    if side_hint == 0.0:
        return backlash_slope(delta)
    return 0.0 if side_hint == 2.0 else 1.0


def static_delta(force: float, kbar: float) -> float:
    """Inverse of ``kbar f(delta) = force`` on the contact side (0 for zero force)."""
    if force > 0.0:
        return 1.0 + force / kbar
    if force < 0.0:
        return -1.0 + force / kbar
    return 0.0
