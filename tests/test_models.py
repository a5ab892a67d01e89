"""Conformance of every registered model to the contract (cfdyn/models/contract.py).

One test body per property, run for every model in the registry: a model added to the registry
is checked without writing a test for it.
"""

import subprocess
import sys

import numpy as np
import pytest

from cfdyn.models import REGISTRY, build_system
from cfdyn.params import PARAM_CLASSES
from cfdyn.response import simulate

NAMES = list(REGISTRY)
# two parameter sets per model that differ in every kind of value the kernels see
PARAMETER_SETS = {
    "bending-torsion": ({"k": 0.1}, {"k": 0.25, "T2": 500.0}),
    "torsional": ({"k": 0.1}, {"k": 0.2, "c_m": 3000.0}),
    "sdof": ({"zeta": 0.05}, {"zeta": 0.1, "kappa": "0.1,0.05", "psi": "0,1"}),
    "duffing": ({"gamma": 0.3}, {"gamma": 0.5, "delta": 0.2}),
    "lorenz": ({"rho": 28.0}, {"rho": 20.0, "sigma": 9.0}),
    "mathieu": ({"eps": 0.1}, {"eps": 0.3, "zeta": 0.02}),
}


def _build(name, values=None, omega_h=0.3):
    return build_system(name, omega_h if REGISTRY[name].forced else None, values)


def test_registry_names_match_parameter_classes():
    """The registry and the parameter classes describe the same six models."""
    assert set(REGISTRY) == set(PARAM_CLASSES)
    for name, model in REGISTRY.items():
        assert model.params_class is PARAM_CLASSES[name], name
        assert model.name == name


@pytest.mark.parametrize("name", NAMES)
def test_each_driver_compiles_once_for_two_parameter_sets(name):
    """New parameter values are data: a second parameter set at another omega_h compiles
    nothing new in either driver (STYLE.md)."""
    from cfdyn.analysis.lyapunov import lyapunov_spectrum

    model = REGISTRY[name]
    a, b = PARAMETER_SETS[name]
    for values, w in ((a, 0.3), (b, 0.71)):
        s = _build(name, values, w)
        simulate(s, transient=1, periods=1)
        lyapunov_spectrum(s, 1, transient=0, periods=1)
    assert len(model.integrate.signatures) == 1, name
    assert len(model.integrate_tangent.signatures) == 1, name


def test_on_disk_cache_hits_in_a_new_process():
    """STYLE.md pattern: a new process loads every model's two drivers from the on-disk cache
    (no compilation), which is what makes warm start-up about a second.  The first process
    fills the cache where needed (the suite's own cache, so this costs no extra compilation);
    the second must only hit it."""
    code = (
        "from cfdyn.models import REGISTRY, build_system\n"
        "from cfdyn.response import simulate\n"
        "from cfdyn.analysis.lyapunov import lyapunov_spectrum\n"
        "for name, m in REGISTRY.items():\n"
        "    s = build_system(name, 0.3 if m.forced else None)\n"
        "    simulate(s, transient=1, periods=1)\n"
        "    lyapunov_spectrum(s, 1, transient=0, periods=1)\n"
        "    for d in (m.integrate, m.integrate_tangent):\n"
        "        st = d.stats\n"
        "        print(name, sum(st.cache_hits.values()), sum(st.cache_misses.values()))\n"
    )
    first = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                           check=True)
    second = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            check=True)
    assert len(first.stdout.splitlines()) == 2 * len(REGISTRY)
    for line in first.stdout.splitlines():
        _, hits, misses = line.split()
        assert int(hits) + int(misses) == 1, line  # loaded or compiled, once
    for line in second.stdout.splitlines():
        _, hits, misses = line.split()
        assert (hits, misses) == ("1", "0"), line


def _random_states(system, n, seed):
    """States around the rest state, spread over a few half gaps (every contact regime)."""
    rng = np.random.default_rng(seed)
    base = system.static_state
    return [base + rng.normal(0.0, 1.5, base.size) for _ in range(n)]


def _delta(system, y, row, stage):
    return system.model.observe(np.ascontiguousarray(y), system.table, row, stage, system.prm)[0]


@pytest.mark.parametrize("name", NAMES)
def test_jvp_equals_central_differences_of_rhs(name):
    """The Jacobian-vector product equals central differences of the right-hand side,
    ``(f(y + h v) - f(y - h v)) / 2h``, to 1e-6 relative, at states in every contact regime
    (states within 1e-3 of a kink |delta/b| = 1 are skipped: there f is not differentiable).
    Tolerance: the truncation error of central differences is O(h^2 |f'''|) = 0 for the
    piecewise-linear models and about 1e-9 for Duffing and Lorenz at h = 1e-5."""
    s = _build(name)
    m = s.model
    n = s.n_states
    f0, f1, out = np.empty(n), np.empty(n), np.empty(n)
    regimes = set()
    rng = np.random.default_rng(1)
    rows = s.table.shape[0]
    for y in _random_states(s, 40, seed=2):
        row, stage = int(rng.integers(rows)), int(rng.integers(3))
        d = _delta(s, y, row, stage)
        if m.backlash and abs(abs(d) - 1.0) < 1e-3:
            continue
        regimes.add("drive" if d > 1 else "back" if d < -1 else "separated")
        v = rng.normal(size=n)
        h = 1e-5
        m.rhs(np.ascontiguousarray(y + h * v), s.table, row, stage, s.prm, f0)
        m.rhs(np.ascontiguousarray(y - h * v), s.table, row, stage, s.prm, f1)
        fd = (f0 - f1) / (2 * h)
        m.jvp(np.ascontiguousarray(y), v, s.table, row, stage, s.prm, out)
        np.testing.assert_allclose(out, fd, rtol=1e-6, atol=1e-6 * np.max(np.abs(fd)))
    if m.backlash:
        assert regimes == {"drive", "back", "separated"}, regimes


@pytest.mark.parametrize("name", NAMES)
def test_closed_form_trace_equals_the_trace_of_the_jacobian(name):
    """``model.trace`` (Liouville's formula's integrand, in closed form) equals the trace of the
    Jacobian assembled column by column from ``jvp``, at stage-0 table points."""
    s = _build(name)
    m = s.model
    n = s.n_states
    out = np.empty(n)
    for k, y in enumerate(_random_states(s, 6, seed=3)):
        row = (k * 7) % s.table.shape[0]
        tau = row * s.dt
        tr = 0.0
        for i in range(n):
            e = np.zeros(n)
            e[i] = 1.0
            m.jvp(np.ascontiguousarray(y), e, s.table, row, 0, s.prm, out)
            tr += out[i]
        assert m.trace(s, y, tau) == pytest.approx(tr, rel=1e-9, abs=1e-12), (name, row)


def test_capabilities_are_declared_not_guessed():
    """What the commands ask of a model: the gear models have geometry and backlash, sdof has
    backlash without geometry, Duffing and Mathieu are forced without backlash, Lorenz is
    autonomous."""
    caps = {n: (m.forced, m.backlash, m.gear_geometry) for n, m in REGISTRY.items()}
    assert caps == {"bending-torsion": (True, True, True), "torsional": (True, True, True),
                    "sdof": (True, True, False), "duffing": (True, False, False),
                    "mathieu": (True, False, False), "lorenz": (False, False, False)}


FORCED = [name for name in NAMES if REGISTRY[name].forced]


@pytest.mark.parametrize("name", FORCED)
def test_ensemble_kernel_steps_each_start_as_the_one_trajectory_kernel(name):
    """The ensemble driver (many starts at once, the rows shared out over two threads) gives
    every row's stroboscopic points bit-identical to ``run_orbit`` period by period (the same
    RK4 steps and kink splits), flags a start that diverges and keeps the others; it compiles
    once for two parameter sets."""
    from cfdyn.orbits.runs import run_ensemble, run_orbit

    for values, w in zip(PARAMETER_SETS[name], (0.3, 0.71), strict=True):
        s = _build(name, values, w)
        rng = np.random.default_rng(2)
        starts = s.static_state + rng.normal(0.0, 0.5, (40, s.n_states))
        starts[7] = 1e3 * s.bound  # diverges at once
        end, points, status, done = run_ensemble(s, starts, 3, threads=2)
        assert status[7] != 0 and done[7] == 0
        assert np.count_nonzero(status) == 1
        for j in (0, 13, 39):
            y = starts[j]
            for p in range(3):
                y = run_orbit(s, y, 1).end
                assert np.array_equal(points[j, p], y), (name, j, p)
            assert np.array_equal(end[j], y)
    assert len(REGISTRY[name].integrate_ensemble.signatures) == 1, name


def test_ensemble_row_that_diverges_in_its_second_period_keeps_its_first():
    """A row that crosses the divergence bound in its second period (the light sdof pair
    driven at resonance from rest, the bound set between the largest |delta/b| of the first
    period and of the second): status set, one period done, its first point P(y0) exactly
    as run_orbit gives it and kept as the end state, the second point NaN; the row beside it,
    given a non-zero status on entry, is not run."""
    import dataclasses

    from cfdyn.orbits.runs import run_ensemble, run_orbit

    s = build_system("sdof", 1.0, {"zeta": 0.02, "kappa": "", "psi": "", "e_r": 0.1,
                                   "F_m": 0.1})
    y0 = s.static_state.copy()
    first = run_orbit(s, y0, 1, extent=True)
    second = run_orbit(s, first.end, 1, extent=True)
    top1 = max(abs(first.extent[0]), abs(first.extent[1]))
    top2 = max(abs(second.extent[0]), abs(second.extent[1]))
    assert top2 > top1
    bounded = dataclasses.replace(s, bound=0.5 * (top1 + top2))
    end, points, status, done = run_ensemble(bounded, np.vstack([y0, y0]), 3,
                                             status=[0, 1])
    assert status[0] != 0 and done[0] == 1
    assert np.array_equal(points[0, 0], first.end) and np.array_equal(end[0], first.end)
    assert np.isnan(points[0, 1:]).all()
    assert status[1] == 1 and done[1] == 0  # skipped as asked (a non-zero status on entry)


def test_autonomous_model_has_no_ensemble_driver():
    """Lorenz has no forcing period, so no stroboscopic map to run many starts of."""
    from cfdyn.errors import ParameterError
    from cfdyn.orbits.runs import run_ensemble

    with pytest.raises(ParameterError, match="lorenz"):
        run_ensemble(_build("lorenz"), np.ones((2, 3)), 1)


@pytest.mark.parametrize("values", [{}, {"k": 0.3}, {"n1": 2}, {"mesh_phase": "arc-length"},
                                    {"eps_amp": (0.1,), "eps_phase": (0.3,)},
                                    {"stiffness_wave": "rectangular"}])
def test_coefficient_table_evaluates_each_half_step_once_bit_for_bit(values):
    """The table holds the coefficients at the 3 stage points of every step; a step's stage 2
    is the next step's stage 0 (the same half-step), so each half-step is evaluated once for
    the series wave: the table is, bit for bit, the one of every stage point evaluated
    (``gear_point`` at each, here), for several gears; the rectangular wave, whose stage 2
    takes the left limit, is evaluated at every stage point."""
    from cfdyn.models import gear_coefficients as gc
    from cfdyn.models.base import phase_grid
    from cfdyn.models.gear_build import _tabulate, gear_scales, mesh_phase
    from cfdyn.params import make_params

    params = make_params("bending-torsion", values)
    table = _tabulate(params, 70)
    scales = gear_scales(params)
    g = gc.constants_vector(scales.geometry, params, scales.omega_n, scales.me0)
    phi1, frac, left = phase_grid(70, scales.mesh_per_period, params.z1)
    if params.mesh_phase == "arc-length":
        frac, dth, ddth = mesh_phase(params, phi1)
    else:
        dth, ddth = np.full(phi1.shape, float(params.z1)), np.zeros(phi1.shape)
    out = np.zeros(gc.N_TABLE)
    n = phi1.shape[0]
    for j in [*range(0, n, 7), n - 1]:  # every 7th row and the last, all three stages
        for st in range(3):
            gc.gear_point(phi1[j, st], frac[j, st], dth[j, st], ddth[j, st], left[j, st], g,
                          out)
            assert np.array_equal(out[:gc.N_COEF], table[j, st, :gc.N_COEF]), (j, st)
