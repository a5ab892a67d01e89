"""Step-size study behind the default steps per mesh period (docs/accuracy.md).

For the default gear at several omega_h: the largest error of delta/b over the 10th forcing
period against DOP853 restarted at every backlash kink (rtol 1e-12), for several steps per mesh
period, and the observed order (slope of log error against log dt).
"""

import sys

import numpy as np

from cfdyn.integrate.reference import solve_reference_piecewise
from cfdyn.models import build_system
from cfdyn.models.base import default_steps_per_mesh
from cfdyn.response import simulate

PERIODS = 10


def delta_series(system, y, t):
    tab = np.empty((1, 3, system.table.shape[2]))
    out = np.empty(len(t))
    for i, ti in enumerate(t):
        tab[0, 0] = system.coefficients_at(ti)
        out[i] = system.model.observe(np.ascontiguousarray(y[:, i]), tab, 0, 0, system.prm)[0]
    return out


def study(omega_h, ns, model="bending-torsion"):
    base = 60
    ref_sys = build_system(model, omega_h, steps_per_mesh=base)
    t_eval = (np.arange(ref_sys.steps_per_period) * ref_sys.dt
              + (PERIODS - 1) * ref_sys.forcing_period)
    t, y = solve_reference_piecewise(ref_sys, ref_sys.static_state,
                                     PERIODS * ref_sys.forcing_period, t_eval)
    d_ref = delta_series(ref_sys, y, t)
    rows = []
    for n in ns:
        s = build_system(model, omega_h, steps_per_mesh=n)
        r = simulate(s, transient=PERIODS - 1, periods=1)
        err = np.max(np.abs(r.delta[:: n // base] - d_ref))
        rows.append((n, s.dt, err))
    dts = np.array([r[1] for r in rows])
    errs = np.array([r[2] for r in rows])
    order = np.polyfit(np.log(dts), np.log(errs), 1)[0]
    return d_ref.min(), rows, order


if __name__ == "__main__":
    cases = [float(x) for x in sys.argv[1:]] or [0.1, 0.3, 0.42, 0.7]
    print("| omega_h | min delta/b | steps/mesh | dt | max error of delta/b | order |")
    print("| --- | --- | --- | --- | --- | --- |")
    for w in cases:
        ns = [60, 120, 240, 480]
        d = default_steps_per_mesh(w)
        if d % 60 == 0 and d not in ns:
            ns.append(d)
        ns = sorted(ns)
        dmin, rows, order = study(w, ns)
        for i, (n, dt, err) in enumerate(rows):
            mark = " (default)" if n == d else ""
            print(f"| {w:g} | {dmin:.3f} | {n}{mark} | {dt:.4f} | {err:.2e} | "
                  f"{f'{order:.2f}' if i == 0 else ''} |")
