"""The thread executor (``cfdyn.campaign.thread_executor``): a sweep's points on threads of one
process give the serial campaign bit for bit (a light-damping pair with coexisting branches in
segments whose seams fail, the paper's gear with its quantities and spectra sharing the
coefficient tables between threads); it is the default for sweeps, processes for limit
searches; an interrupt cancels what has not started without waiting for what has; every
driver a point calls releases the GIL."""

import threading
import time

import h5py
import numpy as np
import pytest

from cfdyn.campaign import build_spec, new_campaign, run_campaign
from cfdyn.campaign.runner import ProcessExecutor, SerialExecutor, _default_executor
from cfdyn.campaign.thread_executor import ThreadExecutor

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


@pytest.mark.parametrize("case", ["sdof-hysteresis-segments", "gear-quantities"])
def test_threads_give_the_serial_campaign_bit_for_bit(tmp_path, case):
    """Every stored field of every point, NaNs included, equal to the serial run's."""
    if case == "sdof-hysteresis-segments":
        # the light-damping sdof pair across its folds, up and down in 4 segments: the seams
        # of the upper branch fail and are computed again, as tasks of their own
        spec = build_spec("sdof", [{"name": "omega_h", "start": 0.4, "stop": 0.8,
                                    "points": 33}],
                          {"zeta": 0.02, "F_m": 0.1, "e_r": 0.1, "kappa": "", "psi": ""},
                          segments=4, transient=300, record=20)
    else:
        # the half-damped gear (its period-doubling bubble near omega_h 1.26), up and down
        # and random starts, with the per-speed quantities and spectra: three threads'
        # points share the coefficient-table cache, each value its own step and table
        spec = build_spec("bending-torsion", [{"name": "omega_h", "start": 1.1, "stop": 1.4,
                                               "points": 13}],
                          {"c_scale": 0.5}, initial_conditions=2, transient=60, record=16)
    serial = _run(tmp_path / "serial.h5", spec, SerialExecutor())
    threads = _run(tmp_path / "threads.h5", spec, ThreadExecutor(3))
    assert serial.keys() == threads.keys()
    for k, x in serial.items():
        y = threads[k]
        same = np.array_equal(x, y, equal_nan=True) if x.dtype.kind == "f" else \
            np.array_equal(x, y)
        assert same, k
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
    """Two tasks hold both threads; three wait.  ``terminate`` returns at once, the waiting
    three are cancelled and never run, the running two finish on their own; an exception of a
    task (a KeyboardInterrupt too) reaches its future."""
    release = threading.Event()
    ran = []

    def hold(k):
        release.wait(30)
        ran.append(k)
        return k

    ex = ThreadExecutor(2)
    running = [ex.submit(hold, k) for k in range(2)]
    deadline = time.monotonic() + 30
    while not all(f.running() for f in running) and time.monotonic() < deadline:
        time.sleep(0.005)
    waiting = [ex.submit(hold, k) for k in range(2, 5)]
    t0 = time.monotonic()
    ex.terminate()
    assert time.monotonic() - t0 < 1.0
    assert all(f.cancelled() for f in waiting)
    release.set()
    assert sorted(f.result(timeout=30) for f in running) == [0, 1]
    assert sorted(ran) == [0, 1]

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


def test_every_cached_driver_releases_the_gil():
    """A point's time is in the models' cached drivers, the coefficient tables and the
    supports' figures; compiled without ``nogil`` one of them would hold the GIL and the
    threads would run a sweep one at a time."""
    import importlib

    from numba.core.registry import CPUDispatcher

    modules = [importlib.import_module(f"cfdyn.{name}") for name in (
        "quantities", "models.gear_coefficients", "models.cosine_forcing",
        "models.bending_torsion", "models.torsional", "models.sdof", "models.duffing",
        "models.mathieu", "models.lorenz")]
    drivers = {f"{mod.__name__}.{name}": obj for mod in modules for name, obj in vars(mod).items()
               if isinstance(obj, CPUDispatcher) and type(obj._cache).__name__ != "NullCache"}
    assert len(drivers) > 30, sorted(drivers)
    held = [name for name, d in drivers.items() if not d.targetoptions.get("nogil")]
    assert not held, held
