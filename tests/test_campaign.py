"""Campaigns: specs, continuation, HDF5 store, no data lost on kills, worker independence."""

import contextlib
import json
import os
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest
from conftest import run_cli, sized

from cfdyn.campaign import (
    build_spec,
    new_campaign,
    open_campaign,
    run_campaign,
    spec_from_toml_text,
)
from cfdyn.campaign.journal import journal_path
from cfdyn.campaign.lock import CampaignLocked, WriterLock
from cfdyn.campaign.runner import SerialExecutor, load_campaign
from cfdyn.errors import ParameterError

SMALL = dict(transient=6, record=6)
ARRAYS = ("status", "label", "period", "regime", "min_delta", "max_delta", "fraction_back",
          "sections", "n_sections", "final_state", "lyapunov", "zero_one_K")


def sdof_spec(points=12, **kw):
    opts = {**SMALL, **kw}
    return build_spec("sdof", [{"name": "omega_h", "start": 0.5, "stop": 2.5,
                                "points": points}], {}, **opts)


def same(a, b):
    for k in ARRAYS:
        x, y = np.asarray(a[k]), np.asarray(b[k])
        if x.dtype.kind == "f":
            assert np.array_equal(x, y, equal_nan=True), k
        else:
            assert np.array_equal(x, y), k


def test_spec_round_trip_and_errors():
    spec = sdof_spec(direction="up", section="max")
    again = spec_from_toml_text(spec.to_toml())
    assert again == spec
    with pytest.raises(ParameterError, match="unknown sweep parameter 'kapa'"):
        build_spec("sdof", [{"name": "kapa", "values": [0.1]}])
    with pytest.raises(ParameterError, match="direction"):
        sdof_spec(direction="sideways")
    with pytest.raises(ParameterError, match="is not numeric"):
        build_spec("bending-torsion", [{"name": "mesh_phase", "values": [1.0]}])


def test_continuation_carries_the_state(tmp_path):
    """Each point of a continued branch starts from the previous point's final state: the
    start of point i is exactly the stored final state of point i-1 in visiting order."""
    spec = sdof_spec(points=5, direction="up")
    path = tmp_path / "c.h5"
    data = run_campaign(path, new_campaign(path, spec), executor=SerialExecutor())
    from cfdyn.campaign.runner import _task

    stored = open_campaign(path)["final_state"]
    for i in (3, 4):  # 3: the previous state read back from the file; 4: held in memory
        t = _task(spec, data, path, 0, i)
        np.testing.assert_array_equal(t.y0, stored[0, i - 1])
    assert _task(spec, data, path, 0, 0).y0 is None


def test_parallel_equals_serial_bit_for_bit(tmp_path):
    """The result does not depend on the number of workers."""
    spec = sdof_spec(points=10, initial_conditions=2)
    a = run_campaign(tmp_path / "a.h5", new_campaign(tmp_path / "a.h5", spec), workers=1)
    run_campaign(tmp_path / "b.h5", new_campaign(tmp_path / "b.h5", spec), workers=2)
    same(open_campaign(tmp_path / "a.h5").arrays, open_campaign(tmp_path / "b.h5").arrays)
    assert a.done == a.total == 3 * 10


def test_many_checkpoints_over_several_chunks_equal_one(tmp_path, monkeypatch):
    """Checkpoints stream (untouched chunks copied as stored, chunks with new points rewritten):
    a 600-point branch (3 chunks) folded into the file every 37 points gives the same file
    contents as one checkpoint at the end, and the run never holds more than 37 results."""
    import cfdyn.campaign.runner as runner

    spec = sdof_spec(points=600, direction="up", transient=1, record=2, min_mesh_periods=0)
    one = tmp_path / "one.h5"
    run_campaign(one, new_campaign(one, spec), workers=1, checkpoint_seconds=1e9)
    held = []
    real = runner.checkpoint

    def spy(path, state):
        held.append(len(state.pending))
        real(path, state)
        assert journal_path(path).stat().st_size == 0  # folded in, then emptied

    monkeypatch.setattr(runner, "CHECKPOINT_POINTS", 37)
    monkeypatch.setattr(runner, "checkpoint", spy)
    many = tmp_path / "many.h5"
    run_campaign(many, new_campaign(many, spec), workers=1, checkpoint_seconds=1e9)
    assert len(held) == 600 // 37 + 1 and max(held) == 37
    a, b = open_campaign(one), open_campaign(many)
    same(a.arrays, b.arrays)
    assert a["status"].min() == 1 and list(a["reason"][0]) == list(b["reason"][0])


def test_hdf5_layout_and_provenance(tmp_path):
    path = tmp_path / "c.h5"
    run_campaign(path, new_campaign(path, sdof_spec(points=4)), workers=1)
    with h5py.File(path) as f:
        for key in ("spec", "cfdyn_version", "git_commit", "numpy_version", "created_utc"):
            assert key in f.attrs
        assert f["points/status"].shape == (2, 4)
        assert f["points/sections"].compression == "gzip"
        assert f["points/status"].dims[1][0].name.endswith("omega_h")
    assert not journal_path(path).exists()  # folded in once complete
    camp = open_campaign(str(path))
    assert camp.counts()["done"] == 8 and load_campaign(str(path)).done == 8


def test_failed_point_is_recorded_and_the_sweep_goes_on(tmp_path):
    """k = 0.35 at n1 = 2 has a negative pressure angle: that point fails with its reason,
    the others are computed."""
    spec = build_spec("torsional", [{"name": "k", "values": [0.05, 0.1, 0.35]}], {"n1": 2},
                      omega_h=0.3, direction="up", transient=2, record=2)
    path = tmp_path / "f.h5"
    run_campaign(path, new_campaign(path, spec), workers=1)
    camp = open_campaign(path)
    assert list(camp["status"][0]) == [1, 1, 2]
    assert "pressure angle" in camp["reason"][0][2]


def test_second_writer_is_refused(tmp_path):
    path = tmp_path / "l.h5"
    with WriterLock(path), pytest.raises(CampaignLocked, match="another run"):
        run_campaign(path, new_campaign(path, sdof_spec(points=2)), workers=1)


KILL_SCRIPT = """
import sys
from pathlib import Path
from cfdyn.campaign import new_campaign, run_campaign, spec_from_toml_text
from cfdyn.campaign.runner import load_campaign
if __name__ == "__main__":  # spawned workers import this file
    path, workers, spec = Path(sys.argv[1]), int(sys.argv[2]), Path(sys.argv[3]).read_text()
    data = load_campaign(path) if path.exists() else new_campaign(path, spec_from_toml_text(spec))
    run_campaign(path, data, workers=workers, checkpoint_seconds=0.05,
                 progress=lambda done, total: print(done, flush=True))
"""
# the killed campaign: 3 branches (up, down, a random start) of ``points`` sdof points; at the
# full size (CFDYN_TEST_SIZE=full) 60 points of 4000 + 1000 forcing periods and more kills
KILLED = sized(dict(points=16, transient=1500, record=400, kills=3),
               dict(points=60, transient=4000, record=1000, kills=8))


class _Progress:
    """The ``done`` counts a campaign prints as it journals points (after each fsync), read
    on a thread so that the test can poll them."""

    def __init__(self, proc):
        import threading

        self.done, self.proc = -1, proc
        self.reader = threading.Thread(target=self._read, daemon=True)
        self.reader.start()

    def _read(self):
        for line in self.proc.stdout:
            self.done = max(self.done, int(line))

    def close(self):
        """After the run and its workers have ended: the reader has seen the end."""
        self.reader.join(60)
        self.proc.stdout.close()

    def wait_for(self, done, when_file=None, seconds=600.0):
        """Poll until ``done`` points are journaled (or ``when_file`` exists); False if the
        run ended first."""
        deadline = time.monotonic() + seconds
        while self.proc.poll() is None:
            if (when_file is not None and when_file.exists()) or \
                    (when_file is None and self.done >= done):
                return True
            assert time.monotonic() < deadline, "the campaign made no progress"
            time.sleep(0.01)
        return False


@pytest.mark.slow
def test_sigkill_at_random_moments_then_resume_equals_uninterrupted(tmp_path):
    """Kill the writer with SIGKILL at several moments (while its file is new and the pool
    starts, then a random 0-3 points after the last kill, at a random instant within a
    point's time: in a checkpoint, a journal append or waiting on the workers); after each
    kill the file opens and holds every point the run had reported journaled, and resuming
    finishes it without losing finished points; the result equals an uninterrupted run bit
    for bit.  The kills are placed by polling the run's progress, not by sleeping."""
    script = tmp_path / "run.py"
    script.write_text(KILL_SCRIPT)
    spec = build_spec("sdof", [{"name": "omega_h", "start": 0.5, "stop": 2.5,
                                "points": KILLED["points"]}], {}, transient=KILLED["transient"],
                      record=KILLED["record"], initial_conditions=2)
    (tmp_path / "spec.toml").write_text(spec.to_toml())
    ref = tmp_path / "ref.h5"
    run_campaign(ref, new_campaign(ref, spec), workers=1)
    path = tmp_path / "k.h5"
    rng = np.random.default_rng(7)
    done_before, kills = 0, 0
    for attempt in range(KILLED["kills"]):
        proc = subprocess.Popen([sys.executable, str(script), str(path), "2",
                                 str(tmp_path / "spec.toml")], stdout=subprocess.PIPE,
                                text=True, start_new_session=True)
        progress = _Progress(proc)
        try:
            if attempt == 0:  # the file just made, the workers starting
                running = progress.wait_for(0, when_file=path)
            else:
                running = progress.wait_for(done_before + int(rng.integers(0, 4)))
                time.sleep(float(rng.uniform(0.0, 0.2)))  # where in a point: not a condition
            reported = progress.done
            if not running or proc.poll() is not None:
                break  # finished before this kill (the kills before it are what counts)
            os.kill(proc.pid, signal.SIGKILL)
            proc.wait()
            kills += 1
        finally:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(proc.pid, signal.SIGKILL)  # the orphaned workers
            proc.wait()
            progress.close()
        assert path.exists()
        data = load_campaign(path)  # the file opens, the journal merges
        assert data.done >= max(done_before, reported)  # nothing journaled was lost
        done_before = data.done
    assert kills >= 2 and done_before > 0
    run_campaign(path, load_campaign(path), workers=1)  # (workers: tested not to matter)
    same(open_campaign(path).arrays, open_campaign(ref).arrays)


def test_bifurcation_cli_default_run_writes_file_and_figure(tmp_path, assert_png):
    h5 = tmp_path / "b.h5"
    res = run_cli("bifurcation", "--param", "omega_h", "--start", "0.3", "--stop", "0.5",
                  "--points", "5", "--transient", "4", "--record", "4", "--out", h5, "--json",
                  "--workers", "1")  # the pool: test_parallel_equals_serial_bit_for_bit
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert out["done"] == 10 and h5.exists()
    assert_png(h5.with_suffix(".png"))
    res = run_cli("campaign", "status", h5, "--json")
    assert json.loads(res.stdout)["pending"] == 0
    res = run_cli("bifurcation", "--param", "kk", "--start", "0", "--stop", "1")
    assert res.returncode == 2 and "did you mean 'k'" in res.stderr


def test_two_axis_campaign_maps_every_value(tmp_path):
    """Axis 2 gets its own branches; each point is computed at its own pair of values (the
    static deflection 1 + F_m of a point at rest-like forcing shows which F_m it used)."""
    spec = build_spec("sdof", [{"name": "omega_h", "values": [0.3, 0.4]},
                               {"name": "F_m", "values": [1.5, 2.5, 3.5]}],
                      {"e_r": 0.0, "kappa": "", "psi": ""}, direction="up", transient=30,
                      record=2)
    path = tmp_path / "m.h5"
    run_campaign(path, new_campaign(path, spec), workers=2)
    camp = open_campaign(path)
    assert camp["status"].shape == (3, 2) and camp.counts()["done"] == 6
    i2 = [br["index2"] for br in camp.branches]
    for b, k in enumerate(i2):
        np.testing.assert_allclose(camp["min_delta"][b], 1 + camp.axis2[k], rtol=1e-9)


def test_every_committed_spec_is_valid():
    """campaigns/*.toml parse and validate (the paper's study cannot rot silently), and each
    reads back unchanged from the TOML text the store writes into its campaign file (what
    `campaign resume` continues from)."""
    from pathlib import Path

    from cfdyn.campaign import load_spec, spec_from_toml_text

    files = sorted((Path(__file__).parent.parent / "campaigns").glob("*.toml"))
    assert len(files) >= 8
    for f in files:
        spec = load_spec(f)
        assert f.read_text().lstrip().startswith("#"), f"{f.name}: say what it reproduces"
        assert spec_from_toml_text(spec.to_toml(), f.name) == spec, f.name


def test_folder_run_computes_then_only_redraws(tmp_path, assert_png):
    """`cfdyn campaign run FOLDER`: panels and an orbit campaign; a second run reuses the
    stored campaign (same HDF5 data) and redraws the figures."""
    specs = tmp_path / "specs"
    specs.mkdir()
    (specs / "a_panels.toml").write_text(
        '# test panels\n[campaign]\nname = "t"\nmodel = "sdof"\nomega_h = 0.8\n'
        '[[axes]]\nname = "zeta"\nvalues = [0.05, 0.1]\n[integration]\ntransient = 5\n'
        'record = 2\n[analysis]\ntask = "panels"\n')
    (specs / "b_orbit.toml").write_text(
        '# test orbit\n[campaign]\nmodel = "sdof"\n[[axes]]\nname = "omega_h"\n'
        'values = [0.5, 0.8]\n[integration]\ntransient = 5\nrecord = 5\n')
    res = tmp_path / "res"
    cmd = ["campaign", "run", specs, "--results", res, "--json", "--workers", "1"]
    first = run_cli(*cmd)
    assert first.returncode == 0, first.stderr
    for name in ("a_panels.json", "b_orbit.json", "data/b_orbit.h5"):
        assert (res / name).exists(), name
    assert_png(res / "a_panels.png", min_bytes=50_000)
    assert_png(res / "b_orbit.png")
    before = open_campaign(res / "data" / "b_orbit.h5").arrays
    second = run_cli(*cmd)
    assert second.returncode == 0, second.stderr
    same(open_campaign(res / "data" / "b_orbit.h5").arrays, before)
    panels = json.loads((res / "a_panels.json").read_text())
    assert [c["zeta"] for c in panels["cases"]] == [0.05, 0.1]
