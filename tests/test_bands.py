"""Bands of ``cfdyn limit`` (issue 23): every interval of separation and of double-sided impact
that the up and the down sweep see, each end with its value, cause and uncertainty; both
methods band for band; each uncertainty against a reference the test computes (a closed form,
DOP853, or the same solve on a grid four times finer)."""

import json

import numpy as np
import pytest
from conftest import run_cli
from scipy.optimize import brentq

import cfdyn
from cfdyn.analysis.bands import GRAZING, RANGE_END
from cfdyn.models.base import default_steps_per_mesh
from cfdyn.orbits.curve_family import polished_bifurcation
from cfdyn.orbits.floquet import FOLD

# the issue's case: the sdof pair under a harmonic force, constant stiffness, no error: the
# in-contact branch is linear and separates where F_a / D(w) = F_m, and it folds past the
# lower root (light damping), so the up and the down sweep separate over different bands
ISSUE = dict(zeta=0.05, F_m=0.12, F_a=0.028, kappa="", psi="", e_r=0.0)
ISSUE_RANGE = (0.5, 1.5)
# the sdof pair whose period-1 orbit period-doubles, and the period-2 orbit folds, before
# it reaches reverse contact (test_grazing)
UNSTABLE = dict(zeta=0.1, F_m=0.1, e_r=0.5, kappa="", psi="")
# the paper's gear with all damping halved and the error doubled: a period-doubling bubble
# at 1.2306-1.2434 inside double-sided impact (results/README.md)
HALF_DAMPED = dict(c_m=1250, c_x1=1130, c_y1=1055, c_x2=8000, c_y2=7750, e_r=10e-6)


def _closed_form_separation(zeta, F_m, F_a, lo, hi):
    """The roots of F_a / D(w) = F_m, D = sqrt((1 - w^2)^2 + (2 zeta w)^2): where the linear
    in-contact response's smallest delta/b, 1 + F_m - F_a / D, reaches the drive edge +1."""
    def f(w):
        return F_a / np.hypot(1 - w * w, 2 * zeta * w) - F_m
    w = np.linspace(lo, hi, 4001)
    v = f(w)
    return [brentq(f, w[i], w[i + 1], xtol=1e-14) for i in range(w.size - 1)
            if v[i] * v[i + 1] < 0]


def _bands(res, kind, direction):
    return sorted((b for b in res.bands if b.kind == kind and b.direction == direction),
                  key=lambda b: b.low.omega_h)


@pytest.fixture(scope="module")
def issue_case():
    m = cfdyn.model("sdof", **ISSUE)
    return (m, cfdyn.limit(m, omega_range=ISSUE_RANGE),
            cfdyn.limit(m, omega_range=ISSUE_RANGE, method="sweep"))


def test_issue_case_has_a_band_each_way_with_the_fold_jump_down(issue_case):
    """The issue's case by the grazing method: up, separation from the lower closed-form root
    to the upper one, both grazings (the up sweep jumps at the fold near 0.8896 onto the
    separated branch, still separating: no end there); down, from the upper root to the fold
    near 0.7367, where the sweep jumps back into contact onto a stable period-1 orbit.  No
    reverse contact.  Each grazing lies within its uncertainty of the closed form, the
    uncertainty at most 10 times the error (plus the 1e-8 location tolerance); the fold within
    its uncertainty of the fold solved on a grid four times finer than the default.  The
    hysteresis of separation is the up entry minus the down exit at the lower end, 0 at the
    upper end (both sweeps leave or enter at the same grazing)."""
    m, g, _ = issue_case
    roots = _closed_form_separation(ISSUE["zeta"], ISSUE["F_m"], ISSUE["F_a"], *ISSUE_RANGE)
    assert len(roots) == 2
    (up,), (down,) = _bands(g, "separation", "up"), _bands(g, "separation", "down")
    assert not _bands(g, "double-sided impact", "up") and g.limit_up is None
    assert (up.enter.cause, up.leave.cause) == (GRAZING, GRAZING)
    assert (down.enter.cause, down.leave.cause) == (GRAZING, FOLD)
    assert "period-1" in down.leave.onto and down.leave.motion_after.startswith("period-1")
    for end, exact in ((up.enter, roots[0]), (up.leave, roots[1]), (down.enter, roots[1])):
        err = abs(end.omega_h - exact)
        assert err <= end.uncertainty <= 10 * err + g.tol, (end, exact)
    fold = down.leave
    sp = next(sp for sp in g.branch.special
              if sp.kind == FOLD and abs(sp.parameter - fold.omega_h) < 1e-4)
    fine = polished_bifurcation(m, sp, steps=4 * default_steps_per_mesh(sp.parameter))
    assert abs(fold.omega_h - fine.parameter) <= fold.uncertainty, (fold, fine.parameter)
    widths = g.hysteresis_widths()
    assert len(widths) == 1
    assert widths[0]["lower_omega_h"] == pytest.approx(up.enter.omega_h - fold.omega_h)
    assert widths[0]["upper_omega_h"] == 0.0
    assert g.get("separation", "up").omega_h == up.enter.omega_h
    assert g.get("separation", "down").omega_h == fold.omega_h


def _kind_of_end(end) -> str:
    """A band end's cause as both methods can name it: a grazing, a range end, or a jump
    (the sweep method cannot tell at which bifurcation)."""
    return end.cause if end.cause in (GRAZING, RANGE_END) else "jump"


def _assert_bands_agree(g, s):
    """Band for band: the same bands of each regime and direction, each end of one method
    within the two methods' uncertainties of the other's, of the same kind (grazing, jump or
    range end; range ends equal)."""
    for kind in ("separation", "double-sided impact"):
        for d in ("up", "down"):
            gb, sb = _bands(g, kind, d), _bands(s, kind, d)
            assert len(gb) == len(sb), (kind, d, gb, sb)
            for x, y in zip(gb, sb, strict=True):
                for ex, ey in ((x.enter, y.enter), (x.leave, y.leave)):
                    assert _kind_of_end(ex) == _kind_of_end(ey), (kind, d, ex, ey)
                    assert ex.uncertainty is not None and ey.uncertainty is not None
                    assert abs(ex.omega_h - ey.omega_h) <= ex.uncertainty + ey.uncertainty, \
                        (kind, d, ex, ey)


def test_issue_case_methods_agree_band_for_band(issue_case):
    """The sweep method (bisection over brute-force sweeps, another algorithm) sees the same
    bands; its down exit is a jump (min delta/b 0.70 to 1.06 across its bracket) and its
    bracket lags the fold by 7.9e-4 (the slow passage of a finite transient), within the
    tolerance it adds at a jump."""
    _, g, s = issue_case
    _assert_bands_agree(g, s)
    (down,) = _bands(s, "separation", "down")
    assert down.leave.cause == "jump" and down.leave.min_delta_after > 1.0


@pytest.mark.parametrize("case", ["unstable", "light", "bubble", "k=0.2", "n1=2"])
def test_methods_agree_band_for_band(case):
    """Band for band on the cases where the sweep's attractor leaves the period-1 orbit:
    the sdof pair whose orbit period-doubles and folds before reverse contact (the grazing
    method's up path jumps at the period-2 fold onto no continued orbit and sweeps the rest;
    its down sweep starts on an aperiodic attractor); the light-damping sdof pair (folds 0.4511
    and 0.7291); the half-damped gear across its period-doubling bubble (a stable period-2
    branch walked up and back); and two gears of a chart over k and n1."""
    models = {
        "unstable": (cfdyn.model("sdof", **UNSTABLE), (0.3, 1.0)),
        "light": (cfdyn.model("sdof", zeta=0.02, kappa="", psi="", e_r=0.1, F_m=0.1),
                  (0.3, 1.0)),
        "bubble": (cfdyn.model("bending-torsion", **HALF_DAMPED), (1.22, 1.25)),
        "k=0.2": (cfdyn.model("bending-torsion", k=0.2), (0.3, 0.6)),
        "n1=2": (cfdyn.model("bending-torsion", n1=2), (0.3, 0.6)),
    }
    m, r = models[case]
    g = cfdyn.limit(m, omega_range=r)
    s = cfdyn.limit(m, omega_range=r, method="sweep")
    _assert_bands_agree(g, s)
    for res in (g, s):  # a headline is None only where its regime has no band end there
        for b in res.boundaries:
            mine = _bands(res, b.kind, b.direction)
            if b.omega_h is None:
                ends = [x.enter if b.direction == "up" else x.leave for x in mine[:1]]
                assert all(e.cause == RANGE_END for e in ends), (b, mine)
    if case == "unstable":
        assert g.paths["up"].swept and g.paths["up"].swept[0].cause == "fold"
        assert any("no continued orbit" in msg for msg in g.messages)
    if case == "bubble":  # period 1, the period-2 branch across the bubble, period 1 again
        for d, path in g.paths.items():
            assert [leg[0] for leg in path.legs] == [1, 2, 1], (d, path.legs)
            assert not path.swept and not path.changes


def test_default_gear_methods_agree_band_for_band(default_gear_limit, default_gear_sweep_limit):
    """The paper's gear: one band of each regime each way, from the grazing to the range's
    end, the same by both methods."""
    _assert_bands_agree(default_gear_limit, default_gear_sweep_limit)
    for kind in ("separation", "double-sided impact"):
        for d in ("up", "down"):
            (b,) = _bands(default_gear_limit, kind, d)
            end = b.enter if d == "up" else b.leave
            assert end.cause == GRAZING


def test_limit_json_and_text_give_every_band(tmp_path, assert_png):
    """`cfdyn limit` on the issue's case: the JSON has both bands with causes and the
    hysteresis widths; the text names the fold jump and both bands; --plot draws the figure."""
    args = ["limit", "--model", "sdof",
            *[x for k, v in ISSUE.items() for x in ("--set", f"{k}={v}")],
            "--range", *map(str, ISSUE_RANGE)]
    out = run_cli(*args, "--json")
    assert out.returncode == 0, out.stderr
    d = json.loads(out.stdout)
    causes = sorted((b["direction"], b["enter"]["cause"], b["leave"]["cause"])
                    for b in d["bands"])
    assert causes == [("down", "grazing", "fold"), ("up", "grazing", "grazing")]
    assert d["separation_omega_h_down"] is not None and d["hysteresis_widths"]
    png = tmp_path / "bands.png"
    out = run_cli(*args, "--plot", png)
    assert out.returncode == 0, out.stderr
    assert "jump at a fold onto the stable period-1 orbit" in out.stdout
    assert "bands, sweep up:" in out.stdout and "bands, sweep down:" in out.stdout
    assert_png(png)


def test_limit_charts_over_k_and_n1_agree_by_both_methods(tmp_path):
    """A limit chart over k x n1 (`cfdyn limit --over k=0.1,0.2 --over n1=1,2 --out F.h5`) by
    each method: point for point, the stored reverse-contact limits and separation onsets, up
    and down, within the two stored uncertainties of each other (the grazing method's below
    1e-6, the sweep's its half bracket plus half the tolerance), and met at the same
    points."""
    rows = {}
    for method in ("grazing", "sweep"):
        out = run_cli("limit", "--over", "k=0.1,0.2", "--over", "n1=1,2", "--range", "0.3",
                      "0.6", "--method", method, "--out", tmp_path / f"{method}.h5",
                      "--workers", "1", "--json")
        assert out.returncode == 0, out.stderr
        rows[method] = {(r["k"], r["n1"]): r for r in json.loads(out.stdout)["rows"]}
    assert rows["grazing"].keys() == rows["sweep"].keys() and len(rows["sweep"]) == 4
    keys = ("limit_up", "limit_down", "separation_up", "separation_down")
    for point, g in rows["grazing"].items():
        s = rows["sweep"][point]
        if "skipped" in g:  # an invalid geometry, the same for both
            assert "skipped" in s
            continue
        for k in keys:
            assert (g[k] is None) == (s[k] is None), (point, k, g[k], s[k])
            if g[k] is not None:
                u = k.replace("_", "_uncertainty_", 1)
                ug, us = g[u], s[u]
                assert ug < 1e-6 and 5e-4 <= us <= 1.1e-3, (point, k, ug, us)
                assert abs(g[k] - s[k]) <= ug + us, (point, k, g[k], s[k], ug, us)
    assert any(g["limit_up"] is not None for g in rows["grazing"].values())


def test_a_sweep_that_diverges_ends_its_bands_there():
    """The sweep method's sweep over values where the response diverges at one point: the
    sweep ends before it (there is no state to continue from), the regime tracking is not
    flipped by the failed point, and the band that runs into it ends there, not followed
    further (a fake evaluator: min delta/b falls linearly through +1, NaN from 0.55)."""
    from cfdyn.analysis.bands import NOT_FOLLOWED
    from cfdyn.analysis.sweep_limit import sweep_changes

    def ev(w, y):
        if w >= 0.55:
            return float("nan"), None
        return 2.0 - 3.0 * w, np.zeros(1)

    order = np.linspace(0.3, 0.7, 21)
    run = sweep_changes(ev, order, None, tol=1e-6, classify_sides=False)
    assert run.failed_at == pytest.approx(0.56)
    (end,) = run.changes["separation"]
    assert end.cause == GRAZING and abs(end.omega_h - 1 / 3) < 1e-6
    assert run.start_in == {"separation": False, "double-sided impact": False}
    from cfdyn.analysis.bands import BandEnd, band_list
    from cfdyn.analysis.sweep_limit import range_end

    (band,) = band_list("separation", "up", run.changes["separation"], False,
                        range_end(0.3, None), BandEnd(run.failed_at, NOT_FOLLOWED, np.nan))
    assert band.enter is end and band.leave.cause == NOT_FOLLOWED


def test_a_chart_written_before_the_uncertainties_reads_and_resumes(tmp_path):
    """A limit chart file without the uncertainty datasets (as written before them): it opens,
    they read as NaN, and resuming it with a point pending again computes that point and
    writes the datasets, that point's uncertainty finite."""
    import h5py

    out = tmp_path / "chart.h5"
    args = ["limit", "--model", "sdof", "--set", "F_m=0.1", "--set", "F_a=0.05", "--set",
            "e_r=0", "--set", "kappa=", "--set", "psi=", "--over", "zeta=0.05,0.08",
            "--range", "0.55", "0.85", "--out", out, "--workers", "1", "--json"]
    assert run_cli(*args).returncode == 0
    names = [f"{q}_uncertainty_{d}" for q in ("limit", "separation") for d in ("up", "down")]
    with h5py.File(out, "r+") as f:
        for name in names:
            del f[f"points/{name}"]
        f["points/status"][0, 1] = 0  # pending again
    camp = cfdyn.open_campaign(out)
    assert np.isnan(camp["separation_uncertainty_up"]).all()
    assert "separation_uncertainty_up" in camp.to_xarray()
    res = run_cli("campaign", "resume", out, "--workers", "1")
    assert res.returncode == 0, res.stderr
    camp = cfdyn.open_campaign(out)
    assert np.isfinite(camp["separation_uncertainty_up"][0, 1])
    assert np.isnan(camp["separation_uncertainty_up"][0, 0])  # the point kept as it was
