"""The torsional gear model: supports rigid, the relative torsional coordinate p alone.

Dimensionless states ``y = [p, p']`` (p over b, tau = omega_n t).  With the coefficients of
``gear_coefficients`` (docs/model.md sections 2-5)::

    delta  = p - e,                delta' = p' - nu e_1
    F      = kbar(tau) f(delta) + 2 zeta_m delta'
    p''    = (me0/me) (F_A + nu^2 F_B - F)

At k = 0 with a constant stiffness this is exactly the classic single-DOF gear pair
``delta'' + 2 zeta delta' + f(delta) = F_m + e_r omega_h^2 cos(omega_h tau + phi_e)``
(docs/model.md section 3), which the test suite checks against the ``sdof`` model.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..integrate.ensemble import ensemble_run
from ..integrate.rates import rates_run
from ..integrate.rk4 import rk4_run, rk4_step
from ..integrate.tangent import tangent_rhs, tangent_run, variational_run
from ..params import GearParams
from .backlash import backlash, static_delta, tangent_slope
from .base import DEFAULT_OMEGA_H
from .contract import Model
from .gear_build import build_gear_system, gear_summary
from .gear_coefficients import C_E, C_E1, C_FA, C_FB, C_KBAR, C_MINV, C_SIDE
from .gear_scalars import P_NU, P_NU2, P_ZM2

NAME = "torsional"
STATE_NAMES = ("p", "vp")

@njit(inline="always")
def mesh(y, tab, row, stage, prm):
    """``(delta/b, d(delta/b)/dtau, F/(k_mm b))`` at state ``y``."""
    delta = y[0] - tab[row, stage, C_E]
    ddelta = y[1] - prm[P_NU] * tab[row, stage, C_E1]
    force = tab[row, stage, C_KBAR] * backlash(delta) + prm[P_ZM2] * ddelta
    return delta, ddelta, force


def _rhs(y, tab, row, stage, prm, dydt):
    """Right-hand side ``dy/dtau`` in place; returns ``delta/b``."""
    delta, _, force = mesh(y, tab, row, stage, prm)
    dydt[0] = y[1]
    dydt[1] = tab[row, stage, C_MINV] * (
        tab[row, stage, C_FA] + prm[P_NU2] * tab[row, stage, C_FB] - force
    )
    return delta


# inlined into the drivers (a called rhs costs reference counting of its array arguments on
# every stage); the cached twin serves Python callers such as the scipy reference
rhs_inline = njit(inline="always")(_rhs)
rhs = njit(cache=True, nogil=True)(_rhs)


@njit(inline="always")
def jvp(y, v, tab, row, stage, prm, out):
    """Jacobian-vector product ``J(y, tau) v`` of ``rhs``."""
    delta = y[0] - tab[row, stage, C_E]
    slope = tangent_slope(delta, tab[row, stage, C_SIDE])
    d_force = tab[row, stage, C_KBAR] * slope * v[0] + prm[P_ZM2] * v[1]
    out[0] = v[1]
    out[1] = -tab[row, stage, C_MINV] * d_force


@njit(inline="always")
def tangent(Y, tab, row, stage, prm, dY):
    return tangent_rhs(rhs_inline, jvp, 2, Y, tab, row, stage, prm, dY)


@njit(cache=True, nogil=True)
def integrate_tangent(Y, tab, j0, n_blocks, renorm, prm, dt, bound, log_sums, history):
    """Cached driver of the variational equations (``cfdyn.integrate.tangent``)."""
    return tangent_run(tangent, mesh, True, Y, tab, j0, n_blocks, renorm, prm, dt, bound, 2,
                       log_sums, history)


@njit(cache=True, nogil=True)
def integrate_variational(Y, tab, j0, n_steps, stride, prm, dt, bound, out_y, out_obs,
                          sec_index, sec_level, sec_dir, out_sec, out_range):
    """Cached driver of the variational equations without re-orthonormalisation (monodromy
    matrices, ``cfdyn.integrate.tangent.variational_run``)."""
    return variational_run(tangent, rhs_inline, rk4_step, mesh, True, Y, tab, j0, n_steps,
                           stride, prm, dt, bound, out_y, out_obs, sec_index, sec_level,
                           sec_dir, out_sec, out_range)


@njit(cache=True, nogil=True)
def observe(y, tab, row, stage, prm):
    """Jitted wrapper of ``mesh`` for Python callers."""
    return mesh(y, tab, row, stage, prm)


@njit(cache=True, nogil=True)
def integrate(y, tab, j0, n_steps, stride, prm, dt, bound, out_y, out_obs, sec_index,
              sec_level, sec_dir, out_sec, out_range):
    """Cached RK4 driver of this model (see ``cfdyn.integrate.rk4.rk4_run``)."""
    return rk4_run(rhs_inline, rk4_step, mesh, True, y, tab, j0, n_steps, stride, prm, dt,
                   bound, out_y, out_obs, sec_index, sec_level, sec_dir, out_sec, out_range)


@njit(cache=True, nogil=True)
def integrate_ensemble(Y, tab, n_periods, steps_per_period, prm, dt, bound, out_points, status,
                       done):
    """Cached ensemble driver: every row of ``Y`` over whole forcing periods
    (``cfdyn.integrate.ensemble.ensemble_run``)."""
    ensemble_run(rhs_inline, rk4_step, mesh, True,
                 Y, tab, n_periods, steps_per_period, prm, dt, bound, out_points, status,
                 done)


@njit(cache=True, nogil=True)
def rates_at_samples(states, tab, j0, stride, prm, out):
    """Cached driver: ``dy/dtau`` at every recorded state (``cfdyn.integrate.rates``)."""
    rates_run(rhs_inline, states, tab, j0, stride, prm, out)


def rest_state(coef: np.ndarray, prm: np.ndarray) -> np.ndarray:
    """At rest with the mesh deflected by the nominal force at tau = 0."""
    force = coef[C_FA] + prm[P_NU2] * coef[C_FB]
    return np.array([static_delta(force, coef[C_KBAR]) + coef[C_E], 0.0])


def trace(system, y, tau: float) -> float:
    """Trace of the Jacobian in closed form: ``tr J = -2 zeta_m me0/me(tau)``."""
    return -system.prm[P_ZM2] * system.coefficients_at(tau)[C_MINV]


def build(params, omega_h, steps_per_mesh=None):
    """Bind this model to ``params`` at mesh frequency ``omega_h``."""
    return build_gear_system(MODEL, rest_state, params, omega_h, steps_per_mesh)


MODEL = Model(
    name=NAME, state_names=STATE_NAMES, params_class=GearParams, frequency="omega_h",
    default_frequency=DEFAULT_OMEGA_H, backlash=True, gear_geometry=True, rhs=rhs, jvp=jvp,
    observe=observe, integrate=integrate, integrate_tangent=integrate_tangent,
    integrate_ensemble=integrate_ensemble, rates_at_samples=rates_at_samples,
    integrate_variational=integrate_variational, trace=trace,
    build=build, summary=gear_summary,
    description="torsional curve-face gear model (supports rigid)")
