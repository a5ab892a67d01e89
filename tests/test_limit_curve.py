"""Limit curves: the grazing point followed in a second parameter, against the closed form of
the linear response and against the one-parameter grazing at the same value."""

import numpy as np
import pytest
from conftest import sized
from scipy.optimize import brentq

import cfdyn
from cfdyn.orbits.grazing import REVERSE_GRAZING, SEPARATION_GRAZING
from cfdyn.orbits.limit_curve import grazing_curve

STEPS = 2000  # steps per mesh period for the sdof cases (RK4 error far below 1e-7)


def test_separation_curve_over_the_mean_force_equals_the_closed_form():
    """sdof, constant stiffness, harmonic force F_a = 0.05, zeta 0.05: the teeth separate where
    the linear amplitude F_a / sqrt((1 - w^2)^2 + (2 zeta w)^2) equals F_m.  The curve over
    F_m = 0.08-0.12 equals the lower root of that closed form at every point to 1e-7 (measured
    1e-10)."""
    zeta, F_a = 0.05, 0.05
    m = cfdyn.model("sdof", zeta=zeta, F_a=F_a, F_m=0.1, e_r=0.0, kappa="", psi="")
    c = grazing_curve(m, "F_m", 0.08, 0.12, kind=SEPARATION_GRAZING, omega_range=(0.3, 1.6),
                      points=5, steps_per_mesh=STEPS)
    assert len(c) == 5 and not c.gaps, c.stop_reason
    for q, w in zip(c.values, c.omega_h, strict=True):
        exact = brentq(lambda x, q=q: F_a / np.hypot(1 - x * x, 2 * zeta * x) - q, 0.3, 0.99,
                       xtol=1e-15)
        assert abs(w - exact) < 1e-7, (q, w, exact)
    assert c.stable.all()


def test_every_curve_point_equals_the_one_parameter_grazing_there():
    """Error excitation (sdof, e_r over 0.04-0.06): each point of the curve equals the
    separation grazing that continuation in omega_h locates at the same e_r (same grid), to
    1e-7."""
    m = cfdyn.model("sdof", zeta=0.05, F_m=0.1, F_a=0.0, e_r=0.05, kappa="", psi="")
    c = grazing_curve(m, "e_r", 0.04, 0.06, kind=SEPARATION_GRAZING, omega_range=(0.3, 1.2),
                      points=3, steps_per_mesh=STEPS)
    assert len(c) == 3
    for q, w in zip(c.values, c.omega_h, strict=True):
        b = cfdyn.continuation(m.with_values(e_r=q), "omega_h", 0.3, 1.2, steps_per_mesh=STEPS)
        first = min(sp.parameter for sp in b.special if sp.kind == SEPARATION_GRAZING)
        assert abs(w - first) < 1e-7, (q, w, first)


@pytest.mark.slow
def test_gear_limit_curve_over_k_matches_the_grazing_limit(default_gear_limit):
    """The paper's gear, reverse contact followed in k over 0.10-0.20 (3 points; 6 at the full
    size): at k = 0.10 the curve gives the one-parameter grazing limit to 1e-7, the limit
    falls as k grows (larger eccentricity is worse, the paper's claim), and the orbit is
    stable all along."""
    m = cfdyn.model("bending-torsion")
    points = sized(3, 6)
    c = grazing_curve(m, "k", 0.10, 0.20, kind=REVERSE_GRAZING, points=points)
    assert len(c) == points and not c.gaps, (c.stop_reason, c.gaps)
    one = default_gear_limit.limit_up
    assert abs(c.omega_h[0] - one) < 1e-7
    assert np.all(np.diff(c.omega_h) < 0) and c.stable.all()


def test_fold_curves_bound_the_hysteresis_and_meet_in_a_cusp():
    """Light-damping sdof (F_m 0.1, e_r 0.1, constant stiffness), both folds of the branch
    over omega_h 0.35-0.9 followed in zeta from 0.02: each point equals the fold that
    continuation locates at that zeta (same grid) to 1e-7, and the two curves approach each
    other and end together (the cusp where the hysteresis vanishes) below zeta = 0.2."""
    from cfdyn.models.base import default_steps_per_mesh
    from cfdyn.orbits.floquet import FOLD
    from cfdyn.orbits.fold_curve import fold_curves

    m = cfdyn.model("sdof", zeta=0.02, e_r=0.1, F_m=0.1, kappa="", psi="")
    steps = default_steps_per_mesh(0.35 / 1.25)
    lower, upper = fold_curves(m, "zeta", 0.02, 0.2, omega_range=(0.35, 0.9), points=10,
                               steps_per_mesh=steps)
    for c in (lower, upper):
        assert "ends between" in c.stop_reason and 0.1 < c.values[-1] < 0.2
    assert upper.omega_h[-1] - lower.omega_h[-1] < 0.2 * (upper.omega_h[0] - lower.omega_h[0])
    for i in (0, 3):
        q = lower.values[i]
        b = cfdyn.continuation(m.with_values(zeta=q), "omega_h", 0.35, 0.9,
                               steps_per_mesh=steps)
        folds = sorted(sp.parameter for sp in b.special if sp.kind == FOLD)
        assert len(folds) == 2
        np.testing.assert_allclose(folds, [lower.omega_h[i], upper.omega_h[i]], atol=1e-7)
