"""Tolerance distributions, quasi-random samples and first-order sensitivity (issue 26).

A tolerance study draws the parameters that vary with manufacture and service (backlash,
error amplitude, damping scale, load) from stated distributions and computes, per sample, a
result such as the reverse-contact limit speed (a campaign over the axis ``sample``,
``campaign/point.py``).  Distributions, written ``name=kind:a:b``:

* ``normal:mean:sd`` (``sd >= 0``), ``uniform:lo:hi`` (``lo <= hi``; ``lo = hi`` fixes the
  value), ``lognormal:median:sigma`` (of the logarithm), ``triangular:lo:mode:hi``.

The points come from a scrambled Sobol sequence (``scipy.stats.qmc.Sobol``, seeded; one
dimension per parameter, in the order given), each coordinate mapped through its
distribution's inverse CDF: quantiles of smooth results converge faster than with plain
random sampling (the suite measures it).  Sample ``i`` of ``N`` is always the same values,
whatever the executor: a point of the campaign recomputes the sequence and takes row ``i``.

First-order sensitivity index of input ``X_i`` on a result ``Y``: ``S_i = Var(E[Y | X_i]) /
Var(Y)`` estimated from the same sample by the correlation ratio over ``B = max(4,
round(sqrt(N)))`` bins of equal count along ``X_i`` (a given-data estimator, as in Plischke,
Borgonovo and Smith 2013).  The bins' means carry ``(B - 1) / N`` of the variance not
explained by ``X_i`` (an upward bias, removed: ``S = (r - c) / (1 - c)`` with ``r`` the raw
ratio and ``c = (B - 1) / N``); what is left is the downward bias of averaging ``E[Y | X_i]``
over each bin, which falls as the bins narrow (measured for ``Y = 2 X_1 + X_2``, standard
normal inputs, exact ``S_1 = 0.8``: 0.73, 0.77, 0.79, 0.79 at N = 64, 256, 1024, 4096).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import ParameterError

KINDS = {"normal": 2, "uniform": 2, "lognormal": 2, "triangular": 3}


@dataclass(frozen=True)
class Distribution:
    """One parameter's tolerance distribution (module docstring)."""

    kind: str
    args: tuple[float, ...]

    def ppf(self, u: np.ndarray) -> np.ndarray:
        """The values at the probabilities ``u`` (the inverse CDF)."""
        from scipy import stats

        a = self.args
        if self.kind == "uniform":
            return a[0] + u * (a[1] - a[0])
        if self.kind == "normal":
            return a[0] + a[1] * stats.norm.ppf(u) if a[1] > 0 else np.full_like(u, a[0])
        if self.kind == "lognormal":
            return a[0] * np.exp(a[1] * stats.norm.ppf(u)) if a[1] > 0 else \
                np.full_like(u, a[0])
        lo, mode, hi = a
        if hi == lo:
            return np.full_like(u, lo)
        return stats.triang.ppf(u, (mode - lo) / (hi - lo), loc=lo, scale=hi - lo)

    def text(self) -> str:
        return ":".join([self.kind, *(repr(float(x)) for x in self.args)])


def parse_distribution(name: str, text: str) -> Distribution:
    """``kind:a:b[:c]`` as a ``Distribution``; a bad one is one line naming the parameter."""
    form = (f"option '--sample' {name} = {text!r} is not allowed: allowed is normal:mean:sd, "
            "uniform:lo:hi, lognormal:median:sigma or triangular:lo:mode:hi")
    parts = str(text).split(":")
    if parts[0] not in KINDS or len(parts) != KINDS[parts[0]] + 1:
        raise ParameterError(form)
    try:
        args = tuple(float(x) for x in parts[1:])
    except ValueError:
        raise ParameterError(form) from None
    if not all(math.isfinite(x) for x in args):
        raise ParameterError(form)
    kind = parts[0]
    ok = {"normal": lambda a: a[1] >= 0, "uniform": lambda a: a[0] <= a[1],
          "lognormal": lambda a: a[0] > 0 and a[1] >= 0,
          "triangular": lambda a: a[0] <= a[1] <= a[2]}[kind](args)
    if not ok:
        raise ParameterError(form + " (sd and sigma >= 0, lo <= mode <= hi, median > 0)")
    return Distribution(kind, args)


def sample_table(distributions: dict, n: int, seed: int = 0) -> dict[str, np.ndarray]:
    """``n`` quasi-random samples of every parameter (module docstring): name -> values."""
    from scipy.stats import qmc

    names = list(distributions)
    if not names:
        return {}
    sobol = qmc.Sobol(len(names), scramble=True, seed=seed)
    m = max(0, math.ceil(math.log2(max(n, 1))))
    u = sobol.random_base2(m)[:n]  # the sequence's first n points (a power of two drawn)
    return {k: distributions[k].ppf(u[:, j]) for j, k in enumerate(names)}


def parse_sampling(spec_sampling: dict) -> dict[str, Distribution]:
    """A spec's ``[sampling]`` table (name -> ``kind:a:b``) as distributions."""
    return {k: parse_distribution(k, v) for k, v in spec_sampling.items()}


def sample_values(spec_sampling: dict, i: int, seed: int = 0) -> dict[str, float]:
    """The parameter values of sample ``i`` (``spec_sampling``: name -> text): row ``i`` of the
    sequence, the same however many samples the study draws (Sobol points are a sequence)."""
    table = sample_table(parse_sampling(spec_sampling), int(i) + 1, seed)
    return {k: float(v[int(i)]) for k, v in table.items()}


def first_order_indices(inputs: dict[str, np.ndarray], y: np.ndarray) -> dict[str, float]:
    """First-order sensitivity index of each input on ``y`` (module docstring); samples where
    ``y`` is not finite are left out."""
    y = np.asarray(y, dtype=float)
    ok = np.isfinite(y)
    y = y[ok]
    n = y.size
    out = {}
    var = y.var() if n else 0.0
    for name, x in inputs.items():
        x = np.asarray(x, dtype=float)[ok]
        if n < 8 or var == 0 or np.ptp(x) == 0:
            out[name] = float("nan") if n < 8 or var == 0 else 0.0
            continue
        bins = max(4, round(math.sqrt(n)))
        order = np.argsort(x, kind="stable")
        groups = np.array_split(y[order], bins)
        means = np.array([g.mean() for g in groups])
        sizes = np.array([g.size for g in groups])
        between = np.sum(sizes * (means - y.mean()) ** 2) / n
        noise = (bins - 1) / n  # the bins' means carry (bins-1)/n of the residual variance
        out[name] = float(min(1.0, max(0.0, (between / var - noise) / (1.0 - noise))))
    return out


def quantiles(y: np.ndarray, probabilities=(0.05, 0.25, 0.5, 0.75, 0.95)) -> dict[str, float]:
    """The quantiles of the finite values of ``y`` (``numpy.quantile``, linear)."""
    y = np.asarray(y, dtype=float)
    y = y[np.isfinite(y)]
    if not y.size:
        return {f"q{round(100 * p):02d}": float("nan") for p in probabilities}
    return {f"q{round(100 * p):02d}": float(np.quantile(y, p)) for p in probabilities}
