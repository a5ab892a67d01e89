"""The sweep method of ``cfdyn limit``: the reverse-contact limit frequency (docs/model.md
section 7) and the separation onset bracketed over brute-force sweeps.

The limit is the lowest omega_h at which the steady response shows double-sided impact
(delta/b < -1: the teeth hit their back flanks).  Steady responses can coexist, so the search
follows the state:

1. a coarse sweep over ``[a, b]`` carries the state from one omega_h to the next, upward (and,
   separately, downward), and reads the smallest delta/b over every step of the recorded periods
   (``Segment.delta_range``: no sampling gaps);
2. every change of regime met on each sweep brackets a band end, refined by bisection to
   ``tol``; every trial starts from the state of the bracket end on the side the sweep comes
   from, so the refinement stays on the attractor the sweep follows.  Where min delta/b is
   continuous across the bisected bracket (``JUMP_RATIO``) the end is a grazing, where it is
   not it is a jump (to another attractor; the sweep cannot tell at
   what kind of bifurcation).

The bands of each regime and direction follow (``cfdyn.analysis.bands``); the headline
boundaries are the lowest entry up and the lowest exit down, their difference the hysteresis
width.  Separation is delta/b <= 1 (single-sided impact), double-sided impact delta/b < -1.
The motion on either side of each band end is classified as the sweep meets it
(``cfdyn.analysis.classify``, from the sweep's state there).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import validate
from ..errors import ParameterError
from ..integrate.rk4 import STATUS_OK
from ..models import build_system
from ..response import advance, run_transient, stride_for
from .bands import GRAZING, JUMP, NOT_FOLLOWED, RANGE_END, BandEnd, band_list, edge_messages
from .classify import DEFAULT_TOL, section_period
from .limits import DOUBLE, LEVEL, SEPARATION, LimitResult
from .settling import record_agrees, rule_for


class SweepEvaluator:
    """Steady minimum of delta/b at one omega_h, from a given state (continuation); the
    transient ends when the response has settled (``cfdyn.analysis.settling``, with
    ``settle``), ``transient`` its maximum."""

    def __init__(self, model, params, transient, record, steps_per_mesh=None, settle=True):
        self.model, self.params = model, params
        self.transient, self.record = transient, record
        self.steps = steps_per_mesh
        self.rule = rule_for(bool(settle))
        self.settled_periods = []  # each trial's transient, in forcing periods

    def system(self, w):
        return build_system(self.model, w, params=self.params, steps_per_mesh=self.steps)

    def __call__(self, w, y0):
        s = self.system(w)
        start = (s.static_state if y0 is None else y0).copy()
        out = self._trial(s, start.copy(), self.rule)
        if out is not None and out[2] is not None:  # the record disagrees with the settling
            out = self._trial(s, start.copy(), None)
        if out is None:
            return np.nan, None
        self.settled_periods.append(out[3])
        return out[0], out[1]

    def _trial(self, s, y, rule):
        """(min delta/b over the record, final state, the record's period where it disagrees
        with the settled transient (else None), transient periods), None when it diverged."""
        tr = run_transient(s, y, 0, self.transient, rule)
        if tr.status != STATUS_OK:
            return None
        n = s.steps_per_period
        # the record can show the period settled on only with 2 n + 1 section points
        check = rule is not None and tr.settled and tr.periods < self.transient and \
            self.record >= 2 * (tr.period or 1)
        stride = math.gcd(stride_for(s, 4), n) if check else n
        seg = advance(s, y, tr.steps, self.record * n, stride, record=check)
        if seg.status != STATUS_OK:
            return None
        disagrees = None
        if check:
            period = section_period(seg.states, n // stride, rule.max_period, DEFAULT_TOL)
            if not record_agrees(tr, period):
                disagrees = -1 if period is None else period
        return seg.delta_range[0], y, disagrees, tr.periods


JUMP_RATIO = 0.6  # a change of regime is a jump where min delta/b is not continuous across
# the bisected bracket, by two quick tests that both must say so: (1) the change across the
# bracket does not shrink with it (over the last two halvings a continuous change shrinks to
# about a quarter, a jump's stays, ratio ~1); (2) the far end is not where the near side's
# slope (its last two points) predicts, off by more than half the change.  Either alone
# mistakes a steep, curved grazing for a jump (the paper's gear: d min/d omega_h ~ 200; at
# k = 0.2 min delta/b runs from 0.05 to -1.01 within 0.003 in omega_h, with a kink at the
# grazing), where only one end of the bracket moves for several halvings.  Where both say
# jump, ``CONFIRM_HALVINGS`` more halvings decide: a jump's change stays above half of
# what it was, a continuous one's shrinks about 16 times.
CONFIRM_HALVINGS = 4
GRAZING_BIAS = 0.5  # the uncertainty of a band end: half the bracket plus the sweep's own
JUMP_BIAS = 1.0  # bias, which no bracket shows: this times tol, and at least the floor below.
GRAZING_FLOOR = 5e-5  # A grazing: a finite transient and record, and min delta/b read at step
JUMP_FLOOR = 1e-3  # points (the separation bracket lies 1e-5 above the paper's gear's grazing
# at tol 1e-8; up to 2.9e-4 off in all at tol 1e-3); a jump: the slow passage past a fold,
# which does not shrink with tol (5e-4 on the issue-23 sdof case at any tol)
JUMP_DELTA = 0.02  # with fewer than two halvings: a change of min delta/b larger than this


def hits(kind: str, min_delta):
    """Whether a response with this smallest delta/b is in the regime ``kind``."""
    m = np.asarray(min_delta, dtype=float)
    return m < LEVEL[kind] if kind == DOUBLE else m <= LEVEL[kind]


def _refine(ev, kind, near, far, y_from, m_near, m_far, tol, before=None):
    """Bisect the bracket between ``near`` (the side the sweep comes from) and ``far``, whose
    regimes differ, to ``tol``, every trial continuing from the state of the near end: returns
    ``(near, far, m_near, m_far, y_near, jump)``, ``jump`` whether min delta/b jumps across
    the bracket (``JUMP_RATIO``; a bracket to confirm a jump is halved further);
    ``before``: ``(omega_h, min delta/b)`` of the sweep's point before ``near``."""
    inside = bool(hits(kind, m_near))
    change = [abs(m_far - m_near)]
    near_side = [before, (near, m_near)] if before is not None else [(near, m_near)]

    def halve():
        nonlocal near, far, m_near, m_far, y_from
        mid = 0.5 * (near + far)
        m, y = ev(mid, y_from)
        if not np.isfinite(m):
            return False
        if bool(hits(kind, m)) == inside:
            near, m_near, y_from = mid, m, y
            near_side.append((near, m_near))
        else:
            far, m_far = mid, m
        change.append(abs(m_far - m_near))
        return True

    while abs(far - near) > tol:
        if not halve():
            break
    jump = _looks_like_a_jump(change, near_side, far, m_far)
    if jump and np.isfinite(m_far) and len(change) >= 3:
        at_tol = change[-1]
        for _ in range(CONFIRM_HALVINGS):
            if not halve():
                break
        jump = change[-1] > 0.5 * at_tol
    return near, far, m_near, m_far, y_from, jump


def _looks_like_a_jump(change, near_side, far, m_far) -> bool:
    if not np.isfinite(m_far):
        return True
    if len(change) < 3:
        return change[-1] > JUMP_DELTA
    keeps = change[-1] > JUMP_RATIO * change[-3]
    if len(near_side) < 2 or not np.isfinite(near_side[-2][1]):
        return keeps
    (w0, m0), (w1, m1) = near_side[-2], near_side[-1]
    predicted = m1 + (m1 - m0) / (w1 - w0) * (far - w1)
    return keeps and abs(m_far - predicted) > 0.5 * change[-1]


@dataclass
class SweepRun:
    """What one sweep gave (``sweep_changes``).

    Attributes:
        mins: the smallest delta/b at each value swept (up to where it stopped).
        start_in: per regime, whether the first value is in it.
        changes: per regime, the ``BandEnd``s in the order met.
        stopped: what ``stop`` returned where it first returned something (None: never).
        failed_at: the value where the response diverged and the sweep ended (None: none).
    """

    mins: np.ndarray
    start_in: dict
    changes: dict
    stopped: object = None
    failed_at: float | None = None


def sweep_changes(ev, order, y0=None, kinds=(SEPARATION, DOUBLE), tol=1e-3, rpm_per=None,
                  classify_sides=True, stop=None) -> SweepRun:
    """One sweep over the values ``order`` (increasing: up; decreasing: down), each point
    continuing from the state of the one before (``y0`` at the first; None: rest), and every
    change of regime met, bisected to ``tol`` (``SweepRun``): per kind the ``BandEnd``s in the
    order met (cause ``GRAZING`` where min delta/b is continuous across the bisected bracket,
    ``JUMP`` where it is not, ``_refine``).  The sweep ends where ``stop(omega_h, state)``
    first returns something, or before a value where the response diverges (there is no
    state to go on from: ``failed_at``)."""
    mins, states = [], []
    y = y0
    stopped = failed_at = None
    for k, w in enumerate(order):
        m, y_new = ev(w, y)
        if y_new is None or not np.isfinite(m):
            failed_at, order = float(w), order[:k]
            break
        y = y_new
        mins.append(m)
        states.append(y)
        if stop is not None and k > 0:
            stopped = stop(float(w), y)
            if stopped is not None:
                order = order[:k + 1]
                break
    mins = np.array(mins)
    if not len(order):
        return SweepRun(mins, dict.fromkeys(kinds, False), {k: [] for k in kinds}, stopped,
                        failed_at)
    start_in, changes = {}, {}
    for kind in kinds:
        inside = hits(kind, mins)
        start_in[kind] = bool(inside[0])
        changes[kind] = []
        for i in range(1, len(order)):
            if inside[i] == inside[i - 1]:
                continue
            before = (order[i - 2], mins[i - 2]) if i >= 2 else None
            near, far, m_near, m_far, y_near, jump = _refine(
                ev, kind, order[i - 1], order[i], states[i - 1], mins[i - 1], mins[i], tol,
                before)
            near, far = float(near), float(far)
            w = 0.5 * (near + far)
            half = 0.5 * abs(far - near)
            bias = max(JUMP_BIAS * tol, JUMP_FLOOR) if jump else \
                max(GRAZING_BIAS * tol, GRAZING_FLOOR)
            end = BandEnd(w, JUMP if jump else GRAZING, half + bias,
                          rpm=None if rpm_per is None else w * rpm_per,
                          bracket=(min(near, far), max(near, far)))
            if classify_sides:
                end.motion_before, end.motion_after = _sides(ev, near, far, y_near)
            if jump:
                motion = f"{end.motion_after} response" if end.motion_after else "response"
                end.onto = f"{motion} with min delta/b {m_far:.3g}"
                end.min_delta_before, end.min_delta_after = float(m_near), float(m_far)
            changes[kind].append(end)
    return SweepRun(mins, start_in, changes, stopped, failed_at)


def range_end(w: float, rpm_per) -> BandEnd:
    """A band end at the end of the searched range."""
    return BandEnd(float(w), RANGE_END, 0.0, rpm=None if rpm_per is None else w * rpm_per)


def find_limits(model: str = "bending-torsion", params=None, values=None,
                omega_range=(0.05, 1.5), tol: float = 1e-3, coarse_step: float = 0.02,
                transient: int = 40, record: int = 20, steps_per_mesh=None,
                classify_sides: bool = True, settle: bool = True) -> LimitResult:
    """Every band of both regimes seen by the up and the down sweep, and the headline
    reverse-contact limit and separation onset from them (see the module docstring); each
    trial's transient ends when the response has settled (``settle``, ``transient`` its
    maximum: ``cfdyn.analysis.settling``)."""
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
    ev = SweepEvaluator(model, params, transient, record, steps_per_mesh, settle)
    n = max(3, int(np.ceil((b - a) / coarse_step)) + 1)
    grid = np.linspace(a, b, n)
    first = ev.system(grid[0])
    # every trial integrates transient + record forcing periods: the grid twice, then about
    # log2(step / tol) bisections for each change of regime (four on a gear like the paper's)
    trials = 2 * n + 4 * max(1, int(np.ceil(np.log2(max(coarse_step / tol, 2.0)))))
    validate.work(trials * (transient + record) * first.steps_per_period,
                  f"the limit search ({trials} trials of {transient} + {record} forcing periods)")
    rpm_per = None if first.scales is None else first.scales.rpm_per_omega_h
    res = LimitResult(model, (a, b), tol, rpm_per_omega_h=rpm_per)
    res.sweep_omega_h = [float(x) for x in grid]
    bands = []
    for direction in ("up", "down"):
        order = grid if direction == "up" else grid[::-1]
        run = sweep_changes(ev, order, None, tol=tol, rpm_per=rpm_per,
                            classify_sides=classify_sides)
        mins = np.full(order.size, np.nan)
        mins[:run.mins.size] = run.mins
        if direction == "up":
            res.sweep_min_delta_up = [float(x) for x in mins]
        else:
            res.sweep_min_delta_down = [float(x) for x in mins[::-1]]
        last = range_end(order[-1], rpm_per)
        if run.failed_at is not None:
            res.messages.append(f"sweep {direction}: the response diverged at omega_h = "
                                f"{run.failed_at:.6g}; not followed further")
            last = BandEnd(run.failed_at, NOT_FOLLOWED, float("nan"))
        for kind in (SEPARATION, DOUBLE):
            bands += band_list(kind, direction, run.changes[kind], run.start_in[kind],
                               range_end(order[0], rpm_per), last)
    res.set_bands(bands)
    res.messages += edge_messages(res.bands)
    if not any(b.kind == DOUBLE for b in res.bands):
        res.messages.append(f"no reverse contact (double-sided impact) for omega_h in "
                            f"[{a:g}, {b:g}]")
    return res


SIDE_TRANSIENT = 200  # forcing periods settled before the motion at a bracket end is
# classified: next to a fold the orbit is barely stable and the sweep's own transient leaves it
# unsettled (classified "period-3" at 0.7363 on the issue-23 sdof case with 40)


def _sides(ev, near, far, y_near):
    """The motion on each side of a bisected bracket, classified as the sweep meets it: from
    the state the sweep has at the near end (``y_near``), at ``near`` and at ``far``."""
    from .classify import classify

    return tuple(classify(ev.system(w), transient=max(ev.transient, SIDE_TRANSIENT),
                          periods=max(ev.record, 40), lyapunov=False, y0=y_near).label
                 for w in (near, far))
