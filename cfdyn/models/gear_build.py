"""Binding of the two gear models to parameters: coefficient tables, scalars, rest state."""

from __future__ import annotations

import threading
from collections import OrderedDict
from functools import lru_cache

import numpy as np

from ..derived import GearScales
from ..geometry import arc_length_phase
from . import gear_coefficients as gc
from .base import (
    DIVERGENCE_FACTOR,
    System,
    check_omega_h,
    check_steps_per_mesh,
    check_table_size,
    default_steps_per_mesh,
    natural_scale,
    phase_grid,
)
from .gear_scalars import kernel_scalars


def mesh_phase(params, phi1):
    """Mesh fraction (cycles) and ``dTheta/dphi1``, ``d2Theta/dphi1^2`` at pinion angles ``phi1``.

    Uniform (the paper): ``Theta = z1 phi1``.  Arc-length option: ``Theta = 2 pi z1 s(phi1)``
    with ``s`` the arc-length fraction of the pitch curve (teeth evenly spaced along it).
    """
    phi1 = np.asarray(phi1, dtype=float)
    if params.mesh_phase == "arc-length":
        s, s1, s2 = arc_length_phase(phi1, params.k, params.n1)
        frac = params.z1 * s
        return frac, 2.0 * np.pi * params.z1 * s1, 2.0 * np.pi * params.z1 * s2
    return (params.z1 * phi1 / (2.0 * np.pi), np.full_like(phi1, float(params.z1)),
            np.zeros_like(phi1))


def gear_summary(params) -> dict:
    """What ``cfdyn info`` prints for a gear: geometry, ranges, scales (``GearScales``)."""
    return GearScales(params).summary()


_TABLES: OrderedDict = OrderedDict()
_TABLES_LOCK = threading.Lock()
CACHED_TABLES = 4  # a table for each of the branches a sweep runs at once
CACHED_TABLE_BYTES = 64 * 2**20  # a larger table is rebuilt, not held


@lru_cache(maxsize=8)
def gear_scales(params) -> GearScales:
    """The scales of a gear (pure functions of its parameters, computed once per gear)."""
    return GearScales(params)


def checked_table(params, steps_per_mesh: int) -> tuple[np.ndarray, bool, float]:
    """``(table, finite, max |e|)``: the coefficients at the 3 stage points of every step of
    one forcing period, shape ``(rows, 3, N_TABLE)``, side-hint column 0, with the two scans a
    system needs of them (finiteness, the error column's size for the natural scale), done
    once per table; at low omega_h the table is 10 MB, and the scans cost a fifth of a forcing
    period's integration at every parameter value of a continuation.

    Speed enters only through the kernel scalars (``nu``, ``nu^2``), so the table depends on
    the gear and the step count alone; it is cached (``CACHED_TABLES``), so that continuation
    in omega_h and sweeps at a fixed step reuse it instead of re-evaluating 57 000 points per
    value.  Shared between systems: nothing may write into it (the kernels write side hints
    into their own scratch rows, not into the table)."""
    key = (params, steps_per_mesh)
    with _TABLES_LOCK:  # a sweep's threads share the cache (``cfdyn.campaign.thread_executor``)
        if key in _TABLES:
            _TABLES.move_to_end(key)
            return _TABLES[key]
    table = _tabulate(params, steps_per_mesh)
    entry = (table, bool(np.all(np.isfinite(table))),
             float(np.max(np.abs(table[..., gc.C_E]))))
    if table.nbytes <= CACHED_TABLE_BYTES:
        with _TABLES_LOCK:
            _TABLES[key] = entry
            while len(_TABLES) > CACHED_TABLES:
                _TABLES.popitem(last=False)
    return entry


def _tabulate(params, steps_per_mesh: int) -> np.ndarray:
    scales = gear_scales(params)
    g = gc.constants_vector(scales.geometry, params, scales.omega_n, scales.me0)
    phi1, frac, left = phase_grid(steps_per_mesh, scales.mesh_per_period, params.z1)
    if params.mesh_phase == "arc-length":
        frac, dth, ddth = mesh_phase(params, phi1)
    else:
        dth = np.full(phi1.shape, float(params.z1))
        ddth = np.zeros(phi1.shape)
    rows = phi1.shape[0]
    table = np.zeros((rows, 3, gc.N_TABLE))
    if params.stiffness_wave == "rectangular":  # stage 2 takes the wave's left limit
        tab = np.empty((phi1.size, gc.N_COEF))
        gc.fill_table(phi1.ravel(), np.ascontiguousarray(frac).ravel(), dth.ravel(),
                      ddth.ravel(), np.ascontiguousarray(left).ravel(), g, tab)
        table[..., :gc.N_COEF] = tab.reshape(rows, 3, gc.N_COEF)
        return table
    # a step's stage 2 is the next step's stage 0 (the same half-step h = 2 j + 2, the same
    # numbers): each half-step once, h = 0 .. 2 rows, a third fewer evaluations, the same
    # table bit for bit
    def half_steps(a):
        return np.ascontiguousarray(np.concatenate([a[:, :2].ravel(), a[-1:, 2]]))

    tab = np.empty((2 * rows + 1, gc.N_COEF))
    gc.fill_table(half_steps(phi1), half_steps(np.asarray(frac)), half_steps(dth),
                  half_steps(ddth), np.zeros(2 * rows + 1, dtype=np.bool_), g, tab)
    for stage in range(3):
        table[:, stage, :gc.N_COEF] = tab[stage:stage + 2 * rows:2]
    return table


def build_gear_system(model, rest_state, params, omega_h, steps_per_mesh=None) -> System:
    """Tabulate the coefficients of a gear model over one forcing period (3 stages a step);
    ``model`` is its registry record, ``rest_state(coef, prm)`` its state at rest."""
    omega_h = check_omega_h(omega_h)
    steps_per_mesh = check_steps_per_mesh(steps_per_mesh) or default_steps_per_mesh(omega_h)
    warnings = params.check()
    scales = gear_scales(params)
    g = gc.constants_vector(scales.geometry, params, scales.omega_n, scales.me0)
    check_table_size(steps_per_mesh, scales.mesh_per_period, omega_h)
    table, finite, error_size = checked_table(params, steps_per_mesh)

    nu = omega_h / params.z1

    def coefficients_at(tau: float) -> np.ndarray:
        ph = nu * tau
        if params.mesh_phase == "arc-length":
            f, d1, d2 = (float(x) for x in mesh_phase(params, ph))
        else:
            f, d1, d2 = omega_h * tau / (2.0 * np.pi), float(params.z1), 0.0
        out = np.zeros(gc.N_TABLE)
        gc.gear_point(ph, f, d1, d2, False, g, out)
        return out

    prm = kernel_scalars(scales, omega_h)
    rest = rest_state(table[0, 0], prm)
    scale = natural_scale(np.max(np.abs(rest)), error_size)
    return System(
        model=model,
        params=params,
        omega_h=omega_h,
        steps_per_mesh=steps_per_mesh,
        mesh_per_period=scales.mesh_per_period,
        table=table,
        prm=prm,
        static_state=rest,
        coefficients_at=coefficients_at,
        scales=scales,
        warnings=warnings,
        constants=g,
        bound=DIVERGENCE_FACTOR * scale,
        scale=scale,
        table_finite=finite,
    )
