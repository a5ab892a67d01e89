"""Independent reference: the model's own right-hand side through scipy's adaptive DOP853.

The coefficients are evaluated exactly at each time the adaptive solver asks for (the same
formulas that fill the fixed-step tables), and passed to the model's jitted ``rhs`` as a one-row
table.  Used by the tests to check the fixed-step integrator and by ``cfdyn bench`` as the
speed reference.  Slow: scipy's Python loop costs milliseconds per mesh period.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from ..models.base import System


def reference_rhs(system: System):
    """``f(tau, y)`` for scipy, built on ``system.model.rhs``."""
    n_coef = system.table.shape[2]
    tab = np.empty((1, 3, n_coef))
    dydt = np.empty(system.n_states)
    rhs = system.model.rhs
    prm = system.prm

    def f(tau, y):
        tab[0, 0, :] = system.coefficients_at(tau)
        rhs(np.ascontiguousarray(y), tab, 0, 0, prm, dydt)
        return dydt.copy()

    return f


def solve_reference(system: System, y0, tau_end: float, t_eval=None, rtol: float = 1e-11,
                    atol: float = 1e-12, max_step: float | None = None):
    """Integrate from tau = 0 to ``tau_end`` with DOP853; returns scipy's solution object.

    ``max_step`` defaults to a quarter of the shortest stiffness-harmonic period so the adaptive
    solver cannot step over a mesh-rate excitation.
    """
    if max_step is None:
        max_step = 2.0 * np.pi / (system.omega_h * 4.0 * max(1, _harmonics(system)))
    return solve_ivp(
        reference_rhs(system), (0.0, tau_end), np.asarray(y0, dtype=float), method="DOP853",
        rtol=rtol, atol=atol, t_eval=t_eval, max_step=max_step,
    )


def solve_reference_piecewise(system: System, y0, tau_end: float, t_eval, rtol: float = 1e-12,
                              atol: float = 1e-13):
    """DOP853 restarted at every backlash kink ``delta/b = +-1`` (located as events).

    Between kinks the right-hand side is smooth, so DOP853 keeps its order 8 across tooth
    separation and impact; this is the reference for responses with impacts.  Returns
    ``(t, y)`` at ``t_eval`` (sorted, within ``[0, tau_end]``).
    """
    f = reference_rhs(system)
    n_coef = system.table.shape[2]
    tab = np.empty((1, 3, n_coef))
    observe = system.model.observe
    prm = system.prm

    def delta(tau, y):
        tab[0, 0, :] = system.coefficients_at(tau)
        return observe(np.ascontiguousarray(y), tab, 0, 0, prm)[0]

    def upper(tau, y):
        return delta(tau, y) - 1.0

    def lower(tau, y):
        return delta(tau, y) + 1.0

    upper.terminal = lower.terminal = True
    max_step = 2.0 * np.pi / (system.omega_h * 4.0 * max(1, _harmonics(system)))
    t_eval = np.asarray(t_eval, dtype=float)
    ts, ys = [], []
    t0, y = 0.0, np.asarray(y0, dtype=float)
    while t0 < tau_end:
        want = t_eval[(t_eval >= t0) & (t_eval <= tau_end)]
        sol = solve_ivp(f, (t0, tau_end), y, method="DOP853", rtol=rtol, atol=atol,
                        max_step=max_step, events=(upper, lower), dense_output=True)
        t_stop = sol.t[-1]
        take = want[want <= t_stop] if sol.status == 1 else want
        if take.size:
            ts.append(take)
            ys.append(sol.sol(take))
        if sol.status != 1:
            break
        # step just past the kink so the event does not fire again at the restart point
        t_next = t_stop + 1e-9
        y = sol.sol(t_next)
        t0 = t_next
    return np.concatenate(ts), np.concatenate(ys, axis=1)


def _harmonics(system: System) -> int:
    p = system.params
    return getattr(p, "n_harmonics", None) or len(getattr(p, "kappa", ())) or 1
