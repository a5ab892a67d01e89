"""Pseudo-arclength continuation of periodic orbits in a parameter, with stability from the
Floquet multipliers, folds, period doublings and Neimark-Sacker points located on the branch,
and branch switching at period doublings.

Unknowns ``u = (y, q)``: the state on the orbit at ``tau = 0`` and the parameter scaled by the
width of the range, ``q = p / |stop - start|`` (so that a step mixes state and parameter in
comparable units).  Each point solves (Keller's pseudo-arclength method; Allgower & Georg,
*Numerical Continuation Methods*, ch. 2)::

    G(y, q) = P^n_q(y) - y = 0          the period-n orbit
    t . (u - u_prev) - ds = 0           a step ds along the tangent t

The bordered Jacobian is ``J = [[M - I, dG/dq], [t]]``: ``M`` the monodromy matrix from the
variational equations, ``dG/dq`` by central differences of the map in the parameter (two
integrations of the state alone).  The tangent is the null vector of ``[M - I, dG/dq]``,
oriented along the previous one, so the branch goes around folds.

The corrector is a quasi-Newton method: it starts from the bordered ``J`` of the previous
branch point, needs only the map ``P^n`` (the state alone, a seventh of the cost of the 5-DOF
tangent run) per iteration, and updates ``J`` by Broyden's rank-one formula after each step;
it recomputes ``J`` at the current iterate (monodromy and ``dG/dq``) when the contraction is
slower than ``CHORD_RATE``, at most ``MAX_REFRESHES`` times (``_correct``).  The monodromy
is integrated once per accepted point, at the solution, for the multipliers and the next
tangent.

Step control: a step that converges without a refresh in at most 5 iterations lengthens the
next by 1.5 (up to ``ds_max``); one that needs a refresh keeps its length.  A step fails when
the corrector does not converge, moves the predicted point by more than ``MAX_CORRECTION * ds``
or turns the tangent by more than ``arccos(MIN_TANGENT_COS)`` (on a curved branch a long step
can converge onto another part of the branch, even behind: the false "fold" that these guards
removed); a failed step is halved and retried, down to ``ds_min``, where the branch stops with
the reason.

Grid: between two neighbouring points the time grid is fixed (the discrete map must not change
under the test functions).  When the parameter is the forcing frequency and no step is given,
the grid follows the frequency in blocks: at an accepted point where the steps per mesh period
fall below the default for that frequency (accuracy), or exceed it by ``REGRID_FACTOR``
(waste), the point is re-solved on the default grid and the branch goes on from there.  Each
point stores its grid (``steps_per_mesh``).

Contracting stretches (``fast=True``, ``cfdyn.orbits.contracting``): where every multiplier
lies within ``RHO_ENTER`` of zero and the branch heads towards the end of the range, it is
followed by natural-parameter steps (a map and a Newton step with a fresh monodromy a point)
until max |mu| would pass ``contracting.RHO_FAST``; then the arclength goes on from there.

Special points (``floquet``) are detected by a sign change between neighbouring points of a
test function and located along the arclength by regula falsi with the Illinois modification
and a final secant step (``roots.illinois``; each trial a corrected point) to ``loc_tol`` in
the parameter.  At a period doubling, ``switch`` starts the branch of
period-2n orbits from the critical (multiplier -1) eigenvector and continues it the same way,
recursively, so a cascade can be followed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import interrupts, validate
from ..errors import CfdynError, Interrupted, ParameterError, RunFailed
from ..integrate.rk4 import STATUS_OK
from ..models import require
from ..models.base import DEFAULT_MAX_DTAU, default_steps_per_mesh
from . import floquet
from .branch import Branch, SpecialPoint
from .floquet import FOLD, NEIMARK_SACKER, PERIOD_DOUBLING
from .grazing import LEVELS, grazing_values, orbit_extent
from .roots import illinois
from .shooting import monodromy, periodic_orbit, stroboscopic_map

CHORD_RATE = 0.3  # recompute the Jacobian when a step shrinks the residual less than this
MAX_CHORD_ITERATIONS = 16
MAX_REFRESHES = 3
GRAZING_ITERATIONS = 64  # a located trial's second try: Newton at a grazing orbit converges
# only linearly there (the map's derivative jumps with the contact pattern; rate 1/2 measured
# on the face gear's separation grazing)
GRAZING_REFRESHES = 8  # (a refreshed Jacobian does not make it faster there)
MAX_CORRECTION = 0.5  # the corrector may move the predicted point by at most this times ds
MIN_TANGENT_COS = 0.9  # and the tangent may turn by at most 26 degrees in one step
REGRID_FACTOR = 1.6
WALK_MIN_STEPS = 32  # steps per mesh period of a coarsened grid, at least
REJOIN = 1e-6  # P^(n/2)(y) - y below this times the scale: a period-n orbit is period n/2
REACHED = 1e-4  # a period doubling this close (times the range) to where a switched branch
# turned back or rejoined is the other end of that branch's bubble: not switched at again
MAX_SWITCH_PERIOD = 64  # forcing periods: the deepest level of a switched cascade


class _Problem:
    """The family of period-n maps over the parameter, on the current time grid."""

    def __init__(self, instance, name, omega_h, steps, width, period, frequency, regrid,
                 grid_scale=1.0):
        self.instance, self.name, self.omega_h = instance, name, omega_h
        self.steps, self.width, self.period = steps, width, period
        self.frequency, self.regrid = frequency, regrid
        self.grid_scale = grid_scale  # the default grid coarsened by this (a walk grid)
        self.cost = 0
        self._systems: dict = {}

    def doubled(self):
        p = _Problem(self.instance, self.name, self.omega_h, self.steps, self.width,
                     2 * self.period, self.frequency, self.regrid, self.grid_scale)
        p._systems = self._systems
        return p

    def system(self, q):
        key = (float(q), self.steps)
        s = self._systems.get(key)
        if s is None:
            p = q * self.width
            if self.frequency:
                s = self.instance.at(p, self.steps)
            else:
                s = self.instance.with_values(**{self.name: p}).at(self.omega_h, self.steps)
            if len(self._systems) >= 16:
                self._systems.clear()
            self._systems[key] = s
        return s

    def with_monodromy(self, u):
        """``(P^n(y) - y, M, system)`` at ``u = (y, q)``."""
        s = self.system(u[-1])
        yT, M, status = monodromy(s, u[:-1], self.period)
        self.cost += self.period
        if status != STATUS_OK:
            raise RunFailed("the orbit diverged")
        return yT - u[:-1], M, s

    def residual(self, u):
        """``(P^n(y) - y, system)`` at ``u = (y, q)``, the state alone."""
        s = self.system(u[-1])
        yT, status = stroboscopic_map(s, u[:-1], self.period)
        self.cost += self.period
        if status != STATUS_OK:
            raise RunFailed("the orbit diverged")
        return yT - u[:-1], s

    def dG_dq(self, u):
        """Central differences in q; one-sided where q sits on a bound of the parameter (a
        value on the other side is refused by its range, e_r = 0 say)."""
        q = float(u[-1])
        h = 1e-6 * max(1.0, abs(q))

        def at(x):
            return self.residual(np.concatenate([u[:-1], [x]]))[0]

        try:
            up = at(q + h)
        except ParameterError:
            return (at(q) - at(q - h)) / h
        try:
            down = at(q - h)
        except ParameterError:
            return (up - at(q)) / h
        return (up - down) / (2.0 * h)


@dataclass
class _Point:
    """A converged branch point and what the next step needs from it."""

    u: np.ndarray
    M: np.ndarray
    system: object
    Gq: np.ndarray  # dG/dq
    t: np.ndarray  # unit tangent
    J: np.ndarray  # the bordered Jacobian [[M - I, dG/dq], [t]]
    mu: np.ndarray
    tests: dict
    extent: tuple  # exact min and max of delta/b over the orbit, its contact regime


def _bordered(M, Gq, t):
    n = M.shape[0]
    J = np.zeros((n + 1, n + 1))
    J[:n, :n] = M - np.eye(n)
    J[:n, n] = Gq
    J[n] = t
    return J


def _tangent(M, Gq, previous):
    """Unit null vector of ``[M - I, dG/dq]``, oriented along ``previous``."""
    n = M.shape[0]
    _, _, vt = np.linalg.svd(np.hstack([M - np.eye(n), Gq[:, None]]))
    t = vt[-1] / np.linalg.norm(vt[-1])
    if previous is not None and np.dot(t, previous) < 0:
        t = -t
    return t


def _point(prob, u, M, s, previous_t, extent=None):
    """The branch point at the solution ``u`` with monodromy ``M``: tangent, multipliers,
    test functions and the bordered Jacobian (``extent``: the orbit's, when already known)."""
    Gq = prob.dG_dq(u)
    t = _tangent(M, Gq, previous_t)
    mu = floquet.multipliers(M)
    J = _bordered(M, Gq, t)
    if extent is None:
        extent = orbit_extent(s, u[:-1], prob.period)
        prob.cost += prob.period
    return _Point(u, M, s, Gq, t, J, mu, _indicators(s, mu, t[-1], extent), extent)


def _indicators(system, mu, tangent_q, extent):
    """The bifurcation test functions, and for a model with backlash the grazing ones."""
    tests = floquet.indicators(mu, tangent_q)
    if system.has_backlash:
        tests.update(grazing_values(extent[0]))
    return tests


def _correct(prob, u_pred, t, u_prev, ds, tol, A, iterations=MAX_CHORD_ITERATIONS,
             refreshes_allowed=MAX_REFRESHES, linear_ok=False):
    """Newton on the orbit and the arclength condition from the predicted point, with the
    bordered Jacobian ``A`` of the previous point (None: computed at the predicted point)
    updated by Broyden's rank-one formula after each step, and recomputed where the
    residual falls by less than ``CHORD_RATE``, at most ``refreshes_allowed`` times; then it
    fails, or with ``linear_ok`` (a located trial's second try, where Newton converges only
    linearly or cycles between the two sides of a grazing, the Jacobian jumping between them)
    goes on with Broyden's updates, the step halved each time the residual does not fall by
    a tenth.  Returns ``(u, M, system, iterations,
    refreshes)`` or None when it fails."""
    u = u_pred.copy()
    last = np.inf
    refreshes = 0
    damping = 1.0
    A = None if A is None else A.copy()
    F_prev = du = None
    try:
        for it in range(iterations + 1):
            if A is None:
                r, M, s = prob.with_monodromy(u)
            else:
                r, s = prob.residual(u)
            F = np.concatenate([r, [float(np.dot(t, u - u_prev) - ds)]])
            size = max(float(np.max(np.abs(r))) / s.scale, abs(F[-1]))
            if size <= tol:
                _, M, s = prob.with_monodromy(u)
                return u, M, s, it, refreshes
            if it == iterations or not np.isfinite(size):
                return None
            slow = A is not None and size > CHORD_RATE * last
            if A is None or (slow and refreshes < refreshes_allowed):
                if A is not None:
                    _, M, s = prob.with_monodromy(u)
                A = _bordered(M, prob.dG_dq(u), t)
                refreshes += 1
            elif slow and not linear_ok:
                return None
            elif du is not None:  # Broyden: A du = F - F_prev along the last step
                A += np.outer(F - F_prev - A @ du, du) / float(np.dot(du, du))
            if linear_ok and size >= 0.9 * last:  # Newton cycles across the kink: damp it
                damping *= 0.5
            last, F_prev = size, F
            du = damping * np.linalg.solve(A, -F)
            if not np.all(np.isfinite(du)) or np.max(np.abs(du)) > 10.0 * max(ds, 1e-3):
                return None  # Newton left the neighbourhood of the predicted point
            u = u + du
    except (CfdynError, np.linalg.LinAlgError):  # diverged, a parameter outside its range,
        return None  # or a singular Jacobian: a failed step
    return None


def _step(prob, pt: _Point, ds, tol):
    """One step of length ``ds`` from ``pt``: the new point, or None where the corrector fails
    or lands where the branch cannot be followed from ``pt`` (see ``MAX_CORRECTION`` and
    ``MIN_TANGENT_COS``: a long step on a curved branch can otherwise converge onto another
    part of it, even behind)."""
    u_pred = pt.u + ds * pt.t
    step = _correct(prob, u_pred, pt.t, pt.u, ds, tol, pt.J)
    if step is None:
        return None, 0, 0
    u, M, s, iters, refreshes = step
    if np.linalg.norm(u - u_pred) > MAX_CORRECTION * ds:
        return None, 0, 0
    try:
        new = _point(prob, u, M, s, pt.t)
    except CfdynError:
        return None, 0, 0
    if float(np.dot(new.t, pt.t)) < MIN_TANGENT_COS:
        return None, 0, 0
    return new, iters, refreshes


def continuation(instance, parameter: str, start: float, stop: float, omega_h=None,
                 period: int = 1, y0=None, ds: float | None = None, ds_min: float = 1e-5,
                 ds_max: float | None = None, max_points: int = 2000, tol: float = 1e-10,
                 loc_tol: float = 1e-8, settle: int = 200, steps_per_mesh: int | None = None,
                 switch: bool = False, max_period: int = MAX_SWITCH_PERIOD,
                 grid_scale: float = 1.0, fast: bool = False) -> Branch:
    """Continue the period-``period`` orbit from ``parameter = start`` towards ``stop``
    (either direction), around folds, labelling each point stable or unstable and locating
    folds, period doublings and Neimark-Sacker points; with ``switch``, also the period-2n
    branch from each period doubling, recursively up to period ``max_period`` (in
    ``Branch.switched``).  ``grid_scale`` > 1 (a frequency parameter on its default grid
    only): each block's grid that many times coarser than the default, down to
    ``WALK_MIN_STEPS`` a mesh period (a walk grid: see ``grazing.grazing_limits``).  Always
    returns what was computed, with ``stop_reason``; an interrupt raises ``Interrupted``
    whose ``partial`` is the branch cut where it stopped (``cfdyn.interrupts``)."""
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
        steps = _grid_for(start, direction, grid_scale)
    else:
        steps = instance.at(omega_h).steps_per_mesh
    prob = _Problem(instance, parameter, omega_h, steps, width, period, frequency,
                    regrid=frequency and steps_per_mesh is None,
                    grid_scale=grid_scale if frequency and steps_per_mesh is None else 1.0)
    max_period = validate.integer("max_period", max_period, period, 1024, "forcing periods")
    settings = _Settings(start / width, stop / width, direction, ds or 0.01, ds_min,
                         ds_max or 0.05, max_points, tol, loc_tol, switch, (), max_period,
                         fast=bool(fast))
    branch = Branch(model.name, parameter, period)
    try:
        orbit = periodic_orbit(prob.system(start / width), period=period, y0=y0, tol=tol,
                               settle=settle)
    except CfdynError as exc:
        branch.stop_reason = f"no orbit at the start: {exc}"
        branch.failed = True
        return branch
    prob.cost += orbit.forcing_periods
    u = np.concatenate([orbit.state, [start / width]])
    try:
        first = _point(prob, u, orbit.monodromy, orbit.system, None, _orbit_extent(orbit))
    except CfdynError as exc:
        branch.stop_reason = f"no tangent at the start: {exc}"
        branch.failed = True
        return branch
    if first.t[-1] * direction < 0:
        first = _reoriented(first)
    _record(prob, branch, first)
    try:
        _follow(prob, branch, first, settings)
    except Interrupted as exc:
        exc.partial = branch  # the tree as far as it got (a switched branch cut is left out)
        raise
    return branch


@dataclass
class _Settings:
    q_start: float
    q_stop: float
    direction: float
    ds: float
    ds_min: float
    ds_max: float
    max_points: int
    tol: float
    loc_tol: float
    switch: bool
    rejoin: tuple = ()  # period doublings of the parent branch (a switched branch ends there)
    max_period: int = MAX_SWITCH_PERIOD
    switched: bool = False  # a branch started by switching (it may collapse onto its parent)
    fast: bool = False  # contracting stretches by natural-parameter steps (``contracting``)

    @property
    def q_range(self):
        return min(self.q_start, self.q_stop), max(self.q_start, self.q_stop)


def default_grid(p, scale=1.0):
    """Steps per mesh period at frequency ``p``: the default (``default_steps_per_mesh``), or
    that many times coarser (``scale`` > 1), at least ``WALK_MIN_STEPS``, a multiple of 10
    like the default (the stiffness jumps on step boundaries)."""
    if scale == 1.0:
        return default_steps_per_mesh(p)
    return default_steps_per_mesh(p, DEFAULT_MAX_DTAU * scale, WALK_MIN_STEPS)


def _grid_for(p, heading, scale=1.0):
    """Steps per mesh period for a block of the branch that starts at frequency ``p`` and
    heads up (+1) or down (-1) in it: the default there, with headroom when heading down
    (where the default grows)."""
    return default_grid(p / 1.25 if heading < 0 else p, scale)


def _reoriented(pt: _Point) -> _Point:
    """``pt`` with its tangent flipped (the bordered Jacobian's last row with it)."""
    t = -pt.t
    J = _bordered(pt.M, pt.Gq, t)
    return _Point(pt.u, pt.M, pt.system, pt.Gq, t, J, pt.mu,
                  _indicators(pt.system, pt.mu, t[-1], pt.extent), pt.extent)


def _orbit_extent(orbit):
    return orbit.min_delta, orbit.max_delta, orbit.regime


def _record(prob, branch, pt: _Point):
    interrupts.check()  # an interrupt a C callback swallowed stops the branch here
    n = pt.u.size - 1
    lo, hi, regime = pt.extent
    branch.parameter.append(float(pt.u[n] * prob.width))
    branch.states.append(pt.u[:n].copy())
    branch.multipliers.append(pt.mu)
    branch.min_delta.append(lo)
    branch.max_delta.append(hi)
    branch.regime.append(regime)
    branch.steps_per_mesh.append(prob.steps)


def _follow(prob, branch, pt: _Point, cfg: _Settings):
    """Step along the branch from ``pt`` until it leaves the range, fails or is full; then
    switch at its period doublings when asked."""
    name = branch.parameter_name
    lo_q, hi_q = cfg.q_range
    ds = cfg.ds
    cooldown = 0  # arclength points to take after a stretch ended before another may start
    try:
        while True:
            if cfg.fast and not cfg.switched and cooldown == 0 and _may_stretch(pt, cfg):
                pt, finished = _stretch(prob, branch, pt, cfg)
                if finished:
                    break
                if pt is None:
                    branch.failed = True
                    break
                cooldown = STRETCH_COOLDOWN
            if len(branch) >= cfg.max_points:
                branch.stop_reason = f"reached {cfg.max_points} points"
                break
            new = None
            while ds >= cfg.ds_min:
                new, iters, refreshes = _step(prob, pt, ds, cfg.tol)
                if new is not None:
                    break
                ds *= 0.5
            if new is None:
                branch.stop_reason = (f"Newton failed below the minimum step ({cfg.ds_min:g}) "
                                      f"at {name} = {pt.u[-1] * prob.width:.8g}")
                branch.failed = True
                break
            u_new = new.u
            kinds = floquet.crossings(pt.tests, new.tests, pt.mu, new.mu) + [
                k for k in LEVELS if k in pt.tests and pt.tests[k] * new.tests[k] < 0]
            rejoined = _collapsed(prob, new, cfg)
            for kind in kinds:
                if rejoined is not None:
                    break  # the step crossed onto the parent orbit: nothing on it is this one's
                sp = _locate(prob, kind, pt, new.u, ds, cfg)
                if sp is None or not lo_q * prob.width <= sp.parameter <= hi_q * prob.width:
                    continue
                sp.after = len(branch) - 1
                if kind in LEVELS:
                    dp = new.u[-1] - pt.u[-1]
                    sp.slope = float(np.sign((new.extent[0] - pt.extent[0]) * dp))
                branch.special.append(sp)
            if rejoined is not None:
                branch.rejoined_at = rejoined[0]
                branch.stop_reason = (f"rejoined the period-{prob.period // 2} branch"
                                      f"{rejoined[1]}")
                break
            q_new = u_new[-1]
            if q_new > hi_q or q_new < lo_q:
                end = hi_q if q_new > hi_q else lo_q
                _finish_at(prob, branch, pt, new, end, cfg.tol)
                where = f"({name} = {end * prob.width:g})"
                if end == (hi_q if cfg.direction > 0 else lo_q):
                    branch.stop_reason = f"reached the end of the range {where}"
                else:
                    branch.stop_reason = (f"turned back after a fold and left the range at "
                                          f"its other end {where}")
                break
            _record(prob, branch, new)
            pt = new
            cooldown = max(cooldown - 1, 0)
            if refreshes == 0 and iters <= 5:
                ds = min(cfg.ds_max, 1.5 * ds)
            if prob.regrid:
                pt = _regridded(prob, pt, cfg.tol)
    except KeyboardInterrupt as exc:  # never a result: the cut branch goes with the interrupt
        where = branch.parameter[-1] if len(branch) else pt.u[-1] * prob.width
        branch.stop_reason = (f"interrupted at {name} = {where:.8g} "
                              f"(the {len(branch)} points before are kept)")
        branch.failed = True
        branch.forcing_periods = prob.cost
        raise Interrupted(f"interrupted while continuing the period-{prob.period} branch at "
                          f"{name} = {where:.8g}", partial=branch) from exc
    branch.forcing_periods = prob.cost
    if cfg.switch:
        reached: list[float] = []  # period doublings a switched branch already ran into
        for sp in list(branch.special):
            if sp.kind != PERIOD_DOUBLING or 2 * prob.period > cfg.max_period or any(
                    abs(sp.parameter - r) < REACHED * prob.width for r in reached):
                continue
            child = _switch(prob, branch, sp, cfg)
            branch.switched.append(child)
            reached += [f.parameter for f in child.special if f.kind == FOLD]
            if len(child):  # where it turned back at the ends of its range of parameters
                reached += [min(child.parameter), max(child.parameter)]
            if child.rejoined_at is not None:
                reached.append(child.rejoined_at)


RHO_ENTER = 0.2  # a stretch starts where max |mu| is below this (ends above contracting.RHO_FAST)
STRETCH_COOLDOWN = 3  # and not within this many arclength points of the end of the last one


def _may_stretch(pt: _Point, cfg: _Settings) -> bool:
    """Whether the branch can go on from ``pt`` by natural-parameter steps: all multipliers
    within ``RHO_ENTER`` of zero and the branch heading towards the end of the range."""
    heading = pt.t is None or pt.t[-1] * cfg.direction > 0
    return heading and bool(np.max(np.abs(pt.mu)) < RHO_ENTER)


def _stretch(prob, branch, pt: _Point, cfg: _Settings):
    """A contracting stretch from ``pt`` (``contracting.stretch``); returns ``(point,
    finished)``, the point a full branch point (tangent, bordered Jacobian) from which the
    arclength goes on, or ``(None, False)`` with the reason where it has none."""
    from . import contracting

    def make(u, M, s, extent):
        mu = floquet.multipliers(M)
        return _Point(u, M, s, None, None, None, mu,
                      _indicators(s, mu, cfg.direction, extent), extent)

    def record(point):
        _record(prob, branch, point)

    last, finished = contracting.stretch(prob, branch, pt, cfg, make, record)
    if finished or last.t is not None:
        return last, finished
    try:
        full = _point(prob, last.u, last.M, last.system, None, last.extent)
    except CfdynError as exc:
        branch.stop_reason = (f"no tangent at {branch.parameter_name} = "
                              f"{last.u[-1] * prob.width:.8g}: {exc}")
        return None, False
    if full.t[-1] * cfg.direction < 0:
        full = _reoriented(full)
    return full, False


def _collapsed(prob, pt: _Point, cfg: _Settings):
    """On a switched branch: None while ``pt`` is an orbit of the full period; where it has
    collapsed onto the half-period orbit it came from (the branch passed back through a
    period doubling of its parent: the other end of a bubble), the words saying where."""
    if not cfg.switched or prob.period % 2:
        return None
    half, status = stroboscopic_map(pt.system, pt.u[:-1], prob.period // 2)
    prob.cost += prob.period // 2
    if status != STATUS_OK or np.max(np.abs(half - pt.u[:-1])) > REJOIN * pt.system.scale:
        return None
    p = float(pt.u[-1] * prob.width)
    if not cfg.rejoin:
        return p, f" near {prob.name} = {p:.8g}"
    where = min(cfg.rejoin, key=lambda r: abs(r - p))
    return where, f" at its period doubling at {prob.name} = {where:.8g}"


def regrid_steps(prob, q, heading):
    """The grid a block of the branch should switch to at ``q``, heading up (+1) or down (-1)
    in the frequency, where the current one is too coarse or wasteful there (see the module
    docstring); None where it is kept."""
    p = float(q * prob.width)
    need = default_grid(p, prob.grid_scale)
    if need <= prob.steps <= REGRID_FACTOR * need:
        return None
    return _grid_for(p, heading, prob.grid_scale)


def _regridded(prob, pt: _Point, tol) -> _Point:
    """``pt`` re-solved on the grid of ``regrid_steps``; ``pt`` unchanged where the grid is
    kept or the new one fails."""
    steps = regrid_steps(prob, pt.u[-1], np.sign(pt.t[-1]))
    if steps is None:
        return pt
    old, prob.steps = prob.steps, steps
    try:
        orbit = periodic_orbit(prob.system(pt.u[-1]), period=prob.period, y0=pt.u[:-1],
                               tol=tol)
        prob.cost += orbit.forcing_periods
        u = np.concatenate([orbit.state, [pt.u[-1]]])
        return _point(prob, u, orbit.monodromy, orbit.system, pt.t, _orbit_extent(orbit))
    except CfdynError:
        prob.steps = old  # keep the grid that works
        return pt


def _finish_at(prob, branch, pt: _Point, new: _Point, q_end, tol):
    """The last point exactly at the end of the range (Newton at fixed parameter)."""
    n = pt.u.size - 1
    w = (q_end - pt.u[n]) / (new.u[n] - pt.u[n])
    y = pt.u[:n] + w * (new.u[:n] - pt.u[:n])
    s = prob.system(q_end)
    try:
        orbit = periodic_orbit(s, period=prob.period, y0=y, tol=tol)
    except CfdynError:
        return
    prob.cost += orbit.forcing_periods
    u = np.concatenate([orbit.state, [q_end]])
    _record(prob, branch, _Point(u, orbit.monodromy, s, pt.Gq, pt.t, pt.J, orbit.multipliers,
                                 {}, _orbit_extent(orbit)))


def _locate(prob, kind, pt: _Point, u1, ds1, cfg: _Settings):
    """The root of the test function of ``kind`` on the arclength between ``pt`` and the next
    point ``u1``, where it changes sign (``roots.illinois``, each trial a corrected point).
    Without the Illinois modification regula falsi stalls on a strongly curved test
    function, one end fixed: a separation grazing, where min delta/b falls from +1 fast once
    the teeth part, stopped 2.8e-5 short in omega_h after 60 trials (min delta/b = 1.00008;
    k = 0.15, n1 = 2)."""
    def value(sigma):
        u_pred = pt.u + sigma * pt.t
        step = _correct(prob, u_pred, pt.t, pt.u, sigma, cfg.tol, pt.J)
        if step is None:  # at a grazing Newton converges only linearly (rate about 1/2)
            step = _correct(prob, u_pred, pt.t, pt.u, sigma, cfg.tol, None,
                            GRAZING_ITERATIONS, GRAZING_REFRESHES, linear_ok=True)
        if step is None:
            return None, None
        u, M, s, _, _ = step
        try:
            p = _point(prob, u, M, s, pt.t)
        except CfdynError:
            return None, None
        return p.tests[kind], p

    b = float(np.dot(pt.t, u1 - pt.u)) or ds1
    fb, end = value(b)
    if fb is None:
        return None

    def converged(lo, hi, fc):
        width = abs(hi - lo)
        return (width * prob.width * max(abs(pt.t[-1]), 1e-3) < cfg.loc_tol or fc == 0.0
                or width < 1e-14)

    at = illinois(value, 0.0, pt.tests[kind], b, fb, converged, best=(fb, end))
    if at is None:
        return None
    n = pt.u.size - 1
    smooth = floquet.crossing_multiplier_at(kind, at.mu) if kind in floquet.KINDS else True
    if kind == NEIMARK_SACKER and not smooth:
        return None  # no complex pair on the circle: a neutral saddle, not a torus
    lo, hi, _ = at.extent
    return SpecialPoint(kind, float(at.u[n] * prob.width), at.mu, at.u[:n].copy(), lo, hi,
                        prob.steps, smooth=smooth)


def _switch(parent_prob, parent: Branch, sp: SpecialPoint, cfg: _Settings) -> Branch:
    """The period-2n branch born at the period doubling ``sp``: started from the orbit there
    displaced along the critical eigenvector, then continued like any branch."""
    prob = parent_prob.doubled()
    prob.steps = sp.steps_per_mesh or prob.steps
    prob.cost = 0
    child = Branch(parent.model, parent.parameter_name, prob.period, origin=sp)
    q = sp.parameter / prob.width
    u_star = np.concatenate([sp.state, [q]])
    where = f"{parent.parameter_name} = {sp.parameter:.8g}"
    try:
        _, M1, status = monodromy(prob.system(q), sp.state, parent_prob.period)
        if status != STATUS_OK:
            raise RunFailed("the orbit diverged")
        v = floquet.flip_vector(M1)
    except CfdynError as exc:
        child.stop_reason = f"no switch at the period doubling at {where}: {exc}"
        child.failed = True
        return child
    t = np.concatenate([v, [0.0]])
    scale = prob.system(q).scale
    first = None
    for ds in (1e-2 * scale, 3e-3 * scale, 1e-3 * scale):
        step = _correct(prob, u_star + ds * t, t, u_star, ds, cfg.tol, None)
        if step is None:
            continue
        u, M, s, _, _ = step
        # converged back onto the period-n orbit: not the new branch
        half, _ = stroboscopic_map(s, u[:-1], parent_prob.period)
        if np.max(np.abs(half - u[:-1])) > 1e3 * cfg.tol * s.scale:
            try:
                first = _point(prob, u, M, s, t)
            except CfdynError:
                continue
            break
    if first is None:
        child.stop_reason = (f"no period-{prob.period} orbit found next to the period "
                             f"doubling at {where}")
        child.failed = True
        return child
    # continue away from the period-n orbit: the parameter goes where the new branch goes
    heading = 1.0 if first.u[-1] >= q else -1.0
    if first.t[-1] * heading < 0:
        first = _reoriented(first)
    _record(prob, child, first)
    pds = tuple(p.parameter for p in parent.special if p.kind == PERIOD_DOUBLING)
    sub = _Settings(cfg.q_start, cfg.q_stop, heading, cfg.ds, cfg.ds_min, cfg.ds_max,
                    cfg.max_points, cfg.tol, cfg.loc_tol, cfg.switch, pds, cfg.max_period,
                    switched=True)
    _follow(prob, child, first, sub)
    return child


__all__ = ["FOLD", "NEIMARK_SACKER", "PERIOD_DOUBLING", "Branch", "SpecialPoint",
           "continuation"]
