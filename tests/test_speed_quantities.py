"""Per-speed physical quantities and spectra stored by sweep campaigns, and the waterfall and
Campbell diagrams drawn from them (issue 25, items 3 and 5)."""

import dataclasses
import json

import numpy as np
import pytest
from conftest import run_cli

import cfdyn
from cfdyn.campaign import build_spec, new_campaign, open_campaign, run_campaign
from cfdyn.campaign.point import periods_for, point_system
from cfdyn.campaign.store import SCALARS

CLASSIFICATION = ("status", "label", "period", "regime", "min_delta", "max_delta",
                  "fraction_back", "fraction_separated", "n_sections", "sections",
                  "final_state")
# the light gear of docs/attractors.md: a quarter of every damping coefficient
LIGHT = {"c_m": 625.0, "c_x1": 565.0, "c_y1": 527.5, "c_x2": 4000.0, "c_y2": 3875.0}


def _run(tmp_path, name, spec):
    path = tmp_path / f"{name}.h5"
    run_campaign(path, new_campaign(path, spec), workers=1, checkpoint_seconds=1e9)
    return open_campaign(path)


@pytest.fixture(scope="module")
def sweeps(tmp_path_factory):
    """The same up-and-down sweep of a lightly damped gear over the speed in rpm, with and
    without the physical quantities."""
    tmp = tmp_path_factory.mktemp("quantities")
    spec = build_spec("bending-torsion", [{"name": "rpm", "start": 4000, "stop": 22000,
                                           "points": 10}], LIGHT, direction="both",
                      transient=20, record=8, min_mesh_periods=100)
    return (_run(tmp, "with", spec),
            _run(tmp, "without", dataclasses.replace(spec, quantities=False)))


def test_quantities_leave_the_classification_bit_identical(sweeps):
    """Recording at the finer stride the quantities need changes none of a point's results:
    the classification reads every k-th sample of it, the same samples as without."""
    with_q, without = sweeps
    for name in CLASSIFICATION:
        a, b = with_q[name], without[name]
        if a.dtype.kind == "f":
            assert np.array_equal(a, b, equal_nan=True), name
        else:
            assert np.array_equal(a, b), name
    assert np.isfinite(with_q["dynamic_factor"]).all()
    assert np.isnan(without["dynamic_factor"]).all()
    assert not any(k.startswith("spectrum_") for k in without.arrays)
    assert (with_q["regime"] == 2).any()  # the sweep reaches reverse contact


def test_stored_quantities_and_spectra_equal_a_run_of_the_point_computed_here(tmp_path):
    """A one-point campaign from rest stores what the test computes from its own run of that
    point (same transient, record at the same stride): the dynamic factor as max F / (T2 /
    rb2_0) from the mesh force in N, the DTE peak to peak, the peak acceleration from the
    model's right-hand side evaluated here sample by sample (the Python-callable rhs, not the
    driver the campaign uses), and each stored spectrum as numpy's FFT of the last
    spectrum_window forcing periods, |X_k| 2 / n, to float32 rounding."""
    spec = build_spec("bending-torsion", [{"name": "rpm", "values": [9000.0]}], LIGHT,
                      direction="up", transient=10, record=6, min_mesh_periods=50)
    camp = _run(tmp_path, "one", spec)
    system = point_system(spec, {"rpm": 9000.0})
    transient, record = periods_for(spec, system)
    from cfdyn.campaign.physical import fine_stride
    from cfdyn.response import simulate, stride_for

    stride = fine_stride(system, stride_for(system, 8))
    rec = simulate(system, transient=transient, periods=record, stride=stride)
    p = system.params
    F = rec.force * p.k_mm * p.b
    Fs = p.T2 / (system.model.summary(p)["R_m"] * np.cos(np.radians(p.alpha_u)))
    assert camp["dynamic_factor"][0, 0] == pytest.approx(F.max() / Fs, rel=1e-12)
    assert camp["dte_peak_to_peak_um"][0, 0] == pytest.approx(np.ptp(rec.delta) * p.b * 1e6,
                                                              rel=1e-12)
    rows = system.table.shape[0]
    rate = np.empty(system.n_states)
    accel = {"ax1": np.empty(rec.tau.size), "ay2": np.empty(rec.tau.size)}
    for i, y in enumerate(rec.states):
        system.model.rhs(np.ascontiguousarray(y), system.table, (rec.j0 + i * stride) % rows,
                         0, system.prm, rate)
        accel["ax1"][i], accel["ay2"][i] = rate[5], rate[8]  # d(vx1)/dtau, d(vy2)/dtau
    wn = system.scales.omega_n
    for k in accel:
        accel[k] *= p.b * wn * wn
    assert camp["ax1_peak_m_s2"][0, 0] == pytest.approx(np.abs(accel["ax1"]).max(), rel=1e-12)
    series = {"dte": rec.delta * p.b * 1e6, "mesh_force": F, **accel}
    from cfdyn.campaign.spec import spectrum_window

    window = spectrum_window(spec) * system.steps_per_period // stride
    for name, x in series.items():
        x = x[-window:]
        amp = np.abs(np.fft.rfft(x)) / x.size
        amp[1:] *= 2
        stored = camp[f"spectrum_{name}"][0, 0]
        n = stored.size
        assert np.allclose(stored, amp[:n], rtol=2e-6, atol=2e-7 * amp.max()), name


def test_dynamic_factor_tends_to_its_quasi_static_value_at_low_speed():
    """At low speed the mesh force follows the static one, T2 / rb2(t): the dynamic factor (max
    F over the nominal T2 / rb2_0) tends to 1 for a face gear (k = 0: rb2 constant), falling
    with the speed, and to rb2_0 / min rb2 for the curve-face gear (k = 0.1: 1.0432 from the
    pitch curve's range that `cfdyn info` gives), not to 1."""
    def kv(k, rpm):
        rec = cfdyn.simulate(cfdyn.model("bending-torsion", k=k), rpm=rpm, transient=3,
                             periods=1, samples_per_mesh=64)
        return cfdyn.physical_quantities(rec).dynamic_factor

    low, mid, high = (kv(0.0, r) for r in (20.0, 100.0, 790.0))
    assert 1.0 <= low < 1.0 + 1e-5
    assert low - 1 < mid - 1 < high - 1
    info = json.loads(run_cli("info", "--set", "k=0.1", "--json").stdout)
    rb2_0 = info["R_m"] * np.cos(np.radians(20.0))
    assert kv(0.1, 100.0) == pytest.approx(rb2_0 / info["rb2_range_m"][0], abs=1e-3)


def test_xarray_gives_the_quantities_with_units(sweeps, tmp_path):
    """Campaign.to_xarray and xarray on the file give each quantity with its unit and each
    spectrum over the order in mesh orders (bins of 1 / (spectrum_periods x 18) orders)."""
    import xarray as xr

    camp = sweeps[0]
    ds = camp.to_xarray()
    assert ds["dynamic_factor"].attrs["units"] == "1"
    assert ds["ax1_peak_m_s2"].attrs["units"] == "m s-2"
    assert ds["dte_rms_um"].attrs["units"] == "um"
    assert ds["spectrum_ax1"].dims == ("branch", "rpm", "order")
    assert ds["order"][1] == pytest.approx(1 / (camp.spec.spectrum_periods * 18))
    with xr.open_dataset(camp.path, group="points", engine="h5netcdf") as f:
        assert f["spectrum_dte"].attrs["units"] == "um"
        assert np.allclose(f["Fx1_peak_N"].values, camp["Fx1_peak_N"], equal_nan=True)
    assert all(k in SCALARS for k in ("dynamic_factor", "ay2_rms_m_s2"))


def test_waterfall_and_campbell_from_the_stored_spectra(sweeps, tmp_path):
    """`cfdyn waterfall` reads the stored spectra (no integration): each harmonic's peak speed
    is the speed of the largest stored line at h mesh orders; the reverse-contact speed of the
    branch is its first double-sided point going up; figures are written; an observable not
    stored or a campaign without spectra is one line, exit 2."""
    camp = sweeps[0]
    out = json.loads(run_cli("waterfall", camp.path, "--observable", "ax1", "--json",
                             "--plot", tmp_path / "w.png").stdout)
    assert (tmp_path / "w.png").stat().st_size > 10_000
    step = 1 / (camp.spec.spectrum_periods * 18)
    rpm = np.asarray(camp.axis)
    for h in out["harmonics"]:
        line = camp["spectrum_ax1"][0][:, round(h["harmonic"] / step)]
        assert h["speed"] == rpm[np.nanargmax(line)]
        assert h["amplitude"] == pytest.approx(np.nanmax(line), rel=1e-6)
    first = rpm[np.flatnonzero(camp["regime"][0] == 2)[0]]
    assert out["limits"] == [{"direction": "up", "speed": first}]
    # coming down: the lowest speed of the run of reverse contact met from the top
    down = camp["regime"][1] == 2
    i = np.flatnonzero(down)[-1]
    while i > 0 and down[i - 1]:
        i -= 1
    out_down = json.loads(run_cli("waterfall", camp.path, "--branch", "down", "--json").stdout)
    assert out_down["limits"] == [{"direction": "down", "speed": rpm[i]}]
    r = run_cli("waterfall", camp.path, "--orders", "hz", "--branch", "down", "--plot",
                tmp_path / "c.png")
    assert r.returncode == 0 and (tmp_path / "c.png").exists()
    r = run_cli("waterfall", camp.path, "--observable", "vel_x1")
    assert r.returncode == 2 and "stores the spectra of" in r.stderr
    r = run_cli("waterfall", sweeps[1].path)
    assert r.returncode == 2 and "stores no spectra" in r.stderr


def test_campaign_show_reports_and_draws_the_quantities(sweeps, tmp_path):
    """`campaign show --plot F.png` draws the orbit diagram and F_quantities.png, and its JSON
    gives each branch's largest dynamic factor with the speed it is at (the stored array's
    maximum)."""
    camp = sweeps[0]
    r = run_cli("campaign", "show", camp.path, "--plot", tmp_path / "s.png", "--json")
    out = json.loads(r.stdout)
    assert str(tmp_path / "s_quantities.png") in out["figures"]
    up = out["quantities"][0]
    i = int(np.nanargmax(camp["dynamic_factor"][0]))
    assert up["dynamic_factor"] == {"max": pytest.approx(camp["dynamic_factor"][0, i]),
                                    "at_rpm": camp.axis[i]}


def test_output_cut_by_the_reader_ends_quietly(sweeps):
    """`cfdyn campaign show F | head -1`: the reader closing the pipe stops the command with
    the status of SIGPIPE (141) and nothing on stderr, not a 'cfdyn defect' line (here the
    reader closes before the first line, so every write meets the closed pipe)."""
    import subprocess
    import sys

    p = subprocess.Popen([sys.executable, "-m", "cfdyn.cli", "campaign", "show",
                          str(sweeps[0].path)], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    p.stdout.close()
    with p.stderr:
        err = p.stderr.read()
    p.wait(timeout=120)
    assert p.returncode == 141 and err == b"", err
