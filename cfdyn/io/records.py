"""HDF5 storage of one simulated record (h5py), with parameters and provenance as attributes.

Layout of ``cfdyn simulate --out FILE.h5``::

    /                 attrs: model, omega_h, rpm (gear models), steps_per_mesh, dt,
                             mesh_per_period, stride, status, params (JSON), warnings (JSON),
                             provenance (cfdyn_version, git_commit, ..., created_utc)
    /tau              (n,)         dimensionless time
    /state_variable   (n_state,)   the states' names (the dimension of /states)
    /states           (n, n_state) dimensionless states; attr 'names'
    /delta_over_b     (n,)         delta/b
    /ddelta_over_b    (n,)         d(delta/b)/dtau
    /mesh_force       (n,)         F / (k_mm b); attr 'N_per_unit' for the gear models
"""

from __future__ import annotations

import json
from pathlib import Path

import h5py
import numpy as np

from ..errors import ParameterError
from ..params import as_dict
from ..provenance import provenance
from . import netcdf
from .atomic import replace_atomically


def write_record(path: str | Path, record, extra: dict | None = None) -> Path:
    """Write ``record`` to ``path`` atomically (a temporary file renamed into place)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    sysm = record.system

    def fill(f):
        a = f.attrs
        a["model"] = sysm.name
        a["omega_h"] = sysm.omega_h
        if sysm.rpm is not None:
            a["rpm"] = sysm.rpm
        a["steps_per_mesh"] = sysm.steps_per_mesh
        a["mesh_per_period"] = sysm.mesh_per_period
        a["dt"] = sysm.dt
        a["stride"] = record.stride
        a["status"] = record.status
        a["params"] = json.dumps(as_dict(sysm.params))
        a["warnings"] = json.dumps(sysm.warnings)
        for key, val in provenance().items():
            a[key] = val
        for key, val in (extra or {}).items():
            a[key] = json.dumps(val) if isinstance(val, (dict, list)) else val
        a["Conventions"] = netcdf.CONVENTIONS
        a["title"] = f"response of {sysm.name} at omega_h = {sysm.omega_h:g}"
        kw = {"compression": "gzip", "compression_opts": 4} if record.tau.size > 1000 else {}
        tau = f.create_dataset("tau", data=record.tau, **kw)
        tau.make_scale("tau")
        netcdf.describe(tau, netcdf.RECORD_LABELS["tau"], "1")
        names = netcdf.dimension(f, "state_variable", list(sysm.state_names),
                                 netcdf.STATE_VARIABLE)
        ds = f.create_dataset("states", data=record.states, **kw)
        ds.attrs["names"] = json.dumps(list(sysm.state_names))
        netcdf.attach(ds, tau, names)
        netcdf.describe(ds, netcdf.RECORD_LABELS["states"], "1")
        series = {"delta_over_b": record.delta, "ddelta_over_b": record.ddelta,
                  "mesh_force": record.force}
        for name, values in series.items():
            ds = f.create_dataset(name, data=values, **kw)
            netcdf.attach(ds, tau)
            netcdf.describe(ds, netcdf.RECORD_LABELS[name], "1")
        ds = f["mesh_force"]
        ds.attrs["unit"] = "k_mm b"
        if sysm.scales is not None:
            p = sysm.params
            ds.attrs["N_per_unit"] = p.k_mm * p.b

    replace_atomically(path, fill)
    return path


SERIES = ("tau", "delta_over_b", "ddelta_over_b", "mesh_force")  # (n,) each, with states


def read_record(path: str | Path) -> dict:
    """Read a record file back: arrays and decoded attributes in one dict.  A missing,
    foreign or damaged file raises ``ParameterError`` in one line naming the file and the
    part: the series of the layout present, numeric, of one length ``n``, ``states``
    ``(n, n_state)``, the ``params`` and ``warnings`` attributes JSON."""
    f = _open_record(path)
    try:
        with f:
            _check_record(f, path)
            out = {k: np.asarray(f[k]) for k in f if isinstance(f[k], h5py.Dataset)}
            attrs = {k: (v.decode(errors="replace") if isinstance(v, bytes) else v)
                     for k, v in f.attrs.items()}
    except (OSError, KeyError, TypeError) as exc:  # what the checks do not foresee
        raise ParameterError(f"record file '{path}' cannot be read: {type(exc).__name__}: "
                             f"{' '.join(str(exc).split())[:200]}") from None
    for key in ("params", "warnings"):
        if key in attrs:
            try:
                attrs[key] = json.loads(attrs[key])
            except (TypeError, ValueError):
                raise ParameterError(f"record file '{path}' is damaged: attribute '{key}' is "
                                     "not JSON text") from None
    out["attrs"] = attrs
    return out


def _open_record(path) -> h5py.File:
    """The record file opened for reading (``ParameterError``: missing, a folder, not HDF5,
    truncated)."""
    p = Path(path)
    if not p.exists():
        raise ParameterError(f"record file '{path}': no such file")
    if p.is_dir():
        raise ParameterError(f"record file '{path}' is a folder: give an HDF5 file")
    try:
        return h5py.File(p, "r")
    except OSError as exc:
        raise ParameterError(f"file '{path}' cannot be read as HDF5 (not an HDF5 file, or a "
                             f"truncated one): {' '.join(str(exc).split())[:200]}") from None


def _check_record(f: h5py.File, path) -> None:
    """The datasets of a record: ``SERIES`` 1-D and ``states`` 2-D, numeric, of one length."""

    def bad(name, what):
        return ParameterError(f"record file '{path}' is damaged: dataset '{name}' {what}")

    lengths = {}
    for name in (*SERIES, "states"):
        ds = f.get(name)
        if not isinstance(ds, h5py.Dataset):
            raise bad(name, "is missing" if ds is None else "is not a dataset")
        ndim = 2 if name == "states" else 1
        if ds.ndim != ndim or ds.dtype.kind not in "iuf":
            raise bad(name, f"has shape {ds.shape} and type {ds.dtype}: expected "
                      + ("(n, n_state)" if ndim == 2 else "(n,)") + " numbers")
        lengths[name] = ds.shape[0]
    if len(set(lengths.values())) > 1:
        name = next(k for k, v in lengths.items() if v != lengths["tau"])
        raise bad(name, f"has {lengths[name]} samples: expected {lengths['tau']}, one per "
                  "sample of 'tau'")
