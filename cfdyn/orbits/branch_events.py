"""Special points between two neighbouring points of a branch: which test functions changed
sign, and where on the arclength each is zero.

Special points (``floquet``: folds, period doublings, Neimark-Sacker points; ``grazing``: the
orbit touching a contact boundary) are detected by a sign change of a test function between
neighbouring points and located along the arclength by regula falsi with the Illinois
modification and a final secant step (``roots.illinois``; each trial a corrected point) to
``loc_tol`` in the parameter.
"""

from __future__ import annotations

import numpy as np

from ..errors import CfdynError
from . import floquet
from .arclength import AT_GRAZING, BranchPoint, branch_point, correct, point_without_tangent
from .branch import SpecialPoint
from .floquet import NEIMARK_SACKER
from .grazing import LEVELS
from .roots import illinois


def crossed(pt: BranchPoint, new: BranchPoint) -> list[str]:
    """The kinds of special point whose test function changed sign from ``pt`` to ``new``."""
    return floquet.crossings(pt.tests, new.tests, pt.mu, new.mu) + [
        k for k in LEVELS if k in pt.tests and pt.tests[k] * new.tests[k] < 0]


def locate(fam, kind, pt: BranchPoint, u1, ds1, cfg):
    """The root of the test function of ``kind`` on the arclength between ``pt`` and the next
    point ``u1``, where it changes sign (``roots.illinois``, each trial a corrected point
    whose last run also gives its extent: a grazing's test function then needs no tangent);
    None where the trials fail or (Neimark-Sacker) no complex pair crosses the circle.
    Without the Illinois modification regula falsi stalls on a strongly curved test
    function, one end fixed: a separation grazing, where min delta/b falls from +1 fast once
    the teeth part, stopped 2.8e-5 short in omega_h after 60 trials (min delta/b = 1.00008;
    k = 0.15, n1 = 2)."""
    grazing = kind in LEVELS

    def value(sigma):
        u_pred = pt.u + sigma * pt.t
        step = correct(fam, u_pred, pt.t, pt.u, sigma, cfg.tol, pt.J, extent=True)
        if step is None:  # at a grazing Newton converges only linearly (rate about 1/2)
            step = correct(fam, u_pred, pt.t, pt.u, sigma, cfg.tol, None, AT_GRAZING,
                           extent=True)
        if step is None:
            return None, None
        u, M, s, _, _, extent = step
        try:
            if grazing and extent is not None:  # its test function needs no tangent
                p = point_without_tangent(u, M, s, extent, pt.t[-1])
            else:
                p = branch_point(fam, u, M, s, pt.t, extent)
        except CfdynError:
            return None, None
        return p.tests[kind], p

    b = float(np.dot(pt.t, u1 - pt.u)) or ds1
    fb, end = value(b)
    if fb is None:
        return None

    def converged(lo, hi, fc):
        width = abs(hi - lo)
        return (width * fam.width * max(abs(pt.t[-1]), 1e-3) < cfg.loc_tol or fc == 0.0
                or width < 1e-14)

    at = illinois(value, 0.0, pt.tests[kind], b, fb, converged, best=(fb, end))
    if at is None:
        return None
    n = pt.u.size - 1
    smooth = floquet.crossing_multiplier_at(kind, at.mu) if kind in floquet.KINDS else True
    if kind == NEIMARK_SACKER and not smooth:
        return None  # no complex pair on the circle: a neutral saddle, not a torus
    lo, hi, _ = at.extent
    return SpecialPoint(kind, float(at.u[n] * fam.width), at.mu, at.u[:n].copy(), lo, hi,
                        fam.steps, smooth=smooth)


__all__ = ["crossed", "locate"]
