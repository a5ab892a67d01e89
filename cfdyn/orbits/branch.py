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
        parameter (n,)  state (n, N)  multipliers (n, N) complex  stable (n,)
        min_delta (n,)  max_delta (n,)  regime (n,) text  steps_per_mesh (n,)
        special/  kind (m,) text  parameter (m,)  multipliers (m, N)  state (m, N)
                  min_delta (m,)  max_delta (m,)  after (m,): the point it lies after
                  smooth (m,)  slope (m,): sign of d(min delta/b)/dp at a grazing
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .floquet import as_records, is_stable

FORMAT = "cfdyn-branches"


@dataclass
class SpecialPoint:
    """A located bifurcation point: its type, parameter value, multipliers and orbit."""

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

    @property
    def stable(self) -> bool:
        return is_stable(self.multipliers)

    def as_dict(self) -> dict:
        return {"type": self.kind, "parameter": self.parameter, "smooth": self.smooth,
                "stable": self.stable, "slope": self.slope,
                "multipliers": as_records(self.multipliers),
                "min_delta_over_b": self.min_delta, "max_delta_over_b": self.max_delta}


@dataclass
class Branch:
    """A continued branch of period-n orbits (see the module docstring)."""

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

    from ..campaign.store import _replace_atomically
    from ..provenance import provenance

    def fill(f):
        a = f.attrs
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

    _replace_atomically(Path(path), fill)


def _write_branch(g, b: Branch, parent: int) -> None:
    import h5py

    text = h5py.string_dtype()
    n_states = b.states[0].size if b.states else (b.origin.state.size if b.origin else 0)
    g.attrs.update({"period": b.period, "stop_reason": b.stop_reason, "parent": parent,
                    "origin_parameter": np.nan if b.origin is None else b.origin.parameter,
                    "forcing_periods": b.forcing_periods, "failed": b.failed})
    g["parameter"] = np.asarray(b.parameter, dtype=float)
    g["state"] = np.asarray(b.states, dtype=float).reshape(len(b), n_states)
    g["multipliers"] = np.asarray(b.multipliers, dtype=complex).reshape(len(b), n_states)
    g["stable"] = b.stable
    g["min_delta"] = np.asarray(b.min_delta, dtype=float)
    g["max_delta"] = np.asarray(b.max_delta, dtype=float)
    g["regime"] = np.array([r or "" for r in b.regime], dtype=text)
    g["steps_per_mesh"] = np.asarray(b.steps_per_mesh, dtype=np.int64)
    s = g.create_group("special")
    m = len(b.special)
    s["kind"] = np.array([p.kind for p in b.special], dtype=text)
    s["parameter"] = np.array([p.parameter for p in b.special], dtype=float)
    s["multipliers"] = np.array([p.multipliers for p in b.special],
                                dtype=complex).reshape(m, n_states)
    s["state"] = np.array([p.state for p in b.special], dtype=float).reshape(m, n_states)
    s["min_delta"] = np.array([p.min_delta for p in b.special], dtype=float)
    s["max_delta"] = np.array([p.max_delta for p in b.special], dtype=float)
    s["after"] = np.array([p.after for p in b.special], dtype=np.int64)
    s["smooth"] = np.array([p.smooth for p in b.special], dtype=bool)
    s["slope"] = np.array([p.slope for p in b.special], dtype=float)


def load_branches(path) -> Branch:
    """Read a file of ``save_branches`` back: the first branch, with the switched ones below
    it (``ParameterError`` in one line when the file is not one)."""
    import h5py

    from ..errors import ParameterError

    try:
        f = h5py.File(path, "r")
    except OSError as exc:
        raise ParameterError(f"file '{path}' cannot be read as HDF5 ({exc})") from None
    with f:
        if f.attrs.get("format") != FORMAT:
            raise ParameterError(f"file '{path}' is not a file of cfdyn continue --out")
        model, name = str(f.attrs["model"]), str(f.attrs["parameter_name"])
        out: list[Branch] = []
        for k in range(len(f["branches"])):
            g = f["branches"][str(k)]
            b = Branch(model, name, int(g.attrs["period"]),
                       parameter=[float(x) for x in g["parameter"][()]],
                       states=list(g["state"][()]), multipliers=list(g["multipliers"][()]),
                       min_delta=[float(x) for x in g["min_delta"][()]],
                       max_delta=[float(x) for x in g["max_delta"][()]],
                       regime=[x.decode() if isinstance(x, bytes) else str(x)
                               for x in g["regime"][()]],
                       steps_per_mesh=[int(x) for x in g["steps_per_mesh"][()]],
                       stop_reason=str(g.attrs["stop_reason"]),
                       forcing_periods=int(g.attrs["forcing_periods"]),
                       failed=bool(g.attrs["failed"]))
            s = g["special"]
            for i in range(len(s["parameter"])):
                kind = s["kind"][i]
                b.special.append(SpecialPoint(
                    kind.decode() if isinstance(kind, bytes) else str(kind),
                    float(s["parameter"][i]), s["multipliers"][i], s["state"][i],
                    float(s["min_delta"][i]), float(s["max_delta"][i]),
                    after=int(s["after"][i]), smooth=bool(s["smooth"][i]),
                    slope=float(s["slope"][i])))
            parent = int(g.attrs["parent"])
            if parent >= 0:
                out[parent].switched.append(b)
                origin = float(g.attrs["origin_parameter"])
                b.origin = min(out[parent].special, key=lambda p: abs(p.parameter - origin))
            out.append(b)
        return out[0]


__all__ = ["FORMAT", "Branch", "SpecialPoint", "load_branches", "save_branches"]
