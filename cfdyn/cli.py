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
    omega_h: Annotated[float, typer.Option("--omega-h", "-w",
                                           help="Dimensionless mesh frequency omega_h.")] = 0.3,
    model: ModelOpt = "bending-torsion",
    set_: SetOpt = None,
    config: ConfigOpt = None,
    transient: Annotated[int, typer.Option(help="Forcing periods dropped as transient.")] = 30,
    periods: Annotated[int, typer.Option(help="Forcing periods recorded.")] = 2,
    steps_per_mesh: Annotated[int | None, typer.Option(
        help="RK4 steps per mesh period (default: max(64, 2 pi/(0.1 omega_h)), see "
             "docs/accuracy.md).")] = None,
    samples_per_mesh: Annotated[int | None, typer.Option(
        help="Recorded samples per mesh period (default: every step).")] = None,
    init: Annotated[str | None, typer.Option(
        help="Initial state, comma-separated dimensionless values (default: rest at the "
             "static deflection).")] = None,
    out: Annotated[Path | None, typer.Option(help="Write the record to this HDF5 file.")] = None,
    plot: Annotated[Path | None, typer.Option(help="Save the response figure (PNG, PDF).")] = None,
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
        from .plotting.response import plot_response

        plot.parent.mkdir(parents=True, exist_ok=True)
        plot_response(record, plot)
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
