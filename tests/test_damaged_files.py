"""Damaged files (issue 20, item 4): every reader checks what it reads before it uses it.

A tiny real orbit campaign, limit chart (sweep and grazing), branch file and record are built
once for the module; copies are damaged with h5py and each damage must be refused with one
``ParameterError`` line (the CLI: exit 2, one ``Error:`` line) that names the file and the
damaged part, leaving the file byte-identical.  Undamaged files, and files of the layout
before 0.2, still open and draw.
"""

from __future__ import annotations

import copy
import hashlib
import json
import os
import shutil
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

from cfdyn.campaign import load_campaign, open_campaign
from cfdyn.campaign.journal import append_journal, journal_path
from cfdyn.cli import app
from cfdyn.errors import ParameterError
from cfdyn.io.records import read_record
from cfdyn.orbits.branch import load_branches, save_branches

os.environ.setdefault("MPLBACKEND", "Agg")
RUNNER = CliRunner()
SMALL = ["--transient", "2", "--record", "2", "--workers", "1", "-q"]


def invoke(args: list[str]):
    """The CLI in process; figures it leaves open are closed (no leak into later tests)."""
    res = RUNNER.invoke(app, [str(a) for a in args])
    plt = sys.modules.get("matplotlib.pyplot")
    if plt is not None:
        plt.close("all")
    return res


def digest(p: Path) -> str:
    return hashlib.sha256(Path(p).read_bytes()).hexdigest()


def one_line(exc: BaseException | str) -> str:
    text = str(exc)
    assert "\n" not in text.strip(), f"not one line: {text!r}"
    return text


# ----------------------------------------------------------------------------- the files
@pytest.fixture(scope="module")
def made(tmp_path_factory):
    """The undamaged files: a finished sdof orbit campaign (3 points, up and down), an
    unfinished copy (its last point pending again), limit charts by sweep and grazing
    (2 points), a branch file of ``cfdyn continue --out`` (3 special points), a tree with a
    switched branch below it, and a record of ``cfdyn simulate --out``."""
    d = tmp_path_factory.mktemp("made")
    runs = {
        "orbit": ["bifurcation", "--model", "sdof", "--points", "3", "--start", "0.5",
                  "--stop", "0.6", *SMALL, "--out", d / "orbit.h5", "--plot", d / "orbit.png"],
        "limit": ["limit", "--model", "sdof", "--over", "zeta=0.05,0.1", "--method", "sweep",
                  *SMALL, "--out", d / "limit.h5", "--plot", d / "limit.png"],
        "grazing": ["limit", "--model", "sdof", "--over", "zeta=0.05,0.1", "--method",
                    "grazing", *SMALL, "--out", d / "grazing.h5", "--plot", d / "grazing.png"],
        "branch": ["continue", "--model", "sdof", "--set", "zeta=0.02", "--set", "kappa=",
                   "--set", "psi=", "--start", "0.35", "--stop", "0.9", "--out",
                   d / "branch.h5"],
        "record": ["simulate", "--model", "sdof", "--omega-h", "0.8", "--transient", "2",
                   "--periods", "1", "--out", d / "record.h5"],
    }
    files = {}
    for name, args in runs.items():
        res = invoke(args)
        assert res.exit_code == 0, f"{name}: {res.stderr}"
        files[name] = d / f"{name}.h5"
    files["unfinished"] = d / "unfinished.h5"
    shutil.copy(files["orbit"], files["unfinished"])
    with h5py.File(files["unfinished"], "r+") as f:
        f["points/status"][0, 2] = 0
    root = load_branches(files["branch"])
    assert len(root.special) >= 2
    child = copy.deepcopy(root)
    child.period, child.switched, child.origin = 2, [], root.special[1]
    root.switched.append(child)
    files["tree"] = d / "tree.h5"
    save_branches(files["tree"], root, {"zeta": 0.02})
    return files


def damaged(made, tmp_path: Path, source: str, damage) -> Path:
    """A copy of ``made[source]`` with ``damage(h5py file)`` applied."""
    p = tmp_path / f"{source}.h5"
    shutil.copy(made[source], p)
    with h5py.File(p, "r+") as f:
        damage(f)
    return p


def delete(name):
    def damage(f):
        del f[name]
    return damage


def replace(name, make, **kw):
    """Replace dataset ``name`` by ``make(old values)`` (created with ``kw``)."""
    def damage(f):
        old = f[name][()]
        del f[name]
        f.create_dataset(name, data=make(old), **kw)
    return damage


def set_status(code, at=(0, 1)):
    def damage(f):
        f["points/status"][at] = code
    return damage


def to_group(name):
    def damage(f):
        del f[name]
        f.create_group(name)
    return damage


def set_attr(name, value):
    def damage(f):
        f.attrs[name] = value
    return damage


# ----------------------------------------------------------------------------- campaigns
# damage: (file damaged, what it does, the part the error line must name)
CAMPAIGN_DAMAGES = {
    "limit_up deleted": ("limit", delete("points/limit_up"), "points/limit_up"),
    "limit_up deleted (grazing chart)": ("grazing", delete("points/limit_up"),
                                         "points/limit_up"),
    "limit_up of the wrong shape": ("limit", replace("points/limit_up",
                                                     lambda a: np.zeros((3, 4))),
                                    "points/limit_up"),
    "limit_rpm_up as text": ("limit", replace("points/limit_rpm_up",
                                              lambda a: np.full(a.shape, b"x")),
                             "points/limit_rpm_up"),
    "status 7 (limit chart)": ("limit", set_status(7), "points/status"),
    "status 7 (grazing chart)": ("grazing", set_status(7), "points/status"),
    "status 7 (orbit campaign)": ("orbit", set_status(7), "points/status"),
    "status -1 (unfinished campaign)": ("unfinished", set_status(-1, (1, 0)),
                                        "points/status"),
    "status as floats": ("orbit", replace("points/status", lambda a: a.astype(float)),
                         "points/status"),
    "status a group": ("orbit", to_group("points/status"), "points/status"),
    "status of the wrong shape": ("limit", replace("points/status", lambda a: a[:, :1]),
                                  "points/status"),
    "period deleted": ("orbit", delete("points/period"), "points/period"),
    "label as floats": ("orbit", replace("points/label", lambda a: np.zeros(a.shape)),
                        "points/label"),
    "sections of another max_sections": ("orbit", replace(
        "points/sections", lambda a: a[:, :, :5]), "points/sections"),
    "final_state of another model's size": ("orbit", replace(
        "points/final_state", lambda a: np.zeros((*a.shape[:2], 5))), "points/final_state"),
    "axis a group": ("orbit", to_group("axes/omega_h"), "axes/omega_h"),
    "branches/ic shorter": ("orbit", replace("branches/ic", lambda a: a[:1]), "branches"),
    "branches/direction numbers": ("orbit", replace("branches/direction",
                                                    lambda a: np.arange(a.size)),
                                   "branches/direction"),
    "branches deleted": ("limit", delete("branches"), "branches/direction"),
    "seams not JSON": ("orbit", set_attr("seams", "{settled: yes"), "seams"),
    "seams without its fields": ("orbit", set_attr("seams", json.dumps({"segments": 2})),
                                 "seams"),
    "unfinished, min_delta unchunked": ("unfinished", replace("points/min_delta",
                                                              lambda a: a),
                                        "points/min_delta"),
    "unfinished, status as int16": ("unfinished", replace(
        "points/status", lambda a: a.astype(np.int16), chunks=(1, 3), compression="gzip",
        shuffle=True), "points/status"),
}


def _whole_file(made, tmp_path: Path, damage: str) -> tuple[Path, str]:
    """Damages of the file as a whole: (the damaged file, what the error line must name)."""
    p = tmp_path / "orbit.h5"
    shutil.copy(made["orbit"], p)
    if damage == "truncated":
        data = p.read_bytes()
        p.write_bytes(data[: len(data) // 2])
        return p, str(p)
    if damage == "not HDF5":
        p.write_text("spec = 'not a campaign'\n")
        return p, str(p)
    if damage == "journal of another campaign":  # a record of a point it does not have
        append_journal(p, {"branch": 5, "index": 9, "index2": 0, "status": 1,
                           "reason": "", "final_state": None})
        return p, "journal"
    if damage == "journal with status 7":
        append_journal(p, {"branch": 0, "index": 1, "index2": 0, "status": 7,
                           "reason": "", "final_state": None})
        return p, "journal"
    raise ValueError(damage)


WHOLE_FILE_DAMAGES = ("truncated", "not HDF5", "journal of another campaign",
                      "journal with status 7")


@pytest.fixture(params=[*CAMPAIGN_DAMAGES, *WHOLE_FILE_DAMAGES])
def bad_campaign(request, made, tmp_path):
    """(damaged campaign file, the part its refusal must name, digests of it and its
    journal)."""
    name = request.param
    if name in CAMPAIGN_DAMAGES:
        source, damage, part = CAMPAIGN_DAMAGES[name]
        p = damaged(made, tmp_path, source, damage)
    else:
        p, part = _whole_file(made, tmp_path, name)
    jp = journal_path(p)
    return p, part, (digest(p), digest(jp) if jp.exists() else None)


def unchanged(p: Path, before) -> None:
    jp = journal_path(p)
    assert (digest(p), digest(jp) if jp.exists() else None) == before, "file modified"


def test_api_refuses_damaged_campaigns(bad_campaign):
    """``open_campaign`` and ``load_campaign`` (resume) raise ParameterError only, one line
    naming the file and the part, and leave the file byte-identical."""
    p, part, before = bad_campaign
    for reader in (open_campaign, load_campaign):
        with pytest.raises(ParameterError) as err:
            reader(p)
        line = one_line(err.value)
        assert str(p) in line and part in line, line
    unchanged(p, before)


@pytest.mark.parametrize("sub", ["status", "show", "resume"])
def test_cli_refuses_damaged_campaigns(bad_campaign, sub, tmp_path):
    """``campaign status|show --plot|resume``: exit 2, one ``Error:`` line naming the part,
    no figure, the file byte-identical (resume never recomputes from a damaged file)."""
    p, part, before = bad_campaign
    png = tmp_path / "fig.png"
    extra = {"status": [], "show": ["--plot", png], "resume": ["--plot", png, "--workers",
                                                               "1", "-q"]}[sub]
    res = invoke(["campaign", sub, p, *extra])
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert res.exit_code == 2, f"{sub}: exit {res.exit_code}\n{res.stdout}{res.stderr}"
    assert len(lines) == 1 and lines[0].startswith("Error:") and part in lines[0], lines
    assert not png.exists()
    unchanged(p, before)


@pytest.mark.parametrize("source", ["orbit", "limit", "grazing", "unfinished"])
def test_undamaged_campaigns_open_and_draw(made, source, tmp_path, assert_png):
    """Files written by the current code pass the checks: they open, and ``campaign show
    --plot`` draws them (exit 0)."""
    p = tmp_path / f"{source}.h5"
    shutil.copy(made[source], p)
    camp = open_campaign(p)
    assert camp.counts()["total"] == camp["status"].size
    assert load_campaign(p).total == camp["status"].size
    res = invoke(["campaign", "show", p, "--plot", tmp_path / "fig.png"])
    assert res.exit_code == 0, res.stderr
    assert_png(tmp_path / "fig.png")


def test_unfinished_campaign_resumes(made, tmp_path):
    """The writer's checks (types, chunks, filters) accept what the current code writes:
    the unfinished copy resumes to the end."""
    p = tmp_path / "unfinished.h5"
    shutil.copy(made["unfinished"], p)
    res = invoke(["campaign", "resume", p, "--workers", "1", "-q"])
    assert res.exit_code == 0, res.stderr
    assert open_campaign(p).counts()["pending"] == 0


def _older_layout(f) -> None:
    """The layout before 0.2: variable-length strings and, for orbit campaigns, no limit
    datasets (written before limit charts existed)."""
    for name in ("reason", "label"):
        old = f[f"points/{name}"][()]
        del f[f"points/{name}"]
        f.create_dataset(f"points/{name}", data=np.char.decode(old).astype(object),
                         dtype=h5py.string_dtype(), chunks=(1, old.shape[1]))
    for name in list(f["points"]):
        if name.startswith(("limit_", "separation_")):
            del f[f"points/{name}"]


def test_older_layout_still_opens(made, tmp_path, assert_png):
    """A file of the layout before 0.2 is read (and drawn) as before."""
    p = damaged(made, tmp_path, "orbit", _older_layout)
    camp = open_campaign(p)
    assert camp.counts()["done"] == camp["status"].size
    assert isinstance(camp["label"][0, 0], str) and camp["label"][0, 0]
    res = invoke(["campaign", "show", p, "--plot", tmp_path / "old.png"])
    assert res.exit_code == 0, res.stderr
    assert_png(tmp_path / "old.png")


def test_finished_campaign_stored_otherwise_still_opens(made, tmp_path):
    """Readers need shapes and kinds of types, not the exact storage: a finished campaign
    repacked without chunks, with float32 values, still opens (only a campaign with points
    left to compute needs the storage that checkpoints copy)."""
    p = damaged(made, tmp_path, "orbit", replace("points/min_delta",
                                                 lambda a: a.astype(np.float32)))
    assert open_campaign(p).counts()["done"] == 6


# ----------------------------------------------------------------------------- branch files
def replace_in(group, name, make, **kw):
    return replace(f"branches/{group}/{name}", make, **kw)


def set_branch_attr(group, name, value):
    def damage(f):
        f[f"branches/{group}"].attrs[name] = value
    return damage


def rename(old, new):
    def damage(f):
        f.move(old, new)
    return damage


def del_attr(name):
    def damage(f):
        del f.attrs[name]
    return damage


def _after(value):
    def make(a):
        a = a.copy()
        a[0] = value
        return a
    return make


# damage: (file damaged, what it does, the part the error line must name)
BRANCH_DAMAGES = {
    "format attribute wrong": ("branch", set_attr("format", "cfdyn-campaign"), "format"),
    "model attribute deleted": ("branch", del_attr("model"), "model"),
    "parameter_name a number": ("branch", set_attr("parameter_name", 3), "parameter_name"),
    "branches group deleted": ("branch", delete("branches"), "branches"),
    "branches group empty": ("branch", delete("branches/0"), "branches"),
    "branch groups with a gap": ("tree", rename("branches/1", "branches/2"), "branches"),
    "parameter deleted": ("branch", delete("branches/0/parameter"), "branches/0/parameter"),
    "parameter a group": ("branch", to_group("branches/0/parameter"),
                          "branches/0/parameter"),
    "state shorter than parameter": ("branch", replace_in(0, "state", lambda a: a[:-1]),
                                     "branches/0/state"),
    "state one-dimensional": ("branch", replace_in(0, "state", lambda a: a[:, 0]),
                              "branches/0/state"),
    "multipliers of the wrong shape": ("branch", replace_in(
        0, "multipliers", lambda a: np.hstack([a, a])), "branches/0/multipliers"),
    "multipliers as text": ("branch", replace_in(0, "multipliers",
                                                 lambda a: np.full(a.shape, b"x")),
                            "branches/0/multipliers"),
    "min_delta shorter": ("branch", replace_in(0, "min_delta", lambda a: a[:3]),
                          "branches/0/min_delta"),
    "regime as numbers": ("branch", replace_in(0, "regime", lambda a: np.zeros(a.size)),
                          "branches/0/regime"),
    "steps_per_mesh as floats": ("branch", replace_in(0, "steps_per_mesh",
                                                      lambda a: a + 0.5),
                                 "branches/0/steps_per_mesh"),
    "stable longer": ("branch", replace_in(0, "stable", lambda a: np.r_[a, a]),
                      "branches/0/stable"),
    "special group deleted": ("branch", delete("branches/0/special"), "branches/0/special"),
    "special parameter longer than kind": ("branch", replace_in(
        0, "special/parameter", lambda a: np.r_[a, a]), "branches/0/special/parameter"),
    "special kind shorter": ("branch", replace_in(0, "special/kind", lambda a: a[:1],
                                                  dtype=h5py.string_dtype()),
                             "branches/0/special"),
    "special state of another size": ("branch", replace_in(
        0, "special/state", lambda a: np.zeros((a.shape[0], 5))), "branches/0/special/state"),
    "special after out of range": ("branch", replace_in(0, "special/after", _after(10_000)),
                                   "branches/0/special/after"),
    "special after below -1": ("branch", replace_in(0, "special/after", _after(-7)),
                               "branches/0/special/after"),
    "period attribute text": ("branch", set_branch_attr(0, "period", "one"), "period"),
    "period attribute 0": ("branch", set_branch_attr(0, "period", 0), "period"),
    "failed attribute text": ("branch", set_branch_attr(0, "failed", "no"), "failed"),
    "stop_reason attribute deleted": ("branch", lambda f: f["branches/0"].attrs.__delitem__(
        "stop_reason"), "stop_reason"),
    "root with a parent": ("tree", set_branch_attr(0, "parent", 0), "parent"),
    "parent out of range": ("tree", set_branch_attr(1, "parent", 5), "parent"),
    "second root": ("tree", set_branch_attr(1, "parent", -1), "parent"),
    "origin no special point of the parent": ("tree", set_branch_attr(
        1, "origin_parameter", 123.0), "origin_parameter"),
}


@pytest.mark.parametrize("damage", list(BRANCH_DAMAGES))
def test_load_branches_refuses_damaged_files(made, tmp_path, damage):
    """``load_branches`` raises ParameterError only, in one line naming the file and the
    part, for each damage (before: KeyError, IndexError, ValueError or an inconsistent
    Branch); the file is left byte-identical."""
    source, fn, part = BRANCH_DAMAGES[damage]
    p = damaged(made, tmp_path, source, fn)
    before = digest(p)
    with pytest.raises(ParameterError) as err:
        load_branches(p)
    line = one_line(err.value)
    assert str(p) in line and part in line, line
    assert digest(p) == before


@pytest.mark.parametrize("damage", ["truncated", "not HDF5", "missing", "a folder"])
def test_load_branches_refuses_what_is_not_hdf5(made, tmp_path, damage):
    p = tmp_path / "b.h5"
    if damage == "truncated":
        data = made["branch"].read_bytes()
        p.write_bytes(data[: len(data) // 2])
    elif damage == "not HDF5":
        p.write_text("not a branch file\n")
    elif damage == "a folder":
        p.mkdir()
    with pytest.raises(ParameterError) as err:
        load_branches(p)
    assert str(p) in one_line(err.value)


def test_undamaged_branch_files_load(made):
    """The files of ``cfdyn continue --out`` and of a tree with a switched branch load, each
    branch consistent (lengths, special points after existing points, the origin a special
    point of the parent); special points of files before 'after', 'smooth' and 'slope'
    get their defaults."""
    root = load_branches(made["branch"])
    assert len(root) == len(root.states) == len(root.multipliers) == len(root.regime) > 3
    assert all(-1 <= s.after < len(root) for s in root.special)
    tree = load_branches(made["tree"]).tree()
    assert [p for p, _ in tree] == [-1, 0]
    parent, child = tree[0][1], tree[1][1]
    assert child.origin is parent.special[1] and child.period == 2
    json.dumps(parent.as_dict(), default=str)


def test_branch_file_before_after_smooth_slope_loads(made, tmp_path):
    def older(f):
        for name in ("after", "smooth", "slope"):
            del f[f"branches/0/special/{name}"]

    p = damaged(made, tmp_path, "branch", older)
    sp = load_branches(p).special
    assert sp and all(s.after == -1 and s.smooth and s.slope == 0.0 for s in sp)


# ----------------------------------------------------------------------------- records
RECORD_DAMAGES = {
    "states deleted": (delete("states"), "states"),
    "tau shorter": (replace("tau", lambda a: a[:-2]), "tau"),
    "delta_over_b as text": (replace("delta_over_b", lambda a: np.full(a.shape, b"x")),
                             "delta_over_b"),
    "params not JSON": (set_attr("params", "{zeta: 0.1"), "params"),
}


@pytest.mark.parametrize("damage", list(RECORD_DAMAGES))
def test_read_record_refuses_damaged_files(made, tmp_path, damage):
    fn, part = RECORD_DAMAGES[damage]
    p = damaged(made, tmp_path, "record", fn)
    before = digest(p)
    with pytest.raises(ParameterError) as err:
        read_record(p)
    line = one_line(err.value)
    assert str(p) in line and part in line, line
    assert digest(p) == before


def test_read_record_of_an_undamaged_and_a_foreign_file(made, tmp_path):
    rec = read_record(made["record"])
    assert rec["states"].shape[0] == rec["tau"].size and rec["attrs"]["model"] == "sdof"
    text = tmp_path / "r.h5"
    text.write_text("no record\n")
    for p in (text, tmp_path / "missing.h5"):
        with pytest.raises(ParameterError) as err:
            read_record(p)
        assert str(p) in one_line(err.value)
