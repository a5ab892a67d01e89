"""What the textbook models share: a one-column table ``cos(omega tau)`` over one forcing period,
the observable ``(x, x', 0)``, and the ``System`` they bind to.

Their "delta/b" is the first state: they have no backlash, so no contact regime applies.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .base import (
    System,
    check_omega_h,
    check_steps_per_mesh,
    check_table_size,
    default_steps_per_mesh,
    phase_grid,
)

TEXTBOOK_BOUND = 1.0e6


@njit(inline="always")
def first_state(y, tab, row, stage, prm):
    """The observable of a textbook model: ``(x, x', 0)``."""
    return y[0], y[1], 0.0


@njit(cache=True, nogil=True)
def observe_first_state(y, tab, row, stage, prm):
    """Jitted wrapper of ``first_state`` for Python callers."""
    return first_state(y, tab, row, stage, prm)


def build_cosine_forced(model, params, omega, steps_per_mesh, prm, rest, scale) -> System:
    """Bind a model forced by ``cos(omega tau)``: one table column over one forcing period.
    Textbook responses are called diverged beyond 1e6 times ``scale`` (they start at unit
    size and some grow for long before they settle)."""
    omega = check_omega_h(omega)
    steps_per_mesh = check_steps_per_mesh(steps_per_mesh) or default_steps_per_mesh(omega)
    check_table_size(steps_per_mesh, 1, omega)
    _, frac, _ = phase_grid(steps_per_mesh, 1, 1)
    table = np.ascontiguousarray(np.cos(2.0 * math.pi * frac)[..., None])

    def coefficients_at(tau):
        return np.array([math.cos(omega * tau)])

    return System(model=model, params=params, omega_h=omega, steps_per_mesh=steps_per_mesh,
                  mesh_per_period=1, table=table, prm=np.asarray(prm, dtype=float),
                  static_state=np.asarray(rest, dtype=float), coefficients_at=coefficients_at,
                  scales=None, warnings=params.check(), bound=TEXTBOOK_BOUND * scale,
                  scale=scale)


def generic_summary(params) -> dict:
    """``cfdyn info`` of a textbook model: its parameters are its description."""
    import dataclasses

    return {f.name: getattr(params, f.name) for f in dataclasses.fields(params)}
