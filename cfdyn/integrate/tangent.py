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

from .rk4 import STATUS_OK, rk4_run, rk4_run_refined, rk4_step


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
def variational_run(ext_rhs, state_rhs, state_step, mesh, split_kinks, Y, tab, j0, n_steps,
                    stride, prm, dt, bound, out_y, out_obs, sec_index, sec_level, sec_dir,
                    out_sec, out_range):
    """``n_steps`` RK4 steps of the extended system ``Y = [y, v_1, ..., v_m]`` with no
    re-orthonormalisation: started from ``v_k = e_k`` it carries the state transition matrix
    (the monodromy matrix after a forcing period).  RK4 applied to the variational equations is
    the exact derivative of the RK4 map of ``y`` (explicit Runge-Kutta methods commute with
    differentiation), and the kink splitting of ``rk4_run`` splits both together.

    The records, sections and range are those of ``rk4_run`` on the extended state: the
    observables (of ``y``, the first ``n`` values) every ``stride`` steps, the extended state
    too where ``out_y`` has rows, the crossings of a section (each row ``[step + theta, y
    there, the tangent part at the step's start]``, located on ``y`` alone by the model's
    ``state_rhs`` and ``state_step``: the crossing does not depend on the tangent) and the
    extremes of delta/b, so that one run gives an orbit's end state, its monodromy matrix and
    its extent (``cfdyn.orbits.runs``).  Returns ``(status, steps_done, sections_found)``."""
    n = Y.shape[0]
    m = 1
    while m * (m + 1) < n:  # Y holds n_state (n_state + 1) values
        m += 1
    return rk4_run_refined(ext_rhs, rk4_step, mesh, split_kinks, Y, tab, j0, n_steps, stride,
                           prm, dt, bound, out_y, out_obs, sec_index, sec_level, sec_dir,
                           out_sec, out_range, state_rhs, state_step, m)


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
