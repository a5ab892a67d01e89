"""The Python API (docs/api.md): the issue's example runs as written, analyses accept a recorded
response, figures are returned and not saved, no module switches the matplotlib backend, and
campaign points and ``classify`` decide the motion label through one policy."""

import dataclasses
import os
import subprocess
import sys

import numpy as np
import pytest

import cfdyn


def test_the_documented_example_runs_as_written(tmp_path, monkeypatch):
    """The five lines of docs/api.md and the README: a model with a --set name, a simulation,
    a classification, a sweep stored in HDF5 and the limit."""
    monkeypatch.chdir(tmp_path)
    m = cfdyn.model("bending-torsion", k=0.2)
    r = cfdyn.simulate(m, omega_h=0.45, transient=20, periods=5)
    c = cfdyn.classify(m, omega_h=0.45, transient=30, periods=40, lyapunov=False)
    s = cfdyn.sweep(m, "omega_h", np.linspace(0.30, 0.50, 5), out="s.h5", transient=5,
                    record=5, workers=1)
    lim = cfdyn.limit(m, omega_range=(0.2, 0.5))
    assert r.delta.size == 5 * r.system.steps_per_period
    assert m.params.k == 0.2 and r.system.params.k == 0.2
    assert c.label.startswith("period-")
    assert s.counts() == {"total": 10, "done": 10, "failed": 0, "pending": 0}
    assert (tmp_path / "s.h5").exists()
    assert lim.get("double-sided impact", "up").omega_h is not None


def test_model_validates_names_and_values_like_set():
    """``cfdyn.model`` takes the names of --set and refuses what --set refuses."""
    with pytest.raises(cfdyn.ParameterError, match="did you mean 'k'"):
        cfdyn.model("bending-torsion", kk=0.2)
    with pytest.raises(cfdyn.ParameterError, match="'k'"):
        cfdyn.model("bending-torsion", k=1.5)
    with pytest.raises(cfdyn.ParameterError, match="unknown model"):
        cfdyn.model("spur")


def test_analyses_accept_a_recorded_response():
    """classify, poincare, spectrum and lyapunov of a Record analyse that record: the
    stroboscopic section of a record equals its samples at whole forcing periods, and the
    classification of a record equals the one of the same simulation run by classify."""
    m = cfdyn.model("sdof")
    rec = cfdyn.simulate(m, omega_h=0.8, transient=100, periods=120, samples_per_mesh=8)
    sec = cfdyn.poincare(rec)
    per = rec.samples_per_period
    np.testing.assert_array_equal(sec.delta, rec.delta[::per])
    assert len(sec) == 120
    c_rec = cfdyn.classify(rec)
    c_sys = cfdyn.classify(rec.system, transient=100, periods=120)
    assert c_rec.label == "period-1"
    spec = cfdyn.spectrum(rec)
    assert spec.orders.size > 1
    lam = cfdyn.lyapunov(rec, periods=50)
    assert lam.per_forcing_period[0] < 0
    assert c_sys.label == c_rec.label


@pytest.mark.parametrize("model,omega,values", [("sdof", 0.8, {}),
                                                 ("duffing", 1.2, {"gamma": 0.5})])
def test_campaign_points_and_classify_use_one_policy(model, omega, values):
    """A campaign point and ``classify`` on the same record (same start, transient, record
    length and sampling) give the same label, period, largest exponent and 0-1 K: the
    motion label is decided by one function with one set of thresholds."""
    from cfdyn.analysis.classify import classify
    from cfdyn.campaign import build_spec
    from cfdyn.campaign.point import PointTask, compute_point, point_system

    spec = build_spec(model, [{"name": "omega_h", "values": [omega]}], values, transient=60,
                      record=120, min_mesh_periods=0, lyapunov=True)
    point = compute_point(dataclasses.replace(spec, axes=()),
                          PointTask(0, 0, 0, {"omega_h": omega}, None, 0))
    system = point_system(spec, {"omega_h": omega})
    c = classify(system, transient=60, periods=120, samples_per_mesh=8, lyapunov=True)
    assert point["label"] == c.label
    assert point["period"] == (-1 if c.period is None else c.period)
    assert point["lyapunov"] == c.lyapunov_per_period
    assert point["zero_one_K"] == c.zero_one_K
    if model == "duffing":
        assert c.label == "chaotic"


def test_a_decayed_response_is_a_fixed_point():
    """The damped Mathieu oscillator outside its tongues decays to x = 0 (amplitude
    exp(-zeta t): about 1e-20 after the 300 forcing periods of 2 pi): that is the
    equilibrium, labelled ``fixed point``, not quasi-periodic."""
    m = cfdyn.model("mathieu", eps=0.1, zeta=0.05, omega=1.0)
    c = cfdyn.classify(m, transient=200, periods=100, lyapunov=False)
    assert c.label == "fixed point"


def test_figures_are_returned_and_saved_only_when_asked(tmp_path, monkeypatch):
    """A figure function returns a Figure and writes nothing without a path."""
    import matplotlib

    matplotlib.use("Agg")
    from cfdyn.plotting.response import plot_response

    monkeypatch.chdir(tmp_path)
    rec = cfdyn.simulate(cfdyn.model("sdof"), omega_h=0.8, transient=5, periods=1)
    fig = plot_response(rec)
    try:
        assert isinstance(fig, matplotlib.figure.Figure)
        assert list(tmp_path.iterdir()) == []
    finally:
        matplotlib.pyplot.close(fig)


def test_no_module_switches_the_matplotlib_backend():
    """Importing cfdyn and every plotting module keeps the backend the user chose (a live
    Jupyter kernel keeps its inline figures)."""
    code = ("import matplotlib, cfdyn, cfdyn.plotting.response, cfdyn.plotting.orbit, "
            "cfdyn.plotting.limits, cfdyn.plotting.panel, cfdyn.plotting.panels, "
            "cfdyn.plotting.campaign_figures, cfdyn.cli\n"
            "print(matplotlib.get_backend())")
    env = dict(os.environ, MPLBACKEND="svg")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                         text=True, check=True)
    assert out.stdout.strip().lower() == "svg"


def test_numpy_scalars_are_accepted_where_numbers_are():
    """A researcher's numbers are often numpy scalars: np.int64 periods and steps, and the
    numpy values of an axis, are taken like Python ints and floats."""
    m = cfdyn.model("sdof")
    rec = cfdyn.simulate(m, omega_h=np.float64(0.8), transient=np.int64(2),
                         periods=np.int64(1), steps_per_mesh=np.int64(64))
    assert rec.delta.size == 64
    from cfdyn.campaign import build_spec

    spec = build_spec("sdof", [{"name": "omega_h", "values": list(np.arange(1, 3) / 2)}],
                      transient=np.int64(5), record=np.int64(2))
    assert spec.transient == 5 and spec.axes[0].values == (0.5, 1.0)


def test_clear_cache_removes_cfdyns_kernels_only(tmp_path):
    """`cfdyn clear-cache` deletes the compiled kernels cfdyn left in NUMBA_CACHE_DIR and
    keeps another package's entry there."""
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))
    code = ("import cfdyn; cfdyn.simulate(cfdyn.model('sdof'), omega_h=0.8, transient=1, "
            "periods=1)")
    subprocess.run([sys.executable, "-c", code], env=env, check=True)
    other = tmp_path / "otherpkg_0123" / "f.nbi"
    other.parent.mkdir()
    other.write_bytes(b"x")
    before = list(tmp_path.rglob("*.nbi"))
    assert len(before) > 1
    out = subprocess.run([sys.executable, "-m", "cfdyn.cli", "clear-cache"], env=env,
                         capture_output=True, text=True, check=True)
    assert f"removed {int(out.stdout.split()[1])}" in out.stdout and int(out.stdout.split()[1])
    assert list(tmp_path.rglob("*.nbi")) == [other]


def test_public_surface_is_explicit():
    """``cfdyn.__all__`` lists the API's names and each resolves to a callable or a type."""
    for name in ("model", "simulate", "classify", "poincare", "spectrum", "lyapunov", "sweep",
                 "regime_map", "limit", "open_campaign", "resume", "periodic_orbit",
                 "continuation"):
        assert name in cfdyn.__all__
    for name in cfdyn.__all__:
        if name != "__version__":
            assert callable(getattr(cfdyn, name)) or isinstance(getattr(cfdyn, name), dict), \
                name
    with pytest.raises(AttributeError):
        cfdyn.does_not_exist  # noqa: B018
