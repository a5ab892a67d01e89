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
          "reverse contact, sweep down", "separation_rpm_up": "separation, sweep up",
          "separation_rpm_down": "separation, sweep down"}


def tolerance_spec(model: str, params: dict, sampling: dict, samples: int,
                   omega_range: tuple[float, float], tol: float, method: str, transient: int,
                   record: int, seed: int = 0, settle: bool = True):
    """The campaign of a tolerance study (``cfdyn limit --sample``, ``cfdyn.tolerance_study``):
    one limit search (``method``, to ``tol`` over ``omega_range``) per sample of the
    ``sampling`` distributions (parameter -> "kind:a:b"), over the axis ``sample`` 0 ..
    ``samples`` - 1.  The one branch of independent searches is cut into lanes so that the
    pool or cluster runs them at once (a limit search carries no state: no seams to check)."""
    from .spec import build_spec

    return build_spec(model, [{"name": "sample", "values": list(range(samples))}], params,
                      task="limit", direction="up", transient=transient, record=record,
                      limit_range=tuple(omega_range), limit_tol=tol, limit_method=method,
                      seed=seed, sampling=dict(sampling), segments=min(samples, 64),
                      settle=settle, name="tolerance study of the limit speed")


def sampled_inputs(camp) -> dict[str, np.ndarray]:
    """The parameter values of every sample of a tolerance campaign, by name."""
    if camp.axis_name != "sample" or not camp.spec.sampling:
        raise ParameterError(f"campaign file '{camp.path}' is not a tolerance study: it has "
                             "no axis 'sample' drawn from a [sampling] table")
    idx = np.asarray(camp.axis, dtype=int)
    table = sample_table(parse_sampling(camp.spec.sampling), int(idx.max()) + 1,
                         camp.spec.seed)
    return {k: v[idx] for k, v in table.items()}


def limit_speeds(camp) -> dict[str, np.ndarray]:
    """Each sample's limits in rpm (NaN where not done or none in the range): the stored ones,
    and the separation coming down from its omega_h at that sample's rpm per omega_h."""
    from ..derived import GearScales
    from ..params import make_params

    done = camp["status"][0] == STATUS_DONE
    out = {k: np.where(done, camp[k][0], np.nan) for k in LIMITS if k in camp.arrays}
    inputs = sampled_inputs(camp)
    per = np.array([GearScales(make_params(camp.spec.model, {
        **camp.spec.params, **{k: float(v[i]) for k, v in inputs.items()}})).rpm_per_omega_h
        for i in range(camp.axis.size)])
    out["separation_rpm_down"] = np.where(done, camp["separation_down"][0] * per, np.nan)
    return out


def tolerance_summary(camp, below_rpm: float | None = None) -> dict:
    """The summary of a tolerance campaign (module docstring) as data."""
    inputs = sampled_inputs(camp)
    done = camp["status"][0] == STATUS_DONE
    speeds = limit_speeds(camp)
    out = {"file": str(camp.path), "samples": int(camp.axis.size), "done": int(done.sum()),
           "failed": int(np.sum(camp["status"][0] == 2)),
           "sampling": dict(camp.spec.sampling), "seed": camp.spec.seed,
           "inputs": {k: {"mean": float(v.mean()), "sd": float(v.std())}
                      for k, v in inputs.items()}, "limits": {}}
    for key, what in LIMITS.items():
        y = speeds[key]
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
