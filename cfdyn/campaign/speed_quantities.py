"""The per-speed quantities of a sweep campaign as data for their figure and summary: each
branch's stored dynamic factor, DTE, accelerations and bearing forces against the pinion
speed, and where the branch enters reverse contact (``physical.py`` stores them)."""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from ..quantities import SUMMARY_FIELDS
from .point import REGIME_CODES, STATUS_DONE
from .spec import speed_sweep

DOUBLE = REGIME_CODES["double-sided impact"]


def reverse_contact_speed(regime: np.ndarray, speed: np.ndarray, direction: str):
    """Where a branch's sweep meets reverse contact (double-sided impact) in its own
    direction: going up, the first such point (reverse contact from there up); coming down,
    the lowest point of the first run of it met from the top (where the down sweep leaves
    it, the ``limit_down`` of ``cfdyn limit``); None if never."""
    hits = np.flatnonzero(regime == DOUBLE)
    if not hits.size:
        return None
    if direction != "down":
        return float(speed[hits[0]])
    i = hits[-1]
    while i > 0 and regime[i - 1] == DOUBLE:
        i -= 1
    return float(speed[i])


def limit_words(direction: str) -> str:
    """How a figure names ``reverse_contact_speed`` of a branch."""
    return ("reverse contact down to here (down)" if direction == "down"
            else f"reverse contact from here up ({direction})")


def speeds_rpm(camp) -> tuple[np.ndarray, float]:
    """The pinion speed [rpm] of each axis value of a sweep over the speed of a gear model,
    and ``rpm_per_omega_h`` of its (fixed) parameters."""
    from ..derived import GearScales
    from ..params import make_params

    per = GearScales(make_params(camp.spec.model, camp.spec.params)).rpm_per_omega_h
    speed = np.asarray(camp.axis, dtype=float)
    return (speed * per if camp.axis_name == "omega_h" else speed), per


def has_quantities(camp) -> bool:
    """Whether a read campaign holds per-point physical quantities (a one-axis sweep over
    the speed with at least one finished point that has them)."""
    if not speed_sweep(camp.spec):
        return False
    k = camp.arrays.get("dynamic_factor")
    return k is not None and bool(np.isfinite(k).any())


def speed_quantities(camp) -> dict:
    """Per branch the stored quantities (NaN where a point is not done) against the speed in
    rpm, the reverse-contact speed of the branch, and the conversion to omega_h."""
    if not has_quantities(camp):
        raise ParameterError(f"campaign file '{camp.path}' holds no per-speed physical "
                             "quantities: a one-axis sweep over omega_h or rpm of a gear model "
                             "stores them (spec option quantities = true)")
    speed, per = speeds_rpm(camp)
    out = {"speed": speed, "speed_label": "pinion speed [rpm]", "rpm_per_omega_h": per,
           "branches": []}
    for b, br in enumerate(camp.branches):
        done = camp["status"][b] == STATUS_DONE
        values = {k: np.where(done, camp[k][b], np.nan) for k in SUMMARY_FIELDS}
        out["branches"].append({"direction": br["direction"], "values": values,
                                "limit": reverse_contact_speed(camp["regime"][b], speed,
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
