"""The jitted fixed-step RK4 against mathematics and against scipy's DOP853."""

import itertools

import numpy as np
import pytest
from conftest import sized
from numba import njit

from cfdyn.integrate.reference import solve_reference, solve_reference_piecewise
from cfdyn.integrate.rk4 import rk4_step
from cfdyn.models import bending_torsion, build_system
from cfdyn.response import advance, simulate


def state_after(system, periods):
    y = system.static_state.copy()
    status = advance(system, y, 0, periods * system.steps_per_period, record=False).status
    assert status == 0
    return y


def delta_of(system, y, tau):
    """delta/b of state y at time tau, through the model's own observable."""
    tab = np.empty((1, 3, system.table.shape[2]))
    tab[0, 0] = system.coefficients_at(tau)
    return system.model.observe(np.ascontiguousarray(y), tab, 0, 0, system.prm)[0]


def test_rk4_observed_order_is_four_on_a_smooth_case():
    """In permanent contact the right-hand side is smooth: the global error of RK4 after one
    forcing period falls as dt^4.  The slope of log(error) against log(dt) is 4 +- 0.3."""
    ref_sys = build_system("bending-torsion", 0.3)
    sol = solve_reference(ref_sys, ref_sys.static_state, ref_sys.forcing_period,
                          rtol=1e-13, atol=1e-14)
    y_ref = sol.y[:, -1]
    ns = np.array([60, 80, 120, 160])
    errs = []
    for n in ns:
        s = build_system("bending-torsion", 0.3, steps_per_mesh=int(n))
        errs.append(np.max(np.abs(state_after(s, 1) - y_ref)))
    slope = np.polyfit(np.log(2 * np.pi / (0.3 * ns)), np.log(errs), 1)[0]
    assert abs(slope - 4.0) < 0.3, (slope, errs)


def test_agrees_with_dop853_in_contact():
    """No impact (omega_h = 0.3): delta/b agrees with DOP853 (rtol 1e-11) to 1e-6 at every step
    of the 20th forcing period (after 342 mesh periods) at the default step."""
    s = build_system("bending-torsion", 0.3)
    periods = 20
    tau = periods * s.forcing_period
    t_eval = np.arange(s.steps_per_period) * s.dt + (periods - 1) * s.forcing_period
    sol = solve_reference(s, s.static_state, tau, t_eval=t_eval, rtol=1e-11, atol=1e-12)
    d_ref = np.array([delta_of(s, sol.y[:, i], t) for i, t in enumerate(sol.t)])
    assert d_ref.min() > 1.0  # permanent contact
    rec = simulate(s, transient=periods - 1, periods=1)
    assert np.max(np.abs(rec.delta - d_ref)) < 1e-6


@pytest.mark.slow
def test_agrees_with_dop853_with_tooth_separation():
    """Periodic response with tooth separation (omega_h = 0.42, min delta/b about 0.57): the
    backlash kinks do not spoil agreement: delta/b within 1e-5 at every step of the 5th
    forcing period (the 20th at the full size; measured 6.5e-7 at both: the response is
    periodic by the 4th).  The reference restarts DOP853 at each kink (events), so it keeps
    order 8."""
    s = build_system("bending-torsion", 0.42)
    periods = sized(5, 20)
    tau = periods * s.forcing_period
    t_eval = np.arange(s.steps_per_period) * s.dt + (periods - 1) * s.forcing_period
    t, y = solve_reference_piecewise(s, s.static_state, tau, t_eval, rtol=1e-11, atol=1e-12)
    d_ref = np.array([delta_of(s, y[:, i], ti) for i, ti in enumerate(t)])
    assert d_ref.min() < 1.0  # the teeth separate in this case
    rec = simulate(s, transient=periods - 1, periods=1)
    assert np.max(np.abs(rec.delta - d_ref)) < 1e-5


def test_rk4_keeps_order_four_through_impacts():
    """With back-flank impacts (omega_h = 0.7, delta/b down to -1.87) the kink splitting keeps
    RK4's order: errors against the kink-restarted DOP853 fall with slope 4 +- 0.3."""
    periods = 2
    base = build_system("bending-torsion", 0.7, steps_per_mesh=60)
    t_eval = np.arange(base.steps_per_period) * base.dt + (periods - 1) * base.forcing_period
    t, y = solve_reference_piecewise(base, base.static_state, periods * base.forcing_period,
                                     t_eval, rtol=1e-12, atol=1e-13)
    d_ref = np.array([delta_of(base, y[:, i], ti) for i, ti in enumerate(t)])
    assert d_ref.min() < -1.0
    ns = np.array([60, 120, 240])
    errs = []
    for n in ns:
        s = build_system("bending-torsion", 0.7, steps_per_mesh=int(n))
        r = simulate(s, transient=periods - 1, periods=1)
        errs.append(np.max(np.abs(r.delta[:: n // 60] - d_ref)))
    slope = np.polyfit(np.log(1.0 / ns), np.log(errs), 1)[0]
    assert abs(slope - 4.0) < 0.3, (slope, errs)


def test_static_deflection_with_every_excitation_off():
    """k = 0, constant stiffness, no transmission error: starting from zero displacement the
    damped response settles at delta_s/b = 1 + T2/(R cos(alpha_u) k_mm b)."""
    values = {"k": 0.0, "n_harmonics": 0, "e_r": 0.0}
    s = build_system("bending-torsion", 0.3, values)
    rec = simulate(s, transient=300, periods=1, y0=np.zeros(10))
    p = s.params
    R = p.module * p.z2 / 2
    expect = 1 + p.T2 / (R * np.cos(np.radians(p.alpha_u)) * p.k_mm * p.b)
    np.testing.assert_allclose(rec.delta, expect, rtol=1e-10)


def test_torsional_reduces_to_sdof():
    """At k = 0 with constant stiffness the torsional model is the classic single-DOF gear pair
    with F_m = T2/(rb2 k_mm b), zeta = zeta_m and e_r/b (docs/model.md section 3): same delta/b to
    1e-9, through a regime with impacts.  The two integrate different coordinates (p = delta + e
    against delta), so RK4's truncation errors differ by O(dt^4): 8e-7 at 100 steps a mesh
    period, 3e-9 at 400; 800 steps puts the difference below 1e-9 if the reduction is exact."""
    values = {"k": 0.0, "n_harmonics": 0, "e_r": 2e-5}
    for w in (0.3, 1.1):
        t = build_system("torsional", w, values, steps_per_mesh=800)
        sc = t.scales
        sd = build_system("sdof", w, {"zeta": sc.zeta_m, "F_m": sc.static_force / (
            t.params.k_mm * t.params.b), "e_r": 2e-5 / t.params.b, "kappa": "", "psi": ""},
            steps_per_mesh=800)
        rt = simulate(t, transient=40, periods=3)
        rs = simulate(sd, transient=40, periods=3)
        np.testing.assert_allclose(rt.delta, rs.delta, rtol=0, atol=1e-9)
    assert rs.delta.min() < 1.0  # the second case separates: the kinks are exercised


def test_action_equals_reaction():
    """The mesh force acts with opposite signs on pinion and wheel and equals the force that
    the torsional equation sees: m1 a1 + m2 a2 = support forces (the mesh force cancels), and
    the pinion's tangential mesh force is -cos(alpha_n) (F_nom - me p'')."""
    s = build_system("bending-torsion", 0.45)
    rng = np.random.default_rng(1)
    p, prm = s.params, s.prm
    bt = bending_torsion
    for _ in range(20):
        y = rng.normal(0, 1.5, 10)
        y[4] += 1.5
        row, stage = int(rng.integers(s.table.shape[0])), int(rng.integers(3))
        dydt = np.empty(10)
        bt.rhs(y, s.table, row, stage, prm, dydt)
        sup = [
            dydt[5 + j] + prm[bt.P_ZX1 + j] * y[5 + j] + prm[bt.P_KX1 + j] * y[j]
            for j in range(4)
        ]  # = mesh force on each coordinate / mass (dimensionless)
        assert p.m1 * sup[0] + p.m2 * sup[2] == pytest.approx(0.0, abs=1e-12)
        assert p.m1 * sup[1] + p.m2 * sup[3] == pytest.approx(0.0, abs=1e-12)
        c = s.table[row, stage, 0]
        co = s.table[row, stage]
        from cfdyn.models.gear_coefficients import C_FA, C_FB, C_MINV

        force = co[C_FA] + prm[bt.P_NU2] * co[C_FB] - dydt[9] / co[C_MINV]
        assert sup[0] / prm[bt.P_MU1] == pytest.approx(-c * force, rel=1e-10, abs=1e-12)
        _, _, f_mesh = bt.observe(y, s.table, row, stage, prm)
        assert force == pytest.approx(f_mesh, rel=1e-10, abs=1e-12)


def test_divergence_is_a_status_and_keeps_the_partial_record():
    """An unstable run reports where it diverged instead of returning garbage: the undamped
    Mathieu oscillator inside its principal tongue (eps = 0.5, omega = 2) grows like
    exp(eps t / 4) and passes the bound (1e6) after about 110 time units, 35 periods."""
    from cfdyn.errors import IntegrationError

    s = build_system("mathieu", 2.0, {"eps": 0.5, "zeta": 0.0})
    with pytest.raises(IntegrationError, match="diverged") as info:
        simulate(s, transient=0, periods=100)
    assert 20 * s.steps_per_period < info.value.step < 50 * s.steps_per_period
    part = info.value.partial
    assert part.status != 0 and np.all(np.isfinite(part.delta))


@pytest.mark.parametrize("option", [{"stiffness_wave": "rectangular"},
                                    {"mesh_phase": "arc-length"}])
def test_options_keep_order_four_in_contact(option):
    """The exact rectangular stiffness (jumps on step boundaries, right limit at a step's start,
    left limit at its end) and the arc-length mesh phase keep RK4's order 4: a wrong side at a
    jump would drop it to 1.  The differences between successive halvings of the step (60 to
    480 steps a mesh period) fall as dt^4 (Richardson: the same slope as errors against a
    960-step reference, measured 4.11 and 4.28 both ways, without building that table)."""
    ns = [60, 120, 240]
    finals = [state_after(build_system("bending-torsion", 0.3, option, steps_per_mesh=n), 1)
              for n in [*ns, 2 * ns[-1]]]
    diffs = [np.max(np.abs(a - b)) for a, b in itertools.pairwise(finals)]
    slope = np.polyfit(np.log(1.0 / np.array(ns)), np.log(diffs), 1)[0]
    assert abs(slope - 4.0) < 0.3, (slope, diffs)


def test_tabulated_driver_equals_direct_evaluation():
    """The coefficient tables are bookkeeping only: a driver that evaluates every coefficient at
    every stage point (no table) gives the same trajectory to rounding (in contact, where no
    kink is split), over several forcing periods and across the table's wrap-around."""
    s = build_system("bending-torsion", 0.3)
    n = 3 * s.steps_per_period + 17
    y_tab = s.static_state.copy()
    advance(s, y_tab, 0, n, record=False)
    y_dir = s.static_state.copy()
    bending_torsion.integrate_direct(y_dir, s.constants, s.params.z1, s.steps_per_mesh,
                                     s.mesh_per_period, np.int64(0), np.int64(n), s.prm, s.dt)
    np.testing.assert_allclose(y_dir, y_tab, rtol=0, atol=1e-12)


@njit(cache=True)
def _both_steps(y, tab, row, prm, h):
    """One generic ``rk4_step`` and one register ``step`` of the 5-DOF model from the same
    state (jitted and cached).  The generic step calls the model's cached ``rhs`` (the source
    of the ``rhs_inline`` that the drivers inline, so the same arithmetic) instead of inlining
    it four times: that keeps this test's own compilation short."""
    n = y.shape[0]
    work = [np.empty(n) for _ in range(5)]
    y_gen = np.empty(n)
    y_reg = np.empty(n)
    d_gen = rk4_step(bending_torsion.rhs, y, y_gen, tab, row, prm, h, work[0], work[1],
                     work[2], work[3], work[4])
    d_reg = bending_torsion.step(bending_torsion.rhs, y, y_reg, tab, row, prm, h, work[0],
                                 work[1], work[2], work[3], work[4])
    return y_gen, y_reg, d_gen, d_reg


def test_register_step_equals_the_generic_rk4_step():
    """The 5-DOF model's own RK4 step (state and stages in local variables) is the classical
    tableau of ``rk4_step``: on random states on both contact sides and in separation, at random
    rows of the table and step lengths, the two agree to rounding."""
    s = build_system("bending-torsion", 0.45)
    rng = np.random.default_rng(7)
    sides = set()
    for _ in range(60):
        y = s.static_state + rng.normal(0.0, 1.5, 10)
        row = int(rng.integers(s.table.shape[0]))
        h = s.dt * rng.uniform(0.1, 1.0)
        y_gen, y_reg, d_gen, d_reg = _both_steps(y, s.table, row, s.prm, h)
        sides.add(int(np.sign(d_gen)) if abs(d_gen) > 1 else 0)
        assert d_reg == d_gen
        np.testing.assert_allclose(y_reg, y_gen, rtol=1e-14, atol=1e-14)
    assert sides == {-1, 0, 1}
