"""The physical quantities and spectra of one sweep point (issue 25, items 3 and 5).

A point of a gear model's orbit sweep over the speed alone (one axis, omega_h or rpm)
records its steady response at about 8 samples a mesh period for the classification; with
quantities (the default there, ``spec.stores_quantities``) it records the same run
at a stride that divides that one and gives at least ``FINE_SAMPLES_PER_MESH`` samples a
mesh period, and the classification reads every ``k``-th sample of it (the same samples, so
the same results bit for bit).  From the fine record (``cfdyn.quantities``):

* the per-record figures of ``Quantities.summary`` over all recorded periods (dynamic factor,
  DTE peak to peak and rms, peak and rms acceleration and peak bearing force per support),
  stored under the names of ``SUMMARY_FIELDS``;
* the amplitude spectrum of each of ``spectrum_observables`` over the last
  ``spectrum_periods`` forcing periods (the whole record where it is shorter; whole periods:
  a periodic response's lines fall on bins; rectangular window), bins ``0 ..
  spectrum_max_order`` mesh orders, float32, stored as ``spectrum_<name>`` (NaN above the
  record's Nyquist order): what ``cfdyn waterfall`` draws without integrating again.
"""

from __future__ import annotations

import numpy as np

from ..analysis.spectrum import amplitude_lines
from ..quantities import (
    SUMMARY_FIELDS,
    model_physical_names,
    physical_names,
    quantities,
    rates_at_samples,
    record_summary,
    record_tail,
    series,
)
from ..response import Record
from .spec import for_points, spectrum_bins, spectrum_window

FINE_SAMPLES_PER_MESH = 32


def wants_quantities(spec, system) -> bool:
    """Whether a point of ``spec`` computes physical quantities or spectra (the choices
    ``spec.for_points`` resolves)."""
    spec = for_points(spec)
    return (spec.quantities and _has_quantities(spec, system)) or bool(spec.spectrum_observables)


def _has_quantities(spec, system) -> bool:
    return spec.task == "orbit" and system.scales is not None and \
        bool(model_physical_names(system.model))


def fine_stride(system, stride: int) -> int:
    """The largest divisor of ``stride`` that gives at least ``FINE_SAMPLES_PER_MESH``
    samples a mesh period (1, every step, when none does)."""
    for d in range(stride, 0, -1):
        if stride % d == 0 and system.steps_per_mesh // d >= FINE_SAMPLES_PER_MESH:
            return d
    return 1


def point_physics(spec, system, seg, j0: int, stride: int, final_state) -> dict:
    """The stored per-point quantities and spectra of a point's fine record ``seg`` (a
    ``response.Segment`` sampled every ``stride`` steps from step ``j0``)."""
    n = seg.states.shape[0]
    rec = Record(system=system, tau=(j0 + stride * np.arange(n, dtype=np.int64)) * system.dt,
                 states=seg.states, delta=seg.obs[:, 0], ddelta=seg.obs[:, 1],
                 force=seg.obs[:, 2], stride=stride, j0=j0, status=0,
                 final_state=final_state, final_step=j0 + n * stride)
    spec = for_points(spec)
    out = {}
    # the model's rates at every sample, once, for the summary and the spectra
    rates = rates_at_samples(rec) if "disp_x1" in physical_names(system) else None
    if spec.quantities and _has_quantities(spec, system):
        summary = record_summary(rec, rates)
        out.update({k: summary[k] for k in SUMMARY_FIELDS if k in summary})
    names = spec.spectrum_observables or ()
    if names:
        bins, _ = spectrum_bins(spec)
        # the series of the spectra over their window alone (not the whole record)
        window = spectrum_window(spec) * (system.steps_per_period // stride)
        tail = record_tail(rec, window)
        known = None
        if any(n in physical_names(system) for n in names):
            known = quantities(tail, None if rates is None else rates[-window:])
        amp = amplitude_lines(np.stack([series(tail, name, known=known)[0]
                                        for name in names], axis=1))
        for k, name in enumerate(names):
            row = np.full(bins, np.nan, np.float32)
            row[: min(bins, amp.shape[0])] = amp[:bins, k]
            out[f"spectrum_{name}"] = row
    return out
