"""The damped Mathieu equation, a parametrically excited linear oscillator::

    x'' + 2 zeta x' + (1 + eps cos(omega t)) x = 0

Forcing period ``2 pi / omega``; ``omega_h`` stands for ``omega``.  Its principal instability
tongue near ``omega = 2`` is the textbook check of Floquet multipliers.
"""

from __future__ import annotations

from numba import njit

from ..integrate.ensemble import ensemble_run
from ..integrate.rk4 import rk4_run, rk4_step
from ..integrate.tangent import tangent_rhs, tangent_run, variational_run
from ..params import MathieuParams
from .contract import Model
from .cosine_forcing import build_cosine_forced, first_state, generic_summary, observe_first_state

NAME = "mathieu"
STATE_NAMES = ("x", "vx")


@njit(inline="always")
def rhs_inline(y, tab, row, stage, prm, dydt):
    dydt[0] = y[1]
    dydt[1] = -prm[0] * y[1] - (1.0 + prm[1] * tab[row, stage, 0]) * y[0]
    return y[0]


rhs = njit(cache=True, nogil=True)(rhs_inline.py_func)


@njit(inline="always")
def jvp(y, v, tab, row, stage, prm, out):
    """The equation is linear: ``J v = f(v)``."""
    out[0] = v[1]
    out[1] = -prm[0] * v[1] - (1.0 + prm[1] * tab[row, stage, 0]) * v[0]


@njit(inline="always")
def tangent(Y, tab, row, stage, prm, dY):
    return tangent_rhs(rhs_inline, jvp, 2, Y, tab, row, stage, prm, dY)


@njit(cache=True, nogil=True)
def integrate(y, tab, j0, n_steps, stride, prm, dt, bound, out_y, out_obs, sec_index,
              sec_level, sec_dir, out_sec, out_range):
    """Cached RK4 driver (``cfdyn.integrate.rk4.rk4_run``), no kinks to split."""
    return rk4_run(rhs_inline, rk4_step, first_state, False, y, tab, j0, n_steps, stride,
                   prm, dt, bound, out_y, out_obs, sec_index, sec_level, sec_dir, out_sec,
                   out_range)


@njit(cache=True, nogil=True)
def integrate_ensemble(Y, tab, n_periods, steps_per_period, prm, dt, bound, out_points, status,
                       done):
    """Cached ensemble driver: every row of ``Y`` over whole forcing periods
    (``cfdyn.integrate.ensemble.ensemble_run``)."""
    ensemble_run(rhs_inline, rk4_step, first_state, False,
                 Y, tab, n_periods, steps_per_period, prm, dt, bound, out_points, status,
                 done)


@njit(cache=True, nogil=True)
def integrate_tangent(Y, tab, j0, n_blocks, renorm, prm, dt, bound, log_sums, history):
    """Cached driver of the variational equations (``cfdyn.integrate.tangent``)."""
    return tangent_run(tangent, first_state, False, Y, tab, j0, n_blocks, renorm, prm, dt,
                       bound, 2, log_sums, history)


@njit(cache=True, nogil=True)
def integrate_variational(Y, tab, j0, n_steps, stride, prm, dt, bound, out_y, out_obs,
                          sec_index, sec_level, sec_dir, out_sec, out_range):
    """Cached driver of the variational equations without re-orthonormalisation (monodromy
    matrices, ``cfdyn.integrate.tangent.variational_run``)."""
    return variational_run(tangent, rhs_inline, rk4_step, first_state, False, Y, tab, j0, n_steps,
                           stride, prm, dt, bound, out_y, out_obs, sec_index, sec_level,
                           sec_dir, out_sec, out_range)


def trace(system, y, tau: float) -> float:
    """``tr J = -2 zeta``."""
    return -system.prm[0]


def build(params, omega_h=None, steps_per_mesh=None):
    """Bind at modulation frequency ``omega_h`` (default: the parameter ``omega``); starts at
    ``x = 1`` at rest (the trivial orbit x = 0 is a fixed point)."""
    w = params.omega if omega_h is None else omega_h
    return build_cosine_forced(MODEL, params, w, steps_per_mesh, [2.0 * params.zeta, params.eps],
                               [1.0, 0.0], 1.0)


MODEL = Model(
    name=NAME, state_names=STATE_NAMES, params_class=MathieuParams, frequency="omega",
    default_frequency="omega", backlash=False, gear_geometry=False, rhs=rhs, jvp=jvp,
    observe=observe_first_state, integrate=integrate, integrate_tangent=integrate_tangent,
    integrate_ensemble=integrate_ensemble,
    integrate_variational=integrate_variational,
    trace=trace, build=build, summary=generic_summary,
    description="damped Mathieu equation x'' + 2 zeta x' + (1 + eps cos(omega t)) x = 0")
