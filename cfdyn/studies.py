"""Studies: campaign specs run into a results folder (``cfdyn campaign run SPEC|FOLDER``).

A study is one spec file: it is computed when new, resumed when interrupted, and only redrawn
when finished; its figure goes to ``RESULTS/STEM.png``, its JSON summary to
``RESULTS/STEM.json`` and its HDF5 data to ``RESULTS/data/STEM.h5``.  This module joins the
store (``cfdyn.campaign``) and the figures (``cfdyn.plotting``); neither knows the other.
"""

from __future__ import annotations

import dataclasses
import json
import math
import re
from collections.abc import Callable
from pathlib import Path

from .errors import ParameterError


def finite_json(x):
    """``x`` with NaN and infinities as None (JSON has no NaN)."""
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, (list, tuple)):
        return [finite_json(v) for v in x]
    if isinstance(x, dict):
        return {k: finite_json(v) for k, v in x.items()}
    return x


def spec_files(spec_path: Path) -> list[Path]:
    """The spec file, or every ``*.toml`` of a folder in name order."""
    spec_path = Path(spec_path)
    if spec_path.is_dir():
        files = sorted(spec_path.glob("*.toml"))
        if not files:
            raise ParameterError(f"folder '{spec_path}' holds no *.toml campaign specs")
        return files
    if spec_path.is_file():
        return [spec_path]
    raise ParameterError(f"campaign spec '{spec_path}': no such file or folder")


def _figure_study(spec, stem: str, results: Path, png: Path) -> dict:
    """A study computed whole each time into its figure and JSON: the paper's response panels
    (``task = "panels"``, records kept in ``RESULTS/data``) or the housing vibration
    (``task = "vibration"``)."""
    from .plotting.captions import campaign_caption

    axis = spec.axes[0].name
    if spec.task == "panels":
        from .campaign.panels import compute_panels, panels_summary
        from .plotting.panels import draw_panels

        cases = compute_panels(spec, data_dir=results / "data", stem=stem)
        draw, summarise = draw_panels, panels_summary
    else:
        from .campaign.vibration import compute_vibration, vibration_summary
        from .plotting.vibration import draw_vibration

        cases = compute_vibration(spec)
        draw, summarise = draw_vibration, vibration_summary
    png.parent.mkdir(parents=True, exist_ok=True)
    draw(cases, axis, f"{spec.name}\n{campaign_caption(spec)}", png)
    summary = {"figure": str(png), **summarise(cases, axis)}
    png.with_suffix(".json").write_text(json.dumps(finite_json(summary), indent=2,
                                                   default=float))
    return summary


def run_study(spec_file: Path, results: Path, workers=None, force: bool = False,
              run: Callable | None = None) -> dict:
    """Run (or resume, or only redraw) one spec into ``results``; returns its summary.

    ``run(path, state, workers)`` runs a campaign (default ``cfdyn.campaign.run_campaign``;
    the CLI passes one with a progress bar).
    """
    from .campaign import load_campaign, load_spec, new_campaign, open_campaign, run_campaign
    from .campaign.runner import unfinished
    from .campaign.summary import campaign_summary
    from .plotting.campaign_figures import campaign_figures

    spec_file, results = Path(spec_file), Path(results)
    spec = load_spec(spec_file)
    text = spec_file.read_text()
    png = results / f"{spec_file.stem}.png"
    if spec.task in ("panels", "vibration"):  # computed each time, no HDF5 campaign
        return _figure_study(spec, spec_file.stem, results, png)
    out = results / "data" / f"{spec_file.stem}.h5"
    if out.exists():
        data = load_campaign(out)
        # the transient rule changes no result (cfdyn.analysis.settling): where the study's
        # text does not name it, a file of the study computed by the other rule is the study's
        named = re.search(r"^\s*settle\s*=", text, re.M) is not None
        if (data.spec if named else dataclasses.replace(data.spec, settle=spec.settle)) != spec:
            if not force:
                raise ParameterError(
                    f"campaign file '{out}' holds another spec than '{spec_file}': remove it "
                    "or pass --force to recompute")
            from .campaign.lock import WriterLock, journal_path

            with WriterLock(out):  # never under a run that is writing it
                out.unlink()
                journal_path(out).unlink(missing_ok=True)
            data = new_campaign(out, spec, spec_text=text)
    else:
        data = new_campaign(out, spec, spec_text=text)
    if unfinished(data):
        (run or (lambda p, d, w: run_campaign(p, d, workers=w)))(out, data, workers)
    camp = open_campaign(out)
    files = campaign_figures(camp, png)
    summary = campaign_summary(camp)
    summary["figures"] = [str(f) for f in files]
    from .campaign.speed_quantities import has_quantities, quantities_summary

    if has_quantities(camp):
        summary["quantities"] = quantities_summary(camp)
    png.with_suffix(".json").write_text(json.dumps(finite_json(summary), indent=2,
                                                   default=float))
    return summary
