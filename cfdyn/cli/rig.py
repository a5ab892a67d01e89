"""``cfdyn compare``: a measured signal against the model at the same speed."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from .common import (
    ConfigOpt,
    JsonOpt,
    ModelOpt,
    PlotOpt,
    SetOpt,
    app,
    gather_values,
    plot_path,
    print_json,
    reports_errors,
)


@app.command()
@reports_errors
def compare(
    measured: Annotated[Path, typer.Option(
        help="Measured signal: a .csv (a 'time [s]' column, channels 'name [unit]') or a "
             ".wav file.")],
    rpm: Annotated[float | None, typer.Option(
        help="Pinion speed [rpm] (default: the tachometer's mean speed).")] = None,
    observable: Annotated[str, typer.Option(
        help="The model's observable compared (ax1, ay1, dte, mesh_force, ...).")] = "ax1",
    channel: Annotated[str | None, typer.Option(
        help="The measured channel (default: the one named as the observable).")] = None,
    tach: Annotated[str | None, typer.Option(
        help="Tachometer channel, one pulse a pinion turn (order tracking follows a "
             "drifting speed).")] = None,
    unit: Annotated[list[str] | None, typer.Option(
        help="CHANNEL=UNIT: the unit of a channel (m/s^2 or g, um, mm/s, N) where the file "
             "does not say it.")] = None,
    model: ModelOpt = "bending-torsion",
    set_: SetOpt = None,
    config: ConfigOpt = None,
    max_order: Annotated[float, typer.Option(
        help="Mesh orders compared (pinion orders 1 to max_order z1).")] = 4.0,
    tolerance: Annotated[float, typer.Option(
        help="Largest spectral distance (relative rms difference of the order lines) called "
             "agreement.")] = 0.05,
    plot: PlotOpt = None,
    as_json: JsonOpt = False,
):
    """Compare a measured signal with the model at the same speed and in the same units:
    order tracking and averaging over pinion turns, waveforms and order spectra, a distance."""
    from ..api import compare as run_compare
    from ..api import model as make_model
    from ..errors import ParameterError
    from ..rig.signals import read_signal

    plot = plot_path(plot)
    units = {}
    for item in unit or []:
        if "=" not in item:
            raise ParameterError(f"option '--unit' = {item!r} is not of the form CHANNEL=UNIT")
        name, text = item.split("=", 1)
        units[name.strip()] = text.strip()
    signal = read_signal(measured, units=units)
    inst = make_model(model, **gather_values(config, set_))
    c = run_compare(signal, inst, rpm=rpm, observable=observable, channel=channel, tach=tach,
                    max_order=max_order, tolerance=tolerance)
    if plot is not None:
        from ..plotting.captions import model_caption
        from ..plotting.rig import plot_comparison

        plot_comparison(c, plot, title=f"{measured}; " + model_caption(inst, "rpm"))
    if as_json:
        print_json(c.as_dict() | {"figure": None if plot is None else str(plot)})
        return
    from ..quantities import display_unit

    typer.echo(f"{measured}: {c.observable} at {c.rpm:,.1f} rpm, {c.turns} pinion turns "
               f"averaged: spectral distance {c.distance:.4f} (noise alone "
               f"{c.noise_distance:.4f}), waveform distance {c.waveform_distance:.4f}: "
               + ("agrees" if c.agrees else "differs") + f" (tolerance {c.tolerance:g})")
    for line in c.as_dict()["lines"]:
        typer.echo(f"  pinion order {line['pinion_order']:5.0f} ({line['mesh_order']:.3f} mesh "
                   f"orders): measured {line['measured']:.4g}, model {line['model']:.4g} "
                   f"{display_unit(c.unit)}")
    if plot is not None:
        typer.echo(f"figure written to {plot}")
