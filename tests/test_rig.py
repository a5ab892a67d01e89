"""Against the test rig (issue 26, item 1): a measured signal read, order-tracked, averaged
over pinion turns and compared with the model at the same speed; the damping scale factor."""

import json

import numpy as np
import pytest
from conftest import run_cli

import cfdyn
from cfdyn.rig.orders import pinion_turns, turn_average
from cfdyn.rig.signals import MeasuredSignal, read_signal

RPM = 9000.0  # omega_h 0.305: in contact, near the 5-DOF gear's responsive range


def test_damping_scale_multiplies_every_damping_coefficient():
    """c_scale = 0.25 is the gear with c_m, c_x1, c_y1, c_x2, c_y2 each a quarter (the light
    gear of docs/attractors.md), bit for bit: every product is exact in binary."""
    a = cfdyn.simulate(cfdyn.model("bending-torsion", c_scale=0.25), omega_h=0.6,
                       transient=3, periods=1)
    b = cfdyn.simulate(cfdyn.model("bending-torsion", c_m=625.0, c_x1=565.0, c_y1=527.5,
                                   c_x2=4000.0, c_y2=3875.0), omega_h=0.6, transient=3,
                       periods=1)
    assert np.array_equal(a.states, b.states)
    r = run_cli("info", "--set", "c_scale=-1")
    assert r.returncode == 2 and "'c_scale' = -1" in r.stderr


def test_order_tracking_recovers_the_orders_of_a_run_up():
    """A signal with lines at pinion orders 1, 18, 19 and 36 (known amplitudes and phases)
    while the speed rises from 600 to 720 rpm, with a tachometer pulse every turn: tracked
    through the pulses and averaged over the turns, each order's amplitude comes back to 1e-3
    of itself (measured 6e-4 at order 36: the pulse edges are located to a fraction of a
    sample, and that jitter weighs with the order) and nothing else above 1e-4; read
    at a constant speed instead, the lines smear (the tracking is what recovers them)."""
    fs, seconds = 20000.0, 10.0
    t = np.arange(0.0, seconds, 1.0 / fs)
    turns = (600.0 * t + 0.5 * 120.0 / seconds * t ** 2) / 60.0
    orders = {1: 0.3, 18: 1.0, 19: 0.1, 36: 0.5}
    x = sum(a * np.cos(2 * np.pi * o * turns + 0.3 * o) for o, a in orders.items())
    tach = 5.0 * (np.mod(turns, 1.0) < 0.1)
    avg = turn_average(t, x, pinion_turns(t, tach=tach), 256)
    _o, amp, _ = avg.order_spectrum()
    for k, a in orders.items():
        assert amp[k] == pytest.approx(a, rel=1e-3), k
    others = np.delete(amp, [0, *orders])
    assert others.max() < 1e-4
    assert avg.mean_rpm == pytest.approx(60.0 * (turns[-1] - turns[0]) / seconds, rel=1e-2)
    fixed = turn_average(t, x, pinion_turns(t, rpm=660.0), 256).order_spectrum()[1]
    assert fixed[18] < 0.5


def _synthetic_rig(values, rpm=RPM, turns=12, noise=0.05, drift=0.005, seed=1):
    """A rig measurement made here, not by cfdyn's kernels: the 5-DOF gear's equations
    integrated by scipy's DOP853 (rtol 1e-9) at constant speed from rest, the pinion support's
    tangential acceleration from the right-hand side at its states, read at a clock whose
    speed drifts by +-drift (sinusoidally over the record), with white noise of ``noise``
    times the signal's rms and a once-a-turn tachometer (a sine, as a proximity probe on a
    keyway gives: its rising crossing is located to a small fraction of a sample; a square
    pulse would put half a sample of jitter on every turn); the first turn dropped."""
    from cfdyn.integrate.reference import reference_rhs, solve_reference

    s = cfdyn.model("bending-torsion", **values).at(rpm=rpm)
    wn, b = s.scales.omega_n, s.params.b
    seconds = turns * 60.0 / rpm
    fs = rpm / 60.0 * s.params.z1 * 64
    t = np.arange(0.0, seconds, 1.0 / fs)
    angle = rpm / 60.0 * (t - drift * seconds / (2 * np.pi) * (np.cos(2 * np.pi * t / seconds)
                                                              - 1.0)) + 1.0
    tau = angle * 60.0 / rpm * wn
    sol = solve_reference(s, s.static_state, tau[-1] + 1.0, t_eval=tau, rtol=1e-9, atol=1e-10)
    rhs = reference_rhs(s)
    ax1 = np.array([rhs(ti, yi)[5] for ti, yi in zip(sol.t, sol.y.T, strict=True)])
    ax1 *= b * wn * wn
    ax1 += noise * ax1.std() * np.random.default_rng(seed).normal(size=ax1.size)
    tach = 2.5 * np.sin(2 * np.pi * (angle - 0.25))
    return MeasuredSignal(t, {"ax1": ax1, "tach": tach}, {"ax1": "m s-2", "tach": "V"},
                          "synthetic rig")


@pytest.fixture(scope="module")
def rig():
    return _synthetic_rig({})


def test_compare_finds_the_true_gear_and_not_a_wrong_damping(rig):
    """The synthetic rig (paper's gear, 9,000 rpm, 5 % noise, +-0.5 % speed drift) compared
    with the model: the true gear agrees (spectral distance measured 0.0066, the noise's own
    0.0056), at the tachometer's mean speed to 1e-3; the same gear with half the damping
    differs (measured 0.26), and with 0.8 of it too (0.093). Doubling the error amplitude
    e_r moves the distance only to 0.032: ax1 at this speed is driven by the mesh stiffness,
    and the distance hardly sees e_r (the fit does, below; docs/validation.md)."""
    true = cfdyn.compare(rig, cfdyn.model("bending-torsion"), tach="tach")
    assert true.agrees and true.distance < 2 * true.noise_distance + 0.005
    assert true.rpm == pytest.approx(RPM, rel=1e-3)
    assert true.turns >= 9
    for scale in (0.5, 0.8):
        wrong = cfdyn.compare(rig, cfdyn.model("bending-torsion", c_scale=scale), tach="tach")
        assert not wrong.agrees and wrong.distance > 3 * true.distance, scale


def test_compare_command_reads_csv_in_g_and_wav(rig, tmp_path):
    """`cfdyn compare` on the rig written as CSV with the acceleration in g (converted to m/s^2
    when read) gives the API's distance; a WAV of the same channels reads back to float32
    rounding; a header unit cfdyn does not know, a missing channel and a channel in the wrong
    unit are one line each, exit 2; the figure is written."""
    csv = tmp_path / "rig.csv"
    g = rig.channels["ax1"] / 9.80665
    np.savetxt(csv, np.column_stack([rig.time, g, rig.channels["tach"]]), delimiter=",",
               header="time [s],ax1 [g],tach [V]", comments="", fmt="%.17g")
    out = json.loads(run_cli("compare", "--measured", csv, "--tach", "tach", "--json",
                             "--plot", tmp_path / "c.png").stdout)
    api = cfdyn.compare(rig, cfdyn.model("bending-torsion"), tach="tach")
    assert out["agrees"] and out["distance"] == pytest.approx(api.distance, rel=1e-6)
    assert (tmp_path / "c.png").stat().st_size > 10_000
    from scipy.io import wavfile

    wav = tmp_path / "rig.wav"
    wavfile.write(wav, round(rig.sample_rate),
                  np.column_stack([g, rig.channels["tach"]]).astype(np.float32))
    back = read_signal(wav, units={"ch0": "g"})
    assert np.allclose(back.channels["ch0"], rig.channels["ax1"], rtol=1e-6,
                       atol=1e-6 * np.abs(rig.channels["ax1"]).max())
    bad = tmp_path / "bad.csv"
    bad.write_text("time [s],ax1 [furlong]\n0,1\n")
    for args, text in ((["--measured", bad], "[furlong]"),
                       (["--measured", csv, "--channel", "ay9"], "'--channel' = 'ay9'"),
                       (["--measured", csv, "--observable", "dte", "--channel", "ax1",
                         "--tach", "tach"], "is in [m s-2]")):
        r = run_cli("compare", *args)
        assert r.returncode == 2 and text in r.stderr, (args, r.stderr)
        assert len(r.stderr.strip().splitlines()) == 1


TRUTH = {"c_scale": 0.7, "e_r": 8e-6}


@pytest.fixture(scope="module")
def rig_truth():
    return _synthetic_rig(TRUTH)


def test_fit_recovers_damping_scale_and_error_amplitude(rig_truth):
    """From the nominal gear (c_scale 1, e_r 5 um), the fit of the synthetic rig made at
    c_scale 0.7, e_r 8 um (5 % noise, +-0.5 % drift) recovers both within 2.5 standard errors
    (measured over noise seeds 1, 2, 3: c_scale 0.7029, 0.7013, 0.6991 +- 0.0015 to 0.0016, z
    = 1.96, 0.80, -0.55; e_r z = 0.53, -0.29, -0.12), with a reduced chi-square near 1
    (0.95 to 1.18: the noise estimate from the spread of the turns is right) and the
    misfit falling from about 0.1 to the noise."""
    res = cfdyn.fit([rig_truth], cfdyn.model("bending-torsion"), ["c_scale", "e_r"],
                    tach="tach")
    z = (res.values - np.array([TRUTH["c_scale"], TRUTH["e_r"]])) / res.standard_errors
    assert np.all(np.abs(z) < 2.5), (res.values, res.standard_errors)
    assert 0.7 < res.chi2 / res.dof < 1.5
    assert res.distance[0] < 0.2 * res.distance_start[0]
    assert np.all(res.standard_errors < np.array([0.01, 2e-7]))


def test_fit_command_reads_the_rig_and_reports(rig_truth, tmp_path):
    """`cfdyn fit --measured F.csv --free c_scale,e_r --tach tach --json` gives the API's
    values; an unknown or non-numeric free parameter is one line, exit 2."""
    csv = tmp_path / "truth.csv"
    np.savetxt(csv, np.column_stack([rig_truth.time, rig_truth.channels["ax1"],
                                     rig_truth.channels["tach"]]), delimiter=",",
               header="time [s],ax1 [m/s^2],tach [V]", comments="", fmt="%.17g")
    out = json.loads(run_cli("fit", "--measured", csv, "--free", "c_scale,e_r", "--tach",
                             "tach", "--json").stdout)
    assert out["parameters"]["c_scale"]["value"] == pytest.approx(0.7, abs=0.01)
    for free, text in (("zeta", "'zeta'"), ("stiffness_wave", "stiffness_wave")):
        r = run_cli("fit", "--measured", csv, "--free", free, "--tach", "tach")
        assert r.returncode == 2 and text in r.stderr and len(r.stderr.splitlines()) == 1
