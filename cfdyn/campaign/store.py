"""Campaign storage: one HDF5 file per campaign, a write-ahead journal beside it, and a lock.

Why a journal: HDF5 is not crash-safe while it is being modified, and compressed chunks move
when rewritten.  So the runner, the single writer, appends each finished point to
``FILE.h5.journal`` (length-prefixed, CRC-checked records; a torn last record is ignored), and
rewrites ``FILE.h5`` from the journal at checkpoints by writing a temporary file and renaming
it into place (atomic).  Whatever moment a run is killed, even by SIGKILL, ``FILE.h5`` is a
complete file that opens, and the journal holds every point finished since; readers merge the
two, ``campaign resume`` continues from both.  When a campaign completes, the journal is folded
into the file and removed.  ``FILE.h5.lock`` (an OS file lock, released when the process dies)
refuses a second writer.

HDF5 layout::

    /                     attrs: spec (TOML text), model, name, cfdyn_version, git_commit,
                                 library versions, command_line, created_utc, checkpoint_utc
    /axes/<name>          sweep values (dimension scales); /axes/branch (branch numbers)
    /branches/direction   (n_branch,) "up" | "down" | "ic"; /branches/ic, /branches/index2
    /points/status        (n_branch, n1) int8: 0 pending, 1 done, 2 failed
    /points/reason        (n_branch, n1) failure reason (string)
    /points/label         (n_branch, n1) motion type (string)
    /points/period, regime, min_delta, max_delta, fraction_back, fraction_separated,
            lyapunov, zero_one_K, rpm, n_sections                     (n_branch, n1)
    /points/sections      (n_branch, n1, max_sections) float64, NaN-padded
    /points/final_state   (n_branch, n1, n_states) the state each point ended in (continuation)

``n1`` is the length of axis 1; with two axes each branch belongs to one value of axis 2
(``/branches/index2``).  Per-point datasets are chunked and gzip-compressed.
"""

from __future__ import annotations

import fcntl
import os
import pickle
import struct
import zlib
from pathlib import Path

import h5py
import numpy as np

from ..errors import CfdynError
from ..provenance import provenance
from .point import LABEL_LEN, STATUS_DONE, STATUS_PENDING

MAGIC = b"CFDJ"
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


class CampaignLocked(CfdynError):
    """Another process is writing this campaign."""


def journal_path(path: Path) -> Path:
    return path.with_name(path.name + ".journal")


def lock_path(path: Path) -> Path:
    return path.with_name(path.name + ".lock")


class WriterLock:
    """Exclusive, non-blocking OS lock on ``FILE.h5.lock`` for the lifetime of a run."""

    def __init__(self, path: Path):
        self.path = lock_path(Path(path))
        self.fd = None

    def __enter__(self):
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(self.fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(self.fd)
            self.fd = None
            raise CampaignLocked(
                f"campaign file '{self.path.with_suffix('')}' is being written by another run "
                "(its lock is held); wait for it to finish or stop it first"
            ) from None
        return self

    def __exit__(self, *exc):
        if self.fd is not None:
            fcntl.flock(self.fd, fcntl.LOCK_UN)
            os.close(self.fd)
            self.fd = None


# ------------------------------------------------------------------ journal
def append_journal(path: Path, result: dict) -> None:
    """Append one point's result and fsync: after this returns, the point is safe."""
    payload = pickle.dumps(result, protocol=pickle.HIGHEST_PROTOCOL)
    rec = MAGIC + struct.pack("<QI", len(payload), zlib.crc32(payload)) + payload
    with open(journal_path(path), "ab") as f:
        f.write(rec)
        f.flush()
        os.fsync(f.fileno())


def read_journal(path: Path) -> list[dict]:
    """Every complete record of the journal (a torn or corrupt tail is ignored)."""
    jp = journal_path(path)
    if not jp.exists():
        return []
    data = jp.read_bytes()
    out, pos, head = [], 0, len(MAGIC) + 12
    while pos + head <= len(data):
        if data[pos:pos + 4] != MAGIC:
            break
        length, crc = struct.unpack("<QI", data[pos + 4:pos + head])
        payload = data[pos + head:pos + head + length]
        if len(payload) < length or zlib.crc32(payload) != crc:
            break
        out.append(pickle.loads(payload))
        pos += head + length
    return out


# ------------------------------------------------------------------ in-memory state
class CampaignData:
    """All arrays of a campaign in memory: what the HDF5 file holds."""

    def __init__(self, spec_text: str, spec, branches: list[dict], n_states: int,
                 attrs: dict | None = None):
        self.spec_text = spec_text
        self.spec = spec
        self.branches = branches
        nb, n1 = len(branches), spec.axes[0].size
        self.status = np.zeros((nb, n1), np.int8)
        self.reason = np.full((nb, n1), "", dtype=object)
        self.label = np.full((nb, n1), "", dtype=object)
        self.scalars = {k: np.full((nb, n1), fill, dtype=dt) for k, (dt, fill) in
                        SCALARS.items()}
        self.n_sections = np.zeros((nb, n1), np.int32)
        self.sections = np.full((nb, n1, spec.max_sections), np.nan)
        self.final_state = np.full((nb, n1, n_states), np.nan)
        self.attrs = dict(attrs or {})

    def apply(self, r: dict) -> None:
        b, i = r["branch"], r["index"]
        self.status[b, i] = r["status"]
        self.reason[b, i] = r.get("reason", "")
        if r["status"] == STATUS_DONE:
            self.label[b, i] = r["label"]
            for k in SCALARS:
                if k in r:
                    self.scalars[k][b, i] = r[k]
            sec = r["sections"]
            self.n_sections[b, i] = sec.size
            self.sections[b, i, :sec.size] = sec
        fs = r.get("final_state")
        if fs is not None:
            self.final_state[b, i, :fs.size] = fs

    @property
    def done(self) -> int:
        return int(np.sum(self.status != STATUS_PENDING))

    @property
    def total(self) -> int:
        return int(self.status.size)


def write_campaign(path: Path, data: CampaignData) -> None:
    """Write ``data`` to ``path`` atomically (temporary file, fsync, rename)."""
    path = Path(path)
    tmp = path.with_name(path.name + f".tmp{os.getpid()}")
    spec = data.spec
    comp = {"compression": "gzip", "compression_opts": 4, "shuffle": True}
    try:
        with h5py.File(tmp, "w") as f:
            a = f.attrs
            a["spec"] = data.spec_text
            a["model"] = spec.model
            a["name"] = spec.name
            for k, v in data.attrs.items():
                a[k] = v
            a["checkpoint_utc"] = provenance()["created_utc"]
            ax = f.create_group("axes")
            for axis in spec.axes:
                ds = ax.create_dataset(axis.name, data=np.asarray(axis.values))
                ds.make_scale(axis.name)
            bs = ax.create_dataset("branch", data=np.arange(len(data.branches)))
            bs.make_scale("branch")
            g = f.create_group("branches")
            g.create_dataset("direction", data=np.array(
                [b["direction"] for b in data.branches], dtype=h5py.string_dtype()))
            g.create_dataset("ic", data=np.array([b["ic"] for b in data.branches]))
            g.create_dataset("index2", data=np.array([b["index2"] for b in data.branches]))
            p = f.create_group("points")
            n1 = data.status.shape[1]
            chunk = (1, min(n1, 1024))

            def put(name, arr, dtype=None):
                ds = p.create_dataset(name, data=arr, dtype=dtype, chunks=chunk + arr.shape[2:],
                                      **comp)
                ds.dims[0].attach_scale(bs)
                ds.dims[1].attach_scale(ax[spec.axes[0].name])
                return ds

            put("status", data.status)
            strdt = h5py.string_dtype()
            put("reason", data.reason.astype(str).astype(object), strdt)
            put("label", data.label.astype(str).astype(object), strdt)
            for k, arr in data.scalars.items():
                put(k, arr)
            put("n_sections", data.n_sections)
            put("sections", data.sections)
            put("final_state", data.final_state)
            p["label"].attrs["max_length"] = LABEL_LEN
        with open(tmp, "rb") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def read_campaign_file(path: Path):
    """``(spec_text, branches, arrays, attrs)`` from the HDF5 file alone."""
    with h5py.File(path, "r") as f:
        attrs = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in f.attrs.items()}
        g = f["branches"]
        branches = [
            {"direction": d.decode() if isinstance(d, bytes) else str(d), "ic": int(ic),
             "index2": int(i2)}
            for d, ic, i2 in zip(g["direction"][()], g["ic"][()], g["index2"][()], strict=True)
        ]
        p = f["points"]
        arrays = {k: p[k][()] for k in p}
    for k in ("reason", "label"):
        arrays[k] = np.vectorize(lambda x: x.decode() if isinstance(x, bytes) else str(x),
                                 otypes=[object])(arrays[k])
    return attrs["spec"], branches, arrays, attrs
