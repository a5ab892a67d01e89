"""Bad input, everywhere (issue 11, section 5): property-based tests and regression cases.

The contract, for every command, model, option and ``--set`` name:

* no exception escapes (never a traceback); the exit status is 0, 1 (a run that failed:
  diverged, Newton failed) or 2 (bad input); a non-zero status comes with exactly one non-empty
  line on stderr, starting with ``Error:``;
* no warning leaks (``filterwarnings = error`` turns one into an exception here, and stderr
  holds no ``Warning``);
* ``--json`` output parses and holds no NaN or Infinity;
* sizes that cannot finish are refused quickly, output paths are checked before any work, and a
  damaged campaign file is refused and left unmodified.

The property tests run the CLI in process (typer's ``CliRunner``) with small sizes, so that a
valid draw finishes in well under a second once the kernels are compiled.  Requests that could
not finish (or would allocate GiBs) on a CLI that does not refuse them run in a worker process
with a timeout and a memory limit instead (``CliWorker``: one process for the module's
commands).  The regression tests are the concrete cases of the
issue's "Why" section.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import resource
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import traceback
import warnings
from pathlib import Path

import h5py
import numpy as np
import pytest
from hypothesis import Phase, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from cfdyn.cli import app
from cfdyn.params import PARAM_CLASSES, specs

os.environ.setdefault("MPLBACKEND", "Agg")

# Hypothesis imports libcst when it reports a failing example (to suggest an @example patch);
# libcst's import emits a DeprecationWarning that ``filterwarnings = error`` would turn into an
# INTERNALERROR of pytest.  Import it once here, quietly.
with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    try:
        import hypothesis.extra._patching  # noqa: F401
    except ImportError:
        pass

MODELS = ("bending-torsion", "torsional", "sdof", "duffing", "lorenz", "mathieu")
TEXTBOOK = ("duffing", "lorenz", "mathieu")
FORCED = ("bending-torsion", "torsional", "sdof", "duffing", "mathieu")
RUNNER = CliRunner()
# the loaded profile (conftest: "ci", derandomised, no deadline, no database, the health
# checks of slow draws and function-scoped fixtures off) with this module's example counts
FUZZ = settings(max_examples=40)
# subprocess draws: no shrinking (a hang would be retried at the timeout many times)
FUZZ_SUBPROCESS = settings(FUZZ, max_examples=6, phases=[Phase.explicit, Phase.generate])

SMALL = {
    "simulate": {"--transient": "2", "--periods": "1"},
    "classify": {"--transient": "2", "--periods": "4"},
    "poincare": {"--transient": "2", "--periods": "3"},
    "spectrum": {"--transient": "2", "--periods": "2"},
    "bifurcation": {"--points": "3", "--transient": "2", "--record": "2", "--workers": "1"},
    "limit": {"--method": "sweep", "--transient": "2", "--record": "2", "--tol": "0.05"},
    "map": {"--transient": "2", "--record": "2", "--workers": "1"},
}
Y_AXIS = {"bending-torsion": "k=0:0.1:2", "torsional": "k=0:0.1:2", "sdof": "zeta=0.05:0.1:2",
          "duffing": "delta=0.2:0.3:2", "mathieu": "zeta=0.05:0.1:2", "lorenz": "rho=20:28:2"}
SPEC_OK = """[campaign]
name = "fuzz"
model = "sdof"

[[axes]]
name = "omega_h"
start = 0.5
stop = 0.6
points = 2

[sweep]
direction = "up"
initial_conditions = 1
seed = 0

[integration]
transient = 2
record = 2
min_mesh_periods = 0

[analysis]
lyapunov = false
tol = 1e-5
"""


MEMORY_LIMIT = 8 << 30  # bytes of address space for this module's tests and their workers


@pytest.fixture(autouse=True, scope="module")
def _bounded_memory():
    """An absurd request that a CLI does not refuse must fail here (MemoryError, a failed
    test), not take the machine's memory: lower the soft address-space limit to 8 GiB for this
    module (inherited by spawned campaign workers and subprocesses), and restore it after."""
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    want = MEMORY_LIMIT if hard == resource.RLIM_INFINITY else min(MEMORY_LIMIT, hard)
    if soft == resource.RLIM_INFINITY or soft > want:
        resource.setrlimit(resource.RLIMIT_AS, (want, hard))
    try:
        yield
    finally:
        resource.setrlimit(resource.RLIMIT_AS, (soft, hard))


# ----------------------------------------------------------------------------- helpers
def small(cmd: str, model: str | None, *args: str) -> list[str]:
    """``cmd`` for ``model`` with small sizes for every size option not given in ``args``."""
    out = cmd.split()
    if model is not None:
        out += ["--model", model]
    given_opts = set(args)
    for k, v in SMALL.get(cmd, {}).items():
        if k not in given_opts:
            out += [k, v]
    if cmd in ("bifurcation", "map", "limit"):
        out.append("-q")
    if cmd == "map" and "--x" not in given_opts:
        out += ["--x", "omega_h=0.2:0.4:2"]
    if cmd == "map" and "--y" not in given_opts:
        out += ["--y", Y_AXIS[model or "bending-torsion"]]
    return out + list(args)


@contextlib.contextmanager
def inside(folder: Path | None = None):
    """Run with ``folder`` (default: a fresh scratch folder) as the working directory."""
    old = os.getcwd()
    scratch = folder is None
    folder = Path(tempfile.mkdtemp(prefix="cfdyn_fuzz_")) if scratch else Path(folder)
    os.chdir(folder)
    try:
        yield folder
    finally:
        os.chdir(old)
        if scratch:
            shutil.rmtree(folder, ignore_errors=True)


def invoke(args: list[str]):
    """Invoke the CLI in process in the working directory.  The figures it leaves open are
    counted (``res.open_figures``) and closed, so that one leak does not cascade into the
    'More than 20 figures' RuntimeWarning of later tests."""
    res = RUNNER.invoke(app, args)
    res.open_figures = 0
    plt = sys.modules.get("matplotlib.pyplot")
    if plt is not None:
        res.open_figures = len(plt.get_fignums())
        plt.close("all")
    return res


def cli(args: list[str], cwd: Path | None = None):
    """Invoke the CLI in process (in ``cwd``, or a scratch folder)."""
    with inside(cwd):
        return invoke(args)


def _reject_constant(token):
    raise ValueError(f"{token} in JSON output")


def check(res, args) -> str:
    """Assert the contract on a CliRunner result; returns the error line ('' on exit 0)."""
    cmd = "cfdyn " + " ".join(map(repr, args))
    exc = res.exception
    if exc is not None and not isinstance(exc, SystemExit):
        tb = "".join(traceback.format_exception(type(exc), exc, exc.__traceback__))
        pytest.fail(f"{cmd}: {type(exc).__name__} escaped:\n{tb}")
    out, err = res.stdout, res.stderr
    assert res.exit_code in (0, 1, 2), f"{cmd}: exit {res.exit_code}\n{err}"
    assert "Traceback" not in out + err, f"{cmd}:\n{err}"
    assert "Warning" not in err, f"{cmd}: leaked warning:\n{err}"
    assert not getattr(res, "open_figures", 0), \
        f"{cmd}: left {res.open_figures} matplotlib figure(s) open (a leak in a long session)"
    if res.exit_code != 0:
        lines = [ln for ln in err.splitlines() if ln.strip()]
        assert len(lines) == 1, f"{cmd}: exit {res.exit_code} with {len(lines)} lines:\n{err}"
        assert lines[0].startswith("Error:"), f"{cmd}: {lines[0]!r}"
        return lines[0]
    if "--json" in args:
        try:
            json.loads(out, parse_constant=_reject_constant)
        except ValueError as e:
            pytest.fail(f"{cmd}: --json output is not clean JSON ({e}):\n{out[:500]}")
    return ""


def refused(res, args, *names: str) -> str:
    """Assert exit 2 with one line that names one of ``names``."""
    line = check(res, args)
    assert res.exit_code == 2, f"{args}: exit {res.exit_code}, expected a refusal\n" \
        f"{res.stdout[:300]}"
    if names:
        assert any(n in line for n in names), f"{args}: {line!r} names none of {names}"
    return line


def digest(p: Path) -> str:
    return hashlib.sha256(Path(p).read_bytes()).hexdigest()


def outputs(folder: Path) -> list[str]:
    """Result files (.h5, .png, .pdf, .txt, .json) anywhere under ``folder``."""
    return sorted(str(p.relative_to(folder)) for p in Path(folder).rglob("*")
                  if p.is_file() and p.suffix in (".h5", ".png", ".pdf", ".txt", ".json"))


def _entry() -> list[str]:
    import cfdyn.cli as c

    f = Path(c.__file__)
    if f.name != "__init__.py" or (f.parent / "__main__.py").exists():
        return ["-m", "cfdyn.cli"]
    return ["-c", "import sys; from cfdyn.cli import app; sys.exit(app(prog_name='cfdyn'))"]


def _limit_memory():
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    if soft == resource.RLIM_INFINITY or soft > MEMORY_LIMIT:
        resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, hard))


# The CLI run in a process of its own, one command at a time, each in its folder: a command
# that is not refused (a size that cannot finish) fails its test at the timeout, or with a
# MemoryError at 8 GiB, instead of taking the suite's time and memory.  One process serves
# the module's commands (a new interpreter each would cost more than the commands).
WORKER = r"""
import json, os, sys, time, traceback, warnings
from typer.testing import CliRunner
from cfdyn.cli import app
runner, answers = CliRunner(), os.fdopen(int(sys.argv[1]), "w")
for line in sys.stdin:
    job = json.loads(line)
    os.chdir(job["cwd"])
    t0 = time.monotonic()
    with warnings.catch_warnings():  # each command shows its warnings, as a new process would
        res = runner.invoke(app, job["args"])
    err = res.stderr
    if res.exception is not None and not isinstance(res.exception, SystemExit):
        err += "".join(traceback.format_exception(res.exception))
    answers.write(json.dumps([res.exit_code, res.stdout, err, time.monotonic() - t0]) + "\n")
    answers.flush()
"""


class CliWorker:
    """The process that runs ``WORKER`` (8 GiB of address space at most); started on the
    first command and again after one that it did not answer in time."""

    def __init__(self):
        self.proc = None

    def start(self):
        env = dict(os.environ, MPLBACKEND="Agg")
        read, write = os.pipe()  # the answers (the command's own output is its business)
        self.proc = subprocess.Popen([sys.executable, "-c", WORKER, str(write)], env=env,
                                     text=True, stdin=subprocess.PIPE,
                                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                     pass_fds=(write,), start_new_session=True,
                                     preexec_fn=_limit_memory)
        os.close(write)
        self.answers = os.fdopen(read)

    def run(self, args, cwd: Path, timeout: float):
        import select

        if self.proc is None or self.proc.poll() is not None:
            self.stop()
            self.start()
        line = ""
        with contextlib.suppress(BrokenPipeError):  # it died: no answer
            self.proc.stdin.write(json.dumps({"args": list(args), "cwd": str(cwd)}) + "\n")
            self.proc.stdin.flush()
            ready, _, _ = select.select([self.answers], [], [], timeout)
            line = self.answers.readline() if ready else ""
        if not line:  # no answer in time, or the process died (the memory limit)
            self.stop()
            pytest.fail(f"cfdyn {' '.join(args)}: no answer within {timeout:g} s (not "
                        "refused, or the process died)")
        return tuple(json.loads(line))

    def stop(self):
        if self.proc is not None:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(self.proc.pid, signal.SIGKILL)
            self.proc.wait()
            for f in (self.proc.stdin, self.answers):
                with contextlib.suppress(OSError):
                    f.close()
            self.proc = None


_WORKER = CliWorker()


@pytest.fixture(autouse=True, scope="module")
def _cli_worker():
    try:
        yield
    finally:
        _WORKER.stop()


def run_sub(args, cwd: Path, timeout: float = 60.0):
    """Run the CLI in the worker process (8 GiB address space at most); returns
    (exit status, stdout, stderr, seconds the command took), or fails the test at the
    timeout."""
    return _WORKER.run(args, cwd, timeout)


def refused_sub(args, cwd: Path, *names: str, seconds: float = 30.0) -> str:
    """In the worker process: exit 2 with one 'Error:' line naming one of ``names``, the
    command refused within ``seconds``."""
    rc, out, err, dt = run_sub(args, cwd)
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert "Traceback" not in err, f"{args}:\n{err[-3000:]}"
    assert "Warning" not in err, f"{args}:\n{err[-3000:]}"
    assert rc == 2, f"{args}: exit {rc}, expected 2\n{err[-2000:]}\n{out[:300]}"
    assert len(lines) == 1 and lines[0].startswith("Error:"), f"{args}:\n{err}"
    assert dt < seconds, f"{args}: refused only after {dt:.0f} s"
    if names:
        assert any(n in lines[0] for n in names), f"{args}: {lines[0]!r} names none of {names}"
    return lines[0]


# ----------------------------------------------------------------------------- strategies
BAD_NUMBERS = ("nan", "NaN", "inf", "-inf", "Infinity", "", " ", "abc", "1,2,3", "\u00fc",
               "0x1p3", "1e", "--")  # never a number: always refused
EDGE_NUMBERS = ("0", "-0", "-1", "1e308", "-1e308", "1e-300", "5e-324", "1e-12", "3")
BAD_INTS = ("1.5", "nan", "inf", "abc", "", "\u00fc", "1e3", "0x10", "1,2")
EDGE_INTS = ("0", "-1", "-2", "-9223372036854775809", "1", "2")
UNKNOWN_NAMES = ("", "nosuch", "K", "\u00fc", "k k", "__class__")


def numbers(lo=-10.0, hi=10.0):
    """Hostile float tokens and ordinary ones in [lo, hi]."""
    return st.one_of(st.sampled_from(BAD_NUMBERS + EDGE_NUMBERS),
                     st.floats(lo, hi, allow_nan=False).map(repr))


def freqs():
    """--omega-h tokens: hostile ones, and ordinary frequencies (not so low that a valid run
    takes long)."""
    return st.one_of(st.sampled_from((*BAD_NUMBERS, "0", "-1", "-1e308", "1e308", "1e-300")),
                     st.floats(0.05, 5.0).map(repr))


def ints(lo=-3, hi=6):
    """Hostile integer tokens and small ordinary ones (huge sizes: see the subprocess tests)."""
    return st.one_of(st.sampled_from(BAD_INTS + EDGE_INTS), st.integers(lo, hi).map(str))


def choices(*valid):
    return st.sampled_from((*valid, "", "abc", "\u00fc", "NaN", valid[0].upper(),
                            " " + valid[0]))


def set_values():
    return st.one_of(st.sampled_from(BAD_NUMBERS + EDGE_NUMBERS + ("true", "false", "1,2",
                                                                     "0.1,0.1", "-0.5")),
                     st.floats(allow_nan=True, allow_infinity=True).map(repr),
                     st.integers(-10**6, 10**6).map(str))


def must_refuse_set(model: str, name: str, value: str) -> bool:
    """Values that no parameter accepts: NaN, infinities and non-numbers (a list parameter
    accepts the empty string), and unknown names."""
    sp = specs(PARAM_CLASSES[model]).get(name)
    if sp is None:
        return True
    v = value.strip().lower()
    if sp.kind is str:
        return value not in (sp.choices or ())
    if v in ("nan", "inf", "-inf", "infinity", "abc", "\u00fc", "--", "1e", "+nan", "-nan"):
        return True
    return v == "" and sp.kind is not tuple


@st.composite
def set_option(draw, model):
    """One --set NAME=VALUE for ``model``: a real name (mostly) or an unknown one."""
    names = sorted(specs(PARAM_CLASSES[model]))
    name = draw(st.one_of(st.sampled_from(names), st.sampled_from(names),
                          st.sampled_from(UNKNOWN_NAMES)))
    value = draw(set_values())
    return name, value


def _option_table(cmd: str):
    """(option, strategy of its value) for ``cmd``; bad numbers must be refused."""
    base = [("--omega-h", freqs())] if cmd not in ("limit", "map", "bifurcation") else []
    if cmd == "simulate":
        inits = ("", "abc", "nan", "1,2", "1,,2", "inf", ",".join(["1e308"] * 10),
                 ",".join(["0"] * 10), "0,0")
        return [*base, ("--transient", ints()), ("--periods", ints()),
                ("--steps-per-mesh", ints(-2, 80)), ("--samples-per-mesh", ints()),
                ("--init", st.sampled_from(inits))]
    if cmd == "classify":
        return [*base, ("--transient", ints()), ("--periods", ints(-2, 12)),
                ("--max-period", ints(-3, 40)), ("--tol", numbers(-1, 1)),
                ("--steps-per-mesh", ints(-2, 80))]
    if cmd == "poincare":
        return [*base, ("--section", choices("forcing", "mesh", "max", "hyperplane")),
                ("--observable", choices("delta", "ddelta", "force")),
                ("--level", numbers()), ("--direction", ints(-3, 3)),
                ("--transient", ints()), ("--periods", ints())]
    if cmd == "spectrum":
        return [*base, ("--observable", choices("delta", "ddelta", "force", "x")),
                ("--window", choices("rect", "hann")), ("--transient", ints()),
                ("--periods", ints()), ("--peaks", ints(-3, 40))]
    if cmd == "bifurcation":
        return [("--param", choices("omega_h", "zeta", "k", "kappa", "stiffness_wave")),
                ("--start", numbers(0.05, 1.0)), ("--stop", numbers(0.05, 1.0)),
                ("--points", ints(-2, 4)),
                ("--values", st.sampled_from(("", "abc", "nan", "0.3,inf", "0.3,,x",
                                              "0.3,-1", "0.3", "\u00fc"))),
                ("--direction", choices("up", "down", "both")), ("--ic", ints(-2, 2)),
                ("--section", choices("forcing", "mesh", "max")),
                ("--observable", choices("delta")), ("--transient", ints()),
                ("--record", ints(-2, 4)), ("--workers", st.sampled_from(
                    ("0", "-1", "abc", "", "1.5", "nan", "1"))),
                ("--omega-h", freqs())]
    if cmd == "limit":
        return [("--tol", numbers(-1, 1)), ("--transient", ints()), ("--record", ints(-2, 4)),
                ("--range", st.tuples(numbers(0.05, 2), numbers(0.05, 2)))]
    if cmd == "map":
        return [("--x", st.sampled_from(("", "abc", "omega_h=a:b:c", "omega_h=0:1",
                                         "omega_h=0.2:0.4:0", "omega_h=0.2:0.4:-1",
                                         "omega_h=nan:1:2", "omega_h=0.2,0.3", "zz=0:1:2"))),
                ("--y", st.sampled_from(("", "abc", "k=a:b:c", "k=0:0.1:0", "k=nan:1:2",
                                         "k=1,2,abc", "zz=0:1:2", "omega_h=0.2:0.4:2"))),
                ("--direction", choices("up", "down", "both")), ("--transient", ints()),
                ("--record", ints(-2, 4)), ("--workers", st.sampled_from(
                    ("0", "-1", "abc", "", "1")))]
    raise KeyError(cmd)


def _bad_token(value) -> bool:
    vals = value if isinstance(value, tuple) else (value,)
    return any(v.strip().lower() in ("nan", "inf", "-inf", "infinity", "abc", "\u00fc", "--",
                                     "1e", "") for v in vals)


@st.composite
def command_line(draw, cmd: str, models=MODELS):
    """A small command line for ``cmd`` with one or two hostile options, maybe a --set.
    Returns (args, must_refuse)."""
    model = draw(st.sampled_from(models))
    table = _option_table(cmd)
    picked = draw(st.lists(st.sampled_from(table), min_size=1, max_size=2,
                           unique_by=lambda t: t[0]))
    args, must = [], False
    for opt, strat in picked:
        v = draw(strat)
        if isinstance(v, tuple):
            args += [opt, *v]
        else:
            args += [opt, v]
        must |= _bad_token(v) and opt not in ("--init", "--values", "--x", "--y")
        must |= opt == "--workers" and v in ("0", "-1")
    if draw(st.booleans()):
        name, value = draw(set_option(model))
        args += ["--set", f"{name}={value}"]
        must |= must_refuse_set(model, name, value)
    if cmd == "limit" and draw(st.booleans()):
        args += ["--over", Y_AXIS[model], "--out", "chart.h5"]
    return small(cmd, model, *args, "--json"), must


def _fuzz(args, must):
    res = cli(args)
    check(res, args)
    if must:
        assert res.exit_code == 2, f"{args}: accepted (exit {res.exit_code}), expected refusal"


# ----------------------------------------------------------------------------- properties
@settings(FUZZ, max_examples=100)
@given(model=st.sampled_from((*MODELS, "spur", "", "Duffing")),
       sets=st.data(), as_json=st.booleans())
def test_fuzz_info(model, sets, as_json):
    """Hypothesis: ``info`` with any model name and up to three --set NAME=VALUE (real or
    unknown names, hostile values) keeps the contract, and refuses NaN, inf, non-numbers,
    unknown names and unknown models with exit 2."""
    args = ["info", "--model", model]
    must = model not in MODELS
    real = model if model in MODELS else "sdof"
    for _ in range(sets.draw(st.integers(0, 3))):
        name, value = sets.draw(set_option(real))
        args += ["--set", f"{name}={value}"]
        must |= must_refuse_set(real, name, value)
    if as_json:
        args.append("--json")
    _fuzz(args, must)


@settings(FUZZ, max_examples=60)
@given(case=command_line("simulate"))
def test_fuzz_simulate(case):
    """Hypothesis: ``simulate`` of any model with hostile option values and --set values keeps
    the contract (bad numbers refused with exit 2, a diverged run exits 1 in one line)."""
    _fuzz(*case)


@settings(FUZZ, max_examples=60)
@given(cmd=st.sampled_from(("classify", "poincare", "spectrum")), data=st.data())
def test_fuzz_analyses(cmd, data):
    """Hypothesis: ``classify``, ``poincare`` and ``spectrum`` of any model with hostile
    options and --set values keep the contract."""
    _fuzz(*data.draw(command_line(cmd)))


@settings(FUZZ, max_examples=25)
@given(cmd=st.sampled_from(("bifurcation", "limit", "map")), data=st.data())
def test_fuzz_campaign_commands(cmd, data):
    """Hypothesis: ``bifurcation``, ``limit`` and ``map`` (campaigns) of any model with hostile
    options keep the contract; a refusal leaves no campaign file behind."""
    args, must = data.draw(command_line(cmd))
    with inside() as d:
        res = invoke(args)
        check(res, args)
        if must:
            assert res.exit_code == 2, f"{args}: accepted (exit {res.exit_code})"
        if res.exit_code == 2:
            assert not [f for f in outputs(d) if f.endswith(".h5")], \
                f"{args}: refused after writing {outputs(d)}"


SPEC_MUTATIONS = {
    # (table, key): hostile raw TOML values
    ("campaign", "model"): ("5", '"spur"', '""', "[1]", "true"),
    ("campaign", "name"): ("5", "[1, 2]", "{a = 1}"),
    ("campaign", "omega_h"): ('"x"', "nan", "inf", "0", "-1", "true"),
    ("axes", "name"): ("5", '"nosuch"', '""', '"kappa"', "[1]"),
    ("axes", "start"): ('"a"', "nan", "inf", "-inf", "true", "0", "-1", "[0.1]"),
    ("axes", "stop"): ('"b"', "nan", "inf", "true", "[1]", "0"),
    ("axes", "points"): ('"3"', "0", "-1", "2.5", "1e9", "true", "nan", "inf"),
    ("axes", "values"): ("[]", '["a"]', "[nan]", "[inf]", "0.5", '"0.5"', "[[0.5]]"),
    ("sweep", "direction"): ('"sideways"', "1", "true", '""'),
    ("sweep", "initial_conditions"): ("0", "-1", '"x"', "1.5", "true"),
    ("sweep", "seed"): ('"x"', "-1", "1.5", "true", "nan"),
    ("integration", "transient"): ("-1", '"x"', "2.5", "true", "nan"),
    ("integration", "record"): ("0", "-1", '"x"', "true"),
    ("integration", "steps_per_mesh"): ("-1", "2", '"x"', "1.5"),
    ("integration", "min_mesh_periods"): ("-1", '"x"', "true"),
    ("analysis", "tol"): ('"x"', "true", "0", "-1", "nan", "inf", "[1e-5]"),
    ("analysis", "lyapunov"): ('"yes"', "1", '"true"', "[true]"),
    ("analysis", "max_period"): ("0", "-2", '"x"', "1.5"),
    ("analysis", "max_sections"): ("0", "-1", '"x"'),
    ("analysis", "section"): ('"x"', "1", '""'),
    ("analysis", "task"): ('"x"', "1"),
    ("analysis", "limit_range"): ("[1.0]", '"x"', "[0.1, inf]", "[1, 0.1]", "[nan, 1]",
                                  '["a", "b"]', "[0.1, 0.2, 0.3]"),
    ("analysis", "limit_tol"): ('"x"', "0", "-1", "nan"),
    ("analysis", "nosuch"): ("1",),
    ("sweep", "speed"): ("1",),
    ("params", "zeta"): ('"abc"', "nan", "-1", "[1]", "true"),
    ("params", "nosuch"): ("1",),
}


def _mutate(key, raw) -> str:
    """SPEC_OK with ``key = raw`` set in its table (added if absent)."""
    table, name = key
    lines = SPEC_OK.splitlines()
    head = "[[axes]]" if table == "axes" else f"[{table}]"
    if head not in lines:
        lines += ["", head]
    start = lines.index(head)
    end = next((i for i in range(start + 1, len(lines)) if lines[i].startswith("[")),
               len(lines))
    body = [ln for ln in lines[start + 1:end] if not ln.startswith(f"{name} =")]
    if name == "values":
        body = [ln for ln in body if ln.split(" =")[0] not in ("start", "stop", "points")]
    return "\n".join([*lines[:start + 1], f"{name} = {raw}", *body, *lines[end:]]) + "\n"


RAW_SPECS = (
    SPEC_OK + "\n[sweep\n",  # syntax error
    "",  # empty: no axes
    SPEC_OK.split("[[axes]]")[0],  # no axes
    "axes = []\n" + SPEC_OK.split("[[axes]]")[0],
    "axes = [1, 2]\n" + SPEC_OK.split("[[axes]]")[0],
    'axes = "omega_h"\n' + SPEC_OK.split("[[axes]]")[0],
    'campaign = "x"\n' + SPEC_OK.split("[campaign]")[1].split("\n", 3)[3],
    'params = "x"\n' + SPEC_OK,
    SPEC_OK + "\n[extra]\nx = 1\n",
    SPEC_OK + '\n[[axes]]\nname = "zeta"\nvalues = [0.1]\n[[axes]]\nname = "F_m"\n'
              "values = [0.1]\n",
    SPEC_OK + '\n[[axes]]\nname = "omega_h"\nvalues = [0.1]\n',
    "\x00\x01\x02\xff\xfe binary",
)


@settings(FUZZ, max_examples=40)
@given(spec=st.one_of(
    st.sampled_from(sorted(SPEC_MUTATIONS)).flatmap(
        lambda k: st.sampled_from(SPEC_MUTATIONS[k]).map(lambda raw: _mutate(k, raw))),
    st.sampled_from(RAW_SPECS)))
def test_fuzz_campaign_specs(spec):
    """Hypothesis: ``campaign run`` on a malformed spec (TOML syntax errors, wrong types,
    out-of-range values, unknown keys, empty axes) is refused with exit 2 in one line, before
    any campaign file is written."""
    with inside() as d:
        Path("spec.toml").write_bytes(spec.encode("utf-8", "surrogateescape")
                                      if isinstance(spec, str) else spec)
        args = ["campaign", "run", "spec.toml", "--workers", "1", "-q"]
        res = invoke(args)
        refused(res, args)
        assert not [f for f in outputs(d) if f.endswith(".h5")], \
            f"spec refused after writing {outputs(d)}:\n{spec}"


def test_valid_spec_control(tmp_path):
    """Hypothesis: the unmutated base spec of the spec fuzz runs (exit 0), so the refusals
    above are due to the mutations."""
    (tmp_path / "spec.toml").write_text(SPEC_OK)
    args = ["campaign", "run", "spec.toml", "--workers", "1", "-q", "--json"]
    res = cli(args, tmp_path)
    check(res, args)
    assert res.exit_code == 0, res.stderr


# ----------------------------------------------------------------------------- campaign files
@pytest.fixture(scope="module")
def campaign_files(tmp_path_factory):
    """A tiny finished sdof campaign (3 points, one branch) and an unfinished copy (its last
    point set back to pending)."""
    d = tmp_path_factory.mktemp("campaign")
    args = ["bifurcation", "--model", "sdof", "--points", "3", "--start", "0.5", "--stop",
            "0.6", "--direction", "up", "--transient", "2", "--record", "2", "--workers", "1",
            "-q", "--out", "camp.h5", "--plot", "camp.png"]
    res = cli(args, d)
    assert res.exit_code == 0, res.stderr
    unfinished = d / "unfinished.h5"
    shutil.copy(d / "camp.h5", unfinished)
    with h5py.File(unfinished, "r+") as f:
        st_ = f["points/status"]
        st_[0, st_.shape[1] - 1] = 0
    return {"finished": d / "camp.h5", "unfinished": unfinished}


def _spec_text(f) -> str:
    t = f.attrs["spec"]
    return t.decode() if isinstance(t, bytes) else str(t)


def _damage(path: Path, damage: str) -> None:
    with h5py.File(path, "r+") as f:
        if damage == "spec attribute deleted":
            del f.attrs["spec"]
        elif damage == "spec attribute not a string":
            f.attrs["spec"] = 5
        elif damage == "spec attribute an array":
            f.attrs["spec"] = np.arange(3)
        elif damage == "points/status deleted":
            del f["points/status"]
        elif damage == "axis length changed":
            name = next(k for k in f["axes"] if k != "branch")
            n = f["axes"][name].shape[0]
            del f["axes"][name]
            f["axes"].create_dataset(name, data=np.linspace(0.5, 0.6, n + 2))
        elif damage == "stored transient edited":
            text = _spec_text(f)
            new = "\n".join("transient = 3" if ln.replace(" ", "").startswith("transient=")
                            else ln for ln in text.splitlines()) + "\n"
            assert new != text, "the stored spec has no transient"
            f.attrs["spec"] = new
        elif damage == "stored model edited":
            f.attrs["spec"] = _spec_text(f).replace('"sdof"', '"duffing"')
        elif damage == "points/label deleted":
            del f["points/label"]
        elif damage == "branches deleted":
            del f["branches"]
        else:
            raise ValueError(damage)


DAMAGES = ("spec attribute deleted", "spec attribute not a string", "points/status deleted",
           "axis length changed")
SUBCOMMANDS = ("status", "show", "resume")


def _damaged_copy(campaign_files, tmp: Path, damage: str, variant="unfinished") -> Path:
    p = tmp / "camp.h5"
    shutil.copy(campaign_files[variant], p)
    _damage(p, damage)
    return p


def _sub_args(sub: str, p: Path) -> list[str]:
    args = ["campaign", sub, str(p), "--json"]
    return args + (["--workers", "1", "-q"] if sub == "resume" else [])


@pytest.mark.parametrize("sub", SUBCOMMANDS)
@pytest.mark.parametrize("damage", DAMAGES)
def test_damaged_campaign_refused_unmodified(campaign_files, tmp_path, damage, sub):
    """Hypothesis (issue: 'a deleted or non-string spec attribute, a deleted points/status, or
    an axis length that no longer matches the arrays: tracebacks in status, show and
    resume'): each is refused with exit 2 in one line, and the file's bytes are unchanged."""
    p = _damaged_copy(campaign_files, tmp_path, damage)
    before = digest(p)
    args = _sub_args(sub, p)
    refused(cli(args, tmp_path), args)
    assert digest(p) == before, f"{damage}: campaign {sub} modified the file"


@pytest.mark.parametrize("sub", SUBCOMMANDS)
def test_edited_spec_of_unfinished_campaign_refused(campaign_files, tmp_path, sub):
    """Hypothesis (issue: 'an unfinished campaign whose stored transient was edited resumed
    silently with the new value'): the file carries a checksum of its spec, so status, show
    and resume refuse it in one line and leave it unmodified."""
    p = _damaged_copy(campaign_files, tmp_path, "stored transient edited")
    before = digest(p)
    args = _sub_args(sub, p)
    refused(cli(args, tmp_path), args, "spec", "checksum", "edited", "damaged")
    assert digest(p) == before


@settings(FUZZ, max_examples=20)
@given(damage=st.sampled_from((*DAMAGES, "spec attribute an array", "stored transient edited",
                               "stored model edited", "points/label deleted",
                               "branches deleted")),
       sub=st.sampled_from(SUBCOMMANDS), variant=st.sampled_from(("finished", "unfinished")))
def test_fuzz_damaged_files(campaign_files, damage, sub, variant):
    """Hypothesis: any damage to the attributes or datasets of a campaign file, finished or
    not, is refused by status, show and resume in one line, and the file is unchanged."""
    with inside() as d:
        p = _damaged_copy(campaign_files, d, damage, variant)
        before = digest(p)
        args = _sub_args(sub, p)
        refused(invoke(args), args)
        assert digest(p) == before


# ----------------------------------------------------------------------------- sizes
SIZE_CASES = [
    (["bifurcation", "--model", "sdof", "--points", "1000000000", "--transient", "2",
      "--record", "2", "--workers", "1", "-q"], ("points",)),
    (["bifurcation", "--model", "sdof", "--ic", "1000000000", "--points", "3", "--transient",
      "2", "--record", "2", "--workers", "1", "-q"], ("ic", "initial_conditions")),
    (["simulate", "--steps-per-mesh", "1000000000000", "--transient", "2", "--periods", "1"],
     ("steps",)),
    (["simulate", "--omega-h", "1e-300", "--transient", "2", "--periods", "1"], ("omega",)),
    (["simulate", "--periods", "1000000000", "--transient", "2"], ("periods",)),
    (["simulate", "--transient", "1000000000000", "--periods", "1"], ("transient",)),
    (["limit", "--range", "0.1", "inf", "--transient", "2", "--record", "2"], ("range",)),
]


@pytest.mark.parametrize("args,names", SIZE_CASES, ids=[" ".join(a[:3]) for a, _ in SIZE_CASES])
def test_size_that_cannot_finish_refused(tmp_path, args, names):
    """Hypothesis (issue: 'sizes that cannot finish are not refused'): each is refused with
    exit 2 in one line that names the option, within seconds, without allocating GiBs (the
    subprocess has 8 GiB of address space)."""
    refused_sub(args, tmp_path, *names)
    assert not [f for f in outputs(tmp_path) if f.endswith(".h5")]


@pytest.mark.parametrize("key,raw", [("points", "1e9"), ("transient", "1000000000000000000")])
def test_spec_size_that_cannot_finish_refused(tmp_path, key, raw):
    """Hypothesis (issue: spec 'points = 1e9' passes the integer check as a float, 'transient =
    10**18' overflows): refused with exit 2 in one line naming the field, before any file."""
    table = ("axes", key) if key == "points" else ("integration", key)
    (tmp_path / "spec.toml").write_text(_mutate(table, raw))
    refused_sub(["campaign", "run", "spec.toml", "--workers", "1", "-q"], tmp_path, key)
    assert not [f for f in outputs(tmp_path) if f.endswith(".h5")]


HUGE = ("1000000000", "1000000000000", "99999999999999999999", "9223372036854775808")


@FUZZ_SUBPROCESS
@given(cmd=st.sampled_from(("simulate", "classify", "poincare", "spectrum", "bifurcation",
                            "limit")),
       model=st.sampled_from(("bending-torsion", "sdof", "duffing", "mathieu")),
       data=st.data())
def test_fuzz_sizes_refused(cmd, model, data):
    """Hypothesis: a size option set to an absurd integer (1e9 points or periods, 1e12 steps
    or transient periods) on any command is refused quickly with exit 2 in one line."""
    opts = {"simulate": ("--transient", "--periods", "--steps-per-mesh"),
            "classify": ("--transient", "--periods", "--steps-per-mesh"),
            "poincare": ("--transient", "--periods", "--steps-per-mesh"),
            "spectrum": ("--transient", "--periods", "--steps-per-mesh"),
            "bifurcation": ("--points", "--ic", "--transient", "--record", "--steps-per-mesh"),
            "limit": ("--transient", "--record")}[cmd]
    opt = data.draw(st.sampled_from(opts))
    value = data.draw(st.sampled_from(HUGE))
    with inside() as d:
        refused_sub(small(cmd, model, opt, value), d)


# ----------------------------------------------------------------------------- textbook models
@pytest.mark.parametrize("model", TEXTBOOK)
def test_info_json_textbook_models(model):
    """Hypothesis (issue: 'info --model duffing --json -> AttributeError DuffingParams has no
    attribute module', also lorenz, mathieu): info --json works for the textbook models."""
    args = ["info", "--model", model, "--json"]
    res = cli(args)
    check(res, args)
    assert res.exit_code == 0, res.stderr
    assert json.loads(res.stdout)["model"] == model


@pytest.mark.parametrize("cmd", ("simulate", "classify", "poincare", "spectrum"))
@pytest.mark.parametrize("model", TEXTBOOK)
def test_plot_textbook_models(tmp_path, cmd, model):
    """Hypothesis (issue: '--plot with those three models on simulate, classify, poincare and
    spectrum -> AttributeError kappa'): the figure is written, a PNG of more than 10 kB."""
    args = small(cmd, model, "--plot", "fig.png")
    res = cli(args, tmp_path)
    check(res, args)
    assert res.exit_code == 0, res.stderr
    png = tmp_path / "fig.png"
    assert png.is_file() and png.stat().st_size > 10_000
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("cmd", ("limit", "bifurcation"))
def test_lorenz_has_no_forcing(tmp_path, cmd):
    """Hypothesis (issue: 'limit --model lorenz returns a limit; bifurcation --model lorenz
    sweeps an omega_h that Lorenz ignores'): both are refused in one line that says why."""
    args = small(cmd, "lorenz")
    refused(cli(args, tmp_path), args, "lorenz", "Lorenz", "omega_h", "forcing")
    assert not [f for f in outputs(tmp_path) if f.endswith(".h5")]


# ----------------------------------------------------------------------------- output paths
@pytest.mark.parametrize("cmd", ("simulate", "classify", "poincare", "spectrum",
                                 "bifurcation"))
def test_unwritable_plot_refused_before_work(tmp_path, cmd):
    """Hypothesis (issue: '--plot /proc/x.png: tracebacks, and campaigns fail only after
    computing every point'): refused with exit 2 in one line naming the path, before any
    result is written."""
    extra = ("--out", "rec.h5") if cmd == "simulate" else ()
    args = small(cmd, "sdof", *extra, "--plot", "/proc/x.png")
    refused(cli(args, tmp_path), args, "/proc/x.png", "--plot")
    assert outputs(tmp_path) == []


@pytest.mark.parametrize("cmd", ("simulate", "bifurcation", "map", "limit"))
def test_unwritable_out_refused_before_work(tmp_path, cmd):
    """Hypothesis (issue: '--out /proc/x.h5 (the lock file)': traceback): refused with exit
    2 in one line naming the path, before any work."""
    extra = ("--over", "zeta=0.05:0.1:2") if cmd == "limit" else ()
    args = small(cmd, "sdof", *extra, "--out", "/proc/x.h5")
    refused(cli(args, tmp_path), args, "/proc/x.h5", "--out")
    assert outputs(tmp_path) == []


@pytest.mark.parametrize("cmd", ("simulate", "bifurcation"))
def test_empty_out_refused(tmp_path, cmd):
    """Hypothesis (issue: '--out \"\"': traceback): an empty output path is refused with exit 2
    in one line naming --out, before any work."""
    args = small(cmd, "sdof", "--out", "")
    refused(cli(args, tmp_path), args, "--out", "out")
    assert outputs(tmp_path) == []


@pytest.mark.parametrize("cmd", ("simulate", "spectrum", "bifurcation"))
def test_unsupported_plot_format_refused(tmp_path, cmd):
    """Hypothesis (issue: '--plot out.txt (unsupported format)': traceback after the work):
    refused with exit 2 in one line naming the path or --plot, and nothing is written."""
    args = small(cmd, "sdof", "--plot", "out.txt")
    refused(cli(args, tmp_path), args, "out.txt", "--plot")
    assert outputs(tmp_path) == []


@pytest.mark.parametrize("cmd", ("simulate", "poincare"))
def test_empty_plot_refused(tmp_path, cmd):
    """Hypothesis (issue: '--plot \"\" writes a hidden ./.png'): refused with exit 2 in one
    line naming --plot, and no hidden file appears."""
    args = small(cmd, "sdof", "--plot", "")
    refused(cli(args, tmp_path), args, "--plot", "plot")
    assert not (tmp_path / ".png").exists()
    assert outputs(tmp_path) == []


# ----------------------------------------------------------------------------- malformed specs
SPEC_CASES = {
    'tol = "x"': (_mutate(("analysis", "tol"), '"x"'), ("tol",)),
    'start = "a"': (_mutate(("axes", "start"), '"a"'), ("start",)),
    "limit_range = [1.0]": (_mutate(("analysis", "limit_range"), "[1.0]"), ("limit_range",)),
    "model = 5": (_mutate(("campaign", "model"), "5"), ("model",)),
    "axes = [1, 2]": ("axes = [1, 2]\n" + SPEC_OK.split("[[axes]]")[0], ("axes",)),
    'campaign = "x"': ('campaign = "x"\n' + SPEC_OK.split("[campaign]")[1].split("\n", 3)[3],
                       ("campaign",)),
    # with random starts (initial_conditions > 1), where the seed is used: the case
    'seed = "x"': (_mutate(("sweep", "seed"), '"x"').replace("initial_conditions = 1",
                                                             "initial_conditions = 2"),
                   ("seed",)),
    "seed = -1": (_mutate(("sweep", "seed"), "-1").replace("initial_conditions = 1",
                                                           "initial_conditions = 2"),
                  ("seed",)),
    'lyapunov = "yes"': (_mutate(("analysis", "lyapunov"), '"yes"'), ("lyapunov",)),
    "tol = true": (_mutate(("analysis", "tol"), "true"), ("tol",)),
}


@pytest.mark.parametrize("what", sorted(SPEC_CASES))
def test_malformed_spec_refused_naming_field(tmp_path, what):
    """Hypothesis (issue: 'malformed specs give tracebacks, though docs/campaigns.md promises
    one line that names the field'; seed errors 'raised inside a worker after the file was
    created'; lyapunov = "yes" and tol = true 'are accepted'): refused with exit 2 in one line
    naming the field, before any campaign file is written."""
    text, names = SPEC_CASES[what]
    (tmp_path / "spec.toml").write_text(text)
    args = ["campaign", "run", "spec.toml", "--workers", "1", "-q"]
    refused(cli(args, tmp_path), args, *names)
    assert outputs(tmp_path) == []


def test_binary_spec_refused(tmp_path):
    """Hypothesis (issue: 'a binary file' as a spec gives a traceback): refused with exit 2 in
    one line naming the file."""
    (tmp_path / "spec.toml").write_bytes(bytes(range(256)) * 4)
    args = ["campaign", "run", "spec.toml", "--workers", "1", "-q"]
    refused(cli(args, tmp_path), args, "spec.toml")
    assert outputs(tmp_path) == []


def test_axes_string_message_names_axes(tmp_path):
    """Hypothesis (issue: 'axes = "omega_h" -> one or two axes, not 7' is misleading): the
    line names the axes field and does not count the letters of the string."""
    (tmp_path / "spec.toml").write_text('axes = "omega_h"\n' + SPEC_OK.split("[[axes]]")[0])
    args = ["campaign", "run", "spec.toml", "--workers", "1", "-q"]
    line = refused(cli(args, tmp_path), args, "axes")
    assert "not 7" not in line


def test_bifurcation_stop_inf_message(tmp_path):
    """Hypothesis (issue: '--stop inf -> values <= 0' is misleading): refused with exit 2 in
    one line that names --stop (or the value inf), not 'values <= 0'."""
    args = small("bifurcation", "sdof", "--stop", "inf")
    line = refused(cli(args, tmp_path), args, "stop", "inf")
    assert "<= 0" not in line


# ----------------------------------------------------------------------------- accepted nonsense
NONSENSE = [
    (small("classify", "sdof", "--tol", "0"), ("tol",)),
    (small("classify", "sdof", "--tol", "-1"), ("tol",)),
    (small("classify", "sdof", "--tol", "nan"), ("tol",)),
    (small("classify", "sdof", "--max-period", "0"), ("max-period", "max_period")),
    (small("classify", "sdof", "--max-period", "-2"), ("max-period", "max_period")),
    (small("limit", "sdof", "--record", "0"), ("record",)),
    (small("spectrum", "sdof", "--peaks", "-1"), ("peaks",)),
    (small("poincare", "sdof", "--section", "hyperplane", "--level", "nan"), ("level",)),
    (small("poincare", "sdof", "--level", "nan"), ("level",)),
    (["info", "--set", "T2=1e308", "--json"], ("T2",)),
    # found by the property tests: a bad option checked only after a run that diverges, and a
    # sweep over an empty range that failed in its figure
    (["spectrum", "--model", "duffing", "--periods", "2", "--transient", "0", "--window", "",
      "--set", "alpha=-578", "--json"], ("window",)),
    (["spectrum", "--model", "duffing", "--periods", "2", "--transient", "0", "--observable",
      "zz", "--set", "alpha=-578", "--json"], ("observable",)),
    (["bifurcation", "--points", "3", "--transient", "2", "--record", "2", "--workers", "1",
      "-q", "--start", "1.0", "--stop", "1.0", "--json"], ("omega_h", "empty")),
]


@pytest.mark.parametrize("args,names", NONSENSE, ids=[" ".join(a[:1] + a[-2:]) for a, _ in
                                                     NONSENSE])
def test_accepted_nonsense_refused(tmp_path, args, names):
    """Hypothesis (issue: classify --tol 0|-1|nan and --max-period 0|-2 call a period-1 orbit
    quasi-periodic; limit --record 0 finds no limit; spectrum --peaks -1 and poincare --level
    nan are accepted; info --set T2=1e308 prints inf/nan with RuntimeWarnings): each is
    refused with exit 2 in one line naming the option or parameter."""
    refused(cli(args, tmp_path), args, *names)


WORKER_CMDS = {
    "bifurcation": lambda: small("bifurcation", "sdof"),
    "map": lambda: small("map", "sdof"),
    "limit --over": lambda: small("limit", "sdof", "--over", "zeta=0.05:0.1:2", "--out",
                                  "chart.h5"),
    "campaign run": lambda: ["campaign", "run", "spec.toml", "-q"],
    "campaign resume": lambda: ["campaign", "resume", "camp.h5", "-q"],
}


@pytest.mark.parametrize("workers", ("0", "-1"))
@pytest.mark.parametrize("cmd", sorted(WORKER_CMDS))
def test_workers_zero_or_negative_refused(campaign_files, tmp_path, cmd, workers):
    """Hypothesis (issue: '--workers 0 or -1 runs anyway'): refused with exit 2 in one line
    naming --workers, before any work (a resumed file is unchanged)."""
    (tmp_path / "spec.toml").write_text(SPEC_OK)
    shutil.copy(campaign_files["unfinished"], tmp_path / "camp.h5")
    before = set(outputs(tmp_path))
    h = digest(tmp_path / "camp.h5")
    args = [*WORKER_CMDS[cmd](), "--workers", workers]
    # the smalls' '--workers 1' is replaced by the value under test
    for i in range(len(args) - 2):
        if args[i] == "--workers" and args[i + 1] == "1":
            del args[i:i + 2]
            break
    refused(cli(args, tmp_path), args, "workers")
    assert set(outputs(tmp_path)) == before
    assert digest(tmp_path / "camp.h5") == h


def test_mathieu_decay_is_a_fixed_point():
    """Hypothesis (issue: 'a Mathieu response that decays to 1e-14 is labelled quasi-periodic,
    where it should be a fixed point'): the default damped Mathieu oscillator is classified as
    a fixed point (an equilibrium), not quasi-periodic or chaotic."""
    args = ["classify", "--model", "mathieu", "--json", "--no-lyapunov"]
    res = cli(args)
    check(res, args)
    assert res.exit_code == 0, res.stderr
    label = json.loads(res.stdout)["label"]
    assert "quasi" not in label and "chaotic" not in label, label
    assert any(w in label for w in ("fixed", "equilibrium")), label


# ----------------------------------------------------------------------------- divergence
DIVERGE = ("--set", "beta=-1", "--set", "gamma=5")


@pytest.mark.parametrize("cmd", ("simulate", "classify"))
def test_divergence_exits_1(tmp_path, cmd):
    """Hypothesis (issue: 'simulate exits 1, but classify exits 0 with diverged'): a diverging
    Duffing oscillator (softening spring, strong forcing) exits 1 with one line on both."""
    args = small(cmd, "duffing", *DIVERGE, "--json")
    res = cli(args, tmp_path)
    line = check(res, args)
    assert res.exit_code == 1, f"exit {res.exit_code}: {res.stdout[:300]}"
    assert "diverge" in line


def test_campaign_summary_names_diverged_points(tmp_path):
    """Hypothesis (issue: 'campaign summaries show diverged points as pending/failed'): a sweep
    whose points all diverge goes on, and its summary calls them diverged."""
    args = small("bifurcation", "duffing", *DIVERGE, "--out", "d.h5", "--json")
    res = cli(args, tmp_path)
    check(res, args)
    assert (tmp_path / "d.h5").exists(), res.stderr
    show = ["campaign", "show", "d.h5", "--json"]
    res = cli(show, tmp_path)
    check(res, show)
    assert res.exit_code == 0, res.stderr
    assert "pending/failed" not in res.stdout
    assert "diverged" in res.stdout


def test_large_finite_sdof_response_is_not_diverged(tmp_path):
    """Hypothesis (issue: 'a large but finite sdof response above the bound of 1e6 is called
    diverged; the bound should scale with the problem'): a mean force of 1e7 (a static
    deflection of 1e7 half gaps) is simulated, exit 0, status ok."""
    args = small("simulate", "sdof", "--set", "F_m=1e7", "--json")
    res = cli(args, tmp_path)
    check(res, args)
    assert res.exit_code == 0, res.stderr
    assert json.loads(res.stdout)["status"] == "ok"


# ----------------------------------------------------------------------------- interrupts
def _interrupted(tmp_path, sig, group: bool, workers="2", when="camp.h5.journal"):
    args = ["bifurcation", "--points", "40", "--transient", "800", "--workers", workers,
            "--out", "camp.h5", "-q"]
    env = dict(os.environ, MPLBACKEND="Agg")
    # SIGINT back to its default in the child: a suite started as a background job of a
    # non-interactive shell inherits SIGINT ignored, and so would the command under test
    proc = subprocess.Popen([sys.executable, *_entry(), *args], cwd=tmp_path, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            stdin=subprocess.DEVNULL, start_new_session=True, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    # poll for state, not a fixed sleep (a loaded machine starts the workers late): the
    # signal lands once the first point is journaled, the workers running
    journal = tmp_path / when
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and proc.poll() is None and not (
            journal.exists() and journal.stat().st_size > 0):
        time.sleep(0.02)
    assert proc.poll() is None, f"finished before the signal: {proc.communicate()}"
    (os.killpg if group else os.kill)(proc.pid, sig)
    try:
        out, err = proc.communicate(timeout=30)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        pytest.fail("no exit within 30 s of the signal")
    # communicate() returned at the end of stderr: every process that holds it (the
    # orphaned workers and the resource tracker, which reports leaked semaphores when its
    # parent dies) has exited or closed it, so its report, if any, is in ``err``
    return proc.returncode, out, err


@pytest.mark.parametrize("sig,group", [(signal.SIGINT, True), (signal.SIGINT, False),
                                       (signal.SIGTERM, False)],
                         ids=["ctrl-c", "sigint-parent", "sigterm"])
def test_interrupt_names_resume(tmp_path, sig, group):
    """Hypothesis (issue: Ctrl-C prints a 22-line worker traceback, SIGINT to the parent exits
    silently, SIGTERM is not handled, none says 'cfdyn campaign resume FILE'): each stops the
    workers and prints one line naming 'cfdyn campaign resume camp.h5', with no traceback and
    no leaked semaphore; the file then opens."""
    rc, _out, err = _interrupted(tmp_path, sig, group)
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert "Traceback" not in err, err[-3000:]
    assert "leaked semaphore" not in err and "Warning" not in err, err
    assert rc != 0
    assert len(lines) == 1, err
    assert "cfdyn campaign resume" in lines[0] and "camp.h5" in lines[0], lines[0]
    status = ["campaign", "status", "camp.h5", "--json"]
    res = cli(status, tmp_path)
    check(res, status)
    assert res.exit_code == 0


def test_ctrl_c_while_the_workers_start_is_one_line(tmp_path):
    """Ctrl-C to the process group as soon as the campaign file exists, while the pool's
    workers are being spawned (issue: a multiprocessing/spawn.py traceback came first): one
    line naming the resume, no traceback."""
    rc, _out, err = _interrupted(tmp_path, signal.SIGINT, True, when="camp.h5")
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert rc == 130 and "Traceback" not in err, err[-3000:]
    assert len(lines) == 1 and "cfdyn campaign resume" in lines[0], err


def test_sigkill_leaks_no_semaphore(tmp_path):
    """Hypothesis (issue: 'SIGKILLed runs print leaked semaphore objects'): a campaign killed
    with SIGKILL leaves no 'leaked semaphore' report behind."""
    rc, _out, err = _interrupted(tmp_path, signal.SIGKILL, False)
    assert rc == -signal.SIGKILL
    assert "leaked semaphore" not in err, err
