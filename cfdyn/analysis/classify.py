"""Motion classification of a steady response, with the evidence that decides it.

This module is the one classification policy: ``cfdyn classify``, the Python API and every
campaign point call ``motion_evidence`` with the thresholds of ``Policy``.

Labels: ``fixed point`` (over the last forcing period of the record the state moves by less
than ``Policy.rest`` times the problem's scale: a response that came to rest at an
equilibrium, as the damped Mathieu oscillator outside its tongues, however long its decay
lasted within the record), ``period-n`` (the stroboscopic section at the forcing period
repeats after n forcing periods, n <= max_period), ``quasi-periodic``, ``chaotic``,
``diverged``, ``period>N`` for a response that contracts (negative largest exponent) without
repeating within ``max_period``, and ``aperiodic`` when it does not repeat and neither an
exponent nor a 0-1 test (at least 100 section samples) is available to tell quasi-periodic
from chaotic.

Evidence, each an independent indicator:

* ``n``: the smallest n with ``max_i |P_{i+n} - P_i| <= tol * size`` over the stroboscopic points
  P (all states), ``size`` the extent of the attractor in each state;
* ``lambda_1``: the largest Lyapunov exponent (variational equations), per forcing period;
* ``K``: the 0-1 test on the stroboscopic delta/b samples (at least 100 of them);
* ``off_grid_lines``: spectral lines of delta/b (rectangular window over whole periods) that are
  not harmonics of the forcing frequency over n: zero for a period-n response.

Decision: a repeating section wins (``period-n``).  Otherwise ``lambda_1 T > +thr`` means
``chaotic`` and ``|lambda_1 T| <= thr`` means ``quasi-periodic``, where ``thr`` is the larger of
0.01 and three times the exponent's convergence estimate.  Confidence is ``high`` when every
indicator agrees (K > 0.5 for chaos, K < 0.5 otherwise; no off-grid lines for period-n) and
``low`` when one disagrees, which is then named.
"""

from __future__ import annotations

import numbers
from dataclasses import asdict, dataclass, field

import numpy as np

from ..errors import IntegrationError
from ..models.base import System
from ..response import simulate, stride_for
from .contact import contact_regime
from .lyapunov import lyapunov_spectrum
from .spectrum import amplitude_spectrum
from .zero_one import zero_one_test

DEFAULT_TOL = 1e-5
DEFAULT_MAX_PERIOD = 32


@dataclass(frozen=True)
class Policy:
    """The thresholds of the classification, shared by every caller."""

    max_period: int = DEFAULT_MAX_PERIOD  # largest n of period-n
    tol: float = DEFAULT_TOL  # section repeat, relative to the attractor size
    zero_one_samples: int = 100  # fewest stroboscopic samples for the 0-1 test
    lyapunov_periods: int = 200  # forcing periods of the exponent (at most the record)
    line_rel: float = 1e-4  # spectral lines counted above this fraction of the largest
    rest: float = 1e-9  # a last period moving less than this x the problem scale is at rest

    def __post_init__(self):
        from ..errors import ParameterError

        mp = self.max_period
        if isinstance(mp, bool) or not isinstance(mp, numbers.Integral) or \
                not 1 <= mp <= 10_000:
            raise ParameterError(f"option 'max_period' = {mp!r} is out of range: allowed is an "
                                 "integer from 1 to 10000 (forcing periods)")
        t = self.tol
        if isinstance(t, bool) or not isinstance(t, numbers.Real) or not 0.0 < t < 1.0:
            raise ParameterError(f"option 'tol' = {t!r} is out of range: allowed is a number "
                                 "with 0 < tol < 1 (relative to the attractor size)")


@dataclass
class MotionEvidence:
    """The label and what decided it (see the module docstring)."""

    label: str
    period: int | None
    zero_one_K: float | None
    off_grid_lines: int
    disagreements: list[str]

    @property
    def confidence(self) -> str:
        return "high" if not self.disagreements else "low"


def motion_evidence(states: np.ndarray, delta: np.ndarray, samples_per_period: int,
                    scale: float, policy: Policy = Policy(), lam: float | None = None,
                    lam_unc: float | None = None, seed: int = 0) -> MotionEvidence:
    """Classify a recorded steady response (the one policy).

    ``states`` (n_samples, n_states) and ``delta`` (n_samples,) sampled ``samples_per_period``
    times a forcing period over whole periods; ``scale`` the problem's natural size (the
    divergence bound over its factor: 1 for a unit gap); ``lam`` the largest exponent per
    forcing period and its uncertainty, if computed.
    """
    strob = states[::samples_per_period]
    periods = delta.size // samples_per_period
    size = np.ptp(states, axis=0)
    last = states[-samples_per_period:]
    if (np.max(np.ptp(last, axis=0)) <= policy.rest * scale and strob.shape[0] >= 2
            and np.max(np.abs(strob[-1] - strob[-2])) <= policy.rest * scale):
        return MotionEvidence("fixed point", 1, None, 0, [])
    n = repeat_period(strob, policy.max_period, policy.tol, size=size)
    K = None
    if strob.shape[0] >= policy.zero_one_samples:
        K = zero_one_test(delta[::samples_per_period], seed=seed)
    off = off_grid_lines(delta, samples_per_period, periods, n, rel=policy.line_rel)
    label, disagree = decide(n, lam, lam_unc, K, off, policy.max_period)
    return MotionEvidence(label, n, K, off, disagree)


@dataclass
class Classification:
    label: str
    confidence: str
    period: int | None
    lyapunov_per_period: float | None
    lyapunov_uncertainty_per_period: float | None
    zero_one_K: float | None
    off_grid_lines: int
    contact: dict
    disagreements: list[str] = field(default_factory=list)
    omega_h: float | None = None
    rpm: float | None = None
    transient_periods: int | None = None  # forcing periods of the transient run

    def as_dict(self) -> dict:
        return asdict(self)


def repeat_period(points: np.ndarray, max_period: int, tol: float,
                  size: np.ndarray | None = None) -> int | None:
    """Smallest n <= max_period with ``P_{i+n} = P_i`` to ``tol`` times the attractor size.

    ``size`` is the extent of the whole orbit in each state (default: of the points); states
    that do not move are compared in absolute terms.
    """
    pts = np.asarray(points, dtype=float)
    size = np.ptp(pts, axis=0) if size is None else np.asarray(size, dtype=float)
    scale = np.where(size > 0, size, 1.0)
    for n in range(1, max_period + 1):
        if pts.shape[0] <= 2 * n:
            break
        diff = np.abs(pts[n:] - pts[:-n]) / scale
        if np.max(diff) <= tol:
            return n
    return None


def section_period(states: np.ndarray, per_period: int, max_period: int,
                   tol: float) -> int | None:
    """The repeat period of a record sampled ``per_period`` times a forcing period
    (``repeat_period`` on its stroboscopic points, each state over its range in the record):
    for callers that need no label, only the period (``settling.record_agrees``)."""
    return repeat_period(states[::per_period], max_period, tol, size=np.ptp(states, axis=0))


def off_grid_lines(delta: np.ndarray, samples_per_period: int, periods: int, n: int | None,
                   rel: float = 1e-4) -> int:
    """Spectral lines above ``rel`` x the largest line that are not on the harmonics of the
    forcing frequency divided by ``n`` (1 if None)."""
    spec = amplitude_spectrum(delta, samples_per_period / 1.0)
    a = spec.amplitude.copy()
    a[0] = 0.0
    top = a.max()
    if top <= 0:
        return 0
    bins = np.arange(a.size)
    per = periods // (n or 1)
    lines = bins[(a > rel * top)]
    if per <= 0:
        return int(lines.size)
    return int(np.sum(lines % per != 0))


def decide(n, lam, lam_unc, K, off, max_period):
    """The label and the list of disagreeing indicators (see the module docstring)."""
    thr = max(0.01, 3.0 * (lam_unc or 0.0))
    disagree = []
    if n is not None:
        label = f"period-{n}"
        if lam is not None and lam > thr:
            disagree.append(f"largest exponent {lam:.3g} per forcing period is positive")
        if K is not None and K > 0.5:
            disagree.append(f"0-1 test K = {K:.2f} suggests chaos")
        if off:
            disagree.append(f"{off} spectral lines off the forcing/{n} grid")
    elif lam is None and K is None:
        label = "aperiodic"  # no repeat, and no exponent or 0-1 test to say which kind
    elif lam is None:
        label = "quasi-periodic" if K < 0.5 else "chaotic"
    elif lam > thr:
        label = "chaotic"
        if K is not None and K < 0.5:
            disagree.append(f"0-1 test K = {K:.2f} suggests regular motion")
    elif lam >= -thr:
        label = "quasi-periodic"
        if K is not None and K > 0.5:
            disagree.append(f"0-1 test K = {K:.2f} suggests chaos")
    else:
        label = f"period>{max_period}"
        disagree.append(f"the section did not repeat within {max_period} forcing periods "
                        f"although the largest exponent is {lam:.3g} per period (long period "
                        "or slow transient)")
    return label, disagree


def classify_record(record, policy: Policy = Policy(), lyapunov: bool = True,
                    seed: int = 0) -> Classification:
    """Classify a recorded response (``cfdyn.simulate``); the largest exponent, when asked,
    is computed over ``min(policy.lyapunov_periods, record periods)`` forcing periods from
    the record's final state."""
    system = record.system
    if not record.ok:
        return Classification("diverged", "high", None, None, None, None, 0,
                              {"error": "the record diverged"}, omega_h=system.omega_h,
                              rpm=system.rpm)
    per_period = record.samples_per_period
    periods = record.delta.size // per_period
    lam = lam_unc = None
    if lyapunov:
        res = lyapunov_spectrum(system, n_exponents=1, transient=0,
                                periods=max(1, min(periods, policy.lyapunov_periods)),
                                y0=record.final_state, seed=seed)
        lam = float(res.per_forcing_period[0])
        lam_unc = float(res.uncertainty[0] * system.forcing_period)
    ev = motion_evidence(record.states, record.delta, per_period, system.scale,
                         policy, lam, lam_unc, seed)
    contact = contact_regime(record.delta).as_dict() if system.has_backlash else {}
    return Classification(
        label=ev.label,
        confidence=ev.confidence,
        period=ev.period,
        lyapunov_per_period=lam,
        lyapunov_uncertainty_per_period=lam_unc,
        zero_one_K=ev.zero_one_K,
        off_grid_lines=ev.off_grid_lines,
        contact=contact,
        disagreements=ev.disagreements,
        omega_h=system.omega_h,
        rpm=system.rpm,
    )


def classify(system: System, transient: int = 200, periods: int = 300,
             max_period: int = DEFAULT_MAX_PERIOD, tol: float = DEFAULT_TOL,
             lyapunov: bool = True, samples_per_mesh: int = 32, seed: int = 0,
             y0=None, settle=None) -> Classification:
    """Classify the steady response of ``system`` after ``transient`` forcing periods
    (``settle``: True or a ``settling.SettleRule``, which ends the transient when the
    response has settled, ``transient`` its maximum; a record that disagrees with it is
    classified after the full transient instead, as the campaign points do)."""
    from .settling import needs_full_transient, rule_for

    settle = rule_for(settle, max_period)
    policy = Policy(max_period=max_period, tol=tol)
    stride = stride_for(system, samples_per_mesh)
    try:
        rec = simulate(system, transient=transient, periods=periods, y0=y0, stride=stride,
                       settle=settle)
        c = classify_record(rec, policy, lyapunov=lyapunov, seed=seed)
        tr = rec.transient
        if settle is not None and needs_full_transient(tr, transient, c.period):
            rec = simulate(system, transient=transient, periods=periods, y0=y0, stride=stride)
            c = classify_record(rec, policy, lyapunov=lyapunov, seed=seed)
            tr = rec.transient
    except IntegrationError as exc:
        return Classification("diverged", "high", None, None, None, None, 0,
                              {"error": str(exc)}, omega_h=system.omega_h, rpm=system.rpm)
    c.transient_periods = tr.periods
    return c
