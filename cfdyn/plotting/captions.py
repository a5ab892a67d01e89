"""Figure captions that name what is shown: the model, its fixed values (assumed ones starred,
MODEL.md section 6) and the integration settings."""

from __future__ import annotations

import dataclasses


def model_caption(instance, swept: str = "") -> str:
    """The model and its defining values (gears: k, n1, z1/z2, T2, b, e_r; others: every
    numeric value), without the swept one; assumed values starred."""
    from ..params import assumed_names

    p = instance.params
    assumed = set(assumed_names(p))
    if instance.model.gear_geometry:
        units = {"T2": (1.0, " N m"), "b": (1e3, " mm"), "e_r": (1e6, " um")}
        keys = [k for k in ("k", "n1", "z1", "z2", "T2", "b", "e_r") if k != swept]
    else:
        units = {}
        keys = [f.name for f in dataclasses.fields(p)
                if isinstance(getattr(p, f.name), (int, float)) and f.name != swept]
    vals = ", ".join(
        f"{k} = {getattr(p, k) * units.get(k, (1.0, ''))[0]:g}{units.get(k, (1, ''))[1]}"
        f"{'*' if k in assumed and instance.model.gear_geometry else ''}" for k in keys)
    star = any(k in assumed for k in keys) and instance.model.gear_geometry
    return f"{instance.name} model, {vals}" + (
        "\n* assumed value (MODEL.md section 6)" if star else "")


def campaign_caption(spec) -> str:
    """Model, fixed values (assumed ones starred), and the integration settings of a spec."""
    from ..models import get_model
    from ..params import assumed_names, make_params

    params = make_params(spec.model, spec.params)
    swept = {a.name for a in spec.axes}
    assumed = set(assumed_names(params))
    gear = get_model(spec.model).gear_geometry
    units = {"T2": (1.0, " N m"), "b": (1e3, " mm"), "e_r": (1e6, " um")} if gear else {}
    if gear:
        keys = [k for k in ("k", "n1", "z1", "z2", "T2", "b", "e_r") if k not in swept]
    else:
        keys = [f.name for f in dataclasses.fields(params)
                if isinstance(getattr(params, f.name), (int, float)) and f.name not in swept]
    vals = ", ".join(
        f"{k} = {getattr(params, k) * units.get(k, (1.0, ''))[0]:g}{units.get(k, (1, ''))[1]}"
        f"{'*' if k in assumed else ''}" for k in keys)
    fixed = f", omega_h = {spec.omega_h:g}" if spec.omega_h is not None else ""
    floor = (f" (at least {spec.min_mesh_periods} mesh periods)"
             if spec.task != "panels" and spec.min_mesh_periods else "")
    return (f"{spec.model} model{fixed}, {vals}; {spec.transient} forcing periods of transient"
            f"{floor}, {spec.record} recorded per point"
            + ("\n* assumed value (MODEL.md section 6)" if assumed & set(keys) else ""))
