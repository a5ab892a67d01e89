"""Panel studies: the paper's figures, one column per compared value.

A spec with ``task = "panels"`` lists the values the paper compares (one axis, e.g. k in
{0.1, 0.2, 0.3} for Fig. 6).  For each value: the steady response after ``transient`` forcing
periods, drawn as the paper draws it (time history chart, delta/b against tau; phase diagram,
d(delta/b)/dtau against delta/b) plus the Poincare section at the forcing period and the
spectrum, which decide the motion type; the classification with its evidence goes into the
column title and into a JSON summary.  Records are stored in HDF5 beside the figure.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..analysis.classify import classify
from ..analysis.poincare import stroboscopic
from ..analysis.spectrum import record_spectrum
from ..errors import CfdynError
from ..io.records import write_record
from ..simulate import simulate
from .point import point_system


def run_panels(spec, out_png: Path, data_dir: Path | None = None, caption: str = "") -> dict:
    """Compute every case and draw the figure; returns the summary (also written as JSON)."""
    from ..plotting.panel import plot_section, plot_spectrum
    from ..plotting.response import plot_phase_diagram, plot_time_history, plt

    axis = spec.axes[0]
    cases = []
    for v in axis.values:
        case = {axis.name: v}
        try:
            system = point_system(spec, {axis.name: v})
        except CfdynError as exc:
            case["skipped"] = str(exc)
            cases.append(case)
            continue
        P = system.mesh_per_period
        # at least 12 mesh periods drawn and 36 in the spectrum (k = 0: P = 1)
        rec = simulate(system, transient=spec.transient,
                       periods=max(spec.record, -(-12 // P)))
        long = simulate(system, transient=0, periods=max(spec.record, -(-36 // P)),
                        y0=rec.final_state)
        sec = stroboscopic(system, transient=0, periods=60, y0=rec.final_state)
        spec_ = record_spectrum(long)
        c = classify(system, transient=spec.transient, periods=120, lyapunov=True)
        if data_dir is not None:
            data_dir.mkdir(parents=True, exist_ok=True)
            write_record(data_dir / f"{out_png.stem}_{axis.name}_{v:g}.h5", rec,
                         extra={"classification": c.as_dict()})
        case.update({"omega_h": system.omega_h, "rpm": system.rpm, "record": rec,
                     "section": sec, "spectrum": spec_,
                     "peaks": spec_.peaks(system.pinion_teeth, n=6),
                     "classification": c.as_dict()})
        cases.append(case)
    shown = [c for c in cases if "record" in c]
    n = max(1, len(shown))
    fig, axes = plt.subplots(4, n, figsize=(4.6 * n, 14), constrained_layout=True,
                             squeeze=False)
    for j, c in enumerate(shown):
        rec, cl = c["record"], c["classification"]
        plot_time_history(rec.tau, rec.delta, ax=axes[0, j], color="C0")
        rpm = "" if c["rpm"] is None else f" ({c['rpm']:,.0f} rpm)"
        lam = cl["lyapunov_per_period"]
        head = "" if axis.name == "omega_h" else f"{axis.name} = {c[axis.name]:g}, "
        axes[0, j].set_title(
            f"{head}$\\omega_h$ = {c['omega_h']:g}{rpm}\n"
            f"{cl['label']}, {cl['contact'].get('regime', '')}"
            + ("" if lam is None else f", $\\lambda_1 T$ = {lam:.2g}"), fontsize=9)
        plot_phase_diagram(rec.delta, rec.ddelta, ax=axes[1, j], color="C0")
        plot_section(c["section"], ax=axes[2, j], orbit=(rec.delta, rec.ddelta))
        axes[2, j].set_title("section at the forcing period", fontsize=9)
        plot_spectrum(c["spectrum"], ax=axes[3, j], peaks=c["peaks"], max_order=4.0)
        axes[3, j].set_title("spectrum of delta/b", fontsize=9)
    skipped = [f"{axis.name} = {c[axis.name]:g}: {c['skipped']}" for c in cases
               if "skipped" in c]
    import textwrap

    width = max(60, 45 * n)
    lines = [w for part in caption.split("\n") for w in textwrap.wrap(part, width)]
    lines += textwrap.wrap("not shown: " + "; ".join(s[:140] for s in skipped), width) \
        if skipped else []
    fig.suptitle("\n".join(lines), fontsize=9)
    out_png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out_png, dpi=110)
    plt.close(fig)
    summary = {"figure": str(out_png), "axis": axis.name, "cases": [
        {k: (float(v) if isinstance(v, (float, np.floating)) else v) for k, v in c.items()
         if k in (axis.name, "omega_h", "rpm", "skipped")}
        | ({"classification": {k: v for k, v in c["classification"].items()
                               if k not in ("omega_h", "rpm")},
            "peaks": c["peaks"]} if "record" in c else {})
        for c in cases]}
    out_png.with_suffix(".json").write_text(json.dumps(summary, indent=2, default=float))
    return summary
