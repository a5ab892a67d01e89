"""``cfdyn campaign run|resume|status|show``: studies stored in HDF5."""

from __future__ import annotations

import threading
from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from .common import (
    ClusterOpt,
    JsonOpt,
    PlotOpt,
    QuietOpt,
    SchedulerOpt,
    WorkersOpt,
    campaign_app,
    check_workers,
    open_cluster,
    plot_path,
    print_json,
    reports_errors,
    run_with_progress,
)


def report(camp, as_json: bool, plot: Path | None):
    """Print (or emit as JSON) a campaign's summary and draw its figure when asked."""
    from ..campaign.speed_quantities import has_quantities, quantities_summary
    from ..campaign.summary import campaign_summary
    from ..plotting.campaign_figures import campaign_figures

    files = campaign_figures(camp, plot) if plot is not None else []
    summary = campaign_summary(camp)
    summary["figures"] = [str(f) for f in files]
    if has_quantities(camp):
        summary["quantities"] = quantities_summary(camp)
    if as_json:
        print_json(summary)
        return
    c = camp.counts()
    typer.echo(f"{camp.path}: {c['done']} of {c['total']} points done, {c['failed']} failed, "
               f"{c['pending']} pending")
    for br in summary["branches"]:
        typer.echo(f"  branch {br['direction']} (ic {br['ic']}, axis-2 index {br['index2']}):")
        for r in br["intervals"]:
            rpm = (f" ({r['from_rpm']:,.0f} .. {r['to_rpm']:,.0f} rpm)" if "from_rpm" in r
                   and np.isfinite(r["from_rpm"]) and np.isfinite(r["to_rpm"]) else "")
            typer.echo(f"    {camp.axis_name} {r['from']:.4g} .. {r['to']:.4g}{rpm}: "
                       f"{r['motion']}, {r['contact']}")
    for q in summary.get("quantities", []):
        parts = [f"{name} {q[key]['max']:.4g}{unit} at {q[key]['at_rpm']:,.0f} rpm"
                 for key, name, unit in (("dynamic_factor", "largest K_v", ""),
                                         ("dte_peak_to_peak_um", "DTE", " um p-p"),
                                         ("ax1_peak_m_s2", "ax1", " m/s^2"),
                                         ("ay1_peak_m_s2", "ay1", " m/s^2")) if key in q]
        typer.echo(f"  quantities, branch {q['direction']}: " + "; ".join(parts))
    tr = summary.get("transients")
    if tr:
        how = ("settled transients" if tr["settle"] else "fixed transients")
        typer.echo(f"  {how}: {tr['min']} to {tr['max']} forcing periods (median "
                   f"{tr['median']:g}), {tr['settled']} of {tr['points']} points settled"
                   + (f", {tr['run_again']} computed again with the whole transient (their "
                      "record disagreed)" if tr["run_again"] else ""))
        if tr["settle"] and tr.get("unsettled_periodic"):
            n, (lo, hi) = tr["unsettled_periodic"], tr["unsettled_periodic_ran"]
            typer.echo(f"  {n} point{'s' if n > 1 else ''} labelled periodic ran all "
                       f"{lo if lo == hi else f'{lo} to {hi}'} periods of "
                       f"{'their' if n > 1 else 'its'} maximum without settling (an approach "
                       "slower than 0.95 a period): a longer --transient may change "
                       f"{'their labels' if n > 1 else 'its label'}")
    seams = summary.get("seams")
    if seams:
        typer.echo(f"  {seams['segments']} segments a branch; {seams['checked']} seam checks, "
                   f"{len(seams['failed'])} seams failed and recomputed from the carried state "
                   "(hysteresis)" + ("" if seams["settled"] else "; not all checked yet") + "".join(
                       f"\n    at {camp.axis_name} = {f[camp.axis_name]:.6g} ({f['direction']}): "
                       f"{f['why']}" for f in seams["failed"]))
    for f in files:
        typer.echo(f"figure written to {f}")


def run_and_report(path, data, workers, quiet, as_json, plot):
    """Run a campaign with progress, then report it (the figure modules imported meanwhile,
    on a thread of their own: this process only waits for its workers while they run)."""
    from ..campaign import open_campaign

    if plot is not None:
        from ..interrupts import sigint_blocked

        with sigint_blocked():  # the thread inherits the mask: a Ctrl-C is the main thread's
            threading.Thread(target=_import_figure_modules, daemon=True).start()
    run_with_progress(path, data, workers, quiet or as_json)
    report(open_campaign(path), as_json, plot)


def _import_figure_modules() -> None:
    """Import what ``report`` draws with (matplotlib: most of a second)."""
    import contextlib

    with contextlib.suppress(Exception):  # report imports them again and says what failed
        from ..plotting import campaign_figures, quantities, sweeps  # noqa: F401


@campaign_app.command("run")
@reports_errors
def campaign_run(
    spec_path: Annotated[Path, typer.Argument(help="Campaign spec (TOML) or a folder of "
                                                   "specs (every *.toml, in name order).")],
    # a str, not a Path: typer turns an empty Path into '.', which would hide --results ''
    results: Annotated[str, typer.Option(help="Folder for figures and summaries; HDF5 data "
                                              "goes to RESULTS/data/.")] = "results",
    workers: WorkersOpt = None,
    scheduler: SchedulerOpt = None,
    cluster: ClusterOpt = None,
    force: Annotated[bool, typer.Option(help="Recompute campaigns whose stored spec "
                                             "differs.")] = False,
    quiet: QuietOpt = False,
    as_json: JsonOpt = False,
):
    """Run campaign specs: new ones are computed, interrupted ones resumed, finished ones only
    redrawn.  Figures and JSON summaries go to RESULTS/, HDF5 to RESULTS/data/."""
    import time as _time

    from .. import validate
    from ..studies import run_study, spec_files

    workers = check_workers(workers)
    files = spec_files(spec_path)
    results = validate.output_folder("--results", results)
    open_cluster(scheduler, cluster, workers)

    def run(path, data, w):
        return run_with_progress(path, data, w, quiet or as_json)

    summaries = {}
    for f in files:
        t0 = _time.perf_counter()
        summaries[f.stem] = run_study(f, results, workers, force, run=run)
        summaries[f.stem]["seconds"] = _time.perf_counter() - t0
        if not as_json:
            typer.echo(f"{f}: done in {summaries[f.stem]['seconds']:.1f} s -> "
                       f"{results / (f.stem + '.png')}")
    if as_json:
        print_json(summaries)


@campaign_app.command("resume")
@reports_errors
def campaign_resume(
    file: Annotated[Path, typer.Argument(help="Campaign HDF5 file.")],
    plot: PlotOpt = None,
    workers: WorkersOpt = None,
    scheduler: SchedulerOpt = None,
    cluster: ClusterOpt = None,
    quiet: QuietOpt = False,
    as_json: JsonOpt = False,
):
    """Finish an interrupted campaign without recomputing finished points (on any executor);
    also a stored attractor search (cfdyn attractors --out)."""
    from ..campaign import load_campaign
    from ..campaign.basins import is_basin_file

    workers, plot = check_workers(workers), plot_path(plot)
    if is_basin_file(file):
        from ..api import model, resume_attractors
        from ..campaign.basins import load_basin_search
        from .attractors import report_search

        spec = load_basin_search(file).spec
        executor = open_cluster(scheduler, cluster, workers)
        res = resume_attractors(file, workers=workers, executor=executor)
        report_search(res, model(spec.model, **spec.params), plot, as_json, file)
        return
    data = load_campaign(file)
    check_figures(data.spec, plot)
    open_cluster(scheduler, cluster, workers)
    run_and_report(file, data, workers, quiet, as_json, plot)


@campaign_app.command("status")
@reports_errors
def campaign_status(file: Annotated[Path, typer.Argument(help="Campaign HDF5 file.")],
                    as_json: JsonOpt = False):
    """Points done, failed and pending (journal of an interrupted run included)."""
    from ..campaign import open_campaign
    from ..campaign.seams import seams_settled

    camp = open_campaign(file)
    c = camp.counts()
    segmented = bool(camp.attrs.get("seams"))
    settled = seams_settled(camp.attrs)
    if as_json:
        print_json({"file": str(file), **c, **({"seams_settled": settled} if segmented else {})})
        return
    typer.echo(f"{file}: {c['done']} of {c['total']} done, {c['failed']} failed, "
               f"{c['pending']} pending" + ("; the seams between segments are not checked "
                                            "yet (campaign resume)" if segmented and
                                            not settled else ""))


@campaign_app.command("show")
@reports_errors
def campaign_show(file: Annotated[Path, typer.Argument(help="Campaign HDF5 file.")],
                  plot: PlotOpt = None, as_json: JsonOpt = False):
    """Summarise a campaign (motion and contact intervals per branch) and draw its figure."""
    from ..campaign import open_campaign

    plot = plot_path(plot)
    camp = open_campaign(file)
    check_figures(camp.spec, plot)
    report(camp, as_json, plot)


def check_figures(spec, plot) -> None:
    """Every figure a campaign's ``--plot`` makes (one per value of axis 2 for a two-axis
    orbit diagram) is new: checked before any work, as ``--plot`` itself is."""
    if plot is None:
        return
    from ..plotting.campaign_figures import figure_paths

    for p in figure_paths(spec, plot):
        plot_path(p, "--plot (one of its figures)")
