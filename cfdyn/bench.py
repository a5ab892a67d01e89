"""Benchmarks of the kernels (``cfdyn bench``): speed is measured here, never asserted in tests.

Reports, for the default gear at omega_h = 0.3 (every ratio from timings of the same run):

* the time per RK4 step of each model's cached driver (single thread, best of several repeats),
  and for the 5-DOF model the same steps with the coefficients evaluated instead of tabulated;
* the same simulated time through scipy's DOP853 (rtol 1e-11) on the same right-hand side, and
  at equal accuracy: the loosest rtol whose error does not exceed RK4's at the default step,
  with right-hand-side evaluations per mesh period and the cost of one for both integrators;
* an omega_h sweep (up and down, 200 forcing periods a point) on 1 and 2 worker processes, and
  the start-up of the workers;
* the ensemble kernel of attractor searches against the one-trajectory kernel
  (trajectory-steps per second), and the basin targets (``ensemble_speed``);
* the cost of the per-point physical quantities and spectra of a sweep (``quantities_cost``);
* the settled transient against the fixed one: the 1,000-value up-and-down orbit diagram and
  the default ``cfdyn bifurcation`` command, each both ways in the same run
  (``settled_transients``);
* the peak memory of serial campaigns of growing size (``memory_points``);
* cold start-up (a new process with an empty numba cache: compile) and warm start-up (a new
  process reusing the on-disk cache), each for ``cfdyn simulate`` on the defaults.
"""

from __future__ import annotations

import os
import platform
import subprocess
import sys
import tempfile
import time

import numpy as np


def _best(fn, repeats: int) -> float:
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def _timed_campaign(folder, name: str, spec, **run) -> float:
    """Wall seconds of a new campaign ``name`` of ``spec`` run in ``folder`` (``run``: the
    keywords of ``run_campaign``, workers or executor)."""
    from .campaign import new_campaign, run_campaign

    path = os.path.join(folder, name)
    t0 = time.perf_counter()
    run_campaign(path, new_campaign(path, spec), **run)
    return time.perf_counter() - t0


def kernel_step_times(omega_h: float = 0.3, periods: int = 20, repeats: int = 5) -> dict:
    """Seconds per RK4 step of each model's driver, warm (compiled) and without recording."""
    from .models import REGISTRY, build_system
    from .response import advance

    out = {}
    for name, model in REGISTRY.items():
        system = build_system(name, omega_h if model.forced else None)
        n = periods * system.steps_per_period
        y0 = system.static_state.copy()
        advance(system, y0.copy(), 0, 10, record=False)  # compile or load

        def go(system=system, n=n, y0=y0):
            advance(system, y0.copy(), 0, n, record=False)

        out[name] = {"seconds_per_step": _best(go, repeats) / n, "steps": n,
                     "steps_per_mesh": system.steps_per_mesh}
        if name == "bending-torsion":
            from .models import bending_torsion as bt

            def direct(system=system, n=n // 10, y0=y0):
                bt.integrate_direct(y0.copy(), system.constants, system.params.z1,
                                    system.steps_per_mesh, system.mesh_per_period, np.int64(0),
                                    np.int64(n), system.prm, system.dt)

            direct()
            out[name]["direct_seconds_per_step"] = _best(direct, repeats) / (n // 10)
    return out


def dop853_comparison(omega_h: float = 0.3, mesh_periods: int = 36) -> dict:
    """DOP853 (rtol 1e-11) against the fixed-step driver over the same simulated time."""
    from .integrate.reference import solve_reference
    from .models import build_system
    from .response import advance

    system = build_system("bending-torsion", omega_h)
    tau = mesh_periods * 2 * np.pi / omega_h
    solve_reference(system, system.static_state, 1.0)  # compile or load its kernels first
    sol = solve_reference(system, system.static_state, tau, rtol=1e-11, atol=1e-12)
    t_ref = _best(lambda: solve_reference(system, system.static_state, tau, rtol=1e-11,
                                          atol=1e-12), 3)
    n = mesh_periods * system.steps_per_mesh
    y = system.static_state.copy()
    t_rk4 = _best(lambda: advance(system, system.static_state.copy(), 0, n, record=False), 5)
    advance(system, y, 0, n, record=False)
    err = float(np.max(np.abs(y - sol.y[:, -1])))
    return {
        "dop853_seconds_per_mesh_period": t_ref / mesh_periods,
        "rk4_seconds_per_mesh_period": t_rk4 / mesh_periods,
        "speedup_per_mesh_period": t_ref / t_rk4,
        "max_state_difference": err,
        "dop853_rhs_evaluations": int(sol.nfev),
    }


def dop853_equal_accuracy(omega_h: float = 0.3, periods: int = 2) -> dict:
    """DOP853 at the loosest rtol whose error does not exceed RK4's at the default step, both
    measured against DOP853 at rtol 1e-13, over ``periods`` forcing periods; with the profile
    of both (right-hand-side evaluations per mesh period and the cost of one)."""
    from .integrate.reference import solve_reference
    from .models import build_system
    from .response import advance

    system = build_system("bending-torsion", omega_h)
    tau = periods * system.forcing_period
    ref = solve_reference(system, system.static_state, tau, rtol=1e-13, atol=1e-14).y[:, -1]
    n = periods * system.steps_per_period
    y = system.static_state.copy()
    advance(system, y, 0, n, record=False)
    err_rk4 = float(np.max(np.abs(y - ref)))
    t_rk4 = _best(lambda: advance(system, system.static_state.copy(), 0, n, record=False), 5)
    chosen = None
    for rtol in (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12):
        sol = solve_reference(system, system.static_state, tau, rtol=rtol, atol=rtol * 1e-1)
        err = float(np.max(np.abs(sol.y[:, -1] - ref)))
        if err <= err_rk4:
            t_ref = _best(lambda rtol=rtol: solve_reference(
                system, system.static_state, tau, rtol=rtol, atol=rtol * 1e-1), 3)
            chosen = (rtol, err, t_ref, int(sol.nfev))
            break
    mesh_periods = periods * system.mesh_per_period
    rk4_evals = 4 * system.steps_per_mesh
    out = {"rk4_error": err_rk4, "rk4_seconds_per_mesh_period": t_rk4 / mesh_periods,
           "rk4_evaluations_per_mesh_period": rk4_evals,
           "rk4_seconds_per_evaluation": t_rk4 / mesh_periods / rk4_evals}
    if chosen:
        rtol, err, t_ref, nfev = chosen
        out.update({"dop853_rtol": rtol, "dop853_error": err,
                    "dop853_seconds_per_mesh_period": t_ref / mesh_periods,
                    "dop853_evaluations_per_mesh_period": nfev / mesh_periods,
                    "dop853_seconds_per_evaluation": t_ref / nfev,
                    "speedup_at_equal_accuracy": t_ref / t_rk4})
    return out


def _worker_ping(spec) -> int:
    """Load the kernels in a worker (what each worker pays once per campaign)."""
    from .campaign.runner import load_kernels

    load_kernels(spec)
    return os.getpid()


def _pool_start_seconds(spec) -> tuple[float, int]:
    """Seconds to start a 2-worker process pool whose workers have loaded the kernels, and
    the number of distinct workers seen."""
    from .campaign.runner import ProcessExecutor

    t0 = time.perf_counter()
    ex = ProcessExecutor(2)
    pids = {f.result() for f in [ex.submit(_worker_ping, spec) for _ in range(4)]}
    ex.shutdown()
    return time.perf_counter() - t0, len(pids)


def sweep_throughput(points: int = 200) -> dict:
    """Wall time of an omega_h sweep (``points`` values, up and down, 200 forcing periods per
    point) on 1 and on 2 worker processes, and what starting the 2 workers costs."""
    from .campaign import build_spec

    spec = build_spec("bending-torsion", [{"name": "omega_h", "start": 0.2, "stop": 1.0,
                                           "points": points}], {}, transient=100, record=100)
    out = {"points": 2 * points, "forcing_periods_per_point": 200}
    out["worker_startup_seconds"], out["workers_seen"] = _pool_start_seconds(spec)
    with tempfile.TemporaryDirectory() as d:
        for workers in (1, 2):
            out[f"seconds_{workers}_worker"] = _timed_campaign(d, f"w{workers}.h5", spec,
                                                               workers=workers)
    out["speedup_2_workers"] = out["seconds_1_worker"] / out["seconds_2_worker"]
    out["speedup_2_workers_after_startup"] = out["seconds_1_worker"] / (
        out["seconds_2_worker"] - out["worker_startup_seconds"])
    return out


def continuation_speed(start: float = 0.1, stop: float = 1.5, points: int = 141) -> dict:
    """The default gear's period-1 branch over omega_h ``start``-``stop`` by ``cfdyn
    continue`` at its defaults (contracting stretches where every multiplier is small) and
    with ``--arclength-only``, against ``cfdyn bifurcation --direction up`` over the same
    range at its defaults (``points`` values, 40 + 30 forcing periods a point) on one worker:
    wall and CPU seconds, points, CPU per point and its ratio; and the forcing periods one
    orbit costs when shot from its neighbour's."""
    from .api import continuation, model, periodic_orbit, sweep

    m = model("bending-torsion")
    for fast in (True, False):  # compile and warm the caches
        continuation(m, "omega_h", start, start + 0.05, fast=fast)
    out = {}
    for label, fast in (("continuation", True), ("arclength", False)):
        w0, c0 = time.perf_counter(), time.process_time()
        branch = continuation(m, "omega_h", start, stop, fast=fast)
        out[f"{label}_seconds"] = time.perf_counter() - w0
        out[f"{label}_cpu_seconds"] = time.process_time() - c0
        out[f"{label}_points"] = len(branch)
        out[f"{label}_forcing_periods"] = branch.forcing_periods
    with tempfile.TemporaryDirectory() as d:
        w0, c0 = time.perf_counter(), time.process_time()
        sweep(m, "omega_h", np.linspace(start, stop, points), out=os.path.join(d, "b.h5"),
              direction="up", workers=1)
        out["bifurcation_seconds"] = time.perf_counter() - w0
        out["bifurcation_cpu_seconds"] = time.process_time() - c0
    out["bifurcation_points"] = points
    out["bifurcation_forcing_periods_per_point"] = 70
    per_sweep_point = out["bifurcation_cpu_seconds"] / out["bifurcation_points"]
    for label in ("continuation", "arclength"):
        per_point = out[f"{label}_cpu_seconds"] / out[f"{label}_points"]
        out[f"{label}_cpu_per_point_ratio"] = per_sweep_point / per_point
    out["cpu_ratio_whole_range"] = out["bifurcation_cpu_seconds"] / out[
        "continuation_cpu_seconds"]
    first = periodic_orbit(m, omega_h=0.80)
    nxt = periodic_orbit(m, omega_h=0.81, y0=first)
    out["neighbour_orbit_forcing_periods"] = nxt.forcing_periods
    out["neighbour_orbit_newton_iterations"] = nxt.iterations
    return out


def limit_speed() -> dict:
    """``cfdyn limit`` on the default gear by grazing and by the sweep method, and the limit
    chart over k = 0-0.3 (4 values) for n1 = 1, 2, 3 by grazing curves and by the sweep
    chart's campaign on one worker: wall seconds of each, in the same run."""
    from .api import limit, model
    from .campaign import build_spec
    from .orbits.limit_curve import grazing_curve

    m = model("bending-torsion")
    out = {}
    for method in ("sweep", "grazing"):
        t0 = time.perf_counter()
        res = limit(m, method=method)
        out[f"limit_{method}_seconds"] = time.perf_counter() - t0
        out[f"limit_{method}_omega_h"] = res.limit_up
    t0 = time.perf_counter()
    for n1 in (1, 2, 3):
        grazing_curve(m.with_values(n1=n1), "k", 0.0, 0.3, points=4)
    out["chart_grazing_seconds"] = time.perf_counter() - t0
    spec = build_spec("bending-torsion", [{"name": "k", "start": 0.0, "stop": 0.3, "points": 4},
                                          {"name": "n1", "values": [1, 2, 3]}], {},
                      task="limit", direction="up", transient=40, record=20,
                      limit_range=(0.05, 1.5), limit_tol=1e-3, name="limit chart")
    with tempfile.TemporaryDirectory() as d:
        out["chart_sweep_seconds"] = _timed_campaign(d, "chart.h5", spec, workers=1)
    out["limit_speedup"] = out["limit_sweep_seconds"] / out["limit_grazing_seconds"]
    out["chart_speedup"] = out["chart_sweep_seconds"] / out["chart_grazing_seconds"]
    return out


def dask_overhead(points: int = 200) -> dict:
    """The sweep of ``sweep_throughput`` (``points`` values up and down) on the process pool
    and on a 2-worker Dask LocalCluster, each with 2 workers: wall seconds of the campaign
    (the cluster's start and the first result timed apart)."""
    try:
        from .campaign.dask_executor import DaskExecutor
    except ImportError:  # pragma: no cover - the extra is not installed
        return {"skipped": "dask is not installed (pip install 'cfdyn[dask]')"}
    from .campaign import build_spec
    from .campaign.runner import ProcessExecutor

    spec = build_spec("bending-torsion", [{"name": "omega_h", "start": 0.2, "stop": 1.0,
                                           "points": points}], {}, transient=100, record=100)
    out = {"points": 2 * points}
    with tempfile.TemporaryDirectory() as d:
        t0 = time.perf_counter()
        ex = DaskExecutor.connect(local_workers=2)
        out["dask_cluster_start_seconds"] = time.perf_counter() - t0
        try:
            one = build_spec("bending-torsion", [{"name": "omega_h", "values": [0.5]}], {},
                             transient=1, record=1, direction="up")
            out["dask_first_result_seconds"] = _timed_campaign(d, "first.h5", one,
                                                               executor=ex)
            out["dask_seconds"] = _timed_campaign(d, "dask.h5", spec, executor=ex)
        finally:
            ex.shutdown()
        pool = ProcessExecutor(2)
        try:
            _timed_campaign(d, "warm.h5", one, executor=pool)  # the workers load the kernels
            out["pool_seconds"] = _timed_campaign(d, "pool.h5", spec, executor=pool)
        finally:
            pool.shutdown()
    out["dask_overhead"] = out["dask_seconds"] / out["pool_seconds"] - 1.0
    return out


def segmented_branch(points: int = 1000, segments: tuple[int, ...] = (2, 4)) -> dict:
    """One continued branch of ``points`` values (the default gear, omega_h 0.2-1.0, up, 60
    forcing periods a point) computed sequentially (one lane: this process) and in each
    number of ``segments`` on 2 worker processes (their start included, and timed apart),
    with the agreement of each with the sequential branch by the rule of docs/campaigns.md:
    label mismatches, the largest section difference relative to the extent, failed seams."""
    from .campaign import build_spec, open_campaign
    from .campaign.seams import seam_record, section_set_distance

    out = {"points": points}
    probe = build_spec("bending-torsion", [{"name": "omega_h", "values": [0.5]}], {})
    out["pool_start_seconds"] = _pool_start_seconds(probe)[0]
    runs = {}
    with tempfile.TemporaryDirectory() as d:
        for n in (1, *segments):
            spec = build_spec("bending-torsion", [{"name": "omega_h", "start": 0.2,
                                                   "stop": 1.0, "points": points}], {},
                              transient=40, record=20, direction="up", segments=n)
            seconds = _timed_campaign(d, f"s{n}.h5", spec, workers=2)
            runs[n] = (seconds, open_campaign(os.path.join(d, f"s{n}.h5")))
        seconds, a = runs[1]
        out["sequential_seconds"] = seconds
        extent = a["max_delta"][0] - a["min_delta"][0]
        for n in segments:
            t, b = runs[n]
            seams = seam_record(b.attrs)
            out[f"segments_{n}"] = {
                "seconds": t, "speedup": seconds / t,
                "label_mismatches": int(np.count_nonzero(a["label"] != b["label"])),
                "max_section_difference": float(max(
                    section_set_distance(a["sections"][0, i], b["sections"][0, i])
                    / extent[i] for i in range(points))),
                "seams_checked": seams["checked"], "seams_failed": len(seams["failed"])}
    return out


# the peak is read from VmHWM: ru_maxrss of a child carries its parent's peak over exec on Linux
_MEMORY_SCRIPT = """
import sys, tempfile, os, time
from cfdyn.campaign import build_spec, new_campaign, run_campaign
n = int(sys.argv[1])
spec = build_spec("sdof", [{"name": "omega_h", "start": 0.5, "stop": 2.5, "points": n}], {},
                  transient=50, record=30, direction="up", min_mesh_periods=0)
with tempfile.TemporaryDirectory() as d:
    p = os.path.join(d, "m.h5")
    t0 = time.perf_counter()
    run_campaign(p, new_campaign(p, spec), workers=1)
    print(time.perf_counter() - t0, os.path.getsize(p))
try:
    with open("/proc/self/status") as f:
        print(next(line.split()[1] for line in f if line.startswith("VmHWM")))
except OSError:  # not Linux
    import resource
    print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)
"""


def quantities_cost(points: int = 141, repeats: int = 2) -> dict:
    """The cost of the per-point physical quantities and spectra (``campaign/physical.py``):
    the README's sweep (the default gear, omega_h 0.1-1.5, up and down) on one worker without
    and with them, alternated ``repeats`` times in the same run, best of each; the ratio and
    the file sizes."""
    import dataclasses

    from .campaign import build_spec

    spec = build_spec("bending-torsion", [{"name": "omega_h", "start": 0.1, "stop": 1.5,
                                           "points": points}], {}, direction="both",
                      transient=40, record=30)
    best = {False: np.inf, True: np.inf}
    size = {}
    with tempfile.TemporaryDirectory() as folder:
        for k in range(repeats):
            for q in (False, True):
                name = f"q{int(q)}_{k}.h5"
                t = _timed_campaign(folder, name, dataclasses.replace(spec, quantities=q),
                                    workers=1)
                best[q] = min(best[q], t)
                size[q] = os.path.getsize(os.path.join(folder, name))
    return {"points": 2 * points, "seconds_without": best[False], "seconds_with": best[True],
            "ratio": best[True] / best[False], "bytes_without": size[False],
            "bytes_with": size[True]}


def _timed_on_processes(folder, name: str, spec) -> float:
    """Wall seconds of a new campaign on a 2-process pool made as the runner made it for
    sweeps before the thread executor: the kernels loaded here, then the pool."""
    from .campaign.runner import ProcessExecutor, load_kernels

    t0 = time.perf_counter()
    load_kernels(spec)
    pool = ProcessExecutor(2)
    try:
        _timed_campaign(folder, name, spec, executor=pool)
    finally:
        pool.shutdown()
    return time.perf_counter() - t0


def settled_transients(points: int = 1000, repeats_default: int = 2) -> dict:
    """The settled transient against the fixed one (issue 27), in the same run:

    * the paper's gear over omega_h 0.1-1.5, ``points`` values up and down, a transient of at
      most 180 forcing periods and 20 recorded (the issue's diagram), on 2 workers, once with
      every transient run whole and once settled (on the default executor, threads): wall
      times of the campaign, their ratio, the settled lengths' quantiles and histogram, the
      points that ran the whole transient; the settled one once more on 2 worker processes,
      as sweeps ran before the thread executor (their start and the kernels' load timed);
    * ``cfdyn bifurcation --param omega_h`` at its defaults as a command (new processes,
      figures and all), with ``--fixed-transient`` and without, alternated ``repeats_default``
      times, best of each."""
    import dataclasses

    import h5py

    from .campaign import build_spec

    spec = build_spec("bending-torsion", [{"name": "omega_h", "start": 0.1, "stop": 1.5,
                                           "points": points}], {}, direction="both",
                      transient=180, record=20)
    out = {"points": 2 * points, "max_transient": 180, "record": 20}
    with tempfile.TemporaryDirectory() as folder:
        for settle in (False, True):
            name = "settled" if settle else "fixed"
            out[f"seconds_{name}"] = _timed_campaign(
                folder, f"{name}.h5", dataclasses.replace(spec, settle=settle), workers=2)
        out["seconds_settled_processes"] = _timed_on_processes(
            folder, "settled_processes.h5", dataclasses.replace(spec, settle=True))
        with h5py.File(os.path.join(folder, "settled.h5"), "r") as f:
            periods = f["points/transient_periods"][()].ravel()
        out["speedup"] = out["seconds_fixed"] / out["seconds_settled"]
        out["threads_against_processes"] = (out["seconds_settled_processes"]
                                            / out["seconds_settled"])
        out["settled_periods_quantiles"] = {f"{q:g}": float(np.quantile(periods, q))
                                            for q in (0.0, 0.5, 0.9, 0.99, 1.0)}
        values, counts = np.unique(periods, return_counts=True)
        out["settled_periods_histogram"] = {int(v): int(c)
                                            for v, c in zip(values, counts, strict=True)}
        out["points_full_transient"] = int(np.sum(periods >= 180))
        best = {False: np.inf, True: np.inf}
        for k in range(repeats_default):
            for settle in (False, True):
                h5 = os.path.join(folder, f"default_{int(settle)}_{k}.h5")
                cmd = [sys.executable, "-m", "cfdyn.cli", "bifurcation", "--param", "omega_h",
                       "--out", h5, "--plot", h5.replace(".h5", ".png"), "--quiet",
                       "--settle" if settle else "--fixed-transient"]
                t0 = time.perf_counter()
                subprocess.run(cmd, check=True, capture_output=True)
                best[settle] = min(best[settle], time.perf_counter() - t0)
    out["default_command_seconds_fixed"] = best[False]
    out["default_command_seconds_settled"] = best[True]
    out["default_command_speedup"] = best[False] / best[True]
    return out


def campaign_peak_memory(sizes=(1000, 10000)) -> dict:
    """Peak resident memory (MiB) of a serial campaign process for growing point counts (sdof,
    80 forcing periods a point, 30 section points each), with its time and file size."""
    out = {}
    for n in sizes:
        res = subprocess.run([sys.executable, "-c", _MEMORY_SCRIPT, str(n)], check=True,
                             capture_output=True, text=True)
        lines = res.stdout.split("\n")
        seconds, size = lines[-3].split()
        out[str(n)] = {"peak_rss_mib": int(lines[-2]) / 1024, "seconds": float(seconds),
                       "file_mb": int(size) / 1e6}
    return out


def startup_times() -> dict:
    """Wall time of ``cfdyn simulate`` (defaults, 1 period) in new processes: cold and warm."""
    cmd = [sys.executable, "-m", "cfdyn.cli", "simulate", "--transient", "1", "--periods", "1",
           "--json"]
    out = {}
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        for label in ("cold_start_seconds", "warm_start_seconds"):
            t0 = time.perf_counter()
            subprocess.run(cmd, env=env, check=True, capture_output=True)
            out[label] = time.perf_counter() - t0
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "cfdyn.cli", "info"], check=True, capture_output=True)
    out["info_seconds"] = time.perf_counter() - t0
    return out


LIGHT_SDOF = {"zeta": 0.02, "kappa": "", "psi": "", "e_r": 0.1, "F_m": 0.1}
LIGHT_GEAR = {"c_m": 625.0, "c_x1": 565.0, "c_y1": 527.5, "c_x2": 4000.0, "c_y2": 3875.0,
              "T2": 1500.0}  # a quarter of the paper's damping, about twice its load: coexistence


def _ensemble_case(s, Y, n_one: int, periods: int) -> dict:
    """One system's trajectory-steps per second: ``n_one`` starts one by one (period by
    period, and one long run) against all of ``Y`` in the ensemble kernel."""
    from .orbits.runs import run_ensemble, run_orbit

    run_ensemble(s, Y[:4], 1)
    run_orbit(s, Y[0], 1)
    per = s.steps_per_period

    def period_by_period():
        for y in Y[:n_one]:
            for _ in range(periods):
                y = run_orbit(s, y, 1).end

    t_pp = _best(period_by_period, 2)
    t_long = _best(lambda: run_orbit(s, Y[0], periods * n_one), 2)
    t_e1 = _best(lambda: run_ensemble(s, Y, periods, threads=1), 2)
    t_en = _best(lambda: run_ensemble(s, Y, periods), 2)
    steps_one = n_one * periods * per
    steps_all = len(Y) * periods * per
    r = {"steps_per_period": per, "starts": len(Y),
         "one_period_by_period_steps_per_s": steps_one / t_pp,
         "one_long_run_steps_per_s": steps_one / t_long,
         "ensemble_1_thread_steps_per_s": steps_all / t_e1,
         "ensemble_steps_per_s": steps_all / t_en}
    r["ratio_to_period_by_period"] = r["ensemble_steps_per_s"] / \
        r["one_period_by_period_steps_per_s"]
    r["ratio_to_long_run"] = r["ensemble_steps_per_s"] / r["one_long_run_steps_per_s"]
    return r


def ensemble_speed(periods: int = 16, starts: int = 2000, singles: int = 40,
                   targets: bool = True) -> dict:
    """Trajectory-steps per second of the ensemble kernel (``run_ensemble``, 1 thread and
    every core) against the one-trajectory kernel, period by period through ``run_orbit``
    (what an attractor search stepped before) and in one long run (the kernel alone), for
    the light sdof pair and the light 5-DOF gear at omega_h 0.6, in the same run; and the
    issue's targets: a 200 x 200 basin of the sdof pair, a 100 x 100 slice of the gear."""
    from .api import attractors, model
    from .basins.starts import sobol_starts
    from .orbits.runs import default_threads

    out = {"threads": default_threads()}
    for key, name, values in (("sdof", "sdof", LIGHT_SDOF),
                              ("gear", "bending-torsion", LIGHT_GEAR)):
        s = model(name, **values).at(0.6)
        Y = sobol_starts(s, starts if key == "sdof" else starts // 8, seed=1)
        out[key] = _ensemble_case(s, Y, singles if key == "sdof" else singles // 4,
                                  periods)
    if targets:
        t0 = time.perf_counter()
        res = attractors(model("sdof", **LIGHT_SDOF), omega_h=0.6, grid=(200, 200))
        out["basin_sdof_200x200_seconds"] = time.perf_counter() - t0
        out["basin_sdof_attractors"] = len(res)
        t0 = time.perf_counter()
        res = attractors(model("bending-torsion", **LIGHT_GEAR), omega_h=0.6, grid=(100, 100))
        out["basin_gear_100x100_seconds"] = time.perf_counter() - t0
        out["basin_gear_attractors"] = len(res)
    return out


def machine() -> dict:
    import numba

    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return {"cpu": cpu, "cores": os.cpu_count(), "python": platform.python_version(),
            "numpy": np.__version__, "numba": numba.__version__,
            "date_utc": time.strftime("%Y-%m-%d", time.gmtime())}


def run_all(startup: bool = True, sweeps: bool = True,
            memory_points: tuple[int, ...] = (1000, 10000), orbits: bool = True,
            ensemble: bool = True) -> dict:
    res = {"machine": machine(), "rk4": kernel_step_times(), "dop853": dop853_comparison(),
           "dop853_equal_accuracy": dop853_equal_accuracy()}
    if ensemble:
        res["ensemble"] = ensemble_speed()
    if orbits:
        res["continuation"] = continuation_speed()
        res["limit"] = limit_speed()
    if sweeps:
        res["sweep"] = sweep_throughput()
        res["quantities"] = quantities_cost()
        res["settled"] = settled_transients()
        res["dask"] = dask_overhead()
        res["segmented_branch"] = segmented_branch()
        res["memory"] = campaign_peak_memory(memory_points)
    if startup:
        res["startup"] = startup_times()
    return res
