"""Grazing: exact extrema of delta/b over an orbit, grazing points on a continued branch
against the closed form of the linear response, and ``cfdyn limit --method grazing`` against
the sweep method."""

import re
import subprocess
import sys

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

import cfdyn
from cfdyn.orbits.grazing import REVERSE_GRAZING, SEPARATION_GRAZING

# the default gear by `cfdyn limit`, as the README prints them (10 digits)
README_LIMIT, README_SEPARATION = 0.4375314276, 0.3938572861


def _roots(f, lo, hi, n=4000):
    w = np.linspace(lo, hi, n)
    v = np.array([f(x) for x in w])
    return [brentq(f, w[i], w[i + 1], xtol=1e-14) for i in range(n - 1) if v[i] * v[i + 1] < 0]


def _grazings(branch, kind):
    return sorted(sp.parameter for sp in branch.special if sp.kind == kind)


def _dop853_extent(system, y=None, periods=2, rtol=1e-10):
    """``(min, max, end state)`` of delta/b over the last of ``periods`` forcing periods from
    ``y`` (default: rest), integrated here by scipy's DOP853 without cfdyn's integrators,
    shooting or extrema code: only the model's right-hand side and its delta/b (the equations,
    checked in tests/test_integrator.py: static deflection, action = reaction, torsional =
    sdof) are called, through a plain wrapper with the coefficients evaluated at each time
    asked.  The extrema are DOP853 events ``d(delta/b)/dtau = 0``.  The default gear contracts
    by 1e-4 or more a forcing period (max |mu| < 0.06), so one period from a neighbour's state,
    or three from rest, is on the orbit to 1e-12."""
    tab = np.empty((1, 3, system.table.shape[2]))
    dydt = np.empty(system.n_states)
    model, prm, T = system.model, system.prm, system.forcing_period

    def at(tau, y):
        tab[0, 0] = system.coefficients_at(tau)
        return np.ascontiguousarray(y)

    def f(tau, y):
        model.rhs(at(tau, y), tab, 0, 0, prm, dydt)
        return dydt.copy()

    def rate(tau, y):
        return model.observe(at(tau, y), tab, 0, 0, prm)[1]

    y = system.static_state.copy() if y is None else np.asarray(y, float)
    opts = dict(method="DOP853", rtol=rtol, atol=0.1 * rtol)
    for _ in range(periods - 1):
        y = solve_ivp(f, (0.0, T), y, **opts).y[:, -1]
    sol = solve_ivp(f, (0.0, T), y, events=rate, **opts)
    assert sol.status == 0 and len(sol.t_events[0]) >= 2
    d = [model.observe(at(t, z), tab, 0, 0, prm)[0]
         for t, z in zip(sol.t_events[0], sol.y_events[0], strict=True)]
    return min(d), max(d), sol.y[:, -1]


@pytest.mark.parametrize("case", ["force", "error"])
def test_separation_grazing_of_the_linear_sdof_equals_the_closed_form(case):
    """sdof gear pair, constant stiffness, in contact (delta/b > 1) the oscillator is linear:
    delta/b = 1 + F_m + A cos(...), with A = F_a / D (harmonic force) or e_r w^2 / D
    (transmission error), D = sqrt((1 - w^2)^2 + (2 zeta w)^2).  The teeth separate where
    A = F_m: both roots of that closed form equal the located separation grazings to 1e-7
    (2000 steps per mesh period; measured 1.4e-10), min delta/b falling through +1 at the
    first and rising at the second."""
    zeta, F_m = 0.05, 0.1
    if case == "force":
        F_a, e_r = 0.05, 0.0

        def amplitude(w):
            return F_a / np.hypot(1 - w * w, 2 * zeta * w)
    else:
        F_a, e_r = 0.0, 0.05

        def amplitude(w):
            return e_r * w * w / np.hypot(1 - w * w, 2 * zeta * w)
    exact = _roots(lambda w: amplitude(w) - F_m, 0.3, 1.6)
    assert len(exact) == 2
    m = cfdyn.model("sdof", zeta=zeta, F_m=F_m, F_a=F_a, e_r=e_r, kappa="", psi="")
    branch = cfdyn.continuation(m, "omega_h", 0.3, 1.6, steps_per_mesh=2000)
    found = [sp for sp in branch.special if sp.kind == SEPARATION_GRAZING]
    found.sort(key=lambda sp: sp.parameter)
    np.testing.assert_allclose([sp.parameter for sp in found], exact, atol=1e-7, rtol=0)
    assert [sp.slope for sp in found] == [-1.0, 1.0]
    for sp in found:
        assert abs(sp.min_delta - 1.0) < 1e-9 and sp.stable


def test_exact_minimum_is_below_every_step_sample_and_converges():
    """The minimum located inside its step is never above the smallest step-end sample, and it
    converges with the step: on the default gear at omega_h = 0.45 it moves by less than 1e-7
    from 1050 to 2100 steps per mesh period, where the sampled minimum moves by more."""
    from cfdyn.orbits.runs import orbit_extent

    m = cfdyn.model("bending-torsion")
    out = []
    for steps in (1050, 2100):
        o = cfdyn.periodic_orbit(m, omega_h=0.45, steps_per_mesh=steps)
        lo, hi, _ = orbit_extent(o.system, o.state, 1)
        from cfdyn.response import advance

        seg = advance(o.system, o.state.copy(), 0, o.system.steps_per_period, record=False)
        assert lo <= seg.delta_range[0] and hi >= seg.delta_range[1]
        out.append((lo, seg.delta_range[0]))
    assert abs(out[0][0] - out[1][0]) < 1e-7
    assert abs(out[0][1] - out[1][1]) > abs(out[0][0] - out[1][0])


@pytest.fixture(scope="module")
def default_limits(default_gear_limit, default_gear_sweep_limit):
    """The paper's gear's limits by grazing and by the sweep (the shared session fixtures)."""
    return default_gear_limit, default_gear_sweep_limit


def test_default_gear_grazing_limit_lies_in_the_sweep_bracket(default_limits):
    """The default gear: the reverse-contact limit and the separation onset by grazing each lie
    inside the bracket that the sweep method (bisection over brute-force sweeps, another
    algorithm) refines to 1e-3, up and down; the orbit is stable there (no hysteresis: up and
    down are the same point); and both equal the values the README prints (0.4375314276 and
    0.3938572861) within the reported uncertainty (measured: 4e-11, the README's rounding)."""
    grazing, sweep = default_limits
    for kind, readme in (("double-sided impact", README_LIMIT),
                         ("separation", README_SEPARATION)):
        for d in ("up", "down"):
            g, s = grazing.get(kind, d), sweep.get(kind, d)
            lo, hi = s.bracket
            assert hi - lo <= 1e-3 and lo <= g.omega_h <= hi, (kind, d, g.omega_h, s.bracket)
            assert abs(g.omega_h - readme) <= g.uncertainty, (kind, d, g.omega_h, readme)
    assert grazing.limit_up == grazing.limit_down
    sp = [p for p in grazing.branch.special if p.kind == REVERSE_GRAZING]
    assert len(sp) == 1 and sp[0].stable and abs(sp[0].min_delta + 1.0) < 1e-9


@pytest.mark.parametrize("kind,level", [("double-sided impact", -1.0), ("separation", 1.0)])
def test_reported_uncertainty_bounds_the_error_against_the_ode(default_limits, kind, level):
    """The reported value against the ODE itself, not the RK4 grid it was located on: the
    smallest delta/b of the orbit integrated by DOP853 here (rtol 1e-10; its min delta/b
    moves by 2e-10 from rtol 1e-10 to 1e-12) minus the level is positive at the lower end of
    the reported bracket ``omega_h -+ uncertainty`` and negative at the upper end (min delta/b
    falls through the level as omega_h rises at both boundaries), so the ODE's grazing lies
    within the reported uncertainty of the value, the discretisation included (the grid
    error, estimated on a grid twice as fine, is in it: issue 23).  Separation: min delta/b
    falls only 0.76 per unit omega_h there, so the grid's 3.6e-8 in min delta/b puts the ODE's
    grazing 4.8e-8 above the reported 0.3938572861, where the location tolerance alone (1e-8)
    did not reach; reverse contact: min delta/b falls about 240 per unit omega_h, and the
    grid's 4.9e-7 in min delta/b is 2.0e-9 in omega_h.  The bracket is also at most 10 times
    the error's size (plus the location tolerance): an error bar, not a blanket."""
    grazing, _ = default_limits
    g = grazing.get(kind, "up")
    lo, hi = g.bracket
    assert lo <= g.omega_h <= hi and hi - lo <= 2 * g.uncertainty + 1e-15
    m = cfdyn.model("bending-torsion")
    below, _, y = _dop853_extent(m.at(lo), periods=4)  # from rest
    above, _, _ = _dop853_extent(m.at(hi), y, periods=2)
    ode = lo + (below - level) / (below - above) * (hi - lo)  # the secant's root, for the message
    assert below - level > 0 > above - level, (kind, g.omega_h, g.uncertainty, below - level,
                                               above - level, f"ODE grazing near {ode:.10f}")
    assert g.uncertainty <= 10 * abs(ode - g.omega_h) + 1e-8, (g.uncertainty, ode - g.omega_h)


def test_reported_uncertainty_bounds_the_error_against_the_closed_form():
    """The linear sdof pair (harmonic force, constant stiffness, zeta 0.05): the separation
    onset that `cfdyn.limit` reports on the default grid (150 steps a mesh period) lies within
    its reported uncertainty of the lower root of the closed form ``F_a / D(w) = F_m`` (the
    first test above), 2.8e-7 below it; the grid error estimated on 300 steps is within 2 %
    of that error (measured 2.75e-7), and the uncertainty at most 10 times it."""
    zeta, F_m, F_a = 0.05, 0.1, 0.05
    exact = _roots(lambda w: F_a / np.hypot(1 - w * w, 2 * zeta * w) - F_m, 0.55, 0.85)[0]
    m = cfdyn.model("sdof", zeta=zeta, F_m=F_m, F_a=F_a, e_r=0.0, kappa="", psi="")
    b = cfdyn.limit(m, omega_range=(0.55, 0.85)).get("separation", "up")
    assert abs(b.omega_h - exact) <= b.uncertainty, (b.omega_h, exact, b.uncertainty)
    assert abs(b.grid_error - abs(b.omega_h - exact)) <= 0.02 * abs(b.omega_h - exact)
    assert b.uncertainty <= 10 * abs(b.omega_h - exact)


def test_face_gear_separation_where_newton_is_slow_at_the_grazing_is_found():
    """The face gear (k = 0) separates near omega_h 1.058 on a weakly contracting orbit
    (max |mu| 0.8), where Newton converges only linearly at the grazing orbit (rate 1/2:
    the map's derivative jumps with the contact pattern).  A crossing of the level was once
    dropped there because one trial of its location did not converge; now the separation
    onset by grazing is found and lies inside the sweep method's 1e-3 bracket."""
    m = cfdyn.model("bending-torsion", k=0.0)
    grazing, sweep = cfdyn.limit(m), cfdyn.limit(m, method="sweep")
    for d in ("up", "down"):
        g, s = grazing.get("separation", d), sweep.get("separation", d)
        assert g.omega_h is not None and s.bracket is not None
        assert s.bracket[0] <= g.omega_h <= s.bracket[1], (d, g.omega_h, s.bracket)
    assert grazing.limit_up is None and sweep.limit_up is None


def test_an_orbit_unstable_before_it_grazes_is_not_reported_as_the_limit():
    """sdof, zeta 0.1, F_m 0.1, e_r 0.5, constant stiffness, over 0.3-1.0: the period-1 orbit
    period-doubles, and the period-2 orbit folds, before reverse contact.  The grazing of
    neither is reported as the limit: the up sweep jumps at the period-2 fold onto no
    continued orbit, the result says so, and the rest of the range is swept; the limit is the
    sweep method's, within the two uncertainties (test_bands checks every band)."""
    m = cfdyn.model("sdof", zeta=0.1, F_m=0.1, e_r=0.5, kappa="", psi="")
    grazing = cfdyn.limit(m, omega_range=(0.3, 1.0), method="grazing")
    sweep = cfdyn.limit(m, omega_range=(0.3, 1.0), method="sweep")
    grazings = [sp for _, b in grazing.branch.tree() for sp in b.special
                if sp.kind == REVERSE_GRAZING]
    assert grazings and not any(sp.stable for sp in grazings)
    # reporting one of them would be wrong by more than the sweep's own accuracy (measured:
    # the unstable period-2 orbit grazes at 0.6640, the sweep's bracket is 0.6569-0.6575)
    lo, hi = sweep.get("double-sided impact", "up").bracket
    assert all(sp.parameter < lo - (hi - lo) or sp.parameter > hi + (hi - lo)
               for sp in grazings), ([sp.parameter for sp in grazings], lo, hi)
    g, s = grazing.get("double-sided impact", "up"), sweep.get("double-sided impact", "up")
    assert abs(g.omega_h - s.omega_h) <= g.uncertainty + s.uncertainty
    assert grazing.paths["up"].swept[0].cause == "fold"
    assert any("fold" in m and "no continued orbit" in m for m in grazing.messages)
    assert grazing.get("separation", "up").omega_h == pytest.approx(
        sweep.get("separation", "up").omega_h, abs=sweep.get("separation", "up").uncertainty)


def test_limit_command_is_grazing_by_default(tmp_path, assert_png):
    """`cfdyn limit --plot` (grazing, the default): exit 0, the limit and the separation onset
    to 10 digits, each within its printed uncertainty (its grid error printed beside it) of
    the README's value, with the
    README's rpm, the branch drawn with the grazing points; --method nonsense, and --out
    without --over (it stores a chart), are refused in one line with exit 2."""
    png = tmp_path / "g.png"
    res = subprocess.run([sys.executable, "-m", "cfdyn.cli", "limit", "--plot", str(png)],
                         capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    for kind, readme, rpm in (("double-sided impact", README_LIMIT, "12,904"),
                              ("separation", README_SEPARATION, "11,616")):
        found = re.search(rf"{kind} onset, sweep up: omega_h = ([0-9.]+) \+- ([0-9.e+-]+) "
                          rf"\(grid error [0-9.e+-]+\) = ([0-9,]+) rpm", res.stdout)
        assert found, res.stdout
        w, u = float(found[1]), float(found[2])
        assert len(found[1]) == 12 and abs(w - readme) <= u, (found[0], readme)
        assert found[3] == rpm, found[0]
    assert_png(png, min_bytes=30_000)
    for extra, word in ((["--method", "nonsense"], "--method"),
                        (["--out", str(tmp_path / "x.h5")], "--out"),
                        (["--cluster", "local"], "--cluster")):
        bad = subprocess.run([sys.executable, "-m", "cfdyn.cli", "limit", *extra],
                             capture_output=True, text=True, timeout=600)
        assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1, bad.stderr
        assert word in bad.stderr


def test_limit_curves_command_ends_at_the_geometry_edge(tmp_path, assert_png):
    """`cfdyn limit --method grazing --over k=0.1:0.2:3 --over n1=2 --json`: the n1 = 2 curve
    ends where its geometry turns invalid (the pressure angle leaves (0, 90) deg between
    k = 0.15 and 0.2), at a located edge value, and names the invalid value; the curve falls
    with k."""
    import json

    png = tmp_path / "c.png"
    res = subprocess.run([sys.executable, "-m", "cfdyn.cli", "limit", "--method", "grazing",
                          "--over", "k=0.1:0.2:3", "--over", "n1=2", "--plot", str(png),
                          "--json"], capture_output=True, text=True, timeout=900)
    assert res.returncode == 0, res.stderr
    curve = json.loads(res.stdout)["curves"][0]
    ks = [p["k"] for p in curve["points"]]
    assert np.allclose(ks[:2], [0.1, 0.15]) and 0.16 < ks[2] < 0.2, ks
    assert np.allclose([g["k"] for g in curve["gaps"]], [0.2])
    assert "geometry" in curve["gaps"][0]["why"]
    w = [p["omega_h"] for p in curve["points"]]
    assert w[0] > w[1] > w[2]
    assert_png(png, min_bytes=20_000)


def test_map_grazing_draws_the_exact_curves_inside_the_sampled_boundary(tmp_path, assert_png):
    """`cfdyn map --grazing`: the exact reverse-contact curve over k lies, at every sampled k,
    between the last grid point of the up sweep without double-sided impact and the first one
    with it (the boundary the sampled map shows)."""
    from cfdyn.orbits.limit_curve import grazing_curve

    out, png = tmp_path / "m.h5", tmp_path / "m.png"
    res = subprocess.run([sys.executable, "-m", "cfdyn.cli", "map", "--x",
                          "omega_h=0.30:0.50:11", "--y", "k=0.1,0.15", "--grazing", "--out",
                          str(out), "--plot", str(png), "-q"], capture_output=True, text=True,
                         timeout=900)
    assert res.returncode == 0, res.stderr
    assert_png(png, min_bytes=30_000)
    camp = cfdyn.open_campaign(out)
    curve = grazing_curve(cfdyn.model("bending-torsion"), "k", 0.1, 0.15,
                          omega_range=(0.3, 0.5), points=2)
    for b, br in enumerate(camp.branches):
        k = float(camp.axis2[br["index2"]])
        w = curve.omega_h[curve.values.index(k)] if k in curve.values else None
        first = int(np.argmax(camp["regime"][b] == 2))
        assert w is not None and camp.axis[first - 1] < w <= camp.axis[first], (k, w)


def test_stored_grazing_chart_equals_the_closed_form_per_point(tmp_path):
    """`cfdyn limit --over zeta=... --out F.h5` with the grazing method: a campaign whose every
    point is its own grazing search (resumable, on any executor).  On the linear sdof pair
    (constant stiffness, harmonic force) each point's separation onset is the lower root of
    ``F_a / sqrt((1 - w^2)^2 + (2 zeta w)^2) = F_m`` at its zeta, to 1e-6 on the default grid,
    and the file says which method made it."""
    import json

    F_m, F_a = 0.1, 0.05
    out = tmp_path / "c.h5"
    res = subprocess.run([sys.executable, "-m", "cfdyn.cli", "limit", "--model", "sdof",
                          "--set", f"F_m={F_m}", "--set", f"F_a={F_a}", "--set", "e_r=0",
                          "--set", "kappa=", "--set", "psi=", "--over", "zeta=0.05,0.08",
                          "--range", "0.55", "0.85", "--out", str(out), "--workers", "1",
                          "--json"], capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    rows = json.loads(res.stdout)["rows"]
    for row in rows:
        zeta = row["zeta"]
        exact = _roots(lambda w, z=zeta: F_a / np.hypot(1 - w * w, 2 * z * w) - F_m, 0.55,
                       0.85)
        assert abs(row["separation_up"] - exact[0]) < 1e-6, (zeta, row, exact)
    camp = cfdyn.open_campaign(out)
    assert camp.spec.limit_method == "grazing" and camp.spec.limit_tol == 1e-8


def test_no_grazing_in_the_range_says_so_with_the_extent_at_both_ends():
    """`cfdyn limit --range 0.1 0.3` (the default gear stays in contact there): exit 0, a
    message naming the range and min and max of delta/b at both ends, each equal to the
    extent of the steady response integrated here by DOP853 from rest (no cfdyn shooting or
    extrema code), to the 4 digits printed: half a unit of the 4th digit plus 1e-4 for the
    walk's coarse grid (a step of up to 0.24 in tau; measured 2e-5 off at omega_h = 0.3),
    and the teeth stay in drive contact there (1 < min <= max)."""
    import json

    res = subprocess.run([sys.executable, "-m", "cfdyn.cli", "limit", "--range", "0.1", "0.3",
                          "--json"], capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert out["limit_omega_h_up"] is None
    msg = next(m for m in out["messages"] if "no reverse contact" in m)
    assert "[0.1, 0.3]" in msg and "omega_h = 0.1;" in msg and msg.endswith("omega_h = 0.3")
    m = cfdyn.model("bending-torsion")
    for w, periods in ((0.1, 2), (0.3, 3)):  # contraction < 1e-9 and 1e-8 a forcing period
        found = re.search(rf"between ([0-9.]+) and ([0-9.]+) at omega_h = {w:g}(;|$)", msg)
        assert found, (w, msg)
        lo, hi, _ = _dop853_extent(m.at(w), periods=periods, rtol=1e-8)
        assert 1.0 < lo < hi, (w, lo, hi)
        for printed, ode in ((found[1], lo), (found[2], hi)):
            assert abs(float(printed) - ode) <= 5e-4 + 1e-4, (w, msg, lo, hi)


def test_walk_on_a_coarse_grid_then_the_default_grid_gives_the_grazing_orbit():
    """The limit is walked on a grid 4 times coarser and each boundary solved again on the
    default grid of its frequency: there the orbit shot afresh (periodic_orbit at that grid,
    from its own settled start; this is the discrete model, the ODE is checked above) has
    min delta/b = -1 (reverse contact) and +1 (separation) to 1e-8, it crosses the level
    between -1e-6 and +1e-6 in omega_h, and the value differs from the walk done on the
    default grids (the previous method) by less than 1e-7 (their grids differ)."""
    from cfdyn.models.base import default_steps_per_mesh
    from cfdyn.orbits.grazing_limits import grazing_limits

    m = cfdyn.model("bending-torsion")
    two_grid = grazing_limits(m)
    fine = grazing_limits(m, walk_grid_scale=1.0)
    assert two_grid.branch.steps_per_mesh[0] < fine.branch.steps_per_mesh[0] / 3
    for kind, level in (("double-sided impact", -1.0), ("separation", 1.0)):
        w = two_grid.get(kind, "up").omega_h
        assert abs(w - fine.get(kind, "up").omega_h) < 1e-7
        steps = default_steps_per_mesh(w)
        lows = [cfdyn.periodic_orbit(m, omega_h=x, steps_per_mesh=steps).min_delta - level
                for x in (w - 1e-6, w, w + 1e-6)]
        assert abs(lows[1]) < 1e-8 and lows[0] > 0 > lows[2], (kind, lows)


def test_a_bifurcation_near_the_grazing_sends_the_walk_to_the_default_grid():
    """The safety rule of the two-grid walk: a fold, period doubling or Neimark-Sacker point
    of the branch (or of one switched from it) within the margin of the boundary."""
    from cfdyn.orbits.branch import Branch, SpecialPoint
    from cfdyn.orbits.floquet import FOLD, PERIOD_DOUBLING
    from cfdyn.orbits.grazing_limits import _near_bifurcation

    b = Branch("sdof", "omega_h", 1)
    b.special.append(SpecialPoint(FOLD, 0.5, np.array([1.0]), np.zeros(2)))
    b.special.append(SpecialPoint(REVERSE_GRAZING, 0.49, np.array([0.5]), np.zeros(2)))
    child = Branch("sdof", "omega_h", 2)
    child.special.append(SpecialPoint(PERIOD_DOUBLING, 0.7, np.array([-1.0]), np.zeros(2)))
    b.switched.append(child)
    assert _near_bifurcation(b, 0.5005, 1e-3) and _near_bifurcation(b, 0.6995, 1e-3)
    assert not _near_bifurcation(b, 0.49, 1e-3) and not _near_bifurcation(b, 0.6, 1e-3)


def test_the_default_grid_solve_follows_the_period_of_the_orbit():
    """The second solve of a boundary found on a switched (period-2n) branch is done for an
    orbit of that period: a period-1 grazing orbit is also a period-2 orbit, and solved as one
    it gives the same grazing point, with the squared multipliers."""
    from cfdyn.orbits.curve_family import polished_grazing
    from cfdyn.orbits.grazing_limits import grazing_limits

    m = cfdyn.model("bending-torsion")
    walk = grazing_limits(m).branch
    sp = next(p for p in walk.special if p.kind == REVERSE_GRAZING)
    one, two = polished_grazing(m, sp, -1.0, 1), polished_grazing(m, sp, -1.0, 2)
    assert abs(one.parameter - two.parameter) < 1e-9 and abs(one.min_delta + 1.0) < 1e-9
    np.testing.assert_allclose(np.sort(np.abs(two.multipliers)),
                               np.sort(np.abs(one.multipliers) ** 2), atol=1e-9)
    assert one.steps_per_mesh == two.steps_per_mesh > walk.steps_per_mesh[0] // 4


def test_a_boundary_that_moves_on_the_default_grid_sends_the_walk_there(monkeypatch):
    """End to end: with the allowed move set to zero, every boundary found on the walk grid
    'moves' in its second solve, and the limit is the walk on the default grids, value for
    value (the method before the two grids)."""
    import cfdyn.orbits.grazing_limits as grazing

    m = cfdyn.model("bending-torsion")
    fine = grazing.grazing_limits(m, omega_range=(0.35, 0.5), walk_grid_scale=1.0)
    monkeypatch.setattr(grazing, "POLISH_MOVE", 0.0)
    redone = grazing.grazing_limits(m, omega_range=(0.35, 0.5))
    assert redone.branch.steps_per_mesh == fine.branch.steps_per_mesh
    for kind in ("double-sided impact", "separation"):
        for d in ("up", "down"):
            assert redone.get(kind, d).omega_h == fine.get(kind, d).omega_h is not None


def test_limit_hands_its_transient_and_record_to_the_grazing_method(monkeypatch):
    """`cfdyn.limit(..., transient=, record=)` (and `cfdyn limit --transient`) reach the
    grazing method, the default: its walk settles that many periods from rest and its sweep
    fallback uses both, as a limit-chart point of the same spec does."""
    from cfdyn.orbits import grazing_limits as grazing

    seen = {}

    def spy(instance, omega_range, **options):
        seen.update(options)
        return "walked"

    monkeypatch.setattr(grazing, "grazing_limits", spy)
    assert cfdyn.limit(cfdyn.model("bending-torsion"), transient=77, record=33) == "walked"
    assert seen["transient"] == 77 and seen["record"] == 33
