"""The ``cfdyn`` command line: thin typer wrappers over library functions that return data.

Errors in the input (a CfdynError) print one line naming the parameter, the value and what is
allowed, and exit with status 2; a diverged integration exits with status 1 after saving what was
computed.  Heavy modules (numba, matplotlib, h5py) are imported inside the commands so that
``cfdyn --help`` and ``cfdyn info`` start quickly.
"""

from __future__ import annotations

import functools
import json
import math
import sys
from pathlib import Path
from typing import Annotated

import typer

from .errors import CfdynError, IntegrationError

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    help="cfdyn: nonlinear dynamics of curve-face gear drives (Cai & Lin's model).",
    pretty_exceptions_enable=False,
)

ModelOpt = Annotated[
    str, typer.Option("--model", "-m", help="bending-torsion (default), torsional or sdof.")
]
SetOpt = Annotated[
    list[str] | None,
    typer.Option("--set", "-s", help="Parameter override name=value (repeatable).",
                 metavar="NAME=VALUE"),
]
ConfigOpt = Annotated[
    Path | None, typer.Option("--config", help="TOML file of parameter values.")
]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print one JSON object (SI values).")]
OmegaOpt = Annotated[
    float | None,
    typer.Option("--omega-h", "-w", help="Dimensionless mesh frequency omega_h (default 0.3; "
                 "the forcing frequency omega for duffing and mathieu)."),
]
TransientOpt = Annotated[int, typer.Option(help="Forcing periods dropped as transient.")]
PeriodsOpt = Annotated[int, typer.Option(help="Forcing periods recorded.")]
StepsOpt = Annotated[int | None, typer.Option(
    help="RK4 steps per mesh period (default: max(64, 2 pi/(0.06 omega_h)), see "
         "docs/accuracy.md).")]
PlotOpt = Annotated[Path | None, typer.Option(help="Save the figure (PNG or PDF).")]


def _fail(message: str, code: int) -> None:
    typer.echo(f"Error: {message}", err=True)
    raise typer.Exit(code)


def reports_errors(func):
    """Turn CfdynError into one line on stderr and exit status 2 (1 for divergence)."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        try:
            return func(*args, **kwargs)
        except IntegrationError as exc:
            _fail(str(exc), 1)
        except CfdynError as exc:
            _fail(str(exc), 2)

    return wrapper


def _values(config: Path | None, assignments: list[str] | None) -> dict:
    from .params import load_toml, parse_assignments

    values = load_toml(config) if config is not None else {}
    values.update(parse_assignments(assignments or []))
    return values


def _finite(x):
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, (list, tuple)):
        return [_finite(v) for v in x]
    if isinstance(x, dict):
        return {k: _finite(v) for k, v in x.items()}
    return x


def _print_json(obj: dict) -> None:
    typer.echo(json.dumps(_finite(obj), indent=2))


def _version_callback(value: bool):
    if value:
        from . import __version__

        typer.echo(f"cfdyn {__version__}")
        raise typer.Exit()


@app.callback()
def _main(
    version: Annotated[
        bool | None,
        typer.Option("--version", callback=_version_callback, is_eager=True,
                     help="Print the version and exit."),
    ] = None,
):
    """cfdyn: simulate a curve-face gear pair, sweep its speed, find the reverse-contact limit."""


@app.command()
@reports_errors
def info(model: ModelOpt = "bending-torsion", set_: SetOpt = None, config: ConfigOpt = None,
         as_json: JsonOpt = False):
    """Derived quantities of a gear pair: geometry, ranges, scales, rpm per omega_h, warnings.

    JSON keys (SI units, angles in degrees): a_m, R_m, n2, r_range_m, alpha_n_range_deg,
    rb1_range_m, rb2_range_m, ratio_i12_range, me0_kg, omega_n_rad_s, zeta_m,
    static_mesh_force_N, static_deflection_m, static_deflection_over_b, rpm_per_omega_h,
    forcing_period_mesh_periods, stiffness_harmonics_over_kmm, stiffness_phases_rad,
    assumptions, warnings, params.
    """
    from .derived import GearScales, sdof_summary
    from .params import as_dict, assumed_names, make_params

    params = make_params(model, _values(config, set_))
    warnings = params.check()
    if model == "sdof":
        out = sdof_summary(params)
    else:
        out = GearScales(params).summary()
    out = {"model": model, **out, "assumptions": assumed_names(params), "warnings": warnings,
           "params": as_dict(params)}
    if as_json:
        _print_json(out)
        return
    typer.echo(f"model: {model}")
    for key, val in out.items():
        if key in ("model", "params", "assumptions", "warnings"):
            continue
        if isinstance(val, (list, tuple)):
            val = ", ".join(f"{v:.6g}" for v in val)
        elif isinstance(val, float):
            val = f"{val:.6g}"
        typer.echo(f"  {key:32s} {val}")
    typer.echo("assumed values (not in the paper, MODEL.md section 6): "
               + ", ".join(f"{n}={out['params'][n]}" for n in out["assumptions"]))
    for w in warnings:
        typer.echo(w)


def _parse_init(text: str | None):
    if text is None:
        return None
    from .errors import ParameterError

    try:
        return [float(v) for v in text.split(",")]
    except ValueError:
        raise ParameterError(
            f"option '--init' = {text!r} is not a comma-separated list of numbers"
        ) from None


@app.command()
@reports_errors
def simulate(
    omega_h: OmegaOpt = None,
    model: ModelOpt = "bending-torsion",
    set_: SetOpt = None,
    config: ConfigOpt = None,
    transient: TransientOpt = 30,
    periods: PeriodsOpt = 2,
    steps_per_mesh: StepsOpt = None,
    samples_per_mesh: Annotated[int | None, typer.Option(
        help="Recorded samples per mesh period (default: every step).")] = None,
    init: Annotated[str | None, typer.Option(
        help="Initial state, comma-separated dimensionless values (default: rest at the "
             "static deflection).")] = None,
    out: Annotated[Path | None, typer.Option(help="Write the record to this HDF5 file.")] = None,
    plot: Annotated[Path | None, typer.Option(
        help="Save the response panel: time history, phase diagram, Poincare section at the "
             "forcing period (100 more periods) and spectrum.")] = None,
    as_json: JsonOpt = False,
):
    """Integrate the response at one mesh frequency: time history, phase diagram, HDF5 record."""
    from .analysis.contact import contact_regime
    from .integrate.rk4 import STATUS_TEXT
    from .models import build_system

    system = build_system(model, omega_h, _values(config, set_), steps_per_mesh=steps_per_mesh)
    try:
        from .simulate import simulate as run

        record = run(system, transient=transient, periods=periods,
                     samples_per_mesh=samples_per_mesh, y0=_parse_init(init))
    except IntegrationError as exc:
        if out is not None and exc.partial is not None:
            from .io.records import write_record

            write_record(out, exc.partial)
            exc.args = (exc.args[0] + f"; what was computed is in {out}",)
        raise
    contact = contact_regime(record.delta)
    result = {
        "model": system.name,
        "omega_h": system.omega_h,
        "rpm": system.rpm,
        "min_delta_over_b": contact.min_delta,
        "max_delta_over_b": contact.max_delta,
        "contact_regime": contact.regime,
        "fraction_drive_contact": contact.fraction_drive,
        "fraction_separated": contact.fraction_separated,
        "fraction_back_contact": contact.fraction_back,
        "status": STATUS_TEXT[record.status],
        "steps_per_mesh": system.steps_per_mesh,
        "forcing_period_mesh_periods": system.mesh_per_period,
        "warnings": system.warnings,
    }
    if out is not None:
        from .io.records import write_record

        write_record(out, record, extra={"contact": contact.as_dict()})
    if plot is not None:
        _response_panel(system, record, plot)
    if as_json:
        _print_json(result)
        return
    rpm = f" ({system.rpm:,.0f} rpm)" if system.rpm is not None else ""
    typer.echo(f"{system.name}: omega_h = {system.omega_h:g}{rpm}, "
               f"delta/b in [{contact.min_delta:.4f}, {contact.max_delta:.4f}], "
               f"{contact.regime}, status {result['status']}")
    for w in system.warnings:
        typer.echo(w)
    if out is not None:
        typer.echo(f"record written to {out}")
    if plot is not None:
        typer.echo(f"figure written to {plot}")


def _response_panel(system, record, plot: Path, classification=None) -> None:
    """The 2 x 2 response figure: the record, 100 more periods sectioned, the spectrum."""
    from .analysis.poincare import stroboscopic
    from .analysis.spectrum import record_spectrum
    from .plotting.panel import plot_panel

    section = stroboscopic(system, transient=0, periods=100, y0=record.final_state)
    spec = record_spectrum(record)
    plot.parent.mkdir(parents=True, exist_ok=True)
    plot_panel(record, section, spec, plot, classification=classification,
               peaks=spec.peaks(system.pinion_teeth))


def _system(model, omega_h, set_, config, steps_per_mesh):
    from .models import build_system

    return build_system(model, omega_h, _values(config, set_), steps_per_mesh=steps_per_mesh)


@app.command()
@reports_errors
def poincare(
    omega_h: OmegaOpt = None,
    model: ModelOpt = "bending-torsion",
    set_: SetOpt = None,
    config: ConfigOpt = None,
    section: Annotated[str, typer.Option(
        help="forcing | mesh (stroboscopic) | max (delta/b maxima) | hyperplane (see "
             "--observable, --level, --direction).")] = "forcing",
    observable: Annotated[str, typer.Option(help="delta, ddelta or force (hyperplane).")] = "delta",
    level: Annotated[float, typer.Option(help="Level of the hyperplane.")] = 1.0,
    direction: Annotated[int, typer.Option(help="+1 upward, -1 downward, 0 both.")] = -1,
    transient: TransientOpt = 100,
    periods: Annotated[int, typer.Option(help="Forcing periods sectioned.")] = 200,
    steps_per_mesh: StepsOpt = None,
    plot: PlotOpt = None,
    as_json: JsonOpt = False,
):
    """Poincare section: stroboscopic at the forcing or mesh period, or a hyperplane."""
    from .analysis import poincare as pc

    system = _system(model, omega_h, set_, config, steps_per_mesh)
    if section in ("forcing", "mesh"):
        sec = pc.stroboscopic(system, transient, periods, at=section)
    elif section == "max":
        sec = pc.maxima_section(system, transient=transient, periods=periods)
    elif section == "hyperplane":
        sec = pc.hyperplane(system, observable, level, direction, transient, periods)
    else:
        from .errors import ParameterError

        raise ParameterError(f"option '--section' = {section} is not allowed: allowed is "
                             "forcing, mesh, max or hyperplane")
    if plot is not None:
        from .plotting.panel import plot_section
        from .plotting.response import parameter_caption, plt

        fig, ax = plt.subplots(figsize=(6.5, 5), constrained_layout=True)
        plot_section(sec, ax=ax)
        fig.suptitle(parameter_caption(system), fontsize=8)
        plot.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(plot, dpi=150)
    out = {"model": system.name, "omega_h": system.omega_h, "rpm": system.rpm,
           "section": sec.kind, "points": len(sec), "tau": sec.tau.tolist(),
           "delta_over_b": sec.delta.tolist(), "ddelta_over_b": sec.ddelta.tolist()}
    if as_json:
        _print_json(out)
        return
    typer.echo(f"{sec.kind}: {len(sec)} points; delta/b in [{sec.delta.min():.6g}, "
               f"{sec.delta.max():.6g}]" if len(sec) else f"{sec.kind}: no points")
    if plot is not None:
        typer.echo(f"figure written to {plot}")


@app.command()
@reports_errors
def spectrum(
    omega_h: OmegaOpt = None,
    model: ModelOpt = "bending-torsion",
    set_: SetOpt = None,
    config: ConfigOpt = None,
    observable: Annotated[str, typer.Option(help="delta, ddelta, force or a state name.")]
    = "delta",
    window: Annotated[str, typer.Option(help="rect (whole periods) or hann.")] = "rect",
    transient: TransientOpt = 100,
    periods: PeriodsOpt = 20,
    steps_per_mesh: StepsOpt = None,
    peaks: Annotated[int, typer.Option(help="Number of labelled peaks.")] = 12,
    plot: PlotOpt = None,
    as_json: JsonOpt = False,
):
    """Amplitude spectrum over whole forcing periods, in mesh orders and Hz, peaks labelled."""
    from .analysis.spectrum import record_spectrum
    from .simulate import simulate as run

    system = _system(model, omega_h, set_, config, steps_per_mesh)
    rec = run(system, transient=transient, periods=periods,
              samples_per_mesh=min(64, system.steps_per_mesh))
    spec = record_spectrum(rec, observable, window)
    pk = spec.peaks(system.pinion_teeth, n=peaks)
    if plot is not None:
        from .plotting.panel import plot_spectrum
        from .plotting.response import parameter_caption, plt

        fig, ax = plt.subplots(figsize=(8, 4.5), constrained_layout=True)
        plot_spectrum(spec, ax=ax, peaks=pk)
        fig.suptitle(parameter_caption(system), fontsize=8)
        plot.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(plot, dpi=150)
    out = {"model": system.name, "omega_h": system.omega_h, "rpm": system.rpm,
           "window": window, "resolution_orders": float(spec.orders[1]), "peaks": pk}
    if as_json:
        _print_json(out)
        return
    typer.echo(f"spectrum of {observable}: resolution {spec.orders[1]:.4g} mesh orders")
    for p in pk:
        hz = f" ({p['hz']:.1f} Hz)" if "hz" in p else ""
        typer.echo(f"  {p['order']:9.5f} orders{hz}: {p['amplitude']:.4g}  {p['label']}")


@app.command()
@reports_errors
def classify(
    omega_h: OmegaOpt = None,
    model: ModelOpt = "bending-torsion",
    set_: SetOpt = None,
    config: ConfigOpt = None,
    transient: TransientOpt = 200,
    periods: Annotated[int, typer.Option(help="Forcing periods analysed.")] = 300,
    max_period: Annotated[int, typer.Option(help="Largest n of period-n.")] = 32,
    tol: Annotated[float, typer.Option(
        help="Repeat tolerance of the section, relative to the attractor size.")] = 1e-5,
    lyapunov: Annotated[bool, typer.Option(help="Compute the largest exponent.")] = True,
    steps_per_mesh: StepsOpt = None,
    plot: PlotOpt = None,
    as_json: JsonOpt = False,
):
    """Motion type (period-n, quasi-periodic, chaotic) with its evidence, and contact regime."""
    from .analysis.classify import classify as run_classify

    system = _system(model, omega_h, set_, config, steps_per_mesh)
    c = run_classify(system, transient=transient, periods=periods, max_period=max_period,
                     tol=tol, lyapunov=lyapunov)
    if plot is not None:
        from .simulate import simulate as run

        _response_panel(system, run(system, transient=transient, periods=2), plot, c)
    out = {"model": system.name, **c.as_dict()}
    if as_json:
        _print_json(out)
        return
    rpm = f" ({system.rpm:,.0f} rpm)" if system.rpm is not None else ""
    lam = ("" if c.lyapunov_per_period is None
           else f"; largest exponent {c.lyapunov_per_period:.4g} per forcing period")
    K = "" if c.zero_one_K is None else f"; 0-1 test K = {c.zero_one_K:.3f}"
    typer.echo(f"{system.name} at omega_h = {system.omega_h:g}{rpm}: {c.label} "
               f"({c.confidence} confidence){lam}{K}; {c.off_grid_lines} off-grid spectral "
               f"lines; {c.contact.get('regime', 'no backlash')}")
    for d in c.disagreements:
        typer.echo(f"  disagreement: {d}")


campaign_app = typer.Typer(help="Run, inspect and resume campaigns stored in HDF5.",
                           no_args_is_help=True)
app.add_typer(campaign_app, name="campaign")

QuietOpt = Annotated[bool, typer.Option("--quiet", "-q", help="No progress bar.")]
WorkersOpt = Annotated[int | None, typer.Option(help="Worker processes (default: all cores, "
                                                     "at most one per branch).")]


def _progress(quiet: bool):
    """A rich progress callback on a terminal, else None."""
    if quiet or not sys.stderr.isatty():
        return None, None
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    prog = Progress(TextColumn("points"), BarColumn(), MofNCompleteColumn(),
                    TextColumn("{task.fields[rate]}"), TimeElapsedColumn(),
                    TextColumn("elapsed,"), TimeRemainingColumn(), TextColumn("left"),
                    transient=False)
    task = prog.add_task("points", total=None, rate="")
    t0 = [None, 0]

    def update(done, total):
        import time as _t

        if t0[0] is None:
            t0[0], t0[1] = _t.monotonic(), done
        dt = _t.monotonic() - t0[0]
        rate = (done - t0[1]) / dt if dt > 0 else 0.0
        prog.update(task, completed=done, total=total, rate=f"{rate:.1f}/s")

    return prog, update


def campaign_caption(spec) -> str:
    """Model, fixed values (assumed ones starred), and the integration settings."""
    from .params import assumed_names, make_params

    params = make_params(spec.model, spec.params)
    swept = {a.name for a in spec.axes}
    assumed = set(assumed_names(params))
    units = {"T2": (1.0, " N m"), "b": (1e3, " mm"), "e_r": (1e6, " um")}
    if spec.model == "sdof":
        units = {}
    if spec.model in ("bending-torsion", "torsional"):
        keys = [k for k in ("k", "n1", "z1", "z2", "T2", "b", "e_r") if k not in swept]
    else:
        import dataclasses

        keys = [f.name for f in dataclasses.fields(params)
                if isinstance(getattr(params, f.name), (int, float)) and f.name not in swept]
    vals = ", ".join(
        f"{k} = {getattr(params, k) * units.get(k, (1.0, ''))[0]:g}{units.get(k, (1, ''))[1]}"
        f"{'*' if k in assumed else ''}" for k in keys)
    fixed = f", omega_h = {spec.omega_h:g}" if spec.omega_h is not None else ""
    floor = (f" (at least {spec.min_mesh_periods} mesh periods)"
             if spec.task != "panels" and spec.min_mesh_periods else "")
    return (f"{spec.model} model{fixed}, {vals}; {spec.transient} forcing periods of transient"
            f"{floor}, {spec.record} recorded per point"
            + ("\n* assumed value (MODEL.md section 6)" if assumed & set(keys) else ""))


def _campaign_figure(camp, plot: Path):
    from .plotting.orbit import plot_orbit_diagram

    rpm = None
    if camp.spec.model in ("bending-torsion", "torsional"):
        from .derived import GearScales
        from .params import make_params

        rpm = GearScales(make_params(camp.spec.model, camp.spec.params)).rpm_per_omega_h
    plot.parent.mkdir(parents=True, exist_ok=True)
    if camp.axis2 is None:
        plot_orbit_diagram(camp, plot, title=campaign_caption(camp.spec), rpm_per_unit=rpm)
        return [plot]
    out = []
    for i2, v in enumerate(camp.axis2):
        p = plot.with_name(f"{plot.stem}_{camp.spec.axes[1].name}{i2:03d}{plot.suffix}")
        title = campaign_caption(camp.spec) + f"; {camp.spec.axes[1].name} = {v:g}"
        plot_orbit_diagram(camp, p, rpm_per_unit=rpm, title=title,
                           branch_filter=lambda br, i2=i2: br["index2"] == i2)
        out.append(p)
    return out


def _campaign_summary(camp) -> dict:
    import numpy as np

    from .plotting.orbit import motion_class

    out = {"file": str(camp.path), "model": camp.spec.model, "axes": {
        a.name: [min(a.values), max(a.values), a.size] for a in camp.spec.axes},
        **camp.counts(), "branches": []}
    for b, br in enumerate(camp.branches):
        labels = camp["label"][b]
        regime = camp["regime"][b]
        rows = []
        start = 0
        for i in range(1, labels.size + 1):
            if i == labels.size or (motion_class(labels[i]), regime[i]) != (
                    motion_class(labels[start]), regime[start]):
                rows.append({"from": float(camp.axis[start]), "to": float(camp.axis[i - 1]),
                             "motion": labels[start] or "pending/failed",
                             "contact": camp.regime_name(regime[start])})
                start = i
        back = np.where(regime == 2)[0]
        out["branches"].append({**br, "intervals": rows,
                                "first_double_sided": float(camp.axis[back[0]])
                                if back.size else None})
    return out


def _report(camp, as_json: bool, plot: Path | None):
    files = _campaign_figure(camp, plot) if plot is not None else []
    summary = _campaign_summary(camp)
    summary["figures"] = [str(f) for f in files]
    if as_json:
        _print_json(summary)
        return
    c = camp.counts()
    typer.echo(f"{camp.path}: {c['done']} of {c['total']} points done, {c['failed']} failed, "
               f"{c['pending']} pending")
    for br in summary["branches"]:
        typer.echo(f"  branch {br['direction']} (ic {br['ic']}, axis-2 index {br['index2']}):")
        for r in br["intervals"]:
            typer.echo(f"    {camp.axis_name} {r['from']:.4g} .. {r['to']:.4g}: {r['motion']}, "
                       f"{r['contact']}")
    for f in files:
        typer.echo(f"figure written to {f}")


def _run_with_progress(path, data, workers, quiet):
    """Run a campaign with a progress bar on a terminal (none when quiet or piped)."""
    from .campaign import run_campaign

    prog, update = _progress(quiet)
    if prog is None:
        return run_campaign(path, data, workers=workers)
    with prog:
        return run_campaign(path, data, workers=workers, progress=update)


def _run_and_report(path, data, workers, quiet, as_json, plot):
    from .campaign import open_campaign

    _run_with_progress(path, data, workers, quiet or as_json)
    _report(open_campaign(path), as_json, plot)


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
    transient: Annotated[int, typer.Option(help="Forcing periods of transient per point.")]
    = 40,
    record: Annotated[int, typer.Option(help="Forcing periods analysed per point.")] = 30,
    steps_per_mesh: Annotated[int, typer.Option(help="0: default step.")] = 0,
    lyapunov: Annotated[bool, typer.Option(help="Largest exponent at each point.")] = False,
    out: Annotated[Path | None, typer.Option(help="HDF5 file (default results/bifurcation_"
                                                  "PARAM.h5).")] = None,
    plot: Annotated[Path | None, typer.Option(help="Figure (default results/bifurcation_"
                                                   "PARAM.png).")] = None,
    workers: WorkersOpt = None,
    quiet: QuietOpt = False,
    as_json: JsonOpt = False,
):
    """Orbit (bifurcation) diagram over one parameter, continued up and down (a one-axis
    campaign stored in HDF5, resumable with `cfdyn campaign resume`)."""
    from .campaign import build_spec, new_campaign
    from .errors import ParameterError

    if observable != "delta":
        raise ParameterError(f"option '--observable' = {observable} is not allowed: allowed is "
                             "delta")
    if values is not None:
        axis = {"name": param, "values": [float(v) for v in values.split(",") if v.strip()]}
    else:
        if param == "omega_h":
            start = 0.1 if start is None else start
            stop = 1.5 if stop is None else stop
        if start is None or stop is None:
            raise ParameterError(f"option '--start'/'--stop' missing: sweeping '{param}' needs "
                                 "both (or --values)")
        axis = {"name": param, "start": start, "stop": stop, "points": points}
    spec = build_spec(model, [axis], _values(config, set_), direction=direction,
                      initial_conditions=initial_conditions, transient=transient,
                      record=record, steps_per_mesh=steps_per_mesh, section=section,
                      lyapunov=lyapunov, omega_h=omega_h,
                      name=f"orbit diagram over {param}")
    if out is None:
        out = Path("results") / f"bifurcation_{param}.h5"
        if out.exists():  # the default output is a scratch file: replace it
            from .campaign.store import WriterLock

            with WriterLock(out):
                out.unlink()
                journal = out.with_name(out.name + ".journal")
                if journal.exists():
                    journal.unlink()
            if not as_json:
                typer.echo(f"replacing {out}", err=True)
    elif out.exists():
        raise ParameterError(f"option '--out' = {out} exists: remove it, choose another file, "
                             "or continue it with `cfdyn campaign resume`")
    plot = plot or out.with_suffix(".png")
    _run_and_report(out, new_campaign(out, spec), workers, quiet, as_json, plot)


def _figure_for(camp, png: Path) -> list[Path]:
    """The figure of a finished campaign: orbit diagram, limit chart or regime map."""
    if camp.spec.task == "limit":
        from .plotting.limits import plot_limit_chart

        plot_limit_chart(camp, png, title=campaign_caption(camp.spec))
        return [png]
    if camp.axis2 is not None and camp.axis_name == "omega_h":
        from .plotting.limits import plot_regime_map

        d = "up" if camp.spec.direction in ("up", "both") else "down"
        plot_regime_map(camp, png, title=campaign_caption(camp.spec), direction=d)
        return [png]
    return _campaign_figure(camp, png)


def run_spec_file(spec_file: Path, results: Path, workers=None, quiet=False, force=False):
    """Run (or resume, or only redraw) one spec into ``results``; returns its summary."""
    from .campaign import load_campaign, load_spec, new_campaign, open_campaign
    from .campaign.panels import run_panels
    from .errors import ParameterError

    spec = load_spec(spec_file)
    text = spec_file.read_text()
    png = results / f"{spec_file.stem}.png"
    if spec.task == "panels":
        return run_panels(spec, png, data_dir=results / "data",
                          caption=f"{spec.name}\n{campaign_caption(spec)}")
    out = results / "data" / f"{spec_file.stem}.h5"
    if out.exists():
        data = load_campaign(out)
        if data.spec != spec:
            if not force:
                raise ParameterError(
                    f"campaign file '{out}' holds another spec than '{spec_file}': remove it "
                    "or pass --force to recompute")
            out.unlink()
            data = new_campaign(out, spec, spec_text=text)
    else:
        data = new_campaign(out, spec, spec_text=text)
    if data.done < data.total:
        _run_with_progress(out, data, workers, quiet)
    camp = open_campaign(out)
    files = _figure_for(camp, png)
    summary = _campaign_summary(camp)
    summary["figures"] = [str(f) for f in files]
    png.with_suffix(".json").write_text(json.dumps(_finite(summary), indent=2, default=float))
    return summary


@campaign_app.command("run")
@reports_errors
def campaign_run(
    spec_path: Annotated[Path, typer.Argument(help="Campaign spec (TOML) or a folder of "
                                                   "specs (every *.toml, in name order).")],
    results: Annotated[Path, typer.Option(help="Folder for figures and summaries; HDF5 data "
                                               "goes to RESULTS/data/.")] = Path("results"),
    workers: WorkersOpt = None,
    force: Annotated[bool, typer.Option(help="Recompute campaigns whose stored spec "
                                             "differs.")] = False,
    quiet: QuietOpt = False,
    as_json: JsonOpt = False,
):
    """Run campaign specs: new ones are computed, interrupted ones resumed, finished ones only
    redrawn.  Figures and JSON summaries go to RESULTS/, HDF5 to RESULTS/data/."""
    import time as _time

    from .errors import ParameterError

    if spec_path.is_dir():
        files = sorted(spec_path.glob("*.toml"))
        if not files:
            raise ParameterError(f"folder '{spec_path}' holds no *.toml campaign specs")
    elif spec_path.exists():
        files = [spec_path]
    else:
        raise ParameterError(f"campaign spec '{spec_path}': no such file or folder")
    summaries = {}
    for f in files:
        t0 = _time.perf_counter()
        summaries[f.stem] = run_spec_file(f, results, workers, quiet or as_json, force)
        summaries[f.stem]["seconds"] = _time.perf_counter() - t0
        if not as_json:
            typer.echo(f"{f}: done in {summaries[f.stem]['seconds']:.1f} s -> "
                       f"{results / (f.stem + '.png')}")
    if as_json:
        _print_json(summaries)


@campaign_app.command("resume")
@reports_errors
def campaign_resume(
    file: Annotated[Path, typer.Argument(help="Campaign HDF5 file.")],
    plot: PlotOpt = None,
    workers: WorkersOpt = None,
    quiet: QuietOpt = False,
    as_json: JsonOpt = False,
):
    """Finish an interrupted campaign without recomputing finished points."""
    from .campaign import load_campaign

    _run_and_report(file, load_campaign(file), workers, quiet, as_json, plot)


@campaign_app.command("status")
@reports_errors
def campaign_status(file: Annotated[Path, typer.Argument(help="Campaign HDF5 file.")],
                    as_json: JsonOpt = False):
    """Points done, failed and pending (journal of an interrupted run included)."""
    from .campaign import open_campaign

    camp = open_campaign(file)
    c = camp.counts()
    if as_json:
        _print_json({"file": str(file), **c})
        return
    typer.echo(f"{file}: {c['done']} of {c['total']} done, {c['failed']} failed, "
               f"{c['pending']} pending")


@campaign_app.command("show")
@reports_errors
def campaign_show(file: Annotated[Path, typer.Argument(help="Campaign HDF5 file.")],
                  plot: PlotOpt = None, as_json: JsonOpt = False):
    """Summarise a campaign (motion and contact intervals per branch) and draw its figure."""
    from .campaign import open_campaign

    _report(open_campaign(file), as_json, plot)


def _parse_over(item: str) -> dict:
    """``name=a:b:n`` (inclusive linspace) or ``name=v1,v2,...`` into an axis dict."""
    from .errors import ParameterError

    if "=" not in item:
        raise ParameterError(f"option '--over' = {item!r} is not of the form name=a:b:n or "
                             "name=v1,v2,...")
    name, rhs = (t.strip() for t in item.split("=", 1))
    try:
        if ":" in rhs:
            a, b, n = rhs.split(":")
            return {"name": name, "start": float(a), "stop": float(b), "points": int(n)}
        return {"name": name, "values": [float(v) for v in rhs.split(",") if v.strip()]}
    except ValueError:
        raise ParameterError(f"option '--over' = {item!r} is not of the form name=a:b:n or "
                             "name=v1,v2,...") from None


@app.command()
@reports_errors
def limit(
    model: ModelOpt = "bending-torsion",
    set_: SetOpt = None,
    config: ConfigOpt = None,
    range_: Annotated[tuple[float, float], typer.Option(
        "--range", help="omega_h interval searched.")] = (0.05, 1.5),
    tol: Annotated[float, typer.Option(help="Width to which each boundary is refined.")]
    = 1e-3,
    over: Annotated[list[str] | None, typer.Option(
        help="Limit chart: name=a:b:n or name=v1,v2 (once or twice), stored as a campaign.")]
    = None,
    transient: Annotated[int, typer.Option(help="Forcing periods of transient per trial.")]
    = 40,
    record: Annotated[int, typer.Option(help="Forcing periods examined per trial.")] = 20,
    out: Annotated[Path | None, typer.Option(help="HDF5 of a limit chart (default "
                                                  "results/limit_chart.h5).")] = None,
    plot: PlotOpt = None,
    workers: WorkersOpt = None,
    quiet: QuietOpt = False,
    as_json: JsonOpt = False,
):
    """Reverse-contact limit frequency (lowest omega_h with double-sided impact), up and down,
    in omega_h and rpm, with the separation onset; or a limit chart with --over."""
    from .errors import ParameterError

    values = _values(config, set_)
    if over:
        from .campaign import build_spec, new_campaign, open_campaign
        from .plotting.limits import plot_limit_chart

        axes = [_parse_over(o) for o in over]
        spec = build_spec(model, axes, values, task="limit", direction="up",
                          transient=transient, record=record, limit_range=tuple(range_),
                          limit_tol=tol, name="reverse-contact limit chart")
        out = out or Path("results") / "limit_chart.h5"
        if out.exists():
            raise ParameterError(f"option '--out' = {out} exists: remove it or continue it "
                                 "with `cfdyn campaign resume`")
        _run_with_progress(out, new_campaign(out, spec), workers, quiet or as_json)
        camp = open_campaign(out)
        plot = plot or out.with_suffix(".png")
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
                              "separation_up", "separation_rpm_up"):
                        v = float(camp[k][b, i])
                        row[k] = None if v != v else v
                rows.append(row)
        if as_json:
            _print_json({"file": str(out), "figure": str(plot), "rows": rows})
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
    from .analysis.limit import DOUBLE, SEPARATION, find_limits

    res = find_limits(model, values=values, omega_range=tuple(range_), tol=tol,
                      transient=transient, record=record)
    if plot is not None:
        from .params import make_params
        from .plotting.limits import plot_limit_search
        from .plotting.response import gear_values

        plot.parent.mkdir(parents=True, exist_ok=True)
        params = make_params(model, values)
        title = f"{model} model, " + (gear_values(params) + "\n* assumed value (MODEL.md "
                                      "section 6)" if hasattr(params, "k") else "")
        plot_limit_search(res, plot, title=title)
    if as_json:
        _print_json(res.as_dict())
        return
    for kind in (DOUBLE, SEPARATION):
        for d in ("up", "down"):
            b = res.get(kind, d)
            if b.omega_h is None:
                continue
            rpm = "" if b.rpm is None else f" = {b.rpm:,.0f} rpm"
            typer.echo(f"{kind} onset, sweep {d}: omega_h = {b.omega_h:.4f} +- "
                       f"{b.uncertainty:.1e}{rpm}; motion {b.motion_below} below, "
                       f"{b.motion_above} above")
    if res.hysteresis is not None:
        typer.echo(f"hysteresis of the limit: {res.hysteresis:.4f} in omega_h")
    for m in res.messages:
        typer.echo(m)
    if plot is not None:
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
    transient: Annotated[int, typer.Option(help="Forcing periods of transient per point.")]
    = 40,
    record: Annotated[int, typer.Option(help="Forcing periods analysed per point.")] = 20,
    out: Annotated[Path | None, typer.Option(help="HDF5 file (default results/map.h5).")]
    = None,
    plot: PlotOpt = None,
    workers: WorkersOpt = None,
    quiet: QuietOpt = False,
    as_json: JsonOpt = False,
):
    """Regime map: a two-axis campaign coloured by contact regime, motion types marked, with
    the reverse-contact limit curve."""
    from .campaign import build_spec, new_campaign, open_campaign
    from .errors import ParameterError
    from .plotting.limits import plot_regime_map

    spec = build_spec(model, [_parse_over(x), _parse_over(y)], _values(config, set_),
                      direction=direction, transient=transient, record=record,
                      name="regime map")
    out = out or Path("results") / "map.h5"
    if out.exists():
        raise ParameterError(f"option '--out' = {out} exists: remove it or continue it with "
                             "`cfdyn campaign resume`")
    _run_with_progress(out, new_campaign(out, spec), workers, quiet or as_json)
    camp = open_campaign(out)
    plot = plot or out.with_suffix(".png")
    plot.parent.mkdir(parents=True, exist_ok=True)
    d = "up" if direction in ("up", "both") else "down"
    plot_regime_map(camp, plot, title=campaign_caption(spec), direction=d)
    summary = _campaign_summary(camp)
    if as_json:
        _print_json({**summary, "figure": str(plot)})
        return
    c = camp.counts()
    typer.echo(f"{out}: {c['done']} points done, {c['failed']} failed; map written to {plot}")


@app.command()
@reports_errors
def bench(as_json: JsonOpt = False,
          startup: Annotated[bool, typer.Option(help="Also time cold and warm start-up.")] = True,
          sweeps: Annotated[bool, typer.Option(help="Also time sweeps on 1 and 2 workers and "
                                                    "the peak memory of campaigns.")] = True,
          memory_points: Annotated[str, typer.Option(
              help="Comma-separated campaign sizes for the peak-memory test (100000 takes "
                   "about 2 minutes).")] = "1000,10000"):
    """Benchmark: ns per RK4 step, ratios to scipy DOP853, sweep throughput, memory, start-up."""
    from .bench import run_all
    from .errors import ParameterError

    try:
        sizes = tuple(int(v) for v in memory_points.split(","))
        if not sizes or min(sizes) < 1:
            raise ValueError
    except ValueError:
        raise ParameterError(f"option '--memory-points' = {memory_points!r} is not allowed: "
                             "allowed are comma-separated integers >= 1") from None
    res = run_all(startup=startup, sweeps=sweeps, memory_points=sizes)
    if as_json:
        _print_json(res)
        return
    m = res["machine"]
    typer.echo(f"machine: {m['cpu']}, {m['cores']} cores; numpy {m['numpy']}, "
               f"numba {m['numba']}; {m['date_utc']}")
    for name, r in res["rk4"].items():
        typer.echo(f"  {name:16s} {r['seconds_per_step'] * 1e9:8.1f} ns per RK4 step "
                   f"({r['steps_per_mesh']} steps per mesh period)")
        if "direct_seconds_per_step" in r:
            d = r["direct_seconds_per_step"]
            typer.echo(f"  {'':16s} {d * 1e9:8.1f} ns with the coefficients evaluated at every "
                       f"stage instead of tabulated ({d / r['seconds_per_step']:.1f}x)")
    d = res["dop853"]
    typer.echo(f"  DOP853 (rtol 1e-11): {d['dop853_seconds_per_mesh_period'] * 1e3:.2f} ms per "
               f"mesh period; RK4 {d['rk4_seconds_per_mesh_period'] * 1e6:.1f} us; ratio "
               f"{d['speedup_per_mesh_period']:.0f}x; states differ by "
               f"{d['max_state_difference']:.1e}")
    e = res["dop853_equal_accuracy"]
    if "dop853_rtol" in e:
        typer.echo(f"  at equal accuracy (state error {e['rk4_error']:.1e}): DOP853 rtol "
                   f"{e['dop853_rtol']:.0e}, {e['dop853_seconds_per_mesh_period'] * 1e3:.2f} ms "
                   f"per mesh period, {e['speedup_at_equal_accuracy']:.0f}x the RK4 time")
        typer.echo(f"  {'':16s} per mesh period: DOP853 "
                   f"{e['dop853_evaluations_per_mesh_period']:.0f} evaluations of "
                   f"{e['dop853_seconds_per_evaluation'] * 1e6:.1f} us, RK4 "
                   f"{e['rk4_evaluations_per_mesh_period']} of "
                   f"{e['rk4_seconds_per_evaluation'] * 1e9:.1f} ns")
    if "sweep" in res:
        sw = res["sweep"]
        typer.echo(f"  sweep of {sw['points']} points x {sw['forcing_periods_per_point']} "
                   f"forcing periods: {sw['seconds_1_worker']:.1f} s on 1 worker, "
                   f"{sw['seconds_2_worker']:.1f} s on 2 (speed-up {sw['speedup_2_workers']:.2f}; "
                   f"{sw['speedup_2_workers_after_startup']:.2f} without the "
                   f"{sw['worker_startup_seconds']:.1f} s the workers take to start)")
        typer.echo("  campaign peak memory (serial, sdof): " + ", ".join(
            f"{k} points {v['peak_rss_mib']:.0f} MiB ({v['seconds']:.0f} s)"
            for k, v in res["memory"].items()))
    if "startup" in res:
        st = res["startup"]
        typer.echo(f"  start-up: cold {st['cold_start_seconds']:.1f} s, warm "
                   f"{st['warm_start_seconds']:.1f} s (cfdyn simulate); cfdyn info "
                   f"{st['info_seconds']:.2f} s")


@app.command("clear-cache")
def clear_cache():
    """Delete numba's compiled kernels of cfdyn (after editing kernels, or if stale)."""
    import shutil
    from pathlib import Path as _P

    roots = []
    import os

    env = os.environ.get("NUMBA_CACHE_DIR")
    if env:
        roots.append(_P(env))
    roots.append(_P(__file__).resolve().parent)
    removed = 0
    for root in roots:
        for d in root.rglob("__pycache__"):
            for f in list(d.glob("*.nbi")) + list(d.glob("*.nbc")):
                f.unlink()
                removed += 1
        if env and root == _P(env) and root.exists():
            shutil.rmtree(root, ignore_errors=True)
    typer.echo(f"removed {removed} cached kernel files")


def main() -> None:
    """Console-script entry point."""
    app(prog_name="cfdyn")


if __name__ == "__main__":
    sys.exit(main())
