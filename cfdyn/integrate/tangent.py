"""Tangent (variational) integration and Lyapunov exponents, inlined into each model's driver.

The extended state is ``Y = [y, v_1, ..., v_m]`` (flat, ``n (m + 1)`` values): ``y' = f(y, t)``
and ``v_k' = J(y, t) v_k`` with the model's Jacobian-vector product ``jvp``.  For the gear models
the backlash makes ``f`` piecewise linear in delta; ``J`` uses ``f'(delta) = 1`` in contact and
``0`` in separation.  ``f`` is continuous, so the flow is continuous across the kinks and no
saltation matrix is needed; the kink splitting of ``rk4_run`` applies to the whole extended
state.  Every ``renorm`` steps the tangent vectors are re-orthonormalised by modified
Gram-Schmidt (a QR factorisation) and ``log |R_kk|`` accumulated (Benettin et al. 1980;
Shimada & Nagashima 1979): ``lambda_k = sum log R_kk / t``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .rk4 import STATUS_OK, rk4_run, rk4_step


@njit(inline="always")
def tangent_rhs(rhs, jvp, n, Y, tab, row, stage, prm, dY):
    """``dY/dt`` of the extended system; returns the model's observable (delta/b)."""
    d = rhs(Y[:n], tab, row, stage, prm, dY[:n])
    m = Y.shape[0] // n - 1
    for k in range(1, m + 1):
        jvp(Y[:n], Y[k * n:(k + 1) * n], tab, row, stage, prm, dY[k * n:(k + 1) * n])
    return d


@njit(inline="always")
def orthonormalise(Y, n, m, log_sums):
    """Modified Gram-Schmidt on the m tangent vectors in ``Y``; adds ``log|R_kk|``."""
    for k in range(1, m + 1):
        for l in range(1, k):
            dot = 0.0
            for q in range(n):
                dot += Y[k * n + q] * Y[l * n + q]
            for q in range(n):
                Y[k * n + q] -= dot * Y[l * n + q]
        norm = 0.0
        for q in range(n):
            norm += Y[k * n + q] * Y[k * n + q]
        norm = math.sqrt(norm)
        log_sums[k - 1] += math.log(norm)
        for q in range(n):
            Y[k * n + q] /= norm


@njit(inline="always")
def variational_run(ext_rhs, mesh, split_kinks, Y, tab, j0, n_steps, prm, dt, bound):
    """``n_steps`` RK4 steps of the extended system ``Y = [y, v_1, ..., v_m]`` with no
    re-orthonormalisation: started from ``v_k = e_k`` it carries the state transition matrix
    (the monodromy matrix after a forcing period).  RK4 applied to the variational equations is
    the exact derivative of the RK4 map of ``y`` (explicit Runge-Kutta methods commute with
    differentiation), and the kink splitting of ``rk4_run`` splits both together.  Returns
    ``(status, steps_done)``."""
    no_y = np.empty((0, Y.shape[0]))
    no_obs = np.empty((0, 3))
    no_sec = np.empty((0, 1 + Y.shape[0]))
    no_range = np.empty(2)
    status, done, _ = rk4_run(ext_rhs, rk4_step, mesh, split_kinks, Y, tab, j0, n_steps, 1, prm,
                              dt, bound, no_y, no_obs, 0, 0.0, 0, no_sec, no_range)
    return status, done


@njit(inline="always")
def tangent_run(ext_rhs, mesh, split_kinks, Y, tab, j0, n_blocks, renorm, prm, dt, bound, n,
                log_sums, history):
    """``n_blocks`` blocks of ``renorm`` RK4 steps of the extended system, re-orthonormalising
    after each.  ``history[b]`` is the running estimate ``log_sums / t`` after block ``b``
    (per unit time).  Returns ``(status, steps_done)``."""
    m = Y.shape[0] // n - 1
    no_y = np.empty((0, Y.shape[0]))
    no_obs = np.empty((0, 3))
    no_sec = np.empty((0, 1 + Y.shape[0]))
    no_range = np.empty(2)
    j = j0
    for b in range(n_blocks):
        status, done, _ = rk4_run(ext_rhs, rk4_step, mesh, split_kinks, Y, tab, j, renorm, 1,
                                  prm, dt, bound, no_y, no_obs, 0, 0.0, 0, no_sec, no_range)
        j += done
        if status != STATUS_OK:
            return status, j - j0
        orthonormalise(Y, n, m, log_sums)
        t = (j - j0) * dt
        for k in range(m):
            history[b, k] = log_sums[k] / t
    return STATUS_OK, j - j0
