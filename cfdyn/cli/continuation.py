"""``cfdyn continue``: a branch of periodic orbits continued in a parameter."""

from __future__ import annotations

from typing import Annotated

import typer

from .common import (
    ConfigOpt,
    JsonOpt,
    ModelOpt,
    PlotOpt,
    SetOpt,
    StepsOpt,
    app,
    gather_values,
    plot_path,
    print_json,
    reports_errors,
)


@app.command("continue")
@reports_errors
def continue_branch(
    param: Annotated[str, typer.Option(help="Parameter continued: omega_h or any numeric "
                                            "model parameter.")] = "omega_h",
    start: Annotated[float, typer.Option(help="First value (the orbit found there is "
                                              "continued).")] = 0.1,
    stop: Annotated[float, typer.Option(help="Last value (either side of --start).")] = 1.5,
    omega_h: Annotated[float | None, typer.Option(
        "--omega-h", "-w", help="Fixed omega_h when continuing another parameter.")] = None,
    model: ModelOpt = "bending-torsion",
    set_: SetOpt = None,
    config: ConfigOpt = None,
    period: Annotated[int, typer.Option(help="Period of the orbits in forcing periods.")] = 1,
    max_points: Annotated[int, typer.Option(help="Most points on the branch.")] = 2000,
    steps_per_mesh: StepsOpt = None,
    plot: PlotOpt = None,
    over: Annotated[str | None, typer.Option(
        help="Draw the branch over this campaign's orbit diagram (an HDF5 file of cfdyn "
             "bifurcation over the same parameter).")] = None,
    as_json: JsonOpt = False,
):
    """Pseudo-arclength continuation of a periodic orbit: stable and unstable orbits, around
    folds, with folds, period doublings and Neimark-Sacker points located on the branch."""
    from .. import validate
    from ..api import model as make_model
    from ..errors import RunFailed
    from ..orbits.continuation import continuation

    plot = plot_path(plot)
    validate.integer("--max-points", max_points, 2, 100_000)
    camp = None
    if over is not None:
        from ..campaign import open_campaign
        from ..errors import ParameterError

        camp = open_campaign(over)
        if camp.axis_name != param or camp.axis2 is not None:
            raise ParameterError(f"option '--over' = {over} sweeps {camp.axis_name}"
                                 f"{' over two axes' if camp.axis2 is not None else ''}: "
                                 f"allowed is a one-axis campaign over {param}")
        if plot is None:
            raise ParameterError("option '--over' needs --plot: it draws the branch over the "
                                 "campaign")
    inst = make_model(model, **gather_values(config, set_))
    branch = continuation(inst, param, start, stop, omega_h=omega_h, period=period,
                          max_points=max_points, steps_per_mesh=steps_per_mesh)
    if plot is not None and len(branch):
        from ..plotting.branches import plot_branch
        from ..plotting.captions import model_caption

        plot_branch(branch, title=model_caption(inst, param), path=plot, over=camp)
    out = branch.as_dict()
    failed = branch.stop_reason.startswith(("Newton failed", "the orbit diverged",
                                            "no orbit", "no tangent"))
    if as_json:
        print_json(out)
    else:
        st = branch.stable
        typer.echo(f"{model}: {len(branch)} points of the period-{period} branch over {param} "
                   f"({int(st.sum())} stable, {int((~st).sum())} unstable); "
                   f"{branch.stop_reason}")
        for sp in branch.special:
            typer.echo(f"  {sp.kind} at {param} = {sp.parameter:.10g}")
        if plot is not None and len(branch):
            typer.echo(f"figure written to {plot}")
    if failed:
        raise RunFailed(f"continue: the branch stopped early: {branch.stop_reason} (the "
                        f"{len(branch)} points computed are in the output)")
