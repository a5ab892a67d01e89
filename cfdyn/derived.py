"""Derived quantities of a gear pair: scales of the dimensionless form (docs/model.md section 5).

* ``me0 = I1 I2 / (I2 rb1_0^2 + I1 rb2_0^2)`` with the mean radius ``a sqrt(1 - k^2)`` and
  ``alpha_u``: ``rb1_0 = a sqrt(1-k^2) cos(alpha_u)``, ``rb2_0 = R cos(alpha_u)`` (Eq. 32 frozen);
* ``omega_n = sqrt(k_mm / me0)``, ``tau = omega_n t``, ``omega_h = Omega_h / omega_n``;
* ``zeta_m = c_m / (2 me0 omega_n)``;
* the pinion speed ``n_rpm = 60 omega_h omega_n / (2 pi z1)`` (since ``Omega_h = z1 omega1``);
* the static mesh force ``F_s = T2 / rb2_0`` and deflection ``delta_s = b + F_s / k_mm``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

from .excitation import forcing_period_in_mesh_periods, stiffness_harmonics
from .geometry import PitchGeometry
from .params import GearParams


@dataclass(frozen=True)
class GearScales:
    """Geometry and scales of one validated ``GearParams``."""

    params: GearParams

    @cached_property
    def geometry(self) -> PitchGeometry:
        p = self.params
        return PitchGeometry(p.module, p.z1, p.z2, p.n1, p.k, math.radians(p.alpha_u))

    @cached_property
    def rb1_0(self) -> float:
        return self.geometry.mean_radius * math.cos(self.geometry.alpha_u)

    @cached_property
    def rb2_0(self) -> float:
        return self.geometry.R * math.cos(self.geometry.alpha_u)

    @cached_property
    def me0(self) -> float:
        """Reference equivalent mass [kg]."""
        p = self.params
        return p.I1 * p.I2 / (p.I2 * self.rb1_0**2 + p.I1 * self.rb2_0**2)

    @cached_property
    def omega_n(self) -> float:
        """Time scale ``sqrt(k_mm/me0)`` [rad/s]."""
        return math.sqrt(self.params.k_mm / self.me0)

    @cached_property
    def zeta_m(self) -> float:
        """Mesh damping ratio ``c_m / (2 me0 omega_n)``."""
        return self.params.damping("c_m") / (2.0 * self.me0 * self.omega_n)

    @cached_property
    def static_force(self) -> float:
        """Static mesh force ``T2 / rb2_0`` [N]."""
        return self.params.T2 / self.rb2_0

    @cached_property
    def static_deflection(self) -> float:
        """Static deflection ``b + F_s / k_mm`` [m] (drive-side contact)."""
        return self.params.b + self.static_force / self.params.k_mm

    @cached_property
    def rpm_per_omega_h(self) -> float:
        """Pinion speed [rpm] per unit omega_h: ``60 omega_n / (2 pi z1)``."""
        return 60.0 * self.omega_n / (2.0 * math.pi * self.params.z1)

    @cached_property
    def mesh_per_period(self) -> int:
        """Forcing period in mesh periods (docs/model.md section 7)."""
        p = self.params
        return forcing_period_in_mesh_periods(p.z1, p.n1, p.k, p.eps_amp)

    def rpm(self, omega_h: float) -> float:
        return omega_h * self.rpm_per_omega_h

    def omega_h_from_rpm(self, rpm: float) -> float:
        return rpm / self.rpm_per_omega_h

    def summary(self) -> dict:
        """The derived quantities of ``cfdyn info`` (SI units, angles in degrees)."""
        g = self.geometry
        p = self.params
        ranges = g.ranges()
        amp, phase = stiffness_harmonics(p.eps_mm, p.n_harmonics)
        return {
            "a_m": g.a,
            "R_m": g.R,
            "n2": g.n2,
            "r_range_m": ranges["r"],
            "alpha_n_range_deg": ranges["alpha_n_deg"],
            "rb1_range_m": ranges["rb1"],
            "rb2_range_m": ranges["rb2"],
            "ratio_i12_range": ranges["ratio_i12"],
            "me0_kg": self.me0,
            "omega_n_rad_s": self.omega_n,
            "zeta_m": self.zeta_m,
            "static_mesh_force_N": self.static_force,
            "static_deflection_m": self.static_deflection,
            "static_deflection_over_b": self.static_deflection / p.b,
            "rpm_per_omega_h": self.rpm_per_omega_h,
            # the pinion's mean torque over a turn: T1 = T2 z1 / z2 (cfdyn.units; --set T1)
            "pinion_torque_T1_Nm": p.T2 * p.z1 / p.z2,
            "mean_ratio_z2_over_z1": p.z2 / p.z1,
            "forcing_period_mesh_periods": self.mesh_per_period,
            "stiffness_harmonics_over_kmm": [float(x) for x in amp],
            "stiffness_phases_rad": [float(x) for x in phase],
        }
