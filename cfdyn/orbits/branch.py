"""What every continuation returns (``Branch``, its ``SpecialPoint``s) and how a branch tree is
stored in HDF5.

A branch holds, per point: the parameter, a state on the orbit at ``tau = 0``, the Floquet
multipliers (by decreasing modulus), stability, min and max of delta/b over the orbit, the
contact regime and the steps per mesh period of the grid it was computed on.  Its special
points are located and typed; ``stop_reason`` says why it ended.  Branches started by branch
switching at a period doubling hang below it in ``switched`` (each with its ``origin``).

HDF5 layout (``save_branches``)::

    /                     attrs: format = "cfdyn-branches", model, parameter_name, params
                          (JSON of every parameter value), fixed omega_h, and the provenance
                          of campaigns (versions, commit, command line, UTC time)
    /branches/<k>/        one group per branch, depth first; attrs period, stop_reason,
                          parent (index, -1 for the first), origin_parameter, forcing_periods
        point (n,)  state_variable (N,)  multiplier (N,): its dimensions (netCDF-4), and
        special/special (m,); every dataset with CF long_name and units
        parameter (n,)  state (n, N)  multipliers (n, N) complex  stable (n,)
        min_delta (n,)  max_delta (n,)  regime (n,) text  steps_per_mesh (n,)
        special/  kind (m,) text  parameter (m,)  multipliers (m, N)  state (m, N)
                  min_delta (m,)  max_delta (m,)  after (m,): the point it lies after
                  smooth (m,)  slope (m,): sign of d(min delta/b)/dp at a grazing
                  grid_error (m,)  uncertainty (m,): in the parameter's unit, NaN where
                  not estimated

``load_branches`` checks every part before it uses it (the datasets of each group, one length
along a branch, ``(n, N)`` states and multipliers, special points after existing points,
attribute types, parents before their children, each origin a special point of its parent)
and raises ``ParameterError`` only, in one line naming the file and the part.  Files before
``after``, ``smooth`` and ``slope`` read with their defaults (-1, true, 0), files before
``grid_error`` and ``uncertainty`` with None.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..io import netcdf
from ..io.atomic import replace_atomically
from .branch_tables import LABELS, branch_dataframe, branch_dataset, branch_tree
from .floquet import as_records, is_stable

FORMAT = "cfdyn-branches"


@dataclass
class SpecialPoint:
    """A located bifurcation point: its type, parameter value, multipliers and orbit.

    Attributes:
        kind: ``"fold"``, ``"period-doubling"``, ``"neimark-sacker"``, or a grazing
            (``"separation grazing"``: min delta/b through +1, ``"reverse-contact
            grazing"``: through -1).
        parameter: the value of the continued parameter there, in its unit (dimensionless for
            omega_h; SI for a gear parameter, ``alpha_u`` in degrees).
        multipliers: the Floquet multipliers of the orbit there (complex, dimensionless).
        state: a state on the orbit at tau = 0, dimensionless (lengths over the half
            backlash b, velocities d/dtau).
        min_delta: the smallest delta/b over the orbit (dimensionless).
        max_delta: the largest delta/b over the orbit (dimensionless).
        steps_per_mesh: RK4 steps per mesh period of the grid it was located on.
        after: the index of the branch point it was located after (-1: unknown).
        smooth: False where the multiplier jumps across the unit circle.
        slope: at a grazing, the sign of d(min delta/b)/d(parameter) there.
        grid_error: the RK4 grid's error of ``parameter``, estimated by solving the point
            again on a grid twice as fine (``orbits.grid_error``), in the parameter's unit;
            None where not estimated.
        uncertainty: bounds the error of ``parameter``: the location tolerance plus twice
            ``grid_error``; None where not estimated.
        stable: True when every multiplier lies inside the unit circle.
    """

    kind: str
    parameter: float
    multipliers: np.ndarray
    state: np.ndarray
    min_delta: float = float("nan")
    max_delta: float = float("nan")
    steps_per_mesh: int = 0
    after: int = -1  # index of the branch point it was located after (-1: unknown)
    smooth: bool = True  # False: the multiplier jumps across the circle (floquet)
    slope: float = 0.0  # grazing: sign of d(min delta/b)/d(parameter) there
    grid_error: float | None = None
    uncertainty: float | None = None

    @property
    def stable(self) -> bool:
        return is_stable(self.multipliers)

    def as_dict(self) -> dict:
        return {"type": self.kind, "parameter": self.parameter, "smooth": self.smooth,
                "stable": self.stable, "slope": self.slope, "grid_error": self.grid_error,
                "uncertainty": self.uncertainty,
                "multipliers": as_records(self.multipliers),
                "min_delta_over_b": self.min_delta, "max_delta_over_b": self.max_delta}


@dataclass
class Branch:
    """A continued branch of period-n orbits (see the module docstring).

    The per-point lists have one entry per point of the branch (``len(branch)``).

    Attributes:
        model: the model's name.
        parameter_name: the continued parameter (``"omega_h"`` or a model parameter).
        period: the orbits' period, in forcing periods.
        parameter: per point, the value of the continued parameter, in its unit
            (dimensionless for omega_h; SI for a gear parameter, ``alpha_u`` in degrees).
        states: per point, a state on the orbit at tau = 0, dimensionless (lengths over the
            half backlash b, velocities d/dtau).
        multipliers: per point, the Floquet multipliers (complex, dimensionless), by
            decreasing modulus.
        min_delta: per point, the smallest delta/b over the orbit (dimensionless).
        max_delta: per point, the largest delta/b over the orbit (dimensionless).
        regime: per point, the contact regime (None for a model without backlash).
        steps_per_mesh: per point, RK4 steps per mesh period of its grid.
        special: the located special points (``SpecialPoint``), along the branch.
        stop_reason: why the branch ended.
        forcing_periods: forcing periods integrated for the whole branch.
        origin: the period doubling this branch was switched from (None for the first).
        switched: the branches switched from its period doublings.
        failed: True when a failure (Newton, divergence, interrupt) stopped it, not its end.
        rejoined_at: where a switched branch collapsed onto its parent, in the parameter's
            unit (None otherwise).
        stable: per point, True when every multiplier lies inside the unit circle.
    """

    model: str
    parameter_name: str
    period: int
    parameter: list[float] = field(default_factory=list)
    states: list[np.ndarray] = field(default_factory=list)
    multipliers: list[np.ndarray] = field(default_factory=list)
    min_delta: list[float] = field(default_factory=list)
    max_delta: list[float] = field(default_factory=list)
    regime: list[str | None] = field(default_factory=list)
    steps_per_mesh: list[int] = field(default_factory=list)
    special: list[SpecialPoint] = field(default_factory=list)
    stop_reason: str = ""
    forcing_periods: int = 0
    origin: SpecialPoint | None = None  # the period doubling this branch was switched from
    switched: list[Branch] = field(default_factory=list)
    failed: bool = False  # stopped by a failure (Newton, divergence, interrupt), not by design
    rejoined_at: float | None = None  # a switched branch that collapsed onto its parent there

    @property
    def stable(self) -> np.ndarray:
        return np.array([is_stable(m) for m in self.multipliers], dtype=bool)

    def __len__(self) -> int:
        return len(self.parameter)

    def to_xarray(self, tree: bool = False):
        """The branch as an ``xarray.Dataset`` over ``point`` (coordinate ``parameter``), or
        with ``tree=True`` an ``xarray.DataTree`` of it and the branches switched from it
        (``branch_tables.py``)."""
        return branch_tree(self) if tree else branch_dataset(self)

    def to_dataframe(self):
        """One row per point: parameter, stability, spectral radius, extremes of delta/b,
        contact regime (``pandas.DataFrame``, ``branch_tables.py``)."""
        return branch_dataframe(self)

    def __repr__(self) -> str:
        n = len(self)
        span = (f", {self.parameter_name} {min(self.parameter):.6g} to "
                f"{max(self.parameter):.6g}" if n else "")
        kinds: dict[str, int] = {}
        for p in self.special:
            kinds[p.kind] = kinds.get(p.kind, 0) + 1
        special = ", ".join(f"{v} {k}" for k, v in kinds.items()) or "no special points"
        switched = f", {len(self.switched)} switched" if self.switched else ""
        return (f"<Branch period-{self.period} of {self.model} over {self.parameter_name}: "
                f"{n} points{span}, {int(self.stable.sum()) if n else 0} stable; {special}"
                f"{switched}; {self.stop_reason or 'running'}>")

    def tree(self) -> list[tuple[int, Branch]]:
        """This branch and every branch switched from it, depth first, as (parent index,
        branch) pairs (parent -1 for this one)."""
        out: list[tuple[int, Branch]] = []

        def walk(b, parent):
            out.append((parent, b))
            me = len(out) - 1
            for child in b.switched:
                walk(child, me)

        walk(self, -1)
        return out

    def as_dict(self) -> dict:
        return {
            "model": self.model, "parameter_name": self.parameter_name, "period": self.period,
            "points": [{"parameter": p, "stable": is_stable(mu),
                        "multipliers": as_records(mu), "min_delta_over_b": lo,
                        "max_delta_over_b": hi, "contact_regime": rg, "steps_per_mesh": n}
                       for p, mu, lo, hi, rg, n in zip(self.parameter, self.multipliers,
                                                       self.min_delta, self.max_delta,
                                                       self.regime, self.steps_per_mesh,
                                                       strict=True)],
            "special_points": [s.as_dict() for s in self.special],
            "stop_reason": self.stop_reason, "forcing_periods_integrated": self.forcing_periods,
            "switched_from": None if self.origin is None else self.origin.as_dict(),
            "switched": [b.as_dict() for b in self.switched],
        }


def save_branches(path, branch: Branch, params: dict, omega_h: float | None = None,
                  command_line: list[str] | None = None) -> None:
    """Write ``branch`` and every branch switched from it to ``path`` (replaced atomically),
    with the provenance that campaigns carry."""

    from ..provenance import provenance

    def fill(f):
        a = f.attrs
        a["Conventions"] = netcdf.CONVENTIONS
        a["title"] = f"branches of period-n orbits of {branch.model} over {branch.parameter_name}"
        a["format"] = FORMAT
        a["model"] = branch.model
        a["parameter_name"] = branch.parameter_name
        a["params"] = json.dumps(params, default=list)
        a["omega_h"] = float("nan") if omega_h is None else float(omega_h)
        for k, v in provenance(command_line).items():
            a[k] = v
        g = f.create_group("branches")
        for k, (parent, b) in enumerate(branch.tree()):
            _write_branch(g.create_group(str(k)), b, parent)

    replace_atomically(path, fill)


def _write_branch(g, b: Branch, parent: int) -> None:
    """One branch group, labelled as netCDF-4 (``cfdyn.io.netcdf``): dimensions ``point``,
    ``state_variable`` and ``multiplier`` in the group, ``special`` in its ``special/`` group."""
    import h5py

    from ..models import get_model
    from ..params import parameter_label

    text = h5py.string_dtype()
    n_states = b.states[0].size if b.states else (b.origin.state.size if b.origin else 0)
    g.attrs.update({"period": b.period, "stop_reason": b.stop_reason, "parent": parent,
                    "origin_parameter": np.nan if b.origin is None else b.origin.parameter,
                    "forcing_periods": b.forcing_periods, "failed": b.failed})
    names = get_model(b.model).state_names
    point = netcdf.dimension(g, "point", np.arange(len(b)), *LABELS["point"])
    state = netcdf.dimension(g, "state_variable", netcdf.state_labels(names, n_states),
                             netcdf.STATE_VARIABLE)
    mode = netcdf.dimension(g, "multiplier", np.arange(n_states), *LABELS["multiplier"])
    p_name, p_units = parameter_label(b.model, b.parameter_name)
    per_point = {
        "parameter": (np.asarray(b.parameter, dtype=float), p_name, p_units),
        "state": (np.asarray(b.states, dtype=float).reshape(len(b), n_states),
                  *LABELS["state"]),
        "multipliers": (np.asarray(b.multipliers, dtype=complex).reshape(len(b), n_states),
                        *LABELS["multipliers"]),
        "stable": (b.stable, *LABELS["stable"]),
        "min_delta": (np.asarray(b.min_delta, dtype=float), *LABELS["min_delta"]),
        "max_delta": (np.asarray(b.max_delta, dtype=float), *LABELS["max_delta"]),
        "regime": (np.array([r or "" for r in b.regime], dtype=text), *LABELS["regime"]),
        "steps_per_mesh": (np.asarray(b.steps_per_mesh, dtype=np.int64),
                           *LABELS["steps_per_mesh"]),
    }
    _write_table(g, per_point, point, state, mode)
    s = g.create_group("special")
    m = len(b.special)
    special = netcdf.dimension(s, "special", np.arange(m), *LABELS["special"])
    ps = b.special
    _write_table(s, {
        "kind": (np.array([p.kind for p in ps], dtype=text), *LABELS["kind"]),
        "parameter": (np.array([p.parameter for p in ps], dtype=float), p_name, p_units),
        "multipliers": (np.array([p.multipliers for p in ps], dtype=complex).reshape(
            m, n_states), *LABELS["special_multipliers"]),
        "state": (np.array([p.state for p in ps], dtype=float).reshape(m, n_states),
                  *LABELS["state"]),
        "min_delta": (np.array([p.min_delta for p in ps], dtype=float), *LABELS["min_delta"]),
        "max_delta": (np.array([p.max_delta for p in ps], dtype=float), *LABELS["max_delta"]),
        "after": (np.array([p.after for p in ps], dtype=np.int64), *LABELS["after"]),
        "smooth": (np.array([p.smooth for p in ps], dtype=bool), *LABELS["smooth"]),
        "slope": (np.array([p.slope for p in ps], dtype=float), *LABELS["slope"]),
        "grid_error": (_or_nan([p.grid_error for p in ps]), LABELS["grid_error"][0], p_units),
        "uncertainty": (_or_nan([p.uncertainty for p in ps]), LABELS["uncertainty"][0],
                        p_units),
    }, special, state, mode)


def _or_nan(values) -> np.ndarray:
    return np.array([np.nan if v is None else v for v in values], dtype=float)


def _write_table(g, columns: dict, row, state, mode) -> None:
    """Datasets of one row per point (``row``): a column of ``(n,)`` values over ``row``,
    states ``(n, N)`` over ``(row, state_variable)``, multipliers over ``(row, multiplier)``; the
    parameter is their auxiliary coordinate."""
    for name, (values, long_name, units) in columns.items():
        ds = g.create_dataset(name, data=values)
        trailing = () if ds.ndim == 1 else (mode if name == "multipliers" else state,)
        netcdf.attach(ds, row, *trailing)
        netcdf.describe(ds, long_name, units,
                        **({"coordinates": "parameter"} if name != "parameter" else {}))


def load_branches(path) -> Branch:
    """Read a file of ``save_branches`` back: the first branch, with the switched ones below
    it.  Every part is checked before it is used (``_BranchFile``): a file that is not one, or
    a damaged one, raises ``ParameterError`` in one line naming the file and the part, and
    nothing else."""
    from ..errors import ParameterError

    f = _open_branch_file(path)
    try:
        with f:
            return _read_tree(_BranchFile(f, path))
    except ParameterError:
        raise
    except (OSError, KeyError, ValueError, TypeError, IndexError, AttributeError,
            RuntimeError) as exc:  # what the checks do not foresee, still one line
        raise ParameterError(f"branch file '{path}' cannot be read: {type(exc).__name__}: "
                             f"{' '.join(str(exc).split())[:200]}") from None


def _open_branch_file(path):
    """The HDF5 file at ``path`` opened for reading (``ParameterError``: missing, a folder,
    not HDF5, truncated)."""
    import h5py

    from ..errors import ParameterError

    p = Path(path)
    if not p.exists():
        raise ParameterError(f"branch file '{path}': no such file")
    if p.is_dir():
        raise ParameterError(f"branch file '{path}' is a folder: give an HDF5 file of cfdyn "
                             "continue --out")
    try:
        return h5py.File(p, "r")
    except OSError as exc:
        raise ParameterError(f"file '{path}' cannot be read as HDF5 (not an HDF5 file, or a "
                             f"truncated one): {' '.join(str(exc).split())[:200]}") from None


def _read_tree(r: _BranchFile) -> Branch:
    """The branch tree of a checked file: groups ``branches/0..K-1`` depth first, each
    switched branch hung below its parent at the special point it starts from."""
    fmt = r.f.attrs.get("format")
    if not (isinstance(fmt, (str, bytes)) and _text(fmt) == FORMAT):
        raise r.error("attribute 'format'", f"is not '{FORMAT}': the file is not a file of "
                      "cfdyn continue --out")
    model = r.attr(r.f, "model", "text")
    name = r.attr(r.f, "parameter_name", "text")
    names = r.branch_names()
    out: list[Branch] = []
    for k, key in enumerate(names):
        g = r.f["branches"][key]
        b = _read_branch(r, g, model, name)
        parent = r.attr(g, "parent", "int")
        allowed = parent == -1 if k == 0 else 0 <= parent < k
        if not allowed:
            raise r.error(f"attribute 'parent' of '{r.part(g)}'", f"is {parent}: allowed is "
                          + ("-1 (the first branch is the root)" if k == 0 else
                             f"a branch before it, 0 to {k - 1}"))
        if parent >= 0:
            b.origin = _origin(r, g, out[parent])
            out[parent].switched.append(b)
        out.append(b)
    return out[0]


def _read_branch(r: _BranchFile, g, model: str, name: str) -> Branch:
    """One checked branch group: per-point datasets of one length ``n``, states and
    multipliers ``(n, N)``, and its special points."""
    part = r.part(g)
    parameter = r.array(g, "parameter", "iuf", (None,))
    n = parameter.size
    state = r.array(g, "state", "iuf", (n, None), f"one row per point of '{part}/parameter'")
    N = state.shape[1]
    if n and not N:
        raise r.error(f"dataset '{part}/state'", f"has shape {state.shape}: a branch with "
                      "points has states")
    rows = f"one row of {N} per point (as '{part}/state')"
    per_point = f"one per point of '{part}/parameter' ({n})"
    multipliers = r.array(g, "multipliers", "iufc", (n, N), rows)
    min_delta = r.array(g, "min_delta", "iuf", (n,), per_point)
    max_delta = r.array(g, "max_delta", "iuf", (n,), per_point)
    regime = r.array(g, "regime", "text", (n,), per_point)
    steps = r.array(g, "steps_per_mesh", "iu", (n,), per_point)
    r.array(g, "stable", "biu", (n,), per_point, optional=True)  # written, recomputed on use
    period = r.attr(g, "period", "int")
    if period < 1:
        raise r.error(f"attribute 'period' of '{part}'", f"is {period}: allowed is a period "
                      "of 1 forcing period or more")
    forcing = r.attr(g, "forcing_periods", "int")
    if forcing < 0:
        raise r.error(f"attribute 'forcing_periods' of '{part}'", f"is {forcing}: allowed is "
                      "0 or more")
    b = Branch(model, name, period, parameter=[float(x) for x in parameter],
               states=list(state.astype(float)),
               multipliers=list(multipliers.astype(complex)),
               min_delta=[float(x) for x in min_delta], max_delta=[float(x) for x in max_delta],
               regime=[_text(x) for x in regime], steps_per_mesh=[int(x) for x in steps],
               stop_reason=r.attr(g, "stop_reason", "text"), forcing_periods=forcing,
               failed=r.attr(g, "failed", "bool"))
    b.special = _read_special(r, g, n, N)
    return b


def _read_special(r: _BranchFile, g, n: int, N: int) -> list[SpecialPoint]:
    """The checked special points of a branch group (``special/``): datasets of one length
    ``m``, orbits ``(m, N)``, each ``after`` an index of the branch's points (or -1)."""
    s = r.group(g, "special")
    part = r.part(s)
    kind = r.array(s, "kind", "text", (None,))
    m = kind.size
    each = f"one per special point of '{part}/kind' ({m})"
    rows = f"one row of {N} per special point (the branch's states)"
    parameter = r.array(s, "parameter", "iuf", (m,), each)
    multipliers = r.array(s, "multipliers", "iufc", (m, N), rows)
    state = r.array(s, "state", "iuf", (m, N), rows)
    lo = r.array(s, "min_delta", "iuf", (m,), each)
    hi = r.array(s, "max_delta", "iuf", (m,), each)
    # after, smooth and slope came later: files before them read with the defaults
    after = r.array(s, "after", "iu", (m,), each, optional=True)
    smooth = r.array(s, "smooth", "biu", (m,), each, optional=True)
    slope = r.array(s, "slope", "iuf", (m,), each, optional=True)
    grid_error = r.array(s, "grid_error", "iuf", (m,), each, optional=True)  # later still
    unc = r.array(s, "uncertainty", "iuf", (m,), each, optional=True)
    after = np.full(m, -1) if after is None else after
    bad = np.flatnonzero((after < -1) | (after >= n))
    if bad.size:
        raise r.error(f"dataset '{part}/after'", f"refers to point {int(after[bad[0]])} (special "
                      f"point {int(bad[0])}): the branch has {n} points (allowed -1 to {n - 1})")
    return [SpecialPoint(_text(kind[i]), float(parameter[i]), multipliers[i].astype(complex),
                         state[i].astype(float), float(lo[i]), float(hi[i]),
                         after=int(after[i]), smooth=True if smooth is None else bool(smooth[i]),
                         slope=0.0 if slope is None else float(slope[i]),
                         grid_error=_finite_or_none(grid_error, i),
                         uncertainty=_finite_or_none(unc, i))
            for i in range(m)]


def _finite_or_none(values, i):
    if values is None or not np.isfinite(values[i]):
        return None
    return float(values[i])


def _origin(r: _BranchFile, g, parent: Branch) -> SpecialPoint | None:
    """The special point of ``parent`` that the switched branch ``g`` starts from
    (``origin_parameter``; None where it is not finite: no origin was written)."""
    at = r.attr(g, "origin_parameter", "real")
    if not np.isfinite(at):
        return None
    near = min(parent.special, key=lambda p: abs(p.parameter - at), default=None)
    if near is None or abs(near.parameter - at) > 1e-9 * max(1.0, abs(at)):
        raise r.error(f"attribute 'origin_parameter' of '{r.part(g)}'", f"is {at:.10g}: it is "
                      "no special point of its parent branch (the one it was switched from)")
    return near


def _text(x) -> str:
    """A stored string (bytes or str) as str."""
    return x.decode(errors="replace") if isinstance(x, bytes) else str(x)


class _BranchFile:
    """An open file of ``save_branches`` read part by part, each checked before it is used:
    ``error`` gives the one-line ``ParameterError`` naming the file and the part."""

    def __init__(self, f, path):
        self.f, self.path = f, path

    def error(self, part: str, what: str):
        from ..errors import ParameterError

        return ParameterError(f"branch file '{self.path}' is damaged: {part} {what}")

    @staticmethod
    def part(obj) -> str:
        return obj.name.lstrip("/")

    def branch_names(self) -> list[str]:
        """The branch groups' names, ``0..K-1`` (K >= 1), each a group."""
        g = self.group(self.f, "branches")
        names = sorted(g, key=lambda k: (len(k), k))
        if not names or names != [str(k) for k in range(len(names))]:
            raise self.error("group 'branches'", f"holds {names[:6]}"
                             f"{'...' if len(names) > 6 else ''}: expected groups named 0 to "
                             "K - 1 (one per branch, depth first), at least one")
        for k in names:
            self.group(g, k)
        return names

    def group(self, parent, name: str):
        import h5py

        obj = parent.get(name)
        where = f"group '{(self.part(parent) + '/' + name).lstrip('/')}'"
        if obj is None:
            raise self.error(where, "is missing")
        if not isinstance(obj, h5py.Group):
            raise self.error(where, "is not a group")
        return obj

    def attr(self, obj, name: str, kind: str):
        """Attribute ``name`` of ``obj`` as ``kind``: text, int, real or bool."""
        where = f"attribute '{name}'" + (f" of '{self.part(obj)}'" if self.part(obj) else "")
        if name not in obj.attrs:
            raise self.error(where, "is missing")
        v = obj.attrs[name]
        if kind == "text" and isinstance(v, (str, bytes)):
            return _text(v)
        if isinstance(v, (bool, np.bool_)):
            if kind == "bool":
                return bool(v)
        elif kind in ("int", "bool") and isinstance(v, (int, np.integer)):
            if kind == "int" or v in (0, 1):
                return int(v) if kind == "int" else bool(v)
        elif kind == "real" and isinstance(v, (int, float, np.integer, np.floating)):
            return float(v)
        allowed = {"text": "text", "int": "an integer", "real": "a number",
                   "bool": "true or false"}[kind]
        raise self.error(where, f"is {_short(v)}: allowed is {allowed}")

    def array(self, g, name: str, kinds: str, shape: tuple, why: str = "",
              optional: bool = False):
        """Dataset ``name`` of group ``g``, read, of a type of ``kinds`` (numpy kind letters,
        or "text") and of ``shape`` (None: any length)."""
        import h5py

        part = f"dataset '{self.part(g)}/{name}'"
        obj = g.get(name)
        if obj is None:
            if optional:
                return None
            raise self.error(part, "is missing")
        if not isinstance(obj, h5py.Dataset):
            raise self.error(part, "is not a dataset")
        if len(obj.shape) != len(shape) or any(e is not None and s != e
                                               for s, e in zip(obj.shape, shape, strict=True)):
            want = "(" + ", ".join("n" if e is None else str(e) for e in shape) + \
                (",)" if len(shape) == 1 else ")")
            raise self.error(part, f"has shape {obj.shape}: expected {want}"
                             + (f", {why}" if why else ""))
        dt = obj.dtype
        ok = (dt.kind == "S" or h5py.check_string_dtype(dt) is not None) if kinds == "text" \
            else dt.kind in kinds
        if not ok:
            raise self.error(part, f"has type {dt}: expected " + (
                "text" if kinds == "text" else {"iuf": "numbers", "iufc": "(complex) numbers",
                                                "iu": "integers", "biu": "booleans"}[kinds]))
        return obj[()]


def _short(v) -> str:
    """An attribute value in a few characters, for an error line."""
    text = " ".join(repr(v.item() if isinstance(v, np.generic) else v).split())
    return text if len(text) <= 40 else text[:37] + "..."


__all__ = ["FORMAT", "Branch", "SpecialPoint", "load_branches", "save_branches"]
