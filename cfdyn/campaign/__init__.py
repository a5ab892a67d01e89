"""Campaigns: specs (TOML), the runner (single writer), the HDF5 store, and the reader."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .point import REGIME_NAMES, STATUS_DONE, STATUS_FAILED, STATUS_PENDING
from .runner import load_campaign, new_campaign, read_campaign, run_campaign
from .spec import CampaignSpec, build_spec, load_spec, spec_from_toml_text


@dataclass
class Campaign:
    """A campaign read back: labelled arrays (branch x axis-1 point) and the spec.

    ``axis`` holds the values of axis 1, ``axis2`` those of axis 2 (or None); ``branches`` the
    direction (up, down, ic), initial-condition number and axis-2 index of each branch.
    Per-point arrays: ``status`` (0 pending, 1 done, 2 failed), ``reason``, ``label``,
    ``period``, ``regime`` (0 no impact, 1 single-sided, 2 double-sided impact), ``min_delta``,
    ``max_delta``, ``fraction_back``, ``fraction_separated``, ``lyapunov``, ``zero_one_K``,
    ``rpm``; ``sections[b, i, :n_sections[b, i]]`` the section points.

    Per-point arrays (``campaign["name"]``, shape ``(n_branch, n1)``), with their units:
    ``period`` in forcing periods (-1: none); ``regime`` a code (-1 for a model without
    backlash); ``min_delta``, ``max_delta`` the extremes of delta/b (dimensionless: dynamic
    transmission error over the half backlash b); ``fraction_back``, ``fraction_separated``
    fractions of the recorded time (0 to 1); ``lyapunov`` the largest exponent per forcing
    period (NaN unless computed); ``zero_one_K`` the 0-1 test's K (0 to 1); ``rpm`` the pinion
    speed in rev/min (NaN for the non-gear models); ``sections`` in delta/b, NaN-padded;
    ``final_state`` the dimensionless state each point ended in. Limit campaigns also have
    ``limit_up``, ``limit_down``, ``separation_up``, ``separation_down`` in omega_h
    (dimensionless) and ``limit_rpm_up``, ``limit_rpm_down``, ``separation_rpm_up`` in
    rev/min.

    Attributes:
        path: the campaign's HDF5 file.
        spec: the campaign's spec (``CampaignSpec``): model, axes, fixed parameter values (SI
            units, ``alpha_u`` in degrees), integration and analysis options (transient and
            record in forcing periods).
        spec_text: the spec as TOML text, as stored.
        branches: per branch, its ``direction`` (up, down, ic), ``ic`` (initial-condition
            number) and ``index2`` (axis-2 index).
        arrays: the per-point arrays above, by name.
        attrs: the file's attributes: provenance (versions, commit, command line, UTC times).
        axis_name: the name of axis 1 (``"omega_h"`` or a model parameter).
        axis: the values of axis 1, in its unit (dimensionless for omega_h; SI for a gear
            parameter, ``alpha_u`` in degrees).
        axis2: the values of axis 2, in its unit, or None.
    """

    path: Path
    spec: CampaignSpec
    spec_text: str
    branches: list[dict]
    arrays: dict
    attrs: dict

    @property
    def axis_name(self) -> str:
        return self.spec.axes[0].name

    @property
    def axis(self) -> np.ndarray:
        return np.asarray(self.spec.axes[0].values)

    @property
    def axis2(self):
        return np.asarray(self.spec.axes[1].values) if len(self.spec.axes) == 2 else None

    def __getitem__(self, key):
        return self.arrays[key]

    def section_points(self, branch: int):
        """Flat ``(parameter value, section value)`` pairs of one branch, for plotting."""
        n = self.arrays["n_sections"][branch]
        xs = np.repeat(self.axis, n)
        ys = np.concatenate([self.arrays["sections"][branch, i, :n[i]]
                             for i in range(n.size)]) if n.sum() else np.empty(0)
        return xs, ys

    def counts(self) -> dict:
        st = self.arrays["status"]
        return {"total": int(st.size), "done": int(np.sum(st == STATUS_DONE)),
                "failed": int(np.sum(st == STATUS_FAILED)),
                "pending": int(np.sum(st == STATUS_PENDING))}

    def regime_name(self, code: int) -> str:
        return REGIME_NAMES.get(int(code), "n/a")

    def to_xarray(self):
        """The campaign as an ``xarray.Dataset`` over ``(branch, <axis 1>)`` (and
        ``section``, ``state_variable``), with CF units and flag meanings (``tables.py``)."""
        from .tables import campaign_dataset

        return campaign_dataset(self)

    def to_dataframe(self):
        """The per-point table as a ``pandas.DataFrame``, one row per point, ``status`` and
        ``regime`` as names (``tables.py``)."""
        from .tables import campaign_dataframe

        return campaign_dataframe(self)

    def __repr__(self) -> str:
        from ..params import changed_values

        axes = " x ".join(f"{a.name} {_span(a.values)}" for a in self.spec.axes)
        directions = ", ".join(sorted({b["direction"] for b in self.branches}))
        c = self.counts()
        return (f"<Campaign '{self.path}': {self.spec.name}, {self.spec.model} "
                f"({changed_values(self.spec.model, self.spec.params)}); {axes}; "
                f"{len(self.branches)} branches ({directions}); {c['done']} of {c['total']} "
                f"points done, {c['failed']} failed>")


def _span(values) -> str:
    """An axis in a few characters: ``0.1 to 1.5 (57 values)``."""
    v = np.asarray(values)
    return f"{v[0]:g} to {v[-1]:g} ({v.size} values)" if v.size > 1 else f"{v[0]:g}"


def open_campaign(path) -> Campaign:
    """Read a campaign file (with any journal of an interrupted run merged in).  The file is
    checked against its stored spec first (``store.check_campaign_file``): a damaged one
    raises ``ParameterError`` in one line naming the file and the part."""
    data = read_campaign(Path(path))
    return Campaign(Path(path), data.spec, data.spec_text, data.branches, data.arrays,
                    data.attrs)


__all__ = ["Campaign", "CampaignSpec", "build_spec", "load_campaign", "load_spec",
           "new_campaign", "open_campaign", "run_campaign", "spec_from_toml_text"]
