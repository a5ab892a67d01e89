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


def open_campaign(path) -> Campaign:
    """Read a campaign file (with any journal of an interrupted run merged in).  The file is
    checked against its stored spec first (``store.check_campaign_file``): a damaged one
    raises ``ParameterError`` in one line naming the file and the part."""
    data = read_campaign(Path(path))
    return Campaign(Path(path), data.spec, data.spec_text, data.branches, data.arrays,
                    data.attrs)


__all__ = ["Campaign", "CampaignSpec", "build_spec", "load_campaign", "load_spec",
           "new_campaign", "open_campaign", "run_campaign", "spec_from_toml_text"]
