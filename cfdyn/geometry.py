"""Geometry of the curve-face gear pair (paper Eqs. 1, 2 and 10; docs/model.md section 1).

The non-cylindrical pinion of order ``n1`` has the pitch curve

    r(phi) = a (1 - k^2) / (1 - k cos(n1 phi)),                       (Eq. 2, corrected)

(the paper prints Eq. 2 upside down; Eq. 31 only follows from this form).  ``a`` closes the
pitch curve on ``z1`` circular pitches, ``integral_0^2pi sqrt(r^2 + r'^2) dphi = pi m z1``.
The wheel's cylinder radius is the closed form of Eq. 2, ``R = (n2/n1) a sqrt(1 - k^2)``, and
the pressure angle is Eq. 10, ``alpha_n = alpha_u + pi/2 - atan2(r, r')``.  Moment arms are
``rb1 = r cos(alpha_n)`` and ``rb2 = R cos(alpha_n)`` so that ``rb1/rb2 = r/R`` matches the
rolling kinematics ``r omega1 = R omega2`` (docs/model.md section 1).

All functions are plain numpy: they run once per parameter set, never inside a kernel.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

# Points of the periodic trapezoidal rule used for the arc length: the integrand is analytic and
# periodic, so the rule converges geometrically (1e-15 long before 4096 points for k < 0.9).
_ARC_POINTS = 4096


def pitch_radius(phi, k: float, n1: int):
    """Pitch radius in units of ``a``: ``r/a = (1 - k^2) / (1 - k cos(n1 phi))`` (Eq. 2)."""
    return (1.0 - k * k) / (1.0 - k * np.cos(n1 * phi))


def pitch_radius_derivatives(phi, k: float, n1: int):
    """``(r, dr/dphi, d2r/dphi2)`` in units of ``a``, analytic derivatives of Eq. 2."""
    c = np.cos(n1 * phi)
    s = np.sin(n1 * phi)
    q = 1.0 - k * c
    num = 1.0 - k * k
    r = num / q
    dq = k * n1 * s
    d2q = k * n1 * n1 * c
    r1 = -num * dq / q**2
    r2 = -num * (d2q * q - 2.0 * dq * dq) / q**3
    return r, r1, r2


def arc_length_integral(k: float, n1: int, points: int = _ARC_POINTS) -> float:
    """``J(k, n1) = integral_0^2pi sqrt(r~^2 + r~'^2) dphi`` with ``r~ = r/a`` (docs/model.md 1)."""
    phi = 2.0 * np.pi * np.arange(points) / points
    r, r1, _ = pitch_radius_derivatives(phi, k, n1)
    return float(2.0 * np.pi * np.mean(np.sqrt(r * r + r1 * r1)))


def pressure_angle(phi, k: float, n1: int, alpha_u: float):
    """Pressure angle ``alpha_n = alpha_u + pi/2 - atan2(r, r')`` in radians (Eq. 10)."""
    r, r1, _ = pitch_radius_derivatives(phi, k, n1)
    return alpha_u + 0.5 * np.pi - np.arctan2(r, r1)


def pressure_angle_rate(phi, k: float, n1: int):
    """``d alpha_n / d phi = (r r'' - r'^2) / (r^2 + r'^2)``, the derivative of Eq. 10."""
    r, r1, r2 = pitch_radius_derivatives(phi, k, n1)
    return (r * r2 - r1 * r1) / (r * r + r1 * r1)


def convexity_margin(phi, k: float, n1: int):
    """``(r^2 + 2 r'^2 - r r'') / a^2``: positive everywhere on a convex pitch curve."""
    r, r1, r2 = pitch_radius_derivatives(phi, k, n1)
    return r * r + 2.0 * r1 * r1 - r * r2


@dataclass(frozen=True)
class PitchGeometry:
    """Derived geometry of one gear pair (SI units, angles in radians).

    Parameters
    ----------
    module : float
        Module m [m].
    z1, z2 : int
        Tooth numbers of pinion and wheel.
    n1 : int
        Order of the non-cylindrical pinion (lobes of the pitch curve).
    k : float
        Eccentricity, ``0 <= k < 1``.
    alpha_u : float
        Pressure angle of the gear shaper [rad].
    """

    module: float
    z1: int
    z2: int
    n1: int
    k: float
    alpha_u: float

    @cached_property
    def n2(self) -> float:
        """Order of the curve-face gear, ``n2 = n1 z2 / z1`` (must be whole; checked in params)."""
        return self.n1 * self.z2 / self.z1

    @cached_property
    def a(self) -> float:
        """Pitch-curve scale ``a = pi m z1 / J(k, n1)`` [m] (arc-length closure)."""
        return np.pi * self.module * self.z1 / arc_length_integral(self.k, self.n1)

    @cached_property
    def R(self) -> float:
        """Wheel radius ``R = (n2/n1) a sqrt(1 - k^2)`` [m], closed form of Eq. 2."""
        return self.n2 / self.n1 * self.a * np.sqrt(1.0 - self.k**2)

    @cached_property
    def mean_radius(self) -> float:
        """Mean pitch radius ``a sqrt(1 - k^2)`` [m], used for the reference mass me0."""
        return self.a * np.sqrt(1.0 - self.k**2)

    def radius(self, phi):
        """Pitch radius ``r(phi)`` [m]."""
        return self.a * pitch_radius(phi, self.k, self.n1)

    def radius_derivatives(self, phi):
        """``(r, r', r'')`` [m, m/rad, m/rad^2]."""
        r, r1, r2 = pitch_radius_derivatives(phi, self.k, self.n1)
        return self.a * r, self.a * r1, self.a * r2

    def pressure_angle(self, phi):
        """``alpha_n(phi)`` [rad] (Eq. 10)."""
        return pressure_angle(phi, self.k, self.n1, self.alpha_u)

    def pressure_angle_rate(self, phi):
        """``d alpha_n/d phi`` [1]."""
        return pressure_angle_rate(phi, self.k, self.n1)

    def arms(self, phi):
        """Moment arms ``(rb1, rb2) = (r cos alpha_n, R cos alpha_n)`` [m]."""
        c = np.cos(self.pressure_angle(phi))
        return self.radius(phi) * c, self.R * c

    def sample(self, points: int = 2048):
        """Pitch-curve angle grid over one turn of the pinion, for ranges and checks."""
        return 2.0 * np.pi * np.arange(points) / points

    def ranges(self, points: int = 2048) -> dict[str, tuple[float, float]]:
        """Min and max over a turn of r, alpha_n (deg), rb1, rb2 and the ratio i12 = R/r."""
        phi = self.sample(points)
        r = self.radius(phi)
        alpha = self.pressure_angle(phi)
        rb1, rb2 = self.arms(phi)
        i12 = self.R / r

        def mm(x):
            return float(np.min(x)), float(np.max(x))

        return {
            "r": mm(r),
            "alpha_n_deg": mm(np.degrees(alpha)),
            "rb1": mm(rb1),
            "rb2": mm(rb2),
            "ratio_i12": mm(i12),
        }

    def problems(self, points: int = 4096) -> list[str]:
        """Reasons why this pitch curve cannot mesh (empty when valid).

        Checks convexity (``r^2 + 2 r'^2 - r r'' > 0``) and ``0 < alpha_n < 90 deg`` on a fine grid.
        """
        phi = self.sample(points)
        found = []
        conv = convexity_margin(phi, self.k, self.n1)
        if np.min(conv) <= 0.0:
            found.append(
                f"the pitch curve is not convex for k={self.k:g}, n1={self.n1} "
                f"(min of r^2+2r'^2-r r'' = {np.min(conv):.3g} a^2)"
            )
        alpha = np.degrees(self.pressure_angle(phi))
        if np.min(alpha) <= 0.0 or np.max(alpha) >= 90.0:
            found.append(
                f"the pressure angle leaves (0, 90) deg for k={self.k:g}, n1={self.n1}, "
                f"alpha_u={np.degrees(self.alpha_u):g} deg "
                f"(range {np.min(alpha):.2f} to {np.max(alpha):.2f} deg)"
            )
        return found


def arc_length_phase(phi, k: float, n1: int, points: int = _ARC_POINTS):
    """Arc length along the pitch curve as a fraction of the whole, with its derivatives.

    ``s(phi) = S(phi) / S(2 pi)``, ``S(phi) = integral_0^phi sqrt(r^2 + r'^2)``.  The integrand is
    periodic and analytic, so it is expanded in a Fourier series (FFT on ``points`` nodes) and
    integrated term by term: spectrally accurate at any ``phi``.  Returns ``(s, ds/dphi,
    d2s/dphi2)``.  Used by the arc-length mesh phase option (docs/model.md section 4).
    """
    nodes = 2.0 * np.pi * np.arange(points) / points
    r, r1, _ = pitch_radius_derivatives(nodes, k, n1)
    g = np.sqrt(r * r + r1 * r1)
    coef = np.fft.rfft(g) / points
    g0 = coef[0].real
    total = 2.0 * np.pi * g0
    m = np.arange(1, coef.size)
    cm = coef[1:]
    # drop the Nyquist term (its sine integral is ill-defined) and negligible tails
    if points % 2 == 0:
        cm = cm[:-1]
        m = m[:-1]
    keep = np.abs(cm) > 1e-18
    cm, m = cm[keep], m[keep]
    phi = np.asarray(phi, dtype=float)
    ph = np.multiply.outer(phi, m)
    # g(phi) = g0 + 2 Re sum c_m e^{i m phi}
    e = np.exp(1j * ph)
    integral = g0 * phi + 2.0 * np.real(np.sum(cm / (1j * m) * (e - 1.0), axis=-1))
    g_val = g0 + 2.0 * np.real(np.sum(cm * e, axis=-1))
    g_der = 2.0 * np.real(np.sum(1j * m * cm * e, axis=-1))
    return integral / total, g_val / total, g_der / total
