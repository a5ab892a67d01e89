"""Campaign storage: the HDF5 layout, checkpoints, the runner's state and the readers.

The write-ahead journal is ``journal.py``, the writer's lock ``lock.py``.

Why a journal: HDF5 is not crash-safe while it is being modified, and compressed chunks move
when rewritten.  So the runner, the single writer, appends each finished point to
``FILE.h5.journal`` (length-prefixed, CRC-checked records; a torn last record is ignored), and
at checkpoints folds the journal's points into ``FILE.h5`` by building a new file beside it
(untouched chunks copied as stored, chunks with new points rewritten) and renaming it into
place (atomic); then the journal is emptied.  Whatever moment a run is killed, even by SIGKILL,
``FILE.h5`` is a complete file that opens, and the journal holds every point finished since
(a kill between the rename and the emptying leaves points in both, which is harmless: they
are the same results); readers merge the two, ``campaign resume`` continues from both.  When a
campaign completes, the journal is removed.  ``FILE.h5.lock`` (an OS file lock, released when
the process dies) refuses a second writer.  The runner holds one status byte per point and
the results since the last checkpoint, never the campaign's arrays (``CampaignState``).

HDF5 layout::

    /                     attrs: spec (TOML text), model, name, cfdyn_version, git_commit,
                                 library versions, command_line, created_utc, checkpoint_utc
    /axes/<name>          sweep values (dimension scales); /axes/branch (branch numbers)
    /branches/direction   (n_branch,) "up" | "down" | "ic"; /branches/ic, /branches/index2
    /points/status        (n_branch, n1) int8: 0 pending, 1 done, 2 failed
    /points/reason        (n_branch, n1) failure reason (UTF-8, at most 200 bytes)
    /points/label         (n_branch, n1) motion type (UTF-8, at most 24 bytes)
    /points/period, regime, min_delta, max_delta, fraction_back, fraction_separated,
            lyapunov, zero_one_K, rpm, n_sections                     (n_branch, n1)
    /points/sections      (n_branch, n1, max_sections) float64, NaN-padded
    /points/final_state   (n_branch, n1, n_states) the state each point ended in (continuation)

``n1`` is the length of axis 1; with two axes each branch belongs to one value of axis 2
(``/branches/index2``).  Per-point datasets are chunked (one branch, up to 256 points) and
gzip-compressed; chunks of points not yet computed are not allocated.
"""

from __future__ import annotations

import os
from pathlib import Path

import h5py
import numpy as np

from ..provenance import provenance
from .journal import reset_journal
from .point import LABEL_LEN, STATUS_DONE, STATUS_PENDING

SCALARS = {
    "period": (np.int16, -1),
    "regime": (np.int8, -1),
    "min_delta": (np.float64, np.nan),
    "max_delta": (np.float64, np.nan),
    "fraction_back": (np.float64, np.nan),
    "fraction_separated": (np.float64, np.nan),
    "lyapunov": (np.float64, np.nan),
    "zero_one_K": (np.float64, np.nan),
    "rpm": (np.float64, np.nan),
    "limit_up": (np.float64, np.nan),
    "limit_down": (np.float64, np.nan),
    "limit_rpm_up": (np.float64, np.nan),
    "limit_rpm_down": (np.float64, np.nan),
    "separation_up": (np.float64, np.nan),
    "separation_down": (np.float64, np.nan),
    "separation_rpm_up": (np.float64, np.nan),
}


# ------------------------------------------------------------------ per-point fields
REASON_LEN = 200


def _text(value: str, size: int) -> bytes:
    """UTF-8 bytes of at most ``size`` (cut on a character boundary)."""
    return value.encode()[:size].decode(errors="ignore").encode()


def point_fields(spec, n_states: int) -> dict:
    """Per-point datasets: name -> (dtype, fill value, trailing shape)."""
    fields = {"status": (np.int8, STATUS_PENDING, ()),
              "reason": (f"S{REASON_LEN}", b"", ()),
              "label": (f"S{LABEL_LEN}", b"", ())}
    fields.update({k: (dt, fill, ()) for k, (dt, fill) in SCALARS.items()})
    fields["n_sections"] = (np.int32, 0, ())
    fields["sections"] = (np.float64, np.nan, (spec.max_sections,))
    fields["final_state"] = (np.float64, np.nan, (n_states,))
    return fields


def point_values(r: dict) -> dict:
    """The values one finished, failed or reset (pending again: a segment recomputed) point
    writes, by dataset.  A point that is not done gets the fill values everywhere, so nothing
    of an earlier result of the same point survives; a finished point's keys that it does not
    have (the limit fields of an orbit point) stay as they are."""
    out = {"status": r["status"], "reason": _text(r.get("reason", ""), REASON_LEN)}
    if r["status"] == STATUS_DONE:
        out["label"] = _text(r["label"], LABEL_LEN)
        out.update({k: r[k] for k in SCALARS if k in r})
        out["n_sections"] = r["sections"].size
        out["sections"] = r["sections"]
    else:
        out["label"] = b""
        out.update({k: fill for k, (_, fill) in SCALARS.items()})
        out["n_sections"] = 0
        out["sections"] = np.empty(0)
    fs = r.get("final_state")
    out["final_state"] = np.empty(0) if fs is None else fs
    return out


def _put(arr: np.ndarray, idx: tuple, value) -> None:
    """``arr[idx] = value``; a vector fills the leading part of its padded row and NaN the
    rest (a shorter result leaves nothing of a longer earlier one)."""
    if np.ndim(value) == 1:
        arr[(*idx, slice(0, len(value)))] = value
        arr[(*idx, slice(len(value), None))] = np.nan
    else:
        arr[idx] = value


def _took_seam(holder, r: dict) -> bool:
    """A journal record of a seam check (``seams.py``) taken into ``holder.attrs["seams"]``
    (a runner's state or a reader's data); False for a point's record."""
    if r.get("kind") != "seam":
        return False
    from .seams import seam_log

    holder.attrs["seams"] = seam_log(holder.attrs.get("seams"), holder.spec, holder.branches,
                                     check=r)
    return True


# ------------------------------------------------------------------ the runner's state
class CampaignState:
    """What a run keeps in memory: the header, one status byte per point, the final state of
    the last finished point of each branch (for continuation), and the results finished since
    the last checkpoint (they are in the journal too).  Nothing else grows with the number of
    points, so a 100,000-point campaign runs in the memory of a 100-point one."""

    def __init__(self, spec_text: str, spec, branches: list[dict], n_states: int,
                 attrs: dict | None = None):
        self.spec_text = spec_text
        self.spec = spec
        self.branches = branches
        self.n_states = n_states
        self.attrs = dict(attrs or {})
        self.status = np.zeros((len(branches), spec.axes[0].size), np.int8)
        self.tail: dict[int, tuple[int, np.ndarray | None]] = {}
        self.pending: list[dict] = []
        self._latest: dict[tuple[int, int], dict] = {}  # of pending, the last one per point

    def apply(self, r: dict) -> None:
        """Take in one finished point (not yet in the file: it goes with the next checkpoint),
        or one seam check (``seams.py``: into the ``seams`` attribute, written with it)."""
        if _took_seam(self, r):
            return
        b, i = r["branch"], r["index"]
        self.status[b, i] = r["status"]
        self.tail[b] = (i, r.get("final_state"))
        self.pending.append(r)
        self._latest[(b, i)] = r

    def checkpointed(self) -> None:
        """The pending results are in the file now: let them go."""
        self.pending = []
        self._latest = {}

    def final_state(self, path: Path, b: int, i: int) -> np.ndarray | None:
        """The state point ``(b, i)`` ended in: from memory if it is the branch's last finished
        point, else from the file (once per branch, when a run resumes)."""
        if b in self.tail and self.tail[b][0] == i:
            fs = self.tail[b][1]
            return None if fs is None else np.asarray(fs, dtype=float).copy()
        r = self._latest.get((b, i))  # a branch in segments has several last points
        if r is not None:
            fs = r.get("final_state")
            return None if fs is None else np.asarray(fs, dtype=float).copy()
        with h5py.File(path, "r") as f:
            fs = f["points/final_state"][b, i]
        fs = fs[np.isfinite(fs)]
        return fs if fs.size else None

    def point_result(self, path: Path, b: int, i: int) -> dict:
        """What the seam check compares of point ``(b, i)``: status, label, period, regime,
        extent of delta/b and sections, from memory or from the file."""
        r = self._latest.get((b, i))
        if r is not None:
            return r
        with h5py.File(path, "r") as f:
            p = f["points"]
            n = int(p["n_sections"][b, i])
            label = p["label"][b, i]
            return {"status": int(p["status"][b, i]),
                    "label": label.decode() if isinstance(label, bytes) else str(label),
                    **{k: p[k][b, i].item() for k in ("period", "regime", "min_delta",
                                                      "max_delta")},
                    "sections": p["sections"][b, i, :n]}

    @property
    def done(self) -> int:
        return int(np.count_nonzero(self.status != STATUS_PENDING))

    @property
    def total(self) -> int:
        return int(self.status.size)


# ------------------------------------------------------------------ the file
COMPRESSION = {"compression": "gzip", "compression_opts": 4, "shuffle": True}
CHUNK_POINTS = 256  # points of one branch per chunk


def spec_digest(spec_text: str) -> str:
    """The SHA-256 of a stored spec: an edited or damaged spec no longer matches it."""
    import hashlib

    return hashlib.sha256(spec_text.encode()).hexdigest()


def _layout(f: h5py.File, state: CampaignState) -> None:
    """Attributes, axes, branches and empty (fill-valued, unallocated) per-point datasets."""
    spec = state.spec
    a = f.attrs
    a["spec"] = state.spec_text
    a["spec_sha256"] = spec_digest(state.spec_text)
    a["model"] = spec.model
    a["name"] = spec.name
    for k, v in state.attrs.items():
        if k != "spec_sha256":
            a[k] = v
    a["checkpoint_utc"] = provenance()["created_utc"]
    ax = f.create_group("axes")
    for axis in spec.axes:
        ds = ax.create_dataset(axis.name, data=np.asarray(axis.values))
        ds.make_scale(axis.name)
    bs = ax.create_dataset("branch", data=np.arange(len(state.branches)))
    bs.make_scale("branch")
    g = f.create_group("branches")
    g.create_dataset("direction", data=np.array(
        [b["direction"] for b in state.branches], dtype=h5py.string_dtype()))
    g.create_dataset("ic", data=np.array([b["ic"] for b in state.branches]))
    g.create_dataset("index2", data=np.array([b["index2"] for b in state.branches]))
    p = f.create_group("points")
    nb, n1 = state.status.shape
    for name, (dtype, fill, extra) in point_fields(spec, state.n_states).items():
        ds = p.create_dataset(name, shape=(nb, n1, *extra), dtype=dtype, fillvalue=fill,
                              chunks=(1, min(n1, CHUNK_POINTS), *extra), **COMPRESSION)
        ds.dims[0].attach_scale(bs)
        ds.dims[1].attach_scale(ax[spec.axes[0].name])
    p["label"].attrs["max_length"] = LABEL_LEN



def _replace_atomically(path: Path, fill) -> None:
    """Write a new file with ``fill(f)``, fsync it, rename it over ``path``."""
    tmp = path.with_name(path.name + f".tmp{os.getpid()}")
    try:
        with h5py.File(tmp, "w", rdcc_nbytes=0) as f:
            fill(f)
        with open(tmp, "rb") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def create_campaign_file(path: Path, state: CampaignState) -> None:
    """A new campaign file with every point pending (written atomically)."""
    _replace_atomically(Path(path), lambda f: _layout(f, state))


def checkpoint(path: Path, state: CampaignState) -> None:
    """Fold the results finished since the last checkpoint into ``path``, streaming.

    The new file is built beside the old one: chunks without a new point are copied as they
    are stored (compressed bytes, no decoding), each chunk with new points is read, updated and
    written; then the new file replaces the old one atomically and the journal is emptied.
    Memory: one chunk at a time, whatever the size of the campaign.
    """
    path = Path(path)
    fields = point_fields(state.spec, state.n_states)
    n1 = state.status.shape[1]
    width = min(n1, CHUNK_POINTS)
    # chunk (branch, first point) -> [(point, values by dataset)]
    touched: dict[tuple[int, int], list[tuple[int, dict]]] = {}
    for r in state.pending:
        touched.setdefault((r["branch"], r["index"] // width * width), []).append(
            (r["index"], point_values(r)))

    def fill(dst):
        _layout(dst, state)
        with h5py.File(path, "r", rdcc_nbytes=0) as src:
            for name in fields:
                s_ds, d_ds = src["points"][name], dst["points"][name]
                sid, did = s_ds.id, d_ds.id
                for k in range(sid.get_num_chunks()):
                    offset = sid.get_chunk_info(k).chunk_offset
                    if (offset[0], offset[1]) in touched:
                        continue
                    mask, raw = sid.read_direct_chunk(offset)
                    did.write_direct_chunk(offset, raw, mask)
                for (b, i0), points in touched.items():
                    sel = (b, slice(i0, min(i0 + width, n1)))
                    block = s_ds[sel]
                    for i, values in points:
                        if name in values:
                            _put(block, (i - i0,), values[name])
                    d_ds[sel] = block

    _replace_atomically(path, fill)
    reset_journal(path)
    state.checkpointed()


# ------------------------------------------------------------------ readers
class CampaignData:
    """All arrays of a campaign in memory (readers: figures, summaries), with the journal of an
    unfinished run applied."""

    def __init__(self, spec_text: str, spec, branches: list[dict], arrays: dict, attrs: dict):
        self.spec_text = spec_text
        self.spec = spec
        self.branches = branches
        self.arrays = arrays
        self.attrs = attrs

    def apply(self, r: dict) -> None:
        if _took_seam(self, r):
            return
        b, i = r["branch"], r["index"]
        for name, v in point_values(r).items():
            if name in ("reason", "label"):
                v = v.decode()
            _put(self.arrays[name], (b, i), v)


def read_header(f: h5py.File) -> tuple[dict, list[dict]]:
    """The root attributes and the branch table of an open campaign file."""
    attrs = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in f.attrs.items()}
    g = f["branches"]
    branches = [
        {"direction": d.decode() if isinstance(d, bytes) else str(d), "ic": int(ic),
         "index2": int(i2)}
        for d, ic, i2 in zip(g["direction"][()], g["ic"][()], g["index2"][()], strict=True)
    ]
    return attrs, branches


def read_point_arrays(f: h5py.File) -> dict:
    """Every per-point dataset of an open campaign file, strings decoded."""
    p = f["points"]
    arrays = {k: p[k][()] for k in p}
    for k in ("reason", "label"):  # fixed-length bytes (variable-length in files before 0.2)
        arrays[k] = np.array([x.decode(errors="ignore") if isinstance(x, bytes) else str(x)
                              for x in arrays[k].ravel()], dtype=object).reshape(arrays[k].shape)
    return arrays
