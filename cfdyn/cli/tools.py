"""``cfdyn bench`` and ``cfdyn clear-cache``."""

from __future__ import annotations

from typing import Annotated

import typer

from .common import (
    JsonOpt,
    app,
    print_json,
    reports_errors,
)


@app.command()
@reports_errors
def bench(as_json: JsonOpt = False,
          startup: Annotated[bool, typer.Option(help="Also time cold and warm start-up.")] = True,
          sweeps: Annotated[bool, typer.Option(help="Also time sweeps on 1 and 2 workers and "
                                                    "the peak memory of campaigns.")] = True,
          orbits: Annotated[bool, typer.Option(help="Also time continuation against "
                                                    "bifurcation.")] = True,
          ensemble: Annotated[bool, typer.Option(help="Also time the ensemble kernel of "
                                                      "attractor searches and the basin "
                                                      "targets.")] = True,
          memory_points: Annotated[str, typer.Option(
              help="Comma-separated campaign sizes for the peak-memory test (100000 takes "
                   "about 2 minutes).")] = "1000,10000"):
    """Benchmark: ns per RK4 step, ratios to scipy DOP853, sweep throughput, memory, start-up."""
    from ..bench import run_all
    from ..errors import ParameterError

    try:
        sizes = tuple(int(v) for v in memory_points.split(","))
        if not sizes or min(sizes) < 1:
            raise ValueError
    except ValueError:
        raise ParameterError(f"option '--memory-points' = {memory_points!r} is not allowed: "
                             "allowed are comma-separated integers >= 1") from None
    res = run_all(startup=startup, sweeps=sweeps, memory_points=sizes, orbits=orbits,
                  ensemble=ensemble)
    if as_json:
        print_json(res)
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
    if "ensemble" in res:
        en = res["ensemble"]
        for key, name in (("sdof", "light sdof pair"), ("gear", "light 5-DOF gear")):
            r = en[key]
            typer.echo(f"  ensemble kernel, {name} ({r['starts']} starts, {en['threads']} "
                       f"threads): {r['ensemble_steps_per_s'] / 1e6:.1f} M trajectory-steps/s "
                       f"(1 thread {r['ensemble_1_thread_steps_per_s'] / 1e6:.1f} M); one "
                       f"trajectory {r['one_long_run_steps_per_s'] / 1e6:.1f} M in one run, "
                       f"{r['one_period_by_period_steps_per_s'] / 1e6:.1f} M period by period:"
                       f" {r['ratio_to_long_run']:.1f}x and "
                       f"{r['ratio_to_period_by_period']:.1f}x")
        if "basin_sdof_200x200_seconds" in en:
            typer.echo(f"  basins: sdof pair 200 x 200 in {en['basin_sdof_200x200_seconds']:.1f}"
                       f" s ({en['basin_sdof_attractors']} attractors); 5-DOF gear 100 x 100 "
                       f"in {en['basin_gear_100x100_seconds']:.1f} s "
                       f"({en['basin_gear_attractors']} attractors)")
    if "quantities" in res:
        q = res["quantities"]
        typer.echo(f"  per-point quantities and spectra, default sweep ({q['points']} points, 1 "
                   f"worker): {q['seconds_without']:.2f} s without, {q['seconds_with']:.2f} s "
                   f"with ({q['ratio']:.2f}x); file {q['bytes_without'] / 1e6:.2f} MB and "
                   f"{q['bytes_with'] / 1e6:.2f} MB")
    if "settled" in res:
        st = res["settled"]
        q = st["settled_periods_quantiles"]
        typer.echo(f"  orbit diagram of {st['points']} points (at most {st['max_transient']} "
                   f"+ {st['record']} forcing periods, 2 workers): fixed transient "
                   f"{st['seconds_fixed']:.1f} s, settled {st['seconds_settled']:.1f} s "
                   f"({st['speedup']:.1f}x); settled lengths min/median/90%/99%/max "
                   f"{q['0']:.0f}/{q['0.5']:.0f}/{q['0.9']:.0f}/{q['0.99']:.0f}/{q['1']:.0f} "
                   f"periods, {st['points_full_transient']} points ran the whole transient")
        typer.echo(f"  the settled diagram on 2 worker processes instead of 2 threads: "
                   f"{st['seconds_settled_processes']:.1f} s "
                   f"({st['threads_against_processes']:.2f}x slower)")
        typer.echo(f"  cfdyn bifurcation at its defaults: {st['default_command_seconds_fixed']:.1f}"
                   f" s with --fixed-transient, {st['default_command_seconds_settled']:.1f} s "
                   f"settled ({st['default_command_speedup']:.2f}x)")
    if "continuation" in res:
        c = res["continuation"]
        typer.echo(f"  cfdyn continue, default gear over omega_h 0.1-1.5: "
                   f"{c['continuation_points']} orbits with multipliers in "
                   f"{c['continuation_seconds']:.1f} s ({c['continuation_cpu_seconds']:.1f} s "
                   f"CPU, {c['continuation_forcing_periods']} forcing periods); "
                   f"--arclength-only {c['arclength_points']} orbits, "
                   f"{c['arclength_cpu_seconds']:.1f} s CPU; cfdyn bifurcation --direction up "
                   f"there ({c['bifurcation_points']} points x "
                   f"{c['bifurcation_forcing_periods_per_point']} periods, 1 worker) "
                   f"{c['bifurcation_cpu_seconds']:.1f} s CPU: per point "
                   f"{c['continuation_cpu_per_point_ratio']:.1f}x less by default, "
                   f"{c['arclength_cpu_per_point_ratio']:.1f}x less on the arclength")
        typer.echo(f"  one orbit shot from its neighbour's: "
                   f"{c['neighbour_orbit_forcing_periods']} forcing periods "
                   f"({c['neighbour_orbit_newton_iterations']} Newton iterations, the tangent "
                   f"included)")
    if "limit" in res:
        li = res["limit"]
        typer.echo(f"  limit of the default gear: grazing {li['limit_grazing_seconds']:.1f} s "
                   f"(to 1e-8), sweep {li['limit_sweep_seconds']:.1f} s (to 1e-3): "
                   f"{li['limit_speedup']:.2f}x; limit chart k 0-0.3 x n1 1-3: grazing curves "
                   f"{li['chart_grazing_seconds']:.1f} s, sweep chart (1 worker) "
                   f"{li['chart_sweep_seconds']:.1f} s: {li['chart_speedup']:.2f}x")
    if "dask" in res and "skipped" not in res["dask"]:
        dk = res["dask"]
        typer.echo(f"  the same {dk['points']}-point sweep on a 2-worker Dask LocalCluster: "
                   f"{dk['dask_seconds']:.1f} s against {dk['pool_seconds']:.1f} s on the "
                   f"process pool (overhead {100 * dk['dask_overhead']:+.0f} %); cluster start "
                   f"{dk['dask_cluster_start_seconds']:.1f} s, first result "
                   f"{dk['dask_first_result_seconds']:.1f} s")
    if "segmented_branch" in res:
        sb = res["segmented_branch"]
        typer.echo(f"  one {sb['points']}-point branch: sequential "
                   f"{sb['sequential_seconds']:.1f} s; "
                   + "; ".join(f"{k.split('_')[1]} segments on 2 workers {v['seconds']:.1f} s "
                               f"({v['speedup']:.2f}x, {v['label_mismatches']} labels differ, "
                               f"sections within {v['max_section_difference']:.0e}, "
                               f"{v['seams_failed']} of {v['seams_checked']} seams failed)"
                               for k, v in sb.items() if k.startswith("segments_"))
                   + f"; the pool's start {sb['pool_start_seconds']:.1f} s included")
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
@reports_errors
def clear_cache():
    """Delete numba's compiled kernels of cfdyn (after editing kernels, or if stale); other
    packages' entries in a shared NUMBA_CACHE_DIR are kept."""
    from ..kernel_cache import clear

    typer.echo(f"removed {clear()} cached kernel files")
