"""Regime bands of a slow sweep: where the up or the down sweep is in a contact regime, each
end with its value, cause and uncertainty (``cfdyn limit``, docs/orbits.md "Bands").

A regime is separation (single-sided impact, the smallest delta/b at or below the drive edge
+1) or double-sided impact (delta/b below the back edge -1: reverse contact).  A sweep that
moves slowly enough follows one attractor until it ceases to exist or loses stability; so a
band starts and ends where the followed attractor grazes the edge (``GRAZING``: the smallest
delta/b passes the level continuously), where the sweep jumps to another attractor (at a fold,
a period doubling or a Neimark-Sacker point, or ``JUMP`` where the sweep method sees the jump
but not its cause), or at the range's end (``RANGE_END``).  A band of the down sweep is
entered at its upper end and left at its lower end.

The headline boundaries of ``LimitResult`` come from the bands: up, the lowest entry of the
regime; down, the lowest speed at which the down sweep leaves it (below it the down sweep is
free of the regime).  On a gear with one band a direction, as the paper's, these are the
first grazings of the two sweeps, as before.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

SEPARATION = "separation"  # the regimes
DOUBLE = "double-sided impact"
GRAZING = "grazing"
JUMP = "jump"  # a discontinuity of the sweep's response (sweep method: its cause unknown)
RANGE_END = "range end"
NOT_FOLLOWED = "not followed further"  # where the grazing method's path stopped short (why:
# in the result's messages)
# a jump at a located bifurcation is named by the bifurcation: "fold", "period-doubling",
# "neimark-sacker" (cfdyn.orbits.floquet.KINDS)


@dataclass
class BandEnd:
    """One end of a band.

    Attributes:
        omega_h: where the band ends (dimensionless mesh frequency).
        cause: ``GRAZING``; a jump: at the bifurcation named (``"fold"``, ``"period-
            doubling"``, ``"neimark-sacker"``), at a ``"loss of stability"`` that no test
            function located, where the continued branch ends (``"end"``), or ``JUMP`` (a
            jump of unknown cause: the sweep method's, or into or out of a stretch it swept);
            ``RANGE_END``; ``NOT_FOLLOWED``.
        uncertainty: bounds the error of ``omega_h``: at a located point the location
            tolerance plus twice the grid error (``orbits.grid_error``); at an unlocated one
            (between two branch points) half its bracket plus the jump's offset; by the sweep
            method half the bracket plus its bias allowance (``sweep_limit.GRAZING_BIAS``);
            0 at a range end; None where no bound is known (the result's messages say why).
        grid_error: the RK4 grid's error of ``omega_h``, estimated on a grid twice as fine
            (grazing method; None where not estimated).
        rpm: ``omega_h`` as pinion speed (rev/min; None for a model without gear scales).
        bracket: the interval the sweep method bisected to (omega_h), or omega_h -+
            uncertainty.
        onto: after a jump, the attractor the sweep lands on (for example "stable period-1
            orbit, min delta/b 0.62").
        motion_before: the sweep's motion on the side it comes from.
        motion_after: its motion on the other side.
        min_delta_before: at a jump, the smallest delta/b of the response left.
        min_delta_after: at a jump, that of the response landed on.
    """

    omega_h: float
    cause: str
    uncertainty: float | None
    grid_error: float | None = None
    rpm: float | None = None
    bracket: tuple[float, float] | None = None
    onto: str | None = None
    motion_before: str | None = None
    motion_after: str | None = None
    min_delta_before: float | None = None
    min_delta_after: float | None = None

    def decimals(self, unknown: int = 6) -> int:
        """Decimals of omega_h its uncertainty supports: the place of the uncertainty's
        leading digit (1.1e-7 -> 7), between 3 and 10; ``unknown`` without an uncertainty."""
        u = self.uncertainty
        if u is None or not math.isfinite(u) or u <= 0:
            return unknown
        return int(min(10, max(3, -math.floor(math.log10(u)))))

    def describe(self, digits: int) -> str:
        """The end in words: value, uncertainty, grid error, rpm, cause."""
        rpm = "" if self.rpm is None else f" = {self.rpm:,.0f} rpm"
        if self.cause == RANGE_END:
            return f"omega_h = {self.omega_h:.{digits}f}{rpm} (end of the range)"
        if self.cause == NOT_FOLLOWED:
            return f"omega_h = {self.omega_h:.{digits}f}{rpm} (not followed further)"
        unc = "(uncertainty unknown)" if self.uncertainty is None else \
            f"+- {self.uncertainty:.1e}"
        grid = "" if self.grid_error is None else f", grid error {self.grid_error:.1e}"
        onto = "" if self.onto is None else f" onto the {self.onto}"
        return (f"omega_h = {self.omega_h:.{digits}f} {unc}{grid}{rpm} "
                f"({cause_words(self.cause)}{onto})")


def cause_words(cause: str) -> str:
    """A band end's cause as a phrase: "grazing", "jump at a fold", "jump where the branch
    ends", ..."""
    if cause in (GRAZING, JUMP):
        return cause
    if cause == "end":
        return "jump where the continued branch ends"
    return f"jump at a {cause}"


@dataclass
class Band:
    """An interval of speed over which one sweep is in one regime.

    Attributes:
        kind: the regime, ``"separation"`` or ``"double-sided impact"``.
        direction: ``"up"`` or ``"down"``, the sweep that sees it.
        enter: where the sweep enters the regime (the lower end up, the upper end down).
        leave: where it leaves it.
    """

    kind: str
    direction: str
    enter: BandEnd
    leave: BandEnd

    @property
    def low(self) -> BandEnd:
        return self.enter if self.direction == "up" else self.leave

    @property
    def high(self) -> BandEnd:
        return self.leave if self.direction == "up" else self.enter

    def overlaps(self, other: Band) -> bool:
        return self.low.omega_h < other.high.omega_h and other.low.omega_h < self.high.omega_h


def band_list(kind: str, direction: str, changes, start_in: bool, start: BandEnd,
              end: BandEnd) -> list[Band]:
    """The bands of one regime along one sweep, from its ``changes`` (``BandEnd``s in the
    order the sweep meets them, each a change into or out of the regime), whether the sweep
    starts in the regime, and its ``start`` and ``end`` (range ends)."""
    bands = []
    inside = start_in
    entered = start if start_in else None
    for c in changes:
        if inside:
            bands.append(Band(kind, direction, entered, c))
        else:
            entered = c
        inside = not inside
    if inside:
        bands.append(Band(kind, direction, entered, end))
    return bands


def headline(bands: list[Band], kind: str, direction: str) -> BandEnd | None:
    """The boundary a user reads first: up, the lowest entry into ``kind`` (None where the up
    sweep starts in it: then the range is to be lowered); down, the lowest speed at which the
    down sweep leaves it (None where it is still in it at the range's low end).  None also
    where that end is where the path was not followed further."""
    mine = sorted((b for b in bands if b.kind == kind and b.direction == direction),
                  key=lambda b: b.low.omega_h)
    if not mine:
        return None
    first = mine[0]
    end = first.enter if direction == "up" else first.leave
    return None if end.cause in (RANGE_END, NOT_FOLLOWED) else end


def edge_messages(bands: list[Band]) -> list[str]:
    """What a user should do where a band touches the range's low end: the up sweep starts in
    a regime, or the down sweep is still in it at the end."""
    out = []
    for b in sorted(bands, key=lambda b: (b.direction != "up", b.kind != SEPARATION)):
        if b.direction == "up" and b.enter.cause == RANGE_END:
            out.append(f"{b.kind} already at the lower end omega_h = {b.enter.omega_h:g} "
                       "(sweep up): lower --range")
        elif b.direction == "down" and b.leave.cause == RANGE_END:
            out.append(f"{b.kind} persists down to omega_h = {b.leave.omega_h:g} (sweep "
                       "down): lower --range")
    return out


def hysteresis_widths(bands: list[Band]) -> list[dict]:
    """For each regime, each pair of an up band and a down band that overlap: the widths of
    the hysteresis at their lower end (up entry minus down exit) and at their upper end (down
    entry minus up exit), in omega_h; None where that end is a range end."""
    out = []
    for up in (b for b in bands if b.direction == "up"):
        for down in (b for b in bands if b.direction == "down" and b.kind == up.kind):
            if not up.overlaps(down):
                continue

            def width(a, b):
                if {a.cause, b.cause} & {RANGE_END, NOT_FOLLOWED}:
                    return None
                return a.omega_h - b.omega_h

            out.append({"kind": up.kind, "lower_omega_h": width(up.low, down.low),
                        "upper_omega_h": width(down.high, up.high),
                        "up": (up.low.omega_h, up.high.omega_h),
                        "down": (down.low.omega_h, down.high.omega_h)})
    return out


__all__ = ["DOUBLE", "GRAZING", "JUMP", "NOT_FOLLOWED", "RANGE_END", "SEPARATION", "Band",
           "BandEnd", "band_list", "edge_messages", "headline",
           "hysteresis_widths"]
