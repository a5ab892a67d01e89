"""netCDF-4 labelling of the HDF5 files cfdyn writes with h5py: what lets xarray read them as
they are (``xr.open_datatree(path, engine="h5netcdf")``, ``xr.open_dataset(path, group=...)``).

netCDF-4 is HDF5 with conventions, and h5netcdf reads a plain HDF5 file as netCDF when:

- every axis of every dataset has a *dimension scale* attached (a 1-D dataset marked with
  ``make_scale``); an axis without one is "unlabelled" and the file is refused;
- the scale of a dimension is visible from the group of the dataset that uses it: in that
  group or one above it.  cfdyn writes each scale once, at the root (so a DataTree inherits
  the coordinates into every group), and hard-links it into each group that holds datasets
  over it (so ``open_dataset(path, group=g)`` has the coordinates too).  A hard link is the
  same object under a second name: nothing is stored twice.

On top of the structure, the CF conventions (https://cfconventions.org, version in
``CONVENTIONS``) say what the numbers are: ``long_name`` and ``units`` (UDUNITS strings, "1"
for dimensionless), ``flag_values``/``flag_meanings`` for categorical codes, ``coordinates``
for auxiliary coordinates; ``_Encoding`` tells xarray how fixed-length byte strings decode.
"""

from __future__ import annotations

import numpy as np

CONVENTIONS = "CF-1.10"
TEXT = {"_Encoding": "utf-8"}  # fixed-length UTF-8 byte strings decode to str in xarray
STATE_VARIABLE = "state variable (dimensionless, docs/model.md)"  # the long_name of the states
# the long_name of each series of a record (``simulate --out``, ``Record.to_xarray``); all
# dimensionless ("1")
RECORD_LABELS = {
    "tau": "dimensionless time tau = omega_n t",
    "states": "dimensionless states",
    "delta_over_b": "dynamic transmission error over the half backlash, delta/b",
    "ddelta_over_b": "d(delta/b)/dtau",
    "mesh_force": "mesh force over k_mm b",
}

# the units cfdyn's parameter table uses -> UDUNITS-2 spellings
_UNITS = {"": "1", "-": "1", "1": "1", "deg": "degree", "rad": "radian", "kg m^2": "kg m2",
          "N/m": "N m-1", "N s/m": "N s m-1", "N m": "N m", "kg": "kg", "m": "m"}


def cf_units(unit: str) -> str:
    """A unit of the parameter table (``cfdyn.params.Spec.unit``) in UDUNITS-2 spelling."""
    return _UNITS.get(unit.strip(), unit.strip() or "1")


def cf_attrs(long_name: str, units: str | None = None, **extra) -> dict:
    """The CF attributes of one variable: ``long_name``, ``units`` (None: a quantity without
    units, such as text or a count of things) and any further ones (an HDF5 dataset's, or an
    xarray variable's)."""
    return {"long_name": long_name, **({"units": units} if units is not None else {}), **extra}


def describe(obj, long_name: str, units: str | None = None, **extra) -> None:
    """Give a dataset (or group) its CF attributes (``cf_attrs``)."""
    obj.attrs.update(cf_attrs(long_name, units, **extra))


def state_labels(names, n: int) -> list[str]:
    """The labels of ``n`` states: the model's ``names``, or ``y0 .. y(n-1)`` where a stored
    state does not have the model's length."""
    return list(names) if len(names) == n else [f"y{k}" for k in range(n)]


def flags(meanings: dict[int, str], dtype=np.int8) -> dict:
    """CF attributes of a categorical code: ``flag_values`` and the space-separated
    ``flag_meanings`` (words joined by underscores, as CF requires)."""
    codes = sorted(meanings)
    return {"flag_values": np.array(codes, dtype=dtype),
            "flag_meanings": " ".join(meanings[c].replace(" ", "_").replace("-", "_")
                                      for c in codes)}


def dimension(root, name: str, values, long_name: str, units: str | None = None):
    """A dimension ``name`` with coordinate ``values``, created at ``root`` (text values are
    stored as variable-length strings)."""
    import h5py

    values = np.asarray(values)
    if values.dtype.kind in "US":
        values = np.array([str(v) for v in values], dtype=h5py.string_dtype())
    ds = root.create_dataset(name, data=values)
    ds.make_scale(name)
    describe(ds, long_name, units)
    return ds


def attach(ds, *scales) -> None:
    """Label each axis of ``ds`` with its dimension scale, in order."""
    for axis, scale in enumerate(scales):
        ds.dims[axis].attach_scale(scale)


def link(group, *datasets) -> None:
    """Hard-link ``datasets`` into ``group`` under their own names (the same objects: a
    dimension's coordinate, or an auxiliary coordinate, seen from the group that uses it)."""
    for ds in datasets:
        name = ds.name.rsplit("/", 1)[-1]
        if name not in group:
            group[name] = ds
