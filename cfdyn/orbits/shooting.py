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

from .. import interrupts, validate
from ..errors import ParameterError, RunFailed
from ..integrate.rk4 import STATUS_OK, STATUS_TEXT
from ..models import System, require
from ..response import advance, simulate
from . import floquet
from .grazing import orbit_extent

DEFAULT_TOL = 1e-10
DEFAULT_SETTLE = 200


def transition_matrix(system: System, y0, j0: int, n_steps: int):
    """``(y, Phi, status)``: the state ``n_steps`` RK4 steps after ``y0`` (at step ``j0``) and
    the state transition matrix ``Phi[i, j] = d y_i / d y0_j`` over those steps."""
    n = system.n_states
    Y = np.zeros(n * (n + 1))
    Y[:n] = y0
    for k in range(n):
        Y[n * (k + 1) + k] = 1.0
    status, _ = system.model.integrate_variational(
        Y, system.table, np.int64(j0), np.int64(n_steps), system.prm, float(system.dt),
        float(system.bound))
    return Y[:n].copy(), Y[n:].reshape(n, n).T.copy(), int(status)


def monodromy(system: System, y0, periods: int = 1):
    """``(P^n(y0), M, status)``: the state after ``periods`` forcing periods from ``y0`` at
    ``tau = 0`` and the monodromy matrix ``M[i, j] = d y_i(nT) / d y0_j``."""
    return transition_matrix(system, y0, 0, periods * system.steps_per_period)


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


def periodic_orbit(system: System, period: int = 1, y0=None, tol: float = DEFAULT_TOL,
                   max_iter: int = 40, settle: int = DEFAULT_SETTLE) -> Orbit:
    """The period-``period`` orbit of ``system`` near ``y0`` (a state at ``tau = 0``; default:
    the state after ``settle`` forcing periods from rest), by damped Newton on
    ``P^n(y) - y = 0`` to ``tol`` times the problem's scale.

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
    scale = system.scale
    history = []
    eye = np.eye(system.n_states)
    where = f"omega_h = {system.omega_h:g}, period {period}"
    for it in range(max_iter + 1):
        interrupts.check()  # an interrupt that a C callback swallowed stops it here
        yT, M, status = monodromy(system, y, period)
        cost += period
        if status != STATUS_OK:
            raise RunFailed(f"periodic orbit at {where}: the response {STATUS_TEXT[status]} "
                            f"after {it} Newton iterations")
        r = yT - y
        res = float(np.max(np.abs(r)))
        history.append(res)
        if res <= tol * scale:
            break
        if it == max_iter:
            raise RunFailed(f"periodic orbit at {where}: Newton did not converge in {max_iter} "
                            f"iterations (residual {res:.3g}; the motion may not be period-"
                            f"{period}: try another --period or start)")
        try:
            dy = np.linalg.solve(M - eye, -r)
        except np.linalg.LinAlgError:
            raise RunFailed(f"periodic orbit at {where}: M - I is singular (a Floquet "
                            "multiplier at +1: a fold)") from None
        # damped Newton: halve the step until the residual falls (at most 10 times)
        lam = 1.0
        for _ in range(10):
            trial = y + lam * dy
            yt, st = stroboscopic_map(system, trial, period)
            cost += period
            if st == STATUS_OK and np.max(np.abs(yt - trial)) < res:
                break
            lam *= 0.5
        y = trial
    multipliers = floquet.multipliers(M)
    lo, hi, regime = orbit_extent(system, y, period)
    cost += period
    return Orbit(system, period, y, res, it, multipliers, lo, hi, regime, cost, history, M)


def stroboscopic_map(system: System, y, periods: int):
    """``(P^n(y), status)`` without the tangent: the state alone, a tenth of the cost of
    ``monodromy`` for the 5-DOF gear (line-search trials, parameter derivatives)."""
    z = np.ascontiguousarray(y, dtype=float).copy()
    seg = advance(system, z, 0, periods * system.steps_per_period, record=False)
    return z, seg.status
