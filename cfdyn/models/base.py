"""What every model provides, and the bound ``System`` that the integrator and analyses use.

A model module (``bending_torsion``, ``torsional``, ``sdof``) provides:

* ``NAME``, ``STATE_NAMES`` (dimensionless states: positions then velocities);
* jitted kernels ``rhs(y, tab, row, stage, prm, dydt) -> delta`` and
  ``mesh(y, tab, row, stage, prm) -> (delta, ddelta, force)`` (see ``cfdyn.integrate.rk4``);
* a cached driver ``integrate(y, tab, j0, n_steps, stride, prm, dt, bound, out_y, out_obs)``
  that inlines the generic RK4 loop with the module's own ``rhs`` (STYLE.md pattern: cached
  across processes, no recompilation for new parameter values);
* ``build(params, omega_h, steps_per_mesh=None) -> System``.

Times are dimensionless (``tau``), lengths in units of the half backlash ``b``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from types import ModuleType
from typing import Any

import numpy as np

from ..errors import ParameterError

# Accuracy study (docs/accuracy.md, benchmarks/accuracy_study.py): the RK4 error of delta/b on
# the default gear falls as dt^4 (impacts included, thanks to the kink splitting) and is set by
# the step relative to the fastest free vibration (|lambda| = 1.39 in units of omega_n).  A step
# of at most 0.06 in tau, and at least 64 steps a mesh period, keep delta/b within 1e-6 of DOP853
# over whole orbits, in contact and through impacts.
DEFAULT_MIN_STEPS_PER_MESH = 64
DEFAULT_MAX_DTAU = 0.06
DIVERGENCE_BOUND = 1.0e3


def default_steps_per_mesh(omega_h: float) -> int:
    """Steps per mesh period: at least 64, and a step of at most ``DEFAULT_MAX_DTAU`` in tau.

    Rounded up to a multiple of 10 so that the jumps of the rectangular stiffness wave at the
    default contact ratio (fraction 0.6 of a mesh cycle) fall on step boundaries.
    """
    n = max(DEFAULT_MIN_STEPS_PER_MESH, math.ceil(2.0 * math.pi / (omega_h * DEFAULT_MAX_DTAU)))
    return int(10 * math.ceil(n / 10))


def check_omega_h(omega_h: float) -> float:
    try:
        w = float(omega_h)
    except (TypeError, ValueError):
        raise ParameterError(
            f"parameter 'omega_h' = {omega_h!r} is not a number: allowed is a number > 0"
        ) from None
    if not (math.isfinite(w) and w > 0.0):
        raise ParameterError(
            f"parameter 'omega_h' = {omega_h!r} is out of range: allowed is a number > 0"
        )
    return w


def check_steps_per_mesh(n) -> int:
    if n is None:
        return None
    if isinstance(n, bool) or int(n) != n or int(n) < 4:
        raise ParameterError(
            f"option 'steps_per_mesh' = {n!r} is out of range: allowed is an integer >= 4"
        )
    return int(n)


def phase_grid(steps_per_mesh: int, mesh_per_period: int, z1: int):
    """Pinion angle and mesh fraction at the 3 stage points of every step of a forcing period.

    Stage points are the half-step indices ``h = 2 j + stage``; ``phi1 = 2 pi h / (2 N z1)`` and
    the uniform mesh fraction is ``(h mod 2N) / 2N``, exact on the integer grid.  Returns arrays
    of shape ``(rows, 3)`` and the boolean ``left`` (True at stage 2).
    """
    rows = steps_per_mesh * mesh_per_period
    h = 2 * np.arange(rows)[:, None] + np.arange(3)[None, :]
    two_n = 2 * steps_per_mesh
    phi1 = 2.0 * np.pi * h / (two_n * z1)
    frac = np.mod(h, two_n) / two_n
    left = np.broadcast_to(np.array([False, False, True]), h.shape)
    return phi1, frac, left


@dataclass
class System:
    """A model bound to its parameters, a mesh frequency and a step."""

    model: ModuleType
    params: Any
    omega_h: float
    steps_per_mesh: int
    mesh_per_period: int
    table: np.ndarray  # (rows, 3, n_coef), C-contiguous float64
    prm: np.ndarray  # scalar parameters of the kernel, float64
    static_state: np.ndarray  # rest at the static deflection at tau = 0
    coefficients_at: Callable[[float], np.ndarray]  # (n_coef,) at any tau, for the reference
    scales: Any = None  # GearScales for the gear models, None for sdof
    warnings: list[str] = field(default_factory=list)
    bound: float = DIVERGENCE_BOUND
    constants: np.ndarray | None = None  # gear models: the vector g of gear_coefficients

    @property
    def name(self) -> str:
        return self.model.NAME

    @property
    def state_names(self) -> tuple[str, ...]:
        return self.model.STATE_NAMES

    @property
    def n_states(self) -> int:
        return len(self.model.STATE_NAMES)

    @property
    def dt(self) -> float:
        """Step in tau: the mesh period ``2 pi / omega_h`` over ``steps_per_mesh``."""
        return 2.0 * np.pi / (self.omega_h * self.steps_per_mesh)

    @property
    def steps_per_period(self) -> int:
        """Steps per forcing period (the table's rows)."""
        return self.steps_per_mesh * self.mesh_per_period

    @property
    def forcing_period(self) -> float:
        """Forcing period in tau."""
        return self.steps_per_period * self.dt

    @property
    def rpm(self) -> float | None:
        return None if self.scales is None else self.scales.rpm(self.omega_h)

    @property
    def pinion_teeth(self) -> int | None:
        """z1 of the gear models (labels spectral lines in mesh orders), None otherwise."""
        return None if self.scales is None else self.params.z1

    @property
    def has_backlash(self) -> bool:
        """True for the models whose delta/b has contact regimes (gear models and sdof)."""
        return self.scales is not None or self.name == "sdof"
