"""The Dask executor: bit-identical results on a 2-worker LocalCluster (loopback only; one
cluster shared by this module's in-process tests, ``conftest.dask_cluster``, shut down after
the last), a killed worker, a killed client then resumed, a scheduler that does not answer."""

import os
import signal
import subprocess
import sys
import threading
import time

import h5py
import numpy as np
import pytest
from conftest import run_cli

pytest.importorskip("distributed")

from cfdyn.campaign import build_spec, new_campaign, run_campaign
from cfdyn.campaign.dask_executor import DaskExecutor
from cfdyn.campaign.runner import ProcessExecutor, SerialExecutor

SKIP = {"seconds"}  # wall time per point is the only field allowed to differ


def _spec(points=10, transient=30):
    return build_spec("sdof", [{"name": "omega_h", "start": 0.5, "stop": 0.9,
                                "points": points}], {"zeta": 0.05}, transient=transient,
                      record=10)


def _arrays(path):
    with h5py.File(path) as f:
        return {k: f["points"][k][()] for k in f["points"] if k not in SKIP}


def _same(a, b):
    for k in a:
        x, y = a[k], b[k]
        eq = np.array_equal(x, y, equal_nan=True) if x.dtype.kind == "f" else \
            np.array_equal(x, y)
        assert eq, k


def _shared(cluster, workers=2):
    """An executor on the shared LocalCluster with a client of its own (its ``shutdown``
    closes the client, not the cluster), once the cluster has ``workers`` workers (a worker
    killed by an earlier test is restarted by its nanny)."""
    from distributed import Client

    client = Client(cluster, timeout=30)
    client.wait_for_workers(workers, timeout=120)
    return DaskExecutor(client)


def test_a_local_cluster_of_ours_is_loopback_with_its_workers():
    """``DaskExecutor.connect(local_workers=2)``: two workers on 127.0.0.1, a dashboard named
    only where one is served (Dask's needs bokeh), and shut down with the executor."""
    ex = DaskExecutor.connect(local_workers=2)
    try:
        assert ex.workers == 2
        info = ex.client.scheduler_info()
        assert ex.address.startswith("tcp://127.0.0.1:")
        assert all(w.startswith("tcp://127.0.0.1:") for w in info["workers"])
        import importlib.util

        if importlib.util.find_spec("bokeh") is None:
            assert ex.dashboard is None
        else:
            assert "127.0.0.1" in ex.dashboard
    finally:
        ex.shutdown()
    assert ex.cluster.status.name == "closed"


@pytest.mark.parametrize("segmented", [False, True])
def test_serial_process_pool_and_local_cluster_give_identical_files(tmp_path, segmented,
                                                                    dask_cluster):
    """The same campaign on the serial executor, the process pool and a 2-worker Dask
    LocalCluster: every stored point identical to the bit.  Segmented: the light-damping sdof
    pair in 6 segments up and down, where seams fail and segments are recomputed (the seam
    checks are tasks of their own)."""
    spec = _spec() if not segmented else build_spec(
        "sdof", [{"name": "omega_h", "start": 0.4, "stop": 0.8, "points": 41}],
        {"zeta": 0.02, "F_m": 0.1, "e_r": 0.1, "kappa": "", "psi": ""}, segments=6)
    runs = {}
    for name in ("serial", "pool", "dask"):
        path = tmp_path / f"{name}.h5"
        data = new_campaign(path, spec)
        if name == "serial":
            run_campaign(path, data, executor=SerialExecutor())
        elif name == "pool":
            ex = ProcessExecutor(2)
            try:
                run_campaign(path, data, executor=ex)
            finally:
                ex.shutdown()
        else:
            ex = _shared(dask_cluster)
            try:
                run_campaign(path, data, executor=ex)
            finally:
                ex.shutdown()
        runs[name] = _arrays(path)
    _same(runs["serial"], runs["pool"])
    _same(runs["serial"], runs["dask"])
    if segmented:
        with h5py.File(tmp_path / "dask.h5") as f:
            assert '"failed": [{' in f.attrs["seams"]


def test_a_killed_worker_loses_nothing(tmp_path, dask_cluster):
    """One worker of the LocalCluster exits mid-campaign: Dask runs its tasks elsewhere, the
    campaign completes with every point present once, equal to the serial run."""
    spec = _spec(points=12, transient=4000)  # about 10 s on the serial executor
    ref = tmp_path / "ref.h5"
    run_campaign(ref, new_campaign(ref, spec), executor=SerialExecutor())
    path = tmp_path / "killed.h5"
    ex = _shared(dask_cluster)
    ex.points_per_task = 3  # the two branches' first chunks may come back together: 6 of 24
    victim = sorted(ex.client.scheduler_info()["workers"])[0]
    seen = {}

    def kill():  # as soon as the first chunk of points is back
        deadline = time.time() + 60
        while data.done == 0 and time.time() < deadline:
            time.sleep(0.01)
        seen["done_before_kill"] = data.done
        try:
            ex.client.run(lambda: os._exit(1), workers=[victim])
        except Exception:  # the worker dies before it answers
            pass

    data = new_campaign(path, spec)
    try:
        t = threading.Thread(target=kill)
        t.start()
        run_campaign(path, data, executor=ex)
        t.join()
    finally:
        ex.shutdown()
    assert 0 < seen["done_before_kill"] <= data.total // 2  # the worker died mid-campaign
    assert data.done == data.total
    _same(_arrays(ref), _arrays(path))


def test_scheduler_that_does_not_answer_is_one_line_and_writes_nothing(tmp_path, monkeypatch):
    """`--scheduler` at a port nobody listens on: one line naming it, exit 2, no file.  (In
    this process, with the connection timeout cut from 10 s to 1 s: the wait is Dask's.)"""
    connect = DaskExecutor.connect.__func__
    monkeypatch.setattr(connect, "__defaults__", (*connect.__defaults__[:-1], 1.0))
    out = tmp_path / "b.h5"
    res = run_cli("bifurcation", "--model", "sdof", "--points", "3", "--out", out,
                  "--scheduler", "tcp://127.0.0.1:9", "-q")
    lines = res.stderr.strip().splitlines()
    assert res.returncode == 2 and len(lines) == 1 and "tcp://127.0.0.1:9" in lines[0], \
        res.stderr
    assert not out.exists()


def test_client_killed_then_resumed_gives_the_same_results(tmp_path):
    """`cfdyn bifurcation --cluster local` killed with SIGKILL mid-run (its whole process
    group, workers included), then `cfdyn campaign resume` on the process pool: the file is
    identical to an uninterrupted run."""
    args = ["--model", "sdof", "--start", "0.5", "--stop", "0.9", "--points", "24",
            "--transient", "6000", "--record", "10", "--set", "zeta=0.05", "-q"]
    env = dict(os.environ, MPLBACKEND="Agg")
    ref = tmp_path / "ref.h5"
    assert run_cli("bifurcation", *args, "--workers", "1", "--out", ref).returncode == 0
    path = tmp_path / "cut.h5"
    proc = subprocess.Popen([sys.executable, "-m", "cfdyn.cli", "bifurcation", *args,
                             "--cluster", "local", "--workers", "2", "--out", str(path)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True, env=env)
    _journaled(path)  # a point saved (the journal exists, empty, before the first one)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait(30)
    from cfdyn.campaign import load_campaign

    cut = load_campaign(path)
    assert 0 < cut.done < cut.total  # killed mid-run, with points saved
    res = run_cli("campaign", "resume", path, "--workers", "2", "-q")
    assert res.returncode == 0, res.stderr
    _same(_arrays(ref), _arrays(path))


def _journaled(path, deadline_s=120.0):
    """Wait (polling, not sleeping a fixed time) until the campaign at ``path`` has journaled
    a point."""
    journal = path.with_name(path.name + ".journal")
    deadline = time.time() + deadline_s
    while time.time() < deadline and not (journal.exists() and journal.stat().st_size > 0):
        time.sleep(0.05)
    assert journal.exists(), "no point was journaled"


def _stderr_lines(text):
    return [ln for ln in text.splitlines() if ln.strip()]


SLOW_ARGS = ["bifurcation", "--model", "sdof", "--start", "0.5", "--stop", "0.9", "--points",
             "24", "--transient", "6000", "--record", "10", "--set", "zeta=0.05", "-q"]


def test_a_lost_scheduler_is_one_line_naming_resume_and_loses_nothing(tmp_path):
    """The scheduler killed while a campaign runs on it: before, 37-48 lines of tracebacks and
    'failed unexpectedly ... (a cfdyn defect)'; now one line naming the scheduler and
    `cfdyn campaign resume FILE`, exit 1, every point journaled before kept; the scheduler has
    no dashboard (bokeh is not installed, --no-dashboard), and none is named."""
    env = dict(os.environ, MPLBACKEND="Agg")
    sfile = tmp_path / "scheduler.json"
    sched = subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--host",
                              "127.0.0.1", "--port", "0", "--no-dashboard", "--scheduler-file",
                              str(sfile)], stdout=subprocess.DEVNULL,
                             stderr=subprocess.DEVNULL, start_new_session=True)
    worker = None
    try:
        deadline = time.time() + 60
        while time.time() < deadline and not (sfile.exists() and sfile.stat().st_size):
            time.sleep(0.05)
        import json

        address = json.loads(sfile.read_text())["address"]
        worker = subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", address,
                                   "--nthreads", "1", "--nworkers", "1", "--no-dashboard",
                                   "--host", "127.0.0.1"], stdout=subprocess.DEVNULL,
                                  stderr=subprocess.DEVNULL, start_new_session=True)
        from distributed import Client

        with Client(address, timeout=30) as client:
            client.wait_for_workers(1, timeout=60)
        path = tmp_path / "c.h5"
        run = subprocess.Popen([sys.executable, "-m", "cfdyn.cli", *SLOW_ARGS, "--out",
                                str(path), "--scheduler", address], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True, start_new_session=True,
                               env=env)
        _journaled(path)
        os.killpg(sched.pid, signal.SIGKILL)
        _out, err = run.communicate(timeout=180)
    finally:
        for p in (sched, worker):
            if p is not None and p.poll() is None:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait(30)
    lines = _stderr_lines(err)
    assert "Traceback" not in err and run.returncode == 1, err
    assert lines[:-1] == ["Dask: 1 workers"], err  # no dashboard named: there is none
    assert lines[-1].startswith(f"Error: lost the Dask scheduler at {address}"), lines[-1]
    assert f"cfdyn campaign resume {path}" in lines[-1], lines[-1]
    from cfdyn.campaign import load_campaign

    cut = load_campaign(path)
    assert 0 < cut.done < cut.total and f"{cut.done} of {cut.total} points" in lines[-1]


def test_ctrl_c_on_a_local_cluster_prints_no_worker_traceback(tmp_path):
    """Before: 64 lines with 4 nanny tracebacks before the resume line."""
    env = dict(os.environ, MPLBACKEND="Agg")
    path = tmp_path / "c.h5"
    run = subprocess.Popen([sys.executable, "-m", "cfdyn.cli", *SLOW_ARGS, "--out", str(path),
                            "--cluster", "local", "--workers", "2"], stdout=subprocess.PIPE,
                           stderr=subprocess.PIPE, text=True, start_new_session=True, env=env,
                           preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        _journaled(path)
        os.killpg(run.pid, signal.SIGINT)  # what the terminal does: the whole group
        _out, err = run.communicate(timeout=120)
    finally:
        if run.poll() is None:
            os.killpg(run.pid, signal.SIGKILL)
            run.wait(30)
    lines = _stderr_lines(err)
    assert run.returncode == 130 and "Traceback" not in err, err
    assert len(lines) == 2 and lines[0].startswith("Dask: 2 workers"), err
    assert f"cfdyn campaign resume {path}" in lines[1], err
