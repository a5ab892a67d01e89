"""Single-point commands: ``simulate``, ``poincare``, ``spectrum``, ``classify``."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from ..errors import IntegrationError, ParameterError
from .common import (
    ConfigOpt,
    JsonOpt,
    ModelOpt,
    OmegaOpt,
    PeriodsOpt,
    PlotOpt,
    QuietLinesOpt,
    ResultLines,
    RpmOpt,
    SetOpt,
    SettleFlagOpt,
    StepsOpt,
    TransientOpt,
    app,
    data_path,
    gather_values,
    plot_path,
    print_json,
    reports_errors,
    write_new,
)


def parse_init(text: str | None):
    if text is None:
        return None
    from ..errors import ParameterError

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
    rpm: RpmOpt = None,
    model: ModelOpt = "bending-torsion",
    set_: SetOpt = None,
    config: ConfigOpt = None,
    transient: TransientOpt = 30,
    periods: PeriodsOpt = 2,
    settle: SettleFlagOpt = False,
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
    quiet: QuietLinesOpt = False,
):
    """Integrate the response at one mesh frequency: time history, phase diagram, HDF5 record."""
    say = ResultLines(quiet)
    from ..analysis.contact import contact_regime
    from ..integrate.rk4 import STATUS_TEXT
    from ..models import build_system

    out, plot = data_path(out), plot_path(plot)
    system = build_system(model, omega_h, gather_values(config, set_),
                          steps_per_mesh=steps_per_mesh, rpm=rpm)
    try:
        from ..analysis.settling import rule_for
        from ..response import simulate as run

        record = run(system, transient=transient, periods=periods,
                     samples_per_mesh=samples_per_mesh, y0=parse_init(init),
                     settle=rule_for(settle))
    except IntegrationError as exc:
        if out is not None and exc.partial is not None:
            from ..io.records import write_record

            partial = exc.partial
            write_new(out, lambda p: write_record(p, partial))
            exc.args = (exc.args[0] + f"; what was computed is in {out}",)
        raise
    contact = contact_regime(record.delta)
    if not system.has_backlash:
        contact = dataclasses.replace(contact, regime="no backlash", fraction_drive=None,
                                      fraction_separated=None, fraction_back=None)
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
        "transient_periods": record.transient.periods,
        "transient_settled": record.transient.settled,
        "steps_per_mesh": system.steps_per_mesh,
        "forcing_period_mesh_periods": system.mesh_per_period,
        "warnings": system.warnings,
    }
    if system.name == "bending-torsion":  # in SI: dynamic factor, DTE, accelerations, forces
        from ..quantities import quantities

        result["physical"] = quantities(record).summary()
    if out is not None:
        from ..io.records import write_record

        write_new(out, lambda p: write_record(p, record, extra={"contact": contact.as_dict()}))
    if plot is not None:
        response_panel(system, record, plot)
    if as_json:
        print_json(result)
        return
    rpm = f" ({system.rpm:,.0f} rpm)" if system.rpm is not None else ""
    say(f"{system.name}: {system.model.frequency or 'omega_h'} = {system.omega_h:g}{rpm}, "
        f"delta/b in [{contact.min_delta:.4f}, {contact.max_delta:.4f}], "
        f"{contact.regime}, status {result['status']}"
        + (f"; transient {record.transient.periods} of at most {transient} forcing periods"
           if settle else ""))
    for w in system.warnings:
        say.warning(w)
    if out is not None:
        say(f"record written to {out}")
    if plot is not None:
        say(f"figure written to {plot}")


def response_panel(system, record, plot: Path, classification=None) -> None:
    """The 2 x 2 response figure: the record, 100 more periods sectioned, the spectrum."""
    from ..analysis.poincare import stroboscopic
    from ..analysis.spectrum import record_spectrum
    from ..plotting.panel import plot_panel

    section = stroboscopic(system, transient=0, periods=100, y0=record.final_state)
    spec = record_spectrum(record)
    plot_panel(record, section, spec, plot, classification=classification,
               peaks=spec.peaks(system.pinion_teeth))


def bound_system(model, omega_h, set_, config, steps_per_mesh, rpm=None):
    from ..models import build_system

    return build_system(model, omega_h, gather_values(config, set_), steps_per_mesh=steps_per_mesh,
                        rpm=rpm)


@app.command()
@reports_errors
def poincare(
    omega_h: OmegaOpt = None,
    rpm: RpmOpt = None,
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
    quiet: QuietLinesOpt = False,
):
    """Poincare section: stroboscopic at the forcing or mesh period, or a hyperplane."""
    say = ResultLines(quiet)
    from .. import validate
    from ..analysis import poincare as pc
    from ..errors import ParameterError
    from ..response import SECTION_OBSERVABLES

    plot = plot_path(plot)
    if section not in ("forcing", "mesh", "max", "hyperplane"):
        raise ParameterError(f"option '--section' = {section} is not allowed: allowed is "
                             "forcing, mesh, max or hyperplane")
    validate.number("--level", level)
    if direction not in (-1, 0, 1):
        raise ParameterError(f"option '--direction' = {direction} is not allowed: allowed "
                             "is +1 (upward), -1 (downward) or 0 (both)")
    if observable not in SECTION_OBSERVABLES:
        raise ParameterError(f"option '--observable' = {observable} is not allowed: "
                             f"allowed is {', '.join(SECTION_OBSERVABLES)}")
    system = bound_system(model, omega_h, set_, config, steps_per_mesh, rpm)
    if section in ("forcing", "mesh"):
        sec = pc.stroboscopic(system, transient, periods, at=section)
    elif section == "max":
        sec = pc.maxima_section(system, transient=transient, periods=periods)
    else:
        sec = pc.hyperplane(system, observable, level, direction, transient, periods)
    if plot is not None:
        from ..plotting.panel import plot_section
        from ..plotting.response import axis_names, parameter_caption, plt

        fig, ax = plt.subplots(figsize=(6.5, 5), constrained_layout=True)
        plot_section(sec, ax=ax, names=axis_names(system))
        fig.suptitle(parameter_caption(system), fontsize=8)
        fig.savefig(plot, dpi=150)
        plt.close(fig)
    out = {"model": system.name, "omega_h": system.omega_h, "rpm": system.rpm,
           "section": sec.kind, "points": len(sec), "tau": sec.tau.tolist(),
           "delta_over_b": sec.delta.tolist(), "ddelta_over_b": sec.ddelta.tolist()}
    if as_json:
        print_json(out)
        return
    say(f"{sec.kind}: {len(sec)} points; delta/b in [{sec.delta.min():.6g}, "
        f"{sec.delta.max():.6g}]" if len(sec) else f"{sec.kind}: no points")
    if plot is not None:
        say(f"figure written to {plot}")


@app.command()
@reports_errors
def spectrum(
    omega_h: OmegaOpt = None,
    rpm: RpmOpt = None,
    model: ModelOpt = "bending-torsion",
    set_: SetOpt = None,
    config: ConfigOpt = None,
    observable: Annotated[str, typer.Option(
        help="delta, ddelta, force, a state name, or a physical observable of a gear model "
             "(dte, mesh_force, ax1, disp_x1, vel_x1, Fx1, ...: cfdyn info lists them).")]
    = "delta",
    orders: Annotated[str, typer.Option(
        help="Frequency axis: mesh (mesh orders), pinion (orders of the pinion's rotation) "
             "or hz.")] = "mesh",
    range_: Annotated[tuple[float, float] | None, typer.Option(
        "--range", help="Frequencies shown and searched for peaks, LO HI on the --orders "
                        "axis (default 0 to 6 mesh orders).")] = None,
    g: Annotated[bool, typer.Option(
        "--g", help="Accelerations in g (9.80665 m/s^2) instead of m/s^2.")] = False,
    window: Annotated[str, typer.Option(help="rect (whole periods) or hann.")] = "rect",
    transient: TransientOpt = 100,
    periods: PeriodsOpt = 20,
    steps_per_mesh: StepsOpt = None,
    peaks: Annotated[int, typer.Option(help="Number of labelled peaks.")] = 12,
    plot: PlotOpt = None,
    as_json: JsonOpt = False,
    quiet: QuietLinesOpt = False,
):
    """Amplitude spectrum over whole forcing periods, in mesh or pinion orders or Hz, peaks
    labelled, the amplitude in the observable's unit."""
    say = ResultLines(quiet)
    from .. import validate
    from ..analysis.spectrum import check_frequency_axis, check_window, record_spectrum
    from ..quantities import check_observable, display_unit
    from ..response import simulate as run

    plot = plot_path(plot)
    check_window(window)
    peaks = validate.integer("--peaks", peaks, 0, 1000, "labelled peaks")
    system = bound_system(model, omega_h, set_, config, steps_per_mesh, rpm)
    check_observable(system, observable)
    check_frequency_axis(orders, system.pinion_teeth is not None)
    samples = min(64, system.steps_per_mesh)
    lo, hi = frequency_range(system, orders, range_, samples)
    rec = run(system, transient=transient, periods=periods, samples_per_mesh=samples)
    spec = record_spectrum(rec, observable, window, g=g)
    f = spec.frequency(orders)
    inside = np.zeros(spec.amplitude.size, bool)
    inside[(f >= lo) & (f <= hi)] = True
    shown = dataclasses.replace(spec, amplitude=np.where(inside, spec.amplitude, 0.0))
    pk = shown.peaks(system.pinion_teeth, n=peaks)
    if plot is not None:
        from ..plotting.panel import plot_spectrum
        from ..plotting.response import axis_names, parameter_caption, plt

        fig, ax = plt.subplots(figsize=(8, 4.5), constrained_layout=True)
        plot_spectrum(spec, ax=ax, peaks=pk, names=axis_names(system), axis=orders,
                      limits=(lo, hi))
        fig.suptitle(parameter_caption(system), fontsize=8)
        fig.savefig(plot, dpi=150)
        plt.close(fig)
    unit = display_unit(spec.unit)
    out = {"model": system.name, "omega_h": system.omega_h, "rpm": system.rpm,
           "observable": observable, "unit": spec.unit, "window": window,
           "frequency_axis": orders, "range": [lo, hi],
           "resolution_orders": float(spec.orders[1]),
           "resolution": float(f[1]), "peaks": pk}
    if as_json:
        print_json(out)
        return
    say(f"spectrum of {observable} [{unit}] at {speed_text(system)}: resolution "
        f"{f[1]:.4g} {AXIS_WORDS[orders]}, {lo:g} to {hi:g}")
    for p in pk:
        where = {"mesh": p["order"], "pinion": p.get("pinion_order"), "hz": p.get("hz")}
        more = [f"{p['order']:.5g} mesh orders" if orders != "mesh" else None,
                f"{p['hz']:.1f} Hz" if "hz" in p and orders != "hz" else None]
        more = ", ".join(m for m in more if m)
        say(f"  {where[orders]:10.5g} {AXIS_WORDS[orders]}" + (f" ({more})" if more else "")
            + f": {p['amplitude']:.4g} {unit}  {p['label']}")
    if plot is not None:
        say(f"figure written to {plot}")


AXIS_WORDS = {"mesh": "mesh orders", "pinion": "pinion orders", "hz": "Hz"}


def frequency_range(system, axis: str, given, samples_per_mesh: int) -> tuple[float, float]:
    """(lo, hi) on the frequency ``axis``: ``given`` checked against 0 and the record's
    Nyquist frequency, or 0 to 6 mesh orders (clipped at the Nyquist frequency)."""
    per_mesh = {"mesh": 1.0, "pinion": float(system.pinion_teeth or 1),
                "hz": (system.pinion_teeth or 1) * (system.rpm or 0.0) / 60.0}[axis]
    nyquist = samples_per_mesh / 2 * per_mesh
    if given is None:
        return 0.0, min(6.0 * per_mesh, nyquist)
    lo, hi = (float(v) for v in given)
    if not (0.0 <= lo < hi <= nyquist):
        raise ParameterError(f"option '--range' = {lo:g} {hi:g} is not allowed: allowed is "
                             f"0 <= LO < HI <= {nyquist:.6g} {AXIS_WORDS[axis]} (the record's "
                             f"{samples_per_mesh} samples a mesh period)")
    return lo, hi


def speed_text(system) -> str:
    """``omega_h = W (R rpm)``: the speed in both units (rpm for the gear models)."""
    rpm = "" if system.rpm is None else f" ({system.rpm:,.0f} rpm)"
    return f"omega_h = {system.omega_h:g}{rpm}"


@app.command()
@reports_errors
def classify(
    omega_h: OmegaOpt = None,
    rpm: RpmOpt = None,
    model: ModelOpt = "bending-torsion",
    set_: SetOpt = None,
    config: ConfigOpt = None,
    transient: TransientOpt = 200,
    periods: Annotated[int, typer.Option(help="Forcing periods analysed.")] = 300,
    settle: SettleFlagOpt = False,
    max_period: Annotated[int, typer.Option(help="Largest n of period-n.")] = 32,
    tol: Annotated[float, typer.Option(
        help="Repeat tolerance of the section, relative to the attractor size.")] = 1e-5,
    lyapunov: Annotated[bool, typer.Option(help="Compute the largest exponent.")] = True,
    steps_per_mesh: StepsOpt = None,
    plot: PlotOpt = None,
    as_json: JsonOpt = False,
    quiet: QuietLinesOpt = False,
):
    """Motion type (period-n, quasi-periodic, chaotic) with its evidence, and contact regime."""
    say = ResultLines(quiet)
    from ..analysis.classify import Policy
    from ..analysis.classify import classify as run_classify
    from ..analysis.settling import rule_for

    plot = plot_path(plot)
    Policy(max_period=max_period, tol=tol)  # checked before any work
    system = bound_system(model, omega_h, set_, config, steps_per_mesh, rpm)
    c = run_classify(system, transient=transient, periods=periods, max_period=max_period,
                     tol=tol, lyapunov=lyapunov,
                     settle=rule_for(settle, max_period))
    if plot is not None:
        from ..response import simulate as run

        # the transient the classification ran (settled, or whole where its record
        # disagreed), run again as a fixed one: the same steps bit for bit, so the panel
        # shows the response classified, not one settled anew
        ran = transient if c.transient_periods is None else c.transient_periods
        response_panel(system, run(system, transient=ran, periods=2), plot, c)
    out = {"model": system.name, **c.as_dict()}
    if c.label == "diverged":
        from ..errors import RunFailed

        raise RunFailed(f"classify: {c.contact.get('error', 'the response diverged')}")
    if as_json:
        print_json(out)
        return
    rpm = f" ({system.rpm:,.0f} rpm)" if system.rpm is not None else ""
    lam = ("" if c.lyapunov_per_period is None
           else f"; largest exponent {c.lyapunov_per_period:.4g} per forcing period")
    K = "" if c.zero_one_K is None else f"; 0-1 test K = {c.zero_one_K:.3f}"
    settled = (f"; transient {c.transient_periods} of at most {transient} forcing periods"
               if settle else "")
    say(f"{system.name} at omega_h = {system.omega_h:g}{rpm}: {c.label} "
        f"({c.confidence} confidence){lam}{K}; {c.off_grid_lines} off-grid spectral "
        f"lines; {c.contact.get('regime', 'no backlash')}{settled}")
    for d in c.disagreements:
        say(f"  disagreement: {d}")
