"""Periodic orbits by shooting (cfdyn/orbits/shooting.py), checked against closed forms,
Liouville's formula and an independent scipy DOP853 flow map."""

import itertools

import numpy as np
import pytest
from scipy.integrate import simpson

import cfdyn
from cfdyn.integrate.reference import solve_reference_piecewise
from cfdyn.models import REGISTRY
from cfdyn.orbits.runs import transition_matrix
from cfdyn.orbits.shooting import periodic_orbit


@pytest.mark.parametrize("name,values", [
    ("sdof", {"F_m": 5.0, "F_a": 0.5, "e_r": 0.0, "kappa": "", "psi": "", "zeta": 0.05}),
    ("mathieu", {"eps": 0.0, "zeta": 0.05}),
])
def test_linear_damped_oscillator_multipliers_closed_form(name, values):
    """In permanent contact with constant stiffness (sdof: delta stays near 6 > 1) and for the
    Mathieu equation with eps = 0, the system is x'' + 2 zeta x' + x = forcing, so the Floquet
    multipliers are exp((-zeta +- i sqrt(1 - zeta^2)) T) exactly.  RK4 at 1024 steps a period
    (h = 0.0077) is within 1e-8 (its amplification error is about (h omega)^5 / 120 a step)."""
    w = 0.8
    s = cfdyn.model(name, **values).at(w, steps_per_mesh=1024)
    orbit = periodic_orbit(s)
    zeta, T = 0.05, 2 * np.pi / w
    lam = -zeta + 1j * np.sqrt(1 - zeta**2)
    expected = np.array([np.exp(lam * T), np.exp(np.conj(lam) * T)])
    got = np.sort_complex(orbit.multipliers)
    np.testing.assert_allclose(got, np.sort_complex(expected), atol=1e-8)
    assert orbit.stable and orbit.residual <= 1e-10 * s.scale
    if name == "sdof":
        assert orbit.min_delta > 1.0 and orbit.regime == "no impact"


def _log_det_and_trace_integral(s, y0, pieces):
    """sum of log|det Phi| over ``pieces`` equal parts of one forcing period (a 10 x 10
    monodromy of a strongly damped gear has det ~ 1e-128: one determinant would be rounding),
    and the integral of the closed-form trace over the period (Simpson, 20001 points)."""
    steps = s.steps_per_period // pieces
    y = np.asarray(y0, float)
    log_det = 0.0
    for k in range(pieces):
        y, phi = transition_matrix(s, y, k * steps, steps)
        log_det += np.linalg.slogdet(phi)[1]
    taus = np.linspace(0.0, s.forcing_period, 20001)
    tr = np.array([s.model.trace(s, None, t) for t in taus])
    return log_det, simpson(tr, x=taus)


@pytest.mark.parametrize("name", list(REGISTRY))
def test_liouville_determinant_of_the_transition_matrix(name):
    """Liouville: det Phi(T) = exp(integral of tr J) for the state transition matrix of every
    model over one forcing period, from a start that crosses the contact regimes.  The RK4
    error of log det falls as h^4 (measured ratio 14-18 for a halved step: order 4), and at
    16 times the default steps it is below 1e-9 (relative to the integral, at least 1)."""
    m = REGISTRY[name]
    base = cfdyn.model(name).at(None)
    pieces = base.mesh_per_period if m.gear_geometry else 1
    errors = []
    for factor in (4, 8, 16):
        s = cfdyn.model(name).at(None, steps_per_mesh=factor * base.steps_per_mesh)
        log_det, integral = _log_det_and_trace_integral(s, s.static_state + 0.3, pieces)
        errors.append(abs(log_det - integral) / max(1.0, abs(integral)))
    assert errors[-1] < 1e-9, errors
    assert (errors[0] / errors[1] > 10 and errors[1] / errors[2] > 10) or errors[-1] < 1e-13, \
        errors


def _dop853_flow_jacobian(s, y, h):
    """Central differences of the DOP853 flow map over one forcing period (rtol 1e-12,
    restarted at every kink): a monodromy matrix independent of RK4 and of the jvp."""
    n = s.n_states
    T = s.forcing_period
    M = np.empty((n, n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = h
        _, yp = solve_reference_piecewise(s, y + e, T, [T])
        _, ym = solve_reference_piecewise(s, y - e, T, [T])
        M[:, j] = (yp[:, -1] - ym[:, -1]) / (2 * h)
    return M


def test_multipliers_agree_with_a_dop853_flow_map_through_impacts():
    """The sdof gear pair at omega_h = 0.8 (impacts every period): the multipliers of the
    shooting monodromy equal those of central differences (h = 1e-5) of the DOP853 flow map
    to 1e-6 (the FD error is O(h^2) between kinks and the kink restarts add about 1e-9)."""
    s = cfdyn.model("sdof", zeta=0.05).at(0.8, steps_per_mesh=512)
    orbit = periodic_orbit(s)
    assert orbit.regime != "no impact"
    ref = np.sort_complex(np.linalg.eigvals(_dop853_flow_jacobian(s, orbit.state, 1e-5)))
    np.testing.assert_allclose(np.sort_complex(orbit.multipliers), ref, atol=1e-6)


def test_default_gear_orbit_with_back_contact_agrees_with_dop853():
    """The paper's gear at omega_h = 0.45 (double-sided impact): the orbit closes to 1e-10,
    its multipliers agree with those of a DOP853 flow map to 1e-6 (they are about 1e-4: the
    gear is strongly damped over its 18-mesh-period forcing period), and it is stable."""
    s = cfdyn.model("bending-torsion").at(0.45)
    orbit = periodic_orbit(s)
    assert orbit.regime == "double-sided impact" and orbit.min_delta < -1
    assert orbit.residual <= 1e-10 * s.scale and orbit.stable
    ref = np.linalg.eigvals(_dop853_flow_jacobian(s, orbit.state, 1e-6))
    assert np.max(np.abs(ref)) == pytest.approx(orbit.spectral_radius, abs=1e-6)
    np.testing.assert_allclose(np.sort(np.abs(orbit.multipliers))[-4:],
                               np.sort(np.abs(ref))[-4:], atol=1e-6)


def test_newton_converges_quadratically_from_a_perturbed_start():
    """From the orbit's state perturbed by 0.05 in delta/b, damped Newton returns to the same
    orbit; the residual falls at least quadratically once close (r_{k+1} <= 10 r_k^2)."""
    s = cfdyn.model("sdof", zeta=0.05).at(0.8)
    orbit = periodic_orbit(s)
    start = orbit.state + np.array([0.05, -0.02])
    again = periodic_orbit(s, y0=start)
    np.testing.assert_allclose(again.state, orbit.state, atol=1e-9)
    h = again.history
    assert len(h) >= 3 and h[-1] <= 1e-10 * s.scale
    for a, b in itertools.pairwise(h[1:]):
        if a < 1e-3:
            assert b <= 10 * a * a + 1e-13, h


def test_autonomous_model_is_refused_in_one_line():
    """Lorenz has no forcing period: a periodic orbit of its stroboscopic map is refused."""
    with pytest.raises(cfdyn.ParameterError, match="autonomous"):
        periodic_orbit(cfdyn.model("lorenz").at(None))


def test_orbit_command_json_plot_and_refusals(tmp_path, assert_png):
    """`cfdyn orbit`: the JSON holds the multipliers, stability, extent and regime of the
    default gear's orbit at omega_h = 0.45 (back contact) and the figure is written; a model
    without a forcing period and --period 0 are refused in one line with exit 2."""
    import json
    import subprocess
    import sys

    def run(*args):
        return subprocess.run([sys.executable, "-m", "cfdyn.cli", "orbit", *args],
                              capture_output=True, text=True, timeout=600)

    png = tmp_path / "o.png"
    res = run("--omega-h", "0.45", "--json", "--plot", str(png))
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert out["stable"] is True and out["contact_regime"] == "double-sided impact"
    assert len(out["multipliers"]) == 10 and out["residual"] < 1e-9
    assert out["min_delta_over_b"] < -1 < 1 < out["max_delta_over_b"]
    assert_png(png, min_bytes=50_000)
    for args, word in ((("--model", "lorenz"), "autonomous"), (("--period", "0"), "--period")):
        res = run(*args)
        lines = res.stderr.strip().splitlines()
        assert res.returncode == 2 and len(lines) == 1 and word in lines[0], res.stderr


def test_an_orbit_from_its_neighbour_costs_a_few_forcing_periods():
    """Started from the orbit at a neighbouring omega_h (the continuation use), shooting
    converges quadratically in 2 Newton iterations (measured residuals 6.8e-3, 1.3e-5,
    3.5e-11): each iteration is one forcing period with the tangent (the line search's trial
    at full step is the next iterate's run, ``orbits.newton``), and the extent of delta/b one
    more unless the run expected to be the last gave it: n + 1 or n + 2 forcing periods in all
    (measured 4, against 6 before the one corrector and the 203 of the settled start).  The
    margin is one iteration more (at most 3): the last residual falls as the 4th power of the
    first, so a start 2-3 times farther would need a third iteration, and only one some 30
    times farther a fourth.  Each residual is at most the square of the one before (measured
    0.29 and 0.20 times it)."""
    m = cfdyn.model("sdof", zeta=0.05)
    first = cfdyn.periodic_orbit(m, omega_h=0.80)
    nxt = cfdyn.periodic_orbit(m, omega_h=0.81, y0=first)
    h = nxt.history
    assert nxt.residual <= 1e-10 * nxt.system.scale
    assert len(h) == nxt.iterations + 1 and 1 <= nxt.iterations <= 3, h
    assert nxt.iterations + 1 <= nxt.forcing_periods <= nxt.iterations + 2, (
        nxt.forcing_periods, h)
    assert all(b <= a * a for a, b in itertools.pairwise(h)), h
    assert 20 * nxt.forcing_periods < first.forcing_periods


def test_light_damping_sdof_folds_match_the_jumps_of_up_and_down_sweeps(tmp_path):
    """The sdof gear pair with light damping (zeta 0.02, F_m 0.1, e_r 0.1, constant
    stiffness) has a hysteresis loop: the up sweep jumps at one fold, the down sweep at the
    other.  Continuation over 0.40-0.80 goes around both folds (stable, unstable, stable) and
    each located fold lies inside the grid interval where the brute-force sweep jumps; at a
    located fold the largest multiplier is 1 to 1e-9."""
    from cfdyn.orbits.continuation import FOLD, continuation

    m = cfdyn.model("sdof", zeta=0.02, e_r=0.1, F_m=0.1, kappa="", psi="")
    grid = np.round(np.arange(0.40, 0.8001, 0.01), 10)
    sweep = cfdyn.sweep(m, "omega_h", grid, out=tmp_path / "s.h5", transient=300, record=20,
                        workers=1)
    jumps = {}
    for b, br in enumerate(sweep.branches):
        d = np.abs(np.diff(sweep["max_delta"][b]))
        i = int(np.argmax(d))
        assert d[i] > 0.1, br  # a real jump, not a slope
        jumps[br["direction"]] = (grid[i], grid[i + 1])
    branch = continuation(m, "omega_h", 0.40, 0.80)
    folds = sorted(sp.parameter for sp in branch.special if sp.kind == FOLD)
    assert len(folds) == 2, branch.special
    lo, hi = folds
    assert jumps["down"][0] < lo < jumps["down"][1]
    assert jumps["up"][0] < hi < jumps["up"][1]
    for sp in branch.special:
        if sp.kind == FOLD:
            assert abs(abs(sp.multipliers[0]) - 1.0) < 1e-9
    # the teeth separate on the way: each grazing of +1 on the branch is located too
    assert {sp.kind for sp in branch.special} == {FOLD, "separation grazing"}
    stable = branch.stable
    assert stable[0] and stable[-1] and not stable.all()
    assert branch.stop_reason.startswith("reached the end")


def test_fold_location_is_converged_to_1e8():
    """Locating the folds to 1e-11 instead of 1e-8 moves them by less than 1e-8."""
    from cfdyn.orbits.continuation import continuation

    m = cfdyn.model("sdof", zeta=0.02, e_r=0.1, F_m=0.1, kappa="", psi="")
    a = continuation(m, "omega_h", 0.60, 0.80)
    b = continuation(m, "omega_h", 0.60, 0.80, loc_tol=1e-11)
    pa = [sp.parameter for sp in a.special]
    pb = [sp.parameter for sp in b.special]
    assert len(pa) == len(pb) >= 1
    np.testing.assert_allclose(pa, pb, atol=1e-8)


def test_continue_command_draws_and_reports_the_folds(tmp_path, assert_png):
    """`cfdyn continue` on the light-damping sdof pair: exit 0, both folds in the JSON with
    their multipliers, stable and unstable points, and the figure; an unknown parameter and
    an empty range are refused with exit 2."""
    import json
    import subprocess
    import sys

    base = [sys.executable, "-m", "cfdyn.cli", "continue", "--model", "sdof", "--set",
            "zeta=0.02", "--set", "kappa=", "--set", "psi="]
    png = tmp_path / "b.png"
    res = subprocess.run([*base, "--start", "0.4", "--stop", "0.8", "--json", "--plot",
                          str(png)], capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert [s["type"] for s in out["special_points"] if s["type"] == "fold"] == ["fold", "fold"]
    assert {p["stable"] for p in out["points"]} == {True, False}
    assert_png(png, min_bytes=30_000)
    camp = tmp_path / "c.h5"
    res = subprocess.run([sys.executable, "-m", "cfdyn.cli", "bifurcation", "--model", "sdof",
                          "--set", "zeta=0.02", "--set", "kappa=", "--set", "psi=",
                          "--start", "0.6", "--stop", "0.8", "--points", "5", "--transient",
                          "50", "--record", "5", "--out", str(camp), "-q"],
                         capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    over = tmp_path / "over.png"
    res = subprocess.run([*base, "--start", "0.6", "--stop", "0.8", "--over", str(camp),
                          "--plot", str(over)], capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    assert_png(over, min_bytes=30_000)
    for args, word in ((("--param", "zz"), "zz"), (("--start", "0.5", "--stop", "0.5"),
                                                   "empty"),
                       (("--param", "zeta", "--start", "0.02", "--stop", "0.05", "--over",
                         str(camp), "--plot", str(tmp_path / "new.png")), "--over")):
        res = subprocess.run([*base, *args], capture_output=True, text=True, timeout=600)
        lines = res.stderr.strip().splitlines()
        assert res.returncode == 2 and len(lines) == 1 and word in lines[0], res.stderr


def test_mathieu_tongue_edges_are_period_doublings_located_against_dop853():
    """The damped Mathieu oscillator (eps 0.3, zeta 0.02): the trivial orbit x = 0 loses
    stability by period doubling at the two edges of the principal tongue near omega = 2.
    The located points equal the roots of det(M + I) = 0 with M the fundamental matrix over
    2 pi / omega integrated by scipy DOP853 at rtol 1e-12 in this test, to 1e-8 (RK4 at 1024
    steps a period; measured agreement 2e-12)."""
    from scipy.integrate import solve_ivp
    from scipy.optimize import brentq

    from cfdyn.orbits.continuation import PERIOD_DOUBLING

    eps, zeta = 0.3, 0.02
    branch = cfdyn.continuation(cfdyn.model("mathieu", eps=eps, zeta=zeta), "omega_h", 1.6,
                                2.4, y0=[0.0, 0.0], steps_per_mesh=1024)
    found = sorted(sp.parameter for sp in branch.special if sp.kind == PERIOD_DOUBLING)

    def det_m_plus_i(w):
        def f(t, y):
            k = 1.0 + eps * np.cos(w * t)
            return [y[1], -2 * zeta * y[1] - k * y[0], y[3], -2 * zeta * y[3] - k * y[2]]

        y = solve_ivp(f, (0.0, 2 * np.pi / w), [1, 0, 0, 1], method="DOP853", rtol=1e-12,
                      atol=1e-14).y[:, -1]
        return np.linalg.det(np.array([[y[0], y[2]], [y[1], y[3]]]) + np.eye(2))

    ws = np.linspace(1.6, 2.4, 41)
    vals = [det_m_plus_i(w) for w in ws]
    roots = [brentq(det_m_plus_i, ws[i], ws[i + 1], xtol=1e-13) for i in range(40)
             if vals[i] * vals[i + 1] < 0]
    assert len(roots) == 2
    np.testing.assert_allclose(found, roots, atol=1e-8)
    inside = [not st for p, st in zip(branch.parameter, branch.stable, strict=True)
              if roots[0] < p < roots[1]]
    assert inside and all(inside)  # unstable inside the tongue


def test_branch_points_carry_the_multipliers_of_their_own_orbit():
    """Every stored point of a branch: its state closes the orbit at its parameter, and its
    multipliers are the eigenvalues of the monodromy recomputed there (the bookkeeping of the
    continuation does not mix points up)."""
    from cfdyn.orbits.runs import monodromy

    m = cfdyn.model("sdof", zeta=0.02, e_r=0.1, F_m=0.1, kappa="", psi="")
    branch = cfdyn.continuation(m, "omega_h", 0.60, 0.80)
    for p, y, mu, steps in list(zip(branch.parameter, branch.states, branch.multipliers,
                                    branch.steps_per_mesh, strict=True))[::5]:
        yT, M = monodromy(m.at(p, steps), y)
        assert np.max(np.abs(yT - y)) < 1e-8
        np.testing.assert_allclose(np.sort_complex(mu), np.sort_complex(np.linalg.eigvals(M)),
                                   atol=1e-9)
