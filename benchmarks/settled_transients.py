"""The settled transient against the fixed one, over the four cases of issue 27.

For each case an orbit diagram is computed twice, continued up and down, once with every
point's transient run whole (``settle=False``) and once ending when the response has settled
(``cfdyn.analysis.settling``), on one worker each, and compared point by point:

* paper: the paper's gear over omega_h 0.1-1.5 (one stable orbit everywhere);
* bubble: the paper's gear with all damping halved and the error doubled, across its
  period-doubling bubble at omega_h 1.2306-1.2434 (a stable period-2 orbit inside);
* light sdof: the sdof pair at zeta = 0.02 across its folds at 0.45109 and 0.72912 (the up
  and the down sweep follow different branches: hysteresis);
* Duffing: the double-well Duffing oscillator (delta 0.3, omega 1.2) over gamma 0.20-0.30,
  through its period-doubling cascade into chaos.

Section values are compared at the periodic points (a chaotic attractor's samples depend on
every rounding before them, the continued start state included; there the label is what
must agree).

Printed per case: points, the points whose label, period or contact regime differ, the
largest section difference over the attractor's extent (delta/b), the settled lengths
(quantiles, forcing periods), the points that ran the full transient, and both wall times.

    python benchmarks/settled_transients.py [--small] [--json F]
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HALF_DAMPED = dict(c_m=1250.0, c_x1=1130.0, c_y1=1055.0, c_x2=8000.0, c_y2=7750.0, e_r=1e-5)
LIGHT = dict(zeta=0.02, e_r=0.1, F_m=0.1, kappa="", psi="")
DUFFING = dict(delta=0.3, alpha=-1.0, beta=1.0, omega=1.2, gamma=0.2)

# name -> (model, fixed values, swept parameter, start, stop, points, transient, record)
CASES = {
    "paper": ("bending-torsion", {}, "omega_h", 0.1, 1.5, 200, 180, 20),
    "bubble": ("bending-torsion", HALF_DAMPED, "omega_h", 1.20, 1.27, 71, 180, 40),
    "light sdof": ("sdof", LIGHT, "omega_h", 0.3, 0.9, 121, 400, 100),
    "Duffing": ("duffing", DUFFING, "gamma", 0.20, 0.30, 101, 300, 200),
}
SMALL_POINTS = {"paper": 40, "bubble": 15, "light sdof": 31, "Duffing": 26}


def run_pair(name: str, points: int | None = None, folder=None) -> dict:
    """Both diagrams of case ``name`` and their comparison (module docstring)."""
    import cfdyn

    model, values, param, start, stop, n, transient, record = CASES[name]
    n = points or n
    inst = cfdyn.model(model, **values)
    grid = np.linspace(start, stop, n)
    out, camps = {}, {}
    with tempfile.TemporaryDirectory(dir=folder) as d:
        for settle in (False, True):
            t0 = time.perf_counter()
            camp = cfdyn.sweep(inst, param, grid, Path(d) / f"{int(settle)}.h5",
                               direction="both", transient=transient, record=record,
                               workers=1, settle=settle)
            out[f"seconds_{'settled' if settle else 'fixed'}"] = time.perf_counter() - t0
            camps[settle] = camp.to_xarray().load()
    return {"case": name, "points": int(2 * n), **compare(camps[False], camps[True]), **out}


def compare(fixed, settled) -> dict:
    """Point-by-point differences of two orbit campaigns' datasets (same axes)."""
    same = {k: bool((fixed[k] == settled[k]).all()) for k in ("label", "period", "regime")}
    differ = int(((fixed.label != settled.label) | (fixed.period != settled.period)
                  | (fixed.regime != settled.regime)).sum())
    # the attractor's extent in delta/b: its range over the record (the size the
    # classification's repeat test uses); a periodic point's sections as the same cycle,
    # entered at any of its n phases (a start state that differs, after a point that did not
    # settle in either run, may land on the orbit at another phase); a chaotic attractor's
    # samples depend on every rounding before them (the continued start state included)
    extent = (fixed.max_delta - fixed.min_delta).values
    rel = np.full(extent.shape, np.nan)
    shifted = 0
    for idx in np.ndindex(extent.shape):
        n = int(fixed.period.values[idx])
        if n <= 0 or int(settled.period.values[idx]) != n:
            continue
        d, shift = cycle_distance(fixed.sections.values[idx], settled.sections.values[idx], n)
        rel[idx] = d / (extent[idx] if extent[idx] > 0 else 1.0)
        shifted += shift != 0
    periods = settled.transient_periods.values.ravel()
    return {"labels_periods_regimes_equal": all(same.values()), "points_differing": differ,
            "max_section_difference_over_extent": float(np.nanmax(rel)),
            "periodic_points_entered_at_another_phase": int(shifted),
            "settled_points": int((settled.settled.values == 1).sum()),
            "settled_periods_quantiles": {f"{q:g}": float(np.quantile(periods, q))
                                          for q in (0.0, 0.5, 0.9, 1.0)},
            "full_transient_points": int((periods == periods.max()).sum()),
            "max_transient": int(periods.max())}


def cycle_distance(a, b, n: int) -> tuple[float, int]:
    """The smallest largest difference of two section sequences of a period-n orbit over the
    n cyclic shifts of ``b``, and the shift that gives it."""
    a, b = a[np.isfinite(a)], b[np.isfinite(b)]
    m = min(a.size, b.size) - n
    best = min((float(np.max(np.abs(a[:m] - b[k:k + m]))), k) for k in range(n))
    return best


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--small", action="store_true", help="fewer points (the suite's size)")
    ap.add_argument("--json", type=Path, help="write the rows to this file")
    ap.add_argument("--cases", nargs="*", default=list(CASES))
    args = ap.parse_args(argv)
    rows = []
    for name in args.cases:
        r = run_pair(name, SMALL_POINTS[name] if args.small else None)
        rows.append(r)
        q = r["settled_periods_quantiles"]
        print(f"{name:11s} {r['points']:4d} points; differing {r['points_differing']}; "
              f"sections within {r['max_section_difference_over_extent']:.2g} of the extent "
              f"({r['periodic_points_entered_at_another_phase']} at another phase); "
              f"settled {r['settled_points']}, transient min/median/90%/max "
              f"{q['0']:.0f}/{q['0.5']:.0f}/{q['0.9']:.0f}/{q['1']:.0f} periods; fixed "
              f"{r['seconds_fixed']:.1f} s, settled {r['seconds_settled']:.1f} s", flush=True)
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1))
    return 0 if all(r["labels_periods_regimes_equal"] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
