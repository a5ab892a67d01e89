"""Figure captions that name what is shown: the model, its fixed values (assumed ones starred,
docs/model.md section 6) and the integration settings."""

from __future__ import annotations

import dataclasses

ASSUMED_NOTE = "\n* assumed value (docs/model.md section 6)"
GEAR_KEYS = ("k", "n1", "z1", "z2", "T2", "b", "e_r")
GEAR_UNITS = {"T2": (1.0, " N m"), "b": (1e3, " mm"), "e_r": (1e6, " µm")}


def fixed_values(params, gear: bool, swept=(), star: bool = True) -> tuple[str, bool]:
    """``"k = 0.1*, n1 = 1*, ..."`` and whether a starred value is in it: the gear's defining
    values (SI, b in mm and e_r in µm) and every other one that differs from its default, or
    every numeric value of another model, without the ``swept`` ones; assumed values starred
    when ``star``."""
    from ..params import assumed_names

    assumed = set(assumed_names(params)) if star else set()
    units = GEAR_UNITS if gear else {}
    if gear:  # the defining values, and any other the user changed (a damping, a mass)
        keys = [k for k in GEAR_KEYS if k not in swept]
        for f in dataclasses.fields(params):
            v = getattr(params, f.name)
            if (f.name not in GEAR_KEYS and f.name not in swept and isinstance(v, (int, float))
                    and f.default is not dataclasses.MISSING and v != f.default):
                keys.append(f.name)
                spec = f.metadata.get("spec")
                if spec is not None and spec.unit not in ("", "1", "-"):
                    units = {**units, f.name: (1.0, f" {spec.unit}")}
    else:
        keys = [f.name for f in dataclasses.fields(params)
                if isinstance(getattr(params, f.name), (int, float)) and f.name not in swept]
    text = ", ".join(
        f"{k} = {getattr(params, k) * units.get(k, (1.0, ''))[0]:g}{units.get(k, (1, ''))[1]}"
        f"{'*' if k in assumed else ''}" for k in keys)
    return text, bool(assumed & set(keys))


def model_caption(instance, swept: str | tuple = "") -> str:
    """The model and its defining values without the swept one (or ones); assumed gear
    values starred."""
    gear = instance.model.gear_geometry
    skip = (swept,) if isinstance(swept, str) else tuple(swept)
    vals, starred = fixed_values(instance.params, gear, skip, star=gear)
    return f"{instance.name} model, {vals}" + (ASSUMED_NOTE if starred else "")


def campaign_caption(spec) -> str:
    """Model, fixed values (assumed ones starred), and the integration settings of a spec."""
    from ..models import get_model
    from ..params import make_params

    params = make_params(spec.model, spec.params)
    vals, starred = fixed_values(params, get_model(spec.model).gear_geometry,
                                 {a.name for a in spec.axes})
    fixed = f", omega_h = {spec.omega_h:g}" if spec.omega_h is not None else ""
    floor = (f" (at least {spec.min_mesh_periods} mesh periods)"
             if spec.task != "panels" and spec.min_mesh_periods else "")
    if spec.task == "limit" and spec.limit_method == "grazing":
        how = (f"limits: grazing points of the continued periodic orbit, located to "
               f"{spec.limit_tol:g} in omega_h (by the sweep where the sweep leaves the "
               "continued orbits)")
    else:
        if getattr(spec, "settle", False) and spec.task in ("orbit", "limit"):
            how = (f"transient until settled, at most {spec.transient} forcing periods{floor}, "
                   f"{spec.record} recorded per point")
        else:
            how = (f"{spec.transient} forcing periods of transient{floor}, {spec.record} "
                   "recorded per point")
        if spec.task == "limit":
            how += f"; limits by bisection over sweeps to {spec.limit_tol:g} in omega_h"
    return f"{spec.model} model{fixed}, {vals}; {how}" + (ASSUMED_NOTE if starred else "")
