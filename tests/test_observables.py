"""Physical observables by name through the spectrum (issue 25, items 2 and 4): displacements,
velocities and accelerations of the supports, the DTE and the mesh force of a gear model, in
their units, on a frequency axis in mesh orders, pinion orders or Hz."""

import json

import numpy as np
import pytest
from conftest import run_cli

import cfdyn
from cfdyn.analysis.spectrum import record_spectrum

DIRECTIONS = ("x1", "y1", "x2", "y2")


def _largest_line_mismatch(steps_per_mesh: int) -> dict:
    """For each support direction of the paper's gear at 9,000 rpm (settled, two whole forcing
    periods, 64 samples a mesh period): the largest |A_a(f) - (2 pi f)^2 A_u(f)| over the lines
    up to 10 mesh orders that hold at least 1e-3 of the largest acceleration line, relative to
    that line; A_a of ``a<d>`` in m/s^2, A_u of ``disp_<d>`` in um (times 1e-6)."""
    rec = cfdyn.simulate(cfdyn.model("bending-torsion"), rpm=9000.0, transient=40, periods=2,
                         samples_per_mesh=64, steps_per_mesh=steps_per_mesh)
    out = {}
    for d in DIRECTIONS:
        su, sa = record_spectrum(rec, f"disp_{d}"), record_spectrum(rec, f"a{d}")
        assert su.unit == "um" and sa.unit == "m s-2"
        predicted = (2.0 * np.pi * su.frequency("hz")) ** 2 * su.amplitude * 1e-6
        top = sa.amplitude[1:].max()
        lines = (sa.amplitude > 1e-3 * top) & (su.orders > 0) & (su.orders <= 10)
        assert lines.sum() > 20  # mesh harmonics and their pinion-rotation sidebands
        out[d] = np.max(np.abs(sa.amplitude[lines] - predicted[lines])) / top
    return out


def test_acceleration_lines_are_omega_squared_times_displacement_lines_to_the_rk4_error():
    """Each housing direction's acceleration spectrum (accelerations from the equations of
    motion at the samples, never differenced) has at every line (2 pi f)^2 times the
    displacement's line at that frequency.  Whole forcing periods of a periodic response put
    every line on a bin (no leakage, rectangular window), and 64 samples a mesh period alias
    nothing measurable, so what is left is the RK4 solution's own error: measured 8e-7 of the
    largest line at the default 350 steps a mesh period, bounded here by 1e-5, and falling as
    h^4 (16 times a halving; asserted between 10 and 22)."""
    coarse, fine = _largest_line_mismatch(350), _largest_line_mismatch(700)
    for d in DIRECTIONS:
        assert coarse[d] < 1e-5, d
        assert 10.0 < coarse[d] / fine[d] < 22.0, (d, coarse[d], fine[d])


def test_velocity_is_the_displacement_rate_and_g_divides_by_standard_gravity():
    """vel_<d> [mm/s] is the recorded rate of disp_<d> [um] (times 1e-3), so its lines are
    2 pi f times the displacement's to rounding (the states are integrated together); an
    acceleration in g is the one in m/s^2 over 9.80665."""
    rec = cfdyn.simulate(cfdyn.model("bending-torsion"), rpm=9000.0, transient=40, periods=1,
                         samples_per_mesh=64)
    su, sv = record_spectrum(rec, "disp_x1"), record_spectrum(rec, "vel_x1")
    assert sv.unit == "mm s-1"
    # a periodic orbit's velocity lines: omega times the displacement's (RK4 error as above)
    lines = (sv.amplitude > 1e-3 * sv.amplitude[1:].max()) & (su.orders > 0)
    pred = 2 * np.pi * su.hz * su.amplitude * 1e-3
    assert np.max(np.abs(sv.amplitude[lines] - pred[lines])) < 1e-5 * sv.amplitude[1:].max()
    sg = record_spectrum(rec, "ax1", g=True)
    assert sg.unit == "g"
    sa = record_spectrum(rec, "ax1").amplitude
    assert np.max(np.abs(sg.amplitude * 9.80665 - sa)) < 1e-13 * sa.max()


def test_frequency_axes_mesh_pinion_and_hz_agree_with_the_gear():
    """The three frequency axes of one spectrum: a pinion order is z1 mesh orders and a mesh
    order is z1 rpm / 60 Hz (z1 = 18 here, the gear's own numbers); the strongest lines of the
    paper's gear at 790 rpm in acceleration are mesh harmonics at integer pinion orders."""
    out = json.loads(run_cli("spectrum", "--rpm", "790", "--observable", "ax1", "--orders",
                             "pinion", "--range", "0", "60", "--periods", "4",
                             "--transient", "20", "--json").stdout)
    assert out["unit"] == "m s-2" and out["frequency_axis"] == "pinion"
    assert out["resolution"] == pytest.approx(18 * out["resolution_orders"], rel=1e-12)
    for p in out["peaks"]:
        assert p["pinion_order"] == pytest.approx(18 * p["order"], rel=1e-12)
        assert p["hz"] == pytest.approx(p["order"] * 18 * 790 / 60, rel=1e-9)
        assert 0 < p["pinion_order"] <= 60
        assert abs(p["pinion_order"] - round(p["pinion_order"])) < 1e-9
    top = max(out["peaks"], key=lambda p: p["amplitude"])
    assert top["label"].endswith("x f_m") and round(top["order"]) >= 1


def test_torsional_model_has_the_mesh_observables_but_no_supports():
    """The torsional model has the DTE and the mesh force in um and N (and a dynamic
    factor: max F over T2 / rb2_0, here from the record) but no support directions: asking
    for ax1 is one line, exit 2; a model without gear geometry has no pinion orders."""
    rec = cfdyn.simulate(cfdyn.model("torsional"), rpm=9000.0, transient=20, periods=1)
    q = cfdyn.physical_quantities(rec)
    p = rec.system.params
    assert sorted(q.values) == ["dte", "dte_dynamic", "mesh_force", "time"]
    R = rec.system.model.summary(p)["R_m"]  # the pitch radius `cfdyn info` gives
    static = p.T2 / (R * np.cos(np.radians(p.alpha_u)))
    assert q.dynamic_factor == pytest.approx(rec.force.max() * p.k_mm * p.b / static,
                                             rel=1e-12)
    assert np.allclose(q["dte"], rec.delta * p.b * 1e6, rtol=1e-14)
    assert record_spectrum(rec, "dte").unit == "um"
    r = run_cli("spectrum", "--model", "torsional", "--observable", "ax1")
    assert r.returncode == 2 and "'--observable' = 'ax1'" in r.stderr
    assert "dte" in r.stderr and len(r.stderr.strip().splitlines()) == 1
    r = run_cli("spectrum", "--model", "sdof", "--orders", "hz")
    assert r.returncode == 2 and "'--orders' = 'hz'" in r.stderr


def test_a_range_beyond_the_record_is_refused_before_integrating():
    """--range above the Nyquist frequency of the record (64 samples a mesh period: 32 mesh
    orders, 576 pinion orders) or reversed is one line naming the allowed interval, exit 2."""
    for rng in (("0", "700"), ("10", "5")):
        r = run_cli("spectrum", "--orders", "pinion", "--range", *rng)
        assert r.returncode == 2 and "'--range'" in r.stderr and "576 pinion orders" in r.stderr


@pytest.mark.parametrize("rpm", [3000.0, 23600.0])
def test_sweep_summary_fast_path_has_the_definitions_of_the_series(rpm):
    """A sweep point's figures (``record_summary``, one pass over the record) are the
    definitions applied to the series of ``cfdyn.physical_quantities`` here: the dynamic
    factor max F / F_s, DTE peak to peak and rms about its mean, peak |a| and rms of a about
    its mean, peak |F| of every support; to rounding (no impact at 3,000 rpm, double-sided
    impact at 23,600)."""
    from cfdyn.quantities import record_summary

    rec = cfdyn.simulate(cfdyn.model("bending-torsion"), rpm=rpm, transient=30, periods=3,
                         samples_per_mesh=32)
    q = cfdyn.physical_quantities(rec)
    want = {"dynamic_factor": q["mesh_force"].max() / q.static_mesh_force,
            "dte_peak_to_peak_um": np.ptp(q["dte"]),
            "dte_rms_um": np.sqrt(np.mean((q["dte"] - q["dte"].mean()) ** 2))}
    for d in DIRECTIONS:
        a = q[f"a{d}"]
        want[f"a{d}_peak_m_s2"] = np.max(np.abs(a))
        want[f"a{d}_rms_m_s2"] = np.sqrt(np.mean((a - a.mean()) ** 2))
        want[f"F{d}_peak_N"] = np.max(np.abs(q[f"F{d}"]))
    got = record_summary(rec)
    assert set(want) <= set(got)
    for k, v in want.items():
        assert got[k] == pytest.approx(v, rel=1e-12), k
