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

    /                     attrs: Conventions (CF), title, spec (TOML text), model, name,
                                 cfdyn_version, git_commit, library versions, command_line,
                                 created_utc, checkpoint_utc
    /<axis name>, /branch, /section, /state_variable
                          the dimensions (netCDF-4 dimension scales, ``cfdyn.io.netcdf``):
                          sweep values, branch numbers, section index, state names; each
                          hard-linked into the groups below that use it
    /axes/<name>          sweep values; /axes/branch (branch numbers) (links to the above)
    /branches/direction   (n_branch,) "up" | "down" | "ic"; /branches/ic, /branches/index2
    /points/status        (n_branch, n1) int8: 0 pending, 1 done, 2 failed
    /points/reason        (n_branch, n1) failure reason (UTF-8, at most 200 bytes)
    /points/label         (n_branch, n1) motion type (UTF-8, at most 24 bytes)
    /points/period, regime, min_delta, max_delta, fraction_back, fraction_separated,
            lyapunov, zero_one_K, rpm, n_sections                     (n_branch, n1)
    /points/sections      (n_branch, n1, max_sections) float64, NaN-padded
    /points/final_state   (n_branch, n1, n_states) the state each point ended in (continuation)

Every dataset carries CF ``long_name`` and ``units`` (``fields.py``), ``status`` and ``regime``
their ``flag_values``/``flag_meanings``, so ``xr.open_datatree(path, engine="h5netcdf")`` and
``xr.open_dataset(path, group="points", engine="h5netcdf")`` read a campaign as it is (files
written before December 2026 lack the labels; ``Campaign.to_xarray`` reads those too).

``n1`` is the length of axis 1; with two axes each branch belongs to one value of axis 2
(``/branches/index2``).  Per-point datasets are chunked (one branch, up to 256 points) and
gzip-compressed; chunks of points not yet computed are not allocated.

Every reader (``open_campaign``, ``campaign status|show|resume``, a resumed run) checks a file
against its own stored spec before it uses any of it (``check_campaign_file``): a damaged file
is refused with one ``ParameterError`` line naming the file and the part, and is not modified.
Files of the layout before 0.2 (variable-length strings; orbit campaigns without the limit
datasets) are still read, never continued.
"""

from __future__ import annotations

import json
from pathlib import Path

import h5py
import numpy as np

from ..errors import ParameterError
from ..io import netcdf
from ..io.atomic import replace_atomically
from ..provenance import provenance
from ..quantities import SUMMARY_FIELDS
from .journal import reset_journal
from .point import LABEL_LEN, STATUS_DONE, STATUS_FAILED, STATUS_PENDING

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
    "limit_uncertainty_up": (np.float64, np.nan),
    "limit_uncertainty_down": (np.float64, np.nan),
    "separation_uncertainty_up": (np.float64, np.nan),
    "separation_uncertainty_down": (np.float64, np.nan),
    "transient_periods": (np.int32, -1),
    "settled": (np.int8, -1),
}
SCALARS.update({k: (np.float64, np.nan) for k in SUMMARY_FIELDS})
# written since the limits' uncertainties (issue 23), the physical quantities (issue 25) and
# the settled transient (issue 27): files before them read as the fill value, and a resumed
# one gains them
LATER_FIELDS = ("limit_uncertainty_up", "limit_uncertainty_down",
                "separation_uncertainty_up", "separation_uncertainty_down", *SUMMARY_FIELDS,
                "transient_periods", "settled")
SPECTRUM_PREFIX = "spectrum_"  # the per-point spectra (``physical.py``), one dataset each


def is_later(name: str) -> bool:
    """Whether a per-point dataset may be missing from a file written before it existed."""
    return name in LATER_FIELDS or name.startswith(SPECTRUM_PREFIX)


def spectrum_fields(spec) -> dict:
    """The per-point spectrum datasets of a campaign of ``spec``: name -> bins."""
    from .spec import spectrum_bins, spectrum_observables

    names = spectrum_observables(spec)
    if not names:
        return {}
    bins, _ = spectrum_bins(spec)
    return {f"{SPECTRUM_PREFIX}{n}": bins for n in names}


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
    fields.update({k: (np.float32, np.nan, (bins,)) for k, bins in spectrum_fields(spec).items()})
    return fields


def point_values(r: dict, spectra=()) -> dict:
    """The values one finished, failed or reset (pending again: a segment recomputed) point
    writes, by dataset (``spectra``: the campaign's spectrum datasets).  A point that is not
    done gets the fill values everywhere, so nothing of an earlier result of the same point
    survives; a finished point's keys that it does not have (the limit fields of an orbit
    point) stay as they are."""
    out = {"status": r["status"], "reason": _text(r.get("reason", ""), REASON_LEN)}
    if r["status"] == STATUS_DONE:
        out["label"] = _text(r["label"], LABEL_LEN)
        out.update({k: r[k] for k in SCALARS if k in r})
        out["n_sections"] = r["sections"].size
        out["sections"] = r["sections"]
        out.update({k: r[k] for k in spectra if k in r})
    else:
        out["label"] = b""
        out.update({k: fill for k, (_, fill) in SCALARS.items()})
        out["n_sections"] = 0
        out["sections"] = np.empty(0)
        out.update({k: np.nan for k in spectra})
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
    """Attributes, dimensions, branches and empty (fill-valued, unallocated) per-point
    datasets, labelled as netCDF-4 with CF attributes (``cfdyn.io.netcdf``,
    ``fields.py``): each dimension's coordinate is written once at the root and hard-linked
    into ``/axes`` (where readers find the sweep values), ``/branches`` and ``/points``."""
    from ..models import get_model
    from ..params import parameter_label as axis_label
    from .fields import BRANCH, BRANCH_TABLE, ORDER, SECTION, point_label

    spec = state.spec
    a = f.attrs
    a["Conventions"] = netcdf.CONVENTIONS
    a["title"] = spec.name
    a["spec"] = state.spec_text
    a["spec_sha256"] = spec_digest(state.spec_text)
    a["model"] = spec.model
    a["name"] = spec.name
    for k, v in state.attrs.items():
        if k != "spec_sha256":
            a[k] = v
    a["checkpoint_utc"] = provenance()["created_utc"]
    scales = {axis.name: netcdf.dimension(f, axis.name, np.asarray(axis.values),
                                          *axis_label(spec.model, axis.name))
              for axis in spec.axes}
    bs = netcdf.dimension(f, "branch", np.arange(len(state.branches)), BRANCH)
    section = netcdf.dimension(f, "section", np.arange(spec.max_sections), SECTION)
    states = netcdf.dimension(f, "state_variable", netcdf.state_labels(
        get_model(spec.model).state_names, state.n_states), netcdf.STATE_VARIABLE)
    spectra = spectrum_fields(spec)
    order = None
    if spectra:
        from .spec import spectrum_bins

        bins, step = spectrum_bins(spec)
        order = netcdf.dimension(f, "order", np.arange(bins) * step, ORDER)
    netcdf.link(f.create_group("axes"), *scales.values(), bs)
    g = f.create_group("branches")
    table = {"direction": np.array([b["direction"] for b in state.branches],
                                   dtype=h5py.string_dtype()),
             "ic": np.array([b["ic"] for b in state.branches]),
             "index2": np.array([b["index2"] for b in state.branches])}
    for name, values in table.items():
        ds = g.create_dataset(name, data=values)
        netcdf.describe(ds, BRANCH_TABLE[name])
        netcdf.attach(ds, bs)
    netcdf.link(g, bs)
    p = f.create_group("points")
    nb, n1 = state.status.shape
    x1 = scales[spec.axes[0].name]
    trailing = {"sections": section, "final_state": states, **{k: order for k in spectra}}
    for name, (dtype, fill, extra) in point_fields(spec, state.n_states).items():
        ds = p.create_dataset(name, shape=(nb, n1, *extra), dtype=dtype, fillvalue=fill,
                              chunks=(1, min(n1, CHUNK_POINTS), *extra), **COMPRESSION)
        netcdf.attach(ds, bs, x1, *((trailing[name],) if extra else ()))
        long_name, units, more = point_label(name, spec)
        netcdf.describe(ds, long_name, units, coordinates="direction ic index2", **more,
                        **(netcdf.TEXT if np.dtype(dtype).kind == "S" else {}))
    p["label"].attrs["max_length"] = LABEL_LEN
    netcdf.link(p, bs, x1, section, states, *(g[k] for k in table),
                *((order,) if order is not None else ()))


def create_campaign_file(path: Path, state: CampaignState) -> None:
    """A new campaign file with every point pending (written atomically)."""
    replace_atomically(path, lambda f: _layout(f, state), rdcc_nbytes=0)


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
    spectra = tuple(spectrum_fields(state.spec))
    for r in state.pending:
        touched.setdefault((r["branch"], r["index"] // width * width), []).append(
            (r["index"], point_values(r, spectra)))

    def fill(dst):
        _layout(dst, state)
        with h5py.File(path, "r", rdcc_nbytes=0) as src:
            for name in fields:
                if name not in src["points"]:  # a field of a later version: filled here
                    d_ds = dst["points"][name]
                    for (b, i0), points in touched.items():
                        sel = (b, slice(i0, min(i0 + width, n1)))
                        block = d_ds[sel]
                        for i, values in points:
                            if name in values:
                                _put(block, (i - i0,), values[name])
                        d_ds[sel] = block
                    continue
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

    replace_atomically(path, fill, rdcc_nbytes=0)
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
        self._spectra = tuple(spectrum_fields(spec))

    def apply(self, r: dict) -> None:
        if _took_seam(self, r):
            return
        b, i = r["branch"], r["index"]
        for name, v in point_values(r, self._spectra).items():
            if name not in self.arrays:  # a spectrum a file before them does not hold
                continue
            if name in ("reason", "label"):
                v = v.decode()
            _put(self.arrays[name], (b, i), v)


def read_header(f: h5py.File) -> tuple[dict, list[dict]]:
    """The root attributes and the branch table of an open campaign file (a damaged branch
    table refused in one line, ``read_branch_table``)."""
    attrs = {k: (v.decode(errors="replace") if isinstance(v, bytes) else v)
             for k, v in f.attrs.items()}
    return attrs, read_branch_table(f)


def read_point_arrays(f: h5py.File) -> dict:
    """Every per-point dataset of an open campaign file, strings decoded (the datasets of the
    layout only: ``check_campaign_file`` has checked them; anything else is not read)."""
    p = f["points"]
    arrays = {k: p[k][()] for k in POINT_DATASETS if k in p}
    arrays.update({k: p[k][()] for k in p if k.startswith(SPECTRUM_PREFIX)})
    for k in LATER_FIELDS:  # a file written before them
        if k not in arrays:
            arrays[k] = np.full(p["status"].shape, SCALARS[k][1])
    for k in ("reason", "label"):  # fixed-length bytes (variable-length in files before 0.2)
        arrays[k] = np.array([x.decode(errors="ignore") if isinstance(x, bytes) else str(x)
                              for x in arrays[k].ravel()], dtype=object).reshape(arrays[k].shape)
    return arrays


# ------------------------------------------------------------------ checks of a stored file
STATUS_NAMES = {STATUS_PENDING: "pending", STATUS_DONE: "done", STATUS_FAILED: "failed"}
LIMIT_FIELDS = tuple(k for k in SCALARS if k.startswith(("limit_", "separation_")))
POINT_DATASETS = ("status", "reason", "label", *SCALARS, "n_sections", "sections",
                  "final_state")
_INT_FIELDS = ("status", "period", "regime", "n_sections", "transient_periods", "settled")
_TEXT_FIELDS = ("reason", "label")


def _refuse(f: h5py.File, part: str, what: str) -> ParameterError:
    """The one-line error (to raise) of a damaged ``part`` ("dataset 'points/status'",
    "attribute 'seams'") of an open campaign file."""
    return ParameterError(f"campaign file '{f.filename}' is damaged: {part} {what}; refused "
                          "(the file is left as it is)")


def _dataset(f: h5py.File, name: str, why: str = "") -> h5py.Dataset:
    """The dataset ``name`` of an open campaign file; refused when missing or not a dataset."""
    obj = f.get(name)
    if obj is None:
        raise _refuse(f, f"dataset '{name}'", "is missing" + why)
    if not isinstance(obj, h5py.Dataset):
        raise _refuse(f, f"dataset '{name}'", "is not a dataset (a group or a link)")
    return obj


def _is_text(dtype: np.dtype) -> bool:
    """Fixed-length bytes or an HDF5 variable-length string (files before 0.2)."""
    return dtype.kind == "S" or h5py.check_string_dtype(dtype) is not None


def _kind_ok(name: str, dtype: np.dtype) -> tuple[bool, str]:
    """Whether a per-point dataset's type is of the kind its readers need, and that kind."""
    if name in _TEXT_FIELDS:
        return _is_text(dtype), "text"
    if name in _INT_FIELDS:
        return dtype.kind in "iu", "an integer type"
    return dtype.kind == "f", "a floating-point type"


def is_legacy(f: h5py.File) -> bool:
    """Whether an open campaign file has the layout before 0.2 (variable-length strings): it
    is read, never continued, and an orbit campaign of it may lack the limit datasets."""
    ds = f.get("points/reason")
    return isinstance(ds, h5py.Dataset) and ds.dtype.kind != "S"


def read_branch_table(f: h5py.File) -> list[dict]:
    """The branch table of an open campaign file (``/branches``), each dataset checked: 1-D,
    of one length, direction text and ic, index2 integers."""
    cols = {}
    for name, kind in (("direction", "text"), ("ic", "integers"), ("index2", "integers")):
        ds = _dataset(f, f"branches/{name}")
        ok = _is_text(ds.dtype) if kind == "text" else ds.dtype.kind in "iu"
        if ds.ndim != 1 or not ok:
            raise _refuse(f, f"dataset 'branches/{name}'", f"has shape {ds.shape} and type "
                          f"{ds.dtype}: expected one {kind[:-1] if kind != 'text' else kind} "
                          "entry per branch")
        cols[name] = ds[()]
    if len({v.size for v in cols.values()}) > 1:
        raise _refuse(f, "group 'branches'", "has datasets of different lengths (" + ", ".join(
            f"{k} {v.size}" for k, v in cols.items()) + "): expected one entry per branch in each")
    return [{"direction": d.decode(errors="replace") if isinstance(d, bytes) else str(d),
             "ic": int(ic), "index2": int(i2)}
            for d, ic, i2 in zip(cols["direction"], cols["ic"], cols["index2"], strict=True)]


def _check_axes(f: h5py.File, spec) -> None:
    """Each axis of the spec is stored as a 1-D numeric dataset of its length."""
    for axis in spec.axes:
        ds = _dataset(f, f"axes/{axis.name}", ": every axis of the stored spec is stored")
        if ds.shape != (axis.size,) or ds.dtype.kind not in "iuf":
            raise _refuse(f, f"dataset 'axes/{axis.name}'", f"has shape {ds.shape} and type "
                          f"{ds.dtype}: expected the {axis.size} numbers of the spec's axis")


def _expected_why(name: str, spec, n_states: int) -> str:
    """What an expected per-point shape comes from, for the error line."""
    why = f"branches x points of axis '{spec.axes[0].name}'"
    if name == "sections":
        why += f" x max_sections = {spec.max_sections}"
    elif name == "final_state":
        why += f" x the {n_states} states of model '{spec.model}'"
    elif name.startswith(SPECTRUM_PREFIX):
        why += " x the spectrum's bins (spectrum_max_order x spectrum_periods x the forcing "
        why += "period in mesh periods, + 1)"
    return why


def _check_point_datasets(f: h5py.File, spec, fields: dict, nb: int, n1: int) -> None:
    """Every per-point dataset the campaign's task needs: present, of the shape its spec
    implies and of the kind of type its readers need (shapes and types from metadata only)."""
    legacy = is_legacy(f)
    n_states = fields["final_state"][2][0]
    for name, (_, _, extra) in fields.items():
        part = f"points/{name}"
        if part not in f and legacy and spec.task == "orbit" and name in LIMIT_FIELDS:
            continue  # written before limit charts existed; orbit readers never use it
        if part not in f and is_later(name):
            continue  # written before the limits' uncertainties or the quantities: read as NaN
        ds = _dataset(f, part, f": a campaign of task '{spec.task}' holds it")
        shape = (nb, n1, *extra)
        if ds.shape != shape:
            raise _refuse(f, f"dataset '{part}'", f"has shape {ds.shape}: expected {shape} "
                          f"({_expected_why(name, spec, n_states)}) for this campaign")
        ok, kind = _kind_ok(name, ds.dtype)
        if not ok:
            raise _refuse(f, f"dataset '{part}'", f"has type {ds.dtype}: expected {kind}")


def _check_status(f: h5py.File) -> np.ndarray:
    """The status array (the one dataset read whole: a byte a point), every code allowed."""
    status = f["points/status"][()]
    bad = ~np.isin(status, tuple(STATUS_NAMES))
    if bad.any():
        b, i = (int(x) for x in np.argwhere(bad)[0])
        more = int(bad.sum()) - 1
        raise _refuse(f, "dataset 'points/status'", f"holds the code {status[b, i]} at branch "
                      f"{b}, point {i}" + (f" (and {more} more points)" if more else "")
                      + ": allowed are " + ", ".join(f"{k} ({v})" for k, v in
                                                     STATUS_NAMES.items()))
    return status


def _seam_failure_ok(entry, spec, nb: int, n1: int) -> bool:
    """Whether one failed seam of the ``seams`` attribute has what its readers use."""
    names = [a.name for a in spec.axes]
    return (isinstance(entry, dict) and all(k in entry for k in ("direction", "why", *names))
            and all(isinstance(entry.get(k), int) for k in ("branch", "index"))
            and 0 <= entry["branch"] < nb and 0 <= entry["index"] < n1)


def _check_seams(f: h5py.File, spec, nb: int, n1: int) -> dict | None:
    """The ``seams`` attribute (a segmented campaign's record of its seam checks, JSON), or
    None where there is none."""
    text = f.attrs.get("seams")
    if isinstance(text, bytes):
        text = text.decode(errors="replace")
    if text is None or (isinstance(text, str) and not text):
        return None
    part = "attribute 'seams'"
    try:
        log = json.loads(text)
    except (TypeError, ValueError):
        raise _refuse(f, part, "is not JSON text") from None
    if not (isinstance(log, dict) and isinstance(log.get("settled"), bool)
            and all(isinstance(log.get(k), int) for k in ("segments", "checked"))
            and isinstance(log.get("failed"), list)
            and all(_seam_failure_ok(e, spec, nb, n1) for e in log["failed"])):
        raise _refuse(f, part, "is not a record of seam checks: expected a JSON object with "
                      "segments, settled (true or false), checked, and failed (seams with their "
                      "branch, point, direction, axis values and reason)")
    return log


def _filters(ds: h5py.Dataset) -> str:
    """The storage of a dataset in words, for the error line."""
    return (f"chunks {ds.chunks}, compression {ds.compression}, "
            f"shuffle {'on' if ds.shuffle else 'off'}")


def _check_writable(f: h5py.File, fields: dict, n1: int) -> None:
    """A campaign with work left is continued by checkpoints that copy its chunks as they are
    stored: every per-point dataset must have the type, chunks and filters cfdyn writes."""
    for name, (dtype, _, extra) in fields.items():
        if f"points/{name}" not in f and is_later(name):
            continue  # not in a file before them: the next checkpoint creates it
        ds = f[f"points/{name}"]
        part = f"dataset 'points/{name}'"
        if ds.dtype != np.dtype(dtype):
            raise _refuse(f, part, f"has type {ds.dtype}: a campaign with points left to "
                          f"compute needs {np.dtype(dtype)} (checkpoints copy it as stored)")
        chunks = (1, min(n1, CHUNK_POINTS), *extra)
        if (ds.chunks != chunks or ds.compression != COMPRESSION["compression"]
                or not ds.shuffle or ds.fletcher32 or ds.scaleoffset is not None):
            raise _refuse(f, part, f"is stored with {_filters(ds)}: a campaign with points "
                          f"left to compute needs chunks {chunks}, compression gzip, shuffle on "
                          "(checkpoints copy its chunks as stored)")


def _record_problem(r, spec, nb: int, n1: int, n_states: int) -> str | None:
    """What is wrong with one journal record for this campaign (None: nothing)."""
    if not isinstance(r, dict):
        return "is not a record of a point"
    b, i = r.get("branch"), r.get("index")
    if not all(isinstance(x, (int, np.integer)) for x in (b, i)) or not (
            0 <= b < nb and 0 <= i < n1):
        return f"refers to branch {b!r}, point {i!r}: the campaign has {nb} x {n1} points"
    if r.get("kind") == "seam":
        return None if isinstance(r.get("passed"), bool) else "is a seam check without result"
    if r.get("status") not in STATUS_NAMES:
        return f"holds the status {r.get('status')!r}: allowed are 0, 1 or 2"
    fs = r.get("final_state")
    if fs is not None and np.size(fs) > n_states:
        return f"holds a final state of {np.size(fs)} values: the model has {n_states}"
    if r["status"] == STATUS_DONE and not (
            isinstance(r.get("label"), str) and np.ndim(r.get("sections")) == 1
            and np.size(r["sections"]) <= spec.max_sections):
        return "is a finished point without its label and sections (at most max_sections)"
    return None


def _check_journal(f: h5py.File, spec, nb: int, n1: int, n_states: int) -> None:
    """Every record of the journal beside the file (``FILE.h5.journal``, the points finished
    since the last checkpoint) fits this campaign: a journal left by another campaign is
    refused before any of it is applied."""
    from .journal import journal_path, read_journal

    jp = journal_path(Path(f.filename))
    for k, r in enumerate(read_journal(Path(f.filename))):
        problem = _record_problem(r, spec, nb, n1, n_states)
        if problem:
            raise ParameterError(f"campaign file '{f.filename}': record {k} of its journal "
                                 f"'{jp}' {problem}; refused (both files are left as they are: "
                                 "remove the journal to drop the points it holds)")


def check_campaign_file(f: h5py.File, spec, branches: list[dict]) -> None:
    """Refuse (``ParameterError``, one line naming the file and the part) an open campaign
    file whose structure is not what its own stored spec says it holds: the branches and axes
    it plans, every per-point dataset of its task with the shape its branches, axes,
    ``max_sections`` and model imply and a type of the right kind, status codes 0, 1 or 2 only,
    a well-formed ``seams`` record, and, where points are left to compute (or seams to check),
    the exact types, chunks and filters that checkpoints copy; and the records of the journal
    beside it fit the campaign.  Cheap: the status array is the only dataset read; shapes and
    types come from the metadata.  Nothing is written."""
    from ..models import get_model
    from .spec import plan_branches

    nb, n1 = len(plan_branches(spec)), spec.axes[0].size
    if len(branches) != nb:
        raise _refuse(f, "group 'branches'", f"lists {len(branches)} branches: its spec plans "
                      f"{nb}")
    _check_axes(f, spec)
    fields = point_fields(spec, get_model(spec.model).n_states)
    _check_point_datasets(f, spec, fields, nb, n1)
    status = _check_status(f)
    seams = _check_seams(f, spec, nb, n1)
    unfinished = bool(np.any(status == STATUS_PENDING)) or (seams is not None and
                                                            not seams["settled"])
    if unfinished and not is_legacy(f):
        _check_writable(f, fields, n1)
    _check_journal(f, spec, nb, n1, fields["final_state"][2][0])
