"""The pseudo-arclength corrector of a branch: its points, the bordered system and one step.

Each point solves (Keller's pseudo-arclength method; Allgower & Georg, *Numerical
Continuation Methods*, ch. 2)::

    G(y, q) = P^n_q(y) - y = 0          the period-n orbit
    t . (u - u_prev) - ds = 0           a step ds along the tangent t

The bordered Jacobian is ``J = [[M - I, dG/dq], [t]]``: ``M`` the monodromy matrix from the
variational equations, ``dG/dq`` by central differences (``BranchFamily.dG_dq``).  The
tangent is the null vector of ``[M - I, dG/dq]``, oriented along the previous one, so the
branch goes around folds.

The corrector (``orbits.newton``, policy ``ARCLENGTH``) starts from the bordered ``J`` of the
previous point and updates it by Broyden's formula: each iteration is then a run of the state
alone (a seventh of the 5-DOF tangent run), a fresh ``J`` where an iteration shrinks the
residual by less than 0.3, at most 3 times, and the last run the tangent run at the solution
(its multipliers, the next tangent).

A step fails when the corrector does not converge, moves the predicted point by more than
``MAX_CORRECTION * ds`` or turns the tangent by more than ``arccos(MIN_TANGENT_COS)`` (on a
curved branch a long step can converge onto another part of the branch, even behind: the false
"fold" that these guards removed).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import CfdynError
from . import floquet
from .grazing import grazing_values
from .newton import Evaluation, Policy, solve

MAX_CORRECTION = 0.5  # the corrector may move the predicted point by at most this times ds
MIN_TANGENT_COS = 0.9  # and the tangent may turn by at most 26 degrees in one step

# the corrector of an arclength step: Broyden from the previous point's Jacobian
ARCLENGTH = Policy(max_iterations=16, update="broyden", refresh_rate=0.3, max_refreshes=3,
                   final_jacobian=True)
# a step with no Jacobian to start from (the first point of a switched branch): one at the
# predicted point, then as above with two more at most
FROM_SCRATCH = ARCLENGTH.but(max_refreshes=2)
# a located trial's second try: at a grazing orbit Newton converges only linearly (the map's
# derivative jumps with the contact pattern; rate 1/2 measured on the face gear's separation
# grazing) or cycles between the two sides of the kink: more iterations, seven more fresh
# Jacobians (they do not make it faster there), then Broyden's updates with the step halved
# each time the residual does not fall by a tenth
AT_GRAZING = ARCLENGTH.but(max_iterations=64, max_refreshes=7, slow_ok=True,
                           damping="on_stall")


@dataclass
class BranchPoint:
    """A converged branch point and what the next step needs from it."""

    u: np.ndarray
    M: np.ndarray
    system: object
    Gq: np.ndarray | None  # dG/dq (None: a point of a contracting stretch)
    t: np.ndarray | None  # unit tangent
    J: np.ndarray | None  # the bordered Jacobian [[M - I, dG/dq], [t]]
    mu: np.ndarray
    tests: dict
    extent: tuple  # exact min and max of delta/b over the orbit, its contact regime


def bordered(M, Gq, t):
    """``[[M - I, dG/dq], [t]]``."""
    n = M.shape[0]
    J = np.zeros((n + 1, n + 1))
    J[:n, :n] = M - np.eye(n)
    J[:n, n] = Gq
    J[n] = t
    return J


def tangent(M, Gq, previous):
    """Unit null vector of ``[M - I, dG/dq]``, oriented along ``previous``."""
    n = M.shape[0]
    _, _, vt = np.linalg.svd(np.hstack([M - np.eye(n), Gq[:, None]]))
    t = vt[-1] / np.linalg.norm(vt[-1])
    if previous is not None and np.dot(t, previous) < 0:
        t = -t
    return t


def indicators(system, mu, tangent_q, extent):
    """The bifurcation test functions, and for a model with backlash the grazing ones."""
    tests = floquet.indicators(mu, tangent_q)
    if system.has_backlash:
        tests.update(grazing_values(extent[0]))
    return tests


def branch_point(fam, u, M, s, previous_t, extent=None) -> BranchPoint:
    """The branch point at the solution ``u`` with monodromy ``M``: tangent, multipliers,
    test functions and the bordered Jacobian (``extent``: the orbit's, when already known;
    else one run for it)."""
    Gq = fam.dG_dq(u)
    t = tangent(M, Gq, previous_t)
    mu = floquet.multipliers(M)
    if extent is None:
        extent = fam.run(u, extent=True)[0].extent
    return BranchPoint(u, M, s, Gq, t, bordered(M, Gq, t), mu,
                       indicators(s, mu, t[-1], extent), extent)


def point_without_tangent(u, M, s, extent, tangent_q) -> BranchPoint:
    """A branch point with its multipliers, extent and test functions but no tangent or
    bordered Jacobian (a point of a contracting stretch, a located grazing's trial):
    ``tangent_q`` stands in for the tangent's parameter component in the fold test."""
    mu = floquet.multipliers(M)
    return BranchPoint(u, M, s, None, None, None, mu, indicators(s, mu, tangent_q, extent),
                       extent)


def reoriented(pt: BranchPoint) -> BranchPoint:
    """``pt`` with its tangent flipped (the bordered Jacobian's last row with it)."""
    t = -pt.t
    return BranchPoint(pt.u, pt.M, pt.system, pt.Gq, t, bordered(pt.M, pt.Gq, t), pt.mu,
                       indicators(pt.system, pt.mu, t[-1], pt.extent), pt.extent)


class ArclengthProblem:
    """Newton's problem of one step: the orbit at ``u`` and the arclength condition
    ``t . (u - u_prev) = ds``; an evaluation's ``data`` is ``(run, system)``."""

    def __init__(self, fam, t, u_prev, ds, extent=False):
        self.fam, self.t, self.u_prev, self.ds = fam, t, u_prev, ds
        self.extent = extent  # the run expected last also locates the orbit's extent

    def evaluate(self, u, jacobian, final=False):
        run, s = self.fam.run(u, tangent=jacobian, extent=self.extent and final)
        r = run.residual
        F = np.concatenate([r, [float(np.dot(self.t, u - self.u_prev) - self.ds)]])
        size = max(float(np.max(np.abs(r))) / s.scale, abs(F[-1]))
        J = (lambda: bordered(run.monodromy, self.fam.dG_dq(u), self.t)) if jacobian else None
        return Evaluation(F, size, J, (run, s))


def correct(fam, u_pred, t, u_prev, ds, tol, J=None, policy=ARCLENGTH, extent=False):
    """The corrected point from ``u_pred``: ``(u, M, system, iterations, refreshes)``, or None
    where Newton fails (a diverged orbit, a parameter outside its range, a singular Jacobian:
    a failed step).  ``J``: the bordered Jacobian to start from (None: one at ``u_pred``).
    ``extent``: the orbit's extent is wanted too (``run.extent`` of the solution's run, where
    the run Newton expected last was it; else None): ``(u, M, system, iterations,
    refreshes, extent)``."""
    policy = policy.but(max_step=10.0 * max(ds, 1e-3))  # Newton left the predicted point
    try:
        sol = solve(ArclengthProblem(fam, t, u_prev, ds, extent), u_pred, tol, policy, J)
    except (CfdynError, np.linalg.LinAlgError):
        return None
    run, s = sol.evaluation.data
    out = (sol.x, run.monodromy, s, sol.iterations, sol.refreshes)
    return (*out, run.extent) if extent else out


def step(fam, pt: BranchPoint, ds, tol):
    """One step of length ``ds`` from ``pt``: ``(new point, iterations, refreshes)``, the point
    None where the corrector fails or lands where the branch cannot be followed from ``pt``
    (``MAX_CORRECTION``, ``MIN_TANGENT_COS``)."""
    u_pred = pt.u + ds * pt.t
    corrected = correct(fam, u_pred, pt.t, pt.u, ds, tol, pt.J, extent=True)
    if corrected is None:
        return None, 0, 0
    u, M, s, iterations, refreshes, extent = corrected
    if np.linalg.norm(u - u_pred) > MAX_CORRECTION * ds:
        return None, 0, 0
    try:
        new = branch_point(fam, u, M, s, pt.t, extent)
    except CfdynError:
        return None, 0, 0
    if float(np.dot(new.t, pt.t)) < MIN_TANGENT_COS:
        return None, 0, 0
    return new, iterations, refreshes


__all__ = ["ARCLENGTH", "AT_GRAZING", "FROM_SCRATCH", "ArclengthProblem", "BranchPoint",
           "bordered", "branch_point", "correct", "point_without_tangent", "reoriented",
           "step", "tangent"]
