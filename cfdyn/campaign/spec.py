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

    [analysis]
    section = "forcing"                 # forcing | mesh | max (maxima of delta/b)
    max_sections = 200                  # section points kept per point
    lyapunov = false                    # largest exponent per point (slower)
    max_period = 32
    tol = 1e-5
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from ..errors import ParameterError
from ..params import PARAM_CLASSES, make_params, specs, unknown_name_error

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
    transient: int = 60
    record: int = 40
    steps_per_mesh: int = 0
    min_mesh_periods: int = 400  # floor of the transient in mesh periods (record: a quarter)
    section: str = "forcing"
    max_sections: int = 200
    lyapunov: bool = False
    max_period: int = 32
    tol: float = 1e-5
    omega_h: float | None = None  # fixed omega_h when it is not an axis
    task: str = "orbit"  # orbit: sections and regimes per point; limit: limit search per
    # point; panels: the paper's response panels, one column per point (no HDF5 campaign)
    limit_range: tuple[float, float] = (0.05, 1.5)
    limit_tol: float = 1e-3

    def to_dict(self) -> dict:
        d = asdict(self)
        d["axes"] = [{"name": a.name, "values": list(a.values)} for a in self.axes]
        return d

    def to_toml(self) -> str:
        """A TOML text that reads back into the same spec."""
        lines = ["[campaign]", f"name = {self.name!r}".replace("'", '"'),
                 f'model = "{self.model}"']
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
                  "\n[integration]", f"transient = {self.transient}", f"record = {self.record}",
                  f"steps_per_mesh = {self.steps_per_mesh}",
                  f"min_mesh_periods = {self.min_mesh_periods}",
                  "\n[analysis]", f'section = "{self.section}"',
                  f"max_sections = {self.max_sections}",
                  f"lyapunov = {'true' if self.lyapunov else 'false'}",
                  f"max_period = {self.max_period}", f"tol = {self.tol!r}",
                  f'task = "{self.task}"',
                  f"limit_range = [{self.limit_range[0]!r}, {self.limit_range[1]!r}]",
                  f"limit_tol = {self.limit_tol!r}"]
        return "\n".join(lines) + "\n"


def _toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return f'"{v}"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    return repr(v)


def axis_values(name: str, start=None, stop=None, points=None, values=None) -> tuple[float, ...]:
    """Values of a sweep axis from ``start/stop/points`` (inclusive linspace) or a list."""
    if values is not None:
        try:
            vals = tuple(float(v) for v in values)
        except (TypeError, ValueError):
            raise ParameterError(f"axis '{name}': values must be numbers") from None
        if not vals:
            raise ParameterError(f"axis '{name}': values is empty: give at least one value")
        return vals
    if start is None or stop is None or points is None:
        raise ParameterError(f"axis '{name}' needs start, stop and points (or values)")
    try:
        n = int(points)
    except (TypeError, ValueError):
        raise ParameterError(f"axis '{name}': points = {points!r} is not an integer") from None
    if n < 1 or n != points:
        raise ParameterError(f"axis '{name}': points = {points!r} is out of range: allowed is "
                             "an integer >= 1")
    return tuple(float(x) for x in np.linspace(float(start), float(stop), n))


def _check_axis_name(model: str, name: str) -> None:
    if name == "omega_h":
        return
    sp = specs(PARAM_CLASSES[model])
    if name not in sp:
        raise unknown_name_error(name, [*sp, "omega_h"], what="sweep parameter")
    if sp[name].kind not in (int, float):
        raise ParameterError(f"sweep parameter '{name}' is not numeric: allowed are omega_h "
                             "and the numeric parameters of the model")


def build_spec(model: str, axes: list[dict], params: dict | None = None, **options) -> \
        CampaignSpec:
    """Validate everything once, here: a bad spec fails before any computation."""
    if model not in PARAM_CLASSES:
        raise unknown_name_error(model, PARAM_CLASSES, what="model")
    params = dict(params or {})
    if not 1 <= len(axes) <= 2:
        raise ParameterError(f"a campaign has one or two axes, not {len(axes)}")
    ax = []
    for a in axes:
        name = a.get("name")
        if not name:
            raise ParameterError("every [[axes]] entry needs a name")
        _check_axis_name(model, name)
        ax.append(Axis(name, axis_values(name, a.get("start"), a.get("stop"), a.get("points"),
                                         a.get("values"))))
    if len(ax) == 2 and ax[0].name == ax[1].name:
        raise ParameterError(f"the two axes sweep the same parameter '{ax[0].name}'")
    spec = CampaignSpec(model=model, axes=tuple(ax), params=params, **options)
    _validate_options(spec)
    # every point's parameter set must be valid: check the corners and the fixed values
    make_params(model, params)  # the fixed values alone must be valid
    for a in spec.axes:
        if a.name == "omega_h":
            if min(a.values) <= 0 or not all(math.isfinite(v) for v in a.values):
                raise ParameterError("axis 'omega_h' has values <= 0: allowed is omega_h > 0")
        else:
            for v in (min(a.values), max(a.values)):
                try:
                    make_params(model, {**params, a.name: v})
                except ParameterError as exc:
                    if "geometry" in str(exc):
                        continue  # recorded per point as failed, with the reason
                    raise
    return spec


def _validate_options(spec: CampaignSpec) -> None:
    def bad(name, value, allowed):
        raise ParameterError(f"campaign option '{name}' = {value!r} is not allowed: allowed is "
                             f"{allowed}")

    if spec.direction not in DIRECTIONS:
        bad("direction", spec.direction, "up, down or both")
    if spec.section not in SECTIONS:
        bad("section", spec.section, "forcing, mesh or max")
    for name, lo in (("initial_conditions", 1), ("transient", 0), ("record", 1),
                     ("min_mesh_periods", 0),
                     ("max_sections", 1), ("max_period", 1), ("steps_per_mesh", 0)):
        v = getattr(spec, name)
        if isinstance(v, bool) or not isinstance(v, int) or v < lo:
            bad(name, v, f"an integer >= {lo}")
    if 0 < spec.steps_per_mesh < 4:
        bad("steps_per_mesh", spec.steps_per_mesh, "0 (default) or an integer >= 4")
    if not (isinstance(spec.tol, float) and spec.tol > 0):
        bad("tol", spec.tol, "a number > 0")
    if spec.omega_h is not None and not spec.omega_h > 0:
        bad("omega_h", spec.omega_h, "a number > 0")
    if spec.task not in ("orbit", "limit", "panels"):
        bad("task", spec.task, "orbit, limit or panels")
    if spec.task == "limit" and any(a.name == "omega_h" for a in spec.axes):
        bad("task", spec.task,
            "orbit when omega_h is an axis (a limit search sweeps omega_h itself)")
    lo, hi = spec.limit_range
    if not 0 < lo < hi:
        bad("limit_range", spec.limit_range, "[A, B] with 0 < A < B")
    if not spec.limit_tol > 0:
        bad("limit_tol", spec.limit_tol, "a number > 0")


_SECTIONS_OF_TOML = {
    "campaign": ("name", "model", "omega_h"),
    "sweep": ("direction", "initial_conditions", "seed"),
    "integration": ("transient", "record", "steps_per_mesh", "min_mesh_periods"),
    "analysis": ("section", "max_sections", "lyapunov", "max_period", "tol", "task",
                 "limit_range", "limit_tol"),
}


def spec_from_toml_text(text: str, source: str = "spec") -> CampaignSpec:
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"campaign spec '{source}' is not valid TOML: {exc}") from None
    known = {"params", "axes", *_SECTIONS_OF_TOML}
    for key in data:
        if key not in known:
            raise unknown_name_error(key, known, what=f"table in '{source}'")
    opts = {}
    for table, names in _SECTIONS_OF_TOML.items():
        for key, value in data.get(table, {}).items():
            if key not in names:
                raise unknown_name_error(key, names, what=f"key of [{table}] in '{source}'")
            opts[key] = value
    if "tol" in opts:
        opts["tol"] = float(opts["tol"])
    if "omega_h" in opts:
        opts["omega_h"] = float(opts["omega_h"])
    if "limit_range" in opts:
        opts["limit_range"] = tuple(float(x) for x in opts["limit_range"])
    if "limit_tol" in opts:
        opts["limit_tol"] = float(opts["limit_tol"])
    model = opts.pop("model", "bending-torsion")
    axes = data.get("axes")
    if not axes:
        raise ParameterError(f"campaign spec '{source}' has no [[axes]]: give one or two")
    return build_spec(model, axes, data.get("params", {}), **opts)


def load_spec(path: str | Path) -> CampaignSpec:
    p = Path(path)
    try:
        text = p.read_text()
    except FileNotFoundError:
        raise ParameterError(f"campaign spec '{p}': no such file") from None
    return spec_from_toml_text(text, str(p))
