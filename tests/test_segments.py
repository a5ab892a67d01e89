"""Segmented branches (``[sweep] segments``, ``--segments``): the pieces of a continued branch
run in parallel from fresh starts, every seam is checked, and the result agrees with the
sequential branch by the rule of docs/campaigns.md (same labels, section values within the
classification tolerance), also where the seams catch hysteresis."""

import json
import subprocess
import sys

import numpy as np
import pytest

import cfdyn
from cfdyn.campaign import build_spec, new_campaign, open_campaign, run_campaign
from cfdyn.campaign.runner import load_campaign, unfinished
from cfdyn.campaign.seams import pieces, section_set_distance
from cfdyn.errors import Interrupted

# the classic single-DOF gear pair with light damping: two folds bound an unstable orbit, the
# up sweep jumps near omega_h 0.729 and the down sweep near 0.451 (results/README.md)
HYSTERESIS = dict(zeta=0.02, F_m=0.1, e_r=0.1, kappa="", psi="")
W = np.linspace(0.4, 0.8, 41)


def same(a, b):
    for k in ("status", "label", "sections", "final_state", "min_delta", "max_delta"):
        x, y = np.asarray(a[k]), np.asarray(b[k])
        assert np.array_equal(x, y, equal_nan=x.dtype.kind == "f"), k


def agree(seq, seg, tol):
    """The rule: every point of every branch has the same label, period and contact regime,
    and for periodic points the section sets within tol times the extent of delta/b."""
    for k in ("label", "period", "regime", "status"):
        assert np.array_equal(seq[k], seg[k]), k
    # the rule has points to check: at least half are periodic (measured: all, 82 of 82 on
    # the sdof pair and 32 of 32 on the gear)
    periodic = np.asarray(seq["period"]) >= 1
    assert periodic.sum() >= periodic.size / 2, seq["period"]
    worst = 0.0
    for b in range(seq["status"].shape[0]):
        for i in range(seq["status"].shape[1]):
            if seq["period"][b, i] < 1:
                continue
            extent = seq["max_delta"][b, i] - seq["min_delta"][b, i]
            d = section_set_distance(seq["sections"][b, i], seg["sections"][b, i]) / extent
            worst = max(worst, d)
    assert worst <= tol, worst
    return worst


def test_pieces_cover_the_visiting_order_once_in_order():
    order = list(range(40, -1, -1))
    for n in (1, 2, 3, 4, 7, 41, 100):
        ps = pieces(order, n)
        assert [i for p in ps for i in p] == order
        assert len(ps) == min(n, 41) and max(map(len, ps)) - min(map(len, ps)) <= 1


def test_segmented_gear_branch_without_hysteresis_agrees_with_the_sequential_one(tmp_path):
    """The paper's gear over omega_h 0.30-0.60, up and down (contact changes from none to
    separation to reverse contact, no hysteresis): in 3 segments every seam passes and the
    result agrees with the sequential branch by the rule."""
    m = cfdyn.model("bending-torsion")
    w = np.linspace(0.30, 0.60, 16)
    seq = cfdyn.sweep(m, "omega_h", w, out=tmp_path / "seq.h5", transient=20, record=10,
                      workers=1)
    seg = cfdyn.sweep(m, "omega_h", w, out=tmp_path / "seg.h5", transient=20, record=10,
                      workers=2, segments=3)
    seams = json.loads(seg.attrs["seams"])
    assert seams["segments"] == 3 and seams["checked"] == 4 and seams["failed"] == []
    assert set(seq["regime"].ravel()) == {0, 1, 2}  # the range crosses both boundaries
    agree(seq, seg, seg.spec.tol)


def test_hysteresis_is_caught_at_the_seams_and_the_result_still_agrees(tmp_path):
    """The light-damping sdof pair over 0.4-0.8 in 6 segments: a fresh start inside the
    hysteresis region settles onto the other orbit than the sweep carries.  Those seams fail,
    their segments are recomputed from the carried state, and the result agrees with the
    sequential sweeps.  Every failed seam lies where the sequential up and down sweeps
    differ (the region of coexisting orbits), and serial and parallel runs are equal bit for
    bit."""
    m = cfdyn.model("sdof", **HYSTERESIS)
    seq = cfdyn.sweep(m, "omega_h", W, out=tmp_path / "seq.h5", workers=1)
    seg = cfdyn.sweep(m, "omega_h", W, out=tmp_path / "seg.h5", workers=2, segments=6)
    failed = json.loads(seg.attrs["seams"])["failed"]
    assert {f["direction"] for f in failed} == {"up", "down"}
    differ = np.abs(seq["max_delta"][0] - seq["max_delta"][1]) > 1e-3
    assert differ.any() and not differ.all()
    for f in failed:
        assert differ[f["index"]], f
    agree(seq, seg, seg.spec.tol)
    serial = cfdyn.sweep(m, "omega_h", W, out=tmp_path / "serial.h5", workers=1, segments=6)
    same(serial, seg)


def test_interrupted_while_a_segment_is_recomputed_then_resumed_equals_uninterrupted(
        tmp_path):
    """Stop the run (Ctrl-C) once a failed seam has made its segment pending again and part
    of it is recomputed; the resumed campaign equals an uninterrupted segmented run bit for
    bit (nothing of the discarded segment survives)."""
    spec = build_spec("sdof", [{"name": "omega_h", "values": list(W)}], HYSTERESIS,
                      direction="up", segments=6)
    ref = tmp_path / "ref.h5"
    run_campaign(ref, new_campaign(ref, spec), workers=1)
    path = tmp_path / "k.h5"
    seen = {"last": 0, "low": None, "stops": 0}

    def stop_inside_the_recomputation(done, total):
        if done < seen["last"] and seen["low"] is None:
            seen["low"] = done  # a failed seam has made the rest of its segment pending
        elif seen["low"] is not None and done >= seen["low"] + 2 and not seen["stops"]:
            seen["stops"] += 1
            raise KeyboardInterrupt
        seen["last"] = done

    with pytest.raises(Interrupted):
        run_campaign(path, new_campaign(path, spec), workers=1,
                     progress=stop_inside_the_recomputation)
    assert seen["stops"] == 1
    data = load_campaign(path)
    assert 0 < data.done < data.total and unfinished(data)
    camp = open_campaign(path)  # the discarded points keep nothing of their old results
    pending = camp["status"] == 0
    assert pending.any() and all(x == "" for x in camp["label"][pending])
    assert np.isnan(camp["sections"][pending]).all()
    assert np.isnan(camp["final_state"][pending]).all()
    run_campaign(path, data, workers=1)
    same(open_campaign(ref), open_campaign(path))
    # the failure found before the interruption is still listed after the resume
    failed = [(f["index"], f["why"]) for f in
              json.loads(open_campaign(path).attrs["seams"])["failed"]]
    assert failed == [(f["index"], f["why"]) for f in
                      json.loads(open_campaign(ref).attrs["seams"])["failed"]] and failed


def test_stopped_before_the_seams_are_checked_is_not_finished(tmp_path):
    """Every point done but the run stopped before the seam phase: the campaign is not
    finished (`campaign status` says so, a folder run resumes it), and resuming it checks the
    seams and ends as the uninterrupted run."""
    spec = build_spec("sdof", [{"name": "omega_h", "values": list(W)}], HYSTERESIS,
                      direction="up", segments=6)
    ref = tmp_path / "ref.h5"
    run_campaign(ref, new_campaign(ref, spec), workers=1)
    path = tmp_path / "k.h5"

    def stop_when_all_points_are_done(done, total):
        if done == total:
            raise KeyboardInterrupt

    with pytest.raises(Interrupted):
        run_campaign(path, new_campaign(path, spec), workers=1,
                     progress=stop_when_all_points_are_done)
    data = load_campaign(path)
    assert data.done == data.total and unfinished(data)
    res = subprocess.run([sys.executable, "-m", "cfdyn.cli", "campaign", "status", str(path)],
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 0 and "not checked yet" in res.stdout, res.stdout
    run_campaign(path, data, workers=1)
    assert not unfinished(load_campaign(path))
    same(open_campaign(ref), open_campaign(path))


def test_segments_option_of_the_command_line(tmp_path):
    """`cfdyn bifurcation --segments 6` reports the failed seams; --segments 0 is refused in
    one line with exit 2; the default spec text has no segments line (default results and
    their files are unchanged)."""
    out = tmp_path / "b.h5"
    args = [sys.executable, "-m", "cfdyn.cli", "bifurcation", "--model", "sdof"]
    for k, v in HYSTERESIS.items():
        args += ["--set", f"{k}={v}"]
    res = subprocess.run([*args, "--start", "0.4", "--stop", "0.8", "--points", "41",
                          "--segments", "6", "--workers", "2", "--out", str(out), "-q"],
                         capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    assert "6 segments a branch" in res.stdout and "failed and recomputed" in res.stdout
    bad = subprocess.run([*args, "--segments", "0"], capture_output=True, text=True,
                         timeout=600)
    assert bad.returncode == 2 and "--segments" in bad.stderr
    assert len(bad.stderr.strip().splitlines()) == 1
    assert "segments" not in build_spec("sdof", [{"name": "omega_h", "values": [0.5]}],
                                        {}).to_toml()
