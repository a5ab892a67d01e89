"""``cfdyn attractors``: every attractor at one speed, with its basin fraction."""

from __future__ import annotations

from typing import Annotated

import typer

from .common import (
    ConfigOpt,
    JsonOpt,
    ModelOpt,
    OmegaOpt,
    PlotOpt,
    SetOpt,
    StepsOpt,
    app,
    gather_values,
    plot_path,
    print_json,
    reports_errors,
)


def _grid(text):
    from ..errors import ParameterError

    try:
        n1, n2 = (int(x) for x in text.lower().split("x"))
    except ValueError:
        raise ParameterError(f"option '--grid' = {text} is not allowed: allowed is NxM, "
                             "two counts (200x200)") from None
    return n1, n2


def _box(items):
    from ..errors import ParameterError

    box = {}
    for item in items or []:
        name, sep, span = item.partition("=")
        lo, sep2, hi = span.partition(":")
        try:
            box[name.strip()] = (float(lo), float(hi))
        except ValueError:
            raise ParameterError(f"option '--box' = {item} is not allowed: allowed is "
                                 "name=lo:hi (a state of the model)") from None
        if not (sep and sep2):
            raise ParameterError(f"option '--box' = {item} is not allowed: allowed is "
                                 "name=lo:hi (a state of the model)")
    return box or None


@app.command()
@reports_errors
def attractors(
    omega_h: OmegaOpt = None,
    model: ModelOpt = "bending-torsion",
    set_: SetOpt = None,
    config: ConfigOpt = None,
    starts: Annotated[int, typer.Option(
        help="Starts of a scrambled Sobol sample over the box (seeded).")] = 256,
    grid: Annotated[str | None, typer.Option(
        help="NxM: starts on a grid over two states (--axes) instead: a basin image.")] = None,
    axes: Annotated[str | None, typer.Option(
        help="S1,S2: the two states of --grid (default the first two of the model).")] = None,
    box: Annotated[list[str] | None, typer.Option(
        help="name=lo:hi (repeatable): the range of a state's starts, dimensionless (lengths "
             "over b, velocities d/dtau); unnamed states at the static solution (default "
             "static -+ 2 in the first two).")] = None,
    seed: Annotated[int, typer.Option(help="Seed of the Sobol sample.")] = 0,
    max_periods: Annotated[int, typer.Option(
        help="Forcing periods a start may take before its motion is classified.")] = 400,
    steps_per_mesh: StepsOpt = None,
    plot: PlotOpt = None,
    as_json: JsonOpt = False,
):
    """Every attractor reached from a set of starts at one speed: its type, contact regime,
    a state on it and its basin fraction with a standard error (docs/attractors.md)."""
    from ..api import attractors as find
    from ..api import model as make_model

    plot = plot_path(plot)
    inst = make_model(model, **gather_values(config, set_))
    res = find(inst, omega_h=omega_h, starts=starts,
               grid=None if grid is None else _grid(grid),
               axes=None if axes is None else tuple(a.strip() for a in axes.split(",")),
               box=_box(box), seed=seed, max_periods=max_periods,
               steps_per_mesh=steps_per_mesh)
    if plot is not None:
        from ..plotting.attractors import plot_attractors
        from ..plotting.captions import model_caption

        plot.parent.mkdir(parents=True, exist_ok=True)
        plot_attractors(res, plot, title=f"attractors at omega_h = {res.omega_h:g} from "
                        f"{len(res.starts)} starts; " + model_caption(inst, "omega_h"))
    if as_json:
        print_json(res.as_dict())
        return
    typer.echo(f"{res.model} at omega_h = {res.omega_h:g}: {len(res)} attractor"
               f"{'' if len(res) == 1 else 's'} from {len(res.starts)} starts "
               f"({res.diverged} diverged, {res.unsettled} not settled; "
               f"{res.periods.mean():.1f} forcing periods a start on average)")
    for k, a in enumerate(res.attractors):
        mu = ("" if a.multipliers is None else
              f"; largest |multiplier| {abs(a.multipliers[0]):.3g}")
        typer.echo(f"  A{k + 1}: {a.label}, {a.regime}, delta/b in [{a.min_delta:.4f}, "
                   f"{a.max_delta:.4f}]; basin fraction {a.fraction:.4f} +- {a.stderr:.4f}"
                   f"{mu}")
    if plot is not None:
        typer.echo(f"figure written to {plot}")
