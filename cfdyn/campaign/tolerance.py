"""What a tolerance study found (``cfdyn limit --sample``): per limit (reverse contact and
separation, up and down) its quantiles over the samples, the fraction of samples below a
speed, the samples without one in the range, and each sampled parameter's first-order
sensitivity index (``cfdyn.sampling``)."""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from ..sampling import first_order_indices, parse_sampling, quantiles, sample_table
from .point import STATUS_DONE

LIMITS = {"limit_rpm_up": "reverse contact, sweep up", "limit_rpm_down":
          "reverse contact, sweep down", "separation_rpm_up": "separation, sweep up"}


def sampled_inputs(camp) -> dict[str, np.ndarray]:
    """The parameter values of every sample of a tolerance campaign, by name."""
    if camp.axis_name != "sample" or not camp.spec.sampling:
        raise ParameterError(f"campaign file '{camp.path}' is not a tolerance study: it has "
                             "no axis 'sample' drawn from a [sampling] table")
    idx = np.asarray(camp.axis, dtype=int)
    table = sample_table(parse_sampling(camp.spec.sampling), int(idx.max()) + 1,
                         camp.spec.seed)
    return {k: v[idx] for k, v in table.items()}


def tolerance_summary(camp, below_rpm: float | None = None) -> dict:
    """The summary of a tolerance campaign (module docstring) as data."""
    inputs = sampled_inputs(camp)
    done = camp["status"][0] == STATUS_DONE
    out = {"file": str(camp.path), "samples": int(camp.axis.size), "done": int(done.sum()),
           "failed": int(np.sum(camp["status"][0] == 2)),
           "sampling": dict(camp.spec.sampling), "seed": camp.spec.seed,
           "inputs": {k: {"mean": float(v.mean()), "sd": float(v.std())}
                      for k, v in inputs.items()}, "limits": {}}
    for key, what in LIMITS.items():
        y = np.where(done, camp[key][0], np.nan)
        finite = np.isfinite(y)
        row = {"what": what, "found": int(finite.sum()),
               "none_in_range": int(np.sum(done & ~finite)), **quantiles(y)}
        if finite.any():
            row.update(mean=float(np.mean(y[finite])), sd=float(np.std(y[finite])))
        if below_rpm is not None:
            row["fraction_below"] = float(np.sum(y[finite] < below_rpm) / max(done.sum(), 1))
        row["sensitivity"] = first_order_indices({k: v[done] for k, v in inputs.items()},
                                                 y[done])
        out["limits"][key] = row
    if below_rpm is not None:
        out["below_rpm"] = float(below_rpm)
    return out
