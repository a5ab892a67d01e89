"""Bad arguments are refused at the boundary, before anything is computed (issue 20, items 5
and 6): the Python API raises one ParameterError line naming the argument; the CLI exits with
status 2 and one ``Error:`` line naming the option.

Every test runs in process with the computations replaced by a function that fails the test if
it is called (``no_computing``): a refusal that came only after computing (or a failed result
instead of a refusal) is a failure here, and the module needs no compiled kernels.  The
``reached`` tests check that the replaced functions are the ones a valid request calls.
"""

from __future__ import annotations

import importlib
import math
import pkgutil

import numpy as np
import pytest
from typer.testing import CliRunner

import cfdyn
from cfdyn.cli import app
from cfdyn.errors import ParameterError

COMPUTING = [  # (module, function): where each API function and command starts to compute
    ("cfdyn.response", "simulate"),
    ("cfdyn.orbits.shooting", "periodic_orbit"),
    ("cfdyn.orbits.continuation", "continuation"),
    ("cfdyn.orbits.grazing_limits", "grazing_limits"),
    ("cfdyn.analysis.sweep_limit", "find_limits"),
    ("cfdyn.orbits.limit_curve", "grazing_curve"),
    ("cfdyn.orbits.fold_curve", "fold_curves"),
    ("cfdyn.analysis.lyapunov", "lyapunov_spectrum"),
    ("cfdyn.analysis.classify", "classify"),
    ("cfdyn.campaign", "new_campaign"),
    ("cfdyn.campaign", "run_campaign"),
]


class Computed(AssertionError):
    """A computation started: the request was not refused up front."""


def _import_everything():
    """Import every module of cfdyn before any is patched, so that none binds a replaced
    function by name (``from ..response import simulate``) for the rest of the session."""
    for info in pkgutil.walk_packages(cfdyn.__path__, "cfdyn."):
        if info.name.endswith("__main__"):
            continue
        try:
            importlib.import_module(info.name)
        except ImportError:  # an optional extra (dask) that is not installed
            pass


_import_everything()


@pytest.fixture(autouse=True)
def no_computing(monkeypatch, tmp_path):
    """Replace every entry of a computation by one that raises ``Computed``; run in a scratch
    folder with no Dask scheduler in the environment."""
    for module, name in COMPUTING:
        def computed(*args, _where=f"{module}.{name}", **kwargs):
            raise Computed(f"{_where} was called: the request was not refused before computing")

        monkeypatch.setattr(importlib.import_module(module), name, computed)
    monkeypatch.delenv("CFDYN_SCHEDULER", raising=False)
    monkeypatch.chdir(tmp_path)


def sdof():
    return cfdyn.model("sdof")


def gear():
    return cfdyn.model("bending-torsion")


API = {
    # continuation: ranges, counts, steps, the start state, switches, conflicting options
    "continuation start -1": (lambda t: cfdyn.continuation(sdof(), "omega_h", -1, 0.8),
                              ["'--start'", "0.01"]),
    "continuation stop 0": (lambda t: cfdyn.continuation(sdof(), "omega_h", 0.5, 0),
                            ["'--stop'", "0.01"]),
    "continuation start 1e308": (lambda t: cfdyn.continuation(sdof(), "omega_h", 1e308, 0.8),
                                 ["'--start'", "1000"]),
    "continuation stop nan": (lambda t: cfdyn.continuation(sdof(), "omega_h", 0.5, math.nan),
                              ["'--stop'"]),
    "continuation stop of k": (lambda t: cfdyn.continuation(gear(), "k", 0.1, 5),
                               ["'--stop'", "'k'"]),
    "continuation settle": (lambda t: cfdyn.continuation(sdof(), "omega_h", 0.5, 0.8,
                                                         settle=-5), ["'settle'"]),
    "continuation steps": (lambda t: cfdyn.continuation(sdof(), "omega_h", 0.5, 0.8,
                                                        steps_per_mesh=2),
                           ["'--steps-per-mesh'"]),
    "continuation y0 nan": (lambda t: cfdyn.continuation(sdof(), "omega_h", 0.5, 0.8,
                                                         y0=[math.nan, 0]), ["'y0'", "2 values"]),
    "continuation y0 length": (lambda t: cfdyn.continuation(sdof(), "omega_h", 0.5, 0.8,
                                                            y0=[0.0, 0.0, 0.0]), ["'y0'"]),
    "continuation ds -1": (lambda t: cfdyn.continuation(sdof(), "omega_h", 0.5, 0.8, ds=-1),
                           ["'ds'"]),
    "continuation ds nan": (lambda t: cfdyn.continuation(sdof(), "omega_h", 0.5, 0.8,
                                                         ds=math.nan), ["'ds'"]),
    "continuation ds_max < ds_min": (lambda t: cfdyn.continuation(
        sdof(), "omega_h", 0.5, 0.8, ds_min=0.1, ds_max=0.01), ["'ds_max'"]),
    "continuation max_points": (lambda t: cfdyn.continuation(sdof(), "omega_h", 0.5, 0.8,
                                                             max_points=0), ["max-points"]),
    "continuation switch": (lambda t: cfdyn.continuation(sdof(), "omega_h", 0.5, 0.8,
                                                         switch="yes"), ["'switch'"]),
    "continuation omega_h next to omega_h": (lambda t: cfdyn.continuation(
        sdof(), "omega_h", 0.5, 0.8, omega_h=0.5), ["'--omega-h'", "conflicts"]),
    "continuation fixed omega_h": (lambda t: cfdyn.continuation(gear(), "k", 0.1, 0.2,
                                                                omega_h=-1), ["'--omega-h'"]),
    "continuation unknown option": (lambda t: cfdyn.continuation(sdof(), "omega_h", 0.5, 0.8,
                                                                 dss=0.1), ["'dss'", "'ds'"]),
    # limit: the range, the tolerance of each method, counts, the grid
    "limit one-value range": (lambda t: cfdyn.limit(sdof(), omega_range=(0.5,)),
                              ["'omega_range'"]),
    "limit text range": (lambda t: cfdyn.limit(sdof(), omega_range="ab"), ["'omega_range'"]),
    "limit huge range": (lambda t: cfdyn.limit(sdof(), omega_range=(0.1, 1e308)),
                         ["'omega_range'", "1000"]),
    "limit reversed range": (lambda t: cfdyn.limit(sdof(), omega_range=(0.9, 0.5)),
                             ["'omega_range'"]),
    "limit sweep tol": (lambda t: cfdyn.limit(sdof(), method="sweep", tol=1e-20), ["'tol'"]),
    "limit grazing tol": (lambda t: cfdyn.limit(sdof(), tol=0.5), ["'tol'"]),
    "limit method": (lambda t: cfdyn.limit(sdof(), method="bisect"), ["'--method'"]),
    "limit record": (lambda t: cfdyn.limit(sdof(), record=0), ["'record'"]),
    "limit steps": (lambda t: cfdyn.limit(sdof(), steps_per_mesh=2), ["'steps_per_mesh'"]),
    # model values beyond the floats
    "model zeta 10**400": (lambda t: cfdyn.model("sdof", zeta=10**400), ["'zeta'"]),
    "model kappa 10**400": (lambda t: cfdyn.model("sdof", kappa=[10**400]), ["'kappa'"]),
    "model z1 10**5000": (lambda t: cfdyn.model("bending-torsion", z1=10**5000), ["'z1'"]),
    "with_values": (lambda t: sdof().with_values(zeta=10**400), ["'zeta'"]),
    "at omega_h 10**400": (lambda t: sdof().at(10**400), ["'omega_h'"]),
    # start states
    "simulate y0 text": (lambda t: cfdyn.simulate(sdof(), y0="a,b"), ["'y0'", "2 values"]),
    "simulate y0 complex": (lambda t: cfdyn.simulate(sdof(), y0=[1j, 0]), ["'y0'"]),
    "simulate y0 object": (lambda t: cfdyn.simulate(sdof(), y0=object()), ["'y0'"]),
    "simulate y0 inf": (lambda t: cfdyn.simulate(sdof(), y0=[math.inf, 0]), ["'y0'"]),
    "periodic_orbit y0": (lambda t: cfdyn.periodic_orbit(sdof(), y0="a,b"), ["'y0'"]),
    "periodic_orbit settle": (lambda t: cfdyn.periodic_orbit(sdof(), settle=-1),
                              ["'settle'"]),
    # campaigns: paths, workers, axes, callbacks, conflicting options
    "sweep out in /proc": (lambda t: cfdyn.sweep(sdof(), "omega_h", [0.5, 0.6],
                                                 out="/proc/x.h5"), ["'out'"]),
    "sweep out None": (lambda t: cfdyn.sweep(sdof(), "omega_h", [0.5, 0.6], out=None),
                       ["'out'"]),
    "sweep out suffix": (lambda t: cfdyn.sweep(sdof(), "omega_h", [0.5, 0.6], out=t / "x.txt"),
                         ["'out'"]),
    "sweep workers 0": (lambda t: cfdyn.sweep(sdof(), "omega_h", [0.5, 0.6], out=t / "s.h5",
                                              workers=0), ["'workers'"]),
    "sweep values text": (lambda t: cfdyn.sweep(sdof(), "omega_h", "abc", out=t / "s.h5"),
                          ["'values'"]),
    "sweep values nan": (lambda t: cfdyn.sweep(sdof(), "omega_h", [0.5, math.nan],
                                               out=t / "s.h5"), ["omega_h", "nan"]),
    "sweep progress": (lambda t: cfdyn.sweep(sdof(), "omega_h", [0.5], out=t / "s.h5",
                                             progress=5), ["'progress'"]),
    "sweep omega_h next to omega_h": (lambda t: cfdyn.sweep(sdof(), "omega_h", [0.5, 0.6],
                                                            out=t / "s.h5", omega_h=0.5),
                                      ["'omega_h'"]),
    "regime_map y": (lambda t: cfdyn.regime_map(sdof(), ("omega_h", [0.5, 0.6]), ("zeta",),
                                                out=t / "m.h5"), ["'y'"]),
    "regime_map workers": (lambda t: cfdyn.regime_map(sdof(), ("omega_h", [0.5, 0.6]),
                                                      ("zeta", [0.05]), out=t / "m.h5",
                                                      workers=-1), ["'workers'"]),
    "resume workers": (lambda t: cfdyn.resume(t / "c.h5", workers=0), ["'workers'"]),
    "resume path": (lambda t: cfdyn.resume(None), ["'path'"]),
    "open_campaign path": (lambda t: cfdyn.open_campaign(5), ["'path'"]),
    # curves: ranges, counts, the second parameter
    "limit_curves reversed range": (lambda t: cfdyn.limit_curves(
        sdof(), "F_m", 0.1, 0.2, omega_range=(1.5, 0.05)), ["'omega_range'"]),
    "fold_curves reversed range": (lambda t: cfdyn.fold_curves(
        sdof(), "zeta", 0.05, 0.1, omega_range=(1.5, 0.05)), ["'omega_range'"]),
    "limit_curves points": (lambda t: cfdyn.limit_curves(sdof(), "F_m", 0.1, 0.2, points=1),
                            ["'points'"]),
    "limit_curves by the same": (lambda t: cfdyn.limit_curves(sdof(), "F_m", 0.1, 0.2,
                                                              by=("F_m", [0.1])), ["'by'"]),
    "limit_curves by one item": (lambda t: cfdyn.limit_curves(sdof(), "F_m", 0.1, 0.2,
                                                              by=("zeta",)), ["'by'"]),
    "limit_curves empty range": (lambda t: cfdyn.limit_curves(sdof(), "F_m", 0.1, 0.1),
                                 ["'start'"]),
    "fold_curves steps": (lambda t: cfdyn.fold_curves(sdof(), "zeta", 0.05, 0.1,
                                                      steps_per_mesh=2), ["'steps_per_mesh'"]),
    # single-point analyses
    "lyapunov periods": (lambda t: cfdyn.lyapunov(sdof(), periods=0), ["'periods'"]),
    "lyapunov n_exponents": (lambda t: cfdyn.lyapunov(sdof(), n_exponents="a"),
                             ["'n_exponents'"]),
    "classify lyapunov": (lambda t: cfdyn.classify(sdof(), lyapunov="no"), ["'lyapunov'"]),
}


@pytest.mark.parametrize("case", list(API))
def test_api_refuses_before_computing(case, tmp_path):
    call, words = API[case]
    with pytest.raises(ParameterError) as info:
        call(tmp_path)
    msg = str(info.value)
    assert "\n" not in msg, msg
    for w in words:
        assert w in msg, (w, msg)
    assert not list(tmp_path.iterdir()), "a refused request wrote a file"


@pytest.mark.parametrize("address", ["ucx://127.0.0.1:8786", "inproc://x",
                                     "tcp://127.0.0.1", "tcp://h:70000", ""])
def test_dask_connect_takes_tcp_and_tls_addresses_only(address, monkeypatch):
    from cfdyn.campaign.dask_executor import DaskExecutor

    with pytest.raises(ParameterError, match=r"'--scheduler'.*tcp://HOST:PORT"):
        DaskExecutor.connect(address or " ")
    monkeypatch.setenv("CFDYN_SCHEDULER", address or " ")
    with pytest.raises(ParameterError, match=r"CFDYN_SCHEDULER.*tcp://HOST:PORT"):
        DaskExecutor.connect()


@pytest.mark.parametrize("address", ["tcp://127.0.0.1:8786", "127.0.0.1:8786",
                                     "tls://scheduler.example:8786", " tcp://[::1]:8786 "])
def test_dask_addresses_that_dask_takes_are_taken(address):
    """What Dask itself parses as a tcp or tls scheduler address (a cluster manager hands
    out tls://), stripped (before: tls:// and HOST:PORT were refused)."""
    from cfdyn.campaign.dask_executor import check_address

    assert check_address(address) == address.strip()


def test_values_are_shown_plainly_in_messages():
    """A numpy scalar is quoted as a number, not as ``np.float64(...)``."""
    with pytest.raises(ParameterError) as info:
        cfdyn.continuation(sdof(), "omega_h", np.float64(-1.0), 0.8)
    assert "np." not in str(info.value) and "-1" in str(info.value)


CLI = {
    "continue --start -1": (["continue", "--start", "-1"], ["--start"]),
    "continue --stop -1": (["continue", "--stop", "-1"], ["--stop"]),
    "continue --stop 0": (["continue", "--stop", "0"], ["--stop"]),
    "continue --start 1e308": (["continue", "--start", "1e308"], ["--start"]),
    "continue --steps-per-mesh 2": (["continue", "--steps-per-mesh", "2"],
                                    ["--steps-per-mesh"]),
    "continue --omega-h with --param omega_h": (
        ["continue", "--param", "omega_h", "--omega-h", "0.5"], ["--omega-h", "conflicts"]),
    "continue --follow outside the range": (
        ["continue", "--model", "sdof", "--follow", "zeta=-1:0.1:3"], ["--follow", "zeta"]),
    "continue --follow unknown": (["continue", "--follow", "nope=0:1:3"], ["--follow", "nope"]),
    "limit --over empty": (["limit", "--model", "sdof", "--over", "F_m=0.1:0.2:2", "--over",
                            "zeta="], ["--over", "zeta="]),
    "limit --over twice the same": (["limit", "--model", "sdof", "--over", "F_m=0.1:0.2:2",
                                     "--over", "F_m=0.1,0.2"], ["--over", "F_m", "twice"]),
    "limit --scheduler ucx": (["limit", "--model", "sdof", "--over", "F_m=0.1:0.2:2",
                               "--scheduler", "ucx://127.0.0.1:8786"],
                              ["--scheduler", "tcp://HOST:PORT"]),
    "bifurcation duffing --omega-h with --param omega": (
        ["bifurcation", "--model", "duffing", "--param", "omega", "--start", "0.8", "--stop",
         "1.2", "--omega-h", "0.5"], ["--omega-h", "conflicts"]),
    "limit chart --tol 1e-20": (["limit", "--over", "k=0:0.3:3", "--method", "sweep", "--tol",
                                 "1e-20", "--out", "F.h5"], ["--tol", "1e-20"]),
    "limit --range to 1e308": (["limit", "--range", "0.1", "1e308"], ["--range", "1000"]),
    "limit --range reversed": (["limit", "--range", "0.9", "0.5"], ["--range"]),
    "bifurcation --omega-h with --param omega_h": (
        ["bifurcation", "--param", "omega_h", "--omega-h", "0.5"], ["--omega-h", "conflicts"]),
    "map --grazing over n1": (["map", "--x", "omega_h=0.2:0.4:2", "--y", "n1=1,2",
                               "--grazing", "-q"], ["--grazing", "n1"]),
    "map --y empty": (["map", "--y", "k="], ["--y"]),
}


@pytest.mark.parametrize("case", list(CLI))
def test_cli_refuses_before_computing(case, tmp_path):
    args, words = CLI[case]
    res = CliRunner().invoke(app, args)
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert res.exit_code == 2, (res.exit_code, res.stderr, res.exception)
    assert len(lines) == 1 and lines[0].startswith("Error: "), res.stderr
    for w in words:
        assert w in lines[0], (w, lines[0])
    assert not list(tmp_path.rglob("*.h5")), "a refused command wrote a file"


REACHED = {  # valid requests: the replaced computation is where they go
    "simulate": lambda t: cfdyn.simulate(sdof(), y0=[0.1, 0.0]),
    "periodic_orbit": lambda t: cfdyn.periodic_orbit(sdof(), y0=np.zeros(2)),
    "continuation": lambda t: cfdyn.continuation(sdof(), "omega_h", 0.5, 0.8, ds=0.02,
                                                 y0=(0.0, 0.0), switch=True),
    "continuation in zeta": lambda t: cfdyn.continuation(sdof(), "zeta", 0.05, 0.1,
                                                         omega_h=0.8),
    "limit grazing": lambda t: cfdyn.limit(sdof(), omega_range=(0.2, 0.5)),
    "limit sweep": lambda t: cfdyn.limit(sdof(), omega_range=[0.2, 0.5], method="sweep"),
    "sweep": lambda t: cfdyn.sweep(sdof(), "omega_h", [0.5, 0.6], out=t / "s.h5", workers=1),
    "regime_map": lambda t: cfdyn.regime_map(sdof(), ("omega_h", [0.5, 0.6]),
                                             ("zeta", [0.05]), out=t / "m.h5"),
    "limit_curves": lambda t: cfdyn.limit_curves(sdof(), "F_m", 0.1, 0.2, by=("zeta", [0.05])),
    "fold_curves": lambda t: cfdyn.fold_curves(sdof(), "zeta", 0.05, 0.1),
    "lyapunov": lambda t: cfdyn.lyapunov(sdof(), n_exponents=1),
}


@pytest.mark.parametrize("case", list(REACHED))
def test_valid_requests_reach_the_computation(case, tmp_path):
    with pytest.raises(Computed):
        REACHED[case](tmp_path)


@pytest.mark.parametrize("args", [
    ["continue", "--model", "sdof", "--start", "0.5", "--stop", "0.8"],
    ["limit", "--model", "sdof", "--range", "0.2", "0.5"],
    ["limit", "--model", "sdof", "--over", "F_m=0.1:0.2:2", "--over", "zeta=0.05,0.1"],
    ["map", "--x", "omega_h=0.2:0.4:2", "--y", "k=0:0.1:2", "--grazing", "-q"],
])
def test_valid_commands_reach_the_computation(args):
    res = CliRunner().invoke(app, args)
    assert res.exit_code == 1 and "Computed" in res.stderr, (res.exit_code, res.stderr)
