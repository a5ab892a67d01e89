"""The data of a waterfall or Campbell diagram: one observable's stored spectra along one
branch of a sweep campaign (``physical.py`` stores them; ``cfdyn.plotting.waterfall`` draws
them), and what an NVH engineer reads off it: at which speed each mesh harmonic peaks."""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from ..quantities import LONG_NAMES, STANDARD_GRAVITY, unit_of
from .point import STATUS_DONE
from .spec import speed_sweep
from .speed_quantities import reverse_contact_speed, speeds_rpm
from .store import SPECTRUM_PREFIX


def branch_number(camp, branch: str) -> int:
    """The branch number of ``branch``: a direction (up, down) or a number."""
    names = [b["direction"] for b in camp.branches]
    if branch in names:
        return names.index(branch)
    if branch.isdigit() and int(branch) < len(names):
        return int(branch)
    raise ParameterError(f"option '--branch' = {branch!r} is not allowed: allowed is "
                         + ", ".join([*sorted(set(names)), f"0 to {len(names) - 1}"]))


def waterfall_data(camp, observable: str = "ax1", axis: str = "mesh", branch: str = "up",
                   g: bool = False, decades: float = 5.0) -> dict:
    """The spectra of ``observable`` along one branch of ``camp`` (a read ``Campaign``), on
    the frequency ``axis`` (mesh, pinion or hz), amplitudes in the observable's unit (g on
    request), and the speed where each mesh harmonic's line is largest."""
    from ..analysis.spectrum import check_frequency_axis
    from ..models import get_model
    from .spec import spectrum_bins

    stored = sorted(k.removeprefix(SPECTRUM_PREFIX) for k in camp.arrays
                    if k.startswith(SPECTRUM_PREFIX))
    if not stored:
        raise ParameterError(f"campaign file '{camp.path}' stores no spectra: a sweep over the "
                             "speed alone (omega_h or rpm) of a gear model with quantities = "
                             "true stores them, or any orbit campaign that lists "
                             "spectrum_observables (and whose axes keep the forcing period)")
    if observable not in stored:
        raise ParameterError(f"option '--observable' = {observable!r} is not allowed: the "
                             f"campaign stores the spectra of {', '.join(stored)}")
    if not speed_sweep(camp.spec):
        raise ParameterError(f"campaign file '{camp.path}' sweeps "
                             f"{' x '.join(a.name for a in camp.spec.axes)}: a waterfall needs "
                             "one axis over the speed (omega_h or rpm)")
    model = get_model(camp.spec.model)
    check_frequency_axis(axis, model.gear_geometry)
    b = branch_number(camp, branch)
    gear = model.gear_geometry
    speed = speeds_rpm(camp)[0] if gear else np.asarray(camp.axis, dtype=float)
    done = camp["status"][b] == STATUS_DONE
    if not done.any():
        raise ParameterError(f"campaign file '{camp.path}': branch {branch} has no finished "
                             "point yet")
    amp = np.asarray(camp[SPECTRUM_PREFIX + observable][b], dtype=float)
    amp[~done] = np.nan
    unit = unit_of(observable, g)
    if unit == "g":
        amp = amp / STANDARD_GRAVITY
    bins, step = spectrum_bins(camp.spec)
    orders = np.arange(bins) * step
    direction = camp.branches[b]["direction"]
    out = {"observable": observable, "long_name": LONG_NAMES.get(observable, observable),
           "unit": unit, "axis": axis, "branch": f"{b} ({direction})", "speed": speed,
           "speed_label": "pinion speed [rpm]" if gear else f"{camp.axis_name} [-]",
           "orders": orders, "amplitude": amp, "decades": float(decades),
           "pinion_teeth": None, "limits": []}
    if gear:
        from ..derived import GearScales
        from ..params import make_params

        params = make_params(camp.spec.model, camp.spec.params)
        out["pinion_teeth"] = params.z1
        out["natural_frequency_hz"] = GearScales(params).omega_n / (2 * np.pi)
    if model.backlash:
        at = reverse_contact_speed(camp["regime"][b], speed, direction)
        if at is not None:
            out["limits"].append({"direction": direction, "speed": at})
    out["harmonics"] = _harmonic_peaks(amp, orders, speed, step)
    return out


def _harmonic_peaks(amp: np.ndarray, orders: np.ndarray, speed: np.ndarray,
                    step: float) -> list[dict]:
    """For each mesh harmonic ``h f_m`` inside the stored orders: the speed where its line is
    largest and that amplitude."""
    out = []
    for h in range(1, int(orders[-1] + 1e-9) + 1):
        j = round(h / step)
        line = amp[:, j]
        if not np.isfinite(line).any():
            continue
        i = int(np.nanargmax(line))
        out.append({"harmonic": h, "speed": float(speed[i]), "amplitude": float(line[i])})
    return out


def summary(data: dict) -> dict:
    """The JSON of ``cfdyn waterfall``: the stored grid's extent and the harmonics' peaks."""
    return {k: data[k] for k in ("observable", "unit", "axis", "branch", "harmonics",
                                 "limits")} | {
        "speed_range": [float(np.nanmin(data["speed"])), float(np.nanmax(data["speed"]))],
        "orders_range": [0.0, float(data["orders"][-1])],
        "natural_frequency_hz": data.get("natural_frequency_hz")}
