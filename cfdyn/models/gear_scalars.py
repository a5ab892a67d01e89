"""The scalar kernel parameters of the two gear models (docs/model.md section 5), layout ``P_*``.

``prm = [nu, nu^2, 2 zeta_m, 2 zeta_x1, 2 zeta_y1, 2 zeta_x2, 2 zeta_y2, kappa_x1, kappa_y1,
kappa_x2, kappa_y2, mu1, mu2]`` with ``nu = omega_h / z1``, ``2 zeta_ij = c_ij / (m_j omega_n)``,
``kappa_ij = k_ij / (m_j omega_n^2)`` and ``mu_j = me0 / m_j``.  The torsional model uses the
first three.
"""

from __future__ import annotations

import numpy as np

(P_NU, P_NU2, P_ZM2, P_ZX1, P_ZY1, P_ZX2, P_ZY2, P_KX1, P_KY1, P_KX2, P_KY2, P_MU1,
 P_MU2) = range(13)
N_PRM = 13


def kernel_scalars(scales, omega_h: float) -> np.ndarray:
    """The scalar vector ``prm`` (layout P_*) for one gear and mesh frequency."""
    p = scales.params
    w2 = scales.omega_n**2
    prm = np.empty(N_PRM)
    nu = omega_h / p.z1
    prm[P_NU] = nu
    prm[P_NU2] = nu * nu
    prm[P_ZM2] = 2.0 * scales.zeta_m
    prm[P_ZX1] = p.damping("c_x1") / (p.m1 * scales.omega_n)
    prm[P_ZY1] = p.damping("c_y1") / (p.m1 * scales.omega_n)
    prm[P_ZX2] = p.damping("c_x2") / (p.m2 * scales.omega_n)
    prm[P_ZY2] = p.damping("c_y2") / (p.m2 * scales.omega_n)
    prm[P_KX1] = p.k_x1 / (p.m1 * w2)
    prm[P_KY1] = p.k_y1 / (p.m1 * w2)
    prm[P_KX2] = p.k_x2 / (p.m2 * w2)
    prm[P_KY2] = p.k_y2 / (p.m2 * w2)
    prm[P_MU1] = scales.me0 / p.m1
    prm[P_MU2] = scales.me0 / p.m2
    return prm
