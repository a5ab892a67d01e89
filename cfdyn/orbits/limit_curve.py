"""Limit curves: a grazing point of the period-1 orbit followed in a second parameter.

A grazing orbit of the family over ``(omega_h, Q)`` solves (``cfdyn.orbits.grazing``)::

    P_{omega_h, Q}(y) - y = 0             the period-1 orbit          (N equations)
    min over the orbit of delta/b = level  it touches the boundary     (1 equation)

N + 1 equations in the N + 2 unknowns ``(y, omega_h, Q)``: a curve.  It is followed in ``Q``
(natural-parameter continuation): at each ``Q`` Newton solves for ``(y, omega_h)`` from the
secant extrapolation of the last two points, with the Jacobian
``[[M - I, dG/domega_h], [dg/dy, dg/domega_h]]`` (``M`` from the variational equations,
``dg/dy`` by the envelope theorem, ``grazing.minimum_gradient``, the parameter column by
central differences of the map and of the orbit's exact minimum).  A ``Q`` step that
fails is halved, down to ``1e-4`` of the range; the curve is then started again from a branch
continued in omega_h at the next value (a new ``segment``: a fold of the curve in ``Q`` is not
passed, that would need arclength in ``Q`` too).  Values where the sweep meets no such grazing,
or an invalid geometry, are listed in ``gaps`` with the reason; where the geometry turns
invalid, the curve ends exactly at its edge (bisection on the parameter check, ``edges``).
Every point stores the orbit's multipliers, so stable and unstable stretches are told apart.

The curve starts from the first grazing that a slow upward sweep meets at the first ``Q``
(``grazing._walk``), so it is the limit the sweep method measures where the orbit is stable.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .. import validate
from ..errors import CfdynError, ParameterError, RunFailed
from ..integrate.rk4 import STATUS_OK
from ..models.base import default_steps_per_mesh
from . import floquet
from .grazing import (
    LEVELS,
    REVERSE_GRAZING,
    SWEEP_PERIOD_DEPTH,
    _walk,
    minimum_gradient,
    orbit_extent,
)
from .shooting import monodromy, stroboscopic_map

MAX_NEWTON = 12
MIN_STEP_FRACTION = 1e-4


@dataclass
class LimitCurve:
    """A grazing point followed in ``name``: per value of ``name``, the limit ``omega_h``, the
    state of the grazing orbit and its multipliers; why it stopped."""

    model: str
    kind: str
    name: str
    values: list[float] = field(default_factory=list)
    omega_h: list[float] = field(default_factory=list)
    states: list[np.ndarray] = field(default_factory=list)
    multipliers: list[np.ndarray] = field(default_factory=list)
    rpm_per_omega_h: list[float | None] = field(default_factory=list)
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
                            "stable": floquet.is_stable(mu), "segment": k}
                           for q, w, r, mu, k in zip(self.values, self.omega_h,
                                                     self.rpm_per_omega_h, self.multipliers,
                                                     self.segment, strict=True)],
                "gaps": [{self.name: q, "why": why} for q, why in self.gaps],
                "stop_reason": self.stop_reason}


class _Family:
    """The orbits over (omega_h, ``name``) and the scalar ``condition(system, y)`` whose zero
    defines the point followed (grazing: min delta/b - level; fold: det(M - I))."""

    def __init__(self, instance, name, steps, condition, needs_monodromy=False, period=1):
        self.instance, self.name, self.steps, self.condition = instance, name, steps, condition
        self.needs_monodromy = needs_monodromy  # condition(s, y, M) reads the monodromy
        self.period = period  # forcing periods of the orbits (a switched branch's: 2, 4)

    def system(self, w, q):
        if self.name is None:  # one gear: the orbits over omega_h alone
            return self.instance.at(w, self.steps)
        return self.instance.with_values(**{self.name: q}).at(w, self.steps)

    def residual(self, y, w, q):
        """``(G, g, system)``: the shooting residual and the condition (one integration: the
        monodromy run gives the map too when the condition needs it)."""
        s = self.system(w, q)
        if self.needs_monodromy:
            yT, M, status = monodromy(s, y, self.period)
        else:
            (yT, status), M = stroboscopic_map(s, y, self.period), None
        if status != STATUS_OK:
            raise RunFailed("the orbit diverged")
        return yT - y, self.condition(s, y, M), s

    def jacobian(self, y, w, q):
        s = self.system(w, q)
        gradient = getattr(self.condition, "gradient", None)
        if gradient is None:
            row = None
            _, M, status = monodromy(s, y, self.period)
            if status != STATUS_OK:
                raise RunFailed("the orbit diverged")
        else:
            row, M = gradient(s, y)
        n = y.size
        J = np.zeros((n + 1, n + 1))
        J[:n, :n] = M - np.eye(n)
        h = 1e-7 * max(1.0, abs(w))
        Gp, gp, _ = self.residual(y, w + h, q)
        Gm, gm, _ = self.residual(y, w - h, q)
        J[:n, n] = (Gp - Gm) / (2 * h)
        J[n, n] = (gp - gm) / (2 * h)
        if row is not None:
            J[n, :n] = row
            return J, M, s
        hy = 1e-7 * s.scale
        for i in range(n):
            e = np.zeros(n)
            e[i] = hy
            J[n, i] = (self.condition(s, y + e, None) - self.condition(s, y - e, None)) / (
                2 * hy)
        return J, M, s


class GrazingCondition:
    """min delta/b over the orbit (of ``period`` forcing periods) minus ``level`` (+1
    separation, -1 reverse contact), with its gradient in the start state and the monodromy
    from the same tangent run (``grazing.minimum_gradient``; a gradient None falls back to
    central differences)."""

    def __init__(self, level: float, period: int = 1):
        self.level, self.period = level, period

    def __call__(self, s, y, M=None):
        return orbit_extent(s, y, self.period)[0] - self.level

    def gradient(self, s, y):
        return minimum_gradient(s, y, self.period)


def grazing_condition(level, period=1):
    """The grazing condition of ``level`` for orbits of ``period`` forcing periods."""
    return GrazingCondition(level, period)


def fold_condition(s, y, M=None):
    """det(M - I): zero where a Floquet multiplier is +1 (``M`` computed when not given)."""
    if M is None:
        _, M, status = monodromy(s, y, 1)
        if status != STATUS_OK:
            raise RunFailed("the orbit diverged")
    return float(np.linalg.det(M - np.eye(y.size)))


def _solve(fam, y, w, q, tol):
    """Chord Newton on (y, omega_h) at fixed ``q`` (the Jacobian recomputed only where the
    residual falls by less than a factor 0.3); ``(y, omega_h, M, system)`` or None."""
    J, last = None, np.inf
    for _ in range(MAX_NEWTON):
        G, g, s = fam.residual(y, w, q)
        size = max(np.max(np.abs(G)) / s.scale, abs(g))
        if size <= tol:
            _, M, _ = monodromy(s, y, fam.period)
            return y, w, M, s
        if J is None or size > 0.3 * last:
            J, _, _ = fam.jacobian(y, w, q)
        last = size
        d = np.linalg.solve(J, -np.concatenate([G, [g]]))
        if not np.all(np.isfinite(d)):
            return None
        y, w = y + d[:-1], w + d[-1]
        if w <= 0:
            return None
    return None


def grazing_curve(instance, name: str, start: float, stop: float, kind: str = REVERSE_GRAZING,
                  omega_range=(0.05, 1.5), points: int = 11, tol: float = 1e-10,
                  steps_per_mesh: int | None = None) -> LimitCurve:
    """The ``kind`` grazing (reverse contact by default) of the period-1 orbit followed in
    ``name`` from ``start`` to ``stop``, reported at ``points`` equally spaced values (and at
    the intermediate values that the step control needed)."""
    if kind not in LEVELS:
        raise ParameterError(f"option 'kind' = {kind!r} is not allowed: allowed is "
                             + " or ".join(LEVELS))
    start, stop, points = _checked(instance, name, start, stop, points)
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
                sol = _follow_to(fam, history, edge, tol, width)
                if sol is not None:
                    _append(curve, edge, sol, segment)
                    curve.edges.append(edge)
            curve.gaps.append((target, invalid))
            history = []
            continue
        sol = _follow_to(fam, history, target, tol, width) if history else None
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
        _append(curve, target, sol, segment)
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
    decision rests on a bifurcation point that close (``grazing._second_solve_disagrees``,
    ``grazing._close_call``).
    ``(solution, family, None)`` or ``(None, None, why)``."""
    from .continuation import continuation
    from .grazing import (
        BIFURCATION_MARGIN,
        WALK_GRID_SCALE,
        WALK_SETTLE,
        _close_call,
        _second_solve_disagrees,
    )

    if walk_scale is None:
        walk_scale = 1.0 if steps_per_mesh else WALK_GRID_SCALE
    branch = continuation(instance.with_values(**{name: target}), "omega_h", *omega_range,
                          switch=True, max_period=SWEEP_PERIOD_DEPTH,
                          steps_per_mesh=steps_per_mesh, grid_scale=walk_scale, fast=True,
                          settle=WALK_SETTLE)
    coarse = walk_scale != 1.0
    found, on, why = _walk(branch, kind, "up")
    if found is None:
        if coarse and _close_call(branch, kind, BIFURCATION_MARGIN):
            return _start(instance, name, target, kind, omega_range, steps_per_mesh, tol, 1.0)
        return None, None, why or f"no {kind} in omega_h {omega_range[0]:g}-{omega_range[1]:g}"
    fam = _Family(instance, name, steps_per_mesh or default_steps_per_mesh(
        found.parameter / 1.5), grazing_condition(LEVELS[kind], on.period), period=on.period)
    try:
        sol = _solve(fam, found.state.copy(), found.parameter, target, tol)
    except (CfdynError, np.linalg.LinAlgError):
        sol = None
    if coarse and _second_solve_disagrees(
            branch, found, sol and (sol[1], floquet.multipliers(sol[2])), BIFURCATION_MARGIN):
        return _start(instance, name, target, kind, omega_range, steps_per_mesh, tol, 1.0)
    if sol is None:
        return None, None, "Newton failed on the grazing orbit"
    return sol, fam, None


def _checked(instance, name, start, stop, points):
    """The followed parameter (a real-valued one), its range and the number of values."""
    from ..params import numeric_parameter

    numeric_parameter(instance.model.params_class, name)
    return (validate.number(name, start), validate.number(name, stop),
            validate.integer("points", points, 2, 10_000))


def _append(curve, q, sol, segment):
    ys, ws, M, s = sol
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


def _follow_to(fam, history, target, tol, width):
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
        try:
            sol = _solve(fam, yp.copy(), wp, q_try, tol)
        except (CfdynError, np.linalg.LinAlgError):  # a singular Jacobian: a cusp, say
            sol = None
        if sol is not None:
            if q_try == target:
                return sol
            history.append((q_try, sol[0], sol[1]))
            q_try = target
            continue
        if abs(q_try - history[-1][0]) < MIN_STEP_FRACTION * width:
            return None
        q_try = 0.5 * (history[-1][0] + q_try)


def fold_curves(instance, name: str, start: float, stop: float, omega_range=(0.05, 1.5),
                points: int = 11, tol: float = 1e-10, steps_per_mesh: int | None = None
                ) -> list[LimitCurve]:
    """Every fold of the period-1 branch over ``omega_range`` at ``name = start``, each
    followed in ``name`` to ``stop`` (the boundaries of the region where the up and down
    sweeps differ).  A fold curve ends, with the reason, where Newton fails: typically where
    two folds meet in a cusp and the hysteresis vanishes."""
    from .continuation import continuation
    from .floquet import FOLD

    start, stop, points = _checked(instance, name, start, stop, points)
    steps = steps_per_mesh or default_steps_per_mesh(omega_range[0] / 1.25)
    branch = continuation(instance.with_values(**{name: start}), "omega_h", *omega_range,
                          steps_per_mesh=steps)
    width = abs(stop - start)
    fam = _Family(instance, name, steps, fold_condition, needs_monodromy=True)
    curves = []
    for fold in sorted((p for p in branch.special if p.kind == FOLD),
                       key=lambda p: p.parameter):
        curve = LimitCurve(instance.name, FOLD, name)
        history = [(start, fold.state.copy(), fold.parameter)]
        curve.stop_reason = f"reached {name} = {stop:g}"
        for target in np.linspace(start, stop, points):
            sol = _follow_to(fam, history, float(target), tol, width)
            if sol is None:
                curve.stop_reason = (f"the fold ends between {name} = {history[-1][0]:.6g} and "
                                     f"{target:.6g} (two folds meeting in a cusp, or the fold "
                                     "leaving the range)")
                curve.gaps += [(float(t), "no fold") for t in np.linspace(start, stop, points)
                               if t >= target - 1e-15]
                break
            if history[-1][0] == float(target):
                history[-1] = (float(target), sol[0], sol[1])
            else:
                history.append((float(target), sol[0], sol[1]))
            _append(curve, float(target), sol, 0)
        curves.append(curve)
    return curves


def polished_grazing(instance, found, level: float, period: int = 1, tol: float = 1e-10):
    """The grazing orbit of one gear near ``found`` (a grazing point located on a walk grid,
    ``continuation(grid_scale=...)``; an orbit of ``period`` forcing periods), solved on the
    default grid of its frequency by Newton on ``(y, omega_h)``: the extended system of a
    grazing orbit.  ``found`` with the solution's parameter, state, multipliers, extent and
    grid, or None where Newton fails."""
    import dataclasses

    steps = default_steps_per_mesh(found.parameter)
    fam = _Family(instance, None, steps, grazing_condition(level, period), period=period)
    try:
        sol = _solve(fam, found.state.copy(), found.parameter, None, tol)
    except (CfdynError, np.linalg.LinAlgError):
        return None
    if sol is None:
        return None
    y, w, M, s = sol
    lo, hi, _ = orbit_extent(s, y, period)
    return dataclasses.replace(found, parameter=float(w), state=y.copy(),
                               multipliers=floquet.multipliers(M), min_delta=lo, max_delta=hi,
                               steps_per_mesh=steps)


__all__ = ["LimitCurve", "fold_condition", "fold_curves", "grazing_condition",
           "grazing_curve", "polished_grazing"]
