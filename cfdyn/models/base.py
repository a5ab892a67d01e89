"""The bound ``System`` that the integrator and analyses use, and the checks every build shares.

A ``System`` is a model of the registry (``contract.Model``, the written contract) bound to
validated parameters at one frequency: coefficient tables over one forcing period, kernel
scalars, the rest state, the step and the divergence bound.  Times are dimensionless (``tau``),
lengths in units of the half backlash ``b``.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import ParameterError
from ..validate import shown
from .contract import Model

# Accuracy study (docs/accuracy.md, benchmarks/accuracy_study.py): the RK4 error of delta/b on
# the default gear falls as dt^4 (impacts included, thanks to the kink splitting) and is set by
# the step relative to the fastest free vibration (|lambda| = 1.39 in units of omega_n).  A step
# of at most 0.06 in tau, and at least 64 steps a mesh period, keep delta/b within 1e-6 of DOP853
# over whole orbits, in contact and through impacts.
DEFAULT_MIN_STEPS_PER_MESH = 64
DEFAULT_MAX_DTAU = 0.06
DIVERGENCE_FACTOR = 1.0e3
DEFAULT_OMEGA_H = 0.3
MAX_SCALE = 1.0e9  # a static deflection of 1e9 half gaps is an input error, not a gear
# a record or a table larger than this is refused up front (a size that cannot finish)
MAX_STEPS_PER_MESH = 100_000
MAX_TABLE_ROWS = 1_000_000


def natural_scale(*scales: float) -> float:
    """The problem's natural size in its length unit: the largest of 1 and its own scales
    (static deflection, excitation amplitudes).  It sets the divergence bound and the size
    below which a response is at rest (``cfdyn.analysis.classify``)."""
    scale = max((1.0, *(abs(float(x)) for x in scales)))
    if not scale <= MAX_SCALE:
        raise ParameterError(
            f"the parameter values give a response scale of {scale:.3g} (static deflection or "
            f"excitation, in units of the half backlash b): allowed is at most {MAX_SCALE:g}; "
            "check the magnitudes set with --set")
    return scale


def divergence_bound(*scales: float) -> float:
    """``|delta/b|`` beyond which a response is called diverged: ``DIVERGENCE_FACTOR`` times the
    natural scale, so that a large but bounded response of a heavily loaded system is not
    called diverged."""
    return DIVERGENCE_FACTOR * natural_scale(*scales)


def default_steps_per_mesh(omega_h: float, max_dtau: float = DEFAULT_MAX_DTAU,
                           min_steps: int = DEFAULT_MIN_STEPS_PER_MESH) -> int:
    """Steps per mesh period: at least ``min_steps`` (64), and a step of at most ``max_dtau``
    in tau (``DEFAULT_MAX_DTAU``; a coarser grid, e.g. a continuation's walk grid, passes its
    own).

    Rounded up to a multiple of 10 so that the jumps of the rectangular stiffness wave at the
    default contact ratio (fraction 0.6 of a mesh cycle) fall on step boundaries.
    """
    n = max(min_steps, math.ceil(2.0 * math.pi / (omega_h * max_dtau)))
    return int(10 * math.ceil(n / 10))


def check_omega_h(omega_h: float) -> float:
    try:
        w = math.nan if isinstance(omega_h, bool) else float(omega_h)
    except OverflowError:  # an integer beyond the floats
        w = math.inf
    except (TypeError, ValueError):
        raise ParameterError(
            f"parameter 'omega_h' = {shown(omega_h)} is not a number: allowed is a number > 0"
        ) from None
    if not (math.isfinite(w) and w >= 1e-6):
        raise ParameterError(
            f"parameter 'omega_h' = {shown(omega_h)} is out of range: allowed is a finite number "
            ">= 1e-6"
        )
    return w


def check_steps_per_mesh(n) -> int | None:
    if n is None:
        return None
    ok = isinstance(n, numbers.Integral) or (isinstance(n, numbers.Real) and math.isfinite(n))
    if isinstance(n, bool) or not ok or int(n) != n or not 4 <= int(n) <= MAX_STEPS_PER_MESH:
        raise ParameterError(
            f"option 'steps_per_mesh' = {shown(n)} is out of range: allowed is an integer from 4 "
            f"to {MAX_STEPS_PER_MESH}"
        )
    return int(n)


def check_table_size(steps_per_mesh: int, mesh_per_period: int, omega_h: float) -> None:
    """Refuse a step so small that one forcing period's table cannot be held."""
    rows = steps_per_mesh * mesh_per_period
    if rows > MAX_TABLE_ROWS:
        raise ParameterError(
            f"parameter 'omega_h' = {omega_h:g} needs {rows:.3g} steps per forcing period "
            f"({steps_per_mesh} a mesh period): allowed are at most {MAX_TABLE_ROWS:,} "
            "(raise omega_h or lower steps_per_mesh)")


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
    """A model bound to its parameters, a mesh frequency and a step.

    Times are dimensionless (tau = omega_n t), lengths in units of the half backlash b.

    Attributes:
        model: the registered model (``cfdyn.models.contract.Model``).
        params: the validated parameter set (``cfdyn.params``): SI units for the gear models
            (``alpha_u`` in degrees), dimensionless for ``sdof`` and the textbook models.
        omega_h: the dimensionless mesh frequency Omega_h/omega_n it is bound at (the forcing
            frequency ``omega`` for Duffing and Mathieu; 2 pi for the autonomous Lorenz
            system, whose mesh period is one time unit).
        steps_per_mesh: RK4 steps per mesh period.
        mesh_per_period: mesh periods per forcing period (18 for the default gear).
        table: ``(rows, 3, n_coef)`` the dimensionless coefficients at the 3 stage points of
            every step of one forcing period.
        prm: the kernel's dimensionless scalar parameters.
        static_state: the dimensionless start state at tau = 0 when none is given (the gears
            and ``sdof``: at rest at the static deflection, lengths over b, velocities d/dtau).
        coefficients_at: the dimensionless coefficients ``(n_coef,)`` at any tau (for the
            reference integrator).
        scales: the gear's dimensional scales (``cfdyn.derived.GearScales``: omega_n in
            rad/s, me0 in kg, rpm per unit omega_h); None for the other models.
        warnings: the parameter warnings that remain (e.g. of ``allow_invalid_geometry``).
        bound: ``|delta/b|`` (in units of b) beyond which the response is called diverged.
        scale: the natural size of the response, in units of b (``natural_scale``).
        constants: the gear models' constant vector g (``gear_coefficients``), None
            otherwise.
        table_finite: whether the table is known to be finite (None: checked on creation).
        name: the model's name.
        state_names: the names of the dimensionless states.
        n_states: the number of states.
        dt: the step in tau (dimensionless): the mesh period ``2 pi / omega_h`` over
            ``steps_per_mesh``.
        steps_per_period: RK4 steps per forcing period.
        forcing_period: the forcing period in tau (dimensionless).
        rpm: the pinion speed at omega_h in rpm (rev/min) for the gear models, None otherwise.
        pinion_teeth: z1 of the gear models, None otherwise.
        has_backlash: True for the models whose delta/b has contact regimes.
    """

    model: Model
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
    bound: float = DIVERGENCE_FACTOR
    scale: float = 1.0  # natural size of the response (natural_scale)
    constants: np.ndarray | None = None  # gear models: the vector g of gear_coefficients
    table_finite: bool | None = None  # known to the builder (a cached table); None: check it

    def __post_init__(self):
        if self.table_finite is None:
            self.table_finite = bool(np.all(np.isfinite(self.table)))
        for what, ok in (("kernel scalars", np.all(np.isfinite(self.prm))),
                         ("coefficient table", self.table_finite),
                         ("rest state", np.all(np.isfinite(self.static_state)))):
            if not ok:
                raise ParameterError(
                    f"the parameter values of model '{self.model.name}' give a non-finite "
                    f"{what} at omega_h = {self.omega_h:g} (an overflow): allowed are values "
                    "whose products stay finite; check the magnitudes set with --set")

    @property
    def name(self) -> str:
        return self.model.name

    @property
    def state_names(self) -> tuple[str, ...]:
        return self.model.state_names

    @property
    def n_states(self) -> int:
        return len(self.model.state_names)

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
        """True for the models whose delta/b has contact regimes (the model says)."""
        return self.model.backlash

    def describe(self) -> str:
        """The model, the parameter values that differ from its defaults and where it is
        bound, in one line: ``bending-torsion (k=0.2) at omega_h = 0.45 (13274 rpm)``."""
        from ..params import changed_values

        where = "" if self.model.frequency is None else (
            f" at {self.model.frequency} = {self.omega_h:g}"
            + ("" if self.rpm is None else f" ({self.rpm:.0f} rpm)"))
        return f"{self.name} ({changed_values(self.name, self.params)}){where}"

    def __repr__(self) -> str:
        return (f"<System {self.describe()}: {self.n_states} states, {self.steps_per_mesh} "
                f"steps per mesh period, {self.mesh_per_period} mesh periods per forcing "
                "period>")
