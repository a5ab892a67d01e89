"""Limit curves: a grazing point of the period-1 orbit followed in a second parameter.

A grazing orbit of the family over ``(omega_h, Q)`` solves (``cfdyn.orbits.curve_family``)::

    P_{omega_h, Q}(y) - y = 0             the period-1 orbit          (N equations)
    min over the orbit of delta/b = level  it touches the boundary     (1 equation)

N + 1 equations in the N + 2 unknowns ``(y, omega_h, Q)``: a curve.  It is followed in ``Q``
(natural-parameter continuation): at each ``Q`` Newton solves for ``(y, omega_h)`` from the
secant extrapolation of the last two points, with the Jacobian
``[[M - I, dG/domega_h], [dg/dy, dg/domega_h]]`` (``M`` and ``dg/dy``, by the envelope
theorem, from one run, ``orbits.runs``; the parameter column by central differences of the
map and of the orbit's exact minimum).  A ``Q`` step that
fails is halved, down to ``1e-4`` of the range; the curve is then started again from a branch
continued in omega_h at the next value (a new ``segment``: a fold of the curve in ``Q`` is not
passed, that would need arclength in ``Q`` too).  Values where the sweep meets no such grazing,
or an invalid geometry, are listed in ``gaps`` with the reason; where the geometry turns
invalid, the curve ends exactly at its edge (bisection on the parameter check, ``edges``).
Every point stores the orbit's multipliers, so stable and unstable stretches are told apart.

The curve starts from the first grazing that a slow upward sweep meets at the first ``Q``
(``grazing_limits.walk``), so it is the limit the sweep method measures where the orbit is stable.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import numpy as np

from .. import validate
from ..errors import ParameterError
from ..models.base import default_steps_per_mesh
from . import floquet
from .continuation import continuation
from .curve_family import CurveFamily, grazing_condition, solve_on_curve
from .floquet import KINDS, PERIOD_DOUBLING
from .grazing import LEVELS, REVERSE_GRAZING
from .grazing_limits import (
    BIFURCATION_MARGIN,
    SWEEP_PERIOD_DEPTH,
    WALK_GRID_SCALE,
    WALK_SETTLE,
    close_call,
    second_solve_disagrees,
)
from .grid_error import richardson_error, uncertainty

MIN_STEP_FRACTION = 1e-4


def walk(branch, kind, direction):
    """The grazing a limit curve starts from: follow ``branch`` as a slow sweep would (up:
    from its first point; down: from its last) while its orbit is stable and the parameter
    moves the sweep's way, stepping onto the branch switched at a period doubling (up);
    returns ``(special point, branch, None)`` at the first grazing of ``kind`` that enters
    the regime (up) or leaves it (down), ``(None, None, why)`` where the sweep's attractor
    stops being this orbit first, or ``(None, None, None)``.
    (A limit curve follows a grazing; where the up sweep reaches reverse contact by a jump
    instead, ``cfdyn limit``'s bands say so, ``sweep_path``, and the curve does not start.)"""
    b = branch
    stable = b.stable
    up = direction == "up"
    sign = 1.0 if up else -1.0
    order = list(range(len(b))) if up else list(range(len(b) - 1, -1, -1))
    if not order:
        return None, None, f"no period-{b.period} orbit was found"
    if not stable[order[0]]:
        return None, None, (f"the period-{b.period} orbit is unstable at omega_h = "
                            f"{b.parameter[order[0]]:.8g}, where the sweep starts")
    for previous, i in itertools.pairwise(order):
        between = sorted((sp for sp in b.special if sp.after == min(previous, i)),
                         key=lambda sp: sign * sp.parameter)
        for sp in between:
            if sp.kind == kind and sp.slope < 0:
                if not sp.stable:
                    return None, None, (f"the period-{b.period} orbit grazes at omega_h = "
                                        f"{sp.parameter:.8g} but is unstable there")
                return sp, b, None
            if sp.kind not in KINDS:
                continue
            child = next((c for c in b.switched if c.origin is sp), None)
            if up and sp.kind == PERIOD_DOUBLING and child is not None and len(child) > 1 \
                    and child.stable[0] and child.parameter[1] > child.parameter[0]:
                return walk(child, kind, "up")
            return None, None, (f"the period-{b.period} orbit loses stability at a {sp.kind} "
                                f"at omega_h = {sp.parameter:.8g} before it grazes: the "
                                "sweep's attractor beyond is another orbit")
        if sign * (b.parameter[i] - b.parameter[previous]) < 0 or not stable[i]:
            return None, None, (f"the period-{b.period} branch turns back or loses stability "
                                f"near omega_h = {b.parameter[previous]:.8g} before it grazes")
    return None, None, None



@dataclass
class LimitCurve:
    """A grazing point followed in ``name``: per value of ``name``, the limit ``omega_h``, the
    state of the grazing orbit and its multipliers, the grid error of ``omega_h`` and its
    uncertainty (``orbits.grid_error``; None where the finer solve failed); why it
    stopped."""

    model: str
    kind: str
    name: str
    values: list[float] = field(default_factory=list)
    omega_h: list[float] = field(default_factory=list)
    states: list[np.ndarray] = field(default_factory=list)
    multipliers: list[np.ndarray] = field(default_factory=list)
    rpm_per_omega_h: list[float | None] = field(default_factory=list)
    grid_error: list[float | None] = field(default_factory=list)  # of omega_h, per point
    uncertainty: list[float | None] = field(default_factory=list)  # of omega_h, per point
    segment: list[int] = field(default_factory=list)  # a new one where the curve restarted
    gaps: list[tuple[float, str]] = field(default_factory=list)  # values without a point
    edges: list[float] = field(default_factory=list)  # ends of the valid values (geometry)
    stop_reason: str = ""

    @property
    def stable(self) -> np.ndarray:
        return np.array([floquet.is_stable(m) for m in self.multipliers], dtype=bool)

    def __len__(self) -> int:
        return len(self.values)

    def as_dict(self) -> dict:
        return {"model": self.model, "kind": self.kind, "parameter": self.name,
                "points": [{self.name: q, "omega_h": w, "rpm": None if r is None else w * r,
                            "stable": floquet.is_stable(mu), "segment": k, "grid_error": e,
                            "uncertainty": u}
                           for q, w, r, mu, k, e, u in zip(
                               self.values, self.omega_h, self.rpm_per_omega_h,
                               self.multipliers, self.segment, self.grid_error,
                               self.uncertainty, strict=True)],
                "gaps": [{self.name: q, "why": why} for q, why in self.gaps],
                "stop_reason": self.stop_reason}


def grazing_curve(instance, name: str, start: float, stop: float, kind: str = REVERSE_GRAZING,
                  omega_range=(0.05, 1.5), points: int = 11, tol: float = 1e-10,
                  steps_per_mesh: int | None = None) -> LimitCurve:
    """The ``kind`` grazing (reverse contact by default) of the period-1 orbit followed in
    ``name`` from ``start`` to ``stop``, reported at ``points`` equally spaced values (and at
    the intermediate values that the step control needed)."""
    if kind not in LEVELS:
        raise ParameterError(f"option 'kind' = {kind!r} is not allowed: allowed is "
                             + " or ".join(LEVELS))
    start, stop, points = checked_range(instance, name, start, stop, points)
    curve = LimitCurve(instance.name, kind, name)
    width = abs(stop - start)
    history: list[tuple[float, np.ndarray, float]] = []
    fam = None
    segment = -1
    for target in np.linspace(start, stop, points):
        target = float(target)
        invalid = _invalid(instance, name, target, omega_range[0])
        if invalid:
            if history:  # the curve ends at the edge of the valid values: find it, end there
                edge = _edge(instance, name, history[-1][0], target, omega_range[0])
                sol = follow_to(fam, history, edge, tol, width)
                if sol is not None:
                    append_point(curve, edge, sol, segment, fam, tol)
                    curve.edges.append(edge)
            curve.gaps.append((target, invalid))
            history = []
            continue
        sol = follow_to(fam, history, target, tol, width) if history else None
        if sol is None:  # (re)start from a continued branch at this value
            history = []
            try:
                sol, fam, why = _start(instance, name, float(target), kind, omega_range,
                                       steps_per_mesh, tol)
            except ParameterError as exc:  # a value outside the model's range
                curve.gaps.append((target, str(exc)))
                continue
            if sol is None:
                curve.gaps.append((float(target), why))
                continue
            segment += 1
        history.append((target, sol[0], sol[1]))
        append_point(curve, target, sol, segment, fam, tol)
    curve.stop_reason = f"reached {name} = {stop:g}"
    if not curve.values:
        curve.stop_reason = f"no {kind} anywhere in {name} {start:g}-{stop:g}"
    return curve


def _start(instance, name, target, kind, omega_range, steps_per_mesh, tol, walk_scale=None):
    """The grazing orbit at ``name = target`` that a slow upward sweep meets first: the
    branch continued in omega_h on the walk grid (``grazing.WALK_GRID_SCALE``, as the
    one-parameter limit), the grazing then solved on the curve's grid (an orbit of the period
    of the branch it lies on).  The walk is redone on the default grid where the solve fails,
    moves the grazing by more than ``POLISH_MOVE``, finds the orbit unstable, or the walk's
    decision rests on a bifurcation point that close (``grazing_limits.second_solve_disagrees``,
    ``grazing_limits.close_call``).
    ``(solution, family, None)`` or ``(None, None, why)``."""
    if walk_scale is None:
        walk_scale = 1.0 if steps_per_mesh else WALK_GRID_SCALE
    branch = continuation(instance.with_values(**{name: target}), "omega_h", *omega_range,
                          switch=True, max_period=SWEEP_PERIOD_DEPTH,
                          steps_per_mesh=steps_per_mesh, grid_scale=walk_scale, fast=True,
                          settle=WALK_SETTLE)
    coarse = walk_scale != 1.0
    found, on, why = walk(branch, kind, "up")
    if found is None:
        if coarse and close_call(branch, kind, BIFURCATION_MARGIN):
            return _start(instance, name, target, kind, omega_range, steps_per_mesh, tol, 1.0)
        return None, None, why or f"no {kind} in omega_h {omega_range[0]:g}-{omega_range[1]:g}"
    fam = CurveFamily(instance, name, steps_per_mesh or default_steps_per_mesh(
        found.parameter / 1.5), grazing_condition(LEVELS[kind], on.period))
    sol = solve_on_curve(fam, found.state.copy(), found.parameter, target, tol)
    if coarse and second_solve_disagrees(
            branch, found, sol and (sol[1], floquet.multipliers(sol[2])), BIFURCATION_MARGIN):
        return _start(instance, name, target, kind, omega_range, steps_per_mesh, tol, 1.0)
    if sol is None:
        return None, None, "Newton failed on the grazing orbit"
    return sol, fam, None


def checked_range(instance, name, start, stop, points):
    """The followed parameter (a real-valued one), its range and the number of values."""
    from ..params import numeric_parameter

    numeric_parameter(instance.model.params_class, name)
    return (validate.number(name, start), validate.number(name, stop),
            validate.integer("points", points, 2, 10_000))


def append_point(curve, q, sol, segment, fam, tol):
    """Store the curve's point ``sol`` at ``q``, with the grid error of its omega_h: the
    point solved again on a grid twice as fine as ``fam``'s (``orbits.grid_error``)."""
    ys, ws, M, s, _ = sol
    finer = CurveFamily(fam.instance, fam.name, 2 * fam.steps, fam.condition)
    again = solve_on_curve(finer, ys.copy(), ws, q, tol)
    err = None if again is None else richardson_error(ws, again[1])
    curve.grid_error.append(err)
    curve.uncertainty.append(None if err is None else uncertainty(tol, err))
    curve.values.append(float(q))
    curve.omega_h.append(float(ws))
    curve.states.append(ys.copy())
    curve.multipliers.append(floquet.multipliers(M))
    curve.rpm_per_omega_h.append(None if s.scales is None else s.scales.rpm_per_omega_h)
    curve.segment.append(segment)


def _invalid(instance, name, q, omega_h) -> str:
    """Why ``name = q`` cannot be run ("" when it can): out of its range, or an invalid
    geometry (checked when the system is bound, before any integration)."""
    try:
        instance.with_values(**{name: q}).at(omega_h, 64)
    except ParameterError as exc:
        return str(exc)
    return ""


def _edge(instance, name, good, bad, omega_h, iterations=30):
    """The last valid value between ``good`` and ``bad`` (bisection on the parameter check)."""
    for _ in range(iterations):
        mid = 0.5 * (good + bad)
        if _invalid(instance, name, mid, omega_h):
            bad = mid
        else:
            good = mid
    return good


def follow_to(fam, history, target, tol, width):
    """The grazing orbit at ``target`` from the last points of the curve: secant predictor,
    Newton, the step halved on failure (down to ``MIN_STEP_FRACTION`` of the range)."""
    q_try = target
    while True:
        if len(history) >= 2 and history[-2][0] != history[-1][0]:
            (q0, y0, w0), (q1, y1, w1) = history[-2], history[-1]
            f = (q_try - q1) / (q1 - q0)
            yp, wp = y1 + f * (y1 - y0), w1 + f * (w1 - w0)
        else:
            _, yp, wp = history[-1]
        sol = solve_on_curve(fam, yp.copy(), wp, q_try, tol)  # None: a cusp, say
        if sol is not None:
            if q_try == target:
                return sol
            history.append((q_try, sol[0], sol[1]))
            q_try = target
            continue
        if abs(q_try - history[-1][0]) < MIN_STEP_FRACTION * width:
            return None
        q_try = 0.5 * (history[-1][0] + q_try)


__all__ = ["LimitCurve", "grazing_curve"]
