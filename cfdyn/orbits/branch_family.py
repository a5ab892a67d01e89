"""The problem a branch follows: the period-n maps over the continued parameter on the current
time grid, the grid rule, and the settings of a continuation (``cfdyn.orbits.continuation``).

Unknowns ``u = (y, q)``: the state on the orbit at ``tau = 0`` and the parameter scaled by the
width of the range, ``q = p / |stop - start|`` (so that a step mixes state and parameter in
comparable units).  The residual is ``G(y, q) = P^n_q(y) - y``; ``dG/dq`` is taken by central
differences of the map in the parameter (two runs of the state alone).

Grid: between two neighbouring points the time grid is fixed (the discrete map must not change
under the test functions).  When the parameter is the forcing frequency and no step is given,
the grid follows the frequency in blocks: at an accepted point where the steps per mesh period
fall below the default for that frequency (accuracy), or exceed it by ``REGRID_FACTOR``
(waste), the point is solved again on the default grid and the branch goes on from there
(``regrid_steps``).  A walk grid (``grid_scale`` > 1, the limits' two-grid walk) is that many
times coarser, down to ``WALK_MIN_STEPS`` a mesh period.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from ..models.base import DEFAULT_MAX_DTAU, default_steps_per_mesh
from .runs import run_orbit

REGRID_FACTOR = 1.6
WALK_MIN_STEPS = 32  # steps per mesh period of a coarsened grid, at least
MAX_SWITCH_PERIOD = 64  # forcing periods: the deepest level of a switched cascade
CACHED_SYSTEMS = 16  # bound systems kept (a trial and its two dG/dq neighbours, a few points)


class BranchFamily:
    """The family of period-``period`` maps over the parameter ``name`` (scaled by ``width``)
    on the grid of ``steps`` a mesh period; ``cost`` counts the forcing periods integrated (a
    tangent run counted as one)."""

    def __init__(self, instance, name, omega_h, steps, width, period, frequency, regrid,
                 grid_scale=1.0):
        self.instance, self.name, self.omega_h = instance, name, omega_h
        self.steps, self.width, self.period = steps, width, period
        self.frequency, self.regrid = frequency, regrid
        self.grid_scale = grid_scale  # the default grid coarsened by this (a walk grid)
        self.cost = 0
        self._systems: dict = {}

    def doubled(self) -> BranchFamily:
        """The family of the period-2n orbits (a switched branch), sharing the systems."""
        fam = BranchFamily(self.instance, self.name, self.omega_h, self.steps, self.width,
                           2 * self.period, self.frequency, self.regrid, self.grid_scale)
        fam._systems = self._systems
        return fam

    def system(self, q):
        """The system at the scaled parameter ``q`` on the current grid."""
        key = (float(q), self.steps)
        s = self._systems.get(key)
        if s is None:
            p = q * self.width
            if self.frequency:
                s = self.instance.at(p, self.steps)
            else:
                s = self.instance.with_values(**{self.name: p}).at(self.omega_h, self.steps)
            if len(self._systems) >= CACHED_SYSTEMS:
                self._systems.clear()
            self._systems[key] = s
        return s

    def run(self, u, tangent=False, extent=False, periods=None):
        """``(OrbitRun, system)``: one run of the orbit at ``u = (y, q)`` (``orbits.runs``)."""
        s = self.system(u[-1])
        periods = self.period if periods is None else periods
        run = run_orbit(s, u[:-1], periods, tangent=tangent, extent=extent)
        self.cost += periods
        return run, s

    def dG_dq(self, u):
        """Central differences in q; one-sided where q sits on a bound of the parameter (a
        value on the other side is refused by its range, e_r = 0 say)."""
        q = float(u[-1])
        h = 1e-6 * max(1.0, abs(q))

        def at(x):
            return self.run(np.concatenate([u[:-1], [x]]))[0].residual

        try:
            up = at(q + h)
        except ParameterError:
            return (at(q) - at(q - h)) / h
        try:
            down = at(q - h)
        except ParameterError:
            return (up - at(q)) / h
        return (up - down) / (2.0 * h)


@dataclass(frozen=True, kw_only=True)
class Settings:
    """What a continuation was asked for, in the scaled parameter ``q`` (passed by name)."""

    q_start: float
    q_stop: float
    direction: float  # +1 towards a larger parameter, -1 towards a smaller one
    ds: float  # the first arclength step
    ds_min: float
    ds_max: float
    max_points: int
    tol: float  # Newton's, relative to the problem's scale
    loc_tol: float  # special points located to this in the parameter
    switch: bool  # the period-doubled branches too
    rejoin: tuple = ()  # period doublings of the parent branch (a switched branch ends there)
    max_period: int = MAX_SWITCH_PERIOD
    switched: bool = False  # a branch started by switching (it may collapse onto its parent)
    fast: bool = False  # contracting stretches by natural-parameter steps (``contracting``)

    @property
    def q_range(self):
        return min(self.q_start, self.q_stop), max(self.q_start, self.q_stop)


def default_grid(p, scale=1.0):
    """Steps per mesh period at frequency ``p``: the default (``default_steps_per_mesh``), or
    that many times coarser (``scale`` > 1), at least ``WALK_MIN_STEPS``, a multiple of 10
    like the default (the stiffness jumps on step boundaries)."""
    if scale == 1.0:
        return default_steps_per_mesh(p)
    return default_steps_per_mesh(p, DEFAULT_MAX_DTAU * scale, WALK_MIN_STEPS)


def grid_for(p, heading, scale=1.0):
    """Steps per mesh period for a block of the branch that starts at frequency ``p`` and
    heads up (+1) or down (-1) in it: the default there, with headroom when heading down
    (where the default grows)."""
    return default_grid(p / 1.25 if heading < 0 else p, scale)


def regrid_steps(fam: BranchFamily, q, heading):
    """The grid a block of the branch should switch to at ``q``, heading up (+1) or down (-1)
    in the frequency, where the current one is too coarse or wasteful there (module
    docstring); None where it is kept."""
    p = float(q * fam.width)
    need = default_grid(p, fam.grid_scale)
    if need <= fam.steps <= REGRID_FACTOR * need:
        return None
    return grid_for(p, heading, fam.grid_scale)


__all__ = ["BranchFamily", "Settings", "default_grid", "grid_for", "regrid_steps"]
