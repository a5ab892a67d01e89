"""The grazing events of a branch: a periodic orbit touching a contact boundary.

A periodic orbit grazes a contact boundary where its smallest delta/b touches it: +1 is the
edge of tooth separation (the teeth leave the drive flank), -1 the back flank (reverse
contact); the levels are ``analysis.contact``'s edges.  Along a branch the grazing points are
the roots of

    g(p) = min over the orbit of delta/b  -  level,      level = +1 or -1.

The minimum is a stationary point of delta/b (delta is twice continuously differentiable: the
backlash force is continuous), so it is found as the crossing of ``d(delta/b)/dtau = 0`` inside
its RK4 step (``orbits.runs``: each trial an RK4 sub-step, as accurate as the integrator), with
delta/b evaluated there from the exact coefficients.  Together with the shooting residual this
is the extended system of a grazing orbit (orbit, ``delta(t*) = level``, ``delta'(t*) = 0``,
unknowns state, parameter and ``t*``); continuation solves it nested: ``t*`` exactly inside the
step for each orbit, the orbit by the corrector, and ``g = 0`` by regula falsi with the
Illinois modification along the arclength (``orbits.branch_events``, ``roots.illinois``) to
1e-8 in the parameter.

Smoothness at grazing: the force has a kink at ``delta/b = +-1``, so when the orbit starts to
cross the boundary the right-hand side is continuous with a jump in its derivative, and the
stroboscopic map stays continuously differentiable (its correction at a grazing of this degree
grows like the 5/2 power of the penetration; di Bernardo et al., *Piecewise-smooth Dynamical
Systems*, ch. 7), so the steps of a branch and the tangent predictor go through a grazing
point without a special step.  A trial sitting on the grazing orbit itself is another matter:
there Newton converges only linearly or cycles between the two sides of the kink (measured on
the face gear), and the locations solve such a trial again with more and damped iterations
(``arclength.AT_GRAZING``) or move it off the orbit (docs/orbits.md).
"""

from __future__ import annotations

from ..analysis.contact import BACK_EDGE, DRIVE_EDGE

SEPARATION_GRAZING = "separation grazing"  # min delta/b through +1
REVERSE_GRAZING = "reverse-contact grazing"  # min delta/b through -1
LEVELS = {SEPARATION_GRAZING: DRIVE_EDGE, REVERSE_GRAZING: BACK_EDGE}


def grazing_values(lo: float) -> dict[str, float]:
    """The grazing test functions at an orbit whose smallest delta/b is ``lo``."""
    return {kind: lo - level for kind, level in LEVELS.items()}


__all__ = ["LEVELS", "REVERSE_GRAZING", "SEPARATION_GRAZING", "grazing_values"]
