"""A continued branch as labelled data: ``Branch.to_xarray`` (an ``xarray.Dataset``, or with
``tree=True`` an ``xarray.DataTree`` of the branch and those switched from it, laid out as
the file of ``save_branches``) and ``Branch.to_dataframe`` (one row per point).

Units: the parameter in its own (``cfdyn.params.parameter_label``), states and delta/b
dimensionless (docs/model.md), multipliers dimensionless complex numbers.
"""

from __future__ import annotations

import numpy as np

from ..io.netcdf import CONVENTIONS, STATE_VARIABLE, state_labels
from ..io.netcdf import cf_attrs as _a
from ..params import parameter_label

# long_name and units of a branch file's datasets and dimensions (and of ``Branch.to_xarray``)
LABELS = {
    "point": ("index of the point on the branch", None),
    "multiplier": ("index of the Floquet multiplier, by decreasing modulus", None),
    "special": ("index of the special point", None),
    "state": ("state on the orbit at tau = 0", "1"),
    "multipliers": ("Floquet multipliers of the orbit (eigenvalues of the monodromy matrix)",
                    "1"),
    "stable": ("orbit stable (every multiplier inside the unit circle)", None),
    "min_delta": ("minimum of delta/b over the orbit", "1"),
    "max_delta": ("maximum of delta/b over the orbit", "1"),
    "regime": ("contact regime of the orbit", None),
    "steps_per_mesh": ("RK4 steps per mesh period of the grid the point was computed on", "1"),
    "kind": ("type of the special point (fold, period doubling, Neimark-Sacker, grazing)", None),
    "special_multipliers": ("Floquet multipliers at the special point", "1"),
    "after": ("index of the branch point it lies after (-1: unknown)", "1"),
    "smooth": ("multiplier crosses the unit circle smoothly (false: it jumps)", None),
    "slope": ("grazing: sign of d(min delta/b)/d(parameter) there", "1"),
    "grid_error": ("RK4 grid's error of the special point's parameter, by Richardson "
                   "extrapolation from a grid twice as fine (NaN: not estimated)", None),
    "uncertainty": ("bound of the error of the special point's parameter: location "
                    "tolerance plus twice the grid error (NaN: not estimated)", None),
}


def branch_dataset(branch):
    """One branch (not those switched from it) as an ``xarray.Dataset`` over ``point``
    (coordinate ``parameter``), ``state_variable`` and ``multiplier``; its special points
    over ``special``."""
    import xarray as xr

    from ..models import get_model

    n = len(branch)
    N = branch.states[0].size if branch.states else (
        branch.origin.state.size if branch.origin else 0)
    names = get_model(branch.model).state_names
    p_name, p_units = parameter_label(branch.model, branch.parameter_name)
    mu = np.asarray(branch.multipliers, dtype=complex).reshape(n, N)
    sp = branch.special
    data = {
        "state": (("point", "state_variable"), np.asarray(branch.states, float).reshape(n, N),
                  _a(*LABELS["state"])),
        "multipliers": (("point", "multiplier"), mu,
                        _a(*LABELS["multipliers"])),
        "max_abs_multiplier": ("point", np.abs(mu).max(axis=1) if N else np.full(n, np.nan),
                               _a("spectral radius of the monodromy matrix", "1")),
        "stable": ("point", branch.stable,
                   _a(*LABELS["stable"])),
        "min_delta": ("point", np.asarray(branch.min_delta, float),
                      _a(*LABELS["min_delta"])),
        "max_delta": ("point", np.asarray(branch.max_delta, float),
                      _a(*LABELS["max_delta"])),
        "regime": ("point", np.array([r or "" for r in branch.regime], str),
                   _a(*LABELS["regime"])),
        "steps_per_mesh": ("point", np.asarray(branch.steps_per_mesh, np.int64),
                           _a(*LABELS["steps_per_mesh"])),
        "special_kind": ("special", np.array([p.kind for p in sp], str),
                         _a(*LABELS["kind"])),
        "special_parameter": ("special", np.array([p.parameter for p in sp], float),
                              _a(p_name, p_units)),
        "special_multipliers": (("special", "multiplier"),
                                np.array([p.multipliers for p in sp], complex).reshape(
                                    len(sp), N),
                                _a(*LABELS["special_multipliers"])),
        "special_min_delta": ("special", np.array([p.min_delta for p in sp], float),
                              _a(*LABELS["min_delta"])),
        "special_max_delta": ("special", np.array([p.max_delta for p in sp], float),
                              _a(*LABELS["max_delta"])),
        "special_grid_error": ("special", np.array(
            [np.nan if p.grid_error is None else p.grid_error for p in sp], float),
            _a(LABELS["grid_error"][0], p_units)),
        "special_uncertainty": ("special", np.array(
            [np.nan if p.uncertainty is None else p.uncertainty for p in sp], float),
            _a(LABELS["uncertainty"][0], p_units)),
    }
    coords = {"point": ("point", np.arange(n), _a(*LABELS["point"])),
              "parameter": ("point", np.asarray(branch.parameter, float), _a(p_name, p_units)),
              "state_variable": ("state_variable", state_labels(names, N),
                                 _a(STATE_VARIABLE)),
              "multiplier": ("multiplier", np.arange(N),
                             _a(*LABELS["multiplier"])),
              "special": ("special", np.arange(len(sp)), _a(*LABELS["special"]))}
    attrs = {"Conventions": CONVENTIONS, "model": branch.model,
             "parameter_name": branch.parameter_name, "period": branch.period,
             "stop_reason": branch.stop_reason, "failed": int(branch.failed),
             "forcing_periods": branch.forcing_periods,
             "origin_parameter": np.nan if branch.origin is None else branch.origin.parameter}
    return xr.Dataset(data, coords=coords, attrs=attrs)


def branch_tree(branch):
    """The branch and every branch switched from it as an ``xarray.DataTree``: nodes
    ``0``, ``1``, ... depth first, as in the file; each node's ``parent`` attribute is the
    index of the branch it was switched from (-1 for the first)."""
    import xarray as xr

    nodes = {}
    for k, (parent, b) in enumerate(branch.tree()):
        ds = branch_dataset(b)
        ds.attrs["parent"] = parent
        nodes[f"/{k}"] = ds
    return xr.DataTree.from_dict(nodes)


def branch_dataframe(branch):
    """One row per point of the branch: the parameter, stability, spectral radius, extremes
    of delta/b, contact regime and grid (``pandas.DataFrame``, indexed by ``point``)."""
    ds = branch_dataset(branch).drop_dims(["special", "state_variable", "multiplier"])
    return ds.to_dataframe()

