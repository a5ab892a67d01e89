"""Textbook systems run through the same integrator and analyses: Duffing, Lorenz, Mathieu.

They validate the analyses against published values (the Lorenz exponents) and let users compare
gear responses with familiar systems.  Each is a model in the sense of ``base.py``; its
"observable" tuple is ``(x, x', 0)``, no backlash kinks are split, and:

* ``duffing``: ``x'' + delta x' + alpha x + beta x^3 = gamma cos(omega t)``; forcing period
  ``2 pi / omega``; ``omega_h`` stands for ``omega``.
* ``mathieu``: ``x'' + 2 zeta x' + (1 + eps cos(omega t)) x = 0``; forcing period ``2 pi/omega``.
* ``lorenz``: autonomous; the "forcing period" is one time unit (sampling only), integrated at
  ``steps_per_mesh`` steps per time unit (default 200).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..integrate.rk4 import rk4_run, rk4_step
from ..integrate.tangent import tangent_rhs, tangent_run
from .base import System, check_omega_h, check_steps_per_mesh, default_steps_per_mesh, phase_grid

# ---------------------------------------------------------------- forced Duffing
DUFFING = "duffing"
DUFFING_STATES = ("x", "vx")


@njit(inline="always")
def duffing_mesh(y, tab, row, stage, prm):
    return y[0], y[1], 0.0


@njit(inline="always")
def _duffing_rhs(y, tab, row, stage, prm, dydt):
    dydt[0] = y[1]
    dydt[1] = (-prm[0] * y[1] - prm[1] * y[0] - prm[2] * y[0] ** 3
               + prm[3] * tab[row, stage, 0])
    return y[0]


@njit(inline="always")
def duffing_jvp(y, v, tab, row, stage, prm, out):
    out[0] = v[1]
    out[1] = -prm[0] * v[1] - (prm[1] + 3.0 * prm[2] * y[0] * y[0]) * v[0]


@njit(inline="always")
def _duffing_tangent(Y, tab, row, stage, prm, dY):
    return tangent_rhs(_duffing_rhs, duffing_jvp, 2, Y, tab, row, stage, prm, dY)


duffing_rhs = njit(cache=True)(_duffing_rhs.py_func)


@njit(cache=True)
def duffing_integrate(y, tab, j0, n_steps, stride, prm, dt, bound, out_y, out_obs, sec_index,
                      sec_level, sec_dir, out_sec, out_range):
    return rk4_run(_duffing_rhs, rk4_step, duffing_mesh, False, y, tab, j0, n_steps, stride,
                   prm, dt, bound, out_y, out_obs, sec_index, sec_level, sec_dir, out_sec,
                   out_range)


@njit(cache=True)
def duffing_integrate_tangent(Y, tab, j0, n_blocks, renorm, prm, dt, bound, log_sums, history):
    return tangent_run(_duffing_tangent, duffing_mesh, False, Y, tab, j0, n_blocks, renorm, prm,
                       dt, bound, 2, log_sums, history)


@njit(cache=True)
def duffing_observe(y, tab, row, stage, prm):
    return duffing_mesh(y, tab, row, stage, prm)


# ---------------------------------------------------------------- damped Mathieu
MATHIEU = "mathieu"
MATHIEU_STATES = ("x", "vx")


@njit(inline="always")
def _mathieu_rhs(y, tab, row, stage, prm, dydt):
    dydt[0] = y[1]
    dydt[1] = -prm[0] * y[1] - (1.0 + prm[1] * tab[row, stage, 0]) * y[0]
    return y[0]


@njit(inline="always")
def mathieu_jvp(y, v, tab, row, stage, prm, out):
    out[0] = v[1]
    out[1] = -prm[0] * v[1] - (1.0 + prm[1] * tab[row, stage, 0]) * v[0]


@njit(inline="always")
def _mathieu_tangent(Y, tab, row, stage, prm, dY):
    return tangent_rhs(_mathieu_rhs, mathieu_jvp, 2, Y, tab, row, stage, prm, dY)


mathieu_rhs = njit(cache=True)(_mathieu_rhs.py_func)


@njit(cache=True)
def mathieu_integrate(y, tab, j0, n_steps, stride, prm, dt, bound, out_y, out_obs, sec_index,
                      sec_level, sec_dir, out_sec, out_range):
    return rk4_run(_mathieu_rhs, rk4_step, duffing_mesh, False, y, tab, j0, n_steps, stride,
                   prm, dt, bound, out_y, out_obs, sec_index, sec_level, sec_dir, out_sec,
                   out_range)


@njit(cache=True)
def mathieu_integrate_tangent(Y, tab, j0, n_blocks, renorm, prm, dt, bound, log_sums, history):
    return tangent_run(_mathieu_tangent, duffing_mesh, False, Y, tab, j0, n_blocks, renorm, prm,
                       dt, bound, 2, log_sums, history)


# ---------------------------------------------------------------- Lorenz
LORENZ = "lorenz"
LORENZ_STATES = ("x", "y", "z")


@njit(inline="always")
def lorenz_mesh(y, tab, row, stage, prm):
    return y[0], prm[0] * (y[1] - y[0]), 0.0


@njit(inline="always")
def _lorenz_rhs(y, tab, row, stage, prm, dydt):
    dydt[0] = prm[0] * (y[1] - y[0])
    dydt[1] = y[0] * (prm[1] - y[2]) - y[1]
    dydt[2] = y[0] * y[1] - prm[2] * y[2]
    return y[0]


@njit(inline="always")
def lorenz_jvp(y, v, tab, row, stage, prm, out):
    out[0] = prm[0] * (v[1] - v[0])
    out[1] = (prm[1] - y[2]) * v[0] - v[1] - y[0] * v[2]
    out[2] = y[1] * v[0] + y[0] * v[1] - prm[2] * v[2]


@njit(inline="always")
def _lorenz_tangent(Y, tab, row, stage, prm, dY):
    return tangent_rhs(_lorenz_rhs, lorenz_jvp, 3, Y, tab, row, stage, prm, dY)


lorenz_rhs = njit(cache=True)(_lorenz_rhs.py_func)


@njit(cache=True)
def lorenz_integrate(y, tab, j0, n_steps, stride, prm, dt, bound, out_y, out_obs, sec_index,
                     sec_level, sec_dir, out_sec, out_range):
    return rk4_run(_lorenz_rhs, rk4_step, lorenz_mesh, False, y, tab, j0, n_steps, stride,
                   prm, dt, bound, out_y, out_obs, sec_index, sec_level, sec_dir, out_sec,
                   out_range)


@njit(cache=True)
def lorenz_integrate_tangent(Y, tab, j0, n_blocks, renorm, prm, dt, bound, log_sums, history):
    return tangent_run(_lorenz_tangent, lorenz_mesh, False, Y, tab, j0, n_blocks, renorm, prm,
                       dt, bound, 3, log_sums, history)


@njit(cache=True)
def lorenz_observe(y, tab, row, stage, prm):
    return lorenz_mesh(y, tab, row, stage, prm)


# ---------------------------------------------------------------- model objects
class _Model:
    """A model namespace with the attributes of base.py's contract."""

    def __init__(self, name, states, rhs, integrate, integrate_tangent, observe, builder):
        self.NAME = name
        self.STATE_NAMES = states
        self.rhs = rhs
        self.integrate = integrate
        self.integrate_tangent = integrate_tangent
        self.observe = observe
        self._builder = builder

    def build(self, params, omega_h=None, steps_per_mesh=None) -> System:
        return self._builder(self, params, omega_h, steps_per_mesh)


def _forced(model, params, omega, steps_per_mesh, prm, rest, lorenz=False):
    if lorenz:
        omega = 2.0 * math.pi  # one "mesh period" per time unit
        steps_per_mesh = check_steps_per_mesh(steps_per_mesh) or 200
        table = np.zeros((1, 3, 1))
    else:
        omega = check_omega_h(omega)
        steps_per_mesh = check_steps_per_mesh(steps_per_mesh) or default_steps_per_mesh(omega)
        _, frac, _ = phase_grid(steps_per_mesh, 1, 1)
        table = np.ascontiguousarray(np.cos(2.0 * math.pi * frac)[..., None])

    def coefficients_at(tau):
        return np.array([0.0 if lorenz else math.cos(omega * tau)])

    return System(model=model, params=params, omega_h=omega, steps_per_mesh=steps_per_mesh,
                  mesh_per_period=1, table=table, prm=np.asarray(prm, dtype=float),
                  static_state=np.asarray(rest, dtype=float), coefficients_at=coefficients_at,
                  scales=None, warnings=params.check(), bound=1e6)


def _build_duffing(model, p, omega_h, steps):
    w = p.omega if omega_h is None else omega_h
    return _forced(model, p, w, steps, [p.delta, p.alpha, p.beta, p.gamma], [1.0, 0.0])


def _build_mathieu(model, p, omega_h, steps):
    w = p.omega if omega_h is None else omega_h
    return _forced(model, p, w, steps, [2.0 * p.zeta, p.eps], [1.0, 0.0])


def _build_lorenz(model, p, omega_h, steps):
    return _forced(model, p, None, steps, [p.sigma, p.rho, p.beta], [1.0, 1.0, 1.0],
                   lorenz=True)


duffing = _Model(DUFFING, DUFFING_STATES, duffing_rhs, duffing_integrate,
                 duffing_integrate_tangent, duffing_observe, _build_duffing)
mathieu = _Model(MATHIEU, MATHIEU_STATES, mathieu_rhs, mathieu_integrate,
                 mathieu_integrate_tangent, duffing_observe, _build_mathieu)
lorenz = _Model(LORENZ, LORENZ_STATES, lorenz_rhs, lorenz_integrate, lorenz_integrate_tangent,
                lorenz_observe, _build_lorenz)

