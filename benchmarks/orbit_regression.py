"""Located values and costs of the orbit solvers, recorded and compared across versions.

Every located value of the cases the suite relies on: the limits and onsets of 23 gears
(``cfdyn limit``, the grazing method), the special points of the Duffing cascade, the
light-damping sdof pair's folds and the approach to their cusp, the bubble of the
half-damped gear, the default gear's branch (``cfdyn continue``), the reverse-contact limit
followed in k for n1 = 1, 2, 3 (the k x n1 chart) and the sdof folds followed in zeta.  With
each case its wall time, its points and the kernel runs it made (state runs and tangent runs,
counted at the model's drivers, so the count means the same for any version of the solvers).

    python benchmarks/orbit_regression.py --record new.json          # this checkout
    python benchmarks/orbit_regression.py --compare old.json new.json
    python benchmarks/orbit_regression.py --against REV [--cases ...] # REV and this checkout
                                                                      # in one run, compared
    python benchmarks/orbit_regression.py --against-tree DIR          # REV checked out in DIR

``--against`` checks REV out into a temporary work tree, records it there and here in turn
(each in its own process, its kernels compiled before the clock starts) and prints the
comparison: the largest difference of the located values (the acceptance rule of issue 22:
1e-9), the time and the kernel runs per point of each case before and after.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent

LIGHT = dict(zeta=0.02, e_r=0.1, F_m=0.1, kappa="", psi="")  # the light-damping sdof pair
HALF_DAMPED = dict(c_m=1250.0, c_x1=1130.0, c_y1=1055.0, c_x2=8000.0, c_y2=7750.0, e_r=1e-5)


def _gears():
    """The gears of the limit comparison (docs/orbits.md): k 0-0.3 x n1 1-3 where the geometry
    is valid, T2 100-1500 N m, the torsional model and two sdof cases."""
    import cfdyn
    from cfdyn.errors import GeometryError

    cases = []
    for k in (0.0, 0.05, 0.1, 0.15, 0.2, 0.3):
        for n1 in (1, 2, 3):
            try:
                cfdyn.model("bending-torsion", k=k, n1=n1)
            except GeometryError:
                continue
            cases.append(("bending-torsion", {"k": k, "n1": n1}))
    cases += [("bending-torsion", {"T2": t}) for t in (100.0, 300.0, 500.0, 900.0, 1100.0,
                                                        1500.0)]
    cases += [("bending-torsion", {}), ("torsional", {}), ("sdof", {}), ("sdof", LIGHT)]
    return cases


# --------------------------------------------------------------------------- kernel runs
class RunCounter:
    """Counts the calls of every registered model's state driver (``integrate``) and
    variational driver (``integrate_variational``) and the RK4 steps they take."""

    def __init__(self):
        from cfdyn.models import REGISTRY

        self.counts = {"state_runs": 0, "state_steps": 0, "tangent_runs": 0,
                       "tangent_steps": 0}
        for model in REGISTRY.values():
            for attr, kind in (("integrate", "state"), ("integrate_variational", "tangent")):
                object.__setattr__(model, attr, self._counted(getattr(model, attr), kind))

    def _counted(self, kernel, kind):
        def counted(*args):
            self.counts[f"{kind}_runs"] += 1
            self.counts[f"{kind}_steps"] += int(args[3])  # n_steps, after (y, table, j0)
            return kernel(*args)
        return counted

    def take(self):
        out = dict(self.counts)
        for k in self.counts:
            self.counts[k] = 0
        return out


# --------------------------------------------------------------------------- the cases
def _special(branch):
    """Every located point of a branch tree: [(path, period, kind, parameter, [min delta/b])]:
    the parameter is compared; min delta/b is kept for reading, not compared (at a fold the
    orbit moves infinitely fast with the parameter, so a located fold 5e-11 away moves min
    delta/b by 4e-8)."""
    out = []
    for path, b in branch.tree():
        for sp in b.special:
            out.append([str(path), int(b.period), sp.kind, float(sp.parameter),
                        [float(sp.min_delta)]])
    return out


def _points(branch):
    return sum(len(b) for _, b in branch.tree())


def case_limits():
    import cfdyn

    values, points = [], 0
    for name, v in _gears():
        res = cfdyn.limit(cfdyn.model(name, **v))
        label = name + "".join(f" {k}={x}" for k, x in v.items())
        for bnd in res.boundaries:
            values.append([label, bnd.kind, bnd.direction,
                           None if bnd.omega_h is None else float(bnd.omega_h)])
        points += 4
    return values, points


def case_duffing():
    import cfdyn

    m = cfdyn.model("duffing", delta=0.3, alpha=-1.0, beta=1.0, omega=1.2, gamma=0.2)
    b = cfdyn.continuation(m, "gamma", 0.20, 0.2925, switch=True)
    return _special(b), _points(b)


def case_sdof_folds():
    import cfdyn

    b = cfdyn.continuation(cfdyn.model("sdof", **LIGHT), "omega_h", 0.40, 0.80)
    values, points = _special(b), len(b)
    for zeta, lo, hi in ((0.145, 0.75, 0.76), (0.1494, 0.757, 0.759), (0.1497, 0.757, 0.759)):
        c = cfdyn.continuation(cfdyn.model("sdof", **{**LIGHT, "zeta": zeta}), "omega_h", lo,
                               hi, steps_per_mesh=380)
        values += [[f"zeta={zeta}", *v[1:]] for v in _special(c)]
        points += len(c)
    return values, points


def case_bubble():
    import cfdyn

    b = cfdyn.continuation(cfdyn.model("bending-torsion", **HALF_DAMPED), "omega_h", 1.22,
                           1.25, switch=True)
    return _special(b), _points(b)


def case_default_branch():
    import cfdyn

    b = cfdyn.continuation(cfdyn.model("bending-torsion"), "omega_h", 0.1, 1.5)
    return _special(b), len(b)


def case_arclength_branch():
    """The default gear's branch on the arclength throughout (``fast=False``, the default
    before issue 22): the corrector compared like for like."""
    import cfdyn

    b = cfdyn.continuation(cfdyn.model("bending-torsion"), "omega_h", 0.1, 1.5, fast=False)
    return _special(b), len(b)


def case_k_chart():
    import cfdyn

    values, points = [], 0
    for label, c in cfdyn.limit_curves(cfdyn.model("bending-torsion"), "k", 0.0, 0.3,
                                       points=16, by=("n1", [1, 2, 3])):
        values += [[label, float(q), float(w)] for q, w in zip(c.values, c.omega_h,
                                                               strict=True)]
        points += len(c)
    return values, points


def case_fold_curves():
    import cfdyn

    values, points = [], 0
    curves = cfdyn.fold_curves(cfdyn.model("sdof", **LIGHT), "zeta", 0.02, 0.2, points=19,
                               omega_range=(0.35, 0.9))
    for i, c in enumerate(curves):
        values += [[f"fold {i}", float(q), float(w)] for q, w in zip(c.values, c.omega_h,
                                                                     strict=True)]
        points += len(c)
    return values, points


CASES = {"limits": case_limits, "duffing": case_duffing, "sdof_folds": case_sdof_folds,
         "bubble": case_bubble, "default_branch": case_default_branch,
         "arclength_branch": case_arclength_branch,
         "k_chart": case_k_chart, "fold_curves": case_fold_curves}


def _warm():
    """Compile (or load) the drivers the cases use, before any clock starts."""
    import cfdyn

    for name, v in (("bending-torsion", {}), ("torsional", {}), ("sdof", {}),
                    ("duffing", dict(gamma=0.2))):
        orbit = cfdyn.periodic_orbit(cfdyn.model(name, **v), settle=5)
        cfdyn.continuation(cfdyn.model(name, **v), "omega_h" if name != "duffing" else
                           "gamma", *((0.3, 0.31) if name != "duffing" else (0.2, 0.201)),
                           y0=orbit.state, max_points=3)


def record(names):
    import cfdyn

    _warm()
    counter = RunCounter()
    out = {"cfdyn": str(Path(cfdyn.__file__).resolve().parent), "cases": {}}
    for name in names:
        counter.take()
        t0 = time.perf_counter()
        values, points = CASES[name]()
        out["cases"][name] = {"seconds": time.perf_counter() - t0, "points": points,
                              "values": values, **counter.take()}
        print(f"  {name}: {out['cases'][name]['seconds']:.1f} s, {points} points",
              file=sys.stderr, flush=True)
    return out


# --------------------------------------------------------------------------- comparison
def _numbers(values):
    """The located numbers of a case, keyed by their labels (the strings and integers)."""
    keyed = {}
    for row in values:
        key = tuple(x for x in row if isinstance(x, str | int) and not isinstance(x, bool))
        nums = [x for x in row if isinstance(x, float) or x is None]
        k, i = key, 0
        while k in keyed:  # repeated labels (two folds on one branch): in order
            i += 1
            k = (*key, i)
        keyed[k] = nums
    return keyed


def compare(old, new, tol=1e-9):
    """Rows of the comparison table and whether every located value agrees within ``tol``."""
    rows, ok = [], True
    for name in new["cases"]:
        if name not in old["cases"]:
            continue
        a, b = old["cases"][name], new["cases"][name]
        ka, kb = _numbers(a["values"]), _numbers(b["values"])
        missing = sorted(set(ka) ^ set(kb))
        worst = 0.0
        for key in set(ka) & set(kb):
            for x, y in zip(ka[key], kb[key], strict=True):
                if (x is None) != (y is None):
                    worst = np.inf
                elif x is not None:
                    worst = max(worst, abs(x - y))
        agree = not missing and worst <= tol
        ok &= agree
        runs = [(c["state_runs"] + c["tangent_runs"]) / max(c["points"], 1) for c in (a, b)]
        tangent = [c["tangent_runs"] / max(c["points"], 1) for c in (a, b)]
        rows.append(f"| {name} | {len(kb)} | {worst:.1e} | {len(missing)} | "
                    f"{a['seconds']:.1f} / {b['seconds']:.1f} | "
                    f"{a['points']} / {b['points']} | {runs[0]:.2f} / {runs[1]:.2f} | "
                    f"{tangent[0]:.2f} / {tangent[1]:.2f} | {'yes' if agree else 'NO'} |")
        for key in missing[:5]:
            rows.append(f"|   only in {'new' if key in kb else 'old'}: {key} | | | | | | | | |")
    head = ["| case | located values | largest difference | unmatched | seconds before / "
            "after | points before / after | kernel runs a point before / after | tangent "
            "runs a point before / after | within 1e-9 |",
            "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    return head + rows, ok


def _record_in(tree: Path, names, out: Path):
    env = {**os.environ, "PYTHONPATH": str(tree)}
    subprocess.run([sys.executable, str(Path(__file__).resolve()), "--record", str(out),
                    "--cases", *names], cwd=tree, env=env, check=True)
    return json.loads(out.read_text())


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--record", metavar="OUT", help="record this checkout's values to OUT")
    ap.add_argument("--compare", nargs=2, metavar=("OLD", "NEW"))
    ap.add_argument("--against", metavar="REV", help="record REV and this checkout, compare")
    ap.add_argument("--against-tree", metavar="DIR", help="as --against, REV checked out in DIR "
                    "already (its kernels compiled there stay cached between runs)")
    ap.add_argument("--cases", nargs="+", choices=list(CASES), default=list(CASES))
    ap.add_argument("--keep", metavar="DIR", help="with --against: keep both records in DIR")
    args = ap.parse_args(argv)
    if args.record:
        Path(args.record).write_text(json.dumps(record(args.cases), indent=1))
        return 0
    if args.compare:
        old, new = (json.loads(Path(p).read_text()) for p in args.compare)
    elif args.against_tree:
        keep = Path(args.keep or tempfile.mkdtemp())
        keep.mkdir(parents=True, exist_ok=True)
        print(f"before: {args.against_tree}", file=sys.stderr)
        old = _record_in(Path(args.against_tree), args.cases, keep / "before.json")
        print("after: this checkout", file=sys.stderr)
        new = _record_in(ROOT, args.cases, keep / "after.json")
    elif args.against:
        with tempfile.TemporaryDirectory() as tmp:
            tree = Path(tmp) / "before"
            subprocess.run(["git", "worktree", "add", "--detach", str(tree), args.against],
                           cwd=ROOT, check=True, capture_output=True)
            try:
                keep = Path(args.keep or tmp)
                keep.mkdir(parents=True, exist_ok=True)
                print(f"before: {args.against}", file=sys.stderr)
                old = _record_in(tree, args.cases, keep / "before.json")
                print("after: this checkout", file=sys.stderr)
                new = _record_in(ROOT, args.cases, keep / "after.json")
            finally:
                subprocess.run(["git", "worktree", "remove", "--force", str(tree)], cwd=ROOT,
                               check=False, capture_output=True)
    else:
        ap.error("one of --record, --compare, --against")
    rows, ok = compare(old, new)
    print("\n".join(rows))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
