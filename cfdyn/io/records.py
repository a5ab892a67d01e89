"""HDF5 storage of one simulated record (h5py), with parameters and provenance as attributes.

Layout of ``cfdyn simulate --out FILE.h5``::

    /                 attrs: model, omega_h, rpm (gear models), steps_per_mesh, dt,
                             mesh_per_period, stride, status, params (JSON), warnings (JSON),
                             provenance (cfdyn_version, git_commit, ..., created_utc)
    /tau              (n,)         dimensionless time
    /states           (n, n_state) dimensionless states; attr 'names'
    /delta_over_b     (n,)         delta/b
    /ddelta_over_b    (n,)         d(delta/b)/dtau
    /mesh_force       (n,)         F / (k_mm b); attr 'N_per_unit' for the gear models
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import h5py
import numpy as np

from ..params import as_dict
from ..provenance import provenance


def write_record(path: str | Path, record, extra: dict | None = None) -> Path:
    """Write ``record`` to ``path`` atomically (a temporary file renamed into place)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + f".tmp{os.getpid()}")
    sysm = record.system
    try:
        with h5py.File(tmp, "w") as f:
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
            kw = {"compression": "gzip", "compression_opts": 4} if record.tau.size > 1000 else {}
            f.create_dataset("tau", data=record.tau, **kw)
            ds = f.create_dataset("states", data=record.states, **kw)
            ds.attrs["names"] = json.dumps(list(sysm.state_names))
            f.create_dataset("delta_over_b", data=record.delta, **kw)
            f.create_dataset("ddelta_over_b", data=record.ddelta, **kw)
            ds = f.create_dataset("mesh_force", data=record.force, **kw)
            ds.attrs["unit"] = "k_mm b"
            if sysm.scales is not None:
                p = sysm.params
                ds.attrs["N_per_unit"] = p.k_mm * p.b
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


def read_record(path: str | Path) -> dict:
    """Read a record file back: arrays and decoded attributes in one dict."""
    with h5py.File(path, "r") as f:
        out = {k: np.asarray(f[k]) for k in f}
        attrs = dict(f.attrs)
    for key in ("params", "warnings"):
        if key in attrs:
            attrs[key] = json.loads(attrs[key])
    out["attrs"] = attrs
    return out
