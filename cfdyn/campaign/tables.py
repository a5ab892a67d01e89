"""A campaign as labelled data: ``Campaign.to_xarray`` (an ``xarray.Dataset``) and
``Campaign.to_dataframe`` (the per-point table as a ``pandas.DataFrame``).

Built from the campaign read back (journal of an unfinished run merged in), so files of
every layout convert, those written before the netCDF labels (December 2026) included.  The
variables carry the attributes of the file (``fields.py``): CF ``long_name``, ``units`` and,
for ``status`` and ``regime``, ``flag_values``/``flag_meanings``.
"""

from __future__ import annotations

import numpy as np

from ..io.netcdf import CONVENTIONS, STATE_VARIABLE, state_labels
from ..io.netcdf import cf_attrs as _attrs
from ..params import parameter_label as axis_label
from .fields import (
    BRANCH,
    BRANCH_TABLE,
    ORDER,
    REGIME_MEANINGS,
    SECTION,
    STATUS_MEANINGS,
    point_label,
)
from .store import LIMIT_FIELDS, SPECTRUM_PREFIX

# the per-point fields each task fills (the others hold fill values)
_LIMIT_TASK = ("status", "reason", *LIMIT_FIELDS)
_ORBIT_SKIPS = LIMIT_FIELDS


def _fields_of(camp) -> list[str]:
    """The per-point fields of the campaign's task that its arrays hold (the physical
    quantities only where the campaign computes them)."""
    from ..quantities import SUMMARY_FIELDS
    from .spec import stores_quantities

    if camp.spec.task == "limit":
        names = _LIMIT_TASK
    else:
        skip = set(_ORBIT_SKIPS)
        if not stores_quantities(camp.spec):
            skip.update(SUMMARY_FIELDS)
        names = [k for k in camp.arrays if k not in skip]
    # a per-point field named as an axis (rpm, over a sweep in rpm) is that axis' coordinate
    axes = {a.name for a in camp.spec.axes}
    return [k for k in names if k in camp.arrays and k not in axes]


def campaign_dataset(camp):
    """The campaign as an ``xarray.Dataset`` over ``(branch, <axis 1>[, section |
    state_variable])``: coordinates the axis-1 values, the branch number with its direction,
    initial-condition number and (two axes) its axis-2 value; the per-point fields of the
    campaign's task as variables (text as str, codes with their flag meanings); the file's
    root attributes (spec, model, provenance) as attributes."""
    import xarray as xr

    from ..models import get_model

    spec = camp.spec
    x1 = spec.axes[0].name
    dims = ("branch", x1)
    coords = {x1: (x1, camp.axis, _attrs(*axis_label(spec.model, x1))),
              "branch": ("branch", np.arange(len(camp.branches)), _attrs(BRANCH)),
              "direction": ("branch", np.array([b["direction"] for b in camp.branches], str),
                            _attrs(BRANCH_TABLE["direction"])),
              "ic": ("branch", np.array([b["ic"] for b in camp.branches], np.int64),
                     _attrs(BRANCH_TABLE["ic"]))}
    if x1 == "sample" and spec.sampling:  # each sample's parameter values
        from .tolerance import sampled_inputs

        for name, v in sampled_inputs(camp).items():
            coords[name] = ("sample", v, _attrs(*axis_label(spec.model, name)))
    if camp.axis2 is not None:
        x2 = spec.axes[1].name
        index2 = np.array([b["index2"] for b in camp.branches], np.int64)
        coords[x2] = ("branch", camp.axis2[index2], _attrs(*axis_label(spec.model, x2)))
    data = {}
    for name in _fields_of(camp):
        values = camp.arrays[name]
        if values.dtype == object:
            values = values.astype(str)
        long_name, units, extra = point_label(name, spec)
        trailing = {"sections": ("section",), "final_state": ("state_variable",)}.get(
            name, ("order",) if name.startswith(SPECTRUM_PREFIX) else ())
        data[name] = ((*dims, *trailing), values, _attrs(long_name, units, **extra))
    if "sections" in data:
        coords["section"] = ("section", np.arange(spec.max_sections), _attrs(SECTION))
    spectra = [k for k in data if k.startswith(SPECTRUM_PREFIX)]
    if spectra:
        from .spec import spectrum_bins

        bins, step = spectrum_bins(spec)
        coords["order"] = ("order", np.arange(bins) * step, _attrs(ORDER, "1"))
    if "final_state" in data:
        coords["state_variable"] = ("state_variable", state_labels(
            get_model(spec.model).state_names, camp.arrays["final_state"].shape[-1]),
            _attrs(STATE_VARIABLE))
    attrs = {k: v for k, v in camp.attrs.items() if k != "seams"}
    attrs.update(Conventions=CONVENTIONS, title=spec.name, spec=camp.spec_text)
    attrs["source_file"] = str(camp.path)
    return xr.Dataset(data, coords=coords, attrs=attrs)


def campaign_dataframe(camp):
    """The per-point table of the campaign as a ``pandas.DataFrame``: one row per point,
    indexed by ``(branch, <axis 1>)``, with the branch's direction, initial-condition number
    and axis-2 value as columns, and each scalar field of the campaign's task (``status`` and
    ``regime`` as categorical names: pending/done/failed, no impact/single-sided
    impact/double-sided impact/not applicable).  Section points and final states are left
    out, and the spectra (they are in ``to_xarray()``)."""
    import pandas as pd

    ds = campaign_dataset(camp)
    ds = ds.drop_vars(["sections", "final_state", "section", "state_variable", "order",
                       *(k for k in ds.data_vars if k.startswith(SPECTRUM_PREFIX))],
                      errors="ignore")
    df = ds.to_dataframe()
    for name, meanings in (("status", STATUS_MEANINGS), ("regime", REGIME_MEANINGS)):
        if name in df:
            df[name] = pd.Categorical.from_codes(
                [sorted(meanings).index(int(c)) for c in df[name]],
                categories=[meanings[c] for c in sorted(meanings)])
    return df

