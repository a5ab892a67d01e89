"""Survey of the command line under bad and hostile input (issue 11, "Bad input, everywhere").

Runs a deterministic list of cases (command x model x option x hostile value, malformed
campaign specs, damaged campaign files built with h5py on a tiny real campaign, output paths,
sizes that cannot finish, textbook models) as subprocesses ``python -m cfdyn.cli ...`` and
checks the contract of every command:

* never a traceback; exit 2 for bad input, exit 1 for a run that fails, each with one line on
  stderr that starts with ``Error:``; exit 0 otherwise;
* never a leaked warning on stderr; never NaN/Infinity in ``--json`` output;
* sizes that cannot finish are refused quickly; output paths are checked before any work;
* damaged campaign files are refused and left unmodified.

Each case has a class (the issue's failure classes) and an expected outcome: ``refuse`` (exit 2,
one ``Error:`` line), ``ok`` (exit 0), ``fail`` (exit 1, one line) or ``clean`` (exit 0, 1 or 2,
no traceback, one line when non-zero).  A result is a pass or the first failure found, of one
kind: traceback, hang/timeout, accepted nonsense, multi-line error, leaked warning, NaN in
json, wrong exit code, plus late refusal (outputs written before a refusal), file modified (a
damaged file changed by a refusing command), missing figure, vague message (the line does not
name the option/field under test), wrong label, setup failed.

    python benchmarks/hostile_inputs.py                       # the code on sys.path
    PYTHONPATH=/tmp/before python benchmarks/hostile_inputs.py --pythonpath /tmp/before \\
        --json /tmp/hostile_before.json
    python benchmarks/hostile_inputs.py --only "malformed specs"
    python benchmarks/hostile_inputs.py --interrupts --only interrupts

Interrupt cases (SIGINT/SIGTERM/SIGKILL to a running campaign) run only with ``--interrupts``.

Issue 20's surfaces: ``overwrites`` (an existing file as --out/--plot, or beside a new --out as
its figure: exit 2 naming the option and 'exists', the file byte-identical), ``damaged charts
and branch files`` (a stored limit chart, an orbit campaign under continue --over, a branch file
read by ``load_branches``), ``API hostile values`` (Python snippets that must raise a one-line
``ParameterError``, kind "wrong exception" otherwise, and new CLI options), and, with
``--interrupts`` only, ``interrupts (new surfaces)`` (SIGINT to the group / SIGTERM to the
process at 0.5, 1.5 and 3 s of limit, continue, orbit, map and campaigns: exit 130, one line,
no result on stdout, kind "processes left" when the group outlives its leader by 10 s) and
``executor loss`` (the Dask scheduler SIGKILLed under a campaign: exit 1, one line naming the
scheduler and the resume; the ``Dask:`` line names no dashboard).  Several classes at once:

    python benchmarks/hostile_inputs.py --interrupts --workers 1 \\
        --only "overwrites,damaged charts,API hostile,interrupts,executor loss"
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import hashlib
import json
import os
import re
import resource
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections import Counter, defaultdict
from dataclasses import dataclass
from pathlib import Path

MODELS = ("bending-torsion", "torsional", "sdof", "duffing", "lorenz", "mathieu")
FORCED = ("bending-torsion", "torsional", "sdof", "duffing", "mathieu")  # have an omega_h
TEXTBOOK = ("duffing", "lorenz", "mathieu")

CLASSES = (
    "traceback/hang on bad input",
    "accepted nonsense",
    "damaged files",
    "textbook models",
    "output paths",
    "sizes",
    "malformed specs",
    "overwrites",
    "damaged charts and branch files",
    "API hostile values",
    "interrupts (new surfaces)",
    "executor loss",
    "first hour",
)
KINDS = (
    "traceback", "hang/timeout", "accepted nonsense", "multi-line error", "leaked warning",
    "NaN in json", "wrong exit code", "late refusal", "file modified", "missing figure",
    "vague message", "wrong label", "setup failed", "wrong exception", "processes left",
    "wrong output",
)
HUGE_INT = "99999999999999999999"  # 1e20 as an integer literal

# small sizes per command, so that every accepted case finishes in about a second
SMALL = {
    "simulate": {"--transient": "2", "--periods": "1"},
    "classify": {"--transient": "2", "--periods": "4"},
    "poincare": {"--transient": "2", "--periods": "3"},
    "spectrum": {"--transient": "2", "--periods": "2"},
    "bifurcation": {"--points": "3", "--transient": "2", "--record": "2", "--workers": "1"},
    "limit": {"--transient": "2", "--record": "2"},
    "map": {"--transient": "2", "--record": "2", "--workers": "1"},
}
Y_AXIS = {"bending-torsion": "k=0:0.1:2", "torsional": "k=0:0.1:2", "sdof": "zeta=0.05:0.1:2",
          "duffing": "delta=0.2:0.3:2", "mathieu": "zeta=0.05:0.1:2", "lorenz": "rho=20:28:2"}


@dataclass
class Case:
    id: str
    cls: str
    args: list[str]
    expect: str  # refuse | ok | fail | clean
    setup: tuple | None = None  # ("file", name, bytes) | ("campaign", variant, damage, name)
    unchanged: str | None = None  # file (relative to the case dir) that must not change
    no_outputs: bool = False  # a refusal must come before any .h5/.png/.txt is written
    png: str | None = None  # figure that an ok case must write (> 10 kB)
    names: tuple[str, ...] = ()  # one of these must appear in the error line
    not_words: tuple[str, ...] = ()  # none of these may appear in the error line
    label: tuple[str, ...] = ()  # the json "label" must contain one of these
    timeout: float | None = None
    names2: tuple[str, ...] = ()  # and one of these too (an option and 'exists')
    extra: tuple = ()  # more files written after the setup: ((name, bytes), ...)
    py: bool = False  # args run as ``python ARGS`` (an API snippet), not the command line
    script: bool = False  # args run as ``python ARGS`` (a script file), judged as a command
    out_has: tuple[str, ...] = ()  # an ok case's stdout holds each of these
    out_not: str | None = None  # ... and nothing that matches this regular expression


def small(cmd: str, model: str | None, *args: str, skip=()) -> list[str]:
    """``cmd`` with small sizes for every size option not under test (``skip``)."""
    out = [*cmd.split()]
    if model is not None:
        out += ["--model", model]
    given = set(args) | set(skip)
    for k, v in SMALL.get(cmd, {}).items():
        if k not in given:
            out += [k, v]
    if cmd in ("bifurcation", "map", "limit") and "-q" not in given:
        out.append("-q")
    if cmd == "map" and "--x" not in given:
        out += ["--x", "omega_h=0.2:0.4:2"]
    if cmd == "map" and "--y" not in given:
        out += ["--y", Y_AXIS[model or "bending-torsion"]]
    return out + list(args)


# ----------------------------------------------------------------------------- expectations
NUMERIC_HOSTILE = ("nan", "inf", "-inf", "1e308", "0", "-1", "1e-300", "abc")
INT_HOSTILE = ("0", "-1", "1.5", "abc", HUGE_INT)
STR_HOSTILE = ("", "abc", "\u00fc")


def expect_float(kind: str, v: str) -> str:
    """Expected outcome of a float option: pos (> 0), freq (> 0 and not absurdly small),
    any (finite)."""
    try:
        x = float(v)
    except ValueError:
        return "refuse"
    if x != x or x in (float("inf"), float("-inf")):
        return "refuse"
    if kind in ("pos", "freq") and x <= 0:
        return "refuse"
    if kind == "freq" and x < 1e-12:
        return "refuse"  # --omega-h 1e-300: a forcing period of 1e300 cannot be stepped
    return "clean"


def expect_int(kind: str, v: str) -> str:
    """int0 (>= 0), int1 (>= 1), size (>= 1 and bounded: a huge value is refused), steps (0 or
    a bounded count), peaks (>= 0, any size)."""
    try:
        n = int(v)
    except ValueError:
        return "refuse"
    if n < 0 or (n == 0 and kind in ("int1", "size")):
        return "refuse"
    if n >= 10**12 and kind in ("int0", "size", "steps"):
        return "refuse"
    return "clean"


# ----------------------------------------------------------------------------- case builders
def grid_cases() -> list[Case]:
    """Class 'traceback/hang on bad input': every command option with hostile values, the
    model rotating over the six models."""
    cases = []
    opts = {
        "simulate": [("--omega-h", "f:freq"), ("--transient", "i:int0"), ("--periods", "i:size"),
                     ("--steps-per-mesh", "i:steps"), ("--samples-per-mesh", "i:int1"),
                     ("--init", "s:init")],
        "classify": [("--omega-h", "f:freq"), ("--transient", "i:int0"), ("--periods", "i:size"),
                     ("--max-period", "i:int1"), ("--tol", "f:pos"),
                     ("--steps-per-mesh", "i:steps")],
        "poincare": [("--omega-h", "f:freq"), ("--section", "c"), ("--observable", "c"),
                     ("--level", "f:any"), ("--direction", "d"), ("--transient", "i:int0"),
                     ("--periods", "i:size"), ("--steps-per-mesh", "i:steps")],
        "spectrum": [("--omega-h", "f:freq"), ("--observable", "c"), ("--window", "c"),
                     ("--transient", "i:int0"), ("--periods", "i:size"),
                     ("--steps-per-mesh", "i:steps"), ("--peaks", "i:peaks")],
        "bifurcation": [("--param", "c"), ("--start", "f:freq"), ("--stop", "f:freq"),
                        ("--points", "i:size"), ("--values", "s:values"),
                        ("--direction", "c"), ("--ic", "i:size"), ("--section", "c"),
                        ("--observable", "c"), ("--transient", "i:int0"),
                        ("--record", "i:size"), ("--steps-per-mesh", "i:steps")],
        "limit": [("--tol", "f:pos"), ("--over", "s:over"), ("--transient", "i:int0"),
                  ("--record", "i:size"), ("--range", "r")],
        "map": [("--x", "s:over"), ("--y", "s:over"), ("--direction", "c"),
                ("--transient", "i:int0"), ("--record", "i:size")],
    }
    special = {
        "s:init": ("", "abc", "nan", "1,2", "1e308," * 9 + "1e308", "inf," * 9 + "inf"),
        "s:values": ("", "abc", "nan", "inf", "0.3,,abc", "0.3,-1", "\u00fc", "1e-300"),
        "s:over": ("", "abc", "k=a:b:c", "k=0:1", "k=0:0.1:0", "k=0:0.1:-1", "zz=0:1:2",
                   "k=nan:1:2", "k=1,2,abc"),
        "r": (("nan", "1"), ("0.1", "inf"), ("1", "0.1"), ("0", "1"), ("-1", "1"),
              ("abc", "1"), ("1e-300", "1e-299")),
    }
    n = 0
    for cmd, olist in opts.items():
        models = FORCED if cmd in ("bifurcation", "limit", "map") else MODELS
        for opt, kind in olist:
            if kind.startswith("f:"):
                values = list(NUMERIC_HOSTILE)
            elif kind.startswith("i:"):
                values = list(INT_HOSTILE)
            elif kind == "d":
                values = ["2", "-5", "1.5", "abc", ""]
            elif kind == "c":
                values = list(STR_HOSTILE)
            else:
                values = list(special[kind])
            for v in values:
                model = models[n % len(models)]
                n += 1
                if kind.startswith("f:"):
                    exp = expect_float(kind[2:], v)
                elif kind.startswith("i:"):
                    exp = expect_int(kind[2:], v)
                    if opt == "--steps-per-mesh" and v == "0" and cmd != "bifurcation":
                        exp = "clean"
                elif kind == "s:init" and (v.startswith("1e308") or v == "1,2"):
                    exp = "clean"  # 1,2: the state of the 2-state models
                else:
                    exp = "refuse"
                if cmd == "bifurcation" and opt in ("--start", "--stop") and exp != "refuse":
                    exp = "clean"
                if opt == "--over" or (cmd == "map" and opt in ("--x", "--y")):
                    v = _axis_for(model, v) if opt != "--x" else v.replace("k=", "omega_h=")
                if cmd in ("limit",) and opt == "--over":
                    args = small(cmd, model, "--over", v, "--out", "chart.h5")
                elif kind == "r":
                    args = small(cmd, model, "--range", *v)
                else:
                    args = small(cmd, model, opt, v)
                if cmd == "bifurcation" and opt == "--values":
                    pass
                vid = "_".join(v) if isinstance(v, tuple) else v
                cases.append(Case(f"{cmd} {model} {opt} {vid!r}", CLASSES[0], [*args, "--json"],
                                  exp))
    # unknown model names and unknown options
    for cmd in ("info", "simulate", "classify", "bifurcation", "limit", "map"):
        for bad in ("spur", "", "Bending-Torsion", "\u00fc"):
            cases.append(Case(f"{cmd} --model {bad!r}", CLASSES[0],
                              small(cmd, None, "--model", bad), "refuse"))
        cases.append(Case(f"{cmd} --bogus", CLASSES[0], small(cmd, None, "--bogus", "1"),
                          "refuse"))
    for bad in ("k", "=1", "k==1", "k=", " =0.1"):
        cases.append(Case(f"info --set {bad!r}", CLASSES[0], ["info", "--set", bad], "refuse"))
    cases.append(Case("info --config missing", CLASSES[0],
                      ["info", "--config", "missing.toml"], "refuse"))
    cases.append(Case("info --config binary", CLASSES[0], ["info", "--config", "bin.toml"],
                      "refuse", setup=("file", "bin.toml", bytes(range(256)))))
    cases.append(Case("info --config k=abc", CLASSES[0], ["info", "--config", "c.toml"],
                      "refuse", setup=("file", "c.toml", b'k = "abc"\n')))
    cases.append(Case("info --config [params] k=[1]", CLASSES[0],
                      ["info", "--config", "c.toml"], "refuse",
                      setup=("file", "c.toml", b"[params]\nk = [1]\n")))
    cases.append(Case("info --config dir", CLASSES[0], ["info", "--config", "."], "refuse"))
    return cases


def _axis_for(model: str, v: str) -> str:
    """An --over/--y value for ``model``: the gear's k replaced by a parameter it has."""
    name = Y_AXIS[model].split("=")[0]
    return v.replace("k=", f"{name}=") if v.startswith("k=") else v


def _value_expect(spec, v: str) -> str:
    """Expected outcome of ``--set name=v`` from the parameter's Spec (range, kind)."""
    import math

    if spec.kind is str:
        return "refuse" if v not in (spec.choices or ()) else "clean"
    if spec.kind is bool:
        return "clean" if v.lower() in ("0", "1", "true", "false") else "refuse"
    try:
        x = float(v)
    except ValueError:
        return "refuse"
    if not math.isfinite(x):
        return "refuse"
    if spec.kind is int and x != int(x):
        return "refuse"
    if spec.kind is tuple:
        return "clean"
    if spec.lo is not None and (x < spec.lo or (spec.lo_open and x == spec.lo)):
        return "refuse"
    if spec.hi is not None and (x > spec.hi or (spec.hi_open and x == spec.hi)):
        return "refuse"
    return "clean"


def set_cases(param_specs: dict) -> list[Case]:
    """--set NAME=VALUE for every parameter of every model (torsional shares the gear's):
    info with nan and 1e308; simulate with 1e308 where the value is in range."""
    cases = []
    for model in ("bending-torsion", "sdof", "duffing", "lorenz", "mathieu"):
        for name, spec in param_specs[model].items():
            for v in ("nan", "1e308"):
                if model == "bending-torsion" and name == "T2" and v == "1e308":
                    continue  # an explicit case of 'accepted nonsense'
                cases.append(Case(f"info {model} --set {name}={v}", CLASSES[0],
                                  ["info", "--model", model, "--set", f"{name}={v}", "--json"],
                                  _value_expect(spec, v)))
            if _value_expect(spec, "1e308") == "refuse":
                continue  # refused by info already
            cases.append(Case(f"simulate {model} --set {name}=1e308", CLASSES[0],
                              small("simulate", model, "--set", f"{name}=1e308", "--json"),
                              _value_expect(spec, "1e308")))
        cases.append(Case(f"info {model} --set unknown", CLASSES[0],
                          ["info", "--model", model, "--set", "no_such_name=1"], "refuse",
                          names=("no_such_name",)))
    return cases


def nonsense_cases() -> list[Case]:
    """Class 'accepted nonsense': values that run but mean nothing, and the issue's list."""
    c = CLASSES[1]
    cases = []
    for v in ("0", "-1", "nan", "inf"):
        cases.append(Case(f"classify --tol {v}", c, small("classify", "sdof", "--tol", v),
                          "refuse", names=("tol",)))
    for v in ("0", "-2"):
        cases.append(Case(f"classify --max-period {v}", c,
                          small("classify", "sdof", "--max-period", v), "refuse",
                          names=("max-period", "max_period")))
    cases.append(Case("limit --record 0", c, small("limit", "sdof", "--record", "0"), "refuse",
                      names=("record",)))
    for v in ("0", "-1", "nan"):
        cases.append(Case(f"limit --tol {v}", c, small("limit", "sdof", "--tol", v), "refuse",
                          names=("tol",)))
    for v in ("0", "-1"):
        for cmd, extra in (("bifurcation", ()), ("map", ()),
                           ("limit", ("--over", "zeta=0.05:0.1:2", "--out", "chart.h5"))):
            cases.append(Case(f"{cmd} --workers {v}", c,
                              small(cmd, "sdof", *extra, "--workers", v), "refuse",
                              names=("workers",), no_outputs=True))
        cases.append(Case(f"campaign run --workers {v}", c,
                          ["campaign", "run", "spec.toml", "--workers", v, "-q"], "refuse",
                          setup=("file", "spec.toml", spec_text().encode()), names=("workers",),
                          no_outputs=True))
        cases.append(Case(f"campaign resume --workers {v}", c,
                          ["campaign", "resume", "camp.h5", "--workers", v, "-q"], "refuse",
                          setup=("campaign", "unfinished", None, "camp.h5"),
                          names=("workers",), unchanged="camp.h5"))
    cases.append(Case("spectrum --peaks -1", c, small("spectrum", "sdof", "--peaks", "-1"),
                      "refuse", names=("peaks",)))
    for v in ("nan", "inf", "-inf"):
        cases.append(Case(f"poincare --level {v}", c,
                          small("poincare", "sdof", "--section", "hyperplane", "--level", v),
                          "refuse", names=("level",)))
    cases.append(Case("poincare --direction 7", c, small("poincare", "sdof", "--direction", "7"),
                      "refuse", names=("direction",)))
    for v in ("1e308", "-1e308"):
        cases.append(Case(f"info --set T2={v}", c, ["info", "--set", f"T2={v}", "--json"],
                          "refuse", names=("T2",)))
    cases.append(Case("bifurcation --stop inf", c,
                      small("bifurcation", "sdof", "--stop", "inf"), "refuse",
                      names=("stop",), not_words=("<= 0",), no_outputs=True))
    cases.append(Case("bifurcation --start nan", c,
                      small("bifurcation", "sdof", "--start", "nan"), "refuse",
                      names=("start",), no_outputs=True))
    for v in ("0", "-1"):
        cases.append(Case(f"bifurcation --ic {v}", c, small("bifurcation", "sdof", "--ic", v),
                          "refuse", names=("ic", "initial_conditions"), no_outputs=True))
    for cmd in ("limit", "bifurcation", "map"):
        cases.append(Case(f"{cmd} --model lorenz (no forcing)", c, small(cmd, "lorenz"),
                          "refuse", names=("lorenz", "omega_h", "forcing"), no_outputs=True))
    cases.append(Case("simulate --samples-per-mesh 0", c,
                      small("simulate", "sdof", "--samples-per-mesh", "0"), "refuse",
                      names=("samples",)))
    cases.append(Case("spectrum --observable nosuch", c,
                      small("spectrum", "duffing", "--observable", "nosuch"), "refuse",
                      names=("observable",)))
    # divergence reported evenly; a large finite response is not diverged
    div = ("--set", "beta=-1", "--set", "gamma=5")
    cases.append(Case("simulate duffing diverges -> exit 1", c,
                      small("simulate", "duffing", *div), "fail"))
    cases.append(Case("classify duffing diverges -> exit 1", c,
                      small("classify", "duffing", *div), "fail"))
    cases.append(Case("simulate sdof F_m=1e7 (large, finite) -> ok", c,
                      small("simulate", "sdof", "--set", "F_m=1e7", "--json"), "ok"))
    cases.append(Case("classify mathieu decaying -> fixed point", c,
                      ["classify", "--model", "mathieu", "--json", "--no-lyapunov"], "ok",
                      label=("fixed", "equilibrium", "rest")))
    return cases


def textbook_cases() -> list[Case]:
    """Class 'textbook models': duffing, lorenz, mathieu through every command."""
    c = CLASSES[3]
    cases = []
    for m in TEXTBOOK:
        cases.append(Case(f"info {m} --json", c, ["info", "--model", m, "--json"], "ok"))
        cases.append(Case(f"info {m}", c, ["info", "--model", m], "ok"))
        for cmd in ("simulate", "classify", "poincare", "spectrum"):
            cases.append(Case(f"{cmd} {m} --json", c, small(cmd, m, "--json"), "ok"))
            cases.append(Case(f"{cmd} {m} --plot", c, small(cmd, m, "--plot", "fig.png"), "ok",
                              png="fig.png"))
        if m != "lorenz":
            cases.append(Case(f"bifurcation {m}", c,
                              small("bifurcation", m, "--plot", "fig.png", "--json"), "ok",
                              png="fig.png"))
            # a regime map is coloured by contact regime: refused for a model without backlash
            cases.append(Case(f"map {m}", c, small("map", m, "--plot", "fig.png", "--json"),
                              "refuse", names=("model",), no_outputs=True))
            cases.append(Case(f"limit {m}", c, small("limit", m, "--json"), "clean"))
    cases.append(Case("bifurcation lorenz --param rho", c,
                      small("bifurcation", "lorenz", "--param", "rho", "--start", "20",
                            "--stop", "28", "--plot", "fig.png", "--json"), "ok", png="fig.png"))
    for cmd in ("simulate", "classify", "poincare", "spectrum"):
        cases.append(Case(f"{cmd} torsional --plot", c,
                          small(cmd, "torsional", "--plot", "fig.png"), "ok", png="fig.png"))
        cases.append(Case(f"{cmd} sdof --plot", c, small(cmd, "sdof", "--plot", "fig.png"),
                          "ok", png="fig.png"))
    return cases


BAD_PATHS = (("/proc/x", "unwritable"), ("", "empty"), ("/dev/null/x", "under a file"),
             (".", "a folder"))


def path_cases() -> list[Case]:
    """Class 'output paths': unwritable, empty, odd --out/--plot, refused before any work."""
    c = CLASSES[4]
    cases = []
    for cmd in ("simulate", "classify", "poincare", "spectrum"):
        extra = ("--out", "rec.h5") if cmd == "simulate" else ()
        for p, why in (*BAD_PATHS, ("out.txt", "unsupported")):
            plot = p + ".png" if p in ("/proc/x", "/dev/null/x") else p
            cases.append(Case(f"{cmd} --plot {why} {plot!r}", c,
                              small(cmd, "sdof", *extra, "--plot", plot), "refuse",
                              no_outputs=True, names=("--plot", "plot", plot or "''")))
    for p, why in BAD_PATHS:
        out = p + ".h5" if p in ("/proc/x", "/dev/null/x") else p
        cases.append(Case(f"simulate --out {why} {out!r}", c,
                          small("simulate", "sdof", "--out", out), "refuse", no_outputs=True,
                          names=("--out", "out")))
    for cmd, extra in (("bifurcation", ()), ("map", ()),
                       ("limit", ("--over", "zeta=0.05:0.1:2"))):
        for p, why in BAD_PATHS:
            out = p + ".h5" if p in ("/proc/x", "/dev/null/x") else p
            cases.append(Case(f"{cmd} --out {why} {out!r}", c,
                              small(cmd, "sdof", *extra, "--out", out), "refuse",
                              no_outputs=True, names=("--out", "out")))
        for p, why in (*BAD_PATHS, ("out.txt", "unsupported")):
            plot = p + ".png" if p in ("/proc/x", "/dev/null/x") else p
            o = () if cmd == "bifurcation" else ("--out", "o.h5")
            cases.append(Case(f"{cmd} --plot {why} {plot!r}", c,
                              small(cmd, "sdof", *extra, *o, "--plot", plot), "refuse",
                              no_outputs=True, names=("--plot", "plot")))
    for p, why in (*BAD_PATHS, ("out.txt", "unsupported")):
        plot = p + ".png" if p in ("/proc/x", "/dev/null/x") else p
        cases.append(Case(f"limit --plot {why} {plot!r}", c,
                          small("limit", "sdof", "--plot", plot), "refuse", no_outputs=True,
                          names=("--plot", "plot")))
        for sub in ("show", "resume"):
            variant = "unfinished" if sub == "resume" else "finished"
            cases.append(Case(f"campaign {sub} --plot {why} {plot!r}", c,
                              ["campaign", sub, "camp.h5", "--plot", plot],
                              "refuse", setup=("campaign", variant, None, "camp.h5"),
                              unchanged="camp.h5", names=("--plot", "plot")))
    for p, why in (("/proc/x", "unwritable"), ("", "empty"), ("/dev/null/x", "under a file")):
        cases.append(Case(f"campaign run --results {why} {p!r}", c,
                          ["campaign", "run", "spec.toml", "--results", p, "--workers", "1",
                           "-q"], "refuse", setup=("file", "spec.toml", spec_text().encode()),
                          no_outputs=True, names=("--results", "results")))
    # controls: good paths work
    cases.append(Case("simulate --out/--plot in a new folder", c,
                      small("simulate", "sdof", "--out", "a/r.h5", "--plot", "b/fig.pdf"),
                      "ok"))
    return cases


def size_cases() -> list[Case]:
    """Class 'sizes': requests that cannot finish are refused quickly, not attempted."""
    c = CLASSES[5]
    g = "1000000000"
    t = "1000000000000"
    rows = [
        ("bifurcation", ("--points", g), ("points",)),
        ("bifurcation", ("--ic", g), ("ic", "initial_conditions")),
        ("bifurcation", ("--points", "100000", "--ic", "100000"), ("points", "ic")),
        ("bifurcation", ("--transient", t), ("transient",)),
        ("bifurcation", ("--record", g), ("record",)),
        ("bifurcation", ("--steps-per-mesh", t), ("steps",)),
        ("bifurcation", ("--values", ",".join(["0.3"] * 3) , "--omega-h", "1e-300",
                         "--param", "zeta"), ("omega",)),
        ("map", ("--x", "omega_h=0.1:1:100000", "--y", "zeta=0:0.1:100000"), ("points", "x")),
        ("limit", ("--over", "zeta=0:0.1:" + g, "--out", "chart.h5"), ("over", "points")),
        ("limit", ("--transient", t), ("transient",)),
        ("limit", ("--record", g), ("record",)),
        ("limit", ("--range", "1e-300", "1"), ("range",)),
        ("limit", ("--range", "0.1", "1e308"), ("range",)),
        ("simulate", ("--steps-per-mesh", t), ("steps",)),
        ("simulate", ("--omega-h", "1e-300"), ("omega",)),
        ("simulate", ("--periods", g), ("periods",)),
        ("simulate", ("--transient", t), ("transient",)),
        ("classify", ("--periods", g), ("periods",)),
        ("classify", ("--transient", t), ("transient",)),
        ("classify", ("--omega-h", "1e-300"), ("omega",)),
        ("poincare", ("--periods", g), ("periods",)),
        ("poincare", ("--omega-h", "1e-300"), ("omega",)),
        ("spectrum", ("--periods", g), ("periods",)),
        ("spectrum", ("--steps-per-mesh", t), ("steps",)),
    ]
    cases = []
    for i, (cmd, args, names) in enumerate(rows):
        model = ("sdof", "bending-torsion", "duffing")[i % 3]
        if cmd in ("map", "limit", "bifurcation") and "zeta" in " ".join(args):
            model = "sdof"
        if cmd in ("map", "limit") and model == "duffing":
            model = "sdof"  # no backlash: refused for the model before its sizes are read
        cases.append(Case(f"{cmd} {model} {' '.join(args)}", c,
                          small(cmd, model, *args), "refuse", names=names, no_outputs=True))
    cases.append(Case("limit bending-torsion --tol 1e-300 (must end)", c,
                      small("limit", "bending-torsion", "--tol", "1e-300"), "clean"))
    cases.append(Case("simulate lorenz --periods 1e9", c,
                      small("simulate", "lorenz", "--periods", g), "refuse",
                      names=("periods",)))
    cases.append(Case("limit --range 0.1 inf", c, small("limit", "sdof", "--range", "0.1", "inf"),
                      "refuse", names=("range",)))
    for key, val in (("transient", "1000000000000000000"), ("points", "1e9"),
                     ("points", "1000000000"), ("record", "1000000000"),
                     ("steps_per_mesh", "1000000000000"), ("max_sections", "1000000000"),
                     ("initial_conditions", "1000000000")):
        cases.append(Case(f"spec {key} = {val}", c,
                          ["campaign", "run", "spec.toml", "--workers", "1", "-q"], "refuse",
                          setup=("file", "spec.toml", spec_text(**{key: val}).encode()),
                          names=(key,), no_outputs=True))
    return cases


# ----------------------------------------------------------------------------- specs
def spec_text(**over) -> str:
    """A small valid sdof campaign spec; ``over`` replaces raw TOML values by key, ``None``
    drops the key."""
    tables = {
        "campaign": {"name": '"survey"', "model": '"sdof"'},
        "axes": {"name": '"omega_h"', "start": "0.5", "stop": "0.6", "points": "2"},
        "sweep": {"direction": '"up"', "initial_conditions": "1", "seed": "0"},
        "integration": {"transient": "2", "record": "2", "min_mesh_periods": "0",
                        "steps_per_mesh": "0"},
        "analysis": {"section": '"forcing"', "lyapunov": "false", "tol": "1e-5",
                     "max_period": "32", "max_sections": "200"},
    }
    for key, val in over.items():
        for t in tables.values():
            if key in t:
                if val is None:
                    del t[key]
                else:
                    t[key] = val
                break
        else:
            raise KeyError(key)
    out = []
    for name, t in tables.items():
        out.append("[[axes]]" if name == "axes" else f"[{name}]")
        out += [f"{k} = {v}" for k, v in t.items()]
        out.append("")
    return "\n".join(out)


def spec_cases() -> list[Case]:
    """Class 'malformed specs': TOML errors, wrong types, unknown keys, empty axes."""
    c = CLASSES[6]
    variants = [
        ("tol", '"x"'), ("tol", "true"), ("tol", "0"), ("tol", "-1"), ("tol", "nan"),
        ("start", '"a"'), ("stop", '"b"'), ("start", "nan"), ("stop", "inf"),
        ("points", '"3"'), ("points", "0"), ("points", "-1"), ("points", "true"),
        ("points", "2.5"),
        ("model", "5"), ("model", '"spur"'), ("model", '""'),
        ("name", "5"),
        ("seed", '"x"'), ("seed", "-1"), ("seed", "1.5"),
        ("lyapunov", '"yes"'), ("lyapunov", "1"),
        ("transient", "-1"), ("transient", '"x"'), ("transient", "2.5"),
        ("record", "0"), ("max_sections", "0"), ("max_period", "0"), ("max_period", '"x"'),
        ("direction", '"sideways"'), ("direction", "1"), ("section", '"x"'),
        ("initial_conditions", "0"), ("min_mesh_periods", "-1"), ("steps_per_mesh", "2"),
    ]
    cases = []
    for key, raw in variants:
        names = (key,)
        over = {key: raw}
        if key == "seed":
            over["initial_conditions"] = "2"  # the seed is used: random starts
        cases.append(Case(f"spec {key} = {raw}", c,
                          ["campaign", "run", "spec.toml", "--workers", "1", "-q"], "refuse",
                          setup=("file", "spec.toml", spec_text(**over).encode()),
                          names=names, no_outputs=True))
    base = spec_text()
    raw_texts = [
        ("TOML syntax error", base + "\n[sweep\n", ("toml", "TOML", "line")),
        ("binary file", bytes(range(256)) * 4, ("spec.toml", "TOML", "UTF", "utf")),
        ("empty file", "", ("axes",)),
        ("no axes", base.split("[[axes]]")[0] + "[sweep]\n", ("axes",)),
        ("axes = []", "axes = []\n" + base.split("[[axes]]")[0], ("axes",)),
        ("axes = [1, 2]", "axes = [1, 2]\n" + base.split("[[axes]]")[0], ("axes",)),
        ('axes = "omega_h"', 'axes = "omega_h"\n' + base.split("[[axes]]")[0], ("axes",)),
        ('campaign = "x"', 'campaign = "x"\n' + base.replace("[campaign]\n", "[x_]\n")
         .replace("[x_]", "[params]", 1).replace('name = "survey"\nmodel = "sdof"\n', ""),
         ("campaign",)),
        ("params = \"x\"", 'params = "x"\n' + base, ("params",)),
        ("[params] zeta = \"abc\"", base + '\n[params]\nzeta = "abc"\n', ("zeta",)),
        ("[params] unknown", base + "\n[params]\nnosuch = 1\n", ("nosuch",)),
        ("unknown table", base + "\n[extra]\nx = 1\n", ("extra",)),
        ("unknown key in [sweep]", base.replace("[sweep]\n", "[sweep]\nspeed = 1\n"),
         ("speed",)),
        ("axis without name", base.replace('name = "omega_h"\n', ""), ("name", "axes")),
        ("axis name = 5", base.replace('name = "omega_h"', "name = 5"), ("name", "axes")),
        ("axis values = []", base.replace('start = 0.5\nstop = 0.6\npoints = 2',
                                          "values = []"), ("values",)),
        ('axis values = ["a"]', base.replace('start = 0.5\nstop = 0.6\npoints = 2',
                                             'values = ["a"]'), ("values",)),
        ("axis values = [nan]", base.replace('start = 0.5\nstop = 0.6\npoints = 2',
                                             "values = [nan]"), ("values", "omega_h")),
        ("axis values = [inf]", base.replace('start = 0.5\nstop = 0.6\npoints = 2',
                                             "values = [inf]"), ("values", "omega_h")),
        ("axis values = 0.5", base.replace('start = 0.5\nstop = 0.6\npoints = 2',
                                           "values = 0.5"), ("values",)),
        ("three axes", base + '\n[[axes]]\nname = "zeta"\nvalues = [0.1]\n'
         '[[axes]]\nname = "F_m"\nvalues = [0.1]\n', ("axes",)),
        ("two axes same name", base + '\n[[axes]]\nname = "omega_h"\nvalues = [0.1]\n',
         ("omega_h",)),
        ("axis on a non-numeric", base.replace('name = "omega_h"', 'name = "kappa"'),
         ("kappa",)),
        ("omega_h = \"x\"", base.replace('model = "sdof"', 'model = "sdof"\nomega_h = "x"')
         .replace('name = "omega_h"', 'name = "zeta"'), ("omega_h",)),
        ("omega_h = nan", base.replace('model = "sdof"', 'model = "sdof"\nomega_h = nan')
         .replace('name = "omega_h"', 'name = "zeta"').replace("start = 0.5", "start = 0.05")
         .replace("stop = 0.6", "stop = 0.1"), ("omega_h",)),
        ("limit_range = [1.0]", base.replace("[analysis]\n", '[analysis]\ntask = "limit"\n'
                                             "limit_range = [1.0]\n")
         .replace('name = "omega_h"', 'name = "zeta"').replace("start = 0.5", "start = 0.05")
         .replace("stop = 0.6", "stop = 0.1"), ("limit_range",)),
        ('limit_range = "x"', base.replace("[analysis]\n", '[analysis]\nlimit_range = "x"\n'),
         ("limit_range",)),
        ("limit_range = [0.1, inf]", base.replace("[analysis]\n", "[analysis]\n"
                                                  "limit_range = [0.1, inf]\n"),
         ("limit_range",)),
        ('limit_tol = "x"', base.replace("[analysis]\n", '[analysis]\nlimit_tol = "x"\n'),
         ("limit_tol",)),
        ('task = "x"', base.replace("[analysis]\n", '[analysis]\ntask = "x"\n'), ("task",)),
        ("sweep = 5", base.replace("[sweep]\n", "[sweep_]\n").replace("[sweep_]", "[params]")
         .replace('direction = "up"\ninitial_conditions = 1\nseed = 0\n', "") .replace(
             "[campaign]", "sweep = 5\n[campaign]"), ("sweep",)),
    ]
    for what, text, names in raw_texts:
        data = text if isinstance(text, bytes) else text.encode()
        cases.append(Case(f"spec {what}", c,
                          ["campaign", "run", "spec.toml", "--workers", "1", "-q"], "refuse",
                          setup=("file", "spec.toml", data), names=names, no_outputs=True))
    cases.append(Case("spec file missing", c, ["campaign", "run", "nosuch.toml"], "refuse"))
    cases.append(Case("spec folder without specs", c, ["campaign", "run", "."], "refuse"))
    cases.append(Case("spec valid (control)", c,
                      ["campaign", "run", "spec.toml", "--workers", "1", "-q", "--json"], "ok",
                      setup=("file", "spec.toml", spec_text().encode())))
    return cases


# ----------------------------------------------------------------------------- damaged files
def _damage(path: Path, damage: str) -> None:
    import h5py
    import numpy as np

    if damage == "truncated":
        data = path.read_bytes()
        path.write_bytes(data[: len(data) // 2])
        return
    if damage == "zero bytes":
        path.write_bytes(b"")
        return
    if damage == "text file":
        path.write_text("not a campaign\n")
        return
    if damage == "missing":
        path.unlink()
        return
    if damage == "directory":
        path.unlink()
        path.mkdir()
        return
    if damage == "garbage journal":
        path.with_name(path.name + ".journal").write_bytes(b"garbage" * 100)
        return
    with h5py.File(path, "r+") as f:
        if damage == "spec deleted":
            del f.attrs["spec"]
        elif damage == "spec an integer":
            f.attrs["spec"] = 5
        elif damage == "spec an array":
            f.attrs["spec"] = np.arange(3)
        elif damage == "spec not TOML":
            f.attrs["spec"] = "this is [ not toml"
        elif damage == "spec edited: transient":
            text = f.attrs["spec"]
            text = text.decode() if isinstance(text, bytes) else str(text)
            new = re.sub(r"(?m)^transient\s*=\s*\d+", "transient = 3", text)
            if new == text:
                raise RuntimeError("no transient in the stored spec")
            f.attrs["spec"] = new
        elif damage == "spec edited: model":
            text = f.attrs["spec"]
            text = text.decode() if isinstance(text, bytes) else str(text)
            f.attrs["spec"] = text.replace('"sdof"', '"duffing"')
        elif damage == "model attr edited":
            f.attrs["model"] = "duffing"
        elif damage == "points/status deleted":
            del f["points/status"]
        elif damage == "points/status wrong shape":
            del f["points/status"]
            f.create_dataset("points/status", data=np.zeros((1, 1), dtype=np.int8))
        elif damage == "points/label deleted":
            del f["points/label"]
        elif damage == "points/final_state deleted":
            del f["points/final_state"]
        elif damage == "points deleted":
            del f["points"]
        elif damage == "branches deleted":
            del f["branches"]
        elif damage in ("axis shorter", "axis longer"):
            name = next(k for k in f["axes"] if k != "branch")
            n = f["axes"][name].shape[0]
            vals = np.linspace(0.5, 0.6, n - 1 if damage == "axis shorter" else n + 2)
            del f["axes"][name]
            f["axes"].create_dataset(name, data=vals)
        else:
            _damage_more(f, damage)


DAMAGES = ("spec deleted", "spec an integer", "spec an array", "spec not TOML",
           "spec edited: transient", "spec edited: model", "model attr edited",
           "points/status deleted", "points/status wrong shape", "points/label deleted",
           "points/final_state deleted", "points deleted", "branches deleted", "axis shorter",
           "axis longer", "truncated", "zero bytes", "text file", "missing", "directory",
           "garbage journal")


def damaged_cases() -> list[Case]:
    """Class 'damaged files': status, show and resume on damaged copies of a tiny campaign
    (one point left pending, so resume has work): refused in one line, file unchanged."""
    c = CLASSES[2]
    cases = []
    for d in DAMAGES:
        for sub in ("status", "show", "resume"):
            args = ["campaign", sub, "camp.h5", "--json"]
            if sub == "resume":
                args += ["--workers", "1", "-q"]
            exp = "clean" if d == "garbage journal" else "refuse"
            keep = "camp.h5" if d not in ("missing", "directory", "garbage journal") else None
            cases.append(Case(f"{sub}: {d}", c, args, exp,
                              setup=("campaign", "unfinished", d, "camp.h5"), unchanged=keep))
    for sub in ("status", "show"):
        cases.append(Case(f"{sub}: intact (control)", c, ["campaign", sub, "camp.h5", "--json"],
                          "ok", setup=("campaign", "finished", None, "camp.h5"),
                          unchanged="camp.h5"))
    cases.append(Case("resume: intact unfinished (control)", c,
                      ["campaign", "resume", "camp.h5", "--json", "--workers", "1", "-q"], "ok",
                      setup=("campaign", "unfinished", None, "camp.h5")))
    return cases


# ----------------------------------------------------------------------------- running
class Survey:
    def __init__(self, python: str, pythonpath: str | None, timeout: float, base: Path):
        self.python = python
        self.timeout = timeout
        self.base = base
        self.env = dict(os.environ, MPLBACKEND="Agg", COLUMNS="100", PYTHONWARNINGS="default")
        self.env.pop("PYTHONSTARTUP", None)
        if pythonpath:
            self.env["PYTHONPATH"] = os.pathsep.join(
                [pythonpath, *filter(None, [os.environ.get("PYTHONPATH")])])
        self.entry = self._entry()
        self.templates: dict[str, Path | None] = {}
        self.template_error = ""

    def _entry(self) -> list[str]:
        """``-m cfdyn.cli`` (a module or a package with __main__), else a -c call of ``app``."""
        r = subprocess.run([self.python, "-c", "import cfdyn.cli as c; print(c.__file__)"],
                           capture_output=True, text=True, env=self.env)
        if r.returncode != 0:
            sys.exit(f"cannot import cfdyn.cli with {self.python}: {r.stderr.strip()}")
        f = Path(r.stdout.strip())
        if f.name != "__init__.py" or (f.parent / "__main__.py").exists():
            return ["-m", "cfdyn.cli"]
        return ["-c", "import sys; from cfdyn.cli import app; sys.exit(app(prog_name='cfdyn'))"]

    def where(self) -> str:
        r = subprocess.run([self.python, "-c", "import cfdyn; print(cfdyn.__file__)"],
                           capture_output=True, text=True, env=self.env)
        return r.stdout.strip()

    def run(self, args, cwd: Path, timeout: float | None = None, entry=None):
        t0 = time.monotonic()
        entry = self.entry if entry is None else entry
        proc = subprocess.Popen([self.python, *entry, *args], cwd=cwd, env=self.env,
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                stdin=subprocess.DEVNULL, start_new_session=True,
                                preexec_fn=_limit_memory)
        try:
            out, err = proc.communicate(timeout=timeout or self.timeout)
            timed_out = False
        except subprocess.TimeoutExpired:
            _kill_group(proc)
            out, err = proc.communicate()
            timed_out = True
        return (proc.returncode, out.decode(errors="replace"), err.decode(errors="replace"),
                timed_out, time.monotonic() - t0)

    def make_templates(self) -> None:
        """A tiny finished sdof campaign (3 points, one branch) and an unfinished copy."""
        d = self.base / "_template"
        d.mkdir(parents=True, exist_ok=True)
        rc, _out, err, _to, _ = self.run(
            ["bifurcation", "--model", "sdof", "--points", "3", "--start", "0.5", "--stop",
             "0.6", "--direction", "up", "--transient", "2", "--record", "2", "--workers", "1",
             "-q", "--out", "camp.h5"], d, timeout=300)
        if rc != 0 or not (d / "camp.h5").exists():
            self.template_error = f"template campaign failed (exit {rc}): {err.strip()[-300:]}"
            self.templates = {"finished": None, "unfinished": None}
            return
        self.templates["finished"] = d / "camp.h5"
        unf = d / "unfinished.h5"
        shutil.copy(d / "camp.h5", unf)
        try:
            import h5py

            with h5py.File(unf, "r+") as f:
                st = f["points/status"]
                st[0, st.shape[1] - 1] = 0
            self.templates["unfinished"] = unf
        except Exception as exc:
            self.templates["unfinished"] = None
            self.template_error = f"cannot make an unfinished campaign: {exc!r}"

    _issue20_lock = threading.Lock()

    def make_issue20_templates(self) -> None:
        """A tiny stored limit chart (sdof, F_m at 3 values, sweep method) and a branch file
        (sdof continued over omega_h 0.4..0.6), for the damaged-chart and branch cases."""
        with self._issue20_lock:
            if "branch" in self.templates:  # the last one made
                return
            d = self.base / "_template20"
            d.mkdir(parents=True, exist_ok=True)
            for key, args, name in (
                    ("chart", ["limit", "--model", "sdof", "--over", "F_m=0.1:0.2:3", "--method",
                               "sweep", "--transient", "2", "--record", "2", "--workers", "1",
                               "-q", "--out", "F.h5"], "F.h5"),
                    ("branch", ["continue", "--model", "sdof", "--start", "0.4", "--stop",
                                "0.6", "--out", "B.h5"], "B.h5")):
                rc, _out, err, _to, _ = self.run(args, d, timeout=300)
                if rc != 0 or not (d / name).exists():
                    self.template_error = (f"template {key} failed (exit {rc}): "
                                           f"{err.strip()[-300:]}")
                    self.templates[key] = None
                else:
                    self.templates[key] = d / name

    def setup(self, case: Case, cwd: Path) -> str | None:
        if case.setup is None:
            return None
        if case.setup[0] == "file":
            (cwd / case.setup[1]).write_bytes(case.setup[2])
            return None
        _, variant, damage, name = case.setup
        if variant in ("chart", "branch") and variant not in self.templates:
            self.make_issue20_templates()
        src = self.templates.get(variant)
        if src is None:
            return self.template_error or f"no {variant} template"
        shutil.copy(src, cwd / name)
        if damage:
            try:
                _damage(cwd / name, damage)
            except Exception as exc:
                return f"cannot apply damage {damage!r}: {exc!r}"
        return None

    def one(self, case: Case, idx: int) -> dict:
        cwd = self.base / f"c{idx:04d}"
        cwd.mkdir(parents=True)
        res = {"id": case.id, "class": case.cls, "expect": case.expect, "args": case.args}
        problem = self.setup(case, cwd)
        if problem:
            res.update(result="setup failed", detail=problem, rc=None, seconds=0.0)
            return res
        for name, data in case.extra:
            (cwd / name).write_bytes(data)
        before = _digest(cwd / case.unchanged) if case.unchanged else None
        existing = {p for p in cwd.rglob("*")}
        rc, out, err, timed_out, dt = self.run(case.args, cwd, case.timeout,
                                               entry=[] if case.py or case.script else None)
        res.update(rc=rc, seconds=round(dt, 2), stderr=err[-2000:], stdout=out[-1000:])
        res["result"], res["detail"] = judge(case, rc, out, err, timed_out, cwd, before,
                                             existing, dt)
        if res["result"] == "pass":
            shutil.rmtree(cwd, ignore_errors=True)
        return res


def _limit_memory():
    """At most 8 GiB of address space per case: an absurd allocation fails instead of
    swapping the machine (numba needs a few GiB of virtual memory)."""
    try:
        resource.setrlimit(resource.RLIMIT_AS, (8 << 30, 8 << 30))
    except (ValueError, OSError):
        pass


def _kill_group(proc):
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass


def _digest(p: Path) -> str | None:
    if not p.is_file():
        return None
    return hashlib.sha256(p.read_bytes()).hexdigest()


def _no_nan(text: str) -> bool:
    def bad(tok):
        raise ValueError(tok)

    try:
        json.loads(text, parse_constant=bad)
    except ValueError:
        return False
    return True


def judge(case: Case, rc, out, err, timed_out, cwd: Path, before, existing,
          elapsed=0.0) -> tuple[str, str]:
    if case.py:
        return judge_py(case, rc, out, err, timed_out, cwd, before, existing, elapsed)
    lines = [ln for ln in err.splitlines() if ln.strip()]
    first = lines[0] if lines else ""
    if "Traceback (most recent call last)" in err or "Traceback" in out:
        exc = next((ln for ln in reversed(lines) if re.match(r"^\w[\w.]*(Error|Exception|"
                                                             r"Interrupt)\b", ln)), first)
        return "traceback", exc[:300]
    if timed_out:
        return "hang/timeout", f"no exit after {elapsed:.0f} s"
    if re.search(r"Warning\b|leaked semaphore", err):
        w = next((ln for ln in lines if re.search(r"Warning\b|leaked semaphore", ln)), "")
        return "leaked warning", w[:300]
    if rc not in (0, 1, 2):
        return "wrong exit code", f"exit {rc}: {first[:200]}"
    if case.unchanged and before is not None and _digest(cwd / case.unchanged) != before:
        return "file modified", f"{case.unchanged} changed (exit {rc})"
    if case.expect == "refuse" and rc == 0:
        return "accepted nonsense", (out.strip().splitlines() or [""])[0][:200]
    if rc != 0 and (len(lines) != 1 or not first.startswith("Error:")):
        what = "click usage box" if "Usage:" in err else f"{len(lines)} lines"
        return "multi-line error", f"{what}: {' | '.join(lines)[:300]}"
    if case.expect == "refuse" and rc != 2:
        return "wrong exit code", f"exit {rc}, expected 2: {first[:200]}"
    if case.expect == "ok" and rc != 0:
        return "wrong exit code", f"exit {rc}, expected 0: {first[:200]}"
    if case.expect == "fail" and rc != 1:
        kind = "accepted nonsense" if rc == 0 else "wrong exit code"
        return kind, f"exit {rc}, expected 1: {(first or out.strip()[:200])[:200]}"
    if case.no_outputs and rc != 0:
        made = [p for p in cwd.rglob("*") if p not in existing and p.is_file()
                and p.suffix in (".h5", ".png", ".pdf", ".txt", ".json")]
        if made:
            return "late refusal", "written before the refusal: " + ", ".join(
                str(p.relative_to(cwd)) for p in made)[:200]
    if "--json" in case.args and rc == 0 and not _no_nan(out):
        tok = re.search(r"NaN|-?Infinity", out)
        return "NaN in json", (tok.group(0) if tok else "stdout is not JSON") + ": " + \
            out.strip()[:120].replace("\n", " ")
    if case.png and rc == 0:
        p = cwd / case.png
        if not p.is_file() or p.stat().st_size <= 10_000:
            size = p.stat().st_size if p.is_file() else None
            return "missing figure", f"{case.png}: {'absent' if size is None else size} bytes"
    if case.label and rc == 0:
        try:
            label = json.loads(out).get("label", "")
        except ValueError:
            label = ""
        if not any(w in str(label) for w in case.label):
            return "wrong label", f"label {label!r}, expected one of {case.label}"
    if case.expect == "refuse" and case.names and not any(n in first for n in case.names):
        return "vague message", f"names none of {case.names}: {first[:200]}"
    if case.expect == "refuse" and case.names2 and not any(n in first for n in case.names2):
        return "vague message", f"names none of {case.names2}: {first[:200]}"
    if case.not_words and rc != 0 and any(w in first for w in case.not_words):
        return "vague message", f"misleading: {first[:200]}"
    if rc == 0 and case.out_has and not all(w in out for w in case.out_has):
        return "wrong output", f"stdout lacks {[w for w in case.out_has if w not in out]}: " \
            f"{out.strip()[:150]}"
    if rc == 0 and case.out_not and re.search(case.out_not, out):
        return "wrong output", f"stdout has {re.search(case.out_not, out).group(0)!r}"
    return "pass", ""


# ----------------------------------------------------------------------------- interrupts
def interrupt_cases(survey: Survey, only_print=False) -> list[dict]:
    """Signals to a running ``cfdyn bifurcation --points 40 --transient 200`` after about 3 s:
    one line naming ``cfdyn campaign resume FILE``, no traceback, no leaked semaphore, and
    a file that ``campaign status`` opens."""
    plans = [("SIGINT to the process group (Ctrl-C), 2 workers", signal.SIGINT, True, "2"),
             ("SIGINT to the parent, 2 workers", signal.SIGINT, False, "2"),
             ("SIGTERM to the parent, 2 workers", signal.SIGTERM, False, "2"),
             ("SIGTERM to the process group, 2 workers", signal.SIGTERM, True, "2"),
             ("SIGINT to the process group, serial", signal.SIGINT, True, "1"),
             ("SIGKILL to the parent, 2 workers", signal.SIGKILL, False, "2")]
    results = []
    for i, (what, sig, group, workers) in enumerate(plans):
        cwd = survey.base / f"int{i}"
        cwd.mkdir(parents=True)
        args = ["bifurcation", "--points", "40", "--transient", "200", "--workers", workers,
                "--out", "camp.h5", "-q"]
        proc = subprocess.Popen([survey.python, *survey.entry, *args], cwd=cwd, env=survey.env,
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                stdin=subprocess.DEVNULL, start_new_session=True)
        time.sleep(3.0)
        early = proc.poll()
        if early is None:
            (os.killpg if group else os.kill)(proc.pid, sig)
        try:
            _, err = proc.communicate(timeout=30)
            timed_out = False
        except subprocess.TimeoutExpired:
            _kill_group(proc)
            _out, err = proc.communicate()
            timed_out = True
        if sig == signal.SIGKILL:
            time.sleep(2.0)  # the resource tracker reports leaks after its parent died
        err = err.decode(errors="replace")
        lines = [ln for ln in err.splitlines() if ln.strip()]
        rc = proc.returncode
        if early is not None:
            result, detail = "setup failed", f"exited before the signal ({early})"
        elif "Traceback" in err:
            result, detail = "traceback", f"{len(lines)} lines: {lines[-1][:200]}"
        elif timed_out:
            result, detail = "hang/timeout", "no exit 30 s after the signal"
        elif "leaked semaphore" in err or "Warning" in err:
            result, detail = "leaked warning", next(
                (ln for ln in lines if "leaked" in ln or "Warning" in ln), "")[:200]
        elif sig == signal.SIGKILL:
            result, detail = "pass", ""
        elif not lines:
            result, detail = "vague message", f"exit {rc} with nothing on stderr"
        elif len(lines) != 1:
            result, detail = "multi-line error", f"exit {rc}, {len(lines)} lines: " + \
                " | ".join(lines)[:200]
        elif "cfdyn campaign resume" not in lines[0] or "camp.h5" not in lines[0]:
            result, detail = "vague message", f"exit {rc}: {lines[0][:200]}"
        else:
            result, detail = "pass", ""
        if result == "pass" and (cwd / "camp.h5").exists():
            rc2, _, err2, _, _ = survey.run(["campaign", "status", "camp.h5"], cwd)
            if rc2 != 0:
                result, detail = "wrong exit code", f"status after the signal: exit {rc2}: " \
                    f"{err2.strip()[:200]}"
        results.append({"id": what, "class": "interrupts", "expect": "resume line",
                        "args": args, "rc": rc, "result": result, "detail": detail,
                        "stderr": err[-2000:]})
        subprocess.run(["sleep", "1"])
    return results


# ----------------------------------------------------------------------------- issue 20
PRECIOUS = b"precious"
SDOF_CONTINUE = ["continue", "--model", "sdof", "--start", "0.4", "--stop", "0.6"]


def overwrite_cases() -> list[Case]:
    """Class 'overwrites': an existing file (b"precious") named as --out or --plot, or beside
    a new --out as its derived figure, is refused in one line naming the option and 'exists',
    and left byte-identical."""
    c = CLASSES[7]
    cases = []
    outs = [
        ("continue --out", [*SDOF_CONTINUE, "--out", "F.h5"]),
        ("simulate --out", small("simulate", "sdof", "--out", "F.h5")),
        ("limit --over --out", small("limit", "sdof", "--over", "F_m=0.1:0.2:2", "--out", "F.h5")),
        ("map --out", small("map", "sdof", "--out", "F.h5")),
        ("bifurcation --out", small("bifurcation", "sdof", "--out", "F.h5")),
    ]
    for what, args in outs:
        cases.append(Case(f"{what} F.h5 exists", c, args, "refuse",
                          setup=("file", "F.h5", PRECIOUS), unchanged="F.h5", no_outputs=True,
                          names=("--out",), names2=("exists",)))
    plots = [
        ("simulate --plot", small("simulate", "sdof", "--plot", "x.png")),
        ("orbit --plot", ["orbit", "--model", "sdof", "--omega-h", "0.5", "--plot", "x.png"]),
        ("limit --plot", small("limit", "sdof", "--plot", "x.png")),
        ("continue --plot", [*SDOF_CONTINUE, "--plot", "x.png"]),
    ]
    for what, args in plots:
        cases.append(Case(f"{what} x.png exists", c, args, "refuse",
                          setup=("file", "x.png", PRECIOUS), unchanged="x.png", no_outputs=True,
                          names=("--plot",), names2=("exists",)))
    cases.append(Case("campaign show --plot x.png exists", c,
                      ["campaign", "show", "camp.h5", "--plot", "x.png"], "refuse",
                      setup=("campaign", "finished", None, "camp.h5"),
                      extra=(("x.png", PRECIOUS),), unchanged="x.png", no_outputs=True,
                      names=("--plot",), names2=("exists",)))
    cases.append(Case("continue --over camp.h5 --out camp.h5 (a real campaign)", c,
                      ["continue", "--model", "sdof", "--start", "0.5", "--stop", "0.6",
                       "--over", "camp.h5", "--out", "camp.h5", "--plot", "x.png"], "refuse",
                      setup=("campaign", "finished", None, "camp.h5"), unchanged="camp.h5",
                      no_outputs=True, names=("--out",), names2=("exists", "--over", "same")))
    derived = [
        ("limit chart", small("limit", "sdof", "--over", "F_m=0.1:0.2:2", "--out", "new.h5")),
        ("bifurcation", small("bifurcation", "sdof", "--out", "new.h5")),
        ("map", small("map", "sdof", "--out", "new.h5")),
    ]
    for what, args in derived:
        cases.append(Case(f"{what} --out new.h5 beside an existing new.png", c, args, "refuse",
                          setup=("file", "new.png", PRECIOUS), unchanged="new.png",
                          no_outputs=True, names=("--plot", "new.png"), names2=("exists",)))
    return cases


def _damage_more(f, damage: str) -> None:
    """The damages of limit charts and branch files (``f`` an h5py file open r+)."""
    import h5py
    import numpy as np

    if damage == "points/limit_up deleted":
        del f["points/limit_up"]
    elif damage == "points/limit_up wrong shape":
        del f["points/limit_up"]
        f.create_dataset("points/limit_up", data=np.zeros(2))
    elif damage == "points/status = 7":
        st = f["points/status"]
        st[0, 0] = 7
    elif damage == "branches/0/state deleted":
        del f["branches/0/state"]
    elif damage == "branches/0/min_delta shorter":
        v = f["branches/0/min_delta"][...]
        del f["branches/0/min_delta"]
        f["branches/0"].create_dataset("min_delta", data=v[:-1])
    elif damage == "branches/0/parameter 2-D":
        v = f["branches/0/parameter"][...]
        del f["branches/0/parameter"]
        f["branches/0"].create_dataset("parameter", data=v[:, None])
    elif damage == "special point index out of range":
        g = f["branches/0"]
        n = g["parameter"].shape[0]
        s = g["special"]
        if s["kind"].shape[0] == 0:  # no special point: one made from point n // 2
            i = n // 2
            rows = {"kind": np.array(["fold"], dtype=object),
                    "parameter": g["parameter"][i:i + 1], "state": g["state"][i:i + 1],
                    "multipliers": g["multipliers"][i:i + 1],
                    "min_delta": g["min_delta"][i:i + 1], "max_delta": g["max_delta"][i:i + 1],
                    "smooth": np.array([True]), "slope": np.zeros(1),
                    "after": np.array([i], dtype=np.int64)}
            for key, v in rows.items():
                if key in s:
                    del s[key]
                kw = {"dtype": h5py.string_dtype()} if key == "kind" else {}
                s.create_dataset(key, data=v, **kw)
        s["after"][0] = n + 5
    else:
        raise ValueError(damage)


CHART_DAMAGES = (("points/limit_up deleted", ("limit_up",)),
                 ("points/limit_up wrong shape", ("limit_up",)),
                 ("points/status = 7", ("status",)),
                 ("points/status wrong shape", ("status",)),
                 ("truncated", ("F.h5",)), ("text file", ("F.h5",)))
OVER_DAMAGES = (("points/status = 7", ("status",)), ("points/status wrong shape", ("status",)),
                ("points/label deleted", ("label",)), ("axis shorter", ("omega_h", "axes")),
                ("truncated", ("camp.h5",)), ("text file", ("camp.h5",)))
BRANCH_DAMAGES = (("branches/0/state deleted", ("state",)),
                  ("branches/0/min_delta shorter", ("min_delta",)),
                  ("branches/0/parameter 2-D", ("parameter",)),
                  ("special point index out of range", ("after",)),
                  ("truncated", ("B.h5",)), ("text file", ("B.h5",)))
LOAD_BRANCHES = "__import__('cfdyn.orbits.branch', fromlist=['x']).load_branches('B.h5')"


def damaged20_cases() -> list[Case]:
    """Class 'damaged charts and branch files': a stored limit chart read by campaign
    status/show/resume and show --plot; an orbit campaign under continue --over; a branch file
    read by cfdyn.orbits.branch.load_branches (ParameterError).  Refused in one line naming the
    damaged part (the file for a whole-file damage), the file unchanged, no figure written."""
    c = CLASSES[8]
    cases = []
    for d, names in CHART_DAMAGES:
        for sub, more in (("status", ["--json"]), ("show", ["--json"]),
                          ("resume", ["--json", "--workers", "1", "-q"]),
                          ("show --plot", ["--plot", "x.png"])):
            cases.append(Case(f"chart {sub}: {d}", c,
                              ["campaign", sub.split()[0], "F.h5", *more], "refuse",
                              setup=("campaign", "chart", d, "F.h5"), unchanged="F.h5",
                              names=names, no_outputs=True))
    for sub in ("status", "show"):
        cases.append(Case(f"chart {sub}: intact (control)", c,
                          ["campaign", sub, "F.h5", "--json"], "ok",
                          setup=("campaign", "chart", None, "F.h5"), unchanged="F.h5"))
    for sub in ("status", "show", "resume"):
        more = ["--workers", "1", "-q"] if sub == "resume" else []
        cases.append(Case(f"campaign {sub}: points/status = 7", c,
                          ["campaign", sub, "camp.h5", "--json", *more], "refuse",
                          setup=("campaign", "unfinished", "points/status = 7", "camp.h5"),
                          unchanged="camp.h5", names=("status",)))
    over = ["continue", "--model", "sdof", "--start", "0.5", "--stop", "0.6", "--over",
            "camp.h5", "--plot", "x.png"]
    for d, names in OVER_DAMAGES:
        cases.append(Case(f"continue --over: {d}", c, over, "refuse",
                          setup=("campaign", "finished", d, "camp.h5"), unchanged="camp.h5",
                          names=names, no_outputs=True))
    cases.append(Case("continue --over: intact (control)", c, over, "ok",
                      setup=("campaign", "finished", None, "camp.h5"), unchanged="camp.h5",
                      png="x.png"))
    for d, names in BRANCH_DAMAGES:
        cases.append(Case(f"load_branches: {d}", c, _py_args(LOAD_BRANCHES), "raise",
                          setup=("campaign", "branch", d, "B.h5"), unchanged="B.h5",
                          names=names, py=True))
    cases.append(Case("load_branches: intact (control)", c, _py_args(LOAD_BRANCHES), "ok",
                      setup=("campaign", "branch", None, "B.h5"), unchanged="B.h5", py=True))
    for sub in ("status", "show"):
        cases.append(Case(f"campaign {sub} on a branch file", c,
                          ["campaign", sub, "B.h5", "--json"], "refuse",
                          setup=("campaign", "branch", None, "B.h5"), unchanged="B.h5",
                          names=("B.h5",)))
    return cases


PY_WRAP = """\
import json, sys
import cfdyn
from cfdyn.errors import ParameterError
out = {}
try:
    value = eval(sys.argv[1], {"cfdyn": cfdyn})
    out["returned"] = type(value).__name__ + ": " + " ".join(repr(value).split())[:200]
except BaseException as exc:
    out["raised"] = type(exc).__module__ + "." + type(exc).__qualname__
    out["parameter_error"] = isinstance(exc, ParameterError)
    out["message"] = str(exc)
print("CASE-RESULT " + json.dumps(out))
"""


def _py_args(expr: str) -> list[str]:
    return ["-c", PY_WRAP, expr]


def judge_py(case: Case, rc, out, err, timed_out, cwd: Path, before, existing,
             elapsed=0.0) -> tuple[str, str]:
    """A python snippet: ``raise`` = one-line ParameterError naming the part; ``ok`` = it
    returns.  The wrapper prints what happened as ``CASE-RESULT {json}``."""
    lines = [ln for ln in err.splitlines() if ln.strip()]
    if timed_out:
        return "hang/timeout", f"no exit after {elapsed:.0f} s"
    if "Traceback" in err:
        return "traceback", (lines[-1] if lines else "")[:300]
    if re.search(r"Warning\b|leaked semaphore", err):
        w = next((ln for ln in lines if re.search(r"Warning\b|leaked semaphore", ln)), "")
        return "leaked warning", w[:300]
    tag = [ln for ln in out.splitlines() if ln.startswith("CASE-RESULT ")]
    if rc != 0 or not tag:
        return "wrong exit code", f"exit {rc}: {(lines or [''])[-1][:200]}"
    res = json.loads(tag[-1][len("CASE-RESULT "):])
    if case.unchanged and before is not None and _digest(cwd / case.unchanged) != before:
        return "file modified", f"{case.unchanged} changed"
    if case.expect == "ok":
        if "raised" in res:
            return "wrong exception", f"{res['raised']}: {res['message'][:200]}"
        return "pass", ""
    if "returned" in res:
        return "accepted nonsense", f"returned {res['returned'][:200]}"
    msg = res["message"]
    if not res["parameter_error"]:
        return "wrong exception", f"{res['raised']}: {' '.join(msg.split())[:200]}"
    if "\n" in msg.strip():
        return "multi-line error", f"{len(msg.strip().splitlines())} lines: " \
            f"{' | '.join(msg.strip().splitlines())[:200]}"
    if case.no_outputs:
        made = [p for p in cwd.rglob("*") if p not in existing and p.is_file()]
        if made:
            return "late refusal", "written before the refusal: " + ", ".join(
                str(p.relative_to(cwd)) for p in made)[:200]
    if case.names and not any(n in msg for n in case.names):
        return "vague message", f"names none of {case.names}: {msg[:200]}"
    return "pass", ""


API_SNIPPETS = (
    ("cfdyn.continuation(cfdyn.model('sdof'), 'omega_h', -1, 0.8)", ("start",)),
    ("cfdyn.continuation(cfdyn.model('sdof'), 'omega_h', 0.4, 0.8, settle=-5)", ("settle",)),
    ("cfdyn.continuation(cfdyn.model('sdof'), 'omega_h', 0.4, 0.8, steps_per_mesh=2)",
     ("steps_per_mesh",)),
    ("cfdyn.continuation(cfdyn.model('sdof'), 'omega_h', 0.4, 0.8, y0=[float('nan'), 0])",
     ("y0",)),
    ("cfdyn.continuation(cfdyn.model('sdof'), 'omega_h', 0.4, 0.8, ds=-1)", ("ds",)),
    ("cfdyn.continuation(cfdyn.model('sdof'), 'omega_h', 0.4, 0.8, ds=float('nan'))", ("ds",)),
    ("cfdyn.limit(cfdyn.model('bending-torsion'), omega_range=(0.5,))", ("omega_range",)),
    ("cfdyn.model('sdof', zeta=10**400)", ("zeta",)),
    ("cfdyn.simulate(cfdyn.model('sdof'), omega_h=0.5, y0='a,b')", ("y0",)),
    ("cfdyn.sweep(cfdyn.model('sdof'), 'omega_h', [0.5, 0.6], out='/proc/x.h5', transient=2, "
     "record=2, workers=1)", ("out",)),
    ("cfdyn.sweep(cfdyn.model('sdof'), 'omega_h', [0.5, 0.6], out='s.h5', transient=2, "
     "record=2, workers=0)", ("workers",)),
    ("cfdyn.limit_curves(cfdyn.model('sdof'), 'F_m', 0.1, 0.2, points=2, "
     "omega_range=(1.5, 0.05))", ("omega_range",)),
    ("cfdyn.fold_curves(cfdyn.model('sdof'), 'F_m', 0.1, 0.2, points=2, "
     "omega_range=(1.5, 0.05))", ("omega_range",)),
)


def api_cases() -> list[Case]:
    """Class 'API hostile values': the Python API with hostile values raises one-line
    ParameterError naming the argument (never another exception, never a failed result);
    the command line's new options refused with exit 2 and one line naming the option."""
    c = CLASSES[9]
    cases = [Case(f"api {expr}", c, _py_args(expr), "raise", names=names, py=True,
                  no_outputs=True) for expr, names in API_SNIPPETS]
    cases.append(Case("api cfdyn.continuation sdof 0.4..0.6 (control)", c,
                      _py_args("cfdyn.continuation(cfdyn.model('sdof'), 'omega_h', 0.4, 0.6)"),
                      "ok", py=True))
    cont = ["continue", "--model", "sdof"]
    rows = [
        ("continue --start -1", [*cont, "--start", "-1", "--stop", "0.6"], ("start",)),
        ("continue --stop -1", [*cont, "--start", "0.4", "--stop", "-1"], ("stop",)),
        ("continue --stop 0", [*cont, "--start", "0.4", "--stop", "0"], ("stop",)),
        ("continue --start 1e308", [*cont, "--start", "1e308", "--stop", "0.6"], ("start",)),
        ("continue --steps-per-mesh 2", [*cont, "--start", "0.4", "--stop", "0.6",
                                         "--steps-per-mesh", "2"], ("steps-per-mesh",)),
        ("limit --over F_m=0.1:0.2:2 --over zeta=",
         small("limit", "sdof", "--over", "F_m=0.1:0.2:2", "--over", "zeta="), ("over",)),
        ("bifurcation --scheduler ucx://127.0.0.1:1",
         small("bifurcation", "sdof", "--scheduler", "ucx://127.0.0.1:1"), ("scheduler",)),
        ("bifurcation --scheduler tls://127.0.0.1:1",
         small("bifurcation", "sdof", "--scheduler", "tls://127.0.0.1:1"), ("scheduler",)),
        ("map --y n1=1,2 --grazing (refused quickly)",
         small("map", "bending-torsion", "--y", "n1=1,2", "--grazing", "--out", "F.h5"),
         ("grazing", "n1", "--y")),
        ("limit --over k=0:0.3:3 --method sweep --tol 1e-20 --out F.h5",
         small("limit", "bending-torsion", "--over", "k=0:0.3:3", "--method", "sweep",
               "--tol", "1e-20", "--out", "F.h5"), ("tol",)),
        ("bifurcation --param omega_h --omega-h 0.5",
         small("bifurcation", "sdof", "--param", "omega_h", "--omega-h", "0.5"),
         ("omega-h",)),
        ("limit --over F_m=0.1:0.2:2 --over F_m=0.1:0.2:2",
         small("limit", "sdof", "--over", "F_m=0.1:0.2:2", "--over", "F_m=0.1:0.2:2"),
         ("over",)),
        ("limit --range 0.1 1e308", ["limit", "--range", "0.1", "1e308"], ("--range",)),
    ]
    for what, args, names in rows:
        timeout = 20.0 if "--grazing" in args else 30.0 if "--scheduler" in args else None
        cases.append(Case(what, c, args, "refuse", names=names, no_outputs=True,
                          timeout=timeout))
    return cases


# ----------------------------------------------------------------------------- first hour
COMMANDS = ("info", "simulate", "poincare", "spectrum", "classify", "orbit", "bifurcation",
            "limit", "map", "continue", "bench", "clear-cache", "campaign")
CAMPAIGN_SUBCOMMANDS = ("run", "status", "show", "resume")
# emoji and other pictographs (rich's :name: shortcodes), never in help text
PICTOGRAPHS = "[\U0001F000-\U0001FAFF\u2600-\u27BF]"
SNIPPET = """import numpy as np, cfdyn
m = cfdyn.model("sdof", zeta=0.05)
c = cfdyn.sweep(m, "omega_h", np.linspace(0.5, 0.7, 4), out="s.h5", transient=5, record=4,
                workers=2)
print(c)
print(c.to_dataframe()["label"].tolist())
"""


def first_hour_cases() -> list[Case]:
    """Class 'first hour' (issue 21): ``--version``, every ``--help`` (no pictograph, a:b:n
    shown as typed), a sweep from a plain script on the process pool (no main guard), the
    labelled files, and the default (grazing) limit method with hostile values."""
    c = CLASSES[12]
    cases = [Case("--version", c, ["--version"], "ok", out_has=("cfdyn ",)),
             Case("--help", c, ["--help"], "ok", out_has=("Usage",), out_not=PICTOGRAPHS)]
    for cmd in COMMANDS:
        has = ("a:b:n",) if cmd in ("limit", "map", "continue") else ("Usage",)
        cases.append(Case(f"{cmd} --help", c, [cmd, "--help"], "ok", out_has=has,
                          out_not=PICTOGRAPHS))
    for sub in CAMPAIGN_SUBCOMMANDS:
        cases.append(Case(f"campaign {sub} --help", c, ["campaign", sub, "--help"], "ok",
                          out_has=("Usage",), out_not=PICTOGRAPHS))
    cases.append(Case("a sweep from a script without a main guard (2 workers)", c,
                      ["snippet.py"], "ok", setup=("file", "snippet.py", SNIPPET.encode()),
                      script=True, out_has=("<Campaign", "8 of 8 points done"), timeout=300))
    opened = ("import xarray as xr, cfdyn, numpy as np\n"
              "cfdyn.sweep(cfdyn.model('sdof'), 'omega_h', [0.5, 0.6], out='s.h5', "
              "transient=2, record=2, workers=1)\n"
              "t = xr.open_datatree('s.h5', engine='h5netcdf')\n"
              "print(sorted(t['points'].dims), t['points']['regime'].attrs['flag_meanings'])\n")
    cases.append(Case("xarray opens a campaign as it is", c, ["snippet.py"], "ok",
                      setup=("file", "snippet.py", opened.encode()), script=True,
                      out_has=("'branch'", "'omega_h'", "double_sided_impact")))
    lim = ["limit", "--model", "sdof", "--transient", "2", "--record", "2"]
    for tol, expect in (("0", "refuse"), ("-1e-9", "refuse"), ("nan", "refuse"),
                        ("inf", "refuse"), ("1e-20", "refuse"), ("0.5", "refuse"),
                        (HUGE_INT, "refuse"), ("1e-6", "ok")):
        cases.append(Case(f"limit (grazing) --tol {tol}", c, [*lim, "--tol", tol], expect,
                          names=("--tol",), no_outputs=True))
    for rng, expect in ((("0.5", "0.4"), "refuse"), (("0", "1"), "refuse"),
                        (("0.3", "0.3"), "refuse"), (("nan", "1"), "refuse"),
                        (("0.3", "1e308"), "refuse"), (("0.6", "0.9"), "ok")):
        cases.append(Case(f"limit (grazing) --range {' '.join(rng)}", c,
                          [*lim, "--range", *rng], expect, names=("--range",),
                          no_outputs=True))
    for model in ("duffing", "lorenz", "mathieu"):
        cases.append(Case(f"limit (grazing) --model {model}", c, ["limit", "--model", model],
                          "refuse", names=(model, "backlash", "--model"), no_outputs=True))
    cases.append(Case("limit (grazing) --tol 1e-2 (a sweep's width)", c, [*lim, "--tol", "1e-2"],
                      "refuse", names=("--tol",), no_outputs=True))
    cases.append(Case("limit (grazing) --json --plot L.png", c,
                      [*lim, "--range", "0.6", "0.9", "--json", "--plot", "L.png"], "ok",
                      png="L.png"))
    return cases


# ----------------------------------------------------------------------------- new signals
RESULT_WORDS = re.compile(r"onset|reverse.contact|grazing at|period-\d+ orbit|points of the "
                          r"period|limit omega_h|no limit|multipliers|written to|points done")
INT_TIMES = (0.5, 1.5, 3.0)
BIF_BIG = ["bifurcation", "--points", "200", "--transient", "200", "--out", "F.h5"]
INT_COMMANDS = (
    ("limit --tol 1e-12", ["limit", "--tol", "1e-12"]),
    ("limit --over k x n1", ["limit", "--over", "k=0:0.3:31", "--over", "n1=1,2,3"]),
    ("continue", ["continue"]),
    ("continue --out F.h5", ["continue", "--out", "F.h5"]),
    ("orbit --omega-h 0.3", ["orbit", "--omega-h", "0.3"]),
    ("map --grazing --out F.h5", ["map", "--x", "omega_h=0.3:0.6:8", "--y", "k=0:0.1:2",
                                  "--grazing", "--out", "F.h5"]),
    ("bifurcation --workers 1", [*BIF_BIG, "--workers", "1"]),
    ("bifurcation --workers 2", [*BIF_BIG, "--workers", "2"]),
    ("bifurcation --cluster local", [*BIF_BIG, "--cluster", "local"]),
)
CAMPAIGN_COMMANDS = ("bifurcation", "map")


def interrupt20_plans() -> list[tuple[str, list[str], int, bool, float]]:
    """(id, args, signal, to the group, seconds after the start), in a fixed order."""
    plans = []
    for what, args in INT_COMMANDS:
        for sig, group, how in ((signal.SIGINT, True, "SIGINT to the group"),
                                (signal.SIGTERM, False, "SIGTERM to the process")):
            for t in INT_TIMES:
                plans.append((f"{what}: {how} at {t:g} s", args, sig, group, t))
    return plans


def _group_alive(pgid: int) -> bool:
    try:
        os.killpg(pgid, 0)
    except (ProcessLookupError, PermissionError):
        return False
    return True


def _reap_group(pgid: int, grace: float) -> bool:
    """True when processes of the group were still running ``grace`` s after its leader
    ended (they are then killed)."""
    t_end = time.monotonic() + grace
    while time.monotonic() < t_end:
        if not _group_alive(pgid):
            return False
        time.sleep(0.2)
    try:
        os.killpg(pgid, signal.SIGKILL)
    except ProcessLookupError:
        return False
    return True


def _campaign_status(survey: Survey, cwd: Path, name: str) -> str:
    """'' when ``campaign status NAME`` opens the file, else what went wrong."""
    rc, _o, err, to, _ = survey.run(["campaign", "status", name], cwd, timeout=120)
    if rc == 0 and not to:
        return ""
    return f"campaign status {name} after the signal: exit {rc}: " \
        f"{' | '.join(err.strip().splitlines())[:200]}"


def interrupt20_cases(survey: Survey, plans=None) -> list[dict]:
    """Class 'interrupts (new surfaces)': SIGINT to the process group and SIGTERM to the
    process at fixed moments of the limit, continue, orbit, map and campaign commands: exit
    130, one ``Error:`` line (a ``Dask:`` info line allowed before it), no traceback, no result
    on stdout; a campaign file that exists is named in ``cfdyn campaign resume FILE`` and
    opens.  A command that ends before the signal passes only with exit 0 (noted)."""
    c = CLASSES[10]
    results = []
    for i, (what, args, sig, group, at) in enumerate(plans or interrupt20_plans()):
        cwd = survey.base / f"int20_{i:02d}"
        cwd.mkdir(parents=True)
        t0 = time.monotonic()
        proc = subprocess.Popen([survey.python, *survey.entry, *args], cwd=cwd, env=survey.env,
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                stdin=subprocess.DEVNULL, start_new_session=True)
        timed_out = False
        try:
            try:
                proc.wait(timeout=max(0.0, at - (time.monotonic() - t0)))
            except subprocess.TimeoutExpired:
                pass
            early = proc.poll()
            if early is None:
                (os.killpg if group else os.kill)(proc.pid, sig)
            t_sig = time.monotonic()
            try:
                out, err = proc.communicate(timeout=60)
            except subprocess.TimeoutExpired:
                _kill_group(proc)
                out, err = proc.communicate()
                timed_out = True
            t_exit = time.monotonic() - t_sig
        finally:
            left = _reap_group(proc.pid, 10.0)
        out = out.decode(errors="replace")
        err = err.decode(errors="replace")
        rc = proc.returncode
        lines = [ln for ln in err.splitlines() if ln.strip()]
        body = list(lines)
        while body and "--cluster" in args and body[0].startswith("Dask:"):
            body.pop(0)
        shown = " | ".join(lines)[:300]
        hit = RESULT_WORDS.search(out)
        note = ""
        camp_file = "F.h5" if args[0] in CAMPAIGN_COMMANDS else None
        if early is not None:
            note = f"finished before the signal (exit {early})"
            if early == 0:
                result, detail = "pass", note
            elif "Traceback" in err:
                result, detail = "traceback", f"{note}: {lines[-1][:200] if lines else ''}"
            else:
                result, detail = "wrong exit code", f"{note}: {shown}"
        elif "Traceback" in err:
            exc = next((ln for ln in reversed(lines) if re.match(
                r"^\w[\w.]*(Error|Exception|Interrupt)\b", ln)), lines[-1] if lines else "")
            result, detail = "traceback", f"exit {rc}, {len(lines)} lines: {exc[:200]}"
        elif timed_out:
            result, detail = "hang/timeout", "no exit 60 s after the signal"
        elif re.search(r"Warning\b|leaked semaphore", err):
            result, detail = "leaked warning", next(
                (ln for ln in lines if re.search(r"Warning\b|leaked semaphore", ln)), "")[:200]
        elif rc == 0:
            result, detail = "accepted nonsense", \
                f"exit 0 {t_exit:.1f} s after the signal: {out.strip()[:150]!r}"
        elif rc != 130:
            result, detail = "wrong exit code", f"exit {rc}, expected 130: {shown or '(none)'}"
            if hit:
                detail += f"; and a result on stdout ({hit.group(0)!r})"
        elif not body:
            result, detail = "vague message", "exit 130 with nothing on stderr"
        elif len(body) != 1 or not body[0].startswith("Error:"):
            result, detail = "multi-line error", f"{len(lines)} lines: {shown}"
        elif hit:
            line = next(ln for ln in out.splitlines() if RESULT_WORDS.search(ln))
            result, detail = "accepted nonsense", f"a result on stdout: {line[:200]}"
        elif left:
            result, detail = "processes left", "processes of the group still ran 10 s " \
                "after it exited (killed)"
        else:
            result, detail = "pass", ""
            named = re.search(r"cfdyn campaign resume (\S+)", body[0])
            if camp_file and (cwd / camp_file).exists():
                if not named or named.group(1).strip("'\"`.,;:)") != camp_file:
                    result, detail = "vague message", \
                        f"{camp_file} exists, the line names no resume of it: {body[0][:200]}"
            elif named and not (cwd / named.group(1).strip("'\"`.,;:)")).exists():
                result, detail = "vague message", \
                    f"names a resume of a file that does not exist: {body[0][:200]}"
            if result == "pass" and named:
                problem = _campaign_status(survey, cwd, named.group(1).strip("'\"`.,;:)"))
                if problem:
                    result, detail = "wrong exit code", problem
        if left and result != "processes left":
            detail += " (and processes of the group left running)"
        res = {"id": what, "class": c, "expect": "exit 130, one line", "args": args,
               "rc": rc, "result": result, "detail": detail, "note": note,
               "seconds": round(time.monotonic() - t0, 2), "stderr": err[-2000:],
               "stdout": out[-1000:]}
        results.append(res)
        if result == "pass":
            shutil.rmtree(cwd, ignore_errors=True)
        print(f"  [{c}] {what}: {result} {detail[:150]}", flush=True)
    return results


# ----------------------------------------------------------------------------- executor loss
LOSS_CAMPAIGN = ["bifurcation", "--model", "sdof", "--start", "0.5", "--stop", "0.9",
                 "--points", "24", "--transient", "6000", "--record", "10", "--set",
                 "zeta=0.05", "-q", "--out", "F.h5"]
TINY_CAMPAIGN = ["bifurcation", "--model", "sdof", "--start", "0.5", "--stop", "0.6",
                 "--points", "3", "--transient", "2", "--record", "2", "-q", "--out", "tiny.h5"]
LOSS_PLANS = ("tiny campaign on a live scheduler (control)",
              "scheduler SIGKILLed during a campaign",
              "tiny campaign on --cluster local --workers 1 (control)")


def _wait_for(pred, timeout: float, step: float = 0.1) -> bool:
    t_end = time.monotonic() + timeout
    while time.monotonic() < t_end:
        if pred():
            return True
        time.sleep(step)
    return False


def _dask_lines(err: str) -> tuple[list[str], list[str]]:
    lines = [ln for ln in err.splitlines() if ln.strip()]
    info = []
    while lines and lines[0].startswith("Dask:"):
        info.append(lines.pop(0))
    return info, lines


def _judge_loss(rc, err, timed_out, expect_rc: int, needs: tuple[str, ...]) -> tuple[str, str]:
    info, body = _dask_lines(err)
    shown = " | ".join([*info, *body])[:300]
    if "Traceback" in err:
        exc = next((ln for ln in reversed(body) if re.match(
            r"^\w[\w.]*(Error|Exception|Interrupt)\b", ln)), body[-1] if body else "")
        return "traceback", f"exit {rc}: {exc[:200]}"
    if timed_out:
        return "hang/timeout", "no exit in time"
    if re.search(r"Warning\b|leaked semaphore", err):
        return "leaked warning", next((ln for ln in body if re.search(
            r"Warning\b|leaked semaphore", ln)), "")[:200]
    if rc != expect_rc:
        return "wrong exit code", f"exit {rc}, expected {expect_rc}: {shown or '(none)'}"
    if expect_rc == 0:
        return _dashboard_check(info) if not body else ("multi-line error", f"on stderr: {shown}")
    if len(body) != 1 or not body[0].startswith("Error:"):
        return "multi-line error", f"{len(body)} lines after the info: {shown}"
    missing = [n for n in needs if n not in body[0]]
    if missing:
        return "vague message", f"names not {missing}: {body[0][:200]}"
    return _dashboard_check(info)


def _dashboard_check(info: list[str]) -> tuple[str, str]:
    """The ``Dask:`` info line names no dashboard: none is served (no bokeh, --no-dashboard)."""
    if any("dashboard" in ln.lower() for ln in info):
        return "vague message", f"misleading: the info line names a dashboard none serves: " \
            f"{info[0][:200]}"
    return "pass", ""


def executor_loss_cases(survey: Survey) -> list[dict]:
    """Class 'executor loss': a scheduler and one worker on loopback; a tiny campaign on it
    (control), then a campaign whose scheduler is SIGKILLed once its journal has data: exit 1,
    one ``Error:`` line naming the scheduler and ``cfdyn campaign resume F.h5``, the file
    opens; the ``Dask:`` info line names no dashboard (none is served).  Every process started
    is killed by its group whatever happens."""
    c = CLASSES[11]
    cwd = survey.base / "loss"
    cwd.mkdir(parents=True)
    results = []
    groups: list[subprocess.Popen] = []
    logs = []

    def start(cmd, name):
        f_out = open(cwd / f"{name}.log", "wb")
        logs.append(f_out)
        p = subprocess.Popen([survey.python, *cmd], cwd=cwd, env=survey.env, stdout=f_out,
                             stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                             start_new_session=True)
        groups.append(p)
        return p

    def record(what, args, rc, result, detail, err, t0):
        results.append({"id": what, "class": c, "expect": "see docstring", "args": args,
                        "rc": rc, "result": result, "detail": detail,
                        "seconds": round(time.monotonic() - t0, 2), "stderr": err[-2000:]})
        print(f"  [{c}] {what}: {result} {detail[:150]}", flush=True)

    def campaign(args):
        p = subprocess.Popen([survey.python, *survey.entry, *args], cwd=cwd, env=survey.env,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             stdin=subprocess.DEVNULL, start_new_session=True)
        groups.append(p)
        return p

    def finish(p, timeout):
        try:
            _o, e = p.communicate(timeout=timeout)
            return p.returncode, e.decode(errors="replace"), False
        except subprocess.TimeoutExpired:
            _kill_group(p)
            _o, e = p.communicate()
            return p.returncode, e.decode(errors="replace"), True

    try:
        t0 = time.monotonic()
        sched_file = cwd / "scheduler.json"
        start(["-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port", "0",
               "--no-dashboard", "--scheduler-file", str(sched_file)], "scheduler")

        def address():
            try:
                return json.loads(sched_file.read_text())["address"]
            except (OSError, ValueError, KeyError):
                return None

        if not _wait_for(lambda: address() is not None, 90):
            for what in LOSS_PLANS[:2]:
                record(what, [], None, "setup failed", "no scheduler file in 90 s",
                       (cwd / "scheduler.log").read_text(errors="replace"), t0)
        else:
            addr = address()
            start(["-m", "distributed.cli.dask_worker", addr, "--nthreads", "1", "--nworkers",
                   "1", "--host", "127.0.0.1", "--no-dashboard"], "worker")
            if not _wait_for(lambda: "Registered to" in (cwd / "worker.log").read_text(
                    errors="replace"), 90):
                for what in LOSS_PLANS[:2]:
                    record(what, [], None, "setup failed", "the worker did not register",
                           (cwd / "worker.log").read_text(errors="replace"), t0)
            else:
                args = [*TINY_CAMPAIGN, "--scheduler", addr]
                rc, err, to = finish(campaign(args), 120)
                result, detail = _judge_loss(rc, err, to, 0, ())
                record(LOSS_PLANS[0], args, rc, result, detail, err, t0)
                t0 = time.monotonic()
                args = [*LOSS_CAMPAIGN, "--scheduler", addr]
                p = campaign(args)
                journal = cwd / "F.h5.journal"
                ready = _wait_for(lambda: p.poll() is not None or (
                    journal.is_file() and journal.stat().st_size > 0), 240)
                if p.poll() is not None or not ready:
                    rc, err, to = finish(p, 5)
                    record(LOSS_PLANS[1], args, rc, "setup failed",
                           f"the journal had no data before the campaign ended (exit {rc})"
                           if ready else "no journal data in 240 s", err, t0)
                else:
                    os.killpg(groups[0].pid, signal.SIGKILL)
                    rc, err, to = finish(p, 180)
                    result, detail = _judge_loss(rc, err, to, 1,
                                                 ("scheduler", "cfdyn campaign resume F.h5"))
                    if result == "pass":
                        problem = _campaign_status(survey, cwd, "F.h5")
                        if problem:
                            result, detail = "wrong exit code", problem
                    record(LOSS_PLANS[1], args, rc, result, detail, err, t0)
    finally:
        for p in groups:
            _kill_group(p)
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                pass
        for f in logs:
            f.close()
    t0 = time.monotonic()
    args = [*TINY_CAMPAIGN, "--cluster", "local", "--workers", "1"]
    args[args.index("tiny.h5")] = "tiny_local.h5"
    p = campaign(args)
    try:
        rc, err, to = finish(p, 180)
    finally:
        _reap_group(p.pid, 5.0)
    result, detail = _judge_loss(rc, err, to, 0, ())
    record(LOSS_PLANS[2], args, rc, result, detail, err, t0)
    if all(r["result"] == "pass" for r in results):
        shutil.rmtree(cwd, ignore_errors=True)
    return results


WARM20 = (
    ["orbit", "--omega-h", "0.3"],
    ["continue", "--start", "0.4", "--stop", "0.42"],
    ["limit", "--range", "0.38", "0.45"],
    ["limit", "--over", "k=0:0.3:2", "--range", "0.38", "0.45", "--plot", "w.png"],
    ["map", "--x", "omega_h=0.3:0.4:2", "--y", "k=0:0.1:2", "--grazing", "--transient", "2",
     "--record", "2", "--workers", "1", "-q", "--out", "w.h5"],
    ["orbit", "--model", "sdof", "--omega-h", "0.5"],
    [*SDOF_CONTINUE],
    ["limit", "--model", "sdof", "--over", "F_m=0.1:0.2:2", "--method", "sweep", "--transient",
     "2", "--record", "2", "--workers", "1", "-q", "--out", "w.h5"],
)


def warm20(survey: Survey) -> float:
    """Compile (or load) the kernels of the orbit, continuation, grazing and limit-curve
    commands, one after another, so that the signal cases time the same code on both trees."""
    t0 = time.monotonic()
    for i, args in enumerate(WARM20):
        d = survey.base / f"_warm20_{i}"
        d.mkdir(parents=True, exist_ok=True)
        survey.run(args, d, timeout=600)
        shutil.rmtree(d, ignore_errors=True)
    return time.monotonic() - t0


# ----------------------------------------------------------------------------- main
def all_cases(param_specs) -> list[Case]:
    return (grid_cases() + set_cases(param_specs) + nonsense_cases() + textbook_cases()
            + path_cases() + size_cases() + spec_cases() + damaged_cases()
            + overwrite_cases() + damaged20_cases() + api_cases() + first_hour_cases())


def param_specs_of(survey: Survey) -> dict:
    """Parameter names and their specs per model, from the code under test."""
    code = ("import json, cfdyn.params as p\n"
            "out = {m: {n: dict(kind=s.kind.__name__, lo=s.lo, hi=s.hi, lo_open=s.lo_open, "
            "hi_open=s.hi_open, choices=s.choices) for n, s in p.specs(c).items()} "
            "for m, c in p.PARAM_CLASSES.items()}\nprint(json.dumps(out))")
    r = subprocess.run([survey.python, "-c", code], capture_output=True, text=True,
                       env=survey.env)
    if r.returncode != 0:
        sys.exit(f"cannot read cfdyn.params: {r.stderr.strip()}")
    kinds = {"float": float, "int": int, "str": str, "bool": bool, "tuple": tuple}

    class S:
        def __init__(self, d):
            self.__dict__.update(d)
            self.kind = kinds[d["kind"]]

    return {m: {n: S(d) for n, d in v.items()} for m, v in json.loads(r.stdout).items()}


def warm(survey: Survey, workers: int) -> float:
    """Compile (or load) every model's kernels once, so that no case pays the compile."""
    t0 = time.monotonic()
    jobs = []
    for m in MODELS:
        for cmd in ("simulate", "classify", "poincare", "spectrum"):
            jobs.append(small(cmd, m))
        if m != "lorenz":
            jobs.append(small("bifurcation", m, "--out", "w.h5"))
    jobs.append(small("limit", "sdof"))
    jobs.append(small("bifurcation", "lorenz", "--param", "rho", "--start", "20", "--stop",
                      "28", "--out", "w.h5"))

    def go(i_args):
        i, args = i_args
        d = survey.base / f"_warm{i}"
        d.mkdir(parents=True, exist_ok=True)
        survey.run(args, d, timeout=600)
        shutil.rmtree(d, ignore_errors=True)

    with cf.ThreadPoolExecutor(workers) as ex:
        list(ex.map(go, enumerate(jobs)))
    return time.monotonic() - t0


def table(results: list[dict]) -> str:
    by = defaultdict(Counter)
    n = Counter()
    for r in results:
        n[r["class"]] += 1
        if r["result"] != "pass":
            by[r["class"]][r["result"]] += 1
    kinds = [k for k in KINDS if any(by[c][k] for c in by)]
    classes = [c for c in (*CLASSES, "interrupts") if n[c]]
    head = ["class", "cases", "failed", *kinds]
    rows = [[c, str(n[c]), str(sum(by[c].values())), *(str(by[c][k] or "") for k in kinds)]
            for c in classes]
    total = ["total", str(sum(n.values())), str(sum(sum(v.values()) for v in by.values())),
             *(str(sum(by[c][k] for c in by) or "") for k in kinds)]
    rows.append(total)
    w = [max(len(r[i]) for r in [head, *rows]) for i in range(len(head))]
    fmt = lambda r: "  ".join(x.ljust(w[0]) if i == 0 else x.rjust(w[i])  # noqa: E731
                              for i, x in enumerate(r))
    sep = "-" * len(fmt(head))
    return "\n".join([fmt(head), sep, *map(fmt, rows[:-1]), sep, fmt(rows[-1])])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--python", default=sys.executable, help="Interpreter of the code under test.")
    ap.add_argument("--pythonpath", help="Folder put first on PYTHONPATH (code under test).")
    ap.add_argument("--json", type=Path, help="Write every result to this JSON file.")
    ap.add_argument("--only", help="Only the classes whose name contains this text (or one "
                                   "of several, comma-separated).")
    ap.add_argument("--interrupts", action="store_true", help="Also run the signal cases.")
    ap.add_argument("--workers", type=int, default=2, help="Cases run at once (threads).")
    ap.add_argument("--timeout", type=float, default=60.0, help="Seconds per case.")
    ap.add_argument("--no-warm", action="store_true", help="Skip compiling the kernels first.")
    ap.add_argument("--list", action="store_true", help="Print the cases and exit.")
    ap.add_argument("--keep", action="store_true", help="Keep the case folders.")
    a = ap.parse_args(argv)

    base = Path(tempfile.mkdtemp(prefix="cfdyn_hostile_"))
    survey = Survey(a.python, a.pythonpath, a.timeout, base)
    cases = all_cases(param_specs_of(survey))
    only = [w.strip().lower() for w in (a.only or "").split(",") if w.strip()]

    def chosen(cls: str) -> bool:
        return not only or any(w in cls.lower() for w in only)

    cases = [c for c in cases if chosen(c.cls)]
    want_interrupts = a.interrupts and (not only or any(w in "interrupts" for w in only))
    want_int20 = a.interrupts and chosen(CLASSES[10])
    want_loss = a.interrupts and chosen(CLASSES[11])
    if a.list:
        for c in cases:
            print(f"{c.cls:28s} {c.expect:7s} {c.id}")
        for what, *_ in interrupt20_plans() if want_int20 else ():
            print(f"{CLASSES[10]:28s} {'130':7s} {what}")
        for what in LOSS_PLANS if want_loss else ():
            print(f"{CLASSES[11]:28s} {'1/0':7s} {what}")
        return 0
    print(f"code under test: {survey.where()} ({' '.join([a.python, *survey.entry])})")
    extra_signals = " + new interrupts" * want_int20 + " + executor loss" * want_loss
    print(f"{len(cases)} cases{' + interrupts' if want_interrupts else ''}{extra_signals}, "
          f"{a.workers} at a time, timeout {a.timeout:g} s; folder {base}")
    if not a.no_warm and (cases or want_interrupts or want_int20 or want_loss):
        print(f"warm-up (kernels compiled or loaded): {warm(survey, a.workers):.0f} s",
              flush=True)
    if not a.no_warm and (want_int20 or any(c.cls in CLASSES[7:] for c in cases)):
        print(f"warm-up of the orbit/continuation/grazing kernels: {warm20(survey):.0f} s",
              flush=True)
    t0 = time.monotonic()
    if any(c.setup and c.setup[0] == "campaign" for c in cases):
        survey.make_templates()
        if survey.template_error:
            print(survey.template_error)
    if any(c.setup and c.setup[0] == "campaign" and c.setup[1] in ("chart", "branch")
           for c in cases):
        survey.make_issue20_templates()
        if survey.template_error:
            print(survey.template_error)
    results = []
    lock = threading.Lock()
    with cf.ThreadPoolExecutor(a.workers) as ex:
        futs = {ex.submit(survey.one, c, i): c for i, c in enumerate(cases)}
        for k, fut in enumerate(cf.as_completed(futs), 1):
            r = fut.result()
            with lock:
                results.append(r)
            if k % 50 == 0:
                print(f"  {k}/{len(cases)} done, {time.monotonic() - t0:.0f} s", flush=True)
    if want_interrupts:
        results += interrupt_cases(survey)
    if want_int20:
        t1 = time.monotonic()
        results += interrupt20_cases(survey)
        print(f"{CLASSES[10]}: {time.monotonic() - t1:.0f} s", flush=True)
    if want_loss:
        t1 = time.monotonic()
        results += executor_loss_cases(survey)
        print(f"{CLASSES[11]}: {time.monotonic() - t1:.0f} s", flush=True)
    order = {c.id: i for i, c in enumerate(cases)}
    results.sort(key=lambda r: order.get(r["id"], len(order)))
    print(f"\n{len(results)} cases in {time.monotonic() - t0:.0f} s\n")
    print(table(results))
    fails = [r for r in results if r["result"] != "pass"]
    if fails:
        print("\nfailures (first 3 of each class and kind):")
        seen = Counter()
        for r in fails:
            key = (r["class"], r["result"])
            seen[key] += 1
            if seen[key] <= 3:
                print(f"  [{r['class']}] {r['result']}: {r['id']} -> {r['detail']}")
    if a.json:
        a.json.write_text(json.dumps({"python": a.python, "pythonpath": a.pythonpath,
                                      "code": survey.where(), "results": results}, indent=1))
        print(f"\nresults written to {a.json}")
    if not a.keep:
        shutil.rmtree(base, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
