"""Every kind of file cfdyn writes opens in xarray as it is (issue 21): campaigns (a sweep, a
regime map, a limit chart), branch files (``continue --out``) and records (``simulate
--out``), each read by h5netcdf (an HDF5 reader independent of cfdyn's h5py code) with every
dimension labelled, CF units and long names, flag meanings for codes; the values equal those
cfdyn reads; ``to_xarray``/``to_dataframe`` agree with the file; files of the layout before
the labels still open in cfdyn and convert."""

import warnings

import h5py
import numpy as np
import pytest

import cfdyn

xr = pytest.importorskip("xarray")

SDOF_OMEGAS = [0.6, 0.9, 1.2, 1.5]


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """One file of each kind, small (the sdof gear pair and Duffing: seconds)."""
    from cfdyn.campaign import build_spec, new_campaign, run_campaign
    from cfdyn.io.records import write_record
    from cfdyn.orbits.branch import save_branches

    d = tmp_path_factory.mktemp("labelled")
    sdof = cfdyn.model("sdof")
    out = {"sweep": d / "sweep.h5", "map": d / "map.h5", "chart": d / "chart.h5",
           "branch": d / "branch.h5", "record": d / "record.h5"}
    cfdyn.sweep(sdof, "omega_h", SDOF_OMEGAS, out=out["sweep"], transient=30, record=10,
                workers=1)
    cfdyn.regime_map(sdof, x=("omega_h", [0.8, 1.4]), y=("e_r", [0.1, 0.4]), out=out["map"],
                     transient=30, record=10, workers=1)
    spec = build_spec("sdof", [{"name": "e_r", "values": [0.1, 1.0]},
                               {"name": "zeta", "values": [0.05]}], {}, task="limit",
                      direction="up", transient=40, record=20, limit_range=(0.3, 1.5),
                      limit_tol=1e-8, limit_method="grazing", name="limit chart")
    run_campaign(out["chart"], new_campaign(out["chart"], spec), workers=1)
    duffing = cfdyn.model("duffing")
    save_branches(out["branch"], cfdyn.continuation(duffing, "omega", 0.8, 1.2),
                  duffing.values())
    write_record(out["record"], cfdyn.simulate(sdof, omega_h=0.9, transient=20, periods=3))
    return out


def _tree(path):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no phony dimensions, no decoding trouble
        return xr.open_datatree(path, engine="h5netcdf")


def _check_labelled(ds, where):
    """Every dimension has a coordinate of its name; every variable a long_name; every
    numeric variable CF units, but codes (flag meanings) and integer indices and numbers."""
    for dim in ds.dims:
        assert not dim.startswith("phony_dim"), f"{where}: unlabelled dimension {dim}"
        assert dim in ds.coords, f"{where}: dimension {dim} without a coordinate"
    for name, var in ds.variables.items():
        assert "long_name" in var.attrs, f"{where}/{name}: no long_name"
        counting = var.dtype.kind in "iu" and any(w in var.attrs["long_name"]
                                                  for w in ("index", "number"))
        if var.dtype.kind in "iufc" and "flag_values" not in var.attrs and not counting:
            assert "units" in var.attrs, f"{where}/{name}: no units"


@pytest.mark.parametrize("kind", ["sweep", "map", "chart", "branch", "record"])
def test_every_file_kind_opens_labelled_in_xarray(files, kind):
    tree = _tree(files[kind])
    nodes = [n for n in tree.subtree if n.ds.variables]
    assert nodes, f"{kind}: nothing read"
    for node in nodes:
        _check_labelled(node.to_dataset(inherit=True), f"{kind}:{node.path}")
    assert tree.attrs["Conventions"].startswith("CF-")


@pytest.mark.parametrize("kind", ["sweep", "map", "chart"])
def test_campaign_groups_read_by_h5netcdf_equal_cfdyns_reader(files, kind):
    camp = cfdyn.open_campaign(files[kind])
    with xr.open_dataset(files[kind], group="points", engine="h5netcdf") as ds:
        x1 = camp.axis_name
        assert ds.sizes["branch"] == len(camp.branches) and ds.sizes[x1] == camp.axis.size
        np.testing.assert_array_equal(ds[x1].values, camp.axis)
        assert list(ds["direction"].values) == [b["direction"] for b in camp.branches]
        for name in ("status", "period", "regime", "min_delta", "limit_up", "separation_up",
                     "n_sections", "sections", "final_state"):
            np.testing.assert_array_equal(ds[name].values, camp[name], err_msg=name)
        assert ds["label"].values.tolist() == camp["label"].tolist()
        assert ds["sections"].dims == ("branch", x1, "section")
        assert ds["final_state"].dims == ("branch", x1, "state_variable")
        assert list(ds["state_variable"].values) == list(
            cfdyn.model(camp.spec.model).model.state_names)
        # the code's legend: status 0/1/2, regime from the contact rule of docs/model.md
        st = dict(zip(ds["status"].attrs["flag_values"].tolist(),
                      ds["status"].attrs["flag_meanings"].split(), strict=True))
        assert st == {0: "pending", 1: "done", 2: "failed"}
        rg = dict(zip(ds["regime"].attrs["flag_values"].tolist(),
                      ds["regime"].attrs["flag_meanings"].split(), strict=True))
        done = camp["status"] == 1
        for code, lo in zip(camp["regime"][done], camp["min_delta"][done], strict=True):
            if camp.spec.task == "orbit":
                want = ("double_sided_impact" if lo < -1 else "single_sided_impact"
                        if lo <= 1 else "no_impact")
                assert rg[int(code)] == want, (code, lo)
        assert ds["min_delta"].attrs["units"] == "1"


def test_campaign_to_xarray_and_dataframe_agree_with_the_file(files):
    camp = cfdyn.open_campaign(files["map"])
    ds = camp.to_xarray()
    with xr.open_dataset(files["map"], group="points", engine="h5netcdf") as f:
        for name in ("status", "regime", "min_delta", "max_delta", "sections", "final_state"):
            np.testing.assert_array_equal(ds[name].values, f[name].values, err_msg=name)
            for key in ("long_name", "units", "flag_meanings"):
                assert ds[name].attrs.get(key) == f[name].attrs.get(key), (name, key)
    _check_labelled(ds, "to_xarray")
    # two axes: each branch carries its value of axis 2
    np.testing.assert_array_equal(ds["e_r"].values,
                                  camp.axis2[[b["index2"] for b in camp.branches]])
    df = camp.to_dataframe()
    assert len(df) == camp["status"].size
    assert set(df["status"].astype(str)) == {"done"}
    lo = df["min_delta"].to_numpy()
    want = np.where(lo < -1, "double-sided impact",
                    np.where(lo <= 1, "single-sided impact", "no impact"))
    assert df["regime"].astype(str).tolist() == want.tolist()
    assert {"direction", "ic", "e_r"} <= set(df.columns)


def test_limit_chart_table_holds_the_limits_only(files):
    camp = cfdyn.open_campaign(files["chart"])
    df = camp.to_dataframe()
    assert "period" not in df and "sections" not in df
    assert df.index.names == ["branch", "e_r"]
    # e_r = 0.1: no reverse contact in 0.3 .. 1.5 (NaN); e_r = 1.0: a limit inside the range
    up = df["limit_up"].to_numpy()
    assert np.isnan(up[0]) and 0.3 <= up[1] <= 1.5, up
    assert df["limit_rpm_up"].isna().all()  # sdof is dimensionless: no pinion speed


def test_branch_file_in_xarray_equals_the_branch(files):
    from cfdyn.orbits.branch import load_branches

    b = load_branches(files["branch"])
    tree = _tree(files["branch"])
    g = tree["branches/0"].to_dataset()
    np.testing.assert_array_equal(g["parameter"].values, b.parameter)
    np.testing.assert_array_equal(g["multipliers"].values, np.array(b.multipliers))
    assert g["multipliers"].dims == ("point", "multiplier")
    assert g["state"].dims == ("point", "state_variable")
    # stability as stored equals every |mu| < 1 of the multipliers read by h5netcdf
    np.testing.assert_array_equal(g["stable"].values,
                                  np.all(np.abs(g["multipliers"].values) < 1, axis=1))
    s = tree["branches/0/special"].to_dataset()
    assert list(s["kind"].values) == [p.kind for p in b.special]
    # the branch's own conversion agrees with the file
    ds = b.to_xarray()
    np.testing.assert_array_equal(ds["parameter"].values, g["parameter"].values)
    np.testing.assert_array_equal(ds["special_parameter"].values, s["parameter"].values)
    df = b.to_dataframe()
    assert len(df) == len(b)
    np.testing.assert_allclose(df["max_abs_multiplier"],
                               np.abs(g["multipliers"].values).max(axis=1))
    assert list(b.to_xarray(tree=True).children) == ["0"]


def test_record_file_in_xarray_equals_the_record(files):
    from cfdyn.io.records import read_record

    r = read_record(files["record"])
    ds = _tree(files["record"]).to_dataset()
    np.testing.assert_array_equal(ds["tau"].values, r["tau"])
    np.testing.assert_array_equal(ds["delta_over_b"].values, r["delta_over_b"])
    assert ds["states"].dims == ("tau", "state_variable")
    assert list(ds["state_variable"].values) == ["delta", "vdelta"]
    # delta/b is the first state of the sdof model
    np.testing.assert_array_equal(ds["states"].sel(state_variable="delta").values,
                                  ds["delta_over_b"].values)
    assert np.all(np.diff(ds["tau"].values) > 0)


def _strip_labels(path):
    """The layout before the labels (December 2026): the sweep values and branch numbers
    only in /axes (dimension scales there, attached to the first two axes), no section or
    state dimensions, no CF attributes."""
    cf = ("long_name", "units", "flag_values", "flag_meanings", "coordinates", "_Encoding")
    with h5py.File(path, "r+") as f:
        dims = [k for k, v in f.items() if isinstance(v, h5py.Dataset)]
        for group in ("points", "branches"):
            for k in list(f[group]):
                if k in dims or (group == "points" and k in ("direction", "ic", "index2")):
                    del f[group][k]  # a link to the root's dimension or the branch table
                    continue
                ds = f[group][k]
                for axis in range(ds.ndim):
                    for scale in list(ds.dims[axis].values()):
                        ds.dims[axis].detach_scale(scale)
                for a in cf:
                    ds.attrs.pop(a, None)
        for k in dims:
            del f[k]  # /axes/omega_h and /axes/branch keep their objects
        for ds in f["axes"].values():
            for a in cf:
                ds.attrs.pop(a, None)
        for ds in f["points"].values():
            ds.dims[0].attach_scale(f["axes/branch"])
            ds.dims[1].attach_scale(f["axes/omega_h"])
        for a in ("Conventions", "title"):
            del f.attrs[a]


def test_files_before_the_labels_still_open_and_convert(files, tmp_path):
    import shutil

    old = tmp_path / "old.h5"
    shutil.copy(files["sweep"], old)
    _strip_labels(old)
    with h5py.File(old, "r") as f:
        assert "section" not in f and "Conventions" not in f.attrs
        assert not f["points/sections"].dims[2].keys()  # unlabelled, as before the labels
    new, camp = cfdyn.open_campaign(files["sweep"]), cfdyn.open_campaign(old)
    for name in ("status", "label", "regime", "min_delta", "sections", "final_state"):
        np.testing.assert_array_equal(camp[name], new[name], err_msg=name)
    a, b = camp.to_xarray(), new.to_xarray()
    xr.testing.assert_identical(a.drop_attrs(), b.drop_attrs())
    assert a["regime"].attrs == b["regime"].attrs


def test_short_reprs_for_notebooks(files):
    camp = cfdyn.open_campaign(files["map"])
    text = repr(camp)
    assert len(text) < 300 and "sdof" in text and "4 of 4 points done" in text, text
    m = cfdyn.model("sdof", zeta=0.02)
    assert repr(m) == "<ModelInstance sdof (zeta=0.02)>"
    s = m.at(0.9)
    assert len(repr(s)) < 200 and "zeta=0.02" in repr(s) and "omega_h = 0.9" in repr(s)
    r = cfdyn.simulate(m, omega_h=0.9, transient=5, periods=2)
    assert len(repr(r)) < 250 and "2 forcing periods" in repr(r), repr(r)
    from cfdyn.orbits.branch import load_branches

    b = load_branches(files["branch"])
    assert len(repr(b)) < 300 and f"{len(b)} points" in repr(b) and "fold" in repr(b)
