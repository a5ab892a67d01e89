"""Branch switching at a period doubling, and the end of a switched branch where it rejoins
the orbit it came from.

At a period doubling of the period-n branch the period-2n branch starts from the orbit there
displaced along the critical (multiplier -1) eigenvector, and is continued like any branch,
recursively up to ``Settings.max_period``, so a cascade can be followed.  A switched branch
that passes back through a period doubling of its parent (the other end of a bubble)
collapses onto the half-period orbit: it ends there (``collapsed``).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..errors import CfdynError
from . import floquet
from .arclength import FROM_SCRATCH, branch_point, correct, reoriented
from .branch import Branch, SpecialPoint
from .floquet import PERIOD_DOUBLING
from .runs import run_orbit

REJOIN = 1e-6  # P^(n/2)(y) - y below this times the scale: a period-n orbit is period n/2
FIRST_STEPS = (1e-2, 3e-3, 1e-3)  # the first step off the period-n orbit, times the scale


def switch(parent_fam, parent: Branch, sp: SpecialPoint, cfg, follow, record) -> Branch:
    """The period-2n branch born at the period doubling ``sp`` of ``parent``, continued by
    ``follow(family, branch, first point, settings)`` (the caller's stepping loop) after its
    first point is stored by ``record(family, branch, point)``."""
    fam = parent_fam.doubled()
    fam.steps = sp.steps_per_mesh or fam.steps
    fam.cost = 0
    child = Branch(parent.model, parent.parameter_name, fam.period, origin=sp)
    q = sp.parameter / fam.width
    u_star = np.concatenate([sp.state, [q]])
    where = f"{parent.parameter_name} = {sp.parameter:.8g}"
    try:
        M1 = run_orbit(fam.system(q), sp.state, parent_fam.period, tangent=True).monodromy
        v = floquet.flip_vector(M1)
    except CfdynError as exc:
        child.stop_reason = f"no switch at the period doubling at {where}: {exc}"
        child.failed = True
        return child
    t = np.concatenate([v, [0.0]])
    scale = fam.system(q).scale
    first = None
    for ds in (f * scale for f in FIRST_STEPS):
        step = correct(fam, u_star + ds * t, t, u_star, ds, cfg.tol, None, FROM_SCRATCH)
        if step is None:
            continue
        u, M, s, _, _ = step
        # converged back onto the period-n orbit: not the new branch
        try:
            half = run_orbit(s, u[:-1], parent_fam.period).end
        except CfdynError:
            continue
        if np.max(np.abs(half - u[:-1])) > 1e3 * cfg.tol * s.scale:
            try:
                first = branch_point(fam, u, M, s, t)
            except CfdynError:
                continue
            break
    if first is None:
        child.stop_reason = (f"no period-{fam.period} orbit found next to the period "
                             f"doubling at {where}")
        child.failed = True
        return child
    # continue away from the period-n orbit: the parameter goes where the new branch goes
    heading = 1.0 if first.u[-1] >= q else -1.0
    if first.t[-1] * heading < 0:
        first = reoriented(first)
    record(fam, child, first)
    pds = tuple(p.parameter for p in parent.special if p.kind == PERIOD_DOUBLING)
    follow(fam, child, first, dataclasses.replace(cfg, direction=heading, rejoin=pds,
                                                  switched=True))
    return child


def collapsed(fam, pt, cfg):
    """On a switched branch: None while ``pt`` is an orbit of the full period; where it has
    collapsed onto the half-period orbit it came from (the branch passed back through a
    period doubling of its parent: the other end of a bubble), ``(parameter, the words
    saying where)``."""
    if not cfg.switched or fam.period % 2:
        return None
    try:
        half = run_orbit(pt.system, pt.u[:-1], fam.period // 2).end
    except CfdynError:
        return None
    finally:
        fam.cost += fam.period // 2
    if np.max(np.abs(half - pt.u[:-1])) > REJOIN * pt.system.scale:
        return None
    p = float(pt.u[-1] * fam.width)
    if not cfg.rejoin:
        return p, f" near {fam.name} = {p:.8g}"
    where = min(cfg.rejoin, key=lambda r: abs(r - p))
    return where, f" at its period doubling at {fam.name} = {where:.8g}"


__all__ = ["collapsed", "switch"]
