"""Periodic orbits by shooting: Newton on the stroboscopic map over ``n`` forcing periods.

A period-n orbit is a fixed point of ``P^n``, the map that takes the state at ``tau = 0`` to the
state ``n`` forcing periods later (the coefficient tables are periodic, so the phase returns).
Newton solves ``r(y) = P^n(y) - y = 0`` with the Jacobian ``M - I``, where ``M = dP^n/dy`` is the
monodromy matrix, integrated alongside the state by the variational equations
(``model.integrate_variational``: the same RK4 steps and kink splits as the state, so ``M`` is
the exact derivative of the discrete map that the orbit is a fixed point of).  The backlash
force is continuous, so no saltation matrix enters (COCO's hspo toolbox would need one for an
impact law with a jump).  The Floquet multipliers are the eigenvalues of ``M`` at the solution:
the orbit is stable when all lie inside the unit circle (a forced system has no trivial
multiplier).

Each Newton iteration costs ``n`` forcing periods of the extended system (``N + 1`` copies of
the state); the start (a brute-force settled state by default) costs the transient once.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .. import validate
from ..errors import ParameterError, RunFailed
from ..models import System, require
from ..response import simulate
from . import floquet
from .newton import Evaluation, NewtonFailed, Policy, solve
from .runs import run_orbit

DEFAULT_TOL = 1e-10
DEFAULT_SETTLE = 200


@dataclass
class Orbit:
    """A periodic orbit: a state on it at ``tau = 0``, its period in forcing periods, how well
    it closes, and its stability.

    Attributes:
        system: the bound ``System`` (model, parameters, omega_h, step) it is an orbit of.
        period: its period, in forcing periods.
        state: ``(n_states,)`` a state on the orbit at tau = 0, dimensionless (lengths over
            the half backlash b, velocities d/dtau).
        residual: ``max |P^n(y) - y|`` over the states at the solution, in units of b (the
            problem's length unit).
        iterations: Newton iterations taken.
        multipliers: the Floquet multipliers (complex, dimensionless), by decreasing modulus.
        min_delta: the smallest delta/b over the orbit (dimensionless).
        max_delta: the largest delta/b over the orbit (dimensionless).
        regime: the contact regime (no impact, single-sided or double-sided impact); None for
            a model without backlash.
        forcing_periods: forcing periods integrated to find it (the tangent ones included).
        history: the residual at each Newton iteration, in units of b.
        monodromy: ``(n_states, n_states)`` the monodromy matrix ``M = dP^n/dy`` at the state
            (dimensionless).
        stable: True when every multiplier lies inside the unit circle.
        spectral_radius: the largest modulus of the multipliers (dimensionless).
    """

    system: System
    period: int
    state: np.ndarray
    residual: float  # max |P^n(y) - y| over the states, in the problem's length unit
    iterations: int
    multipliers: np.ndarray  # Floquet multipliers, by decreasing modulus
    min_delta: float
    max_delta: float
    regime: str | None  # contact regime (None for a model without backlash)
    forcing_periods: int  # forcing periods integrated, the tangent ones included
    history: list[float] = field(default_factory=list)  # residual at each iteration
    monodromy: np.ndarray | None = None  # M at the state (continuation starts from it)

    @property
    def stable(self) -> bool:
        return floquet.is_stable(self.multipliers)

    @property
    def spectral_radius(self) -> float:
        return float(np.max(np.abs(self.multipliers)))

    def __repr__(self) -> str:
        regime = f", {self.regime}" if self.regime else ""
        return (f"<Orbit period-{self.period} of {self.system.describe()}: "
                f"{'stable' if self.stable else 'unstable'}, max |mu| = "
                f"{self.spectral_radius:.4g}, delta/b {self.min_delta:.4g} to "
                f"{self.max_delta:.4g}{regime}, residual {self.residual:.1e}>")

    def as_dict(self) -> dict:
        s = self.system
        return {
            "model": s.name, "omega_h": s.omega_h, "rpm": s.rpm, "period": self.period,
            "state": self.state.tolist(), "state_names": list(s.state_names),
            "residual": self.residual, "newton_iterations": self.iterations,
            "residual_history": self.history,
            "multipliers": floquet.as_records(self.multipliers),
            "spectral_radius": self.spectral_radius, "stable": self.stable,
            "min_delta_over_b": self.min_delta, "max_delta_over_b": self.max_delta,
            "contact_regime": self.regime, "forcing_periods_integrated": self.forcing_periods,
        }


class ShootingProblem:
    """Newton's problem of a period-``period`` orbit of ``system``: ``r(y) = P^n(y) - y`` with
    the Jacobian ``M - I``; every evaluation a tangent run (plain Newton), the one expected
    last with the orbit's extent too; ``data`` is the run."""

    def __init__(self, system: System, period: int):
        self.system, self.period = system, period
        self.eye = np.eye(system.n_states)

    def evaluate(self, y, jacobian, final=False):
        run = run_orbit(self.system, y, self.period, tangent=jacobian, extent=final)
        r = run.residual
        J = run.monodromy - self.eye if jacobian else None
        return Evaluation(r, float(np.max(np.abs(r))) / self.system.scale, J, run)


# plain Newton, a fresh M every iteration, the step halved until the residual falls
SHOOTING = Policy(max_iterations=40, update="fresh", damping="backtrack", final_jacobian=True)


def periodic_orbit(system: System, period: int = 1, y0=None, tol: float = DEFAULT_TOL,
                   max_iter: int = 40, settle: int = DEFAULT_SETTLE) -> Orbit:
    """The period-``period`` orbit of ``system`` near ``y0`` (a state at ``tau = 0``; default:
    the state after ``settle`` forcing periods from rest), by damped Newton on
    ``P^n(y) - y = 0`` to ``tol`` times the problem's scale (``orbits.newton``, policy
    ``SHOOTING``).

    Raises ``RunFailed`` (with where and why) when Newton does not converge in ``max_iter``
    iterations, when ``M - I`` is singular (a multiplier at +1: a fold), or when the orbit
    diverges."""
    require(system.model, "forced", "a periodic orbit (it needs a forcing period)")
    period = validate.integer("--period", period, 1, 1000, "forcing periods")
    tol = validate.number("--tol", tol, 1e-14, 1e-2)
    max_iter = validate.integer("max_iter", max_iter, 1, 1000)
    cost = 0
    if y0 is None:
        rec = simulate(system, transient=validate.integer("settle", settle, 0, 100_000),
                       periods=1, stride=system.steps_per_period)
        y = rec.final_state.copy()
        cost += settle + 1
    else:
        y = np.ascontiguousarray(np.asarray(y0, dtype=float)).copy()
        if y.shape != (system.n_states,) or not np.all(np.isfinite(y)):
            raise ParameterError(f"option '--init' (the start state y0) must be "
                                 f"{system.n_states} finite numbers "
                                 f"({', '.join(system.state_names)})")
    where = f"omega_h = {system.omega_h:g}, period {period}"
    try:
        sol = solve(ShootingProblem(system, period), y, tol, SHOOTING.but(max_iterations=max_iter))
    except NewtonFailed as exc:
        if exc.reason == "singular":
            raise RunFailed(f"periodic orbit at {where}: M - I is singular (a Floquet "
                            "multiplier at +1: a fold)") from None
        if exc.reason == "iterations":
            raise RunFailed(f"periodic orbit at {where}: Newton did not converge in {max_iter} "
                            f"iterations (residual {exc.size * system.scale:.3g}; the motion "
                            f"may not be period-{period}: try another --period or start)"
                            ) from None
        raise RunFailed(f"periodic orbit at {where}: {exc}") from None
    except RunFailed as exc:
        raise RunFailed(f"periodic orbit at {where}: {exc}") from None
    run = sol.evaluation.data
    cost += sol.runs * period
    if run.extent is None:  # the last run was not the one expected last
        run.extent = run_orbit(system, run.start, period, extent=True).extent
        cost += period
    lo, hi, regime = run.extent
    history = [h * system.scale for h in sol.history]
    return Orbit(system, period, sol.x, history[-1], sol.iterations,
                 floquet.multipliers(run.monodromy), lo, hi, regime, cost, history,
                 run.monodromy)


def least_period(orbit: Orbit, tol: float = 1e-7) -> Orbit:
    """``orbit`` with its least period: a period-d orbit (d dividing n) is also a fixed
    point of P^n, and shooting for period n finds it (an orbit approached in a spiral, with
    complex multipliers, repeats sooner after 3 or 5 periods than after 1); the orbit shot
    again with the smallest d whose P^d closes it to ``tol`` times the scale."""
    s = orbit.system
    for d in range(1, orbit.period):
        if orbit.period % d == 0:
            end = run_orbit(s, orbit.state, d).end
            if np.max(np.abs(end - orbit.state)) < tol * s.scale:
                return periodic_orbit(s, period=d, y0=orbit.state, tol=DEFAULT_TOL,
                                      max_iter=12)
    return orbit

