"""Tolerance studies (issue 26, item 3): the limit speeds over quasi-random samples of stated
distributions, their quantiles and first-order sensitivity indices (cfdyn/sampling.py)."""

import json

import numpy as np
import pytest
from conftest import run_cli, sized
from scipy import stats

import cfdyn
from cfdyn.sampling import first_order_indices, parse_distribution, sample_table, sample_values


def _normal_pair(n, seed=3):
    d = {"a": parse_distribution("a", "normal:0:1"), "b": parse_distribution("b", "normal:0:1")}
    return sample_table(d, n, seed)


def test_quasi_random_quantiles_converge_faster_than_random_ones():
    """The 5, 50 and 95 % quantiles of Y = 2 X1 + X2 (standard normal inputs: exactly sqrt(5)
    times the normal's) from the scrambled Sobol sample: their largest error falls about as
    1/N (measured 0.40, 0.17, 0.058, 0.012 at N = 64, 256, 1024, 4096: N^-0.95 over the last
    16-fold), faster than plain random sampling's N^-1/2 (0.72, 0.29, 0.26, 0.062 with the
    same N); asserted: 16 times N gives at least 8 times less error."""
    p = [0.05, 0.5, 0.95]
    exact = np.sqrt(5.0) * stats.norm.ppf(p)

    def error(n):
        t = _normal_pair(n)
        return np.max(np.abs(np.quantile(2 * t["a"] + t["b"], p) - exact))

    e256, e4096 = error(256), error(4096)
    assert e4096 < e256 / 8
    assert e4096 < 0.03


def test_first_order_indices_of_a_linear_function():
    """Y = 2 X1 + X2 (independent standard normals) has S1 = 4/5 and S2 = 1/5 exactly; the
    binned correlation-ratio estimator gives them to 0.04 at N = 1024 (measured 0.787 and
    0.173) and an input Y does not depend on about 0 (below 0.02)."""
    t = _normal_pair(1024)
    t["c"] = np.random.default_rng(9).uniform(size=1024)  # independent of a and b
    s = first_order_indices(t, 2 * t["a"] + t["b"])
    assert s["a"] == pytest.approx(0.8, abs=0.04)
    assert s["b"] == pytest.approx(0.2, abs=0.04)
    assert s["c"] < 0.02


def test_a_sample_is_the_same_whatever_the_number_drawn():
    """Sample i of the sequence has the same values in a study of 5 samples and of 1000 (a
    point of a campaign recomputes only its own row), and a uniform of zero width is its
    value exactly."""
    samp = {"b": "normal:5e-5:2e-6", "e_r": "uniform:5e-6:5e-6"}
    d = {k: parse_distribution(k, v) for k, v in samp.items()}
    small, large = sample_table(d, 5, 7), sample_table(d, 1000, 7)
    assert np.array_equal(small["b"], large["b"][:5])
    assert sample_values(samp, 3, 7) == {"b": small["b"][3], "e_r": 5e-6}


def test_the_nominal_sample_gives_the_nominal_limit_exactly(tmp_path):
    """A tolerance study whose distributions have zero width (every sample the nominal gear)
    stores, at every sample, the limit `cfdyn.limit` finds for the nominal gear with the same
    method and options, bit for bit; the samples' parameters are coordinates of to_xarray."""
    out = json.loads(run_cli("limit", "--sample", "e_r=uniform:5e-6:5e-6", "--sample",
                             "T2=normal:700:0", "--samples", "2", "--out", tmp_path / "t.h5",
                             "--plot", tmp_path / "t.png", "--json").stdout)
    nominal = cfdyn.limit(cfdyn.model("bending-torsion"), method="grazing", transient=40,
                          record=20)
    camp = cfdyn.open_campaign(tmp_path / "t.h5")
    from cfdyn.analysis.limits import DOUBLE

    up = nominal.get(DOUBLE, "up")
    assert np.all(camp["limit_up"][0] == up.omega_h)
    assert out["limits"]["limit_rpm_up"]["q50"] == pytest.approx(up.rpm, rel=1e-12)
    assert np.all(camp.to_xarray()["T2"].values == 700.0)
    assert (tmp_path / "t.png").exists()
    # the API's study is the command's: the same spec, the same limits bit for bit
    api = cfdyn.tolerance_study(cfdyn.model("bending-torsion"),
                                {"e_r": "uniform:5e-6:5e-6", "T2": "normal:700:0"},
                                tmp_path / "api.h5", samples=2)
    again = cfdyn.open_campaign(tmp_path / "api.h5")
    assert again.spec == camp.spec
    assert np.array_equal(again["limit_up"], camp["limit_up"])
    assert api["limits"]["limit_rpm_up"]["q50"] == out["limits"]["limit_rpm_up"]["q50"]
    with pytest.raises(cfdyn.ParameterError, match="argument 'sample'"):
        cfdyn.tolerance_study("bending-torsion", {}, tmp_path / "bad.h5")


@pytest.mark.slow
def test_tolerance_study_of_a_light_gear(tmp_path):
    """Samples of the light gear (a quarter of every damping: its limit search walks folds
    and hysteresis, about 9 s a sample) over its load and error amplitude, on 2 workers (2
    samples at the small size, 16 at full): every sample done, the quantiles ordered, the
    fraction below a speed in [0, 1], indices in [0, 1] (none below 8 samples); a bad
    distribution and --sample with --over are one line each, exit 2."""
    n = sized(2, 16)
    out = json.loads(run_cli("limit", "--set", "c_scale=0.25", "--sample",
                             "T2=uniform:600:800", "--sample", "e_r=normal:5e-6:5e-7",
                             "--samples", n, "--workers", "2", "--out", tmp_path / "l.h5",
                             "--plot", tmp_path / "l.png", "--below-rpm", "12000",
                             "--json").stdout)
    assert out["done"] == n and out["failed"] == 0
    for row in out["limits"].values():
        if row["found"]:
            assert row["q05"] <= row["q25"] <= row["q50"] <= row["q75"] <= row["q95"]
            assert 0.0 <= row["fraction_below"] <= 1.0
            assert all(v is None or 0.0 <= v <= 1.0 for v in row["sensitivity"].values())
    for args, text in ((["--sample", "b=gauss:1:2"], "'--sample' b = 'gauss:1:2'"),
                       (["--sample", "b=normal:5e-5:-1"], "sd and sigma >= 0"),
                       (["--sample", "b=normal:5e-5:1e-6", "--over", "k=0:0.2:3"],
                        "neither --over")):
        r = run_cli("limit", *args)
        assert r.returncode == 2 and text in r.stderr and len(r.stderr.splitlines()) == 1
