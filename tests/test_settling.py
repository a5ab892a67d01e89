"""The settled transient (issue 27, ``cfdyn.analysis.settling``, ``response.run_transient``).

Hypotheses:

* the test's bound on the distance left to the orbit holds on sequences whose limit is known
  in closed form (geometric approaches, real and rotating), and it never settles on an
  approach slower than its contraction bound, an algebraic one or a quasi-periodic sequence;
* a transient that never settles is, bit for bit, the fixed one; one that settles ends within
  the bound of the periodic orbit found by shooting, at the orbit's phase the fixed one ends in;
* the rule changes no result: over the paper's gear, the half-damped gear's bubble, the
  light-damping sdof pair's hysteresis and the Duffing cascade, labels, periods and contact
  regimes are those of the fixed transient at every point, and periodic points' sections agree
  within the classification tolerance (1e-5 of the extent);
* a record that disagrees with the settling runs the full transient, and says so;
* a campaign file written before the rule keeps its fixed transients on resume.
"""

from __future__ import annotations

import dataclasses
import hashlib

import h5py
import numpy as np
import pytest
from conftest import run_cli, sized

import cfdyn
from cfdyn.analysis import settling
from cfdyn.analysis.settling import SettleRule, check_settled
from cfdyn.bench import LIGHT_GEAR  # a quarter of the paper's damping, coexisting responses
from cfdyn.models import build_system
from cfdyn.params import make_params
from cfdyn.response import advance, run_transient

RULE = SettleRule()
HALF_DAMPED = dict(c_m=1250.0, c_x1=1130.0, c_y1=1055.0, c_x2=8000.0, c_y2=7750.0, e_r=1e-5)
LIGHT = dict(zeta=0.02, e_r=0.1, F_m=0.1, kappa="", psi="")
DUFFING = dict(delta=0.3, alpha=-1.0, beta=1.0, omega=1.2, gamma=0.2)


def _first_settled(points, extent, rule=RULE):
    """(m, check) at the first prefix of ``points`` that the test calls settled."""
    for m in range(2, len(points) + 1):
        chk = check_settled(points[:m], extent, rule)
        if chk.settled:
            return m, chk
    return None, None


@pytest.mark.parametrize("q", [0.05, 0.3, 0.7, 0.9])
def test_geometric_approach_settles_within_its_bound(q):
    """P_k = P* + A q^k (two states, extent 1): settled at the first m where D_0 / (1 - q)
    is below tol, and the true distance |P_{m-1} - P*| is within the reported bound."""
    k = np.arange(400)[:, None]
    limit = np.array([0.3, -1.2])
    pts = limit + np.array([1.0, -0.4]) * q ** k
    m, chk = _first_settled(pts, np.ones(2))
    assert m is not None and chk.period == 1
    true = np.max(np.abs(pts[m - 1] - limit))
    assert true <= chk.distance <= RULE.tol
    assert chk.contraction == pytest.approx(q, rel=1e-6)
    # and not before: one point fewer has a bound above tol
    assert not check_settled(pts[: m - 1], np.ones(2), RULE).settled


@pytest.mark.parametrize("angle", [0.4, 1.3, 2.2, 3.0])
def test_rotating_approach_settles_within_its_bound(angle):
    """A focus: P_k = P* + r^k R(k angle) A (complex multipliers r e^{+-i angle}, r = 0.6):
    the ratios of successive changes swing, their largest over the last steps still bounds
    the distance left."""
    r = 0.6
    k = np.arange(300)
    limit = np.array([1.0, 2.0])
    pts = limit + (r ** k)[:, None] * np.stack([np.cos(k * angle), np.sin(k * angle)], axis=1)
    m, chk = _first_settled(pts, np.ones(2))
    assert m is not None
    assert np.max(np.abs(pts[m - 1] - limit)) <= chk.distance <= RULE.tol


def test_slow_algebraic_and_quasi_periodic_sequences_never_settle():
    """q = 0.97 (above max_contraction 0.95) settles only at rounding; 1/k and an irrational
    rotation never."""
    k = np.arange(1, 1500)[:, None]
    slow = 1.0 + 0.97 ** k * np.ones((1, 2))
    m, chk = _first_settled(slow, np.ones(2))
    # not at n = 2 or 4 either (0.97^n is above 0.95^n): only once every change is below
    # tol / 1000 (a repeat to rounding: no contraction read), the tail then below that over
    # 1 - q
    assert m is not None and np.isnan(chk.contraction)
    assert np.max(np.abs(slow[m - 1] - 1.0)) <= RULE.tol * 1e-3 / 0.03 * 1.01
    algebraic = 1.0 + 1.0 / k * np.ones((1, 2))
    assert _first_settled(algebraic, np.ones(2)) == (None, None)
    theta = 2 * np.pi * (np.sqrt(5) - 1) / 2 * k[:, 0]
    circle = np.stack([np.cos(theta), np.sin(theta)], axis=1)
    assert _first_settled(circle, np.ones(2)) == (None, None)


@pytest.mark.parametrize("mu, amplitude", [(0.95, 1e-3), (0.9, 1e-2), (0.999, 1e-6)])
def test_slow_mode_hidden_behind_a_fast_one(mu, amplitude):
    """A fast mode (0.1 a period) over a slow one of small amplitude: the contraction seen
    first is the fast one's, yet the reported bound holds, since it is taken at the slowest
    contraction allowed (0.95 a period); a mode slower than that is never extrapolated."""
    k = np.arange(3000)[:, None]
    pts = 0.1 ** k * np.array([1.0, 0.5]) + amplitude * mu ** k * np.array([0.3, 1.0])
    m, chk = _first_settled(pts, np.ones(2))
    if mu > RULE.max_contraction:
        assert m is None
    else:
        assert np.max(np.abs(pts[m - 1])) <= chk.distance <= RULE.tol


def test_bad_rule_values_are_one_line_errors():
    for kw in ({"tol": 0.0}, {"tol": 2.0}, {"max_period": 0}, {"max_period": 2.5},
               {"checks": 0}, {"max_contraction": 1.0}, {"rest": -1.0}):
        with pytest.raises(cfdyn.ParameterError, match=f"'{next(iter(kw))}'"):
            SettleRule(**kw)
    s = _duffing_system(0.25)
    with pytest.raises(cfdyn.ParameterError, match="'settle'"):
        run_transient(s, s.static_state.copy(), 0, 10, True)


def test_period_two_sequence_settles_at_two():
    """Alternating points converging geometrically: period 2, not 1."""
    k = np.arange(200)[:, None]
    pts = np.where(k % 2 == 0, 1.0, -1.0) * np.ones((1, 3)) + 0.5 ** k
    _, chk = _first_settled(pts, np.full(3, 2.0))
    assert chk.period == 2


def _duffing_system(gamma):
    return build_system("duffing", None, params=make_params("duffing", {**DUFFING,
                                                                        "gamma": gamma}))


@pytest.mark.parametrize("case", ["duffing 0.30", "gear 0.8", "gear 1.235"])
def test_unsettled_transient_is_the_fixed_one_bit_for_bit(case):
    """A transient that never settles ends in the very state one driver call of the whole
    transient ends in: the chaotic Duffing point (the rule never passes), and the gears with
    double-sided impacts (kinks split inside steps) under a rule too strict to pass (tol
    1e-300), in the blocks the rule asks for."""
    name, w = case.split()
    if name == "duffing":
        s, rule, periods = _duffing_system(float(w)), RULE, 300
    else:
        values = HALF_DAMPED if w == "1.235" else {}
        s = cfdyn.model("bending-torsion", **values).at(float(w))
        rule, periods = SettleRule(tol=1e-300), 60
    y1, y2 = s.static_state.copy() + 0.1, s.static_state.copy() + 0.1
    tr = run_transient(s, y1, 0, periods, rule)
    advance(s, y2, 0, periods * s.steps_per_period, record=False)
    assert not tr.settled and tr.periods == periods
    assert np.array_equal(y1, y2)


@pytest.mark.parametrize("periods", [1, 2, 3, 4, 5, 7, 12])
def test_short_maximum(periods):
    """A maximum below the first test's four periods runs whole, bit for bit, and so does any
    that ends before the section settles; one that settles (the paper's gear from rest, by
    12) ends early at the maximum's phase."""
    s = cfdyn.model("bending-torsion").at(0.8)
    y1, y2 = s.static_state.copy(), s.static_state.copy()
    tr = run_transient(s, y1, 0, periods, RULE)
    advance(s, y2, 0, periods * s.steps_per_period, record=False)
    if tr.settled:
        assert periods >= 4 and (periods - tr.periods) % tr.period == 0
    else:
        assert tr.periods == periods and np.array_equal(y1, y2)
    if periods < 4:
        assert not tr.settled
    if periods == 12:
        assert tr.settled


@pytest.mark.parametrize("case", ["paper 0.8", "bubble 1.235", "sdof 0.6"])
def test_settled_state_is_on_the_shot_orbit(case):
    """The settled state lies within the reported bound (times the extent) of the periodic
    orbit that shooting finds (``cfdyn.periodic_orbit``, Newton to 1e-10), at the phase of the
    fixed transient: its length leaves the maximum's remainder modulo the period."""
    name, w = case.split()
    model, values = {"paper": ("bending-torsion", {}), "bubble": ("bending-torsion",
                                                                    HALF_DAMPED),
                     "sdof": ("sdof", LIGHT)}[name]
    inst = cfdyn.model(model, **values)
    s = inst.at(float(w))
    y = s.static_state.copy()
    tr = run_transient(s, y, 0, 399, RULE)
    assert tr.settled and tr.periods < 399
    assert (399 - tr.periods) % tr.period == 0
    orbit = cfdyn.periodic_orbit(inst, omega_h=float(w), period=tr.period, y0=y)
    seg = advance(s, orbit.state.copy(), 0, tr.period * s.steps_per_period, 4)
    extent = np.where(np.ptp(seg.states, axis=0) > 0, np.ptp(seg.states, axis=0), 1.0)
    # within tol of the orbit, less the shooting's own 1e-10
    assert np.max(np.abs(y - orbit.state) / extent) <= RULE.tol + 1e-9, tr
    # and of where the whole transient ends, at the same phase of the orbit
    y_fixed = s.static_state.copy()
    advance(s, y_fixed, 0, 399 * s.steps_per_period, record=False)
    assert np.max(np.abs(y - y_fixed) / extent) <= RULE.tol, tr


# ------------------------------------------------------------ the rule changes no result
# Duffing with 200 recorded periods: at 100 (its floor) the 0-1 test of a chaotic point is not
# reproducible (gamma 0.295: K 0.45-0.55 over starts 1e-10 apart, chaotic or quasi-periodic),
# and a settled neighbour changes the continued start by about 1e-9; at 200, K is 0.75-0.85
CASES = {
    "paper": ("bending-torsion", {}, "omega_h", 0.1, 1.5, sized(24, 200), 120, 20),
    "bubble": ("bending-torsion", HALF_DAMPED, "omega_h", 1.215, 1.26, sized(10, 71), 180,
               40),
    "light sdof": ("sdof", LIGHT, "omega_h", 0.3, 0.9, sized(25, 121), 400, 100),
    "Duffing": ("duffing", DUFFING, "gamma", 0.20, 0.30, sized(21, 101), 300, 200),
}


@pytest.fixture(scope="module", params=list(CASES))
def pair(request, tmp_path_factory):
    model, values, param, a, b, n, transient, record = CASES[request.param]
    inst = cfdyn.model(model, **values)
    d = tmp_path_factory.mktemp("settle")
    out = {}
    for settle in (False, True):
        camp = cfdyn.sweep(inst, param, np.linspace(a, b, n), d / f"{int(settle)}.h5",
                           direction="both", transient=transient, record=record, workers=1,
                           settle=settle)
        out[settle] = camp.to_xarray().load()
    return request.param, out[False], out[True]


def _cycle_distance(a, b, n):
    """The largest difference of two section sequences of a period-n orbit, ``b`` shifted
    cyclically to fit ``a`` best: after a point that settles in neither run (its state
    depends on every rounding before it), the next orbit may be entered at another phase."""
    a, b = a[np.isfinite(a)], b[np.isfinite(b)]
    m = min(a.size, b.size) - n
    return min(np.max(np.abs(a[:m] - b[k:k + m])) for k in range(n))


@pytest.mark.slow
def test_settled_sweep_has_the_fixed_labels_periods_regimes_and_sections(pair):
    """Every point: the same label, period and contact regime as after the full transient;
    at periodic points the same sections within 1e-7 of the attractor's extent in delta/b
    (each settled transient ends within 1e-8; the classification tolerance is 1e-5; a chaotic
    attractor's samples depend on every rounding before them).  The paper's gear settles
    within a few periods everywhere; the bubble, the folds and the cascade need longer near
    their bifurcations, and chaotic points run the whole transient."""
    name, fixed, settled = pair
    for k in ("label", "period", "regime"):
        assert (fixed[k] == settled[k]).all(), (name, k)
    extent = (fixed.max_delta - fixed.min_delta).values
    for idx in np.ndindex(extent.shape):
        n = int(fixed.period.values[idx])
        if n > 0:  # the same cycle, entered at any of its phases (see _cycle_distance)
            d = _cycle_distance(fixed.sections.values[idx], settled.sections.values[idx], n)
            assert d <= 1e-7 * extent[idx], (name, idx, d / extent[idx])
    periods = settled.transient_periods.values
    assert (fixed.settled.values == 0).all()
    # a point that ran less than the whole transient settled (and the others did not, or
    # settled exactly at the maximum)
    assert (settled.settled.values[periods < fixed.transient_periods.values] == 1).all()
    chaotic = settled.label.values == "chaotic"
    # the fixed run's own transient: the case's, or the floor of 400 mesh periods
    assert (periods[chaotic] == fixed.transient_periods.values[chaotic]).all()
    if name == "paper":
        assert periods.max() <= 12  # the largest multiplier is below 0.06 everywhere
    else:
        assert periods.max() > 2 * periods.min()  # longer near the bifurcations


def test_a_record_that_disagrees_runs_the_full_transient(monkeypatch, tmp_path):
    """A test fooled into 'settled at period 1' on the chaotic Duffing point: the record is
    chaotic, so the point is computed again with the full transient, equal to the fixed run,
    marked not settled and with the reason."""
    inst = cfdyn.model("duffing", **DUFFING)
    values = [0.30]
    fixed = cfdyn.sweep(inst, "gamma", values, tmp_path / "f.h5", direction="up",
                        transient=200, record=64, workers=1, settle=False).to_xarray()
    monkeypatch.setattr(settling, "check_settled",
                        lambda p, e, r: settling.Check(True, 1, 0.0, 0.0))
    fooled = cfdyn.sweep(inst, "gamma", values, tmp_path / "s.h5", direction="up",
                         transient=200, record=64, workers=1, settle=True).to_xarray()
    assert str(fooled.label.values[0, 0]) == "chaotic" == str(fixed.label.values[0, 0])
    assert np.array_equal(fooled.sections.values, fixed.sections.values, equal_nan=True)
    assert int(fooled.settled.values[0, 0]) == 0
    assert int(fooled.transient_periods.values[0, 0]) == 400  # the floor of 400 mesh periods
    assert "ran the full 400" in str(fooled.reason.values[0, 0])


def test_file_before_the_rule_resumes_with_fixed_transients(tmp_path):
    """A campaign file without the rule's attribute (written before it) is read with
    ``settle`` off, so a resume continues it as it was computed (the point it computes runs
    the whole transient); a new file has it on."""
    from cfdyn.campaign.runner import SETTLE_ATTR, load_campaign

    inst = cfdyn.model("sdof", **LIGHT)
    path = tmp_path / "c.h5"
    cfdyn.sweep(inst, "omega_h", [0.5, 0.6], path, direction="up", transient=40, record=20,
                workers=1)
    assert load_campaign(path).spec.settle
    with h5py.File(path, "a") as f:  # as a file before the rule: no attribute, no spec line
        del f.attrs[SETTLE_ATTR]
        text = "".join(line for line in f.attrs["spec"].splitlines(keepends=True)
                       if not line.startswith("settle ="))
        f.attrs["spec"] = text
        f.attrs["spec_sha256"] = hashlib.sha256(text.encode()).hexdigest()
        for name in ("transient_periods", "settled"):
            del f[f"points/{name}"]
        f["points/status"][0, 1] = 0  # its last point still to do
    old = load_campaign(path)
    assert not old.spec.settle
    ds = cfdyn.open_campaign(path).to_xarray()
    assert (ds.transient_periods.values == -1).all() and (ds.settled.values == -1).all()
    cfdyn.resume(path, workers=1)  # the point computed on resume: fixed, as the file began
    ds = cfdyn.open_campaign(path).to_xarray()
    assert int(ds.settled.values[0, 1]) == 0 and int(ds.transient_periods.values[0, 1]) == 400
    assert int(ds.transient_periods.values[0, 0]) == -1


def test_sweep_method_limits_agree_with_and_without_settling():
    """The sweep method's band ends (the sdof pair under a harmonic force, test_bands' issue
    case) are the same with settled trials as with fixed ones, within the tolerance."""
    inst = cfdyn.model("sdof", zeta=0.05, F_m=0.12, F_a=0.028, kappa="", psi="", e_r=0.0)
    res = {s: cfdyn.limit(inst, omega_range=(0.5, 1.5), method="sweep", settle=s)
           for s in (False, True)}

    def ends(r):
        return sorted((b.kind, b.direction, b.low.omega_h, b.high.omega_h) for b in r.bands)

    a, b = ends(res[False]), ends(res[True])
    assert [x[:2] for x in a] == [x[:2] for x in b]
    assert np.allclose([x[2:] for x in a], [x[2:] for x in b], atol=2e-3)


def test_cli_settle_options(tmp_path):
    """`classify --settle` names the periods it ran; `bifurcation --fixed-transient` stores
    every point as run to the maximum."""
    out = run_cli("classify", "--model", "sdof", "--omega-h", "0.8", "--settle",
                  "--no-lyapunov", "--periods", "40")
    assert out.returncode == 0, out.stderr
    assert "transient" in out.stdout and "of at most 200 forcing periods" in out.stdout
    h5 = tmp_path / "b.h5"
    res = run_cli("bifurcation", "--model", "sdof", "--start", "0.5", "--stop", "0.6",
                  "--points", "3", "--direction", "up", "--fixed-transient", "--out", h5,
                  "--plot", tmp_path / "b.png", "--workers", "1", "--quiet")
    assert res.returncode == 0, res.stderr
    ds = cfdyn.open_campaign(h5).to_xarray()
    assert (ds.settled.values == 0).all()
    assert (ds.transient_periods.values == 400).all()  # the floor of 400 mesh periods
    assert not dataclasses.asdict(cfdyn.open_campaign(h5).spec)["settle"]
    show = run_cli("campaign", "show", h5)
    assert "fixed transients: 400 to 400 forcing periods (median 400), 0 of 3 points " \
        "settled" in show.stdout, show.stdout




@pytest.mark.parametrize("omega_h", [0.62, 0.83])
def test_default_maximum_settles_a_light_gear(tmp_path, omega_h):
    """The sweeps' default most transient (400 forcing periods, settled) gives a lightly
    damped gear's point the label and sections of a 1200-period fixed transient, where the
    former default of 40 fixed periods labels the transient instead (from rest, these points
    approach their orbit at a multiplier near 0.95 a period: 80 to 300 periods)."""
    m = cfdyn.model("bending-torsion", **LIGHT_GEAR)

    def point(name, **kw):
        c = cfdyn.sweep(m, "omega_h", [omega_h], tmp_path / f"{name}.h5", direction="up",
                        workers=1, **kw)
        sec = np.asarray(c["sections"][0][0])
        return c, c["label"][0][0], sec[np.isfinite(sec)]

    default, label, sec = point("default")
    fixed40, label40, _ = point("fixed40", transient=40, settle=False)
    ref, ref_label, ref_sec = point("long", transient=1200, settle=False)
    assert default.spec.transient == settling.SETTLED_TRANSIENT == 400
    assert fixed40.spec.transient == settling.FIXED_TRANSIENT == 40
    assert label == ref_label == "period-1" and int(default["settled"][0][0]) == 1
    assert 40 < int(default["transient_periods"][0][0]) < 400
    assert label40 != ref_label  # the premise: 40 periods were not enough here
    extent = float(ref["max_delta"][0][0] - ref["min_delta"][0][0])  # of delta/b
    assert sec.size == ref_sec.size == 30
    assert np.max(np.abs(sec - ref_sec)) <= 1e-5 * extent


def test_cli_default_maximum_and_the_unsettled_warning(tmp_path):
    """`bifurcation` stores the settled default (400) unless --fixed-transient (40); a spec
    file without `transient` gets it too; a periodic label on a point that ran its whole
    maximum without settling is named in the report."""
    from cfdyn.campaign.spec import build_spec, spec_from_toml_text

    sets = [a for k, v in LIGHT_GEAR.items() for a in ("--set", f"{k}={v}")]
    common = ["bifurcation", "--values", "0.83", "--direction", "up", "--workers", "1",
              "--quiet", *sets]
    runs = {}
    for name, extra in (("default", []), ("short", ["--transient", "40"]),
                        ("fixed", ["--fixed-transient"])):
        h5 = tmp_path / f"{name}.h5"
        runs[name] = run_cli(*common, *extra, "--out", h5, "--plot", tmp_path / f"{name}.png")
        assert runs[name].returncode == 0, runs[name].stderr
        runs[name].spec = cfdyn.open_campaign(h5).spec
    assert runs["default"].spec.transient == 400 and runs["default"].spec.settle
    assert runs["fixed"].spec.transient == 40 and not runs["fixed"].spec.settle
    assert runs["short"].spec.transient == 40 and runs["short"].spec.settle
    warning = "1 point labelled periodic ran all 40 periods of its maximum without settling"
    assert warning in runs["short"].stdout, runs["short"].stdout
    assert "without settling" not in runs["default"].stdout, runs["default"].stdout
    assert "without settling" not in runs["fixed"].stdout  # fixed: nothing was to settle
    # a spec file without `transient` keeps the field's default (a study stores its own
    # text and must read back what it ran); the API's None resolves by the task
    toml = '[[axes]]\nname = "omega_h"\nvalues = [0.5]\n'
    assert spec_from_toml_text(toml).transient == 60
    assert spec_from_toml_text(toml + "[integration]\nsettle = false\n").transient == 60
    axis = [{"name": "omega_h", "values": [0.5]}]
    assert build_spec("bending-torsion", axis, transient=None).transient == 400
    assert build_spec("bending-torsion", axis, transient=None, settle=False).transient == 40
    assert build_spec("bending-torsion", [{"name": "k", "values": [0.1]}], transient=None,
                      task="limit").transient == 40


def test_study_without_transient_runs_again_as_the_same_study(tmp_path):
    """`cfdyn campaign run` of a spec file that leaves `transient` out stores and reads back
    the transient it ran, so that running it again is the same study (nothing to do)."""
    spec = tmp_path / "s.toml"
    spec.write_text('[campaign]\nmodel = "sdof"\n[[axes]]\nname = "omega_h"\n'
                    'values = [0.5, 0.6]\n[sweep]\ndirection = "up"\n')
    results = tmp_path / "results"
    for _ in range(2):
        res = run_cli("campaign", "run", spec, "--results", results, "--workers", "1",
                      "--quiet")
        assert res.returncode == 0, res.stdout + res.stderr
    assert cfdyn.open_campaign(results / "data" / "s.h5").spec.transient == 60


def test_warning_leaves_out_points_computed_again(tmp_path, monkeypatch):
    """A point computed again with the whole transient (its record disagreed) is counted as
    such, not as a periodic point that never settled; a fixed campaign counts none."""
    from cfdyn.campaign.summary import transient_summary

    m = cfdyn.model("bending-torsion")
    fixed = cfdyn.sweep(m, "omega_h", [0.45, 0.5], tmp_path / "f.h5", direction="up",
                        workers=1, settle=False)
    tr = transient_summary(fixed)
    assert tr["settled"] == 0 and tr["unsettled_periodic"] == 0
    monkeypatch.setattr(settling, "record_agrees", lambda transient, period: False)
    again = cfdyn.sweep(m, "omega_h", [0.45, 0.5], tmp_path / "a.h5", direction="up",
                        workers=1)
    tr = transient_summary(again)
    assert tr["run_again"] == 2 and tr["settled"] == 0 and tr["unsettled_periodic"] == 0


def test_settled_transient_is_a_fixed_one_of_its_length():
    """A transient that settled after P periods is, bit for bit, a fixed transient of P
    periods (one step counter): what lets a caller run the classified response again."""
    system = build_system("bending-torsion", 0.45)
    settled = cfdyn.simulate(system, transient=200, periods=2, settle=True)
    p = settled.transient.periods
    assert settled.transient.settled and p < 200
    fixed = cfdyn.simulate(system, transient=p, periods=2)
    assert np.array_equal(settled.states, fixed.states)
    assert np.array_equal(settled.final_state, fixed.final_state)


@pytest.mark.parametrize("disagree", [False, True])
def test_classify_panel_shows_the_classified_transient(tmp_path, monkeypatch, disagree):
    """`classify --settle --plot`: the response panel is drawn from the transient the
    classification ran, also where its record disagreed and it ran the whole transient
    (forced here), not from a transient settled anew."""
    import cfdyn.cli.single as single

    if disagree:
        monkeypatch.setattr(settling, "record_agrees", lambda transient, period: False)
    seen = {}
    monkeypatch.setattr(single, "response_panel",
                        lambda system, record, plot, c=None: seen.update(record=record))
    out = run_cli("classify", "--omega-h", "0.45", "--settle", "--no-lyapunov",
                  "--transient", "60", "--periods", "40", "--plot", tmp_path / "c.png")
    assert out.returncode == 0, out.stderr
    ran = seen["record"].transient.periods
    assert f"transient {ran} of at most 60 forcing periods" in out.stdout, out.stdout
    assert (ran == 60) == disagree
