"""``cfdyn waterfall``: waterfall and Campbell diagrams from a sweep campaign's stored
spectra."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from .common import JsonOpt, PlotOpt, app, plot_path, print_json, reports_errors


@app.command()
@reports_errors
def waterfall(
    file: Annotated[Path, typer.Argument(help="Sweep campaign HDF5 file (bifurcation --out, "
                                              "campaign run).")],
    observable: Annotated[str, typer.Option(
        help="Stored spectrum: dte, mesh_force, ax1, ay1, ax2 or ay2 by default.")] = "ax1",
    orders: Annotated[str, typer.Option(
        help="mesh or pinion (waterfall over orders), or hz (Campbell diagram).")] = "mesh",
    branch: Annotated[str, typer.Option(help="up, down or a branch number.")] = "up",
    g: Annotated[bool, typer.Option("--g", help="Accelerations in g instead of m/s^2.")]
    = False,
    decades: Annotated[float, typer.Option(help="Decades of the log colour scale.")] = 5.0,
    plot: PlotOpt = None,
    as_json: JsonOpt = False,
):
    """Amplitude over speed and order (or Hz) of a stored observable, on a log colour scale,
    with the mesh-harmonic order lines; prints where each harmonic peaks."""
    from .. import validate
    from ..campaign import open_campaign
    from ..campaign.waterfall import summary, waterfall_data
    from ..quantities import display_unit

    plot = plot_path(plot)
    decades = validate.number("--decades", decades, lo=0.5, hi=16.0)
    camp = open_campaign(file)
    data = waterfall_data(camp, observable, orders, branch, g, decades)
    if plot is not None:
        from ..plotting.captions import campaign_caption
        from ..plotting.waterfall import plot_waterfall

        plot_waterfall(data, plot, title=campaign_caption(camp.spec))
    out = summary(data)
    if as_json:
        print_json(out | {"figure": None if plot is None else str(plot)})
        return
    unit = display_unit(data["unit"])
    lo, hi = out["speed_range"]
    speed = "rpm" if data["pinion_teeth"] else camp.axis_name
    typer.echo(f"{file}: spectra of {observable} [{unit}], branch {data['branch']}, "
               f"{lo:,.6g} to {hi:,.6g} {speed}, 0 to {out['orders_range'][1]:g} mesh orders")
    for h in out["harmonics"]:
        typer.echo(f"  {h['harmonic']} x f_m is largest at {h['speed']:,.6g} {speed}: "
                   f"{h['amplitude']:.4g} {unit}")
    for lim in out["limits"]:
        typer.echo(f"  reverse contact (double-sided impact) from {lim['speed']:,.6g} {speed} "
                   f"({lim['direction']})")
    if out["natural_frequency_hz"] is not None:
        typer.echo(f"  natural frequency omega_n / 2 pi = {out['natural_frequency_hz']:,.1f} Hz")
    if plot is not None:
        typer.echo(f"figure written to {plot}")
