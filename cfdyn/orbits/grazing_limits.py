"""The bands of separation and reverse contact each sweep sees, and the limits from them,
located on the continued orbits: ``cfdyn limit --method grazing`` (docs/orbits.md "Bands").

The branch is continued over the range of omega_h with branch switching (up to period
``SWEEP_PERIOD_DEPTH``) and each sweep's path through the tree found as a slow sweep takes it
(``sweep_path``): grazings of stable orbits and jumps at bifurcations end bands; where the
sweep's attractor is no continued orbit, the sweep method fills in (``sweep_limit``).  The
walk runs on a coarse grid and each band end is solved again on the default grid
(``curve_family.special_point_on_grid``), its grid error on a grid twice as fine
(``grid_error``): the two-grid rule of ``grazing_limits``.
"""

from __future__ import annotations

import numpy as np

from .. import validate
from ..analysis.bands import GRAZING, JUMP, NOT_FOLLOWED, BandEnd, band_list, edge_messages
from ..analysis.limits import DOUBLE, SEPARATION, LimitResult
from ..analysis.sweep_limit import SweepEvaluator, hits, range_end, sweep_changes
from ..errors import ParameterError
from ..models.base import default_steps_per_mesh
from .continuation import continuation
from .curve_family import special_point_on_grid
from .floquet import KINDS, is_stable
from .grazing import LEVELS, SEPARATION_GRAZING
from .grid_error import refined, uncertainty
from .sweep_path import JUMP_OFFSET, Change, Swept, sweep_path

SWEEP_PERIOD_DEPTH = 4  # the limit follows switched branches up to period 4, then the sweep
WALK_GRID_SCALE = 4.0  # the walk's grid: a step of at most 0.24 in tau instead of 0.06
WALK_SETTLE = 40  # forcing periods from rest before the walk's first orbit: the sweep's
# transient (cfdyn limit --method sweep), so both start on the same attractor
POLISH_MOVE = 1e-4  # a grazing that moves more than this (omega_h) from walk to default grid,
BIFURCATION_MARGIN = 1e-3  # or a fold/doubling/torus point this close: the walk is redone on
# the default grid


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


class _Ends:
    """The band ends of the grazing method: each located point of a path solved on the default
    grid once (``polished``), its grid error estimated once (``located``)."""

    def __init__(self, instance, loc_tol, rpm_per, accuracy=None):
        self.instance, self.loc_tol, self.rpm_per = instance, loc_tol, rpm_per
        self.accuracy = accuracy
        self._polished: dict = {}
        self._errors: dict = {}
        self.unsolved: list[str] = []

    def polished(self, sp, period):
        """``sp`` on the default grid (None where the solve fails)."""
        if id(sp) not in self._polished:  # on the default grid of its frequency
            self._polished[id(sp)] = special_point_on_grid(
                self.instance, sp, period, default_steps_per_mesh(sp.parameter))
        return self._polished[id(sp)]

    def rpm(self, w):
        return None if self.rpm_per is None else w * self.rpm_per

    def located(self, change, cause, motion_before, motion_after=None, onto=None):
        """The ``BandEnd`` of a path's ``change``: its point on the default grid, the
        uncertainty loc_tol + GRID_SAFETY grid_error."""
        sp = change.point
        fine = None if sp is None else self.polished(sp, change.period)
        if fine is None and change.bracket is not None:  # unlocated: between two points
            w = change.omega_h
            u = 0.5 * (change.bracket[1] - change.bracket[0]) + JUMP_OFFSET
            err = None
            self.unsolved.append(f"{cause} at omega_h = {w:.8g} (not a located point: "
                                 "bracketed on the walk's grid, its grid error not estimated)")
        elif fine is None:  # its solve on the default grid failed: no bound to claim
            w, u, err = change.omega_h, None, None
            self.unsolved.append(f"{cause} at omega_h = {w:.8g} (not solved on the default "
                                 "grid: uncertainty unknown)")
        else:
            if id(fine) not in self._errors:
                self._errors[id(fine)] = refined(
                    lambda steps: special_point_on_grid(self.instance, fine, change.period,
                                                        steps),
                    fine, fine.steps_per_mesh, self.accuracy)
            point, err = self._errors[id(fine)]
            w = point.parameter
            if err is None and sp.steps_per_mesh and sp.steps_per_mesh < fine.steps_per_mesh:
                # the finer solve failed: the walk grid's value against the default grid's
                ratio = fine.steps_per_mesh / sp.steps_per_mesh
                err = abs(sp.parameter - fine.parameter) / (ratio ** 4 - 1.0)
                self.unsolved.append(f"{cause} at omega_h = {w:.8g} (not solved on a grid "
                                     "twice as fine: its grid error from the walk's grid)")
            u = None if err is None else uncertainty(self.loc_tol, err)
            if err is None:
                self.unsolved.append(f"{cause} at omega_h = {w:.8g} (not solved on a grid "
                                     "twice as fine: uncertainty unknown)")
            elif self.accuracy is not None and err > self.accuracy:
                self.unsolved.append(f"{cause} at omega_h = {w:.8g} (grid error {err:.1e} "
                                     f"above the accuracy asked, {self.accuracy:g}, on "
                                     f"{point.steps_per_mesh} steps a mesh period)")
        return BandEnd(w, cause, u, grid_error=err, rpm=self.rpm(w),
                       bracket=None if u is None else (w - u, w + u), onto=onto,
                       motion_before=motion_before,
                       motion_after=motion_after or motion_before)


def _path_ends(ends, path):
    """Per regime, whether ``path`` starts in it and its band ends in the order met: the
    grazings and jumps on continued orbits (located, ``_Ends``), and inside each stretch
    swept by the sweep method its ends, with a band end at the jump into it where the regime
    differs across, and at its return onto a continued orbit where that differs."""
    start_in = {k: bool(hits(k, path.start_min_delta)) for k in (SEPARATION, DOUBLE)}
    changes = {k: [] for k in (SEPARATION, DOUBLE)}
    for event in path.events:  # in the order the sweep meets them
        if isinstance(event, Swept):
            _swept_ends(ends, event, start_in, changes)
            continue
        c = event
        motion = f"period-{c.period} (stable orbit)"
        if c.cause == "grazing":
            kind = SEPARATION if c.kind == SEPARATION_GRAZING else DOUBLE
            changes[kind].append(ends.located(c, GRAZING, motion))
            continue
        for kind in (SEPARATION, DOUBLE):
            if hits(kind, c.before) != hits(kind, c.after):
                end = ends.located(c, c.cause, motion,
                                   f"period-{c.after_period} (stable orbit)", c.onto)
                end.min_delta_before, end.min_delta_after = c.before, c.after
                changes[kind].append(end)
    return start_in, changes


def _swept_ends(ends, sw, start_in, changes):
    """The band ends of a stretch swept by the sweep method: at the jump into it where the
    regime differs across, its own, and at its return onto a continued orbit where the
    regime differs there."""
    for kind in (SEPARATION, DOUBLE):
        if sw.cause == "start":
            start_in[kind] = sw.start_in[kind]
        elif sw.start_in[kind] != hits(kind, sw.before):
            change = Change(sw.omega_h, sw.cause, sw.point, sw.period, sw.before, sw.before,
                            bracket=sw.bracket)
            changes[kind].append(ends.located(
                change, sw.cause if sw.cause in KINDS else JUMP,
                f"period-{sw.period} (stable orbit)", sw.motion, f"{sw.motion} response"))
        changes[kind] += sw.changes[kind]
        if sw.rejoined and sw.end_in[kind] != hits(kind, sw.rejoin_min_delta):
            changes[kind].append(BandEnd(sw.end, JUMP, SWEEP_STEP, rpm=ends.rpm(sw.end),
                                         onto="continued orbit"))


def _swept_messages(path) -> list[str]:
    out = []
    for sw in path.swept:
        where = (f"at its start (from rest at omega_h = {sw.omega_h:.8g})" if sw.cause == "start"
                 else f"after the {sw.cause} at omega_h = {sw.omega_h:.8g}")
        back = (f"back on a continued orbit at omega_h = {sw.end:.6g}" if sw.rejoined
                else "to the end of the range")
        out.append(f"sweep {path.direction}: {where} the attractor is {sw.motion}, no "
                   f"continued orbit: swept by the sweep method, {back}")
    return out


def grazing_limits(instance, omega_range=(0.05, 1.5), loc_tol: float = 1e-8,
                   fallback: bool = True, transient: int = 40, record: int = 20,
                   walk_grid_scale: float | None = None, classify_sides: bool = True,
                   accuracy: float | None = None, **options):
    """Every band of separation and reverse contact that the up and the down sweep see, and
    the headline limits from them (``cfdyn limit --method grazing``): a ``LimitResult`` like
    the sweep's, each end located to ``loc_tol`` in omega_h, its ``grid_error`` estimated on a
    grid twice as fine and its ``uncertainty`` ``loc_tol + GRID_SAFETY * grid_error``
    (``orbits.grid_error``); with ``accuracy``, each end on the grid halved until its grid
    error is below it (``grid_error.refined``).

    The period-1 branch is continued over the range (with branch switching up to period
    ``SWEEP_PERIOD_DEPTH``) and each sweep's path through the tree found as a slow sweep
    takes it (``sweep_path``): along stable stretches, the grazings change the regime; at a
    fold, a subcritical period doubling or a Neimark-Sacker point the sweep jumps to the orbit
    it lands on, and where the regime differs there the band ends at the bifurcation (solved
    on the default grid, ``curve_family.polished_bifurcation``).  Where the sweep lands on no
    continued orbit (a longer period, a torus, chaos) the rest of that sweep is done by the
    sweep method from the settled state (``fallback``; ``transient`` and ``record`` forcing
    periods a trial, classified when ``classify_sides``), and the result says so.

    Two grids: the walk runs on a grid ``walk_grid_scale`` times coarser than the default
    (``WALK_GRID_SCALE``; 1 when a grid is given), where stability and the order of events are
    decided; each located end is then solved again on the default grid of its frequency.
    Where a grazing's solve fails, moves it by more than ``POLISH_MOVE``, finds its orbit
    unstable, or a bifurcation point lies within ``BIFURCATION_MARGIN`` of a grazing, the whole
    walk is redone on the default grid.  ``.branch`` is the walk's branch (on its grid),
    ``.paths`` the two sweeps' paths.

    The up path starts from the state after ``transient`` forcing periods from rest (as the
    sweep does), the down path from rest at the top, settled as long."""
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
    tree = branch.tree()
    first = instance.at(a)
    rpm_per = None if first.scales is None else first.scales.rpm_per_omega_h
    ev = SweepEvaluator(instance.name, instance.params, transient, record,
                        options.get("steps_per_mesh"))

    def sweeper(sw, direction, rejoin, y):
        """The sweep method over the rest of the range from ``y`` (``sweep_path.Swept``),
        until ``rejoin`` lands it on the tree."""
        sign = 1.0 if direction == "up" else -1.0
        w0 = sw.omega_h if sw.cause == "start" else sw.omega_h + sign * JUMP_OFFSET
        end = b if direction == "up" else a
        order = np.linspace(w0, end, max(2, int(np.ceil(abs(end - w0) / SWEEP_STEP)) + 1))
        sw.motion = _motion(ev, w0, y) if classify_sides else "not a continued orbit"

        def stop(w, state):
            return None if rejoin(w, state) is None else w

        run = sweep_changes(ev, order, y, tol=SWEEP_TOL, rpm_per=rpm_per,
                            classify_sides=classify_sides, stop=stop)
        sw.start_in, sw.changes, sw.failed_at = run.start_in, run.changes, run.failed_at
        sw.end = float(run.stopped if run.stopped is not None else
                       run.failed_at if run.failed_at is not None else end)
        last = run.mins[-1] if run.mins.size else np.nan
        sw.end_in = {k: bool(hits(k, last)) for k in (SEPARATION, DOUBLE)}

    paths = {d: sweep_path(instance, tree, d, (a, b), transient,
                           sweeper if fallback else None) for d in ("up", "down")}
    ends = _Ends(instance, loc_tol, rpm_per, accuracy)
    if walk_grid_scale != 1.0 and _redo_on_default_grid(ends, branch, paths):
        return grazing_limits(instance, omega_range, loc_tol, fallback, transient, record,
                              walk_grid_scale=1.0, classify_sides=classify_sides,
                              accuracy=accuracy, **options)
    res = LimitResult(instance.name, (a, b), loc_tol, rpm_per_omega_h=rpm_per, method="grazing")
    res.branch, res.paths = branch, paths
    if branch.failed:
        res.messages.append(f"continuation: {branch.stop_reason}")
    bands = []
    for d, path in paths.items():
        res.messages += [f"sweep {d}: {n}" for n in path.notes] + _swept_messages(path)
        start_in, changes = _path_ends(ends, path)
        lo_end = range_end(a if d == "up" else b, rpm_per)
        hi_end = range_end(b if d == "up" else a, rpm_per) if path.cut is None else \
            BandEnd(path.cut, NOT_FOLLOWED, float("nan"))
        for kind in (SEPARATION, DOUBLE):
            bands += band_list(kind, d, changes[kind], start_in[kind], lo_end, hi_end)
    res.set_bands(bands)
    res.messages += edge_messages(res.bands)
    if ends.unsolved:
        res.messages.append("not solved again on a finer grid (uncertainty the walk grid's): " +
                            "; ".join(ends.unsolved))
    if not any(x.kind == DOUBLE for x in res.bands) and len(branch):
        p = np.asarray(branch.parameter)
        idx = sorted({int(np.argmin(p)), int(np.argmax(p))}, key=lambda i: p[i])
        res.messages.append(
            f"no reverse contact (double-sided impact) for omega_h in [{a:g}, {b:g}]: " +
            "; ".join(f"delta/b between {branch.min_delta[i]:.4g} and "
                      f"{branch.max_delta[i]:.4g} at omega_h = {p[i]:.6g}" for i in idx))
    return res


SWEEP_STEP = 0.02  # the sweep method's coarse step and tolerance, for the rest of a range
SWEEP_TOL = 1e-3  # after the path leaves the continued orbits (find_limits' defaults)


def _motion(ev, w, y):
    from ..analysis.classify import classify

    return classify(ev.system(w), transient=ev.transient, periods=max(ev.record, 40),
                    lyapunov=False, y0=y).label


def _redo_on_default_grid(ends, branch, paths) -> bool:
    """The two-grid check: True where a grazing on a path fails its second solve on the
    default grid, moves by more than ``POLISH_MOVE``, turns unstable or lies within
    ``BIFURCATION_MARGIN`` of a bifurcation point (``second_solve_disagrees``); where a
    bifurcation a path jumps at fails its second solve or moves that far; where a path's
    stretch ends between two points (unlocated: bracketed on the walk's grid); or where a
    grazing anywhere on the tree lies within the margin of a bifurcation (their order may
    decide a band)."""
    for path in paths.values():
        for c in path.events:
            if c.bracket is not None:
                return True
            sp = getattr(c, "point", None)
            if sp is None:
                continue
            fine = ends.polished(sp, c.period)
            if c.cause == "grazing":
                if second_solve_disagrees(branch, sp,
                                          fine and (fine.parameter, fine.multipliers),
                                          BIFURCATION_MARGIN):
                    return True
            elif fine is None or abs(fine.parameter - sp.parameter) > POLISH_MOVE:
                return True
    return any(close_call(branch, k, BIFURCATION_MARGIN) for k in LEVELS)


__all__ = ["grazing_limits"]
