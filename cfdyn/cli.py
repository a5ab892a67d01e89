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
        from .analysis.poincare import stroboscopic
        from .analysis.spectrum import record_spectrum
        from .plotting.panel import plot_panel

        section = stroboscopic(system, transient=0, periods=100, y0=record.final_state)
        spec = record_spectrum(record)
        z1 = system.params.z1 if system.scales is not None else None
        plot.parent.mkdir(parents=True, exist_ok=True)
        plot_panel(record, section, spec, plot, peaks=spec.peaks(z1))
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
    z1 = system.params.z1 if system.scales is not None else None
    pk = spec.peaks(z1, n=peaks)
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
        from .analysis.poincare import stroboscopic
        from .analysis.spectrum import record_spectrum
        from .plotting.panel import plot_panel
        from .simulate import simulate as run

        rec = run(system, transient=transient, periods=2)
        sec = stroboscopic(system, transient=0, periods=100, y0=rec.final_state)
        spec = record_spectrum(rec)
        z1 = system.params.z1 if system.scales is not None else None
        plot.parent.mkdir(parents=True, exist_ok=True)
        plot_panel(rec, sec, spec, plot, classification=c, peaks=spec.peaks(z1))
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


@app.command()
def bench(as_json: JsonOpt = False,
          startup: Annotated[bool, typer.Option(help="Also time cold and warm start-up.")] = True):
    """Benchmark the kernels: ns per RK4 step, ratio to scipy DOP853, start-up times."""
    from .bench import run_all

    res = run_all(startup=startup)
    if as_json:
        _print_json(res)
        return
    m = res["machine"]
    typer.echo(f"machine: {m['cpu']}, {m['cores']} cores; numpy {m['numpy']}, "
               f"numba {m['numba']}; {m['date_utc']}")
    for name, r in res["rk4"].items():
        typer.echo(f"  {name:16s} {r['seconds_per_step'] * 1e9:8.1f} ns per RK4 step "
                   f"({r['steps_per_mesh']} steps per mesh period)")
    d = res["dop853"]
    typer.echo(f"  DOP853 (rtol 1e-11): {d['dop853_seconds_per_mesh_period'] * 1e3:.2f} ms per "
               f"mesh period; RK4 {d['rk4_seconds_per_mesh_period'] * 1e6:.1f} us; ratio "
               f"{d['speedup_per_mesh_period']:.0f}x; states differ by "
               f"{d['max_state_difference']:.1e}")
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
    env = __import__("os").environ.get("NUMBA_CACHE_DIR")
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
