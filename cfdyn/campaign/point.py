"""One point of a sweep: a pure, deterministic function of the spec, the point and a start state.

Results depend only on their inputs, never on which worker ran them or when, which is what makes
resumed and parallel campaigns equal to serial ones bit for bit.
"""

from __future__ import annotations

import concurrent.futures as cf
import dataclasses
from dataclasses import dataclass

import numpy as np

from ..analysis.classify import Policy, motion_evidence
from ..analysis.contact import DOUBLE_SIDED, NO_IMPACT, SINGLE_SIDED, contact_regime
from ..analysis.poincare import observables_at
from ..analysis.settling import needs_full_transient, rule_for
from ..errors import CfdynError, IntegrationError
from ..integrate.rk4 import STATUS_TEXT
from ..models import build_system
from ..params import make_params
from ..response import advance, run_transient, stride_for
from .physical import fine_stride, point_physics, wants_quantities
from .thread_executor import stop_requested

REGIME_CODES = {NO_IMPACT: 0, SINGLE_SIDED: 1, DOUBLE_SIDED: 2}
REGIME_NAMES = {v: k for k, v in REGIME_CODES.items()}
STATUS_PENDING, STATUS_DONE, STATUS_FAILED = 0, 1, 2
LABEL_LEN = 24
RAN_FULL = "ran the full"  # a point computed again with the whole transient says so


@dataclass
class PointTask:
    """What a worker needs for one point: where it is and where to start."""

    branch: int
    index: int  # position on axis 1
    index2: int  # position on axis 2 (0 if one axis)
    values: dict  # axis name -> value
    y0: np.ndarray | None  # start state (None: rest at the static deflection)
    ic: int  # initial-condition number (random starts when > 0)


def sampled(spec, values: dict) -> dict:
    """A point's axis values with a tolerance sample's number (axis ``sample``) replaced by
    the parameter values of that sample (``cfdyn.sampling``)."""
    if "sample" not in values:
        return values
    from ..sampling import sample_values

    out = {k: v for k, v in values.items() if k != "sample"}
    out.update(sample_values(spec.sampling, int(values["sample"]), spec.seed))
    return out


def point_system(spec, values: dict):
    """The bound system of one point (parameters validated); an ``rpm`` axis gives the
    pinion speed, converted at the point's own parameters (``cfdyn.units``); a tolerance
    sample its parameter values."""
    vals = dict(spec.params)
    omega_h, rpm = spec.omega_h, None
    for name, v in sampled(spec, values).items():
        if name == "omega_h":
            omega_h = v
        elif name == "rpm":
            rpm = v
        else:
            vals[name] = v
    params = make_params(spec.model, vals)
    return build_system(spec.model, omega_h, params=params,
                        steps_per_mesh=spec.steps_per_mesh or None, rpm=rpm)


def periods_for(spec, system) -> tuple[int, int]:
    """(transient, record) in forcing periods: the spec's values, but at least
    ``min_mesh_periods`` mesh periods of transient and a quarter of that recorded, so that
    models whose forcing period is one mesh period (k = 0, sdof, Duffing) settle too."""
    P = system.mesh_per_period
    floor = spec.min_mesh_periods
    return (max(spec.transient, -(-floor // P)), max(spec.record, -(-(floor // 4) // P)))


def random_start(system, spec, task: PointTask) -> np.ndarray:
    """A reproducible random start around the rest state, unit spread in delta/b."""
    rng = np.random.default_rng([spec.seed, task.branch, task.index, task.index2, task.ic])
    y = system.static_state.copy()
    return y + rng.normal(0.0, 1.0, y.size)


def compute_limit_point(spec, task: PointTask) -> dict:
    """A limit search at one point of a limit chart: bisection over sweeps
    (``cfdyn.analysis.sweep_limit``) or the grazing points of the continued orbit
    (``cfdyn.orbits.grazing``), as ``spec.limit_method`` says."""
    from ..analysis.limits import DOUBLE, SEPARATION
    from ..analysis.sweep_limit import find_limits

    out = {"branch": task.branch, "index": task.index, "index2": task.index2}
    vals = {**spec.params, **sampled(spec, task.values)}
    try:
        params = make_params(spec.model, vals)
        if spec.limit_method == "grazing":
            from ..models import get_model
            from ..models.instance import ModelInstance
            from ..orbits.grazing_limits import grazing_limits

            res = grazing_limits(ModelInstance(get_model(spec.model), params),
                                 spec.limit_range, loc_tol=spec.limit_tol,
                                 transient=spec.transient, record=spec.record,
                                 steps_per_mesh=spec.steps_per_mesh or None,
                                 classify_sides=False)
        else:
            res = find_limits(spec.model, params=params, omega_range=spec.limit_range,
                              tol=spec.limit_tol, transient=spec.transient,
                              record=spec.record, steps_per_mesh=spec.steps_per_mesh or None,
                              classify_sides=False, settle=spec.settle)
    except CfdynError as exc:
        return {**out, "status": STATUS_FAILED, "reason": str(exc)[:200], "final_state": None}

    def val(kind, direction, attr="omega_h"):
        v = getattr(res.get(kind, direction), attr)
        return np.nan if v is None else float(v)

    return {**out, "status": STATUS_DONE, "reason": "; ".join(res.messages)[:200],
            "label": "limit", "period": -1, "regime": -1,
            **{k: np.nan for k in ("min_delta", "max_delta", "fraction_back",
                                   "fraction_separated", "lyapunov", "zero_one_K", "rpm")},
            "limit_up": val(DOUBLE, "up"), "limit_down": val(DOUBLE, "down"),
            "limit_rpm_up": val(DOUBLE, "up", "rpm"), "limit_rpm_down": val(DOUBLE, "down", "rpm"),
            "separation_up": val(SEPARATION, "up"), "separation_down": val(SEPARATION, "down"),
            "separation_rpm_up": val(SEPARATION, "up", "rpm"),
            **{f"{name}_uncertainty_{d}": val(kind, d, "uncertainty")
               for name, kind in (("limit", DOUBLE), ("separation", SEPARATION))
               for d in ("up", "down")},
            "sections": np.empty(0), "final_state": None}


def compute_points(spec, tasks: list[PointTask]) -> list[dict]:
    """Consecutive points of one branch in one task (a cluster's round trip paid once for
    several points): each point after the first starts from the final state of the one before,
    as the runner would start it, so the results are those of one point per task.  On a
    stopped thread executor (an interrupt) the points after the one in flight are not
    computed: nobody waits for them."""
    out = []
    for k, task in enumerate(tasks):
        if k and stop_requested():
            raise cf.CancelledError("the executor was stopped")
        if k and task.ic == 0:
            prev = out[-1]
            y0 = prev.get("final_state") if prev.get("status") == STATUS_DONE else None
            task = dataclasses.replace(task, y0=None if y0 is None else np.asarray(y0))
        out.append(compute_point(spec, task))
    return out


def compute_point(spec, task: PointTask) -> dict:
    """Integrate, section and classify one point; failures become data, never exceptions."""
    if spec.task == "limit":
        return compute_limit_point(spec, task)
    out = {"branch": task.branch, "index": task.index, "index2": task.index2}
    try:
        system = point_system(spec, task.values)
    except CfdynError as exc:
        return {**out, "status": STATUS_FAILED, "reason": str(exc), "final_state": None}
    if task.ic > 0:
        y0 = random_start(system, spec, task)
    elif task.y0 is not None and task.y0.size == system.n_states:
        y0 = task.y0
    else:
        y0 = None
    transient, record = periods_for(spec, system)
    start = (system.static_state if y0 is None else np.asarray(y0, dtype=float)).copy()
    rule = rule_for(spec.settle, spec.max_period)
    try:
        run = _integrate_and_classify(spec, system, start.copy(), transient, record, rule)
        tr, note = run["transient"], ""
        if needs_full_transient(tr, transient, run["period"]):
            # the section looked settled, the record says otherwise (a saddle passed by, a
            # slow drift the contraction estimate missed): the full transient decides
            note = (f"the transient settled onto period {tr.period or 'rest'} after "
                    f"{tr.periods} periods but the record is {run['label']}: {RAN_FULL} "
                    f"{transient}")
            run = _integrate_and_classify(spec, system, start.copy(), transient, record, None)
    except CfdynError as exc:
        return {**out, "status": STATUS_FAILED, "reason": str(exc)[:200], "final_state": None}
    tr = run.pop("transient")
    return {**out, "status": STATUS_DONE, "reason": note[:200],
            "transient_periods": tr.periods, "settled": int(tr.settled and not note), **run}


def _integrate_and_classify(spec, system, y, transient, record, rule) -> dict:
    """The transient (settled by ``rule``, or fixed when None), the record, its section and
    classification, and the physical quantities: the fields of a finished point."""
    # extremes of delta/b come from every step (kernel); samples only serve the time fractions
    # of the contact regimes and the mesh-period section
    stride = stride_for(system, 8)
    physics = wants_quantities(spec, system)
    rec_stride = fine_stride(system, stride) if physics else stride
    every = stride // rec_stride  # the classification reads every k-th sample of the record
    n_per = system.steps_per_period
    tr = run_transient(system, y, 0, transient, rule)
    if tr.status != 0:
        raise IntegrationError(f"diverged during the transient: {STATUS_TEXT[tr.status]}")
    j0 = tr.steps
    section = ("ddelta", 0.0, -1) if spec.section == "max" else None
    seg = advance(system, y, j0, record * n_per, rec_stride, section=section,
                  max_sections=spec.max_sections if section else 0)
    if seg.status != 0:
        raise IntegrationError(f"diverged while recording: {STATUS_TEXT[seg.status]}")
    states = np.ascontiguousarray(seg.states[::every])
    delta = np.ascontiguousarray(seg.obs[::every, 0])
    per_period = n_per // stride
    if spec.section == "forcing":
        sec = delta[::per_period]
    elif spec.section == "mesh":
        sec = delta[:: system.steps_per_mesh // stride]
    else:
        tau = seg.sections[:, 0] * system.dt
        sec = observables_at(system, tau, seg.sections[:, 1:])[:, 0]
    policy = Policy(max_period=spec.max_period, tol=spec.tol)
    lam = unc = None
    if spec.lyapunov:
        from ..analysis.lyapunov import lyapunov_spectrum

        res = lyapunov_spectrum(system, n_exponents=1, transient=0,
                                periods=min(record, policy.lyapunov_periods), y0=y,
                                seed=spec.seed)
        lam = float(res.per_forcing_period[0])
        unc = float(res.uncertainty[0] * system.forcing_period)
    ev = motion_evidence(states, delta, per_period, system.scale, policy, lam, unc,
                         seed=spec.seed)
    label, n, K = ev.label, ev.period, ev.zero_one_K
    contact = contact_regime(delta, seg.delta_range)
    extra = point_physics(spec, system, seg, j0, rec_stride, y.copy()) if physics else {}
    sec = np.array(sec[: spec.max_sections], dtype=float)  # a copy: not a view pinning the record
    return {
        "transient": tr,
        "label": label[:LABEL_LEN],
        "period": -1 if n is None else int(n),
        "regime": REGIME_CODES[contact.regime] if system.has_backlash else -1,
        "min_delta": contact.min_delta,
        "max_delta": contact.max_delta,
        "fraction_back": contact.fraction_back,
        "fraction_separated": contact.fraction_separated,
        "lyapunov": np.nan if lam is None else lam,
        "zero_one_K": np.nan if K is None else K,
        "rpm": np.nan if system.rpm is None else system.rpm,
        "sections": sec,
        "final_state": y.copy(),
        **extra,
    }
