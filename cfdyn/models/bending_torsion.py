"""The 5-DOF bending-torsion model of the curve-face gear pair (docs/model.md section 3).

Dimensionless states (lengths over b, time tau = omega_n t, ' = d/dtau)::

    y = [x1, y1, x2, y2, p, x1', y1', x2', y2', p']

Transmission error (Eq. 11 with rb2 = R cos alpha_n) and its rate (cf. Eq. 33)::

    delta  = c (x1 - x2) + s (y1 - y2) + p - e,             c = cos alpha_n, s = sin alpha_n
    delta' = c (x1' - x2') + s (y1' - y2') + p' - nu e_1 + nu (c_1 (x1 - x2) + s_1 (y1 - y2))

with ``nu = omega_h / z1`` and ``_1`` the phi1-derivatives.  Mesh force in units of k_mm b,
backlash Eq. 12 with unit half gap, damping always acting (Eq. 25)::

    F = kbar(tau) f(delta) + 2 zeta_m delta'

Equations of motion (Eq. 25 with its sign slips fixed so that action equals reaction, Eq. 32
with the nominal mesh force of docs/model.md section 2)::

    x1'' + 2 zeta_x1 x1' + kappa_x1 x1 = -c mu1 F          mu_j = me0 / m_j
    y1'' + 2 zeta_y1 y1' + kappa_y1 y1 = -s mu1 F          kappa_ij = k_ij / (m_j omega_n^2)
    x2'' + 2 zeta_x2 x2' + kappa_x2 x2 = +c mu2 F          2 zeta_ij = c_ij / (m_j omega_n)
    y2'' + 2 zeta_y2 y2' + kappa_y2 y2 = +s mu2 F
    p''  = (me0/me) (F_A + nu^2 F_B - F)                  F_nom = (T2 + I2 alpha2) / rb2
"""

from __future__ import annotations

import math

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
from .gear_coefficients import (
    C_COS,
    C_DCOS,
    C_DSIN,
    C_E,
    C_E1,
    C_FA,
    C_FB,
    C_KBAR,
    C_MINV,
    C_SIDE,
    C_SIN,
    N_COEF,
    gear_point,
)
from .gear_scalars import (
    P_KX1,
    P_KX2,
    P_KY1,
    P_KY2,
    P_MU1,
    P_MU2,
    P_NU,
    P_NU2,
    P_ZM2,
    P_ZX1,
    P_ZX2,
    P_ZY1,
    P_ZY2,
)

NAME = "bending-torsion"
STATE_NAMES = ("x1", "y1", "x2", "y2", "p", "vx1", "vy1", "vx2", "vy2", "vp")


@njit(inline="always")
def mesh_terms(x1, y1, x2, y2, p, vx1, vy1, vx2, vy2, vp, tab, row, stage, prm):
    """``(delta/b, d(delta/b)/dtau, F/(k_mm b))`` from the state's components.

    The sums are grouped so that the terms known before the state arrives (the transmission
    error, the velocity-independent part of delta') do not lengthen the dependency chain from
    one RK4 stage to the next.
    """
    c = tab[row, stage, C_COS]
    s = tab[row, stage, C_SIN]
    dx = x1 - x2
    dy = y1 - y2
    delta = (c * dx + s * dy) + (p - tab[row, stage, C_E])
    ddelta = ((c * (vx1 - vx2) + s * (vy1 - vy2))
              + (vp + prm[P_NU] * (tab[row, stage, C_DCOS] * dx + tab[row, stage, C_DSIN] * dy
                                   - tab[row, stage, C_E1])))
    force = tab[row, stage, C_KBAR] * backlash(delta) + prm[P_ZM2] * ddelta
    return delta, ddelta, force


@njit(inline="always")
def mesh(y, tab, row, stage, prm):
    """``(delta/b, d(delta/b)/dtau, F/(k_mm b))`` at state ``y``."""
    return mesh_terms(y[0], y[1], y[2], y[3], y[4], y[5], y[6], y[7], y[8], y[9], tab, row,
                      stage, prm)


@njit(inline="always")
def accelerations(x1, y1, x2, y2, p, vx1, vy1, vx2, vy2, vp, tab, row, stage, prm):
    """The five second derivatives of the equations of motion (module docstring) and delta/b."""
    delta, _, force = mesh_terms(x1, y1, x2, y2, p, vx1, vy1, vx2, vy2, vp, tab, row, stage,
                                 prm)
    c = tab[row, stage, C_COS]
    s = tab[row, stage, C_SIN]
    minv = tab[row, stage, C_MINV]
    # c mu1, s mu1, ... multiply the force directly: one product on the chain, not two
    a_x1 = -(prm[P_ZX1] * vx1 + prm[P_KX1] * x1) - (c * prm[P_MU1]) * force
    a_y1 = -(prm[P_ZY1] * vy1 + prm[P_KY1] * y1) - (s * prm[P_MU1]) * force
    a_x2 = -(prm[P_ZX2] * vx2 + prm[P_KX2] * x2) + (c * prm[P_MU2]) * force
    a_y2 = -(prm[P_ZY2] * vy2 + prm[P_KY2] * y2) + (s * prm[P_MU2]) * force
    a_p = minv * (tab[row, stage, C_FA] + prm[P_NU2] * tab[row, stage, C_FB]) - minv * force
    return a_x1, a_y1, a_x2, a_y2, a_p, delta


def _rhs(y, tab, row, stage, prm, dydt):
    """Right-hand side ``dy/dtau`` in place; returns ``delta/b``."""
    a_x1, a_y1, a_x2, a_y2, a_p, delta = accelerations(
        y[0], y[1], y[2], y[3], y[4], y[5], y[6], y[7], y[8], y[9], tab, row, stage, prm)
    for q in range(5):
        dydt[q] = y[5 + q]
    dydt[5] = a_x1
    dydt[6] = a_y1
    dydt[7] = a_x2
    dydt[8] = a_y2
    dydt[9] = a_p
    return delta


# inlined into the drivers (a called rhs costs reference counting of its array arguments on
# every stage); the cached twin serves Python callers such as the scipy reference
rhs_inline = njit(inline="always")(_rhs)
rhs = njit(cache=True, nogil=True)(_rhs)


@njit(inline="always")
def step(rhs, y, yout, tab, row, prm, h, k1, k2, k3, k4, yt):
    """One classical RK4 step (the tableau of ``cfdyn.integrate.rk4.rk4_step``) with the state
    and the four stages held in local variables: no stage vector is stored and reloaded, so the
    stages chain through registers (about half the time per step of ``rk4_step``; the two
    agree to rounding, tested).  ``rhs`` and the work arrays are unused.  Returns delta/b at
    the start of the step."""
    x1, y1, x2, y2, p = y[0], y[1], y[2], y[3], y[4]
    u1, w1, u2, w2, q = y[5], y[6], y[7], y[8], y[9]
    half = 0.5 * h
    # stage 1 at the start
    a1, b1, c1, d1, e1, delta = accelerations(x1, y1, x2, y2, p, u1, w1, u2, w2, q, tab, row, 0,
                                              prm)
    # stage 2 at the midpoint from the stage-1 slopes
    U1, W1, U2, W2 = u1 + half * a1, w1 + half * b1, u2 + half * c1, w2 + half * d1
    Q = q + half * e1
    a2, b2, c2, d2, e2, _ = accelerations(x1 + half * u1, y1 + half * w1, x2 + half * u2,
                                          y2 + half * w2, p + half * q, U1, W1, U2, W2, Q,
                                          tab, row, 1, prm)
    # stage 3 at the midpoint from the stage-2 slopes
    V1, X1, V2, X2 = u1 + half * a2, w1 + half * b2, u2 + half * c2, w2 + half * d2
    R = q + half * e2
    a3, b3, c3, d3, e3, _ = accelerations(x1 + half * U1, y1 + half * W1, x2 + half * U2,
                                          y2 + half * W2, p + half * Q, V1, X1, V2, X2, R,
                                          tab, row, 1, prm)
    # stage 4 at the end from the stage-3 slopes
    Z1, Y1, Z2, Y2 = u1 + h * a3, w1 + h * b3, u2 + h * c3, w2 + h * d3
    S = q + h * e3
    a4, b4, c4, d4, e4, _ = accelerations(x1 + h * V1, y1 + h * X1, x2 + h * V2, y2 + h * X2,
                                          p + h * R, Z1, Y1, Z2, Y2, S, tab, row, 2, prm)
    sixth = h / 6.0
    yout[0] = x1 + sixth * (u1 + 2.0 * (U1 + V1) + Z1)
    yout[1] = y1 + sixth * (w1 + 2.0 * (W1 + X1) + Y1)
    yout[2] = x2 + sixth * (u2 + 2.0 * (U2 + V2) + Z2)
    yout[3] = y2 + sixth * (w2 + 2.0 * (W2 + X2) + Y2)
    yout[4] = p + sixth * (q + 2.0 * (Q + R) + S)
    yout[5] = u1 + sixth * (a1 + 2.0 * (a2 + a3) + a4)
    yout[6] = w1 + sixth * (b1 + 2.0 * (b2 + b3) + b4)
    yout[7] = u2 + sixth * (c1 + 2.0 * (c2 + c3) + c4)
    yout[8] = w2 + sixth * (d1 + 2.0 * (d2 + d3) + d4)
    yout[9] = q + sixth * (e1 + 2.0 * (e2 + e3) + e4)
    return delta


@njit(inline="always")
def jvp(y, v, tab, row, stage, prm, out):
    """Jacobian-vector product ``J(y, tau) v`` of ``rhs`` (piecewise linear backlash)."""
    c = tab[row, stage, C_COS]
    s = tab[row, stage, C_SIN]
    nu = prm[P_NU]
    delta = c * (y[0] - y[2]) + s * (y[1] - y[3]) + y[4] - tab[row, stage, C_E]
    dx = v[0] - v[2]
    dy = v[1] - v[3]
    d_delta = c * dx + s * dy + v[4]
    d_ddelta = (c * (v[5] - v[7]) + s * (v[6] - v[8]) + v[9]
                + nu * (tab[row, stage, C_DCOS] * dx + tab[row, stage, C_DSIN] * dy))
    slope = tangent_slope(delta, tab[row, stage, C_SIDE])
    d_force = tab[row, stage, C_KBAR] * slope * d_delta + prm[P_ZM2] * d_ddelta
    f1 = prm[P_MU1] * d_force
    f2 = prm[P_MU2] * d_force
    out[0] = v[5]
    out[1] = v[6]
    out[2] = v[7]
    out[3] = v[8]
    out[4] = v[9]
    out[5] = -prm[P_ZX1] * v[5] - prm[P_KX1] * v[0] - c * f1
    out[6] = -prm[P_ZY1] * v[6] - prm[P_KY1] * v[1] - s * f1
    out[7] = -prm[P_ZX2] * v[7] - prm[P_KX2] * v[2] + c * f2
    out[8] = -prm[P_ZY2] * v[8] - prm[P_KY2] * v[3] + s * f2
    out[9] = -tab[row, stage, C_MINV] * d_force


@njit(inline="always")
def tangent(Y, tab, row, stage, prm, dY):
    return tangent_rhs(rhs_inline, jvp, 10, Y, tab, row, stage, prm, dY)


@njit(cache=True, nogil=True)
def integrate_tangent(Y, tab, j0, n_blocks, renorm, prm, dt, bound, log_sums, history):
    """Cached driver of the variational equations (``cfdyn.integrate.tangent``)."""
    return tangent_run(tangent, mesh, True, Y, tab, j0, n_blocks, renorm, prm, dt, bound, 10,
                       log_sums, history)


@njit(cache=True, nogil=True)
def integrate_variational(Y, tab, j0, n_steps, stride, prm, dt, bound, out_y, out_obs,
                          sec_index, sec_level, sec_dir, out_sec, out_range):
    """Cached driver of the variational equations without re-orthonormalisation (monodromy
    matrices, ``cfdyn.integrate.tangent.variational_run``)."""
    return variational_run(tangent, rhs_inline, step, mesh, True, Y, tab, j0, n_steps,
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
    return rk4_run(rhs_inline, step, mesh, True, y, tab, j0, n_steps, stride, prm, dt, bound, out_y,
                   out_obs, sec_index, sec_level, sec_dir, out_sec,
                   out_range)


@njit(cache=True, nogil=True)
def integrate_ensemble(Y, tab, n_periods, steps_per_period, prm, dt, bound, out_points, status,
                       done):
    """Cached ensemble driver: every row of ``Y`` over whole forcing periods
    (``cfdyn.integrate.ensemble.ensemble_run``)."""
    ensemble_run(rhs_inline, step, mesh, True,
                 Y, tab, n_periods, steps_per_period, prm, dt, bound, out_points, status,
                 done)


@njit(cache=True, nogil=True)
def rates_at_samples(states, tab, j0, stride, prm, out):
    """Cached driver: ``dy/dtau`` at every recorded state (``cfdyn.integrate.rates``)."""
    rates_run(rhs_inline, states, tab, j0, stride, prm, out)


@njit(cache=True, nogil=True)
def integrate_direct(y, g, z1, steps_per_mesh, mesh_per_period, j0, n_steps, prm, dt):
    """Reference driver without tables: the coefficients are evaluated (``gear_point``) at the
    three stage points of every step, uniform mesh phase, no kink splitting.  It exists to check
    the tabulated drivers (same trajectories to rounding, in contact) and to measure what the
    tables save (``cfdyn bench``)."""
    n = y.shape[0]
    k1 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    yt = np.empty(n)
    y1 = np.empty(n)
    scratch = np.empty((1, 3, N_COEF))
    two_n = 2 * steps_per_mesh
    period = two_n * mesh_per_period
    for s in range(n_steps):
        for st in range(3):
            h = (2 * (j0 + s)) % period + st  # half-step index in the period, as tabulated
            phi1 = 2.0 * math.pi * h / (two_n * z1)
            frac = (h % two_n) / two_n
            gear_point(phi1, frac, float(z1), 0.0, st == 2, g, scratch[0, st])
        rk4_step(rhs_inline, y, y1, scratch, 0, prm, dt, k1, k2, k3, k4, yt)
        for q in range(n):
            y[q] = y1[q]
    return 0


def rest_state(coef: np.ndarray, prm: np.ndarray) -> np.ndarray:
    """At rest with the supports and the mesh deflected by the nominal force at tau = 0."""
    force = coef[C_FA] + prm[P_NU2] * coef[C_FB]
    c, s = coef[C_COS], coef[C_SIN]
    x1 = -c * prm[P_MU1] * force / prm[P_KX1]
    y1 = -s * prm[P_MU1] * force / prm[P_KY1]
    x2 = c * prm[P_MU2] * force / prm[P_KX2]
    y2 = s * prm[P_MU2] * force / prm[P_KY2]
    delta = static_delta(force, coef[C_KBAR])
    p = delta + coef[C_E] - c * (x1 - x2) - s * (y1 - y2)
    return np.array([x1, y1, x2, y2, p, 0.0, 0.0, 0.0, 0.0, 0.0])


def trace(system, y, tau: float) -> float:
    """Trace of the Jacobian at ``tau`` in closed form (Liouville): the support dampings plus
    the mesh damping seen by each body (``c^2 + s^2 = 1``)::

        tr J = -(2 zeta_x1 + 2 zeta_y1 + 2 zeta_x2 + 2 zeta_y2) - 2 zeta_m (mu1 + mu2 + me0/me)
    """
    prm = system.prm
    minv = system.coefficients_at(tau)[C_MINV]
    return (-(prm[P_ZX1] + prm[P_ZY1] + prm[P_ZX2] + prm[P_ZY2])
            - prm[P_ZM2] * (prm[P_MU1] + prm[P_MU2] + minv))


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
    description="5-DOF bending-torsion model of the curve-face gear pair (Cai & Lin)")
