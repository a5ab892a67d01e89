"""``cfdyn info``: derived quantities of a model and its parameters."""

from __future__ import annotations

import math

import typer

from .common import (
    ConfigOpt,
    JsonOpt,
    ModelOpt,
    SetOpt,
    app,
    gather_values,
    print_json,
    reports_errors,
)


@app.command()
@reports_errors
def info(model: ModelOpt = "bending-torsion", set_: SetOpt = None, config: ConfigOpt = None,
         as_json: JsonOpt = False):
    """Derived quantities of a gear pair: geometry, ranges, scales, rpm per omega_h, warnings.

    JSON keys (SI units, angles in degrees): a_m, R_m, n2, r_range_m, alpha_n_range_deg,
    rb1_range_m, rb2_range_m, ratio_i12_range, me0_kg, omega_n_rad_s, zeta_m,
    static_mesh_force_N, static_deflection_m, static_deflection_over_b, rpm_per_omega_h
    (pinion rpm per unit omega_h: --rpm R runs omega_h = R / rpm_per_omega_h),
    pinion_torque_T1_Nm (T1 = T2 z1 / z2, the mean ratio over a pinion turn: --set T1=...
    sets T2 = T1 z2 / z1), mean_ratio_z2_over_z1, forcing_period_mesh_periods,
    stiffness_harmonics_over_kmm, stiffness_phases_rad, assumptions, warnings, params, and
    for the gear models physical_observables (name [unit] of cfdyn.physical_quantities, the
    names --observable takes).
    """
    from ..errors import ParameterError
    from ..models import get_model
    from ..params import as_dict, assumed_names, make_params

    m = get_model(model)
    params = make_params(m.name, gather_values(config, set_))
    warnings = params.check()
    out = m.summary(params)
    bad = [k for k, v in out.items() if isinstance(v, float) and not math.isfinite(v)]
    if bad:
        raise ParameterError(f"the parameter values give non-finite {', '.join(bad)} (an "
                             "overflow): check the magnitudes set with --set")
    out = {"model": m.name, "description": m.description, **m.capabilities(), **out,
           "assumptions": assumed_names(params), "warnings": warnings,
           "params": as_dict(params)}
    from ..quantities import UNITS, model_physical_names

    if model_physical_names(m):  # cfdyn.physical_quantities of a record, with units
        out["physical_observables"] = [f"{k} [{UNITS[k]}]" for k in model_physical_names(m)]
    if as_json:
        print_json(out)
        return
    typer.echo(f"model: {model}")
    for key, val in out.items():
        if key in ("model", "params", "assumptions", "warnings", "states"):
            continue
        if isinstance(val, (list, tuple)):
            val = ", ".join(v if isinstance(v, str) else f"{v:.6g}" for v in val)
        elif isinstance(val, float):
            val = f"{val:.6g}"
        typer.echo(f"  {key:32s} {val}")
    typer.echo("assumed values (not in the paper, docs/model.md section 6): "
               + ", ".join(f"{n}={out['params'][n]}" for n in out["assumptions"]))
    for w in warnings:
        typer.echo(w)
