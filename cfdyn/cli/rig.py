"""``cfdyn compare`` and ``cfdyn fit``: measured signals against the model at the same
speed, and the parameters fitted to them."""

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
    from ..rig.signals import read_signal

    plot = plot_path(plot)
    signal = read_signal(measured, units=_units(unit))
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


def _units(items) -> dict:
    """``--unit CHANNEL=UNIT`` options as a mapping."""
    from ..errors import ParameterError

    units = {}
    for item in items or []:
        if "=" not in item:
            raise ParameterError(f"option '--unit' = {item!r} is not of the form CHANNEL=UNIT")
        name, text = item.split("=", 1)
        units[name.strip()] = text.strip()
    return units


@app.command()
@reports_errors
def fit(
    measured: Annotated[list[Path], typer.Option(
        help="Measured signal (.csv or .wav), once per speed.")],
    free: Annotated[str, typer.Option(
        help="Comma-separated parameters fitted (c_scale, e_r, b, T2, ...), each from its "
             "value in the model (--set).")],
    rpm: Annotated[str | None, typer.Option(
        help="Comma-separated speeds [rpm], one a file (default: each tachometer's mean "
             "speed).")] = None,
    observable: Annotated[str, typer.Option(help="The model's observable fitted.")] = "ax1",
    channel: Annotated[str | None, typer.Option(help="The measured channel.")] = None,
    tach: Annotated[str | None, typer.Option(help="Tachometer channel.")] = None,
    unit: Annotated[list[str] | None, typer.Option(help="CHANNEL=UNIT of a channel.")] = None,
    model: ModelOpt = "bending-torsion",
    set_: SetOpt = None,
    config: ConfigOpt = None,
    max_order: Annotated[float, typer.Option(help="Mesh orders fitted.")] = 4.0,
    plot: PlotOpt = None,
    as_json: JsonOpt = False,
):
    """Least squares of the model's order lines against measured ones at one or several
    speeds: fitted values, standard errors, correlations, the residual (docs/validation.md)."""
    from ..api import fit as run_fit
    from ..api import model as make_model
    from ..errors import ParameterError
    from ..rig.signals import read_signal

    plot = plot_path(plot)
    names = [n.strip() for n in free.split(",") if n.strip()]
    speeds = None
    if rpm is not None:
        try:
            speeds = [float(v) for v in rpm.split(",") if v.strip()]
        except ValueError:
            raise ParameterError(f"option '--rpm' = {rpm!r} is not a comma-separated list of "
                                 "speeds") from None
    units = _units(unit)
    signals = [read_signal(p, units=units) for p in measured]
    inst = make_model(model, **gather_values(config, set_))
    res = run_fit(signals, inst, names, rpm=speeds, observable=observable, channel=channel,
                  tach=tach, max_order=max_order)
    if plot is not None:
        from ..api import compare as run_compare
        from ..plotting.captions import model_caption
        from ..plotting.rig import plot_comparison

        best = inst.with_values(**dict(zip(res.names, res.values.tolist(), strict=True)))
        c = run_compare(signals[0], best, rpm=res.rpm[0], observable=observable,
                        channel=channel, tach=tach, max_order=max_order)
        plot_comparison(c, plot, title="after the fit; " + model_caption(best, "rpm"))
    if as_json:
        print_json(res.as_dict() | {"figure": None if plot is None else str(plot)})
        return
    d = res.as_dict()
    typer.echo(f"fit of {observable} at {', '.join(f'{r:,.1f}' for r in res.rpm)} rpm: "
               f"chi-square {res.chi2_start:.4g} -> {res.chi2:.4g} ({res.dof} degrees of "
               f"freedom, reduced {d['reduced_chi2']:.3g}), {res.evaluations} model runs, "
               f"{res.seconds:.1f} s")
    for name, p in d["parameters"].items():
        typer.echo(f"  {name} = {p['value']:.6g} +- {p['standard_error']:.2g} (from "
                   f"{p['start']:.6g})")
    if len(res.names) > 1:
        typer.echo("  correlations: " + ", ".join(
            f"{a}-{b} {res.correlation[i, j]:+.2f}" for i, a in enumerate(res.names)
            for j, b in enumerate(res.names) if j > i))
    typer.echo("  distance per speed: " + ", ".join(
        f"{a:.4f} -> {b:.4f}" for a, b in zip(res.distance_start, res.distance, strict=True)))
    if plot is not None:
        typer.echo(f"figure written to {plot}")
