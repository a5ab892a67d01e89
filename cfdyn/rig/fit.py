"""Fitting the parameters nobody knows well to a rig measurement (issue 26, item 2).

The residuals are the complex order lines of the model's averaged turn less the measured
ones (pinion orders 1 to ``max_order z1``; real and imaginary parts), at every measured
speed, each divided by that speed's noise standard error per part (the spread of the lines
over the averaged turns, pooled over the lines compared), so that the sum of squares is a
chi-square.  Where on the turn the record started is not known: each speed has its own
angle offset ``d`` (in turns; line ``k`` of the model times ``exp(-2 pi i k d)``), fitted
with the parameters from the cross-correlation's best shift.  Complex lines, not
amplitudes: the amplitude of a line near the noise is biased upward by the noise (a Rice
distribution), the complex line is not, and the fitted values would inherit that bias.
``scipy.optimize.least_squares`` (trust region reflective, bounds from the parameters'
admissible ranges) minimises it over the free parameters, each scaled by its starting
value, and the offsets.  The covariance is ``s^2 (J^T J)^-1`` at the
solution with ``J`` the Jacobian of the weighted residuals (finite differences) and ``s^2``
the reduced chi-square where it exceeds 1 (a model that does not fit to the noise widens the
errors instead of hiding it); standard errors are its diagonal's roots, correlations its
normalised entries (the parameters' block; the offsets are nuisance parameters).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from .compare import best_shift, model_turn
from .orders import mean_rpm, one_sided_lines, pinion_turns, turn_average


@dataclass
class Measurement:
    """One speed of a fit: the measured complex order lines 1 .. top, the noise standard
    error of each part, the start of the angle offset (turns)."""

    rpm: float
    lines: np.ndarray
    noise: float
    per_turn: int
    turns: int
    offset: float


@dataclass
class FitResult:
    """What ``fit`` found: the free parameters' ``values``, ``standard_errors`` and
    ``correlation``, the chi-square at the start and at the end, the spectral distances (as
    ``compare`` defines them) per speed before and after, the evaluations and the time."""

    names: list[str]
    start: np.ndarray
    values: np.ndarray
    standard_errors: np.ndarray
    correlation: np.ndarray
    chi2_start: float
    chi2: float
    dof: int
    distance_start: list[float]
    distance: list[float]
    rpm: list[float]
    evaluations: int
    seconds: float
    message: str

    def as_dict(self) -> dict:
        return {"parameters": {n: {"start": float(s), "value": float(v),
                                   "standard_error": float(e)}
                               for n, s, v, e in zip(self.names, self.start, self.values,
                                                     self.standard_errors, strict=True)},
                "correlation": self.correlation.tolist(), "chi2_start": self.chi2_start,
                "chi2": self.chi2, "degrees_of_freedom": self.dof,
                "reduced_chi2": self.chi2 / max(self.dof, 1), "rpm": self.rpm,
                "distance_start": self.distance_start, "distance": self.distance,
                "evaluations": self.evaluations, "seconds": self.seconds,
                "message": self.message}


def measurement(signal, observable: str, channel: str | None, rpm: float | None,
                tach: str | None, instance, max_order: float) -> tuple[Measurement, int]:
    """The measured order lines of one signal at the model's samples a turn (``per_turn``
    from a model turn at that speed), and the highest pinion order compared."""
    from ..quantities import UNITS

    channel = channel or observable
    x = signal.channel(channel)
    if signal.units.get(channel, "1") != UNITS.get(observable, "1"):
        raise ParameterError(f"channel {channel!r} of '{signal.source}' is in "
                             f"[{signal.units.get(channel, '1')}]: the model's {observable} "
                             f"is in [{UNITS.get(observable, '1')}]")
    turns_at = pinion_turns(signal.time, rpm=rpm if tach is None else None,
                            tach=None if tach is None else signal.channel(tach))
    speed = float(rpm) if rpm is not None else mean_rpm(signal.time, turns_at)
    model, _, z1 = model_turn(instance, speed, observable)
    avg = turn_average(signal.time, x, turns_at, model.size)
    top = int(np.floor(max_order * z1 + 1e-9))
    noise = float(np.sqrt(np.mean(avg.line_noise[1: top + 1] ** 2)))
    shift, _ = best_shift(avg.waveform, model)
    return Measurement(speed, avg.lines[1: top + 1], noise, model.size, avg.turns,
                       shift / model.size), top


def fit(signals, instance, free: list[str], rpm=None, observable: str = "ax1",
        channel: str | None = None, tach: str | None = None, max_order: float = 4.0,
        max_evaluations: int = 200) -> FitResult:
    """Least squares of the model's order lines against the measured ones at every signal's
    speed (module docstring) over the parameters ``free``; returns a ``FitResult``.  ``rpm``:
    one speed per signal (None: each from its tachometer)."""
    from scipy.optimize import least_squares

    from ..params import numeric_parameter, specs

    signals = list(signals)
    speeds = list(rpm) if rpm is not None else [None] * len(signals)
    if len(speeds) != len(signals):
        raise ParameterError(f"option '--rpm' gives {len(speeds)} speeds for {len(signals)} "
                             "measured files: give one a file (or --tach)")
    if not free:
        raise ParameterError("option '--free' is empty: name the parameters to fit")
    sp = specs(instance.model.params_class)
    for name in free:
        numeric_parameter(instance.model.params_class, name)
    start = np.array([float(getattr(instance.params, n)) for n in free])
    if np.any(start == 0):
        bad = free[int(np.flatnonzero(start == 0)[0])]
        raise ParameterError(f"parameter {bad!r} starts at 0: a fit scales each free parameter "
                             "by its start; give it a nonzero start with --set")
    lo = np.array([(sp[n].lo if sp[n].lo is not None else -np.inf) for n in free]) / start
    hi = np.array([(sp[n].hi if sp[n].hi is not None else np.inf) for n in free]) / start
    lo, hi = np.minimum(lo, hi), np.maximum(lo, hi)
    meas = [measurement(s, observable, channel, r, tach, instance, max_order)[0]
            for s, r in zip(signals, speeds, strict=True)]
    n_free = len(free)
    lo = np.concatenate([lo, np.full(len(meas), -np.inf)])
    hi = np.concatenate([hi, np.full(len(meas), np.inf)])
    calls = [0]

    def misfit(x):
        """Per speed, the model's lines (offset) less the measured ones (complex)."""
        calls[0] += 1
        inst = instance.with_values(**dict(zip(free, (x[:n_free] * start).tolist(),
                                               strict=True)))
        out = []
        for m, d in zip(meas, x[n_free:], strict=True):
            model, _, _ = model_turn(inst, m.rpm, observable)
            k = np.arange(1, m.lines.size + 1)
            out.append(one_sided_lines(model)[1: m.lines.size + 1]
                       * np.exp(-2j * np.pi * k * d) - m.lines)
        return out

    def residuals(x):
        return np.concatenate([np.concatenate([r.real, r.imag]) / m.noise
                               for r, m in zip(misfit(x), meas, strict=True)])

    def distances(x):
        """Per speed the relative rms misfit of the lines, and the chi-square."""
        out, chi2 = [], 0.0
        for r, m in zip(misfit(x), meas, strict=True):
            out.append(float(np.sqrt(np.sum(np.abs(r) ** 2) / np.sum(np.abs(m.lines) ** 2))))
            chi2 += float(np.sum(np.abs(r) ** 2) / m.noise ** 2)
        return out, chi2

    t0 = time.perf_counter()
    x0 = np.concatenate([np.clip(np.ones(n_free), lo[:n_free], hi[:n_free]),
                         [m.offset for m in meas]])
    d0, chi2_0 = distances(x0)
    res = least_squares(residuals, x0, bounds=(lo, hi), method="trf", diff_step=1e-6,
                        max_nfev=max_evaluations)
    d1, chi2 = distances(res.x)
    dof = res.fun.size - res.x.size
    try:
        cov = np.linalg.inv(res.jac.T @ res.jac)[:n_free, :n_free] * max(1.0, chi2 / dof)
    except np.linalg.LinAlgError:
        cov = np.full((n_free, n_free), np.nan)
    se = np.sqrt(np.abs(np.diag(cov))) * start
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.sqrt(np.outer(np.diag(cov), np.diag(cov)))
    return FitResult(list(free), start, res.x[:n_free] * start, se, corr, chi2_0, chi2, dof,
                     d0, d1, [m.rpm for m in meas], calls[0], time.perf_counter() - t0,
                     res.message)
