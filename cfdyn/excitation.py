"""Internal excitations: mesh stiffness (Eqs. 26-27), contact ratio (Eq. 28), static
transmission error (Eq. 9) and the forcing period (docs/model.md sections 4 and 7).

Mesh stiffness.  With contact ratio ``eps``, ``m = floor(eps)``, ``d = eps - m`` and
``k_p = k_mm/eps``, the mesh stiffness is the rectangular wave that equals ``(m+1) k_p`` for the
fraction ``d`` of each mesh cycle (starting at mesh phase 0) and ``m k_p`` otherwise.  Its Fourier
series is

    k_m / k_mm = 1 + sum_i (2 / (i pi eps)) sin(i pi d) cos(i theta - i pi d),       (Eqs. 26-27)

which is Eq. 27 with its phase read as ``atan2(1 - cos(2 pi i d), sin(2 pi i d))``; the plain
arctan of the paper rebuilds a wrong wave (docs/model.md section 4).
"""

from __future__ import annotations

import math

import numpy as np


def contact_ratio(phi1, eps_mm: float, eps_amp=(), eps_phase=()):
    """``eps(phi1) = eps_mm + sum_i eps_i cos(i phi1 - sigma_i)`` (Eq. 28)."""
    phi1 = np.asarray(phi1, dtype=float)
    eps = np.full_like(phi1, eps_mm)
    for i, (amp, sig) in enumerate(zip(eps_amp, eps_phase, strict=True), start=1):
        eps = eps + amp * np.cos(i * phi1 - sig)
    return eps


def stiffness_harmonics(eps: float, n_harmonics: int) -> tuple[np.ndarray, np.ndarray]:
    """Amplitudes ``k_i/k_mm`` and phases ``phi_i`` of Eq. 26 for a constant contact ratio.

    ``k_i/k_mm = (2/(i pi eps)) |sin(i pi d)|`` and ``phi_i = atan2(1 - cos 2 pi i d,
    sin 2 pi i d)`` (Eq. 27 read with the sign kept).  For eps = 1.6: 0.37841, 0.11694, ...
    """
    m = math.floor(eps)
    d = eps - m
    i = np.arange(1, n_harmonics + 1)
    amp = np.sqrt(2.0 - 2.0 * np.cos(2.0 * np.pi * i * d)) / (i * np.pi * eps)
    phase = np.arctan2(1.0 - np.cos(2.0 * np.pi * i * d), np.sin(2.0 * np.pi * i * d))
    return amp, phase


def stiffness_series(mesh_frac, eps, n_harmonics: int):
    """Normalised mesh stiffness ``k_m/k_mm`` from the N-term series (Eq. 26).

    ``mesh_frac`` is the mesh phase in cycles (theta / 2 pi); ``eps`` may vary with it.
    """
    theta = 2.0 * np.pi * np.asarray(mesh_frac, dtype=float)
    eps = np.broadcast_to(np.asarray(eps, dtype=float), theta.shape)
    d = eps - np.floor(eps)
    out = np.ones_like(theta)
    for i in range(1, n_harmonics + 1):
        out = out + 2.0 / (i * np.pi * eps) * np.sin(i * np.pi * d) * np.cos(
            i * theta - i * np.pi * d
        )
    return out


def stiffness_rectangular(mesh_frac, eps, side: str = "right"):
    """The exact rectangular wave ``k_m/k_mm`` (docs/model.md section 4).

    It is ``(m+1)/eps`` on ``[0, d)`` of each mesh cycle and ``m/eps`` on ``[d, 1)``.  At a jump
    the value is the limit from the ``side`` given ("right" or "left"), so a fixed-step
    integrator that places its stage points on the jump sees the correct side in each step.
    """
    frac = np.mod(np.asarray(mesh_frac, dtype=float), 1.0)
    eps = np.broadcast_to(np.asarray(eps, dtype=float), frac.shape)
    m = np.floor(eps)
    d = eps - m
    tol = 1e-9
    if side == "right":
        # right limits: high on [0, d)
        high = (frac < d - tol) | (frac > 1.0 - tol)
        high &= ~(np.abs(frac - d) <= tol)
    elif side == "left":
        # left limits: high on (0, d]
        high = (frac > tol) & (frac < d + tol)
    else:
        raise ValueError(f"side must be 'left' or 'right', not {side!r}")
    return np.where(high, (m + 1.0) / eps, m / eps)


def forcing_period_in_mesh_periods(z1: int, n1: int, k: float, eps_amp=()) -> int:
    """Smallest period shared by every active excitation, in mesh periods (docs/model.md 7).

    Mesh-rate excitations have period 1 (mesh periods); the pitch curve repeats every ``z1/n1``
    mesh periods when ``k > 0``; contact-ratio harmonic ``i`` every ``z1/i``.  The common period
    is ``z1 / gcd(z1, n1 [if k > 0], i for active harmonics)``; 1 when only mesh-rate terms act.
    """
    divisors = []
    if k > 0.0:
        divisors.append(n1)
    divisors += [i for i, a in enumerate(eps_amp, start=1) if a != 0.0]
    if not divisors:
        return 1
    g = z1
    for d in divisors:
        g = math.gcd(g, d)
    return z1 // g
