"""The classic dimensionless single-DOF gear pair with backlash, in DTE form.

    delta'' + 2 zeta delta' + kbar(tau) f(delta) = F_m + F_a cos(omega_h tau) - e''(tau)

with unit half gap, ``e = e_r cos(omega_h tau + phi_e)`` and
``kbar = 1 + sum_i kappa_i cos(i omega_h tau - psi_i)`` (e.g. Kahraman & Singh, J. Sound Vib.
142 (1990) 49-75, in the form of issue 2).  States ``y = [delta, delta']``.  Coefficient columns
are functions of the mesh phase ``theta = omega_h tau``; derivatives with respect to theta are
scaled by ``omega_h`` and ``omega_h^2`` in the kernel.  The recorded force is the mesh force
``kbar f(delta) + 2 zeta delta'``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..integrate.ensemble import ensemble_run
from ..integrate.rk4 import rk4_run, rk4_step
from ..integrate.tangent import tangent_rhs, tangent_run, variational_run
from ..params import SdofParams
from .backlash import backlash, static_delta, tangent_slope
from .base import (
    DEFAULT_OMEGA_H,
    DIVERGENCE_FACTOR,
    System,
    check_omega_h,
    check_steps_per_mesh,
    check_table_size,
    default_steps_per_mesh,
    natural_scale,
    phase_grid,
)
from .contract import Model

NAME = "sdof"
STATE_NAMES = ("delta", "vdelta")
S_KBAR, S_E, S_E1, S_E2, S_FORCE, S_SIDE = range(6)
N_COEF = 6  # the last column is the side hint of the variational equations (0)
P_W, P_W2, P_Z2 = range(3)


@njit(inline="always")
def mesh(y, tab, row, stage, prm):
    """``(delta, delta', F)`` at state ``y``."""
    force = tab[row, stage, S_KBAR] * backlash(y[0]) + prm[P_Z2] * y[1]
    return y[0], y[1], force


def _rhs(y, tab, row, stage, prm, dydt):
    """Right-hand side ``dy/dtau`` in place; returns ``delta``."""
    delta, ddelta, force = mesh(y, tab, row, stage, prm)
    dydt[0] = ddelta
    dydt[1] = tab[row, stage, S_FORCE] - prm[P_W2] * tab[row, stage, S_E2] - force
    return delta


# inlined into the drivers (a called rhs costs reference counting of its array arguments on
# every stage); the cached twin serves Python callers such as the scipy reference
rhs_inline = njit(inline="always")(_rhs)
rhs = njit(cache=True, nogil=True)(_rhs)


@njit(inline="always")
def jvp(y, v, tab, row, stage, prm, out):
    """Jacobian-vector product: the trace is -2 zeta, so the exponents sum to -2 zeta."""
    out[0] = v[1]
    out[1] = -(tab[row, stage, S_KBAR] * tangent_slope(y[0], tab[row, stage, S_SIDE]) * v[0]
               + prm[P_Z2] * v[1])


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
    ensemble_run(rhs_inline, rk4_step, mesh, True, Y, tab, n_periods, steps_per_period, prm,
                 dt, bound, out_points, status, done)


def coefficients(theta, params) -> np.ndarray:
    """Columns ``kbar, e, de/dtheta, d2e/dtheta2, F_m + F_a cos theta`` at mesh phases theta."""
    theta = np.asarray(theta, dtype=float)
    out = np.zeros((*theta.shape, N_COEF))
    kbar = np.ones_like(theta)
    for i, (amp, psi) in enumerate(zip(params.kappa, params.psi, strict=True), start=1):
        kbar = kbar + amp * np.cos(i * theta - psi)
    arg = theta + params.phi_e
    out[..., S_KBAR] = kbar
    out[..., S_E] = params.e_r * np.cos(arg)
    out[..., S_E1] = -params.e_r * np.sin(arg)
    out[..., S_E2] = -params.e_r * np.cos(arg)
    out[..., S_FORCE] = params.F_m + params.F_a * np.cos(theta)
    return out


def response_scale(params, omega_h: float) -> float:
    """The largest linear response the excitation can drive, in units of b: the force and the
    error acceleration over the damping (``A / (2 zeta)`` at resonance; zeta floored at 0.005)."""
    excitation = abs(params.F_m) + abs(params.F_a) + params.e_r * max(1.0, omega_h * omega_h)
    return 1.0 + excitation / max(2.0 * params.zeta, 0.01)


def build(params, omega_h, steps_per_mesh=None) -> System:
    """Bind the sdof model to ``params`` at mesh frequency ``omega_h``."""
    omega_h = check_omega_h(omega_h)
    steps_per_mesh = check_steps_per_mesh(steps_per_mesh) or default_steps_per_mesh(omega_h)
    check_table_size(steps_per_mesh, 1, omega_h)
    warnings = params.check()
    _, frac, _ = phase_grid(steps_per_mesh, 1, 1)
    table = np.ascontiguousarray(coefficients(2.0 * math.pi * frac, params))
    prm = np.array([omega_h, omega_h * omega_h, 2.0 * params.zeta])

    def coefficients_at(tau: float) -> np.ndarray:
        return coefficients(omega_h * tau, params)

    scale = natural_scale(response_scale(params, omega_h))
    c0 = table[0, 0]
    rest = np.array([static_delta(c0[S_FORCE], c0[S_KBAR]), 0.0])
    return System(
        model=MODEL,
        params=params,
        omega_h=omega_h,
        steps_per_mesh=steps_per_mesh,
        mesh_per_period=1,
        table=table,
        prm=prm,
        static_state=rest,
        coefficients_at=coefficients_at,
        scales=None,
        warnings=warnings,
        bound=DIVERGENCE_FACTOR * scale,
        scale=scale,
    )


def trace(system, y, tau: float) -> float:
    """Trace of the Jacobian: ``-2 zeta`` everywhere (contact or not)."""
    return -system.prm[P_Z2]


def summary(params) -> dict:
    """Derived quantities of the dimensionless ``sdof`` model."""
    return {
        "static_deflection_over_b": static_delta(params.F_m, 1.0),
        "forcing_period_mesh_periods": 1,
        "linear_natural_frequency": 1.0,
        "zeta": params.zeta,
    }


MODEL = Model(
    name=NAME, state_names=STATE_NAMES, params_class=SdofParams, frequency="omega_h",
    default_frequency=DEFAULT_OMEGA_H, backlash=True, gear_geometry=False, rhs=rhs, jvp=jvp,
    observe=observe, integrate=integrate, integrate_tangent=integrate_tangent,
    integrate_ensemble=integrate_ensemble,
    integrate_variational=integrate_variational, trace=trace,
    build=build, summary=summary,
    description="classic dimensionless single-DOF gear pair with backlash")
