"""``cfdyn continue``: a branch of periodic orbits continued in a parameter."""

from __future__ import annotations

from typing import Annotated

import typer

from .common import (
    ConfigOpt,
    JsonOpt,
    ModelOpt,
    PlotOpt,
    QuietLinesOpt,
    ResultLines,
    SetOpt,
    StepsOpt,
    app,
    data_path,
    gather_values,
    plot_path,
    print_json,
    reports_errors,
    write_new,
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
    switch: Annotated[bool, typer.Option(
        "--switch", help="At each period doubling, start the period-2n branch from the "
                         "critical eigenvector and continue it too (a cascade, up to period "
                         "64).")] = False,
    out: Annotated[str | None, typer.Option(
        help="Store every branch (points, multipliers, special points) in this HDF5 file, "
             "with provenance.")] = None,
    follow: Annotated[str | None, typer.Option(
        help="Q=a:b:n: follow every fold of the omega_h branch in the parameter Q (the "
             "boundaries of the hysteresis region), drawn to PLOT with _folds added.")] = None,
    stretches: Annotated[bool, typer.Option(
        "--stretches/--arclength-only",
        help="Where every Floquet multiplier lies within 0.2 of zero, follow the branch by "
             "natural-parameter steps (cheaper; docs/orbits.md), or use the arclength "
             "throughout.")] = True,
    accuracy: Annotated[float | None, typer.Option(
        help="Halve the grid of each special point until its estimated grid error is below "
             "this, in the parameter's unit (at most 16 times finer).")] = None,
    as_json: JsonOpt = False,
    quiet: QuietLinesOpt = False,
):
    """Pseudo-arclength continuation of a periodic orbit: stable and unstable orbits, around
    folds, with folds, period doublings and Neimark-Sacker points located on the branch."""
    say = ResultLines(quiet)
    from .. import validate
    from ..api import continuation
    from ..api import model as make_model
    from ..errors import Interrupted, RunFailed

    plot = plot_path(plot)
    out_path = data_path(out)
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
    follow_axis = None
    if follow is not None:
        from ..errors import ParameterError
        from .sweeps import parse_over

        follow_axis = parse_over(follow, "--follow")
        if param != "omega_h" or "start" not in follow_axis:
            raise ParameterError(f"option '--follow' = {follow} needs --param omega_h and the "
                                 "form Q=a:b:n")
        if plot is not None:
            plot_path(plot.with_name(plot.stem + "_folds" + plot.suffix),
                      "--plot (its _folds figure)")
    inst = make_model(model, **gather_values(config, set_))
    if follow_axis is not None:  # checked before the branch is computed, not after
        _check_follow(inst, follow, follow_axis, param, start, stop, omega_h, period,
                      max_points, steps_per_mesh, switch)
    try:
        branch = continuation(inst, param, start, stop, omega_h=omega_h, period=period,
                              max_points=max_points, steps_per_mesh=steps_per_mesh,
                              switch=switch, fast=stretches, accuracy=accuracy)
    except Interrupted as exc:  # what is computed goes to --out, marked; nothing is shown
        kept = _keep_interrupted(exc.partial, out_path, inst, omega_h)
        raise Interrupted(f"{exc}; {kept}" if kept else str(exc), kept=bool(kept)) from None
    tree = [b for _, b in branch.tree()]
    if out_path is not None:  # stored before the folds are followed: an interrupt keeps it
        from ..orbits.branch import save_branches
        from ..params import as_dict

        write_new(out_path, lambda p: save_branches(p, branch, as_dict(inst.params), omega_h))
    curves = []
    if follow_axis is not None:
        from ..api import fold_curves

        a = follow_axis
        try:
            curves = fold_curves(inst, a["name"], a["start"], a["stop"], points=a["points"],
                                 omega_range=tuple(sorted((start, stop))),
                                 steps_per_mesh=steps_per_mesh)
        except KeyboardInterrupt:
            where = f"the branch is in {out_path}" if out_path else "nothing was written"
            raise Interrupted(f"interrupted while following the folds in {a['name']}: no fold "
                              f"curve is given; {where} (run it again for the curves)",
                              kept=True) from None
    if plot is not None and len(branch):
        draw(inst, branch, param, plot, camp)
    if plot is not None and curves:
        from ..params import specs
        from ..plotting.captions import model_caption
        from ..plotting.limits import plot_limit_curves

        name = follow_axis["name"]
        plot_limit_curves(curves, [f"from omega_h = {c.omega_h[0]:.5g} at {name} = "
                                   f"{c.values[0]:g}" if len(c) else "" for c in curves],
                          plot.with_name(plot.stem + "_folds" + plot.suffix),
                          unit=specs(inst.model.params_class)[name].unit, what="fold",
                          title="folds of the period-1 branch followed in " + name + "; "
                          + model_caption(inst, (name, "omega_h")))
    if as_json:
        doc = branch.as_dict()
        if follow_axis is not None:
            doc["fold_curves"] = [c.as_dict() for c in curves]
        print_json(doc)
    else:
        other = _other_unit(inst, param)
        for b in tree:
            st = b.stable
            where = "" if b.origin is None else (f" (switched at the period doubling at "
                                                 f"{param} = {b.origin.parameter:.10g})")
            say(f"{model}: {len(b)} points of the period-{b.period} branch over {param}"
                f"{where} ({int(st.sum())} stable, {int((~st).sum())} unstable); "
                f"{b.stop_reason}")
            for sp in b.special:
                note = "" if sp.smooth else (" (non-smooth: the multiplier jumps across the "
                                             "unit circle here)")
                err = ("" if sp.uncertainty is None else
                       f" +- {sp.uncertainty:.1e} (grid error {sp.grid_error:.1e})")
                say(f"  {sp.kind} at {param} = {sp.parameter:.10g}{other(sp.parameter)}{err}"
                    f"{note}")
        for i, c in enumerate(curves):
            pts = ", ".join(f"{q:g}: {w:.6f}" for q, w in zip(c.values, c.omega_h,
                                                               strict=True))
            say(f"fold {i + 1} followed in {c.name} (omega_h at each value): {pts}; "
                f"{c.stop_reason}")
        if out_path is not None:
            say(f"branches written to {out_path}")
        if plot is not None and len(branch):
            say(f"figure written to {plot}")
    failed = [b for b in tree if b.failed]
    if failed:
        kept = (f"the {sum(len(b) for b in tree)} points computed are in the output"
                if (out_path or plot or as_json) else "give --out to keep the points")
        first = failed[0]
        what = f"the period-{first.period} branch stopped early: {first.stop_reason}"
        raise RunFailed(f"continue: {what} ({kept})")


def _other_unit(inst, param: str):
    """The speed in the other unit, for a gear model's branch over omega_h or rpm: a
    function of the parameter value giving `` (N rpm)`` or `` (omega_h W)`` ("" otherwise)."""
    if param not in ("omega_h", "rpm") or not inst.model.gear_geometry:
        return lambda value: ""
    from ..derived import GearScales

    per = GearScales(inst.params).rpm_per_omega_h
    if param == "omega_h":
        return lambda value: f" ({value * per:,.1f} rpm)"
    return lambda value: f" (omega_h {value / per:.10g})"


def _check_follow(inst, follow, axis, param, start, stop, omega_h, period, max_points,
                  steps_per_mesh, switch) -> None:
    """``--follow Q=a:b:n``: Q a real-valued parameter, a a value of it, n a count, and the
    branch's own options (its range is the folds' omega_h range), all before computing."""
    from ..api import _continuation_args, _curve_args
    from ..errors import ParameterError

    start, stop, _ = _continuation_args(inst, param, start, stop, omega_h, period,
                                        {"max_points": max_points, "switch": switch,
                                         "steps_per_mesh": steps_per_mesh})
    try:
        _curve_args(inst, axis["name"], axis["start"], axis["stop"], axis["points"],
                    (min(start, stop), max(start, stop)))
        inst.with_values(**{axis["name"]: axis["start"]})
    except ParameterError as exc:
        raise ParameterError(f"option '--follow' = {follow}: {exc}") from None


def _keep_interrupted(branch, out_path, inst, omega_h) -> str:
    """Store the branches an interrupt cut (``--out``; their stop reason says interrupted)
    and say where they are, or that nothing is kept."""
    if branch is None or out_path is None or not len(branch):
        return ""
    from ..orbits.branch import save_branches
    from ..params import as_dict

    write_new(out_path, lambda p: save_branches(p, branch, as_dict(inst.params), omega_h))
    n = sum(len(b) for _, b in branch.tree())
    return (f"the {n} points computed before are in {out_path}, marked interrupted (not a "
            f"finished branch); for the whole branch remove it (or give another --out) and run "
            "the command again")


def draw(inst, branch, param, plot, camp=None):
    """The continuation figure of ``branch`` (and its switched branches) at ``plot``."""
    from ..params import specs
    from ..plotting.branches import plot_branch
    from ..plotting.captions import model_caption

    model = inst.model
    sp = specs(model.params_class).get(param)
    value = r"$\delta/b$" if model.backlash else f"${model.state_names[0]}$"
    plot_branch(branch, title=model_caption(inst, param), path=plot, over=camp, value=value,
                backlash=model.backlash, unit=None if sp is None else sp.unit)
