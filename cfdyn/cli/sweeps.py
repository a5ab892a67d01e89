"""Sweeps: ``bifurcation`` (orbit diagrams), ``limit`` (reverse-contact limits and limit charts)
and ``map`` (regime maps)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from .. import validate
from ..plotting.captions import campaign_caption
from .campaigns import run_and_report
from .common import (
    ClusterOpt,
    ConfigOpt,
    JsonOpt,
    ModelOpt,
    PlotOpt,
    QuietOpt,
    SchedulerOpt,
    SegmentsOpt,
    SetOpt,
    SettleOpt,
    TransientMaxOpt,
    WorkersOpt,
    app,
    check_workers,
    data_path,
    derived_figure,
    gather_values,
    open_cluster,
    plot_path,
    print_json,
    reports_errors,
    run_with_progress,
)


@app.command()
@reports_errors
def bifurcation(
    param: Annotated[str, typer.Option(help="Parameter swept: omega_h or any numeric model "
                                            "parameter (k, e_r, b, T2, zeta, F_m, ...).")]
    = "omega_h",
    start: Annotated[float | None, typer.Option(help="First value.")] = None,
    stop: Annotated[float | None, typer.Option(help="Last value.")] = None,
    points: Annotated[int, typer.Option(help="Number of values (inclusive linspace).")] = 141,
    values: Annotated[str | None, typer.Option(help="Comma-separated values instead of "
                                                    "start/stop/points.")] = None,
    direction: Annotated[str, typer.Option(help="up, down or both (overlaid: hysteresis).")]
    = "both",
    initial_conditions: Annotated[int, typer.Option(
        "--ic", help="Random starts per point besides the continued sweeps (coexisting "
                     "attractors).")] = 1,
    model: ModelOpt = "bending-torsion",
    set_: SetOpt = None,
    config: ConfigOpt = None,
    omega_h: Annotated[float | None, typer.Option(
        "--omega-h", "-w", help="Fixed omega_h when sweeping another parameter.")] = None,
    section: Annotated[str, typer.Option(help="forcing | mesh (stroboscopic) | max "
                                              "(maxima of delta/b).")] = "forcing",
    observable: Annotated[str, typer.Option(help="Section observable (delta).")] = "delta",
    transient: TransientMaxOpt = None,
    record: Annotated[int, typer.Option(help="Forcing periods analysed per point.")] = 30,
    settle: SettleOpt = True,
    steps_per_mesh: Annotated[int, typer.Option(help="0: default step.")] = 0,
    lyapunov: Annotated[bool, typer.Option(help="Largest exponent at each point.")] = False,
    segments: SegmentsOpt = 1,
    out: Annotated[Path | None, typer.Option(help="HDF5 file (default results/bifurcation_"
                                                  "PARAM.h5).")] = None,
    plot: Annotated[Path | None, typer.Option(help="Figure (default results/bifurcation_"
                                                   "PARAM.png).")] = None,
    workers: WorkersOpt = None,
    scheduler: SchedulerOpt = None,
    cluster: ClusterOpt = None,
    quiet: QuietOpt = False,
    as_json: JsonOpt = False,
):
    """Orbit (bifurcation) diagram over one parameter, continued up and down (a one-axis
    campaign stored in HDF5, resumable with `cfdyn campaign resume`)."""
    from ..campaign import build_spec, new_campaign
    from ..errors import ParameterError
    from ..models import get_model, require

    m = get_model(model)
    if param == "omega_h":
        require(m, "forced", "an orbit diagram over omega_h")
    if param in ("omega_h", "rpm", m.frequency) and omega_h is not None:
        raise ParameterError(f"option '--omega-h' = {omega_h:g} conflicts with --param "
                             f"{param}: the frequency is the swept parameter (--start, "
                             "--stop or --values); leave --omega-h out")
    workers = check_workers(workers)
    validate.integer("--ic", initial_conditions, 1, 10_000, "random starts per point")
    validate.integer("--points", points, 1, validate.MAX_CAMPAIGN_POINTS)
    validate.integer("--segments", segments, 1, 10_000)
    out, plot = data_path(out, resume=True), plot_path(plot)
    if observable != "delta":
        raise ParameterError(f"option '--observable' = {observable} is not allowed: allowed is "
                             "delta")
    if values is not None:
        axis = {"name": param, "values": parse_values("--values", values)}
    else:
        if param == "omega_h":
            start = 0.1 if start is None else start
            stop = 1.5 if stop is None else stop
        if start is None or stop is None:
            raise ParameterError(f"option '--start'/'--stop' missing: sweeping '{param}' needs "
                                 "both (or --values)")
        axis = {"name": param, "start": start, "stop": stop, "points": points}
    spec = build_spec(model, [axis], gather_values(config, set_), direction=direction,
                      initial_conditions=initial_conditions, transient=transient,
                      record=record, steps_per_mesh=steps_per_mesh, section=section,
                      lyapunov=lyapunov, omega_h=omega_h, segments=segments, settle=settle,
                      name=f"orbit diagram over {param}")
    out, plot = default_or_new(out, plot, Path("results") / f"bifurcation_{param}.h5", as_json)
    open_cluster(scheduler, cluster, workers)
    run_and_report(out, new_campaign(out, spec), workers, quiet, as_json, plot)


def default_or_new(out, plot, default: Path, quiet: bool):
    """``(campaign file, figure)`` of a command that stores a campaign: ``--out`` (new, checked
    before) and its figure, or the command's default output, a scratch file replaced when
    it is finished (``replace_scratch_campaign``)."""
    if out is not None:
        return out, derived_figure(plot, out)
    if default.exists():
        replace_scratch_campaign(default, quiet=quiet)
    return default, derived_figure(plot, default, scratch=True)


def replace_scratch_campaign(out: Path, quiet: bool = False) -> None:
    """Remove a command's default output (a scratch file) before it is made again, under its
    writer lock (never under a run that is writing it), and only when it is finished: an
    interrupted one holds work (points pending, or seams not yet checked), so it is refused
    with how to resume it; one that cannot be read is refused too, naming it."""
    from ..campaign.lock import WriterLock
    from ..campaign.runner import load_campaign, unfinished
    from ..errors import ParameterError

    with WriterLock(out):
        try:
            data = load_campaign(out)
        except ParameterError as exc:
            raise ParameterError(f"the default output {out} cannot be read ({exc}): remove "
                                 "it, or give --out") from None
        if unfinished(data):
            raise ParameterError(
                f"the default output {out} holds an unfinished campaign ({data.done} of "
                f"{data.total} points done): continue it with `cfdyn campaign resume {out}`, "
                "remove it, or give --out")
        out.unlink()
        journal = out.with_name(out.name + ".journal")
        if journal.exists():
            journal.unlink()
    if not quiet:
        typer.echo(f"replacing {out}", err=True)


def parse_values(option: str, text: str) -> list[float]:
    from ..errors import ParameterError

    try:
        vals = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise ParameterError(f"option '{option}' = {text!r} is not a comma-separated list of "
                             "numbers") from None
    if not vals:
        raise ParameterError(f"option '{option}' = {text!r} is empty: give at least one value")
    return vals


def parse_over(item: str, option: str = "--over") -> dict:
    """``name=a:b:n`` (inclusive linspace) or ``name=v1,v2,...`` into an axis dict: a name,
    and at least one value (``option``: the option named in the message)."""
    from ..errors import ParameterError

    form = (f"option '{option}' = {item!r} is not of the form name=a:b:n or name=v1,v2,... "
            "(a parameter name and at least one number)")
    if "=" not in item:
        raise ParameterError(form)
    name, rhs = (t.strip() for t in item.split("=", 1))
    try:
        if ":" in rhs:
            a, b, n = rhs.split(":")
            axis = {"name": name, "start": float(a), "stop": float(b), "points": int(n)}
        else:
            axis = {"name": name, "values": [float(v) for v in rhs.split(",") if v.strip()]}
    except ValueError:
        raise ParameterError(form) from None
    if not name or axis.get("values") == []:
        raise ParameterError(form)
    return axis


@app.command()
@reports_errors
def limit(
    model: ModelOpt = "bending-torsion",
    set_: SetOpt = None,
    config: ConfigOpt = None,
    range_: Annotated[tuple[float, float], typer.Option(
        "--range", help="omega_h interval searched.")] = (0.05, 1.5),
    range_rpm: Annotated[tuple[float, float] | None, typer.Option(
        "--range-rpm", help="The interval searched as pinion speeds A B in rpm instead of "
                            "--range (the gear models).")] = None,
    tol: Annotated[float | None, typer.Option(
        help="Width to which each boundary is refined (default 1e-3 for the sweep method, 1e-8 "
             "for grazing).")] = None,
    method: Annotated[str, typer.Option(
        help="grazing: each sweep's path through the continued orbits, band ends at grazings "
             "and jumps located to 1e-8 plus their grid error (the sweep method beyond where "
             "it lands on no continued orbit); sweep: bisection over brute-force sweeps.")]
    = "grazing",
    accuracy: Annotated[float | None, typer.Option(
        help="With grazing: halve the grid of each band end until its estimated grid error "
             "is below this, in omega_h (at most 16 times finer).")] = None,
    over: Annotated[list[str] | None, typer.Option(
        help="name=a:b:n or name=v1,v2 (once or twice): with grazing, the limit followed in "
             "the first as a curve, one per value of the second; with sweep, or with --out or "
             "a cluster, a limit chart stored as a campaign (each point its own search).")]
    = None,
    sample: Annotated[list[str] | None, typer.Option(
        help="NAME=KIND:A:B (repeatable): a tolerance study, the limits over quasi-random "
             "samples of these distributions (normal:mean:sd, uniform:lo:hi, "
             "lognormal:median:sigma, triangular:lo:mode:hi), stored as a campaign.")] = None,
    samples: Annotated[int, typer.Option(help="Number of tolerance samples.")] = 64,
    below_rpm: Annotated[float | None, typer.Option(
        help="With --sample: the fraction of samples whose limit lies below this speed.")]
    = None,
    seed: Annotated[int, typer.Option(help="With --sample: seed of the Sobol sequence.")] = 0,
    transient: Annotated[int, typer.Option(help="Most forcing periods of transient per trial "
                                                "(each ends when settled; --fixed-transient: "
                                                "all).")]
    = 40,
    record: Annotated[int, typer.Option(help="Forcing periods examined per trial.")] = 20,
    settle: SettleOpt = True,
    out: Annotated[Path | None, typer.Option(help="HDF5 of a limit chart (default "
                                                  "results/limit_chart.h5) or of a tolerance "
                                                  "study (results/limit_samples.h5).")] = None,
    plot: PlotOpt = None,
    workers: WorkersOpt = None,
    scheduler: SchedulerOpt = None,
    cluster: ClusterOpt = None,
    quiet: QuietOpt = False,
    as_json: JsonOpt = False,
):
    """Reverse-contact limit frequency (lowest omega_h with double-sided impact), up and down,
    in omega_h and rpm, with the separation onset; or a limit chart with --over."""
    from ..errors import ParameterError
    from ..models import require

    require(model, "backlash", "cfdyn limit")
    require(model, "forced", "cfdyn limit")
    workers = check_workers(workers)
    plot = plot_path(plot)
    out = data_path(out, resume=True)
    range_ = validate.interval("--range", range_, validate.OMEGA_H_MIN, validate.OMEGA_H_MAX,
                               validate.OMEGA_H_WHY)
    from ..analysis.limits import limit_tolerance

    tol = limit_tolerance(method, tol, range_, "--tol")  # as the method (each chart point) will
    if out is not None and not over and not sample:
        raise ParameterError("option '--out' stores a limit chart or a tolerance study: it "
                             "needs --over or --sample")
    if range_rpm is not None and over:
        raise ParameterError("option '--range-rpm' is for one gear: a chart over --over "
                             "changes rpm per omega_h from point to point; give --range")
    if sample:
        if over or range_rpm is not None:
            raise ParameterError("option '--sample' is a study of one gear's tolerances over "
                                 "--range: it takes neither --over nor --range-rpm")
        _tolerance_study(model, gather_values(config, set_), sample, samples, seed, below_rpm,
                         tuple(range_), tol, method, transient, record, out, plot, workers,
                         scheduler, cluster, quiet, as_json, settle)
        return
    over_axes = [parse_over(o) for o in over or []]
    names = [a["name"] for a in over_axes]
    if len(set(names)) < len(names):
        raise ParameterError(f"option '--over' gives '{names[0]}' twice: allowed is once (the "
                             "followed parameter) and, a second time, another parameter")
    validate.integer("--transient", transient, 0, validate.MAX_FORCING_PERIODS, "forcing periods")
    validate.integer("--record", record, 1, validate.MAX_FORCING_PERIODS, "forcing periods")
    values = gather_values(config, set_)
    if not over and not sample and (scheduler is not None or cluster is not None):
        raise ParameterError("options '--scheduler' and '--cluster' run the points of a limit "
                             "chart: they need --over")
    stored = method == "sweep" or out is not None or scheduler is not None or \
        cluster is not None
    if over and not stored:
        _limit_curves(model, values, over_axes, tuple(range_), plot, as_json)
        return
    if over:
        from ..campaign import build_spec, new_campaign, open_campaign
        from ..plotting.limits import plot_limit_chart

        axes = over_axes
        spec = build_spec(model, axes, values, task="limit", direction="up",
                          transient=transient, record=record, limit_range=tuple(range_),
                          limit_tol=tol, limit_method=method, settle=settle,
                          name="reverse-contact limit chart")
        out, plot = default_or_new(out, plot, Path("results") / "limit_chart.h5", as_json)
        open_cluster(scheduler, cluster, workers)
        run_with_progress(out, new_campaign(out, spec), workers, quiet or as_json)
        camp = open_campaign(out)
        plot.parent.mkdir(parents=True, exist_ok=True)
        plot_limit_chart(camp, plot, title=campaign_caption(spec))
        rows = []
        for b, br in enumerate(camp.branches):
            for i, x in enumerate(camp.axis):
                row = {camp.axis_name: float(x)}
                if camp.axis2 is not None:
                    row[spec.axes[1].name] = float(camp.axis2[br["index2"]])
                if camp["status"][b, i] == 2:
                    row["skipped"] = camp["reason"][b, i]
                else:
                    for k in ("limit_up", "limit_rpm_up", "limit_down", "limit_rpm_down",
                              "separation_up", "separation_rpm_up", "separation_down",
                              "limit_uncertainty_up", "limit_uncertainty_down",
                              "separation_uncertainty_up", "separation_uncertainty_down"):
                        v = float(camp[k][b, i])
                        row[k] = None if v != v else v
                rows.append(row)
        if as_json:
            print_json({"file": str(out), "figure": str(plot), "rows": rows})
            return
        for r in rows:
            head = ", ".join(f"{k} = {r[k]:g}" for k in list(r)[:2] if isinstance(r[k], float))
            if "skipped" in r:
                typer.echo(f"{head}: skipped ({r['skipped']})")
            elif r["limit_up"] is None:
                typer.echo(f"{head}: no reverse contact in the range")
            else:
                typer.echo(f"{head}: limit omega_h {r['limit_up']:.4f} up / "
                           f"{r['limit_down']:.4f} down ({r['limit_rpm_up'] or 0:,.0f} rpm); "
                           f"separation from {r['separation_up'] or float('nan'):.4f}")
        typer.echo(f"chart written to {plot}; data in {out}")
        return
    from ..analysis.limits import DOUBLE, SEPARATION
    from ..api import limit as find_limit
    from ..api import model as make_model

    instance = make_model(model, **values)
    res = find_limit(instance, omega_range=tuple(range_), tol=tol,
                     transient=transient, record=record, method=method, accuracy=accuracy,
                     rpm_range=None if range_rpm is None else tuple(range_rpm), settle=settle)
    if plot is not None:
        from ..plotting.captions import model_caption
        from ..plotting.limits import plot_limit_bands

        plot.parent.mkdir(parents=True, exist_ok=True)
        plot_limit_bands(res, plot, title=f"bands and limits by the {res.method} method; " +
                         model_caption(instance, "omega_h"))
    if as_json:
        print_json(res.as_dict())
        return
    from ..analysis.bands import cause_words

    digits = 10 if res.method == "grazing" else 4
    for kind in (DOUBLE, SEPARATION):
        for d in ("up", "down"):
            b = res.get(kind, d)
            if b.omega_h is None:
                continue
            rpm = "" if b.rpm is None else f" = {b.rpm:,.0f} rpm"
            grid = "" if b.grid_error is None else f" (grid error {b.grid_error:.1e})"
            what = "onset" if d == "up" else "lost"
            unc = "(uncertainty unknown)" if b.uncertainty is None else \
                f"+- {b.uncertainty:.1e}"
            typer.echo(f"{kind} {what}, sweep {d}: omega_h = {b.omega_h:.{digits}f} {unc}"
                       f"{grid}{rpm}; {cause_words(b.cause)}; motion {b.motion_below} "
                       f"below, {b.motion_above} above")
    if res.hysteresis is not None:
        typer.echo(f"hysteresis of the limit: {res.hysteresis:.4f} in omega_h")
    for d in ("up", "down"):
        mine = [x for x in res.bands if x.direction == d]
        if not mine:
            typer.echo(f"bands, sweep {d}: no separation, no double-sided impact")
            continue
        typer.echo(f"bands, sweep {d}:")
        for x in sorted(mine, key=lambda x: (1 if d == "up" else -1) * x.enter.omega_h):
            typer.echo(f"  {x.kind}: enters at {x.enter.describe(digits)}, leaves at "
                       f"{x.leave.describe(digits)}")
    for h in res.hysteresis_widths():
        parts = [f"{name} end {h[key]:.6g}" for name, key in
                 (("lower", "lower_omega_h"), ("upper", "upper_omega_h"))
                 if h[key] is not None]
        if parts:
            typer.echo(f"hysteresis of {h['kind']} (up minus down, in omega_h): " +
                       ", ".join(parts))
    for m in res.messages:
        typer.echo(m)
    if plot is not None:
        typer.echo(f"figure written to {plot}")


def _tolerance_study(model, values, sample, samples, seed, below_rpm, omega_range, tol,
                     method, transient, record, out, plot, workers, scheduler, cluster,
                     quiet, as_json, settle=True):
    """``cfdyn limit --sample NAME=KIND:A:B ... --samples N``: the limits of N quasi-random
    samples of the stated distributions (``cfdyn.sampling``), a campaign over the axis
    ``sample``; their quantiles, the fraction below ``--below-rpm``, sensitivity indices."""
    from ..campaign import new_campaign, open_campaign
    from ..campaign.tolerance import limit_speeds, tolerance_spec, tolerance_summary
    from ..errors import ParameterError
    from ..plotting.tolerance import plot_tolerance

    validate.integer("--samples", samples, 1, validate.MAX_CAMPAIGN_POINTS, "samples")
    validate.integer("--seed", seed, 0, 2**63 - 1, "a seed")
    if below_rpm is not None:
        validate.number("--below-rpm", below_rpm, lo=0.0, lo_open=True)
    sampling = {}
    for item in sample:
        if "=" not in item:
            raise ParameterError(f"option '--sample' = {item!r} is not of the form "
                                 "NAME=KIND:A:B")
        name, text = (t.strip() for t in item.split("=", 1))
        sampling[name] = text
    spec = tolerance_spec(model, values, sampling, samples, omega_range, tol, method,
                          transient, record, seed, settle)
    out, plot = default_or_new(out, plot, Path("results") / "limit_samples.h5", as_json)
    open_cluster(scheduler, cluster, workers)
    run_with_progress(out, new_campaign(out, spec), workers, quiet or as_json)
    camp = open_campaign(out)
    summary = tolerance_summary(camp, below_rpm)
    plot.parent.mkdir(parents=True, exist_ok=True)
    plot_tolerance(summary, limit_speeds(camp), plot, title=campaign_caption(spec))
    if as_json:
        print_json(summary | {"figure": str(plot)})
        return
    drawn = ", ".join(f"{k} ~ {v}" for k, v in sampling.items())
    typer.echo(f"{out}: {summary['done']} of {summary['samples']} samples done, "
               f"{summary['failed']} failed ({drawn})")
    for row in summary["limits"].values():
        if not row["found"]:
            typer.echo(f"  {row['what']}: none in the range")
            continue
        below = ("" if "fraction_below" not in row else
                 f"; {100 * row['fraction_below']:.1f} % below {below_rpm:,.0f} rpm")
        sens = ", ".join(f"{k} {v:.2f}" for k, v in row["sensitivity"].items())
        typer.echo(f"  {row['what']}: median {row['q50']:,.0f} rpm, 5-95 % {row['q05']:,.0f} .. "
                   f"{row['q95']:,.0f} rpm ({row['found']} found, {row['none_in_range']} "
                   f"none in the range){below}; sensitivity {sens}")
    typer.echo(f"figure written to {plot}; data in {out}")


def _limit_curves(model, values, axes, omega_range, plot, as_json):
    """``cfdyn limit --method grazing --over Q=a:b:n [--over R=v1,v2]``: the reverse-contact
    grazing followed in Q, one curve per value of R."""
    from ..api import limit_curves
    from ..api import model as make_model
    from ..errors import ParameterError
    from ..params import numeric_parameter, specs
    from ..plotting.limits import plot_limit_curves

    if len(axes) > 2:
        raise ParameterError("option '--over' is given more than twice: allowed is once (the "
                             "followed parameter) or twice (and one curve per value)")
    first = axes[0]
    if "start" not in first:
        v = sorted(first["values"])
        if len(v) < 2:
            raise ParameterError(f"option '--over' = {first['name']} needs two values or more")
        first = {"name": first["name"], "start": v[0], "stop": v[-1], "points": len(v)}
    base = make_model(model, **values)
    sp = specs(base.model.params_class)
    numeric_parameter(base.model.params_class, first["name"])
    by = None
    if len(axes) == 2:
        name2 = axes[1]["name"]
        if "values" in axes[1]:
            vals = axes[1]["values"]
        else:
            n2 = validate.integer("--over points", axes[1]["points"], 1, 10_000)
            vals = list(np.linspace(axes[1]["start"], axes[1]["stop"], n2))
        kind = sp[name2].kind if name2 in sp else float
        by = (name2, [kind(v) if kind is not int or float(v).is_integer() else v
                      for v in vals])
    validate.integer("--over points", first["points"], 2, 10_000)
    pairs = limit_curves(base, first["name"], first["start"], first["stop"],
                         points=first["points"], by=by, omega_range=omega_range)
    labels, curves = [lab for lab, _ in pairs], [c for _, c in pairs]
    plot = plot or validate.output_path("--plot", Path("results") / "limit_curves.png",
                                        validate.PLOT_SUFFIXES)  # the default: a scratch file
    plot.parent.mkdir(parents=True, exist_ok=True)
    from ..plotting.captions import model_caption

    skip = first["name"] if len(axes) == 1 else (first["name"], axes[1]["name"])
    plot_limit_curves(curves, labels, plot, unit=sp[first["name"]].unit,
                      title="reverse-contact limit (grazing of the period-1 orbit); "
                      + model_caption(base, skip))
    if as_json:
        print_json({"figure": str(plot), "curves": [dict(c.as_dict(), label=lab)
                                                    for c, lab in zip(curves, labels,
                                                                      strict=True)]})
        return
    for c, lab in zip(curves, labels, strict=True):
        head = f"{lab}: " if lab else ""
        for q, w, r, st, u in zip(c.values, c.omega_h, c.rpm_per_omega_h, c.stable,
                                  c.uncertainty, strict=True):
            rpm = "" if r is None else f" = {w * r:,.0f} rpm"
            err = "" if u is None else f" +- {u:.1e}"
            typer.echo(f"{head}{c.name} = {q:g}: limit omega_h {w:.10f}{err}{rpm}"
                       f"{'' if st else ' (unstable orbit)'}")
        for q, why in c.gaps:
            typer.echo(f"{head}{c.name} = {q:g}: no limit ({why})")
    typer.echo(f"figure written to {plot}")


@app.command("map")
@reports_errors
def regime_map(
    x: Annotated[str, typer.Option(help="Axis 1, continued: name=a:b:n (usually omega_h).")]
    = "omega_h=0.1:1.2:56",
    y: Annotated[str, typer.Option(help="Axis 2: name=a:b:n or name=v1,v2.")] = "k=0:0.3:7",
    model: ModelOpt = "bending-torsion",
    set_: SetOpt = None,
    config: ConfigOpt = None,
    direction: Annotated[str, typer.Option(help="up, down or both.")] = "up",
    transient: TransientMaxOpt = None,
    record: Annotated[int, typer.Option(help="Forcing periods analysed per point.")] = 20,
    settle: SettleOpt = True,
    out: Annotated[Path | None, typer.Option(help="HDF5 file (default results/map.h5).")]
    = None,
    plot: PlotOpt = None,
    grazing: Annotated[bool, typer.Option(
        "--grazing", help="Also draw the exact separation and reverse-contact curves "
                          "(grazing points of the period-1 orbit followed in axis 2).")] = False,
    segments: SegmentsOpt = 1,
    workers: WorkersOpt = None,
    scheduler: SchedulerOpt = None,
    cluster: ClusterOpt = None,
    quiet: QuietOpt = False,
    as_json: JsonOpt = False,
):
    """Regime map: a two-axis campaign coloured by contact regime, motion types marked, with
    the reverse-contact limit curve (and with --grazing the exact grazing curves)."""
    from ..campaign import build_spec, new_campaign, open_campaign
    from ..models import require
    from ..plotting.limits import plot_regime_map

    require(model, "backlash", "cfdyn map (it is coloured by contact regime)")
    workers = check_workers(workers)
    plot = plot_path(plot)
    out = data_path(out, resume=True)
    values = gather_values(config, set_)
    validate.integer("--segments", segments, 1, 10_000)
    spec = build_spec(model, [parse_over(x, "--x"), parse_over(y, "--y")], values,
                      direction=direction, transient=transient, record=record,
                      segments=segments, settle=settle, name="regime map")
    out, plot = default_or_new(out, plot, Path("results") / "map.h5", as_json)
    if grazing and (spec.axes[0].name != "omega_h" or len(spec.axes[1].values) < 2):
        from ..errors import ParameterError

        raise ParameterError("option '--grazing' needs --x over omega_h and --y with two "
                             "values or more")
    if grazing:  # the curves' arguments, checked before the map is computed
        from ..api import _curve_args
        from ..api import model as make_model
        from ..errors import ParameterError

        ys, xs = spec.axes[1].values, spec.axes[0].values
        try:
            _curve_args(make_model(model, **values), spec.axes[1].name, min(ys), max(ys),
                        2 * len(ys) - 1, (min(xs), max(xs)))
        except ParameterError as exc:
            raise ParameterError(f"option '--grazing' (the grazing curves followed in --y "
                                 f"over the --x range): {exc}") from None
    open_cluster(scheduler, cluster, workers)
    run_with_progress(out, new_campaign(out, spec), workers, quiet or as_json)
    camp = open_campaign(out)
    plot.parent.mkdir(parents=True, exist_ok=True)
    d = "up" if direction in ("up", "both") else "down"
    curves = None
    if grazing:
        from ..api import model as make_model
        from ..orbits.grazing import LEVELS
        from ..orbits.limit_curve import grazing_curve

        inst = make_model(model, **values)
        ys, xs = spec.axes[1].values, spec.axes[0].values
        curves = [grazing_curve(inst, spec.axes[1].name, min(ys), max(ys), kind=kind,
                                omega_range=(min(xs), max(xs)), points=2 * len(ys) - 1)
                  for kind in LEVELS]
    plot_regime_map(camp, plot, title=campaign_caption(spec), direction=d, curves=curves)
    from ..campaign.summary import campaign_summary

    summary = campaign_summary(camp)
    if as_json:
        print_json({**summary, "figure": str(plot)})
        return
    c = camp.counts()
    typer.echo(f"{out}: {c['done']} points done, {c['failed']} failed; map written to {plot}")
