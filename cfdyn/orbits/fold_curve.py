"""Fold curves: every fold of the period-1 branch followed in a second parameter (``cfdyn
continue --follow``), the boundaries of the region where the up and down sweeps differ.

A fold orbit solves ``P_{omega_h, Q}(y) - y = 0`` and ``det(M - I) = 0`` (a multiplier at
+1; ``curve_family.FoldCondition``), followed in ``Q`` like a limit curve
(``limit_curve``: secant predictor, Newton on ``(y, omega_h)``, a failed step halved).  A fold
curve ends, with the reason, where Newton fails: typically where two folds meet in a cusp and
the hysteresis vanishes.
"""

from __future__ import annotations

import numpy as np

from ..models.base import default_steps_per_mesh
from .continuation import continuation
from .curve_family import CurveFamily, FoldCondition
from .floquet import FOLD
from .limit_curve import LimitCurve, append_point, checked_range, follow_to


def fold_curves(instance, name: str, start: float, stop: float, omega_range=(0.05, 1.5),
                points: int = 11, tol: float = 1e-10, steps_per_mesh: int | None = None
                ) -> list[LimitCurve]:
    """Every fold of the period-1 branch over ``omega_range`` at ``name = start``, each
    followed in ``name`` to ``stop`` (the boundaries of the region where the up and down
    sweeps differ).  A fold curve ends, with the reason, where Newton fails: typically where
    two folds meet in a cusp and the hysteresis vanishes."""
    start, stop, points = checked_range(instance, name, start, stop, points)
    steps = steps_per_mesh or default_steps_per_mesh(omega_range[0] / 1.25)
    branch = continuation(instance.with_values(**{name: start}), "omega_h", *omega_range,
                          steps_per_mesh=steps)
    width = abs(stop - start)
    fam = CurveFamily(instance, name, steps, FoldCondition())
    curves = []
    for fold in sorted((p for p in branch.special if p.kind == FOLD),
                       key=lambda p: p.parameter):
        curve = LimitCurve(instance.name, FOLD, name)
        history = [(start, fold.state.copy(), fold.parameter)]
        curve.stop_reason = f"reached {name} = {stop:g}"
        for target in np.linspace(start, stop, points):
            sol = follow_to(fam, history, float(target), tol, width)
            if sol is None:
                curve.stop_reason = (f"the fold ends between {name} = {history[-1][0]:.6g} and "
                                     f"{target:.6g} (two folds meeting in a cusp, or the fold "
                                     "leaving the range)")
                curve.gaps += [(float(t), "no fold") for t in np.linspace(start, stop, points)
                               if t >= target - 1e-15]
                break
            if history[-1][0] == float(target):
                history[-1] = (float(target), sol[0], sol[1])
            else:
                history.append((float(target), sol[0], sol[1]))
            append_point(curve, float(target), sol, 0, fam, tol)
        curves.append(curve)
    return curves


__all__ = ["fold_curves"]
