"""The model contract: what every model of cfdyn provides, written down once.

A model is a ``Model`` record in the registry (``cfdyn.models.REGISTRY``).  Commands, analyses
and campaigns ask it what it has, and never test its name.  To add a model, write one module
that defines the kernels below and a ``MODEL = Model(...)`` record, and list it in
``cfdyn/models/__init__.py``; the conformance tests (``tests/test_models.py``) then run for it:
one compilation and a cache hit in a second process, the Jacobian-vector product against finite
differences, Liouville's formula, and every command either works or refuses in one line.

What a model provides
---------------------
``name``, ``state_names``
    The registry key and the dimensionless states (positions, then velocities).
``params_class``
    The frozen dataclass of its parameters (``cfdyn.params``): names, units, ranges, defaults.
``frequency``
    What ``omega_h`` means for it: ``"omega_h"`` (the dimensionless mesh frequency of the gear
    models and ``sdof``), the name of the forcing-frequency parameter (``"omega"`` for Duffing and
    Mathieu), or ``None`` for an autonomous system (Lorenz).  A model with a frequency has a
    forcing period: stroboscopic sections, orbit diagrams over omega_h and periodic orbits apply.
``default_frequency``
    ``omega_h`` when the caller gives none: a number, or the name of the parameter to read.
``backlash``
    True when ``delta/b`` has contact regimes (drive contact, separation, back contact): contact
    classification, reverse-contact limits and regime maps apply.
``gear_geometry``
    True for the curve-face gear models: rpm, mesh orders, the geometry checks and the pitch
    curve apply.
Kernels (numba; the drivers are ``cache=True, nogil=True`` and inline the generic loops:
    a sweep's points run on threads of one process, ``cfdyn.campaign.thread_executor``)
    ``rhs(y, tab, row, stage, prm, dydt) -> delta`` in place (cached, for Python callers such as
    the scipy reference); ``jvp(y, v, tab, row, stage, prm, out)``, the Jacobian-vector product;
    ``observe(y, tab, row, stage, prm) -> (delta/b, d(delta/b)/dtau, force)``;
    ``integrate(...)`` the RK4 driver (``cfdyn.integrate.rk4.rk4_run``) and
    ``integrate_tangent(...)`` the variational driver with re-orthonormalisation (Lyapunov
    exponents, ``cfdyn.integrate.tangent.tangent_run``) and ``integrate_variational(...)`` the
    one without (monodromy matrices, ``variational_run``); a forced model also has
    ``integrate_ensemble(...)``, the stroboscopic map of many starts at once
    (``cfdyn.integrate.ensemble.ensemble_run``: attractor searches); a gear model
    with dimensional scales also has ``rates_at_samples(states, tab, j0, stride, prm, out)``,
    ``dy/dtau`` at recorded states (``cfdyn.integrate.rates``: accelerations of
    ``cfdyn.quantities``).
``trace``
    ``trace(system, y, tau) -> float``, the trace of the Jacobian in closed form (Liouville's
    formula: the sum of the Lyapunov exponents and ``log det`` of a monodromy matrix).
``build(params, omega_h, steps_per_mesh) -> System``
    Bind validated parameters at one frequency: coefficient tables over one forcing period, the
    kernel scalars, the rest state, and the divergence bound.
``summary(params) -> dict``
    The derived quantities that ``cfdyn info`` prints.

Kernels assume clean input: parameters are validated in ``cfdyn.params`` and options at the API
boundary, once.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True, eq=False)
class Model:
    """One registered model (see the module docstring for the contract)."""

    name: str
    state_names: tuple[str, ...]
    params_class: type
    frequency: str | None
    default_frequency: float | str | None
    backlash: bool
    gear_geometry: bool
    rhs: Any
    jvp: Any
    observe: Any
    integrate: Any
    integrate_tangent: Any
    integrate_variational: Any
    trace: Callable
    build: Callable
    summary: Callable[[Any], dict]
    description: str = ""
    integrate_ensemble: Any = None
    rates_at_samples: Any = None

    @property
    def forced(self) -> bool:
        """True when the model has a forcing period (not autonomous)."""
        return self.frequency is not None

    @property
    def n_states(self) -> int:
        return len(self.state_names)

    def capabilities(self) -> dict:
        """What the model has, as the JSON of ``cfdyn info`` reports it."""
        return {"frequency": self.frequency, "forcing_period": self.forced,
                "backlash": self.backlash, "gear_geometry": self.gear_geometry,
                "states": list(self.state_names)}

    def __repr__(self) -> str:
        return f"Model({self.name!r})"
