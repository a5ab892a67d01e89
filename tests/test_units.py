"""The engineer's units at the face (issue 25, item 1): a speed in rpm and the pinion's torque
T1, converted once to the model's omega_h and T2 (cfdyn/units.py)."""

import json

import numpy as np
import pytest
from conftest import run_cli

import cfdyn

GEARS = [dict(k=0.1, n1=1), dict(k=0.1, n1=2), dict(k=0.0, n1=1), dict(k=0.05, n1=3),
         dict(k=0.3, n1=1, z1=12)]


@pytest.mark.parametrize("values", GEARS, ids=lambda v: ",".join(f"{k}={x}" for k, x in
                                                               v.items()))
def test_rpm_and_omega_h_give_bit_identical_runs(values):
    """``rpm=R`` is the run at ``omega_h = R / rpm_per_omega_h`` with the factor ``cfdyn info``
    reports (recomputed here from the gear's omega_n and z1: 60 omega_n / (2 pi z1)), bit for
    bit: the same record of the 5-DOF gear for several k and n1."""
    m = cfdyn.model("bending-torsion", **values)
    info = m.model.summary(m.params)
    per = 60.0 * info["omega_n_rad_s"] / (2.0 * np.pi * m.params.z1)
    assert info["rpm_per_omega_h"] == pytest.approx(per, rel=1e-14)
    rpm = 9000.0
    by_rpm = cfdyn.simulate(m, rpm=rpm, transient=1, periods=1)
    by_w = cfdyn.simulate(m, omega_h=rpm / info["rpm_per_omega_h"], transient=1, periods=1)
    assert by_rpm.system.omega_h == by_w.system.omega_h
    assert np.array_equal(by_rpm.states, by_w.states)
    assert by_rpm.system.rpm == pytest.approx(rpm, rel=1e-14)


def test_rpm_through_the_commands_and_its_refusals(tmp_path):
    """`cfdyn simulate --rpm` reports the speed both ways and equals `--omega-h` at the
    converted speed; `--rpm` beside `--omega-h`, on a model without gear geometry or not
    positive is one line each, exit 2."""
    info = json.loads(run_cli("info", "--set", "k=0.2", "--json").stdout)
    a = json.loads(run_cli("simulate", "--set", "k=0.2", "--rpm", "12000", "--json").stdout)
    w = 12000 / info["rpm_per_omega_h"]
    b = json.loads(run_cli("simulate", "--set", "k=0.2", "--omega-h", repr(w),
                           "--json").stdout)
    assert a["omega_h"] == b["omega_h"] == w and a["rpm"] == pytest.approx(12000)
    assert a["min_delta_over_b"] == b["min_delta_over_b"]
    for args, needle in ((["--rpm", "100", "--omega-h", "0.3"], "conflicts with --omega-h"),
                         (["--model", "sdof", "--rpm", "100"], "no gear geometry"),
                         (["--rpm", "-5"], "option '--rpm' = -5")):
        bad = run_cli("simulate", *args)
        assert bad.returncode == 2 and needle in bad.stderr, bad.stderr
        assert len(bad.stderr.strip().splitlines()) == 1


def test_pinion_torque_sets_the_wheel_torque_by_the_mean_ratio():
    """T1 given for T2: T2 = T1 z2 / z1 (the mean speed ratio over a pinion turn balances
    the mean power), with z1 and z2 as given or as they are; the static mesh force follows
    T2; T1 beside T2 is refused in one line; `cfdyn info` reports T1 of the gear."""
    assert cfdyn.model("bending-torsion", T1=350.0).params.T2 == 700.0  # z2/z1 = 36/18
    assert cfdyn.model("bending-torsion", T1=100.0, z1=12, z2=48).params.T2 == 400.0
    m = cfdyn.model("bending-torsion")
    assert m.with_values(T1=100.0, z2=54).params.T2 == pytest.approx(300.0)
    with pytest.raises(cfdyn.ParameterError, match=r"'T1' = 350\.0 conflicts with T2"):
        cfdyn.model("bending-torsion", T1=350.0, T2=700.0)
    info = json.loads(run_cli("info", "--set", "T1=500", "--json").stdout)
    assert info["params"]["T2"] == 1000.0 and info["pinion_torque_T1_Nm"] == 500.0


def test_a_sweep_over_rpm_is_the_sweep_over_omega_h_at_the_converted_speeds(tmp_path):
    """`bifurcation --param rpm` (the API's ``sweep(param="rpm")``): each point at
    ``omega_h = rpm / rpm_per_omega_h``, continued up, gives the same sections, extents and
    regimes bit for bit as the sweep over those omega_h values; the stored axis is rpm, the
    rpm stored per point is the axis value."""
    m = cfdyn.model("bending-torsion")
    per = m.model.summary(m.params)["rpm_per_omega_h"]
    rpm = [6000.0, 11000.0, 13000.0]
    a = cfdyn.sweep(m, "rpm", rpm, tmp_path / "a.h5", direction="up", transient=40,
                    record=5, workers=1)
    b = cfdyn.sweep(m, "omega_h", [r / per for r in rpm], tmp_path / "b.h5", direction="up",
                    transient=40, record=5, workers=1)
    assert a.spec.axes[0].name == "rpm"
    for field in ("sections", "min_delta", "max_delta", "regime"):
        assert np.array_equal(np.asarray(a[field]), np.asarray(b[field]), equal_nan=True), field
    assert np.allclose(np.asarray(a["rpm"]), rpm, rtol=1e-14)
    bad = run_cli("bifurcation", "--model", "sdof", "--param", "rpm", "--start", "100",
                  "--stop", "200", "--out", tmp_path / "c.h5")
    assert bad.returncode == 2 and "no gear geometry" in bad.stderr


def test_limit_over_an_rpm_range_is_the_limit_over_the_converted_omega_h_range():
    """``limit(rpm_range=(A, B))`` searches ``omega_h`` from ``A / rpm_per_omega_h`` to
    ``B / rpm_per_omega_h``: the torsional gear's sweep-method limit equals the one searched
    over that omega_h range (converted here), and it is reported in rpm too; `--range-rpm`
    with `--over` is refused in one line."""
    m = cfdyn.model("torsional")
    per = m.model.summary(m.params)["rpm_per_omega_h"]
    a = cfdyn.limit(m, rpm_range=(0.3 * per, 0.6 * per), method="sweep")
    b = cfdyn.limit(m, omega_range=(0.3 * per / per, 0.6 * per / per), method="sweep")
    assert a.limit_up is not None and a.limit_up == b.limit_up
    bad = run_cli("limit", "--range-rpm", "1000", "2000", "--over", "k=0:0.2:3")
    assert bad.returncode == 2 and "--range-rpm" in bad.stderr


@pytest.fixture(scope="module")
def gear_record():
    """The paper's gear at 9,000 rpm, one forcing period recorded at every step."""
    return cfdyn.simulate(cfdyn.model("bending-torsion"), rpm=9000.0, transient=5, periods=1)


def test_each_support_balances_mass_times_acceleration_bearing_and_mesh_force(gear_record):
    """Newton at every recorded step, in N: m1 a_x1 + F_x1 + cos(alpha_n) F = 0 and
    m1 a_y1 + F_y1 + sin(alpha_n) F = 0 for the pinion, the mesh term with the opposite sign
    for the wheel (m2), with the accelerations from the equations of motion, the bearing
    forces from the support springs and dampers and the mesh force, each converted to SI
    (b, omega_n, k_mm); cos and sin of the pressure angle from the model's coefficient table
    at each sample's step.  To rounding: 1e-9 of the largest force."""
    from cfdyn.models.gear_coefficients import C_COS, C_SIN
    from cfdyn.quantities import quantities

    rec = gear_record
    q = quantities(rec)
    s = rec.system
    rows = (rec.j0 + np.arange(rec.tau.size) * rec.stride) % s.table.shape[0]
    cos, sin = s.table[rows, 0, C_COS], s.table[rows, 0, C_SIN]
    F = q["mesh_force"]
    scale = np.max(np.abs(F))
    p = s.params
    for name, m, proj, sign in (("x1", p.m1, cos, 1), ("y1", p.m1, sin, 1),
                                ("x2", p.m2, cos, -1), ("y2", p.m2, sin, -1)):
        residual = m * q[f"a{name}"] + q[f"F{name}"] + sign * proj * F
        assert np.max(np.abs(residual)) < 1e-9 * scale, name


def test_dynamic_factor_and_dte_from_the_record_in_si(gear_record):
    """The dynamic factor is the largest mesh force over the static one, T2 / rb2_0, each
    computed here from the record and the gear's own numbers (k_mm, b, T2, R and alpha_u as
    `cfdyn info` gives them); the DTE in um is delta/b times b; time in s is tau over omega_n."""
    import math

    from cfdyn.quantities import quantities

    rec = gear_record
    p = rec.system.params
    info = rec.system.model.summary(p)
    q = quantities(rec)
    Fs = p.T2 / (info["R_m"] * math.cos(math.radians(p.alpha_u)))
    assert q.static_mesh_force == pytest.approx(Fs, rel=1e-12)
    assert q.dynamic_factor == pytest.approx(np.max(rec.force) * p.k_mm * p.b / Fs,
                                             rel=1e-12)
    assert 1.0 < q.dynamic_factor < 3.0
    assert np.allclose(q["dte"], rec.delta * p.b * 1e6, rtol=1e-14)
    assert np.allclose(q["time"], rec.tau / info["omega_n_rad_s"], rtol=1e-14)
    ds = q.to_xarray()
    assert ds["ax1"].attrs["units"] == "m s-2" and ds["dte"].attrs["units"] == "um"
    with pytest.raises(cfdyn.ParameterError, match="'--observable' = az9"):
        q["az9"]
    with pytest.raises(cfdyn.ParameterError, match="bending-torsion"):
        quantities(cfdyn.simulate(cfdyn.model("sdof"), transient=1, periods=1))
    listed = json.loads(run_cli("info", "--json").stdout)["physical_observables"]
    assert sorted(x.split(" [")[0] for x in listed) == sorted(q.values)


def test_continuation_in_rpm_is_the_omega_h_branch_with_its_values_in_rpm():
    """``continuation(m, "rpm", A, B)`` (`cfdyn continue --param rpm`) is the omega_h branch
    from ``A / rpm_per_omega_h`` to ``B / rpm_per_omega_h`` with every value times the factor
    `cfdyn info` gives: the points, each special point with its uncertainty, on the torsional
    gear through its mesh resonance (a fold pair); and its refusals are one line."""
    m = cfdyn.model("torsional", c_m=625.0)
    per = m.model.summary(m.params)["rpm_per_omega_h"]
    lo, hi = 0.7, 1.2
    by_w = cfdyn.continuation(m, "omega_h", lo, hi, max_points=400)
    by_rpm = cfdyn.continuation(m, "rpm", lo * per, hi * per, max_points=400)
    assert by_rpm.parameter_name == "rpm" and len(by_rpm) == len(by_w)
    assert np.allclose(by_rpm.parameter, np.asarray(by_w.parameter) * per, rtol=1e-12)
    assert [s.kind for s in by_rpm.special] == [s.kind for s in by_w.special]
    assert by_w.special  # folds or grazings: something to compare
    for a, b in zip(by_rpm.special, by_w.special, strict=True):
        assert a.parameter == pytest.approx(b.parameter * per, rel=1e-12)
        if b.uncertainty is not None:
            assert a.uncertainty == pytest.approx(b.uncertainty * per, rel=1e-12)
            assert a.grid_error == pytest.approx(b.grid_error * per, rel=1e-12)
    out = run_cli("continue", "--model", "torsional", "--set", "c_m=625", "--param", "rpm",
                  "--start", f"{lo * per}", "--stop", f"{hi * per}").stdout
    sp = by_w.special[0]  # printed in rpm with its omega_h beside it
    assert f"{sp.kind} at rpm = {sp.parameter * per:.10g} (omega_h {sp.parameter:.10g}" in out
    r = run_cli("continue", "--model", "sdof", "--param", "rpm", "--start", "1000", "--stop",
                "2000")
    assert r.returncode == 2 and "no gear geometry" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    r = run_cli("continue", "--param", "rpm", "--start", "-5", "--stop", "2000")
    assert r.returncode == 2 and "'--start'" in r.stderr


def test_figure_axes_of_a_parameter_carry_its_unit(tmp_path):
    """A map over omega_h and T2 labels its y axis "T2 [N m]"; an orbit diagram over the
    backlash labels its x axis "b [m]"; a dimensionless parameter says so."""
    from cfdyn.campaign import build_spec, new_campaign, open_campaign, run_campaign
    from cfdyn.campaign.runner import SerialExecutor
    from cfdyn.plotting.limits import plot_regime_map
    from cfdyn.plotting.sweeps import plot_orbit_diagram

    def run(name, axes, **options):
        path = tmp_path / f"{name}.h5"
        spec = build_spec("bending-torsion", axes, {}, transient=4, record=4, **options)
        run_campaign(path, new_campaign(path, spec), executor=SerialExecutor())
        return open_campaign(path)

    chart = run("map", [{"name": "omega_h", "values": [0.3, 0.5]},
                        {"name": "T2", "values": [500.0, 700.0]}], direction="up")
    fig = plot_regime_map(chart)
    assert fig.axes[0].get_ylabel() == "T2 [N m]"
    sweep = run("b", [{"name": "b", "values": [4e-5, 5e-5]}], direction="up", omega_h=0.4)
    fig = plot_orbit_diagram(sweep)
    assert fig.axes[-1].get_xlabel() == "b [m]"
    from cfdyn.plotting.branches import axis_label

    assert axis_label("sdof", "zeta") == "zeta (dimensionless)"
