"""A transient that ends when the response has settled (the brute-force points' rule).

A brute-force point (a sweep's or a map's point, a chart's limit search by the sweep method,
``simulate``/``classify`` with ``settle``) used to run a fixed transient of T forcing
periods.  Most responses forget their start within a few periods (the paper's gear: largest
Floquet multiplier below 0.06 over its whole speed range), so here T is the *maximum*: the
transient runs in blocks and ends as soon as its stroboscopic section has settled onto a
period-n orbit, n <= ``max_period`` (the largest period the classification reports).

The test, after each block, on the section points P_0 .. P_{m-1} (the state at the start of
every forcing period, newest last), for n = 1, 2, ... while m >= (c + 2) n, c =
``SettleRule.checks``:

    D_j = max_{0 <= i < n} max_s |P_{m-1-jn-i, s} - P_{m-1-(j+1)n-i, s}| / w_s,  j = 0 .. c

(the section's change over the j-th last n periods, every phase of the orbit, each state s
over its extent w_s in the last block: the size the classification's repeat test uses too).
Near a stable period-n orbit the section converges geometrically, D_j ~ q D_{j+1} with q
the modulus of the dominant multiplier of the n-th return map, so that the newest point lies
within the geometric tail

    |P_{m-1} - P_inf| / w <= sum_{l >= 1} D_0 q^l <= D_0 / (1 - q)

of the orbit.  The contraction seen, q = max_{j < c} D_j / D_{j+1} over the last c n-period
steps, need not be the dominant one: a slow mode of small amplitude hides behind fast ones
while they decay.  So the bound is taken at the slowest contraction allowed,
Q = max_contraction^n (0.95 a forcing period), whatever q is:

    q <= Q  and  D_0 / (1 - Q) <= tol,

which holds for every mode whose multiplier is at most 0.95 in modulus a period, seen or not
(a mode slower than that is a bifurcation's neighbourhood: a sweep there needs the whole
transient, and gets it as soon as the slow mode shows in q).  The section also counts as
settled when every D_j <= tol / 1000 (a repeat to rounding, where the ratios are noise).
A response whose last block moves by less than ``rest`` times the problem's scale is at rest
(the classification's fixed point).  An approach slower than ``max_contraction`` per n periods
(next to a bifurcation), a quasi-periodic or a chaotic response never passes, and runs to the
maximum, step for step the run a fixed transient makes (the blocks continue the same step
counter: the same floating-point operations, bit for bit).  The blocks are run by
``cfdyn.response.run_transient``, which asks this rule after each one; a block lasts until
the next check, the periods the best candidate's contraction predicts (at most four
default blocks of about 8 000 steps), so that a point that settles is checked a few times.

``tol`` is 1e-8, a thousandth of the classification's repeat tolerance (1e-5 of the
attractor's size): the record that follows repeats within the classification tolerance from
its first period on, and its section values differ from those after a longer transient by at
most 1e-8 of the attractor's size wherever the dominant multiplier is at most 0.95 a period.
Where the record still disagrees with the period the section settled on (a transient passing
a saddle), the callers run the full transient (``cfdyn.campaign.point``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError

# The default most forcing periods of a sweep's or a map's transient: settled, most points
# end within a few periods, so a long maximum costs only where a response settles slowly (next
# to a bifurcation), and there it decides the label.  Measured on the lightly damped gear of
# docs/campaigns.md ("The default maximum"): 24 of 183 labels at a maximum of 40 periods were
# the transient's, 1 at 400; a chaotic or quasi-periodic point, which never settles, runs all
# of it.  A fixed transient keeps the sweeps' earlier default.
SETTLED_TRANSIENT = 400
FIXED_TRANSIENT = 40
ROUNDING = 1e-3  # D_j below tol times this: a repeat to rounding, settled whatever q says
LOOSE = 1e-2  # a period n is examined only where the newest point repeats to this, relative


@dataclass(frozen=True)
class SettleRule:
    """The thresholds of the settled transient (module docstring)."""

    tol: float = 1e-8  # distance left to the orbit, relative to its extent per state
    max_period: int = 32  # largest n of a period-n orbit (the classification's max_period)
    checks: int = 3  # n-period contractions seen before the geometric tail is trusted
    max_contraction: float = 0.95  # per forcing period: a slower approach is not extrapolated
    rest: float = 1e-9  # the classification's fixed point: motion below this x the scale

    def __post_init__(self):
        import numbers

        def bad(name, allowed):
            raise ParameterError(f"settling rule: '{name}' = {getattr(self, name)!r} is out of "
                                 f"range: allowed is {allowed}")

        def real(v):
            return isinstance(v, numbers.Real) and not isinstance(v, bool) and math.isfinite(v)

        if not (real(self.tol) and 0.0 < self.tol < 1.0):
            bad("tol", "a number with 0 < tol < 1 (relative to the response's extent)")
        for name, lo, hi in (("max_period", 1, 10_000), ("checks", 1, 100)):
            v = getattr(self, name)
            if not (isinstance(v, numbers.Integral) and not isinstance(v, bool) and lo <= v <= hi):
                bad(name, f"an integer from {lo} to {hi}")
        if not (real(self.max_contraction) and 0.0 < self.max_contraction < 1.0):
            bad("max_contraction", "a number with 0 < max_contraction < 1 (per forcing period)")
        if not (real(self.rest) and 0.0 <= self.rest < 1.0):
            bad("rest", "a number with 0 <= rest < 1 (times the problem's scale)")

    def check(self, points: np.ndarray, extent: np.ndarray) -> Check:
        """The test on the section ``points`` (``check_settled``): what
        ``cfdyn.response.run_transient`` asks after each block."""
        return check_settled(points, extent, self)


@dataclass(frozen=True)
class Check:
    """The test on one set of section points: settled (period, q, bound) or not, and how many
    periods more the best candidate predicts (None: no candidate)."""

    settled: bool
    period: int | None = None
    contraction: float = math.nan
    distance: float = math.nan
    periods_needed: int | None = None


def check_settled(points: np.ndarray, extent: np.ndarray, rule: SettleRule) -> Check:
    """The settling test of the module docstring on the section ``points`` (m, n_states),
    newest last, each state over ``extent`` (its range in the last block; 1 where it does not
    move)."""
    pts = np.asarray(points, dtype=float)
    m = pts.shape[0]
    c = rule.checks
    top = min(rule.max_period, m // (c + 2))
    if top < 1:
        return Check(False)
    w = np.where(extent > 0, extent, 1.0)
    newest = pts[-1]
    # one vectorised pass over every n: the newest point against the one n periods before
    loose = np.max(np.abs(newest - pts[m - 1 - np.arange(1, top + 1)]) / w, axis=1)
    best_need = None
    for n in np.flatnonzero(loose <= LOOSE) + 1:
        idx = m - 1 - np.arange(c + 2)[:, None] * n - np.arange(n)[None, :]
        blocks = pts[idx] / w  # (c + 2, n, n_states)
        D = np.max(np.abs(blocks[:-1] - blocks[1:]), axis=(1, 2))  # D_0 .. D_c
        slowest = rule.max_contraction ** n  # the slowest n-period contraction allowed
        bound = float(D[0] / (1.0 - slowest))
        if np.all(D <= rule.tol * ROUNDING):  # a repeat to rounding: the ratios are noise
            return Check(True, int(n), math.nan, bound)
        with np.errstate(divide="ignore", invalid="ignore"):
            q = float(np.max(D[:-1] / D[1:]))
        if not q <= slowest:  # NaN (0/0), or slower than the bound a period
            continue
        if bound <= rule.tol:
            return Check(True, int(n), q, bound)
        if q > 0.0:  # periods until D_0 / (1 - slowest) reaches tol at the rate seen
            need = int(n) * math.ceil(math.log(rule.tol / bound) / math.log(q))
            best_need = need if best_need is None else min(best_need, need)
    return Check(False, periods_needed=best_need)


def rule_for(settle, max_period: int = 32) -> SettleRule | None:
    """The rule an API or CLI ``settle`` option names: None or False (a fixed transient) ->
    None, True -> ``SettleRule(max_period=max_period)``, a ``SettleRule`` as given."""
    if settle is None or settle is False:
        return None
    if settle is True:
        return SettleRule(max_period=max_period)
    if isinstance(settle, SettleRule):
        return settle
    raise ParameterError(f"option 'settle' = {settle!r} is not allowed: allowed is True, False "
                         "or a cfdyn.analysis.settling.SettleRule")


def default_transient(settle) -> int:
    """The default most forcing periods of a sweep's or a map's transient: ``SETTLED_TRANSIENT``
    when it ends where the response has settled (``settle`` true or a rule), else the
    whole ``FIXED_TRANSIENT``."""
    return SETTLED_TRANSIENT if settle else FIXED_TRANSIENT


def needs_full_transient(transient, max_periods: int, period: int | None) -> bool:
    """Whether a point must be computed again with the whole transient: its transient settled
    before ``max_periods`` but its record's ``period`` disagrees (``record_agrees``)."""
    return transient.settled and transient.periods < max_periods and \
        not record_agrees(transient, period)


def record_agrees(transient, period: int | None) -> bool:
    """Whether a record's period (the classification's, None when it did not repeat) is one
    the settled section allows: a divisor of the n it settled on (a period-1 orbit repeats
    after 3 periods too), or 1 (a fixed point) for a response at rest.  A caller whose record
    disagrees runs the full transient instead (module docstring)."""
    if transient.period is None:
        return period == 1
    return period is not None and period > 0 and transient.period % period == 0

