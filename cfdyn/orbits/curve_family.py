"""Orbits over two parameters ``(omega_h, Q)`` with one scalar condition: the problem of a
limit curve (a grazing followed in ``Q``), of a fold curve, and of one grazing orbit solved on
its default grid (``polished_grazing``).

A point of such a curve solves::

    P_{omega_h, Q}(y) - y = 0        the orbit                          (N equations)
    c(y, omega_h, Q) = 0             grazing: min delta/b - level;       (1 equation)
                                     fold: det(M - I)

N + 1 equations in ``(y, omega_h)`` at fixed ``Q``, by Newton (``orbits.newton``, policy
``ON_CURVE``: the Jacobian kept while each iteration shrinks the residual by 0.3 at least,
the last run the tangent run at the solution, for its multipliers).  The Jacobian is
``[[M - I, dG/domega_h], [dc/dy, dc/domega_h]]``: ``M`` and, for a grazing, ``dc/dy`` from
one run (``orbits.runs``, the gradient of the minimum by the envelope theorem; central
differences of the condition where the minimum lies on a step end), the omega_h column by
central differences of the run.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..errors import CfdynError
from ..models.base import default_steps_per_mesh
from . import floquet
from .grazing import LEVELS
from .newton import Evaluation, Policy, solve
from .runs import run_orbit

ON_CURVE = Policy(max_iterations=11, update="chord", refresh_rate=0.3, final_jacobian=True)


class GrazingCondition:
    """min delta/b over the orbit (of ``period`` forcing periods) minus ``level`` (+1
    separation, -1 reverse contact)."""

    needs_monodromy = False

    def __init__(self, level: float, period: int = 1):
        self.level, self.period = level, period

    def run(self, s, y, jacobian):
        """The run that gives the condition (and with ``jacobian`` its gradient and M)."""
        return run_orbit(s, y, self.period, extent=True, gradient=jacobian)

    def value(self, run) -> float:
        return run.extent[0] - self.level

    def gradient(self, run):
        return run.min_gradient


class FoldCondition:
    """det(M - mu I) of the orbit of ``period`` forcing periods: zero where a Floquet
    multiplier is ``mu``, +1 at a fold (the default), -1 at a period doubling (every run a
    tangent run)."""

    needs_monodromy = True

    def __init__(self, period: int = 1, multiplier: float = 1.0):
        self.period, self.multiplier = period, multiplier

    def run(self, s, y, jacobian):
        return run_orbit(s, y, self.period, tangent=True)

    def value(self, run) -> float:
        return float(np.linalg.det(run.monodromy - self.multiplier * np.eye(run.start.size)))

    def gradient(self, run):
        return None


class TorusCondition(FoldCondition):
    """|mu| - 1 of the complex pair of multipliers nearest the unit circle: zero at a
    Neimark-Sacker point (every run a tangent run)."""

    def __init__(self, period: int = 1):
        super().__init__(period, 0.0)

    def value(self, run) -> float:
        mu = np.linalg.eigvals(run.monodromy)
        pair = mu[np.abs(mu.imag) > floquet.COMPLEX]
        if pair.size == 0:
            return float("nan")
        off = np.abs(pair) - 1.0
        return float(off[np.argmin(np.abs(off))])


def grazing_condition(level, period=1) -> GrazingCondition:
    """The grazing condition of ``level`` for orbits of ``period`` forcing periods."""
    return GrazingCondition(level, period)


class CurveFamily:
    """The orbits over (omega_h, ``name``) on the grid of ``steps`` a mesh period (``name``
    None: one gear, the orbits over omega_h alone) and the ``condition`` whose zero defines
    the point followed."""

    def __init__(self, instance, name, steps, condition):
        self.instance, self.name, self.steps, self.condition = instance, name, steps, condition
        self.period = condition.period

    def system(self, w, q):
        if self.name is None:
            return self.instance.at(w, self.steps)
        return self.instance.with_values(**{self.name: q}).at(w, self.steps)

    def problem(self, q) -> CurveProblem:
        return CurveProblem(self, q)

    @staticmethod
    def free_step(x: float) -> float:
        """The central-difference step of the free unknown (omega_h) at ``x``."""
        return 1e-7 * max(1.0, abs(x))


class FixedFrequencyFamily(CurveFamily):
    """The orbits of one gear at fixed ``omega_h`` over its parameter ``name``: the free
    unknown is ``name`` (a point of a branch continued in it, solved again), omega_h the fixed
    value; ``system(q, omega_h)``."""

    def system(self, q, w):
        return self.instance.with_values(**{self.name: q}).at(w, self.steps)

    @staticmethod
    def free_step(x: float) -> float:
        return 1e-7 * abs(x) if x != 0 else 1e-7  # relative: b = 5e-5 m, c_m = 2500 N s/m


class CurveProblem:
    """Newton's problem at fixed ``q``: unknowns ``x = (y, omega_h)`` (for a
    ``FixedFrequencyFamily``, ``(y, Q)`` at fixed omega_h ``q``); an evaluation's ``data`` is
    ``(run, system)``."""

    def __init__(self, fam: CurveFamily, q):
        self.fam, self.q = fam, q

    def _at(self, y, w, jacobian=False):
        s = self.fam.system(w, self.q)
        run = self.fam.condition.run(s, y, jacobian)
        return run, s, np.concatenate([run.residual, [self.fam.condition.value(run)]])

    def evaluate(self, x, jacobian, final=False):
        y, w = x[:-1], float(x[-1])
        run, s, F = self._at(y, w, jacobian)
        size = max(float(np.max(np.abs(F[:-1]))) / s.scale, abs(F[-1]))
        J = (lambda: self._jacobian(y, w, run, s)) if jacobian else None
        return Evaluation(F, size, J, (run, s))

    def _jacobian(self, y, w, run, s):
        n = y.size
        J = np.zeros((n + 1, n + 1))
        J[:n, :n] = run.monodromy - np.eye(n)
        h = self.fam.free_step(w)
        J[:, n] = (self._at(y, w + h)[2] - self._at(y, w - h)[2]) / (2 * h)
        row = self.fam.condition.gradient(run)
        if row is None:  # central differences of the condition in the state
            hy = 1e-7 * s.scale
            cond = self.fam.condition
            for i in range(n):
                e = np.zeros(n)
                e[i] = hy
                J[n, i] = (cond.value(cond.run(s, y + e, False))
                           - cond.value(cond.run(s, y - e, False))) / (2 * hy)
        else:
            J[n, :n] = row
        return J


def solve_on_curve(fam: CurveFamily, y, w, q, tol):
    """The curve's point at ``q`` from ``(y, omega_h = w)``: ``(y, omega_h, M, system, run)``,
    or None where Newton fails (a diverged orbit, omega_h outside its range, a singular
    Jacobian)."""
    try:
        sol = solve(fam.problem(q), np.concatenate([y, [w]]), tol, ON_CURVE)
    except (CfdynError, np.linalg.LinAlgError):
        return None
    run, s = sol.evaluation.data
    return sol.x[:-1].copy(), float(sol.x[-1]), run.monodromy, s, run


def polished_grazing(instance, found, level: float, period: int = 1, tol: float = 1e-10,
                     steps: int | None = None):
    """The grazing orbit of one gear near ``found`` (a grazing point located on a walk grid,
    ``continuation(grid_scale=...)``; an orbit of ``period`` forcing periods), solved on the
    default grid of its frequency (or on ``steps`` a mesh period) by Newton on ``(y,
    omega_h)``: the extended system of a grazing orbit.  ``found`` with the solution's
    parameter, state, multipliers, extent and grid, or None where Newton fails."""
    return _polished(instance, found, grazing_condition(level, period), tol, steps)


BIFURCATION_MULTIPLIER = {floquet.FOLD: 1.0, floquet.PERIOD_DOUBLING: -1.0}


def polished_bifurcation(instance, found, period: int = 1, tol: float = 1e-10,
                         steps: int | None = None):
    """The fold, period doubling or Neimark-Sacker point ``found`` of the period-``period``
    orbit of one gear solved on the default grid of its frequency (or ``steps`` a mesh
    period), as ``polished_grazing`` solves a grazing, with the condition det(M - mu I) = 0
    (mu = +1 at a fold, -1 at a period doubling) or |mu| = 1 for the complex pair nearest
    the circle (``TorusCondition``); None where Newton fails."""
    condition = condition_of(found, period)
    return None if condition is None else _polished(instance, found, condition, tol, steps)


def condition_of(found, period: int = 1):
    """The condition that defines the special point ``found`` (a grazing, fold, period
    doubling or Neimark-Sacker point) for orbits of ``period`` forcing periods; None for
    another kind."""
    if found.kind in LEVELS:
        return grazing_condition(LEVELS[found.kind], period)
    if found.kind == floquet.NEIMARK_SACKER:
        return TorusCondition(period)
    mu = BIFURCATION_MULTIPLIER.get(found.kind)
    return None if mu is None else FoldCondition(period, mu)


def special_point_on_grid(instance, found, period, steps, name=None, omega_h=None,
                          tol: float = 1e-10):
    """The special point ``found`` of a branch over omega_h (``name`` None) or over the gear
    parameter ``name`` at fixed ``omega_h``, solved again on ``steps`` a mesh period by Newton
    on ``(y, parameter)`` with the condition that defines it (``condition_of``); ``found``
    with the new parameter, state, multipliers, extent and grid, or None."""
    condition = condition_of(found, period)
    if condition is None:
        return None
    if name is None:
        return _polished(instance, found, condition, tol, steps)
    fam = FixedFrequencyFamily(instance, name, steps, condition)
    return _solved(fam, found, omega_h, condition, tol, steps)


def _polished(instance, found, condition, tol, steps):
    steps = steps or default_steps_per_mesh(found.parameter)
    fam = CurveFamily(instance, None, steps, condition)
    return _solved(fam, found, None, condition, tol, steps)


def _solved(fam, found, q, condition, tol, steps):
    sol = solve_on_curve(fam, found.state.copy(), found.parameter, q, tol)
    if sol is None:
        return None
    y, w, M, s, run = sol
    lo, hi, _ = run.extent if run.extent is not None else \
        run_orbit(s, y, condition.period, extent=True).extent
    return dataclasses.replace(found, parameter=w, state=y.copy(),
                               multipliers=floquet.multipliers(M), min_delta=lo, max_delta=hi,
                               steps_per_mesh=steps)


__all__ = [
    "ON_CURVE",
    "CurveFamily",
    "CurveProblem",
    "FixedFrequencyFamily",
    "FoldCondition",
    "GrazingCondition",
    "TorusCondition",
    "condition_of",
    "grazing_condition",
    "polished_bifurcation",
    "polished_grazing",
    "solve_on_curve",
    "special_point_on_grid",
]
