"""Benchmarks of the kernels (``cfdyn bench``): speed is measured here, never asserted in tests.

Reports, for the default gear at omega_h = 0.3:

* the time per RK4 step of each model's cached driver (single thread, best of several repeats);
* the same simulated time through scipy's DOP853 (rtol 1e-11) on the same right-hand side, and
  the ratio per simulated mesh period, both measured in this run;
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


def kernel_step_times(omega_h: float = 0.3, periods: int = 20, repeats: int = 5) -> dict:
    """Seconds per RK4 step of each model's driver, warm (compiled) and without recording."""
    from .models import MODELS, build_system
    from .simulate import advance

    out = {}
    for name in MODELS:
        system = build_system(name, omega_h)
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
    from .simulate import advance

    system = build_system("bending-torsion", omega_h)
    tau = mesh_periods * 2 * np.pi / omega_h
    t0 = time.perf_counter()
    sol = solve_reference(system, system.static_state, tau, rtol=1e-11, atol=1e-12)
    t_ref = time.perf_counter() - t0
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
    measured against DOP853 at rtol 1e-13, over ``periods`` forcing periods."""
    from .integrate.reference import solve_reference
    from .models import build_system
    from .simulate import advance

    system = build_system("bending-torsion", omega_h)
    tau = periods * system.forcing_period
    ref = solve_reference(system, system.static_state, tau, rtol=1e-13, atol=1e-14).y[:, -1]
    n = periods * system.steps_per_period
    y = system.static_state.copy()
    advance(system, y, 0, n, record=False)
    err_rk4 = float(np.max(np.abs(y - ref)))
    t_rk4 = _best(lambda: advance(system, system.static_state.copy(), 0, n, record=False), 5)
    chosen = None
    for rtol in (1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12):
        t0 = time.perf_counter()
        sol = solve_reference(system, system.static_state, tau, rtol=rtol, atol=rtol * 1e-1)
        t_ref = time.perf_counter() - t0
        err = float(np.max(np.abs(sol.y[:, -1] - ref)))
        if err <= err_rk4:
            chosen = (rtol, err, t_ref)
            break
    mesh_periods = periods * system.mesh_per_period
    out = {"rk4_error": err_rk4, "rk4_seconds_per_mesh_period": t_rk4 / mesh_periods}
    if chosen:
        out.update({"dop853_rtol": chosen[0], "dop853_error": chosen[1],
                    "dop853_seconds_per_mesh_period": chosen[2] / mesh_periods,
                    "speedup_at_equal_accuracy": chosen[2] / t_rk4})
    return out


def sweep_throughput(points: int = 40) -> dict:
    """Points per second of an omega_h sweep (up and down) on 1 and on 2 worker processes."""
    from .campaign import build_spec, new_campaign, run_campaign

    spec = build_spec("bending-torsion", [{"name": "omega_h", "start": 0.2, "stop": 1.0,
                                           "points": points}], {}, transient=100, record=100)
    out = {"points": 2 * points, "forcing_periods_per_point": 200}
    with tempfile.TemporaryDirectory() as d:
        for workers in (1, 2):
            path = os.path.join(d, f"w{workers}.h5")
            t0 = time.perf_counter()
            run_campaign(path, new_campaign(path, spec), workers=workers)
            out[f"seconds_{workers}_worker"] = time.perf_counter() - t0
    out["speedup_2_workers"] = out["seconds_1_worker"] / out["seconds_2_worker"]
    return out


_MEMORY_SCRIPT = """
import resource, sys, tempfile, os
from cfdyn.campaign import build_spec, new_campaign, run_campaign
n = int(sys.argv[1])
spec = build_spec("sdof", [{"name": "omega_h", "start": 0.5, "stop": 2.5, "points": n}], {},
                  transient=2, record=2, direction="up")
with tempfile.TemporaryDirectory() as d:
    p = os.path.join(d, "m.h5")
    run_campaign(p, new_campaign(p, spec), workers=1)
print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)
"""


def campaign_peak_memory(sizes=(1000, 10000)) -> dict:
    """Peak resident memory (MiB) of a serial campaign process for growing point counts."""
    out = {}
    for n in sizes:
        res = subprocess.run([sys.executable, "-c", _MEMORY_SCRIPT, str(n)], check=True,
                             capture_output=True, text=True)
        out[f"peak_rss_mib_{n}_points"] = int(res.stdout.split()[-1]) / 1024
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


def run_all(startup: bool = True, sweeps: bool = True) -> dict:
    res = {"machine": machine(), "rk4": kernel_step_times(), "dop853": dop853_comparison(),
           "dop853_equal_accuracy": dop853_equal_accuracy()}
    if sweeps:
        res["sweep"] = sweep_throughput()
        res["memory"] = campaign_peak_memory()
    if startup:
        res["startup"] = startup_times()
    return res
