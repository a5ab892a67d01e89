"""Contact regimes of a response (docs/model.md section 7).

With delta/b the dimensionless transmission error and unit half gap (Eq. 12):

* drive contact: delta/b > 1; separation: |delta/b| <= 1; back contact: delta/b < -1;
* regime ``no impact`` (always in drive contact), ``single-sided impact`` (separation, never back
  contact) or ``double-sided impact`` (back contact: reverse contact, the speed limit).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

# The edges of the gap in delta/b (the half backlash is the unit, Eq. 12): the one definition
# of the contact levels for the analyses, the grazing test functions and the limits (the
# jitted force law, ``models/backlash.py``, and ``rk4.contact_side`` hold the same kinks)
DRIVE_EDGE = 1.0  # above: drive-flank contact; min delta/b through it: the teeth separate
BACK_EDGE = -1.0  # below: back-flank contact (reverse contact, the speed limit)

NO_IMPACT = "no impact"
SINGLE_SIDED = "single-sided impact"
DOUBLE_SIDED = "double-sided impact"


@dataclass(frozen=True)
class ContactSummary:
    regime: str
    min_delta: float
    max_delta: float
    fraction_drive: float
    fraction_separated: float
    fraction_back: float

    def as_dict(self) -> dict:
        return asdict(self)


def regime_of_min(min_delta: float) -> str:
    """The regime implied by the smallest delta/b of a steady response."""
    if min_delta < BACK_EDGE:
        return DOUBLE_SIDED
    if min_delta <= DRIVE_EDGE:
        return SINGLE_SIDED
    return NO_IMPACT


def contact_regime(delta, delta_range=None) -> ContactSummary:
    """Classify the samples ``delta`` (= delta/b) of a steady response.  ``delta_range``, the
    (min, max) over every step when known, replaces the sampled extremes."""
    s = _contact_regime(delta)
    if delta_range is None:
        return s
    lo, hi = min(delta_range[0], s.min_delta), max(delta_range[1], s.max_delta)
    return ContactSummary(regime_of_min(lo), lo, hi, s.fraction_drive, s.fraction_separated,
                          s.fraction_back)


def _contact_regime(delta) -> ContactSummary:
    """Classify the samples ``delta`` (= delta/b) of a steady response."""
    d = np.asarray(delta, dtype=float)
    if d.size == 0:
        raise ValueError("contact_regime needs at least one sample")
    drive = np.mean(d > DRIVE_EDGE)
    back = np.mean(d < BACK_EDGE)
    lo, hi = float(np.min(d)), float(np.max(d))
    return ContactSummary(regime_of_min(lo), lo, hi, float(drive), float(1.0 - drive - back),
                          float(back))
