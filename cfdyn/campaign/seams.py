"""Segmented branches: a continued branch split into pieces that run in parallel, and the
check at each seam between them (``[sweep] segments = N``, ``--segments N``).

A continued branch is sequential: each point starts from the state the one before ended in.
Split into ``N`` contiguous pieces of its visiting order, every piece after the first starts
from rest at its own first point (a settled state after the transient, as any point without a
predecessor), so the pieces run at once.  Where the first point of a piece lies in a range of
coexisting attractors, the fresh start may settle onto another attractor than the one the
sequential branch carries there (hysteresis).  So each seam is checked: the first point of the
piece is computed again from the state carried over from the end of the previous piece, and
the two must be **the same attractor**:

* both failed (the sequential branch would restart from rest there too), or both finished
  with the same motion label, period and contact regime;
* for a periodic motion, the sets of their section values agree to the classification
  tolerance: every section value of either lies within ``tol`` times the extent of delta/b of
  a section value of the other (sets, so that two phases of one period-n orbit agree);
* for a motion without a period (quasi-periodic, chaotic) the label and regime alone: two runs
  on one chaotic attractor share no state to compare.

Where a seam fails, the piece is recomputed from the carried state (the check's own result is
its first point), exactly as the sequential branch would compute it, and the next seam is
checked again with the new end state.  Wherever the seams pass, a segmented branch agrees with
the sequential one by the same rule: same labels, section values within the tolerance; it is
not equal bit for bit, because the transients differ.  Branches of independent points (random
initial conditions, limit searches) carry no state: their pieces are exact and need no seam.
"""

from __future__ import annotations

import itertools
import json

import numpy as np

from .point import STATUS_DONE, STATUS_FAILED


def pieces(order: list[int], segments: int, cost=None) -> list[list[int]]:
    """``order`` (a branch's visiting order) cut into ``segments`` contiguous pieces of nearly
    equal work (fewer when the branch is shorter): ``cost[i]`` the relative cost of point
    ``i`` (default 1 each)."""
    n = len(order)
    k = max(1, min(int(segments), n))
    w = np.ones(n) if cost is None else np.asarray([cost[i] for i in order], dtype=float)
    edges = np.concatenate([[0.0], np.cumsum(w)])
    cuts = [0] + [int(np.argmin(np.abs(edges - j * edges[-1] / k))) for j in range(1, k)] + [n]
    cuts = sorted(set(cuts))
    return [order[a:b] for a, b in itertools.pairwise(cuts) if b > a]


def point_costs(spec) -> list[float] | None:
    """Relative cost of the points of axis 1 when it is the forcing frequency on the default
    grid: steps per mesh period (a step of at most 0.06 in tau, so a point at omega_h 0.2
    costs five at 1.0); None (equal costs) for any other axis."""
    from ..models import get_model
    from ..models.base import default_steps_per_mesh

    axis = spec.axes[0]
    if axis.name not in ("omega_h", get_model(spec.model).frequency) or spec.steps_per_mesh:
        return None
    return [float(default_steps_per_mesh(v)) for v in axis.values]


def section_set_distance(a: np.ndarray, b: np.ndarray) -> float:
    """Hausdorff distance between two sets of section values (inf when one is empty)."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    a, b = a[np.isfinite(a)], b[np.isfinite(b)]
    if a.size == 0 or b.size == 0:
        return 0.0 if a.size == b.size else np.inf
    d = np.abs(a[:, None] - b[None, :])
    return float(max(d.min(axis=1).max(), d.min(axis=0).max()))


def same_attractor(a: dict, b: dict, tol: float) -> tuple[bool, str]:
    """Whether two results of one point (``compute_point``) settled onto the same attractor,
    by the rule of the module docstring; with the reason when not."""
    sa, sb = a["status"], b["status"]
    if sa == STATUS_FAILED and sb == STATUS_FAILED:
        return True, ""
    if sa != STATUS_DONE or sb != STATUS_DONE:
        return False, "one start failed and the other did not"
    for key in ("label", "period", "regime"):
        if a[key] != b[key]:
            return False, f"{key} {a[key]!r} against {b[key]!r}"
    if int(a["period"]) < 1:
        return True, ""
    extent = max(float(a["max_delta"]) - float(a["min_delta"]), 1e-12)
    d = section_set_distance(a["sections"], b["sections"])
    if d > tol * extent:
        return False, f"sections differ by {d / extent:.2g} of the extent (tolerance {tol:g})"
    return True, ""


def seam_log(previous: str | None, spec, branches: list[dict], check: dict | None = None,
             settled: bool | None = None) -> str:
    """The file's ``seams`` attribute (JSON), updated by one seam check or by the end of the
    seam phase: segments, whether every seam is settled (a campaign whose seams are not is not
    finished, even with every point done), the seams checked (``judged``: branch and index of
    each, ``checked``: how many), and every seam that failed, with the axis values and the
    reason (a resumed run re-checks a recomputed seam, which then passes: the failure stays
    listed)."""
    log = json.loads(previous) if previous else {"segments": spec.segments, "settled": False,
                                                 "checked": 0, "failed": []}
    if check is not None:
        # ``checked`` counts seams, not checks: a run resumed in the seam phase checks again
        # what it had checked, and must end with the record of the uninterrupted run
        b, i = check["branch"], check["index"]
        judged = log.setdefault("judged", [])
        if [b, i] not in judged:
            judged.append([b, i])
            judged.sort()
        log["checked"] = len(judged)
        if not check["passed"] and not any(
                (f["branch"], f["index"]) == (b, i) for f in log["failed"]):
            where = {spec.axes[0].name: float(spec.axes[0].values[i])}
            if len(spec.axes) == 2:
                where[spec.axes[1].name] = float(spec.axes[1].values[branches[b]["index2"]])
            log["failed"].append({"branch": b, "direction": branches[b]["direction"],
                                  "index": i, **where, "why": check["why"]})
    if settled is not None:
        log["settled"] = settled
    return json.dumps(log)


def seam_record(attrs: dict) -> dict | None:
    """The ``seams`` attribute of a campaign file read back (``seam_log``); None where the
    campaign is not segmented."""
    text = attrs.get("seams")
    return json.loads(text) if text else None


def seams_settled(attrs: dict) -> bool:
    """Whether the seam phase of a segmented campaign has finished (``seam_log``)."""
    record = seam_record(attrs)
    return record is not None and bool(record.get("settled"))
