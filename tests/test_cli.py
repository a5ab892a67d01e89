"""The command line: bad input gives one clear line and exit status 2; outputs are complete."""

import json
import subprocess
import sys

import h5py
import numpy as np
import pytest

import cfdyn


def run(*args):
    return subprocess.run([sys.executable, "-m", "cfdyn.cli", *args], capture_output=True,
                          text=True, timeout=300)


@pytest.mark.parametrize(
    "args,words",
    [
        (["info", "--set", "k=1.2"], ["'k'", "1.2", "0 <= x < 1"]),
        (["info", "--set", "z1=abc"], ["'z1'", "abc", "integer"]),
        (["info", "--set", "kk=0.2"], ["unknown parameter 'kk'", "did you mean 'k'"]),
        (["info", "--set", "z2=37"], ["'z2'", "37", "whole number"]),
        (["info", "--set", "n1=2", "--set", "k=0.2"], ["pressure angle", "(0, 90)"]),
        (["info", "--set", "n1=3", "--set", "k=0.2"], ["not convex"]),
        (["info", "--set", "alpha_u=95"], ["'alpha_u'", "95", "0 < x < 90"]),
        (["info", "--model", "sdof", "--set", "kappa=0.7,0.5"], ["'kappa'", "sum|kappa_i| < 1"]),
        (["info", "--model", "spur"], ["unknown model 'spur'"]),
        (["simulate", "--omega-h", "-1"], ["'omega_h'", "-1", ">= 1e-6"]),
        (["simulate", "--periods", "0"], ["'periods'", "0", "from 1"]),
        (["simulate", "--init", "1,2"], ["'init'", "10 values"]),
        (["info", "--config", "/nonexistent.toml"], ["--config", "no such file"]),
    ],
)
def test_bad_input_one_line_exit_2(args, words):
    res = run(*args)
    assert res.returncode == 2, res.stderr
    lines = [ln for ln in res.stderr.strip().splitlines() if ln.strip()]
    assert len(lines) == 1, res.stderr
    assert "Traceback" not in res.stderr
    for w in words:
        assert w in lines[0], (w, lines[0])


def test_info_json_keys_and_values():
    """k = 0 face gear: a = m z1/2 and R = m z2/2 in the JSON output (SI)."""
    res = run("info", "--json", "--set", "k=0")
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert out["a_m"] == pytest.approx(0.036, rel=1e-12)
    assert out["R_m"] == pytest.approx(0.072, rel=1e-12)
    assert out["alpha_n_range_deg"] == pytest.approx([20.0, 20.0])
    assert out["forcing_period_mesh_periods"] == 1
    assert out["rpm_per_omega_h"] == pytest.approx(
        60 * out["omega_n_rad_s"] / (2 * np.pi * 18), rel=1e-12)
    assert "b" in out["assumptions"]


def test_simulate_json_hdf5_and_plot(tmp_path, assert_png):
    h5 = tmp_path / "r.h5"
    png = tmp_path / "r.png"
    res = run("simulate", "--omega-h", "0.3", "--transient", "5", "--periods", "1",
              "--out", str(h5), "--plot", str(png), "--json")
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert out["contact_regime"] == "no impact"
    assert out["status"] == "ok"
    assert_png(png, min_bytes=50_000)
    with h5py.File(h5) as f:
        for key in ("tau", "states", "delta_over_b", "ddelta_over_b", "mesh_force"):
            assert key in f
        assert f["states"].shape[1] == 10
        assert np.min(f["delta_over_b"]) == pytest.approx(out["min_delta_over_b"])
        for key in ("cfdyn_version", "git_commit", "numpy_version", "numba_version",
                    "h5py_version", "command_line", "created_utc", "params"):
            assert key in f.attrs
        assert json.loads(f.attrs["params"])["T2"] == 700.0


def test_config_file_and_set_override(tmp_path):
    cfg = tmp_path / "gear.toml"
    cfg.write_text("[params]\nk = 0.2\nT2 = 500.0\n")
    res = run("info", "--json", "--config", str(cfg), "--set", "T2=650")
    out = json.loads(res.stdout)
    assert out["params"]["k"] == 0.2 and out["params"]["T2"] == 650.0


def test_divergence_exits_1_and_saves_what_was_computed(tmp_path):
    h5 = tmp_path / "d.h5"
    # RK4 is unstable at 4 steps a mesh period (dt = 5.2 against |lambda| = 1.39)
    res = run("simulate", "--omega-h", "0.3", "--steps-per-mesh", "4", "--transient", "0",
              "--out", str(h5))
    assert res.returncode == 1
    assert "diverged" in res.stderr and "Traceback" not in res.stderr
    with h5py.File(h5) as f:
        assert f.attrs["status"] != 0


def test_classify_json_gives_label_evidence_and_contact(tmp_path, assert_png):
    png = tmp_path / "c.png"
    res = run("classify", "--omega-h", "0.45", "--transient", "30", "--periods", "40",
              "--json", "--plot", str(png))
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert out["label"] == "period-1"
    assert out["contact"]["regime"] == "double-sided impact"
    for key in ("lyapunov_per_period", "zero_one_K", "off_grid_lines", "confidence"):
        assert key in out
    assert_png(png, min_bytes=50_000)


def test_poincare_and_spectrum_json():
    res = run("poincare", "--omega-h", "0.3", "--transient", "10", "--periods", "5", "--json")
    out = json.loads(res.stdout)
    assert out["points"] == 5 and max(out["delta_over_b"]) - min(out["delta_over_b"]) < 1e-6
    res = run("spectrum", "--omega-h", "0.3", "--transient", "10", "--periods", "4", "--json")
    out = json.loads(res.stdout)
    labels = [p["label"] for p in out["peaks"]]
    assert "1 x f_m" in labels and "1 x f_1" in labels
    res = run("poincare", "--section", "sideways")
    assert res.returncode == 2 and "sideways" in res.stderr


def test_limit_json_and_no_reverse_contact_message():
    res = run("limit", "--method", "sweep", "--json", "--range", "0.1", "0.3", "--tol", "0.01")
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert out["limit_omega_h_up"] is None
    assert any("no reverse contact" in m for m in out["messages"])
    res = run("limit", "--range", "0.5", "0.2")
    assert res.returncode == 2 and "--range" in res.stderr


def test_limit_chart_skips_invalid_geometry_with_the_reason(tmp_path, assert_png):
    """A sweep-method limit chart over k = 0.1, 0.3 for n1 = 2: the k = 0.1 point's limit and
    separation onset, up and down, each equal the published grazing values (results/README.md,
    the limit table: 0.31369074 and 0.293857, by the other method) within the half bracket
    that --tol 0.01 leaves (0.005; measured 1.3e-3 and 1.4e-3 off), with no hysteresis; each
    rpm is its own omega_h times the gear's rpm per omega_h; k = 0.3 is skipped with the
    reason."""
    h5 = tmp_path / "lc.h5"
    res = run("limit", "--method", "sweep", "--over", "k=0.1,0.3", "--over", "n1=2", "--range",
              "0.2", "0.5", "--tol", "0.01", "--transient", "10", "--record", "5", "--out", str(h5),
              "--json")
    assert res.returncode == 0, res.stderr
    rows = json.loads(res.stdout)["rows"]
    row = rows[0]
    assert (row["k"], row["n1"]) == (0.1, 2)
    for key, published in (("limit_up", 0.31369074), ("limit_down", 0.31369074),
                           ("separation_up", 0.293857)):
        assert abs(row[key] - published) <= 0.5 * 0.01, (key, row[key], published)
    per = cfdyn.model("bending-torsion", k=0.1, n1=2).at(0.3).scales.rpm_per_omega_h
    for key in ("limit_up", "limit_down", "separation_up"):
        rpm = key.replace("_up", "_rpm_up").replace("_down", "_rpm_down")
        assert row[rpm] == pytest.approx(row[key] * per, rel=1e-12), (key, row)
    assert "pressure angle" in rows[1]["skipped"]
    assert_png(h5.with_suffix(".png"))


def test_regime_map_is_a_two_axis_campaign(tmp_path, assert_png):
    h5 = tmp_path / "m.h5"
    res = run("map", "--x", "omega_h=0.3:0.5:3", "--y", "k=0.1,0.2", "--transient", "5",
              "--record", "3", "--out", str(h5), "--json")
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert out["done"] == 6
    assert_png(out["figure"])
