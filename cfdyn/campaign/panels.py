"""Panel studies: the paper's figures, one column per compared value (the computing half).

A spec with ``task = "panels"`` lists the values the paper compares (one axis, e.g. k in
{0.1, 0.2, 0.3} for Fig. 6).  For each value: the steady response after ``transient`` forcing
periods, the Poincare section at the forcing period and the spectrum, which decide the motion
type, and the classification with its evidence.  Records are stored in HDF5 beside the figure.
The figure is drawn by ``cfdyn.plotting.panels.draw_panels``; the store draws nothing.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..analysis.classify import classify
from ..analysis.poincare import stroboscopic
from ..analysis.spectrum import record_spectrum
from ..errors import CfdynError
from ..io.records import write_record
from ..response import simulate
from .point import point_system


def compute_panels(spec, data_dir: Path | None = None, stem: str = "panels") -> list[dict]:
    """Every case of a panels spec: record, section, spectrum, peaks and classification (or
    the reason it was skipped).  Records go to ``data_dir/STEM_AXIS_VALUE.h5``."""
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
            write_record(data_dir / f"{stem}_{axis.name}_{v:g}.h5", rec,
                         extra={"classification": c.as_dict()})
        case.update({"omega_h": system.omega_h, "rpm": system.rpm, "record": rec,
                     "section": sec, "spectrum": spec_,
                     "peaks": spec_.peaks(system.pinion_teeth, n=6),
                     "classification": c.as_dict()})
        cases.append(case)
    return cases


def panels_summary(cases: list[dict], axis_name: str) -> dict:
    """The JSON summary of computed cases: values, classification, peaks, skip reasons."""
    return {"axis": axis_name, "cases": [
        {k: (float(v) if isinstance(v, (float, np.floating)) else v) for k, v in c.items()
         if k in (axis_name, "omega_h", "rpm", "skipped")}
        | ({"classification": {k: v for k, v in c["classification"].items()
                               if k not in ("omega_h", "rpm")},
            "peaks": c["peaks"]} if "record" in c else {})
        for c in cases]}
