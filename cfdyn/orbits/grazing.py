"""Exact extrema of delta/b over a periodic orbit, and the grazing events of a branch.

A periodic orbit grazes a contact boundary where its smallest delta/b touches it: +1 is the
edge of tooth separation (the teeth leave the drive flank), -1 the back flank (reverse
contact).  Along a branch the grazing points are the roots of

    g(p) = min over the orbit of delta/b  -  level,      level = +1 or -1.

The minimum is a stationary point of delta/b (delta is twice continuously differentiable: the
backlash force is continuous), so it is found as the crossing of ``d(delta/b)/dtau = 0`` inside
its RK4 step (``cfdyn.integrate.rk4.refine_section``: each trial an RK4 sub-step, as accurate as
the integrator), with delta/b evaluated there from the exact coefficients.  Together with the
shooting residual this is the extended system of a grazing orbit (orbit, ``delta(t*) = level``,
``delta'(t*) = 0``, unknowns state, parameter and ``t*``); continuation solves it nested: ``t*``
exactly inside the step for each orbit, the orbit by the corrector, and ``g = 0`` by the secant
method along the arclength (``continuation._locate``) to 1e-8 in the parameter.

Smoothness at grazing: the force has a kink at ``delta/b = +-1``, so when the orbit starts to
cross the boundary the right-hand side is continuous with a jump in its derivative, and the
stroboscopic map stays continuously differentiable (its correction at a grazing of this degree
grows like the 5/2 power of the penetration; di Bernardo et al., *Piecewise-smooth Dynamical
Systems*, ch. 7), so Newton and the tangent predictor go through a grazing point without a
special step.  ``g`` itself is smooth there.
"""

from __future__ import annotations

import numpy as np

from ..analysis.contact import contact_regime
from ..analysis.poincare import observables_at
from ..response import advance, stride_for

SEPARATION_GRAZING = "separation grazing"  # min delta/b through +1
REVERSE_GRAZING = "reverse-contact grazing"  # min delta/b through -1
LEVELS = {SEPARATION_GRAZING: 1.0, REVERSE_GRAZING: -1.0}
CANDIDATES = 3  # stationary points refined on each side (the lowest and highest few)


def orbit_extent(system, y, periods: int):
    """``(min, max, regime)`` of delta/b over the orbit through ``y`` (a state at tau = 0) of
    ``periods`` forcing periods: the extrema located inside their steps, the contact regime
    from them (None for a model without backlash)."""
    z = np.ascontiguousarray(y, dtype=float).copy()
    n_steps = periods * system.steps_per_period
    seg = advance(system, z, 0, n_steps, 1, section=("ddelta", 0.0, 0),
                  max_sections=min(n_steps, 200_000))
    samples = seg.obs[:, 0]
    lo, hi = seg.delta_range
    sec = seg.sections
    if sec.shape[0]:
        step = np.minimum(sec[:, 0].astype(np.int64), samples.size - 1)
        approx = samples[step]
        order = np.argsort(approx)
        pick = np.unique(np.concatenate([order[:CANDIDATES], order[-CANDIDATES:]]))
        exact = observables_at(system, sec[pick, 0] * system.dt, sec[pick, 1:])[:, 0]
        lo, hi = min(lo, float(exact.min())), max(hi, float(exact.max()))
    regime = contact_regime(samples[::stride_for(system, 32)], (lo, hi)).regime \
        if system.has_backlash else None
    return lo, hi, regime


def grazing_values(lo: float) -> dict[str, float]:
    """The grazing test functions at an orbit whose smallest delta/b is ``lo``."""
    return {kind: lo - level for kind, level in LEVELS.items()}


__all__ = ["LEVELS", "REVERSE_GRAZING", "SEPARATION_GRAZING", "grazing_values",
           "orbit_extent"]
