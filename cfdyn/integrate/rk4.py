"""The generic fixed-step RK4 loop, inlined into each model's cached driver.

Contract of a model kernel (see ``cfdyn/models/__init__.py``):

* ``rhs(y, tab, row, stage, prm, dydt) -> delta`` writes ``dy/dtau`` in place and returns the
  dimensionless transmission error ``delta/b`` at ``y`` (used for the divergence check);
* ``mesh(y, tab, row, stage, prm) -> (delta, ddelta, force)``, the observables recorded;
* ``tab[row, stage, :]`` holds the time-dependent coefficients of step ``row`` of the forcing
  period at its start (stage 0, right limits), midpoint (stage 1) and end (stage 2, left limits);
* ``step(rhs, y, yout, tab, row, prm, h, k1, k2, k3, k4, yt) -> delta`` is one RK4 step:
  ``rk4_step`` (through ``rhs`` and the work arrays) for every model, or a model's own
  register-resident version of the same tableau (the 5-DOF model: its four stages are then free
  of stores and reloads of the stage vectors, which halves the time per step).

Time comes from the integer step counter ``j0 + s`` and never from ``t += dt``, so samples at
mesh and forcing periods land exactly on steps.  The classical RK4 tableau (Butcher 1/2, 1/2, 1;
weights 1/6, 1/3, 1/3, 1/6) has global order 4 on smooth right-hand sides.

Status codes: 0 finished, 1 non-finite state, 2 ``|delta/b|`` beyond ``bound``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

STATUS_OK = 0
STATUS_NONFINITE = 1
STATUS_BOUND = 2
STATUS_TEXT = {
    STATUS_OK: "ok",
    STATUS_NONFINITE: "diverged (non-finite state)",
    STATUS_BOUND: "diverged (|delta/b| beyond the bound)",
}


@njit(inline="always")
def contact_side(delta):
    """0 back contact (delta/b < -1), 1 separated, 2 drive contact (delta/b > 1)."""
    if delta > 1.0:
        return 2
    if delta < -1.0:
        return 0
    return 1


@njit(inline="always")
def rk4_step(rhs, y, yout, tab, row, prm, h, k1, k2, k3, k4, yt):
    """One classical RK4 step of length ``h`` with the stage coefficients ``tab[row, 0:3]``,
    through ``rhs`` and the work arrays ``k1 ... k4, yt``.

    Returns ``delta/b`` at the start (from the first stage) for the divergence check.
    """
    n = y.shape[0]
    half = 0.5 * h
    d = rhs(y, tab, row, 0, prm, k1)
    for q in range(n):
        yt[q] = y[q] + half * k1[q]
    rhs(yt, tab, row, 1, prm, k2)
    for q in range(n):
        yt[q] = y[q] + half * k2[q]
    rhs(yt, tab, row, 1, prm, k3)
    for q in range(n):
        yt[q] = y[q] + h * k3[q]
    rhs(yt, tab, row, 2, prm, k4)
    sixth = h / 6.0
    for q in range(n):
        yout[q] = y[q] + sixth * (k1[q] + 2.0 * (k2[q] + k3[q]) + k4[q])
    return d


@njit(inline="always")
def hermite_crossing(d0, v0, d1, v1, level):
    """Fraction ``theta`` of the step where the cubic Hermite interpolant of delta/b through
    ``(d0, h v0)`` and ``(d1, h v1)`` crosses ``level`` (bisection on the bracketed root)."""
    lo = 0.0
    hi = 1.0
    g_lo = d0 - level
    for _ in range(60):
        t = 0.5 * (lo + hi)
        t2 = t * t
        t3 = t2 * t
        g = ((2.0 * t3 - 3.0 * t2 + 1.0) * d0 + (t3 - 2.0 * t2 + t) * v0
             + (-2.0 * t3 + 3.0 * t2) * d1 + (t3 - t2) * v1 - level)
        if (g < 0.0) == (g_lo < 0.0):
            lo = t
            g_lo = g
        else:
            hi = t
    return 0.5 * (lo + hi)


@njit(inline="always")
def interpolate_stages(tab, row, s0, s1, scratch):
    """Coefficients at fractions ``s0, (s0+s1)/2, s1`` of step ``row`` into ``scratch[0]``, by
    the quadratic through the tabulated start, midpoint and end values (error O(dt^3))."""
    nc = tab.shape[2]
    sm = 0.5 * (s0 + s1)
    for c in range(nc):
        c0 = tab[row, 0, c]
        c1 = tab[row, 1, c]
        c2 = tab[row, 2, c]
        b1 = -3.0 * c0 + 4.0 * c1 - c2
        b2 = 2.0 * c0 - 4.0 * c1 + 2.0 * c2
        scratch[0, 0, c] = c0 + s0 * (b1 + s0 * b2)
        scratch[0, 1, c] = c0 + sm * (b1 + sm * b2)
        scratch[0, 2, c] = c0 + s1 * (b1 + s1 * b2)


@njit(inline="always")
def pick(values, index):
    """Component ``index`` of the observable tuple ``(delta, ddelta, force)``."""
    if index == 0:
        return values[0]
    if index == 1:
        return values[1]
    return values[2]


@njit(inline="always")
def refine_section(rhs, step, mesh, y, tab, row, prm, dt, index, level, g0, g1, scratch, ysub,
                   k1, k2, k3, k4, yt):
    """Fraction ``theta`` of the step where observable ``index`` crosses ``level``, and the state
    there in ``ysub``.  Each trial point is an RK4 sub-step of ``theta dt`` from the step's start
    (coefficients from the quadratic through the tabulated stages), so the section point is as
    accurate as the integrator itself; the root is found by the Illinois variant of regula falsi.
    """
    a = 0.0
    b = 1.0
    fa = g0 - level
    fb = g1 - level
    side = 0
    theta = 0.5
    for _ in range(60):
        theta = (a * fb - b * fa) / (fb - fa)
        if not (a < theta < b):
            theta = 0.5 * (a + b)
        interpolate_stages(tab, row, 0.0, theta, scratch)
        step(rhs, y, ysub, scratch, 0, prm, theta * dt, k1, k2, k3, k4, yt)
        ft = pick(mesh(ysub, scratch, 0, 2, prm), index) - level
        if abs(ft) < 1e-14 or b - a < 1e-15:
            break
        if (ft < 0.0) == (fb < 0.0):
            b = theta
            fb = ft
            if side == 1:
                fa *= 0.5
            side = 1
        else:
            a = theta
            fa = ft
            if side == -1:
                fb *= 0.5
            side = -1
    return theta


@njit(inline="always")
def rk4_run(rhs, step, mesh, split_kinks, y, tab, j0, n_steps, stride, prm, dt, bound, out_y,
            out_obs, sec_index, sec_level, sec_dir, out_sec, out_range):
    """``rk4_run_refined`` with the sections refined on the whole state (see there)."""
    return rk4_run_refined(rhs, step, mesh, split_kinks, y, tab, j0, n_steps, stride, prm, dt,
                           bound, out_y, out_obs, sec_index, sec_level, sec_dir, out_sec,
                           out_range, rhs, step, y.shape[0])


@njit(inline="always")
def rk4_run_refined(rhs, step, mesh, split_kinks, y, tab, j0, n_steps, stride, prm, dt, bound,
                    out_y, out_obs, sec_index, sec_level, sec_dir, out_sec, out_range,
                    sec_rhs, sec_step, n_sec_state):
    """Advance ``y`` in place by ``n_steps`` RK4 steps; record states and section points.

    Record ``i`` is the state before step ``s = i*stride`` (time ``(j0 + s) dt``), so a record
    of whole forcing periods has no repeated end point.  Nothing is recorded when ``out_obs``
    has no rows; the states are not recorded when ``out_y`` has none (the observables alone:
    the extent of an orbit from its tangent run, ``integrate.tangent.variational_run``).

    Sections: when ``out_sec`` has rows, every crossing of ``level`` by observable ``sec_index``
    (0 delta/b, 1 d(delta/b)/dtau, 2 force) in direction ``sec_dir`` (+1 upward, -1 downward, 0
    both) is located inside its step (``refine_section``) and stored as a row
    ``[step + theta, state...]``, until ``out_sec`` is full.  The crossing is located on the
    first ``n_sec_state`` values of ``y`` alone, stepped by ``sec_rhs`` and ``sec_step``: the
    state inside an extended (variational) state, whose tangent part the crossing does not
    depend on (the row then holds the state there and, after it, the extended values at the
    start of the step).

    Backlash kinks (``split_kinks``; the table's last column is then the side hint, 0 on the
    table): a step whose ends lie on different sides of
    ``delta/b = +-1`` is redone as two RK4 sub-steps split at the crossing (located on the cubic
    Hermite interpolant of delta/b; coefficients inside the step from the quadratic through the
    tabulated stages).  Each part then has a smooth right-hand side, which keeps the global order
    4 through impacts; without the split the order drops to about 2 (docs/accuracy.md).

    ``out_range`` (2 values, updated in place) receives the smallest and largest delta/b seen
    at the steps' ends (and the start): the contact regime without storing the trajectory.

    Returns ``(status, steps_done, sections_found)``.
    """
    n = y.shape[0]
    rows = tab.shape[0]
    record = out_obs.shape[0] > 0
    record_y = out_y.shape[0] > 0
    max_sec = out_sec.shape[0]
    k1 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    yt = np.empty(n)
    y1 = np.empty(n)
    ym = np.empty(n)
    scratch = np.empty((1, 3, tab.shape[2]))
    ns = n_sec_state
    k1s = np.empty(ns)
    k2s = np.empty(ns)
    k3s = np.empty(ns)
    k4s = np.empty(ns)
    yts = np.empty(ns)
    ysec = np.empty(ns)
    hint = tab.shape[2] - 1
    row = j0 % rows
    until_record = 0
    i_rec = 0
    n_sec = 0
    obs_start = mesh(y, tab, row, 0, prm)
    d_lo = obs_start[0]
    d_hi = obs_start[0]
    for s in range(n_steps):
        if record and until_record == 0:
            if record_y:
                for q in range(n):
                    out_y[i_rec, q] = y[q]
            out_obs[i_rec, 0] = obs_start[0]
            out_obs[i_rec, 1] = obs_start[1]
            out_obs[i_rec, 2] = obs_start[2]
            i_rec += 1
            until_record = stride
        until_record -= 1
        d = step(rhs, y, y1, tab, row, prm, dt, k1, k2, k3, k4, yt)
        if d != d:
            return STATUS_NONFINITE, s, n_sec
        if abs(d) > bound:
            return STATUS_BOUND, s, n_sec
        if d < d_lo:
            d_lo = d
        if d > d_hi:
            d_hi = d
        obs_end = mesh(y1, tab, row, 2, prm)
        if split_kinks:
            side0 = contact_side(obs_start[0])
            side1 = contact_side(obs_end[0])
            if side0 != side1 and obs_end[0] == obs_end[0]:
                # the first boundary met between the two sides
                level = 1.0 if (side0 == 2 or (side0 == 1 and side1 == 2)) else -1.0
                theta = hermite_crossing(obs_start[0], dt * obs_start[1], obs_end[0],
                                         dt * obs_end[1], level)
                if 1e-9 < theta < 1.0 - 1e-9:
                    # the last table column is the side hint of the variational equations
                    # (cfdyn.models.backlash.tangent_slope): each sub-step keeps its own side
                    # a step across the whole gap is split once only: its second sub-step
                    # holds a kink, so its slope is left to the state (hint 0)
                    after = -1 if abs(side0 - side1) == 2 else side1
                    interpolate_stages(tab, row, 0.0, theta, scratch)
                    for st in range(3):
                        scratch[0, st, hint] = side0 + 1.0
                    step(rhs, y, ym, scratch, 0, prm, theta * dt, k1, k2, k3, k4, yt)
                    interpolate_stages(tab, row, theta, 1.0, scratch)
                    for st in range(3):
                        scratch[0, st, hint] = after + 1.0
                    step(rhs, ym, y1, scratch, 0, prm, (1.0 - theta) * dt, k1, k2, k3, k4, yt)
                    obs_end = mesh(y1, tab, row, 2, prm)
        if n_sec < max_sec:
            g0 = pick(obs_start, sec_index)
            g1 = pick(obs_end, sec_index)
            up = g0 < sec_level <= g1
            down = g0 > sec_level >= g1
            if (up and sec_dir >= 0) or (down and sec_dir <= 0):
                theta = refine_section(sec_rhs, sec_step, mesh, y[:ns], tab, row, prm, dt,
                                       sec_index, sec_level, g0, g1, scratch, ysec, k1s, k2s,
                                       k3s, k4s, yts)
                out_sec[n_sec, 0] = (j0 + s) + theta
                for q in range(ns):
                    out_sec[n_sec, 1 + q] = ysec[q]
                for q in range(ns, n):
                    out_sec[n_sec, 1 + q] = y[q]
                n_sec += 1
        for q in range(n):
            y[q] = y1[q]
        row += 1
        if row == rows:
            row = 0
        obs_start = obs_end
    if obs_start[0] < d_lo:
        d_lo = obs_start[0]
    if obs_start[0] > d_hi:
        d_hi = obs_start[0]
    out_range[0] = d_lo
    out_range[1] = d_hi
    for q in range(n):
        if y[q] != y[q] or abs(y[q]) == np.inf:
            return STATUS_NONFINITE, n_steps, n_sec
    return STATUS_OK, n_steps, n_sec
