"""Analyses against mathematics and published values (issue 3)."""

import numpy as np
import pytest

from cfdyn.analysis.classify import classify, decide, off_grid_lines, repeat_period
from cfdyn.analysis.contact import DOUBLE_SIDED, NO_IMPACT, SINGLE_SIDED, contact_regime
from cfdyn.analysis.lyapunov import largest_lyapunov_benettin, lyapunov_spectrum
from cfdyn.analysis.poincare import maxima_section, stroboscopic
from cfdyn.analysis.spectrum import amplitude_spectrum, label_line
from cfdyn.analysis.zero_one import zero_one_test
from cfdyn.models import build_system

LINEAR = {"F_m": 2.0, "e_r": 0.1, "kappa": "", "psi": "", "zeta": 0.05, "phi_e": 0.4}


def linear_steady_state(w, p=LINEAR):
    """delta'' + 2 zeta delta' + (delta - 1) = F_m + e_r w^2 cos(w tau + phi): in permanent
    contact the steady state is 1 + F_m + Re(A e^{i(w tau + phi)}), A = e_r w^2/(1 - w^2 + 2 i
    zeta w)."""
    A = p["e_r"] * w**2 / (1 - w**2 + 2j * p["zeta"] * w)
    return A


def test_lorenz_spectrum_published_values():
    """Lorenz (10, 28, 8/3): (0.906, 0, -14.57) (e.g. Sprott, Chaos and Time-Series Analysis,
    2003): first within 2 %, second within 0.01, third within 1 %, and the sum equal to the
    divergence -(sigma + 1 + beta) = -13.667 (to 1e-4: RK4's own error in the strongly
    contracting direction is about 1e-4 per unit time at dt = 0.01, 16 times less at 0.005)."""
    s = build_system("lorenz", None)  # dt = 0.005
    res = lyapunov_spectrum(s, transient=50, periods=4000)
    l1, l2, l3 = res.exponents
    assert l1 == pytest.approx(0.906, rel=0.02)
    assert abs(l2) < 0.01
    assert l3 == pytest.approx(-14.57, rel=0.01)
    assert res.exponents.sum() == pytest.approx(-(10 + 1 + 8 / 3), abs=1e-4)


@pytest.mark.parametrize("w", [0.5, 1.8])
def test_sdof_exponents_sum_to_minus_two_zeta(w):
    """The flow's divergence is -2 zeta everywhere (impacts included), so the exponents of the
    sdof gear pair sum to -2 zeta."""
    s = build_system("sdof", w)
    res = lyapunov_spectrum(s, transient=50, periods=300)
    assert res.exponents.sum() == pytest.approx(-2 * s.params.zeta, abs=1e-6)


def test_benettin_agrees_with_variational_on_chaotic_duffing():
    """Two independent estimates of the largest exponent of the chaotic Duffing oscillator
    (delta 0.3, alpha -1, beta 1, gamma 0.5, omega 1.2) agree within 10 % after 1500 periods
    (both converge like 1/T; the tolerance is their observed spread)."""
    s = build_system("duffing", None)
    var = lyapunov_spectrum(s, n_exponents=1, transient=50, periods=1500)
    ben = largest_lyapunov_benettin(s, transient=50, periods=1500)
    assert var.largest > 0.05
    assert ben.largest == pytest.approx(var.largest, rel=0.1)


def test_stroboscopic_fixed_point_of_forced_linear_oscillator():
    """In permanent contact the sdof gear pair is a forced linear oscillator; its section at
    the forcing period is the analytic steady state (delta, delta') at phase phi_e."""
    w = 0.5
    s = build_system("sdof", w, LINEAR)
    sec = stroboscopic(s, transient=60, periods=5)
    A = linear_steady_state(w) * np.exp(1j * LINEAR["phi_e"])
    np.testing.assert_allclose(sec.delta, 1 + LINEAR["F_m"] + A.real, atol=1e-9)
    np.testing.assert_allclose(sec.ddelta, (1j * w * A).real, atol=1e-9)
    assert np.all(sec.delta > 1.0)


def test_maxima_section_is_as_accurate_as_the_integrator():
    """The hyperplane d(delta)/dtau = 0 (downward) is met at the analytic maximum
    1 + F_m + |A| of the linear steady state, to 1e-9, and at the right times."""
    w = 0.5
    s = build_system("sdof", w, LINEAR)
    sec = maxima_section(s, transient=60, periods=5)
    A = linear_steady_state(w)
    assert len(sec) == 5
    np.testing.assert_allclose(sec.delta, 1 + LINEAR["F_m"] + abs(A), atol=1e-9)
    np.testing.assert_allclose(sec.ddelta, 0.0, atol=1e-9)
    phase = (w * sec.tau + LINEAR["phi_e"] + np.angle(A)) % (2 * np.pi)
    np.testing.assert_allclose(np.minimum(phase, 2 * np.pi - phase), 0.0, atol=1e-8)


def test_pure_tone_frequency_amplitude_and_parseval():
    """A tone of 3 cycles per mesh period over whole periods: one line of the right amplitude;
    Parseval: mean square = A_0^2 + sum A_k^2 / 2."""
    spm, n_mesh = 32, 20
    t = np.arange(spm * n_mesh) / spm
    x = 0.7 + 1.3 * np.cos(2 * np.pi * 3 * t + 0.4) + 0.2 * np.sin(2 * np.pi * 5 * t)
    spec = amplitude_spectrum(x, spm)
    k3 = np.argmin(abs(spec.orders - 3))
    assert spec.amplitude[k3] == pytest.approx(1.3, rel=1e-12)
    assert spec.amplitude[0] == pytest.approx(0.7, rel=1e-12)
    pk = spec.peaks()
    assert [p["order"] for p in pk] == [3.0, 5.0]
    ms = np.mean(x**2)
    assert ms == pytest.approx(spec.amplitude[0] ** 2 + np.sum(spec.amplitude[1:] ** 2) / 2)
    hann = amplitude_spectrum(x, spm, window="hann")
    assert hann.amplitude[k3] == pytest.approx(1.3, rel=1e-9)  # coherent gain corrected


def test_line_labels_in_mesh_orders():
    assert label_line(2.0, 18, 1 / 36) == "2 x f_m"
    assert label_line(1 + 2 / 18, 18, 1 / 36) == "1 x f_m + 2 x f_1"
    assert label_line(1 / 18, 18, 1 / 36) == "1 x f_1"
    assert "not a mesh" in label_line(0.5 * np.sqrt(2), 18, 1e-4)


def test_zero_one_regular_and_chaotic():
    """K near 0 on a quasi-periodic series, near 1 on the chaotic logistic map (r = 3.97)."""
    n = np.arange(2000)
    regular = np.cos(2 * np.pi * n * (np.sqrt(5) - 1) / 2) + 0.5 * np.cos(0.3 * n)
    x = np.empty(2000)
    x[0] = 0.3
    for i in range(1, 2000):
        x[i] = 3.97 * x[i - 1] * (1 - x[i - 1])
    assert zero_one_test(regular) < 0.1
    assert zero_one_test(x) > 0.9
    assert zero_one_test(np.ones(100)) == 0.0


def test_classify_period_two_and_chaos_of_duffing():
    """Duffing's period-doubling route (delta 0.3, alpha -1, beta 1, omega 1.2): period-2 at
    gamma = 0.27 and chaos at gamma = 0.5, each with agreeing evidence."""
    c2 = classify(build_system("duffing", None, {"gamma": 0.27}), periods=200)
    assert c2.label == "period-2" and c2.confidence == "high"
    assert c2.lyapunov_per_period < 0 and c2.off_grid_lines == 0
    cc = classify(build_system("duffing", None, {"gamma": 0.5}), periods=300)
    assert cc.label == "chaotic" and cc.confidence == "high"
    assert cc.zero_one_K > 0.8


def test_classify_quasi_periodic_signal():
    """Stroboscopic samples of two incommensurate frequencies: no repeat, spectral lines off the
    forcing grid, K near 0; with a zero largest exponent the decision is quasi-periodic."""
    n = np.arange(400)
    pts = np.column_stack([np.cos(2 * np.pi * n / np.sqrt(2)), np.sin(2 * np.pi * n / np.sqrt(2))])
    assert repeat_period(pts, 32, 1e-5) is None
    t = np.arange(400 * 16) / 16
    signal = np.cos(2 * np.pi * t) + 0.5 * np.cos(2 * np.pi * t / np.sqrt(2))
    off = off_grid_lines(signal, 16, 400, None)
    K = zero_one_test(pts[:, 0])
    assert off > 0 and K < 0.2
    label, disagree = decide(None, 0.0, 1e-3, K, off, 32)
    assert label == "quasi-periodic" and not disagree


def test_classify_default_gear_is_period_one():
    """The paper's gear at omega_h = 0.3 repeats after one forcing period (18 mesh periods):
    period-1 with a negative exponent, although it is not periodic in mesh periods."""
    s = build_system("bending-torsion", 0.3)
    c = classify(s, transient=50, periods=60)
    assert c.label == "period-1" and c.contact["regime"] == NO_IMPACT
    mesh = stroboscopic(s, transient=50, periods=3, at="mesh")
    assert repeat_period(mesh.states, 17, 1e-5) is None  # not periodic in mesh periods


def test_contact_regimes_on_constructed_trajectories():
    t = np.linspace(0, 1, 1000, endpoint=False)
    assert contact_regime(1.5 + 0.2 * np.sin(2 * np.pi * t)).regime == NO_IMPACT
    one = contact_regime(1.0 + 0.8 * np.sin(2 * np.pi * t))
    assert one.regime == SINGLE_SIDED
    assert one.fraction_drive == pytest.approx(0.5, abs=2e-3)
    assert one.fraction_back == 0.0
    two = contact_regime(2.0 * np.sin(2 * np.pi * t))
    assert two.regime == DOUBLE_SIDED
    # |2 sin| > 1 on 2/3 of the period: 1/3 drive, 1/3 back
    assert two.fraction_back == pytest.approx(1 / 3, abs=2e-3)
    assert two.fraction_separated == pytest.approx(1 / 3, abs=4e-3)


def test_separation_onset_matches_the_closed_form_of_the_linear_sdof():
    """In permanent contact (constant stiffness) the sdof gear pair is linear:
    delta = 1 + F_m + |A| cos(...), |A| = e_r w^2 / sqrt((1 - w^2)^2 + (2 zeta w)^2).  The
    teeth first separate, sweeping up, where |A(w)| = F_m; cfdyn limit must find that onset to
    its tolerance."""
    from scipy.optimize import brentq

    from cfdyn.analysis.limits import SEPARATION
    from cfdyn.analysis.sweep_limit import find_limits

    p = {"F_m": 0.1, "e_r": 0.1, "zeta": 0.05, "kappa": "", "psi": ""}

    def amp(w):
        return p["e_r"] * w**2 / np.hypot(1 - w**2, 2 * p["zeta"] * w) - p["F_m"]

    w_s = brentq(amp, 0.3, 0.95, xtol=1e-14)
    tol = 2e-4
    res = find_limits("sdof", values=p, omega_range=(0.4, 0.9), tol=tol, coarse_step=0.05,
                      classify_sides=False)
    b = res.get(SEPARATION, "up")
    assert b.bracket[0] <= w_s + 1e-6 and w_s - 1e-6 <= b.bracket[1]
    assert abs(b.omega_h - w_s) <= tol


def test_no_reverse_contact_in_range_is_said_not_invented():
    from cfdyn.analysis.sweep_limit import find_limits

    res = find_limits("bending-torsion", omega_range=(0.1, 0.3), coarse_step=0.1,
                      classify_sides=False)
    assert res.limit_up is None and res.limit_down is None
    assert any("no reverse contact" in m for m in res.messages)


def test_gear_exponents_negative_for_a_periodic_response():
    """The default gear at omega_h = 0.3 is a stable forced response: all exponents < 0 and
    their sum equals the mean trace of the Jacobian (independently averaged here)."""
    s = build_system("torsional", 0.3)
    res = lyapunov_spectrum(s, transient=20, periods=50)
    assert np.all(res.exponents < 0)
    from cfdyn.models.gear_coefficients import C_MINV

    trace = -s.prm[2] * np.mean(s.table[:, :, C_MINV] @ np.array([1, 4, 1]) / 6)
    assert res.exponents.sum() == pytest.approx(trace, rel=1e-6)
