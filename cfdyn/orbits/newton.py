"""The one Newton corrector of the orbit solvers, with a policy that each use states.

A problem (shooting at fixed parameter, a branch point on the arclength, a grazing or fold
orbit in two parameters) offers one method::

    problem.evaluate(x, jacobian: bool, final: bool) -> Evaluation(F, size, J, data)

one integration at ``x``: the residual ``F``, its size for the stopping test (each problem
scales it: ``max |P^n(y) - y|`` over the problem's length scale, and the extra equations as
they are), the Jacobian ``J`` when asked (a tangent run: ``orbits.runs``), and whatever the
caller needs from the run (``data``: the system, the monodromy, the extent).  ``final``:
Newton expects this run to be the last, so a problem that needs more from the solution's run
than the residual (the orbit's extent, say) asks for it there.

``solve(problem, x0, tol, policy, jacobian=None)`` iterates ``x <- x - damping J^-1 F`` until
``size <= tol`` and returns the ``Solution`` (the point, its evaluation, iterations, fresh
Jacobians, the sizes).  The ``Policy`` says:

* ``update``: the Jacobian between fresh ones: ``"fresh"`` (a new one every iteration: plain
  Newton), ``"chord"`` (kept) or ``"broyden"`` (kept and updated by Broyden's rank-one formula
  ``A += (dF - A dx) dx^T / dx^T dx`` after each step);
* ``refresh_rate`` and ``max_refreshes``: a fresh Jacobian, at the current iterate, where an
  iteration shrank the size by less than ``refresh_rate``, at most ``max_refreshes`` times
  (None: no cap); past the cap a slow iteration fails the solve, or with ``slow_ok`` it goes
  on with the Jacobian it has;
* ``damping``: ``"none"``; ``"backtrack"`` (the step halved until the size falls, at most ten
  times, then the last trial taken); ``"on_stall"`` (the step halved, for good, each time an
  iteration shrank the size by less than a tenth: Newton cycling across a kink);
* ``max_step``: a step longer than this (max norm) fails the solve (Newton left the
  neighbourhood it was started in); ``max_iterations``: steps at most;
* ``final_jacobian``: the solution's Jacobian is needed (its monodromy: multipliers, the next
  tangent).  The last run is then the tangent run: an iterate whose size the last
  contraction predicts below ``tol`` is evaluated with its Jacobian; where a run without it
  converged all the same, one more step is taken and evaluated with it (so no state is
  integrated twice: the step costs what a second run of the converged state would).

Failures raise ``NewtonFailed`` (a ``RunFailed``) with the reason: not converged, a slow
iteration past the cap, a singular Jacobian, a step too long or not finite.  A problem's own
errors (a diverged orbit, a parameter outside its range) pass through.  The shapes follow
BifurcationKit.jl's one ``newton`` with problem wrappers and scipy's ``nonlin_solve`` with
pluggable Jacobian updates (ideas, not code).
"""

from __future__ import annotations

import dataclasses
import itertools
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import interrupts
from ..errors import RunFailed

BACKTRACK_HALVINGS = 10
STALL = 0.9  # damping "on_stall": an iteration that shrinks the size by less than 1 - 0.9


class NewtonFailed(RunFailed):
    """Newton did not converge; ``reason`` is one of ``"iterations"``, ``"slow"``,
    ``"singular"``, ``"step"`` (too long or not finite)."""

    def __init__(self, message: str, reason: str, size: float = float("nan")):
        super().__init__(message)
        self.reason = reason
        self.size = size


@dataclass(frozen=True)
class Policy:
    """How one Newton solve proceeds (module docstring)."""

    max_iterations: int
    update: str = "fresh"  # "fresh", "chord" or "broyden"
    refresh_rate: float = 0.3
    max_refreshes: int | None = None
    slow_ok: bool = False
    damping: str = "none"  # "none", "backtrack" or "on_stall"
    max_step: float | None = None
    final_jacobian: bool = False

    def __post_init__(self):
        if self.update not in ("fresh", "chord", "broyden"):
            raise ValueError(f"Policy.update = {self.update!r}")
        if self.damping not in ("none", "backtrack", "on_stall"):
            raise ValueError(f"Policy.damping = {self.damping!r}")

    def but(self, **changes) -> Policy:
        """A copy with ``changes``."""
        return dataclasses.replace(self, **changes)


@dataclass
class Evaluation:
    """One integration at ``x``: the residual, its size, the Jacobian when asked (a matrix, or
    a function that builds it from the run, called only where Newton goes on: the
    arclength's ``dG/dq`` costs two more runs), and what the problem keeps from the run
    (``data``)."""

    F: np.ndarray
    size: float
    J: Any = None
    data: Any = None

    @property
    def has_jacobian(self) -> bool:
        return self.J is not None

    def jacobian(self) -> np.ndarray:
        if callable(self.J):
            self.J = self.J()
        return self.J


@dataclass
class Solution:
    """A converged point: ``x``, its ``evaluation``, the iterations (the steps taken until the
    size first fell below the tolerance; the step of ``final_jacobian`` after it is not
    counted), the fresh Jacobians that slow iterations asked for, the size at each
    evaluation, and the runs (one an evaluation)."""

    x: np.ndarray
    evaluation: Evaluation
    iterations: int
    refreshes: int
    history: list[float] = field(default_factory=list)
    runs: int = 0

    @property
    def rate(self) -> float | None:
        """The largest contraction of an iteration, size over the size before (None after a
        single evaluation)."""
        ratios = [b / a for a, b in itertools.pairwise(self.history) if a > 0]
        return max(ratios) if ratios else None


def solve(problem, x0, tol: float, policy: Policy, jacobian=None,
          rate_hint: float | None = None) -> Solution:
    """Newton on ``problem`` from ``x0`` to ``size <= tol`` under ``policy``, starting from the
    Jacobian ``jacobian`` where given (else a fresh one at ``x0``).  ``rate_hint``: the
    contraction expected of an iteration (a neighbouring solve's, ``Solution.rate``), which
    predicts the last run before two sizes are known.  Raises ``NewtonFailed``."""
    x = np.array(x0, dtype=float)
    A = None if jacobian is None else np.array(jacobian, dtype=float)
    fresh_every = policy.update == "fresh"
    runs = refreshes = 0
    history: list[float] = []
    damping = 1.0
    last = np.inf
    F_prev = dx = None
    extra_step = False  # converged without the Jacobian: one more step, evaluated with it
    ev = None
    it = 0
    while True:
        interrupts.check()
        if ev is None:  # (a backtracking trial's evaluation is the next iterate's)
            final = extra_step or _predicted_final(history, tol, rate_hint)
            ev = problem.evaluate(x, A is None or fresh_every or
                                  (policy.final_jacobian and final), final)
            runs += 1
        history.append(ev.size)
        if not np.isfinite(ev.size):
            raise NewtonFailed("the residual is not finite", "step", ev.size)
        if ev.size <= tol and (ev.has_jacobian or not policy.final_jacobian):
            return Solution(x, ev, it - extra_step, refreshes, history, runs)
        converged_without = ev.size <= tol  # (final_jacobian: no Jacobian here)
        if it >= policy.max_iterations and not converged_without:
            raise NewtonFailed(f"Newton did not converge in {policy.max_iterations} iterations "
                               f"(residual {ev.size:.3g})", "iterations", ev.size)
        slow = A is not None and ev.size > policy.refresh_rate * last and not converged_without
        if ev.has_jacobian:
            A = ev.jacobian()
        elif slow and (policy.max_refreshes is None or refreshes < policy.max_refreshes):
            ev = problem.evaluate(x, True, False)  # the Jacobian at this iterate
            runs += 1
            A = ev.jacobian()
            refreshes += 1
        elif slow and not policy.slow_ok:
            raise NewtonFailed(f"Newton converges too slowly (residual {ev.size:.3g} after "
                               f"{refreshes} fresh Jacobians)", "slow", ev.size)
        elif policy.update == "broyden" and dx is not None:
            A = A + np.outer(ev.F - F_prev - A @ dx, dx) / float(np.dot(dx, dx))
        extra_step = converged_without
        if policy.damping == "on_stall" and ev.size >= STALL * last:
            damping *= 0.5
        last, F_prev = ev.size, ev.F
        try:
            dx = -np.linalg.solve(A, ev.F)
        except np.linalg.LinAlgError:
            raise NewtonFailed("the Jacobian is singular", "singular", ev.size) from None
        dx *= damping
        if not np.all(np.isfinite(dx)) or (policy.max_step is not None and
                                           np.max(np.abs(dx)) > policy.max_step):
            raise NewtonFailed("the Newton step left the neighbourhood of the start", "step",
                               ev.size)
        if policy.damping == "backtrack":
            x, ev, trials = _backtrack(problem, x, dx, ev.size, fresh_every)
            runs += trials
        else:
            x = x + dx
            ev = None
        it += 1


def _predicted_final(history, tol, rate_hint=None) -> bool:
    """Whether the next size, predicted from the last contraction (or before there is one
    from ``rate_hint``), falls below ``tol``."""
    if len(history) == 1 and rate_hint is not None:
        return history[-1] * min(1.0, rate_hint) <= tol
    if len(history) < 2 or history[-2] <= 0:
        return False
    return history[-1] * min(1.0, history[-1] / history[-2]) <= tol


def _backtrack(problem, x, dx, size, with_jacobian):
    """The step ``dx`` halved until the size falls below ``size`` (at most
    ``BACKTRACK_HALVINGS`` times, then the last trial taken): ``(x, evaluation or None, runs)``;
    the first trial is evaluated with its Jacobian where every iteration needs one (an
    accepted full step is then the next iteration's run)."""
    lam, runs = 1.0, 0
    for k in range(BACKTRACK_HALVINGS):
        trial = x + lam * dx
        try:
            ev = problem.evaluate(trial, with_jacobian and k == 0, False)
        except RunFailed:  # the trial diverged: shorter
            ev = None
        runs += 1
        if ev is not None and ev.size < size:
            return trial, (ev if ev.has_jacobian or not with_jacobian else None), runs
        lam *= 0.5
    return trial, None, runs


__all__ = ["Evaluation", "NewtonFailed", "Policy", "Solution", "solve"]
