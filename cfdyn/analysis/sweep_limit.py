"""The sweep method of ``cfdyn limit``: the reverse-contact limit frequency (docs/model.md
section 7) and the separation onset bracketed over brute-force sweeps.

The limit is the lowest omega_h at which the steady response shows double-sided impact
(delta/b < -1: the teeth hit their back flanks).  Steady responses can coexist, so the search
follows the state:

1. a coarse sweep over ``[a, b]`` carries the state from one omega_h to the next, upward (and,
   separately, downward), and reads the smallest delta/b over every step of the recorded periods
   (``Segment.delta_range``: no sampling gaps);
2. the first change of regime met on each sweep brackets the boundary, which is refined by
   bisection to ``tol``; every trial starts from the state of the bracket end on the side the
   sweep comes from, so the refinement stays on the same branch of responses.

``up`` gives the onset met when speeding up, ``down`` the speed at which the regime is lost when
slowing down; their difference is the hysteresis width.  The separation onset (delta/b <= 1,
single-sided impact) is found the same way.  The motion type on either side of each boundary is
classified (``cfdyn.analysis.classify``).
"""

from __future__ import annotations

import numpy as np

from .. import validate
from ..errors import ParameterError
from ..integrate.rk4 import STATUS_OK
from ..models import build_system
from ..response import advance
from .limits import DOUBLE, LEVEL, SEPARATION, Boundary, LimitResult


class _Evaluator:
    """Steady minimum of delta/b at one omega_h, from a given state (continuation)."""

    def __init__(self, model, params, transient, record, steps_per_mesh=None):
        self.model, self.params = model, params
        self.transient, self.record = transient, record
        self.steps = steps_per_mesh

    def system(self, w):
        return build_system(self.model, w, params=self.params, steps_per_mesh=self.steps)

    def __call__(self, w, y0):
        s = self.system(w)
        y = (s.static_state if y0 is None else y0).copy()
        n = s.steps_per_period
        seg = advance(s, y, 0, self.transient * n, record=False)
        if seg.status != STATUS_OK:
            return np.nan, None
        seg = advance(s, y, seg.steps, self.record * n, record=False)
        if seg.status != STATUS_OK:
            return np.nan, None
        return seg.delta_range[0], y


def _refine(ev, kind, lo, hi, y_from, from_low: bool, tol):
    """Bisect the bracket [lo, hi] (lo below the boundary) to ``tol``, continuing from the
    state of the side the sweep comes from."""
    level = LEVEL[kind]

    def hit(min_delta):
        return min_delta < level if kind == DOUBLE else min_delta <= level

    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        m, y = ev(mid, y_from)
        if not np.isfinite(m):
            break
        if hit(m):
            hi = mid
            if not from_low:
                y_from = y
        else:
            lo = mid
            if from_low:
                y_from = y
    return lo, hi


def find_limits(model: str = "bending-torsion", params=None, values=None,
                omega_range=(0.05, 1.5), tol: float = 1e-3, coarse_step: float = 0.02,
                transient: int = 40, record: int = 20, steps_per_mesh=None,
                classify_sides: bool = True) -> LimitResult:
    """Reverse-contact limit and separation onset, up and down (see the module docstring)."""
    from ..params import make_params

    a, b = (float(x) for x in omega_range)
    if not 0 < a < b:
        raise ParameterError(f"option '--range' = {a:g} {b:g} is not allowed: allowed is "
                             "0 < A < B")
    tol = validate.number("--tol", tol, 1e-9 * (b - a), b - a, hi_open=True)
    transient = validate.integer("--transient", transient, 0, validate.MAX_FORCING_PERIODS)
    record = validate.integer("--record", record, 1, validate.MAX_FORCING_PERIODS)
    if params is None:
        params = make_params(model, values)
    ev = _Evaluator(model, params, transient, record, steps_per_mesh)
    n = max(3, int(np.ceil((b - a) / coarse_step)) + 1)
    grid = np.linspace(a, b, n)
    first = ev.system(grid[0])
    # every trial integrates transient + record forcing periods; the grid, then about
    # log2(step / tol) bisections for each of the four boundaries
    trials = n + 4 * max(1, int(np.ceil(np.log2(max(coarse_step / tol, 2.0)))))
    validate.work(trials * (transient + record) * first.steps_per_period,
                  f"the limit search ({trials} trials of {transient} + {record} forcing periods)")
    rpm_per = None if first.scales is None else first.scales.rpm_per_omega_h
    res = LimitResult(model, (a, b), tol, rpm_per_omega_h=rpm_per)
    for direction in ("up", "down"):
        order = grid if direction == "up" else grid[::-1]
        mins, states = [], []
        y = None
        for w in order:
            m, y_new = ev(w, y)
            mins.append(m)
            states.append(y_new)
            y = y_new
        mins = np.array(mins)
        res.sweep_omega_h = [float(x) for x in grid]
        if direction == "up":
            res.sweep_min_delta_up = [float(x) for x in mins]
        else:
            res.sweep_min_delta_down = [float(x) for x in mins[::-1]]
        for kind in (SEPARATION, DOUBLE):
            level = LEVEL[kind]
            hits = mins < level if kind == DOUBLE else mins <= level
            bnd = Boundary(kind, direction, None, None, None, None)
            if direction == "up":
                idx = np.where(hits)[0]
                if idx.size and idx[0] > 0:
                    i = idx[0]
                    lo, hi = _refine(ev, kind, order[i - 1], order[i], states[i - 1], True, tol)
                elif idx.size:
                    lo = hi = None
                    res.messages.append(f"{kind} already at the lower end omega_h = {a:g} "
                                        "(sweep up): lower --range")
                else:
                    lo = hi = None
            else:
                # coming down: the regime is lost at the first point without it
                idx = np.where(~hits)[0]
                if not hits[0]:
                    lo = hi = None
                elif idx.size:
                    i = idx[0]
                    lo, hi = _refine(ev, kind, order[i], order[i - 1], states[i - 1], False,
                                     tol)
                else:
                    lo = hi = None
                    res.messages.append(f"{kind} persists down to omega_h = {a:g} (sweep "
                                        "down): lower --range")
            if lo is not None:
                lo, hi = float(lo), float(hi)
                w = 0.5 * (lo + hi)
                bnd.omega_h, bnd.uncertainty, bnd.bracket = w, 0.5 * (hi - lo), (lo, hi)
                bnd.rpm = None if rpm_per is None else w * rpm_per
                if classify_sides:
                    bnd.motion_below, bnd.motion_above = _sides(ev, lo, hi)
            res.boundaries.append(bnd)
    if res.limit_up is None and res.limit_down is None and not any(
            "double" in m for m in res.messages):
        res.messages.append(f"no reverse contact (double-sided impact) for omega_h in "
                            f"[{a:g}, {b:g}]")
    return res


def _sides(ev, lo, hi):
    from .classify import classify

    out = []
    for w in (lo, hi):
        c = classify(ev.system(w), transient=ev.transient, periods=max(ev.record, 40),
                     lyapunov=False)
        out.append(c.label)
    return tuple(out)
