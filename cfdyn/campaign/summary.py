"""What a campaign found, as data: per branch, the intervals of constant motion class and
contact regime, and where double-sided impact (reverse contact) first appears."""

from __future__ import annotations

import numpy as np

from ..analysis.motion import motion_class


def campaign_summary(camp) -> dict:
    """The JSON summary of a read campaign (``cfdyn campaign show --json``)."""
    out = {"file": str(camp.path), "model": camp.spec.model, "axes": {
        a.name: [min(a.values), max(a.values), a.size] for a in camp.spec.axes},
        **camp.counts(), "branches": []}
    status = camp["status"]
    rpm = camp["rpm"]
    with_rpm = camp.axis_name == "omega_h" and bool(np.isfinite(rpm).any())
    for b, br in enumerate(camp.branches):
        labels = camp["label"][b]
        regime = camp["regime"][b]

        def key(i, labels=labels, regime=regime, b=b):
            return (motion_class(labels[i]), regime[i], int(status[b, i]))

        rows = []
        start = 0
        for i in range(1, labels.size + 1):
            if i == labels.size or key(i) != key(start):
                st = int(status[b, start])
                motion = labels[start] or ("failed" if st == 2 else "pending")
                rows.append({"from": float(camp.axis[start]), "to": float(camp.axis[i - 1]),
                             "motion": motion, "contact": camp.regime_name(regime[start])})
                if with_rpm:  # the speed both ways
                    rows[-1].update(from_rpm=float(rpm[b, start]), to_rpm=float(rpm[b, i - 1]))
                if st == 2:
                    rows[-1]["reason"] = str(camp["reason"][b, start])
                start = i
        back = np.where(regime == 2)[0]
        out["branches"].append({**br, "intervals": rows,
                                "first_double_sided": float(camp.axis[back[0]])
                                if back.size else None})
        if with_rpm:
            out["branches"][-1]["first_double_sided_rpm"] = (float(rpm[b, back[0]])
                                                             if back.size else None)
    transients = transient_summary(camp)
    if transients is not None:
        out["transients"] = transients
    from .seams import seam_record

    record = seam_record(camp.attrs)
    if record is not None:
        out["seams"] = record
    return out


def transient_summary(camp) -> dict | None:
    """How the finished points' transients ended (``cfdyn.analysis.settling``): the spread of
    the periods run, how many settled, how many ran the whole transient (the most any point
    ran), how many were computed again because the record disagreed, how many ran their
    whole maximum without settling and yet carry a periodic label (and the least and most
    periods they ran: the spec's maximum, or the floor of ``min_mesh_periods``); None for a
    file before the rule or a campaign of limit searches."""
    periods = camp["transient_periods"]
    settled = camp["settled"]
    done = (camp["status"] == 1) & (periods >= 0)
    if not done.any():
        return None
    p = periods[done]
    from .point import RAN_FULL

    reran = np.array([RAN_FULL in str(r) for r in np.ravel(camp["reason"])],
                     dtype=bool).reshape(np.shape(done))
    again = int(np.sum(done & reran))
    # a periodic label on a transient that ran to its maximum without settling: an approach
    # slower than the rule's bound, whose label a longer transient may still change (not one
    # computed again with the whole transient: counted above, for another reason)
    unsettled = done & (settled == 0) & ~reran & bool(camp.spec.settle)
    periodic = np.array([motion_class(str(lab)) in ("period-1", "period-2", "period-n")
                         for lab in np.ravel(camp["label"][unsettled])], dtype=bool)
    ran = periods[unsettled][periodic]  # each its own maximum (the spec's, or the floor)
    return {"settle": bool(camp.spec.settle), "points": int(done.sum()),
            "settled": int(np.sum(settled[done] == 1)), "min": int(p.min()),
            "median": float(np.median(p)), "max": int(p.max()),
            "at_most": int(np.sum(p == p.max())), "run_again": again,
            "unsettled_periodic": int(ran.size),
            "unsettled_periodic_ran": [int(ran.min()), int(ran.max())] if ran.size else None}
