"""Time-dependent coefficients of the gear models as functions of the pinion angle.

Every coefficient that the equations of motion need (docs/model.md sections 1-5) depends on
time only through the pinion angle ``phi1 = omega1 t`` and the mesh phase; speed enters as the
factors ``nu = omega1/omega_n = omega_h/z1`` and ``nu^2``, applied in the kernel.  So one table
per step phase serves a whole sweep over omega_h at a fixed number of steps per mesh period.

Columns (dimensionless; derivatives are with respect to phi1):

=========  =====================================================================================
C_COS      cos(alpha_n)                                                     (Eq. 10)
C_SIN      sin(alpha_n)
C_DCOS     d cos(alpha_n)/d phi1 = -sin(alpha_n) d alpha_n/d phi1
C_DSIN     d sin(alpha_n)/d phi1 =  cos(alpha_n) d alpha_n/d phi1
C_KBAR     k_m / k_mm: series (Eqs. 26-27) or exact rectangular wave, contact ratio Eq. 28
C_MINV     me0 / me, me = I1 I2 / (I2 rb1^2 + I1 rb2^2)                   (Eq. 32)
C_FA       T2 / (rb2 k_mm b): static part of the nominal mesh force        (docs/model.md 2)
C_FB       I2 omega_n^2 r'(phi1) / (R rb2 k_mm b): inertial part, times nu^2 (Eq. 31)
C_E        e / b = (e0 + e_r cos(Theta + phi_e)) / b                         (Eq. 9)
C_E1       d(e/b)/d phi1, times nu in the kernel
C_E2       d2(e/b)/d phi1^2, times nu^2 in the kernel
=========  =====================================================================================

The evaluator is a numba function of one point so that the table builder and the reference
right-hand side used with scipy (``cfdyn.integrate.reference``) evaluate the very same formulas.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..geometry import pitch_radius_derivatives

C_COS, C_SIN, C_DCOS, C_DSIN, C_KBAR, C_MINV, C_FA, C_FB, C_E, C_E1, C_E2 = range(11)
N_COEF = 11
C_SIDE = N_COEF  # the tables' last column: side hint of the variational equations (0)
N_TABLE = N_COEF + 1

# layout of the constant vector g
(G_K, G_N1, G_ALPHA_U, G_A, G_R, G_I1, G_I2, G_ME0, G_KB, G_T2, G_OMN2, G_EPS_MM, G_NH,
 G_WAVE, G_E0B, G_ERB, G_PHIE, G_NEPS) = range(18)
G_FIXED = 18  # contact-ratio harmonic amplitudes then phases follow

WAVE_SERIES = 0.0
WAVE_RECTANGULAR = 1.0

_pitch = njit(cache=True, nogil=True)(pitch_radius_derivatives)


@njit(cache=True, nogil=True)
def gear_point(phi1, mesh_frac, dth, ddth, left, g, out):
    """Fill ``out[:N_COEF]`` with the coefficients at pinion angle ``phi1``.

    ``mesh_frac`` is the mesh phase in cycles, ``dth, ddth`` the first two derivatives of the
    mesh phase angle Theta with respect to phi1 (``z1, 0`` for the uniform phase), ``left``
    selects the left limit of the rectangular stiffness wave at a jump.
    """
    k = g[G_K]
    rt, r1t, r2t = _pitch(phi1, k, g[G_N1])
    a = g[G_A]
    R = g[G_R]
    alpha = g[G_ALPHA_U] + 0.5 * math.pi - math.atan2(rt, r1t)
    ca = math.cos(alpha)
    sa = math.sin(alpha)
    dal = (rt * r2t - r1t * r1t) / (rt * rt + r1t * r1t)
    rb1 = a * rt * ca
    rb2 = R * ca
    i1 = g[G_I1]
    i2 = g[G_I2]
    kb = g[G_KB]
    out[C_COS] = ca
    out[C_SIN] = sa
    out[C_DCOS] = -sa * dal
    out[C_DSIN] = ca * dal
    out[C_MINV] = g[G_ME0] * (i2 * rb1 * rb1 + i1 * rb2 * rb2) / (i1 * i2)
    out[C_FA] = g[G_T2] / (rb2 * kb)
    out[C_FB] = i2 * g[G_OMN2] * a * r1t / (R * rb2 * kb)

    # contact ratio (Eq. 28) and mesh stiffness (Eqs. 26-27)
    neps = int(g[G_NEPS])
    eps = g[G_EPS_MM]
    for i in range(neps):
        eps += g[G_FIXED + i] * math.cos((i + 1) * phi1 - g[G_FIXED + neps + i])
    m = math.floor(eps)
    d = eps - m
    if g[G_WAVE] == WAVE_RECTANGULAR:
        frac = mesh_frac - math.floor(mesh_frac)
        tol = 1e-9
        if left:
            high = frac > tol and frac < d + tol
        else:
            high = (frac < d - tol or frac > 1.0 - tol) and not abs(frac - d) <= tol
        out[C_KBAR] = (m + 1.0) / eps if high else m / eps
    else:
        theta = 2.0 * math.pi * mesh_frac
        kbar = 1.0
        for i in range(1, int(g[G_NH]) + 1):
            kbar += 2.0 / (i * math.pi * eps) * math.sin(i * math.pi * d) * math.cos(
                i * theta - i * math.pi * d
            )
        out[C_KBAR] = kbar

    # static transmission error (Eq. 9) and its phi1-derivatives
    arg = 2.0 * math.pi * mesh_frac + g[G_PHIE]
    erb = g[G_ERB]
    out[C_E] = g[G_E0B] + erb * math.cos(arg)
    out[C_E1] = -erb * math.sin(arg) * dth
    out[C_E2] = -erb * (math.cos(arg) * dth * dth + math.sin(arg) * ddth)


@njit(cache=True, nogil=True)
def fill_table(phi1, mesh_frac, dth, ddth, left, g, tab):
    """Evaluate ``gear_point`` on flat arrays of points into ``tab`` (points, N_COEF)."""
    for i in range(phi1.shape[0]):
        gear_point(phi1[i], mesh_frac[i], dth[i], ddth[i], left[i], g, tab[i])


def constants_vector(geom, params, omega_n: float, me0: float) -> np.ndarray:
    """The constant vector ``g`` read by ``gear_point`` (float64, layout G_*)."""
    neps = len(params.eps_amp)
    g = np.zeros(G_FIXED + 2 * neps)
    g[G_K] = params.k
    g[G_N1] = params.n1
    g[G_ALPHA_U] = math.radians(params.alpha_u)
    g[G_A] = geom.a
    g[G_R] = geom.R
    g[G_I1] = params.I1
    g[G_I2] = params.I2
    g[G_ME0] = me0
    g[G_KB] = params.k_mm * params.b
    g[G_T2] = params.T2
    g[G_OMN2] = omega_n**2
    g[G_EPS_MM] = params.eps_mm
    g[G_NH] = params.n_harmonics
    g[G_WAVE] = WAVE_RECTANGULAR if params.stiffness_wave == "rectangular" else WAVE_SERIES
    g[G_E0B] = params.e0 / params.b
    g[G_ERB] = params.e_r / params.b
    g[G_PHIE] = params.phi_e
    g[G_NEPS] = neps
    g[G_FIXED:G_FIXED + neps] = params.eps_amp
    g[G_FIXED + neps:] = params.eps_phase
    return g
