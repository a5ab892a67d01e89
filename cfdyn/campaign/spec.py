"""Campaign specifications: a TOML file (``campaigns/*.toml``) read into a validated dataclass.

Format (every field but ``[[axes]]`` has a default; see docs/campaigns.md)::

    [campaign]
    name = "omega_h orbit diagram"      # free text
    model = "bending-torsion"           # bending-torsion | torsional | sdof | duffing | ...

    [params]                            # fixed parameter values (model names, SI units)
    k = 0.1

    [[axes]]                            # one or two sweep axes; the first is continued
    name = "omega_h"                    # omega_h or any numeric model parameter
    start = 0.05
    stop = 1.5
    points = 200                        # or: values = [0.1, 0.2, ...]

    [sweep]
    direction = "both"                  # up | down | both (continuation along axis 1)
    initial_conditions = 1              # > 1: that many random starts per point, no continuation
    seed = 0

    [integration]
    transient = 60                      # forcing periods dropped at each point
    record = 40                         # forcing periods analysed at each point
    steps_per_mesh = 0                  # 0: the default of docs/accuracy.md
    min_mesh_periods = 400              # the transient lasts at least this many mesh periods
    settle = true                       # end each transient when the response has settled
                                        # (transient is then the maximum; false: fixed)

    [analysis]
    section = "forcing"                 # forcing | mesh | max (maxima of delta/b)
    max_sections = 200                  # section points kept per point
    lyapunov = false                    # largest exponent per point (slower)
    max_period = 32
    tol = 1e-5
"""

from __future__ import annotations

import json
import math
import numbers
import tomllib
from dataclasses import asdict, dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..errors import ParameterError
from ..params import PARAM_CLASSES, make_params, specs, unknown_name_error
from ..validate import (
    MAX_CAMPAIGN_POINTS,
    MAX_FORCING_PERIODS,
    OMEGA_H_MAX,
    OMEGA_H_MIN,
    OMEGA_H_WHY,
)

SECTIONS = ("forcing", "mesh", "max")
DIRECTIONS = ("up", "down", "both")


@dataclass(frozen=True)
class Axis:
    name: str
    values: tuple[float, ...]

    @property
    def size(self) -> int:
        return len(self.values)


@dataclass(frozen=True)
class CampaignSpec:
    model: str
    axes: tuple[Axis, ...]
    params: dict = field(default_factory=dict)
    name: str = ""
    direction: str = "both"
    initial_conditions: int = 1
    seed: int = 0
    segments: int = 1  # pieces each branch is split into, run in parallel (campaign/seams.py)
    transient: int = 60
    record: int = 40
    steps_per_mesh: int = 0
    min_mesh_periods: int = 400  # floor of the transient in mesh periods (record: a quarter)
    # end each point's transient when its section has settled (cfdyn.analysis.settling), the
    # transient its maximum; a new spec has it on (build_spec), a file stored before it (no
    # settle in its text) off
    settle: bool = False
    section: str = "forcing"
    max_sections: int = 200
    lyapunov: bool = False
    max_period: int = 32
    tol: float = 1e-5
    omega_h: float | None = None  # fixed omega_h when it is not an axis
    task: str = "orbit"  # orbit: sections and regimes per point; limit: limit search per
    # point; panels: the paper's response panels, one column per point (no HDF5 campaign);
    # vibration: housing vibration in X per pinion speed (Fig. 12, no HDF5 campaign)
    limit_range: tuple[float, float] = (0.05, 1.5)
    limit_tol: float = 1e-3
    limit_method: str = "sweep"  # of each point's limit: sweep (bisection) or grazing
    # per-point physical quantities and spectra of a gear model (issue 25, cfdyn.quantities)
    quantities: bool = True
    spectrum_observables: tuple[str, ...] | None = None  # None: the model's default
    spectrum_periods: int = 4  # the last forcing periods of the record in each spectrum (at
    # most the record: ``spectrum_window``)
    spectrum_max_order: float = 4.0  # mesh orders stored
    # tolerance samples (cfdyn.sampling): parameter -> "kind:a:b", over the axis "sample"
    sampling: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        d = asdict(self)
        d["axes"] = [{"name": a.name, "values": list(a.values)} for a in self.axes]
        return d

    def to_toml(self) -> str:
        """A TOML text that reads back into the same spec."""
        lines = ["[campaign]", f"name = {_toml_value(self.name)}",
                 f"model = {_toml_value(self.model)}"]
        if self.omega_h is not None:
            lines.append(f"omega_h = {self.omega_h!r}")
        lines.append("\n[params]")
        for k, v in self.params.items():
            lines.append(f"{k} = {_toml_value(v)}")
        for a in self.axes:
            lines += ["\n[[axes]]", f'name = "{a.name}"',
                      "values = [" + ", ".join(repr(float(x)) for x in a.values) + "]"]
        lines += ["\n[sweep]", f'direction = "{self.direction}"',
                  f"initial_conditions = {self.initial_conditions}", f"seed = {self.seed}",
                  *([f"segments = {self.segments}"] if self.segments != 1 else []),
                  "\n[integration]", f"transient = {self.transient}", f"record = {self.record}",
                  f"steps_per_mesh = {self.steps_per_mesh}",
                  f"min_mesh_periods = {self.min_mesh_periods}",
                  f"settle = {'true' if self.settle else 'false'}",
                  "\n[analysis]", f'section = "{self.section}"',
                  f"max_sections = {self.max_sections}",
                  f"lyapunov = {'true' if self.lyapunov else 'false'}",
                  f"max_period = {self.max_period}", f"tol = {self.tol!r}",
                  f'task = "{self.task}"',
                  f"limit_range = [{self.limit_range[0]!r}, {self.limit_range[1]!r}]",
                  f"limit_tol = {self.limit_tol!r}"]
        if self.task == "limit":  # the other tasks keep the text (and digest) they had
            lines.append(f'limit_method = "{self.limit_method}"')
        # written where not the default, so the specs before them keep their text
        if not self.quantities:
            lines.append("quantities = false")
        if self.spectrum_observables is not None:
            lines.append(f"spectrum_observables = {_toml_value(list(self.spectrum_observables))}")
        if self.spectrum_periods != 4:
            lines.append(f"spectrum_periods = {self.spectrum_periods}")
        if self.spectrum_max_order != 4.0:
            lines.append(f"spectrum_max_order = {self.spectrum_max_order!r}")
        if self.sampling:
            lines.append("\n[sampling]")
            lines += [f"{k} = {_toml_value(v)}" for k, v in self.sampling.items()]
        return "\n".join(lines) + "\n"


def _toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return json.dumps(v)  # a JSON string is a TOML basic string (same escapes)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    return repr(v)


def _finite_number(what: str, v) -> float:
    from ..validate import shown

    try:
        ok = not isinstance(v, bool) and isinstance(v, numbers.Real) and math.isfinite(v)
    except OverflowError:  # an integer beyond the floats
        ok = False
    if not ok:
        raise ParameterError(f"{what} = {shown(v)} is not allowed: allowed is a finite number")
    return float(v)


def axis_values(name: str, start=None, stop=None, points=None, values=None) -> tuple[float, ...]:
    """Values of a sweep axis from ``start/stop/points`` (inclusive linspace) or a list; at
    most ``MAX_CAMPAIGN_POINTS`` of them, checked before any is made."""
    if values is not None:
        if not isinstance(values, (list, tuple)):
            raise ParameterError(f"axis '{name}': values = {values!r} is not a list of numbers")
        if len(values) > MAX_CAMPAIGN_POINTS:
            raise ParameterError(f"axis '{name}' has {len(values):,} values: allowed are at most "
                                 f"{MAX_CAMPAIGN_POINTS:,} points in a campaign")
        vals = tuple(_finite_number(f"axis '{name}': an entry of values", v) for v in values)
        if not vals:
            raise ParameterError(f"axis '{name}': values is empty: give at least one value")
        if len(vals) > 1 and len(set(vals)) == 1:
            raise ParameterError(f"axis '{name}': values are {len(vals)} copies of {vals[0]:g}: "
                                 "give different values (or one)")
        return vals
    if start is None or stop is None or points is None:
        raise ParameterError(f"axis '{name}' needs start, stop and points (or values)")
    a = _finite_number(f"axis '{name}': start", start)
    b = _finite_number(f"axis '{name}': stop", stop)
    if isinstance(points, bool) or not isinstance(points, numbers.Integral) or \
            not 1 <= points <= MAX_CAMPAIGN_POINTS:
        raise ParameterError(f"axis '{name}': points = {points!r} is out of range: allowed is an "
                             f"integer from 1 to {MAX_CAMPAIGN_POINTS:,}")
    if points > 1 and a == b:
        raise ParameterError(f"axis '{name}': start = stop = {a:g} with {points} points: the "
                             "range is empty: give start != stop, or points = 1")
    return tuple(float(x) for x in np.linspace(a, b, int(points)))


def _check_axis_name(model: str, name: str, sampling: dict | None = None) -> None:
    if name == "omega_h":
        return
    if name == "sample":  # the index of a tolerance sample (cfdyn.sampling)
        if not sampling:
            raise ParameterError("axis 'sample' needs a [sampling] table (parameter = "
                                 "\"kind:a:b\"): the distributions the samples are drawn from")
        return
    if name == "rpm":  # the pinion speed: omega_h = rpm / rpm_per_omega_h at each point
        from ..models import get_model, require

        require(get_model(model), "gear_geometry", "a sweep over the pinion speed (rpm)")
        return
    sp = specs(PARAM_CLASSES[model])
    if name not in sp:
        raise unknown_name_error(name, [*sp, "omega_h"], what="sweep parameter")
    if sp[name].kind not in (int, float):
        raise ParameterError(f"sweep parameter '{name}' is not numeric: allowed are omega_h "
                             "and the numeric parameters of the model")


def build_spec(model: str, axes: list[dict], params: dict | None = None,
               stored: bool = False, **options) -> CampaignSpec:
    """Validate everything once, here: a bad spec fails before any computation.  ``stored``:
    the spec of an existing file, checked by the rules it was made under (the rules added
    since for new specs, ``new`` in ``_validate_options``, do not lock a user out of a
    finished study)."""
    if not isinstance(model, str):
        raise ParameterError(f"campaign field 'model' = {model!r} is not a model name: allowed "
                             "is one of " + ", ".join(PARAM_CLASSES))
    if model not in PARAM_CLASSES:
        raise unknown_name_error(model, PARAM_CLASSES, what="model")
    if not isinstance(params, (dict, type(None))):
        raise ParameterError(f"campaign table [params] = {params!r} is not a table of "
                             "name = value")
    params = dict(params or {})
    if not isinstance(axes, (list, tuple)):
        raise ParameterError(f"campaign field 'axes' = {axes!r} is not a list of [[axes]] "
                             "tables: give one or two")
    if not 1 <= len(axes) <= 2:
        raise ParameterError(f"a campaign has one or two [[axes]], not {len(axes)}")
    ax = []
    for a in axes:
        if not isinstance(a, dict):
            raise ParameterError(f"campaign axis {a!r} is not a table: write it as [[axes]] "
                                 "with name and start/stop/points or values")
        name = a.get("name")
        if not isinstance(name, str) or not name:
            raise ParameterError(f"every [[axes]] entry needs a name (a string), not {name!r}")
        unknown = set(a) - {"name", "start", "stop", "points", "values"}
        if unknown:
            raise unknown_name_error(sorted(unknown)[0], ["name", "start", "stop", "points",
                                                          "values"], what="key of [[axes]]")
        _check_axis_name(model, name, options.get("sampling"))
        ax.append(Axis(name, axis_values(name, a.get("start"), a.get("stop"), a.get("points"),
                                         a.get("values"))))
        if name == "sample" and any(v < 0 or v != int(v) for v in ax[-1].values):
            raise ParameterError("axis 'sample' takes sample numbers 0, 1, 2, ...: integers "
                                 ">= 0")
    if len(ax) == 2 and ax[0].name == ax[1].name:
        raise ParameterError(f"the two axes sweep the same parameter '{ax[0].name}'")
    if not stored:
        options.setdefault("settle", True)
    if "transient" in options and options["transient"] is None:
        # the commands' and the API's default (a spec file has no None; one without
        # `transient` keeps the field's default): a sweep's or a map's most transient is
        # long when it settles, a limit search's trials keep the fixed default
        from ..analysis.settling import FIXED_TRANSIENT, default_transient

        options["transient"] = (default_transient(options.get("settle", False))
                                if options.get("task", "orbit") == "orbit"
                                else FIXED_TRANSIENT)
    for key, value in options.items():
        _check_type(key, value)
    if options.get("sampling"):
        _check_sampling(model, options["sampling"], [a.name for a in ax])
    if options.get("limit_method") == "grazing" and "limit_tol" not in options:
        from ..analysis.limits import DEFAULT_TOL

        options["limit_tol"] = DEFAULT_TOL["grazing"]
    if "limit_range" in options:
        options["limit_range"] = tuple(float(x) for x in options["limit_range"])
    if options.get("spectrum_observables") is not None:
        options["spectrum_observables"] = tuple(options["spectrum_observables"])
    if "spectrum_max_order" in options:
        options["spectrum_max_order"] = float(options["spectrum_max_order"])
    for key in ("tol", "omega_h", "limit_tol"):
        if options.get(key) is not None:
            options[key] = float(options[key])
    for key, kind in OPTION_TYPES.items():
        if kind is int and key in options:
            options[key] = int(options[key])
    spec = CampaignSpec(model=model, axes=tuple(ax), params=params, **options)
    _validate_options(spec, new=not stored)
    # every point's parameter set must be valid: check the corners and the fixed values
    make_params(model, params)  # the fixed values alone must be valid
    for a in spec.axes:
        if a.name == "sample":
            continue  # the sampled values are checked by _check_sampling and at each point
        if a.name == "omega_h":
            if min(a.values) < 1e-6:
                raise ParameterError(f"axis 'omega_h' has the value {min(a.values):g}: allowed "
                                     "are omega_h >= 1e-6")
        elif a.name == "rpm":
            if min(a.values) <= 0:
                raise ParameterError(f"axis 'rpm' has the value {min(a.values):g}: allowed is "
                                     "a pinion speed > 0 rev/min")
        else:
            for v in (min(a.values), max(a.values)):
                try:
                    make_params(model, {**params, a.name: v})
                except ParameterError as exc:
                    if "geometry" in str(exc):
                        continue  # recorded per point as failed, with the reason
                    raise
    return spec


# the type of every option (TOML gives ints for 1 and floats for 1.0; a float field takes both)
OPTION_TYPES = {
    "name": str, "direction": str, "initial_conditions": int, "seed": int, "segments": int,
    "transient": int,
    "record": int, "steps_per_mesh": int, "min_mesh_periods": int, "settle": bool,
    "section": str,
    "max_sections": int, "lyapunov": bool, "max_period": int, "tol": float, "omega_h": float,
    "task": str, "limit_range": "range", "limit_tol": float, "limit_method": str,
    "quantities": bool, "spectrum_observables": "names", "spectrum_periods": int,
    "spectrum_max_order": float, "sampling": "table",
}


def _check_type(key: str, value) -> None:
    kind = OPTION_TYPES.get(key)
    if kind is None:
        raise unknown_name_error(key, OPTION_TYPES, what="campaign option")
    if key == "omega_h" and value is None:
        return
    names = {str: "a string", int: "an integer", bool: "true or false", float: "a number",
             "range": "[A, B], two numbers", "names": "a list of observable names",
             "table": "a table of parameter = \"kind:a:b\""}
    if kind is float:
        ok = isinstance(value, numbers.Real) and not isinstance(value, bool) and \
            math.isfinite(value)
    elif kind is int:
        ok = isinstance(value, numbers.Integral) and not isinstance(value, bool)
    elif kind == "table":
        ok = isinstance(value, dict) and all(isinstance(v, str) for v in value.values())
    elif kind == "names":
        ok = isinstance(value, (list, tuple)) and all(isinstance(x, str) for x in value)
    elif kind == "range":
        ok = isinstance(value, (list, tuple)) and len(value) == 2 and all(
            isinstance(x, numbers.Real) and not isinstance(x, bool) and math.isfinite(x)
            for x in value)
    else:
        ok = isinstance(value, kind)
    if not ok:
        raise ParameterError(f"campaign option '{key}' = {value!r} is not allowed: allowed is "
                             f"{names[kind]}")


def _check_sampling(model: str, sampling: dict, axes: list[str]) -> None:
    """A ``[sampling]`` table: numeric parameters of the model (not an axis), distributions
    that parse, and the axis ``sample`` to draw them over."""
    from ..params import numeric_parameter
    from ..sampling import parse_sampling

    for name in sampling:
        numeric_parameter(PARAM_CLASSES[model], name)
        if name in axes:
            raise ParameterError(f"parameter '{name}' is both sampled and an axis: allowed is "
                                 "one of the two")
    parse_sampling(sampling)
    if "sample" not in axes:
        raise ParameterError("a [sampling] table needs the axis 'sample' (sample numbers "
                             "0 .. N-1) to draw its samples over")


def _swept_frequency(spec: CampaignSpec) -> bool:
    """Whether the forcing frequency is swept: an axis over omega_h (or over the model's own
    frequency, omega of duffing and mathieu), or a limit search, which sweeps omega_h."""
    from ..models import get_model

    names = {"omega_h", "rpm", get_model(spec.model).frequency} - {None}
    return spec.task == "limit" or any(a.name in names for a in spec.axes)


def _validate_options(spec: CampaignSpec, new: bool = True) -> None:
    from ..analysis.limits import DEFAULT_TOL

    def bad(name, value, allowed):
        raise ParameterError(f"campaign option '{name}' = {value!r} is not allowed: allowed is "
                             f"{allowed}")

    if spec.direction not in DIRECTIONS:
        bad("direction", spec.direction, "up, down or both")
    if spec.section not in SECTIONS:
        bad("section", spec.section, "forcing, mesh or max")
    for name, lo, hi in (("initial_conditions", 1, 10_000),
                         ("transient", 0, MAX_FORCING_PERIODS),
                         ("record", 1, MAX_FORCING_PERIODS),
                         ("min_mesh_periods", 0, MAX_FORCING_PERIODS),
                         ("max_sections", 1, 100_000), ("max_period", 1, 10_000),
                         ("steps_per_mesh", 0, 100_000), ("seed", 0, 2**63 - 1),
                         ("segments", 1, 10_000)):
        v = getattr(spec, name)
        if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
            bad(name, v, f"an integer from {lo:,} to {hi:,}")
    if 0 < spec.steps_per_mesh < 4:
        bad("steps_per_mesh", spec.steps_per_mesh, "0 (default) or an integer >= 4")
    if not 0 < spec.tol < 1:
        bad("tol", spec.tol, "a number with 0 < tol < 1")
    if spec.omega_h is not None and not spec.omega_h >= 1e-6:
        bad("omega_h", spec.omega_h, "a number >= 1e-6")
    if spec.task not in ("orbit", "limit", "panels", "vibration"):
        bad("task", spec.task, "orbit, limit, panels or vibration")
    if spec.task == "vibration" and [a.name for a in spec.axes] != ["rpm"]:
        bad("axes", [a.name for a in spec.axes], "one axis, rpm (pinion speeds), with task = "
            "\"vibration\"")
    if spec.task == "limit" and any(a.name in ("omega_h", "rpm") for a in spec.axes):
        bad("task", spec.task,
            "orbit when omega_h is an axis (a limit search sweeps omega_h itself)")
    # rules of new specs only: a stored spec keeps those it was made under
    if new and spec.omega_h is not None and _swept_frequency(spec):
        bad("omega_h", spec.omega_h, "none when the frequency is an axis or a limit is "
            "searched (the frequency is swept: a fixed omega_h would be ignored)")
    lo, hi = spec.limit_range
    if not 0 < lo < hi:
        bad("limit_range", spec.limit_range, "[A, B] with 0 < A < B")
    if new and not OMEGA_H_MIN <= lo < hi <= OMEGA_H_MAX:
        bad("limit_range", spec.limit_range, f"[A, B] with {OMEGA_H_MIN:g} <= A < B <= "
            f"{OMEGA_H_MAX:g} ({OMEGA_H_WHY})")
    if new and spec.limit_method == "sweep" and not spec.limit_tol >= 1e-9 * (hi - lo):
        bad("limit_tol", spec.limit_tol, f"a number from {1e-9 * (hi - lo):.3g} (1e-9 of the "
            "range) with limit_method = \"sweep\"")
    if spec.limit_method not in DEFAULT_TOL:
        bad("limit_method", spec.limit_method, " or ".join(DEFAULT_TOL))
    if spec.limit_method == "grazing" and not 1e-12 <= spec.limit_tol <= 1e-3:
        bad("limit_tol", spec.limit_tol, "a number from 1e-12 to 1e-3 with limit_method = "
            '"grazing" (the location tolerance of each grazing point; 1e-8 is usual)')
    if not 0 < spec.limit_tol < hi - lo:
        bad("limit_tol", spec.limit_tol, "a number with 0 < limit_tol < B - A")
    _validate_spectra(spec, bad)
    dirs = 2 if spec.direction == "both" else 1
    n2 = spec.axes[1].size if len(spec.axes) == 2 else 1
    total = (dirs + spec.initial_conditions - 1) * n2 * spec.axes[0].size
    if total > MAX_CAMPAIGN_POINTS:
        raise ParameterError(f"the campaign has {total:,} points (branches x values): allowed "
                             f"are at most {MAX_CAMPAIGN_POINTS:,}; split it into several")


def _validate_spectra(spec: CampaignSpec, bad) -> None:
    """The per-point spectra's options: observables the model records, a window within the
    record, and, where spectra are stored, one forcing period at every point (the same
    frequency bins along the sweep)."""
    from ..models import get_model
    from ..quantities import observable_names_of_model

    if isinstance(spec.spectrum_periods, bool) or not 1 <= spec.spectrum_periods <= 10_000:
        bad("spectrum_periods", spec.spectrum_periods, "an integer from 1 to 10,000 (the "
            "record's length where it is shorter)")
    if not 0 < spec.spectrum_max_order <= MAX_SPECTRUM_ORDER:
        bad("spectrum_max_order", spec.spectrum_max_order,
            f"a number of mesh orders with 0 < spectrum_max_order <= {MAX_SPECTRUM_ORDER:g}")
    names = observable_names_of_model(get_model(spec.model))
    for name in spec.spectrum_observables or ():
        if name not in names:
            bad("spectrum_observables", list(spec.spectrum_observables),
                f"a list of names from {', '.join(names)}")
    if spec.spectrum_observables and spectrum_bins(spec) is None:
        bad("spectrum_observables", list(spec.spectrum_observables),
            "[] when an axis changes the forcing period (z1, n1 or k: the points' spectra "
            "would have different bins)")


MAX_SPECTRUM_ORDER = 8.0
PERIOD_PARAMS = ("z1", "n1", "k")  # the numeric parameters the forcing period depends on


def speed_sweep(spec: CampaignSpec) -> bool:
    """Whether ``spec`` sweeps the speed alone: one axis, over omega_h or rpm."""
    return len(spec.axes) == 1 and spec.axes[0].name in ("omega_h", "rpm")


def stores_quantities(spec: CampaignSpec) -> bool:
    """Whether a campaign of ``spec`` stores per-point physical quantities: an orbit sweep of
    the speed alone (``speed_sweep``) of a gear model that has them, ``quantities = true``."""
    from ..models import get_model
    from ..quantities import model_physical_names

    return (spec.task == "orbit" and spec.quantities and speed_sweep(spec)
            and bool(model_physical_names(get_model(spec.model))))


def for_points(spec: CampaignSpec) -> CampaignSpec:
    """``spec`` as a point is computed from it (``point.compute_point``): the choices that
    depend on the axes (``stores_quantities``, the spectra's observables) resolved into
    ``quantities`` and ``spectrum_observables``, so that the spec without its axes the runner
    sends with each point decides the same.  A spec without axes is taken as resolved."""
    import dataclasses

    if not spec.axes:
        return spec
    return dataclasses.replace(spec, quantities=stores_quantities(spec),
                               spectrum_observables=spectrum_observables(spec))


def spectrum_observables(spec: CampaignSpec) -> tuple[str, ...]:
    """What the campaign stores the spectra of: the spec's list, else the model's default
    where it stores quantities (none for a limit task)."""
    from ..models import get_model
    from ..quantities import default_spectrum_observables

    if spec.task != "orbit":
        return ()
    if spec.spectrum_observables is not None:
        return spec.spectrum_observables
    names = default_spectrum_observables(get_model(spec.model)) if stores_quantities(spec) \
        else ()
    return names if names and spectrum_bins(spec) is not None else ()


def spectrum_bins(spec: CampaignSpec) -> tuple[int, float] | None:
    """(bins, resolution in mesh orders) of the stored spectra: ``spectrum_periods`` forcing
    periods of ``P`` mesh periods put bins at multiples of ``1 / (spectrum_periods P)`` mesh
    orders, up to ``spectrum_max_order``; None when ``P`` differs between points."""
    swept = tuple((a.name, tuple(a.values)) for a in spec.axes if a.name in PERIOD_PARAMS)
    params = tuple(sorted((k, tuple(v) if isinstance(v, list) else v)
                          for k, v in spec.params.items()))
    P = _forcing_period(spec.model, params, swept)  # cached: a sweep asks at every point
    if P is None:
        return None
    window = spectrum_window(spec) * P
    return math.floor(spec.spectrum_max_order * window + 1e-9) + 1, 1.0 / window


@lru_cache(maxsize=32)
def _forcing_period(model: str, params: tuple, swept: tuple) -> int | None:
    """The forcing period in mesh periods of every point of a campaign (None when it differs
    between points); ``params`` the fixed values as sorted (name, value) pairs, ``swept``
    the (name, values) of the axes that change it."""
    import itertools

    from ..excitation import forcing_period_in_mesh_periods
    from ..models import get_model

    if not get_model(model).gear_geometry:
        return 1
    base = make_params(model, dict(params))
    periods = set()
    for combo in itertools.product(*(values for _, values in swept)):
        v = {n: getattr(base, n) for n in ("z1", "n1", "k", "eps_amp")}
        v.update({name: x for (name, _), x in zip(swept, combo, strict=True)})
        periods.add(forcing_period_in_mesh_periods(int(v["z1"]), int(v["n1"]),
                                                   float(v["k"]), v["eps_amp"]))
    return periods.pop() if len(periods) == 1 else None


def spectrum_window(spec: CampaignSpec) -> int:
    """The forcing periods of each stored spectrum: ``spectrum_periods``, or the whole record
    where it is shorter."""
    return min(spec.spectrum_periods, spec.record)


_SECTIONS_OF_TOML = {
    "campaign": ("name", "model", "omega_h"),
    "sweep": ("direction", "initial_conditions", "seed", "segments"),
    "integration": ("transient", "record", "steps_per_mesh", "min_mesh_periods", "settle"),
    "analysis": ("section", "max_sections", "lyapunov", "max_period", "tol", "task",
                 "limit_range", "limit_tol", "limit_method", "quantities",
                 "spectrum_observables", "spectrum_periods", "spectrum_max_order"),
}


def spec_from_toml_text(text: str, source: str = "spec", stored: bool = False) -> \
        CampaignSpec:
    """The spec of TOML ``text`` (``stored``: the spec kept in a campaign file)."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"campaign spec '{source}' is not valid TOML: "
                             f"{' '.join(str(exc).split())}") from None
    known = {"params", "axes", "sampling", *_SECTIONS_OF_TOML}
    for key in data:
        if key not in known:
            raise unknown_name_error(key, known, what=f"table in '{source}'")
    opts = {}
    for table, names in _SECTIONS_OF_TOML.items():
        section = data.get(table, {})
        if not isinstance(section, dict):
            raise ParameterError(f"campaign spec '{source}': '{table}' = {section!r} is not a "
                                 f"table: write it as [{table}]")
        for key, value in section.items():
            if key not in names:
                raise unknown_name_error(key, names, what=f"key of [{table}] in '{source}'")
            opts[key] = value
    model = opts.pop("model", "bending-torsion")
    axes = data.get("axes")
    if not axes:
        raise ParameterError(f"campaign spec '{source}' has no [[axes]]: give one or two")
    params = data.get("params", {})
    if not isinstance(params, dict):
        raise ParameterError(f"campaign spec '{source}': 'params' = {params!r} is not a table: "
                             "write it as [params]")
    if "sampling" in data:
        opts["sampling"] = data["sampling"]
    return build_spec(model, axes, params, stored=stored, **opts)


def load_spec(path: str | Path) -> CampaignSpec:
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ParameterError(f"campaign spec '{p}': no such file") from None
    except IsADirectoryError:
        raise ParameterError(f"campaign spec '{p}' is a folder: give a .toml file") from None
    except UnicodeDecodeError:
        raise ParameterError(f"campaign spec '{p}' is not a text (TOML) file") from None
    except OSError as exc:
        raise ParameterError(f"campaign spec '{p}' cannot be read: {exc.strerror}") from None
    return spec_from_toml_text(text, str(p))


def plan_branches(spec: CampaignSpec) -> list[dict]:
    """The branches a campaign of ``spec`` runs, in the order stored: per value of the second
    axis the sweep directions, then the extra initial conditions."""
    dirs = ["up", "down"] if spec.direction == "both" else [spec.direction]
    n2 = spec.axes[1].size if len(spec.axes) == 2 else 1
    out = []
    for i2 in range(n2):
        out += [{"direction": d, "ic": 0, "index2": i2} for d in dirs]
        out += [{"direction": "ic", "ic": k, "index2": i2}
                for k in range(1, spec.initial_conditions)]
    return out


def visiting_order(branch: dict, n1: int) -> range:
    """The order in which a branch visits the ``n1`` points of the first axis."""
    return range(n1 - 1, -1, -1) if branch["direction"] == "down" else range(n1)


def previous_point(branch: dict, i: int, n1: int) -> int | None:
    """The point visited just before ``i`` on a continued branch (None for the first)."""
    prev = i + 1 if branch["direction"] == "down" else i - 1
    return prev if 0 <= prev < n1 else None
