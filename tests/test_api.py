"""The Python API (docs/api.md): the issue's example runs as written, analyses accept a recorded
response, figures are returned and not saved, no module switches the matplotlib backend, and
campaign points and ``classify`` decide the motion label through one policy."""

import dataclasses
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import cfdyn

ROOT = Path(__file__).resolve().parents[1]


def _documented_example(path):
    """The code lines of the example of ``path`` (its python block that builds a model and
    finds the limit), comments and blank lines dropped."""
    text = (ROOT / path).read_text(encoding="utf-8")
    block = next(b for b in re.findall(r"```python\n(.*?)```", text, re.S)
                 if "cfdyn.model(" in b and "cfdyn.limit(" in b)
    return [line.split("  #")[0].rstrip() for line in block.splitlines()
            if line.strip() and not line.lstrip().startswith("#")]


def test_the_documented_example_runs_as_written(tmp_path, monkeypatch):
    """The example of the README and docs/api.md (the same lines in both) is run as written,
    and its results are checked against computations of other methods:

    - the record of 5 forcing periods after 20 from rest is periodic to 1e-9 (the gear
      contracts by 1e-4 a forcing period: measured 2e-15);
    - the classification is period-1 with double-sided impact, and its Lyapunov exponent
      equals the log of the largest Floquet multiplier of the orbit found by shooting, within
      the uncertainty classify reports (measured 1.7e-3 against 4.2e-3); its sampled extent
      lies within the exact extent of that orbit;
    - each point of the sweep (brute force, up and down) has the regime that the limit's
      boundaries (grazing points of the continued orbit) give its omega_h;
    - the limit and the separation onset equal the published table (results/README.md, k =
      0.2: 0.30303978, 8,868 rpm, and 0.288702) within the reported uncertainty plus the
      table's rounding.

    The sweep runs in this process: with the default of 2 workers, starting the process pool
    for its 10 points took 3.2 of its 3.8 s (the pool is tested in test_segments.py and
    test_campaign.py)."""
    code = _documented_example("README.md")
    assert code == _documented_example("docs/api.md") and len(code) == 6, code
    from cfdyn.campaign import runner

    default = runner._default_executor
    monkeypatch.setattr(runner, "_default_executor",
                        lambda spec, workers, active: default(spec, workers or 1, active))
    monkeypatch.chdir(tmp_path)
    done = {}
    exec(compile("\n".join(code), "README.md", "exec"), done)
    m, r, c, s, lim = (done[k] for k in ("m", "r", "c", "s", "lim"))
    assert m.params.k == 0.2 and r.system.params.k == 0.2
    n = r.system.steps_per_period
    assert r.delta.size == 5 * n
    assert np.max(np.abs(np.diff(r.delta.reshape(5, n), axis=0))) < 1e-9

    orbit = cfdyn.periodic_orbit(m, omega_h=r.system.omega_h)
    assert (c.label, c.period, c.contact["regime"]) == ("period-1", 1, "double-sided impact")
    assert abs(c.lyapunov_per_period - np.log(orbit.spectral_radius)) <= \
        c.lyapunov_uncertainty_per_period, (c.lyapunov_per_period, orbit.spectral_radius)
    for lo, hi in ((c.contact["min_delta"], c.contact["max_delta"]),
                   (r.delta.min(), r.delta.max())):
        assert orbit.min_delta - 1e-9 <= lo < hi <= orbit.max_delta + 1e-9

    assert s.counts() == {"total": 10, "done": 10, "failed": 0, "pending": 0}
    assert (tmp_path / "s.h5").exists()
    sep, rev = lim.get("separation", "up"), lim.get("double-sided impact", "up")
    regime = [2 if w > rev.omega_h else 1 if w > sep.omega_h else 0 for w in s.axis]
    assert set(regime) == {1, 2}  # the grid crosses the limit
    assert s["regime"].tolist() == [regime, regime], (s["regime"], sep.omega_h, rev.omega_h)
    assert abs(rev.omega_h - 0.30303978) <= rev.uncertainty + 5e-9, rev
    assert abs(sep.omega_h - 0.288702) <= sep.uncertainty + 5e-7, sep
    assert f"{rev.rpm:,.0f}" == "8,868" and lim.limit_down == rev.omega_h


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
    # the spectrum of the record: its mean, Parseval's sum, no line off the forcing harmonics
    # (whole periods of a period-1 response: 7e-16 measured), and the first harmonics equal
    # the projection of delta on exp(i h omega_h tau) at the record's own times (1e-13)
    spec = cfdyn.spectrum(rec)
    x, a = rec.delta, spec.amplitude
    assert a[0] == pytest.approx(np.mean(x), rel=1e-12)
    assert a[0] ** 2 + np.sum(a[1:-1] ** 2) / 2 + a[-1] ** 2 == pytest.approx(np.mean(x * x),
                                                                            rel=1e-12)
    harmonic = np.isclose(spec.orders, np.round(spec.orders), rtol=0, atol=1e-9)
    assert np.max(a[~harmonic]) < 1e-12 * np.max(a)
    for h in (1, 2, 3):
        proj = 2 * abs(np.mean(x * np.exp(-1j * h * rec.system.omega_h * rec.tau)))
        assert a[np.argmin(np.abs(spec.orders - h))] == pytest.approx(proj, rel=1e-9)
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
    code = ("import matplotlib, cfdyn, cfdyn.plotting.response, cfdyn.plotting.sweeps, "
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
    """`cfdyn clear-cache` deletes the compiled kernels cfdyn left in NUMBA_CACHE_DIR and in
    its own ``__pycache__`` folders (where numba puts them without NUMBA_CACHE_DIR), says how
    many (every one of them, counted here), and keeps another package's entry.  numba itself
    places the entries: two small kernels (the pitch radius, in cfdyn/, and the sdof
    right-hand side, in cfdyn/models/) are compiled with and without NUMBA_CACHE_DIR.

    It runs on a copy of the package, so that clearing it leaves this checkout's cache alone:
    on the checkout itself it removed the kernels of every test run after it, which then
    compiled them all again (140 s for test_cli's classify alone)."""
    import shutil

    src = tmp_path / "src"
    shutil.copytree(Path(cfdyn.__file__).resolve().parent, src / "cfdyn",
                    ignore=shutil.ignore_patterns("__pycache__"))
    cache = tmp_path / "cache"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(src), *filter(None, [os.environ.get("PYTHONPATH")])]))
    env.pop("NUMBA_CACHE_DIR", None)
    code = ("import numpy as np, cfdyn; from cfdyn.models import gear_coefficients; "
            f"assert cfdyn.__file__.startswith({str(src)!r}); "
            "s = cfdyn.model('sdof').at(0.8); "
            "s.model.rhs(s.static_state.copy(), s.table, 0, 0, s.prm, np.empty(2)); "
            "gear_coefficients._pitch(np.array([0.1]), 0.1, 1)")
    for where in ({}, {"NUMBA_CACHE_DIR": str(cache)}):
        subprocess.run([sys.executable, "-c", code], env={**env, **where}, cwd=tmp_path,
                       check=True)
    other = cache / "otherpkg_0123" / "f.nbi"
    other.parent.mkdir()
    other.write_bytes(b"x")
    kernels = [f for f in tmp_path.rglob("*.nb[ic]") if f != other]
    # numba's own places: the package's __pycache__ folders, and <folder>_<sha1> under the cache
    pycache = {src / "cfdyn" / "__pycache__", src / "cfdyn" / "models" / "__pycache__"}
    folders = {f.parent for f in kernels}
    assert pycache < folders and {f.parent for f in folders - pycache} == {cache}, folders
    assert sorted(re.sub("_[0-9a-f]{40}$", "", f.name) for f in folders - pycache) == \
        ["cfdyn", "models"], folders
    assert len(kernels) == 8, kernels  # 2 kernels x (index + code) x 2 places
    out = subprocess.run([sys.executable, "-m", "cfdyn.cli", "clear-cache"],
                         env={**env, "NUMBA_CACHE_DIR": str(cache)}, cwd=tmp_path,
                         capture_output=True, text=True, check=True)
    assert out.stdout.split()[:2] == ["removed", str(len(kernels))], out.stdout
    assert list(tmp_path.rglob("*.nb[ic]")) == [other]


def test_public_surface_is_explicit():
    """``cfdyn.__all__`` lists the API's names; its functions are those of the table of
    docs/api.md (and ``resume``), each with the defaults that table gives; the registry holds
    the six models, the types are types and the errors derive from ``CfdynError`` as the
    page says (an interrupt is a ``KeyboardInterrupt``)."""
    for name in ("model", "simulate", "classify", "poincare", "spectrum", "lyapunov", "sweep",
                 "regime_map", "limit", "open_campaign", "resume", "periodic_orbit",
                 "continuation"):
        assert name in cfdyn.__all__
    # each function of the table of docs/api.md has the defaults the table gives it
    import ast
    import inspect

    from cfdyn.orbits.continuation import continuation

    rows = re.findall(r"^\| `([a-z_]+)\(([^`]*)\)`",
                      (ROOT / "docs" / "api.md").read_text(encoding="utf-8"), re.M)
    functions = {n for n in cfdyn.__all__ if inspect.isfunction(getattr(cfdyn, n))}
    assert {name for name, _ in rows} | {"resume"} == functions, rows
    checked = 0
    for name, args in rows:
        params = inspect.signature(getattr(cfdyn, name)).parameters
        for part in re.split(r",\s*(?![^()]*\))", args):
            key, _, value = part.partition("=")
            if not value or "values" in value:  # no default, or a placeholder
                continue
            key = key.strip()
            default = params[key].default if key in params else \
                inspect.signature(continuation).parameters[key].default  # via **options
            assert default == ast.literal_eval(value.strip()), (name, key, default, value)
            checked += 1
    assert checked >= 25
    assert sorted(cfdyn.REGISTRY) == sorted(["bending-torsion", "torsional", "sdof", "duffing",
                                             "mathieu", "lorenz"])
    for name in ("ModelInstance", "System", "Record"):
        assert isinstance(getattr(cfdyn, name), type)
    from cfdyn.errors import ExecutorLost, Interrupted, RunFailed

    for error in (cfdyn.ParameterError, cfdyn.IntegrationError, RunFailed, ExecutorLost):
        assert issubclass(error, cfdyn.CfdynError)
    assert issubclass(Interrupted, KeyboardInterrupt)
    with pytest.raises(AttributeError):
        cfdyn.does_not_exist  # noqa: B018
