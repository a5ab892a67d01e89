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
exactly inside the step for each orbit, the orbit by the corrector, and ``g = 0`` by regula
falsi with the Illinois modification along the arclength (``continuation._locate``,
``roots.illinois``) to 1e-8 in the parameter.

Smoothness at grazing: the force has a kink at ``delta/b = +-1``, so when the orbit starts to
cross the boundary the right-hand side is continuous with a jump in its derivative, and the
stroboscopic map stays continuously differentiable (its correction at a grazing of this degree
grows like the 5/2 power of the penetration; di Bernardo et al., *Piecewise-smooth Dynamical
Systems*, ch. 7), so the steps of a branch and the tangent predictor go through a grazing
point without a special step.  A trial sitting on the grazing orbit itself is another matter:
there Newton converges only linearly or cycles between the two sides of the kink (measured on
the face gear), and the locations solve such a trial again with more and damped iterations
(``continuation.GRAZING_ITERATIONS``) or move it off the orbit (docs/orbits.md).
"""

from __future__ import annotations

import itertools

import numpy as np

from ..analysis.contact import contact_regime
from ..analysis.poincare import observables_at
from ..errors import RunFailed
from ..integrate.rk4 import STATUS_OK
from ..response import advance, stride_for
from .floquet import KINDS, PERIOD_DOUBLING

SEPARATION_GRAZING = "separation grazing"  # min delta/b through +1
REVERSE_GRAZING = "reverse-contact grazing"  # min delta/b through -1
LEVELS = {SEPARATION_GRAZING: 1.0, REVERSE_GRAZING: -1.0}
CANDIDATES = 3  # stationary points refined on each side (the lowest and highest few)


def orbit_extent(system, y, periods: int):
    """``(min, max, regime)`` of delta/b over the orbit through ``y`` (a state at tau = 0) of
    ``periods`` forcing periods: the extrema located inside their steps, the contact regime
    from them (None for a model without backlash)."""
    return orbit_extent_and_end(system, y, periods)[:3]


def orbit_extent_and_end(system, y, periods: int):
    """``orbit_extent`` and the state it ends at, ``P^n(y)`` (the shooting residual of ``y``
    for free).  Both raise ``RunFailed`` where the orbit diverges."""
    lo, hi, regime, end, _ = _extrema(system, y, periods)
    return lo, hi, regime, end


def minimum_gradient(system, y, periods: int):
    """``(d(min delta/b)/dy0, M)`` for the orbit through ``y``, ``M`` its monodromy matrix.
    The minimum is a stationary point of delta/b, so its time's dependence on ``y0`` drops out
    (envelope theorem): the gradient is ``grad_y delta`` there times the state transition
    matrix from ``tau = 0``, both taken at the step boundary nearest the minimum (a relative
    error of the order of the step: a Jacobian row good enough for Newton).  The tangent run
    is split there, so the same run gives ``M`` (one run instead of a monodromy and the ``2 N``
    extent runs of central differences).  The gradient is None where the minimum lies on a
    step end (no stationary point located); ``RunFailed`` where the orbit diverges."""
    from .shooting import transition_matrix

    *_, t_lo = _extrema(system, y, periods)
    n_steps = periods * system.steps_per_period
    j = n_steps if t_lo is None else min(round(t_lo), n_steps)
    y_j, phi, status = transition_matrix(system, y, 0, j)
    if status == STATUS_OK and j < n_steps:
        _, rest, status = transition_matrix(system, y_j, j, n_steps - j)
        M = rest @ phi
    else:
        M = phi
    if status != STATUS_OK:
        raise RunFailed("the orbit diverged")
    if t_lo is None:
        return None, M
    n = y_j.size
    h = 1e-3 * system.scale  # delta is affine in the state: exact to rounding for any h
    states = np.vstack([y_j + h * np.eye(n), y_j - h * np.eye(n)])
    delta = observables_at(system, np.full(2 * n, j * system.dt), states)[:, 0]
    return ((delta[:n] - delta[n:]) / (2.0 * h)) @ phi, M


def _extrema(system, y, periods: int):
    """``(min, max, regime, end state or None, step time of the minimum or None)``."""
    z = np.ascontiguousarray(y, dtype=float).copy()
    n_steps = periods * system.steps_per_period
    seg = advance(system, z, 0, n_steps, 1, section=("ddelta", 0.0, 0),
                  max_sections=min(n_steps, 200_000))
    if seg.status != STATUS_OK:
        raise RunFailed(f"the orbit diverged after {seg.steps} of {n_steps} steps")
    samples = seg.obs[:, 0]
    lo, hi = seg.delta_range
    sec = seg.sections
    t_lo = None
    if sec.shape[0]:
        step = np.minimum(sec[:, 0].astype(np.int64), samples.size - 1)
        approx = samples[step]
        order = np.argsort(approx)
        pick = np.unique(np.concatenate([order[:CANDIDATES], order[-CANDIDATES:]]))
        exact = observables_at(system, sec[pick, 0] * system.dt, sec[pick, 1:])[:, 0]
        if exact.min() <= lo:
            t_lo = float(sec[pick[int(np.argmin(exact))], 0])
        lo, hi = min(lo, float(exact.min())), max(hi, float(exact.max()))
    regime = contact_regime(samples[::stride_for(system, 32)], (lo, hi)).regime \
        if system.has_backlash else None
    return lo, hi, regime, z, t_lo


def grazing_values(lo: float) -> dict[str, float]:
    """The grazing test functions at an orbit whose smallest delta/b is ``lo``."""
    return {kind: lo - level for kind, level in LEVELS.items()}


__all__ = ["LEVELS", "REVERSE_GRAZING", "SEPARATION_GRAZING", "grazing_values",
           "minimum_gradient", "orbit_extent", "orbit_extent_and_end"]


SWEEP_PERIOD_DEPTH = 4  # the limit follows switched branches up to period 4, then the sweep
WALK_GRID_SCALE = 4.0  # the walk's grid: a step of at most 0.24 in tau instead of 0.06
WALK_SETTLE = 40  # forcing periods from rest before the walk's first orbit: the sweep's
# transient (cfdyn limit --method sweep), so both start on the same attractor
POLISH_MOVE = 1e-4  # a grazing that moves more than this (omega_h) from walk to default grid,
BIFURCATION_MARGIN = 1e-3  # or a fold/doubling/torus point this close: the walk is redone on
# the default grid


def _walk(branch, kind, direction):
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
                return _walk(child, kind, "up")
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


def _close_call(branch, kind: str, margin: float) -> bool:
    """Whether a grazing of ``kind`` and a bifurcation point lie within ``margin`` of each
    other anywhere on the branch tree: their order, which decides the limit, is then left to
    the default grid."""
    return any(sp.kind == kind and _near_bifurcation(branch, sp.parameter, margin)
               for _, b in branch.tree() for sp in b.special)


def _second_solve_disagrees(branch, found, fine, margin: float) -> bool:
    """The two-grid rule: the walk is redone on the default grid where the second solve of a
    grazing ``found`` on the walk grid failed (``fine`` None; else ``(omega_h,
    multipliers)``), moved it by more than ``POLISH_MOVE``, found its orbit unstable, or
    lies within ``margin`` of a bifurcation point of the walk."""
    from .floquet import is_stable

    return fine is None or abs(fine[0] - found.parameter) > POLISH_MOVE or \
        not is_stable(fine[1]) or _near_bifurcation(branch, fine[0], margin)


def _walk_on_default_grid_needed(instance, branch, walked, margin):
    """The two-grid check of ``grazing_limits``: each boundary found on the walk grid solved
    again on the default grid (in place, in ``walked``); True where one of them fails, moves
    by more than ``POLISH_MOVE``, turns unstable or lies near a bifurcation, or a boundary not
    found rests on an order of events closer than ``margin``."""
    from .limit_curve import polished_grazing

    polished = {}
    for key, (sp, on, why) in walked.items():
        gkind = key[0]
        if sp is None:
            if why and _close_call(branch, gkind, margin):
                return True
            continue
        if id(sp) not in polished:  # up and down often meet the same point
            polished[id(sp)] = polished_grazing(instance, sp, LEVELS[gkind], on.period)
        fine = polished[id(sp)]
        if _second_solve_disagrees(branch, sp, fine and (fine.parameter, fine.multipliers),
                                   margin):
            return True
        walked[key] = (fine, on, why)
    return False


def grazing_limits(instance, omega_range=(0.05, 1.5), loc_tol: float = 1e-8,
                   fallback: bool = True, transient: int = 40, record: int = 20,
                   walk_grid_scale: float | None = None, **options):
    """The reverse-contact limit and the separation onset as grazing points of the continued
    period-1 orbit (``cfdyn limit --method grazing``): a ``LimitResult`` like the sweep's, each
    boundary located to ``loc_tol`` in omega_h.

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
    (``limit_curve.polished_grazing``), which gives the reported value and the stability
    there.  Where that fails, moves the boundary by more than ``POLISH_MOVE``, finds the orbit
    unstable, or a bifurcation point lies within ``BIFURCATION_MARGIN`` of a boundary (or of
    a grazing whose order against it decided that there is none), the whole walk is redone on
    the default grid.  ``.branch`` is the walk's branch (on its grid).

    The walk starts from the state after ``transient`` forcing periods from rest (as the
    sweep does), and follows contracting stretches of the branch by natural-parameter steps
    (``continuation(fast=True)``, ``cfdyn.orbits.contracting``)."""
    from .. import validate
    from ..analysis.limit import DOUBLE, SEPARATION, Boundary, LimitResult, find_limits
    from ..errors import ParameterError
    from .continuation import continuation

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
    walked = {(gkind, direction): _walk(branch, gkind, direction)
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
    for kind, gkind in kinds:
        for direction in ("up", "down"):
            bnd = Boundary(kind, direction, None, None, None, None)
            sp, on, why = walked[(gkind, direction)]
            if sp is not None:
                w = sp.parameter
                bnd.omega_h, bnd.uncertainty, bnd.bracket = w, loc_tol, (w - loc_tol,
                                                                         w + loc_tol)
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
