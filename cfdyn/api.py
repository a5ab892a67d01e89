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
from typing import Any

import numpy as np

from .errors import CfdynError, Interrupted, ParameterError
from .models import System, get_model, require
from .models.instance import ModelInstance
from .params import make_params
from .response import DEFAULT_RECORD_PERIODS, DEFAULT_TRANSIENT_PERIODS, Record


def model(name: str = "bending-torsion", **values) -> ModelInstance:
    """The model ``name`` of the registry with parameter ``values`` (the names of ``--set``).

    Args:
        name: a model of the registry (``cfdyn.REGISTRY``): bending-torsion, torsional, sdof,
            duffing, mathieu or lorenz.
        **values: parameter values by name (``cfdyn.params``), in SI units for the gear models:
            lengths in m (``module``, ``b``, ``e0``, ``e_r``), ``T2`` in N m, masses in kg,
            inertias in kg m^2, stiffnesses in N/m, damping in N s/m, ``alpha_u`` in degrees,
            phases in rad, ``k``, ``eps_mm`` and tooth counts dimensionless; every parameter of
            ``sdof`` (lengths over the half backlash b, forces over k_mm b) and of the textbook
            models is dimensionless.

    Returns:
        ModelInstance: the model with its validated values.
    """
    m = get_model(name)
    return ModelInstance(m, make_params(m.name, values))


def _system(target, omega_h=None, steps_per_mesh=None, rpm=None) -> System:
    """The system a call runs: ``target`` bound at ``omega_h`` or at the pinion speed ``rpm``
    (the gear models, ``cfdyn.units``), or a bound ``System`` as it is."""
    if isinstance(target, System):
        if rpm is not None:
            from .models import speed_in_omega_h

            omega_h = speed_in_omega_h(target.model, target.params, omega_h, rpm)
        if omega_h is not None and omega_h != target.omega_h:
            return target.model.build(target.params, omega_h, steps_per_mesh)
        return target
    if isinstance(target, ModelInstance):
        return target.at(omega_h, steps_per_mesh, rpm=rpm)
    if isinstance(target, str):
        return model(target).at(omega_h, steps_per_mesh, rpm=rpm)
    raise ParameterError(f"argument 'model' = {target!r} is not a model: allowed is "
                         "cfdyn.model(...), a System or a model name")


def simulate(target, omega_h: float | None = None, transient: int = DEFAULT_TRANSIENT_PERIODS,
             periods: int = DEFAULT_RECORD_PERIODS, samples_per_mesh: int | None = None,
             y0=None, steps_per_mesh: int | None = None, rpm: float | None = None,
             settle: bool = False) -> Record:
    """Integrate from rest (or ``y0``), drop ``transient`` forcing periods, record ``periods``
    (``cfdyn simulate``).  Raises IntegrationError, with the partial record, on divergence.

    Args:
        target: a ``ModelInstance`` (``cfdyn.model``), a bound ``System`` or a model name.
        omega_h: the dimensionless mesh frequency Omega_h/omega_n (for Duffing and Mathieu
            their forcing frequency ``omega``); None: that of a bound ``System``, else the
            model's default (0.3 for the gears and ``sdof``).
        transient: forcing periods integrated from the start and dropped (default 30).
        periods: forcing periods recorded (default 2).
        samples_per_mesh: samples per mesh period in the record (about: the stride divides the
            steps per mesh period); None: every RK4 step.
        y0: the start state at tau = 0, dimensionless: one value per state in the order of
            ``System.state_names`` (lengths over the half backlash b, velocities d/dtau);
            None: at rest at the static deflection.
        steps_per_mesh: RK4 steps per mesh period; None: the default grid (at least 64 a mesh
            period and a step of at most 0.06 in tau).
        rpm: the pinion speed in rpm (rev/min) instead of ``omega_h``, the gear models
            (``omega_h = rpm / rpm_per_omega_h`` of ``cfdyn info``, ``cfdyn.units``).
        settle: end the transient when the response has settled onto a periodic orbit
            (``cfdyn.analysis.settling``; ``transient`` is then the most forcing periods it
            runs).

    Returns:
        Record: ``tau`` (dimensionless time omega_n t), the dimensionless states, ``delta``
            (delta/b), ``ddelta`` (d(delta/b)/dtau), ``force`` (mesh force over k_mm b) and
            ``transient`` (how the transient ended: its forcing periods, settled or not).

    Raises:
        IntegrationError: the response diverged (``.partial`` holds the record up to there).
    """
    from . import validate
    from .response import simulate as run

    system = _system(target, omega_h, steps_per_mesh, rpm)
    if y0 is not None:
        y0 = validate.state("y0", y0, system.n_states, system.state_names)
    return run(system, transient=transient, periods=periods,
               samples_per_mesh=samples_per_mesh, y0=y0, settle=_settle_rule(settle))


def _settle_rule(settle, max_period: int = 32):
    """The settling rule of ``settle=True`` (``cfdyn.analysis.settling``), None for False."""
    from . import validate
    from .analysis.settling import rule_for

    return rule_for(validate.flag("settle", settle), max_period)


def physical_quantities(response):
    """The physical observables of a record of the 5-DOF gear (``cfdyn.quantities``): time
    [s], DTE [um], mesh force [N], bearing forces [N] and the accelerations of the pinion and
    wheel centres [m/s^2] from the equations of motion, and the dynamic factor.

    Args:
        response: a ``Record`` of the bending-torsion model (``simulate``), in its
            dimensionless units (lengths over b, tau = omega_n t).

    Returns:
        Quantities: ``q[name]`` an array in ``UNITS[name]`` (s, um, N, m/s^2), ``q.summary()``
            (dynamic factor, DTE peak to peak and rms in um, peak and rms accelerations in
            m/s^2, peak bearing forces in N), ``q.to_xarray()``.
    """
    from .quantities import quantities

    return quantities(response)


def classify(target, omega_h: float | None = None, transient: int = 200, periods: int = 300,
             max_period: int = 32, tol: float = 1e-5, lyapunov: bool = True,
             steps_per_mesh: int | None = None,
             rpm: float | None = None, settle: bool = False):
    """Motion type with its evidence, and the contact regime (``cfdyn classify``).  Given a
    ``Record``, classifies that record as it is (transient and periods do not apply).

    Args:
        target: a ``ModelInstance`` (``cfdyn.model``), a bound ``System``, a model name, or a
            ``Record`` (then analysed as recorded).
        omega_h: the dimensionless mesh frequency Omega_h/omega_n (for Duffing and Mathieu
            their forcing frequency ``omega``); None: that of a bound ``System``, else the
            model's default (0.3 for the gears and ``sdof``); unused for a ``Record``.
        transient: forcing periods dropped before the record.
        periods: forcing periods recorded and classified.
        max_period: the largest n of period-n, in forcing periods.
        tol: the section-repeat tolerance, relative to the attractor's extent in each state
            (dimensionless).
        lyapunov: whether the largest Lyapunov exponent is computed as evidence.
        steps_per_mesh: RK4 steps per mesh period; None: the default grid (at least 64 a mesh
            period and a step of at most 0.06 in tau).
        rpm: the pinion speed in rpm (rev/min) instead of ``omega_h``, the gear models
            (``omega_h = rpm / rpm_per_omega_h`` of ``cfdyn info``, ``cfdyn.units``).
        settle: end the transient when the response has settled onto a periodic orbit
            (``cfdyn.analysis.settling``; ``transient`` is then the most forcing periods it
            runs; those run are ``transient_periods`` of the result).

    Returns:
        Classification: the label (period-n counted in forcing periods, quasi-periodic,
            chaotic, ...), its confidence, the period in forcing periods, the largest Lyapunov
            exponent per forcing period with its uncertainty, the 0-1 test's K (dimensionless,
            0 to 1), the off-grid spectral lines, the contact regime (min and max of delta/b,
            time fractions), ``omega_h`` (dimensionless) and ``rpm`` (rev/min of the pinion).
    """
    from . import validate
    from .analysis.classify import Policy, classify_record
    from .analysis.classify import classify as run

    lyapunov = validate.flag("lyapunov", lyapunov)
    if isinstance(target, Record):
        return classify_record(target, Policy(max_period=max_period, tol=tol),
                               lyapunov=lyapunov)
    return run(_system(target, omega_h, steps_per_mesh, rpm), transient=transient, periods=periods,
               max_period=max_period, tol=tol, lyapunov=lyapunov,
               settle=_settle_rule(settle, max_period))


def poincare(target, omega_h: float | None = None, section: str = "forcing",
             transient: int = 100, periods: int = 200, steps_per_mesh: int | None = None,
             rpm: float | None = None):
    """Stroboscopic Poincare section at the forcing or mesh period (``cfdyn poincare``).  Given
    a ``Record``, the section of that record (its samples at whole periods).

    Args:
        target: a ``ModelInstance`` (``cfdyn.model``), a bound ``System``, a model name, or a
            ``Record`` (then analysed as recorded).
        omega_h: the dimensionless mesh frequency Omega_h/omega_n (for Duffing and Mathieu
            their forcing frequency ``omega``); None: that of a bound ``System``, else the
            model's default (0.3 for the gears and ``sdof``); unused for a ``Record``.
        section: ``"forcing"`` or ``"mesh"``: the state at every forcing or every mesh period.
        transient: forcing periods dropped.
        periods: forcing periods recorded.
        steps_per_mesh: RK4 steps per mesh period; None: the default grid (at least 64 a mesh
            period and a step of at most 0.06 in tau).
        rpm: the pinion speed in rpm (rev/min) instead of ``omega_h``, the gear models
            (``omega_h = rpm / rpm_per_omega_h`` of ``cfdyn info``, ``cfdyn.units``).

    Returns:
        Section: ``tau`` (dimensionless time), the dimensionless ``states``, ``delta``
            (delta/b) and ``ddelta`` (d(delta/b)/dtau) at each section point.
    """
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
    return stroboscopic(_system(target, omega_h, steps_per_mesh, rpm), transient, periods,
                        at=section)


def spectrum(target, omega_h: float | None = None, observable: str = "delta",
             window: str = "rect", transient: int = 100, periods: int = 20,
             steps_per_mesh: int | None = None,
             rpm: float | None = None, g: bool = False):
    """Amplitude spectrum over whole forcing periods (``cfdyn spectrum``); of a ``Record`` as
    it is.

    Args:
        target: a ``ModelInstance`` (``cfdyn.model``), a bound ``System``, a model name, or a
            ``Record`` (then analysed as recorded).
        omega_h: the dimensionless mesh frequency Omega_h/omega_n (for Duffing and Mathieu
            their forcing frequency ``omega``); None: that of a bound ``System``, else the
            model's default (0.3 for the gears and ``sdof``); unused for a ``Record``.
        observable: ``"delta"`` (delta/b), ``"ddelta"`` (d(delta/b)/dtau), ``"force"`` (mesh
            force over k_mm b) or a state name (dimensionless); or, of a gear model, a
            physical observable (``cfdyn.quantities``: ``dte`` [um], ``mesh_force`` [N],
            ``ax1`` [m/s^2], ``disp_x1`` [um], ``vel_x1`` [mm/s], ``Fx1`` [N], ...).
        window: ``"rect"`` or ``"hann"`` (amplitude-corrected).
        transient: forcing periods dropped.
        periods: forcing periods analysed (64 samples a mesh period).
        steps_per_mesh: RK4 steps per mesh period; None: the default grid (at least 64 a mesh
            period and a step of at most 0.06 in tau).
        rpm: the pinion speed in rpm (rev/min) instead of ``omega_h``, the gear models
            (``omega_h = rpm / rpm_per_omega_h`` of ``cfdyn info``, ``cfdyn.units``).
        g: accelerations in g (9.80665 m/s^2) instead of m/s^2.

    Returns:
        Spectrum: one-sided amplitudes, in the observable's unit (``unit``), against the
            frequency in mesh orders (multiples of the mesh frequency) and, for the gear
            models, ``frequency("pinion")`` in pinion orders and ``frequency("hz")`` in Hz.
    """
    from .analysis.spectrum import check_window, record_spectrum
    from .quantities import check_observable

    check_window(window)
    if not isinstance(target, Record):
        system = _system(target, omega_h, steps_per_mesh, rpm)
        check_observable(system, observable, "observable")
        target = simulate(system, transient=transient, periods=periods,
                          samples_per_mesh=64, steps_per_mesh=steps_per_mesh)
    return record_spectrum(target, observable, window, g=g)


def lyapunov(target, omega_h: float | None = None, n_exponents: int | None = 1,
             transient: int = 50, periods: int = 200, steps_per_mesh: int | None = None,
             rpm: float | None = None):
    """The largest Lyapunov exponents from the variational equations (Benettin); given a
    ``Record``, started from its final state with no further transient.

    Args:
        target: a ``ModelInstance`` (``cfdyn.model``), a bound ``System``, a model name, or a
            ``Record`` (then analysed as recorded).
        omega_h: the dimensionless mesh frequency Omega_h/omega_n (for Duffing and Mathieu
            their forcing frequency ``omega``); None: that of a bound ``System``, else the
            model's default (0.3 for the gears and ``sdof``); unused for a ``Record``.
        n_exponents: how many exponents, largest first (1 to the number of states; None: all).
        transient: forcing periods dropped before the exponents are averaged (none for a
            ``Record``).
        periods: forcing periods the exponents are averaged over.
        steps_per_mesh: RK4 steps per mesh period; None: the default grid (at least 64 a mesh
            period and a step of at most 0.06 in tau).
        rpm: the pinion speed in rpm (rev/min) instead of ``omega_h``, the gear models
            (``omega_h = rpm / rpm_per_omega_h`` of ``cfdyn info``, ``cfdyn.units``).

    Returns:
        LyapunovResult: the exponents per unit tau (dimensionless time; ``.per_forcing_period``
            per forcing period), their convergence estimate per unit tau, and the running
            estimates.
    """
    from . import validate
    from .analysis.lyapunov import lyapunov_spectrum

    system = target.system if isinstance(target, Record) else _system(target, omega_h,
                                                                      steps_per_mesh, rpm)
    if n_exponents is not None:
        n_exponents = validate.integer("n_exponents", n_exponents, 1, system.n_states,
                                       "at most one per state")
    transient, periods = validate.forcing_run(transient, periods, system.steps_per_period,
                                              "the Lyapunov run")
    if isinstance(target, Record):
        return lyapunov_spectrum(system, n_exponents, transient=0, periods=periods,
                                 y0=target.final_state)
    return lyapunov_spectrum(system, n_exponents, transient=transient, periods=periods)


def _omega_range(name: str, value) -> tuple[float, float]:
    """A range of omega_h searched or continued over: ``(a, b)``, a < b, within the bounds of
    ``validate.frequency``."""
    from . import validate

    return validate.interval(name, value, validate.OMEGA_H_MIN, validate.OMEGA_H_MAX,
                             validate.OMEGA_H_WHY)


def _steps_arg(name: str, value) -> int | None:
    """RK4 steps per mesh period: None (the default grid) or an integer the models take."""
    from . import validate
    from .models.base import MAX_STEPS_PER_MESH

    return None if value is None else validate.integer(name, value, 4, MAX_STEPS_PER_MESH)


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


def _campaign_args(out, workers, progress, executor, new: bool = True):
    """The arguments of a campaign run (``sweep``, ``regime_map``, ``resume``), checked before
    the spec is built: ``out`` an HDF5 file that can be written (or, for ``resume``, a file
    name), ``workers`` a count, ``progress`` a callable, ``executor`` one with ``submit``.
    ``new``: ``out`` is the file a new campaign is written to (else the caller checks it)."""
    from . import validate

    if new:
        out = validate.output_path("out", out, validate.DATA_SUFFIXES)
    workers = validate.workers("workers", workers)
    if progress is not None and not callable(progress):
        raise ParameterError(f"argument 'progress' = {validate.shown(progress)} is not "
                             "allowed: allowed is None or a function progress(done, total)")
    if executor is not None and not callable(getattr(executor, "submit", None)):
        raise ParameterError(f"argument 'executor' = {validate.shown(executor)} is not "
                             "allowed: allowed is None or an executor with submit() (e.g. "
                             "cfdyn.campaign.dask_executor.DaskExecutor.connect(...))")
    return out, workers


def _axis_arg(name: str, axis, shown=None) -> dict:
    """``regime_map``'s ``x`` or ``y``: a pair (parameter name, values); ``shown``: what
    the message quotes (default ``axis``)."""
    from . import validate

    if isinstance(axis, (tuple, list)) and len(axis) == 2 and \
            not isinstance(axis[1], (str, bytes, dict)):  # (the name: build_spec checks it)
        try:
            return {"name": axis[0], "values": list(np.ravel(axis[1]))}
        except (TypeError, ValueError):
            pass
    if shown is not None:
        raise ParameterError(f"argument '{name}' = {validate.shown(shown)} is not allowed: "
                             "allowed is a sequence of numbers")
    raise ParameterError(f"argument '{name}' = {validate.shown(axis)} is not allowed: allowed "
                         "is (name, values), a parameter and a sequence of numbers, e.g. "
                         "(\"omega_h\", numpy.linspace(0.3, 0.9, 61))")


def _run_new_campaign(spec, out, workers, progress=None, executor=None):
    from .campaign import new_campaign, open_campaign, run_campaign
    from .validate import not_existing

    out = not_existing("out", out, resume="cfdyn.resume(...)")
    run_campaign(out, new_campaign(out, spec), workers=workers, progress=progress,
                 executor=executor)
    return open_campaign(out)


def sweep(target, param: str, values, out, direction: str = "both", omega_h=None,
          initial_conditions: int = 1, transient: int | None = None, record: int = 30,
          section: str = "forcing", lyapunov: bool = False, workers: int | None = None,
          progress=None, executor=None, **options):
    """Orbit diagram over ``param`` continued up and/or down (``cfdyn bifurcation``): a
    one-axis campaign written to ``out`` (HDF5) and returned read back (``Campaign``).
    ``executor``: where the points run (default the process pool; e.g. a ``DaskExecutor``,
    shut down by the caller).

    Args:
        target: a ``ModelInstance`` (``cfdyn.model``), a bound ``System`` or a model name.
        param: the swept parameter: ``"omega_h"`` (the dimensionless mesh frequency),
            ``"rpm"`` (the pinion speed in rev/min, the gear models: each point at
            ``omega_h = rpm / rpm_per_omega_h``) or a numeric model parameter, in its unit
            (SI for the gear models, ``alpha_u`` in degrees).
        values: the values of ``param``, in its unit (dimensionless for omega_h, rev/min
            for rpm).
        out: the new HDF5 file the campaign is written to (``.h5``).
        direction: ``"up"``, ``"down"`` or ``"both"``: continued along increasing and/or
            decreasing values, each point starting from the state the previous one ended in.
        omega_h: the fixed dimensionless mesh frequency when ``param`` is not omega_h (None:
            the model's default).
        initial_conditions: above 1, that many random starts per point (spread 1 in delta/b),
            without continuation.
        transient: the most forcing periods dropped at each point (at least
            ``min_mesh_periods`` = 400 mesh periods; None: 400, or 40 with ``settle=False``):
            each point's transient ends when its response has settled
            (``cfdyn.analysis.settling``; ``settle=False`` in ``options``: always all of
            them); the periods run are stored per point (``transient_periods``).
        record: forcing periods analysed at each point (at least a quarter of
            ``min_mesh_periods`` mesh periods).
        section: the section stored per point, in delta/b: ``"forcing"`` or ``"mesh"``
            (stroboscopic) or ``"max"`` (the maxima of delta/b).
        lyapunov: whether each point gets its largest Lyapunov exponent, per forcing period
            (slower).
        workers: workers (None: min(2, CPU count)): threads of this process for a sweep's
            points, processes for limit searches.
        progress: None or a function ``progress(done, total)``, counted in points.
        executor: where the points run (default those workers; e.g. a ``DaskExecutor``,
            shut down by the caller).
        **options: any other option of a campaign spec by name (docs/campaigns.md), e.g.
            ``segments=4``, ``steps_per_mesh`` (RK4 steps per mesh period), ``max_period``
            (forcing periods), ``tol`` (section repeat, relative).

    Returns:
        Campaign: the campaign read back from ``out``.
    """
    from .campaign import build_spec

    out, workers = _campaign_args(out, workers, progress, executor)
    inst = _instance(target)
    if param == "omega_h":
        require(inst.model, "forced", "a sweep over omega_h")
    axis = _axis_arg("values", (param, values), shown=values)
    spec = build_spec(inst.name, [axis],
                      _fixed_values(inst), direction=direction, omega_h=omega_h,
                      initial_conditions=initial_conditions, transient=transient,
                      record=record, section=section, lyapunov=lyapunov,
                      name=f"orbit diagram over {param}", **options)
    return _run_new_campaign(spec, out, workers, progress, executor)


def regime_map(target, x: tuple[str, Any], y: tuple[str, Any], out, direction: str = "up",
               transient: int | None = None, record: int = 20, workers: int | None = None,
               progress=None, executor=None):
    """Regime map over two axes (``cfdyn map``): ``x = ("omega_h", values)`` is continued,
    ``y = (name, values)`` has one branch per value; returns the ``Campaign``.

    Args:
        target: a ``ModelInstance`` (``cfdyn.model``), a bound ``System`` or a model name.
        x: ``(name, values)``, axis 1, continued: ``"omega_h"`` (dimensionless) or
            a numeric model parameter, in its unit (SI for the gear
            models, ``alpha_u`` in degrees).
        y: ``(name, values)``, axis 2, one branch per value: a numeric model parameter, in
            its unit (SI for the gear models, ``alpha_u`` in degrees).
        out: the new HDF5 file the campaign is written to (``.h5``).
        direction: ``"up"``, ``"down"`` or ``"both"`` along axis 1.
        transient: the most forcing periods dropped at each point (it ends when the response
            has settled, ``cfdyn.analysis.settling``; None: 400).
        record: forcing periods analysed at each point.
        workers: workers (None: min(2, CPU count)): threads of this process for a sweep's
            points, processes for limit searches.
        progress: None or a function ``progress(done, total)``, counted in points.
        executor: where the points run (default those workers; e.g. a ``DaskExecutor``,
            shut down by the caller).

    Returns:
        Campaign: the campaign read back from ``out`` (per point the contact regime, min and
            max of delta/b, rpm in rev/min).
    """
    from .campaign import build_spec

    out, workers = _campaign_args(out, workers, progress, executor)
    inst = _instance(target)
    require(inst.model, "backlash", "a regime map")
    axes = [_axis_arg("x", x), _axis_arg("y", y)]
    spec = build_spec(inst.name, axes, _fixed_values(inst), direction=direction,
                      transient=transient, record=record, name="regime map")
    return _run_new_campaign(spec, out, workers, progress, executor)


def limit(target, omega_range: tuple[float, float] = (0.05, 1.5), tol: float | None = None,
          transient: int = 40, record: int = 20, steps_per_mesh: int | None = None,
          method: str = "grazing", accuracy: float | None = None,
          rpm_range: tuple[float, float] | None = None, settle: bool = True):
    """The reverse-contact limit and the separation onset, up and down, and every band of
    both regimes each sweep sees (``cfdyn limit``, docs/orbits.md "Bands"):
    ``method="grazing"`` (the default) follows each sweep's path through the continued branch
    tree, its band ends grazings or jumps at bifurcations located to ``tol`` (1e-8) plus their
    grid error (where the sweep lands on no continued orbit, the rest by the sweep method,
    with the reason); ``"sweep"`` brackets every change of regime by bisection over
    brute-force sweeps (``tol`` 1e-3).
    ``transient``: forcing periods from rest before the first point (both methods) and a
    sweep's trial; ``record``: a sweep's recorded periods (the grazing method's fallback).

    Args:
        target: a ``ModelInstance`` (``cfdyn.model``), a bound ``System`` or a model name.
        omega_range: ``(a, b)``: the range of the dimensionless mesh frequency omega_h searched
            (within 0.01 to 1000).
        tol: the location tolerance, in omega_h (dimensionless); None: 1e-8 for
            ``"grazing"``, 1e-3 for ``"sweep"``.
        transient: forcing periods from rest before the first point, and of a sweep's trial.
        record: forcing periods recorded by a sweep's trial.
        steps_per_mesh: RK4 steps per mesh period; None: the default grid (at least 64 a mesh
            period and a step of at most 0.06 in tau).
        method: ``"grazing"`` or ``"sweep"``.
        accuracy: with ``"grazing"``, the grid error (in omega_h, dimensionless) each band
            end is refined below by halving its grid (at most 16 times finer); None: each end
            on the default grid, its grid error estimated on one twice as fine.
        rpm_range: ``(A, B)``: the range searched as pinion speeds in rpm (rev/min) instead
            of ``omega_range`` (the gear models, each end at ``rpm / rpm_per_omega_h``).
        settle: with ``"sweep"``, end each trial's transient when the response has settled
            (``cfdyn.analysis.settling``; ``transient`` is then the most forcing periods it
            runs).

    Returns:
        LimitResult: ``bands`` (``Band``: kind, direction, ``enter`` and ``leave`` ends, each
            with ``omega_h`` (dimensionless), cause, uncertainty and grid error in omega_h,
            ``rpm`` in rev/min), the headline boundaries (kind, direction, ``omega_h``, its
            uncertainty, ``rpm``, the bracket, the cause), ``hysteresis_widths()`` and
            ``rpm_per_omega_h`` (rev/min per unit omega_h); with ``method="grazing"`` also
            ``.branch`` and ``.paths`` (the two sweeps' paths through it).
    """
    from . import validate
    from .analysis.limits import limit_tolerance
    from .analysis.sweep_limit import find_limits

    inst = _instance(target)
    require(inst.model, "backlash", "a reverse-contact limit")
    require(inst.model, "forced", "a reverse-contact limit")
    if rpm_range is not None:
        from .models import speed_in_omega_h

        lo, hi = validate.interval("--range-rpm", rpm_range, 1e-9, 1e12, "rev/min")
        omega_range = tuple(speed_in_omega_h(inst.model, inst.params, None, r)
                            for r in (lo, hi))
    omega_range = _omega_range("omega_range", omega_range)
    tol = limit_tolerance(method, tol, omega_range, name="tol")
    transient = validate.integer("transient", transient, 0, validate.MAX_FORCING_PERIODS,
                                 "forcing periods")
    record = validate.integer("record", record, 1, validate.MAX_FORCING_PERIODS,
                              "forcing periods")
    steps_per_mesh = _steps_arg("steps_per_mesh", steps_per_mesh)
    inst.at(omega_range[0], steps_per_mesh)  # the grid at the low end fits (or one line why)
    if accuracy is not None:
        if method != "grazing":
            raise ParameterError(f"option '--accuracy' = {validate.shown(accuracy)} is not "
                                 "allowed with --method sweep: allowed only with grazing")
        accuracy = validate.number("--accuracy", accuracy, 1e-14, 1e-2)
    if method == "grazing":
        from .orbits.grazing_limits import grazing_limits

        return grazing_limits(inst, omega_range, loc_tol=tol, transient=transient,
                              record=record, steps_per_mesh=steps_per_mesh,
                              accuracy=accuracy)
    return find_limits(inst.name, params=inst.params, omega_range=omega_range, tol=tol,
                       transient=transient, record=record, steps_per_mesh=steps_per_mesh,
                       settle=validate.flag("settle", settle))


def tolerance_study(target, sample: dict, out, samples: int = 64,
                    omega_range: tuple[float, float] = (0.05, 1.5), tol: float | None = None,
                    method: str = "grazing", transient: int = 40, record: int = 20,
                    seed: int = 0, below_rpm: float | None = None, settle: bool = True,
                    workers: int | None = None, progress=None, executor=None) -> dict:
    """The limit speeds' spread over manufacturing and service tolerances (``cfdyn limit
    --sample``, docs/validation.md): ``limit(method=...)`` of each of ``samples`` quasi-random
    (scrambled Sobol) samples of the ``sample`` distributions, stored as a resumable campaign
    in ``out``; their quantiles, the fraction below ``below_rpm`` and each sampled
    parameter's first-order sensitivity index.

    Args:
        target: a ``ModelInstance`` (``cfdyn.model``), a bound ``System`` or a model name: the
            nominal gear.
        sample: parameter -> distribution, ``"normal:mean:sd"``, ``"uniform:lo:hi"``,
            ``"lognormal:median:sigma"`` or ``"triangular:lo:mode:hi"``, in the parameter's
            unit (SI for the gear models), e.g. ``{"b": "normal:5e-5:2e-6"}``.
        out: the campaign's HDF5 file (new).
        samples: the number of samples (rows 0 .. samples - 1 of the sequence).
        omega_range: ``(a, b)``: the range of omega_h (dimensionless) each search covers.
        tol: the location tolerance in omega_h; None: 1e-8 for ``"grazing"``, 1e-3 for
            ``"sweep"``.
        method: ``"grazing"`` or ``"sweep"`` (``limit``).
        transient: forcing periods from rest before the first point, and of a sweep's trial.
        record: forcing periods recorded by a sweep's trial.
        seed: seed of the Sobol sequence.
        below_rpm: a pinion speed in rev/min: the fraction of samples whose limit lies below
            it is reported; None: not.
        settle: with ``"sweep"``, end each trial's transient when the response has settled
            (``transient`` is then the most forcing periods it runs).
        workers: worker processes (None: min(2, CPU count)).
        progress: None or a function ``progress(done, total)``, counted in samples.
        executor: where the searches run (default those workers; e.g. a ``DaskExecutor``,
            shut down by the caller).

    Returns:
        dict: ``file``, ``samples``, ``done``, ``failed``, ``sampling``, ``seed``, the
            sampled ``inputs`` (mean, sd), and per limit (``limit_rpm_up``, ...,
            ``separation_rpm_down``) its quantiles ``q05`` .. ``q95`` in rev/min, mean, sd,
            ``found``, ``none_in_range``, ``fraction_below`` (with ``below_rpm``) and
            ``sensitivity`` (first-order indices by parameter).
    """
    from . import validate
    from .analysis.limits import limit_tolerance
    from .campaign.tolerance import tolerance_spec, tolerance_summary

    out, workers = _campaign_args(out, workers, progress, executor)
    inst = _instance(target)
    if not isinstance(sample, dict) or not sample:
        raise ParameterError(f"argument 'sample' = {validate.shown(sample)} is not allowed: "
                             "allowed is a dict parameter -> \"kind:a:b\", e.g. "
                             "{\"b\": \"normal:5e-5:2e-6\"}")
    samples = validate.integer("samples", samples, 1, validate.MAX_CAMPAIGN_POINTS, "samples")
    seed = validate.integer("seed", seed, 0, 2**63 - 1, "a seed")
    if below_rpm is not None:
        validate.number("below_rpm", below_rpm, lo=0.0, lo_open=True)
    omega_range = _omega_range("omega_range", omega_range)
    tol = limit_tolerance(method, tol, omega_range, "tol")
    spec = tolerance_spec(inst.name, _fixed_values(inst), sample, samples, omega_range, tol,
                          method, transient, record, seed, validate.flag("settle", settle))
    return tolerance_summary(_run_new_campaign(spec, out, workers, progress, executor),
                             below_rpm)


def periodic_orbit(target, omega_h: float | None = None, period: int = 1, y0=None,
                   tol: float = 1e-10, settle: int = 200, steps_per_mesh: int | None = None,
                   rpm: float | None = None):
    """A period-``period`` orbit by shooting, with its Floquet multipliers (``cfdyn orbit``).
    ``y0``: a start state at tau = 0, or a previous ``Orbit`` (continuing from it); default
    the state after ``settle`` forcing periods from rest.

    Args:
        target: a ``ModelInstance`` (``cfdyn.model``), a bound ``System`` or a model name.
        omega_h: the dimensionless mesh frequency Omega_h/omega_n (for Duffing and Mathieu
            their forcing frequency ``omega``); None: that of a bound ``System``, else the
            model's default (0.3 for the gears and ``sdof``).
        period: the orbit's period, in forcing periods.
        y0: the start state at tau = 0, dimensionless: one value per state in the order of
            ``System.state_names`` (lengths over the half backlash b, velocities d/dtau);
            or a previous ``Orbit``; None: the state after ``settle`` forcing periods from rest.
        tol: Newton's tolerance on max |P^n(y) - y|, relative to the problem's natural scale
            (dimensionless; the states are in units of b).
        settle: forcing periods from rest to the default start.
        steps_per_mesh: RK4 steps per mesh period; None: the default grid (at least 64 a mesh
            period and a step of at most 0.06 in tau).
        rpm: the pinion speed in rpm (rev/min) instead of ``omega_h``, the gear models
            (``omega_h = rpm / rpm_per_omega_h`` of ``cfdyn info``, ``cfdyn.units``).

    Returns:
        Orbit: a state on the orbit at tau = 0 (dimensionless), its residual (in units of b),
            Floquet multipliers (dimensionless), stability, min and max of delta/b and contact
            regime.

    Raises:
        RunFailed: Newton did not converge, ``M - I`` is singular (a fold) or the orbit
            diverged.
    """
    from . import validate
    from .orbits.shooting import Orbit
    from .orbits.shooting import periodic_orbit as run

    system = _system(target, omega_h, steps_per_mesh, rpm)
    if isinstance(y0, Orbit):
        y0 = y0.state
    if y0 is not None:
        y0 = validate.state("y0", y0, system.n_states, system.state_names)
    settle = validate.integer("settle", settle, 0, 100_000, "forcing periods")
    return run(system, period=period, y0=y0, tol=tol, settle=settle)


def attractors(target, omega_h: float | None = None, starts: int = 256, grid=None,
               axes: tuple[str, str] | None = None, box: dict | None = None, seed: int = 0,
               max_periods: int = 400, max_period: int = 8, steps_per_mesh: int | None = None,
               param: str | None = None, start: float | None = None,
               stop: float | None = None, points: int = 21, seed_from_branch: bool = True,
               limits: bool = False, threads: int | None = None, out=None,
               workers: int | None = None, executor=None, chunk: int | None = None,
               rpm: float | None = None):
    """Every attractor reached from a set of starts at one speed, with its type, contact
    regime, a state on it, its section set and its basin fraction (``cfdyn attractors``,
    docs/attractors.md).  Periodic attractors are polished by shooting (multipliers given);
    starts that diverge or do not settle within ``max_periods`` are counted, never dropped.

    Args:
        target: a ``ModelInstance`` (``cfdyn.model``), a bound ``System`` or a model name.
        omega_h: the dimensionless mesh frequency (None: that of a bound ``System``, else the
            model's default).
        starts: the number of starts of a scrambled Sobol sample over ``box`` (seeded by
            ``seed``); ignored with ``grid``.
        grid: ``(n1, n2)``: starts on an n1 x n2 grid over the two states ``axes`` instead.
        axes: the two states of a grid (default ``p, vp`` of the 5-DOF gear, the first two
            states of the others, ``System.state_names``).
        box: per state name ``(lo, hi)``, dimensionless (lengths over b, velocities
            d/dtau); states not named stay at the static solution; None: static -+ 2 in the
            two default axes.
        seed: the Sobol sample's seed.
        max_periods: forcing periods a start may take before it is classified.
        max_period: the longest period looked for by the recurrence test, in forcing
            periods.
        steps_per_mesh: RK4 steps per mesh period; None: the default grid.
        rpm: the pinion speed in rpm (rev/min) instead of ``omega_h``, the gear models
            (``omega_h = rpm / rpm_per_omega_h`` of ``cfdyn info``, ``cfdyn.units``).
        param: ``"omega_h"`` (the dimensionless mesh frequency, unit 1): global
            continuation, every attractor tracked over ``points`` values from ``start`` to
            ``stop`` (``basins.tracking``), the same starts at each.
        start: with ``param``, the first omega_h, in its unit (dimensionless, 1).
        stop: with ``param``, the last omega_h, in its unit (dimensionless, 1).
        points: with ``param``, the number of omega_h values, evenly spaced.
        seed_from_branch: with ``param``, the stable orbits of the period-1 branches
            continued over the range from rest at either end (and their period-doubled
            branches) are known at every value before the starts run, so one with a small
            basin is not missed.
        limits: with ``param``, also the up and down sweep limits over the range (``limit``,
            the grazing method), for the figure beside P(double-sided impact); None: where
            the model has backlash.
        threads: threads of the ensemble kernel (None: every core of this process).
        out: a new file: at one speed the search is stored as a campaign
            (``campaign.basins``: chunks of starts as tasks, this process the single writer,
            checkpoints; resumable with ``resume_attractors`` or ``cfdyn campaign resume``);
            with ``param`` the tracked result (``TrackedAttractors.to_xarray()``).  Both
            netCDF-4 files xarray opens.
        workers: with ``out``, worker processes (None or 1: this process, every core).
        executor: with ``out``, an executor of the campaign contract (a ``DaskExecutor``):
            the chunks run there.
        chunk: with ``out``, starts per task (default 4096).

    Returns:
        Attractors: ``attractors`` (label, period, regime, state, sections, min and max of
            delta/b, multipliers, count, ``fraction`` and its ``stderr``, dimensionless) by
            decreasing fraction; per start its attractor (``assignment``: -1 diverged, -2 not
            settled) and forcing periods; ``to_xarray()``.  With ``param``: a
            ``TrackedAttractors`` (per value an ``Attractors``, each attractor's track,
            ``fractions()``, ``probability(regime)`` with its standard error, ``branches``,
            ``limits``, ``to_xarray()``).
    """
    from . import validate
    from .basins.finder import find_attractors
    from .basins.starts import default_axes, grid_starts, sobol_starts

    if param is not None:
        if grid is not None:
            shown = "x".join(map(str, grid)) if isinstance(grid, (tuple, list)) else \
                validate.shown(grid)
            raise ParameterError(f"option '--grid' = {shown} is not allowed with --param: a "
                                 "tracked search uses --starts (a Sobol sample)")
        if workers is not None or executor is not None or chunk is not None:
            raise ParameterError("options '--workers', '--chunk' and a cluster run a stored "
                                 "search at one speed: not with --param")
        if rpm is not None:
            raise ParameterError(f"option '--rpm' = {rpm} conflicts with --param omega_h: "
                                 "the speed runs from --start to --stop")
        res = _tracked_attractors(target, param, start, stop, points, omega_h, starts, box,
                                  seed, max_periods, max_period, steps_per_mesh,
                                  seed_from_branch, limits, threads, out)
        return res
    if out is None and (workers is not None or executor is not None or chunk is not None):
        raise ParameterError("options '--workers', '--chunk' and a cluster (--scheduler, "
                             "--cluster) run a stored search: give --out F.h5")
    system = _system(target, omega_h, steps_per_mesh, rpm)
    require(system.model, "forced", "an attractor search (it needs a forcing period)")
    max_periods = validate.integer("--max-periods", max_periods, 16, 100_000, "forcing periods")
    max_period = validate.integer("--max-period", max_period, 1, 64, "forcing periods")
    grid_info = None
    if grid is not None:
        try:
            n1, n2 = (int(x) for x in grid)
        except (TypeError, ValueError):
            raise ParameterError(f"option '--grid' = {validate.shown(grid)} is not allowed: "
                                 "allowed is NxM, two counts") from None
        n1 = validate.integer("--grid", n1, 2, 4000)
        n2 = validate.integer("--grid", n2, 2, 4000)
        axes = tuple(axes) if axes is not None else default_axes(system)
        if len(axes) != 2 or axes[0] == axes[1]:
            raise ParameterError(f"option '--axes' = {','.join(map(str, axes))} is not "
                                 "allowed: allowed is two different state names")
        if out is not None:
            return _stored_attractors(system, out, dict(grid=(n1, n2), axes=axes),
                                      box, max_periods, max_period, chunk, workers,
                                      executor, threads)
        y0s, x1, x2 = grid_starts(system, (n1, n2), axes, box)
        grid_info = (axes, x1, x2)
    else:
        n = validate.integer("--starts", starts, 1, 10_000_000)
        seed = validate.integer("--seed", seed, 0, 2**32 - 1)
        if out is not None:
            return _stored_attractors(system, out, dict(starts=n, seed=seed), box,
                                      max_periods, max_period, chunk, workers, executor,
                                      threads)
        y0s = sobol_starts(system, n, box, seed)
    validate.work(len(y0s) * max_periods * system.steps_per_period,
                  f"the attractor search ({len(y0s)} starts of up to {max_periods} forcing "
                  "periods)")
    res = find_attractors(system, y0s, max_periods=max_periods, max_period=max_period,
                          threads=threads)
    res.grid = grid_info
    return res


def _stored_attractors(system, out, starts: dict, box, max_periods, max_period, chunk,
                       workers, executor, threads):
    """``attractors(out=...)``: a new stored search, computed (module ``campaign.basins``).
    Its size is not capped by ``validate.work``: it is a campaign, resumable, for a cluster."""
    from . import validate
    from .basins.starts import checked_box
    from .campaign.basins import DEFAULT_CHUNK, BasinSpec, new_basin_search
    from .params import as_dict

    path = validate.not_existing("--out", validate.path_name("--out", out))
    chunk = validate.integer("--chunk", DEFAULT_CHUNK if chunk is None else chunk, 1,
                             10_000_000, "starts")
    spec = BasinSpec(system.model.name, as_dict(system.params), float(system.omega_h),
                     checked_box(system, box), max_periods=max_periods,
                     max_period=max_period, steps_per_mesh=int(system.steps_per_mesh),
                     chunk=chunk, **starts)
    spec.start_states(system, 0, 1)  # the axes and the box checked before the pilot
    workers = validate.workers("--workers", workers)
    path.parent.mkdir(parents=True, exist_ok=True)
    return _run_stored(path, new_basin_search(path, spec, threads), workers, executor,
                       threads)


def _run_stored(path, state, workers, executor, threads=None):
    """A stored search's pending chunks on ``executor``, or a pool of ``workers`` processes
    (more than one), or this process."""
    from .campaign.basins import run_basin_search

    pool = None
    if executor is None and workers is not None and workers > 1 and len(state.pending) > 1:
        from .campaign.runner import ProcessExecutor

        executor = pool = ProcessExecutor(min(workers, len(state.pending)))
    try:
        return run_basin_search(path, state, executor, threads=threads)
    finally:
        if pool is not None:
            pool.shutdown()


def resume_attractors(path, workers: int | None = None, executor=None):
    """Finish a stored attractor search (``attractors(out=...)``) that was interrupted: its
    pending chunks only, on any executor (``cfdyn campaign resume F.h5``).

    Args:
        path: the stored search's file.
        workers: worker processes (None or 1: this process, every core).
        executor: an executor of the campaign contract (a ``DaskExecutor``), or None.

    Returns:
        Attractors: as ``attractors`` returns them (dimensionless states, basin fractions
            over every start), from the whole stored search.
    """
    from . import validate
    from .campaign.basins import load_basin_search

    path = validate.path_name("FILE", path)
    return _run_stored(path, load_basin_search(path), validate.workers("--workers", workers),
                       executor)


SEED_MAX_PERIOD = 2  # the seeds' switched branches: period 2 (a cascade deeper costs minutes)


def _tracked_attractors(target, param, start, stop, points, omega_h, starts, box, seed,
                        max_periods, max_period, steps_per_mesh, seed_from_branch, limits,
                        threads, out):
    """``attractors(param="omega_h", ...)``: the arguments checked, the branch continued for
    the seeds, the attractors tracked, the limits over the range (``limits`` None: where the
    model has backlash), the result written to ``out``."""
    from . import validate
    from .basins.starts import sobol_starts
    from .basins.tracking import track_attractors

    if param not in ("omega_h",):
        raise ParameterError(f"option '--param' = {validate.shown(param)} is not allowed: "
                             "allowed is omega_h (attractors tracked over the speed)")
    if omega_h is not None:
        raise ParameterError(f"option '--omega-h' = {validate.shown(omega_h)} conflicts with "
                             "--param omega_h: the speed runs from --start to --stop")
    if start is None or stop is None:
        raise ParameterError("option '--start' and '--stop' are required with --param "
                             "omega_h: the range of the speed")
    start = validate.frequency("--start", start)
    stop = validate.frequency("--stop", stop)
    if start == stop:
        raise ParameterError(f"option '--stop' = {stop:g} is not allowed: it must differ "
                             "from --start")
    points = validate.integer("--points", points, 2, 10_000)
    max_periods = validate.integer("--max-periods", max_periods, 16, 100_000, "forcing periods")
    max_period = validate.integer("--max-period", max_period, 1, 64, "forcing periods")
    n = validate.integer("--starts", starts, 1, 10_000_000)
    seed = validate.integer("--seed", seed, 0, 2**32 - 1)
    if isinstance(target, System) and steps_per_mesh is None:
        steps_per_mesh = target.steps_per_mesh  # the System's own grid at every value
    inst = _instance(target)
    require(inst.model, "forced", "an attractor search (it needs a forcing period)")
    limits = inst.model.backlash if limits is None else validate.flag("limits", limits)
    if limits:
        require(inst.model, "backlash", "the sweep limits beside an attractor search")
    path = None if out is None else validate.not_existing("--out",
                                                           validate.path_name("--out", out))
    first = inst.at(start, steps_per_mesh)
    sobol_starts(first, 1, box, seed)  # the box checked before any work
    validate.work(n * points * max_periods * first.steps_per_period,
                  f"the tracked attractor search ({points} values x {n} starts of up to "
                  f"{max_periods} forcing periods)")
    branches, why = [], None
    if seed_from_branch:
        # from rest at each end, as the up and the down sweep start: one branch alone may
        # leave the range at a fold near its start and seed nothing beyond it
        for a, b in ((start, stop), (stop, start)):
            try:
                branches.append(continuation(inst, "omega_h", a, b, switch=True,
                                             max_period=SEED_MAX_PERIOD, grid_errors=False,
                                             steps_per_mesh=steps_per_mesh))
            except CfdynError as exc:  # the starts alone then; said in the settings
                why = str(exc)
    tree = [pair for b in branches for pair in b.tree()] or None
    values = np.linspace(start, stop, points)
    res = track_attractors(lambda w: inst.at(w, steps_per_mesh),
                           values, lambda s: sobol_starts(s, n, box, seed),
                           branch_tree=tree, max_periods=max_periods, max_period=max_period,
                           threads=threads)
    res.branches = branches
    res.settings.update({"starts": n, "seed": seed, "seed_from_branch": tree is not None,
                         "branch_failed": why})
    if limits:
        lo, hi = sorted((start, stop))
        res.limits = limit(inst, omega_range=(lo, hi), steps_per_mesh=steps_per_mesh)
    if path is not None:
        from .io.atomic import dataset_atomically

        path.parent.mkdir(parents=True, exist_ok=True)
        dataset_atomically(path, res.to_xarray())
    return res


CONTINUATION_OPTIONS = ("switch", "ds", "ds_min", "ds_max", "max_points", "tol", "loc_tol",
                        "settle", "steps_per_mesh", "y0", "fast", "max_period", "grid_scale",
                        "grid_errors", "accuracy")


def _continuation_args(inst: ModelInstance, parameter, start, stop, omega_h, period,
                       options: dict) -> tuple[float, float, dict]:
    """Every argument of ``continuation``, checked before the first orbit is sought (a bad
    one is a ParameterError, never a failed branch): ``start`` and ``stop`` values of
    ``parameter`` (omega_h within ``validate.frequency``), no fixed omega_h next to a
    continued frequency, the step sizes, counts, tolerances, switches and the start state."""
    from . import validate
    from .orbits.shooting import Orbit
    from .params import numeric_parameter, unknown_name_error

    unknown = sorted(k for k in options if k not in CONTINUATION_OPTIONS)
    if unknown:
        raise unknown_name_error(unknown[0], CONTINUATION_OPTIONS,
                                 what="option of continuation")
    model = inst.model
    require(model, "forced", "continuation of periodic orbits")
    if not isinstance(parameter, str):
        raise ParameterError(f"option '--param' = {validate.shown(parameter)} is not a "
                             "parameter name")
    frequency = parameter in ("omega_h", model.frequency)
    if frequency:
        if omega_h is not None:
            raise ParameterError(f"option '--omega-h' = {validate.shown(omega_h)} conflicts "
                                 f"with --param {parameter}: the frequency is the continued "
                                 "parameter (from --start to --stop); leave --omega-h out")
        start = validate.frequency("--start", start)
        stop = validate.frequency("--stop", stop)
    else:
        numeric_parameter(model.params_class, parameter, also=("omega_h",))
        start = validate.number("--start", start)
        stop = validate.number("--stop", stop)
        # the start must be a valid gear; the stop a value of the parameter, which may lie
        # past the edge of a valid geometry: the branch then ends there, with the reason (as
        # a limit curve does)
        from .errors import GeometryError

        for opt, value in (("--start", start), ("--stop", stop)):
            try:
                inst.with_values(**{parameter: value})
            except GeometryError as exc:
                if opt == "--start":
                    raise ParameterError(f"option '--start' = {start:g} is not a value of "
                                         f"'{parameter}': {exc}") from None
            except ParameterError as exc:
                raise ParameterError(f"option '{opt}' = {value:g} is not a value of "
                                     f"'{parameter}': {exc}") from None
        if omega_h is not None:
            from .models.base import check_omega_h

            try:
                check_omega_h(omega_h)
            except ParameterError as exc:
                raise ParameterError(f"option '--omega-h': {exc}") from None
    if start == stop:
        raise ParameterError(f"option '--start' = {start:g} equals '--stop': the range is empty")
    validate.integer("--period", period, 1, 1000, "forcing periods")
    opts = dict(options)
    steps = opts["steps_per_mesh"] = _steps_arg("--steps-per-mesh", opts.get("steps_per_mesh"))
    first = inst.at(start, steps) if frequency else \
        inst.with_values(**{parameter: start}).at(omega_h, steps)  # the grid fits, omega_h valid
    y0 = opts.get("y0")
    if isinstance(y0, Orbit):
        y0 = y0.state
    if y0 is not None:
        opts["y0"] = validate.state("y0", y0, first.n_states, first.state_names)
    for key, lo, hi in (("ds", 1e-12, 1.0), ("ds_min", 1e-12, 1.0), ("ds_max", 1e-12, 1.0)):
        if opts.get(key) is not None:  # arclength steps, in units of the range |stop - start|
            opts[key] = validate.number(key, opts[key], lo, hi)
    ds_min = opts.get("ds_min", 1e-5)
    for key in ("ds", "ds_max"):
        if opts.get(key) is not None and opts[key] < ds_min:
            raise ParameterError(f"option '{key}' = {opts[key]:g} is below ds_min = "
                                 f"{ds_min:g}: allowed is ds_min <= ds <= ds_max")
    if opts.get("ds") is not None and opts.get("ds_max") is not None and \
            opts["ds"] > opts["ds_max"]:
        raise ParameterError(f"option 'ds' = {opts['ds']:g} is above ds_max = "
                             f"{opts['ds_max']:g}: allowed is ds_min <= ds <= ds_max")
    checks = {"max_points": lambda v: validate.integer("--max-points", v, 2, 100_000),
              "tol": lambda v: validate.number("--tol", v, 1e-14, 1e-2),
              "loc_tol": lambda v: validate.number("loc_tol", v, 1e-14, 1e-2),
              "settle": lambda v: validate.integer("settle", v, 0, 100_000, "forcing periods"),
              "switch": lambda v: validate.flag("switch", v),
              "fast": lambda v: validate.flag("fast", v),
              "max_period": lambda v: validate.integer("max_period", v, period, 1024,
                                                       "forcing periods"),
              "grid_scale": lambda v: validate.number("grid_scale", v, 1.0, 100.0),
              "grid_errors": lambda v: validate.flag("grid_errors", v),
              "accuracy": lambda v: None if v is None else validate.number("--accuracy", v,
                                                                           1e-14, 1e-2)}
    for key, check in checks.items():
        if key in opts:
            opts[key] = check(opts[key])
    return start, stop, opts


def continuation(target, parameter: str, start: float, stop: float, omega_h=None,
                 period: int = 1, **options):
    """A branch of period-``period`` orbits continued in ``parameter`` from ``start`` to
    ``stop`` (``cfdyn continue``): a ``Branch`` with per-point parameter, states, multipliers,
    stability, extent of delta/b and contact regime, its folds, period doublings and
    Neimark-Sacker points, and why it stopped; with ``switch=True`` also the period-doubled
    branches (``Branch.switched``).  ``options``: ``switch``, ``ds``, ``ds_min``, ``ds_max``,
    ``max_points``, ``tol``, ``loc_tol``, ``settle``, ``steps_per_mesh``, ``y0``, ``fast``
    (True, the default: contracting stretches by natural-parameter steps where every
    multiplier is small, ``cfdyn.orbits.contracting``; False: the arclength throughout).

    Args:
        target: a ``ModelInstance`` (``cfdyn.model``), a bound ``System`` or a model name.
        parameter: the continued parameter: ``"omega_h"`` (the dimensionless mesh frequency),
            ``"rpm"`` (the pinion speed of a gear model: the omega_h branch with every value
            in rpm, ``cfdyn.units.branch_in_rpm``) or a numeric model parameter, in its unit
            (SI for the gear models, ``alpha_u`` in degrees).
        start: the first value of ``parameter``, in its unit.
        stop: the value it is continued towards, in its unit.
        omega_h: the fixed dimensionless mesh frequency when ``parameter`` is not the
            frequency (None: the model's default).
        period: the orbits' period, in forcing periods.
        **options: ``switch`` (the period-doubled branches too), ``ds``, ``ds_min``, ``ds_max``
            (arclength steps, in units of the range ``|stop - start|``), ``max_points`` (a
            count), ``tol`` (Newton's, relative to the problem's scale), ``loc_tol`` (special
            points located to it, in the parameter's unit), ``settle`` (forcing periods from
            rest to the first orbit's start, 40 by default: the sweep's fixed transient),
            ``steps_per_mesh`` (RK4 steps per mesh period), ``y0`` (a start state at tau = 0,
            dimensionless, or an ``Orbit``), ``fast``, ``max_period`` (of switched branches, in
            forcing periods), ``grid_scale`` (at least 1: a coarser walk grid), ``grid_errors``
            (True, the default: each special point's grid error and uncertainty, in the
            parameter's unit, from a solve on a grid twice as fine), ``accuracy`` (each special
            point refined on halved grids until its grid error is below it, in the
            parameter's unit).

    Returns:
        Branch: per point ``parameter`` (in its unit), ``states`` at tau = 0
            (dimensionless), Floquet ``multipliers`` (dimensionless), ``stable``,
            ``min_delta`` and ``max_delta`` (delta/b), ``regime``, ``steps_per_mesh``; the
            special points, each with ``grid_error`` and ``uncertainty`` (in the parameter's
            unit); ``stop_reason``.
    """
    from .orbits.continuation import continuation as run

    inst = _instance(target)
    per_rpm = None
    if parameter == "rpm":  # the pinion speed: the omega_h branch, its values rescaled
        from .units import rpm_axis

        require(inst.model, "gear_geometry", "a continuation in the pinion speed (rpm)")
        per_rpm, start, stop = rpm_axis(inst, start, stop, omega_h)
        parameter = "omega_h"
    start, stop, options = _continuation_args(inst, parameter, start, stop, omega_h, period,
                                              options)
    options.setdefault("grid_errors", True)
    if per_rpm is None:
        return run(inst, parameter, start, stop, omega_h=omega_h, period=period, **options)
    from .units import branch_in_rpm

    try:
        branch = run(inst, parameter, start, stop, omega_h=omega_h, period=period, **options)
    except Interrupted as exc:  # what was computed, in rpm like the finished branch
        if exc.partial is not None:
            exc.partial = branch_in_rpm(exc.partial, per_rpm)
        raise
    return branch_in_rpm(branch, per_rpm)


def limit_curves(target, name: str, start: float, stop: float, points: int = 11,
                 by: tuple[str, Any] | None = None, kind: str = "reverse-contact grazing",
                 omega_range: tuple[float, float] = (0.05, 1.5)):
    """The limit (a grazing point of the period-1 orbit) followed in ``name`` from ``start``
    to ``stop`` (``cfdyn limit --method grazing --over``): a list of ``(label, LimitCurve)``,
    one curve per value of ``by = (name2, values)`` (one curve, label "", without it).

    Args:
        target: a ``ModelInstance`` (``cfdyn.model``), a bound ``System`` or a model name.
        name: the followed parameter: a numeric model parameter, in its unit (SI for the gear
            models, ``alpha_u`` in degrees).
        start: the first value of ``name``, in its unit.
        stop: the last value of ``name``, in its unit.
        points: values of ``name`` along the curve (a count).
        by: ``(name2, values)``: one curve per value of another parameter, in its unit; None:
            one curve.
        kind: ``"reverse-contact grazing"`` (min delta/b through -1) or ``"separation
            grazing"`` (min delta/b through +1).
        omega_range: ``(a, b)``: the range of the dimensionless mesh frequency omega_h where
            the limit is sought.

    Returns:
        list: ``(label, LimitCurve)`` pairs; per point of a curve the value of ``name`` (in
            its unit), the limit ``omega_h`` (dimensionless), the grazing orbit's state
            (dimensionless) and multipliers, ``rpm_per_omega_h`` (rev/min per unit
            omega_h), and the ``grid_error`` and ``uncertainty`` of the limit (in omega_h).
    """
    from . import validate
    from .orbits.grazing import LEVELS
    from .orbits.limit_curve import grazing_curve

    inst = _instance(target)
    start, stop, points, omega_range = _curve_args(inst, name, start, stop, points, omega_range)
    if kind not in LEVELS:
        raise ParameterError(f"option 'kind' = {validate.shown(kind)} is not allowed: allowed "
                             "is " + " or ".join(LEVELS))
    groups = [("", inst)]
    if by is not None:
        ok = isinstance(by, (tuple, list)) and len(by) == 2 and isinstance(by[0], str) and \
            not isinstance(by[1], (str, bytes, dict))
        try:
            name2, values = (by[0], list(np.ravel(by[1]))) if ok else (None, [])
        except (TypeError, ValueError):
            name2, values = None, []
        if not values:
            raise ParameterError(f"argument 'by' = {validate.shown(by)} is not allowed: "
                                 "allowed is (name, values) with at least one value")
        if name2 == name:
            raise ParameterError(f"argument 'by' names '{name}', the parameter followed: "
                                 "allowed is another parameter (one curve per value of it)")
        groups = [(f"{name2} = {v:g}" if isinstance(v, float | int) else
                   f"{name2} = {validate.shown(v)}", inst.with_values(**{name2: v}))
                  for v in values]
    return [(label, grazing_curve(m, name, start, stop, kind=kind, omega_range=omega_range,
                                  points=points)) for label, m in groups]


def _curve_args(inst: ModelInstance, name, start, stop, points, omega_range):
    """``limit_curves`` and ``fold_curves``: the followed ``name`` (a real-valued
    parameter), ``start`` and ``stop`` (its values there; between them a value outside the
    model's range ends a curve with the reason), the count ``points`` and the
    ``omega_range``."""
    from . import validate
    from .params import numeric_parameter

    if not isinstance(name, str):
        raise ParameterError(f"argument 'name' = {validate.shown(name)} is not a parameter "
                             "name")
    numeric_parameter(inst.model.params_class, name)
    start, stop = validate.number("start", start), validate.number("stop", stop)
    if start == stop:
        raise ParameterError(f"argument 'start' = {start:g} equals 'stop': the range is empty")
    points = validate.integer("points", points, 2, 10_000)
    return start, stop, points, _omega_range("omega_range", omega_range)


def fold_curves(target, name: str, start: float, stop: float, points: int = 11,
                omega_range: tuple[float, float] = (0.05, 1.5),
                steps_per_mesh: int | None = None):
    """Every fold of the period-1 branch over ``omega_range`` at ``name = start`` followed in
    ``name`` to ``stop`` (``cfdyn continue --follow``): a list of ``LimitCurve``.

    Args:
        target: a ``ModelInstance`` (``cfdyn.model``), a bound ``System`` or a model name.
        name: the followed parameter: a numeric model parameter, in its unit (SI for the gear
            models, ``alpha_u`` in degrees).
        start: the first value of ``name``, in its unit.
        stop: the last value of ``name``, in its unit.
        points: values of ``name`` along each curve (a count).
        omega_range: ``(a, b)``: the range of the dimensionless mesh frequency omega_h where
            the folds are sought.
        steps_per_mesh: RK4 steps per mesh period; None: the default grid (at least 64 a mesh
            period and a step of at most 0.06 in tau).

    Returns:
        list: one ``LimitCurve`` per fold: per value of ``name`` (in its unit) the fold's
            ``omega_h`` (dimensionless), the orbit's state (dimensionless) and multipliers.
    """
    from .orbits.fold_curve import fold_curves as run

    inst = _instance(target)
    start, stop, points, omega_range = _curve_args(inst, name, start, stop, points, omega_range)
    steps_per_mesh = _steps_arg("steps_per_mesh", steps_per_mesh)
    return run(inst.with_values(**{name: start}), name, start, stop, omega_range=omega_range,
               points=points, steps_per_mesh=steps_per_mesh)


def open_campaign(path):
    """Read a campaign's HDF5 file back (``Campaign``: labelled arrays, spec, provenance).

    Args:
        path: the campaign's HDF5 file (a str or ``pathlib.Path``).

    Returns:
        Campaign: per point the motion label, period (forcing periods), contact regime, min
            and max of delta/b, rpm (rev/min) and section points (delta/b).
    """
    from . import validate
    from .campaign import open_campaign as _open

    return _open(validate.path_name("path", path))


def resume(path, workers: int | None = None, progress=None, executor=None):
    """Finish an interrupted campaign (``cfdyn campaign resume``) and return it read back;
    ``executor``: e.g. ``cfdyn.campaign.dask_executor.DaskExecutor.connect(...)`` (shut down
    by the caller).

    Args:
        path: the campaign's HDF5 file (a str or ``pathlib.Path``).
        workers: workers (None: min(2, CPU count)): threads of this process for a sweep's
            points, processes for limit searches.
        progress: None or a function ``progress(done, total)``, counted in points.
        executor: where the points run (default those workers; e.g. a ``DaskExecutor``,
            shut down by the caller).

    Returns:
        Campaign: the finished campaign read back from ``path``.
    """
    from . import validate
    from .campaign import load_campaign, open_campaign, run_campaign

    path = validate.path_name("path", path)
    _, workers = _campaign_args(path, workers, progress, executor, new=False)
    run_campaign(path, load_campaign(path), workers=workers, progress=progress,
                 executor=executor)
    return open_campaign(path)


def compare(measured, target, rpm: float | None = None, observable: str = "ax1",
            channel: str | None = None, tach: str | None = None, max_order: float = 4.0,
            tolerance: float = 0.05):
    """A measured signal against the model at the same speed (``cfdyn compare``;
    ``cfdyn.rig.compare``, docs/validation.md).

    Args:
        measured: a ``MeasuredSignal`` (``cfdyn.read_signal``) or the path of a .csv / .wav.
        target: a ``ModelInstance`` (``cfdyn.model``) or a model name.
        rpm: the pinion speed in rpm (rev/min); None: the tachometer's mean speed.
        observable: the model's physical observable compared (``ax1``, ``dte``, ...).
        channel: the measured channel (default: named as the observable).
        tach: the tachometer channel (one pulse a pinion turn), or None for a constant speed.
        max_order: mesh orders compared (dimensionless).
        tolerance: the largest spectral distance called agreement (dimensionless).

    Returns:
        Comparison: the averaged measured turn and the model's, aligned; the order spectra
            (pinion orders) in the observable's unit; ``distance``, ``waveform_distance``,
            ``noise_distance``, ``agrees``.
    """
    from .rig.compare import compare as run
    from .rig.signals import MeasuredSignal, read_signal

    if not isinstance(measured, MeasuredSignal):
        measured = read_signal(measured)
    return run(measured, _instance(target), rpm=rpm, observable=observable, channel=channel,
               tach=tach, max_order=max_order, tolerance=tolerance)


def fit(measured, target, free, rpm=None, observable: str = "ax1", channel: str | None = None,
        tach: str | None = None, max_order: float = 4.0):
    """The parameters ``free`` fitted to measured signals (``cfdyn fit``; ``cfdyn.rig.fit``,
    docs/validation.md): least squares of the model's complex order lines against the
    measured ones at each signal's speed.

    Args:
        measured: ``MeasuredSignal`` objects or paths (.csv, .wav), one per speed.
        target: a ``ModelInstance`` (its values are the fit's start) or a model name.
        free: the parameter names fitted (``c_scale``, ``e_r``, ``b``, ...).
        rpm: the speeds in rpm (rev/min), one a signal; None: each tachometer's mean speed.
        observable: the model's physical observable fitted (``ax1``, ``dte``, ...).
        channel: the measured channel (default: named as the observable).
        tach: the tachometer channel (one pulse a pinion turn), or None for constant speeds.
        max_order: mesh orders fitted (pinion orders 1 to ``max_order z1``), dimensionless.

    Returns:
        FitResult: ``values``, ``standard_errors`` (in the parameters' units),
            ``correlation``, the chi-square before and after, distances per speed, time.
    """
    from .rig.fit import fit as run
    from .rig.signals import MeasuredSignal, read_signal

    signals = [m if isinstance(m, MeasuredSignal) else read_signal(m)
               for m in (measured if isinstance(measured, (list, tuple)) else [measured])]
    return run(signals, _instance(target), list(free), rpm=rpm, observable=observable,
               channel=channel, tach=tach, max_order=max_order)
