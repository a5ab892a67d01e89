"""Lyapunov exponents: variational equations with QR re-orthonormalisation, and Benettin's
two-trajectory method as an independent check of the largest one.

The variational equations use each model's Jacobian-vector product (``jvp``); for the gear
models the backlash Jacobian is piecewise constant (``f' = 1`` in contact, ``0`` in separation).
Exponents are reported per unit tau and per forcing period (``lambda T``), with a convergence
estimate: the largest change of the running estimate over the last half of the run.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import IntegrationError
from ..integrate.rk4 import STATUS_OK, STATUS_TEXT
from ..models.base import System
from ..response import advance, simulate


@dataclass
class LyapunovResult:
    exponents: np.ndarray  # per unit tau, largest first
    forcing_period: float  # T in tau
    uncertainty: np.ndarray  # convergence estimate per exponent (per unit tau)
    times: np.ndarray  # tau of the running estimates
    history: np.ndarray  # running estimates (n_blocks, m)
    method: str = "variational + QR"

    @property
    def per_forcing_period(self) -> np.ndarray:
        return self.exponents * self.forcing_period

    @property
    def largest(self) -> float:
        return float(self.exponents[0])

    def as_dict(self) -> dict:
        return {
            "method": self.method,
            "exponents_per_tau": self.exponents.tolist(),
            "exponents_per_forcing_period": self.per_forcing_period.tolist(),
            "uncertainty_per_tau": self.uncertainty.tolist(),
            "sum_per_tau": float(np.sum(self.exponents)),
        }


def _renorm_steps(system: System) -> int:
    """Re-orthonormalise about every 0.5 time units (and at least every step)."""
    steps = max(1, int(0.5 / system.dt))
    n = system.steps_per_period
    while n % steps:
        steps -= 1
    return steps


def lyapunov_spectrum(system: System, n_exponents: int | None = None, transient: int = 50,
                      periods: int = 200, y0=None, renorm_steps: int | None = None,
                      seed: int = 0) -> LyapunovResult:
    """The ``n_exponents`` largest Lyapunov exponents (all by default) of the response."""
    n = system.n_states
    m = n if n_exponents is None else int(n_exponents)
    if not 1 <= m <= n:
        from ..errors import ParameterError

        raise ParameterError(f"option 'n_exponents' = {n_exponents} is out of range: allowed "
                             f"1 <= n <= {n}")
    rec = simulate(system, transient=transient, periods=1, y0=y0, stride=system.steps_per_period)
    renorm = renorm_steps or _renorm_steps(system)
    n_blocks = periods * system.steps_per_period // renorm
    Y = np.zeros(n * (m + 1))
    Y[:n] = rec.final_state
    rng = np.random.default_rng(seed)
    q, _ = np.linalg.qr(rng.normal(size=(n, m)))
    for k in range(m):
        Y[n * (k + 1):n * (k + 2)] = q[:, k]
    log_sums = np.zeros(m)
    history = np.zeros((n_blocks, m))
    status, _ = system.model.integrate_tangent(
        Y, system.table, np.int64(rec.final_step), np.int64(n_blocks), np.int64(renorm),
        system.prm, float(system.dt), float(system.bound), log_sums, history)
    if status != STATUS_OK:
        raise IntegrationError(f"the tangent integration {STATUS_TEXT[status]}", status=status)
    times = (np.arange(1, n_blocks + 1) * renorm) * system.dt
    final = history[-1]
    half = history[n_blocks // 2:]
    unc = np.max(np.abs(half - final), axis=0)
    return LyapunovResult(final.copy(), system.forcing_period, unc, times, history)


def largest_lyapunov_benettin(system: System, transient: int = 50, periods: int = 200,
                              d0: float = 1e-8, y0=None, seed: int = 1) -> LyapunovResult:
    """Largest exponent from two nearby trajectories renormalised every forcing period
    (Benettin et al. 1976): ``lambda = sum log(d_i/d0) / t``.  Distances are Euclidean in the
    dimensionless states."""
    rec = simulate(system, transient=transient, periods=1, y0=y0, stride=system.steps_per_period)
    y = rec.final_state.copy()
    rng = np.random.default_rng(seed)
    u = rng.normal(size=y.size)
    z = y + d0 * u / np.linalg.norm(u)
    j = rec.final_step
    n_per = system.steps_per_period
    total = 0.0
    hist = np.empty(periods)
    for i in range(periods):
        for state in (y, z):
            seg = advance(system, state, j, n_per, record=False)
            if seg.status != STATUS_OK:
                raise IntegrationError(f"Benettin run {STATUS_TEXT[seg.status]}",
                                       status=seg.status)
        j += n_per
        dist = np.linalg.norm(z - y)
        total += np.log(dist / d0)
        z[:] = y + (z - y) * (d0 / dist)
        hist[i] = total / ((i + 1) * system.forcing_period)
    unc = np.array([np.max(np.abs(hist[periods // 2:] - hist[-1]))])
    times = np.arange(1, periods + 1) * system.forcing_period
    return LyapunovResult(np.array([hist[-1]]), system.forcing_period, unc, times,
                          hist[:, None], method="Benettin two-trajectory")
