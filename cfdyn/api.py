"""The Python API: the same names and defaults as the command line, returning data.

    import numpy as np, cfdyn
    m = cfdyn.model("bending-torsion", k=0.2)            # same names as --set, validated
    r = cfdyn.simulate(m, omega_h=0.45, transient=20, periods=5)
    c = cfdyn.classify(m, omega_h=0.45)                   # or cfdyn.classify(r)
    s = cfdyn.sweep(m, "omega_h", np.linspace(0.30, 0.50, 5), out="s.h5")
    lim = cfdyn.limit(m)
    o = cfdyn.periodic_orbit(m, omega_h=0.45)             # shooting: multipliers, stability

Every function takes a ``ModelInstance`` (from ``cfdyn.model``) or a bound ``System``; the
single-point analyses also take a recorded response (``Record``) and then analyse it as it is.
Figures are in ``cfdyn.plotting``: each returns a matplotlib Figure and saves only when asked.
See docs/api.md.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .errors import ParameterError
from .models import Model, System, get_model, require
from .params import as_dict, make_params, replace
from .response import DEFAULT_RECORD_PERIODS, DEFAULT_TRANSIENT_PERIODS, Record


@dataclass(frozen=True)
class ModelInstance:
    """A registered model with validated parameter values (``cfdyn.model``)."""

    model: Model
    params: Any

    @property
    def name(self) -> str:
        return self.model.name

    def at(self, omega_h: float | None = None, steps_per_mesh: int | None = None) -> System:
        """The system bound at ``omega_h`` (default: the model's own)."""
        from .models import build_system

        return build_system(self.model, omega_h, params=self.params,
                            steps_per_mesh=steps_per_mesh)

    def with_values(self, **values) -> ModelInstance:
        """A copy with some parameter values changed (validated)."""
        return ModelInstance(self.model, replace(self.params, **values))

    def values(self) -> dict:
        """Every parameter value, by name."""
        return as_dict(self.params)


def model(name: str = "bending-torsion", **values) -> ModelInstance:
    """The model ``name`` of the registry with parameter ``values`` (the names of ``--set``)."""
    m = get_model(name)
    return ModelInstance(m, make_params(m.name, values))


def _system(target, omega_h=None, steps_per_mesh=None) -> System:
    if isinstance(target, System):
        if omega_h is not None and omega_h != target.omega_h:
            return target.model.build(target.params, omega_h, steps_per_mesh)
        return target
    if isinstance(target, ModelInstance):
        return target.at(omega_h, steps_per_mesh)
    if isinstance(target, str):
        return model(target).at(omega_h, steps_per_mesh)
    raise ParameterError(f"argument 'model' = {target!r} is not a model: allowed is "
                         "cfdyn.model(...), a System or a model name")


def simulate(target, omega_h: float | None = None, transient: int = DEFAULT_TRANSIENT_PERIODS,
             periods: int = DEFAULT_RECORD_PERIODS, samples_per_mesh: int | None = None,
             y0=None, steps_per_mesh: int | None = None) -> Record:
    """Integrate from rest (or ``y0``), drop ``transient`` forcing periods, record ``periods``
    (``cfdyn simulate``).  Raises IntegrationError, with the partial record, on divergence."""
    from .response import simulate as run

    return run(_system(target, omega_h, steps_per_mesh), transient=transient, periods=periods,
               samples_per_mesh=samples_per_mesh, y0=y0)


def classify(target, omega_h: float | None = None, transient: int = 200, periods: int = 300,
             max_period: int = 32, tol: float = 1e-5, lyapunov: bool = True,
             steps_per_mesh: int | None = None):
    """Motion type with its evidence, and the contact regime (``cfdyn classify``).  Given a
    ``Record``, classifies that record as it is (transient and periods do not apply)."""
    from .analysis.classify import Policy, classify_record
    from .analysis.classify import classify as run

    if isinstance(target, Record):
        return classify_record(target, Policy(max_period=max_period, tol=tol),
                               lyapunov=lyapunov)
    return run(_system(target, omega_h, steps_per_mesh), transient=transient, periods=periods,
               max_period=max_period, tol=tol, lyapunov=lyapunov)


def poincare(target, omega_h: float | None = None, section: str = "forcing",
             transient: int = 100, periods: int = 200, steps_per_mesh: int | None = None):
    """Stroboscopic Poincare section at the forcing or mesh period (``cfdyn poincare``).  Given
    a ``Record``, the section of that record (its samples at whole periods)."""
    from .analysis.poincare import Section, stroboscopic

    if isinstance(target, Record):
        sys_ = target.system
        if section not in ("forcing", "mesh"):
            raise ParameterError(f"option 'section' = {section!r} is not allowed for a record: "
                                 "allowed is forcing or mesh")
        steps = sys_.steps_per_period if section == "forcing" else sys_.steps_per_mesh
        if steps % target.stride:
            raise ParameterError(f"the record's stride ({target.stride} steps) does not divide "
                                 f"the {section} period ({steps} steps)")
        every = steps // target.stride
        return Section(f"stroboscopic ({section} period)", target.tau[::every],
                       target.states[::every], target.delta[::every], target.ddelta[::every])
    return stroboscopic(_system(target, omega_h, steps_per_mesh), transient, periods,
                        at=section)


def spectrum(target, omega_h: float | None = None, observable: str = "delta",
             window: str = "rect", transient: int = 100, periods: int = 20,
             steps_per_mesh: int | None = None):
    """Amplitude spectrum over whole forcing periods (``cfdyn spectrum``); of a ``Record`` as
    it is."""
    from .analysis.spectrum import check_observable, check_window, record_spectrum

    check_window(window)
    if not isinstance(target, Record):
        system = _system(target, omega_h, steps_per_mesh)
        check_observable(system, observable)
        target = simulate(system, transient=transient, periods=periods,
                          samples_per_mesh=64, steps_per_mesh=steps_per_mesh)
    return record_spectrum(target, observable, window)


def lyapunov(target, omega_h: float | None = None, n_exponents: int | None = 1,
             transient: int = 50, periods: int = 200, steps_per_mesh: int | None = None):
    """The largest Lyapunov exponents from the variational equations (Benettin); given a
    ``Record``, started from its final state with no further transient."""
    from .analysis.lyapunov import lyapunov_spectrum

    if isinstance(target, Record):
        return lyapunov_spectrum(target.system, n_exponents, transient=0, periods=periods,
                                 y0=target.final_state)
    return lyapunov_spectrum(_system(target, omega_h, steps_per_mesh), n_exponents,
                             transient=transient, periods=periods)


def _instance(target) -> ModelInstance:
    if isinstance(target, ModelInstance):
        return target
    if isinstance(target, System):
        return ModelInstance(target.model, target.params)
    if isinstance(target, str):
        return model(target)
    raise ParameterError(f"argument 'model' = {target!r} is not a model: allowed is "
                         "cfdyn.model(...), a System or a model name")


def _fixed_values(inst: ModelInstance) -> dict:
    """The parameter values that differ from the defaults (what a campaign spec stores)."""
    default = inst.model.params_class()
    return {f.name: getattr(inst.params, f.name) for f in dataclasses.fields(inst.params)
            if getattr(inst.params, f.name) != getattr(default, f.name)}


def _run_new_campaign(spec, out, workers, progress=None, executor=None):
    from .campaign import new_campaign, open_campaign, run_campaign
    from .validate import not_existing

    out = not_existing("out", out, resume="cfdyn.resume(...)")
    run_campaign(out, new_campaign(out, spec), workers=workers, progress=progress,
                 executor=executor)
    return open_campaign(out)


def sweep(target, param: str, values, out, direction: str = "both", omega_h=None,
          initial_conditions: int = 1, transient: int = 40, record: int = 30,
          section: str = "forcing", lyapunov: bool = False, workers: int | None = None,
          progress=None, executor=None, **options):
    """Orbit diagram over ``param`` continued up and/or down (``cfdyn bifurcation``): a
    one-axis campaign written to ``out`` (HDF5) and returned read back (``Campaign``).
    ``executor``: where the points run (default the process pool; e.g. a ``DaskExecutor``,
    shut down by the caller)."""
    from .campaign import build_spec

    inst = _instance(target)
    if param == "omega_h":
        require(inst.model, "forced", "a sweep over omega_h")
    spec = build_spec(inst.name, [{"name": param, "values": list(np.ravel(values))}],
                      _fixed_values(inst), direction=direction, omega_h=omega_h,
                      initial_conditions=initial_conditions, transient=transient,
                      record=record, section=section, lyapunov=lyapunov,
                      name=f"orbit diagram over {param}", **options)
    return _run_new_campaign(spec, out, workers, progress, executor)


def regime_map(target, x: tuple[str, Any], y: tuple[str, Any], out, direction: str = "up",
               transient: int = 40, record: int = 20, workers: int | None = None,
               progress=None, executor=None):
    """Regime map over two axes (``cfdyn map``): ``x = ("omega_h", values)`` is continued,
    ``y = (name, values)`` has one branch per value; returns the ``Campaign``."""
    from .campaign import build_spec

    inst = _instance(target)
    require(inst.model, "backlash", "a regime map")
    axes = [{"name": n, "values": list(np.ravel(v))} for n, v in (x, y)]
    spec = build_spec(inst.name, axes, _fixed_values(inst), direction=direction,
                      transient=transient, record=record, name="regime map")
    return _run_new_campaign(spec, out, workers, progress, executor)


def limit(target, omega_range: tuple[float, float] = (0.05, 1.5), tol: float | None = None,
          transient: int = 40, record: int = 20, steps_per_mesh: int | None = None,
          method: str = "grazing"):
    """The reverse-contact limit and the separation onset, up and down (``cfdyn limit``):
    ``method="grazing"`` (the default) locates them as grazing points of the continued orbit
    (``tol`` 1e-8; the sweep's value, with the reason, where the orbit loses stability
    first), ``"sweep"`` brackets them by bisection over brute-force sweeps (``tol`` 1e-3).
    ``transient``: forcing periods from rest before the first point (both methods) and a
    sweep's trial; ``record``: a sweep's recorded periods (the grazing method's fallback)."""
    from .analysis.limit import find_limits, limit_method

    inst = _instance(target)
    require(inst.model, "backlash", "a reverse-contact limit")
    require(inst.model, "forced", "a reverse-contact limit")
    tol = limit_method(method, tol)
    if method == "grazing":
        from .orbits.grazing import grazing_limits

        return grazing_limits(inst, omega_range, loc_tol=tol, transient=transient,
                              record=record, steps_per_mesh=steps_per_mesh)
    return find_limits(inst.name, params=inst.params, omega_range=omega_range, tol=tol,
                       transient=transient, record=record, steps_per_mesh=steps_per_mesh)


def periodic_orbit(target, omega_h: float | None = None, period: int = 1, y0=None,
                   tol: float = 1e-10, settle: int = 200, steps_per_mesh: int | None = None):
    """A period-``period`` orbit by shooting, with its Floquet multipliers (``cfdyn orbit``).
    ``y0``: a start state at tau = 0, or a previous ``Orbit`` (continuing from it); default
    the state after ``settle`` forcing periods from rest."""
    from .orbits.shooting import Orbit
    from .orbits.shooting import periodic_orbit as run

    if isinstance(y0, Orbit):
        y0 = y0.state
    return run(_system(target, omega_h, steps_per_mesh), period=period, y0=y0, tol=tol,
               settle=settle)


def continuation(target, parameter: str, start: float, stop: float, omega_h=None,
                 period: int = 1, **options):
    """A branch of period-``period`` orbits continued in ``parameter`` from ``start`` to
    ``stop`` (``cfdyn continue``): a ``Branch`` with per-point parameter, states, multipliers,
    stability, extent of delta/b and contact regime, its folds, period doublings and
    Neimark-Sacker points, and why it stopped; with ``switch=True`` also the period-doubled
    branches (``Branch.switched``).  ``options``: ``switch``, ``ds``, ``ds_min``, ``ds_max``,
    ``max_points``, ``tol``, ``loc_tol``, ``settle``, ``steps_per_mesh``, ``y0``, ``fast``
    (contracting stretches by natural-parameter steps, ``cfdyn.orbits.contracting``)."""
    from .orbits.continuation import continuation as run

    return run(_instance(target), parameter, start, stop, omega_h=omega_h, period=period,
               **options)


def limit_curves(target, name: str, start: float, stop: float, points: int = 11,
                 by: tuple[str, Any] | None = None, kind: str = "reverse-contact grazing",
                 omega_range: tuple[float, float] = (0.05, 1.5)):
    """The limit (a grazing point of the period-1 orbit) followed in ``name`` from ``start``
    to ``stop`` (``cfdyn limit --method grazing --over``): a list of ``(label, LimitCurve)``,
    one curve per value of ``by = (name2, values)`` (one curve, label "", without it)."""
    from .orbits.limit_curve import grazing_curve

    inst = _instance(target)
    groups = [("", inst)]
    if by is not None:
        name2, values = by
        groups = [(f"{name2} = {v:g}", inst.with_values(**{name2: v})) for v in values]
    return [(label, grazing_curve(m, name, start, stop, kind=kind, omega_range=omega_range,
                                  points=points)) for label, m in groups]


def fold_curves(target, name: str, start: float, stop: float, points: int = 11,
                omega_range: tuple[float, float] = (0.05, 1.5),
                steps_per_mesh: int | None = None):
    """Every fold of the period-1 branch over ``omega_range`` at ``name = start`` followed in
    ``name`` to ``stop`` (``cfdyn continue --follow``): a list of ``LimitCurve``."""
    from .orbits.limit_curve import fold_curves as run

    inst = _instance(target)
    return run(inst.with_values(**{name: start}), name, start, stop, omega_range=omega_range,
               points=points, steps_per_mesh=steps_per_mesh)


def open_campaign(path):
    """Read a campaign's HDF5 file back (``Campaign``: labelled arrays, spec, provenance)."""
    from .campaign import open_campaign as _open

    return _open(path)


def resume(path, workers: int | None = None, progress=None, executor=None):
    """Finish an interrupted campaign (``cfdyn campaign resume``) and return it read back;
    ``executor``: e.g. ``cfdyn.campaign.dask_executor.DaskExecutor.connect(...)`` (shut down
    by the caller)."""
    from .campaign import load_campaign, open_campaign, run_campaign

    run_campaign(Path(path), load_campaign(Path(path)), workers=workers, progress=progress,
                 executor=executor)
    return open_campaign(path)
