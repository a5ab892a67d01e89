"""Stretches of a branch where the orbit contracts strongly: natural-parameter steps.

Where every Floquet multiplier lies within ``RHO_FAST`` of zero, ``M - I`` is far from
singular: the branch is a graph over the parameter (no fold: that needs a multiplier +1) and
no period doubling or torus point lies on it (a multiplier at -1 or on the circle).  There a
step needs neither the arclength nor the tangent, and the corrector is cheaper than the
Broyden-updated Newton of the arclength (``orbits.arclength``):

    y1 = P(y_pred)                       one map: the predictor's error times max |mu|
    y  = y1 + (I - M(y1))^-1 (P(y1) - y1)   Newton steps, M from the variational equations
    P(y) - y <= tol * scale              checked by the run that also gives the extent

(``solve``, policy ``STRETCH``: up to ``MAX_NEWTON`` steps, ``M`` integrated again, at most
``MAX_REFRESHES`` times, where a step shrinks the residual by less than 0.3; every run gives
the extent of delta/b, and the last is the tangent run at the solution; the predictor is the
secant through the last two points, the tangent at a stretch's first point)

so a point costs a map and one tangent run where the map's contraction already closes the
orbit (the default gear below omega_h = 0.2, where ``max |mu|`` is below 1e-9), a map and two
tangent runs with one Newton step in between elsewhere, instead of about five maps, a
monodromy, the two maps of ``dG/dq`` and the extent run on the arclength (and no step is
rejected for turning: the parameter is the arclength).  For the gear drives of the paper the
forcing period spans many mesh periods, and ``max |mu|`` stays below 0.06 over the whole range
0.05-1.5 of the default gear: the whole branch is such a stretch.

The multipliers recorded at a point are those of its own orbit: the monodromy of the run that
closed it.  A stretch ends, handing the branch back to pseudo-arclength at its last
point, where ``max |mu|`` would pass ``RHO_FAST`` (after ``PAST_TRIES`` halvings of the step);
a step on which it moves by more than ``RHO_JUMP`` is halved, so the growth towards a
bifurcation is seen. Grazing points are located on the stretch by the Illinois variant of
regula falsi in the parameter, each trial such a point (the same test function ``min delta/b -
level`` as on the arclength).

Step control: the step (in the scaled parameter ``q``) grows by 1.5 after a point that
converged with at most ``EASY_STEPS`` chord steps, up to ``ds_max``; it is capped so that min
delta/b moves by at most ``LO_STEP`` near a contact boundary (within ``NEAR_LEVEL``), or a
fifth of its distance to the nearest one farther away (two grazings closer than that could
otherwise fall inside one step), and min and max delta/b each by at most ``FIGURE_STEP``
(the density of the figure: neighbouring points of a drawn branch at most a quarter of the
half backlash apart in delta/b, and at most ``ds_max`` of the range apart in the parameter).
A step is halved where min or max delta/b moved by more than twice its cap, or the state by
more than ``STATE_STEP`` times ``ds_max`` (``_resolved``); a step that fails is halved too,
down to ``ds_min``, then the branch is handed back.
"""

from __future__ import annotations

import numpy as np

from ..errors import CfdynError
from . import floquet
from .branch import SpecialPoint
from .branch_family import regrid_steps
from .grazing import LEVELS
from .newton import Evaluation, Policy
from .newton import solve as newton_solve
from .roots import illinois

RHO_FAST = 0.4  # a stretch holds while max |mu| stays below this
RHO_JUMP = 0.2  # a step on which max |mu| moves by more than this is halved
LO_STEP = 0.05  # the most min delta/b may move in one step near a contact boundary
NEAR_LEVEL = 0.25  # "near": min delta/b within this of +1 or -1
FIGURE_STEP = 0.25  # elsewhere min and max delta/b each move by at most this in one step
STATE_STEP = 2.0  # a step may move the state by at most this times ds_max (Euclidean)
MAX_NEWTON = 8
PAST_TRIES = 2  # a step past RHO_FAST is halved this many times before the hand-over
LOCATE_NEWTON = 64  # near a grazing Newton converges only linearly (rate about 1/2)
MAX_REFRESHES = 3  # fresh monodromies a point, at most
EASY_STEPS = 3  # a point that took at most this many chord steps lets the next step grow
STRETCH = Policy(max_iterations=MAX_NEWTON, update="chord", refresh_rate=0.3,
                 max_refreshes=MAX_REFRESHES, slow_ok=True, final_jacobian=True)


class FixedParameterProblem:
    """Newton's problem of the orbit at a fixed ``q``: ``P^n(y) - y`` with the Jacobian
    ``M - I``; a tangent run gives the orbit's extent too (``data``: ``(run, system)``)."""

    def __init__(self, fam, q):
        self.fam, self.q = fam, q

    def evaluate(self, y, jacobian, final=False):
        run, s = self.fam.run(np.concatenate([y, [self.q]]), tangent=jacobian, extent=jacobian)
        r = run.residual
        J = run.monodromy - np.eye(y.size) if jacobian else None
        return Evaluation(r, float(np.max(np.abs(r))) / s.scale, J, (run, s))


def solve(fam, y_pred, q, tol, M_near, max_newton=MAX_NEWTON, rate=None):
    """The orbit at ``q`` from the predicted state ``y_pred``: one map, then chord Newton
    (``STRETCH``) from ``M_near``, the monodromy of a neighbouring orbit (the last point's):
    each iteration a run of the state alone, the matrix integrated again at the current state
    where an iteration shrinks the residual by less than 0.3 (near a grazing the contact
    pattern, and with it ``M``, changes with the state), at most ``MAX_REFRESHES`` times; the
    last run the tangent run at the solution, so the multipliers and the extent are the
    orbit's own.  ``(y, M, system, extent, newton_steps)`` or None where a run fails or Newton
    does not converge in ``max_newton`` steps."""
    try:
        y = fam.run(np.concatenate([y_pred, [q]]))[0].end
        sol = newton_solve(FixedParameterProblem(fam, q), y, tol,
                           STRETCH.but(max_iterations=max_newton),
                           jacobian=M_near - np.eye(y.size), rate_hint=rate)
    except (CfdynError, np.linalg.LinAlgError):
        return None
    run, s = sol.evaluation.data  # a tangent run (``final_jacobian``): it has the extent
    return sol.x, run.monodromy, s, run.extent, sol.iterations, sol.rate


def stretch(prob, branch, pt, cfg, make_point, record):
    """Follow the branch from ``pt`` (a contracting point heading towards ``cfg.q_stop``) by
    natural-parameter steps; record every point and the grazing points between them.
    ``make_point(u, M, system, extent)`` builds a branch point, ``record(point)`` stores it.
    Returns ``(last point, finished)``: finished where the range's end or ``max_points``
    ended the branch (``branch.stop_reason`` then says so), else the branch goes on from the
    last point by pseudo-arclength (an interrupt is the caller's to catch)."""
    q_end = cfg.q_stop
    direction = cfg.direction
    h = cfg.ds
    previous = None  # the point before pt, for the secant predictor
    rate = None  # the chord's contraction at the last point (it predicts the next one's end)
    while True:
        if len(branch) >= cfg.max_points:
            branch.stop_reason = f"reached {cfg.max_points} points"
            return pt, True
        q0 = float(pt.u[-1])
        new = None
        past = 0  # candidates beyond RHO_FAST so far
        while h >= cfg.ds_min:
            q1 = q0 + direction * h
            last = direction * (q1 - q_end) >= 0
            if last:
                q1 = q_end
            y_pred = _predicted(pt, previous, q1)
            sol = solve(prob, y_pred, q1, cfg.tol, _predicted_monodromy(pt, previous, q1),
                        rate=rate)
            if sol is not None:
                y, M, s, extent, steps, new_rate = sol
                cand = make_point(np.concatenate([y, [q1]]), M, s, extent)
                rho0, rho1 = float(np.max(np.abs(pt.mu))), float(np.max(np.abs(cand.mu)))
                if rho1 >= RHO_FAST:
                    past += 1
                    if past > PAST_TRIES:  # towards a bifurcation: the arclength takes over
                        return pt, False
                elif abs(rho1 - rho0) <= RHO_JUMP and _resolved(pt, cand, cfg):
                    new, rate = cand, new_rate
                    break
            h *= 0.5
        if new is None:
            return pt, False
        found = []
        for kind, level in LEVELS.items():
            if kind in pt.tests and pt.tests[kind] * new.tests[kind] < 0:
                sp = _locate(prob, kind, level, pt, new, cfg)
                if sp is None:  # never a grazing left out: the arclength takes the step
                    return pt, False
                sp.after = len(branch) - 1
                sp.slope = float(np.sign((new.extent[0] - pt.extent[0])
                                         * (new.u[-1] - pt.u[-1])))
                found.append(sp)
        branch.special.extend(found)
        record(new)
        new = _regridded(prob, new, cfg, make_point)
        if last:
            width = prob.width
            branch.stop_reason = (f"reached the end of the range ({branch.parameter_name} = "
                                  f"{q_end * width:g})")
            return new, True
        h = _next_step(h, steps, pt.extent, new.extent, cfg.ds_max)
        previous, pt = pt, new


def _regridded(prob, pt, cfg, make_point):
    """``pt`` solved again on the grid of ``branch_family.regrid_steps`` (the arclength's
    rule); ``pt`` where the grid is kept or the new one fails."""
    steps = regrid_steps(prob, pt.u[-1], cfg.direction) if prob.regrid else None
    if steps is None:
        return pt
    old, prob.steps = prob.steps, steps
    sol = solve(prob, pt.u[:-1], float(pt.u[-1]), cfg.tol, pt.M)
    if sol is None:
        prob.steps = old  # keep the grid that works
        return pt
    y, M, s, extent, _, _ = sol
    return make_point(np.concatenate([y, [pt.u[-1]]]), M, s, extent)


def _allowed_motion(lo):
    """The most min delta/b may move in a step from a point where it is ``lo``."""
    dist = min(abs(lo - level) for level in LEVELS.values())
    return LO_STEP if dist < NEAR_LEVEL else min(0.2 * dist, FIGURE_STEP)


def _predicted(pt, previous, q1):
    """The predicted state at ``q1``: the secant through the last two points of the stretch,
    the tangent at its first point (a point of the arclength has one; a start without a
    tangent keeps its state)."""
    q0 = float(pt.u[-1])
    if previous is not None:
        f = (q1 - q0) / (q0 - float(previous.u[-1]))
        return pt.u[:-1] + f * (pt.u[:-1] - previous.u[:-1])
    if pt.t is not None and abs(pt.t[-1]) > 1e-12:
        return pt.u[:-1] + (q1 - q0) / pt.t[-1] * pt.t[:-1]
    return pt.u[:-1].copy()


def _predicted_monodromy(pt, previous, q1):
    """The chord's matrix at ``q1``: the secant through the last two points' monodromies (as
    the state's predictor), the last one's alone at a stretch's first point."""
    if previous is None:
        return pt.M
    f = (q1 - float(pt.u[-1])) / (float(pt.u[-1]) - float(previous.u[-1]))
    return pt.M + f * (pt.M - previous.M)


def _resolved(a, b, cfg) -> bool:
    """Whether the step from ``a`` to ``b`` is short enough to be taken: min delta/b moved
    by at most twice the allowed motion, the state by at most ``STATE_STEP`` times
    ``cfg.ds_max`` (in the arclength's units).  There is no bound on the corrector's move,
    unlike the arclength's ``MAX_CORRECTION``: the map's contraction makes a poor prediction
    harmless (on the default gear the corrections reach 2.4 times the step, the median 0.2),
    and a landing on another orbit past a fold is kept out by the multipliers (below
    ``RHO_FAST`` at both ends, moving by at most ``RHO_JUMP``) and these two bounds."""
    return (abs(b.extent[0] - a.extent[0]) <= 2.0 * _allowed_motion(a.extent[0])
            and abs(b.extent[1] - a.extent[1]) <= 2.0 * FIGURE_STEP
            and float(np.linalg.norm(b.u[:-1] - a.u[:-1])) <= STATE_STEP * cfg.ds_max)


def _next_step(h, newton_steps, a, b, h_max):
    """The next step after the one from extent ``a`` to extent ``b`` (module docstring:
    growth, and the caps from the motion of min and max delta/b)."""
    grow = 1.5 * h if newton_steps <= EASY_STEPS else h
    for moved, allowed in ((abs(b[0] - a[0]), _allowed_motion(b[0])),
                           (abs(b[1] - a[1]), FIGURE_STEP)):
        if moved > 0:
            grow = min(grow, h * allowed / moved)
    return min(max(grow, 0.25 * h), h_max)


def _locate(prob, kind, level, a_pt, b_pt, cfg):
    """The grazing of ``kind`` between two points of a stretch: the root in ``q`` of min
    delta/b - ``level`` (``roots.illinois``) to ``cfg.loc_tol`` in the parameter, each trial
    a point solved from the state interpolated between the ends; None where the trials
    fail."""
    q_a0, q_b0 = float(a_pt.u[-1]), float(b_pt.u[-1])
    y_a0, y_b0 = a_pt.u[:-1], b_pt.u[:-1]

    def trial(q):
        w = (q - q_a0) / (q_b0 - q_a0)
        sol = solve(prob, y_a0 + w * (y_b0 - y_a0), q, cfg.tol, a_pt.M, LOCATE_NEWTON)
        if sol is None:
            return None, None
        y, M, _, extent, _, _ = sol
        return extent[0] - level, (q, y, M, extent)

    best = illinois(trial, q_a0, a_pt.extent[0] - level, q_b0, b_pt.extent[0] - level,
                    lambda qa, qb, fc: abs(qb - qa) * prob.width < cfg.loc_tol or fc == 0.0)
    if best is None:
        return None
    qc, y, M, (lo, hi, _) = best
    return SpecialPoint(kind, float(qc * prob.width), floquet.multipliers(M), y.copy(), lo, hi,
                        prob.steps)


__all__ = ["RHO_FAST", "STRETCH", "solve", "stretch"]
