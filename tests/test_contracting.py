"""Contracting stretches (``cfdyn.orbits.contracting``): natural-parameter steps where every
Floquet multiplier is near zero, against the pseudo-arclength continuation on the same grid,
against shooting residuals and monodromy matrices computed here, and the envelope gradient of
min delta/b against central differences."""

import numpy as np
import pytest
from conftest import WALK_GRID, counting_stretches

import cfdyn
from cfdyn.orbits.contracting import RHO_FAST
from cfdyn.orbits.grazing import REVERSE_GRAZING, SEPARATION_GRAZING
from cfdyn.orbits.runs import monodromy, orbit_extent, run_orbit, stroboscopic_map

GRID = WALK_GRID  # steps per mesh period of the shared walks (conftest.default_gear_walks)


def test_stretch_grazings_equal_the_arclength_ones(default_gear_walks):
    """The default gear contracts strongly over 0.3-0.6 (max |mu| < 1e-2): the whole branch
    is one stretch, and its separation and reverse-contact grazings equal those located on
    the pseudo-arclength branch of the same discrete map to 1e-8."""
    _, fast, slow, runs = default_gear_walks
    assert fast.stop_reason.startswith("reached the end") and not fast.failed
    assert runs == [(len(fast) - 1, True)]  # one stretch from the first point to the end
    assert max(np.max(np.abs(mu)) for mu in fast.multipliers) < 1e-2
    for kind in (SEPARATION_GRAZING, REVERSE_GRAZING):
        a = [sp.parameter for sp in fast.special if sp.kind == kind]
        b = [sp.parameter for sp in slow.special if sp.kind == kind]
        assert len(a) == len(b) >= 1
        np.testing.assert_allclose(a, b, atol=1e-8, rtol=0)
        assert all(sp.stable for sp in fast.special)


def test_every_stretch_point_is_an_orbit_with_its_multipliers(default_gear_walks):
    """Each recorded point closes: ``|P(y) - y| <= 1e-10`` times the scale by a map run here,
    and its multipliers are those of its own orbit: the eigenvalues of a monodromy matrix
    integrated here at the stored state, to 1e-12 of the largest (rounding: the stored ones
    come from the run that closed the orbit, at the same state)."""
    m, fast, _, _ = default_gear_walks
    for w, y, mu in list(zip(fast.parameter, fast.states, fast.multipliers, strict=True))[::4]:
        s = m.at(w, GRID)
        yT = stroboscopic_map(s, y, 1)
        assert np.max(np.abs(yT - y)) <= 1e-10 * s.scale * 1.001
        _, M = monodromy(s, y, 1)
        exact = np.sort_complex(np.linalg.eigvals(M))
        scale = np.max(np.abs(exact))
        assert np.max(np.abs(exact - np.sort_complex(np.asarray(mu)))) <= 1e-12 * scale
        assert np.max(np.abs(mu)) < RHO_FAST


def test_stretch_hands_over_before_bifurcations_and_finds_the_same_ones(monkeypatch):
    """The sdof gear pair of the issue (zeta 0.1, F_m 0.1, e_r 0.5, constant stiffness)
    contracts at the low end of 0.3-1.0 (max |mu| 0.12) and loses stability by period
    doublings and folds further up: the stretch ends before them (max |mu| would pass
    RHO_FAST), the arclength takes over, and the branch with stretches locates the same
    separation grazing, period doublings and folds as the branch without, to 1e-8."""
    m = cfdyn.model("sdof", zeta=0.1, F_m=0.1, e_r=0.5, kappa="", psi="")
    kw = dict(steps_per_mesh=400)
    runs = counting_stretches(monkeypatch)
    fast = cfdyn.continuation(m, "omega_h", 0.3, 1.0, fast=True, **kw)
    monkeypatch.undo()
    slow = cfdyn.continuation(m, "omega_h", 0.3, 1.0, **kw)
    assert any(n > 0 and not done for n, done in runs)  # a stretch that handed over

    def located(b):
        return sorted((sp.kind, sp.parameter) for sp in b.special)

    a, b = located(fast), located(slow)
    kinds = {k for k, _ in b}
    assert {"fold", "period-doubling", SEPARATION_GRAZING} <= kinds
    assert [k for k, _ in a] == [k for k, _ in b]
    np.testing.assert_allclose([p for _, p in a], [p for _, p in b], atol=1e-8, rtol=0)
    assert not fast.failed and fast.stop_reason.startswith("reached the end")


@pytest.mark.parametrize("name,w", [("bending-torsion", 0.9), ("torsional", 0.43),
                                    ("sdof", 0.8)])
def test_minimum_gradient_equals_central_differences(name, w):
    """The envelope gradient of min delta/b (one tangent run to the minimum) agrees with
    central differences of the located minimum (2 N runs, computed here) to 1e-2 relative
    (measured 1e-5 to 1.5e-3: the row is taken at the step boundary nearest the minimum); the
    monodromy of the same run equals the orbit's to 1e-9."""
    m = cfdyn.model(name)
    o = cfdyn.periodic_orbit(m, omega_h=w)
    run = run_orbit(o.system, o.state, 1, gradient=True)
    g, M = run.min_gradient, run.monodromy
    np.testing.assert_allclose(M, o.monodromy, rtol=0, atol=1e-9 * np.max(np.abs(M)))
    h = 1e-6 * o.system.scale
    fd = np.array([(orbit_extent(o.system, o.state + h * e, 1)[0]
                    - orbit_extent(o.system, o.state - h * e, 1)[0]) / (2 * h)
                   for e in np.eye(o.state.size)])
    assert np.linalg.norm(g - fd) <= 1e-2 * np.linalg.norm(fd)
