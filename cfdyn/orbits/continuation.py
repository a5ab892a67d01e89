"""Pseudo-arclength continuation of periodic orbits in a parameter, with stability from the
Floquet multipliers and folds located on the branch.

Unknowns ``u = (y, q)``: the state on the orbit at ``tau = 0`` and the parameter scaled by the
width of the range, ``q = p / |stop - start|`` (so that a step mixes state and parameter in
comparable units).  Each point solves (Keller's pseudo-arclength method; see also Allgower &
Georg, *Numerical Continuation Methods*, ch. 2)::

    G(y, q) = P^n_q(y) - y = 0          the period-n orbit
    t . (u - u_prev) - ds = 0           a step ds along the tangent t

by Newton with the Jacobian ``[[M - I, dG/dq], [t]]``: ``M`` the monodromy matrix from the
variational equations, ``dG/dq`` by central differences of the map in the parameter (two
integrations of the state alone).  The tangent is the null vector of ``[M - I, dG/dq]``,
oriented along the previous one, so the branch goes around folds.

Step control: a step that converges in at most 3 iterations lengthens the next by 1.5 (up to
``ds_max``); one that needs more than 6, fails or diverges is halved and retried, down to
``ds_min``, where the branch stops with the reason.  The time step is fixed along the branch
(the default for the smallest omega_h of the range when omega_h is the parameter): the discrete
map must not change its grid between neighbouring points.

Special points, detected by a sign change between neighbouring points of a test function and
located by the secant method on the branch (each trial a corrected point) to ``loc_tol`` in
the parameter:

* fold (saddle-node): a multiplier through +1: the parameter component of the tangent changes
  sign (the branch turns back);
* period doubling: a multiplier through -1: ``det(M + I)`` changes sign;
* Neimark-Sacker: a complex pair through the unit circle: ``prod_{i<j} (mu_i mu_j - 1)``
  changes sign while the pair nearest the circle is complex.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .. import validate
from ..errors import CfdynError, ParameterError, RunFailed
from ..integrate.rk4 import STATUS_OK
from ..models import require
from ..models.base import default_steps_per_mesh
from .shooting import _extent, monodromy, periodic_orbit, stroboscopic_map

FOLD, PERIOD_DOUBLING, NEIMARK_SACKER = "fold", "period-doubling", "neimark-sacker"


@dataclass
class SpecialPoint:
    kind: str
    parameter: float
    multipliers: np.ndarray
    state: np.ndarray

    def as_dict(self) -> dict:
        return {"type": self.kind, "parameter": self.parameter,
                "multipliers": [{"re": float(m.real), "im": float(m.imag)}
                                for m in self.multipliers]}


@dataclass
class Branch:
    """A continued branch of period-n orbits: per point the parameter, a state on the orbit,
    the Floquet multipliers, stability, the extent of delta/b and the contact regime; the
    special points located on it; and why it stopped."""

    model: str
    parameter_name: str
    period: int
    parameter: list[float] = field(default_factory=list)
    states: list[np.ndarray] = field(default_factory=list)
    multipliers: list[np.ndarray] = field(default_factory=list)
    min_delta: list[float] = field(default_factory=list)
    max_delta: list[float] = field(default_factory=list)
    regime: list[str | None] = field(default_factory=list)
    special: list[SpecialPoint] = field(default_factory=list)
    stop_reason: str = ""
    forcing_periods: int = 0

    @property
    def stable(self) -> np.ndarray:
        return np.array([np.max(np.abs(m)) < 1.0 for m in self.multipliers], dtype=bool)

    def __len__(self) -> int:
        return len(self.parameter)

    def as_dict(self) -> dict:
        return {
            "model": self.model, "parameter_name": self.parameter_name, "period": self.period,
            "points": [{"parameter": p, "stable": bool(np.max(np.abs(mu)) < 1.0),
                        "multipliers": [{"re": float(m.real), "im": float(m.imag)} for m in mu],
                        "min_delta_over_b": lo, "max_delta_over_b": hi, "contact_regime": rg}
                       for p, mu, lo, hi, rg in zip(self.parameter, self.multipliers,
                                                    self.min_delta, self.max_delta,
                                                    self.regime, strict=True)],
            "special_points": [s.as_dict() for s in self.special],
            "stop_reason": self.stop_reason, "forcing_periods_integrated": self.forcing_periods,
        }


class _Problem:
    """The system at any parameter value (rebuilt per value; the step is fixed)."""

    def __init__(self, instance, name, omega_h, steps_per_mesh, width, period):
        self.instance, self.name, self.omega_h = instance, name, omega_h
        self.steps, self.width, self.period = steps_per_mesh, width, period
        self.cost = 0

    def system(self, q):
        p = q * self.width
        if self.name == "omega_h":
            return self.instance.at(p, self.steps)
        return self.instance.with_values(**{self.name: p}).at(self.omega_h, self.steps)

    def residual(self, y, q):
        s = self.system(q)
        yT, M, status = monodromy(s, y, self.period)
        self.cost += self.period
        if status != STATUS_OK:
            raise RunFailed("the orbit diverged")
        return yT - y, M, s

    def _map(self, y, q):
        s = self.system(q)
        yT, status = stroboscopic_map(s, y, self.period)
        self.cost += self.period
        if status != STATUS_OK:
            raise RunFailed("the orbit diverged")
        return yT - y

    def dG_dq(self, y, q):
        """Central differences in q; one-sided where q sits on a bound of the parameter (a
        value on the other side is refused by its range, e_r = 0 say)."""
        h = 1e-6 * max(1.0, abs(q))
        try:
            up = self._map(y, q + h)
        except ParameterError:
            return (self._map(y, q) - self._map(y, q - h)) / h
        try:
            down = self._map(y, q - h)
        except ParameterError:
            return (up - self._map(y, q)) / h
        return (up - down) / (2.0 * h)


def _tangent(A, previous):
    """Unit null vector of the N x (N+1) matrix A, oriented along ``previous``."""
    _, _, vt = np.linalg.svd(A)
    t = vt[-1]
    if previous is not None and np.dot(t, previous) < 0:
        t = -t
    return t / np.linalg.norm(t)


def _correct(prob, u_pred, t, u_prev, ds, tol, max_iter=8):
    """Newton on the orbit and the arclength condition from the predicted point."""
    u = u_pred.copy()
    n = u.size - 1
    for it in range(max_iter + 1):
        try:
            r, M, s = prob.residual(u[:n], u[n])
        except CfdynError:  # diverged, or a parameter outside its range: a failed step
            break
        if np.max(np.abs(r)) <= tol * s.scale and abs(float(np.dot(t, u - u_prev) - ds)) <= tol:
            return u, M, s, it
        try:
            Gq = prob.dG_dq(u[:n], u[n])
        except CfdynError:
            break
        arc = float(np.dot(t, u - u_prev) - ds)
        if it == max_iter:
            break
        J = np.zeros((n + 1, n + 1))
        J[:n, :n] = M - np.eye(n)
        J[:n, n] = Gq
        J[n] = t
        try:
            du = np.linalg.solve(J, -np.concatenate([r, [arc]]))
        except np.linalg.LinAlgError:
            break
        if not np.all(np.isfinite(du)) or np.max(np.abs(du)) > 10.0 * max(ds, 1e-3):
            break  # Newton left the neighbourhood of the predicted point
        u = u + du
    return None, None, None, max_iter


def _test_functions(M, t_q):
    mu = np.linalg.eigvals(M)
    n = mu.size
    pd = float(np.real(np.prod(mu + 1.0)))
    ns = 1.0
    for i in range(n):
        for j in range(i + 1, n):
            ns *= float(np.real(mu[i] * mu[j] - 1.0))
    near = mu[np.argmin(np.abs(np.abs(mu) - 1.0))]
    return {FOLD: t_q, PERIOD_DOUBLING: pd, NEIMARK_SACKER: ns}, mu, abs(near.imag) > 1e-9


def continuation(instance, parameter: str, start: float, stop: float, omega_h=None,
                 period: int = 1, y0=None, ds: float | None = None, ds_min: float = 1e-5,
                 ds_max: float | None = None, max_points: int = 2000, tol: float = 1e-10,
                 loc_tol: float = 1e-8, settle: int = 200, steps_per_mesh: int | None = None
                 ) -> Branch:
    """Continue the period-``period`` orbit from ``parameter = start`` towards ``stop``
    (either direction), around folds, labelling each point stable or unstable and locating
    folds, period doublings and Neimark-Sacker points.  Always returns the branch computed so
    far, with ``stop_reason``."""
    model = instance.model
    require(model, "forced", "continuation of periodic orbits")
    start = validate.number("--start", start)
    stop = validate.number("--stop", stop)
    if start == stop:
        raise ParameterError(f"option '--start' = {start:g} equals '--stop': the range is empty")
    period = validate.integer("--period", period, 1, 1000, "forcing periods")
    max_points = validate.integer("--max-points", max_points, 2, 100_000)
    tol = validate.number("--tol", tol, 1e-14, 1e-2)
    loc_tol = validate.number("loc_tol", loc_tol, 1e-14, 1e-2)
    if parameter != "omega_h":
        from ..params import specs

        sp = specs(model.params_class)
        if parameter not in sp or sp[parameter].kind is not float:
            from ..params import unknown_name_error

            numeric = [k for k, v in sp.items() if v.kind is float]
            raise unknown_name_error(parameter, ["omega_h", *numeric], what="parameter")
    width = abs(stop - start)
    if parameter == "omega_h":
        steps = steps_per_mesh or default_steps_per_mesh(min(start, stop))
    else:
        steps = steps_per_mesh
    prob = _Problem(instance, parameter, omega_h, steps, width, period)
    direction = 1.0 if stop > start else -1.0
    q0, q_stop = start / width, stop / width
    ds_max = ds_max or 0.05
    ds = ds or 0.01
    branch = Branch(model.name, parameter, period)
    try:
        orbit = periodic_orbit(prob.system(q0), period=period, y0=y0, tol=tol, settle=settle)
    except CfdynError as exc:
        branch.stop_reason = f"no orbit at the start: {exc}"
        return branch
    prob.cost += orbit.forcing_periods
    n = orbit.state.size
    u = np.concatenate([orbit.state, [q0]])
    M = orbit.monodromy

    def record(u, mu, s):
        lo, hi, regime = _extent(s, u[:n], period)
        prob.cost += period
        branch.parameter.append(float(u[n] * width))
        branch.states.append(u[:n].copy())
        branch.multipliers.append(mu[np.argsort(-np.abs(mu))])
        branch.min_delta.append(lo)
        branch.max_delta.append(hi)
        branch.regime.append(regime)

    record(u, orbit.multipliers, orbit.system)
    try:
        Gq = prob.dG_dq(u[:n], u[n])
    except CfdynError as exc:
        branch.stop_reason = f"no tangent at the start: {exc}"
        branch.forcing_periods = prob.cost
        return branch
    t = _tangent(np.hstack([M - np.eye(n), Gq[:, None]]), None)
    if t[n] * direction < 0:
        t = -t
    tests, _, _ = _test_functions(M, t[n])
    while True:
        if len(branch) >= max_points:
            branch.stop_reason = f"reached {max_points} points"
            break
        u_new = None
        while ds >= ds_min:
            try:
                u_new, M_new, s_new, iters = _correct(prob, u + ds * t, t, u, ds, tol)
            except RunFailed:
                u_new = None
            if u_new is not None:
                break
            ds *= 0.5
        if u_new is None:
            p = u[n] * width
            branch.stop_reason = (f"Newton failed below the minimum step ({ds_min:g}) at "
                                  f"{parameter} = {p:.8g}")
            break
        try:
            Gq = prob.dG_dq(u_new[:n], u_new[n])
        except CfdynError as exc:
            where = f"{parameter} = {u_new[n] * width:.8g}"
            branch.stop_reason = f"the orbit diverged at {where}: {exc}"
            break
        t_new = _tangent(np.hstack([M_new - np.eye(n), Gq[:, None]]), t)
        tests_new, mu_new, complex_pair = _test_functions(M_new, t_new[n])
        for kind in (FOLD, PERIOD_DOUBLING, NEIMARK_SACKER):
            if tests[kind] * tests_new[kind] < 0 and (kind != NEIMARK_SACKER or complex_pair):
                sp = _locate(prob, kind, u, t, u_new, ds, tol, loc_tol, width)
                lo_p, hi_p = sorted((start, stop))
                if sp is not None and lo_p <= sp.parameter <= hi_p:
                    branch.special.append(sp)
        if (u_new[n] - q_stop) * direction > 0:
            _finish_at_stop(prob, branch, u, u_new, q_stop, tol, record)
            branch.stop_reason = f"reached the end of the range ({parameter} = {stop:g})"
            break
        if (u_new[n] - q0) * direction < 0 and (u[n] - q0) * direction >= 0:
            record(u_new, mu_new, s_new)
            branch.stop_reason = (f"the branch turned back out of the range at its start "
                                  f"({parameter} = {start:g}), after a fold")
            break
        record(u_new, mu_new, s_new)
        u, t, tests = u_new, t_new, tests_new
        ds = min(ds_max, ds * 1.5) if iters <= 3 else (ds * 0.5 if iters > 6 else ds)
    branch.forcing_periods = prob.cost
    return branch


def _finish_at_stop(prob, branch, u, u_new, q_stop, tol, record):
    """The last point exactly at the end of the range (Newton at fixed parameter)."""
    n = u.size - 1
    w = (q_stop - u[n]) / (u_new[n] - u[n])
    y = u[:n] + w * (u_new[:n] - u[:n])
    s = prob.system(q_stop)
    try:
        orbit = periodic_orbit(s, period=prob.period, y0=y, tol=tol)
    except CfdynError:
        return
    prob.cost += orbit.forcing_periods
    record(np.concatenate([orbit.state, [q_stop]]), orbit.multipliers, s)


def _locate(prob, kind, u0, t0, u1, ds1, tol, loc_tol, width):
    """Secant on the arclength between two points whose test functions differ in sign."""
    n = u0.size - 1

    def value(sigma):
        u, M, _, _ = _correct(prob, u0 + sigma * t0, t0, u0, sigma, tol)
        if u is None:
            return None, None, None
        try:
            Gq = prob.dG_dq(u[:n], u[n])
        except CfdynError:
            return None, None, None
        tt = _tangent(np.hstack([M - np.eye(n), Gq[:, None]]), t0)
        tests, mu, _ = _test_functions(M, tt[n])
        return tests[kind], u, mu

    a, b = 0.0, ds1
    fa, _, _ = value(a)
    fb, ub, mub = value(b)
    if fa is None or fb is None:
        return None
    u, mu = ub, mub
    for _ in range(60):
        c = b - fb * (b - a) / (fb - fa) if fb != fa else 0.5 * (a + b)
        if not min(a, b) < c < max(a, b):
            c = 0.5 * (a + b)
        fc, uc, muc = value(c)
        if fc is None:
            return None
        u, mu = uc, muc
        if fc * fa < 0:
            b, fb = c, fc
        else:
            a, fa = c, fc
        if abs(b - a) * width * abs(t0[n]) < loc_tol or fc == 0.0 or \
                abs(b - a) < 1e-14:
            break
    return SpecialPoint(kind, float(u[n] * width), mu[np.argsort(-np.abs(mu))], u[:n].copy())


__all__ = ["FOLD", "NEIMARK_SACKER", "PERIOD_DOUBLING", "Branch", "SpecialPoint",
           "continuation"]
