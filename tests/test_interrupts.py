"""An interrupt is never an answer, and no command overwrites a file it did not make
(docs/campaigns.md: "An interrupt is never an answer", "Output files", "Resumed files").

Regressions of the reliability study of main 70b71dd: `cfdyn limit` interrupted printed "no
reverse contact" with exit 0, `limit --over` went on after Ctrl-C, `continue --out` overwrote
any file (a running campaign's included), a broken process pool was reported as a cfdyn defect,
and a campaign resumed in its seam phase counted its seam checks twice.  The interrupts are
delivered deterministically: a hook inside the continuation (``_record``, called once per
point of every branch) raises them, or sends the process the real signal, at a chosen point.
"""

import hashlib
import os
import signal

import numpy as np
import pytest
from conftest import assert_same_h5
from typer.testing import CliRunner

import cfdyn
from cfdyn.campaign import build_spec, new_campaign, open_campaign, run_campaign
from cfdyn.campaign.lock import WriterLock
from cfdyn.campaign.runner import ProcessExecutor, load_campaign
from cfdyn.campaign.store import create_campaign_file
from cfdyn.cli import app
from cfdyn.errors import ExecutorLost, Interrupted
from cfdyn.orbits import continuation as continuation_module

RUNNER = CliRunner()
# the classic single-DOF gear pair with light damping (folds, hysteresis: docs/orbits.md)
LIGHT = dict(zeta=0.02, F_m=0.1, e_r=0.1, kappa="", psi="")


@pytest.fixture(autouse=True)
def ctrl_c_raises():
    """Ctrl-C as in a terminal: Python's default handler.  A process started in the
    background of a non-interactive shell (``cmd &``, nohup, some CI runners) inherits SIGINT
    ignored, and Python then installs no handler: every SIGINT these tests send would be
    dropped and the command would finish (measured: 2 of 24 failing in each such run)."""
    old = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, old)


class Hook:
    """``continuation._record`` that does ``action`` at its ``at``-th call and counts the calls
    after it (a loop that swallowed the interrupt would go on recording points)."""

    def __init__(self, at: int, action):
        self.at, self.action, self.calls, self.after = at, action, 0, 0
        self.record = continuation_module._record

    def __call__(self, *args):
        self.calls += 1
        if self.calls > self.at:
            self.after += 1
        self.record(*args)
        if self.calls == self.at:
            self.action()


def raise_interrupt():
    raise KeyboardInterrupt


def send(sig):
    return lambda: os.kill(os.getpid(), sig)


def invoke(args, cwd):
    old = os.getcwd()
    os.chdir(cwd)
    try:
        return RUNNER.invoke(app, args)
    finally:
        os.chdir(old)
        import matplotlib.pyplot as plt

        plt.close("all")


def one_error_line(res) -> str:
    assert res.exception is None or isinstance(res.exception, SystemExit), res.exception
    assert "Traceback" not in res.stdout + res.stderr
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("Error:"), res.stderr
    return lines[0]


def digest(path) -> str:
    from pathlib import Path

    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


# ------------------------------------------------------------------------ interrupts, API
def test_an_interrupted_continuation_raises_with_the_cut_branch(monkeypatch):
    hook = Hook(4, raise_interrupt)
    monkeypatch.setattr(continuation_module, "_record", hook)
    with pytest.raises(Interrupted) as info:
        cfdyn.continuation(cfdyn.model("sdof", **LIGHT), "omega_h", 0.4, 0.8)
    branch = info.value.partial
    assert isinstance(info.value, KeyboardInterrupt)  # no `except Exception` swallows it
    assert len(branch) == 4 and branch.failed and branch.stop_reason.startswith("interrupted")
    assert hook.after == 0


def test_an_interrupted_limit_is_no_answer(monkeypatch):
    """Before: the cut walk was taken as finished, and `limit` reported no reverse contact."""
    hook = Hook(6, raise_interrupt)
    monkeypatch.setattr(continuation_module, "_record", hook)
    with pytest.raises(KeyboardInterrupt):
        cfdyn.limit(cfdyn.model("bending-torsion"))
    assert hook.after == 0


# ------------------------------------------------------------------------ interrupts, CLI
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["ctrl-c", "sigterm"])
def test_limit_interrupted_exits_130_with_one_line_and_no_limit(monkeypatch, tmp_path, sig):
    hook = Hook(6, send(sig))
    monkeypatch.setattr(continuation_module, "_record", hook)
    res = invoke(["limit", "--tol", "1e-12"], tmp_path)
    line = one_error_line(res)
    assert res.exit_code == 130 and "interrupted" in line, line
    assert res.stdout == "" and hook.after == 0


def test_limit_curves_stop_at_the_interrupt(monkeypatch, tmp_path):
    """Before: each curve swallowed the interrupt and the next one was computed."""
    hook = Hook(3, send(signal.SIGINT))
    monkeypatch.setattr(continuation_module, "_record", hook)
    res = invoke(["limit", "--over", "k=0:0.3:4", "--over", "n1=1,2"], tmp_path)
    assert res.exit_code == 130, res.stderr
    one_error_line(res)
    assert hook.after == 0 and not (tmp_path / "results").exists()


def test_continue_interrupted_keeps_the_points_marked_and_shows_nothing(monkeypatch, tmp_path):
    from cfdyn.orbits.branch import load_branches

    monkeypatch.setattr(continuation_module, "_record", Hook(5, send(signal.SIGTERM)))
    sets = [a for k, v in LIGHT.items() for a in ("--set", f"{k}={v}")]
    args = ["continue", "--model", "sdof", *sets,
            "--start", "0.4", "--stop", "0.8", "--out", "b.h5", "--plot", "b.png"]
    res = invoke(args, tmp_path)
    line = one_error_line(res)
    assert res.exit_code == 130 and "b.h5" in line and "marked interrupted" in line, line
    assert res.stdout == "" and not (tmp_path / "b.png").exists()
    branch = load_branches(tmp_path / "b.h5")
    assert len(branch) == 5 and branch.stop_reason.startswith("interrupted")


# ------------------------------------------------------------------------ output files
@pytest.fixture(scope="module")
def small_campaign(tmp_path_factory):
    """A finished 5-point sdof campaign over omega_h."""
    path = tmp_path_factory.mktemp("camp") / "camp.h5"
    spec = build_spec("sdof", [{"name": "omega_h", "start": 0.4, "stop": 0.8, "points": 5}],
                      LIGHT, direction="up", transient=2, record=2)
    run_campaign(path, new_campaign(path, spec), workers=1)
    return path


SDOF = ["--model", "sdof"]


@pytest.mark.parametrize("args,option", [
    (["continue", *SDOF, "--start", "0.4", "--stop", "0.5", "--out", "x.h5"], "--out"),
    (["simulate", *SDOF, "--transient", "2", "--periods", "1", "--out", "x.h5"], "--out"),
    (["simulate", *SDOF, "--transient", "2", "--periods", "1", "--plot", "x.png"], "--plot"),
    (["orbit", *SDOF, "--omega-h", "0.5", "--plot", "x.png"], "--plot"),
    (["limit", *SDOF, "--plot", "x.png"], "--plot"),
    (["bifurcation", *SDOF, "--points", "3", "--out", "x.h5"], "--out"),
    (["bifurcation", *SDOF, "--points", "3", "--out", "y.h5", "--plot", "x.png"], "--plot"),
], ids=["continue", "simulate-out", "simulate-plot", "orbit-plot", "limit-plot",
        "bifurcation-out", "bifurcation-plot"])
def test_an_existing_output_is_refused_before_any_work_and_left_as_it_was(tmp_path, args,
                                                                         option):
    for name in ("x.h5", "x.png"):
        (tmp_path / name).write_bytes(b"precious")
    res = invoke(args, tmp_path)
    line = one_error_line(res)
    assert res.exit_code == 2 and option in line and "exists" in line, line
    assert (tmp_path / "x.h5").read_bytes() == b"precious"
    assert (tmp_path / "x.png").read_bytes() == b"precious"
    assert not (tmp_path / "y.h5").exists()


def test_continue_over_a_campaign_cannot_replace_it(tmp_path, small_campaign):
    """Before: `--over camp.h5 --out camp.h5` destroyed the campaign."""
    before = digest(small_campaign)
    res = invoke(["continue", *SDOF, "--start", "0.4", "--stop", "0.8", "--over",
                  str(small_campaign), "--plot", "c.png", "--out", str(small_campaign)],
                 tmp_path)
    assert res.exit_code == 2 and "exists" in one_error_line(res)
    assert digest(small_campaign) == before


def test_continue_out_waits_for_no_writer(tmp_path):
    """A file another run is writing (its lock held) is never written by a second one."""
    out = tmp_path / "busy.h5"
    with WriterLock(out):
        res = invoke(["continue", *SDOF, "--start", "0.4", "--stop", "0.45", "--out",
                      str(out)], tmp_path)
    line = one_error_line(res)
    assert res.exit_code == 2 and "being written by another run" in line, line
    assert not out.exists()


def test_a_chart_figure_beside_a_new_out_is_not_overwritten(tmp_path):
    (tmp_path / "chart.png").write_bytes(b"precious")
    res = invoke(["limit", *SDOF, "--over", "F_m=0.1:0.2:2", "--method", "sweep", "--out",
                  "chart.h5", "--transient", "2", "--record", "2"], tmp_path)
    line = one_error_line(res)
    assert res.exit_code == 2 and "chart.png" in line, line
    assert not (tmp_path / "chart.h5").exists()
    assert (tmp_path / "chart.png").read_bytes() == b"precious"


def test_the_default_scratch_output_is_replaced_only_when_finished(tmp_path):
    args = ["bifurcation", *SDOF, "--points", "3", "--transient", "2", "--record", "2",
            "--workers", "1", "-q"]
    assert invoke(args, tmp_path).exit_code == 0
    again = invoke(args, tmp_path)
    assert again.exit_code == 0 and "replacing results/bifurcation_omega_h.h5" in again.stderr
    # an unfinished default campaign holds work: refused, with how to resume it
    path = tmp_path / "results" / "bifurcation_omega_h.h5"
    path.unlink()
    spec = build_spec("sdof", [{"name": "omega_h", "start": 0.1, "stop": 1.5, "points": 3}], {})
    create_campaign_file(path, new_campaign(path, spec))
    before = digest(path)
    res = invoke(args, tmp_path)
    line = one_error_line(res)
    assert res.exit_code == 2 and "cfdyn campaign resume" in line, line
    assert digest(path) == before


# ------------------------------------------------------------------------ executor faults
def test_a_broken_process_pool_is_the_executors_fault_and_loses_nothing(tmp_path):
    """A worker killed by the system (SIGKILL, as the out-of-memory killer does) breaks the
    pool: before, 'failed unexpectedly ... (a cfdyn defect)'; now ExecutorLost naming how to
    resume, every point finished before it saved, and the resumed file equals a clean run."""
    spec = build_spec("sdof", [{"name": "omega_h", "start": 0.4, "stop": 0.8, "points": 24}],
                      LIGHT, direction="both", transient=40, record=4)
    ref = tmp_path / "ref.h5"
    run_campaign(ref, new_campaign(ref, spec), workers=1)
    path = tmp_path / "k.h5"
    executor = ProcessExecutor(2)
    killed = []

    def kill_a_worker(done, total):
        if done > 0 and not killed:
            victim = next(iter(executor.pool._processes.values()))
            os.kill(victim.pid, signal.SIGKILL)
            killed.append(victim.pid)

    try:
        with pytest.raises(ExecutorLost) as info:
            run_campaign(path, new_campaign(path, spec), executor=executor,
                         progress=kill_a_worker)
    finally:
        executor.shutdown()
    assert killed and f"cfdyn campaign resume {path}" in str(info.value)
    data = load_campaign(path)
    assert data.done > 0
    run_campaign(path, data, workers=1)
    assert_same_h5(ref, path)


# ------------------------------------------------------------------------ resumed files
def test_a_campaign_resumed_in_its_seam_phase_equals_the_uninterrupted_file(tmp_path):
    """Before: the `seams` record counted 7-9 checks after such a resume against 4."""
    spec = build_spec("sdof", [{"name": "omega_h", "values": list(np.linspace(0.4, 0.8, 41))}],
                      LIGHT, direction="up", segments=6)
    ref = tmp_path / "ref.h5"
    run_campaign(ref, new_campaign(ref, spec), workers=1)
    path = tmp_path / "k.h5"
    calls = {"all done": 0}

    def stop_inside_the_seam_phase(done, total):
        if done == total:
            calls["all done"] += 1
            if calls["all done"] == 3:  # two seams checked, the others not yet
                raise KeyboardInterrupt

    with pytest.raises(Interrupted):
        run_campaign(path, new_campaign(path, spec), workers=1,
                     progress=stop_inside_the_seam_phase)
    run_campaign(path, load_campaign(path), workers=1)
    assert_same_h5(ref, path)
    import json

    seams = json.loads(open_campaign(path).attrs["seams"])
    assert seams["checked"] == len(seams["judged"]) == 5 and seams["settled"]
