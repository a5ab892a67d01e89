"""The reverse-contact limit and the separation onset as grazing points of the continued
period-1 orbit: ``cfdyn limit --method grazing`` (docs/orbits.md).

The branch is continued over the range of omega_h with branch switching (up to period
``SWEEP_PERIOD_DEPTH``) and walked as a slow sweep would follow it (``walk``): up from its low
end, down from its high end, while its orbit is stable.  The first grazing of each kind met
(``orbits.grazing``) is the boundary; where the orbit loses stability first, the sweep's value
is taken instead.  The walk runs on a coarse grid and each boundary is solved again on the
default grid (``curve_family.polished_grazing``): the two-grid rule of ``grazing_limits``.
"""

from __future__ import annotations

import itertools

import numpy as np

from .. import validate
from ..analysis.limits import DOUBLE, SEPARATION, Boundary, LimitResult
from ..analysis.sweep_limit import find_limits
from ..errors import ParameterError
from .continuation import continuation
from .curve_family import polished_grazing
from .floquet import KINDS, PERIOD_DOUBLING, is_stable
from .grazing import LEVELS, REVERSE_GRAZING, SEPARATION_GRAZING

SWEEP_PERIOD_DEPTH = 4  # the limit follows switched branches up to period 4, then the sweep
WALK_GRID_SCALE = 4.0  # the walk's grid: a step of at most 0.24 in tau instead of 0.06
WALK_SETTLE = 40  # forcing periods from rest before the walk's first orbit: the sweep's
# transient (cfdyn limit --method sweep), so both start on the same attractor
GRID_SAFETY = 2.0  # the reported uncertainty: loc_tol plus twice the Richardson estimate of
# the grid's error (a margin for a grid not yet in RK4's asymptotic range)
POLISH_MOVE = 1e-4  # a grazing that moves more than this (omega_h) from walk to default grid,
BIFURCATION_MARGIN = 1e-3  # or a fold/doubling/torus point this close: the walk is redone on
# the default grid


def walk(branch, kind, direction):
    """Follow ``branch`` as a slow sweep would (up: from its first point; down: from its last)
    while its orbit is stable and the parameter moves the sweep's way, stepping onto the branch
    switched at a period doubling (up); returns ``(special point, branch, None)`` at the first
    grazing of ``kind`` that enters the regime (up) or leaves it (down), ``(None, None, why)``
    where the sweep's attractor stops being this orbit first, or ``(None, None, None)``."""
    b = branch
    stable = b.stable
    up = direction == "up"
    sign = 1.0 if up else -1.0
    order = list(range(len(b))) if up else list(range(len(b) - 1, -1, -1))
    if not order:
        return None, None, f"no period-{b.period} orbit was found"
    if not stable[order[0]]:
        return None, None, (f"the period-{b.period} orbit is unstable at omega_h = "
                            f"{b.parameter[order[0]]:.8g}, where the sweep starts")
    for previous, i in itertools.pairwise(order):
        between = sorted((sp for sp in b.special if sp.after == min(previous, i)),
                         key=lambda sp: sign * sp.parameter)
        for sp in between:
            if sp.kind == kind and sp.slope < 0:
                if not sp.stable:
                    return None, None, (f"the period-{b.period} orbit grazes at omega_h = "
                                        f"{sp.parameter:.8g} but is unstable there")
                return sp, b, None
            if sp.kind not in KINDS:
                continue
            child = next((c for c in b.switched if c.origin is sp), None)
            if up and sp.kind == PERIOD_DOUBLING and child is not None and len(child) > 1 \
                    and child.stable[0] and child.parameter[1] > child.parameter[0]:
                return walk(child, kind, "up")
            return None, None, (f"the period-{b.period} orbit loses stability at a {sp.kind} "
                                f"at omega_h = {sp.parameter:.8g} before it grazes: the "
                                "sweep's attractor beyond is another orbit")
        if sign * (b.parameter[i] - b.parameter[previous]) < 0 or not stable[i]:
            return None, None, (f"the period-{b.period} branch turns back or loses stability "
                                f"near omega_h = {b.parameter[previous]:.8g} before it grazes")
    return None, None, None


def _near_bifurcation(branch, w: float, margin: float) -> bool:
    """Whether a fold, period doubling or Neimark-Sacker point of ``branch`` or of a branch
    switched from it lies within ``margin`` of ``w``."""
    return any(sp.kind in KINDS and abs(sp.parameter - w) <= margin
               for _, b in branch.tree() for sp in b.special)


def close_call(branch, kind: str, margin: float) -> bool:
    """Whether a grazing of ``kind`` and a bifurcation point lie within ``margin`` of each
    other anywhere on the branch tree: their order, which decides the limit, is then left to
    the default grid."""
    return any(sp.kind == kind and _near_bifurcation(branch, sp.parameter, margin)
               for _, b in branch.tree() for sp in b.special)


def second_solve_disagrees(branch, found, fine, margin: float) -> bool:
    """The two-grid rule: the walk is redone on the default grid where the second solve of a
    grazing ``found`` on the walk grid failed (``fine`` None; else ``(omega_h,
    multipliers)``), moved it by more than ``POLISH_MOVE``, found its orbit unstable, or
    lies within ``margin`` of a bifurcation point of the walk."""
    return fine is None or abs(fine[0] - found.parameter) > POLISH_MOVE or \
        not is_stable(fine[1]) or _near_bifurcation(branch, fine[0], margin)


def _walk_on_default_grid_needed(instance, branch, walked, margin):
    """The two-grid check of ``grazing_limits``: each boundary found on the walk grid solved
    again on the default grid (in place, in ``walked``); True where one of them fails, moves
    by more than ``POLISH_MOVE``, turns unstable or lies near a bifurcation, or a boundary not
    found rests on an order of events closer than ``margin``."""
    polished = {}
    for key, (sp, on, why) in walked.items():
        gkind = key[0]
        if sp is None:
            if why and close_call(branch, gkind, margin):
                return True
            continue
        if id(sp) not in polished:  # up and down often meet the same point
            polished[id(sp)] = polished_grazing(instance, sp, LEVELS[gkind], on.period)
        fine = polished[id(sp)]
        if second_solve_disagrees(branch, sp, fine and (fine.parameter, fine.multipliers),
                                   margin):
            return True
        walked[key] = (fine, on, why)
    return False


def grid_error(instance, sp, level: float, period: int = 1) -> float | None:
    """The RK4 grid's error of the located grazing ``sp`` (on ``sp.steps_per_mesh`` steps a
    mesh period), estimated by Richardson extrapolation: the grazing solved again on a grid
    twice as fine (``curve_family.polished_grazing``), the error of ``sp.parameter`` then
    ``16/15 |w_h - w_(h/2)|`` for the 4th-order RK4 (its kink splitting keeps the order, docs/
    accuracy.md).  None where the finer solve fails."""
    finer = polished_grazing(instance, sp, level, period, steps=2 * sp.steps_per_mesh)
    if finer is None:
        return None
    return abs(sp.parameter - finer.parameter) * 16.0 / 15.0


def grazing_limits(instance, omega_range=(0.05, 1.5), loc_tol: float = 1e-8,
                   fallback: bool = True, transient: int = 40, record: int = 20,
                   walk_grid_scale: float | None = None, **options):
    """The reverse-contact limit and the separation onset as grazing points of the continued
    period-1 orbit (``cfdyn limit --method grazing``): a ``LimitResult`` like the sweep's, each
    boundary located to ``loc_tol`` in omega_h, its ``grid_error`` estimated on a grid twice
    as fine (``grid_error``) and its ``uncertainty`` ``loc_tol + GRID_SAFETY * grid_error``.

    Up: the sweep follows the branch from the low end while its orbit is stable; the onset is
    the first grazing met that enters the regime (min delta/b falls through the level as omega_h
    rises), also on a branch switched at a period doubling on the way.  Down: the same from the
    high end, the regime lost where min delta/b rises through the level as omega_h falls.  Where
    the orbit loses stability (or the branch folds) before it grazes, the grazing belongs to no
    attractor the sweep would see: the boundary is then taken from the sweep method
    (``fallback``, with ``transient`` and ``record`` forcing periods a trial) and the result
    says so.

    Two grids: the walk runs on a grid ``walk_grid_scale`` times coarser than the default
    (``WALK_GRID_SCALE``; 1 when a grid is given), where stability and the order of events are
    decided; each boundary found is then solved again on the default grid of its frequency
    (``curve_family.polished_grazing``), which gives the reported value and the stability
    there.  Where that fails, moves the boundary by more than ``POLISH_MOVE``, finds the orbit
    unstable, or a bifurcation point lies within ``BIFURCATION_MARGIN`` of a boundary (or of
    a grazing whose order against it decided that there is none), the whole walk is redone on
    the default grid.  ``.branch`` is the walk's branch (on its grid).

    The walk starts from the state after ``transient`` forcing periods from rest (as the
    sweep does), and follows contracting stretches of the branch by natural-parameter steps
    (``continuation(fast=True)``, ``cfdyn.orbits.contracting``)."""
    a, b = (float(x) for x in omega_range)
    if not 0 < a < b:
        raise ParameterError(f"option '--range' = {a:g} {b:g} is not allowed: allowed is "
                             "0 < A < B")
    loc_tol = validate.number("--tol", loc_tol, 1e-12, 1e-3)
    if options.get("steps_per_mesh"):
        walk_grid_scale = 1.0  # the grid asked for, throughout
    elif walk_grid_scale is None:
        walk_grid_scale = WALK_GRID_SCALE
    branch = continuation(instance, "omega_h", a, b, loc_tol=loc_tol, switch=True,
                          max_period=SWEEP_PERIOD_DEPTH, grid_scale=walk_grid_scale,
                          fast=True, **{"settle": transient, **options})
    kinds = ((SEPARATION, SEPARATION_GRAZING), (DOUBLE, REVERSE_GRAZING))
    walked = {(gkind, direction): walk(branch, gkind, direction)
              for _, gkind in kinds for direction in ("up", "down")}
    if walk_grid_scale != 1.0 and _walk_on_default_grid_needed(instance, branch, walked,
                                                               BIFURCATION_MARGIN):
        return grazing_limits(instance, omega_range, loc_tol, fallback, transient, record,
                              walk_grid_scale=1.0, **options)
    first = instance.at(a)
    rpm_per = None if first.scales is None else first.scales.rpm_per_omega_h
    res = LimitResult(instance.name, (a, b), loc_tol, rpm_per_omega_h=rpm_per, method="grazing")
    res.branch = branch
    if branch.failed:
        res.messages.append(f"continuation: {branch.stop_reason}")
    sweep = None
    grid_errors: dict = {}
    for kind, gkind in kinds:
        for direction in ("up", "down"):
            bnd = Boundary(kind, direction, None, None, None, None)
            sp, on, why = walked[(gkind, direction)]
            if sp is not None:
                w = sp.parameter
                if id(sp) not in grid_errors:  # up and down often meet the same point
                    grid_errors[id(sp)] = grid_error(instance, sp, LEVELS[gkind], on.period)
                err = grid_errors[id(sp)]
                bnd.grid_error = err
                u = loc_tol + (GRID_SAFETY * err if err is not None else 0.0)
                bnd.omega_h, bnd.uncertainty, bnd.bracket = w, u, (w - u, w + u)
                if err is None:
                    res.messages.append(f"{kind}, sweep {direction}: the grazing could not be "
                                        "solved on a grid twice as fine: its uncertainty is "
                                        "the location tolerance alone")
                bnd.rpm = None if rpm_per is None else w * rpm_per
                bnd.motion_below = bnd.motion_above = f"period-{on.period} (stable orbit)"
            elif why and fallback:
                if sweep is None:
                    sweep = find_limits(instance.name, params=instance.params,
                                        omega_range=(a, b), transient=transient,
                                        record=record,
                                        steps_per_mesh=options.get("steps_per_mesh"))
                s = sweep.get(kind, direction)
                bnd = s
                res.messages.append(f"{kind}, sweep {direction}: {why}; the sweep's value is "
                                    "reported")
            elif why:
                res.messages.append(f"{kind}, sweep {direction}: {why}")
            res.boundaries.append(bnd)
    if res.limit_up is None and res.limit_down is None and len(branch):
        p = np.asarray(branch.parameter)
        ends = sorted({int(np.argmin(p)), int(np.argmax(p))}, key=lambda i: p[i])
        res.messages.append(
            f"no reverse contact (double-sided impact) for omega_h in [{a:g}, {b:g}]: " +
            "; ".join(f"delta/b between {branch.min_delta[i]:.4g} and "
                      f"{branch.max_delta[i]:.4g} at omega_h = {p[i]:.6g}" for i in ends))
    return res


__all__ = ["grazing_limits", "walk"]
