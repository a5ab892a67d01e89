"""The per-speed quantities of a sweep campaign as data for their figure and summary: each
branch's stored dynamic factor, DTE, accelerations and bearing forces against the pinion
speed, and where the branch enters reverse contact (``physical.py`` stores them)."""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from ..quantities import SUMMARY_FIELDS
from .point import STATUS_DONE
from .waterfall import _reverse_contact_speed


def has_quantities(camp) -> bool:
    """Whether a read campaign holds per-point physical quantities (a one-axis sweep over
    the speed with at least one finished point that has them)."""
    if len(camp.spec.axes) != 1 or camp.axis_name not in ("omega_h", "rpm"):
        return False
    k = camp.arrays.get("dynamic_factor")
    return k is not None and bool(np.isfinite(k).any())


def speed_quantities(camp) -> dict:
    """Per branch the stored quantities (NaN where a point is not done) against the speed in
    rpm, the reverse-contact speed of the branch, and the conversion to omega_h."""
    from ..derived import GearScales
    from ..params import make_params

    if not has_quantities(camp):
        raise ParameterError(f"campaign file '{camp.path}' holds no per-speed physical "
                             "quantities: a one-axis sweep over omega_h or rpm of a gear model "
                             "stores them (spec option quantities = true)")
    per = GearScales(make_params(camp.spec.model, camp.spec.params)).rpm_per_omega_h
    speed = np.asarray(camp.axis, dtype=float) * (per if camp.axis_name == "omega_h" else 1.0)
    out = {"speed": speed, "speed_label": "pinion speed [rpm]", "rpm_per_omega_h": per,
           "branches": []}
    for b, br in enumerate(camp.branches):
        done = camp["status"][b] == STATUS_DONE
        values = {k: np.where(done, camp[k][b], np.nan) for k in SUMMARY_FIELDS}
        out["branches"].append({"direction": br["direction"], "values": values,
                                "limit": _reverse_contact_speed(camp["regime"][b], speed,
                                                                br["direction"])})
    return out


def quantities_summary(camp) -> list[dict]:
    """Per branch the largest dynamic factor, DTE and accelerations and the speeds they are
    at (``cfdyn campaign show``)."""
    data = speed_quantities(camp)
    out = []
    for br in data["branches"]:
        row = {"direction": br["direction"], "reverse_contact_rpm": br["limit"]}
        for k in ("dynamic_factor", "dte_peak_to_peak_um", "ax1_peak_m_s2", "ay1_peak_m_s2",
                  "ax2_peak_m_s2", "ay2_peak_m_s2"):
            y = br["values"][k]
            if np.isfinite(y).any():
                i = int(np.nanargmax(y))
                row[k] = {"max": float(y[i]), "at_rpm": float(data["speed"][i])}
        out.append(row)
    return out
