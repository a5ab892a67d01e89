"""The thread executor (``cfdyn.campaign.thread_executor``): a sweep's points on threads of one
process, computed side by side, give the serial campaign bit for bit (a light-damping pair with
coexisting branches in segments whose seams fail, the half-damped gear with its quantities and
spectra, the threads building the coefficient tables they share); it is the default for
sweeps, processes for limit searches; a stop cancels what has not started, asks the running
tasks to stop after their point and waits for nothing; a stopped executor refuses work with the
runner's one line; the kernels run while the GIL is free."""

import importlib
import pkgutil
import threading
import time
from collections import OrderedDict

import h5py
import numpy as np
import pytest

import cfdyn
from cfdyn.campaign import build_spec, new_campaign, run_campaign, runner
from cfdyn.campaign.runner import ProcessExecutor, SerialExecutor, _default_executor
from cfdyn.campaign.thread_executor import ThreadExecutor, stop_requested
from cfdyn.errors import ExecutorLost
from cfdyn.models import gear_build

SKIP = {"seconds"}  # wall time per point is the only field allowed to differ


def _arrays(path):
    with h5py.File(path) as f:
        return {k: f["points"][k][()] for k in f["points"] if k not in SKIP}


def _run(path, spec, executor):
    try:
        run_campaign(path, new_campaign(path, spec), executor=executor)
    finally:
        executor.shutdown()
    return _arrays(path)


def _timed_tasks(monkeypatch):
    """Wrap the runner's point functions: (thread, start, end) of every task."""
    spans = []

    def timed(fn):
        def run(*args):
            t0 = time.perf_counter()
            try:
                return fn(*args)
            finally:
                spans.append((threading.get_ident(), t0, time.perf_counter()))
        return run

    monkeypatch.setattr(runner, "compute_points", timed(runner.compute_points))
    monkeypatch.setattr(runner, "compute_point", timed(runner.compute_point))
    return spans


@pytest.mark.parametrize("case", ["sdof-hysteresis-segments", "gear-quantities"])
def test_threads_give_the_serial_campaign_bit_for_bit(tmp_path, monkeypatch, case):
    """Every stored field of every point, NaNs included, equal to the serial run's; the tasks
    ran on several threads at once."""
    if case == "sdof-hysteresis-segments":
        # the light-damping sdof pair across its folds, up and down in 4 segments: the seams
        # of the upper branch fail and are computed again, as tasks of their own
        spec = build_spec("sdof", [{"name": "omega_h", "start": 0.4, "stop": 0.8,
                                    "points": 33}],
                          {"zeta": 0.02, "F_m": 0.1, "e_r": 0.1, "kappa": "", "psi": ""},
                          segments=4, transient=300, record=20)
    else:
        # the half-damped gear up to its period-doubling bubble near omega_h 1.26, up and down
        # and random starts, with the per-speed quantities and spectra; 10 step counts over
        # the range, more than the table cache holds, and the threads start with it empty,
        # so they build tables side by side and share them
        spec = build_spec("bending-torsion", [{"name": "omega_h", "start": 0.3, "stop": 1.4,
                                               "points": 12}],
                          {"c_scale": 0.5}, initial_conditions=2, transient=60, record=16)
    serial = _run(tmp_path / "serial.h5", spec, SerialExecutor())
    monkeypatch.setattr(gear_build, "_TABLES", OrderedDict())
    spans = _timed_tasks(monkeypatch)
    threads = _run(tmp_path / "threads.h5", spec, ThreadExecutor(3))
    assert serial.keys() == threads.keys()
    for k, x in serial.items():
        y = threads[k]
        same = np.array_equal(x, y, equal_nan=True) if x.dtype.kind == "f" else \
            np.array_equal(x, y)
        assert same, k
    assert len({t for t, _, _ in spans}) >= 2
    assert any(a0 < b1 and b0 < a1 for i, (ta, a0, a1) in enumerate(spans)
               for tb, b0, b1 in spans[i + 1:] if ta != tb), "no two tasks overlapped"
    if case == "sdof-hysteresis-segments":
        with h5py.File(tmp_path / "threads.h5") as f:
            assert '"failed": [{' in f.attrs["seams"]  # the recomputation was exercised


def test_threads_are_the_default_for_sweeps_processes_for_limit_searches():
    sweep = build_spec("sdof", [{"name": "omega_h", "start": 0.5, "stop": 0.9, "points": 3}],
                       {})
    ex = _default_executor(sweep, 2, 2)
    try:
        assert isinstance(ex, ThreadExecutor)
    finally:
        ex.shutdown()
    assert isinstance(_default_executor(sweep, 1, 2), SerialExecutor)
    assert isinstance(_default_executor(sweep, 2, 1), SerialExecutor)
    chart = build_spec("sdof", [{"name": "zeta", "values": [0.05, 0.1]}], {}, task="limit",
                       limit_range=(0.5, 1.5))
    ex = _default_executor(chart, 2, 2)
    try:
        assert isinstance(ex, ProcessExecutor)
    finally:
        ex.terminate()


def test_terminate_cancels_what_has_not_started_and_waits_for_nothing():
    """Two tasks hold both threads; three wait.  ``terminate`` returns at once; the waiting
    three are cancelled; the running two see ``stop_requested`` and end; the threads exit; a
    task submitted afterwards fails with ``ExecutorLost`` and so does ``check``; an exception
    of a task (a KeyboardInterrupt too) reaches its future."""
    started = threading.Barrier(3)

    def hold():
        started.wait(30)
        deadline = time.monotonic() + 30
        while not stop_requested() and time.monotonic() < deadline:
            time.sleep(0.002)
        return stop_requested()

    ex = ThreadExecutor(2)
    ex.check()  # running: nothing to report
    running = [ex.submit(hold) for _ in range(2)]
    started.wait(30)  # both are running
    waiting = [ex.submit(hold) for _ in range(3)]
    t0 = time.monotonic()
    ex.terminate()
    assert time.monotonic() - t0 < 1.0
    assert all(f.cancelled() for f in waiting)
    assert [f.result(timeout=30) for f in running] == [True, True]  # they saw the stop
    for thread in ex._threads:
        thread.join(30)
        assert not thread.is_alive()
    with pytest.raises(ExecutorLost, match="stopped"):
        ex.submit(sum, [1]).result(timeout=1)
    with pytest.raises(ExecutorLost, match="stopped"):
        ex.check()
    assert not stop_requested()  # outside a worker thread

    def fail(exc):
        raise exc

    ex = ThreadExecutor(1)
    try:
        assert isinstance(ex.submit(fail, ValueError("x")).exception(timeout=30), ValueError)
        assert isinstance(ex.submit(fail, KeyboardInterrupt()).exception(timeout=30),
                          KeyboardInterrupt)
        assert ex.submit(sum, [1, 2]).result(timeout=30) == 3  # the thread outlived both
    finally:
        ex.shutdown()


def test_a_stopped_executor_handed_in_again_ends_the_run_with_the_resume_line(tmp_path):
    """An executor stopped by an interrupt and handed to ``run_campaign`` again: the run ends
    at once with ``ExecutorLost`` naming ``cfdyn campaign resume`` (it does not wait forever
    for tasks nobody runs), and the file is there to resume."""
    spec = build_spec("sdof", [{"name": "omega_h", "start": 0.5, "stop": 0.9, "points": 4}],
                      {}, transient=20, record=10)
    ex = ThreadExecutor(2)
    ex.terminate()
    path = tmp_path / "c.h5"
    t0 = time.monotonic()
    with pytest.raises(ExecutorLost, match="campaign resume"):
        run_campaign(path, new_campaign(path, spec), executor=ex)
    assert time.monotonic() - t0 < 30
    data = run_campaign(path, cfdyn.campaign.load_campaign(path), executor=SerialExecutor())
    assert data.done == data.total == 8


def test_the_kernels_run_while_the_gil_is_free():
    """A 5-DOF integration of about half a second in one thread: the main thread runs Python
    meanwhile (with the GIL held by the kernel it could not run at all inside the call).  And
    every cached driver of the package is compiled ``nogil`` (found by walking cfdyn's
    modules)."""
    from numba.core.registry import CPUDispatcher

    from cfdyn.models import build_system
    from cfdyn.response import advance

    system = build_system("bending-torsion", 0.45)
    y = system.static_state.copy()
    advance(system, y, 0, 10, record=False)  # loaded
    window = {}

    def integrate():
        window["start"] = time.perf_counter()
        advance(system, y, 0, 10_000_000, record=False)
        window["end"] = time.perf_counter()

    worker = threading.Thread(target=integrate)
    stamps = []
    worker.start()
    while worker.is_alive():
        stamps.append(time.perf_counter())
        time.sleep(0.001)
    worker.join()
    start, end = window["start"], window["end"]
    margin = 0.1 * (end - start)
    inside = [t for t in stamps if start + margin < t < end - margin]
    assert end - start > 0.1
    assert len(inside) > 20, (len(inside), end - start)

    drivers = {}
    for info in pkgutil.walk_packages(cfdyn.__path__, "cfdyn."):
        if ".cli" in info.name or ".plotting" in info.name:
            continue
        mod = importlib.import_module(info.name)
        for name, obj in vars(mod).items():
            if isinstance(obj, CPUDispatcher) and type(obj._cache).__name__ != "NullCache":
                drivers[f"{mod.__name__}.{name}"] = obj
    assert len(drivers) > 30, sorted(drivers)
    held = [name for name, d in drivers.items() if not d.targetoptions.get("nogil")]
    assert not held, held
