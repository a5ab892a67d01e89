"""Floquet multipliers and the test functions of the codimension-one bifurcations of a
periodic orbit (Kuznetsov, *Elements of Applied Bifurcation Theory*, 3rd ed., sections 7.4
and 10.3; Seydel, *Practical Bifurcation and Stability Analysis*, section 7.4).

A forced system has no trivial multiplier, so every multiplier of the monodromy matrix ``M``
counts.  Along a branch, a test function changes sign where a multiplier crosses the unit
circle in its own way:

* fold (saddle-node), a real multiplier through +1: the parameter component of the branch
  tangent changes sign (the branch turns back).  ``det(M - I)`` changes sign there too, but
  also at a branch point; the tangent sees the turn itself.
* period doubling (flip), a real multiplier through -1: ``det(M + I) = prod (mu_i + 1)``.
* Neimark-Sacker (torus), a complex pair through the circle: the determinant of the
  bialternate product, ``det(M (.) M - I) = prod_{i<j} (mu_i mu_j - 1)``.  It also changes sign
  at a neutral saddle (two real multipliers with ``mu_i mu_j = 1``), so a sign change counts
  only while the multiplier nearest the circle belongs to a complex pair.
"""

from __future__ import annotations

import numpy as np

FOLD, PERIOD_DOUBLING, NEIMARK_SACKER = "fold", "period-doubling", "neimark-sacker"
KINDS = (FOLD, PERIOD_DOUBLING, NEIMARK_SACKER)
COMPLEX = 1e-9  # |Im mu| above which a multiplier belongs to a complex pair
ON_CIRCLE = 1e-3  # distance of the crossing multiplier from the circle at a located point


def by_modulus(mu: np.ndarray) -> np.ndarray:
    """Multipliers sorted by decreasing modulus."""
    return mu[np.argsort(-np.abs(mu), kind="stable")]


def multipliers(M: np.ndarray) -> np.ndarray:
    """The Floquet multipliers (eigenvalues of the monodromy matrix), by decreasing modulus."""
    return by_modulus(np.linalg.eigvals(M))


def is_stable(mu) -> bool:
    """All multipliers inside the unit circle (a forced system has no trivial one)."""
    return bool(np.max(np.abs(mu)) < 1.0)


def as_records(mu) -> list[dict]:
    """Multipliers as JSON records ``{re, im, abs}``."""
    return [{"re": float(m.real), "im": float(m.imag), "abs": float(abs(m))} for m in mu]


def indicators(mu: np.ndarray, tangent_q: float) -> dict[str, float]:
    """The three test functions at a branch point with multipliers ``mu`` and parameter
    component ``tangent_q`` of the unit tangent."""
    n = mu.size
    pd = float(np.real(np.prod(mu + 1.0)))
    ns = 1.0
    for i in range(n):
        for j in range(i + 1, n):
            ns *= float(np.real(mu[i] * mu[j] - 1.0))
    return {FOLD: float(tangent_q), PERIOD_DOUBLING: pd, NEIMARK_SACKER: ns}


def complex_pair_nearest_circle(mu: np.ndarray) -> bool:
    """Whether the multiplier nearest the unit circle belongs to a complex pair (the guard of
    the Neimark-Sacker test function against neutral saddles)."""
    near = mu[np.argmin(np.abs(np.abs(mu) - 1.0))]
    return bool(abs(near.imag) > COMPLEX)


def crossings(before: dict, after: dict, mu_before, mu_after) -> list[str]:
    """The kinds whose test function changes sign between two neighbouring branch points."""
    out = []
    for kind in KINDS:
        if before[kind] * after[kind] < 0:
            if kind == NEIMARK_SACKER and not (complex_pair_nearest_circle(mu_before)
                                               or complex_pair_nearest_circle(mu_after)):
                continue
            out.append(kind)
    return out


def crossing_multiplier_at(kind: str, mu: np.ndarray, tol: float = ON_CIRCLE) -> bool:
    """Whether the multipliers of a located point have the crossing that ``kind`` names: one
    at +1 (fold), at -1 (period doubling), or a complex pair on the unit circle
    (Neimark-Sacker).  A test function can also change sign where a multiplier jumps across
    the circle (the map of a gear with stiff contact changes steeply near a grazing): then the
    located point has no multiplier on the circle, and the transition is non-smooth."""
    if kind == FOLD:
        return bool(np.min(np.abs(mu - 1.0)) < tol)
    if kind == PERIOD_DOUBLING:
        return bool(np.min(np.abs(mu + 1.0)) < tol)
    pair = np.abs(mu.imag) > COMPLEX
    return bool(np.any(pair & (np.abs(np.abs(mu) - 1.0) < tol)))


def flip_vector(M: np.ndarray) -> np.ndarray:
    """The real unit eigenvector of ``M`` for the multiplier nearest -1 (the direction in
    which the period-doubled orbit leaves the period-n orbit at a period doubling)."""
    w, V = np.linalg.eig(M)
    k = int(np.argmin(np.abs(w + 1.0)))
    v = np.real(V[:, k])
    return v / np.linalg.norm(v)


__all__ = [
    "FOLD",
    "KINDS",
    "NEIMARK_SACKER",
    "PERIOD_DOUBLING",
    "as_records",
    "by_modulus",
    "complex_pair_nearest_circle",
    "crossing_multiplier_at",
    "crossings",
    "flip_vector",
    "indicators",
    "is_stable",
    "multipliers",
]
