"""Geometry (docs/model.md section 1): closed forms, arc-length closure, domain checks."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from cfdyn.errors import GeometryError, ParameterError
from cfdyn.geometry import PitchGeometry
from cfdyn.params import make_params


def geom(k, n1=1, z1=18, z2=36, m=4e-3, alpha_u=20.0):
    return PitchGeometry(m, z1, z2, n1, k, math.radians(alpha_u))


def test_face_gear_closed_forms():
    """k = 0 is a face gear: a = m z1/2, R = m z2/2, alpha_n = alpha_u everywhere."""
    g = geom(0.0)
    assert g.a == pytest.approx(4e-3 * 18 / 2, rel=1e-14)
    assert g.R == pytest.approx(4e-3 * 36 / 2, rel=1e-14)
    phi = np.linspace(0, 2 * np.pi, 50)
    np.testing.assert_allclose(g.pressure_angle(phi), math.radians(20.0), rtol=0, atol=1e-15)


@pytest.mark.parametrize("k,n1", [(0.1, 1), (0.3, 1), (0.1, 2), (0.1, 3), (0.6, 1)])
def test_arc_length_closes_on_z1_pitches(k, n1):
    """The pitch curve's length over one turn is z1 circular pitches, pi m z1, to 1e-10."""
    g = geom(k, n1)

    def ds(phi):
        r, r1, _ = g.radius_derivatives(phi)
        return math.hypot(r, r1)

    length, _ = quad(ds, 0.0, 2 * np.pi, epsabs=0, epsrel=1e-13, limit=400)
    assert length == pytest.approx(np.pi * 4e-3 * 18, rel=1e-10)


@pytest.mark.parametrize("k,n1,z2", [(0.1, 1, 36), (0.3, 1, 36), (0.1, 2, 36), (0.2, 3, 36)])
def test_wheel_radius_closed_form_against_quadrature(k, n1, z2):
    """R = (n2/2pi) integral_0^{2pi/n1} r dphi (Eq. 2) equals (n2/n1) a sqrt(1-k^2)."""
    g = geom(k, n1, z2=z2)
    integral, _ = quad(g.radius, 0.0, 2 * np.pi / n1, epsabs=0, epsrel=1e-13)
    assert g.R == pytest.approx(g.n2 / (2 * np.pi) * integral, rel=1e-11)


def test_pressure_angle_rate_matches_finite_difference():
    """d alpha_n/d phi (used for delta') is the derivative of Eq. 10."""
    g = geom(0.3)
    phi = np.linspace(0.1, 6.0, 7)
    h = 1e-6
    fd = (g.pressure_angle(phi + h) - g.pressure_angle(phi - h)) / (2 * h)
    np.testing.assert_allclose(g.pressure_angle_rate(phi), fd, rtol=1e-7, atol=1e-9)


def test_pressure_angle_extremes_closed_form():
    """alpha_n - alpha_u = atan(r'/r) peaks at atan(k n1/sqrt(1-k^2)) where cos(n1 phi) = k."""
    k, n1 = 0.3, 1
    g = geom(k, n1)
    lo, hi = g.ranges(points=20000)["alpha_n_deg"]
    expect = math.degrees(math.atan(k * n1 / math.sqrt(1 - k * k)))
    assert hi - 20.0 == pytest.approx(expect, abs=1e-4)
    assert 20.0 - lo == pytest.approx(expect, abs=1e-4)


def test_negative_pressure_angle_is_refused():
    """n1 = 2, k = 0.2 gives a negative pressure angle (docs/model.md section 1)."""
    with pytest.raises(GeometryError, match="pressure angle"):
        make_params("bending-torsion", {"n1": 2, "k": 0.2})


def test_concave_pitch_curve_is_refused():
    """n1 = 3, k = 0.2 gives a concave pitch curve (docs/model.md section 1)."""
    with pytest.raises(GeometryError, match="not convex"):
        make_params("bending-torsion", {"n1": 3, "k": 0.2})


def test_invalid_geometry_runs_only_when_asked_and_keeps_the_warning():
    p = make_params("bending-torsion", {"n1": 2, "k": 0.2, "allow_invalid_geometry": "true"})
    warnings = p.check()
    assert warnings and "pressure angle" in warnings[0]


def test_tooth_numbers_must_give_whole_n2():
    with pytest.raises(ParameterError, match="n2"):
        make_params("bending-torsion", {"z2": 37})


def test_arc_length_phase_against_quadrature():
    """s(phi) = S(phi)/S(2 pi) from the Fourier expansion equals direct quadrature; its
    derivative is the normalised arc-length integrand (used by mesh_phase=arc-length)."""
    from cfdyn.geometry import arc_length_phase, pitch_radius_derivatives

    k, n1 = 0.3, 1

    def g(phi):
        r, r1, _ = pitch_radius_derivatives(phi, k, n1)
        return math.hypot(r, r1)

    total, _ = quad(g, 0, 2 * np.pi, epsabs=0, epsrel=1e-13, limit=200)
    phi = np.array([0.0, 0.7, 2.0, np.pi, 5.5, 2 * np.pi])
    s, s1, s2 = arc_length_phase(phi, k, n1)
    expect = [quad(g, 0, p, epsabs=0, epsrel=1e-13, limit=200)[0] / total for p in phi]
    np.testing.assert_allclose(s, expect, atol=1e-12)
    np.testing.assert_allclose(s1, [g(p) / total for p in phi], rtol=1e-11)
    h = 1e-5
    fd = (arc_length_phase(phi + h, k, n1)[1] - arc_length_phase(phi - h, k, n1)[1]) / (2 * h)
    np.testing.assert_allclose(s2, fd, atol=1e-8)
