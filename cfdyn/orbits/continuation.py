"""Pseudo-arclength continuation of periodic orbits in a parameter, with stability from the
Floquet multipliers, folds, period doublings, Neimark-Sacker points and grazings located on the
branch, and branch switching at period doublings (``cfdyn continue``, docs/orbits.md).

The parts, each in its module:

* the problem and its grid (``branch_family``): the period-n maps over the scaled parameter,
  the time grid that follows the frequency in blocks, the settings;
* the corrector (``arclength``): the bordered system, its Broyden-updated Newton
  (``orbits.newton``), one step and its guards;
* events (``branch_events``): test functions that change sign between two points, located by
  the Illinois variant of regula falsi;
* switching (``switching``): the period-2n branch from a period doubling, and its end where it
  rejoins its parent;
* contracting stretches (``contracting``, ``fast=True``): where every multiplier lies within
  ``RHO_ENTER`` of zero and the branch heads towards the end of the range, natural-parameter
  steps until max |mu| would pass ``contracting.RHO_FAST``; then the arclength goes on.

Step control (``follow``): a step that converges without a fresh Jacobian in at most 5
iterations lengthens the next by 1.5 (up to ``ds_max``); one that needs one keeps its length;
a failed step is halved and retried, down to ``ds_min``, where the branch stops with the
reason.
"""

from __future__ import annotations

import numpy as np

from .. import interrupts, validate
from ..analysis.settling import FIXED_TRANSIENT
from ..errors import CfdynError, Interrupted, ParameterError
from ..models import require
from . import contracting
from .arclength import BranchPoint, branch_point, point_without_tangent, reoriented, step
from .branch import Branch, SpecialPoint
from .branch_events import crossed, locate
from .branch_family import (
    MAX_SWITCH_PERIOD,
    BranchFamily,
    Settings,
    grid_for,
    regrid_steps,
)
from .curve_family import special_point_on_grid
from .floquet import FOLD, NEIMARK_SACKER, PERIOD_DOUBLING
from .grazing import LEVELS
from .grid_error import refined, uncertainty
from .shooting import periodic_orbit
from .switching import collapsed, switch

REACHED = 1e-4  # a period doubling this close (times the range) to where a switched branch
# turned back or rejoined is the other end of that branch's bubble: not switched at again
RHO_ENTER = 0.2  # a stretch starts where max |mu| is below this (ends above contracting.RHO_FAST)
STRETCH_COOLDOWN = 3  # and not within this many arclength points of the end of the last one
START_SETTLE = FIXED_TRANSIENT  # forcing periods from rest to the first orbit's start: the
# fixed transient of cfdyn bifurcation (its default before the settled maximum of 400, and
# still with --fixed-transient), so that the branch starts on the attractor a sweep's first
# point shows
GROWTH = 1.5  # the next step after an easy one (no fresh Jacobian, at most EASY iterations)
EASY = 5


def continuation(instance, parameter: str, start: float, stop: float, omega_h=None,
                 period: int = 1, y0=None, ds: float | None = None, ds_min: float = 1e-5,
                 ds_max: float | None = None, max_points: int = 2000, tol: float = 1e-10,
                 loc_tol: float = 1e-8, settle: int = START_SETTLE,
                 steps_per_mesh: int | None = None,
                 switch: bool = False, max_period: int = MAX_SWITCH_PERIOD,
                 grid_scale: float = 1.0, fast: bool = True, grid_errors: bool = False,
                 accuracy: float | None = None) -> Branch:
    """Continue the period-``period`` orbit from ``parameter = start`` towards ``stop``
    (either direction), around folds, labelling each point stable or unstable and locating
    folds, period doublings and Neimark-Sacker points; with ``switch``, also the period-2n
    branch from each period doubling, recursively up to period ``max_period`` (in
    ``Branch.switched``).  The first orbit is shot from the state ``y0``, or by default the
    state after ``settle`` forcing periods from rest (``START_SETTLE``, the transient of
    ``cfdyn bifurcation``).  ``grid_scale`` > 1 (a frequency parameter on its default grid
    only): each block's grid that many times coarser than the default, down to
    ``WALK_MIN_STEPS`` a mesh period (a walk grid: see ``grazing_limits``).  ``fast``
    (the default): contracting stretches by natural-parameter steps where every multiplier
    is small (``contracting``); ``fast=False``: the arclength throughout.  Always
    returns what was computed, with ``stop_reason``; an interrupt raises ``Interrupted``
    whose ``partial`` is the branch cut where it stopped (``cfdyn.interrupts``).
    ``grid_errors``: each located special point of the tree also gets its ``grid_error`` and
    ``uncertainty`` (``special_point_errors``); with ``accuracy``, each is refined on halved
    grids until its grid error is below it."""
    model = instance.model
    require(model, "forced", "continuation of periodic orbits")
    start = validate.number("--start", start)
    stop = validate.number("--stop", stop)
    if start == stop:
        raise ParameterError(f"option '--start' = {start:g} equals '--stop': the range is empty")
    period = validate.integer("--period", period, 1, 1000, "forcing periods")
    max_points = validate.integer("--max-points", max_points, 2, 100_000)
    tol = validate.number("--tol", tol, 1e-14, 1e-2)
    loc_tol = validate.number("loc_tol", loc_tol, 1e-14, 1e-2)
    frequency = parameter in ("omega_h", model.frequency)
    if not frequency:
        from ..params import numeric_parameter

        numeric_parameter(model.params_class, parameter, also=("omega_h",))
        instance.with_values(**{parameter: start})  # the start value in its range
    width = abs(stop - start)
    direction = 1.0 if stop > start else -1.0
    if steps_per_mesh is not None:
        steps = validate.integer("--steps-per-mesh", steps_per_mesh, 1, 10**7)
    elif frequency:
        grid_scale = validate.number("grid_scale", grid_scale, 1.0, 100.0)
        steps = grid_for(start, direction, grid_scale)
    else:
        steps = instance.at(omega_h).steps_per_mesh
    fam = BranchFamily(instance, parameter, omega_h, steps, width, period, frequency,
                       regrid=frequency and steps_per_mesh is None,
                       grid_scale=grid_scale if frequency and steps_per_mesh is None else 1.0)
    max_period = validate.integer("max_period", max_period, period, 1024, "forcing periods")
    cfg = Settings(q_start=start / width, q_stop=stop / width, direction=direction,
                   ds=ds or 0.01, ds_min=ds_min, ds_max=ds_max or 0.05, max_points=max_points,
                   tol=tol, loc_tol=loc_tol, switch=switch, max_period=max_period,
                   fast=bool(fast))
    branch = Branch(model.name, parameter, period)
    try:
        orbit = periodic_orbit(fam.system(start / width), period=period, y0=y0, tol=tol,
                               settle=settle)
    except CfdynError as exc:
        branch.stop_reason = f"no orbit at the start: {exc}"
        branch.failed = True
        return branch
    fam.cost += orbit.forcing_periods
    u = np.concatenate([orbit.state, [start / width]])
    try:
        first = branch_point(fam, u, orbit.monodromy, orbit.system, None, _orbit_extent(orbit))
    except CfdynError as exc:
        branch.stop_reason = f"no tangent at the start: {exc}"
        branch.failed = True
        return branch
    if first.t[-1] * direction < 0:
        first = reoriented(first)
    _record(fam, branch, first)
    try:
        follow(fam, branch, first, cfg)
    except Interrupted as exc:
        exc.partial = branch  # the tree as far as it got (a switched branch cut is left out)
        raise
    if grid_errors or accuracy is not None:
        special_point_errors(instance, branch, None if frequency else parameter, omega_h,
                             loc_tol, accuracy)
    return branch


def special_point_errors(instance, branch, name, omega_h, loc_tol, accuracy=None) -> None:
    """Each special point of ``branch`` and the branches switched from it solved again on a
    grid twice as fine (``curve_family.special_point_on_grid``, over omega_h for ``name``
    None, else over ``name`` at fixed ``omega_h``), its ``grid_error`` the Richardson estimate
    and its ``uncertainty`` ``loc_tol + GRID_SAFETY * grid_error`` (``orbits.grid_error``);
    with ``accuracy``, the point replaced (in place: a switched branch's ``origin`` stays the
    same object) by its solution on the grid halved until the error is below it."""
    for _, b in branch.tree():
        for sp in b.special:
            if sp.steps_per_mesh <= 0:
                continue

            def solve(steps, sp=sp, period=b.period):
                return special_point_on_grid(instance, sp, period, steps, name, omega_h)

            point, err = refined(solve, sp, sp.steps_per_mesh, accuracy)
            if point is not sp:
                for f in ("parameter", "state", "multipliers", "min_delta", "max_delta",
                          "steps_per_mesh"):
                    setattr(sp, f, getattr(point, f))
            sp.grid_error = err
            sp.uncertainty = None if err is None else uncertainty(loc_tol, err)


def follow(fam, branch, pt: BranchPoint, cfg: Settings):
    """Step along the branch from ``pt`` until it leaves the range, fails, rejoins its parent
    or is full; then switch at its period doublings when asked."""
    ds, cooldown = cfg.ds, 0  # arclength points to go before another stretch may start
    try:
        while True:
            if cfg.fast and not cfg.switched and cooldown == 0 and _may_stretch(pt, cfg):
                pt, finished = _stretch(fam, branch, pt, cfg)
                if finished or pt is None:
                    branch.failed = pt is None
                    break
                cooldown = STRETCH_COOLDOWN
            if len(branch) >= cfg.max_points:
                branch.stop_reason = f"reached {cfg.max_points} points"
                break
            new, iterations, refreshes, ds = _next_point(fam, pt, ds, cfg)
            if new is None:
                branch.stop_reason = (f"Newton failed below the minimum step ({cfg.ds_min:g}) "
                                      f"at {fam.name} = {pt.u[-1] * fam.width:.8g}")
                branch.failed = True
                break
            rejoined = collapsed(fam, new, cfg)
            if rejoined is not None:  # crossed onto the parent: nothing on it is this one's
                branch.rejoined_at = rejoined[0]
                branch.stop_reason = (f"rejoined the period-{fam.period // 2} branch"
                                      f"{rejoined[1]}")
                break
            _add_special_points(fam, branch, pt, new, ds, cfg)
            if _left_the_range(fam, branch, pt, new, cfg):
                break
            _record(fam, branch, new)
            pt, cooldown = new, max(cooldown - 1, 0)
            if refreshes == 0 and iterations <= EASY:
                ds = min(cfg.ds_max, GROWTH * ds)
            if fam.regrid:
                pt = _regridded(fam, pt, cfg.tol)
    except KeyboardInterrupt as exc:  # never a result: the cut branch goes with the interrupt
        where = branch.parameter[-1] if len(branch) else pt.u[-1] * fam.width
        branch.stop_reason = (f"interrupted at {fam.name} = {where:.8g} "
                              f"(the {len(branch)} points before are kept)")
        branch.failed = True
        branch.forcing_periods = fam.cost
        raise Interrupted(f"interrupted while continuing the period-{fam.period} branch at "
                          f"{fam.name} = {where:.8g}", partial=branch) from exc
    branch.forcing_periods = fam.cost
    if cfg.switch:
        _switch_at_period_doublings(fam, branch, cfg)


def _next_point(fam, pt, ds, cfg):
    """The next point from ``pt``, the step halved until it converges (down to ``ds_min``):
    ``(point or None, iterations, refreshes, the step taken)``."""
    while ds >= cfg.ds_min:
        new, iterations, refreshes = step(fam, pt, ds, cfg.tol)
        if new is not None:
            return new, iterations, refreshes, ds
        ds *= 0.5
    return None, 0, 0, ds


def _add_special_points(fam, branch, pt, new, ds, cfg):
    """Every special point between ``pt`` and ``new``, located, that lies in the range."""
    lo_q, hi_q = cfg.q_range
    for kind in crossed(pt, new):
        sp = locate(fam, kind, pt, new.u, ds, cfg)
        if sp is None or not lo_q * fam.width <= sp.parameter <= hi_q * fam.width:
            continue
        sp.after = len(branch) - 1
        if kind in LEVELS:
            sp.slope = float(np.sign((new.extent[0] - pt.extent[0]) * (new.u[-1] - pt.u[-1])))
        branch.special.append(sp)


def _left_the_range(fam, branch, pt, new, cfg) -> bool:
    """Where ``new`` lies past an end of the range: the last point solved exactly at that end,
    the reason stored, True."""
    lo_q, hi_q = cfg.q_range
    q_new = new.u[-1]
    if lo_q <= q_new <= hi_q:
        return False
    end = hi_q if q_new > hi_q else lo_q
    _finish_at(fam, branch, pt, new, end, cfg.tol)
    where = f"({fam.name} = {end * fam.width:g})"
    if end == (hi_q if cfg.direction > 0 else lo_q):
        branch.stop_reason = f"reached the end of the range {where}"
    else:
        branch.stop_reason = (f"turned back after a fold and left the range at its other end "
                              f"{where}")
    return True


def _switch_at_period_doublings(fam, branch, cfg):
    """The period-2n branch from each period doubling (``switching.switch``), skipping the
    other end of a bubble that a switched branch already ran into."""
    reached: list[float] = []
    for sp in list(branch.special):
        if sp.kind != PERIOD_DOUBLING or 2 * fam.period > cfg.max_period or any(
                abs(sp.parameter - r) < REACHED * fam.width for r in reached):
            continue
        child = switch(fam, branch, sp, cfg, follow, _record)
        branch.switched.append(child)
        reached += [f.parameter for f in child.special if f.kind == FOLD]
        if len(child):  # where it turned back at the ends of its range of parameters
            reached += [min(child.parameter), max(child.parameter)]
        if child.rejoined_at is not None:
            reached.append(child.rejoined_at)


def _orbit_extent(orbit):
    return orbit.min_delta, orbit.max_delta, orbit.regime


def _record(fam, branch, pt: BranchPoint):
    interrupts.check()  # an interrupt a C callback swallowed stops the branch here
    n = pt.u.size - 1
    lo, hi, regime = pt.extent
    branch.parameter.append(float(pt.u[n] * fam.width))
    branch.states.append(pt.u[:n].copy())
    branch.multipliers.append(pt.mu)
    branch.min_delta.append(lo)
    branch.max_delta.append(hi)
    branch.regime.append(regime)
    branch.steps_per_mesh.append(fam.steps)


def _may_stretch(pt: BranchPoint, cfg: Settings) -> bool:
    """Whether the branch can go on from ``pt`` by natural-parameter steps: all multipliers
    within ``RHO_ENTER`` of zero and the branch heading towards the end of the range."""
    heading = pt.t is None or pt.t[-1] * cfg.direction > 0
    return heading and bool(np.max(np.abs(pt.mu)) < RHO_ENTER)


def _stretch(fam, branch, pt: BranchPoint, cfg: Settings):
    """A contracting stretch from ``pt`` (``contracting.stretch``); returns ``(point,
    finished)``, the point a full branch point (tangent, bordered Jacobian) from which the
    arclength goes on, or ``(None, False)`` with the reason where it has none."""
    def make(u, M, s, extent):
        return point_without_tangent(u, M, s, extent, cfg.direction)

    last, finished = contracting.stretch(fam, branch, pt, cfg, make,
                                         lambda point: _record(fam, branch, point))
    if finished or last.t is not None:
        return last, finished
    try:
        full = branch_point(fam, last.u, last.M, last.system, None, last.extent)
    except CfdynError as exc:
        branch.stop_reason = (f"no tangent at {branch.parameter_name} = "
                              f"{last.u[-1] * fam.width:.8g}: {exc}")
        return None, False
    if full.t[-1] * cfg.direction < 0:
        full = reoriented(full)
    return full, False


def _regridded(fam, pt: BranchPoint, tol) -> BranchPoint:
    """``pt`` solved again on the grid of ``regrid_steps``; ``pt`` unchanged where the grid
    is kept or the new one fails."""
    steps = regrid_steps(fam, pt.u[-1], np.sign(pt.t[-1]))
    if steps is None:
        return pt
    old, fam.steps = fam.steps, steps
    try:
        orbit = periodic_orbit(fam.system(pt.u[-1]), period=fam.period, y0=pt.u[:-1],
                               tol=tol)
        fam.cost += orbit.forcing_periods
        u = np.concatenate([orbit.state, [pt.u[-1]]])
        return branch_point(fam, u, orbit.monodromy, orbit.system, pt.t, _orbit_extent(orbit))
    except CfdynError:
        fam.steps = old  # keep the grid that works
        return pt


def _finish_at(fam, branch, pt: BranchPoint, new: BranchPoint, q_end, tol):
    """The last point exactly at the end of the range (Newton at fixed parameter)."""
    n = pt.u.size - 1
    w = (q_end - pt.u[n]) / (new.u[n] - pt.u[n])
    y = pt.u[:n] + w * (new.u[:n] - pt.u[:n])
    s = fam.system(q_end)
    try:
        orbit = periodic_orbit(s, period=fam.period, y0=y, tol=tol)
    except CfdynError:
        return
    fam.cost += orbit.forcing_periods
    u = np.concatenate([orbit.state, [q_end]])
    _record(fam, branch, BranchPoint(u, orbit.monodromy, s, pt.Gq, pt.t, pt.J,
                                     orbit.multipliers, {}, _orbit_extent(orbit)))


__all__ = ["FOLD", "NEIMARK_SACKER", "PERIOD_DOUBLING", "Branch", "SpecialPoint",
           "continuation", "follow"]
