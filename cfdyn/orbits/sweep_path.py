"""The path a slow sweep takes through a continued branch tree: which orbit it follows, where
it jumps and where it lands (``cfdyn limit --method grazing``, docs/orbits.md "Bands").

A quasi-static sweep follows a stable orbit until the orbit ceases to exist or loses
stability.  Along a stable stretch of a branch every grazing the orbit makes changes the
contact regime continuously.  Where the stretch ends the sweep goes on:

* at a period doubling with a stable period-2n branch going the sweep's way (supercritical:
  the branch switched there, or the branch that rejoins its parent there, walked backwards):
  onto that branch, continuously;
* at the end of a switched branch that rejoined its parent (the other end of a bubble), or
  at the start of one walked backwards: back onto the parent beyond that period doubling;
* otherwise (a fold, a subcritical period doubling, a Neimark-Sacker point, a branch that
  stops): it jumps.  Where it lands is found as a sweep finds it: the orbit there integrated
  ``JUMP_OFFSET`` beyond the point, settled and polished by shooting (``land``), then matched
  to a stable stretch of the tree at that speed.  Where it matches none, the attractor is not
  a continued orbit (a longer period, a torus, chaos, another branch the continuation did not
  reach) and the path hands the rest of the range over to the brute-force sweep from the
  settled state (``Path.handover``).

The down sweep starts where the sweep method starts it: from rest at the range's top, settled
over the sweep's transient and landed on the tree the same way.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import CfdynError
from .floquet import KINDS, PERIOD_DOUBLING
from .grazing import LEVELS
from .runs import run_orbit
from .shooting import periodic_orbit

JUMP_OFFSET = 1e-4  # omega_h beyond a bifurcation at which the jump's landing is sought
LAND_SETTLE = 60  # forcing periods settled before each shooting try, twice at most
LAND_PERIODS = (1, 2, 4)  # periods tried by shooting for the landing orbit
MATCH = 0.05  # a landing orbit matches a stretch of the tree within this (max |y| / scale)
MAX_LEGS = 64  # stretches a path may walk (a guard against a cycle in a malformed tree)


@dataclass
class Change:
    """An event on the path that may change the contact regime.

    Attributes:
        omega_h: where it happens (on the tree's grid).
        cause: ``"grazing"`` or the bifurcation jumped at (``"fold"``, ...; ``"end"`` where a
            branch stopped short).
        point: the located special point (the grazing or the bifurcation), None where the
            stretch ended without one.
        period: the period of the orbit followed before it.
        before: min delta/b before it (of the orbit followed).
        after: min delta/b after it (of the orbit landed on; for a grazing, the same).
        kind: for a grazing, its kind (``grazing.SEPARATION_GRAZING`` or
            ``REVERSE_GRAZING``).
        onto: after a jump, what the sweep lands on, in words.
    """

    omega_h: float
    cause: str
    point: object | None
    period: int
    before: float
    after: float
    kind: str | None = None
    onto: str | None = None
    after_period: int | None = None  # the period of the orbit landed on


@dataclass
class Handover:
    """Where the path leaves the tree: the sweep's settled state there and its motion."""

    omega_h: float
    state: np.ndarray
    before: float  # min delta/b of the orbit followed up to the jump
    cause: str
    point: object | None
    period: int
    steps: int  # the grid (steps a mesh period) of the settled state


@dataclass
class Path:
    """The sweep's path in one direction: the start, the changes met in order, and where it
    ends (the range's end, or a ``Handover`` to the brute-force sweep)."""

    direction: str
    start_omega_h: float
    start_min_delta: float
    start_period: int = 1
    changes: list[Change] = field(default_factory=list)
    handover: Handover | None = None
    notes: list[str] = field(default_factory=list)
    cut: float | None = None  # where it stopped short of the range's end (why: in notes)
    legs: list[tuple[int, float]] = field(default_factory=list)  # (period, omega_h where it
    # starts) of each stable stretch walked, in order

    def stop(self, w: float, why: str) -> None:
        self.cut = float(w)
        self.notes.append(why)


@dataclass
class _Landing:
    branch: object
    prev: int
    index: int
    orbit: object


def _sign(direction):
    return 1.0 if direction == "up" else -1.0


def land(instance, tree, y, w, steps, period_hint=1, settle=LAND_SETTLE, sign=1.0):
    """Where a sweep at ``w`` that starts from ``y`` settles: ``(landing or None, orbit or
    None, state)``: the stable orbit found by shooting after ``settle`` forcing periods (the
    periods ``LAND_PERIODS`` tried, ``period_hint`` first; a second ``settle`` where none
    closes), and the stable stretch of ``tree`` it lies on, walked the way of ``sign``."""
    s = instance.at(w, steps)
    orbit = None
    for _ in range(2):
        y = run_orbit(s, y, settle).end
        for p in sorted(LAND_PERIODS, key=lambda p: p != period_hint):
            try:
                o = periodic_orbit(s, period=p, y0=y, tol=1e-10, max_iter=12)
            except CfdynError:
                continue
            if o.stable and np.max(np.abs(o.state - y)) < 0.5 * s.scale:
                orbit = _least_period(s, o)
                break
        if orbit is not None:
            break
    if orbit is None:
        return None, None, y
    return _on_tree(tree, orbit, s, w, sign), orbit, y


def _least_period(s, orbit):
    """``orbit`` with its least period: a period-1 orbit is also a fixed point of P^2 and
    P^4, and shooting for period 2 finds it where it is the attractor."""
    for d in (1, 2):
        if d < orbit.period and orbit.period % d == 0:
            end = run_orbit(s, orbit.state, d).end
            if np.max(np.abs(end - orbit.state)) < 1e-7 * s.scale:
                return periodic_orbit(s, period=d, y0=orbit.state, tol=1e-10, max_iter=12)
    return orbit


def _on_tree(tree, orbit, s, w, sign):
    """The stable stretch of ``tree`` (pairs of neighbouring stable points of the orbit's
    period bracketing ``w``) whose interpolated state is nearest one of the orbit's
    stroboscopic points, within ``MATCH``; None where none is."""
    points = [orbit.state]
    for _ in range(orbit.period - 1):
        points.append(run_orbit(s, points[-1], 1).end)
    best, best_d = None, MATCH
    for _, b in tree:
        if b.period != orbit.period or len(b) < 2:
            continue
        p = np.asarray(b.parameter)
        stable = b.stable
        for j in range(len(b) - 1):
            lo, hi = sorted((p[j], p[j + 1]))
            if not (lo <= w <= hi and stable[j] and stable[j + 1]) or hi == lo:
                continue
            t = (w - p[j]) / (p[j + 1] - p[j])
            y = (1 - t) * b.states[j] + t * b.states[j + 1]
            d = min(float(np.max(np.abs(y - q))) for q in points) / s.scale
            if d < best_d:
                ahead = j + 1 if sign * (p[j + 1] - p[j]) > 0 else j
                best, best_d = _Landing(b, j + j + 1 - ahead, ahead, orbit), d
    return best


def _parents(tree):
    return {id(b): (tree[i][1] if i >= 0 else None) for i, b in tree}


def _beyond(branch, sp, sign):
    """The pair of points of ``branch`` across its special point ``sp``, ordered the sweep's
    way: ``(prev, i)``, or None where the point after it is not stable."""
    j = sp.after
    if j < 0 or j + 1 >= len(branch):
        return None
    p = branch.parameter
    prev, i = (j, j + 1) if sign * (p[j + 1] - p[j]) > 0 else (j + 1, j)
    return (prev, i) if branch.stable[i] else None


def _pd_partner(tree, branch, sp, sign):
    """Where a sweep goes on continuously at the period doubling ``sp`` of ``branch``: the
    stable branch switched there, or the one that rejoined ``branch`` there walked backwards,
    as ``(branch, prev, i)``; None where neither goes the sweep's way (subcritical)."""
    tol = 1e-6 * max(1.0, abs(sp.parameter))

    def ahead(w):  # at or beyond sp the sweep's way
        return sign * (w - sp.parameter) > -tol

    for _, c in tree:
        if len(c) < 2:
            continue
        p = c.parameter
        if c.origin is sp and c.stable[0] and ahead(p[0]) and sign * (p[1] - p[0]) > 0:
            return c, 0, 1
        if c.rejoined_at is not None and any(c is x for x in branch.switched) and \
                abs(c.rejoined_at - sp.parameter) < tol and c.stable[-1] and ahead(p[-1]) \
                and sign * (p[-2] - p[-1]) > 0:
            return c, len(c) - 1, len(c) - 2
    return None


def sweep_path(instance, tree, direction, omega_range, transient=40) -> Path:
    """The path of the ``direction`` sweep over ``omega_range`` through ``tree``
    (``Branch.tree()`` of the continued period-1 branch; see the module docstring)."""
    sign = _sign(direction)
    a, b = omega_range
    root = tree[0][1]
    parents = _parents(tree)
    if not len(root):
        raise CfdynError("the continuation found no orbit")
    if direction == "up":  # the root was continued from the sweep's start (rest, settled)
        path = Path(direction, root.parameter[0], root.min_delta[0], root.period)
        if not root.stable[0]:
            path.stop(root.parameter[0], f"the period-{root.period} orbit is unstable at "
                      f"omega_h = {root.parameter[0]:.8g}, where the sweep starts")
            return path
        if len(root) < 2:
            return path
        pos = (root, 0, 1, -np.inf)
    else:
        s = instance.at(b, root.steps_per_mesh[-1])
        landing, orbit, y = land(instance, tree, s.static_state.copy(), b,
                                 root.steps_per_mesh[-1], settle=transient, sign=sign)
        if landing is None:
            lo = float("nan") if orbit is None else orbit.min_delta
            path = Path(direction, b, lo)
            path.handover = Handover(b, y, lo, "start", None, 1, root.steps_per_mesh[-1])
            return path
        path = Path(direction, b, orbit.min_delta, orbit.period)
        pos = (landing.branch, landing.prev, landing.index, b)
    for _ in range(MAX_LEGS):
        pos = _walk(instance, tree, parents, path, pos, sign, (a, b))
        if pos is None:
            return path
    path.stop(pos[3], f"the {direction} sweep's path stopped after {MAX_LEGS} stretches")
    return path


def _walk(instance, tree, parents, path, pos, sign, omega_range):
    """Walk one stable stretch from ``pos = (branch, prev, i, w_from)``; returns the next
    stretch's ``pos`` or None where the path ends (appending to ``path`` what it meets)."""
    br, prev, i, w_from = pos
    p = br.parameter
    step = i - prev
    path.legs.append((br.period, float(p[prev]) if np.isinf(w_from) else float(w_from)))
    while 0 <= i < len(br):
        between = sorted((sp for sp in br.special if sp.after == min(prev, i)
                          and sign * (sp.parameter - w_from) > 0),
                         key=lambda sp: sign * sp.parameter)
        for sp in between:
            if sp.kind in LEVELS:
                path.changes.append(Change(sp.parameter, "grazing", sp, br.period,
                                           sp.min_delta, sp.min_delta, kind=sp.kind))
            elif sp.kind in KINDS:
                return _transition(instance, tree, parents, path, br, sp, prev, sign,
                                   omega_range)
        if sign * (p[i] - p[prev]) < 0 or not br.stable[i]:
            return _transition(instance, tree, parents, path, br, None, prev, sign,
                               omega_range)
        w_from = -sign * np.inf
        prev, i = i, i + step
    return _branch_end(instance, tree, parents, path, br, prev, step, sign, omega_range)


def _branch_end(instance, tree, parents, path, br, last, step, sign, omega_range):
    a, b = omega_range
    w = br.parameter[last]
    end = b if sign > 0 else a
    if abs(w - end) <= 1e-9 * max(1.0, abs(end)):
        return None  # the range's end
    parent = parents.get(id(br))
    if parent is not None:
        sp = None
        if step > 0 and br.rejoined_at is not None:
            tol = 1e-6 * max(1.0, abs(br.rejoined_at))
            sp = next((q for q in parent.special if q.kind == PERIOD_DOUBLING
                       and abs(q.parameter - br.rejoined_at) < tol), None)
        elif step < 0 and last == 0:
            sp = br.origin
        across = None if sp is None else _beyond(parent, sp, sign)
        if across is not None:
            return (parent, across[0], across[1], sp.parameter)
    return _transition(instance, tree, parents, path, br, None, last, sign, omega_range,
                       cause="end")


def _transition(instance, tree, parents, path, br, sp, prev, sign, omega_range, cause=None):
    """Where the followed stretch ends at ``sp`` (None: unlocated, after point ``prev``):
    continuously onto a period-doubled branch, or a jump (``land``)."""
    if sp is not None and sp.kind == PERIOD_DOUBLING:
        partner = _pd_partner(tree, br, sp, sign)
        if partner is not None:
            c, j0, j1 = partner
            return (c, j0, j1, sp.parameter)
    a, b = omega_range
    w0 = br.parameter[prev] if sp is None else sp.parameter
    y0 = br.states[prev] if sp is None else sp.state
    before = br.min_delta[prev] if sp is None else sp.min_delta
    cause = cause or (sp.kind if sp is not None else "loss of stability")
    w = w0 + sign * JUMP_OFFSET
    if not a <= w <= b:
        return None
    steps = br.steps_per_mesh[min(prev, len(br) - 1)]
    try:
        landing, _, y = land(instance, tree, y0.copy(), w, steps, br.period, sign=sign)
    except CfdynError as exc:
        path.stop(w0, f"the jump at omega_h = {w0:.8g} could not be followed: {exc}")
        return None
    if landing is None:
        path.handover = Handover(w, y, before, cause, sp, br.period, steps)
        return None
    o = landing.orbit
    onto = f"stable period-{o.period} orbit (min delta/b {o.min_delta:.4g})"
    path.changes.append(Change(w0, cause, sp, br.period, before, o.min_delta, onto=onto,
                               after_period=o.period))
    return (landing.branch, landing.prev, landing.index, w)


__all__ = ["Change", "Handover", "Path", "land", "sweep_path"]
