"""Every attractor reached from a set of starts at one speed, with its basin fraction
(``cfdyn attractors``, docs/attractors.md).

Each start is followed on the stroboscopic map P (one forcing period, the model's RK4 driver
through ``orbits.runs``) until one of:

1. **early stop**: its point lands within ``match_tol`` (times the problem's scale) of a point
   of a known attractor's section set: it is in that attractor's basin (a stable attractor
   attracts its neighbourhood; the suite checks the rule against a fixed long transient);
2. **recurrence**: its last points repeat with a period n <= ``max_period`` (the
   classification's own repeat test, ``classify.repeat_period``): the orbit is polished by
   shooting (``orbits.shooting``) and, stable, becomes a new attractor (its n section points,
   its multipliers and its contact regime);
3. ``max_periods`` forcing periods without either: the motion there is classified by the one
   policy (``analysis.classify``): quasi-periodic or chaotic, a new attractor whose section set
   is its last ``CLOUD`` points; anything else is counted as not settled.

A start whose response diverges is counted apart.  Basin fractions are counts over all starts,
their standard error the binomial ``sqrt(p (1 - p) / N)`` (a Sobol sample is at least as good
as independent draws for a fraction that is a smooth integral; for fractal basin boundaries it
is the honest figure).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..analysis.classify import classify_record, repeat_period
from ..analysis.contact import regime_of_min
from ..errors import CfdynError
from ..orbits.runs import run_orbit
from ..orbits.shooting import least_period, periodic_orbit
from ..response import simulate, stride_for

MATCH_TOL = 1e-2  # a start is in a known attractor's basin once this close to its sections
REPEAT_TOL = 1e-7  # section repeat (relative to the size), before the orbit is polished
MIN_PERIODS = 8  # forcing periods before the recurrence test is tried
CLOUD = 200  # section points kept of a non-periodic attractor (its matching set)
SHOWN = 20  # forcing periods of it drawn in its phase diagram
SAMPLES_PER_MESH = 32  # samples of its record, as cfdyn classify takes them
DIVERGED, UNSETTLED = -1, -2


@dataclass
class Attractor:
    """One attractor at the speed searched.

    Attributes:
        label: ``period-n``, ``quasi-periodic`` or ``chaotic`` (the classification's).
        period: n for a periodic attractor, None otherwise.
        regime: contact regime (no impact, single-sided impact, double-sided impact).
        state: a representative state at tau = 0 (dimensionless).
        sections: ``(m, N)`` its stroboscopic points (the n of an orbit, the last CLOUD of a
            non-periodic attractor): the set a start is matched against.
        min_delta: smallest delta/b over it (the orbit's exact extent; over the cloud's
            record otherwise).
        max_delta: largest delta/b over it.
        multipliers: Floquet multipliers of a periodic attractor (None otherwise).
        curve: ``(2, k)`` delta/b and d(delta/b)/dtau over the orbit (one period of it) or
            over 20 forcing periods of a non-periodic attractor, for its phase diagram.
        count: starts that reached it.
        fraction: its basin fraction, ``count / starts``.
        stderr: the fraction's standard error, ``sqrt(f (1 - f) / starts)``.
    """

    label: str
    period: int | None
    regime: str | None
    state: np.ndarray
    sections: np.ndarray
    min_delta: float
    max_delta: float
    multipliers: np.ndarray | None = None
    curve: np.ndarray | None = None
    count: int = 0
    fraction: float = 0.0
    stderr: float = 0.0

    def as_dict(self) -> dict:
        from ..orbits.floquet import as_records

        return {"label": self.label, "period": self.period, "regime": self.regime,
                "state": [float(x) for x in self.state], "min_delta_over_b": self.min_delta,
                "max_delta_over_b": self.max_delta, "count": self.count,
                "fraction": self.fraction, "stderr": self.stderr,
                "multipliers": None if self.multipliers is None else
                as_records(self.multipliers)}


@dataclass
class Attractors:
    """What a search at one speed found: the attractors (by decreasing basin fraction), the
    starts and which attractor each reached (its index; ``DIVERGED``, ``UNSETTLED``), the
    counts of both, and the forcing periods each start took."""

    model: str
    omega_h: float
    state_names: tuple
    attractors: list[Attractor]
    starts: np.ndarray
    assignment: np.ndarray
    periods: np.ndarray
    diverged: int = 0
    unsettled: int = 0
    grid: tuple | None = None  # (axes names, x1, x2) for a grid of starts
    settings: dict = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.attractors)

    def as_dict(self) -> dict:
        return {"model": self.model, "omega_h": self.omega_h, "starts": len(self.starts),
                "diverged": self.diverged, "not_settled": self.unsettled,
                "attractors": [a.as_dict() for a in self.attractors],
                "forcing_periods_mean": float(np.mean(self.periods)) if len(self.periods)
                else 0.0, "settings": self.settings}

    def to_xarray(self):
        """The starts, their attractor and periods over ``start``, and the attractors over
        ``attractor`` (label, period, regime, fraction, its error, state), as an
        ``xarray.Dataset`` with CF long names."""
        import xarray as xr

        k = len(self.attractors)
        data = {
            "start_state": (("start", "state_variable"), self.starts,
                            {"long_name": "initial state at tau = 0 (dimensionless)",
                             "units": "1"}),
            "attractor_of_start": ("start", self.assignment,
                                   {"long_name": "index of the attractor reached (-1 "
                                    "diverged, -2 not settled)"}),
            "forcing_periods": ("start", self.periods,
                                {"long_name": "forcing periods integrated", "units": "1"}),
            "label": ("attractor", np.array([a.label for a in self.attractors], str),
                      {"long_name": "motion type of the attractor"}),
            "period": ("attractor", np.array([a.period or 0 for a in self.attractors]),
                       {"long_name": "period in forcing periods (0: not periodic)",
                        "units": "1"}),
            "regime": ("attractor", np.array([a.regime or "" for a in self.attractors], str),
                       {"long_name": "contact regime of the attractor"}),
            "fraction": ("attractor", np.array([a.fraction for a in self.attractors]),
                         {"long_name": "basin fraction (share of the starts)", "units": "1"}),
            "fraction_stderr": ("attractor", np.array([a.stderr for a in self.attractors]),
                                {"long_name": "standard error of the basin fraction",
                                 "units": "1"}),
            "state": (("attractor", "state_variable"),
                      np.array([a.state for a in self.attractors]).reshape(
                          k, len(self.state_names)),
                      {"long_name": "a state on the attractor at tau = 0", "units": "1"}),
        }
        coords = {"state_variable": ("state_variable", list(self.state_names))}
        return xr.Dataset(data, coords=coords,
                          attrs={"model": self.model, "omega_h": self.omega_h,
                                 "diverged": self.diverged, "not_settled": self.unsettled})


def find_attractors(system, starts: np.ndarray, max_periods: int = 400,
                    max_period: int = 8, match_tol: float = MATCH_TOL,
                    early_stop: bool = True) -> Attractors:
    """Follow every start (see the module docstring); ``early_stop=False`` runs each start
    ``max_periods`` before it is matched (the reference the early stop is checked against)."""
    scale = system.scale
    known: list[Attractor] = []
    assignment = np.full(len(starts), UNSETTLED, dtype=np.int64)
    periods = np.zeros(len(starts), dtype=np.int64)
    for j, y0 in enumerate(starts):
        assignment[j], periods[j] = _follow(system, np.array(y0, float), known, max_periods,
                                            max_period, match_tol * scale, early_stop)
    order = sorted(range(len(known)), key=lambda i: -np.count_nonzero(assignment == i))
    remap = {old: new for new, old in enumerate(order)}
    assignment = np.array([remap.get(a, a) for a in assignment], dtype=np.int64)
    atts = [known[i] for i in order]
    n = len(starts)
    for i, a in enumerate(atts):
        a.count = int(np.count_nonzero(assignment == i))
        a.fraction = a.count / n if n else 0.0
        a.stderr = float(np.sqrt(a.fraction * (1.0 - a.fraction) / n)) if n else 0.0
    return Attractors(system.model.name, float(system.omega_h), tuple(system.state_names),
                      atts, np.asarray(starts, float), assignment, periods,
                      diverged=int(np.count_nonzero(assignment == DIVERGED)),
                      unsettled=int(np.count_nonzero(assignment == UNSETTLED)),
                      settings={"max_periods": max_periods, "max_period": max_period,
                                "match_tol": match_tol, "early_stop": early_stop})


def _matching(y, known, tol):
    for i, a in enumerate(known):
        if np.min(np.max(np.abs(a.sections - y), axis=1)) < tol:
            return i
    return None


def _follow(system, y, known, max_periods, max_period, tol, early_stop):
    """``(attractor index or DIVERGED / UNSETTLED, forcing periods)`` of one start; a new
    attractor is appended to ``known``."""
    history = []
    for k in range(1, max_periods + 1):
        try:
            y = run_orbit(system, y, 1).end
        except CfdynError:
            return DIVERGED, k
        history.append(y)
        if early_stop or k == max_periods:
            hit = _matching(y, known, tol)
            if hit is not None:
                return hit, k
        if k >= MIN_PERIODS and k % max_period == 0:
            pts = np.array(history[-4 * max_period:])
            n = repeat_period(pts, max_period, REPEAT_TOL, size=np.full(y.size, system.scale))
            if n is not None:
                found = _periodic(system, y, n)
                if found is not None:
                    hit = _matching(found.state, known, tol)
                    if hit is None:
                        known.append(found)
                        hit = len(known) - 1
                    return hit, k
    return _not_periodic(system, y, known, tol), max_periods


def _periodic(system, y, n) -> Attractor | None:
    """The period-n orbit through ``y`` polished by shooting, if it closes and is stable."""
    try:
        o = least_period(periodic_orbit(system, period=n, y0=y, tol=1e-10, max_iter=12))
    except CfdynError:
        return None
    if not o.stable:
        return None
    n = o.period
    pts = [o.state]
    for _ in range(n - 1):
        pts.append(run_orbit(system, pts[-1], 1).end)
    rec = simulate(system, transient=0, periods=n, y0=o.state)
    return Attractor(f"period-{n}", n, o.regime, o.state.copy(), np.array(pts), o.min_delta,
                     o.max_delta, o.multipliers,
                     np.vstack([rec.delta, rec.ddelta])[:, [*range(rec.delta.size), 0]])


def _not_periodic(system, y, known, tol) -> int:
    """A start that did not repeat: matched to a known attractor, or classified (a
    quasi-periodic or chaotic attractor is new; anything else is not settled)."""
    hit = _matching(y, known, tol)
    if hit is not None:
        return hit
    rec = simulate(system, transient=0, periods=CLOUD, y0=y,
                   stride=stride_for(system, SAMPLES_PER_MESH))
    c = classify_record(rec)  # the one policy, on the one record
    if c.label not in ("quasi-periodic", "chaotic"):
        return UNSETTLED
    per = rec.samples_per_period
    shown = slice(rec.delta.size - SHOWN * per, None)
    lo = float(c.contact.get("min_delta", np.nan)) if c.contact else np.nan
    hi = float(c.contact.get("max_delta", np.nan)) if c.contact else np.nan
    known.append(Attractor(c.label, None, regime_of_min(lo) if np.isfinite(lo) else None,
                           rec.final_state.copy(), np.asarray(rec.states)[::per], lo,
                           hi, curve=np.vstack([rec.delta[shown], rec.ddelta[shown]])))
    return len(known) - 1


__all__ = ["DIVERGED", "UNSETTLED", "Attractor", "Attractors", "find_attractors"]
