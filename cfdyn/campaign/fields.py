"""What each stored field of a campaign means: CF ``long_name``, ``units`` and flag meanings.

One table, read by the store (attributes of the HDF5 file, ``store._layout``) and by
``Campaign.to_xarray`` (attributes of the in-memory Dataset), so a file opened with xarray
and a campaign converted by cfdyn say the same.  Units are UDUNITS-2 strings; "1" is
dimensionless: omega_h is the mesh frequency over the natural frequency omega_n, delta/b the
dynamic transmission error over the half backlash b (docs/model.md), exponents are per
forcing period.
"""

from __future__ import annotations

from ..io.netcdf import flags
from ..quantities import SUMMARY_FIELDS
from .point import REGIME_CODES, STATUS_DONE, STATUS_FAILED, STATUS_PENDING

STATUS_MEANINGS = {STATUS_PENDING: "pending", STATUS_DONE: "done", STATUS_FAILED: "failed"}
SETTLED_MEANINGS = {-1: "not recorded", 0: "ran to the maximum",
                    1: "settled"}
REGIME_MEANINGS = {-1: "not applicable", **{code: name for name, code in REGIME_CODES.items()}}

_LIMIT = "reverse-contact limit (first omega_h of back-flank contact) sweeping"
_SEPARATION = "separation onset (first omega_h where the teeth separate) sweeping"

# name -> (long_name, units or None, extra attributes)
POINT_FIELDS: dict[str, tuple[str, str | None, dict]] = {
    "status": ("state of the point's computation", None, flags(STATUS_MEANINGS)),
    "reason": ("why the point failed, or the notes of its search", None, {}),
    "label": ("motion type (period-n, quasi-periodic, chaotic, diverged)", None, {}),
    "period": ("period of the motion in forcing periods (-1: not periodic or not found)", "1",
               {}),
    "regime": ("contact regime over the recorded periods", None, flags(REGIME_MEANINGS)),
    "min_delta": ("minimum of delta/b over the recorded periods", "1", {}),
    "max_delta": ("maximum of delta/b over the recorded periods", "1", {}),
    "fraction_back": ("fraction of the recorded time in back-flank contact (delta/b < -1)",
                      "1", {}),
    "fraction_separated": ("fraction of the recorded time with the teeth apart "
                           "(-1 <= delta/b <= 1)", "1", {}),
    "lyapunov": ("largest Lyapunov exponent per forcing period", "1", {}),
    "zero_one_K": ("K of the 0-1 test for chaos (near 0 regular, near 1 chaotic)", "1", {}),
    "rpm": ("pinion speed", "rpm", {}),
    "limit_up": (f"{_LIMIT} up, in omega_h", "1", {}),
    "limit_down": (f"{_LIMIT} down, in omega_h", "1", {}),
    "limit_rpm_up": (f"{_LIMIT} up, as pinion speed", "rpm", {}),
    "limit_rpm_down": (f"{_LIMIT} down, as pinion speed", "rpm", {}),
    "separation_up": (f"{_SEPARATION} up, in omega_h", "1", {}),
    "separation_down": (f"{_SEPARATION} down, in omega_h", "1", {}),
    "separation_rpm_up": (f"{_SEPARATION} up, as pinion speed", "rpm", {}),
    "limit_uncertainty_up": (f"bound of the error of the {_LIMIT} up, in omega_h", "1", {}),
    "limit_uncertainty_down": (f"bound of the error of the {_LIMIT} down, in omega_h", "1",
                               {}),
    "separation_uncertainty_up": (f"bound of the error of the {_SEPARATION} up, in omega_h",
                                  "1", {}),
    "separation_uncertainty_down": (f"bound of the error of the {_SEPARATION} down, in "
                                    "omega_h", "1", {}),
    "n_sections": ("number of Poincare section points stored", "1", {}),
    "transient_periods": ("forcing periods of the point's transient (its settled length, or "
                          "the maximum; -1: not recorded)", "1", {}),
    "settled": ("how the point's transient ended", None, flags(SETTLED_MEANINGS)),
    "final_state": ("state the point's run ended in (dimensionless, docs/model.md)", "1", {}),
}

# the dimensions and the branch table, in the file and in ``Campaign.to_xarray``
BRANCH = "branch number (one continued sweep each)"
SECTION = "index of the Poincare section point"
ORDER = "frequency of the stored spectra in mesh orders (multiples of the mesh frequency)"
BRANCH_TABLE = {"direction": "direction of continuation (up, down, or ic: random starts)",
                "ic": "initial-condition number (0: continued from the previous point)",
                "index2": "index of the branch's value on axis 2 (0 with one axis)"}

SECTION_NAMES = {"forcing": "stroboscopic at the forcing period",
                 "mesh": "stroboscopic at the mesh period",
                 "max": "at the maxima of delta/b"}


def sections_label(section: str) -> tuple[str, str, dict]:
    """The meaning of ``/points/sections`` for a campaign whose Poincare section is
    ``section`` (forcing, mesh or max)."""
    return (f"delta/b at the Poincare section ({SECTION_NAMES.get(section, section)}), "
            "NaN past n_sections", "1", {})


POINT_FIELDS.update({k: (long_name + " over the recorded periods", units, {})
                     for k, (long_name, units) in SUMMARY_FIELDS.items()})


def spectrum_label(name: str, spec) -> tuple[str, str, dict]:
    """The meaning of ``/points/spectrum_<observable>`` (``physical.py``)."""
    from ..quantities import DIMENSIONLESS, LONG_NAMES, unit_of
    from .spec import spectrum_window

    what = LONG_NAMES.get(name, DIMENSIONLESS.get(name, f"state {name}"))
    return (f"amplitude spectrum of {name} ({what}) over the last {spectrum_window(spec)} "
            "recorded forcing periods, rectangular window, NaN above the record's Nyquist "
            "order", unit_of(name), {})


def point_label(name: str, spec) -> tuple[str, str | None, dict]:
    """(long_name, units, extra attributes) of the per-point dataset ``name``."""
    if name.startswith("spectrum_"):
        return spectrum_label(name.removeprefix("spectrum_"), spec)
    return sections_label(spec.section) if name == "sections" else POINT_FIELDS[name]
