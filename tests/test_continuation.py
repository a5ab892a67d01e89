"""Continuation beyond one branch: branch switching at period doublings (the Duffing cascade
against brute-force classification and Feigenbaum's constant), the Neimark-Sacker and
period-doubling test functions on matrices with known multipliers, the HDF5 store, and a run
that fails keeping what it computed."""

import itertools
import json

import h5py
import numpy as np
import pytest
from conftest import run_cli

import cfdyn
from cfdyn.orbits import floquet
from cfdyn.orbits.branch import load_branches

FEIGENBAUM_DELTA = 4.669201609  # Feigenbaum (1978), the universal ratio of a cascade


def _cascade(branch):
    """The first period doubling of each level of a switched tree: [(period, parameter)]."""
    out = []
    for _, b in branch.tree():
        pds = [sp.parameter for sp in b.special if sp.kind == floquet.PERIOD_DOUBLING]
        if pds:
            out.append((b.period, min(pds)))
    return out


def test_duffing_period_doublings_bracket_the_brute_force_periods(duffing_cascade):
    """Double-well Duffing (delta 0.3, alpha -1, beta 1, omega 1.2) continued in gamma with
    branch switching: each level's period doubling starts the next branch, and between two
    located doublings the brute-force attractor (settled from rest, classified by its
    Poincare section) has the period of the branch between them: 1, 2, 4 and 8."""
    m, branch = duffing_cascade
    levels = _cascade(branch)
    assert [p for p, _ in levels][:4] == [1, 2, 4, 8], levels
    pd = [g for _, g in levels]
    assert all(a < b for a, b in itertools.pairwise(pd))
    for _, b in branch.tree()[1:]:
        assert b.origin is not None and b.origin.kind == floquet.PERIOD_DOUBLING
        assert len(b) >= 2
        # a point of a switched branch is an orbit of the doubled period, not of the half
        y, g = b.states[len(b) // 2], b.parameter[len(b) // 2]
        s = m.with_values(gamma=g).at()
        from cfdyn.orbits.runs import stroboscopic_map

        half = stroboscopic_map(s, y, b.period // 2)
        full = stroboscopic_map(s, y, b.period)
        assert np.max(np.abs(full - y)) < 1e-8 < np.max(np.abs(half - y)) * 1e-3
    for sp in (sp for _, b in branch.tree() for sp in b.special):
        assert abs(sp.multipliers[0] + 1.0) < 1e-7  # the critical multiplier is -1
    edges = [0.20, *pd[:4]]
    for k, (lo, hi) in enumerate(itertools.pairwise(edges)):
        label = cfdyn.classify(m.with_values(gamma=0.5 * (lo + hi)), transient=300,
                               periods=64).label
        assert label == f"period-{2 ** k}", (lo, hi, label)


def test_duffing_cascade_approaches_feigenbaums_constant(duffing_cascade):
    """The intervals between successive period doublings shrink by Feigenbaum's delta: the
    ratio of the third to the fourth interval is within 1% of 4.6692 (measured 4.68)."""
    _, branch = duffing_cascade
    pd = [g for _, g in _cascade(branch)]
    assert len(pd) >= 5, pd
    gaps = np.diff(pd)
    ratios = gaps[:-1] / gaps[1:]
    assert abs(ratios[0] / FEIGENBAUM_DELTA - 1) < 0.05, ratios
    assert abs(ratios[-1] / FEIGENBAUM_DELTA - 1) < 0.01, ratios


def _rotation_scaling(radius, angle, rest):
    """A block-diagonal matrix with multipliers radius*exp(+-i angle) and ``rest``."""
    c, s = radius * np.cos(angle), radius * np.sin(angle)
    M = np.zeros((2 + len(rest), 2 + len(rest)))
    M[:2, :2] = [[c, -s], [s, c]]
    for i, r in enumerate(rest):
        M[2 + i, 2 + i] = r
    return M


def test_test_functions_see_each_crossing_and_nothing_else():
    """Matrices with known multipliers: a complex pair through the circle is a
    Neimark-Sacker crossing only; a real multiplier through -1 a period doubling only; two
    real multipliers passing mu_i mu_j = 1 (a neutral saddle, no bifurcation) nothing."""
    def crossed(Ma, Mb, tq=(1.0, 1.0)):
        mua, mub = floquet.multipliers(Ma), floquet.multipliers(Mb)
        return floquet.crossings(floquet.indicators(mua, tq[0]), floquet.indicators(mub, tq[1]),
                                 mua, mub)

    ns = crossed(_rotation_scaling(0.98, 1.1, [0.3]), _rotation_scaling(1.02, 1.1, [0.3]))
    assert ns == [floquet.NEIMARK_SACKER]
    pd = crossed(np.diag([-0.98, 0.5, 0.2]), np.diag([-1.02, 0.5, 0.2]))
    assert pd == [floquet.PERIOD_DOUBLING]
    saddle = crossed(np.diag([2.0, 0.45, 0.1]), np.diag([2.0, 0.55, 0.1]))
    assert saddle == []
    fold = crossed(np.diag([0.98, 0.5]), np.diag([1.02, 0.5]), tq=(0.3, -0.3))
    assert fold == [floquet.FOLD]
    v = floquet.flip_vector(np.array([[0.2, 0.0], [0.0, -1.0]]) + 1e-3)
    assert abs(abs(v[1]) - 1.0) < 1e-3


def _cli(*args):
    return run_cli("continue", "--model", "duffing", "--param", "gamma", *args)


def test_continue_switch_out_json_and_plot(tmp_path, assert_png):
    """`cfdyn continue --switch --out --json --plot` over gamma 0.20-0.289 (two period
    doublings inside): exit 0; the JSON nests the period-2 and period-4 branches under the
    period-1 one; the HDF5 file holds the same three branches, their multipliers and special
    points, and the provenance of campaigns."""
    out, png = tmp_path / "b.h5", tmp_path / "b.png"
    res = _cli("--start", "0.2", "--stop", "0.289", "--switch", "--out", out, "--plot", png,
               "--json")
    assert res.returncode == 0, res.stderr
    doc = json.loads(res.stdout)
    assert doc["period"] == 1 and doc["switched"][0]["period"] == 2
    assert doc["switched"][0]["switched"][0]["period"] == 4
    pd1 = doc["special_points"][0]
    assert pd1["type"] == "period-doubling"
    assert doc["switched"][0]["switched_from"]["parameter"] == pd1["parameter"]
    back = load_branches(out)
    tree = back.tree()
    assert [b.period for _, b in tree] == [1, 2, 4] and [p for p, _ in tree] == [-1, 0, 1]
    assert len(back) == len(doc["points"])
    np.testing.assert_allclose(
        [abs(m) for m in back.multipliers[3]], [m["abs"] for m in doc["points"][3]["multipliers"]],
        rtol=1e-12)
    assert tree[1][1].origin.parameter == pytest.approx(pd1["parameter"], abs=1e-15)
    with h5py.File(out) as f:
        a = f.attrs
        assert a["format"] == "cfdyn-branches" and a["parameter_name"] == "gamma"
        assert "continue" in a["command_line"] and a["git_commit"] and a["cfdyn_version"]
        assert json.loads(a["params"])["delta"] == 0.3
    assert_png(png, min_bytes=30_000)


def test_a_failing_cascade_keeps_and_draws_what_it_computed(tmp_path, assert_png):
    """Past the accumulation point (gamma 0.2922) the deepest switched branch runs into the
    chaotic band and Newton fails there: exit 1, one line saying which branch stopped, where
    and why, and the file and figure hold every branch computed up to then."""
    out, png = tmp_path / "f.h5", tmp_path / "f.png"
    res = _cli("--start", "0.2", "--stop", "0.3", "--switch", "--out", str(out), "--plot",
               str(png))
    lines = res.stderr.strip().splitlines()
    assert res.returncode == 1 and len(lines) == 1, res.stderr
    assert "stopped early" in lines[0] and "gamma = " in lines[0]
    tree = load_branches(out).tree()
    assert len(tree) >= 5 and any(b.failed for _, b in tree)
    assert all(len(b) for _, b in tree)
    assert_png(png, min_bytes=30_000)
    bad = _cli("--start", "0.2", "--stop", "0.3", "--out", str(tmp_path / "x.txt"))
    assert bad.returncode == 2 and "--out" in bad.stderr and len(bad.stderr.splitlines()) == 1


def test_continue_follow_draws_the_fold_curves(tmp_path, assert_png):
    """`cfdyn continue --follow zeta=0.02:0.1:3` on the light-damping sdof pair: both folds
    followed in zeta in the JSON (3 points each, the lower one rising towards the upper), and
    their figure beside the branch's."""
    png = tmp_path / "b.png"
    res = run_cli("continue", "--model", "sdof", "--set", "zeta=0.02", "--set", "kappa=",
                  "--set", "psi=", "--start", "0.35", "--stop", "0.9", "--follow",
                  "zeta=0.02:0.1:3", "--plot", png, "--json")
    assert res.returncode == 0, res.stderr
    curves = json.loads(res.stdout)["fold_curves"]
    assert len(curves) == 2 and all(len(c["points"]) == 3 for c in curves)
    lower, upper = ([p["omega_h"] for p in c["points"]] for c in curves)
    assert lower[0] < lower[1] < lower[2] < upper[2]
    assert upper[2] - lower[2] < upper[0] - lower[0]
    assert_png(png, min_bytes=30_000)
    assert_png(tmp_path / "b_folds.png", min_bytes=30_000)
