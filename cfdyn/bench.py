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


def run_all(startup: bool = True) -> dict:
    res = {"machine": machine(), "rk4": kernel_step_times(), "dop853": dop853_comparison()}
    if startup:
        res["startup"] = startup_times()
    return res
