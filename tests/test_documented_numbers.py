"""Every number that README.md and docs/*.md print as a result, recomputed at the digits
printed (issue 21, item 7).

Each test computes its numbers independently where an independent reference is cheap (closed
forms, scipy's DOP853, brentq on a DOP853 monodromy, RK4 at many more steps) and with cfdyn
otherwise, then compares them with the text as printed: ``_printed(x, ".5f", "0.72912")``
formats ``x`` as the documents do and checks both that the digits agree and that the
document still prints them, so a changed result or a changed document fails here.

Timings and speed ratios are measurements of one machine and are not checked here; the
documents give them with the machine and the date.  The few printed numbers that are not
recomputed here (they would cost minutes, or come from code that no longer exists) are
marked in the documents as measurements, with how they were produced.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from functools import cache
from pathlib import Path

import numpy as np
import pytest

import cfdyn
from cfdyn.orbits import floquet

ROOT = Path(__file__).resolve().parents[1]
FEIGENBAUM_DELTA = 4.669201609


@cache
def _text(name: str) -> str:
    """A document with its line breaks folded, so a number split by wrapping still reads."""
    return " ".join((ROOT / name).read_text(encoding="utf-8").split())


def _exponent(text: str) -> str:
    """``2e-08`` and ``2e-8`` alike (the documents write both)."""
    return re.sub(r"e([+-]?)0*(\d)", lambda m: "e" + m.group(1).replace("+", "") + m.group(2),
                  text)


def _printed(value, fmt: str, text: str, *docs: str) -> None:
    """``value`` formatted with ``fmt`` reads ``text`` (exponents with or without leading
    zeros), and every one of ``docs`` prints ``text``."""
    shown = format(value, fmt)
    assert _exponent(shown) == _exponent(text), \
        f"computed {value!r} reads {shown}, the documents print {text}"
    for doc in docs:
        assert text in _text(doc), f"{doc} no longer prints {text}"


def _rpm(value, text: str, *docs: str) -> None:
    """An rpm printed with thousands separators to the significant digits of ``text``."""
    digits = len(text.replace(",", "").rstrip("0"))
    shown = f"{float(f'{value:.{digits}g}'):,.0f}"
    assert shown == text, f"computed {value!r} rpm reads {shown}, the documents print {text}"
    for doc in docs:
        assert text in _text(doc), f"{doc} no longer prints {text}"


# ------------------------------------------------------------------------------------------
# README: the error line, geometry, units (docs/model.md)


def test_readme_error_line_is_what_cfdyn_info_prints():
    """The README's example of bad input is the line ``cfdyn info`` prints, word for word."""
    res = subprocess.run([sys.executable, "-m", "cfdyn.cli", "info", "--set", "n1=2", "--set",
                          "k=0.2"], capture_output=True, text=True, timeout=120)
    assert res.returncode == 2
    line = res.stderr.strip()
    assert line.startswith("Error: invalid geometry") and len(line.splitlines()) == 1
    assert line in (ROOT / "README.md").read_text(encoding="utf-8")


def test_geometry_edges_of_the_limit_curves_and_the_pressure_angle_range():
    """alpha_n - alpha_u peaks at atan(k n1 / sqrt(1 - k^2)) (docs/model.md), so the pressure
    angle reaches 0 where k n1 / sqrt(1 - k^2) = tan(alpha_u): k = 0.1790 for n1 = 2 and
    0.1204 for n1 = 3 (README: where the limit curves end), and the range for k = 0.2, n1 = 2
    is -2.21 to 42.21 deg.  cfdyn accepts the gear just below each edge and refuses it just
    above; n1 = 3, k = 0.2 is also concave."""
    t = np.tan(np.radians(20.0))
    for n1, text in ((2, "0.1790"), (3, "0.1204")):
        edge = t / np.hypot(n1, t)
        _printed(edge, ".4f", text, "README.md")
        cfdyn.model("bending-torsion", n1=n1, k=edge - 1e-6)
        with pytest.raises(cfdyn.ParameterError, match="pressure angle"):
            cfdyn.model("bending-torsion", n1=n1, k=edge + 1e-6)
    peak = np.degrees(np.arctan(0.4 / np.sqrt(1 - 0.04)))
    _printed(20.0 - peak, ".2f", "-2.21", "README.md")
    _printed(20.0 + peak, ".2f", "42.21", "README.md")
    with pytest.raises(cfdyn.ParameterError, match="not convex"):
        cfdyn.model("bending-torsion", n1=3, k=0.2)


def test_stiffness_harmonics_of_model_md():
    """eps = 1.6: k_i / k_mm = 2 sin(i pi d) / (i pi eps), d = 0.6 (the closed form of the
    rectangular wave), and cfdyn's series uses the same amplitudes."""
    from cfdyn.excitation import stiffness_harmonics

    amp, _ = stiffness_harmonics(1.6, 5)
    closed = [abs(2 * np.sin(i * np.pi * 0.6) / (i * np.pi * 1.6)) for i in range(1, 6)]
    np.testing.assert_allclose(amp, closed, atol=1e-12)
    for a, text in zip(amp[:4], ("0.37841", "0.11694", "0.07796", "0.09460"), strict=True):
        _printed(a, ".5f", text, "docs/model.md")
    assert abs(amp[4]) < 1e-12


def test_speed_scale_and_forcing_periods():
    """Table 1 with k = 0.1: omega_n = 5.56e4 rad/s, one unit of omega_h is 29,493 rpm, the
    paper's omega_h = 0.378 is about 11,100 rpm (not 790); the forcing period is 18 mesh
    periods for n1 = 1, 9 for n1 = 2 and one for k = 0 (docs/model.md, docs/analysis.md)."""
    s = cfdyn.model("bending-torsion").at(0.3)
    per = s.scales.rpm_per_omega_h
    # n_rpm = 60 omega_h omega_n / (2 pi z1): omega_n from the rpm scale
    _printed(per * 2 * np.pi * 18 / 60, ".3g", "5.56e4", "docs/model.md")
    _rpm(per, "29,493", "docs/model.md")
    _rpm(0.378 * per, "11,100", "docs/model.md")
    assert s.mesh_per_period == 18
    assert cfdyn.model("bending-torsion", n1=2, k=0.1).at(0.3).mesh_per_period == 9
    assert cfdyn.model("bending-torsion", k=0.0).at(0.3).mesh_per_period == 1


# ------------------------------------------------------------------------------------------
# docs/accuracy.md: the step-size study and the default step


def test_default_step_formula_and_the_fastest_free_vibration():
    """steps_per_mesh = max(64, ceil(2 pi / (0.06 omega_h))) rounded up to a multiple of 10:
    1050, 350, 250 and 150 steps at omega_h 0.1, 0.3, 0.42, 0.7, all a step of 0.0598 in tau;
    the study's dt at 60-480 steps; 12.8 steps per period of the 5th stiffness harmonic at 64.
    The fastest free vibration: the largest |lambda| of the linearised gear in contact
    (eigenvalues of the Jacobian at the static deflection) moves with the mesh stiffness
    between 1.03 and 1.61 over the forcing period, 1.35 on average, so |lambda| dt <= 0.097."""
    from cfdyn.integrate.reference import reference_rhs
    from cfdyn.models.base import default_steps_per_mesh

    doc = "docs/accuracy.md"
    for w, n in ((0.1, 1050), (0.3, 350), (0.42, 250), (0.7, 150)):
        assert default_steps_per_mesh(w) == n
        _printed(2 * np.pi / (w * n), ".4f", "0.0598", doc)
        for k, text in zip((60, 120, 240, 480), {
                0.1: ("1.0472", "0.5236", "0.2618", "0.1309"),
                0.3: ("0.3491", "0.1745", "0.0873", "0.0436"),
                0.42: ("0.2493", "0.1247", "0.0623", "0.0312"),
                0.7: ("0.1496", "0.0748", "0.0374", "0.0187")}[w], strict=True):
            _printed(2 * np.pi / (w * k), ".4f", text, doc)
    _printed(64 / 5, ".1f", "12.8", doc)
    s = cfdyn.model("bending-torsion").at(0.3)
    f = reference_rhs(s)
    y0 = s.static_state
    fastest = []
    for tau in np.linspace(0.0, s.forcing_period, 60 * s.mesh_per_period, endpoint=False):
        J = np.column_stack([(f(tau, y0 + 1e-6 * e) - f(tau, y0 - 1e-6 * e)) / 2e-6
                             for e in np.eye(s.n_states)])
        fastest.append(float(np.max(np.abs(np.linalg.eigvals(J)))))
    _printed(min(fastest), ".2f", "1.03", doc)
    _printed(max(fastest), ".2f", "1.61", doc)
    _printed(np.mean(fastest), ".2f", "1.35", doc)
    _printed(max(fastest) * 0.06, ".3f", "0.097", doc)


# the study's table: omega_h -> (min delta/b, errors at 60, 120, 240, 480 steps, order), and
# the error at the default step
STUDY = {
    0.1: ("1.170", ("9.32e-04", "6.42e-05", "3.88e-06", "2.36e-07"), "3.99", "1.05e-08"),
    0.3: ("1.045", ("6.08e-04", "3.73e-05", "2.29e-06", "1.44e-07"), "4.02", "5.11e-07"),
    0.42: ("0.574", ("1.96e-04", "1.23e-05", "7.61e-07", "4.72e-08"), "4.01", "6.47e-07"),
    0.7: ("-1.872", ("9.24e-05", "5.85e-06", "3.68e-07", "2.31e-08"), "3.99", "2.41e-06"),
}
FINE = 7680  # steps per mesh period of the reference: its error is 16^4-2^12 times smaller


@pytest.mark.parametrize("omega_h", sorted(STUDY))
def test_accuracy_study_tables(omega_h):
    """docs/accuracy.md, both tables: the largest error of delta/b over the 10th forcing period
    of the default gear started at rest, at 60-480 steps per mesh period (samples every 1/60
    of a mesh period) and at the default step (every step), the observed order, and min
    delta/b.  The page measured them against DOP853 restarted at every kink
    (benchmarks/accuracy_study.py, 100 s a case); here the reference is RK4 at 7680 steps a
    mesh period, whose own error (below 1e-11 at these samples) does not reach the printed
    digits, so both references give the same digits."""
    from cfdyn.models import build_system
    from cfdyn.models.base import default_steps_per_mesh
    from cfdyn.response import simulate

    dmin, errors, order, at_default = STUDY[omega_h]
    doc = "docs/accuracy.md"

    def delta(n):
        s = build_system("bending-torsion", omega_h, steps_per_mesh=n)
        return s, simulate(s, transient=9, periods=1).delta

    _, fine = delta(FINE)
    ref = fine[:: FINE // 60]
    _printed(ref.min(), ".3f", dmin, doc)
    dts, errs = [], []
    for n, text in zip((60, 120, 240, 480), errors, strict=True):
        s, d = delta(n)
        err = float(np.max(np.abs(d[:: n // 60] - ref)))
        _printed(err, ".2e", text, doc)
        dts.append(s.dt)
        errs.append(err)
    _printed(np.polyfit(np.log(dts), np.log(errs), 1)[0], ".2f", order, doc)
    n = default_steps_per_mesh(omega_h)
    _, d = delta(n)
    _, dd = delta(8 * n)
    _printed(float(np.max(np.abs(d - dd[::8]))), ".2e", at_default, doc)


def test_dop853_at_equal_accuracy():
    """README and docs/performance.md: at omega_h = 0.3 and the default 350 steps a mesh
    period, RK4's error of the final state after 2 forcing periods is 8.9e-8 against DOP853
    at rtol 1e-13; the loosest rtol of DOP853 that reaches it is 1e-6 (6.6e-8; 1e-5 misses),
    with 367 evaluations per mesh period against RK4's 1400 (``cfdyn.bench``'s measure)."""
    from cfdyn.integrate.reference import solve_reference
    from cfdyn.models import build_system
    from cfdyn.response import advance

    s = build_system("bending-torsion", 0.3)
    assert s.steps_per_mesh == 350 and 4 * s.steps_per_mesh == 1400
    tau = 2 * s.forcing_period
    ref = solve_reference(s, s.static_state, tau, rtol=1e-13, atol=1e-14).y[:, -1]
    y = s.static_state.copy()
    advance(s, y, 0, 2 * s.steps_per_period, record=False)
    rk4 = float(np.max(np.abs(y - ref)))
    _printed(rk4, ".1e", "8.9e-8", "README.md", "docs/performance.md")
    loose = solve_reference(s, s.static_state, tau, rtol=1e-5, atol=1e-6)
    assert np.max(np.abs(loose.y[:, -1] - ref)) > rk4
    sol = solve_reference(s, s.static_state, tau, rtol=1e-6, atol=1e-7)
    err = float(np.max(np.abs(sol.y[:, -1] - ref)))
    assert err <= rk4
    _printed(err, ".1e", "6.6e-8")
    assert "rtol 1e-6: 6.6e-8" in _text("docs/performance.md")
    _printed(sol.nfev / (2 * s.mesh_per_period), ".0f", "367", "README.md",
             "docs/performance.md")
    _printed(1400 / (sol.nfev / (2 * s.mesh_per_period)), ".1f", "3.8", "docs/performance.md")


# ------------------------------------------------------------------------------------------
# The speed limit of the paper's gear (README, docs/orbits.md)


@pytest.fixture(scope="module")
def gear_limit(default_gear_limit):
    """``cfdyn.limit`` on the paper's gear (the shared session fixture)."""
    return default_gear_limit


def test_default_gear_limit_by_grazing(gear_limit):
    """The teeth separate from omega_h = 0.3938572861 (11,616 rpm) and hit their back flanks
    from 0.4375314276 (12,904 rpm), the same up and down, on a stable orbit.  Printed to 10
    digits (the location is a Newton solution to 1e-10; it is reproducible to about 1e-12), so
    checked to 5e-11."""
    lim = gear_limit
    assert not lim.messages and lim.hysteresis == 0.0
    by = {(b.kind, b.direction): b for b in lim.boundaries}
    for kind, text, rpm in (("separation", "0.3938572861", "11,616"),
                            ("double-sided impact", "0.4375314276", "12,904")):
        up, down = by[(kind, "up")], by[(kind, "down")]
        assert up.omega_h == down.omega_h and "stable orbit" in up.motion_above
        _printed(up.omega_h, ".10f", text, "README.md", "docs/orbits.md")
        assert abs(up.omega_h - float(text)) <= 5e-11
        _rpm(up.rpm, rpm, "README.md", "docs/orbits.md")


def test_default_gear_walks_on_both_grids(gear_limit):
    """docs/orbits.md, two grids: the coarse walk's grazing points are off the reported ones by
    1e-7 (reverse contact) and 3e-6 (separation), and its multipliers equal the default grid's
    at every point of the walk to 1e-5 (they are at most 0.056); the walk on the default
    grids, located on the grid of its block (380 steps a mesh period, not the default 240 at
    that frequency), finds 0.4375314294 and 0.3938573214, which the solve on the default
    grid of each end's frequency brings to the two-grid walk's values (to 1e-9).  The walk is
    one contracting stretch of 156 points, max |mu| below 0.06 over 0.05-1.5 and below 1e-9
    under omega_h = 0.2."""
    from cfdyn.models.base import default_steps_per_mesh
    from cfdyn.orbits.grazing import REVERSE_GRAZING, SEPARATION_GRAZING
    from cfdyn.orbits.grazing_limits import grazing_limits

    doc = "docs/orbits.md"
    final = {b.kind: b.omega_h for b in gear_limit.boundaries}
    walk = gear_limit.branch
    sp = {p.kind: p for p in walk.special}
    for kind, gkind, text in (("double-sided impact", REVERSE_GRAZING, "1e-7"),
                              ("separation", SEPARATION_GRAZING, "3e-6")):
        _printed(abs(sp[gkind].parameter - final[kind]), ".0e", text)
    assert "off by 1e-7 (reverse contact) and 3e-6 (separation)" in _text(doc)
    worst = 0.0  # the multipliers of every walk point against the default grid's there
    m = cfdyn.model("bending-torsion")
    for w, y, mu in zip(walk.parameter, walk.states, walk.multipliers, strict=True):
        fine = cfdyn.periodic_orbit(m, omega_h=w, y0=y)
        worst = max(worst, float(np.max(np.abs(np.sort(np.abs(fine.multipliers))
                                               - np.sort(np.abs(mu))))))
    _printed(worst, ".0e", "1e-5", doc)
    mu = np.array([np.max(np.abs(m)) for m in walk.multipliers])
    p = np.asarray(walk.parameter)
    assert len(walk) == 156 and "stretch of 156 points" in _text(doc)
    assert mu.max() < 0.06 and mu[p < 0.2].max() < 1e-9
    assert "below 0.06 over the whole range 0.05-1.5 (below 1e-9 under omega_h = 0.2)" in \
        _text(doc)
    on_default = grazing_limits(cfdyn.model("bending-torsion"), walk_grid_scale=1.0)
    walked = {p.kind: p.parameter for p in on_default.branch.special}
    _printed(walked[REVERSE_GRAZING], ".10f", "0.4375314294", doc)
    _printed(walked[SEPARATION_GRAZING], ".10f", "0.3938573214", doc)
    for b in on_default.boundaries:  # each end solved on the default grid all the same
        assert abs(b.omega_h - final[b.kind]) < 1e-9, (b.kind, b.omega_h, final[b.kind])
    grids = {p.steps_per_mesh for p in on_default.branch.special}
    assert grids == {380} and default_steps_per_mesh(final["double-sided impact"]) == 240
    assert "380 steps a mesh period, not the default 240" in _text(doc)


def test_default_gear_limit_by_the_sweep_method_brackets_it(gear_limit,
                                                            default_gear_sweep_limit):
    """README and docs/orbits.md: the 1e-3 brackets of ``cfdyn limit --method sweep`` are
    0.43733-0.43795 (reverse contact) and 0.39326-0.39388 (separation), and hold the
    grazing values."""
    sweep = default_gear_sweep_limit
    final = {b.kind: b.omega_h for b in gear_limit.boundaries}
    for kind, (lo, hi) in (("double-sided impact", ("0.43733", "0.43795")),
                           ("separation", ("0.39326", "0.39388"))):
        for b in (b for b in sweep.boundaries if b.kind == kind):
            a, z = b.bracket
            assert a <= final[kind] <= z
            assert f"{a:.5f}-{z:.5f}" == f"{lo}-{hi}"
        assert f"{lo}-{hi}" in _text("docs/orbits.md")


@pytest.mark.parametrize(("values", "text"), [
    ({"T2": 100.0}, "5,030"), ({"T2": 1500.0}, "18,700"),
    ({"e_r": 1e-6}, "12,900"), ({"e_r": 2e-5}, "12,680")])
def test_limit_against_load_and_error_amplitude(values, text):
    """README: the limit rises with the load (5,030 rpm at 100 N m to 18,700 rpm at 1,500 N m)
    and hardly depends on e_r (12,900 to 12,680 rpm over 1-20 um), on a stable orbit."""
    lim = cfdyn.limit(cfdyn.model("bending-torsion", **values))
    assert not lim.messages and lim.limit_up == lim.limit_down
    _rpm(lim.limit_up * lim.rpm_per_omega_h, text, "README.md")


# ------------------------------------------------------------------------------------------
# Continuation: folds, the cusp, the default gear's branch, the Duffing cascade


LIGHT = dict(zeta=0.02, e_r=0.1, F_m=0.1, kappa="", psi="")  # the light-damping sdof pair


def test_light_damping_sdof_folds():
    """README, docs/orbits.md: the folds at omega_h = 0.45109 and 0.72912."""
    branch = cfdyn.continuation(cfdyn.model("sdof", **LIGHT), "omega_h", 0.40, 0.80)
    folds = sorted(sp.parameter for sp in branch.special if sp.kind == floquet.FOLD)
    assert len(folds) == 2
    for w, text in zip(folds, ("0.45109", "0.72912"), strict=True):
        _printed(w, ".5f", text, "README.md", "docs/orbits.md")


def test_the_folds_meet_in_a_cusp():
    """README, docs/orbits.md: followed in zeta, the two folds close in on each other.  At
    zeta = 0.145 (the last grid value of ``--follow zeta=0.02:0.2:37`` where both exist) they
    lie at omega_h = 0.75438 and 0.75544; at 0.1494 and 0.1497 they are 2.3e-5 and 2.2e-6
    apart.  Near a cusp the gap closes as (zeta_c - zeta)^(3/2), so the gaps at 0.1494 and
    0.1497 give the cusp, where the hysteresis vanishes: zeta = 0.14978, omega_h = 0.7581
    (the pair at 0.149 and 0.1494 gives the same to 1e-6).  At zeta = 0.15 the branch has no
    fold."""

    def folds(zeta, lo, hi):
        b = cfdyn.continuation(cfdyn.model("sdof", **{**LIGHT, "zeta": zeta}), "omega_h", lo,
                               hi, steps_per_mesh=380)  # the grid of the --follow command
        return sorted(sp.parameter for sp in b.special if sp.kind == floquet.FOLD)

    f0 = folds(0.145, 0.75, 0.76)
    assert len(f0) == 2
    _printed(f0[0], ".5f", "0.75438", "README.md", "docs/orbits.md")
    _printed(f0[1], ".5f", "0.75544", "README.md", "docs/orbits.md")
    f1, f2 = folds(0.1494, 0.757, 0.759), folds(0.1497, 0.757, 0.759)
    assert len(f1) == len(f2) == 2
    _printed(f1[1] - f1[0], ".1e", "2.3e-5")
    _printed(f2[1] - f2[0], ".1e", "2.2e-6")
    assert "2.3e-5 and 2.2e-6" in _text("README.md")
    assert "2.3e-5 and 2.2e-6" in _text("docs/orbits.md")
    a1, a2 = (f1[1] - f1[0]) ** (2 / 3), (f2[1] - f2[0]) ** (2 / 3)
    zc = (0.1497 * a1 - 0.1494 * a2) / (a1 - a2)
    slope = (sum(f2) - sum(f1)) / 2 / (0.1497 - 0.1494)
    wc = sum(f2) / 2 + slope * (zc - 0.1497)
    _printed(zc, ".5f", "0.14978", "README.md", "docs/orbits.md")
    _printed(wc, ".4f", "0.7581", "README.md", "docs/orbits.md")
    f3 = folds(0.149, 0.757, 0.759)
    a3 = (f3[1] - f3[0]) ** (2 / 3)
    assert abs((0.1494 * a3 - 0.149 * a1) / (a3 - a1) - zc) < 1e-6
    assert folds(0.15, 0.75, 0.77) == []


@pytest.fixture(scope="module")
def gear_branch():
    """``cfdyn continue`` on the default gear: omega_h 0.1-1.5 at its defaults (contracting
    stretches where every multiplier is small)."""
    return cfdyn.continuation(cfdyn.model("bending-torsion"), "omega_h", 0.1, 1.5)


def test_default_gear_branch(gear_branch):
    """README, docs/orbits.md: one stable period-1 branch with no fold, period doubling or
    Neimark-Sacker point (its only special points are the two grazings); largest multiplier
    at most 0.056; by default 155 orbits on six grids, 1050 down to 80 steps a mesh period,
    costing 992 forcing periods (6.4 a point, a monodromy counted as one); with
    ``--arclength-only`` 236 points and 2405 forcing periods (10.2 a point), the same
    grazings to the location tolerance 1e-8 (the stretch and the arclength regrid at other
    points, so the two lie on grids of 230 and 240 steps a mesh period)."""
    b = gear_branch
    assert b.stop_reason.startswith("reached the end") and all(b.stable)
    assert {sp.kind for sp in b.special} == {"separation grazing", "reverse-contact grazing"}
    _printed(max(float(np.max(np.abs(m))) for m in b.multipliers), ".3f", "0.056",
             "README.md")
    assert len(b) == 155 and "155 orbits" in _text("README.md")
    assert "155 points, 992 forcing periods" in _text("docs/orbits.md")
    grids = sorted(set(b.steps_per_mesh))
    assert len(grids) == 6 and grids[0] == 80 and grids[-1] == 1050
    assert "six grids, 1050 down to 80" in _text("docs/orbits.md")
    assert b.forcing_periods == 992
    _printed(b.forcing_periods / len(b), ".1f", "6.4", "docs/orbits.md")
    arc = cfdyn.continuation(cfdyn.model("bending-torsion"), "omega_h", 0.1, 1.5, fast=False)
    assert len(arc) == 236 and arc.forcing_periods == 2405
    assert "236 points and integrates 2405 forcing periods" in _text("docs/orbits.md")
    _printed(arc.forcing_periods / len(arc), ".1f", "10.2", "docs/orbits.md")
    for sp in arc.special:
        same = [p for p in b.special if p.kind == sp.kind]
        assert len(same) == 1 and abs(same[0].parameter - sp.parameter) < 1e-8


def test_face_gear_branch():
    """README, docs/orbits.md: the face gear (k = 0) shows no reverse contact up to
    omega_h = 1.5; its teeth separate at 1.058; its largest multiplier reaches 0.86."""
    b = cfdyn.continuation(cfdyn.model("bending-torsion", k=0.0), "omega_h", 0.05, 1.5)
    assert b.stop_reason.startswith("reached the end")
    assert min(b.min_delta) > -1.0
    assert "no reverse contact up to omega_h = 1.5" in _text("README.md")
    sep = [sp.parameter for sp in b.special if sp.kind == "separation grazing"]
    assert len(sep) == 1
    _printed(sep[0], ".3f", "1.058", "docs/orbits.md")
    _printed(max(float(np.max(np.abs(m))) for m in b.multipliers), ".2f", "0.86",
             "docs/orbits.md")


def test_duffing_cascade():
    """README, docs/orbits.md: the double-well Duffing oscillator (delta 0.3, alpha -1, beta 1,
    omega 1.2) continued in gamma from 0.25 with switching doubles at gamma = 0.265582,
    0.286693, 0.291090, 0.292031 and 0.292233; the ratios of successive intervals are 4.80,
    4.67, 4.66, Feigenbaum's 4.6692 to 0.3 % by the third."""
    m = cfdyn.model("duffing", delta=0.3, alpha=-1.0, beta=1.0, omega=1.2)
    branch = cfdyn.continuation(m, "gamma", 0.25, 0.2925, switch=True)
    levels = []
    for _, b in branch.tree():
        pds = [sp.parameter for sp in b.special if sp.kind == floquet.PERIOD_DOUBLING]
        if pds:
            levels.append((b.period, min(pds)))
    assert [p for p, _ in levels][:5] == [1, 2, 4, 8, 16]
    pd = np.array([g for _, g in levels[:5]])
    for g, text in zip(pd, ("0.265582", "0.286693", "0.291090", "0.292031", "0.292233"),
                       strict=True):
        _printed(g, ".6f", text, "README.md", "docs/orbits.md")
    gaps = np.diff(pd)
    ratios = gaps[:-1] / gaps[1:]
    shown = ", ".join(f"{r:.2f}" for r in ratios)
    assert shown == "4.80, 4.67, 4.66"
    assert shown in _text("README.md") and shown in _text("docs/orbits.md")
    assert abs(ratios[2] / FEIGENBAUM_DELTA - 1) < 0.003


def test_mathieu_tongue_edges():
    """docs/orbits.md: the damped Mathieu oscillator (eps 0.3, zeta 0.02) period-doubles at
    omega = 1.8525755 and 2.1411795 (1024 steps a period), equal to the roots of det(M + I)
    with M integrated by DOP853 at rtol 1e-12 to 1e-11."""
    from scipy.integrate import solve_ivp
    from scipy.optimize import brentq

    def det_m_plus_i(w, eps=0.3, zeta=0.02):
        def f(t, y):
            k = 1.0 + eps * np.cos(w * t)
            return [y[1], -2 * zeta * y[1] - k * y[0], y[3], -2 * zeta * y[3] - k * y[2]]

        y = solve_ivp(f, (0.0, 2 * np.pi / w), [1, 0, 0, 1], method="DOP853", rtol=1e-12,
                      atol=1e-14).y[:, -1]
        return np.linalg.det(np.array([[y[0], y[2]], [y[1], y[3]]]) + np.eye(2))

    branch = cfdyn.continuation(cfdyn.model("mathieu", eps=0.3, zeta=0.02), "omega_h", 1.6,
                                2.4, y0=[0.0, 0.0], steps_per_mesh=1024)
    pd = sorted(sp.parameter for sp in branch.special if sp.kind == floquet.PERIOD_DOUBLING)
    assert len(pd) == 2
    for w, text in zip(pd, ("1.8525755", "2.1411795"), strict=True):
        _printed(w, ".7f", text, "docs/orbits.md")
        root = brentq(det_m_plus_i, w - 1e-5, w + 1e-5, xtol=1e-14)
        assert abs(root - w) < 1e-11, (w, root)
    assert "det(M + I)` to 1e-11" in _text("docs/orbits.md")


# ------------------------------------------------------------------------------------------
# Neimark-Sacker points: a lightly damped face gear (README, docs/orbits.md)

# the face gear (k = 0: the forcing period is one mesh period) with a tenth of Table 1's
# damping and no transmission error: in contact throughout, so linear about its orbit
NS_GEAR = dict(k=0.0, e_r=0.0, c_m=250.0, c_x1=226.0, c_y1=211.0, c_x2=1600.0, c_y2=1550.0)
NS_POINTS = ("1.7347303", "1.7910988", "1.8781946", "1.9469836")


def _complex_pair_modulus_minus_one(m, w, h=1e-2):
    """The largest modulus of a complex pair of Floquet multipliers, minus 1, from a
    monodromy independent of RK4 and of the variational equations: central differences of
    the DOP853 flow map (rtol 1e-12) over one forcing period.  The orbit stays in contact
    (delta/b > 1.1), where the model is affine, so central differences are exact but for
    rounding (about 1e-10)."""
    from scipy.integrate import solve_ivp

    from cfdyn.integrate.reference import reference_rhs

    s = m.at(w)
    n = s.n_states
    y0 = cfdyn.periodic_orbit(m, omega_h=w).state  # a state in contact, no more
    rhs = reference_rhs(s)
    Y0 = np.concatenate([y0 + h * e for e in np.eye(n)] + [y0 - h * e for e in np.eye(n)])

    def f(t, Y):
        return np.concatenate([rhs(t, Y[i * n:(i + 1) * n]) for i in range(2 * n)])

    T = s.forcing_period
    Y = solve_ivp(f, (0.0, T), Y0, method="DOP853", rtol=1e-12, atol=1e-13,
                  max_step=T / 20).y[:, -1].reshape(2 * n, n)
    mu = np.linalg.eigvals(((Y[:n] - Y[n:]) / (2 * h)).T)
    return float(np.max(np.abs(mu[np.abs(mu.imag) > 1e-9]))) - 1.0


def test_neimark_sacker_points_of_a_lightly_damped_face_gear():
    """The face gear with a tenth of the paper's damping and no transmission error, continued
    in omega_h over 1.70-2.00 (700 steps a mesh period): two combination-resonance tongues,
    at whose four edges a complex pair of multipliers crosses the unit circle.  Continuation
    detects the four Neimark-Sacker points and locates them at omega_h = 1.7347303,
    1.7910988, 1.8781946 and 1.9469836; brentq on the modulus of the pair of a DOP853
    monodromy (independent of RK4, the variational equations and the location) gives the
    same to 1e-10 (measured 3.5e-11); at the default 70 steps the located points move by up to
    3.5e-7.  The orbit stays in contact over the range; it is unstable exactly between the
    first two points and between the last two, where the brute-force attractor is
    quasi-periodic, with tooth separation."""
    from scipy.optimize import brentq

    m = cfdyn.model("bending-torsion", **NS_GEAR)
    branch = cfdyn.continuation(m, "omega_h", 1.70, 2.00, steps_per_mesh=700)
    assert branch.stop_reason.startswith("reached the end") and min(branch.min_delta) > 1.1
    ns = sorted(branch.special, key=lambda sp: sp.parameter)
    assert [sp.kind for sp in ns] == [floquet.NEIMARK_SACKER] * 4
    for sp, text in zip(ns, NS_POINTS, strict=True):
        assert sp.smooth and floquet.crossing_multiplier_at(floquet.NEIMARK_SACKER,
                                                             sp.multipliers, 1e-6)
        _printed(sp.parameter, ".7f", text, "README.md", "docs/orbits.md")
    for sp in ns:  # the DOP853 modulus changes sign within 1e-7 either side (slope about 1)
        lo, hi = sp.parameter - 1e-7, sp.parameter + 1e-7
        root = brentq(lambda w: _complex_pair_modulus_minus_one(m, w), lo, hi, xtol=1e-12)
        assert abs(root - sp.parameter) < 1e-10, (sp.parameter, root)
    assert "to 1e-10" in _text("README.md") and "to 1e-10" in _text("docs/orbits.md")
    coarse = cfdyn.continuation(m, "omega_h", 1.70, 2.00)
    assert set(coarse.steps_per_mesh) == {70}
    moved = [abs(a.parameter - b.parameter) for a, b in
             zip(sorted(coarse.special, key=lambda sp: sp.parameter), ns, strict=True)]
    _printed(max(moved), ".1e", "3.5e-7", "docs/orbits.md")
    p = np.asarray(branch.parameter)
    for (a, b), inside in (((1.60, ns[0].parameter), False), ((ns[0].parameter, ns[1].parameter),
                           True), ((ns[1].parameter, ns[2].parameter), False),
                           ((ns[2].parameter, ns[3].parameter), True)):
        between = [not st for q, st in zip(p, branch.stable, strict=True) if a < q < b]
        assert between and all(x == inside for x in between), (a, b)
    for w in (1.76, 1.91):  # inside the tongues
        c = cfdyn.classify(m, omega_h=w, transient=2000, periods=2000)
        assert c.label == "quasi-periodic" and c.contact["regime"] == "single-sided impact"
    assert cfdyn.classify(m, omega_h=1.83, transient=2000, periods=2000).label == "period-1"


# ------------------------------------------------------------------------------------------
# Orbits, grazing and campaigns (docs/orbits.md, docs/campaigns.md, docs/analysis.md)


def test_multipliers_through_impacts_against_a_dop853_flow_map():
    """docs/orbits.md: with the side of each split step carried, the multipliers of the sdof
    gear pair at omega_h = 0.8 (impacts, 512 steps a mesh period) agree with central
    differences (h = 1e-5) of a DOP853 flow map restarted at every kink to 2e-8."""
    from cfdyn.integrate.reference import solve_reference_piecewise

    s = cfdyn.model("sdof", zeta=0.05).at(0.8, steps_per_mesh=512)
    orbit = cfdyn.periodic_orbit(s)
    assert orbit.regime != "no impact"
    n, T, h = s.n_states, s.forcing_period, 1e-5
    M = np.empty((n, n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = h
        _, yp = solve_reference_piecewise(s, orbit.state + e, T, [T])
        _, ym = solve_reference_piecewise(s, orbit.state - e, T, [T])
        M[:, j] = (yp[:, -1] - ym[:, -1]) / (2 * h)
    ref = np.sort_complex(np.linalg.eigvals(M))
    diff = float(np.max(np.abs(np.sort_complex(orbit.multipliers) - ref)))
    _printed(diff, ".0e", "2e-8", "docs/orbits.md")


def test_an_orbit_from_its_neighbour():
    """docs/orbits.md: the default gear's orbit at omega_h 0.81 shot from the one at 0.80
    takes 2 Newton iterations and 4 forcing periods counted (3 of them with the tangent)."""
    m = cfdyn.model("bending-torsion")
    first = cfdyn.periodic_orbit(m, omega_h=0.80)
    nxt = cfdyn.periodic_orbit(m, omega_h=0.81, y0=first)
    assert nxt.iterations == 2 and nxt.forcing_periods == 4
    assert "0.80 to 0.81: 4 forcing periods counted" in _text("docs/orbits.md")


def test_step_end_samples_against_the_exact_extremes():
    """docs/orbits.md: the smallest delta/b of the step ends misses the exact minimum of the
    default gear's orbit at omega_h = 1.2 by 1e-4 (O(h^2))."""
    from cfdyn.orbits.runs import orbit_extent
    from cfdyn.response import advance

    o = cfdyn.periodic_orbit(cfdyn.model("bending-torsion"), omega_h=1.2)
    lo, _, _ = orbit_extent(o.system, o.state, 1)
    seg = advance(o.system, o.state.copy(), 0, o.system.steps_per_period, record=False)
    _printed(seg.delta_range[0] - lo, ".0e", "1e-4", "docs/orbits.md")


@pytest.mark.parametrize(("case", "fine", "default"), [("force", "1.4e-10", "1.9e-6"),
                                                       ("error", "3.6e-10", "1.7e-6")])
def test_grazing_against_the_linear_closed_form(case, fine, default):
    """docs/orbits.md: the separation grazings of the linear sdof pair (constant stiffness,
    zeta 0.05, F_m 0.1) equal the roots of A(w) = F_m to 1.4e-10 (harmonic force, F_a 0.05)
    and 3.6e-10 (transmission error, e_r 0.05) at 2000 steps per mesh period; at the default
    grid the upper root is off by 1.9e-6 and 1.7e-6, the lower by less; at the located points
    min delta/b is 1 to 3e-14."""
    from scipy.optimize import brentq

    zeta, F_m = 0.05, 0.1
    F_a, e_r = (0.05, 0.0) if case == "force" else (0.0, 0.05)

    def excess(w):
        return (F_a + e_r * w * w) / np.hypot(1 - w * w, 2 * zeta * w) - F_m

    grid = np.linspace(0.3, 1.6, 1301)
    vals = [excess(w) for w in grid]
    exact = [brentq(excess, grid[i], grid[i + 1], xtol=1e-15) for i in range(1300)
             if vals[i] * vals[i + 1] < 0]
    assert len(exact) == 2
    m = cfdyn.model("sdof", zeta=zeta, F_m=F_m, F_a=F_a, e_r=e_r, kappa="", psi="")
    errors = []
    for steps in (2000, None):
        b = cfdyn.continuation(m, "omega_h", 0.3, 1.6, steps_per_mesh=steps)
        found = sorted((sp for sp in b.special if sp.kind == "separation grazing"),
                       key=lambda sp: sp.parameter)
        assert all(abs(sp.min_delta - 1.0) < 3e-14 for sp in found)
        errors.append(np.abs(np.array([sp.parameter for sp in found]) - exact))
    _printed(errors[0].max(), ".1e", fine, "docs/orbits.md")
    _printed(errors[1][1], ".1e", default, "docs/orbits.md")
    assert errors[1][0] < errors[1][1]


def test_lorenz_spectrum():
    """docs/analysis.md: Lorenz (10, 28, 8/3) over 4000 time units after 50 gives (0.908,
    -0.001, -14.574), each within its convergence estimate (at most 0.003) of the published
    (0.9056, 0, -14.5723) (Sprott, Chaos and Time-Series Analysis, 2003)."""
    from cfdyn.analysis.lyapunov import lyapunov_spectrum
    from cfdyn.models import build_system

    res = lyapunov_spectrum(build_system("lorenz", None), transient=50, periods=4000)
    shown = ", ".join(f"{x:.3f}" for x in res.exponents)
    assert shown == "0.908, -0.001, -14.574" and f"({shown})" in _text("docs/analysis.md")
    assert np.all(res.uncertainty <= 0.003) and "0.003" in _text("docs/analysis.md")
    assert np.all(np.abs(res.exponents - [0.9056, 0.0, -14.5723]) <= res.uncertainty)
    assert "(0.9056, 0, -14.5723)" in _text("docs/analysis.md")


def test_seams_of_the_light_damping_sdof_pair(tmp_path):
    """docs/campaigns.md: the light-damping sdof pair over 0.4-0.8 (41 values, up and down) in
    6 segments: 4 of the 10 seam checks fail (up at 0.72; down at 0.63, 0.56 and 0.50), and
    the recomputed result agrees with the sequential sweeps, sections to 3e-10 of the extent
    (settled transients: each ends within 1e-8 of its orbit)."""
    from cfdyn.campaign.seams import section_set_distance

    m = cfdyn.model("sdof", **LIGHT)
    w = np.linspace(0.4, 0.8, 41)
    seg = cfdyn.sweep(m, "omega_h", w, out=tmp_path / "seg.h5", workers=1, segments=6)
    seams = json.loads(seg.attrs["seams"])
    assert seams["checked"] == 10
    failed = sorted(((f["direction"], f["omega_h"]) for f in seams["failed"]), reverse=True)
    assert failed == [("up", 0.72), ("down", 0.63), ("down", 0.56), ("down", 0.5)]
    assert "4 of the 10 seam checks failed (up at 0.72; down at 0.63, 0.56 and 0.50" in \
        _text("docs/campaigns.md")
    seq = cfdyn.sweep(m, "omega_h", w, out=tmp_path / "seq.h5", workers=1)
    worst = 0.0
    for b in range(2):
        for i in range(w.size):
            if seq["period"][b, i] >= 1:
                extent = seq["max_delta"][b, i] - seq["min_delta"][b, i]
                worst = max(worst, section_set_distance(seq["sections"][b, i],
                                                        seg["sections"][b, i]) / extent)
    _printed(worst, ".0e", "3e-10", "docs/campaigns.md")
