"""The 0-1 test for chaos (Gottwald & Melbourne), modified form with the median over c.

For samples ``phi_j`` (j = 1..N; section samples, not oversampled data) and ``c`` in
``(pi/5, 4 pi/5)``: ``p_c(n) = sum_j phi_j cos(j c)``, ``q_c(n) = sum_j phi_j sin(j c)``, the
mean square displacement ``M_c(n) = <(p(j+n)-p(j))^2 + (q(j+n)-q(j))^2>_j`` for
``n <= N/10``, the modified ``D_c(n) = M_c(n) - <phi>^2 (1 - cos nc)/(1 - cos c)``, and
``K_c = corr(n, D_c(n))``.  ``K = median_c K_c``: near 0 for regular, near 1 for chaotic
dynamics (Gottwald & Melbourne, Proc. R. Soc. A 460 (2004) 603; SIAM J. Appl. Dyn. Syst. 8
(2009) 129).  Seeded for reproducibility.
"""

from __future__ import annotations

import numpy as np


def zero_one_test(phi, n_c: int = 100, seed: int = 0) -> float:
    """K in [0, 1] (roughly); 0 for a constant or bounded-regular series."""
    phi = np.asarray(phi, dtype=float)
    n = phi.size
    if n < 20:
        raise ValueError(f"the 0-1 test needs at least 20 samples, got {n}")
    spread = np.std(phi)
    if spread <= 1e-12 * max(1.0, abs(np.mean(phi))):
        return 0.0
    rng = np.random.default_rng(seed)
    cs = rng.uniform(np.pi / 5, 4 * np.pi / 5, n_c)
    j = np.arange(1, n + 1)
    p = np.cumsum(phi[None, :] * np.cos(np.outer(cs, j)), axis=1)
    q = np.cumsum(phi[None, :] * np.sin(np.outer(cs, j)), axis=1)
    n_cut = max(3, n // 10)
    ns = np.arange(1, n_cut + 1)
    mean2 = np.mean(phi) ** 2
    D = np.empty((n_c, n_cut))
    for i, k in enumerate(ns):
        M = np.mean((p[:, k:] - p[:, :-k]) ** 2 + (q[:, k:] - q[:, :-k]) ** 2, axis=1)
        D[:, i] = M - mean2 * (1 - np.cos(k * cs)) / (1 - np.cos(cs))
    nc = ns - ns.mean()
    Dc = D - D.mean(axis=1, keepdims=True)
    denom = np.sqrt(np.sum(nc**2) * np.sum(Dc**2, axis=1))
    K = np.where(denom > 0, (Dc @ nc) / np.where(denom > 0, denom, 1.0), 0.0)
    return float(np.median(K))
