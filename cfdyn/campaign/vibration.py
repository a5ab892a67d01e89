"""Housing vibration studies: the paper's Fig. 12 (the computing half; issue 25, item 6).

A spec with ``task = "vibration"`` lists pinion speeds (an ``rpm`` axis).  At each speed
the steady response of the spec's gear and of the same gear with ``k = 0`` (the face gear
the paper compares with) is recorded over the spec's record (at least two mesh periods), 64
samples a mesh period, and the X-direction vibration of the pinion support (``x1``,
tangential) is kept in the units of the test rig's sensors: displacement [um], velocity
[mm/s] and acceleration [m/s^2] (``cfdyn.quantities``; the acceleration from the equations
of motion).  The figure (``cfdyn.plotting.vibration``) shows one mesh period, the first of
the record, as the paper does; the summary gives per speed and gear the peak-to-peak values
over the whole record and how much of the acceleration's variance lies off the mesh
harmonics (lines at the pinion's rotation orders: the "more complex" fluctuation the paper
reports).
"""

from __future__ import annotations

import numpy as np

from ..analysis.spectrum import record_spectrum
from ..errors import CfdynError
from ..quantities import quantities
from ..response import simulate
from .point import periods_for, point_system

SIGNALS = ("disp_x1", "vel_x1", "ax1")


def _off_harmonic_share(record) -> float:
    """The share of the acceleration's variance (DC excluded) in lines that are not mesh
    harmonics (whole forcing periods: every line on a bin)."""
    spec = record_spectrum(record, "ax1")
    power = spec.amplitude[1:] ** 2 / 2
    on = np.abs(spec.orders[1:] - np.round(spec.orders[1:])) < 1e-9
    total = power.sum()
    return float(power[~on].sum() / total) if total > 0 else 0.0


def compute_vibration(spec) -> list[dict]:
    """Every speed of a vibration spec: the spec's gear and the face gear (k = 0), each with
    its time [ms] and the three X signals over the whole record, the samples a mesh period,
    and the summary figures (or the reason it was skipped)."""
    axis = spec.axes[0]
    cases = []
    for v in axis.values:
        case = {axis.name: v, "gears": []}
        for label, change in (("curve-face gear", {}), ("face gear (k = 0)", {"k": 0.0})):
            try:
                system = point_system(_with_params(spec, change), {axis.name: v})
                # the campaign's transient floor in mesh periods, two mesh periods recorded
                # at least (the face gear's forcing period is one mesh period)
                transient, record = periods_for(spec, system)
                rec = simulate(system, transient=transient,
                               periods=max(record, -(-2 // system.mesh_per_period)),
                               samples_per_mesh=64)
            except CfdynError as exc:
                case["gears"].append({"gear": label, "skipped": str(exc)})
                continue
            q = quantities(rec)
            t = (q["time"] - q["time"][0]) * 1e3
            signals = {name: q[name] for name in SIGNALS}
            case["gears"].append({
                "gear": label, "k": system.params.k, "omega_h": system.omega_h,
                "rpm": system.rpm, "time_ms": t, "signals": signals,
                "samples_per_mesh": rec.samples_per_mesh,
                "mesh_period_ms": 60e3 / (system.params.z1 * system.rpm),
                "peak_to_peak": {name: float(np.ptp(x)) for name, x in signals.items()},
                "off_harmonic_share": _off_harmonic_share(rec)})
        cases.append(case)
    return cases


def _with_params(spec, change: dict):
    """``spec`` with fixed parameter values ``change`` added."""
    import dataclasses

    return dataclasses.replace(spec, params={**spec.params, **change}) if change else spec


def vibration_summary(cases: list[dict], axis_name: str) -> dict:
    """The JSON summary: per speed and gear the peak-to-peak values over the record (um,
    mm/s, m/s^2) and the acceleration's variance share off the mesh harmonics."""
    keep = ("gear", "k", "omega_h", "rpm", "mesh_period_ms", "peak_to_peak",
            "off_harmonic_share", "skipped")
    return {"axis": axis_name, "units": {"disp_x1": "um", "vel_x1": "mm/s", "ax1": "m/s^2"},
            "cases": [{axis_name: c[axis_name],
                       "gears": [{k: g[k] for k in keep if k in g} for g in c["gears"]]}
                      for c in cases]}
