"""The RK4 grid's error of a located value, and the uncertainty reported with it (issue 23,
docs/orbits.md "Two grids and error bars").

A located point (a grazing, a fold, a period doubling, a Neimark-Sacker point; a band end of
``cfdyn limit``, a special point of ``cfdyn continue``, a point of a limit or fold curve) is
a root of the discrete model on the grid of ``h`` (``steps`` a mesh period).  Solved again on
the grid of ``h/2``, Richardson extrapolation of the two gives the error of the value on
``h``: RK4 is of order 4, also through the kinks of the backlash force (split at each kink,
docs/accuracy.md), so ``w_h - w = C h^4`` and::

    grid_error = |w_h - w_(h/2)| * 2^4 / (2^4 - 1) = 16/15 |w_h - w_(h/2)|

The reported uncertainty is ``loc_tol + GRID_SAFETY * grid_error``: the location tolerance
and the grid's error with a margin for a grid not yet in the asymptotic range.  With a
``target``, the grid is halved until the estimated error of the value reported is below it
(``refined``), at most ``MAX_REFINEMENTS`` times.
"""

from __future__ import annotations

RICHARDSON = 16.0 / 15.0  # 2^p / (2^p - 1), p = 4
GRID_SAFETY = 2.0
MAX_REFINEMENTS = 4  # a target refines the grid at most 2^4 = 16 times


def richardson_error(coarse: float, fine: float) -> float:
    """The error of ``coarse`` (on h) from its value ``fine`` on h/2."""
    return abs(coarse - fine) * RICHARDSON


def uncertainty(loc_tol: float, grid_error: float | None) -> float:
    """``loc_tol + GRID_SAFETY * grid_error`` (the location tolerance alone without one)."""
    return loc_tol + (GRID_SAFETY * grid_error if grid_error is not None else 0.0)


def refined(solve, found, steps: int, target: float | None = None):
    """``(point, grid_error)``: ``found`` (a point on ``steps`` a mesh period, with a
    ``parameter``) and the error of its parameter, from ``solve(2 * steps)`` (the point on the
    grid twice as fine, or None).  With ``target``: while the error is above it, the finer
    point becomes the one reported and the grid is halved again, the point reported at most
    ``2^MAX_REFINEMENTS`` times finer than ``found``.  Where a finer solve fails, the last
    point whose error is known is reported with it (None where there is none)."""
    known = (found, None)  # the last point whose error is known, with it
    point = found
    for k in range(MAX_REFINEMENTS + 1):
        finer = solve(2 * steps)
        if finer is None:
            return known
        known = (point, richardson_error(point.parameter, finer.parameter))
        if target is None or known[1] <= target or k == MAX_REFINEMENTS:
            return known
        point, steps = finer, 2 * steps
    return known


__all__ = ["GRID_SAFETY", "MAX_REFINEMENTS", "RICHARDSON", "refined", "richardson_error",
           "uncertainty"]
