"""Poincare sections of a response.

* Stroboscopic: the state once per forcing period (the smallest period of all excitations,
  docs/model.md section 7) or once per mesh period, sampled exactly on steps (no interpolation).
* Hyperplane: crossings of ``delta/b``, ``d(delta/b)/dtau`` or the mesh force through a level in
  a chosen direction, for example ``d(delta/b)/dtau = 0`` downward (delta at a maximum) or
  ``delta/b = 1`` (loss or return of contact).  Each crossing is located inside its step by RK4
  sub-steps from the step's start, so its error is that of the integrator (O(dt^5) locally),
  not that of an interpolant.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import IntegrationError, ParameterError
from ..integrate.rk4 import STATUS_OK, STATUS_TEXT
from ..models.base import System
from ..response import SECTION_OBSERVABLES, advance, simulate


@dataclass
class Section:
    """Points of a Poincare section: times (tau), states and the observables there."""

    kind: str
    tau: np.ndarray
    states: np.ndarray
    delta: np.ndarray
    ddelta: np.ndarray

    def __len__(self) -> int:
        return self.tau.size


def observables_at(system: System, tau: np.ndarray, states: np.ndarray):
    """``(delta, ddelta, force)`` at arbitrary times (coefficients evaluated exactly)."""
    tab = np.empty((1, 3, system.table.shape[2]))
    out = np.empty((tau.size, 3))
    for i in range(tau.size):
        tab[0, 0] = system.coefficients_at(float(tau[i]))
        out[i] = system.model.observe(np.ascontiguousarray(states[i]), tab, 0, 0, system.prm)
    return out


def stroboscopic(system: System, transient: int = 100, periods: int = 200, at: str = "forcing",
                 y0=None) -> Section:
    """The state at every forcing (``at="forcing"``) or mesh (``at="mesh"``) period."""
    if at not in ("forcing", "mesh"):
        raise ParameterError(f"option 'section' = {at!r} is not allowed: allowed is forcing, "
                             "mesh or max")
    stride = system.steps_per_period if at == "forcing" else system.steps_per_mesh
    rec = simulate(system, transient=transient, periods=periods, y0=y0, stride=stride)
    return Section(f"stroboscopic ({at} period)", rec.tau, rec.states, rec.delta, rec.ddelta)


def hyperplane(system: System, observable: str = "ddelta", level: float = 0.0,
               direction: int = -1, transient: int = 100, periods: int = 200,
               max_points: int = 100_000, y0=None) -> Section:
    """Crossings of ``observable = level`` in ``direction`` (+1 up, -1 down, 0 both)."""
    if observable not in SECTION_OBSERVABLES:
        raise ParameterError(f"option 'observable' = {observable!r} is not allowed: allowed is "
                             + ", ".join(SECTION_OBSERVABLES))
    if direction not in (-1, 0, 1):
        raise ParameterError(f"option 'direction' = {direction!r} is not allowed: allowed is "
                             "-1, 0 or 1")
    rec = simulate(system, transient=transient, periods=1, y0=y0, stride=system.steps_per_period)
    y = rec.final_state.copy()
    seg = advance(system, y, rec.final_step, periods * system.steps_per_period, record=False,
                  section=(observable, float(level), int(direction)), max_sections=max_points)
    if seg.status != STATUS_OK:
        raise IntegrationError(f"the response {STATUS_TEXT[seg.status]} while sectioning",
                               status=seg.status)
    tau = seg.sections[:, 0] * system.dt
    states = seg.sections[:, 1:]
    obs = observables_at(system, tau, states)
    name = {"delta": "delta/b", "ddelta": "d(delta/b)/dtau", "force": "F/(k_mm b)"}[observable]
    arrow = {1: "upward", -1: "downward", 0: "both directions"}[direction]
    return Section(f"{name} = {level:g}, {arrow}", tau, states, obs[:, 0], obs[:, 1])


def maxima_section(system: System, **kw) -> Section:
    """delta/b at its maxima: ``d(delta/b)/dtau = 0`` crossed downward."""
    return hyperplane(system, "ddelta", 0.0, -1, **kw)
