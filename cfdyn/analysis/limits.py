"""The result of a reverse-contact limit search, by either method of ``cfdyn limit``.

The limit is the lowest omega_h at which the steady response shows double-sided impact
(delta/b below the back edge, -1: the teeth hit their back flanks); the separation onset is
where the smallest delta/b falls through the drive edge, +1 (single-sided impact).  Each is
found up (speeding up) and down (slowing down); their difference is the hysteresis width.
Two methods fill the same ``LimitResult``: ``"sweep"`` brackets the boundaries by bisection
over brute-force sweeps (``cfdyn.analysis.sweep_limit``), ``"grazing"`` locates them as grazing
points of the continued orbit (``cfdyn.orbits.grazing_limits``).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

from .. import validate
from ..errors import ParameterError
from .bands import DOUBLE, SEPARATION, Band, BandEnd, headline, hysteresis_widths
from .contact import BACK_EDGE, DRIVE_EDGE

LEVEL = {DOUBLE: BACK_EDGE, SEPARATION: DRIVE_EDGE}
DEFAULT_TOL = {"sweep": 1e-3, "grazing": 1e-8}  # of each method of cfdyn limit


def limit_tolerance(method: str, tol: float | None, omega_range=None, name: str = "--tol") -> float:
    """The location tolerance of ``method`` (its default when ``tol`` is None); the method
    checked, and
    with ``omega_range`` (checked by the caller) the tolerance too, as the method will (so that
    a limit chart refuses it up front rather than skip every point)."""
    if not isinstance(method, str) or method not in DEFAULT_TOL:
        raise ParameterError(f"option '--method' = {validate.shown(method)} is not allowed: "
                             "allowed is sweep or grazing")
    tol = DEFAULT_TOL[method] if tol is None else tol
    if omega_range is not None:
        width = omega_range[1] - omega_range[0]
        if method == "sweep":  # find_limits: a bracket no narrower than 1e-9 of the range
            return validate.number(name, tol, 1e-9 * width, width, hi_open=True)
        return validate.number(name, tol, 1e-12, 1e-3)  # grazing_limits' location tolerance
    return tol


@dataclass
class Boundary:
    kind: str  # DOUBLE or SEPARATION
    direction: str  # up or down
    omega_h: float | None  # boundary estimate (bracket midpoint); None if not met in range
    uncertainty: float | None  # bounds the error of omega_h (BandEnd.uncertainty)
    rpm: float | None
    bracket: tuple[float, float] | None
    motion_below: str | None = None
    motion_above: str | None = None
    grid_error: float | None = None  # the RK4 grid's error of omega_h, estimated (grazing)
    cause: str | None = None  # grazing, jump, or the bifurcation jumped at (bands.py)
    onto: str | None = None  # after a jump: the attractor the sweep lands on

    @classmethod
    def from_end(cls, kind: str, direction: str, end: BandEnd | None) -> Boundary:
        """The headline boundary from the band end it is (``bands.headline``); all None
        where there is none."""
        if end is None:
            return cls(kind, direction, None, None, None, None)
        below, above = ((end.motion_before, end.motion_after) if direction == "up"
                        else (end.motion_after, end.motion_before))
        return cls(kind, direction, end.omega_h, end.uncertainty, end.rpm, end.bracket,
                   below, above, end.grid_error, end.cause, end.onto)


@dataclass
class LimitResult:
    """Boundaries of one limit search.  ``method="grazing"`` results also carry ``.branch``,
    the continued branch they were located on (an attribute, not a field: it stays out of
    ``as_dict`` and the JSON)."""

    model: str
    range: tuple[float, float]
    tol: float
    boundaries: list[Boundary] = field(default_factory=list)
    rpm_per_omega_h: float | None = None
    messages: list[str] = field(default_factory=list)
    sweep_omega_h: list[float] = field(default_factory=list)  # coarse grid
    sweep_min_delta_up: list[float] = field(default_factory=list)
    sweep_min_delta_down: list[float] = field(default_factory=list)  # on the same grid
    method: str = "sweep"  # or "grazing" (cfdyn.orbits.grazing_limits)
    bands: list[Band] = field(default_factory=list)  # every band of both sweeps (bands.py)

    def set_bands(self, bands: list[Band]) -> None:
        """Store the bands and the four headline boundaries they give (``bands.headline``)."""
        self.bands = sorted(bands, key=lambda b: (b.kind, b.direction, b.low.omega_h))
        self.boundaries = [Boundary.from_end(kind, d, headline(self.bands, kind, d))
                           for kind in (SEPARATION, DOUBLE) for d in ("up", "down")]

    def hysteresis_widths(self) -> list[dict]:
        """Per regime, the hysteresis at each end of overlapping up and down bands."""
        return hysteresis_widths(self.bands)

    def get(self, kind: str, direction: str) -> Boundary:
        for b in self.boundaries:
            if b.kind == kind and b.direction == direction:
                return b
        raise KeyError((kind, direction))

    @property
    def limit_up(self) -> float | None:
        return self.get(DOUBLE, "up").omega_h

    @property
    def limit_down(self) -> float | None:
        return self.get(DOUBLE, "down").omega_h

    @property
    def hysteresis(self) -> float | None:
        up, down = self.limit_up, self.limit_down
        return None if up is None or down is None else up - down

    def as_dict(self) -> dict:
        out = asdict(self)
        out["limit_omega_h_up"] = self.limit_up
        out["limit_omega_h_down"] = self.limit_down
        out["limit_rpm_up"] = self.get(DOUBLE, "up").rpm
        out["limit_rpm_down"] = self.get(DOUBLE, "down").rpm
        out["hysteresis_omega_h"] = self.hysteresis
        for d in ("up", "down"):
            sep = self.get(SEPARATION, d)
            out[f"separation_omega_h_{d}"] = sep.omega_h
            out[f"separation_rpm_{d}"] = sep.rpm
        out["hysteresis_widths"] = self.hysteresis_widths()
        return out
