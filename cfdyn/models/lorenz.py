"""The Lorenz system, autonomous: it validates the Lyapunov exponents against published values::

    x' = sigma (y - x),   y' = x (rho - z) - y,   z' = x y - beta z

It has no forcing period: it is sampled once per time unit ("one forcing period" of the
integrator), at ``steps_per_mesh`` steps per time unit (default 200).  Commands that need a
forcing frequency (orbit diagrams over omega_h, periodic orbits) refuse it.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..errors import ParameterError
from ..integrate.rk4 import rk4_run, rk4_step
from ..integrate.tangent import tangent_rhs, tangent_run, variational_run
from ..params import LorenzParams
from .base import System, check_steps_per_mesh, divergence_bound, natural_scale
from .contract import Model
from .cosine_forcing import generic_summary

NAME = "lorenz"
STATE_NAMES = ("x", "y", "z")
DEFAULT_STEPS_PER_TIME_UNIT = 200


@njit(inline="always")
def observables(y, tab, row, stage, prm):
    """``(x, x', 0)``."""
    return y[0], prm[0] * (y[1] - y[0]), 0.0


@njit(inline="always")
def rhs_inline(y, tab, row, stage, prm, dydt):
    dydt[0] = prm[0] * (y[1] - y[0])
    dydt[1] = y[0] * (prm[1] - y[2]) - y[1]
    dydt[2] = y[0] * y[1] - prm[2] * y[2]
    return y[0]


rhs = njit(cache=True, nogil=True)(rhs_inline.py_func)


@njit(inline="always")
def jvp(y, v, tab, row, stage, prm, out):
    """``J v`` with ``J = [[-sigma, sigma, 0], [rho - z, -1, -x], [y, x, -beta]]``."""
    out[0] = prm[0] * (v[1] - v[0])
    out[1] = (prm[1] - y[2]) * v[0] - v[1] - y[0] * v[2]
    out[2] = y[1] * v[0] + y[0] * v[1] - prm[2] * v[2]


@njit(inline="always")
def tangent(Y, tab, row, stage, prm, dY):
    return tangent_rhs(rhs_inline, jvp, 3, Y, tab, row, stage, prm, dY)


@njit(cache=True, nogil=True)
def integrate(y, tab, j0, n_steps, stride, prm, dt, bound, out_y, out_obs, sec_index,
              sec_level, sec_dir, out_sec, out_range):
    """Cached RK4 driver (``cfdyn.integrate.rk4.rk4_run``)."""
    return rk4_run(rhs_inline, rk4_step, observables, False, y, tab, j0, n_steps, stride,
                   prm, dt, bound, out_y, out_obs, sec_index, sec_level, sec_dir, out_sec,
                   out_range)


@njit(cache=True, nogil=True)
def integrate_tangent(Y, tab, j0, n_blocks, renorm, prm, dt, bound, log_sums, history):
    """Cached driver of the variational equations (``cfdyn.integrate.tangent``)."""
    return tangent_run(tangent, observables, False, Y, tab, j0, n_blocks, renorm, prm, dt,
                       bound, 3, log_sums, history)


@njit(cache=True, nogil=True)
def integrate_variational(Y, tab, j0, n_steps, stride, prm, dt, bound, out_y, out_obs,
                          sec_index, sec_level, sec_dir, out_sec, out_range):
    """Cached driver of the variational equations without re-orthonormalisation (monodromy
    matrices, ``cfdyn.integrate.tangent.variational_run``)."""
    return variational_run(tangent, rhs_inline, rk4_step, observables, False, Y, tab, j0, n_steps,
                           stride, prm, dt, bound, out_y, out_obs, sec_index, sec_level,
                           sec_dir, out_sec, out_range)


@njit(cache=True, nogil=True)
def observe(y, tab, row, stage, prm):
    """Jitted wrapper of ``observables`` for Python callers."""
    return observables(y, tab, row, stage, prm)


def trace(system, y, tau: float) -> float:
    """``tr J = -(sigma + 1 + beta)``: the exponents sum to it."""
    return -(system.prm[0] + 1.0 + system.prm[2])


def build(params, omega_h=None, steps_per_mesh=None) -> System:
    """Bind the Lorenz system; ``omega_h`` does not apply (it is autonomous)."""
    if omega_h is not None:
        raise ParameterError(
            f"parameter 'omega_h' = {omega_h!r} does not apply to model 'lorenz': it is "
            "autonomous (no forcing frequency); leave omega_h out")
    steps = check_steps_per_mesh(steps_per_mesh) or DEFAULT_STEPS_PER_TIME_UNIT
    return System(model=MODEL, params=params, omega_h=2.0 * math.pi, steps_per_mesh=steps,
                  mesh_per_period=1, table=np.zeros((1, 3, 1)),
                  prm=np.array([params.sigma, params.rho, params.beta]),
                  static_state=np.array([1.0, 1.0, 1.0]),
                  coefficients_at=lambda tau: np.zeros(1), scales=None,
                  warnings=params.check(),
                  bound=divergence_bound(params.rho, params.sigma, params.beta),
                  scale=natural_scale(params.rho, params.sigma, params.beta))


MODEL = Model(
    name=NAME, state_names=STATE_NAMES, params_class=LorenzParams, frequency=None,
    default_frequency=None, backlash=False, gear_geometry=False, rhs=rhs, jvp=jvp,
    observe=observe, integrate=integrate, integrate_tangent=integrate_tangent,
    integrate_variational=integrate_variational, trace=trace,
    build=build, summary=generic_summary,
    description="Lorenz system (autonomous)")
