"""Grid errors and uncertainties of every located value (issue 23, item 3): continuation's
special points, limit curve points, and the accuracy option, each against a reference the
test computes (the closed form of the linear sdof branch, or the same point solved on a grid
four times finer)."""

import numpy as np
import pytest
from scipy.optimize import brentq

import cfdyn
from cfdyn.models.base import default_steps_per_mesh
from cfdyn.orbits.branch import load_branches, save_branches
from cfdyn.orbits.curve_family import special_point_on_grid
from cfdyn.orbits.floquet import FOLD
from cfdyn.orbits.grazing import SEPARATION_GRAZING

ISSUE = dict(zeta=0.05, F_m=0.12, F_a=0.028, kappa="", psi="", e_r=0.0)


def _roots(zeta, F_m, F_a, lo, hi):
    """F_a / D(w) = F_m, D = sqrt((1 - w^2)^2 + (2 zeta w)^2): the linear in-contact
    branch's separation grazings (delta/b = 1 + F_m - F_a / D at its minimum)."""
    def f(w):
        return F_a / np.hypot(1 - w * w, 2 * zeta * w) - F_m
    w = np.linspace(lo, hi, 4001)
    v = f(w)
    return [brentq(f, w[i], w[i + 1], xtol=1e-14) for i in range(w.size - 1)
            if v[i] * v[i + 1] < 0]


@pytest.fixture(scope="module")
def issue_branch():
    m = cfdyn.model("sdof", **ISSUE)
    return m, cfdyn.continuation(m, "omega_h", 0.5, 1.5)


def test_continuation_special_points_carry_error_bars_that_hold(issue_branch):
    """`cfdyn.continuation` on the issue-23 sdof case: each separation grazing within its
    uncertainty of the closed form, the uncertainty at most 10 times the error plus the
    location tolerance (measured errors 2.2e-7 and 1.07e-6, grid errors 1.9e-7 and 9.4e-7);
    each fold within its uncertainty of the fold solved on a grid four times finer."""
    m, b = issue_branch
    exact = _roots(ISSUE["zeta"], ISSUE["F_m"], ISSUE["F_a"], 0.5, 1.5)
    grazings = sorted((sp for sp in b.special if sp.kind == SEPARATION_GRAZING),
                      key=lambda sp: sp.parameter)
    assert len(grazings) == 2
    for sp, w in zip(grazings, exact, strict=True):
        err = abs(sp.parameter - w)
        assert sp.grid_error is not None and err <= sp.uncertainty <= 10 * err + 1e-8, \
            (sp.parameter, w, sp.grid_error, sp.uncertainty)
    folds = [sp for sp in b.special if sp.kind == FOLD]
    assert len(folds) == 2
    for sp in folds:
        fine = special_point_on_grid(m, sp, 1, 4 * sp.steps_per_mesh)
        assert abs(sp.parameter - fine.parameter) <= sp.uncertainty, (sp, fine.parameter)


def test_limit_and_continue_agree_within_their_uncertainties(issue_branch):
    """The same grazings and fold by `cfdyn.limit` (each on the default grid of its
    frequency) and by `cfdyn.continuation` (on the grid of its block): within the sum of
    their uncertainties (measured 8.1e-7 apart at the lower grazing, limit's uncertainty
    2.1e-6, continue's 3.9e-7)."""
    m, b = issue_branch
    res = cfdyn.limit(m, omega_range=(0.5, 1.5))
    for band in res.bands:
        for end in (band.enter, band.leave):
            sp = min(b.special, key=lambda sp: abs(sp.parameter - end.omega_h))
            assert abs(sp.parameter - end.omega_h) <= sp.uncertainty + end.uncertainty, \
                (end, sp)


def test_special_point_errors_are_stored_and_labelled(issue_branch, tmp_path):
    """The grid errors and uncertainties go to the branch file and back (NaN for none), and
    to `to_xarray()` with their long names and the parameter's unit."""
    _, b = issue_branch
    path = tmp_path / "b.h5"
    save_branches(path, b, {}, None)
    back = load_branches(path)
    assert [sp.grid_error for sp in back.special] == [sp.grid_error for sp in b.special]
    assert [sp.uncertainty for sp in back.special] == [sp.uncertainty for sp in b.special]
    ds = b.to_xarray()
    np.testing.assert_array_equal(ds["special_grid_error"].values,
                                  [sp.grid_error for sp in b.special])
    assert "Richardson" in ds["special_grid_error"].attrs["long_name"]
    assert ds["special_uncertainty"].attrs["units"] == ds["parameter"].attrs["units"]


def test_the_accuracy_option_brings_the_grid_error_below_its_target():
    """`cfdyn.limit(..., accuracy=1e-8)` on the linear sdof pair (zeta 0.05, F_m 0.1, F_a
    0.05): the separation onset's grid error is below 1e-8 and the value within its
    uncertainty of the closed form (on the default grid the error is 2.8e-7); the same with
    `cfdyn.continuation(..., accuracy=1e-8)` up to the fold at 0.748 past it."""
    zeta, F_m, F_a = 0.05, 0.1, 0.05
    exact = _roots(zeta, F_m, F_a, 0.55, 0.85)
    m = cfdyn.model("sdof", zeta=zeta, F_m=F_m, F_a=F_a, e_r=0.0, kappa="", psi="")
    b = cfdyn.limit(m, omega_range=(0.55, 0.85), accuracy=1e-8).get("separation", "up")
    assert b.grid_error <= 1e-8 and abs(b.omega_h - exact[0]) <= b.uncertainty, \
        (b.omega_h, exact[0], b.grid_error)
    assert abs(b.omega_h - exact[0]) < 0.1 * 2.8e-7
    branch = cfdyn.continuation(m, "omega_h", 0.55, 0.74, accuracy=1e-8)
    (sp,) = [sp for sp in branch.special if sp.kind == SEPARATION_GRAZING]
    assert sp.grid_error <= 1e-8 and abs(sp.parameter - exact[0]) <= sp.uncertainty, \
        (sp, exact)


def test_limit_curve_points_carry_error_bars_that_hold():
    """`cfdyn.limit_curves` over k on the paper's gear: every point has a grid error; the
    point at k = 0.1 equals `cfdyn.limit`'s reverse-contact limit within the two
    uncertainties, and each point lies within its uncertainty of the same grazing solved on a
    grid four times finer than the curve's."""
    from cfdyn.orbits.curve_family import CurveFamily, grazing_condition, solve_on_curve

    m = cfdyn.model("bending-torsion")
    ((_, curve),) = cfdyn.limit_curves(m, "k", 0.05, 0.15, points=3)
    assert all(e is not None for e in curve.grid_error)
    limit = cfdyn.limit(m, omega_range=(0.35, 0.5)).get("double-sided impact", "up")
    i = curve.values.index(0.1)
    assert abs(curve.omega_h[i] - limit.omega_h) <= curve.uncertainty[i] + limit.uncertainty
    steps = 4 * default_steps_per_mesh(curve.omega_h[0] / 1.5)
    fine = CurveFamily(m, "k", steps, grazing_condition(-1.0))
    for q, y, w, u in zip(curve.values, curve.states, curve.omega_h, curve.uncertainty,
                          strict=True):
        ref = solve_on_curve(fine, y.copy(), w, q, 1e-10)[1]
        assert abs(w - ref) <= u, (q, w, ref, u)


def test_refinement_stops_at_sixteen_times_and_keeps_a_known_error():
    """``grid_error.refined`` on a point whose value on n steps is 1 + 1/n^4 (RK4's
    order): the Richardson estimate equals the true error to rounding; with an unreachable
    target the point reported is 16 times finer than the start, its error the estimate
    against 32 times; where a finer solve fails, the last point whose error is known is
    reported with that error."""
    from types import SimpleNamespace

    from cfdyn.orbits.grid_error import refined

    def point(n):
        return SimpleNamespace(parameter=1.0 + 1.0 / n ** 4, steps=n)

    p, err = refined(point, point(10), 10)
    assert p.steps == 10 and err == pytest.approx(1e-4, rel=1e-9)
    p, err = refined(point, point(10), 10, target=1e-300)
    assert p.steps == 160 and err == pytest.approx(1.0 / 160 ** 4, rel=1e-9)

    def failing(n):
        return None if n >= 40 else point(n)

    p, err = refined(failing, point(10), 10, target=1e-300)
    assert p.steps == 10 and err == pytest.approx(1e-4, rel=1e-9)
